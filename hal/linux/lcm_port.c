/* lcm_port.c: LCM fixation input and telemetry output (see lcm_port.h). */
#include "hal/linux/lcm_port.h"

#include <math.h>
#include <string.h>

#include "hal/linux/clock_posix.h"

#define PI_D 3.14159265358979323846

/* The LCM types' fixed arrays (tools/lcmtypes/, one .lcm file each) have the sizes of common/dims.h. */
#define LCM_LEN(type, field) (sizeof(((type *)0)->field) / sizeof(((type *)0)->field[0]))
DR_STATIC_ASSERT(LCM_LEN(devreach_arm_status_t, q_rad) == DR_N_JOINTS &&
                     LCM_LEN(devreach_arm_status_t, qd_radps) == DR_N_JOINTS &&
                     LCM_LEN(devreach_arm_status_t, torque_nm) == DR_N_JOINTS &&
                     LCM_LEN(devreach_arm_status_t, c) == DR_N_PRIMS,
                 "tools/lcmtypes/arm_status_t.lcm and common/dims.h disagree");
DR_STATIC_ASSERT(LCM_LEN(devreach_map_cell_t, c) == DR_N_PRIMS &&
                     LCM_LEN(devreach_trial_t, c_issued) == DR_N_PRIMS,
                 "tools/lcmtypes/map_cell_t.lcm or trial_t.lcm and common/dims.h disagree");

static double q16_to_d(int32_t x)
{
    return (double)x / 65536.0;
}

int32_t hal_lcm_q16(double x)
{
    double v = nearbyint(x * 65536.0);
    if (v >= 2147483647.0)
        return INT32_MAX;
    if (v <= -2147483648.0)
        return INT32_MIN;
    return (int32_t)v;
}

int hal_lcm_fixation_from_msg_within(hal_fixation_t *out, const devreach_fixation_t *m,
                                     double angle_limit_rad)
{
    if (!isfinite(m->pan_rad) || !isfinite(m->tilt_rad) || !isfinite(m->confidence))
        return HAL_LCM_ENONFINITE;
    if (m->kind != DEVREACH_FIXATION_T_TARGET && m->kind != DEVREACH_FIXATION_T_HAND)
        return HAL_LCM_EKIND;
    if (fabs(m->pan_rad) > angle_limit_rad || fabs(m->tilt_rad) > angle_limit_rad ||
        m->confidence < 0.0 || m->confidence > 1.0)
        return HAL_LCM_ERANGE;
    out->t_us = (dr_us_t)(uint64_t)m->utime;
    out->seq = (uint32_t)m->seq;
    out->kind = (uint8_t)m->kind;
    out->pan = hal_lcm_q16(m->pan_rad);
    out->tilt = hal_lcm_q16(m->tilt_rad);
    out->confidence = hal_lcm_q16(m->confidence);
    return HAL_LCM_OK;
}

int hal_lcm_fixation_from_msg(hal_fixation_t *out, const devreach_fixation_t *m)
{
    return hal_lcm_fixation_from_msg_within(out, m, PI_D);
}

void hal_lcm_fixation_to_msg(devreach_fixation_t *m, const hal_fixation_t *f)
{
    m->utime = (int64_t)f->t_us;
    m->seq = (int32_t)f->seq;
    m->kind = (int8_t)f->kind;
    m->pan_rad = q16_to_d(f->pan);
    m->tilt_rad = q16_to_d(f->tilt);
    m->confidence = q16_to_d(f->confidence);
}

void hal_lcm_status_to_msg(devreach_arm_status_t *m, const hal_arm_status_t *s, int64_t utime)
{
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->mode = (int8_t)s->mode;
    m->phase = (int8_t)s->phase;
    m->faults = (int16_t)s->faults;
    for (int j = 0; j < 2; j++) {
        m->q_rad[j] = q16_to_d(s->q[j]);
        m->qd_radps[j] = q16_to_d(s->qd[j]);
        m->torque_nm[j] = q16_to_d(s->torque[j]);
    }
    for (int i = 0; i < 4; i++)
        m->c[i] = q16_to_d(s->c[i]);
    m->trials = (int32_t)s->trials;
    m->visited_cells = (int32_t)s->visited_cells;
    m->can_rx = (int32_t)s->can_rx;
    m->can_tx = (int32_t)s->can_tx;
    m->can_rejected = (int32_t)s->can_rejected;
    m->can_unknown = (int32_t)s->can_unknown;
    m->fix_accepted = (int32_t)s->fix_accepted;
    m->fix_rejected = (int32_t)s->fix_rejected;
    m->watchdog_trips = (int32_t)s->watchdog_trips;
    m->torque_clamps = (int32_t)s->torque_clamps;
}

void hal_lcm_trial_to_msg(devreach_trial_t *m, const hal_trial_t *t, int64_t utime)
{
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->trial = (int32_t)t->trial;
    m->mode = (int8_t)t->mode;
    m->settled = t->settled ? 1 : 0;
    m->updated = t->updated ? 1 : 0;
    m->target_pan_rad = q16_to_d(t->target_pan);
    m->target_tilt_rad = q16_to_d(t->target_tilt);
    m->hand_pan_rad = q16_to_d(t->hand_pan);
    m->hand_tilt_rad = q16_to_d(t->hand_tilt);
    for (int i = 0; i < 4; i++)
        m->c_issued[i] = q16_to_d(t->c_issued[i]);
    m->cell = t->cell == 0xFFFFu ? -1 : (int32_t)t->cell;
    m->cell_visits = (int32_t)t->cell_visits;
    m->duration_us = (int32_t)t->duration_us;
}

void hal_lcm_cell_to_msg(devreach_map_cell_t *m, const hal_map_cell_t *c, int64_t utime)
{
    m->utime = utime;
    m->index = (int32_t)c->index;
    m->visits = (int32_t)c->visits;
    for (int i = 0; i < 4; i++)
        m->c[i] = q16_to_d(c->c[i]);
}

static void on_fixation(const lcm_recv_buf_t *rbuf, const char *channel,
                        const devreach_fixation_t *msg, void *user)
{
    (void)rbuf;
    (void)channel;
    hal_lcm_t *p = user;
    hal_fixation_t f;
    p->received++;
    int rc = hal_lcm_fixation_from_msg(&f, msg);
    if (rc != HAL_LCM_OK) {
        if (rc == HAL_LCM_ENONFINITE)
            p->rej_nonfinite++;
        else if (rc == HAL_LCM_EKIND)
            p->rej_kind++;
        else
            p->rej_range++;
        p->rejected_unreported++;
        return;
    }
    if (p->count >= HAL_LCM_FIXQ_LEN) {
        p->rej_overflow++;
        p->rejected_unreported++;
        return;
    }
    p->q[(p->head + p->count) % HAL_LCM_FIXQ_LEN] = f;
    p->count++;
}

int hal_lcm_pump(hal_lcm_t *p, int timeout_ms)
{
    int n = 0;
    for (;;) {
        int rc = lcm_handle_timeout(p->lcm, n == 0 ? timeout_ms : 0);
        if (rc < 0)
            return HAL_EIO;
        if (rc == 0)
            return n;
        n++;
        if (n >= 256)
            return n; /* bounded */
    }
}

int hal_lcm_fileno(const hal_lcm_t *p)
{
    return lcm_get_fileno(p->lcm);
}

static int lcm_fix_poll(void *ctx, hal_fixation_t *out, uint32_t *rejected)
{
    hal_lcm_t *p = ctx;
    if (p->count == 0u)
        (void)hal_lcm_pump(p, 0);
    if (rejected) {
        *rejected += p->rejected_unreported;
        p->rejected_unreported = 0;
    }
    if (p->count == 0u)
        return 0;
    *out = p->q[p->head];
    p->head = (p->head + 1u) % HAL_LCM_FIXQ_LEN;
    p->count--;
    return 1;
}

static int published(hal_lcm_t *p, int rc)
{
    if (rc == 0) {
        p->published++;
        return HAL_OK;
    }
    p->publish_failed++;
    return HAL_EIO;
}

static int lcm_gaze(void *ctx, uint8_t look_at, uint32_t seq)
{
    hal_lcm_t *p = ctx;
    devreach_gaze_request_t m = {hal_clock_posix_now_us64(), (int32_t)seq, (int8_t)look_at};
    return published(p, devreach_gaze_request_t_publish(p->lcm, HAL_LCM_CH_GAZE, &m));
}

static int lcm_status(void *ctx, const hal_arm_status_t *s)
{
    hal_lcm_t *p = ctx;
    devreach_arm_status_t m;
    hal_lcm_status_to_msg(&m, s, hal_clock_posix_now_us64());
    return published(p, devreach_arm_status_t_publish(p->lcm, HAL_LCM_CH_STATUS, &m));
}

static int lcm_trial(void *ctx, const hal_trial_t *t)
{
    hal_lcm_t *p = ctx;
    devreach_trial_t m;
    hal_lcm_trial_to_msg(&m, t, hal_clock_posix_now_us64());
    return published(p, devreach_trial_t_publish(p->lcm, HAL_LCM_CH_TRIAL, &m));
}

static int lcm_cell(void *ctx, const hal_map_cell_t *c)
{
    hal_lcm_t *p = ctx;
    devreach_map_cell_t m;
    hal_lcm_cell_to_msg(&m, c, hal_clock_posix_now_us64());
    return published(p, devreach_map_cell_t_publish(p->lcm, HAL_LCM_CH_MAP_CELL, &m));
}

static const hal_fix_ops_t g_lcm_fix_ops = {.poll = lcm_fix_poll};
static const hal_tlm_ops_t g_lcm_tlm_ops = {
    .gaze_request = lcm_gaze,
    .arm_status = lcm_status,
    .trial = lcm_trial,
    .map_cell = lcm_cell,
};

int hal_lcm_open(hal_lcm_t *p, const char *url)
{
    memset(p, 0, sizeof *p);
    p->fix.ops = &g_lcm_fix_ops;
    p->fix.ctx = p;
    p->tlm.ops = &g_lcm_tlm_ops;
    p->tlm.ctx = p;
    p->lcm = lcm_create(url);
    if (!p->lcm)
        return HAL_EIO;
    p->sub = devreach_fixation_t_subscribe(p->lcm, HAL_LCM_CH_FIXATION, on_fixation, p);
    if (!p->sub) {
        lcm_destroy(p->lcm);
        p->lcm = NULL;
        return HAL_EIO;
    }
    /* LCM keeps 30 unhandled messages per subscription by default; allow bursts */
    (void)devreach_fixation_t_subscription_set_queue_capacity(p->sub, HAL_LCM_SUB_QUEUE);
    return HAL_OK;
}

void hal_lcm_close(hal_lcm_t *p)
{
    if (p->lcm) {
        if (p->sub)
            devreach_fixation_t_unsubscribe(p->lcm, p->sub);
        lcm_destroy(p->lcm);
    }
    p->lcm = NULL;
    p->sub = NULL;
}
