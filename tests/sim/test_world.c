/* test_world.c: sim/world.c in lockstep with a scripted firmware stand-in (scripted_fw.c):
 * scenarios present their targets on TARGET requests and record reaches on HAND requests;
 * lockstep determinism: the same seed gives byte-identical ground-truth logs, another seed
 * does not; the drivers run on either bus; a body change keeps the posture and the camera sees
 * the new arm. (The scenario strings: test_scenario.c.) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scripted_fw.h"
#include "sim/world.h"
#include "tests/testlib.h"
#ifdef SIM_TEST_HAL_INPROC
#include "hal/inproc/can_bus.h"
#endif

static sim_world_t w;

/* Run scenario sc with seed in lockstep until done (or max_s); logs go to the two files.
 * Returns the number of reaches. */
static hal_can_t *g_drv_can, *g_host_can; /* NULL: the world's own bus */

static int run(const sim_scenario_t *sc, uint64_t seed, FILE *truth, FILE *reach, double max_s,
               double *mean_err)
{
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    cfg.scenario = *sc;
    cfg.seed = seed;
    cfg.truth_csv = truth;
    cfg.reach_csv = reach;
    cfg.can = g_drv_can;
    static scripted_fw_t o;
    cfg.on_fixation = scripted_fw_on_fixation;
    cfg.fix_ctx = &o;
    char err[256];
    if (sim_world_init(&w, &cfg, err, sizeof err) != 0) {
        printf("%s\n", err);
        return -1;
    }
    scripted_fw_init(&o, &w, g_host_can ? g_host_can : sim_world_host_can(&w));
    dr_us_t now = 0;
    while (!sim_world_done(&w) && now < (dr_us_t)(max_s * 1e6)) {
        scripted_fw_tick(&o, now);
        sim_world_step(&w, now);
        now += sim_world_dt_us(&w);
    }
    int n = sim_world_n_reaches(&w);
    sim_world_error_stats(&w, mean_err, NULL);
    printf("%s:%d seed %llu: done %d at %.2f s, %d reaches, mean error %.2f mm, %lu frames, "
           "%lu fixations, watchdog trips %u\n",
           sim_scenario_name(sc->kind), sc->count, (unsigned long long)seed, sim_world_done(&w),
           now * 1e-6, n, *mean_err, w.frames, o.fixations,
           w.drv.drv[0].stats.watchdog_trips + w.drv.drv[1].stats.watchdog_trips);
    return n;
}

static long slurp(FILE *f, char **out)
{
    fflush(f);
    long n = ftell(f);
    rewind(f);
    *out = malloc((size_t)n + 1);
    if (!*out)
        return -1;
    size_t got = fread(*out, 1, (size_t)n, f);
    (*out)[got] = '\0';
    return (long)got;
}

/* evaluation: 3 calibrated targets, 2 reaches each, in turn; the scripted firmware hits them */
static void evaluate_in_turn(void)
{
    double err;
    sim_scenario_t ev = {SIM_SCEN_EVALUATE, 2};
    FILE *rf = tmpfile();
    CHECK_EQ(run(&ev, 3, NULL, rf, 60, &err), 6);
    CHECK(sim_world_done(&w));
    for (int i = 0; i < 6; i++) {
        const sim_reach_t *r = sim_world_reach(&w, i);
        CHECK(r != NULL);
        if (!r)
            continue;
        CHECK_EQ(r->trial, i + 1);
        CHECK_EQ(r->target_index, i % 3);
        CHECK_NEAR(r->target_mm[0], w.plant.eval_mm[i % 3][0], 1e-9);
        CHECK(r->error_mm < 15.0);
        CHECK_EQ(r->on_target, 1);
    }
    CHECK(err < 10.0);
    CHECK_EQ(w.drv.drv[0].stats.watchdog_trips, 0);
    char *rtxt = NULL;
    slurp(rf, &rtxt);
    int lines = 0;
    for (char *c = rtxt; c && *c; c++)
        lines += *c == '\n';
    CHECK_EQ(lines, 7); /* header + 6 reaches */
    free(rtxt);
    fclose(rf);
    sim_world_free(&w);
}

/* determinism: training, same seed twice, then another seed */
static void deterministic_per_seed(void)
{
    double err;
    sim_scenario_t tr = {SIM_SCEN_TRAIN, 3};
    FILE *a = tmpfile(), *ar = tmpfile(), *b = tmpfile(), *br = tmpfile(), *c = tmpfile(),
         *cr = tmpfile();
    CHECK(a && b && c && ar && br && cr);
    CHECK_EQ(run(&tr, 42, a, ar, 60, &err), 3);
    sim_world_free(&w);
    CHECK_EQ(run(&tr, 42, b, br, 60, &err), 3);
    sim_world_free(&w);
    CHECK_EQ(run(&tr, 43, c, cr, 60, &err), 3);
    sim_world_free(&w);
    char *ta, *tb, *tc, *ra, *rb, *rc;
    long na = slurp(a, &ta), nb = slurp(b, &tb), nc = slurp(c, &tc);
    long nra = slurp(ar, &ra), nrb = slurp(br, &rb), nrc = slurp(cr, &rc);
    printf("truth logs: %ld, %ld, %ld bytes; reach logs %ld, %ld, %ld bytes\n", na, nb, nc, nra,
           nrb, nrc);
    CHECK(na > 10000);
    CHECK_EQ(na, nb);
    CHECK(na == nb && memcmp(ta, tb, (size_t)na) == 0);
    CHECK(nra == nrb && memcmp(ra, rb, (size_t)nra) == 0);
    CHECK(!(na == nc && memcmp(ta, tc, (size_t)na) == 0));
    CHECK(!(nra == nrc && memcmp(ra, rc, (size_t)nra) == 0));
    free(ta);
    free(tb);
    free(tc);
    free(ra);
    free(rb);
    free(rc);
    fclose(a);
    fclose(b);
    fclose(c);
    fclose(ar);
    fclose(br);
    fclose(cr);
}

#ifdef SIM_TEST_HAL_INPROC
/* the drivers on the HAL's in-process bus (hal/inproc/can_bus.h), as the experiment runs */
static void on_the_hal_inproc_bus(void)
{
    double err;
    static hal_bus_t hb;
    CHECK_EQ(hal_bus_init(&hb, 2, 1), HAL_OK);
    g_host_can = hal_bus_node(&hb, 0);
    g_drv_can = hal_bus_node(&hb, 1);
    sim_scenario_t ev1 = {SIM_SCEN_EVALUATE, 1};
    CHECK_EQ(run(&ev1, 5, NULL, NULL, 30, &err), 3);
    CHECK(err < 10.0);
    CHECK(hb.frames > 10000);
    sim_world_free(&w);
    g_host_can = g_drv_can = NULL;
}

#endif

/* the body changes: a forearm 10 % longer; the arm keeps its posture, the hand moves out,
 * the camera sees the new marker */
static void body_change(void)
{
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    char e2[128];
    CHECK_EQ(sim_world_init(&w, &cfg, e2, sizeof e2), 0);
    double q0[2], q1[2], h0[2], h1[2], hk[2];
    sim_arm_q(&w.arm, q0);
    sim_arm_hand_mm(&w.arm, h0);
    CHECK_EQ(sim_world_set_link_mm(&w, 1, 330.0), 0);
    CHECK_EQ(sim_world_set_link_mm(&w, 2, 330.0), -1);
    CHECK_EQ(sim_world_set_link_mm(&w, 1, -5.0), -1);
    sim_arm_q(&w.arm, q1);
    sim_arm_hand_mm(&w.arm, h1);
    sim_plant_fk(hk, NULL, &w.plant, q1);
    CHECK_NEAR(q1[0], q0[0], 1e-9);
    CHECK_NEAR(q1[1], q0[1], 1e-9);
    CHECK_NEAR(h1[0], hk[0], 1e-6);
    CHECK_NEAR(h1[1], hk[1], 1e-6);
    CHECK(hypot(h1[0] - h0[0], h1[1] - h0[1]) > 5.0);
    /* the head finds the marker where it now is */
    double pan, tilt, xyz[3] = {h1[0], h1[1], w.plant.marker_height_mm}, ixy[2];
    sim_head_angles(&pan, &tilt, &w.plant, xyz);
    sim_retina_render(&w.retina, &w.scene, w.plant.head_mm, pan, tilt, NULL, SIM_RETINA_ALL);
    sim_blob_t bl;
    CHECK_EQ(sim_retina_blob(&w.retina, SIM_CLS_RED, &bl), 1);
    sim_retina_project(ixy, w.plant.head_mm, pan, tilt, xyz);
    CHECK(hypot(bl.x - ixy[0], bl.y - ixy[1]) < 0.01);
    sim_world_free(&w);
}

int main(void)
{
    DR_RUN(evaluate_in_turn);
    DR_RUN(deterministic_per_seed);
#ifdef SIM_TEST_HAL_INPROC
    DR_RUN(on_the_hal_inproc_bus);
#endif
    DR_RUN(body_change);
    return dr_test_end();
}
