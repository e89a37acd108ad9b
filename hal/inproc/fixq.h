/* fixq.h: hal/inproc's fixation queue: a hal_fix_t the firmware polls, and a push function for
 * the simulated head (or a test). FIFO of HAL_FIXQ_LEN fixations; pushing into a full queue is
 * refused (HAL_EAGAIN) and counted. The values are passed through unchanged: range, staleness
 * and order are the core's checks. */
#ifndef HAL_INPROC_FIXQ_H
#define HAL_INPROC_FIXQ_H

#include <stdint.h>

#include "hal/fixation.h"

#define HAL_FIXQ_LEN 64u

typedef struct {
    hal_fixation_t q[HAL_FIXQ_LEN];
    unsigned head, count;
    uint32_t pushed, dropped, polled;
    hal_fix_t fix; /* ops + ctx = this object */
} hal_fixq_t;

/* Empty queue; returns &q->fix. */
hal_fix_t *hal_fixq_init(hal_fixq_t *q);
/* Queue one fixation: HAL_OK, or HAL_EAGAIN when full (counted in dropped). */
int hal_fixq_push(hal_fixq_t *q, const hal_fixation_t *f);
/* Fixations waiting. */
unsigned hal_fixq_pending(const hal_fixq_t *q);

#endif
