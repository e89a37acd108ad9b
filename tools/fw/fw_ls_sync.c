/* fw_ls_sync.c: the strict lockstep's bus-free decisions (fw_ls_sync.h). */
#include "tools/fw/fw_ls_sync.h"

#include "tools/fw/fw_lockstep.h"

/* last := now; limit kept. */
void fw_ls_watchdog_init(fw_ls_watchdog_t *w, double limit_s, double now_s)
{
    w->limit_s = limit_s;
    w->last_s = now_s;
}

/* last := now. */
void fw_ls_watchdog_progress(fw_ls_watchdog_t *w, double now_s)
{
    w->last_s = now_s;
}

/* now - last > limit. */
int fw_ls_watchdog_expired(const fw_ls_watchdog_t *w, double now_s)
{
    return now_s - w->last_s > w->limit_s;
}

/* ready || (now - last) mod 2^32 >= 2 period. */
int fw_ls_tick_due(int ready, uint32_t now_us, uint32_t last_tick_us, uint32_t period_us)
{
    return ready || (uint32_t)(now_us - last_tick_us) >= 2u * period_us;
}

/* (now - since) mod 2^32 >= period. */
int fw_ls_elapsed(uint32_t now_us, uint32_t since_us, uint32_t period_us)
{
    return (uint32_t)(now_us - since_us) >= period_us;
}

/* max(due + period, start). */
double fw_ls_pace_next(double due_s, double start_s, double period_s)
{
    double next = due_s + period_s;
    return next > start_s ? next : start_s;
}

void fw_ls_gaze_init(fw_ls_gaze_t *g, uint16_t taken)
{
    g->n = 0;
    g->taken = taken;
    g->dropped = 0;
}

/* Append; full: shift out the oldest. */
void fw_ls_gaze_push(fw_ls_gaze_t *g, uint8_t look_at, uint16_t seq)
{
    if (g->n == FW_LS_GAZE_Q) {
        for (unsigned i = 1; i < FW_LS_GAZE_Q; i++) {
            g->look_at[i - 1] = g->look_at[i];
            g->seq[i - 1] = g->seq[i];
        }
        g->n--;
        g->dropped++;
    }
    g->look_at[g->n] = look_at;
    g->seq[g->n] = seq;
    g->n++;
}

/* The newest request with seq == want. */
int fw_ls_gaze_take(fw_ls_gaze_t *g, uint16_t want_seq, uint8_t *look_at)
{
    if (want_seq == g->taken)
        return 0;
    for (unsigned i = g->n; i-- > 0;) {
        if (g->seq[i] != want_seq)
            continue;
        *look_at = g->look_at[i];
        g->n = 0; /* at most one request a tick: the older ones were taken or are repeats */
        g->taken = want_seq;
        return 1;
    }
    return -1;
}

int fw_ls_ack_match(uint8_t op, uint8_t arg, uint8_t flags, uint8_t want_op, uint8_t want_arg)
{
    if (op == FW_LS_HELLO && want_op != FW_LS_HELLO)
        return FW_LS_ACK_SKIP;
    if (op != want_op || (flags & FW_LS_F_ERROR) || (op == FW_LS_STEP && arg != want_arg))
        return FW_LS_ACK_WRONG;
    return FW_LS_ACK_OK;
}
