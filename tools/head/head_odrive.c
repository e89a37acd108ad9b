/* head_odrive.c: the two head axes over firmware/can's ODrive codec (head_odrive.h). */
#include "tools/head/head_odrive.h"

#include <math.h>
#include <string.h>

#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"

#define PI2 6.28318530717958648

/* Through frames.def's table (firmware/can/frames.h, dr_msg_pack): the firmware values of
 * Set_Input_Pos are Q15.16 of turns, turns/s and N m; the codec rounds and clamps (Input_Pos
 * to +-32767 turns, the feed-forwards to int16 x 0.001) and counts what it clamped. */
int dr_head_odrv_encode_set_input_pos(hal_can_frame_t *f, uint8_t node, double pos_turns,
                                      double vel_ff_turnsps, double torque_ff_nm)
{
    if (node > 63u || !isfinite(pos_turns) || !isfinite(vel_ff_turnsps) ||
        !isfinite(torque_ff_nm) || fabs(pos_turns) > DR_HEAD_ODRV_MAX_TURNS)
        return -1;
    int64_t fw[DR_MSG_MAX_SIGS] = {0};
    /* feed-forwards beyond +-1e6 are clamped here already (the codec clamps them further) */
    double v = vel_ff_turnsps > 1e6 ? 1e6 : (vel_ff_turnsps < -1e6 ? -1e6 : vel_ff_turnsps);
    double t = torque_ff_nm > 1e6 ? 1e6 : (torque_ff_nm < -1e6 ? -1e6 : torque_ff_nm);
    fw[DR_SIGI(ODRV_SET_INPUT_POS, Input_Pos)] = llround(pos_turns * 65536.0);
    fw[DR_SIGI(ODRV_SET_INPUT_POS, Vel_FF)] = llround(v * 65536.0);
    fw[DR_SIGI(ODRV_SET_INPUT_POS, Torque_FF)] = llround(t * 65536.0);
    memset(f, 0, sizeof *f);
    return dr_msg_pack(f, DR_MSG_ODRV_SET_INPUT_POS, node, fw);
}

int dr_head_odrv_decode_set_input_pos(double *pos_turns, double *vel_ff_turnsps,
                                      double *torque_ff_nm, uint8_t *node,
                                      const hal_can_frame_t *f)
{
    int64_t fw[DR_MSG_MAX_SIGS];
    if (f->id > 0x7FFu || dr_msg_unpack(fw, DR_MSG_ODRV_SET_INPUT_POS, f) != DR_CAN_OK)
        return -1;
    *pos_turns = (double)fw[DR_SIGI(ODRV_SET_INPUT_POS, Input_Pos)] / 65536.0;
    *vel_ff_turnsps = (double)fw[DR_SIGI(ODRV_SET_INPUT_POS, Vel_FF)] / 65536.0;
    *torque_ff_nm = (double)fw[DR_SIGI(ODRV_SET_INPUT_POS, Torque_FF)] / 65536.0;
    *node = DR_ODRV_NODE_OF(f->id);
    return 0;
}

void dr_head_odrv_cfg_default(dr_head_odrv_cfg_t *c)
{
    memset(c, 0, sizeof *c);
    c->node[0] = 2;
    c->node[1] = 3;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        c->gear[ax] = 1.0;
        c->dir[ax] = 1.0;
    }
    c->min_rad[0] = -1.2;
    c->max_rad[0] = 1.2;
    c->min_rad[1] = -1.4;
    c->max_rad[1] = -0.3;
    c->input_mode = DR_HEAD_ODRV_INPUT_MODE_POS_FILTER;
}

void dr_head_odrv_init(dr_head_odrv_t *o, const dr_head_odrv_cfg_t *cfg, hal_can_t *can)
{
    memset(o, 0, sizeof *o);
    o->cfg = *cfg;
    o->can = can;
}

int dr_head_odrv_filter(dr_head_odrv_t *o)
{
    hal_can_filter_t f[DR_N_HEAD_AXES];
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        f[ax].id = DR_ODRV_ID(o->cfg.node[ax], 0);
        f[ax].mask = 0x7E0u;
    }
    return hal_can_set_filters(o->can, f, DR_N_HEAD_AXES);
}

static int send(dr_head_odrv_t *o, const hal_can_frame_t *f)
{
    if (hal_can_send(o->can, f) == HAL_OK) {
        o->tx++;
        return 0;
    }
    o->tx_failed++;
    return 1;
}

int dr_head_odrv_arm(dr_head_odrv_t *o)
{
    int bad = 0;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        hal_can_frame_t f;
        uint8_t n = o->cfg.node[ax];
        dr_odrv_encode_clear_errors(&f, n);
        bad += send(o, &f);
        dr_odrv_encode_set_controller_mode(&f, n, DR_HEAD_ODRV_CONTROL_MODE_POSITION,
                                           o->cfg.input_mode);
        bad += send(o, &f);
        dr_odrv_encode_set_axis_state(&f, n, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
        bad += send(o, &f);
    }
    return bad;
}

int dr_head_odrv_disarm(dr_head_odrv_t *o)
{
    int bad = 0;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        hal_can_frame_t f;
        dr_odrv_encode_set_axis_state(&f, o->cfg.node[ax], DR_ODRV_AXIS_STATE_IDLE);
        bad += send(o, &f);
    }
    return bad;
}

int dr_head_odrv_command(dr_head_odrv_t *o, const double pos_rad[DR_N_HEAD_AXES])
{
    int bad = 0;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        const dr_head_odrv_cfg_t *c = &o->cfg;
        double q = pos_rad[ax];
        if (!isfinite(q)) {
            o->commands_clamped++;
            continue;
        }
        if (q < c->min_rad[ax] || q > c->max_rad[ax]) {
            o->commands_clamped++;
            q = q < c->min_rad[ax] ? c->min_rad[ax] : c->max_rad[ax];
        }
        double turns = (q - c->zero_rad[ax]) * c->gear[ax] * c->dir[ax] / PI2;
        hal_can_frame_t f;
        if (dr_head_odrv_encode_set_input_pos(&f, c->node[ax], turns, 0, 0) < 0) {
            o->commands_clamped++;
            continue;
        }
        bad += send(o, &f);
    }
    return bad;
}

static int axis_of(const dr_head_odrv_t *o, uint8_t node)
{
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
        if (o->cfg.node[ax] == node)
            return ax;
    return -1;
}

int dr_head_odrv_poll(dr_head_odrv_t *o)
{
    int got = 0;
    hal_can_frame_t f;
    while (hal_can_recv(o->can, &f) == 1) {
        got++;
        if (f.flags & (HAL_CAN_EFF | HAL_CAN_ERR))
            continue;
        uint8_t node = DR_ODRV_NODE_OF(f.id);
        int ax = axis_of(o, node);
        if (ax < 0)
            continue;
        uint8_t cmd = DR_ODRV_CMD_OF(f.id);
        uint8_t n2;
        if (cmd == DR_ODRV_HEARTBEAT) {
            dr_odrv_heartbeat_t hb;
            if (dr_odrv_decode_heartbeat(&hb, &n2, &f) != DR_CAN_OK) {
                o->rx_rejected++;
                continue;
            }
            o->rx++;
            o->heartbeats++;
            o->axis_state[ax] = hb.axis_state;
            o->axis_error[ax] = hb.axis_error;
        } else if (cmd == DR_ODRV_GET_ENCODER_ESTIMATES && !(f.flags & HAL_CAN_RTR)) {
            dr_odrv_estimates_t e;
            if (dr_odrv_decode_estimates(&e, &n2, &f) != DR_CAN_OK) {
                o->rx_rejected++;
                continue;
            }
            o->rx++;
            o->estimates++;
            const dr_head_odrv_cfg_t *c = &o->cfg;
            double k = c->dir[ax] / c->gear[ax];
            o->q_rad[ax] = c->zero_rad[ax] + k * (double)e.pos / 65536.0;
            o->qd_radps[ax] = k * (double)e.vel / 65536.0;
            o->have_est[ax] = 1;
        }
    }
    return got;
}

int dr_head_odrv_ready(const dr_head_odrv_t *o)
{
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
        if (!o->have_est[ax] || o->axis_state[ax] != DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL ||
            o->axis_error[ax] != 0)
            return 0;
    return 1;
}
