/* core_types.h: configuration (const, set at start-up) and state (mutable) of the firmware core.
 * Included by firmware/core.h after the in/out structs; include core.h, not this file.
 *
 * Every module's configuration is its own struct (field.h, map.h, learn.h, safety.h) and so is
 * its state; dr_core_cfg_t and dr_core_t only gather them. Defaults: dr_core_cfg_default. */
#ifndef DR_CORE_TYPES_H
#define DR_CORE_TYPES_H

#include <stdint.h>

#include "firmware/field.h"
#include "common/fixed.h"
#include "firmware/learn.h"
#include "firmware/map.h"
#include "firmware/prng.h"
#include "firmware/ramp.h"
#include "firmware/safety.h"

/* dr_core_cfg_check codes: which field is bad. */
#define DR_ECFG_NULL (-1)           /* a NULL pointer */
#define DR_ECFG_RATE (-2)           /* control_hz not in [10, 10000] */
#define DR_ECFG_FIELD_JOINT (-3)    /* act_joint >= DR_N_JOINTS, or a joint without actuator */
#define DR_ECFG_FIELD_KAPPA (-4)    /* kappa <= 0 */
#define DR_ECFG_FIELD_CONN (-5)     /* I not 0/1, or an actuator no primitive drives */
#define DR_ECFG_FIELD_DAMPING (-6)  /* damping < 0 */
#define DR_ECFG_MAP_DIMS (-7)       /* n_pan or n_tilt not in [2, DR_MAP_MAX_DIM] */
#define DR_ECFG_MAP_RANGE (-8)      /* min >= max, or a range wider than 2 pi */
#define DR_ECFG_MAP_READOUT (-9)    /* unknown read-out */
#define DR_ECFG_MAP_LR (-10)        /* lr_floor or spread_gain outside [0, 1], bad sigma/radius */
#define DR_ECFG_LEARN_MODE (-11)    /* unknown mode */
#define DR_ECFG_LEARN_NOISE (-12)   /* noise_amp outside [0, 1] */
#define DR_ECFG_LEARN_RAMP (-13)    /* ramp steps 0 or > 1e6 */
#define DR_ECFG_LEARN_TIMING (-14)  /* settle / timeout times zero or inconsistent */
#define DR_ECFG_LEARN_ACT (-15)     /* c_rest or a reflex C outside [0, 1], or sum zero */
#define DR_ECFG_LEARN_REFLEX (-16)  /* n_reflex too big, a reflex outside the map's ranges */
#define DR_ECFG_SAFETY_TORQUE (-17) /* torque_max <= 0 */
#define DR_ECFG_SAFETY_LIMITS (-18) /* q_min >= q_max or margin < 0 */
#define DR_ECFG_SAFETY_WATCHDOG (-19) /* watchdog_us == 0 */
#define DR_ECFG_LEARN_CONFIDENCE (-20) /* min_confidence outside [0, 1] */
#define DR_ECFG_LEARN_ADAPT (-21)   /* a body-change detector field outside its range */

/* The whole configuration of the core. */
typedef struct {
    uint32_t control_hz;   /* control rate (Hz), default 1000 (the paper ran 50 Hz); the step
                              counts of learn are in ticks at this rate */
    uint32_t seed;         /* Eq. 15 noise PRNG seed */
    dr_field_cfg_t field;  /* actuators, primitives, damping (Eqs. 1, 4-6, 12) */
    dr_map_cfg_t map;      /* motor-motor map (Eqs. 10, 16) */
    dr_learn_cfg_t learn;  /* learning loop, ramp lengths, reflexes (sections 3.1-3.3) */
    dr_safety_cfg_t safety;
} dr_core_cfg_t;

/* Counters of the core (besides the fixation counters in learn.fix). */
typedef struct {
    uint32_t ticks;             /* dr_core_step calls */
    uint32_t watchdog_trips;    /* DR_FAULT_FEEDBACK_WATCHDOG latched */
    uint32_t joint_limit_trips; /* DR_FAULT_JOINT_LIMIT latched */
    uint32_t app_fault_trips;   /* a fault raised by the app latched */
    uint32_t torque_clamps;     /* ticks where some torque hit its limit */
    uint32_t guard_ticks;       /* ticks where the limit guard zeroed some torque */
    uint32_t safe_entries;      /* entries into SAFE */
    uint32_t map_updates;       /* Eq. 16 updates (counted as their cell records go out) */
} dr_core_counters_t;

/* The whole mutable state of the core (all of it: no global state elsewhere). */
typedef struct {
    dr_map_t map;             /* 16 bytes/cell */
    dr_ramp_t ramp;           /* C_t (Eq. 11) */
    dr_prng_t prng;
    dr_learn_t learn;         /* phase, mode, trial in progress, fixation counters */
    dr_safety_t safety;       /* watchdog */
    dr_core_counters_t cnt;
    uint16_t faults;          /* DR_FAULT_* latched */
    uint8_t leave_safe;       /* dr_core_clear_faults was called: rearm at the next tick */
    uint8_t fix_acted;        /* a fixation was acted on since the last tick (core.c) */
    dr_us_t now_us;           /* time of the last tick */
    dr_rad_q16_t q[DR_N_JOINTS];    /* latest joint estimate (rad) */
    dr_radps_q16_t qd[DR_N_JOINTS]; /* (rad/s) */
    dr_nm_q16_t torque[DR_N_JOINTS]; /* last commanded torque (N m) */
} dr_core_t;

/* Change the control rate: scales the ramp step counts (times stay in us), and sets the
 * drivers' least estimate interval (safety.est_period_us, firmware/safety.h) to one control
 * period: their encoder rate is at most the control rate (the hil bus runs both at one rate; an
 * ODrive's 10 ms under a 1 kHz core is within). */
void dr_core_cfg_set_rate(dr_core_cfg_t *cfg, uint32_t control_hz);

#endif
