/* drivers.c: virtual ODrive CANSimple nodes. */
#include "sim/drivers.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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

void sim_drv_advance_due(dr_us_t *next_us, uint32_t period_us, dr_us_t now_us)
{
    if (!due(now_us, *next_us))
        return;
    *next_us += period_us;
    if (due(now_us, *next_us)) /* fell behind: resynchronise */
        *next_us = now_us + period_us;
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
    if (d->lie.jump_turns != 0)
        turns += d->lie.jump_turns; /* injected: an encoder that jumped */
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

static const char *const k_inj_names[SIM_INJ_N_KINDS] = {
    "none", "estop", "reboot", "error", "state", "jump", "freeze", "wrong-node", "burst"};

const char *sim_inj_kind_name(int kind)
{
    return kind > SIM_INJ_NONE && kind < SIM_INJ_N_KINDS ? k_inj_names[kind] : "?";
}

/* A number in [lo, hi] filling s[0..len) exactly (strtod or strtoul base 0): 0 or -1. */
static int num_in(const char *s, size_t len, int integer, double lo, double hi, double *out)
{
    char buf[48];
    if (len == 0 || len >= sizeof buf)
        return -1;
    memcpy(buf, s, len);
    buf[len] = 0;
    char *end;
    errno = 0;
    double v;
    if (integer) {
        if (buf[0] == '-' || buf[0] == '+')
            return -1;
        v = (double)strtoull(buf, &end, 0);
    } else {
        v = strtod(buf, &end);
    }
    if (errno || *end || end == buf || !isfinite(v) || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

int sim_inj_parse(sim_inj_t *out, const char *spec, char *err, size_t err_n)
{
    memset(out, 0, sizeof *out);
    out->node = -1;
    const char *at = strchr(spec, '@');
    if (!at) {
        snprintf(err, err_n, "'%s': want KIND@SECONDS[:NODE]", spec);
        return -1;
    }
    size_t klen = (size_t)(at - spec);
    const char *colon = memchr(spec, ':', klen);
    size_t nlen = colon ? (size_t)(colon - spec) : klen;
    for (int k = SIM_INJ_NONE + 1; k < SIM_INJ_N_KINDS; k++)
        if (strlen(k_inj_names[k]) == nlen && !memcmp(spec, k_inj_names[k], nlen))
            out->kind = (uint8_t)k;
    if (!out->kind) {
        snprintf(err, err_n, "'%.*s': not a fault kind (estop, reboot, error:BITS, state:N, "
                 "jump:TURNS, freeze:S, wrong-node[:ID], burst:S)", (int)klen, spec);
        return -1;
    }
    const char *arg = colon ? colon + 1 : NULL;
    size_t alen = colon ? klen - nlen - 1 : 0;
    double v = 0;
    int bad = 0;
    switch (out->kind) {
    case SIM_INJ_ESTOP:
    case SIM_INJ_REBOOT:
        bad = arg != NULL;
        break;
    case SIM_INJ_ERROR:
        bad = !arg || num_in(arg, alen, 1, 1, 4294967295.0, &v);
        out->arg_u = (uint32_t)v;
        break;
    case SIM_INJ_STATE:
        bad = !arg || num_in(arg, alen, 1, 0, 255, &v);
        out->arg_u = (uint32_t)v;
        break;
    case SIM_INJ_JUMP:
        bad = !arg || num_in(arg, alen, 0, -1000, 1000, &v) || v == 0;
        out->arg = v;
        break;
    case SIM_INJ_FREEZE:
    case SIM_INJ_BURST:
        bad = !arg || num_in(arg, alen, 0, 1e-6, 3600, &v);
        out->arg = v;
        break;
    case SIM_INJ_WRONG_NODE:
    default:
        out->arg_u = SIM_INJ_OTHER_NODE;
        if (arg) {
            bad = num_in(arg, alen, 1, 0, 63, &v);
            out->arg_u = (uint32_t)v;
        }
        break;
    }
    if (bad) {
        snprintf(err, err_n, "'%.*s': bad or missing value (error:BITS with BITS > 0, state:0..255, "
                 "jump:TURNS within +-1000, freeze:S and burst:S > 0, wrong-node[:0..63]; estop "
                 "and reboot take none)", (int)klen, spec);
        return -1;
    }
    const char *t = at + 1, *tc = strchr(t, ':');
    size_t tlen = tc ? (size_t)(tc - t) : strlen(t);
    if (num_in(t, tlen, 0, 0, 4000, &v)) {
        snprintf(err, err_n, "'%s': the time must be simulated seconds in [0, 4000]", spec);
        return -1;
    }
    out->at_us = (dr_us_t)llround(v * 1e6);
    if (tc) {
        if (num_in(tc + 1, strlen(tc + 1), 1, 0, 63, &v)) {
            snprintf(err, err_n, "'%s': the node must be an id in 0..63", spec);
            return -1;
        }
        out->node = (int16_t)v;
    } else if (out->kind == SIM_INJ_WRONG_NODE) {
        snprintf(err, err_n, "'%s': wrong-node needs the node it hits: wrong-node@S:NODE", spec);
        return -1;
    }
    return 0;
}

int sim_drv_bank_inject(sim_drv_bank_t *b, const sim_inj_t *inj)
{
    if (b->n_inj >= SIM_INJ_MAX || inj->kind <= SIM_INJ_NONE || inj->kind >= SIM_INJ_N_KINDS)
        return -1;
    int hit = inj->node < 0;
    for (int j = 0; j < SIM_N_JOINTS; j++)
        hit |= inj->node == (int16_t)b->drv[j].cfg.node;
    if (!hit)
        return -1;
    b->inj[b->n_inj] = *inj;
    b->inj[b->n_inj].fired = 0;
    b->n_inj++;
    return 0;
}

void sim_drv_inject(sim_drv_t *d, const sim_inj_t *inj, uint8_t other, dr_us_t now_us)
{
    sim_drv_lie_t *l = &d->lie;
    switch (inj->kind) {
    case SIM_INJ_ESTOP: /* as the Estop command */
        d->axis_error |= err_bit(d, 1);
        go_idle(d);
        break;
    case SIM_INJ_REBOOT:
        sim_drv_reboot(d, now_us);
        break;
    case SIM_INJ_ERROR: /* ODrive disarms on any error; it stays until Clear_Errors */
        d->axis_error |= inj->arg_u;
        go_idle(d);
        break;
    case SIM_INJ_STATE: /* a procedure of a newer firmware: no torque, no error */
        d->axis_state = inj->arg_u;
        d->torque_cmd_nm = 0;
        break;
    case SIM_INJ_JUMP:
        l->jump_turns += inj->arg;
        break;
    case SIM_INJ_FREEZE:
        l->freezing = 1;
        l->have_frozen = 0;
        l->freeze_until_us = now_us + (dr_us_t)llround(inj->arg * 1e6);
        break;
    case SIM_INJ_WRONG_NODE:
        l->wrong_node_on = 1;
        l->wrong_node = inj->arg_u == SIM_INJ_OTHER_NODE ? other : (uint8_t)inj->arg_u;
        break;
    case SIM_INJ_BURST:
        l->holding = 1;
        l->hold_until_us = now_us + (dr_us_t)llround(inj->arg * 1e6);
        break;
    default:
        break;
    }
}

/* Fire the injections due at now_us. */
static void fire_due(sim_drv_bank_t *b, dr_us_t now_us)
{
    for (unsigned i = 0; i < b->n_inj; i++) {
        sim_inj_t *in = &b->inj[i];
        if (in->fired || !due(now_us, in->at_us))
            continue;
        in->fired = 1;
        b->n_fired++;
        for (int j = 0; j < SIM_N_JOINTS; j++)
            if (in->node < 0 || in->node == (int16_t)b->drv[j].cfg.node)
                sim_drv_inject(&b->drv[j], in, b->drv[SIM_N_JOINTS - 1 - j].cfg.node, now_us);
    }
}

int sim_drv_bank_poll(sim_drv_bank_t *b, dr_us_t now_us)
{
    int n = 0;
    hal_can_frame_t f;
    if (b->n_fired < b->n_inj)
        fire_due(b, now_us);
    while (b->can && n < 4096 && hal_can_recv(b->can, &f) == 1) {
        n++;
        int node = sim_drv_frame_node(&f);
        int hit = 0;
        for (int j = 0; j < SIM_N_JOINTS; j++) {
            if (node >= 0 && b->drv[j].cfg.node == node) {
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

int sim_drv_frame_node(const hal_can_frame_t *f)
{
    if ((f->flags & HAL_CAN_EFF) || f->id > 0x7FFu)
        return -1;
    return DR_ODRV_NODE_OF(f->id);
}

int sim_drv_send(hal_can_t *can, sim_drv_t *d, const hal_can_frame_t *f)
{
    if (!can)
        return 0;
    if (hal_can_send(can, f) == HAL_OK) {
        d->stats.tx++;
        return 1;
    }
    d->stats.tx_dropped++;
    return 0;
}

/* One estimate frame through the injected lies: frozen payload, another node id, held back
 * during a burst's gap (then sent before it). */
static int send_estimate(sim_drv_bank_t *b, sim_drv_t *d, hal_can_frame_t *f, dr_us_t now_us)
{
    sim_drv_lie_t *l = &d->lie;
    int n = 0;
    if (l->jump_turns != 0)
        l->lied++;
    if (l->freezing) {
        if (due(now_us, l->freeze_until_us)) {
            l->freezing = 0;
        } else if (!l->have_frozen) {
            memcpy(l->frozen, f->data, 8);
            l->have_frozen = 1;
        } else {
            memcpy(f->data, l->frozen, 8);
            l->lied++;
        }
    }
    if (l->wrong_node_on) {
        f->id = DR_ODRV_ID(l->wrong_node, DR_ODRV_GET_ENCODER_ESTIMATES);
        l->lied++;
    }
    if (l->holding) {
        if (!due(now_us, l->hold_until_us)) {
            if (l->n_held < SIM_DRV_HELD_MAX)
                l->held[l->n_held++] = *f;
            else
                l->held_dropped++;
            l->lied++;
            return 0;
        }
        l->holding = 0;
        for (unsigned k = 0; k < l->n_held; k++)
            n += sim_drv_send(b->can, d, &l->held[k]);
        l->n_held = 0;
    }
    return n + sim_drv_send(b->can, d, f);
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
            n += sim_drv_send(b->can, d, &f);
            d->stats.version_answers++;
            d->ver_requested = 0;
        }
        if (d->enc_requested || due(now_us, d->next_enc_us)) {
            sim_drv_estimates_frame(d, &f, q_rad[j], qd_radps[j]);
            d->last_turns = q_rad[j] / TWO_PI;
            n += send_estimate(b, d, &f, now_us);
            sim_drv_advance_due(&d->next_enc_us, d->cfg.enc_period_us, now_us);
            d->enc_requested = 0;
        }
        if (due(now_us, d->next_hb_us)) {
            sim_drv_heartbeat_frame(d, &f);
            n += sim_drv_send(b->can, d, &f);
            sim_drv_advance_due(&d->next_hb_us, d->cfg.hb_period_us, now_us);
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
