/* port_template.c: the documented template port (see port_template.h for how to write one). */
#include "hal/template/port_template.h"

#include <string.h>

/* ---------------- can (hal/can.h) ----------------
 * A real port: send() writes a TX mailbox / FIFO and returns HAL_EAGAIN when full, HAL_ENETDOWN
 * when bus-off; recv() takes from the RX FIFO (or a ring filled by the RX interrupt); state()
 * reads the error counters (TEC/REC) and the bus-off flag; poll() restarts after bus-off with
 * a backoff. Here: loopback into a ring. */

static int tpl_can_send(void *ctx, const hal_can_frame_t *f)
{
    hal_tpl_t *p = ctx;
    if (f->dlc > 8u || (!(f->flags & HAL_CAN_EFF) && f->id > 0x7FFu))
        return HAL_EINVAL;
    if (p->state == HAL_CAN_BUS_OFF) {
        p->stats.tx_dropped++;
        return HAL_ENETDOWN;
    }
    p->stats.tx++;
    if (p->n_filters && (f->id & p->filter.mask) != (p->filter.id & p->filter.mask))
        return HAL_OK; /* sent, but our own filter does not take it back */
    if (p->rx_count >= HAL_TPL_RXQ) {
        p->stats.rx_overrun++;
        return HAL_OK;
    }
    p->rx[(p->rx_head + p->rx_count++) % HAL_TPL_RXQ] = *f;
    p->stats.rx++;
    return HAL_OK;
}

static int tpl_can_recv(void *ctx, hal_can_frame_t *f)
{
    hal_tpl_t *p = ctx;
    if (!p->rx_count)
        return 0;
    *f = p->rx[p->rx_head];
    p->rx_head = (p->rx_head + 1u) % HAL_TPL_RXQ;
    p->rx_count--;
    return 1;
}

static int tpl_can_set_filters(void *ctx, const hal_can_filter_t *f, unsigned n)
{
    hal_tpl_t *p = ctx;
    if (n > 1u || (n && !f))
        return HAL_EINVAL; /* this "hardware" has one filter bank */
    if (n)
        p->filter = f[0];
    p->n_filters = n;
    return HAL_OK;
}

static hal_can_state_t tpl_can_state(void *ctx, hal_can_stats_t *stats)
{
    hal_tpl_t *p = ctx;
    if (stats)
        *stats = p->stats;
    return p->state;
}

static const hal_can_ops_t g_tpl_can_ops = {
    .send = tpl_can_send,
    .recv = tpl_can_recv,
    .set_filters = tpl_can_set_filters,
    .state = tpl_can_state,
    .poll = NULL, /* optional: nothing to do for a loopback */
};

/* ---------------- clock (hal/clock.h) ----------------
 * A real port: a free-running 32-bit microsecond timer (SysTick + a counter, a TIM in 1 MHz
 * mode); wait_until sleeps (WFI) until the tick interrupt. Here: time moves when waited for. */

static dr_us_t tpl_now(void *ctx)
{
    return ((hal_tpl_t *)ctx)->now_us;
}

static int tpl_wait_until(void *ctx, dr_us_t t)
{
    hal_tpl_t *p = ctx;
    if ((int32_t)(t - p->now_us) > 0)
        p->now_us = t;
    return HAL_OK;
}

static const hal_clock_ops_t g_tpl_clock_ops = {.now_us = tpl_now, .wait_until = tpl_wait_until};

/* ---------------- storage (hal/storage.h) ----------------
 * A real port: two flash sectors; erase() erases one sector; write() programs (may fail part
 * way: return HAL_EIO); sync() waits for the flash to finish. Check every range. */

static uint32_t tpl_slot_size(void *ctx)
{
    (void)ctx;
    return HAL_TPL_SLOT_SIZE;
}

static int tpl_range(unsigned slot, uint32_t off, uint32_t len)
{
    return slot < HAL_STORAGE_SLOTS && off <= HAL_TPL_SLOT_SIZE && len <= HAL_TPL_SLOT_SIZE - off;
}

static int tpl_read(void *ctx, unsigned slot, uint32_t off, void *buf, uint32_t len)
{
    hal_tpl_t *p = ctx;
    if (!tpl_range(slot, off, len))
        return HAL_EINVAL;
    memcpy(buf, &p->slots[slot][off], len);
    return HAL_OK;
}

static int tpl_erase(void *ctx, unsigned slot)
{
    hal_tpl_t *p = ctx;
    if (slot >= HAL_STORAGE_SLOTS)
        return HAL_EINVAL;
    memset(p->slots[slot], 0xFF, HAL_TPL_SLOT_SIZE);
    return HAL_OK;
}

static int tpl_write(void *ctx, unsigned slot, uint32_t off, const void *buf, uint32_t len)
{
    hal_tpl_t *p = ctx;
    if (!tpl_range(slot, off, len))
        return HAL_EINVAL;
    const uint8_t *src = buf;
    for (uint32_t i = 0; i < len; i++)
        p->slots[slot][off + i] &= src[i]; /* flash: programming only clears bits */
    return HAL_OK;
}

static int tpl_sync(void *ctx, unsigned slot)
{
    (void)ctx;
    return slot < HAL_STORAGE_SLOTS ? HAL_OK : HAL_EINVAL;
}

static const hal_storage_ops_t g_tpl_storage_ops = {
    .slot_size = tpl_slot_size,
    .read = tpl_read,
    .erase = tpl_erase,
    .write = tpl_write,
    .sync = tpl_sync,
};

/* ---------------- fixation input (hal/fixation.h) ----------------
 * A real port: decode the head's messages (LCM, or devreach's HEAD_FIXATION CAN frame with
 * firmware/can/frames.h's dr_frm_fix_decode), drop malformed ones counting them in *rejected,
 * and hand out one fixation per call. Here: there is no head. */

static int tpl_fix_poll(void *ctx, hal_fixation_t *out, uint32_t *rejected)
{
    (void)ctx;
    (void)out;
    (void)rejected;
    return 0;
}

static const hal_fix_ops_t g_tpl_fix_ops = {.poll = tpl_fix_poll};

/* ---------------- telemetry (hal/telemetry.h) ----------------
 * A real port: publish (LCM, CAN frames dr_frm_gaze_encode / dr_frm_status_encode, UART);
 * return a negative code if it had to drop. Here: counted and dropped. */

static int tpl_gaze(void *ctx, uint8_t look_at, uint32_t seq)
{
    (void)look_at;
    (void)seq;
    ((hal_tpl_t *)ctx)->tlm_count++;
    return HAL_OK;
}

static int tpl_status(void *ctx, const hal_arm_status_t *s)
{
    (void)s;
    ((hal_tpl_t *)ctx)->tlm_count++;
    return HAL_OK;
}

static int tpl_trial(void *ctx, const hal_trial_t *t)
{
    (void)t;
    ((hal_tpl_t *)ctx)->tlm_count++;
    return HAL_OK;
}

static int tpl_cell(void *ctx, const hal_map_cell_t *c)
{
    (void)c;
    ((hal_tpl_t *)ctx)->tlm_count++;
    return HAL_OK;
}

static const hal_tlm_ops_t g_tpl_tlm_ops = {
    .gaze_request = tpl_gaze,
    .arm_status = tpl_status,
    .trial = tpl_trial,
    .map_cell = tpl_cell,
};

/* ---------------- log (hal/log.h) ----------------
 * A real port: semihosting, ITM, a UART ring. Here: dropped. */

static void tpl_log_write(void *ctx, hal_log_level_t level, const char *msg, int32_t value)
{
    (void)ctx;
    (void)level;
    (void)msg;
    (void)value;
}

static const hal_log_ops_t g_tpl_log_ops = {.write = tpl_log_write};

hal_t *hal_tpl_init(hal_tpl_t *p)
{
    memset(p, 0, sizeof *p);
    p->state = HAL_CAN_ACTIVE;
    memset(p->slots, 0xFF, sizeof p->slots);
    p->can = (hal_can_t){&g_tpl_can_ops, p};
    p->clock = (hal_clock_t){&g_tpl_clock_ops, p};
    p->storage = (hal_storage_t){&g_tpl_storage_ops, p};
    p->fix = (hal_fix_t){&g_tpl_fix_ops, p};
    p->tlm = (hal_tlm_t){&g_tpl_tlm_ops, p};
    p->log = (hal_log_t){&g_tpl_log_ops, p};
    p->hal = (hal_t){&p->can, &p->clock, &p->storage, &p->fix, &p->tlm, &p->log};
    return &p->hal;
}
