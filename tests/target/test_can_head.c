/* test_can_head.c (label unit): the Cortex-M port's CAN head port (hal/cortexm/can_head.c) on
 * the host, over a fake CAN port: head fixations are taken out of the receive path into the
 * fixation queue, everything else passes; rejections and overflows are counted and reported;
 * gaze requests and status go out as devreach frames. */
#include <string.h>

#include "firmware/can/frames.h"
#include "hal/cortexm/can_head.h"
#include "tests/testlib.h"

typedef struct {
    hal_can_frame_t rx[64];
    unsigned rx_n, rx_i;
    hal_can_frame_t tx[64];
    unsigned tx_n;
    int tx_fail;
    hal_can_filter_t filters[16];
    unsigned n_filters;
    unsigned polls;
} fake_t;

static int f_send(void *ctx, const hal_can_frame_t *f)
{
    fake_t *k = ctx;
    if (k->tx_fail || k->tx_n >= 64u)
        return HAL_EAGAIN;
    k->tx[k->tx_n++] = *f;
    return HAL_OK;
}
static int f_recv(void *ctx, hal_can_frame_t *f)
{
    fake_t *k = ctx;
    if (k->rx_i >= k->rx_n)
        return 0;
    *f = k->rx[k->rx_i++];
    return 1;
}
static int f_filters(void *ctx, const hal_can_filter_t *f, unsigned n)
{
    fake_t *k = ctx;
    if (n > 16u)
        return HAL_EINVAL;
    memcpy(k->filters, f, n * sizeof *f);
    k->n_filters = n;
    return HAL_OK;
}
static hal_can_state_t f_state(void *ctx, hal_can_stats_t *s)
{
    (void)ctx;
    if (s)
        memset(s, 0, sizeof *s);
    return HAL_CAN_PASSIVE;
}
static void f_poll(void *ctx, dr_us_t now)
{
    (void)now;
    ((fake_t *)ctx)->polls++;
}
static const hal_can_ops_t fake_ops = { f_send, f_recv, f_filters, f_state, f_poll };

static dr_us_t fake_now = 5000;
static dr_us_t c_now(void *ctx)
{
    (void)ctx;
    return fake_now;
}
static const hal_clock_ops_t clock_ops = { c_now, 0 };

static hal_can_frame_t fixation_frame(uint8_t kind, uint32_t seq, int32_t pan)
{
    hal_fixation_t fx = { .t_us = 0, .seq = seq, .kind = kind, .pan = pan, .tilt = -50000,
                          .confidence = 60000 };
    hal_can_frame_t f;
    CHECK(dr_frm_fix_encode(&f, &fx) >= 0);
    return f;
}

int main(void)
{
    static fake_t k;
    hal_can_t lower = { &fake_ops, &k };
    hal_clock_t clk = { &clock_ops, 0 };
    static hal_cm_head_t h;
    hal_cm_head_init(&h, &lower, &clk);
    hal_can_t can = hal_cm_head_can(&h);
    hal_fix_t fix = hal_cm_head_fix(&h);
    hal_tlm_t tlm = hal_cm_head_tlm(&h);

    /* receive path: driver frames pass, fixations are diverted, a bad one is counted */
    hal_can_frame_t drv = { .id = 0x009, .dlc = 8, .flags = 0, .data = { 1, 2, 3, 4, 5, 6, 7, 8 } };
    k.rx[k.rx_n++] = fixation_frame(HAL_FIX_TARGET, 1, 20000);
    k.rx[k.rx_n++] = drv;
    hal_can_frame_t bad = fixation_frame(HAL_FIX_HAND, 2, 0);
    bad.dlc = 5;
    k.rx[k.rx_n++] = bad;
    k.rx[k.rx_n++] = fixation_frame(HAL_FIX_HAND, 2, -30000);
    hal_can_frame_t ext = fixation_frame(HAL_FIX_HAND, 3, 0);
    ext.flags = HAL_CAN_EFF; /* same id, 29-bit: not a head frame, passed on */
    k.rx[k.rx_n++] = ext;

    hal_can_frame_t got;
    CHECK_EQ(hal_can_recv(&can, &got), 1);
    CHECK_EQ(got.id, 0x009);
    CHECK_EQ(got.data[7], 8);
    CHECK_EQ(hal_can_recv(&can, &got), 1);
    CHECK_EQ(got.flags, HAL_CAN_EFF);
    CHECK_EQ(hal_can_recv(&can, &got), 0);
    CHECK_EQ(h.fix_frames, 2);
    CHECK_EQ(h.fix_rejected, 1);

    hal_fixation_t fx;
    uint32_t rejected = 0;
    CHECK_EQ(hal_fix_poll(&fix, &fx, &rejected), 1);
    CHECK_EQ(rejected, 1);
    CHECK_EQ(fx.kind, HAL_FIX_TARGET);
    CHECK_EQ(fx.seq, 1);
    CHECK_EQ(fx.t_us, 5000);
    CHECK(fx.pan > 19990 && fx.pan < 20010); /* 1e-4 rad resolution */
    CHECK_EQ(hal_fix_poll(&fix, &fx, &rejected), 1);
    CHECK_EQ(fx.kind, HAL_FIX_HAND);
    CHECK_EQ(fx.seq, 2);
    CHECK_EQ(rejected, 1); /* reported once */
    CHECK_EQ(hal_fix_poll(&fix, &fx, &rejected), 0);

    /* overflow: more fixations than the queue holds, nobody polling */
    k.rx_n = k.rx_i = 0;
    for (unsigned i = 0; i < HAL_CM_HEAD_FIXQ + 3u; i++)
        k.rx[k.rx_n++] = fixation_frame(HAL_FIX_TARGET, 3u + i, (int32_t)(1000 * i));
    CHECK_EQ(hal_can_recv(&can, &got), 0);
    CHECK_EQ(h.fix_frames, 2u + HAL_CM_HEAD_FIXQ);
    CHECK_EQ(h.fix_rejected, 4);
    unsigned n = 0;
    uint32_t last = 0;
    while (hal_fix_poll(&fix, &fx, &rejected) == 1) {
        CHECK(fx.seq > last);
        last = fx.seq;
        n++;
    }
    CHECK_EQ(n, HAL_CM_HEAD_FIXQ);
    CHECK_EQ(rejected, 4);

    /* filters: the app's plus the head fixation id; none means accept all */
    hal_can_filter_t fl[2] = { { 0x000, 0x7E0 }, { 0x020, 0x7E0 } };
    CHECK_EQ(hal_can_set_filters(&can, fl, 2), HAL_OK);
    CHECK_EQ(k.n_filters, 3);
    CHECK_EQ(k.filters[2].id, dr_msg_can_id(DR_MSG_HEAD_FIXATION, 0));
    CHECK_EQ(k.filters[2].mask, 0x7FF);
    CHECK_EQ(hal_can_set_filters(&can, fl, 0), HAL_OK);
    CHECK_EQ(k.n_filters, 0);
    hal_can_filter_t many[16] = { { 0, 0 } };
    CHECK_EQ(hal_can_set_filters(&can, many, 16), HAL_EINVAL);
    CHECK_EQ(hal_can_state(&can, 0), HAL_CAN_PASSIVE);
    hal_can_poll(&can, 1);
    CHECK_EQ(k.polls, 1);
    CHECK_EQ(hal_can_send(&can, &drv), HAL_OK);
    CHECK_EQ(k.tx_n, 1);

    /* telemetry out */
    k.tx_n = 0;
    CHECK_EQ(hal_tlm_gaze_request(&tlm, HAL_GAZE_HAND, 77), HAL_OK);
    CHECK_EQ(k.tx_n, 1);
    uint8_t look;
    uint32_t seq;
    CHECK_EQ(dr_frm_gaze_decode(&look, &seq, &k.tx[0]), DR_CAN_OK);
    CHECK_EQ(look, HAL_GAZE_HAND);
    CHECK_EQ(seq, 77);
    hal_arm_status_t s;
    memset(&s, 0, sizeof s);
    s.mode = 2;
    s.phase = 1;
    s.trials = 9;
    s.q[0] = 65536;
    CHECK_EQ(hal_tlm_arm_status(&tlm, &s), HAL_OK);
    CHECK_EQ(k.tx_n, 5);
    dr_frm_ctrl_hb_t hb;
    CHECK_EQ(dr_frm_ctrl_hb_decode(&hb, &k.tx[1]), DR_CAN_OK);
    CHECK_EQ(hb.mode, 2);
    CHECK_EQ(hb.trials, 9);
    hal_arm_status_t back;
    memset(&back, 0, sizeof back);
    CHECK_EQ(dr_frm_status_decode(&back, &k.tx[2]), DR_CAN_OK);
    CHECK(back.q[0] > 65530 && back.q[0] < 65542);
    CHECK_EQ(h.tlm_sent, 5);
    k.tx_fail = 1;
    CHECK_EQ(hal_tlm_gaze_request(&tlm, HAL_GAZE_TARGET, 78), HAL_EAGAIN);
    CHECK_EQ(h.tlm_dropped, 1);
    CHECK_EQ(hal_tlm_gaze_request(&tlm, 5, 79), HAL_EINVAL); /* not a gaze kind */
    hal_trial_t t = { 0 };
    hal_map_cell_t c = { 0 };
    CHECK_EQ(hal_tlm_trial(&tlm, &t), HAL_OK);
    CHECK_EQ(hal_tlm_map_cell(&tlm, &c), HAL_OK);
    CHECK_EQ(h.tlm_unsupported, 2);
    return dr_test_end();
}
