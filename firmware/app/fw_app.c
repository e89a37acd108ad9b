/* fw_app.c: the firmware application: core + CAN codec + HAL (see fw_app.h). */
#include "firmware/app/fw_app.h"

#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "firmware/persist.h"

_Static_assert(DR_AXIS_FAULT_HEARTBEAT == DR_FAULT_DRIVER_HEARTBEAT, "drv.h fault bits");
_Static_assert(DR_AXIS_FAULT_ERROR == DR_FAULT_DRIVER_ERROR, "drv.h fault bits");

#define ALL_JOINTS ((uint8_t)DR_JOINTS_ALL)

/* nodes 0/1, ODrive profile, status 50 Hz, heartbeat 1 Hz, CAN status 10 Hz. */
void dr_app_cfg_default(dr_app_cfg_t *cfg)
{
    *cfg = (dr_app_cfg_t){0};
    cfg->node[0] = DR_NODE_SHOULDER;
    cfg->node[1] = DR_NODE_ELBOW;
    cfg->profile = &dr_odrv_profile;
    dr_axis_cfg_default(&cfg->axis);
    cfg->status_period_us = 20000u;
    cfg->can_hb_period_us = 1000000u;
    cfg->can_status_period_us = 100000u;
    cfg->can_fixations = 0;
    cfg->can_gaze = 0;
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        cfg->gear_q16[j] = DR_Q16_ONE;
        cfg->q_offset[j] = 0;
    }
}

/* borrow cfg/core_cfg/hal, dr_core_init, axes DISARMED at the clock's now. */
int dr_app_init(dr_app_t *app, const dr_app_cfg_t *cfg, const dr_core_cfg_t *core_cfg,
                const hal_t *hal)
{
    if (!app || !cfg || !core_cfg || !hal || !hal->can || !hal->clock || !hal->fix ||
        !hal->tlm || !cfg->profile)
        return HAL_EINVAL;
    *app = (dr_app_t){0};
    app->cfg = cfg;
    app->core_cfg = core_cfg;
    app->hal = hal;
    int rc = dr_core_init(&app->core, core_cfg);
    if (rc != 0)
        return rc;
    dr_us_t now = hal_clock_now_us(hal->clock);
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        dr_axis_init(&app->axis[j], cfg->node[j], now);
    app->can_state = HAL_CAN_ACTIVE;
    app->last_status_us = now;
    app->last_hb_us = now;
    app->last_can_status_us = now;
    app->fix_seq_state = DR_FRM_SEQ_NONE;
    return 0;
}

/* Count one rejected frame by its DR_CAN_E* code. */
static void count_reject(dr_app_t *app, int rc)
{
    switch (rc) {
    case DR_CAN_EDLC: app->cnt.rej_dlc++; break;
    case DR_CAN_ENAN: app->cnt.rej_nan++; break;
    case DR_CAN_EINF: app->cnt.rej_inf++; break;
    case DR_CAN_ERANGE: app->cnt.rej_range++; break;
    case DR_CAN_EKIND: app->cnt.rej_kind++; break;
    default: app->cnt.rej_other++; break;
    }
}

/* sum of the rejection counters. */
static uint32_t rejected_total(const dr_app_t *app)
{
    const dr_app_counters_t *c = &app->cnt;
    return c->rej_dlc + c->rej_nan + c->rej_inf + c->rej_range + c->rej_kind + c->rej_other;
}

/* gear of joint j (0 taken as direct drive). */
static dr_q16_t gear_of(const dr_app_cfg_t *cfg, unsigned j)
{
    return cfg->gear_q16[j] ? cfg->gear_q16[j] : DR_Q16_ONE;
}

/* x / gear (joint side of a motor quantity), exact for direct drive. */
static int32_t from_motor(const dr_app_cfg_t *cfg, unsigned j, int32_t x)
{
    dr_q16_t g = gear_of(cfg, j);
    return g == DR_Q16_ONE ? x : dr_q16_div(x, g);
}

/* joint j with cfg->node[j] == node, or -1. */
static int joint_of_node(const dr_app_t *app, uint8_t node)
{
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        if (app->cfg->node[j] == node)
            return (int)j;
    return -1;
}

/* dr_core_on_fixation and its verdict counted. */
static void give_fixation(dr_app_t *app, const hal_fixation_t *fx)
{
    int r = dr_core_on_fixation(&app->core, app->core_cfg, fx);
    if (r > 0)
        app->cnt.fix_accepted++;
    else if (r == 0)
        app->cnt.fix_ignored++;
    else
        app->cnt.fix_rejected++;
}

/* One received frame: driver profile first, then devreach's own frames, else unknown. */
static void on_frame(dr_app_t *app, const hal_can_frame_t *f, dr_us_t now_us)
{
    if (f->flags & HAL_CAN_ERR) {
        app->cnt.can_err_frames++;
        return;
    }
    dr_drv_event_t ev;
    int rc = app->cfg->profile->decode(&ev, f);
    if (rc < 0) {
        count_reject(app, rc);
        return;
    }
    if (rc > 0) {
        int j = joint_of_node(app, ev.node);
        if (j < 0) {
            app->cnt.can_ignored++; /* a driver that is not ours */
            return;
        }
        if (ev.kind == DR_DRV_EV_HEARTBEAT) {
            dr_axis_on_event(&app->axis[j], &ev, now_us);
        } else if (ev.kind == DR_DRV_EV_ESTIMATE) {
            app->q[j] = dr_q16_add(from_motor(app->cfg, (unsigned)j, ev.pos),
                                   app->cfg->q_offset[j]);
            app->qd[j] = from_motor(app->cfg, (unsigned)j, ev.vel);
            app->fresh |= (uint8_t)(1u << j);
        }
        return;
    }
    int m = dr_msg_find(f->id, 0);
    if (m < 0 || (f->flags & HAL_CAN_EFF)) {
        app->cnt.can_unknown++;
        return;
    }
    if (m == DR_MSG_HEAD_FIXATION && app->cfg->can_fixations) {
        hal_fixation_t fx;
        rc = dr_frm_fix_decode(&fx, f, now_us, &app->fix_seq_state);
        if (rc != DR_CAN_OK) {
            count_reject(app, rc);
            return;
        }
        give_fixation(app, &fx);
        return;
    }
    app->cnt.can_ignored++; /* known, but another node's business */
}

/* port housekeeping; drain frames and fixations (bounded); watch the bus state. */
void dr_app_poll(dr_app_t *app, dr_us_t now_us)
{
    const hal_t *h = app->hal;
    hal_can_poll(h->can, now_us);
    for (unsigned i = 0; i < DR_APP_MAX_RX_PER_POLL; i++) {
        hal_can_frame_t f;
        int rc = hal_can_recv(h->can, &f);
        if (rc < 0)
            app->cnt.can_rx_errors++;
        if (rc <= 0)
            break;
        app->cnt.can_rx++;
        on_frame(app, &f, now_us);
    }
    for (unsigned i = 0; i < DR_APP_MAX_FIX_PER_POLL; i++) {
        hal_fixation_t fx;
        int rc = hal_fix_poll(h->fix, &fx, &app->cnt.fix_port_rejected);
        if (rc <= 0)
            break;
        give_fixation(app, &fx);
    }
    hal_can_state_t st = hal_can_state(h->can, 0);
    if (st == HAL_CAN_BUS_OFF) {
        app->pending |= DR_FAULT_BUS_OFF; /* again after a clear while still off */
        if (app->can_state != HAL_CAN_BUS_OFF) {
            app->cnt.bus_off++;
            hal_log(h->log, HAL_LOG_ERROR, "can: bus-off", (int32_t)app->cnt.bus_off);
        }
    }
    if (st != app->can_state && st != HAL_CAN_BUS_OFF)
        hal_log(h->log, st == HAL_CAN_ACTIVE ? HAL_LOG_INFO : HAL_LOG_WARN,
                "can: state (0 active, 1 warning, 2 passive, 4 down)", (int32_t)st);
    app->can_state = st;
}

/* fresh == all joints. */
int dr_app_tick_ready(const dr_app_t *app)
{
    return (app->fresh & ALL_JOINTS) == ALL_JOINTS;
}

/* hal_can_send, counted. */
static void send(dr_app_t *app, const hal_can_frame_t *f)
{
    if (hal_can_send(app->hal->can, f) == HAL_OK)
        app->cnt.can_tx++;
    else
        app->cnt.can_tx_fail++;
}

/* dr_core_status + the app's CAN and fixation counters. */
void dr_app_status(hal_arm_status_t *out, const dr_app_t *app)
{
    dr_core_status(out, &app->core);
    out->can_rx = app->cnt.can_rx;
    out->can_tx = app->cnt.can_tx;
    out->can_rejected = rejected_total(app);
    out->can_unknown = app->cnt.can_unknown;
    out->fix_rejected += app->cnt.fix_port_rejected;
}

/* Controller heartbeat and status frames on CAN, at their rates (heartbeat also on change). */
static void can_reports(dr_app_t *app, const hal_arm_status_t *s, dr_us_t now_us)
{
    const dr_app_cfg_t *cfg = app->cfg;
    if (cfg->can_hb_period_us) {
        int changed = !app->hb_sent || s->mode != app->hb_mode || s->phase != app->hb_phase ||
                      s->faults != app->hb_faults;
        if (changed || dr_us_elapsed(now_us, app->last_hb_us) >= cfg->can_hb_period_us) {
            dr_frm_ctrl_hb_t hb = {s->mode, s->phase, s->faults, s->trials};
            hal_can_frame_t f;
            (void)dr_frm_ctrl_hb_encode(&f, &hb);
            send(app, &f);
            app->last_hb_us = now_us;
            app->hb_mode = s->mode;
            app->hb_phase = s->phase;
            app->hb_faults = s->faults;
            app->hb_sent = 1;
        }
    }
    if (cfg->can_status_period_us &&
        dr_us_elapsed(now_us, app->last_can_status_us) >= cfg->can_status_period_us) {
        hal_can_frame_t f[3];
        (void)dr_frm_status_encode(f, s);
        for (unsigned i = 0; i < 3u; i++)
            send(app, &f[i]);
        app->last_can_status_us = now_us;
    }
}

/* core step; drivers; torques; gaze, trial, cell; status and CAN reports. */
void dr_app_tick(dr_app_t *app, dr_us_t now_us)
{
    const hal_t *h = app->hal;
    const dr_app_cfg_t *cfg = app->cfg;
    dr_core_in_t in = {0};
    dr_core_out_t out;
    uint16_t faults = app->pending;
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        faults |= app->axis[j].faults;
    if ((app->fresh & ALL_JOINTS) != ALL_JOINTS)
        app->cnt.lockstep_incomplete++;
    in.now_us = now_us;
    in.joints_fresh = app->fresh;
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        in.q[j] = app->q[j];
        in.qd[j] = app->qd[j];
    }
    in.app_faults = (uint16_t)(faults & ~app->raised);
    app->raised |= faults;
    app->pending = 0;
    app->fresh = 0;
    dr_core_step(&out, app->core_cfg, &app->core, &in);
    app->cnt.ticks++;
    app->armed = out.armed;

    /* drivers: state machines, then the torques to the armed ones */
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        hal_can_frame_t fr[2u * DR_DRV_MAX_FRAMES];
        unsigned n = dr_axis_step(fr, 2u * DR_DRV_MAX_FRAMES, &cfg->axis, cfg->profile,
                                  &app->axis[j], out.armed, now_us);
        for (unsigned k = 0; k < n; k++)
            send(app, &fr[k]);
        /* ARMED: the core's torque. ARMING: zero, so that the driver's command watchdog is fed
         * while the closed-loop heartbeat is still on its way (a lost heartbeat would otherwise
         * let the watchdog trip an axis that is already enabled: found by drop10, seed 4). */
        uint8_t st = app->axis[j].state;
        if (out.armed && (st == DR_AXIS_ARMED || st == DR_AXIS_ARMING)) {
            hal_can_frame_t t;
            dr_nm_q16_t tq = st == DR_AXIS_ARMED ? from_motor(cfg, j, out.torque[j]) : 0;
            (void)cfg->profile->torque(&t, cfg->node[j], tq);
            send(app, &t);
        }
    }

    if (out.gaze_request) {
        uint8_t look = (uint8_t)(out.gaze_request - 1u);
        app->gaze_seq++;
        (void)hal_tlm_gaze_request(h->tlm, look, app->gaze_seq);
        if (cfg->can_gaze) {
            hal_can_frame_t f;
            (void)dr_frm_gaze_encode(&f, look, app->gaze_seq);
            send(app, &f);
        }
    }
    if (out.trial_done)
        (void)hal_tlm_trial(h->tlm, &out.trial);
    if (out.cell_updated)
        (void)hal_tlm_map_cell(h->tlm, &out.cell);

    int want_status = cfg->status_period_us &&
                      dr_us_elapsed(now_us, app->last_status_us) >= cfg->status_period_us;
    if (want_status || cfg->can_hb_period_us || cfg->can_status_period_us) {
        hal_arm_status_t s;
        dr_app_status(&s, app);
        s.t_us = now_us;
        if (want_status) {
            (void)hal_tlm_arm_status(h->tlm, &s);
            app->last_status_us = now_us;
        }
        can_reports(app, &s, now_us);
    }
}

/* dr_persist_save into the hal storage. */
int dr_app_save_map(dr_app_t *app)
{
    if (!app->hal->storage)
        return HAL_ENOSYS;
    return dr_persist_save(app->hal->storage, &app->core_cfg->map, &app->core.map,
                           &app->map_generation);
}

/* dr_persist_load from the hal storage. */
int dr_app_load_map(dr_app_t *app)
{
    if (!app->hal->storage)
        return HAL_ENOSYS;
    return dr_persist_load(&app->core.map, &app->core_cfg->map, app->hal->storage,
                           &app->map_generation);
}

/* the profile's disarm frames to every driver, whatever their state. */
int dr_app_shutdown(dr_app_t *app, dr_us_t now_us)
{
    int sent = 0;
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        hal_can_frame_t fr[DR_DRV_MAX_FRAMES];
        unsigned n = app->cfg->profile->disarm(fr, DR_DRV_MAX_FRAMES, app->cfg->node[j]);
        for (unsigned k = 0; k < n; k++)
            if (hal_can_send(app->hal->can, &fr[k]) == HAL_OK) {
                app->cnt.can_tx++;
                sent++;
            } else {
                app->cnt.can_tx_fail++;
            }
        app->axis[j].state = DR_AXIS_DISARMED;
        app->axis[j].closed_loop = 0;
    }
    app->armed = 0;
    hal_log(app->hal->log, HAL_LOG_INFO, "app: drivers disarmed", (int32_t)now_us);
    return sent;
}

/* dr_core_clear_faults and dr_axis_clear for every axis. */
void dr_app_clear_faults(dr_app_t *app, dr_us_t now_us)
{
    dr_core_clear_faults(&app->core);
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        dr_axis_clear(&app->axis[j], now_us);
    app->raised = 0;
    app->pending = 0;
}

/* dr_core_set_mode. */
void dr_app_set_mode(dr_app_t *app, dr_mode_t mode)
{
    dr_core_set_mode(&app->core, mode);
}
