/* head_drv.c: virtual ODrive axes in position control for the head (head_drv.h). */
#include "sim/head_drv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.28318530717958648

/* now is at or after t on the wrapping microsecond clock */
static int due(dr_us_t now, dr_us_t t)
{
    return (int32_t)(now - t) >= 0;
}

/* little-endian u32 */
static uint32_t rd_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* x within [lo, hi] */
static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* node 2 + ax, end stops = the plant's head range, ODrive-like gains (head_drv.h) */
void sim_hdrv_cfg_default(sim_hdrv_cfg_t *c, const sim_plant_t *p, int ax)
{
    memset(c, 0, sizeof *c);
    c->node = (uint8_t)(2 + ax);
    c->gear = 1.0;
    c->dir = 1.0;
    c->zero_rad = 0.0;
    const double *r = ax == 0 ? p->pan_range_rad : p->tilt_range_rad;
    c->min_rad = r[0];
    c->max_rad = r[1];
    c->pos_gain = 40.0;
    c->vel_gain = 0.16;
    c->vel_integrator_gain = 0.32;
    c->vel_limit = 2.0;
    c->vel_limit_tolerance = 1.2;
    c->torque_limit_nm = 0.5;
    c->input_filter_bandwidth = 20.0;
    c->inertia_kgm2 = 2.5e-4;
    c->friction_nms = 1e-4;
    c->encoder_cpr = 16384;
    c->loop_hz = 8000;
    c->enc_period_us = 10000;
    c->hb_period_us = 100000;
    c->watchdog_us = 0;
}

/* The keys of sim_hdrv_cfg_set: a double field (off), or one converted on the way (kind). */
enum { HK_DOUBLE = 0, HK_NODE, HK_ENC_HZ, HK_HB_HZ, HK_WATCHDOG_MS };
typedef struct {
    const char *key;
    int kind;
    size_t off;       /* HK_DOUBLE: offsetof the field */
    double lo, hi;
} hkey_t;

#define HOFF(f) HK_DOUBLE, offsetof(sim_hdrv_cfg_t, f)
static const hkey_t k_keys[] = {
    {"gear", HOFF(gear), -1e4, 1e4},
    {"dir", HOFF(dir), -1, 1},
    {"zero_rad", HOFF(zero_rad), -10, 10},
    {"min_rad", HOFF(min_rad), -10, 10},
    {"max_rad", HOFF(max_rad), -10, 10},
    {"pos_gain", HOFF(pos_gain), 1e-3, 1e4},
    {"vel_gain", HOFF(vel_gain), 1e-6, 1e3},
    {"vel_integrator_gain", HOFF(vel_integrator_gain), 0, 1e4},
    {"vel_limit", HOFF(vel_limit), 1e-3, 1e4},
    {"vel_limit_tolerance", HOFF(vel_limit_tolerance), 0, 100},
    {"torque_limit_nm", HOFF(torque_limit_nm), 1e-6, 1e3},
    {"input_filter_bandwidth", HOFF(input_filter_bandwidth), 1e-3, 1e4},
    {"inertia_kgm2", HOFF(inertia_kgm2), 1e-9, 10},
    {"friction_nms", HOFF(friction_nms), 0, 10},
    {"encoder_cpr", HOFF(encoder_cpr), 0, 1e9},
    {"loop_hz", HOFF(loop_hz), 100, 1e5},
    {"node", HK_NODE, 0, 0, 63},
    {"encoder_rate_hz", HK_ENC_HZ, 0, 0.1, 10000},
    {"heartbeat_rate_hz", HK_HB_HZ, 0, 0.1, 10000},
    {"watchdog_ms", HK_WATCHDOG_MS, 0, 0, 60000},
};

/* KEY=VALUE: the key looked up in k_keys, the value strtod'd whole and range-checked. */
int sim_hdrv_cfg_set(sim_hdrv_cfg_t *c, const char *kv, char *err, size_t errlen)
{
    const char *eq = strchr(kv, '=');
    if (!eq || eq == kv) {
        snprintf(err, errlen, "'%s': want KEY=VALUE", kv);
        return -1;
    }
    size_t klen = (size_t)(eq - kv);
    const hkey_t *k = NULL;
    for (size_t i = 0; i < sizeof k_keys / sizeof k_keys[0]; i++)
        if (strlen(k_keys[i].key) == klen && !memcmp(kv, k_keys[i].key, klen))
            k = &k_keys[i];
    if (!k) {
        snprintf(err, errlen, "'%.*s': not a head drive key (node, gear, dir, zero_rad, min_rad, "
                 "max_rad, pos_gain, vel_gain, vel_integrator_gain, vel_limit, "
                 "vel_limit_tolerance, torque_limit_nm, input_filter_bandwidth, inertia_kgm2, "
                 "friction_nms, encoder_cpr, loop_hz, encoder_rate_hz, heartbeat_rate_hz, "
                 "watchdog_ms)", (int)klen, kv);
        return -1;
    }
    char *end;
    errno = 0;
    double v = strtod(eq + 1, &end);
    if (errno || end == eq + 1 || *end || !isfinite(v) || v < k->lo || v > k->hi) {
        snprintf(err, errlen, "'%s': the value must be a number in [%g, %g]", kv, k->lo, k->hi);
        return -1;
    }
    switch (k->kind) {
    case HK_NODE:
        if (v != floor(v)) {
            snprintf(err, errlen, "'%s': a node id is an integer", kv);
            return -1;
        }
        c->node = (uint8_t)v;
        break;
    case HK_ENC_HZ:
        c->enc_period_us = (uint32_t)lround(1e6 / v);
        break;
    case HK_HB_HZ:
        c->hb_period_us = (uint32_t)lround(1e6 / v);
        break;
    case HK_WATCHDOG_MS:
        c->watchdog_us = (uint32_t)lround(v * 1000.0);
        break;
    default:
        memcpy((char *)c + k->off, &v, sizeof v);
        break;
    }
    return 0;
}

/* gear != 0, dir = +-1, min < max, gains, limits, inertia and rates > 0 */
int sim_hdrv_cfg_check(const sim_hdrv_cfg_t *c, char *err, size_t errlen)
{
    const char *why = NULL;
    if (c->node > 63)
        why = "node must be 0..63";
    else if (!(fabs(c->gear) >= 1e-6))
        why = "gear must not be 0";
    else if (c->dir != 1.0 && c->dir != -1.0)
        why = "dir must be 1 or -1";
    else if (!(c->min_rad < c->max_rad))
        why = "min_rad must be below max_rad";
    else if (!(c->pos_gain > 0) || !(c->vel_gain > 0) || !(c->vel_integrator_gain >= 0))
        why = "pos_gain and vel_gain must be > 0, vel_integrator_gain >= 0";
    else if (!(c->vel_limit > 0) || !(c->torque_limit_nm > 0) || !(c->input_filter_bandwidth > 0))
        why = "vel_limit, torque_limit_nm and input_filter_bandwidth must be > 0";
    else if (!(c->inertia_kgm2 > 0) || !(c->friction_nms >= 0))
        why = "inertia_kgm2 must be > 0, friction_nms >= 0";
    else if (!(c->loop_hz >= 100) || c->enc_period_us == 0 || c->hb_period_us == 0)
        why = "loop_hz must be >= 100, the message rates > 0";
    if (why) {
        snprintf(err, errlen, "head drive node %u: %s", (unsigned)c->node, why);
        return -1;
    }
    return 0;
}

/* Motor turns of joint angle q: (q - zero) x gear x dir / 2 pi. */
static double turns_of(const sim_hdrv_cfg_t *c, double q_rad)
{
    return (q_rad - c->zero_rad) * c->gear * c->dir / TWO_PI;
}

/* q = zero + dir x 2 pi x turns / gear, qd = dir x 2 pi x turns/s / gear */
void sim_hdrv_joint(const sim_hdrv_t *a, double *q_rad, double *qd_radps)
{
    const sim_hdrv_cfg_t *c = &a->cfg;
    double k = c->dir * TWO_PI / c->gear;
    if (q_rad)
        *q_rad = c->zero_rad + k * a->pos_turns;
    if (qd_radps)
        *qd_radps = k * a->vel_turnsps;
}

/* the protocol side as an arm driver of the axis' node; the motor at turns_of(q0) */
void sim_hdrv_init(sim_hdrv_t *a, const sim_hdrv_cfg_t *cfg, double q0_rad, dr_us_t now_us)
{
    memset(a, 0, sizeof *a);
    a->cfg = *cfg;
    sim_drv_cfg_t dc;
    memset(&dc, 0, sizeof dc);
    dc.node = cfg->node;
    dc.torque_limit_nm = cfg->torque_limit_nm;
    dc.enc_period_us = cfg->enc_period_us;
    dc.hb_period_us = cfg->hb_period_us;
    dc.watchdog_us = cfg->watchdog_us;
    dc.encoder_cpr = cfg->encoder_cpr;
    dc.version = DR_ODRV_V06;
    sim_drv_init(&a->drv, &dc, now_us);
    a->pos_turns = turns_of(cfg, clampd(q0_rad, cfg->min_rad, cfg->max_rad));
    a->input_pos = a->pos_sp = a->pos_turns;
}

/* Entering closed loop: the set points start where the motor is (it holds its position). */
static void hold_here(sim_hdrv_t *a)
{
    a->input_pos = a->pos_sp = a->pos_turns + a->drv.pos_offset_turns;
    a->input_vel = a->input_torque = 0;
    a->vel_sp = a->torque_sp = 0;
    a->integrator_nm = 0;
}

/* POSITION_CONTROL with PASSTHROUGH or POS_FILTER: the modes modelled */
static int supported(uint32_t control_mode, uint32_t input_mode)
{
    return control_mode == DR_ODRV_CONTROL_MODE_POSITION_CONTROL &&
           (input_mode == DR_ODRV_INPUT_MODE_PASSTHROUGH ||
            input_mode == DR_ODRV_INPUT_MODE_POS_FILTER);
}

/* Set_Input_Pos: f32 turns, i16 x 0.001 turns/s, i16 x 0.001 N m (DLC 4..8; the rest 0) */
static void set_input_pos(sim_hdrv_t *a, const hal_can_frame_t *f, dr_us_t now_us)
{
    sim_drv_t *d = &a->drv;
    d->stats.rx++;
    if (d->rebooting && (int32_t)(now_us - d->silent_until_us) < 0)
        return; /* booting: deaf */
    if (f->flags & (HAL_CAN_EFF | HAL_CAN_ERR)) {
        d->stats.rejected++;
        return;
    }
    d->last_cmd_us = now_us; /* every message to the axis feeds its watchdog */
    if (f->dlc < 4 || f->dlc > 8) {
        d->stats.rejected++;
        return;
    }
    uint8_t b[8] = {0};
    memcpy(b, f->data, f->dlc);
    uint32_t u = rd_u32(b);
    float p;
    memcpy(&p, &u, sizeof p);
    if (!isfinite(p)) {
        d->stats.rejected++;
        return;
    }
    a->input_pos = (double)p;
    a->input_vel = (int16_t)(b[4] | b[5] << 8) * 0.001;
    a->input_torque = (int16_t)(b[6] | b[7] << 8) * 0.001;
    a->stats.pos_cmds++;
    d->cmd_since_step = 1;
}

/* Set_Input_Pos here; the rest by sim_drv_handle, then unmodelled modes undone, closed loop held */
void sim_hdrv_handle(sim_hdrv_t *a, const hal_can_frame_t *f, dr_us_t now_us)
{
    sim_drv_t *d = &a->drv;
    uint8_t cmd = DR_ODRV_CMD_OF(f->id);
    if (cmd == DR_ODRV_SET_INPUT_POS && !(f->flags & HAL_CAN_RTR)) {
        set_input_pos(a, f, now_us);
        return;
    }
    uint32_t state0 = d->axis_state, cm0 = d->control_mode, im0 = d->input_mode;
    uint32_t rej0 = d->stats.rejected;
    sim_drv_handle(d, f, now_us);
    if (cmd == DR_ODRV_SET_CONTROLLER_MODE && !(f->flags & HAL_CAN_RTR) &&
        d->stats.rejected == rej0 && (d->control_mode != cm0 || d->input_mode != im0) &&
        !supported(d->control_mode, d->input_mode)) {
        d->control_mode = cm0; /* a mode this model has not: refused, the axis keeps its own */
        d->input_mode = im0;
        a->stats.mode_refused++;
    }
    if (state0 != DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL &&
        d->axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL)
        hold_here(a);
}

/* One controller step of ODrive's cascade (head_drv.h), dt seconds. Returns the torque (N m). */
static double control(sim_hdrv_t *a, double dt)
{
    const sim_hdrv_cfg_t *c = &a->cfg;
    sim_drv_t *d = &a->drv;
    if (d->axis_state != DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL ||
        !supported(d->control_mode, d->input_mode))
        return 0; /* IDLE, or not yet told to control position: no torque */
    if (d->input_mode == DR_ODRV_INPUT_MODE_POS_FILTER) {
        double bw = fmin(c->input_filter_bandwidth, 0.25 * c->loop_hz);
        double ki = 2.0 * bw, kp = 0.25 * ki * ki;
        double accel = kp * (a->input_pos - a->pos_sp) + ki * (a->input_vel - a->vel_sp);
        a->torque_sp = accel * TWO_PI * c->inertia_kgm2;
        a->vel_sp += dt * accel;
        a->pos_sp += dt * a->vel_sp;
    } else {
        a->pos_sp = a->input_pos;
        a->vel_sp = a->input_vel;
        a->torque_sp = a->input_torque;
    }
    a->vel_sp = clampd(a->vel_sp, -c->vel_limit, c->vel_limit);
    a->torque_sp = clampd(a->torque_sp, -c->torque_limit_nm, c->torque_limit_nm);
    double pos_est = a->pos_turns + d->pos_offset_turns; /* Set_Absolute_Position moves it */
    double vel_des = a->vel_sp + c->pos_gain * (a->pos_sp - pos_est);
    vel_des = clampd(vel_des, -c->vel_limit, c->vel_limit);
    if (c->vel_limit_tolerance > 0 &&
        fabs(a->vel_turnsps) > c->vel_limit_tolerance * c->vel_limit) {
        d->axis_error |= SIM_HDRV_ERROR_VELOCITY_LIMIT_VIOLATION;
        d->axis_state = DR_ODRV_AXIS_STATE_IDLE;
        a->stats.overspeed++;
        return 0;
    }
    double v_err = vel_des - a->vel_turnsps;
    double t = a->torque_sp + c->vel_gain * v_err + a->integrator_nm;
    int limited = 0;
    if (t > c->torque_limit_nm || t < -c->torque_limit_nm) {
        t = clampd(t, -c->torque_limit_nm, c->torque_limit_nm);
        limited = 1;
        a->stats.torque_limited++;
    }
    if (limited)
        a->integrator_nm *= 0.99;
    else
        a->integrator_nm += c->vel_integrator_gain * dt * v_err;
    return t;
}

/* n = ceil(dt x loop_hz) steps of h = dt / n: control, J dw/dt = t - b w, end stops */
void sim_hdrv_step(sim_hdrv_t *a, double dt_s)
{
    const sim_hdrv_cfg_t *c = &a->cfg;
    if (!(dt_s > 0))
        return;
    int n = (int)ceil(dt_s * c->loop_hz - 1e-9);
    if (n < 1)
        n = 1;
    double h = dt_s / n;
    double lo = turns_of(c, c->min_rad), hi = turns_of(c, c->max_rad);
    if (lo > hi) {
        double s = lo;
        lo = hi;
        hi = s;
    }
    for (int i = 0; i < n; i++) {
        double t = control(a, h);
        a->torque_nm = t;
        /* J dw/dt = t - b w, w = 2 pi vel (rad/s) */
        double w = TWO_PI * a->vel_turnsps;
        w += h * (t - c->friction_nms * w) / c->inertia_kgm2;
        a->vel_turnsps = w / TWO_PI;
        a->pos_turns += h * a->vel_turnsps;
        int stop = a->pos_turns < lo ? -1 : (a->pos_turns > hi ? 1 : 0);
        if (stop) { /* the end stop: dead stop */
            a->pos_turns = stop < 0 ? lo : hi;
            if (stop * a->vel_turnsps > 0)
                a->vel_turnsps = 0;
            if (a->at_stop != stop)
                a->stats.stop_hits++;
        }
        a->at_stop = stop;
    }
}

/* both axes on one port */
void sim_hdrv_bank_init(sim_hdrv_bank_t *b, const sim_hdrv_cfg_t cfg[DR_N_HEAD_AXES],
                        const double q0_rad[DR_N_HEAD_AXES], hal_can_t *can, dr_us_t now_us)
{
    memset(b, 0, sizeof *b);
    b->can = can;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
        sim_hdrv_init(&b->ax[ax], &cfg[ax], q0_rad[ax], now_us);
}

/* frames of the two nodes to their axis, the rest counted foreign; then the watchdogs */
int sim_hdrv_bank_poll(sim_hdrv_bank_t *b, dr_us_t now_us)
{
    int n = 0;
    hal_can_frame_t f;
    while (b->can && n < 4096 && hal_can_recv(b->can, &f) == 1) {
        n++;
        int node = sim_drv_frame_node(&f);
        int hit = 0;
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
            if (node >= 0 && b->ax[ax].cfg.node == node) {
                sim_hdrv_handle(&b->ax[ax], &f, now_us);
                hit = 1;
            }
        if (!hit)
            b->foreign++;
    }
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
        sim_drv_tick(&b->ax[ax].drv, now_us); /* watchdog: trips to IDLE, the motor coasts */
    return n;
}

/* each axis by dt, then its joint */
void sim_hdrv_bank_step(sim_hdrv_bank_t *b, double dt_s, double q_rad[DR_N_HEAD_AXES],
                        double qd_radps[DR_N_HEAD_AXES])
{
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        sim_hdrv_step(&b->ax[ax], dt_s);
        sim_hdrv_joint(&b->ax[ax], q_rad ? &q_rad[ax] : NULL, qd_radps ? &qd_radps[ax] : NULL);
    }
}

/* estimates at enc_period (or on RTR), heartbeats at hb_period, as the arm's drivers */
int sim_hdrv_bank_publish(sim_hdrv_bank_t *b, dr_us_t now_us)
{
    int n = 0;
    hal_can_frame_t f;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        sim_hdrv_t *a = &b->ax[ax];
        sim_drv_t *d = &a->drv;
        if (d->rebooting)
            continue;
        if (d->enc_requested || due(now_us, d->next_enc_us)) {
            /* sim_drv_estimates_frame takes radians of "its joint": here the motor's */
            sim_drv_estimates_frame(d, &f, a->pos_turns * TWO_PI, a->vel_turnsps * TWO_PI);
            d->last_turns = a->pos_turns;
            n += sim_drv_send(b->can, d, &f);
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
