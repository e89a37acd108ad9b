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
 * heartbeat lost), DR_FAULT_DRIVER_ERROR (a driver reports an axis error), DR_FAULT_BUS_OFF.
 * The core then stays in SAFE (torque 0, drivers disarmed) until dr_app_clear_faults.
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
} dr_app_counters_t;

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
    dr_app_counters_t cnt;
} dr_app_t;

/* Defaults: nodes DR_NODE_SHOULDER/DR_NODE_ELBOW, ODrive profile, dr_axis_cfg_default,
 * status 50 Hz, controller heartbeat 1 Hz, CAN status 10 Hz, CAN fixations and gaze off,
 * direct drive (gear 1, offset 0). */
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

/* Change the core's mode (dr_mode_t; applied at the next REST). */
void dr_app_set_mode(dr_app_t *app, dr_mode_t mode);

/* The app's status record: dr_core_status plus the app's CAN and fixation counters. */
void dr_app_status(hal_arm_status_t *out, const dr_app_t *app);

#endif
