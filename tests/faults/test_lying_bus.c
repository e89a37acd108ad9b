/* test_lying_bus.c: drivers that lie (issue 20), on the experiment's closed loop
 * (tools/experiment/exp_stack.h: the firmware dr_app, the simulator's arm and virtual ODrive
 * drivers on one in-process CAN bus, in lockstep). A MUTATE hook of hal/inproc's bus rewrites
 * the drivers' Get_Encoder_Estimates from the first reach that begins after 4 s of training
 * (the heartbeats go on untouched):
 *   jump      the elbow's estimates jump by 0.1 turn (0.63 rad) and stay offset;
 *   freeze    the shoulder's estimate stops changing (the same payload again and again), the
 *             freeze check on (freeze_us = DR_SAFETY_FREEZE_US_ARM);
 *   misaddr   the elbow's estimates come with the shoulder's node id (a driver configured with
 *             the wrong node id);
 *   impostor  a copy of every estimate also comes from node 9, not one of the joints';
 *   burst     every 300 ms, the estimates of both joints are held back for 30 ms, then
 *             delivered at once (a gap shorter than the watchdog, then a burst);
 * Expected (firmware/safety.h): jump, freeze and misaddr take the firmware to its safe state
 * (DR_FAULT_FEEDBACK_IMPLAUSIBLE, or the watchdog for a joint whose estimates stopped) within
 * the check's time; impostor and burst are tolerated: training goes on. Always: no
 * Set_Input_Torque on the wire outside the torque limits, none but zero after SAFE, and the
 * map is bit-identical to what it was when the lie began unless training went on (tolerated
 * cases), i.e. nothing was learned from the lie before it was caught. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/can/odrive_proto.h"
#include "tests/f32_le.h"
#include "tests/testlib.h"
#include "tools/experiment/exp.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_learner.h"
#include "tools/experiment/exp_stack.h"

#define TAP_NODE 2u
#define LIE_AFTER_US 4000000u
#define BURST_PERIOD_US 300000u
#define BURST_GAP_US 30000u

enum { LIE_JUMP, LIE_FREEZE, LIE_MISADDR, LIE_IMPOSTOR, LIE_BURST, N_LIES };
static const char *const g_names[N_LIES] = {"jump", "freeze", "misaddr", "impostor", "burst"};

typedef struct {
    int lie;
    sim_plant_t plant;
    dr_core_cfg_t cfg;
    exp_backend_t be;
    exp_stack_t *s;
    dr_app_t *app;
    int started;               /* the lie began */
    uint8_t prev_phase;        /* the firmware's phase at the previous estimate */
    dr_us_t t_start_us;
    dr_map_t map_at_start;
    uint32_t trials_at_start;
    uint32_t lied;             /* frames rewritten, kept or added */
    uint8_t frozen[2][8];      /* freeze: the payload of each joint repeated */
    uint8_t have_frozen;
    hal_can_frame_t held[64];  /* burst: estimates held back */
    unsigned n_held;
    dr_us_t gap_start_us;
    uint32_t last_ticks, missed; /* the real-time fallback tick (see after_step) */
    uint32_t fallback_ticks;
    /* the tap */
    uint32_t torque_frames, torque_bad, torque_after_safe;
    double torque_max_seen;
} lie_t;

static lie_t g_l;

static int joint_of(const lie_t *l, uint32_t node)
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        if ((uint32_t)l->plant.node_id[j] == node)
            return j;
    return -1;
}

/* The MUTATE hook on every Get_Encoder_Estimates of the drivers' node. */
static int lie_hook(void *user, hal_bus_t *bus, hal_can_frame_t *f, unsigned from, dr_us_t now)
{
    lie_t *l = user;
    (void)from;
    int j = joint_of(l, DR_ODRV_NODE_OF(f->id));
    if (j < 0 || f->dlc != 8u || !l->app)
        return 1;
    if (!l->started) {
        uint8_t ph = l->app->core.learn.phase, prev = l->prev_phase;
        l->prev_phase = ph;
        if (now < LIE_AFTER_US || ph != DR_PHASE_REACH || prev == DR_PHASE_REACH)
            return 1; /* the lie begins with a reach */
        l->started = 1;
        l->t_start_us = now;
        l->map_at_start = l->app->core.map;
        l->trials_at_start = l->app->core.learn.train_trials;
        l->gap_start_us = now;
    }
    uint32_t other = (uint32_t)l->plant.node_id[1 - j];
    switch (l->lie) {
    case LIE_JUMP:
        if (j == 1) {
            dr_test_f32_put(f->data, dr_test_f32_get(f->data) + 0.1f);
            l->lied++;
        }
        return 1;
    case LIE_FREEZE:
        if (j == 0) {
            if (!(l->have_frozen & 1u)) {
                memcpy(l->frozen[0], f->data, 8);
                l->have_frozen |= 1u;
            }
            memcpy(f->data, l->frozen[0], 8);
            l->lied++;
        }
        return 1;
    case LIE_MISADDR:
        if (j == 1) {
            f->id = DR_ODRV_ID(other, DR_ODRV_GET_ENCODER_ESTIMATES);
            l->lied++;
        }
        return 1;
    case LIE_IMPOSTOR: {
        hal_can_frame_t c = *f;
        c.id = DR_ODRV_ID(9u, DR_ODRV_GET_ENCODER_ESTIMATES);
        dr_test_f32_put(c.data, dr_test_f32_get(c.data) + 0.3f);
        (void)hal_bus_inject(bus, from, &c);
        l->lied++;
        return 1;
    }
    case LIE_BURST:
    default: {
        uint32_t phase = dr_us_elapsed(now, l->gap_start_us) % BURST_PERIOD_US;
        if (phase < BURST_GAP_US && l->n_held < sizeof l->held / sizeof l->held[0]) {
            l->held[l->n_held++] = *f; /* held back */
            l->lied++;
            return 0;
        }
        for (unsigned k = 0; k < l->n_held; k++)
            (void)hal_bus_inject(bus, from, &l->held[k]);
        l->n_held = 0;
        return 1;
    }
    }
}

/* After every lockstep step: the tap; and, as devreach-fw --lockstep does, a tick after two
 * steps without a complete set of estimates (the stack's loop ticks only on complete sets, so
 * a joint whose estimates stopped would stop the firmware's clock, and its watchdog with it). */
static void after_step(void *user)
{
    lie_t *l = user;
    if (l->app->cnt.ticks == l->last_ticks) {
        if (++l->missed >= 2u) {
            dr_app_tick(l->app, exp_stack_now_us(l->s));
            l->fallback_ticks++;
            l->missed = 0;
        }
    } else {
        l->missed = 0;
    }
    l->last_ticks = l->app->cnt.ticks;
    hal_can_t *tap = hal_bus_node(exp_stack_bus(l->s), TAP_NODE);
    hal_can_frame_t fr;
    int safe = l->app->core.learn.phase == DR_PHASE_SAFE;
    while (hal_can_recv(tap, &fr) == 1) {
        int j = joint_of(l, DR_ODRV_NODE_OF(fr.id));
        if (j < 0 || DR_ODRV_CMD_OF(fr.id) != DR_ODRV_SET_INPUT_TORQUE || (fr.flags & HAL_CAN_RTR))
            continue;
        l->torque_frames++;
        double t = fr.dlc >= 4u ? (double)dr_test_f32_get(fr.data) : NAN; /* ODrive: f32 at 0..3 */
        if (!isfinite(t) || fabs(t) > dr_q16_to_double(l->cfg.safety.torque_max[j]) + 1e-5)
            l->torque_bad++;
        if (safe && t != 0.0)
            l->torque_after_safe++;
        if (isfinite(t) && fabs(t) > l->torque_max_seen)
            l->torque_max_seen = fabs(t);
    }
}

/* One lie: train up to 12 trials. Returns the stack's verdict (0 trained, -1 SAFE). */
static int run_lie(lie_t *l, int lie)
{
    memset(l, 0, sizeof *l);
    l->lie = lie;
    sim_plant_default(&l->plant);
    dr_core_cfg_default(&l->cfg);
    exp_fit_cfg_to_plant(&l->cfg, &l->plant);
    exp_learner_t lr;
    exp_learner_default(&lr);
    exp_apply_learner(&l->cfg, &lr);
    l->cfg.seed = 5;
    if (lie == LIE_FREEZE)
        l->cfg.safety.freeze_us = DR_SAFETY_FREEZE_US_ARM;
    CHECK_EQ(dr_core_cfg_check(&l->cfg), 0);
    hal_bus_hook_t h = {.kind = HAL_BUS_MUTATE,
                        .id = DR_ODRV_GET_ENCODER_ESTIMATES,
                        .mask = 0x1Fu,
                        .from_node = 1,
                        .prob_q16 = 65536u,
                        .mutate = lie_hook,
                        .user = l};
    exp_stack_opts_t so;
    exp_stack_opts_default(&so);
    so.extra_nodes = 1;
    so.hooks = &h;
    so.n_hooks = 1;
    so.after_step = after_step;
    so.user = l;
    if (exp_stack_create_opts(&l->be, &l->plant, &l->cfg, 5, &so) != 0) {
        CHECK(0);
        return -2;
    }
    l->s = exp_stack_of(&l->be);
    l->app = exp_stack_app(l->s);
    l->be.start(l->be.ctx, EXP_SC_TRAIN, 12);
    int rc;
    double t0 = l->be.sim_time(l->be.ctx);
    while ((rc = l->be.step(l->be.ctx)) > 0) {
        exp_rec_t r;
        while (l->be.poll(l->be.ctx, &r) == 1) {
        }
        if (l->be.sim_time(l->be.ctx) - t0 > 120.0) {
            rc = -3;
            break;
        }
    }
    if (rc == -1) /* SAFE: let the loop run on for 200 ms, nothing may move */
        exp_stack_idle(l->s, 200);
    const dr_core_t *c = &l->app->core;
    double caught_ms = (double)dr_us_elapsed(exp_stack_now_us(l->s), l->t_start_us) / 1000.0;
    printf("%-8s lie from t=%.3f s, %u frames; rc %d, phase %d, faults 0x%04x (jumps %u speed %u "
           "frozen %u), trials %u -> %u, torque frames %u (bad %u, non-zero after SAFE %u, max "
           "%.3f N m), can_ignored %u, fallback ticks %u, t_end - t_lie %.1f ms\n",
           g_names[lie], (double)l->t_start_us * 1e-6, (unsigned)l->lied, rc, c->learn.phase,
           (unsigned)c->faults, (unsigned)c->safety.lie_jumps, (unsigned)c->safety.lie_speeds,
           (unsigned)c->safety.lie_frozen, (unsigned)l->trials_at_start,
           (unsigned)c->learn.train_trials, (unsigned)l->torque_frames,
           (unsigned)l->torque_bad, (unsigned)l->torque_after_safe, l->torque_max_seen,
           (unsigned)l->app->cnt.can_ignored, (unsigned)l->fallback_ticks, caught_ms);
    CHECK(l->started);
    CHECK(l->lied > 0u);
    CHECK(l->torque_frames > 1000u);
    CHECK_EQ(l->torque_bad, 0u);
    CHECK_EQ(l->torque_after_safe, 0u);
    return rc;
}

int main(void)
{
    lie_t *l = &g_l;
    for (int lie = 0; lie < N_LIES; lie++) {
        int rc = run_lie(l, lie);
        const dr_core_t *c = &l->app->core;
        if (lie == LIE_IMPOSTOR || lie == LIE_BURST) {
            /* tolerated: training goes on to its end */
            CHECK_EQ(rc, 0);
            CHECK_EQ(c->faults, 0);
            CHECK(c->learn.train_trials >= 12u);
            if (lie == LIE_IMPOSTOR)
                CHECK(l->app->cnt.can_ignored + 16u >= l->lied); /* the last may be queued */
        } else {
            /* caught: SAFE with the lie's fault, nothing learned from it */
            CHECK_EQ(rc, -1);
            CHECK_EQ(c->learn.phase, DR_PHASE_SAFE);
            uint16_t want = lie == LIE_MISADDR
                                ? (uint16_t)(DR_FAULT_FEEDBACK_IMPLAUSIBLE | DR_FAULT_FEEDBACK_WATCHDOG)
                                : (uint16_t)DR_FAULT_FEEDBACK_IMPLAUSIBLE;
            CHECK(c->faults & want);
            CHECK_EQ(c->learn.train_trials, l->trials_at_start);
            CHECK(memcmp(&l->map_at_start, &c->map, sizeof c->map) == 0);
            if (lie == LIE_JUMP)
                CHECK(c->safety.lie_jumps >= 1u);
            if (lie == LIE_FREEZE)
                CHECK(c->safety.lie_frozen >= 1u);
        }
        l->be.destroy(l->be.ctx);
    }
    return dr_test_end();
}
