/* test_scenario.c: sim/scenario.c: the training-target sampler stays inside the reach (IK with
 * the joint margin) and the head's range, is uniform in area (equal counts in equal cells of
 * the feasible region, no excess near the shoulder), is reproducible per seed; the scenarios
 * parse and reject bad text; evaluation presents the calibrated targets in turn and counts
 * each reach once; training ends after N; tracking moves the target along its path. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/plant.h"
#include "sim/scenario.h"
#include "tests/testlib.h"

static sim_plant_t g_p;

#define HEAD_MARGIN_RAD 0.05 /* the sampler keeps this far inside the head's ranges */

/* The sampler's requirements: reachable with the margin, visible within the head's range. */
static int feasible(const double xy[2])
{
    const sim_plant_t *p = &g_p;
    double r = hypot(xy[0], xy[1]), a = atan2(xy[1], xy[0]);
    if (r < p->train_r_mm[0] || r > p->train_r_mm[1] || a < p->train_angle_rad[0] ||
        a > p->train_angle_rad[1])
        return 0;
    double q[2];
    if (sim_plant_ik(q, p, xy, p->train_margin_rad) != 0)
        return 0;
    double pan, tilt, xyz[3] = {xy[0], xy[1], 0};
    sim_head_angles(&pan, &tilt, p, xyz);
    return pan >= p->pan_range_rad[0] + HEAD_MARGIN_RAD &&
           pan <= p->pan_range_rad[1] - HEAD_MARGIN_RAD &&
           tilt >= p->tilt_range_rad[0] + HEAD_MARGIN_RAD &&
           tilt <= p->tilt_range_rad[1] - HEAD_MARGIN_RAD;
}

static void draws_are_feasible(void)
{
    sim_rng_t r;
    sim_rng_seed(&r, 5);
    int ok = 1;
    for (int i = 0; i < 5000; i++) {
        double xy[2];
        ok &= sim_scen_draw_target(xy, &g_p, &r) == 0 && feasible(xy);
    }
    CHECK(ok);
}

static void reproducible_per_seed(void)
{
    sim_rng_t a, b, c;
    sim_rng_seed(&a, 9);
    sim_rng_seed(&b, 9);
    sim_rng_seed(&c, 10);
    int same = 1, differs = 0;
    for (int i = 0; i < 100; i++) {
        double x[2], y[2], z[2];
        sim_scen_draw_target(x, &g_p, &a);
        sim_scen_draw_target(y, &g_p, &b);
        sim_scen_draw_target(z, &g_p, &c);
        same &= x[0] == y[0] && x[1] == y[1];
        differs |= x[0] != z[0] || x[1] != z[1];
    }
    CHECK(same);
    CHECK(differs);
}

#define CELL_MM 25.0
#define GRID 40 /* cells per side, from -500 to 500 mm */
#define NDRAW 200000

/* Uniform in area: over the cells that lie wholly in the feasible region, the counts agree
 * (chi-square) and the cells nearer the shoulder get no more than the outer ones (a sampler
 * uniform in the radius would give the inner half r_out / r_in times as many). */
static void uniform_in_area(void)
{
    static long count[GRID][GRID];
    memset(count, 0, sizeof count);
    sim_rng_t r;
    sim_rng_seed(&r, 1);
    for (int i = 0; i < NDRAW; i++) {
        double xy[2];
        if (sim_scen_draw_target(xy, &g_p, &r) != 0)
            continue;
        int cx = (int)floor((xy[0] + 500.0) / CELL_MM), cy = (int)floor((xy[1] + 500.0) / CELL_MM);
        if (cx >= 0 && cx < GRID && cy >= 0 && cy < GRID)
            count[cx][cy]++;
    }
    int n = 0;
    double sum = 0, rmid = 0.5 * (g_p.train_r_mm[0] + g_p.train_r_mm[1]);
    double in_sum = 0, out_sum = 0;
    int n_in = 0, n_out = 0;
    static int inside[GRID][GRID];
    for (int cx = 0; cx < GRID; cx++)
        for (int cy = 0; cy < GRID; cy++) {
            int all = 1;
            for (int u = 0; u <= 4 && all; u++)
                for (int v = 0; v <= 4 && all; v++) {
                    double xy[2] = {-500.0 + (cx + u / 4.0) * CELL_MM,
                                    -500.0 + (cy + v / 4.0) * CELL_MM};
                    all &= feasible(xy);
                }
            inside[cx][cy] = all;
            if (!all)
                continue;
            n++;
            sum += (double)count[cx][cy];
            double rc = hypot(-500.0 + (cx + 0.5) * CELL_MM, -500.0 + (cy + 0.5) * CELL_MM);
            if (rc < rmid) {
                in_sum += (double)count[cx][cy];
                n_in++;
            } else {
                out_sum += (double)count[cx][cy];
                n_out++;
            }
        }
    CHECK(n > 30);
    CHECK(n_in > 5 && n_out > 5);
    if (n <= 30 || n_in <= 5 || n_out <= 5)
        return;
    double mean = sum / n, chi2 = 0;
    for (int cx = 0; cx < GRID; cx++)
        for (int cy = 0; cy < GRID; cy++)
            if (inside[cx][cy])
                chi2 += ((double)count[cx][cy] - mean) * ((double)count[cx][cy] - mean) / mean;
    /* chi-square with n - 1 degrees of freedom: mean n - 1, s.d. sqrt(2 (n - 1)); 5 s.d. */
    double ratio = (in_sum / n_in) / (out_sum / n_out);
    printf("uniform_in_area: %d cells, chi2 %.1f, inner/outer density %.3f\n", n, chi2, ratio);
    CHECK(chi2 < (n - 1) + 5 * sqrt(2.0 * (n - 1)));
    CHECK_NEAR(ratio, 1.0, 0.05);
}

static void infeasible_plant_fails(void)
{
    sim_plant_t p = g_p;
    p.train_r_mm[0] = 4000; /* beyond any reach */
    p.train_r_mm[1] = 4500;
    sim_rng_t r;
    sim_rng_seed(&r, 1);
    double xy[2];
    CHECK_EQ(sim_scen_draw_target(xy, &p, &r), -1);
}

static void parse(void)
{
    sim_scenario_t sc;
    char err[128];
    CHECK_EQ(sim_scenario_parse(&sc, "train", err, sizeof err), 0);
    CHECK_EQ(sc.kind, SIM_SCEN_TRAIN);
    CHECK_EQ(sc.count, 134);
    CHECK_EQ(sim_scenario_parse(&sc, "train:7", err, sizeof err), 0);
    CHECK_EQ(sc.count, 7);
    CHECK_EQ(sim_scenario_parse(&sc, "evaluate", err, sizeof err), 0);
    CHECK_EQ(sc.kind, SIM_SCEN_EVALUATE);
    CHECK_EQ(sc.count, 10);
    CHECK_EQ(sim_scenario_parse(&sc, "track", err, sizeof err), 0);
    CHECK_EQ(sc.kind, SIM_SCEN_TRACK);
    const char *bad[] = {"", "trai", "train:", "train:0", "train:x", "train:1000001",
                         "evaluate:-1", "track:2", "walk"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = 0;
        CHECK_EQ(sim_scenario_parse(&sc, bad[i], err, sizeof err), -1);
        CHECK(err[0] != 0);
    }
    CHECK(strcmp(sim_scenario_name(SIM_SCEN_EVALUATE), "evaluate") == 0);
    CHECK(strcmp(sim_scenario_name(99), "?") == 0);
}

static void evaluate_in_turn(void)
{
    sim_scenario_t sc = {SIM_SCEN_EVALUATE, 2};
    sim_scen_t s;
    sim_scen_init(&s, &g_p, &sc);
    sim_rng_t r;
    sim_rng_seed(&r, 1);
    CHECK_EQ(sim_scen_on_hand_request(&s), 0); /* nothing presented yet */
    for (int k = 0; k < 6; k++) {
        CHECK_EQ(sim_scen_on_target_request(&s, &r, 0), 1);
        CHECK_EQ(s.target_index, k % 3);
        CHECK(s.target_mm[0] == g_p.eval_mm[k % 3][0] && s.target_mm[1] == g_p.eval_mm[k % 3][1]);
        CHECK_EQ(sim_scen_on_hand_request(&s), k + 1);
        if (k < 5)
            CHECK_EQ(sim_scen_on_hand_request(&s), 0); /* the same target: not a new reach */
    }
    CHECK(s.done);
    CHECK_EQ(s.reaches, 6);
    CHECK_EQ(sim_scen_on_target_request(&s, &r, 0), 0);
}

static void train_ends_after_n(void)
{
    sim_scenario_t sc = {SIM_SCEN_TRAIN, 3};
    sim_scen_t s;
    sim_scen_init(&s, &g_p, &sc);
    sim_rng_t r;
    sim_rng_seed(&r, 2);
    for (int k = 0; k < 3; k++) {
        CHECK_EQ(sim_scen_on_target_request(&s, &r, 0), 1);
        CHECK_EQ(s.target_index, -1);
        CHECK(feasible(s.target_mm));
        CHECK_EQ(sim_scen_on_hand_request(&s), k + 1);
    }
    CHECK(s.done);
    CHECK_EQ(sim_scen_on_target_request(&s, &r, 0), 0);
}

static void track_moves_along_path(void)
{
    sim_scenario_t sc = {SIM_SCEN_TRACK, 1};
    sim_scen_t s;
    sim_scen_init(&s, &g_p, &sc);
    CHECK(s.has_target);
    CHECK(s.target_mm[0] == g_p.track_from_mm[0] && s.target_mm[1] == g_p.track_from_mm[1]);
    sim_rng_t r;
    sim_rng_seed(&r, 1);
    CHECK_EQ(sim_scen_on_target_request(&s, &r, 10.0), 1);
    double dx = g_p.track_to_mm[0] - g_p.track_from_mm[0];
    double dy = g_p.track_to_mm[1] - g_p.track_from_mm[1];
    double len = hypot(dx, dy), T = len / g_p.track_speed_mmps;
    sim_scen_update(&s, 10.0 + 0.5 * T);
    CHECK_NEAR(s.target_mm[0], g_p.track_from_mm[0] + 0.5 * dx, 1e-9);
    CHECK_NEAR(s.target_mm[1], g_p.track_from_mm[1] + 0.5 * dy, 1e-9);
    CHECK(!s.done);
    sim_scen_update(&s, 10.0 + T + 0.5);
    CHECK_NEAR(s.target_mm[0], g_p.track_to_mm[0], 1e-9);
    CHECK(!s.done);
    sim_scen_update(&s, 10.0 + T + 1.01);
    CHECK(s.done);
}

int main(void)
{
    sim_plant_default(&g_p);
    DR_RUN(draws_are_feasible);
    DR_RUN(reproducible_per_seed);
    DR_RUN(uniform_in_area);
    DR_RUN(infeasible_plant_fails);
    DR_RUN(parse);
    DR_RUN(evaluate_in_turn);
    DR_RUN(train_ends_after_n);
    DR_RUN(track_moves_along_path);
    return dr_test_end();
}
