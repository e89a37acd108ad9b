/* test_log_stderr.c: hal/linux/log_stderr.c's rate limiter (hal_log_rl_event) on explicit
 * times: the first event writes a line, then at most one line per interval with the count of
 * the events since the previous line; nothing is lost from the totals. */
#include <string.h>

#include "hal/linux/log_stderr.h"
#include "tests/testlib.h"

typedef struct {
    int lines;
    int32_t values[16];
} cap_t;

static void cap_write(void *ctx, hal_log_level_t level, const char *msg, int32_t value)
{
    (void)level;
    (void)msg;
    cap_t *c = ctx;
    if (c->lines < 16)
        c->values[c->lines] = value;
    c->lines++;
}

static const hal_log_ops_t g_ops = {.write = cap_write};

int main(void)
{
    cap_t cap;
    memset(&cap, 0, sizeof cap);
    hal_log_t log = {&g_ops, &cap};
    hal_log_rl_t rl;
    memset(&rl, 0, sizeof rl);
    const int64_t s = 1000000;
    /* 1000 events in the first 0.999 s: one line (the first event, count 1) */
    for (int i = 0; i < 1000; i++)
        (void)hal_log_rl_event(&rl, &log, HAL_LOG_WARN, "x", 5 * s + i * 999, s);
    CHECK_EQ(cap.lines, 1);
    CHECK_EQ(cap.values[0], 1);
    /* at 1 s after that line: one line with the 999 since, plus this one */
    CHECK_EQ(hal_log_rl_event(&rl, &log, HAL_LOG_WARN, "x", 6 * s, s), 1);
    CHECK_EQ(cap.lines, 2);
    CHECK_EQ(cap.values[1], 1000);
    /* a quiet minute, then one event: a line at once, count 1 */
    CHECK_EQ(hal_log_rl_event(&rl, &log, HAL_LOG_WARN, "x", 66 * s, s), 1);
    CHECK_EQ(cap.values[2], 1);
    /* a flood of 10^6 events over 10 s: 10 lines at most, the counts add up */
    int64_t sum = 0;
    int before = cap.lines;
    for (int i = 0; i < 1000000; i++)
        (void)hal_log_rl_event(&rl, &log, HAL_LOG_WARN, "x", 66 * s + 1 + (int64_t)i * 10, s);
    CHECK(cap.lines - before <= 10);
    for (int i = before; i < cap.lines && i < 16; i++)
        sum += cap.values[i];
    CHECK_EQ(sum + rl.pending, 1000000);
    CHECK_EQ(rl.events, 1002u + 1000000u);
    CHECK_EQ(rl.lines, (uint32_t)cap.lines);
    /* a NULL log: counted, nothing written */
    hal_log_rl_t r2;
    memset(&r2, 0, sizeof r2);
    CHECK_EQ(hal_log_rl_event(&r2, NULL, HAL_LOG_WARN, "x", 0, s), 1);
    CHECK_EQ(r2.events, 1u);
    /* a clock that went back does not silence the lines until it catches up: a line, then
     * the interval from there */
    CHECK_EQ(hal_log_rl_event(&r2, NULL, HAL_LOG_WARN, "x", -5 * s, s), 1);
    CHECK_EQ(hal_log_rl_event(&r2, NULL, HAL_LOG_WARN, "x", -5 * s + 10, s), 0);
    CHECK_EQ(r2.lines, 2u);
    return dr_test_end();
}
