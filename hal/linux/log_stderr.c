/* log_stderr.c: log lines on stderr and the rate limiter (see log_stderr.h). */
#include "hal/linux/log_stderr.h"

#include <stdio.h>

static void stderr_write(void *ctx, hal_log_level_t level, const char *msg, int32_t value)
{
    static const char *const names[] = {"debug", "info", "warn", "error"};
    hal_log_stderr_t *l = ctx;
    if ((int)level < l->min_level)
        return;
    fprintf(stderr, "%s: [%s] %s %d\n", l->prog ? l->prog : "devreach",
            (unsigned)level < 4u ? names[level] : "?", msg ? msg : "", (int)value);
}

static const hal_log_ops_t g_stderr_ops = {.write = stderr_write};

hal_log_t *hal_log_stderr_init(hal_log_stderr_t *l, const char *prog, hal_log_level_t min_level)
{
    l->prog = prog;
    l->min_level = (int)min_level;
    l->log.ops = &g_stderr_ops;
    l->log.ctx = l;
    return &l->log;
}

/* A line when never written, now - last >= interval or now < last; the count since the last
 * line. */
int hal_log_rl_event(hal_log_rl_t *rl, hal_log_t *log, hal_log_level_t level, const char *msg,
                     int64_t now_us, int64_t interval_us)
{
    rl->events++;
    if (rl->pending < UINT32_MAX)
        rl->pending++;
    if (rl->started && now_us >= rl->last_line_us && now_us - rl->last_line_us < interval_us)
        return 0; /* (a clock that went back writes a line and starts over from there) */
    hal_log(log, level, msg, rl->pending > (uint32_t)INT32_MAX ? INT32_MAX : (int32_t)rl->pending);
    rl->started = 1;
    rl->last_line_us = now_us;
    rl->pending = 0;
    rl->lines++;
    return 1;
}
