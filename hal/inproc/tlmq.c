/* tlmq.c: telemetry recorded into FIFOs, with callbacks (see tlmq.h). */
#include "hal/inproc/tlmq.h"

#include <stddef.h>
#include <string.h>

/* Index of the slot to write in a FIFO of len: the tail, or the oldest when full. */
static unsigned fifo_slot(unsigned *head, unsigned *count, unsigned len, uint32_t *over)
{
    if (*count < len)
        return (*head + (*count)++) % len;
    unsigned s = *head;
    *head = (*head + 1u) % len;
    (*over)++;
    return s;
}

static int fifo_take(unsigned *head, unsigned *count, unsigned len, unsigned *slot)
{
    if (*count == 0u)
        return 0;
    *slot = *head;
    *head = (*head + 1u) % len;
    (*count)--;
    return 1;
}

static int q_gaze(void *ctx, uint8_t look_at, uint32_t seq)
{
    hal_tlmq_t *q = ctx;
    unsigned s = fifo_slot(&q->gaze_head, &q->gaze_count, HAL_TLMQ_GAZE_LEN, &q->overwritten);
    q->gaze[s].look_at = look_at;
    q->gaze[s].seq = seq;
    q->n_gaze++;
    if (q->cb.on_gaze)
        q->cb.on_gaze(q->cb.user, look_at, seq);
    return HAL_OK;
}

static int q_status(void *ctx, const hal_arm_status_t *st)
{
    hal_tlmq_t *q = ctx;
    q->last_status = *st;
    /* the record's one padding run (after drv_latched) holds whatever the caller's stack held
     * (dr_app builds the record there): cleared, so that a queue is byte for byte the queue
     * the same run makes (tests/fuzz/fuzz_app.c compares a restored rig with a fresh one) */
    memset((char *)&q->last_status + offsetof(hal_arm_status_t, drv_latched) + 1, 0,
           offsetof(hal_arm_status_t, drv_unknown_states) -
               offsetof(hal_arm_status_t, drv_latched) - 1);
    q->n_status++;
    if (q->cb.on_status)
        q->cb.on_status(q->cb.user, st);
    return HAL_OK;
}

static int q_trial(void *ctx, const hal_trial_t *t)
{
    hal_tlmq_t *q = ctx;
    unsigned s = fifo_slot(&q->trial_head, &q->trial_count, HAL_TLMQ_TRIAL_LEN, &q->overwritten);
    q->trials[s] = *t;
    q->n_trials++;
    if (q->cb.on_trial)
        q->cb.on_trial(q->cb.user, t);
    return HAL_OK;
}

static int q_cell(void *ctx, const hal_map_cell_t *c)
{
    hal_tlmq_t *q = ctx;
    unsigned s = fifo_slot(&q->cell_head, &q->cell_count, HAL_TLMQ_CELL_LEN, &q->overwritten);
    q->cells[s] = *c;
    q->n_cells++;
    if (q->cb.on_cell)
        q->cb.on_cell(q->cb.user, c);
    return HAL_OK;
}

static const hal_tlm_ops_t g_tlmq_ops = {
    .gaze_request = q_gaze,
    .arm_status = q_status,
    .trial = q_trial,
    .map_cell = q_cell,
};

hal_tlm_t *hal_tlmq_init(hal_tlmq_t *q, const hal_tlmq_callbacks_t *cb)
{
    memset(q, 0, sizeof *q);
    if (cb)
        q->cb = *cb;
    q->tlm.ops = &g_tlmq_ops;
    q->tlm.ctx = q;
    return &q->tlm;
}

int hal_tlmq_pop_gaze(hal_tlmq_t *q, hal_tlmq_gaze_t *out)
{
    unsigned s;
    if (!fifo_take(&q->gaze_head, &q->gaze_count, HAL_TLMQ_GAZE_LEN, &s))
        return 0;
    *out = q->gaze[s];
    return 1;
}

int hal_tlmq_pop_trial(hal_tlmq_t *q, hal_trial_t *out)
{
    unsigned s;
    if (!fifo_take(&q->trial_head, &q->trial_count, HAL_TLMQ_TRIAL_LEN, &s))
        return 0;
    *out = q->trials[s];
    return 1;
}

int hal_tlmq_pop_cell(hal_tlmq_t *q, hal_map_cell_t *out)
{
    unsigned s;
    if (!fifo_take(&q->cell_head, &q->cell_count, HAL_TLMQ_CELL_LEN, &s))
        return 0;
    *out = q->cells[s];
    return 1;
}
