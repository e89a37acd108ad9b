/* fixq.c: FIFO of fixations (see fixq.h). */
#include "hal/inproc/fixq.h"

#include <string.h>

static int fixq_poll(void *ctx, hal_fixation_t *out, uint32_t *rejected)
{
    hal_fixq_t *q = ctx;
    (void)rejected; /* nothing is malformed in memory */
    if (q->count == 0u)
        return 0;
    *out = q->q[q->head];
    q->head = (q->head + 1u) % HAL_FIXQ_LEN;
    q->count--;
    q->polled++;
    return 1;
}

static const hal_fix_ops_t g_fixq_ops = {.poll = fixq_poll};

hal_fix_t *hal_fixq_init(hal_fixq_t *q)
{
    memset(q, 0, sizeof *q);
    q->fix.ops = &g_fixq_ops;
    q->fix.ctx = q;
    return &q->fix;
}

int hal_fixq_push(hal_fixq_t *q, const hal_fixation_t *f)
{
    if (q->count >= HAL_FIXQ_LEN) {
        q->dropped++;
        return HAL_EAGAIN;
    }
    q->q[(q->head + q->count) % HAL_FIXQ_LEN] = *f;
    q->count++;
    q->pushed++;
    return HAL_OK;
}

unsigned hal_fixq_pending(const hal_fixq_t *q)
{
    return q->count;
}
