/* drv.c: the profile-neutral per-axis driver state machine (see drv.h). */
#include "firmware/can/drv.h"


/* hb_timeout = 5 heartbeat periods of 100 ms; retry and refresh = 2 periods. */
void dr_axis_cfg_default(dr_axis_cfg_t *cfg)
{
    cfg->hb_timeout_us = 500000u;
    cfg->retry_us = 200000u;
    cfg->refresh_us = 200000u;
    cfg->clear_grace_us = 150000u;
}

/* DISARMED, watchdog counted from now_us. */
void dr_axis_init(dr_axis_t *ax, uint8_t node, dr_us_t now_us)
{
    *ax = (dr_axis_t){0};
    ax->node = node;
    ax->state = DR_AXIS_DISARMED;
    ax->last_hb_us = now_us;
    ax->last_cmd_us = now_us;
}

/* heartbeat: last_hb = now, closed_loop = ev; error != 0 latches DR_AXIS_FAULT_ERROR (not
 * within clear_grace_us of a clear). */
void dr_axis_on_event(dr_axis_t *ax, const dr_axis_cfg_t *cfg, const dr_drv_event_t *ev,
                      dr_us_t now_us)
{
    if (ev->node != ax->node || ev->kind != DR_DRV_EV_HEARTBEAT)
        return;
    ax->heartbeats++;
    ax->last_hb_us = now_us;
    ax->closed_loop = ev->closed_loop;
    if (ev->unknown_state)
        ax->unknown_states++;
    if (ev->error != 0u && ax->cleared && cfg &&
        dr_us_elapsed(now_us, ax->clear_us) < cfg->clear_grace_us)
        return; /* sent before the driver took Clear_Errors */
    if (ev->error != 0u) {
        ax->errors_seen |= ev->error;
        ax->axis_error = ev->error;
        if (!(ax->faults & DR_AXIS_FAULT_ERROR))
            ax->error_faults++;
        ax->faults |= DR_AXIS_FAULT_ERROR;
    }
}

/* faults = 0, FAULT -> DISARMED, clear-errors at the next step, watchdog restarted. */
void dr_axis_clear(dr_axis_t *ax, dr_us_t now_us)
{
    ax->faults = 0;
    ax->clear_pending = 1;
    ax->last_hb_us = now_us;
    ax->clear_us = now_us;
    ax->cleared = 1;
    ax->errors_seen = 0;
    ax->axis_error = 0;
    if (ax->state == DR_AXIS_FAULT)
        ax->state = DR_AXIS_DISARMED;
}

/* Append the frames of one profile op, bounded by max. */
static unsigned emit(hal_can_frame_t *out, unsigned n, unsigned max,
                     unsigned (*op)(hal_can_frame_t *, unsigned, uint8_t), uint8_t node)
{
    return n < max ? n + op(out + n, max - n, node) : n;
}

/* watchdog (now - last_hb > timeout), then the transitions of drv.h with their frames. */
unsigned dr_axis_step(hal_can_frame_t *out, unsigned max, const dr_axis_cfg_t *cfg,
                      const dr_drv_profile_t *prof, dr_axis_t *ax, int want_armed,
                      dr_us_t now_us)
{
    unsigned n = 0;
    if (ax->clear_pending) {
        n = emit(out, n, max, prof->clear_errors, ax->node);
        ax->clear_pending = 0;
    }
    if (dr_us_elapsed(now_us, ax->last_hb_us) > cfg->hb_timeout_us) {
        if (!(ax->faults & DR_AXIS_FAULT_HEARTBEAT))
            ax->hb_lost++;
        ax->faults |= DR_AXIS_FAULT_HEARTBEAT;
    }
    if (ax->faults) {
        if (ax->state == DR_AXIS_ARMING || ax->state == DR_AXIS_ARMED)
            n = emit(out, n, max, prof->disarm, ax->node);
        ax->state = DR_AXIS_FAULT;
        return n;
    }
    if (!want_armed) {
        if (ax->state == DR_AXIS_ARMING || ax->state == DR_AXIS_ARMED)
            n = emit(out, n, max, prof->disarm, ax->node);
        ax->state = DR_AXIS_DISARMED;
        return n;
    }
    switch (ax->state) {
    case DR_AXIS_DISARMED:
    case DR_AXIS_FAULT:
        n = emit(out, n, max, prof->arm, ax->node);
        ax->last_cmd_us = now_us;
        ax->state = DR_AXIS_ARMING; /* ARMED on the next heartbeat that says closed loop */
        ax->closed_loop = 0;
        break;
    case DR_AXIS_ARMING:
        if (ax->closed_loop) {
            ax->state = DR_AXIS_ARMED;
            ax->last_cmd_us = now_us;
        } else if (dr_us_elapsed(now_us, ax->last_cmd_us) >= cfg->retry_us) {
            n = emit(out, n, max, prof->arm, ax->node);
            ax->last_cmd_us = now_us;
        }
        break;
    case DR_AXIS_ARMED:
    default:
        if (!ax->closed_loop) {
            ax->state = DR_AXIS_ARMING;
            n = emit(out, n, max, prof->arm, ax->node);
            ax->last_cmd_us = now_us;
        } else if (prof->refresh && cfg->refresh_us &&
                   dr_us_elapsed(now_us, ax->last_cmd_us) >= cfg->refresh_us) {
            n = emit(out, n, max, prof->refresh, ax->node);
            ax->last_cmd_us = now_us;
        }
        break;
    }
    return n;
}
