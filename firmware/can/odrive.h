/* odrive.h: the ODrive "CANSimple" driver profiles (prefix dr_odrv_): typed encoders and
 * decoders of the ODrive frames devreach uses (layouts in firmware/can/frames.def, constants and
 * enums in firmware/can/odrive_proto.h) and the profile tables for firmware/can/drv.h:
 * dr_odrv_profile (ODrive 0.6: Pro, S1, Micro) and dr_odrv05_profile (ODrive v3, firmware 0.5).
 *
 * Float32 fields are converted with integer-only code (firmware/can/f32.h): positions turns <->
 * rad and velocities turns/s <-> rad/s (x 2 pi), torques N m. Decoders return DR_CAN_OK or a
 * distinct DR_CAN_E* code (wrong kind, id, DLC, NaN, Inf, out of range, frames.h); encoders
 * return the number of clamped fields (>= 0). *node receives the sender's node id. Decoders
 * accept every DLC ODrive's firmware and tools send (frames.def: the bytes the signals cover up
 * to 8; Clear_Errors and Reboot also with 0). An axis state devreach does not know (above
 * DR_ODRV_AXIS_STATE_KNOWN_MAX) decodes: the caller counts it. */
#ifndef DR_ODRIVE_H
#define DR_ODRIVE_H

#include <stdint.h>

#include "firmware/can/drv.h"
#include "firmware/can/frames.h"
#include "firmware/can/odrive_proto.h"
#include "common/fixed.h"
#include "hal/can.h"

typedef struct {
    uint32_t axis_error;       /* ODriveError bits (0.6) or axis error bits (0.5) */
    uint8_t axis_state;        /* DR_ODRV_AXIS_STATE_* (any value: unknown ones are counted) */
    uint8_t procedure_result;  /* 0.6: DR_ODRV_PROCEDURE_*; 0.5: 0 */
    uint8_t traj_done;         /* 1 when a trajectory is done */
} dr_odrv_heartbeat_t;

typedef struct {
    uint32_t axis_error;       /* axis error bits of 0.5 */
    uint8_t axis_state;        /* DR_ODRV_AXIS_STATE_* */
    uint8_t motor_error, encoder_error, controller_error; /* 1: that error is set */
    uint8_t traj_done;         /* 1 when a trajectory is done */
} dr_odrv05_heartbeat_t;

typedef struct {
    dr_rad_q16_t pos;          /* motor angle (rad) = Pos_Estimate (turns) x 2 pi */
    dr_radps_q16_t vel;        /* motor speed (rad/s) = Vel_Estimate (turns/s) x 2 pi */
} dr_odrv_estimates_t;

typedef struct {
    uint8_t protocol;          /* Protocol_Version */
    uint8_t hw_major, hw_minor, hw_variant;
    uint8_t fw_major, fw_minor, fw_revision, fw_unreleased;
} dr_odrv_version_t;

/* Heartbeat of 0.6 (driver -> host, 0x01). */
int dr_odrv_encode_heartbeat(hal_can_frame_t *f, uint8_t node, const dr_odrv_heartbeat_t *hb);
/* Decode a 0.6 heartbeat. */
int dr_odrv_decode_heartbeat(dr_odrv_heartbeat_t *hb, uint8_t *node, const hal_can_frame_t *f);
/* Heartbeat of 0.5 (error flags at bits 40, 48, 56, trajectory done at bit 63). */
int dr_odrv05_encode_heartbeat(hal_can_frame_t *f, uint8_t node, const dr_odrv05_heartbeat_t *hb);
/* Decode a 0.5 heartbeat. */
int dr_odrv05_decode_heartbeat(dr_odrv05_heartbeat_t *hb, uint8_t *node,
                               const hal_can_frame_t *f);

/* Encoder estimates (driver -> host, 0x09): turns = rad / 2 pi. */
int dr_odrv_encode_estimates(hal_can_frame_t *f, uint8_t node, const dr_odrv_estimates_t *e);
/* Decode encoder estimates: rad = turns x 2 pi (|pos| <= 5000 turns, |vel| <= 5000 turns/s:
 * what Q15.16 rad holds; the joint-side range check is the app's, after gear and offset). */
int dr_odrv_decode_estimates(dr_odrv_estimates_t *e, uint8_t *node, const hal_can_frame_t *f);

/* Set_Axis_State (host -> driver, 0x07), DLC 8. */
int dr_odrv_encode_set_axis_state(hal_can_frame_t *f, uint8_t node, uint32_t state);
/* Decode Set_Axis_State (DLC 4..8). */
int dr_odrv_decode_set_axis_state(uint32_t *state, uint8_t *node, const hal_can_frame_t *f);

/* Set_Controller_Mode (host -> driver, 0x0B). */
int dr_odrv_encode_set_controller_mode(hal_can_frame_t *f, uint8_t node, uint32_t control_mode,
                                       uint32_t input_mode);
/* Decode Set_Controller_Mode. */
int dr_odrv_decode_set_controller_mode(uint32_t *control_mode, uint32_t *input_mode,
                                       uint8_t *node, const hal_can_frame_t *f);

/* Set_Input_Torque (host -> driver, 0x0E), DLC 8, clamped to +-50 N m. */
int dr_odrv_encode_set_input_torque(hal_can_frame_t *f, uint8_t node, dr_nm_q16_t torque);
/* Decode Set_Input_Torque (DLC 4..8). */
int dr_odrv_decode_set_input_torque(dr_nm_q16_t *torque, uint8_t *node,
                                    const hal_can_frame_t *f);

/* Clear_Errors (host -> driver, 0x18): 0.6 DLC 1 (identify 0), 0.5 DLC 0. */
int dr_odrv_encode_clear_errors(hal_can_frame_t *f, uint8_t node);
/* Clear_Errors of 0.5 (DLC 0). */
int dr_odrv05_encode_clear_errors(hal_can_frame_t *f, uint8_t node);
/* Decode Clear_Errors (DLC 0..8; identify ignored). */
int dr_odrv_decode_clear_errors(uint8_t *node, const hal_can_frame_t *f);

/* Estop (host -> driver, 0x02), DLC 0. */
int dr_odrv_encode_estop(hal_can_frame_t *f, uint8_t node);

/* Get_Version request (0.6, host -> driver): an RTR frame of id node << 5 | 0x00, DLC 8. */
int dr_odrv_encode_get_version_request(hal_can_frame_t *f, uint8_t node);
/* Decode a Get_Version answer (0.6, driver -> host). */
int dr_odrv_decode_version(dr_odrv_version_t *v, uint8_t *node, const hal_can_frame_t *f);
/* Encode a Get_Version answer (virtual drivers, tests). */
int dr_odrv_encode_version(hal_can_frame_t *f, uint8_t node, const dr_odrv_version_t *v);

/* Set_Absolute_Position (0.6, host -> driver, 0x19): the motor position estimate becomes pos
 * (rad; sent in turns). */
int dr_odrv_encode_set_absolute_position(hal_can_frame_t *f, uint8_t node, dr_rad_q16_t pos);
/* Decode Set_Absolute_Position. */
int dr_odrv_decode_set_absolute_position(dr_rad_q16_t *pos, uint8_t *node,
                                         const hal_can_frame_t *f);

/* Error bits the recovery policy (firmware/app) clears by itself; every other bit stays latched
 * until an operator clears it (docs/odrive.md says why, bit by bit). */
#define DR_ODRV_RECOVERABLE_ERRORS                                                                 \
    (DR_ODRV_ERROR_INITIALIZING | DR_ODRV_ERROR_TIMING_ERROR | DR_ODRV_ERROR_MISSING_ESTIMATE |    \
     DR_ODRV_ERROR_MISSING_INPUT | DR_ODRV_ERROR_DC_BUS_UNDER_VOLTAGE |                            \
     DR_ODRV_ERROR_CURRENT_LIMIT_VIOLATION | DR_ODRV_ERROR_VELOCITY_LIMIT_VIOLATION |              \
     DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED)
#define DR_ODRV05_RECOVERABLE_ERRORS                                                               \
    (DR_ODRV05_ERROR_INVALID_STATE | DR_ODRV05_ERROR_CONTROLLER_FAILED |                           \
     DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED)

/* The ODrive profiles: arm = Set_Controller_Mode(TORQUE, PASSTHROUGH), Set_Input_Torque(0),
 * Set_Axis_State(CLOSED_LOOP_CONTROL); disarm = Set_Input_Torque(0), Set_Axis_State(IDLE);
 * clear = Clear_Errors; decode = heartbeat of the version (closed_loop = state 8), estimates and
 * (0.6) Get_Version; refresh (every 200 ms while armed) = Set_Controller_Mode(TORQUE,
 * PASSTHROUGH); query_version (0.6) = the Get_Version RTR; set_position (0.6) =
 * Set_Absolute_Position. */
extern const dr_drv_profile_t dr_odrv_profile;
extern const dr_drv_profile_t dr_odrv05_profile;

/* The profile of ODrive protocol version ver (DR_ODRV_V05 or DR_ODRV_V06), or NULL. */
const dr_drv_profile_t *dr_odrv_profile_of(unsigned ver);

#endif
