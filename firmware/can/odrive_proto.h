/* odrive_proto.h: the constants of ODrive's "CANSimple" protocol, as devreach uses it.
 * Shared by the firmware's driver profile (firmware/can/odrive.c) and the simulator's virtual
 * drivers (sim/). Standard 11-bit identifiers: id = node_id << 5 | cmd_id. Little-endian
 * payloads; float32 fields are IEEE 754 binary32 (converted to fixed point without floats by
 * firmware/can/f32.c). Positions are in turns, velocities in turns/s, torques in N m. */
#ifndef DR_ODRIVE_PROTO_H
#define DR_ODRIVE_PROTO_H

#define DR_ODRV_ID(node, cmd) ((uint32_t)(((uint32_t)(node) << 5) | (uint32_t)(cmd)))
#define DR_ODRV_NODE_OF(id) ((uint8_t)(((id) >> 5) & 0x3Fu))
#define DR_ODRV_CMD_OF(id) ((uint8_t)((id) & 0x1Fu))

/* Command ids (cmd_id, 5 bits) */
#define DR_ODRV_HEARTBEAT 0x01u             /* drv->host: u32 axis_error, u8 axis_state,
                                               u8 procedure_result, u8 traj_done; DLC 8 */
#define DR_ODRV_ESTOP 0x02u                 /* host->drv: DLC 0 */
#define DR_ODRV_SET_AXIS_STATE 0x07u        /* host->drv: u32 requested_state; DLC 4 */
#define DR_ODRV_GET_ENCODER_ESTIMATES 0x09u /* drv->host: f32 pos (turns), f32 vel (turns/s) */
#define DR_ODRV_SET_CONTROLLER_MODE 0x0Bu   /* host->drv: u32 control_mode, u32 input_mode */
#define DR_ODRV_SET_INPUT_TORQUE 0x0Eu      /* host->drv: f32 torque (N m); DLC 4 */
#define DR_ODRV_CLEAR_ERRORS 0x18u          /* host->drv: DLC 0 (or 1: u8 identify) */

/* Axis states */
#define DR_ODRV_AXIS_STATE_UNDEFINED 0u
#define DR_ODRV_AXIS_STATE_IDLE 1u
#define DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL 8u

/* Controller and input modes */
#define DR_ODRV_CONTROL_MODE_TORQUE 1u
#define DR_ODRV_INPUT_MODE_PASSTHROUGH 1u

/* Axis error bits devreach's virtual drivers raise (ODrive 0.6 ODriveError values) */
#define DR_ODRV_ERROR_NONE 0x00000000u
#define DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED 0x01000000u

/* devreach's node ids: one driver per joint, and devreach's own frames (firmware/can/frames.h)
 * in node ids the drivers do not use. */
#define DR_NODE_SHOULDER 0u
#define DR_NODE_ELBOW 1u
#define DR_NODE_CONTROLLER 0x10u /* controller heartbeat and status */
#define DR_NODE_HEAD 0x11u       /* fixation commands and gaze requests (no-LCM targets) */

#endif
