/* head_odrive.h: devreach-head's pan-tilt motors, two ODrive axes in position control on one
 * CAN bus (default nodes 2 and 3; the arm's are 0 and 1), prefix dr_head_odrv_.
 *
 * Every frame goes through firmware/can's ODrive codec (read-only here): the typed encoders of
 * Clear_Errors, Set_Controller_Mode and Set_Axis_State and the decoders of heartbeats and
 * Get_Encoder_Estimates (firmware/can/odrive.h), and Set_Input_Pos through the codec's table
 * (firmware/can/frames.def, dr_msg_pack / dr_msg_unpack; it has no typed function for it).
 * ODrive CANSimple Set_Input_Pos, cmd 0x00C: f32 Input_Pos (turns) at bit 0, i16 Vel_FF
 * (0.001 turns/s) at bit 32, i16 Torque_FF (0.001 N m) at bit 48, little-endian, DLC 8.
 *
 * Joint angle = zero_rad + dir x 2 pi x motor turns / gear (gear: motor turns per joint turn,
 * = 2 pi x turns per radian). The estimates decoder holds |pos| up to 5000 motor turns
 * (Q15.16 rad); commands in Q15.16 turns (1.5e-5 turn steps). Host code (doubles), not
 * firmware. */
#ifndef DR_HEAD_ODRIVE_H
#define DR_HEAD_ODRIVE_H

#include <stdint.h>

#include "common/dims.h"
#include "hal/can.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DR_HEAD_ODRV_SET_INPUT_POS 0x0Cu
#define DR_HEAD_ODRV_CONTROL_MODE_POSITION 3u
#define DR_HEAD_ODRV_INPUT_MODE_PASSTHROUGH 1u
#define DR_HEAD_ODRV_INPUT_MODE_POS_FILTER 3u
#define DR_HEAD_ODRV_MAX_TURNS 32767.0 /* |Input_Pos| the codec sends (frames.def's range) */

/* Set_Input_Pos for node through the codec's table: Input_Pos = pos_turns, Vel_FF and Torque_FF
 * in 0.001 units, clamped to int16. Returns the number of clamped fields (>= 0), -1 if a value
 * is not finite, |pos_turns| > DR_HEAD_ODRV_MAX_TURNS or node is over 63 (f untouched). */
int dr_head_odrv_encode_set_input_pos(hal_can_frame_t *f, uint8_t node, double pos_turns,
                                      double vel_ff_turnsps, double torque_ff_nm);

/* Decode Set_Input_Pos through the codec's table (for tests): 0, or -1 (wrong id, kind, DLC,
 * NaN, infinity). */
int dr_head_odrv_decode_set_input_pos(double *pos_turns, double *vel_ff_turnsps,
                                      double *torque_ff_nm, uint8_t *node,
                                      const hal_can_frame_t *f);

typedef struct {
    uint8_t node[DR_N_HEAD_AXES];      /* pan, tilt (default 2, 3) */
    double gear[DR_N_HEAD_AXES];       /* motor turns per joint turn (default 1) */
    double dir[DR_N_HEAD_AXES];        /* +1 or -1 */
    double zero_rad[DR_N_HEAD_AXES];   /* joint angle at motor position 0 */
    double min_rad[DR_N_HEAD_AXES];    /* commands are clamped to the head's ranges */
    double max_rad[DR_N_HEAD_AXES];
    uint32_t input_mode;               /* DR_HEAD_ODRV_INPUT_MODE_POS_FILTER (default) or
                                          _PASSTHROUGH (Set_Controller_Mode when arming) */
} dr_head_odrv_cfg_t;

typedef struct {
    dr_head_odrv_cfg_t cfg;
    hal_can_t *can;
    double q_rad[DR_N_HEAD_AXES];      /* last estimates, joint frame */
    double qd_radps[DR_N_HEAD_AXES];
    int have_est[DR_N_HEAD_AXES];
    uint8_t axis_state[DR_N_HEAD_AXES];
    uint32_t axis_error[DR_N_HEAD_AXES];
    unsigned long rx, rx_rejected, tx, tx_failed, commands_clamped, heartbeats, estimates;
} dr_head_odrv_t;

/* Defaults: nodes 2, 3, gear 1, dir +1, zero 0, ranges of the default plant's head, input mode
 * POS_FILTER. */
void dr_head_odrv_cfg_default(dr_head_odrv_cfg_t *c);

/* Bind to a bus. */
void dr_head_odrv_init(dr_head_odrv_t *o, const dr_head_odrv_cfg_t *cfg, hal_can_t *can);

/* Accept only the two nodes' frames on the port (acceptance filters id node << 5, mask 0x7E0):
 * the arm's 1 kHz estimates on the same bus then never crowd a socket that is read once a
 * camera frame. Returns hal_can_set_filters' result. */
int dr_head_odrv_filter(dr_head_odrv_t *o);

/* Arm both axes: Clear_Errors, Set_Controller_Mode(POSITION_CONTROL, cfg.input_mode),
 * Set_Axis_State(CLOSED_LOOP_CONTROL). Returns the number of frames the bus refused. */
int dr_head_odrv_arm(dr_head_odrv_t *o);

/* Disarm: Set_Axis_State(IDLE) on both. Returns the frames refused. */
int dr_head_odrv_disarm(dr_head_odrv_t *o);

/* Command joint positions (rad), clamped to [min_rad, max_rad]. Returns the frames refused. */
int dr_head_odrv_command(dr_head_odrv_t *o, const double pos_rad[DR_N_HEAD_AXES]);

/* Read every waiting frame: heartbeats and estimates of the two nodes update the state, bad
 * ones (codec errors) are counted in rx_rejected, other nodes' frames are ignored. Returns
 * the frames read. */
int dr_head_odrv_poll(dr_head_odrv_t *o);

/* Both axes have reported estimates and are in CLOSED_LOOP_CONTROL without errors. */
int dr_head_odrv_ready(const dr_head_odrv_t *o);

#ifdef __cplusplus
}
#endif

#endif
