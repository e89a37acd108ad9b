/* safety.h: torque saturation per joint, the joint-limit guard, the feedback watchdog and the
 * plausibility of the joint estimates (a bus that lies).
 *
 * Guard: a joint past its soft limit [q_min, q_max] gets no torque pushing it further out;
 * a joint past a soft limit by more than limit_margin raises DR_FAULT_JOINT_LIMIT.
 * Saturation: |tau_j| <= torque_max_j. Watchdog: if joint j had no fresh estimate for
 * watchdog_us, DR_FAULT_FEEDBACK_WATCHDOG. Faults latch (firmware/core.c) until cleared.
 *
 * Plausibility (dr_safety_plausible, issue 20: drivers or a bus that report estimates that
 * are not the joint's), checked on every fresh estimate of joint j against the previous one,
 * DR_FAULT_FEEDBACK_IMPLAUSIBLE when
 *   jump:   |q - q_prev| > speed_max * dt + jump_margin (the joint cannot have got there: an
 *           encoder that jumps, two drivers answering under one node id). Checked on every
 *           estimate as it arrives (dr_safety_estimate, the core's dr_core_on_estimate: each
 *           frame against the one before it, dt = max(arrival interval, est_period_us), the
 *           least time between two estimates in the driver's own clock), not only on a tick's
 *           latest against the previous tick's: a delayed, bunched burst of valid estimates
 *           (a stalled sender catching up, a qdisc or an adapter releasing frames together)
 *           spans far more of the driver's time than of the arrival times, and a tick that
 *           sees the burst's end after one that saw its start would take the joint's motion
 *           over the whole burst for a jump within one tick (issue 14: netem in the hil VM,
 *           0.17 rad in 2.9 ms of arrival, 176 ms of the sender's). A joint whose estimates
 *           do not go through dr_safety_estimate is checked per tick (dr_safety_plausible,
 *           dt the interval between the ticks that saw them);
 *   speed:  |qd| > speed_max;
 *   frozen: q and qd bit-identical for freeze_us while |tau_j| >= freeze_torque all along (the
 *           driver's heartbeat goes on but its estimate stopped: a free joint under that torque
 *           moves by far more than one Q15.16 step in that time). Off by default (freeze_us
 *           0): it needs a physical plant behind the drivers (a test fixture that holds its
 *           estimate under torque is a frozen encoder); 100 ms is the value for an arm
 *           (DR_SAFETY_FREEZE_US_ARM), below the learner's settle time (150 ms), so a frozen
 *           estimate that looks like a settled arm is caught before a HAND fixation can
 *           update the map.
 * Tolerated, as documented in README ("A bus that lies"): a burst of estimates after a gap
 * shorter than the watchdog (each is checked against the one before it; the gap widens the
 * first one's jump allowance); frames
 * from a node id that is not one of the joints' (the app counts them, can_ignored); a frozen
 * estimate while the torque stays below freeze_torque (the arm is at rest; a reach raises the
 * torque and then trips it). */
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
    dr_radps_q16_t speed_max;            /* plausible |qd| and rate of q (rad/s), >= 0; 0: no
                                            jump or speed check */
    dr_rad_q16_t jump_margin;            /* step of q allowed on top (rad), >= 0 */
    uint32_t est_period_us;              /* dr_safety_estimate: two estimates of a joint are
                                            at least this far apart in the driver's clock,
                                            however close they arrive (us); 0: the arrival
                                            interval only */
    uint32_t freeze_us;                  /* identical estimates this long: frozen (us); 0: off */
    dr_nm_q16_t freeze_torque;           /* ... while |tau| is at least this (N m), >= 0 */
} dr_safety_cfg_t;

/* freeze_us for a real arm (or the simulator) behind the drivers (us). */
#define DR_SAFETY_FREEZE_US_ARM 100000u

/* The core's fault bit of an implausible estimate (with core.h's DR_FAULT_*). */
#define DR_FAULT_FEEDBACK_IMPLAUSIBLE 0x0020u

/* What dr_safety_plausible found (bits, any joint). */
#define DR_SAFETY_LIE_JUMP 0x01u
#define DR_SAFETY_LIE_SPEED 0x02u
#define DR_SAFETY_LIE_FROZEN 0x04u

/* Safety state. */
typedef struct {
    dr_us_t last_fresh_us[DR_N_JOINTS]; /* when joint j last had a fresh estimate */
    uint8_t have_q;                     /* bit j: joint j had at least one estimate */
    uint8_t armed;                      /* 1: the watchdog runs (set on the first tick) */
    /* plausibility */
    dr_rad_q16_t est_q[DR_N_JOINTS];    /* the previous estimate of joint j */
    dr_radps_q16_t est_qd[DR_N_JOINTS];
    dr_us_t est_us[DR_N_JOINTS];        /* when it came */
    dr_us_t same_since_us[DR_N_JOINTS]; /* start of the run of identical estimates under torque */
    uint8_t have_est;                   /* bit j: est_* of joint j is set */
    /* the jump check per arriving estimate (dr_safety_estimate) */
    dr_rad_q16_t frm_q[DR_N_JOINTS];    /* the estimate of joint j that arrived last */
    dr_us_t frm_us[DR_N_JOINTS];        /* when */
    uint8_t have_frm;                   /* bit j: frm_* of joint j is set */
    uint8_t framed;                     /* bit j: joint j's estimates go through
                                           dr_safety_estimate (no per-tick jump check) */
    uint8_t frm_found;                  /* DR_SAFETY_LIE_* found there since the last tick */
    uint8_t same;                       /* bit j: such a run is going on */
    uint32_t lie_jumps, lie_speeds, lie_frozen; /* detections (each a fault) */
} dr_safety_t;

/* What one safety pass did (added to the core's counters). */
typedef struct {
    uint8_t clamped;   /* bit j: tau_j was saturated */
    uint8_t guarded;   /* bit j: tau_j was zeroed by the limit guard */
    uint8_t past_hard; /* bit j: joint j is past its limit by more than the margin */
} dr_safety_report_t;

/* Defaults: 8 N m per joint; soft limits shoulder [-1.6, 0.7] rad, elbow [0.9, 2.9] rad (the
 * actuators' span plus 0.1 rad, field.h); margin 0.2 rad; watchdog 50 ms; plausibility: 20
 * rad/s, 0.05 rad, estimates at least 1 ms apart in the driver's clock (an ODrive's fastest
 * cyclic rate, encoder_msg_rate_ms 1); the freeze check off (freeze_us 0), 0.05 N m when it
 * is on. */
void dr_safety_cfg_default(dr_safety_cfg_t *cfg);

/* 0 if usable, else a negative DR_ECFG_* code (core_types.h). */
int dr_safety_cfg_check(const dr_safety_cfg_t *cfg);

/* The state at start-up: dr_safety_reset and every counter (lie_*) zero. */
void dr_safety_init(dr_safety_t *s);

/* Forget all feedback; the watchdog restarts at the next dr_safety_feedback, the plausibility
 * checks at the next estimate of each joint (what dr_safety_estimate found since the last tick
 * is forgotten too). The lie_* counters are kept. */
void dr_safety_reset(dr_safety_t *s);

/* Record this tick's fresh joints (bit j of fresh) at now_us and run the watchdog.
 * Returns 1 if the watchdog expired: some joint's estimate is older than watchdog_us
 * (measured from the first tick for a joint never seen). */
int dr_safety_feedback(dr_safety_t *s, const dr_safety_cfg_t *cfg, uint8_t fresh, dr_us_t now_us);

/* One estimate q of joint j (j < DR_N_JOINTS) as it arrives at now_us, every one (a tick may
 * see several): jump |q - q_prev| > speed_max * max(now - t_prev, est_period_us) / 1e6 +
 * jump_margin against the joint's previous arrival. Returns DR_SAFETY_LIE_JUMP or 0 (counted
 * in lie_jumps; the next dr_safety_plausible reports it too). From the first call for joint j,
 * dr_safety_plausible no longer checks joint j's jumps itself. */
uint8_t dr_safety_estimate(dr_safety_t *s, const dr_safety_cfg_t *cfg, unsigned j,
                           dr_rad_q16_t q, dr_us_t now_us);

/* Check this tick's fresh estimates (bit j of fresh: q[j], qd[j] are new) at now_us against
 * each joint's previous one, tau_prev the torques commanded since (the core's last output):
 * jump |q - q_prev| > speed_max * dt / 1e6 + jump_margin (joints not checked by
 * dr_safety_estimate; for those, what it found since the last tick), speed |qd| > speed_max,
 * frozen (q, qd) unchanged for freeze_us with |tau_prev| >= freeze_torque throughout. Returns
 * the DR_SAFETY_LIE_* bits found (0: plausible; counted in lie_*); call before
 * dr_safety_feedback. */
uint8_t dr_safety_plausible(dr_safety_t *s, const dr_safety_cfg_t *cfg,
                            const dr_rad_q16_t q[DR_N_JOINTS], const dr_radps_q16_t qd[DR_N_JOINTS],
                            const dr_nm_q16_t tau_prev[DR_N_JOINTS], uint8_t fresh,
                            dr_us_t now_us);

/* Guard and saturate tau in place: tau_j = 0 if q_j > q_max_j and tau_j > 0 (or below q_min
 * and tau_j < 0); then tau_j = clamp(tau_j, -torque_max_j, torque_max_j). Fills *rep. */
void dr_safety_apply(dr_nm_q16_t tau[DR_N_JOINTS], dr_safety_report_t *rep,
                     const dr_safety_cfg_t *cfg, const dr_rad_q16_t q[DR_N_JOINTS]);

#endif
