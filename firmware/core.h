/* core.h: the firmware core: controller, ramp, motor-motor map and learning loop in one
 * pure, fixed-point step function. It knows nothing of the plant's geometry, of CAN or of LCM:
 * firmware/app/ feeds it decoded joint estimates and fixations and sends out what it returns.
 *
 *   fixation (pan, tilt) --> map f^ (Eq. 10, 16) --> C + n (Eq. 15) --> ramp (Eq. 11)
 *   --> field T(q, C_t) (Eqs. 1, 4-6) + damping --> safety --> joint torques
 *
 * Configuration (dr_core_cfg_t) is set at start-up and never written by the core; all that
 * changes lives in dr_core_t. Storage is static or the caller's: no heap.
 *
 * NOTE for implementers: the in/out structs and the functions declared here are the contract
 * used by firmware/app, the experiment and the target tests. Add fields, don't rename. */
#ifndef DR_CORE_H
#define DR_CORE_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"
#include "hal/fixation.h"
#include "hal/telemetry.h"

DR_STATIC_ASSERT(HAL_N_JOINTS == DR_N_JOINTS && HAL_N_PRIMS == DR_N_PRIMS,
                 "the HAL contract and the core disagree on the arm's size");

typedef enum {
    DR_MODE_TRAIN = 0,    /* Eq. 15 noise on, map updated on the HAND fixation (section 3.3) */
    DR_MODE_EVALUATE = 1, /* noise off, map frozen (section 3.4) */
    DR_MODE_TRACK = 2,    /* every TARGET fixation re-issues C at once (Figs. 12, 13) */
    DR_MODE_IDLE = 3      /* hold rest posture */
} dr_mode_t;

typedef enum {
    DR_PHASE_REST = 0,      /* at rest, waiting for a TARGET fixation */
    DR_PHASE_REACH = 1,     /* ramping towards C, waiting to settle */
    DR_PHASE_LOOK_HAND = 2, /* settled; HAND gaze requested, waiting for the HAND fixation */
    DR_PHASE_RETURN = 3,    /* ramping back to the rest activation */
    DR_PHASE_SAFE = 4       /* fault latched: torques zero, drivers disarmed */
} dr_phase_t;

/* Fault bits (latched until dr_core_clear_faults). */
#define DR_FAULT_FEEDBACK_WATCHDOG 0x0001u /* no joint estimate for cfg watchdog time */
#define DR_FAULT_DRIVER_HEARTBEAT 0x0002u  /* a driver's heartbeat was lost (set by app) */
#define DR_FAULT_JOINT_LIMIT 0x0004u       /* a joint went past its hard limit */
#define DR_FAULT_DRIVER_ERROR 0x0008u      /* a driver reported an axis error (set by app) */
#define DR_FAULT_BUS_OFF 0x0010u           /* CAN bus-off (set by app) */

/* Inputs of one control tick. */
typedef struct {
    dr_us_t now_us;                    /* this tick's time */
    uint8_t joints_fresh;              /* bit j set: a new estimate of joint j arrived */
    dr_rad_q16_t q[DR_N_JOINTS];       /* latest joint angles (rad) */
    dr_radps_q16_t qd[DR_N_JOINTS];    /* latest joint speeds (rad/s) */
    uint16_t app_faults;               /* DR_FAULT_* raised by the app this tick (latched) */
} dr_core_in_t;

/* Outputs of one control tick. */
typedef struct {
    dr_nm_q16_t torque[DR_N_JOINTS];   /* joint torques to command (N m), within limits */
    uint8_t armed;                     /* 0: disarm the drivers (safe state or idle) */
    uint8_t gaze_request;              /* 0 none; 1 + hal_gaze_kind_t: ask the head to look */
    uint8_t trial_done;                /* 1: .trial holds the reach that just ended */
    hal_trial_t trial;
    uint8_t cell_updated;              /* 1: .cell holds the map cell just updated */
    hal_map_cell_t cell;
} dr_core_out_t;

/* Configuration and state are defined in firmware/core_types.h (see there). */
#include "firmware/core_types.h"

/* Fill *cfg with devreach's defaults (paper's connection matrix, 32x32 map, 1 kHz). */
void dr_core_cfg_default(dr_core_cfg_t *cfg);

/* Check a configuration: 0 if usable, else a negative DR_ECFG_* code naming the bad field. */
int dr_core_cfg_check(const dr_core_cfg_t *cfg);

/* Reset *st for cfg: map empty but for the ATNR reflex cells (section 3.1), phase REST.
 * Returns dr_core_cfg_check(cfg). */
int dr_core_init(dr_core_t *st, const dr_core_cfg_t *cfg);

/* Hand one fixation to the learning loop. Returns 1 accepted, 0 ignored in this phase,
 * < 0 rejected (stale, out of order, out of range: counted in the status). The rejection
 * codes are DR_EFIX_KIND, _ORDER, _STALE, _RANGE, _CONFIDENCE (firmware/learn.h); counters in
 * st->learn.fix. A TARGET fixation at REST issues C = f^(q) + n (Eq. 15) and ramps to it; a
 * HAND fixation in LOOK_HAND updates the map (Eq. 16, train mode). */
int dr_core_on_fixation(dr_core_t *st, const dr_core_cfg_t *cfg, const hal_fixation_t *fix);

/* One joint estimate q of joint j as it arrives at now_us (every frame, before the tick that
 * takes the latest in dr_core_in_t): its jump check against the joint's previous arrival
 * (dr_safety_estimate, firmware/safety.h: a delayed, bunched burst of valid estimates is not a
 * jump). A jump found raises DR_FAULT_FEEDBACK_IMPLAUSIBLE at the next dr_core_step. Returns
 * 1 jump, 0 plausible, DR_ECFG_NULL for a NULL argument or j >= DR_N_JOINTS. */
int dr_core_on_estimate(dr_core_t *st, const dr_core_cfg_t *cfg, unsigned j, dr_rad_q16_t q,
                        dr_us_t now_us);

/* One control tick: watchdog, learning-loop timeouts, ramp (Eq. 11), field (Eq. 6), safety.
 * Also advances the map's nearest-index sweep (firmware/map.h) and the learning loop's map job
 * (the local-linear read-out and spreading update over several ticks, learn.h). Pure: the same cfg, state and
 * inputs give the same outputs and state, bit for bit, on every platform. */
void dr_core_step(dr_core_out_t *out, const dr_core_cfg_t *cfg, dr_core_t *st,
                  const dr_core_in_t *in);

/* Change mode (takes effect at the next REST). */
void dr_core_set_mode(dr_core_t *st, dr_mode_t mode);

/* Clear latched faults and leave SAFE for REST: at the next tick the watchdog restarts and
 * C ramps from zero to the rest activation (RETURN), then REST with a TARGET gaze request. A
 * fault still present latches again. */
void dr_core_clear_faults(dr_core_t *st);

/* Fill a status record for telemetry (can_* fields are left 0: the app owns the bus). More
 * counters (by rejection reason, joint-limit trips, guard ticks, SAFE entries, map updates)
 * are in st->cnt and st->learn.fix. */
void dr_core_status(hal_arm_status_t *out, const dr_core_t *st);

#endif
