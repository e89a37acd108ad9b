/* head.h: the pan/tilt head and its gaze control (paper section 3.2, Fig. 8), prefix sim_head_.
 *
 * Each axis has two antagonist actuators with resting positions at the axis' limits (Eq. 1):
 * tau = k [a (hi - q) + (1 - a)(lo - q)] = k (EP - q), EP = lo + a (hi - lo); a viscous head
 * gives qd = (EP - q) / tau_s. Gaze control: the blob's centre of gravity in image coordinates
 * is the gaze error; each camera frame "increases the activation of the agonist by an amount
 * proportional to the error while the antagonist is inhibited by the same amount" (Fig. 8):
 * a += g e / (hi - lo), with e = -atan(x) / cos(tilt) for pan and atan(y) for tilt (the
 * pre-calibrated image-to-motor mapping of section 3). The head has fixated when the image
 * error is under head.fix_error_deg and it moves slower than head.fix_speed_degps: the
 * fixation's noise is the retina's resolution (plus head.angle_noise_deg if set).
 *
 * Search: the log-polar periphery is too coarse to resolve a 5 cm target 40 degrees off the
 * axis, so while the blob is not seen the head visits a grid of postures (head.search_step_deg
 * apart over its ranges, nearest to the current gaze first), head.search_dwell frames each,
 * until the blob appears; a seek gives up after head.seek_timeout_s.
 *
 * An uncalibrated head (plant keys head.servo_gain, head.axis_sign, camera.roll_deg): the
 * joints go to EP = c + s g (EP_cmd - c) (c the middle of the axis' range, g the gain, s the
 * sign; clamped to the range) instead of the commanded EP_cmd, and the camera reports a blob
 * at R(-roll) (x, y). The defaults (1, 1, 0) leave every computation as it was.
 *
 * Gaze maps (head.gaze_map): 0 the tuned servo above; 1 the learned map (sim/gaze_map.h) by
 * saccades: with the blob seen and the head still (speed under head.fix_speed_degps), a blob
 * under head.fix_error_deg is a fixation; otherwise the head makes a saccade, commanded
 * EP += du, du the map's command for the blob (scaled into the map's trust region), and
 * ignores the image until the head has settled (SIM_HEAD_SETTLE_FRAMES frames at least, then
 * slower than SIM_HEAD_SETTLE_SPEED head.fix_speed_degps). The blob's position then (the
 * residual retinal error) and the saccade's start give the map a sample (sim_gaze_map_learn)
 * if the blob holds still over the next frame (within SIM_HEAD_STILL_DEG plus
 * SIM_HEAD_STILL_K of its eccentricity: a hand still moving teaches nothing about the head),
 * and the next saccade, if one is needed, starts from there. A saccade starts only from a
 * blob seen at the same place (the same tolerance) on two still frames in a row: the world's
 * retina sometimes puts a blob's centre degrees off for one frame (up to 14 deg, the hand at
 * rest), and a saccade to such a frame wastes two saccades and, learned from, teaches the
 * map a displacement the head never made. A saccade that loses the blob
 * halves the trust and returns to where it started; the next one is turned 90 degrees (in
 * command space) per loss in a row, so that a map wrong
 * enough to throw the blob out of view still lands a saccade it can learn from; so is the
 * next one after a saccade clipped to the range that brought the blob no closer from beyond
 * SIM_HEAD_EXPLORE_DEG (the map pushing an axis against its end, where it cannot learn). */
#ifndef SIM_HEAD_H
#define SIM_HEAD_H

#include "sim/gaze_map.h"
#include "sim/plant.h"
#include "sim/retina.h"
#include "sim/rng.h"

typedef enum { SIM_HEAD_IDLE = 0, SIM_HEAD_SEEK = 1, SIM_HEAD_TRACK = 2 } sim_head_mode_t;

/* How the world's head finds what it is asked to look at (sim_world_cfg_t.head_model):
 *   RETINA  the antagonist head above with its log-polar camera and gaze loop (the default);
 *   IDEAL   no camera: a fixation is the ground-truth head angles towards the target's top or
 *           the hand marker's top (sim_head_angles) plus uniform noise of +-head.fix_error_deg
 *           per axis (sim_head_ideal_angles), published SIM_HEAD_IDEAL_SACCADE_US after the
 *           gaze request (while tracking: every 1 / head.track_rate_hz, the target's position
 *           SIM_HEAD_IDEAL_TRACK_DELAY_US old), confidence 1. A diagnostic of the learner
 *           alone (devreach-experiment --direct);
 *   ODRIVE  the head's joints are two virtual ODrive axes in position control (sim/head_drv.h,
 *           nodes 2 and 3 on the world's CAN bus), commanded by a node outside the world
 *           (devreach-head: tools/head/head_odrive.c); the world runs no camera and publishes
 *           no fixation (the node does). devreach-sim --head odrive. */
typedef enum {
    SIM_HEAD_MODEL_RETINA = 0,
    SIM_HEAD_MODEL_IDEAL = 1,
    SIM_HEAD_MODEL_ODRIVE = 2
} sim_head_model_t;

#define SIM_HEAD_IDEAL_SACCADE_US 150000u   /* gaze request -> fixation (us) */
#define SIM_HEAD_IDEAL_TRACK_DELAY_US 20000u /* tracking: position -> fixation (us) */

#define SIM_HEAD_SEARCH_MAX 128
#define SIM_HEAD_SETTLE_FRAMES 3 /* camera frames a saccade is left to fly before it is judged */
#define SIM_HEAD_SETTLE_SPEED 0.25 /* it has landed under this share of fix_speed_degps */

/* Saccade phase of the learned gaze map (sim_head_t.sac). */
typedef enum {
    SIM_SAC_READY = 0,     /* deciding: fixated, or the next saccade */
    SIM_SAC_FLYING = 1,    /* a saccade in flight */
    SIM_SAC_RETURNING = 2, /* back to where a lost blob was seen */
    SIM_SAC_CHECK = 3      /* landed: one more frame to see the blob hold still */
} sim_sac_phase_t;
#define SIM_HEAD_STILL_DEG 0.25 /* a blob that moved more in that frame moved by itself, */
#define SIM_HEAD_STILL_K 0.05   /* plus this share of its eccentricity (coarser periphery) */
#define SIM_HEAD_EXPLORE_DEG 2.0 /* a saccade clipped to the range that brings a blob from */
                                 /* farther no closer turns the next one as a loss does */

typedef struct {
    const sim_plant_t *p;
    double q[DR_N_HEAD_AXES];         /* pan, tilt (rad) */
    double qd[DR_N_HEAD_AXES];        /* their speeds (rad/s) */
    double a[DR_N_HEAD_AXES]; /* agonist activation per axis [0, 1]; the antagonist has 1 - a */
    int mode;            /* sim_head_mode_t */
    int cls;             /* colour looked for (SIM_CLS_GREEN, SIM_CLS_RED) */
    int kind;            /* fixation kind to publish (0 TARGET, 1 HAND) */
    double t_start_s;    /* when the gaze request came */
    double t_pub_s;      /* last fixation published (tracking) */
    double err_deg;      /* last image error (deg), -1 if the blob was not seen */
    double search[SIM_HEAD_SEARCH_MAX][DR_N_HEAD_AXES]; /* search postures (pan, tilt) */
    int n_search;
    int search_pos;      /* index in the visiting order, -1: not searching */
    int search_order[SIM_HEAD_SEARCH_MAX];
    int search_frames;   /* frames spent at the current posture */
    unsigned long fixations, timeouts, frames_unseen;
    /* the learned gaze map (head.gaze_map = 1) */
    sim_gaze_cfg_t map_cfg;
    sim_gaze_map_t map;
    int learn;           /* learn from saccades (1, the default; 0 freezes the map) */
    int sac;             /* sim_sac_phase_t */
    int sac_frames;      /* frames since the saccade started */
    double sac_r0[2];    /* the blob's image position it started from */
    double sac_r1[2];    /* and where it landed */
    double sac_du[DR_N_HEAD_AXES]; /* its command (change of the commanded EP, rad) */
    double sac_ep0[DR_N_HEAD_AXES]; /* commanded EP before it */
    double sac_tilt;     /* tilt it started from (rad) */
    int sac_clipped;     /* its command was clipped to the range on an axis */
    unsigned long saccades;        /* saccades made */
    unsigned long landings;        /* saccades that landed with the blob in view */
    unsigned long lost;            /* saccades that lost the blob */
    unsigned long moved;           /* landed saccades not learned from: the blob moved */
    int lost_streak;               /* losses (or clipped landings no closer, from beyond
                                      SIM_HEAD_EXPLORE_DEG) in a row: the next saccade turns
                                      90 deg per one */
    unsigned long req_saccades;    /* saccades of the current gaze request */
    unsigned long fix_saccades;    /* sum over fixations of their gaze request's saccades */
    double land_err_deg;           /* the last landing's residual retinal error (deg) */
    double seen_r[2];              /* the blob's image position on the last still frame */
    int seen_ok;                   /* seen_r holds (the head was still, the blob in view) */
    unsigned long jumps;           /* saccades put off: the blob jumped since the last frame */
} sim_head_t;

/* Head at its rest posture, idle; the learned map at its prior (the tuned map), learning. */
void sim_head_init(sim_head_t *h, const sim_plant_t *p);

/* Commanded equilibrium point of the antagonist pairs: EP = lo + a (hi - lo) per axis (rad)
 * (an uncalibrated head's joints go elsewhere: sim_head_step). */
void sim_head_ep(const sim_head_t *h, double ep_rad[DR_N_HEAD_AXES]);

/* Advance the head's actuators by dt_s: q += (EP' - q)(1 - exp(-dt / tau_s)), EP' the
 * commanded EP through the servo's gain and sign (the commanded EP itself by default). */
void sim_head_step(sim_head_t *h, double dt_s);

/* Start looking for colour cls (publishing fixations of kind); track != 0 keeps tracking and
 * publishes at head.track_rate_hz instead of once. t_s is the world's time (s). */
void sim_head_look(sim_head_t *h, int cls, int kind, int track, double t_s);

/* Stop looking. */
void sim_head_stop(sim_head_t *h);

/* One camera frame's gaze control with the blob found (NULL: not seen) at t_s. Returns 1 when
 * a fixation is to be published now (then the head is idle again unless it tracks). */
int sim_head_frame(sim_head_t *h, const sim_blob_t *blob, double t_s);

/* Published head angles: the joint angles plus head.angle_noise_deg noise from rng. */
void sim_head_angles_out(const sim_head_t *h, sim_rng_t *rng, double *pan_rad, double *tilt_rad);

/* Ideal head: the angles towards xyz_mm (sim_head_angles) plus noise uniform in
 * +-p->fix_error_deg per axis from rng (pan's draw first). */
void sim_head_ideal_angles(double *pan_rad, double *tilt_rad, const sim_plant_t *p,
                           const double xyz_mm[3], sim_rng_t *rng);

#endif
