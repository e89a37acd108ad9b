/* log_stderr.h: hal/linux's log: one line per message on stderr,
 * "devreach-fw: [warn] can: bus-off 1", from a minimum level; and a rate limiter for events
 * that outside input can repeat at any rate (malformed LCM messages, a flooder):
 *
 *   static hal_log_rl_t rl;                                // one per reason, zeroed
 *   hal_log_rl_event(&rl, log, HAL_LOG_WARN, "lcm: fixation rejected (decode)", now_us, 1000000);
 *
 * writes at most one line per interval with the number of events since the previous line
 * ("... (decode) 1734"); the events in between are only counted. */
#ifndef HAL_LINUX_LOG_STDERR_H
#define HAL_LINUX_LOG_STDERR_H

#include <stdint.h>

#include "hal/log.h"

typedef struct {
    const char *prog;     /* prefix, e.g. "devreach-fw" */
    int min_level;        /* hal_log_level_t */
    hal_log_t log;        /* ops + ctx = this object */
} hal_log_stderr_t;

/* Returns &l->log. */
hal_log_t *hal_log_stderr_init(hal_log_stderr_t *l, const char *prog, hal_log_level_t min_level);

/* Rate limiter of one kind of event (zero-initialise). */
typedef struct {
    int64_t last_line_us; /* when the last line was written */
    uint32_t pending;     /* events since that line (not yet written) */
    uint32_t lines;       /* lines written */
    uint32_t events;      /* events counted, in all */
    uint8_t started;      /* a line was written before */
} hal_log_rl_t;

/* Count one event at now_us (any monotonic clock, us). Writes "msg N" (N = events since the
 * previous line, this one included) to log when no line was written yet, at least
 * interval_us have passed since the previous one, or now_us is before it (a clock that went
 * back); returns 1 then, else 0. log may be NULL
 * (counted, nothing written). */
int hal_log_rl_event(hal_log_rl_t *rl, hal_log_t *log, hal_log_level_t level, const char *msg,
                     int64_t now_us, int64_t interval_us);

#endif
