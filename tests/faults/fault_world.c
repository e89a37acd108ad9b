/* fault_world.c: the experiment's closed loop (exp_stack.h) with fault hooks, lost fixations and
 * a tap (fault_world.h). */
#include "tests/faults/fault_world.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/fixed_host.h"
#include "firmware/can/odrive_proto.h"
#include "tests/f32_le.h"
#include "tools/experiment/exp.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_learner.h"

/* The stack's fixation filter: the head made one; lose fix_loss_q16 of them (LCM is UDP). */
static int keep_fixation(void *user, const hal_fixation_t *f)
{
    fault_world_t *w = user;
    (void)f;
    w->fix_made++;
    if (w->fix_loss_q16) {
        w->fix_rng = w->fix_rng * 6364136223846793005ull + 1442695040888963407ull;
        if ((uint32_t)(w->fix_rng >> 48) < w->fix_loss_q16) {
            w->fix_lost++;
            return 0;
        }
    }
    return 1;
}

/* The stack's after-step hook: everything the tap received, torque commands checked with IEEE
 * floats. */
static void tap_drain(void *user)
{
    fault_world_t *w = user;
    hal_can_t *tap = hal_bus_node(w->bus, FAULT_NODE_TAP);
    hal_can_frame_t f;
    while (hal_can_recv(tap, &f) == 1) {
        w->tap.frames++;
        uint32_t node = DR_ODRV_NODE_OF(f.id), cmd = DR_ODRV_CMD_OF(f.id);
        int drv = -1;
        for (int j = 0; j < DR_N_JOINTS; j++)
            if (node == (uint32_t)w->plant.node_id[j])
                drv = j;
        int from_drv = drv >= 0 && (cmd == DR_ODRV_HEARTBEAT || cmd == DR_ODRV_GET_ENCODER_ESTIMATES);
        if (from_drv)
            w->tap.from_drv++;
        else
            w->tap.from_fw++;
        if (drv >= 0 && cmd == DR_ODRV_SET_INPUT_TORQUE && !(f.flags & HAL_CAN_RTR)) {
            w->tap.torque_frames++;
            double t = f.dlc >= 4u ? (double)dr_test_f32_get(f.data) : NAN; /* ODrive: f32 at 0..3 */
            double lim = dr_q16_to_double(w->cfg.safety.torque_max[drv]);
            if (!isfinite(t) || fabs(t) > lim + 1e-5)
                w->tap.torque_bad++;
            if (isfinite(t) && fabs(t) > w->tap.torque_max_seen[drv])
                w->tap.torque_max_seen[drv] = fabs(t);
        }
    }
}

/* Run the stack's scenario to its end (the experiment's lockstep step); every finished reach of
 * an evaluation is added to the figures. 0, or -1 when it stalls or the firmware goes to SAFE. */
static int run(fault_world_t *w, int evaluating, double max_sim_s)
{
    double t0 = w->be.sim_time(w->be.ctx);
    int rc;
    for (;;) {
        rc = w->be.step(w->be.ctx);
        exp_rec_t r;
        while (w->be.poll(w->be.ctx, &r) == 1) {
            if (!evaluating)
                continue;
            if (r.measured && r.target >= 0) {
                w->eval_sum_mm += r.error_mm;
                w->eval_sum2_mm += r.error_mm * r.error_mm;
                w->eval_n++;
            } else {
                w->eval_missing++;
            }
        }
        if (rc <= 0)
            break;
        if (w->be.sim_time(w->be.ctx) - t0 > max_sim_s) {
            fprintf(stderr, "fault_world: stalled (phase %d)\n", w->app->core.learn.phase);
            rc = -1;
            break;
        }
    }
    w->fix_dropped = exp_stack_fix_dropped(w->stack);
    if (rc < 0 && w->app->core.learn.phase == DR_PHASE_SAFE) {
        w->safe_entries++;
        fprintf(stderr, "fault_world: the firmware went to SAFE at t = %.3f s (faults 0x%04x)\n",
                (double)exp_stack_now_us(w->stack) * 1e-6, (unsigned)w->app->core.faults);
    }
    return rc;
}

int fault_world_train(fault_world_t *w, int n)
{
    if (w->be.start(w->be.ctx, EXP_SC_TRAIN, n) != 0)
        return -1;
    return run(w, 0, exp_sc_budget_s(EXP_SC_TRAIN, n));
}

int fault_world_evaluate(fault_world_t *w, int reaches, double *mean_mm)
{
    w->eval_sum_mm = w->eval_sum2_mm = 0;
    w->eval_n = w->eval_missing = 0;
    if (w->be.start(w->be.ctx, EXP_SC_EVAL, reaches) != 0)
        return -1;
    if (run(w, 1, exp_sc_budget_s(EXP_SC_EVAL, reaches)) != 0)
        return -1;
    if (w->eval_n == 0) {
        fprintf(stderr, "fault_world: no evaluation reach was measured\n");
        return -1;
    }
    *mean_mm = w->eval_sum_mm / w->eval_n;
    return 0;
}

void fault_world_settle(fault_world_t *w, unsigned ms)
{
    hal_bus_clear_hooks(w->bus);
    exp_stack_idle(w->stack, ms); /* 1 ms steps */
    w->fix_dropped = exp_stack_fix_dropped(w->stack);
}

int fault_world_init(fault_world_t *w, uint32_t seed, const hal_bus_hook_t *hooks, unsigned n,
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
    if (dr_core_cfg_check(&w->cfg) != 0) {
        fprintf(stderr, "fault_world: bad firmware configuration\n");
        return -1;
    }
    exp_stack_opts_t so;
    exp_stack_opts_default(&so);
    so.extra_nodes = 1; /* the tap, FAULT_NODE_TAP */
    so.hooks = hooks;
    so.n_hooks = n;
    so.hb_timeout_us = hb_timeout_us;
    so.fixation_filter = keep_fixation;
    so.after_step = tap_drain;
    so.user = w;
    if (exp_stack_create_opts(&w->be, &w->plant, &w->cfg, seed, &so) != 0)
        return -1;
    w->stack = exp_stack_of(&w->be);
    w->bus = exp_stack_bus(w->stack);
    w->app = exp_stack_app(w->stack);
    w->world = exp_stack_world(w->stack);
    w->fixq = exp_stack_fixq(w->stack);
    return 0;
}

void fault_world_free(fault_world_t *w)
{
    if (w->stack)
        w->be.destroy(w->be.ctx);
    w->stack = NULL;
}
