/* log_stderr.h: hal/linux's log: one line per message on stderr,
 * "devreach-fw: [warn] can: bus-off 1", from a minimum level. */
#ifndef HAL_LINUX_LOG_STDERR_H
#define HAL_LINUX_LOG_STDERR_H

#include "hal/log.h"

typedef struct {
    const char *prog;     /* prefix, e.g. "devreach-fw" */
    int min_level;        /* hal_log_level_t */
    hal_log_t log;        /* ops + ctx = this object */
} hal_log_stderr_t;

/* Returns &l->log. */
hal_log_t *hal_log_stderr_init(hal_log_stderr_t *l, const char *prog, hal_log_level_t min_level);

#endif
