/* exp_lcm.h: `devreach-experiment --lcm URL`: the in-process experiment published on LCM while
 * it runs, so that tools/lcm-spy, tools/lcmlog/record and the plots see every devreach channel:
 *
 *   DEVREACH_STATUS, DEVREACH_TRIAL, DEVREACH_MAP_CELL, DEVREACH_GAZE
 *       the firmware's telemetry: a hal_tlm_t tee (exp_lcm_tee_init) beside hal/inproc's
 *       telemetry queue, converted by hal/linux/lcm_port.c's hal_lcm_*_to_msg;
 *   DEVREACH_FIXATION   the simulated head's fixations (hal_lcm_fixation_to_msg), as the
 *                       firmware is handed them;
 *   DEVREACH_SIM_TRUTH  the simulator's ground truth every truth_period_us of simulated time
 *                       (EXP_LCM_TRUTH_PERIOD_US: 50 Hz).
 *
 * Time: every utime is simulated time in microseconds. The experiment builds one world per seed
 * and learner, each starting at 0 s; exp_lcm_world_start shifts the next world's times past the
 * last one published (plus 1 s), so utime only grows over a run. Lockstep runs faster than real
 * time: fine for monitors and logs, not a real-time stream.
 *
 * Publishing never changes the experiment: nothing is read back (no subscription, so no LCM
 * receive thread), failures are counted. Host code. */
#ifndef EXP_LCM_H
#define EXP_LCM_H

#include <lcm/lcm.h>
#include <stdint.h>

#include "hal/fixation.h"
#include "hal/telemetry.h"
#include "sim/truth.h"

#define EXP_LCM_TRUTH_PERIOD_US 20000u /* DEVREACH_SIM_TRUTH: 50 Hz of simulated time */

/* Channels, for the per-channel counts. */
typedef enum {
    EXP_LCM_STATUS = 0,
    EXP_LCM_TRIAL,
    EXP_LCM_MAP_CELL,
    EXP_LCM_GAZE,
    EXP_LCM_FIXATION,
    EXP_LCM_SIM_TRUTH,
    EXP_LCM_N_CHANNELS
} exp_lcm_ch_t;

typedef struct exp_lcm {
    lcm_t *lcm;
    int64_t base_us;            /* utime of the current world's simulated time 0 */
    int64_t last_us;            /* the latest utime published */
    int64_t sim_us;             /* the current world's simulated time (us, unwrapped) */
    dr_us_t sim_raw;            /* the last 32-bit simulated time given (to unwrap it) */
    int64_t next_truth_us;      /* simulated time (us) of the next DEVREACH_SIM_TRUTH */
    uint32_t truth_period_us;
    uint32_t published[EXP_LCM_N_CHANNELS];
    uint32_t failed;            /* lcm_publish errors */
} exp_lcm_t;

/* The firmware's telemetry to both the in-process sink (inner) and LCM. */
typedef struct {
    hal_tlm_t tlm;              /* ops + ctx = this object: give it to the firmware's hal_t */
    hal_tlm_t *inner;
    exp_lcm_t *pub;
} exp_lcm_tee_t;

/* Open LCM at url for publishing. 0, or -1 with a message on stderr (bad URL, no multicast
 * route). */
int exp_lcm_open(exp_lcm_t *p, const char *url);
/* Destroy the LCM instance. */
void exp_lcm_close(exp_lcm_t *p);
/* A new world begins at simulated time 0: utime = last utime published + 1 s + simulated time. */
void exp_lcm_world_start(exp_lcm_t *p);
/* The simulated time of the current lockstep step (us); telemetry without a time of its own
 * (gaze requests, map cells) is stamped with it. */
void exp_lcm_set_time(exp_lcm_t *p, dr_us_t sim_us);
/* Make a tee of inner and p; returns &t->tlm. Each op publishes, then calls inner's op and
 * returns inner's result (the firmware sees exactly what inner does). */
hal_tlm_t *exp_lcm_tee_init(exp_lcm_tee_t *t, hal_tlm_t *inner, exp_lcm_t *p);
/* Publish one head fixation on DEVREACH_FIXATION (utime = its image time, shifted). */
void exp_lcm_fixation(exp_lcm_t *p, const hal_fixation_t *f);
/* Whether a DEVREACH_SIM_TRUTH is due at the current step (every truth_period_us). */
int exp_lcm_truth_due(const exp_lcm_t *p);
/* Publish the ground truth on DEVREACH_SIM_TRUTH and schedule the next one. */
void exp_lcm_truth(exp_lcm_t *p, const sim_truth_t *t);
/* Messages published over every channel. */
uint32_t exp_lcm_total(const exp_lcm_t *p);

#endif
