/* learn_rule.h: the learning rule that writes the motor-motor map (paper Eq. 16), with
 * devreach's two options (learner findings' adaptation recipe).
 *
 * Eq. 16: f_{i+1} = f_i (n_v - 1)/n_v + C/n_v, i.e. f += r (C - f) with r = 1/n_v (the running
 * average of the samples of the cell); with the optional rate floor r = max(1/n_v, lr_floor).
 * The cell's mean gaze moves by the same rate. Optional residual spreading: each visited
 * neighbour k within spread_radius cells gets f_k += g exp(-d^2 / 2 s^2) (C - f^(q)), f^(q) the
 * map's read-out at the hand's gaze before the update. The parameters (lr_floor, spread_gain,
 * spread_sigma, spread_radius) are the map's configuration (map.h).
 *
 * An update is a job (dr_learn_rule_job_start / dr_learn_rule_job_step), the one
 * implementation: without spreading it finishes in one step; with spreading it runs the
 * read-out job (map.h) first, then Eq. 16, the kernel and the spreading in steps of a few
 * hundred Cortex-M4 instructions, one per control tick in the learning loop (learn.h).
 * dr_learn_rule_update runs the job to completion. */
#ifndef DR_LEARN_RULE_H
#define DR_LEARN_RULE_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"
#include "firmware/map.h"

/* Squared cell distances d^2 = a^2 + b^2 (|a|, |b| <= DR_MAP_SPREAD_MAX_RADIUS) the spreading
 * kernel is tabulated for: 0..2 R^2. */
#define DR_LEARN_RULE_KERN_LEN (2 * DR_MAP_SPREAD_MAX_RADIUS * DR_MAP_SPREAD_MAX_RADIUS + 1)

/* Neighbours an update job spreads to per step (each ~150 Cortex-M4 instructions). */
#define DR_LEARN_RULE_SPREAD_PER_STEP 4u

/* Update job stages, in order (without spreading: from UPDATE to DONE in one step). */
#define DR_LEARN_RULE_IDLE 0u   /* no job */
#define DR_LEARN_RULE_READ 1u   /* the read-out job for the residual, one of its steps per step */
#define DR_LEARN_RULE_UPDATE 2u /* Eq. 16 at the sample's cell */
#define DR_LEARN_RULE_KERN 3u   /* spreading kernel: its table set up in the first step, then
                                   2 squared distances per step */
#define DR_LEARN_RULE_SPREAD 4u /* residual spreading, DR_LEARN_RULE_SPREAD_PER_STEP per step */
#define DR_LEARN_RULE_DONE 5u   /* finished: .rc */
#define DR_LEARN_RULE_STAGES 6u

/* One update of the map in steps. The map must not be changed by anything else while the job
 * runs (the learning loop guarantees it). Caller-owned storage, no pointers kept. */
typedef struct {
    dr_map_job_t read;       /* the read-out f^(q) before the update (with spreading) */
    uint8_t stage;           /* DR_LEARN_RULE_* */
    uint8_t spread;          /* the read-out succeeded: spread its residual */
    uint16_t pos;            /* next kernel entry (KERN) or window position (SPREAD) */
    dr_map_loc_t loc;        /* the sample's cell and gaze offset */
    int rc;                  /* DONE: the updated cell's index, or DR_EMAP_RANGE */
    int32_t cs[DR_N_PRIMS];  /* the sample C clamped to [0, 1] (Q16) */
    int32_t res[DR_N_PRIMS]; /* residual C - f^(q) (Q16) */
    int32_t kern[DR_LEARN_RULE_KERN_LEN]; /* spreading gain per squared distance, -1 = none;
                                             entries 0..2 radius^2 set (the window's) */
    int32_t per_d2;          /* spreading exponent per cell^2: 1 / (2 sigma^2) (Q16, saturated) */
    dr_q16_t lr_floor;       /* this update's Eq. 16 rate floor (cfg's, or raised: learn.h) */
    dr_q16_t spread_gain;    /* this update's spreading gain (likewise) */
    dr_q16_t spread_sigma;   /* this update's kernel sigma (cells, Q16; likewise) */
    uint8_t radius;          /* this update's spreading reach (cells; likewise) */
} dr_learn_rule_job_t;

/* Start an update of the map at the head posture (pan, tilt) (rad) with the sample C (c,
 * activations; clamped to [0, 1]). Outside the map's ranges the first step finishes it with rc
 * DR_EMAP_RANGE and no change. O(1); writes nothing yet. */
void dr_learn_rule_job_start(dr_learn_rule_job_t *job, const dr_map_t *map,
                             const dr_map_cfg_t *cfg, dr_rad_q16_t pan, dr_rad_q16_t tilt,
                             const dr_act_q16_t c[DR_N_PRIMS]);

/* As dr_learn_rule_job_start with this update's own rate floor and spreading gain (Q16, in
 * [0, 1]), kernel sigma (cells, Q16, > 0) and reach (cells, 0..DR_MAP_SPREAD_MAX_RADIUS; the
 * change detector of learn.h raises them above cfg's) in place of cfg's; with want_residual
 * the read-out f^(q) runs even when spread_gain is 0, so .res (C - f^(q)) is there when the
 * job is DONE with .spread set. */
void dr_learn_rule_job_start_rates(dr_learn_rule_job_t *job, const dr_map_t *map,
                                   const dr_map_cfg_t *cfg, dr_rad_q16_t pan, dr_rad_q16_t tilt,
                                   const dr_act_q16_t c[DR_N_PRIMS], dr_q16_t lr_floor,
                                   dr_q16_t spread_gain, dr_q16_t spread_sigma, uint8_t radius,
                                   int want_residual);

/* One step of an update job (one read-out step, Eq. 16, 2 kernel entries or
 * DR_LEARN_RULE_SPREAD_PER_STEP neighbours). Returns 1 when DONE (or IDLE), 0 while it runs.
 * Pass the map and cfg the job was started with. */
int dr_learn_rule_job_step(dr_learn_rule_job_t *job, dr_map_t *map, const dr_map_cfg_t *cfg);

/* Eq. 16 at the cell of (pan, tilt) with sample C (activations clamped to [0, 1]), rate
 * r = max(1/n_v, lr_floor); the cell's mean gaze moves by the same rate; then the optional
 * residual spreading: the update job run to completion. Returns the updated cell's index or
 * DR_EMAP_RANGE. */
int dr_learn_rule_update(dr_map_t *map, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                         dr_rad_q16_t tilt, const dr_act_q16_t c[DR_N_PRIMS]);

#endif
