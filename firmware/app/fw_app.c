/* fw_app.c: the firmware application: core + CAN codec + HAL (see fw_app.h). */
#include "firmware/app/fw_app.h"

#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "firmware/persist.h"

_Static_assert(DR_AXIS_FAULT_HEARTBEAT == DR_FAULT_DRIVER_HEARTBEAT, "drv.h fault bits");
_Static_assert(DR_AXIS_FAULT_ERROR == DR_FAULT_DRIVER_ERROR, "drv.h fault bits");

#define ALL_JOINTS ((uint8_t)DR_JOINTS_ALL)

/* nodes 0/1, ODrive 0.6 profile, status 50 Hz, heartbeat 1 Hz, CAN status 10 Hz, +-4 turns,
 * 16 turns/s, recovery 5/min, backoff 1 s..16 s, stable 10 s. */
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
        cfg->q_est_max[j] = 4 * DR_RAD_Q16_2PI;
        cfg->q_est_min[j] = -4 * DR_RAD_Q16_2PI;
        cfg->qd_est_max[j] = 16 * DR_RAD_Q16_2PI;
        cfg->home_mode[j] = DR_HOME_NONE;
        cfg->home_q[j] = 0;
    }
    cfg->home_settle_us = 20000u;
    cfg->version_check = 0;
    cfg->version_timeout_us = 1000000u;
    cfg->recovery.enabled = 1;
    cfg->recovery.max_per_min = 5;
    cfg->recovery.auto_faults = DR_FAULT_FEEDBACK_WATCHDOG | DR_FAULT_DRIVER_HEARTBEAT |
                                DR_FAULT_DRIVER_ERROR | DR_FAULT_BUS_OFF;
    cfg->recovery.backoff_us = 1000000u;
    cfg->recovery.backoff_max_us = 16000000u;
    cfg->recovery.stable_us = 10000000u;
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
    app->start_us = now;
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        app->offset[j] = cfg->q_offset[j];
        if (cfg->home_mode[j] == DR_HOME_NONE)
            app->homed |= (uint8_t)(1u << j);
    }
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

/* x / gear, exact for direct drive. */
static int32_t div_gear(const dr_app_cfg_t *cfg, unsigned j, int32_t x)
{
    dr_q16_t g = gear_of(cfg, j);
    return g == DR_Q16_ONE ? x : dr_q16_div(x, g);
}

/* Joint angle or speed from the motor's (turns of the motor / gear). */
static int32_t joint_of_motor(const dr_app_cfg_t *cfg, unsigned j, int32_t motor)
{
    return div_gear(cfg, j, motor);
}

/* Motor torque for a joint torque: tau_motor = tau_joint / gear. */
static dr_nm_q16_t motor_torque_of_joint(const dr_app_cfg_t *cfg, unsigned j, dr_nm_q16_t tau)
{
    return div_gear(cfg, j, tau);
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

/* q = pos / gear + offset, qd = vel / gear, checked on the joint side; homing (capture, or
 * set-abs settling) first. */
static void on_estimate(dr_app_t *app, unsigned j, const dr_drv_event_t *ev, dr_us_t now_us)
{
    const dr_app_cfg_t *cfg = app->cfg;
    if (app->home_until_us && (int32_t)(now_us - app->home_until_us) < 0)
        return; /* set-abs: an estimate sent before the driver took the new position */
    int32_t qm = joint_of_motor(cfg, j, ev->pos);
    if (!(app->homed & (1u << j))) {
        /* capture (or set-abs without Set_Absolute_Position): this posture is home_q */
        app->offset[j] = dr_q16_sub(cfg->home_q[j], qm);
        app->homed |= (uint8_t)(1u << j);
        app->cnt.homed++;
        hal_log(app->hal->log, HAL_LOG_INFO, "app: joint homed by capture (offset mrad)",
                (int32_t)(((int64_t)app->offset[j] * 1000) / 65536));
    }
    int32_t q = dr_q16_add(qm, app->offset[j]);
    int32_t qd = joint_of_motor(cfg, j, ev->vel);
    if (q < cfg->q_est_min[j] || q > cfg->q_est_max[j] || qd > cfg->qd_est_max[j] ||
        qd < -cfg->qd_est_max[j]) {
        app->cnt.est_out_of_range++;
        count_reject(app, DR_CAN_ERANGE);
        return;
    }
    (void)dr_core_on_estimate(&app->core, app->core_cfg, j, q, now_us); /* every frame's jump */
    app->q[j] = q;
    app->qd[j] = qd;
    app->fresh |= (uint8_t)(1u << j);
    app->last_est_us[j] = now_us;
}

/* A Get_Version answer: the firmware's major.minor must be the profile's. */
static void on_version(dr_app_t *app, unsigned j, const dr_drv_event_t *ev)
{
    const dr_drv_profile_t *p = app->cfg->profile;
    app->version_seen |= (uint8_t)(1u << j);
    if (ev->ver_major == p->fw_major && ev->ver_minor == p->fw_minor) {
        app->cnt.version_ok++;
        hal_log(app->hal->log, HAL_LOG_INFO, "app: driver firmware matches the profile (rev)",
                ev->ver_rev);
        return;
    }
    app->cnt.version_mismatch++;
    app->version_bad |= (uint8_t)(1u << j);
    app->pending |= DR_FAULT_DRIVER_ERROR;
    hal_log(app->hal->log, HAL_LOG_ERROR,
            "app: driver firmware is not the configured profile's (major*100+minor)",
            (int32_t)ev->ver_major * 100 + ev->ver_minor);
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
            if (ev.unknown_state)
                app->cnt.drv_unknown_states++;
            dr_axis_on_event(&app->axis[j], &app->cfg->axis, &ev, now_us);
        } else if (ev.kind == DR_DRV_EV_ESTIMATE) {
            on_estimate(app, (unsigned)j, &ev, now_us);
        } else if (ev.kind == DR_DRV_EV_VERSION) {
            on_version(app, (unsigned)j, &ev);
        }
        return;
    }
    int m = dr_msg_find(f->id, 0);
    if (m < 0 || (f->flags & HAL_CAN_EFF)) {
        app->cnt.can_unknown++;
        return;
    }
    if (m == DR_MSG_OPERATOR_CLEAR) {
        uint8_t joints;
        rc = dr_frm_operator_clear_decode(&joints, f);
        if (rc != DR_CAN_OK) {
            app->cnt.operator_rejected++;
            count_reject(app, rc);
            return;
        }
        dr_app_operator_clear(app, joints, now_us);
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
    out->drv_rec_attempts = app->cnt.rec_attempts;
    out->drv_recovered = app->cnt.rec_recovered;
    out->drv_latched = app->rec.phase == DR_REC_LATCHED;
    out->drv_unknown_states = app->cnt.drv_unknown_states;
}

/* The controller heartbeat is due: at its rate, or at once when mode, phase or faults changed
 * (read from the core's state, what dr_core_status reports). */
static int can_hb_due(const dr_app_t *app, dr_us_t now_us)
{
    const dr_app_cfg_t *cfg = app->cfg;
    if (!cfg->can_hb_period_us)
        return 0;
    const dr_core_t *c = &app->core;
    return !app->hb_sent || c->learn.mode != app->hb_mode || c->learn.phase != app->hb_phase ||
           c->faults != app->hb_faults ||
           dr_us_elapsed(now_us, app->last_hb_us) >= cfg->can_hb_period_us;
}

/* The CAN status frames are due (at their rate). */
static int can_status_due(const dr_app_t *app, dr_us_t now_us)
{
    const dr_app_cfg_t *cfg = app->cfg;
    return cfg->can_status_period_us &&
           dr_us_elapsed(now_us, app->last_can_status_us) >= cfg->can_status_period_us;
}

/* Controller heartbeat and status frames on CAN, those due (can_hb_due, can_status_due). */
static void can_reports(dr_app_t *app, const hal_arm_status_t *s, dr_us_t now_us, int hb,
                        int status)
{
    if (hb) {
        dr_frm_ctrl_hb_t hbf = {s->mode, s->phase, s->faults, s->trials};
        hal_can_frame_t f;
        (void)dr_frm_ctrl_hb_encode(&f, &hbf);
        send(app, &f);
        app->last_hb_us = now_us;
        app->hb_mode = s->mode;
        app->hb_phase = s->phase;
        app->hb_faults = s->faults;
        app->hb_sent = 1;
    }
    if (status) {
        hal_can_frame_t f[3];
        (void)dr_frm_status_encode(f, s);
        for (unsigned i = 0; i < 3u; i++)
            send(app, &f[i]);
        app->last_can_status_us = now_us;
    }
}

/* The first tick's frames: Get_Version queries, set-abs homing. */
static void start_frames(dr_app_t *app, dr_us_t now_us)
{
    const dr_app_cfg_t *cfg = app->cfg;
    const dr_drv_profile_t *p = cfg->profile;
    app->started = 1;
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        hal_can_frame_t fr[DR_DRV_MAX_FRAMES];
        unsigned n = 0;
        if (cfg->version_check && p->query_version)
            n = p->query_version(fr, DR_DRV_MAX_FRAMES, cfg->node[j]);
        for (unsigned k = 0; k < n; k++)
            send(app, &fr[k]);
        if (cfg->home_mode[j] != DR_HOME_SET_ABS)
            continue;
        if (!p->set_position) {
            hal_log(app->hal->log, HAL_LOG_WARN,
                    "app: the protocol cannot set the position: homing by capture (joint)",
                    (int32_t)j);
            continue;
        }
        /* motor position = (home_q - q_offset) x gear */
        int32_t motor = dr_q16_sub(cfg->home_q[j], cfg->q_offset[j]);
        dr_q16_t g = gear_of(cfg, j);
        if (g != DR_Q16_ONE)
            motor = dr_q16_mul(motor, g);
        n = p->set_position(fr, DR_DRV_MAX_FRAMES, cfg->node[j], motor);
        for (unsigned k = 0; k < n; k++)
            send(app, &fr[k]);
        app->offset[j] = cfg->q_offset[j];
        app->homed |= (uint8_t)(1u << j);
        app->cnt.homed++;
        app->home_until_us = now_us + cfg->home_settle_us;
        if (!app->home_until_us)
            app->home_until_us = 1;
        hal_log(app->hal->log, HAL_LOG_INFO, "app: Set_Absolute_Position sent (joint)",
                (int32_t)j);
    }
}

/* Wait before try k + 1 of an episode: backoff_us * 2^k, at most backoff_max_us. */
static uint32_t backoff_of(const dr_app_recovery_cfg_t *rc, unsigned k)
{
    uint64_t w = rc->backoff_us;
    for (unsigned i = 0; i < k && w < rc->backoff_max_us; i++)
        w *= 2u;
    return w > rc->backoff_max_us ? rc->backoff_max_us : (uint32_t)w;
}

/* Why the policy may not clear now: 0 it may; 1 wait (conditions not met yet); 2 only an
 * operator may clear. */
static int rec_blocked(const dr_app_t *app, uint16_t faults, int armed, dr_us_t now_us)
{
    const dr_app_cfg_t *cfg = app->cfg;
    if (faults & (uint16_t)~cfg->recovery.auto_faults)
        return 2;
    if (app->version_bad)
        return 2;
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        const dr_axis_t *ax = &app->axis[j];
        if ((ax->faults & DR_AXIS_FAULT_ERROR) &&
            (ax->errors_seen & ~cfg->profile->recoverable_errors))
            return 2;
    }
    if (armed)
        return 1; /* safe state first: the core still arms */
    for (unsigned j = 0; j < DR_N_JOINTS; j++) {
        const dr_axis_t *ax = &app->axis[j];
        if (ax->state == DR_AXIS_ARMED || ax->state == DR_AXIS_ARMING)
            return 1; /* its disarm frames have not gone out yet */
        /* every driver heard again: a heartbeat within half the heartbeat timeout, an
         * estimate within the core's feedback watchdog */
        if (!ax->heartbeats || dr_us_elapsed(now_us, ax->last_hb_us) > cfg->axis.hb_timeout_us / 2u)
            return 1;
        if (dr_us_elapsed(now_us, app->last_est_us[j]) > app->core_cfg->safety.watchdog_us)
            return 1;
    }
    if ((faults & DR_FAULT_BUS_OFF) && app->can_state == HAL_CAN_BUS_OFF)
        return 1;
    return 0;
}

/* The recovery policy, once per tick after the core and the drivers (see fw_app.h). */
static void recover(dr_app_t *app, int armed, dr_us_t now_us)
{
    const dr_app_recovery_cfg_t *rc = &app->cfg->recovery;
    hal_log_t *log = app->hal->log;
    uint16_t faults = app->core.faults;
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        faults |= app->axis[j].faults;
    if (!rc->enabled)
        return;
    if (!faults) {
        if (app->rec.phase == DR_REC_VERIFY &&
            dr_us_elapsed(now_us, app->rec.try_us_last) >= rc->stable_us) {
            app->cnt.rec_recovered++;
            app->rec.consecutive = 0;
            app->rec.phase = DR_REC_IDLE;
            hal_log(log, HAL_LOG_INFO, "recovery: recovered (tries so far)",
                    (int32_t)app->cnt.rec_attempts);
        } else if (app->rec.phase != DR_REC_VERIFY) {
            app->rec.phase = DR_REC_IDLE;
        }
        return;
    }
    if (app->rec.phase == DR_REC_IDLE || app->rec.phase == DR_REC_VERIFY) {
        if (app->rec.phase == DR_REC_VERIFY) {
            app->cnt.rec_failed++;
            if (app->rec.consecutive < 255u)
                app->rec.consecutive++;
        }
        app->cnt.rec_faults++;
        app->rec.phase = DR_REC_WAIT;
        app->rec.limited = 0;
        app->rec.fault_us = now_us;
        app->rec.next_us = now_us + backoff_of(rc, app->rec.consecutive);
        app->rec.faults = faults;
        for (unsigned j = 0; j < DR_N_JOINTS; j++)
            app->rec.axis_error[j] = app->axis[j].errors_seen;
        hal_log(log, HAL_LOG_WARN, "recovery: fault, safe state (DR_FAULT_* bits)",
                (int32_t)faults);
    }
    app->rec.faults |= faults;
    int b = rec_blocked(app, faults, armed, now_us);
    if (b == 2) {
        if (app->rec.phase != DR_REC_LATCHED) {
            app->rec.phase = DR_REC_LATCHED;
            app->cnt.rec_latched++;
            uint32_t e = 0;
            for (unsigned j = 0; j < DR_N_JOINTS; j++)
                e |= app->axis[j].errors_seen;
            hal_log(log, HAL_LOG_ERROR,
                    "recovery: latched until an operator clears it (driver error bits)",
                    (int32_t)e);
        }
        return;
    }
    if (app->rec.phase == DR_REC_LATCHED)
        app->rec.phase = DR_REC_WAIT; /* cannot happen without a clear; kept for safety */
    if (b == 1 || (int32_t)(now_us - app->rec.next_us) < 0)
        return;
    /* tries in the last 60 s */
    unsigned recent = 0;
    dr_us_t oldest = now_us;
    for (unsigned i = 0; i < app->rec.n_tries; i++) {
        dr_us_t t = app->rec.try_us[i];
        if (dr_us_elapsed(now_us, t) < 60000000u) {
            recent++;
            if ((int32_t)(t - oldest) < 0)
                oldest = t;
        }
    }
    unsigned cap = rc->max_per_min < DR_APP_REC_WINDOW ? rc->max_per_min : DR_APP_REC_WINDOW;
    if (recent >= cap) {
        if (!app->rec.limited) {
            app->rec.limited = 1;
            app->cnt.rec_rate_limited++;
            hal_log(log, HAL_LOG_WARN, "recovery: tries per minute used up (max)", (int32_t)cap);
        }
        app->rec.next_us = oldest + 60000000u;
        return;
    }
    app->rec.try_us[app->rec.try_head] = now_us;
    app->rec.try_head = (uint8_t)((app->rec.try_head + 1u) % DR_APP_REC_WINDOW);
    if (app->rec.n_tries < DR_APP_REC_WINDOW)
        app->rec.n_tries++;
    app->cnt.rec_attempts++;
    hal_log(log, HAL_LOG_WARN, "recovery: Clear_Errors and re-arm (try)",
            (int32_t)app->cnt.rec_attempts);
    dr_core_clear_faults(&app->core);
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        dr_axis_clear(&app->axis[j], now_us);
    app->raised = 0;
    app->pending = 0;
    app->rec.phase = DR_REC_VERIFY;
    app->rec.try_us_last = now_us;
}

/* core step; drivers; torques; gaze, trial, cell; status and CAN reports. */
void dr_app_tick(dr_app_t *app, dr_us_t now_us)
{
    const hal_t *h = app->hal;
    const dr_app_cfg_t *cfg = app->cfg;
    dr_core_in_t in = {0};
    dr_core_out_t out;
    if (!app->started)
        start_frames(app, now_us);
    if (cfg->version_check && cfg->profile->query_version && app->version_seen != ALL_JOINTS &&
        app->started == 1 && dr_us_elapsed(now_us, app->start_us) >= cfg->version_timeout_us) {
        app->started = 2;
        app->cnt.version_unanswered++;
        hal_log(h->log, HAL_LOG_WARN,
                "app: no Get_Version answer from a driver (joints mask answered)",
                (int32_t)app->version_seen);
    }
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
            dr_nm_q16_t tq = st == DR_AXIS_ARMED ? motor_torque_of_joint(cfg, j, out.torque[j]) : 0;
            (void)cfg->profile->torque(&t, cfg->node[j], tq);
            send(app, &t);
        }
    }
    recover(app, out.armed, now_us);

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

    /* the status record only in a tick that sends it (telemetry, CAN heartbeat, CAN status) */
    int want_status = cfg->status_period_us &&
                      dr_us_elapsed(now_us, app->last_status_us) >= cfg->status_period_us;
    int want_hb = can_hb_due(app, now_us), want_can_status = can_status_due(app, now_us);
    if (want_status || want_hb || want_can_status) {
        hal_arm_status_t s;
        dr_app_status(&s, app);
        s.t_us = now_us;
        if (want_status) {
            (void)hal_tlm_arm_status(h->tlm, &s);
            app->last_status_us = now_us;
        }
        can_reports(app, &s, now_us, want_hb, want_can_status);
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

/* dr_app_clear_faults for the joints in mask (0: all), the policy reset. */
void dr_app_operator_clear(dr_app_t *app, uint8_t joints, dr_us_t now_us)
{
    if (joints == 0u)
        joints = 0xFFu;
    app->cnt.operator_clears++;
    hal_log(app->hal->log, HAL_LOG_WARN, "operator: clear latched faults (joints mask)",
            (int32_t)joints);
    dr_core_clear_faults(&app->core);
    for (unsigned j = 0; j < DR_N_JOINTS; j++)
        if (joints & (1u << j))
            dr_axis_clear(&app->axis[j], now_us);
    app->raised = 0;
    app->pending = 0;
    app->version_bad &= (uint8_t)~joints;
    app->rec.phase = DR_REC_IDLE;
    app->rec.consecutive = 0;
    app->rec.n_tries = 0;
}

/* dr_core_set_mode. */
void dr_app_set_mode(dr_app_t *app, dr_mode_t mode)
{
    dr_core_set_mode(&app->core, mode);
}
