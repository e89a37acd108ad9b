/* odrive.h: the ODrive "CANSimple" driver profile (prefix dr_odrv_): typed encoders and
 * decoders of the ODrive frames devreach uses (layouts in firmware/can/frames.def, constants in
 * firmware/can/odrive_proto.h) and the profile table dr_odrv_profile for firmware/can/drv.h.
 *
 * Float32 fields are converted with integer-only code (firmware/can/f32.h): positions turns <->
 * rad and velocities turns/s <-> rad/s (x 2 pi), torques N m. Decoders return DR_CAN_OK or a
 * distinct DR_CAN_E* code (wrong kind, id, DLC, NaN, Inf, out of range, frames.h); encoders
 * return the number of clamped fields (>= 0). *node receives the sender's node id. */
#ifndef DR_ODRIVE_H
#define DR_ODRIVE_H

#include <stdint.h>

#include "firmware/can/drv.h"
#include "firmware/can/frames.h"
#include "firmware/can/odrive_proto.h"
#include "common/fixed.h"
#include "hal/can.h"

/* Largest axis state devreach accepts in a heartbeat (ODrive 0.6: 14). */
#define DR_ODRV_AXIS_STATE_MAX 14u

typedef struct {
    uint32_t axis_error;       /* ODriveError bits */
    uint8_t axis_state;        /* DR_ODRV_AXIS_STATE_* */
    uint8_t procedure_result;
    uint8_t traj_done;
} dr_odrv_heartbeat_t;

typedef struct {
    dr_rad_q16_t pos;          /* joint angle (rad) = Pos_Estimate (turns) x 2 pi */
    dr_radps_q16_t vel;        /* joint speed (rad/s) = Vel_Estimate (turns/s) x 2 pi */
} dr_odrv_estimates_t;

/* Heartbeat (driver -> host, 0x01). */
int dr_odrv_encode_heartbeat(hal_can_frame_t *f, uint8_t node, const dr_odrv_heartbeat_t *hb);
/* Decode a heartbeat. */
int dr_odrv_decode_heartbeat(dr_odrv_heartbeat_t *hb, uint8_t *node, const hal_can_frame_t *f);

/* Encoder estimates (driver -> host, 0x09): turns = rad / 2 pi. */
int dr_odrv_encode_estimates(hal_can_frame_t *f, uint8_t node, const dr_odrv_estimates_t *e);
/* Decode encoder estimates: rad = turns x 2 pi (|pos| <= 4 turns, |vel| <= 16 turns/s). */
int dr_odrv_decode_estimates(dr_odrv_estimates_t *e, uint8_t *node, const hal_can_frame_t *f);

/* Set_Axis_State (host -> driver, 0x07). */
int dr_odrv_encode_set_axis_state(hal_can_frame_t *f, uint8_t node, uint32_t state);
/* Decode Set_Axis_State. */
int dr_odrv_decode_set_axis_state(uint32_t *state, uint8_t *node, const hal_can_frame_t *f);

/* Set_Controller_Mode (host -> driver, 0x0B). */
int dr_odrv_encode_set_controller_mode(hal_can_frame_t *f, uint8_t node, uint32_t control_mode,
                                       uint32_t input_mode);
/* Decode Set_Controller_Mode. */
int dr_odrv_decode_set_controller_mode(uint32_t *control_mode, uint32_t *input_mode,
                                       uint8_t *node, const hal_can_frame_t *f);

/* Set_Input_Torque (host -> driver, 0x0E), clamped to +-50 N m. */
int dr_odrv_encode_set_input_torque(hal_can_frame_t *f, uint8_t node, dr_nm_q16_t torque);
/* Decode Set_Input_Torque. */
int dr_odrv_decode_set_input_torque(dr_nm_q16_t *torque, uint8_t *node,
                                    const hal_can_frame_t *f);

/* Clear_Errors (host -> driver, 0x18), DLC 1, identify 0. */
int dr_odrv_encode_clear_errors(hal_can_frame_t *f, uint8_t node);
/* Decode Clear_Errors (DLC 0 from older firmware is accepted too). */
int dr_odrv_decode_clear_errors(uint8_t *node, const hal_can_frame_t *f);

/* Estop (host -> driver, 0x02), DLC 0. */
int dr_odrv_encode_estop(hal_can_frame_t *f, uint8_t node);

/* The ODrive profile: arm = Set_Controller_Mode(TORQUE, PASSTHROUGH), Set_Input_Torque(0),
 * Set_Axis_State(CLOSED_LOOP_CONTROL); disarm = Set_Input_Torque(0), Set_Axis_State(IDLE);
 * clear = Clear_Errors; decode = heartbeat (closed_loop = state 8) and estimates; refresh (every
 * 200 ms while armed) = Set_Controller_Mode(TORQUE, PASSTHROUGH). */
extern const dr_drv_profile_t dr_odrv_profile;

#endif
