/* log_buf.c: ring of log lines (see log_buf.h). */
#include "hal/inproc/log_buf.h"

#include <stdio.h>
#include <string.h>

static const char *const g_level_names[] = {"debug", "info", "warn", "error"};

static void buf_write(void *ctx, hal_log_level_t level, const char *msg, int32_t value)
{
    hal_log_buf_t *b = ctx;
    unsigned s;
    if (b->count < HAL_LOG_BUF_LEN) {
        s = (b->head + b->count++) % HAL_LOG_BUF_LEN;
    } else {
        s = b->head;
        b->head = (b->head + 1u) % HAL_LOG_BUF_LEN;
    }
    b->lines[s].level = (uint8_t)level;
    b->lines[s].msg = msg ? msg : "";
    b->lines[s].value = value;
    b->total++;
    if (b->echo_level >= 0 && (int)level >= b->echo_level)
        fprintf(stderr, "[%s] %s %d\n", (unsigned)level < 4u ? g_level_names[level] : "?",
                msg ? msg : "", (int)value);
}

static const hal_log_ops_t g_log_buf_ops = {.write = buf_write};

hal_log_t *hal_log_buf_init(hal_log_buf_t *b, int echo_level)
{
    memset(b, 0, sizeof *b);
    b->echo_level = echo_level;
    b->log.ops = &g_log_buf_ops;
    b->log.ctx = b;
    return &b->log;
}

unsigned hal_log_buf_count(const hal_log_buf_t *b, const char *needle)
{
    unsigned n = 0;
    for (unsigned i = 0; i < b->count; i++)
        if (strstr(b->lines[(b->head + i) % HAL_LOG_BUF_LEN].msg, needle))
            n++;
    return n;
}
