/* log_buf.h: hal/inproc's log: the last HAL_LOG_BUF_LEN lines in a ring (msg pointers are the
 * firmware's constant strings), optionally echoed to stderr from a minimum level. */
#ifndef HAL_INPROC_LOG_BUF_H
#define HAL_INPROC_LOG_BUF_H

#include <stdint.h>

#include "hal/log.h"

#define HAL_LOG_BUF_LEN 128u

typedef struct {
    uint8_t level;
    const char *msg;
    int32_t value;
} hal_log_line_t;

typedef struct {
    hal_log_line_t lines[HAL_LOG_BUF_LEN];
    unsigned head, count;
    uint32_t total;            /* lines written since init */
    int echo_level;            /* echo lines at or above this level to stderr; -1: never */
    hal_log_t log;             /* ops + ctx = this object */
} hal_log_buf_t;

/* Empty log; echo_level -1 keeps it silent. Returns &b->log. */
hal_log_t *hal_log_buf_init(hal_log_buf_t *b, int echo_level);
/* Number of lines in the ring whose message contains `needle`. */
unsigned hal_log_buf_count(const hal_log_buf_t *b, const char *needle);

#endif
