/* exp_stack.c: the default world of the experiment: the firmware application (dr_app: core +
 * ODrive codec + driver state machines) on the hal/inproc port, and the simulator (dr_sim's
 * sim_world: ODE arm, two virtual ODrive drivers, head and log-polar camera, scenarios) as a
 * library, on one in-process CAN bus (node 0 the firmware, node 1 the simulator's drivers), in
 * lockstep:
 *
 *   dr_app_poll -> (a full set of encoder estimates) dr_app_tick -> its gaze requests to
 *   sim_world_gaze_request -> sim_world_step -> time += dt.
 *
 * Fixations come from the simulated head (its camera, or with --direct the ideal head) through
 * hal/inproc's fixation queue (sim_fixation_to_hal: doubles -> Q15.16, confidence clamped); the firmware's telemetry (gaze requests, trials) goes to
 * hal/inproc's telemetry sink. The ground truth of each reach is the world's sim_reach_t; the
 * firmware sees none of it.
 *
 * With --lcm (exp_lcm.h) the firmware's telemetry goes through a tee to LCM as well, and the
 * head's fixations and the ground truth (50 Hz of simulated time) are published beside; without
 * it nothing here differs.
 *
 * exp_stack.h opens the loop to the fault tests (extra bus nodes, bus hooks, a fixation filter,
 * an after-step hook, the bus / app / world); with the default options it is the experiment's
 * loop exactly. */
#include <stdlib.h>
#include <string.h>

#include "firmware/app/fw_app.h"
#include "firmware/can/odrive.h"
#include "hal/inproc/inproc.h"
#include "sim/world.h"
#include "tools/experiment/exp_backend.h"
#include "tools/experiment/exp_book.h"
#include "tools/experiment/exp_fit.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_lcm.h"
#include "tools/experiment/exp_stack.h"

#define TARGET_REREQUEST_US 2000000u /* > the head's seek timeout: a lost target is re-asked */

struct exp_stack {
    exp_stack_opts_t opt;
    sim_plant_t plant;
    sim_world_cfg_t wcfg;
    sim_world_t world;
    hal_bus_t bus;
    hal_clock_sim_t clk;
    hal_fixq_t fixq;
    hal_tlmq_t tlmq;
    hal_t hal;
    dr_app_cfg_t acfg;
    dr_core_cfg_t cfg;
    dr_app_t app;
    dr_us_t now_us;
    exp_book_t book;     /* the scenario's reaches, trials and end */
    uint32_t fix_dropped;
    int eval_index;      /* evaluation reaches presented (for the target of each) */
    exp_lcm_t *lcm;      /* --lcm: NULL off */
    exp_lcm_tee_t tee;   /* the firmware's telemetry to tlmq and LCM */
};

static void on_fixation(void *ctx, const sim_fixation_t *f)
{
    exp_stack_t *s = ctx;
    hal_fixation_t h;
    sim_fixation_to_hal(&h, f);
    if (s->lcm)
        exp_lcm_fixation(s->lcm, &h);
    if (s->opt.fixation_filter && !s->opt.fixation_filter(s->opt.user, &h))
        return; /* lost on the way */
    if (hal_fixq_push(&s->fixq, &h) != HAL_OK)
        s->fix_dropped++;
}

static void on_reach(void *ctx, const sim_reach_t *r)
{
    exp_book_reach(&((exp_stack_t *)ctx)->book, r);
}

static void on_gaze(void *user, uint8_t look_at, uint32_t seq)
{
    exp_stack_t *s = user;
    (void)seq;
    if (s->book.done)
        return;
    int acted = sim_world_gaze_request(&s->world, look_at, s->now_us);
    if (s->opt.on_gaze)
        s->opt.on_gaze(s->opt.user, look_at);
    exp_book_gaze(&s->book, &s->world, look_at, acted);
}

static void on_trial(void *user, const hal_trial_t *t)
{
    exp_book_trial(&((exp_stack_t *)user)->book, t->settled, t->updated);
}

static void set_world_scenario(exp_stack_t *s, int kind, int count)
{
    sim_scenario_t sc = {kind, count > 0 ? count : 1};
    sim_world_set_scenario(&s->world, &sc);
}

static int s_start(void *ctx, exp_sc_t sc, int n)
{
    exp_stack_t *s = ctx;
    exp_book_start(&s->book, sc, n);
    dr_app_set_mode(&s->app, sc == EXP_SC_TRAIN  ? DR_MODE_TRAIN
                             : sc == EXP_SC_EVAL ? DR_MODE_EVALUATE
                                                 : DR_MODE_TRACK);
    set_world_scenario(s, sc == EXP_SC_TRAIN  ? SIM_SCEN_TRAIN
                          : sc == EXP_SC_EVAL ? SIM_SCEN_EVALUATE
                                              : SIM_SCEN_TRACK,
                       n);
    return 0;
}

/* One lockstep step of the loop, no scenario bookkeeping. */
static void step_loop(exp_stack_t *s)
{
    if (s->lcm)
        exp_lcm_set_time(s->lcm, s->now_us);
    hal_clock_sim_set(&s->clk, s->now_us);
    hal_bus_advance(&s->bus, s->now_us);
    dr_app_poll(&s->app, s->now_us);
    if (dr_app_tick_ready(&s->app))
        dr_app_tick(&s->app, s->now_us);
    sim_world_step(&s->world, s->now_us);
    if (s->lcm && exp_lcm_truth_due(s->lcm)) {
        sim_truth_t t;
        sim_world_truth(&s->world, &t);
        exp_lcm_truth(s->lcm, &t);
    }
    if (s->opt.after_step)
        s->opt.after_step(s->opt.user);
    s->now_us += sim_world_dt_us(&s->world);
}

static int s_step(void *ctx)
{
    exp_stack_t *s = ctx;
    if (s->book.done)
        return 0;
    step_loop(s);
    /* training: the world's N targets are done but some trials did not update the map
     * (the hand was not seen): present the remaining ones */
    int more = exp_book_train_more(&s->book, &s->world, s->app.core.learn.phase);
    if (more > 0)
        set_world_scenario(s, SIM_SCEN_TRAIN, more);
    if (s->book.sc == EXP_SC_TRACK && sim_world_done(&s->world)) {
        s->book.done = 1;
        dr_app_set_mode(&s->app, DR_MODE_TRAIN);
    }
    if (s->app.core.learn.phase == DR_PHASE_SAFE) {
        fprintf(stderr,
                "\ndevreach-experiment: the firmware went to its safe state (faults 0x%04x)\n",
                (unsigned)s->app.core.faults);
        return -1;
    }
    return s->book.done ? 0 : 1;
}

static int s_poll(void *ctx, exp_rec_t *rec)
{
    return exp_book_poll(&((exp_stack_t *)ctx)->book, rec);
}

static dr_core_t *s_core(void *ctx)
{
    return &((exp_stack_t *)ctx)->app.core;
}

static const dr_core_cfg_t *s_cfg(void *ctx)
{
    return &((exp_stack_t *)ctx)->cfg;
}

static void s_sample(void *ctx, exp_sample_t *o)
{
    exp_stack_t *s = ctx;
    sim_truth_t t;
    sim_world_truth(&s->world, &t);
    memset(o, 0, sizeof *o);
    o->t_s = (double)t.t_us * 1e-6;
    o->q_rad[0] = t.q_rad[0];
    o->q_rad[1] = t.q_rad[1];
    o->hand_mm[0] = t.hand_mm[0];
    o->hand_mm[1] = t.hand_mm[1];
    o->target_mm[0] = t.target_mm[0];
    o->target_mm[1] = t.target_mm[1];
    o->tau_nm[0] = dr_q16_to_double(s->app.core.torque[0]);
    o->tau_nm[1] = dr_q16_to_double(s->app.core.torque[1]);
    dr_rad_q16_t eq[DR_N_JOINTS] = {dr_q16_of_double(t.q_rad[0]), dr_q16_of_double(t.q_rad[1])};
    dr_field_equilibrium(eq, &s->cfg.field, s->app.core.ramp.c);
    o->qv_rad[0] = dr_q16_to_double(eq[0]);
    o->qv_rad[1] = dr_q16_to_double(eq[1]);
    o->phase = s->app.core.learn.phase;
}

static int s_change_body(void *ctx, const exp_change_t *c)
{
    return exp_change_world(&((exp_stack_t *)ctx)->world, c);
}

static double s_time(void *ctx)
{
    return (double)((exp_stack_t *)ctx)->now_us * 1e-6;
}

static void s_destroy(void *ctx)
{
    exp_stack_t *s = ctx;
    sim_world_free(&s->world);
    free(s);
}

void exp_stack_opts_default(exp_stack_opts_t *o)
{
    memset(o, 0, sizeof *o);
}

int exp_stack_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                     uint32_t seed, exp_lcm_t *lcm)
{
    exp_stack_opts_t o;
    exp_stack_opts_default(&o);
    o.lcm = lcm;
    return exp_stack_create_opts(be, p, cfg, seed, &o);
}

int exp_stack_create_opts(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                          uint32_t seed, const exp_stack_opts_t *o)
{
    exp_stack_t *s = calloc(1, sizeof *s);
    if (!s)
        return -1;
    if (o)
        s->opt = *o;
    else
        exp_stack_opts_default(&s->opt);
    exp_lcm_t *lcm = s->opt.lcm;
    s->plant = *p;
    s->cfg = *cfg;
    s->cfg.learn.target_rerequest_us = TARGET_REREQUEST_US;
    if (s->opt.extra_nodes > HAL_BUS_MAX_NODES - 2u ||
        hal_bus_init(&s->bus, 2u + s->opt.extra_nodes, seed) != 0) {
        fprintf(stderr, "devreach-experiment: bad bus (%u extra nodes)\n", s->opt.extra_nodes);
        free(s);
        return -1;
    }
    for (unsigned i = 0; i < s->opt.n_hooks; i++)
        if (hal_bus_add_hook(&s->bus, &s->opt.hooks[i]) < 0) {
            fprintf(stderr, "devreach-experiment: bad bus hook %u\n", i);
            free(s);
            return -1;
        }
    sim_world_cfg_default(&s->wcfg);
    s->wcfg.plant = *p;
    s->wcfg.scenario.kind = SIM_SCEN_EVALUATE;
    s->wcfg.scenario.count = 1;
    s->wcfg.seed = seed;
    s->wcfg.can = hal_bus_node(&s->bus, 1);
    s->wcfg.on_fixation = on_fixation;
    s->wcfg.fix_ctx = s;
    s->wcfg.on_reach = on_reach;
    s->wcfg.reach_ctx = s;
    s->wcfg.head_model = s->opt.head_model;
    char err[256];
    if (sim_world_init(&s->world, &s->wcfg, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-experiment: simulator: %s\n", err);
        free(s);
        return -1;
    }
    /* the world starts with a scenario; the experiment sets its own at each phase */
    s->book.done = 1;
    hal_tlmq_callbacks_t cb;
    memset(&cb, 0, sizeof cb);
    cb.on_gaze = on_gaze;
    cb.on_trial = on_trial;
    cb.user = s;
    s->hal.can = hal_bus_node(&s->bus, 0);
    s->hal.clock = hal_clock_sim_init(&s->clk, 0);
    s->hal.storage = NULL;
    s->hal.fix = hal_fixq_init(&s->fixq);
    s->hal.tlm = hal_tlmq_init(&s->tlmq, &cb);
    s->lcm = lcm;
    if (lcm) {
        exp_lcm_world_start(lcm);
        s->hal.tlm = exp_lcm_tee_init(&s->tee, s->hal.tlm, lcm);
    }
    s->hal.log = NULL;
    dr_app_cfg_default(&s->acfg);
    s->acfg.node[0] = (uint8_t)p->node_id[0];
    s->acfg.node[1] = (uint8_t)p->node_id[1];
    if (s->opt.hb_timeout_us)
        s->acfg.axis.hb_timeout_us = s->opt.hb_timeout_us;
    int rc = dr_app_init(&s->app, &s->acfg, &s->cfg, &s->hal);
    if (rc != 0) {
        fprintf(stderr, "devreach-experiment: the firmware rejected its configuration (%d)\n",
                rc);
        sim_world_free(&s->world);
        free(s);
        return -1;
    }
    memset(be, 0, sizeof *be);
    be->name = "stack";
    be->ctx = s;
    be->start = s_start;
    be->step = s_step;
    be->poll = s_poll;
    be->core = s_core;
    be->cfg = s_cfg;
    be->sample = s_sample;
    be->change_body = s_change_body;
    be->sim_time = s_time;
    be->destroy = s_destroy;
    return 0;
}

exp_stack_t *exp_stack_of(const exp_backend_t *be)
{
    return be && be->start == s_start ? (exp_stack_t *)be->ctx : NULL;
}

hal_bus_t *exp_stack_bus(exp_stack_t *s)
{
    return &s->bus;
}

dr_app_t *exp_stack_app(exp_stack_t *s)
{
    return &s->app;
}

sim_world_t *exp_stack_world(exp_stack_t *s)
{
    return &s->world;
}

hal_fixq_t *exp_stack_fixq(exp_stack_t *s)
{
    return &s->fixq;
}

uint32_t exp_stack_fix_dropped(const exp_stack_t *s)
{
    return s->fix_dropped;
}

dr_us_t exp_stack_now_us(const exp_stack_t *s)
{
    return s->now_us;
}

void exp_stack_idle(exp_stack_t *s, unsigned steps)
{
    for (unsigned i = 0; i < steps; i++)
        step_loop(s);
}
