/* can_head.c: fixations and telemetry as devreach CAN frames (see can_head.h). */
#include "hal/cortexm/can_head.h"

#include "firmware/can/frames.h"

void hal_cm_head_init(hal_cm_head_t *h, hal_can_t *lower, hal_clock_t *clock)
{
    *h = (hal_cm_head_t){ 0 };
    h->lower = lower;
    h->clock = clock;
    h->seq_state = 0xFFFFFFFFu;
}

static void take_fixation(hal_cm_head_t *h, const hal_can_frame_t *f)
{
    hal_fixation_t fx;
    dr_us_t now = h->clock ? hal_clock_now_us(h->clock) : 0u;
    uint32_t seq = h->seq_state;
    if (dr_frm_fix_decode(&fx, f, now, &seq) != DR_CAN_OK) {
        h->fix_rejected++;
        return;
    }
    if (h->q_head - h->q_tail >= HAL_CM_HEAD_FIXQ) {
        h->fix_rejected++; /* the application is not polling: drop the newest */
        return;
    }
    h->seq_state = seq;
    h->q[h->q_head % HAL_CM_HEAD_FIXQ] = fx;
    h->q_head++;
    h->fix_frames++;
}

static int head_recv(void *ctx, hal_can_frame_t *f)
{
    hal_cm_head_t *h = ctx;
    for (;;) {
        int rc = hal_can_recv(h->lower, f);
        if (rc <= 0)
            return rc;
        if (!(f->flags & (HAL_CAN_EFF | HAL_CAN_ERR)) && f->id == dr_msg_can_id(DR_MSG_HEAD_FIXATION, 0))
            take_fixation(h, f);
        else
            return 1;
    }
}

static int head_send(void *ctx, const hal_can_frame_t *f)
{
    hal_cm_head_t *h = ctx;
    return hal_can_send(h->lower, f);
}

static int head_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned n)
{
    hal_cm_head_t *h = ctx;
    if (n == 0u)
        return hal_can_set_filters(h->lower, filters, 0u);
    /* the application's filters plus the head fixation id */
    hal_can_filter_t all[16];
    if (n + 1u > sizeof all / sizeof all[0])
        return HAL_EINVAL;
    for (unsigned i = 0; i < n; i++)
        all[i] = filters[i];
    all[n].id = dr_msg_can_id(DR_MSG_HEAD_FIXATION, 0);
    all[n].mask = 0x7FFu;
    return hal_can_set_filters(h->lower, all, n + 1u);
}

static hal_can_state_t head_state(void *ctx, hal_can_stats_t *stats)
{
    hal_cm_head_t *h = ctx;
    return hal_can_state(h->lower, stats);
}

static void head_poll_can(void *ctx, dr_us_t now_us)
{
    hal_cm_head_t *h = ctx;
    hal_can_poll(h->lower, now_us);
}

static const hal_can_ops_t head_can_ops = {
    .send = head_send,
    .recv = head_recv,
    .set_filters = head_set_filters,
    .state = head_state,
    .poll = head_poll_can,
};

hal_can_t hal_cm_head_can(hal_cm_head_t *h)
{
    return (hal_can_t){ .ops = &head_can_ops, .ctx = h };
}

static int fix_poll(void *ctx, hal_fixation_t *out, uint32_t *rejected)
{
    hal_cm_head_t *h = ctx;
    if (rejected && h->fix_rejected != h->fix_reported) {
        *rejected += h->fix_rejected - h->fix_reported;
        h->fix_reported = h->fix_rejected;
    }
    if (h->q_head == h->q_tail)
        return 0;
    *out = h->q[h->q_tail % HAL_CM_HEAD_FIXQ];
    h->q_tail++;
    return 1;
}

static const hal_fix_ops_t head_fix_ops = { .poll = fix_poll };

hal_fix_t hal_cm_head_fix(hal_cm_head_t *h)
{
    return (hal_fix_t){ .ops = &head_fix_ops, .ctx = h };
}

static int send_counted(hal_cm_head_t *h, const hal_can_frame_t *f)
{
    int rc = hal_can_send(h->lower, f);
    if (rc == HAL_OK)
        h->tlm_sent++;
    else
        h->tlm_dropped++;
    return rc;
}

static int tlm_gaze(void *ctx, uint8_t look_at, uint32_t seq)
{
    hal_cm_head_t *h = ctx;
    hal_can_frame_t f;
    if (look_at > HAL_GAZE_HAND || dr_frm_gaze_encode(&f, look_at, seq) < 0)
        return HAL_EINVAL; /* the encoder would clamp it: refuse instead */
    return send_counted(h, &f);
}

static int tlm_status(void *ctx, const hal_arm_status_t *s)
{
    hal_cm_head_t *h = ctx;
    hal_can_frame_t f[4];
    dr_frm_ctrl_hb_t hb = { .mode = s->mode, .phase = s->phase, .faults = s->faults,
                            .trials = s->trials };
    if (dr_frm_ctrl_hb_encode(&f[0], &hb) < 0 || dr_frm_status_encode(&f[1], s) < 0)
        return HAL_EINVAL;
    int rc = HAL_OK;
    for (unsigned i = 0; i < 4u; i++) {
        int r = send_counted(h, &f[i]);
        if (r != HAL_OK)
            rc = r;
    }
    return rc;
}

static int tlm_trial(void *ctx, const hal_trial_t *t)
{
    hal_cm_head_t *h = ctx;
    (void)t;
    h->tlm_unsupported++;
    return HAL_OK;
}

static int tlm_cell(void *ctx, const hal_map_cell_t *c)
{
    hal_cm_head_t *h = ctx;
    (void)c;
    h->tlm_unsupported++;
    return HAL_OK;
}

static const hal_tlm_ops_t head_tlm_ops = {
    .gaze_request = tlm_gaze,
    .arm_status = tlm_status,
    .trial = tlm_trial,
    .map_cell = tlm_cell,
};

hal_tlm_t hal_cm_head_tlm(hal_cm_head_t *h)
{
    return (hal_tlm_t){ .ops = &head_tlm_ops, .ctx = h };
}
