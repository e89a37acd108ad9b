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
 * until the blob appears; a seek gives up after head.seek_timeout_s. */
#ifndef SIM_HEAD_H
#define SIM_HEAD_H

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
 *           alone (devreach-experiment --direct). */
typedef enum { SIM_HEAD_MODEL_RETINA = 0, SIM_HEAD_MODEL_IDEAL = 1 } sim_head_model_t;

#define SIM_HEAD_IDEAL_SACCADE_US 150000u   /* gaze request -> fixation (us) */
#define SIM_HEAD_IDEAL_TRACK_DELAY_US 20000u /* tracking: position -> fixation (us) */

#define SIM_HEAD_SEARCH_MAX 128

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
} sim_head_t;

/* Head at its rest posture, idle. */
void sim_head_init(sim_head_t *h, const sim_plant_t *p);

/* Equilibrium point of the antagonist pairs: EP = lo + a (hi - lo) per axis (rad). */
void sim_head_ep(const sim_head_t *h, double ep_rad[DR_N_HEAD_AXES]);

/* Advance the head's actuators by dt_s: q += (EP - q)(1 - exp(-dt / tau_s)). */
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
