/* gaze_map.h: the head's gaze map, image position of a blob -> head command that fixates it
 * (issue 18 part 3), prefix sim_gaze_. Plain C99 and libm (no ODE, no simulator state): the
 * simulator's head (sim/head.c) and the camera node devreach-head (tools/head, C++) link the
 * one library dr_gaze_map.
 *
 * Paper section 3: "the mapping between the position of the target in the image plane and the
 * eye's motor command required to fixate the target is tuned beforehand"; a learned gaze
 * strategy is named as work in progress. Two maps:
 *   tuned    sim_gaze_tuned: du = (-atan(x) / cos(tilt), atan(y)), the pre-calibrated
 *            image-to-motor mapping sim/head.c's gaze servo has always used (Fig. 8);
 *   learned  sim_gaze_map_t: what the head learns from its own saccades.
 *
 * The learned map: for a blob at image coordinates r = (x, y) (the tangent plane at unit
 * distance, x right, y up) seen from a head at tilt t, the head command (the change of the
 * commanded pan and tilt, rad) that brings it to the centre is
 *     du = W(t) phi(v),  v = r atan(|r|) / |r|  (the blob's angular offset, rad),
 *     phi(v) = (v0, v1, v0^2, v0 v1, v1^2),
 * W(t) a 2 x 5 matrix, linearly interpolated between SIM_GAZE_NODES nodes spread over the
 * head's tilt range (a node never trained reads out the nearest trained node, as Eq. 10's
 * look-up table reads the nearest visited cell). Why this and not a look-up table over the
 * image: every miscalibration of a head (servo gain, a reversed axis, a rolled camera) is
 * linear in v, so the map is linear in v up to the projection's own curvature (second order:
 * a blob 30 deg to the side of a head looking down also needs tilt) and its dependence on the
 * tilt (the pan row scales with 1 / cos(t)); 2 x 5 weights per node learn from a few saccades
 * where a table over the image needs a visit per cell.
 *
 * Learning (section 3.3's scheme for the head): a saccade from image position r0 with command
 * du lands with the blob at r1 (the residual retinal error). The command du therefore moved
 * the image by v(r0) - v(r1): (phi(v(r0) - v(r1)), du) is a sample of the map, taken at the
 * tilt the saccade started from. Each node near that tilt (weight: its interpolation share)
 * fits its W by recursive least squares, the running mean of Eq. 16 applied to the moments
 * sum(phi phi^T) and sum(du phi^T) (forget = 1: the exact least-squares fit of every sample;
 * forget < 1 weights old samples less, with the covariance's trace kept bounded). The prior
 * is the tuned map's linear part, with variance prior_var per linear weight and prior_var_quad
 * per second-order weight (both 1e4: the first samples override the prior; a smaller
 * second-order variance, 10, measured worse on tools/bench/bench_gaze). */
#ifndef SIM_GAZE_MAP_H
#define SIM_GAZE_MAP_H

#include <stdio.h>

#include "common/dims.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SIM_GAZE_NODES 8 /* interpolation nodes over the head's tilt range */
#define SIM_GAZE_FEATS 5 /* phi(v) = (v0, v1, v0^2, v0 v1, v1^2) */

typedef struct {
    double tilt_lo_rad, tilt_hi_rad; /* the nodes' span: the head's tilt range (rad) */
    double prior_var;    /* variance of each linear weight before any sample (RLS P0) */
    double prior_var_quad; /* and of each second-order weight */
    double forget;       /* forgetting factor in (0, 1]: 1 keeps every sample alike */
    double max_disp_rad; /* samples that moved the image by more than this are rejected */
    double min_disp_rad; /* and by less than this (the centroid's noise, a saturated joint) */
    double trust0_rad;   /* first saccades' largest amplitude (sim_gaze_map_trust) */
    double trust_max_rad;
} sim_gaze_cfg_t;

typedef struct {
    double w[SIM_GAZE_NODES][DR_N_HEAD_AXES][SIM_GAZE_FEATS]; /* W per node */
    double P[SIM_GAZE_NODES][SIM_GAZE_FEATS][SIM_GAZE_FEATS]; /* its RLS covariance */
    double visits[SIM_GAZE_NODES]; /* sum of the sample weights each node has taken */
    double trust_rad;              /* largest saccade amplitude the map is trusted with (rad) */
    unsigned long samples;         /* samples learned */
    unsigned long rejected;        /* samples refused (non-finite, too large, degenerate) */
} sim_gaze_map_t;

/* The defaults over a head's tilt range: prior_var 1e4 (linear and second order), forget 1,
 * displacements from 1 deg (smaller ones are mostly the centroid's noise, which would bias the
 * fit's gain towards zero) to 1.2 rad, trust 5 deg growing to 180 deg. */
void sim_gaze_cfg_default(sim_gaze_cfg_t *c, double tilt_lo_rad, double tilt_hi_rad);

/* The tuned (hand-calibrated) map: du = (-atan(x) / cos(tilt), atan(y)) (rad), Fig. 8. */
void sim_gaze_tuned(double du_rad[DR_N_HEAD_AXES], double x, double y, double tilt_rad);

/* A blob's angular offset: v = r atan(|r|) / |r| (rad) for image coordinates r = (x, y). */
void sim_gaze_offset(double v_rad[2], double x, double y);

/* A map with the prior at every node (the tuned map's linear part at the node's tilt), no
 * sample, trust c->trust0_rad. */
void sim_gaze_map_init(sim_gaze_map_t *m, const sim_gaze_cfg_t *c);

/* The learned map's command for a blob at image (x, y) seen at tilt_rad: du = W(t) phi(v)
 * (rad), W interpolated between the two nodes around the tilt (clamped to the span). */
void sim_gaze_map_command(double du_rad[DR_N_HEAD_AXES], const sim_gaze_map_t *m,
                          const sim_gaze_cfg_t *c, double x, double y, double tilt_rad);

/* Learn from one saccade: started at tilt_rad with the blob at image r0 = (x0, y0), command
 * du_rad, landed with the blob at r1 = (x1, y1); sample (phi(v(r0) - v(r1)), du) (weighted
 * RLS at the two nodes around the tilt). Returns 0, or -1 when the sample is refused
 * (non-finite, displacement over max_disp_rad or under min_disp_rad): counted, nothing changed. */
int sim_gaze_map_learn(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, double x0, double y0,
                       double x1, double y1, double tilt_rad, const double du_rad[DR_N_HEAD_AXES]);

/* Scale a command to the trust region: du *= min(1, trust / |du|). */
void sim_gaze_map_trust(double du_rad[DR_N_HEAD_AXES], const sim_gaze_map_t *m);

/* After a saccade: progress != 0 (the residual is smaller than the error it started from)
 * doubles the trust (up to trust_max_rad); a lost blob (lost != 0) halves it (down to
 * trust0_rad / 4). */
void sim_gaze_map_outcome(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, int progress, int lost);

/* Write the map as text (one line per node: visits, then the 2 x 5 weights) to f: 0 or -1. */
int sim_gaze_map_save(const sim_gaze_map_t *m, FILE *f);

/* Read a map sim_gaze_map_save wrote into *m (re-initialised from c first; the covariances
 * start from c's prior shrunk by the node's visits). 0, or -1 with a message in err on a
 * malformed or non-finite line (then *m is the prior map). */
int sim_gaze_map_load(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, FILE *f, char *err,
                      size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
