/* safety.h: torque saturation per joint, the joint-limit guard and the feedback watchdog.
 *
 * Guard: a joint past its soft limit [q_min, q_max] gets no torque pushing it further out;
 * a joint past a soft limit by more than limit_margin raises DR_FAULT_JOINT_LIMIT.
 * Saturation: |tau_j| <= torque_max_j. Watchdog: if joint j had no fresh estimate for
 * watchdog_us, DR_FAULT_FEEDBACK_WATCHDOG. Faults latch (firmware/core.c) until cleared. */
#ifndef DR_SAFETY_H
#define DR_SAFETY_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"

/* Safety configuration (const after start-up). */
typedef struct {
    dr_nm_q16_t torque_max[DR_N_JOINTS]; /* saturation |tau| (N m), > 0 */
    dr_rad_q16_t q_min[DR_N_JOINTS];     /* soft joint limits (rad), q_min < q_max */
    dr_rad_q16_t q_max[DR_N_JOINTS];
    dr_rad_q16_t limit_margin;           /* past a soft limit by this much: fault (rad), >= 0 */
    uint32_t watchdog_us;                /* feedback watchdog (us), > 0 */
} dr_safety_cfg_t;

/* Safety state. */
typedef struct {
    dr_us_t last_fresh_us[DR_N_JOINTS]; /* when joint j last had a fresh estimate */
    uint8_t have_q;                     /* bit j: joint j had at least one estimate */
    uint8_t armed;                      /* 1: the watchdog runs (set on the first tick) */
} dr_safety_t;

/* What one safety pass did (added to the core's counters). */
typedef struct {
    uint8_t clamped;   /* bit j: tau_j was saturated */
    uint8_t guarded;   /* bit j: tau_j was zeroed by the limit guard */
    uint8_t past_hard; /* bit j: joint j is past its limit by more than the margin */
} dr_safety_report_t;

/* Defaults: 8 N m per joint; soft limits shoulder [-1.6, 0.7] rad, elbow [0.9, 2.9] rad (the
 * actuators' span plus 0.1 rad, field.h); margin 0.2 rad; watchdog 50 ms. */
void dr_safety_cfg_default(dr_safety_cfg_t *cfg);

/* 0 if usable, else a negative DR_ECFG_* code (core_types.h). */
int dr_safety_cfg_check(const dr_safety_cfg_t *cfg);

/* Forget all feedback; the watchdog restarts at the next dr_safety_feedback. */
void dr_safety_reset(dr_safety_t *s);

/* Record this tick's fresh joints (bit j of fresh) at now_us and run the watchdog.
 * Returns 1 if the watchdog expired: some joint's estimate is older than watchdog_us
 * (measured from the first tick for a joint never seen). */
int dr_safety_feedback(dr_safety_t *s, const dr_safety_cfg_t *cfg, uint8_t fresh, dr_us_t now_us);

/* Guard and saturate tau in place: tau_j = 0 if q_j > q_max_j and tau_j > 0 (or below q_min
 * and tau_j < 0); then tau_j = clamp(tau_j, -torque_max_j, torque_max_j). Fills *rep. */
void dr_safety_apply(dr_nm_q16_t tau[DR_N_JOINTS], dr_safety_report_t *rep,
                     const dr_safety_cfg_t *cfg, const dr_rad_q16_t q[DR_N_JOINTS]);

#endif
