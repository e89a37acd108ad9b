/* odrive_proto.h: the constants of ODrive's "CANSimple" protocol, as ODrive publishes it
 * (0.6: docs.odriverobotics.com CAN Protocol page and odrive-cansimple-0.6 DBC; 0.5: the ODrive v3
 * firmware's can_simple.cpp and its odrive-cansimple.dbc; see docs/odrive.md).
 * Shared by the firmware's driver profiles (firmware/can/odrive.c), the frame description
 * (firmware/can/frames.def: the value tables below become the DBC's VAL_ lines) and the
 * simulator's virtual drivers (sim/). Standard 11-bit identifiers: id = node_id << 5 | cmd_id.
 * Little-endian payloads; float32 fields are IEEE 754 binary32 (converted to fixed point without
 * floats by firmware/can/f32.c). Positions are in turns, velocities in turns/s, torques in N m. */
#ifndef DR_ODRIVE_PROTO_H
#define DR_ODRIVE_PROTO_H

#define DR_ODRV_ID(node, cmd) ((uint32_t)(((uint32_t)(node) << 5) | (uint32_t)(cmd)))
#define DR_ODRV_NODE_OF(id) ((uint8_t)(((id) >> 5) & 0x3Fu))
#define DR_ODRV_CMD_OF(id) ((uint8_t)((id) & 0x1Fu))

/* Protocol versions of the driver profiles (devreach-fw --odrive 0.5|0.6). */
#define DR_ODRV_V05 5u /* ODrive v3.x boards, firmware 0.5.x */
#define DR_ODRV_V06 6u /* ODrive Pro / S1 / Micro, firmware 0.6.x */

/* Command ids (cmd_id, 5 bits). Both versions unless marked. */
#define DR_ODRV_GET_VERSION 0x00u           /* 0.6 drv->host (RTR request): 8 x u8 */
#define DR_ODRV_HEARTBEAT 0x01u             /* drv->host, DLC 8; layout differs 0.5 / 0.6 */
#define DR_ODRV_ESTOP 0x02u                 /* host->drv: DLC 0 */
#define DR_ODRV_GET_ERROR 0x03u             /* 0.6: u32 active_errors, u32 disarm_reason */
#define DR_ODRV05_GET_MOTOR_ERROR 0x03u     /* 0.5: u32 motor error (RTR request) */
#define DR_ODRV_RXSDO 0x04u                 /* 0.6 host->drv */
#define DR_ODRV05_GET_ENCODER_ERROR 0x04u   /* 0.5 */
#define DR_ODRV_TXSDO 0x05u                 /* 0.6 drv->host */
#define DR_ODRV05_GET_SENSORLESS_ERROR 0x05u /* 0.5 */
#define DR_ODRV_ADDRESS 0x06u               /* 0.6 */
#define DR_ODRV05_SET_AXIS_NODE_ID 0x06u    /* 0.5 */
#define DR_ODRV_SET_AXIS_STATE 0x07u        /* host->drv: u32 requested_state; DLC 8 */
#define DR_ODRV_GET_ENCODER_ESTIMATES 0x09u /* drv->host: f32 pos (turns), f32 vel (turns/s) */
#define DR_ODRV05_GET_ENCODER_COUNT 0x0Au   /* 0.5 */
#define DR_ODRV_SET_CONTROLLER_MODE 0x0Bu   /* host->drv: u32 control_mode, u32 input_mode */
#define DR_ODRV_SET_INPUT_POS 0x0Cu
#define DR_ODRV_SET_INPUT_VEL 0x0Du
#define DR_ODRV_SET_INPUT_TORQUE 0x0Eu      /* host->drv: f32 torque (N m); DLC 8 */
#define DR_ODRV_SET_LIMITS 0x0Fu
#define DR_ODRV05_START_ANTICOGGING 0x10u   /* 0.5 */
#define DR_ODRV_SET_TRAJ_VEL_LIMIT 0x11u
#define DR_ODRV_SET_TRAJ_ACCEL_LIMITS 0x12u
#define DR_ODRV_SET_TRAJ_INERTIA 0x13u
#define DR_ODRV_GET_IQ 0x14u
#define DR_ODRV_GET_TEMPERATURE 0x15u       /* 0.6 */
#define DR_ODRV05_GET_SENSORLESS_ESTIMATES 0x15u /* 0.5 */
#define DR_ODRV_REBOOT 0x16u                /* 0.6: DLC 1 (u8 action); 0.5: DLC 0 */
#define DR_ODRV_GET_BUS_VOLTAGE_CURRENT 0x17u
#define DR_ODRV_CLEAR_ERRORS 0x18u          /* 0.6: DLC 1 (u8 identify); 0.5: DLC 0 */
#define DR_ODRV_SET_ABSOLUTE_POSITION 0x19u /* 0.6: f32 position (turns) */
#define DR_ODRV05_SET_LINEAR_COUNT 0x19u    /* 0.5: i32 counts */
#define DR_ODRV_SET_POS_GAIN 0x1Au
#define DR_ODRV_SET_VEL_GAINS 0x1Bu
#define DR_ODRV_GET_TORQUES 0x1Cu           /* 0.6 */
#define DR_ODRV05_GET_ADC_VOLTAGE 0x1Cu     /* 0.5 */
#define DR_ODRV_GET_POWERS 0x1Du            /* 0.6 */
#define DR_ODRV05_GET_CONTROLLER_ERROR 0x1Du /* 0.5 */
#define DR_ODRV_ENTER_DFU_MODE 0x1Fu        /* 0.6 */

/* ---- enums as X-macro lists X(value, NAME): the C constants and the DBC value tables ---- */

/* AxisState (0.6; 0.5 has 0..13 of the same values). 15 and 16 are newer than the 0.6.10
 * DBC; the decoder tolerates (and counts) any value it does not know. */
#define DR_ODRV_AXIS_STATES(X)                                                                     \
    X(0, UNDEFINED) X(1, IDLE) X(2, STARTUP_SEQUENCE) X(3, FULL_CALIBRATION_SEQUENCE)              \
    X(4, MOTOR_CALIBRATION) X(5, SENSORLESS_CONTROL) X(6, ENCODER_INDEX_SEARCH)                    \
    X(7, ENCODER_OFFSET_CALIBRATION) X(8, CLOSED_LOOP_CONTROL) X(9, LOCKIN_SPIN)                   \
    X(10, ENCODER_DIR_FIND) X(11, HOMING) X(12, ENCODER_HALL_POLARITY_CALIBRATION)                 \
    X(13, ENCODER_HALL_PHASE_CALIBRATION) X(14, ANTICOGGING_CALIBRATION)                           \
    X(15, HARMONIC_CALIBRATION) X(16, HARMONIC_CALIBRATION_COMMUTATION)
#define DR_ODRV_AXIS_STATE_KNOWN_MAX 16u

/* ControlMode */
#define DR_ODRV_CONTROL_MODES(X)                                                                   \
    X(0, VOLTAGE_CONTROL) X(1, TORQUE_CONTROL) X(2, VELOCITY_CONTROL) X(3, POSITION_CONTROL)

/* InputMode */
#define DR_ODRV_INPUT_MODES(X)                                                                     \
    X(0, INACTIVE) X(1, PASSTHROUGH) X(2, VEL_RAMP) X(3, POS_FILTER) X(4, MIX_CHANNELS)            \
    X(5, TRAP_TRAJ) X(6, TORQUE_RAMP) X(7, MIRROR) X(8, TUNING)

/* ProcedureResult (0.6) */
#define DR_ODRV_PROCEDURE_RESULTS(X)                                                               \
    X(0, SUCCESS) X(1, BUSY) X(2, CANCELLED) X(3, DISARMED) X(4, NO_RESPONSE)                      \
    X(5, POLE_PAIR_CPR_MISMATCH) X(6, PHASE_RESISTANCE_OUT_OF_RANGE)                               \
    X(7, PHASE_INDUCTANCE_OUT_OF_RANGE) X(8, UNBALANCED_PHASES) X(9, INVALID_MOTOR_TYPE)           \
    X(10, ILLEGAL_HALL_STATE) X(11, TIMEOUT) X(12, HOMING_WITHOUT_ENDSTOP) X(13, INVALID_STATE)    \
    X(14, NOT_CALIBRATED) X(15, NOT_CONVERGING)

/* ODriveError bits (0.6: heartbeat Axis_Error, Get_Error Active_Errors / Disarm_Reason) */
#define DR_ODRV_ERRORS(X)                                                                          \
    X(0x00000000, NONE) X(0x00000001, INITIALIZING) X(0x00000002, SYSTEM_LEVEL)                    \
    X(0x00000004, TIMING_ERROR) X(0x00000008, MISSING_ESTIMATE) X(0x00000010, BAD_CONFIG)          \
    X(0x00000020, DRV_FAULT) X(0x00000040, MISSING_INPUT) X(0x00000100, DC_BUS_OVER_VOLTAGE)       \
    X(0x00000200, DC_BUS_UNDER_VOLTAGE) X(0x00000400, DC_BUS_OVER_CURRENT)                         \
    X(0x00000800, DC_BUS_OVER_REGEN_CURRENT) X(0x00001000, CURRENT_LIMIT_VIOLATION)                \
    X(0x00002000, MOTOR_OVER_TEMP) X(0x00004000, INVERTER_OVER_TEMP)                               \
    X(0x00008000, VELOCITY_LIMIT_VIOLATION) X(0x00010000, POSITION_LIMIT_VIOLATION)                \
    X(0x01000000, WATCHDOG_TIMER_EXPIRED) X(0x02000000, ESTOP_REQUESTED)                           \
    X(0x04000000, SPINOUT_DETECTED) X(0x08000000, BRAKE_RESISTOR_DISARMED)                         \
    X(0x10000000, THERMISTOR_DISCONNECTED) X(0x40000000, CALIBRATION_ERROR)

/* Axis error bits of 0.5 (heartbeat Axis_Error of ODrive v3) */
#define DR_ODRV05_AXIS_ERRORS(X)                                                                   \
    X(0x00000000, NONE) X(0x00000001, INVALID_STATE) X(0x00000040, MOTOR_FAILED)                   \
    X(0x00000080, SENSORLESS_ESTIMATOR_FAILED) X(0x00000100, ENCODER_FAILED)                       \
    X(0x00000200, CONTROLLER_FAILED) X(0x00000800, WATCHDOG_TIMER_EXPIRED)                         \
    X(0x00001000, MIN_ENDSTOP_PRESSED) X(0x00002000, MAX_ENDSTOP_PRESSED)                          \
    X(0x00004000, ESTOP_REQUESTED) X(0x00020000, HOMING_WITHOUT_ENDSTOP) X(0x00040000, OVER_TEMP)  \
    X(0x00080000, UNKNOWN_POSITION)

/* Reboot actions (0.6) */
#define DR_ODRV_REBOOT_ACTIONS(X)                                                                  \
    X(0, REBOOT) X(1, SAVE_CONFIGURATION) X(2, ERASE_CONFIGURATION) X(3, ENTER_DFU_MODE)

/* SDO opcodes (0.6) */
#define DR_ODRV_SDO_OPCODES(X) X(0, READ) X(1, WRITE)

/* The constants: DR_ODRV_AXIS_STATE_IDLE, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED, ... */
#define DR_ODRV_X_AXIS_STATE(v, n) DR_ODRV_AXIS_STATE_##n = (v),
#define DR_ODRV_X_CONTROL_MODE(v, n) DR_ODRV_CONTROL_MODE_##n = (v),
#define DR_ODRV_X_INPUT_MODE(v, n) DR_ODRV_INPUT_MODE_##n = (v),
#define DR_ODRV_X_PROC(v, n) DR_ODRV_PROCEDURE_##n = (v),
enum { DR_ODRV_AXIS_STATES(DR_ODRV_X_AXIS_STATE) };
enum { DR_ODRV_CONTROL_MODES(DR_ODRV_X_CONTROL_MODE) };
enum { DR_ODRV_INPUT_MODES(DR_ODRV_X_INPUT_MODE) };
enum { DR_ODRV_PROCEDURE_RESULTS(DR_ODRV_X_PROC) };

/* Short names kept from devreach's first profile. */
#define DR_ODRV_CONTROL_MODE_TORQUE DR_ODRV_CONTROL_MODE_TORQUE_CONTROL

/* Error bits devreach acts on (ODrive's values). */
#define DR_ODRV_ERROR_NONE 0x00000000u
#define DR_ODRV_ERROR_INITIALIZING 0x00000001u
#define DR_ODRV_ERROR_TIMING_ERROR 0x00000004u
#define DR_ODRV_ERROR_MISSING_ESTIMATE 0x00000008u
#define DR_ODRV_ERROR_BAD_CONFIG 0x00000010u
#define DR_ODRV_ERROR_DRV_FAULT 0x00000020u
#define DR_ODRV_ERROR_MISSING_INPUT 0x00000040u
#define DR_ODRV_ERROR_DC_BUS_OVER_VOLTAGE 0x00000100u
#define DR_ODRV_ERROR_DC_BUS_UNDER_VOLTAGE 0x00000200u
#define DR_ODRV_ERROR_DC_BUS_OVER_CURRENT 0x00000400u
#define DR_ODRV_ERROR_DC_BUS_OVER_REGEN_CURRENT 0x00000800u
#define DR_ODRV_ERROR_CURRENT_LIMIT_VIOLATION 0x00001000u
#define DR_ODRV_ERROR_MOTOR_OVER_TEMP 0x00002000u
#define DR_ODRV_ERROR_INVERTER_OVER_TEMP 0x00004000u
#define DR_ODRV_ERROR_VELOCITY_LIMIT_VIOLATION 0x00008000u
#define DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED 0x01000000u
#define DR_ODRV_ERROR_ESTOP_REQUESTED 0x02000000u
#define DR_ODRV_ERROR_SPINOUT_DETECTED 0x04000000u
#define DR_ODRV05_ERROR_INVALID_STATE 0x00000001u
#define DR_ODRV05_ERROR_MOTOR_FAILED 0x00000040u
#define DR_ODRV05_ERROR_ENCODER_FAILED 0x00000100u
#define DR_ODRV05_ERROR_CONTROLLER_FAILED 0x00000200u
#define DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED 0x00000800u
#define DR_ODRV05_ERROR_ESTOP_REQUESTED 0x00004000u
#define DR_ODRV05_ERROR_OVER_TEMP 0x00040000u

/* devreach's node ids: one driver per joint, and devreach's own frames (firmware/can/frames.h)
 * in the slots of node ids 16 and 17, reserved for devreach: give no ODrive those two ids
 * (docs/odrive.md). */
#define DR_NODE_SHOULDER 0u
#define DR_NODE_ELBOW 1u
#define DR_NODE_CONTROLLER 0x10u /* controller heartbeat and status, operator clear */
#define DR_NODE_HEAD 0x11u       /* fixation commands and gaze requests (no-LCM targets) */

#endif
