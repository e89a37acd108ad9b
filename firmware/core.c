/* core.c: the firmware core: dr_core_* of core.h, tying field, ramp, map, PRNG, learning loop
 * and safety together. dr_core_step is a pure function of (cfg, state, in). */
#include "firmware/core.h"

/* Defaults of every module (field.h, map.h, learn.h, safety.h), 1 kHz, seed 1. */
void dr_core_cfg_default(dr_core_cfg_t *cfg)
{
    cfg->control_hz = 1000u;
    cfg->seed = 1u;
    dr_field_cfg_default(&cfg->field);
    dr_map_cfg_default(&cfg->map);
    dr_learn_cfg_default(&cfg->learn, &cfg->field);
    dr_safety_cfg_default(&cfg->safety);
}

/* steps' = max(1, steps * hz' / hz). */
static uint32_t core_rescale(uint32_t steps, uint32_t hz_new, uint32_t hz_old)
{
    uint64_t s = hz_old ? ((uint64_t)steps * hz_new + hz_old / 2u) / hz_old : steps;
    return s == 0u ? 1u : (s > 1000000u ? 1000000u : (uint32_t)s);
}

/* control_hz and the ramp lengths in ticks (Eq. 11 n_steps) scaled with it. */
void dr_core_cfg_set_rate(dr_core_cfg_t *cfg, uint32_t control_hz)
{
    cfg->learn.reach_ramp_steps = core_rescale(cfg->learn.reach_ramp_steps, control_hz,
                                               cfg->control_hz);
    cfg->learn.return_ramp_steps = core_rescale(cfg->learn.return_ramp_steps, control_hz,
                                                cfg->control_hz);
    cfg->control_hz = control_hz;
    if (control_hz > 0u)
        cfg->safety.est_period_us = 1000000u / control_hz; /* T_est = 1 / f_control */
}

/* First failing module check, in the order rate, field, map, learn, safety. */
int dr_core_cfg_check(const dr_core_cfg_t *cfg)
{
    int rc;
    if (!cfg)
        return DR_ECFG_NULL;
    if (cfg->control_hz < 10u || cfg->control_hz > 10000u)
        return DR_ECFG_RATE;
    if ((rc = dr_field_cfg_check(&cfg->field)) != 0)
        return rc;
    if ((rc = dr_map_cfg_check(&cfg->map)) != 0)
        return rc;
    if ((rc = dr_learn_cfg_check(&cfg->learn, &cfg->map)) != 0)
        return rc;
    return dr_safety_cfg_check(&cfg->safety);
}

/* Map = ATNR reflexes (section 3.1), C = c_rest, phase REST, PRNG seeded, counters 0. */
int dr_core_init(dr_core_t *st, const dr_core_cfg_t *cfg)
{
    int rc = dr_core_cfg_check(cfg);
    if (rc != 0 || !st)
        return rc ? rc : DR_ECFG_NULL;
    dr_learn_init(&st->learn, &cfg->learn, &st->map, &cfg->map, &st->ramp);
    dr_prng_seed(&st->prng, cfg->seed);
    dr_safety_init(&st->safety);
    st->cnt.ticks = st->cnt.watchdog_trips = st->cnt.joint_limit_trips = 0;
    st->cnt.app_fault_trips = st->cnt.torque_clamps = st->cnt.guard_ticks = 0;
    st->cnt.safe_entries = st->cnt.map_updates = 0;
    st->faults = 0;
    st->leave_safe = 0;
    st->fix_acted = 0;
    st->now_us = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        st->q[j] = 0;
        st->qd[j] = 0;
        st->torque[j] = 0;
    }
    return 0;
}

/* The learning loop's fixation event (section 3.3 steps 2 and 5). */
int dr_core_on_fixation(dr_core_t *st, const dr_core_cfg_t *cfg, const hal_fixation_t *fix)
{
    if (!st || !cfg || !fix)
        return DR_ECFG_NULL;
    int rc = dr_learn_on_fixation(&st->learn, &st->ramp, &st->map, &st->prng, &cfg->learn,
                                  &cfg->map, fix);
    if (rc == 1)
        st->fix_acted = 1;
    return rc;
}

/* Latch new fault bits; enter SAFE on the first. */
static void core_fault(dr_core_t *st, uint16_t bits)
{
    uint16_t fresh = (uint16_t)(bits & ~st->faults);
    if (!fresh)
        return;
    if (fresh & DR_FAULT_FEEDBACK_WATCHDOG)
        st->cnt.watchdog_trips++;
    if (fresh & DR_FAULT_JOINT_LIMIT)
        st->cnt.joint_limit_trips++;
    if (fresh & (uint16_t)~(DR_FAULT_FEEDBACK_WATCHDOG | DR_FAULT_JOINT_LIMIT))
        st->cnt.app_fault_trips++;
    st->faults = (uint16_t)(st->faults | fresh);
}

/* the jump check of one arriving estimate (the fault itself: the next tick's plausibility) */
int dr_core_on_estimate(dr_core_t *st, const dr_core_cfg_t *cfg, unsigned j, dr_rad_q16_t q,
                        dr_us_t now_us)
{
    if (!st || !cfg || j >= DR_N_JOINTS)
        return DR_ECFG_NULL;
    return dr_safety_estimate(&st->safety, &cfg->safety, j, q, now_us) ? 1 : 0;
}

/* tick: watchdog -> faults -> learning loop (Eq. 11 ramp) -> field (Eq. 6) -> safety. */
void dr_core_step(dr_core_out_t *out, const dr_core_cfg_t *cfg, dr_core_t *st,
                  const dr_core_in_t *in)
{
    dr_safety_report_t rep;
    out->armed = 0;
    out->gaze_request = 0;
    out->trial_done = 0;
    out->cell_updated = 0;
    for (int j = 0; j < DR_N_JOINTS; j++)
        out->torque[j] = 0;

    st->now_us = in->now_us;
    st->cnt.ticks++;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        if (in->joints_fresh & (1u << j)) {
            st->q[j] = in->q[j];
            st->qd[j] = in->qd[j];
        }
    }
    if (st->leave_safe) {
        st->leave_safe = 0;
        dr_safety_reset(&st->safety);
        if (st->learn.phase == DR_PHASE_SAFE) {
            st->learn.now_us = in->now_us;
            dr_learn_leave_safe(&st->learn, &cfg->learn, &st->ramp);
        }
    }
    /* the nearest-index sweep pauses in a tick whose fixation was acted on (a read-out or an
     * update already ran in it) and while a map job runs (one of its steps runs in every
     * tick): reads do not depend on how far it got (map.h) */
    if (!st->fix_acted && st->learn.job_kind == DR_LEARN_JOB_NONE)
        dr_map_service(&st->map, &cfg->map, DR_MAP_SWEEP_PER_TICK);
    st->fix_acted = 0;
    if (dr_safety_plausible(&st->safety, &cfg->safety, in->q, in->qd, st->torque,
                            in->joints_fresh, in->now_us))
        core_fault(st, DR_FAULT_FEEDBACK_IMPLAUSIBLE);
    if (dr_safety_feedback(&st->safety, &cfg->safety, in->joints_fresh, in->now_us))
        core_fault(st, DR_FAULT_FEEDBACK_WATCHDOG);
    if (in->app_faults)
        core_fault(st, in->app_faults);

    int all_q = st->safety.have_q == DR_JOINTS_ALL;
    if (!st->faults) {
        if (st->learn.job_kind != DR_LEARN_JOB_NONE) { /* a map job: one step per tick */
            dr_learn_service(&st->learn, &st->ramp, &st->map, &st->prng, &cfg->learn, &cfg->map,
                             in->now_us);
        }
        dr_learn_step(&st->learn, &st->ramp, &cfg->learn, in->now_us, st->qd);
        if (all_q && !(st->learn.mode == DR_MODE_IDLE && st->learn.phase == DR_PHASE_REST)) {
            dr_field_torque(out->torque, &cfg->field, st->ramp.c, st->q, st->qd);
            dr_safety_apply(out->torque, &rep, &cfg->safety, st->q);
            if (rep.clamped)
                st->cnt.torque_clamps++;
            if (rep.guarded)
                st->cnt.guard_ticks++;
            if (rep.past_hard)
                core_fault(st, DR_FAULT_JOINT_LIMIT);
            else
                out->armed = 1;
        }
    }
    if (st->faults) {
        if (st->learn.phase != DR_PHASE_SAFE) {
            st->learn.now_us = in->now_us;
            dr_learn_enter_safe(&st->learn, &st->ramp);
            st->cnt.safe_entries++;
        }
        out->armed = 0;
        for (int j = 0; j < DR_N_JOINTS; j++)
            out->torque[j] = 0;
    }
    for (int j = 0; j < DR_N_JOINTS; j++)
        st->torque[j] = out->torque[j];

    out->gaze_request = st->learn.gaze_request;
    st->learn.gaze_request = 0;
    if (st->learn.trial_pending) {
        out->trial_done = 1;
        out->trial = st->learn.trial;
        st->learn.trial_pending = 0;
    }
    if (st->learn.cell_pending) { /* one per map update (a corrective submovement's too) */
        st->cnt.map_updates++;
        out->cell_updated = 1;
        out->cell = st->learn.cell;
        st->learn.cell_pending = 0;
    }
}

/* Pending mode, applied at the next REST (learn.c). */
void dr_core_set_mode(dr_core_t *st, dr_mode_t mode)
{
    dr_learn_set_mode(&st->learn, (uint8_t)mode);
}

/* faults = 0; SAFE is left at the next tick (watchdog re-armed there). */
void dr_core_clear_faults(dr_core_t *st)
{
    st->faults = 0;
    st->leave_safe = 1;
}

/* Status record from the state (counters, C_t, q, torque). */
void dr_core_status(hal_arm_status_t *out, const dr_core_t *st)
{
    const dr_fix_counters_t *f = &st->learn.fix;
    out->t_us = st->now_us;
    out->mode = st->learn.mode;
    out->phase = st->learn.phase;
    out->faults = st->faults;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        out->q[j] = st->q[j];
        out->qd[j] = st->qd[j];
        out->torque[j] = st->torque[j];
    }
    for (int m = 0; m < DR_N_PRIMS; m++)
        out->c[m] = st->ramp.c[m];
    out->trials = st->learn.train_trials;
    out->visited_cells = st->map.n_visited;
    out->can_rx = out->can_tx = out->can_rejected = out->can_unknown = 0;
    out->fix_accepted = f->accepted;
    out->fix_rejected = f->rej_kind + f->rej_order + f->rej_stale + f->rej_range +
                        f->rej_confidence;
    out->watchdog_trips = st->cnt.watchdog_trips;
    out->torque_clamps = st->cnt.torque_clamps;
}
