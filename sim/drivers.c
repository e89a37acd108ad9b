/* drivers.c: virtual ODrive CANSimple nodes. */
#include "sim/drivers.h"

#include <math.h>
#include <string.h>

#define TWO_PI 6.28318530717958648

static uint32_t rd_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void wr_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* IEEE binary32, little-endian, as the ODrive writes it (memcpy of a float). */
static float rd_f32(const uint8_t *p)
{
    uint32_t u = rd_u32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static void wr_f32(uint8_t *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    wr_u32(p, u);
}

/* a is at or after b on the wrapping microsecond clock */
static int due(dr_us_t now, dr_us_t t)
{
    return (int32_t)(now - t) >= 0;
}

void sim_drv_cfg_from_plant(sim_drv_cfg_t *cfg, const sim_plant_t *p, int j)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->version = DR_ODRV_V06; /* the plant file does not say: ODrive 0.6 */
    cfg->reboot_us = SIM_DRV_REBOOT_US;
    cfg->node = (uint8_t)p->node_id[j];
    cfg->torque_limit_nm = p->torque_limit_nm[j];
    cfg->enc_period_us = (uint32_t)lround(1e6 / p->encoder_rate_hz);
    cfg->hb_period_us = (uint32_t)lround(1e6 / p->heartbeat_rate_hz);
    cfg->watchdog_us = (uint32_t)lround(p->watchdog_ms * 1000.0);
    cfg->encoder_cpr = p->encoder_cpr;
    if (cfg->enc_period_us == 0)
        cfg->enc_period_us = 1;
    if (cfg->hb_period_us == 0)
        cfg->hb_period_us = 1;
}

/* ODrive's bit for err in this driver's protocol version. */
static uint32_t err_bit(const sim_drv_t *d, int estop)
{
    if (d->cfg.version == DR_ODRV_V05)
        return estop ? DR_ODRV05_ERROR_ESTOP_REQUESTED : DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED;
    return estop ? SIM_DRV_ERROR_ESTOP_REQUESTED : DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED;
}

void sim_drv_init(sim_drv_t *d, const sim_drv_cfg_t *cfg, dr_us_t now_us)
{
    memset(d, 0, sizeof *d);
    d->cfg = *cfg;
    if (d->cfg.version != DR_ODRV_V05)
        d->cfg.version = DR_ODRV_V06;
    if (d->cfg.reboot_us == 0)
        d->cfg.reboot_us = SIM_DRV_REBOOT_US;
    d->axis_state = DR_ODRV_AXIS_STATE_IDLE;
    d->next_enc_us = now_us;
    d->next_hb_us = now_us;
    d->last_cmd_us = now_us;
}

static void go_idle(sim_drv_t *d)
{
    d->axis_state = DR_ODRV_AXIS_STATE_IDLE;
    d->torque_cmd_nm = 0;
}

void sim_drv_reboot(sim_drv_t *d, dr_us_t now_us)
{
    d->stats.reboots++;
    d->rebooting = 1;
    d->silent_until_us = now_us + d->cfg.reboot_us;
    d->axis_state = DR_ODRV_AXIS_STATE_IDLE;
    d->axis_error = 0;
    d->torque_cmd_nm = 0;
    d->control_mode = d->input_mode = 0;
    d->pos_offset_turns = 0;
    d->enc_requested = d->ver_requested = 0;
}

void sim_drv_handle(sim_drv_t *d, const hal_can_frame_t *f, dr_us_t now_us)
{
    uint8_t cmd = DR_ODRV_CMD_OF(f->id);
    d->stats.rx++;
    if (d->rebooting && (int32_t)(now_us - d->silent_until_us) < 0)
        return; /* booting: deaf */
    if (f->flags & (HAL_CAN_EFF | HAL_CAN_ERR)) {
        d->stats.rejected++;
        return;
    }
    if (cmd != DR_ODRV_HEARTBEAT && cmd != DR_ODRV_GET_ENCODER_ESTIMATES)
        d->last_cmd_us = now_us; /* ODrive: every message to the axis feeds its watchdog */
    if (f->flags & HAL_CAN_RTR) {
        if (cmd == DR_ODRV_GET_ENCODER_ESTIMATES)
            d->enc_requested = 1;
        else if (cmd == DR_ODRV_GET_VERSION && d->cfg.version == DR_ODRV_V06)
            d->ver_requested = 1;
        else
            d->stats.unknown++;
        return;
    }
    switch (cmd) {
    case DR_ODRV_REBOOT:
        if (d->cfg.version == DR_ODRV_V05 || f->dlc == 0 || f->data[0] == 0)
            sim_drv_reboot(d, now_us);
        /* 1 save / 2 erase the configuration, 3 DFU: nothing to do here */
        return;
    case DR_ODRV_SET_ABSOLUTE_POSITION: /* 0.5: Set_Linear_Count (counts): not modelled */
        if (d->cfg.version != DR_ODRV_V06 || f->dlc < 4) {
            d->stats.unknown++;
            return;
        }
        {
            float p = rd_f32(f->data);
            if (!isfinite(p)) {
                d->stats.rejected++;
                return;
            }
            d->pos_offset_turns = (double)p - d->last_turns;
        }
        return;
    case DR_ODRV_SET_AXIS_STATE: {
        if (f->dlc < 4) {
            d->stats.rejected++;
            return;
        }
        uint32_t s = rd_u32(f->data);
        if (s == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL) {
            if (d->axis_error) {
                d->stats.refused++;
                return;
            }
            if (d->axis_state != s) {
                d->axis_state = s;
                d->torque_cmd_nm = 0;
                d->last_cmd_us = now_us;
            }
        } else if (s == DR_ODRV_AXIS_STATE_IDLE) {
            go_idle(d);
        } else {
            d->stats.rejected++; /* calibration and other states do not exist here */
        }
        return;
    }
    case DR_ODRV_SET_CONTROLLER_MODE:
        if (f->dlc < 8) {
            d->stats.rejected++;
            return;
        }
        d->control_mode = rd_u32(f->data);
        d->input_mode = rd_u32(f->data + 4);
        return;
    case DR_ODRV_SET_INPUT_TORQUE: {
        if (f->dlc < 4) {
            d->stats.rejected++;
            return;
        }
        float t = rd_f32(f->data);
        if (!isfinite(t)) {
            d->stats.rejected++;
            return;
        }
        double v = (double)t, lim = d->cfg.torque_limit_nm;
        if (v > lim || v < -lim) {
            v = v > lim ? lim : -lim;
            d->stats.clamped++;
        }
        d->stats.torque_cmds++;
        d->cmd_since_step = 1;
        if (d->axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL)
            d->torque_cmd_nm = v;
        return;
    }
    case DR_ODRV_CLEAR_ERRORS:
        d->axis_error = 0;
        d->stats.clears++;
        return;
    case DR_ODRV_ESTOP:
        d->axis_error |= err_bit(d, 1);
        go_idle(d);
        return;
    case DR_ODRV_HEARTBEAT:
    case DR_ODRV_GET_ENCODER_ESTIMATES:
        return; /* another driver's own frames with our id: not a host command */
    default:
        d->stats.unknown++;
        return;
    }
}

void sim_drv_tick(sim_drv_t *d, dr_us_t now_us)
{
    if (d->rebooting) {
        if ((int32_t)(now_us - d->silent_until_us) < 0)
            return;
        d->rebooting = 0; /* booted: IDLE, no error, its cyclic messages start again */
        d->last_cmd_us = now_us;
        d->next_hb_us = d->next_enc_us = now_us;
    }
    if (d->axis_state != DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL || d->cfg.watchdog_us == 0)
        return;
    if (dr_us_elapsed(now_us, d->last_cmd_us) > d->cfg.watchdog_us) {
        d->axis_error |= err_bit(d, 0);
        d->stats.watchdog_trips++;
        go_idle(d);
    }
}

double sim_drv_torque(const sim_drv_t *d)
{
    if (d->axis_state != DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL ||
        d->control_mode != DR_ODRV_CONTROL_MODE_TORQUE)
        return 0;
    return d->torque_cmd_nm;
}

void sim_drv_heartbeat_frame(const sim_drv_t *d, hal_can_frame_t *f)
{
    memset(f, 0, sizeof *f);
    f->id = DR_ODRV_ID(d->cfg.node, DR_ODRV_HEARTBEAT);
    f->dlc = 8;
    wr_u32(f->data, d->axis_error);
    f->data[4] = (uint8_t)d->axis_state;
    if (d->cfg.version == DR_ODRV_V05) {
        f->data[5] = 0;    /* motor error flag */
        f->data[6] = 0;    /* encoder error flag */
        f->data[7] = 0x80; /* controller flags: bit 7 trajectory done (no trajectory) */
        return;
    }
    f->data[5] = 0; /* procedure_result: SUCCESS */
    f->data[6] = 1; /* trajectory done: no trajectory */
    f->data[7] = 0;
}

void sim_drv_estimates_frame(const sim_drv_t *d, hal_can_frame_t *f, double q_rad,
                             double qd_radps)
{
    double turns = q_rad / TWO_PI;
    if (d->cfg.encoder_cpr > 0)
        turns = floor(turns * d->cfg.encoder_cpr + 0.5) / d->cfg.encoder_cpr;
    turns += d->pos_offset_turns;
    memset(f, 0, sizeof *f);
    f->id = DR_ODRV_ID(d->cfg.node, DR_ODRV_GET_ENCODER_ESTIMATES);
    f->dlc = 8;
    wr_f32(f->data, (float)turns);
    wr_f32(f->data + 4, (float)(qd_radps / TWO_PI));
}

void sim_drv_bank_init(sim_drv_bank_t *b, const sim_plant_t *p, hal_can_t *can, dr_us_t now_us)
{
    memset(b, 0, sizeof *b);
    b->can = can;
    for (int j = 0; j < SIM_N_JOINTS; j++) {
        sim_drv_cfg_t c;
        sim_drv_cfg_from_plant(&c, p, j);
        sim_drv_init(&b->drv[j], &c, now_us);
    }
}

int sim_drv_bank_poll(sim_drv_bank_t *b, dr_us_t now_us)
{
    int n = 0;
    hal_can_frame_t f;
    while (b->can && n < 4096 && hal_can_recv(b->can, &f) == 1) {
        n++;
        uint8_t node = DR_ODRV_NODE_OF(f.id);
        int hit = 0;
        for (int j = 0; j < SIM_N_JOINTS; j++) {
            if (!(f.flags & HAL_CAN_EFF) && f.id <= 0x7FFu && b->drv[j].cfg.node == node) {
                sim_drv_handle(&b->drv[j], &f, now_us);
                hit = 1;
            }
        }
        if (!hit)
            b->foreign++;
    }
    for (int j = 0; j < SIM_N_JOINTS; j++)
        sim_drv_tick(&b->drv[j], now_us);
    return n;
}

void sim_drv_bank_torque(const sim_drv_bank_t *b, double tau_nm[SIM_N_JOINTS])
{
    for (int j = 0; j < SIM_N_JOINTS; j++)
        tau_nm[j] = sim_drv_torque(&b->drv[j]);
}

static int send(sim_drv_bank_t *b, sim_drv_t *d, const hal_can_frame_t *f)
{
    if (!b->can)
        return 0;
    if (hal_can_send(b->can, f) == HAL_OK) {
        d->stats.tx++;
        return 1;
    }
    d->stats.tx_dropped++;
    return 0;
}

int sim_drv_bank_publish(sim_drv_bank_t *b, dr_us_t now_us, const double q_rad[SIM_N_JOINTS],
                         const double qd_radps[SIM_N_JOINTS])
{
    int n = 0;
    hal_can_frame_t f;
    for (int j = 0; j < SIM_N_JOINTS; j++) {
        sim_drv_t *d = &b->drv[j];
        if (d->rebooting)
            continue;
        if (d->ver_requested) {
            memset(&f, 0, sizeof f);
            f.id = DR_ODRV_ID(d->cfg.node, DR_ODRV_GET_VERSION);
            f.dlc = 8;
            const uint8_t v[8] = {2, 4, 4, 58, 0, 6, 11, 0}; /* protocol 2, ODrive Pro, 0.6.11 */
            memcpy(f.data, v, 8);
            n += send(b, d, &f);
            d->stats.version_answers++;
            d->ver_requested = 0;
        }
        if (d->enc_requested || due(now_us, d->next_enc_us)) {
            sim_drv_estimates_frame(d, &f, q_rad[j], qd_radps[j]);
            d->last_turns = q_rad[j] / TWO_PI;
            n += send(b, d, &f);
            if (due(now_us, d->next_enc_us)) {
                d->next_enc_us += d->cfg.enc_period_us;
                if (due(now_us, d->next_enc_us)) /* fell behind: resynchronise */
                    d->next_enc_us = now_us + d->cfg.enc_period_us;
            }
            d->enc_requested = 0;
        }
        if (due(now_us, d->next_hb_us)) {
            sim_drv_heartbeat_frame(d, &f);
            n += send(b, d, &f);
            d->next_hb_us += d->cfg.hb_period_us;
            if (due(now_us, d->next_hb_us))
                d->next_hb_us = now_us + d->cfg.hb_period_us;
        }
    }
    return n;
}

int sim_drv_bank_commands_in(sim_drv_bank_t *b)
{
    int ok = 1;
    for (int j = 0; j < SIM_N_JOINTS; j++) {
        sim_drv_t *d = &b->drv[j];
        if (d->axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL && !d->cmd_since_step)
            ok = 0;
    }
    if (ok)
        for (int j = 0; j < SIM_N_JOINTS; j++)
            b->drv[j].cmd_since_step = 0;
    return ok;
}
