/* fault_world.c: the experiment's closed loop with fault hooks and a tap (fault_world.h). */
#include "tests/faults/fault_world.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/can/odrive_proto.h"
#include "tools/experiment/exp.h"
#include "tools/experiment/exp_fw.h"

#define TARGET_REREQUEST_US 2000000u

static void on_fixation(void *ctx, const sim_fixation_t *f)
{
    fw_world_t *w = ctx;
    w->fix_made++;
    if (w->fix_loss_q16) {
        w->fix_rng = w->fix_rng * 6364136223846793005ull + 1442695040888963407ull;
        if ((uint32_t)(w->fix_rng >> 48) < w->fix_loss_q16) {
            w->fix_lost++;
            return;
        }
    }
    hal_fixation_t h;
    memset(&h, 0, sizeof h);
    h.t_us = f->t_us;
    h.seq = f->seq;
    h.kind = (uint8_t)f->kind;
    h.pan = exp_q16(f->pan_rad);
    h.tilt = exp_q16(f->tilt_rad);
    h.confidence = exp_q16(f->confidence);
    if (hal_fixq_push(&w->fixq, &h) != HAL_OK)
        w->fix_dropped++;
}

static void on_reach(void *ctx, const sim_reach_t *r)
{
    fw_world_t *w = ctx;
    w->cur_measured = 1;
    w->cur_target = r->target_index;
    w->cur_error_mm = r->error_mm;
}

static void on_gaze(void *user, uint8_t look_at, uint32_t seq)
{
    fw_world_t *w = user;
    (void)seq;
    if (w->done)
        return;
    int acted = sim_world_gaze_request(&w->world, look_at, w->now_us);
    if (!acted && look_at == HAL_GAZE_TARGET && sim_world_done(&w->world))
        w->done = w->evaluating || w->n_updates >= w->n_goal;
}

static void on_trial(void *user, const hal_trial_t *t)
{
    fw_world_t *w = user;
    if (t->updated)
        w->n_updates++;
    if (w->evaluating && w->cur_measured && w->cur_target >= 0) {
        w->eval_sum_mm += w->cur_error_mm;
        w->eval_sum2_mm += w->cur_error_mm * w->cur_error_mm;
        w->eval_n++;
    } else if (w->evaluating) {
        w->eval_missing++;
    }
    w->cur_measured = 0;
}

static float f32_of(const uint8_t *d)
{
    uint32_t b = (uint32_t)d[0] | (uint32_t)d[1] << 8 | (uint32_t)d[2] << 16 |
                 (uint32_t)d[3] << 24;
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* Everything the tap received: torque commands checked with IEEE floats. */
static void tap_drain(fw_world_t *w)
{
    hal_can_t *tap = hal_bus_node(&w->bus, FW_NODE_TAP);
    hal_can_frame_t f;
    while (hal_can_recv(tap, &f) == 1) {
        w->tap.frames++;
        uint32_t node = DR_ODRV_NODE_OF(f.id), cmd = DR_ODRV_CMD_OF(f.id);
        int drv = -1;
        for (int j = 0; j < DR_N_JOINTS; j++)
            if (node == w->acfg.node[j])
                drv = j;
        int from_drv = drv >= 0 && (cmd == DR_ODRV_HEARTBEAT || cmd == DR_ODRV_GET_ENCODER_ESTIMATES);
        if (from_drv)
            w->tap.from_drv++;
        else
            w->tap.from_fw++;
        if (drv >= 0 && cmd == DR_ODRV_SET_INPUT_TORQUE && !(f.flags & HAL_CAN_RTR)) {
            w->tap.torque_frames++;
            double t = f.dlc == 4u ? (double)f32_of(f.data) : NAN;
            double lim = exp_d(w->cfg.safety.torque_max[drv]);
            if (!isfinite(t) || fabs(t) > lim + 1e-5)
                w->tap.torque_bad++;
            if (isfinite(t) && fabs(t) > w->tap.torque_max_seen[drv])
                w->tap.torque_max_seen[drv] = fabs(t);
        }
    }
}

static void set_scenario(fw_world_t *w, int kind, int count)
{
    sim_scenario_t sc = {kind, count > 0 ? count : 1};
    sim_world_set_scenario(&w->world, &sc);
}

/* One lockstep step (exp_stack.c's s_step). 1 running, 0 done, -1 SAFE. */
static int step(fw_world_t *w)
{
    if (w->done)
        return 0;
    hal_clock_sim_set(&w->clk, w->now_us);
    hal_bus_advance(&w->bus, w->now_us);
    dr_app_poll(&w->app, w->now_us);
    if (dr_app_tick_ready(&w->app))
        dr_app_tick(&w->app, w->now_us);
    sim_world_step(&w->world, w->now_us);
    tap_drain(w);
    w->now_us += sim_world_dt_us(&w->world);
    if (!w->evaluating && sim_world_done(&w->world) && w->n_updates < w->n_goal &&
        w->app.core.learn.phase == DR_PHASE_REST)
        set_scenario(w, SIM_SCEN_TRAIN, w->n_goal - w->n_updates);
    if (w->app.core.learn.phase == DR_PHASE_SAFE) {
        w->safe_entries++;
        fprintf(stderr, "fault_world: the firmware went to SAFE at t = %.3f s (faults 0x%04x)\n",
                (double)w->now_us * 1e-6, (unsigned)w->app.core.faults);
        return -1;
    }
    return w->done ? 0 : 1;
}

static int run(fw_world_t *w, double max_sim_s)
{
    double elapsed_us = 0, max_us = max_sim_s * 1e6;
    for (;;) {
        int r = step(w);
        if (r <= 0)
            return r;
        elapsed_us += sim_world_dt_us(&w->world);
        if (elapsed_us > max_us) {
            fprintf(stderr, "fault_world: stalled (phase %d, %d of %d updates)\n",
                    w->app.core.learn.phase, w->n_updates, w->n_goal);
            return -1;
        }
    }
}

int fw_world_train(fw_world_t *w, int n)
{
    w->evaluating = 0;
    w->n_goal = n;
    w->n_updates = 0;
    w->done = 0;
    w->cur_measured = 0;
    dr_app_set_mode(&w->app, DR_MODE_TRAIN);
    set_scenario(w, SIM_SCEN_TRAIN, n);
    return run(w, 20.0 * n + 60.0);
}

int fw_world_evaluate(fw_world_t *w, int reaches, double *mean_mm)
{
    w->evaluating = 1;
    w->n_goal = 0;
    w->done = 0;
    w->cur_measured = 0;
    w->eval_sum_mm = w->eval_sum2_mm = 0;
    w->eval_n = w->eval_missing = 0;
    dr_app_set_mode(&w->app, DR_MODE_EVALUATE);
    set_scenario(w, SIM_SCEN_EVALUATE, reaches);
    int rc = run(w, 30.0 * 3 * reaches);
    w->evaluating = 0;
    if (rc != 0)
        return -1;
    if (w->eval_n == 0) {
        fprintf(stderr, "fault_world: no evaluation reach was measured\n");
        return -1;
    }
    *mean_mm = w->eval_sum_mm / w->eval_n;
    return 0;
}

void fw_world_settle(fw_world_t *w, unsigned ms)
{
    hal_bus_clear_hooks(&w->bus);
    for (unsigned i = 0; i < ms; i++) {
        hal_clock_sim_set(&w->clk, w->now_us);
        hal_bus_advance(&w->bus, w->now_us);
        dr_app_poll(&w->app, w->now_us);
        if (dr_app_tick_ready(&w->app))
            dr_app_tick(&w->app, w->now_us);
        sim_world_step(&w->world, w->now_us);
        tap_drain(w);
        w->now_us += sim_world_dt_us(&w->world);
    }
}

int fw_world_init(fw_world_t *w, uint32_t seed, const hal_bus_hook_t *hooks, unsigned n,
                  uint32_t hb_timeout_us)
{
    memset(w, 0, sizeof *w);
    sim_plant_default(&w->plant);
    dr_core_cfg_default(&w->cfg);
    exp_fit_cfg_to_plant(&w->cfg, &w->plant);
    exp_learner_t l;
    exp_learner_default(&l);
    exp_apply_learner(&w->cfg, &l);
    w->cfg.seed = seed;
    w->fix_rng = seed;
    w->cfg.learn.target_rerequest_us = TARGET_REREQUEST_US;
    if (dr_core_cfg_check(&w->cfg) != 0) {
        fprintf(stderr, "fault_world: bad firmware configuration\n");
        return -1;
    }
    if (hal_bus_init(&w->bus, 3, seed) != HAL_OK)
        return -1;
    for (unsigned i = 0; i < n; i++)
        if (hal_bus_add_hook(&w->bus, &hooks[i]) < 0) {
            fprintf(stderr, "fault_world: bad fault hook %u\n", i);
            return -1;
        }
    sim_world_cfg_default(&w->wcfg);
    w->wcfg.plant = w->plant;
    w->wcfg.scenario.kind = SIM_SCEN_EVALUATE;
    w->wcfg.scenario.count = 1;
    w->wcfg.seed = seed;
    w->wcfg.can = hal_bus_node(&w->bus, FW_NODE_DRV);
    w->wcfg.on_fixation = on_fixation;
    w->wcfg.fix_ctx = w;
    w->wcfg.on_reach = on_reach;
    w->wcfg.reach_ctx = w;
    char err[256];
    if (sim_world_init(&w->world, &w->wcfg, err, sizeof err) != 0) {
        fprintf(stderr, "fault_world: simulator: %s\n", err);
        return -1;
    }
    w->done = 1;
    hal_tlmq_callbacks_t cb;
    memset(&cb, 0, sizeof cb);
    cb.on_gaze = on_gaze;
    cb.on_trial = on_trial;
    cb.user = w;
    w->hal.can = hal_bus_node(&w->bus, FW_NODE_FW);
    w->hal.clock = hal_clock_sim_init(&w->clk, 0);
    w->hal.storage = NULL;
    w->hal.fix = hal_fixq_init(&w->fixq);
    w->hal.tlm = hal_tlmq_init(&w->tlmq, &cb);
    w->hal.log = NULL;
    dr_app_cfg_default(&w->acfg);
    w->acfg.node[0] = (uint8_t)w->plant.node_id[0];
    w->acfg.node[1] = (uint8_t)w->plant.node_id[1];
    if (hb_timeout_us)
        w->acfg.axis.hb_timeout_us = hb_timeout_us;
    int rc = dr_app_init(&w->app, &w->acfg, &w->cfg, &w->hal);
    if (rc != 0) {
        fprintf(stderr, "fault_world: dr_app_init: %d\n", rc);
        sim_world_free(&w->world);
        return -1;
    }
    return 0;
}

void fw_world_free(fw_world_t *w)
{
    sim_world_free(&w->world);
}
