/* head_odrive.c: Set_Input_Pos and the two head axes over firmware/can's ODrive codec. */
#include "tools/head/head_odrive.h"

#include <math.h>
#include <string.h>

#include "firmware/can/odrive.h"

#define PI2 6.28318530717958648

static void put_u16(uint8_t *d, uint16_t v)
{
    d[0] = (uint8_t)(v & 0xFFu);
    d[1] = (uint8_t)(v >> 8);
}

static int16_t clamp_i16(double v, int *clamped)
{
    double r = floor(v + 0.5);
    if (r > 32767.0) {
        (*clamped)++;
        return 32767;
    }
    if (r < -32768.0) {
        (*clamped)++;
        return -32768;
    }
    return (int16_t)r;
}

int dr_head_odrv_encode_set_input_pos(hal_can_frame_t *f, uint8_t node, double pos_turns,
                                      double vel_ff_turnsps, double torque_ff_nm)
{
    if (node > 63u || !isfinite(pos_turns) || !isfinite(vel_ff_turnsps) ||
        !isfinite(torque_ff_nm))
        return -1;
    int clamped = 0;
    float p = (float)pos_turns;
    if (!isfinite(p))
        return -1;
    memset(f, 0, sizeof *f);
    f->id = DR_ODRV_ID(node, DR_HEAD_ODRV_SET_INPUT_POS);
    f->dlc = 8;
    uint32_t bits;
    memcpy(&bits, &p, 4);
    for (int i = 0; i < 4; i++)
        f->data[i] = (uint8_t)(bits >> (8 * i));
    put_u16(f->data + 4, (uint16_t)clamp_i16(vel_ff_turnsps * 1000.0, &clamped));
    put_u16(f->data + 6, (uint16_t)clamp_i16(torque_ff_nm * 1000.0, &clamped));
    return clamped;
}

int dr_head_odrv_decode_set_input_pos(double *pos_turns, double *vel_ff_turnsps,
                                      double *torque_ff_nm, uint8_t *node,
                                      const hal_can_frame_t *f)
{
    if (f->flags != 0 || f->dlc != 8 || f->id > 0x7FFu ||
        DR_ODRV_CMD_OF(f->id) != DR_HEAD_ODRV_SET_INPUT_POS)
        return -1;
    uint32_t bits = 0;
    for (int i = 0; i < 4; i++)
        bits |= (uint32_t)f->data[i] << (8 * i);
    float p;
    memcpy(&p, &bits, 4);
    if (!isfinite(p))
        return -1;
    *pos_turns = p;
    *vel_ff_turnsps = (int16_t)(f->data[4] | (f->data[5] << 8)) / 1000.0;
    *torque_ff_nm = (int16_t)(f->data[6] | (f->data[7] << 8)) / 1000.0;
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
}

void dr_head_odrv_init(dr_head_odrv_t *o, const dr_head_odrv_cfg_t *cfg, hal_can_t *can)
{
    memset(o, 0, sizeof *o);
    o->cfg = *cfg;
    o->can = can;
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
                                           DR_HEAD_ODRV_INPUT_MODE_POS_FILTER);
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
