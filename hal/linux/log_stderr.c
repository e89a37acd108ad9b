/* log_stderr.c: log lines on stderr (see log_stderr.h). */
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
