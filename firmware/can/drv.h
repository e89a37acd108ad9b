/* drv.h: motor-driver management, independent of the driver's protocol.
 *
 * A driver profile (dr_drv_profile_t, an ops table) turns "arm", "disarm", "clear errors" and
 * "torque" into CAN frames and turns the driver's frames into profile-neutral events. ODrive
 * CANSimple is firmware/can/odrive.c (dr_odrv_profile); a CiA 402 or MIT-mode profile would be
 * another table beside it. The per-axis state machine (dr_axis_*) is what firmware/app uses:
 *
 *   DISARMED --want armed--> ARMING (arm frames, resent every retry_us)
 *   ARMING --heartbeat says closed loop--> ARMED --heartbeat says not--> ARMING
 *   ARMED: the refresh frames every refresh_us (ODrive: Set_Controller_Mode; its heartbeat
 *          does not report the control mode, so a lost mode command would otherwise leave
 *          an axis in closed loop in another mode, ignoring the torques, for ever)
 *   any --heartbeat lost (hb_timeout_us) or axis error--> FAULT (disarm frames once;
 *        DR_FAULT_DRIVER_HEARTBEAT / DR_FAULT_DRIVER_ERROR latched)
 *   FAULT --dr_axis_clear--> DISARMED (clear-errors frames)
 *   ARMING/ARMED --want disarmed--> DISARMED (disarm frames)
 */
#ifndef DR_DRV_H
#define DR_DRV_H

#include <stdint.h>

#include "common/fixed.h"
#include "hal/can.h"

/* Axis fault bits: the same values as firmware/core.h's DR_FAULT_DRIVER_* (the app checks), so
 * this module does not depend on the core. */
#define DR_AXIS_FAULT_HEARTBEAT 0x0002u /* == DR_FAULT_DRIVER_HEARTBEAT */
#define DR_AXIS_FAULT_ERROR 0x0008u     /* == DR_FAULT_DRIVER_ERROR */

typedef enum {
    DR_DRV_EV_HEARTBEAT = 1,
    DR_DRV_EV_ESTIMATE = 2,
    DR_DRV_EV_VERSION = 3     /* the driver answered a version query */
} dr_drv_ev_kind_t;

/* One decoded driver->host frame. */
typedef struct {
    uint8_t kind;             /* dr_drv_ev_kind_t */
    uint8_t node;             /* driver node id */
    uint8_t closed_loop;      /* heartbeat: the axis is enabled in torque control */
    uint8_t unknown_state;    /* heartbeat: a state the profile does not know (tolerated) */
    uint8_t state;            /* heartbeat: the driver's raw state */
    uint32_t error;           /* heartbeat: the driver's error bits (0: none) */
    dr_rad_q16_t pos;         /* estimate: motor angle (rad) */
    dr_radps_q16_t vel;       /* estimate: motor speed (rad/s) */
    uint8_t ver_major, ver_minor, ver_rev; /* version: the driver's firmware version */
} dr_drv_event_t;

/* Most frames one profile operation emits. */
#define DR_DRV_MAX_FRAMES 4u

typedef struct dr_drv_profile {
    const char *name;
    /* Frames that put axis `node` in torque control and enable it; returns their count. */
    unsigned (*arm)(hal_can_frame_t *out, unsigned max, uint8_t node);
    /* Frames that zero the torque and disable the axis; returns their count. */
    unsigned (*disarm)(hal_can_frame_t *out, unsigned max, uint8_t node);
    /* Frames that clear the axis' errors; returns their count. */
    unsigned (*clear_errors)(hal_can_frame_t *out, unsigned max, uint8_t node);
    /* One torque set point (N m); returns the number of clamped fields (>= 0). */
    int (*torque)(hal_can_frame_t *out, uint8_t node, dr_nm_q16_t torque);
    /* Decode a driver->host frame: 1 *ev filled, 0 not a frame of this profile, < 0 a
     * malformed frame of this profile (DR_CAN_E*: count it). */
    int (*decode)(dr_drv_event_t *ev, const hal_can_frame_t *f);
    /* Frames resent periodically to an armed axis to re-assert what its heartbeat cannot
     * confirm (may be NULL); returns their count. */
    unsigned (*refresh)(hal_can_frame_t *out, unsigned max, uint8_t node);
    /* Frames that ask the driver for its version (may be NULL: the protocol has none). */
    unsigned (*query_version)(hal_can_frame_t *out, unsigned max, uint8_t node);
    /* Frames that set the driver's motor position estimate to pos (rad), for homing (may be
     * NULL: the protocol cannot). */
    unsigned (*set_position)(hal_can_frame_t *out, unsigned max, uint8_t node, dr_rad_q16_t pos);
    uint32_t recoverable_errors; /* error bits the app may clear by itself (others latch) */
    uint8_t version;          /* protocol version (ODrive: DR_ODRV_V05 / DR_ODRV_V06) */
    uint8_t fw_major, fw_minor; /* the firmware version a version answer must report */
} dr_drv_profile_t;

typedef enum {
    DR_AXIS_DISARMED = 0,
    DR_AXIS_ARMING = 1,
    DR_AXIS_ARMED = 2,
    DR_AXIS_FAULT = 3
} dr_axis_state_t;

typedef struct {
    uint32_t hb_timeout_us;   /* heartbeat older than this: DR_FAULT_DRIVER_HEARTBEAT */
    uint32_t retry_us;        /* resend the arm frames this often while ARMING */
    uint32_t clear_grace_us;  /* after a clear, errors in heartbeats are ignored this long (a
                                 heartbeat sent before the driver took Clear_Errors still
                                 carries the old error) */
    uint32_t refresh_us;      /* resend the profile's refresh frames this often while ARMED
                                 (0: never) */
} dr_axis_cfg_t;

typedef struct {
    uint8_t node;
    uint8_t state;            /* dr_axis_state_t */
    uint8_t closed_loop;      /* last heartbeat said closed loop */
    uint8_t clear_pending;    /* dr_axis_clear called: send clear-errors at the next step */
    uint16_t faults;          /* DR_AXIS_FAULT_* latched */
    uint32_t axis_error;      /* last non-zero error reported */
    dr_us_t last_hb_us;       /* last heartbeat (or init/clear time before the first) */
    dr_us_t last_cmd_us;      /* last arm (or refresh) frames sent */
    uint32_t heartbeats;      /* heartbeats received */
    uint32_t hb_lost;         /* heartbeat-loss faults */
    uint32_t error_faults;    /* driver-error faults */
    uint32_t unknown_states;  /* heartbeats with an axis state the profile does not know */
    uint32_t errors_seen;     /* OR of every error the driver reported since the last clear */
    dr_us_t clear_us;         /* last dr_axis_clear */
    uint8_t cleared;          /* dr_axis_clear has been called (clear_us valid) */
} dr_axis_t;

/* Defaults: heartbeat timeout 500 ms (ODrive sends every 100 ms: 4 lost in a row trip it),
 * arm retry 200 ms, refresh 200 ms, clear grace 150 ms (1.5 heartbeat periods). */
void dr_axis_cfg_default(dr_axis_cfg_t *cfg);

/* Start axis `node` DISARMED at now_us (the heartbeat timeout counts from here). */
void dr_axis_init(dr_axis_t *ax, uint8_t node, dr_us_t now_us);

/* Take one event of this axis: heartbeats refresh the watchdog (an unknown state is counted);
 * an error latches DR_FAULT_DRIVER_ERROR, except within cfg->clear_grace_us of a clear. */
void dr_axis_on_event(dr_axis_t *ax, const dr_axis_cfg_t *cfg, const dr_drv_event_t *ev,
                      dr_us_t now_us);

/* Advance the state machine (see the diagram) and write the frames to send into out[0..max).
 * Returns how many were written. */
unsigned dr_axis_step(hal_can_frame_t *out, unsigned max, const dr_axis_cfg_t *cfg,
                      const dr_drv_profile_t *prof, dr_axis_t *ax, int want_armed,
                      dr_us_t now_us);

/* Clear the axis' latched faults; the next step sends clear-errors and restarts the watchdog. */
void dr_axis_clear(dr_axis_t *ax, dr_us_t now_us);

#endif
