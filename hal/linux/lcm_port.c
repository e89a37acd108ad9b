/* lcm_port.c: LCM fixation input and telemetry output (see lcm_port.h). */
#include "hal/linux/lcm_port.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <string.h>

#include "common/fixed_host.h"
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
    return dr_q16_to_double(x);
}

int32_t hal_lcm_q16(double x)
{
    return dr_q16_of_double(x);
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
    for (int j = 0; j < DR_N_JOINTS; j++) {
        m->q_rad[j] = q16_to_d(s->q[j]);
        m->qd_radps[j] = q16_to_d(s->qd[j]);
        m->torque_nm[j] = q16_to_d(s->torque[j]);
    }
    for (int i = 0; i < DR_N_PRIMS; i++)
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
    m->drv_rec_attempts = (int32_t)s->drv_rec_attempts;
    m->drv_recovered = (int32_t)s->drv_recovered;
    m->drv_latched = (int8_t)s->drv_latched;
    m->drv_unknown_states = (int32_t)s->drv_unknown_states;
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

void hal_lcm_cfg_default(hal_lcm_cfg_t *cfg)
{
    cfg->max_age_us = 0;
    cfg->max_seq_rate = 10000u;
    cfg->seq_slack = 1000u;
    cfg->log_interval_us = 1000000u;
}

void hal_lcm_set_cfg(hal_lcm_t *p, const hal_lcm_cfg_t *cfg)
{
    p->cfg = *cfg;
}

void hal_lcm_set_log(hal_lcm_t *p, hal_log_t *log)
{
    p->log = log;
}

void hal_lcm_reset_intake(hal_lcm_t *p)
{
    p->head = p->count = 0;
    p->received = p->rej_decode = p->rej_nonfinite = p->rej_range = p->rej_kind = 0;
    p->rej_stale = p->rej_order = p->rej_seq = p->rej_overflow = p->rejected_unreported = 0;
    p->pump_interrupted = p->pump_errors = 0;
    p->have_last = 0;
    p->last_seq = 0;
    p->last_rx_us = 0;
    memset(p->rl, 0, sizeof p->rl);
    p->clear_received = p->clear_rejected = 0;
    p->clear_pending = p->clear_joints = 0;
    memset(&p->clear_rl, 0, sizeof p->clear_rl);
}

uint32_t hal_lcm_rejected_total(const hal_lcm_t *p)
{
    return p->rej_decode + p->rej_nonfinite + p->rej_kind + p->rej_range + p->rej_stale +
           p->rej_order + p->rej_seq + p->rej_overflow;
}

static const char *const g_rej_msg[HAL_LCM_N_REJ] = {
    "lcm: fixations rejected (decode)",    "lcm: fixations rejected (non-finite)",
    "lcm: fixations rejected (kind)",      "lcm: fixations rejected (range)",
    "lcm: fixations rejected (stale)",     "lcm: fixations rejected (order)",
    "lcm: fixations rejected (seq jump)",
    "lcm: fixations rejected (overflow)",  "lcm: pump errors",
};

/* Count one rejection of reason r: its counter, the next poll's *rejected, the log's limiter. */
static void reject(hal_lcm_t *p, hal_lcm_rej_t r, int64_t now_us)
{
    uint32_t *const cnt[HAL_LCM_N_REJ] = {
        &p->rej_decode, &p->rej_nonfinite, &p->rej_kind,     &p->rej_range,  &p->rej_stale,
        &p->rej_order,  &p->rej_seq,       &p->rej_overflow, &p->pump_errors};
    (*cnt[r])++;
    if (r != HAL_LCM_REJ_PUMP)
        p->rejected_unreported++;
    (void)hal_log_rl_event(&p->rl[r], p->log, HAL_LOG_WARN, g_rej_msg[r], now_us,
                           (int64_t)p->cfg.log_interval_us);
}

/* Age: |now - utime| <= max_age (utime on CLOCK_MONOTONIC); off when max_age is 0. */
static int too_old(const hal_lcm_t *p, int64_t utime, int64_t now_us)
{
    if (p->cfg.max_age_us == 0u)
        return 0;
    /* compared against now +- max_age: utime is the sender's, any int64 (no overflow) */
    int64_t max = (int64_t)p->cfg.max_age_us;
    return utime < now_us - max || utime > now_us + max;
}

/* Order: seq - last <= 0 (wrapping 32-bit difference, as the core's check). */
static int seq_behind(const hal_lcm_t *p, uint32_t seq)
{
    return p->have_last && p->cfg.max_seq_rate != 0u && (int32_t)(seq - p->last_seq) <= 0;
}

/* Seq jump: seq - last > slack + rate * (now - last_rx) / 1 s (wrapping 32-bit difference). */
static int seq_jumps(const hal_lcm_t *p, uint32_t seq, int64_t now_us)
{
    if (!p->have_last || p->cfg.max_seq_rate == 0u)
        return 0;
    int32_t ahead = (int32_t)(seq - p->last_seq);
    int64_t dt = now_us - p->last_rx_us;
    if (dt < 0)
        dt = 0;
    int64_t allowed = (int64_t)p->cfg.seq_slack + dt / 1000 * (int64_t)p->cfg.max_seq_rate / 1000;
    return (int64_t)ahead > allowed;
}

/* One raw DEVREACH_FIXATION message: decode (no print), convert, check, queue. */
static void on_fixation_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    hal_lcm_t *p = user;
    int64_t now = hal_clock_posix_now_us64();
    p->received++;
    devreach_fixation_t m;
    memset(&m, 0, sizeof m);
    int size = rbuf->data_size > (uint32_t)INT32_MAX ? -1 : (int)rbuf->data_size;
    int n = size < 0 ? -1 : devreach_fixation_t_decode(rbuf->data, 0, size, &m);
    if (n < 0 || n != size) { /* wrong fingerprint, short, or bytes left over */
        if (n >= 0)
            devreach_fixation_t_decode_cleanup(&m);
        reject(p, HAL_LCM_REJ_DECODE, now);
        return;
    }
    hal_fixation_t f;
    int rc = hal_lcm_fixation_from_msg(&f, &m);
    devreach_fixation_t_decode_cleanup(&m);
    if (rc != HAL_LCM_OK) {
        reject(p, rc == HAL_LCM_ENONFINITE ? HAL_LCM_REJ_NONFINITE
                  : rc == HAL_LCM_EKIND    ? HAL_LCM_REJ_KIND
                                           : HAL_LCM_REJ_RANGE,
               now);
        return;
    }
    if (too_old(p, m.utime, now)) {
        reject(p, HAL_LCM_REJ_STALE, now);
        return;
    }
    if (seq_behind(p, f.seq)) {
        reject(p, HAL_LCM_REJ_ORDER, now);
        return;
    }
    if (seq_jumps(p, f.seq, now)) {
        reject(p, HAL_LCM_REJ_SEQ, now);
        return;
    }
    if (p->count >= HAL_LCM_FIXQ_LEN) {
        reject(p, HAL_LCM_REJ_OVERFLOW, now);
        return;
    }
    p->have_last = 1;
    p->last_seq = f.seq;
    p->last_rx_us = now;
    p->q[(p->head + p->count) % HAL_LCM_FIXQ_LEN] = f;
    p->count++;
}

int hal_lcm_operator_clear_from_msg(uint8_t *joints, const devreach_operator_clear_t *m)
{
    uint8_t mask = (uint8_t)m->joints;
    if (mask == 0u || m->joints == DEVREACH_OPERATOR_CLEAR_T_ALL) {
        *joints = 0xFFu;
        return HAL_LCM_OK;
    }
    if (mask & (uint8_t)~(uint8_t)((1u << DR_N_JOINTS) - 1u))
        return HAL_LCM_ERANGE;
    *joints = mask;
    return HAL_LCM_OK;
}

/* One raw DEVREACH_OPERATOR_CLEAR message: decode (no print), check, remember. */
static void on_clear_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    hal_lcm_t *p = user;
    int64_t now = hal_clock_posix_now_us64();
    p->clear_received++;
    devreach_operator_clear_t m;
    memset(&m, 0, sizeof m);
    int size = rbuf->data_size > (uint32_t)INT32_MAX ? -1 : (int)rbuf->data_size;
    int n = size < 0 ? -1 : devreach_operator_clear_t_decode(rbuf->data, 0, size, &m);
    uint8_t joints = 0;
    if (n < 0 || n != size || hal_lcm_operator_clear_from_msg(&joints, &m) != HAL_LCM_OK ||
        too_old(p, m.utime, now)) {
        if (n >= 0)
            devreach_operator_clear_t_decode_cleanup(&m);
        p->clear_rejected++;
        (void)hal_log_rl_event(&p->clear_rl, p->log, HAL_LOG_WARN,
                               "lcm: operator clears rejected", now,
                               (int64_t)p->cfg.log_interval_us);
        return;
    }
    devreach_operator_clear_t_decode_cleanup(&m);
    if (p->log)
        hal_log(p->log, HAL_LOG_WARN, "lcm: operator clear received (joints mask)",
                (int32_t)joints);
    p->clear_pending = 1;
    p->clear_joints |= joints;
}

int hal_lcm_enable_operator_clear(hal_lcm_t *p)
{
    if (!p->lcm)
        return HAL_EIO;
    if (p->sub_clear)
        return HAL_OK;
    p->sub_clear = lcm_subscribe(p->lcm, HAL_LCM_CH_OPERATOR_CLEAR, on_clear_raw, p);
    return p->sub_clear ? HAL_OK : HAL_EIO;
}

int hal_lcm_take_operator_clear(hal_lcm_t *p, uint8_t *joints)
{
    if (!p->clear_pending)
        return 0;
    *joints = p->clear_joints;
    p->clear_pending = 0;
    p->clear_joints = 0;
    return 1;
}

/* A failed wait or lcm_handle: counted and logged (rate-limited); HAL_EIO unless some message
 * was already handled in this pump. */
static int pump_failed(hal_lcm_t *p, int n)
{
    reject(p, HAL_LCM_REJ_PUMP, hal_clock_posix_now_us64());
    return n > 0 ? n : HAL_EIO;
}

int hal_lcm_pump(hal_lcm_t *p, int timeout_ms)
{
    if (!p->lcm)
        return HAL_EIO;
    int fd = lcm_get_fileno(p->lcm);
    if (fd < 0)
        return pump_failed(p, 0);
    if (timeout_ms < 0)
        timeout_ms = 0;
    const int64_t deadline = hal_clock_posix_now_us64() + (int64_t)timeout_ms * 1000;
    int n = 0, interrupted = 0;
    for (;;) {
        int wait_ms = 0;
        if (n == 0) {
            int64_t left = deadline - hal_clock_posix_now_us64();
            wait_ms = left > 0 ? (int)((left + 999) / 1000) : 0;
        }
        struct pollfd pfd = {.fd = fd, .events = POLLIN, .revents = 0};
        int rc = poll(&pfd, 1, wait_ms);
        if (rc < 0) {
            if (errno == EINTR && interrupted < HAL_LCM_EINTR_MAX) {
                /* a signal (libFuzzer's SIGALRM, SIGCHLD, a profiler): not the input's fault */
                interrupted++;
                p->pump_interrupted++;
                continue;
            }
            return errno == EINTR ? n : pump_failed(p, n);
        }
        if (rc == 0)
            return n;
        if (!(pfd.revents & POLLIN))
            return pump_failed(p, n); /* POLLERR, POLLHUP, POLLNVAL */
        if (lcm_handle(p->lcm) < 0)
            return pump_failed(p, n);
        n++;
        if (n >= HAL_LCM_PUMP_MAX)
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
    hal_lcm_cfg_default(&p->cfg);
    p->log = hal_log_stderr_init(&p->log_stderr, program_invocation_short_name, HAL_LOG_WARN);
    p->lcm = lcm_create(url);
    if (!p->lcm)
        return HAL_EIO;
    p->sub = lcm_subscribe(p->lcm, HAL_LCM_CH_FIXATION, on_fixation_raw, p);
    if (!p->sub) {
        lcm_destroy(p->lcm);
        p->lcm = NULL;
        return HAL_EIO;
    }
    /* LCM keeps 30 unhandled messages per subscription by default; allow bursts */
    (void)lcm_subscription_set_queue_capacity(p->sub, HAL_LCM_SUB_QUEUE);
    return HAL_OK;
}

void hal_lcm_close(hal_lcm_t *p)
{
    if (p->lcm) {
        if (p->sub)
            lcm_unsubscribe(p->lcm, p->sub);
        if (p->sub_clear)
            lcm_unsubscribe(p->lcm, p->sub_clear);
        lcm_destroy(p->lcm);
    }
    p->lcm = NULL;
    p->sub = NULL;
    p->sub_clear = NULL;
}
