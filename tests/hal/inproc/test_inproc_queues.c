/* test_inproc_queues.c: hal/inproc clock_sim.c, fixq.c, tlmq.c and log_buf.c: FIFO order,
 * full-queue behaviour and counters, callbacks, simulated time. */
#include <string.h>

#include "hal/inproc/inproc.h"
#include "tests/testlib.h"

static unsigned g_gaze_cb;
static uint8_t g_gaze_last;
static void on_gaze(void *user, uint8_t look_at, uint32_t seq)
{
    (void)seq;
    CHECK(user == &g_gaze_cb);
    g_gaze_cb++;
    g_gaze_last = look_at;
}

int main(void)
{
    /* clock */
    hal_clock_sim_t cs;
    hal_clock_t *clk = hal_clock_sim_init(&cs, 100);
    CHECK_EQ(hal_clock_now_us(clk), 100u);
    hal_clock_sim_advance(&cs, 900);
    CHECK_EQ(hal_clock_now_us(clk), 1000u);
    CHECK_EQ(hal_clock_wait_until(clk, 5000), HAL_OK);
    CHECK_EQ(hal_clock_now_us(clk), 5000u);
    CHECK_EQ(hal_clock_wait_until(clk, 10), HAL_OK); /* never back */
    CHECK_EQ(hal_clock_now_us(clk), 5000u);
    hal_clock_sim_set(&cs, 0xFFFFFFF0u);
    CHECK_EQ(hal_clock_wait_until(clk, 16), HAL_OK); /* across the wrap */
    CHECK_EQ(hal_clock_now_us(clk), 16u);

    /* fixq */
    static hal_fixq_t fq;
    hal_fix_t *fix = hal_fixq_init(&fq);
    hal_fixation_t fx = {0}, out;
    uint32_t rej = 0;
    CHECK_EQ(hal_fix_poll(fix, &out, &rej), 0);
    for (uint32_t i = 0; i < HAL_FIXQ_LEN + 3; i++) {
        fx.seq = i;
        CHECK_EQ(hal_fixq_push(&fq, &fx), i < HAL_FIXQ_LEN ? HAL_OK : HAL_EAGAIN);
    }
    CHECK_EQ(fq.dropped, 3u);
    CHECK_EQ(hal_fixq_pending(&fq), HAL_FIXQ_LEN);
    for (uint32_t i = 0; i < HAL_FIXQ_LEN; i++) {
        CHECK_EQ(hal_fix_poll(fix, &out, &rej), 1);
        CHECK_EQ(out.seq, i);
    }
    CHECK_EQ(hal_fix_poll(fix, &out, NULL), 0);
    CHECK_EQ(rej, 0u);

    /* tlmq */
    static hal_tlmq_t tq;
    hal_tlmq_callbacks_t cb = {.on_gaze = on_gaze, .user = &g_gaze_cb};
    hal_tlm_t *tlm = hal_tlmq_init(&tq, &cb);
    CHECK_EQ(hal_tlm_gaze_request(tlm, HAL_GAZE_HAND, 5), HAL_OK);
    CHECK_EQ(g_gaze_cb, 1u);
    CHECK_EQ(g_gaze_last, HAL_GAZE_HAND);
    hal_tlmq_gaze_t gz;
    CHECK_EQ(hal_tlmq_pop_gaze(&tq, &gz), 1);
    CHECK_EQ(gz.seq, 5u);
    CHECK_EQ(hal_tlmq_pop_gaze(&tq, &gz), 0);
    hal_arm_status_t st = {.trials = 9};
    CHECK_EQ(hal_tlm_arm_status(tlm, &st), HAL_OK);
    CHECK_EQ(tq.last_status.trials, 9u);
    hal_trial_t tr = {0}, tr2;
    for (uint32_t i = 0; i < HAL_TLMQ_TRIAL_LEN + 2; i++) {
        tr.trial = i;
        CHECK_EQ(hal_tlm_trial(tlm, &tr), HAL_OK);
    }
    CHECK_EQ(tq.overwritten, 2u);
    CHECK_EQ(hal_tlmq_pop_trial(&tq, &tr2), 1);
    CHECK_EQ(tr2.trial, 2u); /* the two oldest were overwritten */
    hal_map_cell_t cell = {.index = 77, .visits = 3}, c2;
    CHECK_EQ(hal_tlm_map_cell(tlm, &cell), HAL_OK);
    CHECK_EQ(hal_tlmq_pop_cell(&tq, &c2), 1);
    CHECK_EQ(c2.index, 77);
    CHECK_EQ(tq.n_cells, 1u);
    hal_tlmq_init(&tq, NULL); /* no callbacks is fine */
    CHECK_EQ(hal_tlm_gaze_request(&tq.tlm, 0, 1), HAL_OK);

    /* log */
    static hal_log_buf_t lb;
    hal_log_t *log = hal_log_buf_init(&lb, -1);
    for (int i = 0; i < (int)HAL_LOG_BUF_LEN + 10; i++)
        hal_log(log, HAL_LOG_INFO, i & 1 ? "odd line" : "even line", i);
    CHECK_EQ(lb.total, HAL_LOG_BUF_LEN + 10);
    CHECK_EQ(lb.count, HAL_LOG_BUF_LEN);
    CHECK_EQ(hal_log_buf_count(&lb, "odd"), HAL_LOG_BUF_LEN / 2);
    hal_log(NULL, HAL_LOG_ERROR, "dropped", 0); /* a NULL log is allowed */
    return dr_test_end();
}
