/* log.h: the log contract: short constant messages with one integer, no printf in firmware.
 * Ports: hal/linux/log_stderr.c, hal/inproc (buffer), hal/cortexm (semihosting or ITM). */
#ifndef HAL_LOG_H
#define HAL_LOG_H

#include <stdint.h>

typedef enum { HAL_LOG_DEBUG = 0, HAL_LOG_INFO = 1, HAL_LOG_WARN = 2, HAL_LOG_ERROR = 3 } hal_log_level_t;

typedef struct hal_log_ops {
    /* Write one line: msg is a constant string, value an integer shown after it. */
    void (*write)(void *ctx, hal_log_level_t level, const char *msg, int32_t value);
} hal_log_ops_t;

typedef struct hal_log {
    const hal_log_ops_t *ops;
    void *ctx;
} hal_log_t;

/* Log one line; a NULL log is allowed and drops it. */
static inline void hal_log(hal_log_t *l, hal_log_level_t level, const char *msg, int32_t value)
{
    if (l && l->ops && l->ops->write)
        l->ops->write(l->ctx, level, msg, value);
}

#endif
