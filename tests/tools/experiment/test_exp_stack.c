/* test_exp_stack.c: tools/experiment/exp_stack.c, the experiment's one loop: with the ideal head
 * (--direct) a short training updates the map and an evaluation measures every reach at the
 * calibrated targets; the same seed gives the same reaches; a body change scales the world's
 * link (a bad link is refused); the retina head runs the same loop. */
#include <math.h>
#include <string.h>

#include "common/fixed_host.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_learner.h"
#include "tools/experiment/exp_stack.h"

static int make(exp_backend_t *be, int head_model, uint32_t seed)
{
    sim_plant_t p;
    sim_plant_default(&p);
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    exp_fit_cfg_to_plant(&cfg, &p);
    exp_learner_t l;
    exp_learner_default(&l);
    exp_apply_learner(&cfg, &l);
    cfg.seed = seed;
    exp_stack_opts_t so;
    exp_stack_opts_default(&so);
    so.head_model = head_model;
    return exp_stack_create_opts(be, &p, &cfg, seed, &so);
}

/* Run scenario sc with n to its end; the reaches' errors into err[] (at most max). */
static int run(exp_backend_t *be, exp_sc_t sc, int n, double *err, int max, int *updates)
{
    CHECK_EQ(be->start(be->ctx, sc, n), 0);
    double t_end = be->sim_time(be->ctx) + exp_sc_budget_s(sc, n);
    int k = 0, rc;
    while ((rc = be->step(be->ctx)) > 0 && be->sim_time(be->ctx) < t_end) {
        exp_rec_t r;
        while (be->poll(be->ctx, &r) == 1) {
            if (updates && r.updated)
                (*updates)++;
            if (r.measured && k < max)
                err[k++] = r.error_mm;
        }
    }
    CHECK_EQ(rc, 0); /* done, not stalled or SAFE */
    return k;
}

static void ideal_head_trains_and_evaluates(void)
{
    double e1[16], e2[16];
    for (int pass = 0; pass < 2; pass++) {
        exp_backend_t be;
        CHECK_EQ(make(&be, SIM_HEAD_MODEL_IDEAL, 3), 0);
        exp_stack_t *s = exp_stack_of(&be);
        CHECK(s != NULL);
        if (!s)
            return;
        CHECK_EQ(exp_stack_world(s)->cfg.head_model, SIM_HEAD_MODEL_IDEAL);
        int updates = 0;
        double tr[16];
        run(&be, EXP_SC_TRAIN, 5, tr, 16, &updates);
        CHECK_EQ(updates, 5);
        int n = run(&be, EXP_SC_EVAL, 1, pass ? e2 : e1, 16, NULL);
        CHECK_EQ(n, 3);
        CHECK_EQ(exp_stack_world(s)->frames, 0); /* no camera */
        be.destroy(be.ctx);
    }
    int same = 1;
    for (int k = 0; k < 3; k++)
        same &= e1[k] == e2[k];
    CHECK(same); /* one seed, one run */
}

static void body_change(void)
{
    exp_backend_t be;
    CHECK_EQ(make(&be, SIM_HEAD_MODEL_IDEAL, 1), 0);
    exp_stack_t *s = exp_stack_of(&be);
    if (!s)
        return;
    sim_plant_t p0 = exp_stack_world(s)->plant;
    exp_change_t c = {.enabled = 1, .link = EXP_CHANGE_FOREARM, .scale = 1.1};
    CHECK_EQ(be.change_body(be.ctx, &c), 0);
    CHECK_NEAR(exp_stack_world(s)->plant.link_mm[1], 1.1 * p0.link_mm[1], 1e-9);
    c.link = EXP_CHANGE_HAND; /* the hand's mass x 2, the arm rebuilt */
    c.scale = 2.0;
    CHECK_EQ(be.change_body(be.ctx, &c), 0);
    CHECK_NEAR(exp_stack_world(s)->plant.hand_kg, 2.0 * p0.hand_kg, 1e-12);
    c.link = EXP_CHANGE_FRICTION;
    CHECK_EQ(be.change_body(be.ctx, &c), 0);
    for (int j = 0; j < DR_N_JOINTS; j++) {
        CHECK_NEAR(exp_stack_world(s)->plant.viscous_nmsprad[j], 2.0 * p0.viscous_nmsprad[j],
                   1e-12);
        CHECK_NEAR(exp_stack_world(s)->plant.coulomb_nm[j], 2.0 * p0.coulomb_nm[j], 1e-12);
    }
    c.link = EXP_CHANGE_HEAD; /* 5 cm forward */
    c.scale = 50.0;
    CHECK_EQ(be.change_body(be.ctx, &c), 0);
    CHECK_NEAR(exp_stack_world(s)->plant.head_mm[0], p0.head_mm[0] + 50.0, 1e-9);
    CHECK_NEAR(exp_stack_world(s)->plant.link_mm[1], 1.1 * p0.link_mm[1], 1e-9);
    c.link = EXP_N_CHANGES;
    CHECK_EQ(be.change_body(be.ctx, &c), -1);
    c.link = -1;
    CHECK_EQ(be.change_body(be.ctx, &c), -1);
    double h[2];
    sim_arm_hand_mm(&exp_stack_world(s)->arm, h);
    CHECK(isfinite(h[0]) && isfinite(h[1]));
    be.destroy(be.ctx);
}

static void retina_head_same_loop(void)
{
    exp_backend_t be;
    CHECK_EQ(make(&be, SIM_HEAD_MODEL_RETINA, 1), 0);
    exp_stack_t *s = exp_stack_of(&be);
    if (!s)
        return;
    double e[16];
    int n = run(&be, EXP_SC_EVAL, 1, e, 16, NULL);
    CHECK_EQ(n, 3);
    CHECK(exp_stack_world(s)->frames > 0);
    be.destroy(be.ctx);
}

int main(void)
{
    DR_RUN(ideal_head_trains_and_evaluates);
    DR_RUN(body_change);
    DR_RUN(retina_head_same_loop);
    return dr_test_end();
}
