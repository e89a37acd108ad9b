/* fw_app.h: the firmware application (prefix dr_app_): the core (firmware/core.h) wired to the
 * CAN codec (firmware/can/) and the HAL contract (hal/hal.h). Executables pick the ports and
 * call, in their loop:
 *
 *   dr_app_poll(app, now)            drain CAN rx and fixations: decode, count rejections,
 *                                    feed heartbeats to the driver state machines
 *   real time:  every 1/rate s       dr_app_tick(app, now)
 *   lockstep:   when dr_app_tick_ready(app)  (a complete set of fresh encoder estimates)
 *                                    dr_app_tick(app, now)
 *
 * dr_app_tick runs dr_core_step, manages the drivers (arm, disarm, faults), sends the torques,
 * the gaze requests, trials and map cells, the status at its rate and devreach's controller
 * heartbeat and status frames on CAN. The same code serves both ways of ticking.
 *
 * Faults the app raises to the core (latched there): DR_FAULT_DRIVER_HEARTBEAT (a driver's
 * heartbeat lost), DR_FAULT_DRIVER_ERROR (a driver reports an axis error, or answers Get_Version
 * with another protocol than the configured profile), DR_FAULT_BUS_OFF. The core then stays in
 * SAFE (torque 0, drivers disarmed).
 *
 * Recovery policy (dr_app_recovery_cfg_t; the same on Linux and on the Cortex-M): with the
 * arm in SAFE and every driver disarmed (safe state first), when every latched fault is one the
 * policy may clear (cfg.recovery.auto_faults; a driver's error bits all within the profile's
 * recoverable_errors; a lost driver heard again; the bus out of bus-off), after a backoff
 * (backoff_us, doubled at each failed try up to backoff_max_us) and at most max_per_min tries in
 * any 60 s: Clear_Errors to the drivers, the core's faults cleared, the drivers re-armed. A try
 * succeeds when no fault comes back for stable_us. Everything else (ESTOP_REQUESTED, over-
 * temperature, DC-bus over-voltage, ...: docs/odrive.md) stays latched until an operator clears
 * it: dr_app_operator_clear, the OPERATOR_CLEAR frame (0x206), devreach-fw's SIGUSR1. Each step
 * is counted (dr_app_counters_t rec_*, the status record's drv_* fields) and logged.
 *
 * Drive train: q = motor pos / gear + offset, checked on the joint side against
 * [q_est_min, q_est_max] and |qd| <= qd_est_max (a rejected estimate is counted as out of
 * range). Homing (home_mode): none (offset from the configuration), capture (the first estimate
 * is the configured posture home_q: offset = home_q - pos / gear) or set-abs (0.6: the driver's
 * position is set with Set_Absolute_Position to (home_q - q_offset) x gear; 0.5: capture).
 *
 * No heap: dr_app_t is the caller's (static); the configurations are borrowed, not copied. */
#ifndef DR_FW_APP_H
#define DR_FW_APP_H

#include <stdint.h>

#include "firmware/can/drv.h"
#include "firmware/core.h"
#include "common/fixed.h"
#include "hal/hal.h"

/* Most frames drained per dr_app_poll (keeps a poll bounded on a flooded bus). */
#define DR_APP_MAX_RX_PER_POLL 64u
/* Most fixations taken per dr_app_poll. */
#define DR_APP_MAX_FIX_PER_POLL 16u

/* Homing modes (dr_app_cfg_t.home_mode). */
typedef enum {
    DR_HOME_NONE = 0,     /* q_offset from the configuration (absolute encoder, or no homing) */
    DR_HOME_CAPTURE = 1,  /* the first estimate is home_q: the app computes the offset */
    DR_HOME_SET_ABS = 2   /* Set_Absolute_Position((home_q - q_offset) x gear) at start (0.6) */
} dr_home_mode_t;

/* The recovery policy's configuration (see above). */
typedef struct {
    uint8_t enabled;          /* 0: faults stay latched until dr_app_clear_faults */
    uint8_t max_per_min;      /* tries in any 60 s window, 1..DR_APP_REC_WINDOW */
    uint16_t auto_faults;     /* DR_FAULT_* bits the policy may clear */
    uint32_t backoff_us;      /* wait after a fault before the first try */
    uint32_t backoff_max_us;  /* longest wait (the backoff doubles at each failed try) */
    uint32_t stable_us;       /* no fault for this long after a try: recovered */
} dr_app_recovery_cfg_t;

/* Most tries remembered for the per-minute bound. */
#define DR_APP_REC_WINDOW 16u

typedef struct {
    uint8_t node[DR_N_JOINTS];        /* driver node id of each joint (shoulder 0, elbow 1) */
    const dr_drv_profile_t *profile;  /* driver profile: &dr_odrv_profile */
    dr_axis_cfg_t axis;               /* driver heartbeat timeout and arm retry */
    uint32_t status_period_us;        /* hal_tlm_arm_status period (20000: 50 Hz; 0 off) */
    uint32_t can_hb_period_us;        /* controller heartbeat frame period (1 s; 0 off); also
                                         sent when mode, phase or faults change */
    uint32_t can_status_period_us;    /* controller status frames period (0 off) */
    uint8_t can_fixations;            /* 1: accept HEAD_FIXATION frames (targets without LCM) */
    uint8_t can_gaze;                 /* 1: send gaze requests as GAZE_REQUEST frames too */
    /* Drive train of each joint (real boards; the simulator's drivers report the joint):
     * q = pos / gear + q_offset, qd = vel / gear, motor torque = joint torque / gear.
     * gear_q16: motor turns per joint turn in Q15.16 (65536 = direct drive; negative: the
     * motor turns the other way; 0 is taken as 1). */
    dr_q16_t gear_q16[DR_N_JOINTS];
    dr_rad_q16_t q_offset[DR_N_JOINTS]; /* joint angle at motor position 0 (rad) */
    /* Joint-side plausibility of the estimates (after gear and offset): outside, the estimate
     * is rejected and counted (default +-4 turns, 16 turns/s of the joint). */
    dr_rad_q16_t q_est_min[DR_N_JOINTS], q_est_max[DR_N_JOINTS];
    dr_radps_q16_t qd_est_max[DR_N_JOINTS];
    uint8_t home_mode[DR_N_JOINTS];     /* dr_home_mode_t */
    dr_rad_q16_t home_q[DR_N_JOINTS];   /* the joint angle at the homing posture (rad) */
    uint32_t home_settle_us;            /* set-abs: estimates ignored this long after it */
    uint8_t version_check;              /* 1: ask the drivers' version (where the protocol
                                           has Get_Version) and fault on a mismatch */
    uint32_t version_timeout_us;        /* no answer by then: logged and counted */
    dr_app_recovery_cfg_t recovery;
} dr_app_cfg_t;

/* Counters of the app (all since init). */
typedef struct {
    uint32_t can_rx, can_tx;          /* frames received / sent */
    uint32_t can_tx_fail;             /* send refused (queue full, bus off) */
    uint32_t can_unknown;             /* identifiers devreach does not know */
    uint32_t can_ignored;             /* known frames not meant for this controller */
    uint32_t can_err_frames;          /* error frames handed up by the port */
    uint32_t can_rx_errors;           /* recv() returned an error code */
    uint32_t rej_dlc, rej_nan, rej_inf, rej_range, rej_kind, rej_other; /* by code */
    uint32_t fix_port_rejected;       /* malformed fixations dropped by the port */
    uint32_t fix_accepted, fix_ignored, fix_rejected; /* the core's verdicts */
    uint32_t bus_off;                 /* bus-off events seen */
    uint32_t ticks;
    uint32_t lockstep_incomplete;     /* ticks run without a full set of fresh estimates */
    uint32_t est_out_of_range;        /* estimates outside the joint-side range (also rej_range) */
    uint32_t drv_unknown_states;      /* heartbeats with an axis state the profile does not know */
    uint32_t version_ok, version_mismatch, version_unanswered; /* Get_Version checks */
    uint32_t homed;                   /* joints homed */
    uint32_t rec_faults;              /* fault episodes the policy saw */
    uint32_t rec_attempts;            /* Clear_Errors + re-arm tries */
    uint32_t rec_recovered;           /* tries that held for stable_us */
    uint32_t rec_failed;              /* tries after which a fault came back */
    uint32_t rec_rate_limited;        /* episodes that hit max_per_min */
    uint32_t rec_latched;             /* episodes left to the operator (faults that latch) */
    uint32_t operator_clears;         /* operator clears (frame, call) */
    uint32_t operator_rejected;       /* OPERATOR_CLEAR frames with a wrong magic or DLC */
} dr_app_counters_t;

/* Recovery phases. */
typedef enum {
    DR_REC_IDLE = 0,     /* no fault */
    DR_REC_WAIT = 1,     /* a fault: waiting for the safe state, the backoff, the conditions */
    DR_REC_VERIFY = 2,   /* a try was made: no fault for stable_us means recovered */
    DR_REC_LATCHED = 3   /* a fault only an operator may clear */
} dr_rec_phase_t;

typedef struct {
    const dr_app_cfg_t *cfg;
    const dr_core_cfg_t *core_cfg;
    const hal_t *hal;
    dr_core_t core;                   /* the core's whole state (the map lives here) */
    dr_axis_t axis[DR_N_JOINTS];
    dr_rad_q16_t q[DR_N_JOINTS];      /* latest estimates (rad, rad/s) */
    dr_radps_q16_t qd[DR_N_JOINTS];
    uint8_t fresh;                    /* bit j: an estimate of joint j since the last tick */
    uint8_t armed;                    /* the core's last armed output */
    uint16_t raised;                  /* app faults already handed to the core */
    uint16_t pending;                 /* app faults to hand at the next tick */
    hal_can_state_t can_state;
    dr_us_t last_status_us, last_hb_us, last_can_status_us;
    uint8_t hb_mode, hb_phase;        /* last controller heartbeat sent (change detection) */
    uint16_t hb_faults;
    uint8_t hb_sent;
    uint32_t fix_seq_state;           /* HEAD_FIXATION sequence extension */
    uint32_t gaze_seq;                /* gaze requests sent */
    uint32_t map_generation;          /* persist generation of the map in storage */
    dr_rad_q16_t offset[DR_N_JOINTS]; /* joint offset in use (q_offset, or from homing) */
    uint8_t homed;                    /* bit j: joint j's offset is known */
    uint8_t started;                  /* the first tick's frames (version, homing) went out */
    dr_us_t home_until_us;            /* set-abs: estimates ignored until then */
    uint8_t version_seen;             /* bit j: joint j's driver answered Get_Version */
    uint8_t version_bad;              /* bit j: it answered another protocol version */
    dr_us_t start_us;
    dr_us_t last_est_us[DR_N_JOINTS]; /* last accepted estimate of each joint */
    struct {
        uint8_t phase;                /* dr_rec_phase_t */
        uint8_t consecutive;          /* failed tries in a row */
        uint8_t n_tries;              /* entries of try_us in use */
        uint8_t limited;              /* this episode hit max_per_min (counted once) */
        dr_us_t fault_us, next_us, try_us_last;
        dr_us_t try_us[DR_APP_REC_WINDOW]; /* ring of the latest tries */
        uint8_t try_head;
        uint16_t faults;              /* the faults of the episode */
        uint32_t axis_error[DR_N_JOINTS];
    } rec;
    dr_app_counters_t cnt;
} dr_app_t;

/* Defaults: nodes DR_NODE_SHOULDER/DR_NODE_ELBOW, ODrive 0.6 profile, dr_axis_cfg_default,
 * status 50 Hz, controller heartbeat 1 Hz, CAN status 10 Hz, CAN fixations and gaze off,
 * direct drive (gear 1, offset 0), estimates within +-4 turns and 16 turns/s, no homing, no
 * version check, recovery on: 5 tries a minute, backoff 1 s doubling to 16 s, stable after
 * 10 s, auto faults FEEDBACK_WATCHDOG | DRIVER_HEARTBEAT | DRIVER_ERROR | BUS_OFF. */
void dr_app_cfg_default(dr_app_cfg_t *cfg);

/* Wire the app: cfg, core_cfg and hal are kept (not copied) and must outlive app. Initialises
 * the core (dr_core_init) and the driver state machines at the hal clock's time. Returns 0, a
 * DR_ECFG_* code of the core, or HAL_EINVAL for a NULL or incomplete hal / cfg. */
int dr_app_init(dr_app_t *app, const dr_app_cfg_t *cfg, const dr_core_cfg_t *core_cfg,
                const hal_t *hal);

/* Drain the CAN receive queue (at most DR_APP_MAX_RX_PER_POLL frames) and the fixation input
 * (at most DR_APP_MAX_FIX_PER_POLL): decode, count rejections by code, update the estimates and
 * the driver state machines, hand fixations to the core; watch the bus state (bus-off raises
 * DR_FAULT_BUS_OFF). Non-blocking. */
void dr_app_poll(dr_app_t *app, dr_us_t now_us);

/* Lockstep: 1 when a fresh estimate of every joint arrived since the last tick. */
int dr_app_tick_ready(const dr_app_t *app);

/* One control tick at now_us: dr_core_step with the latest estimates and the app's faults; the
 * driver state machines (arm frames, disarm frames, clear errors); the torques to the armed
 * drivers; the gaze request, the trial record and the map cell if any; status and the CAN
 * controller frames at their rates. */
void dr_app_tick(dr_app_t *app, dr_us_t now_us);

/* Save the core's map into hal storage (firmware/persist.h, two slots). 0, a DR_EPERSIST_*
 * code, or HAL_ENOSYS when the hal has no storage. */
int dr_app_save_map(dr_app_t *app);

/* Load the map from hal storage into the core. 0, a DR_EPERSIST_* code (the map is then left
 * as it was), or HAL_ENOSYS when the hal has no storage. */
int dr_app_load_map(dr_app_t *app);

/* Disarm every driver now (torque 0, idle) whatever the state machines think, and leave them
 * DISARMED. Returns the number of frames the port accepted. */
int dr_app_shutdown(dr_app_t *app, dr_us_t now_us);

/* Clear the core's and the drivers' latched faults (the drivers get clear-errors frames at the
 * next tick, and the core leaves SAFE). */
void dr_app_clear_faults(dr_app_t *app, dr_us_t now_us);

/* Operator clear: every latched fault, including those the recovery policy leaves latched
 * (joints: bit j for joint j's driver; the core's faults are always cleared). Counted, logged,
 * and the policy starts afresh. */
void dr_app_operator_clear(dr_app_t *app, uint8_t joints, dr_us_t now_us);

/* Change the core's mode (dr_mode_t; applied at the next REST). */
void dr_app_set_mode(dr_app_t *app, dr_mode_t mode);

/* The app's status record: dr_core_status plus the app's CAN and fixation counters. */
void dr_app_status(hal_arm_status_t *out, const dr_app_t *app);

#endif
