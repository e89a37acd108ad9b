/* test_learn_rule.c: firmware/learn_rule.c, the learning rule of the map: Eq. 16's running
 * average and mean gaze, its rate floor, the residual spreading, and the update job (the one
 * implementation) stepped against the one-call update, in one step without spreading.
 * References are written here in double precision; tolerances are stated at each check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/core.h"
#include "firmware/learn_rule.h"
#include "firmware/map.h"
#include "tests/firmware/map_testutil.h"
#include "tests/testlib.h"

static uint32_t g_rng = 2463534242u;
static double urand(void)
{
    return urand_from(&g_rng);
}

static dr_map_t g_map, g_map2; /* 16 KB each: static, as on the target */

/* a random query, edges of the ranges included */
static void rand_query(dr_rad_q16_t *pan, dr_rad_q16_t *tilt, const dr_map_cfg_t *cfg)
{
    rand_query_from(&g_rng, pan, tilt, cfg);
}

/* Run an update job to the end; returns the number of steps (-1 past a bound). */
static int run_job(dr_learn_rule_job_t *job, dr_map_t *map, const dr_map_cfg_t *cfg)
{
    int steps = 0;
    while (!dr_learn_rule_job_step(job, map, cfg))
        if (++steps > 200)
            return -1;
    return steps + 1;
}

/* Eq. 16 as written (no floor): f_n = f_{n-1} (n-1)/n + C/n and the mean gaze against a double
 * reference; the first sample taken as is, activations clamped to [0, 1], range checked */
static void test_running_average(dr_map_cfg_t cfg)
{
    dr_map_reset(&g_map, &cfg);
    double f[DR_N_PRIMS] = {0}, g[DR_N_HEAD_AXES] = {0};
    double worst = 0.0, worst_g = 0.0;
    int idx = -1;
    for (int n = 1; n <= 200; n++) {
        dr_act_q16_t c[DR_N_PRIMS];
        for (int m = 0; m < DR_N_PRIMS; m++)
            c[m] = q16(0.2 + 0.6 * urand());
        /* samples anywhere inside cell (20, 9) */
        double ou = urand() - 0.5, ov = urand() - 0.5;
        double p = d16(cfg.pan_min) + (20.5 + 0.98 * ou) * wpan(&cfg);
        double t = d16(cfg.tilt_min) + (9.5 + 0.98 * ov) * wtilt(&cfg);
        dr_rad_q16_t pq = q16(p), tq = q16(t);
        idx = dr_learn_rule_update(&g_map, &cfg, pq, tq, c);
        for (int m = 0; m < DR_N_PRIMS; m++)
            f[m] = f[m] * (n - 1) / n + d16(c[m]) / n;
        double su = (d16(pq) - d16(cfg.pan_min)) / wpan(&cfg) - 20.5;
        double sv = (d16(tq) - d16(cfg.tilt_min)) / wtilt(&cfg) - 9.5;
        g[0] = g[0] * (n - 1) / n + su / n;
        g[1] = g[1] * (n - 1) / n + sv / n;
        for (int m = 0; m < DR_N_PRIMS; m++)
            worst = fmax(worst, fabs(g_map.cell[idx].c[m] / 65536.0 - f[m]));
        worst_g = fmax(worst_g, fmax(fabs(g_map.cell[idx].gaze[0] / 16384.0 - g[0]),
                                     fabs(g_map.cell[idx].gaze[1] / 16384.0 - g[1])));
    }
    printf("learn_rule: Eq. 16 worst error %.3g (%.1f LSB), mean gaze %.3g cell\n", worst,
           worst * 65536.0, worst_g);
    CHECK_EQ(idx, 9 * 32 + 20);
    CHECK_EQ(g_map.cell[idx].visits, 200);
    CHECK(worst <= 6.0 / 65536.0); /* 0.5 LSB rounding per update, 200 updates: < 1e-4 */
    CHECK(worst_g <= 4e-3);
    /* the first sample is taken as is */
    dr_map_reset(&g_map, &cfg);
    const dr_act_q16_t c1[DR_N_PRIMS] = {100, 20000, 65535, 0};
    idx = dr_learn_rule_update(&g_map, &cfg, 0, -DR_Q16_ONE, c1);
    CHECK(g_map.cell[idx].c[0] == 100 && g_map.cell[idx].c[1] == 20000 &&
          g_map.cell[idx].c[2] == 65535 && g_map.cell[idx].c[3] == 0);
    /* activations outside [0, 1] are clamped */
    const dr_act_q16_t cbad[DR_N_PRIMS] = {-5, INT32_MAX, DR_Q16_ONE, 7};
    dr_map_reset(&g_map, &cfg);
    idx = dr_learn_rule_update(&g_map, &cfg, 0, -DR_Q16_ONE, cbad);
    CHECK(g_map.cell[idx].c[0] == 0 && g_map.cell[idx].c[1] == DR_MAP_C_MAX);
    CHECK_EQ(dr_learn_rule_update(&g_map, &cfg, DR_Q16_INT(2), -DR_Q16_ONE, c1), DR_EMAP_RANGE);
}

/* Eq. 16's rate floor: rate max(1/n_v, floor) against a double reference; after a change of the
 * samples the floored cell follows, the plain running average stays near the mean */
static void test_rate_floor(dr_map_cfg_t cfg)
{
    double worst;
    int idx = -1;
    /* learning-rate floor: rate max(1/n_v, floor), reference in double */
    cfg.lr_floor = DR_Q16_RATIO(1, 10);
    dr_map_reset(&g_map, &cfg);
    double fr = 0.0;
    worst = 0.0;
    for (int n = 1; n <= 150; n++) {
        double cv = n <= 100 ? 0.3 : 0.7; /* the body changed after 100 samples */
        dr_act_q16_t c[DR_N_PRIMS] = {q16(cv), q16(cv), q16(cv), q16(cv)};
        idx = dr_learn_rule_update(&g_map, &cfg, 0, -DR_Q16_ONE, c);
        double r = fmax(1.0 / n, 0.1);
        fr = fr + r * (d16(q16(cv)) - fr);
        worst = fmax(worst, fabs(g_map.cell[idx].c[0] / 65536.0 - fr));
    }
    CHECK(worst <= 8.0 / 65536.0);
    /* with the floor, 50 samples after the change the cell is within 1 % of the new value;
     * without it (1/n_v) it would still be near the mean 0.433 */
    CHECK_NEAR(g_map.cell[idx].c[0] / 65536.0, 0.7, 0.4 * pow(0.9, 50) + 1e-3);
    cfg.lr_floor = 0;
    dr_map_reset(&g_map, &cfg);
    for (int n = 1; n <= 150; n++) {
        double cv = n <= 100 ? 0.3 : 0.7;
        dr_act_q16_t c[DR_N_PRIMS] = {q16(cv), q16(cv), q16(cv), q16(cv)};
        idx = dr_learn_rule_update(&g_map, &cfg, 0, -DR_Q16_ONE, c);
    }
    CHECK_NEAR(g_map.cell[idx].c[0] / 65536.0, (100 * 0.3 + 50 * 0.7) / 150.0, 1e-3);
}

/* residual spreading: each visited neighbour moves by g exp(-d^2 / 2 s^2) (C - f^(q)) */
static void test_spread(dr_map_cfg_t cfg)
{
    cfg.spread_gain = DR_Q16_RATIO(2, 10);
    cfg.spread_sigma = DR_Q16_RATIO(3, 2);
    cfg.spread_radius = 3;
    cfg.readout = DR_READOUT_NEAREST;
    dr_map_reset(&g_map, &cfg);
    const dr_act_q16_t base[DR_N_PRIMS] = {q16(0.5), q16(0.5), q16(0.5), q16(0.5)};
    const int nb[3][2] = {{11, 10}, {12, 12}, {14, 10}}; /* d^2 = 1, 8, 16 from (10, 10) */
    const int far_i = 10, far_j = 14;                    /* d = 4 > radius: untouched */
    for (int k = 0; k < 3; k++)
        dr_map_set(&g_map, &cfg, (uint16_t)(nb[k][1] * 32 + nb[k][0]), base, 1);
    dr_map_set(&g_map, &cfg, (uint16_t)(far_j * 32 + far_i), base, 1);
    double p, t;
    centre(&p, &t, &cfg, 10, 10);
    const dr_act_q16_t c[DR_N_PRIMS] = {q16(0.9), q16(0.1), q16(0.5), q16(0.6)};
    dr_act_q16_t f[DR_N_PRIMS];
    dr_map_read(f, &g_map, &cfg, q16(p), q16(t)); /* the read-out before the update */
    int idx = dr_learn_rule_update(&g_map, &cfg, q16(p), q16(t), c);
    CHECK_EQ(idx, 10 * 32 + 10);
    CHECK_EQ(g_map.cell[idx].c[0], c[0]);
    const int d2[3] = {1, 8, 16};
    for (int k = 0; k < 3; k++) {
        const dr_map_cell_t *cell = &g_map.cell[nb[k][1] * 32 + nb[k][0]];
        double w = 0.2 * exp(-d2[k] / (2.0 * 1.5 * 1.5));
        if (d2[k] > 9) { /* (4, 0) is outside the square window of radius 3 */
            CHECK_EQ(cell->c[0], base[0]);
            continue;
        }
        for (int m = 0; m < DR_N_PRIMS; m++)
            CHECK_NEAR(cell->c[m] / 65536.0, d16(base[m]) + w * (d16(c[m]) - d16(f[m])),
                       3.0 / 65536.0);
        CHECK_EQ(cell->visits, 1);
    }
    CHECK_EQ(g_map.cell[far_j * 32 + far_i].c[1], base[1]);
}

/* The update job stepped here against dr_learn_rule_update (the job run to completion): the
 * same map byte for byte (cells, nearest table, sweep) and the same return, with spreading and
 * every read-out, and without spreading (one step); out-of-range samples change nothing. */
static void test_job_equals_one_call(dr_map_cfg_t cfg)
{
    static const uint8_t readouts[] = {DR_READOUT_LOCAL_LINEAR, DR_READOUT_NEAREST,
                                       DR_READOUT_BILINEAR, DR_READOUT_LOCAL_LINEAR};
    for (int v = 0; v < 4; v++) {
        cfg.readout = readouts[v];
        cfg.spread_gain = v < 3 ? DR_Q16_RATIO(2, 10) : 0;
        cfg.spread_sigma = DR_Q16_RATIO(3, 2);
        cfg.spread_radius = (uint8_t)(v == 0 ? 3 : DR_MAP_SPREAD_MAX_RADIUS);
        cfg.lr_floor = DR_Q16_RATIO(1, 20);
        int same = 1, n = 0, max_steps = 0, unchanged = 1;
        for (int round = 0; round < 3; round++) {
            dr_map_reset(&g_map, &cfg);
            for (int k = 0; k < (round == 0 ? 0 : round == 1 ? 40 : 700); k++) {
                dr_rad_q16_t pan, tilt;
                rand_query(&pan, &tilt, &cfg);
                dr_act_q16_t c[DR_N_PRIMS];
                for (int m = 0; m < DR_N_PRIMS; m++)
                    c[m] = q16(urand());
                (void)dr_learn_rule_update(&g_map, &cfg, pan, tilt, c);
            }
            g_map2 = g_map;
            for (int k = 0; k < 120; k++) {
                dr_rad_q16_t pan, tilt;
                rand_query(&pan, &tilt, &cfg);
                int out = k % 40 == 39;
                if (out)
                    pan = cfg.pan_min - 1; /* out of range: no change */
                dr_act_q16_t c[DR_N_PRIMS];
                for (int m = 0; m < DR_N_PRIMS; m++)
                    c[m] = q16(urand() * 1.1 - 0.05); /* clamped to [0, 1] by the update */
                int rc = dr_learn_rule_update(&g_map2, &cfg, pan, tilt, c);
                dr_learn_rule_job_t job;
                dr_learn_rule_job_start(&job, &g_map, &cfg, pan, tilt, c);
                int steps = run_job(&job, &g_map, &cfg);
                CHECK(steps > 0);
                max_steps = steps > max_steps ? steps : max_steps;
                same &= job.rc == rc && job.stage == DR_LEARN_RULE_DONE;
                same &= memcmp(&g_map, &g_map2, sizeof g_map) == 0;
                if (out)
                    unchanged &= rc == DR_EMAP_RANGE && steps == 1;
                n++;
            }
        }
        printf("learn_rule: update job = one call in %d updates (readout %d, gain %d), at "
               "most %d steps\n", n, cfg.readout, cfg.spread_gain, max_steps);
        CHECK(same);
        CHECK(unchanged);
        if (cfg.spread_gain == 0)
            CHECK_EQ(max_steps, 1); /* no spreading: Eq. 16 in one step */
        else
            CHECK(max_steps >= (v == 0 ? 20 : 10));
    }
}

/* The stages of a spreading update with an O(1) read-out: READ (the read-out in one step),
 * UPDATE (Eq. 16 written), KERN, SPREAD; the neighbour changes only in the SPREAD stage. */
static void test_job_stages(dr_map_cfg_t cfg)
{
    cfg.readout = DR_READOUT_NEAREST;
    cfg.spread_gain = DR_Q16_RATIO(2, 10);
    cfg.spread_radius = 1;
    dr_map_reset(&g_map, &cfg);
    const dr_act_q16_t base[DR_N_PRIMS] = {q16(0.5), q16(0.5), q16(0.5), q16(0.5)};
    dr_map_set(&g_map, &cfg, 10 * 32 + 11, base, 1);
    double p, t;
    centre(&p, &t, &cfg, 10, 10);
    const dr_act_q16_t c[DR_N_PRIMS] = {q16(0.9), q16(0.1), q16(0.5), q16(0.6)};
    dr_learn_rule_job_t job;
    dr_learn_rule_job_start(&job, &g_map, &cfg, q16(p), q16(t), c);
    CHECK_EQ(job.stage, DR_LEARN_RULE_READ);
    CHECK_EQ(g_map.cell[10 * 32 + 10].visits, 0); /* nothing written at the start */
    CHECK_EQ(dr_learn_rule_job_step(&job, &g_map, &cfg), 0);
    CHECK_EQ(job.read.stage, DR_MAP_JOB_DONE);
    CHECK_EQ(g_map.cell[10 * 32 + 10].visits, 0);
    CHECK_EQ(dr_learn_rule_job_step(&job, &g_map, &cfg), 0);
    CHECK_EQ(job.stage, DR_LEARN_RULE_KERN);
    CHECK_EQ(g_map.cell[10 * 32 + 10].visits, 1);
    CHECK_EQ(g_map.cell[10 * 32 + 10].c[0], c[0]);
    int n = 0;
    while (job.stage == DR_LEARN_RULE_KERN && n++ < 10) {
        CHECK_EQ(g_map.cell[10 * 32 + 11].c[0], base[0]);
        CHECK_EQ(dr_learn_rule_job_step(&job, &g_map, &cfg), 0);
    }
    CHECK_EQ(job.stage, DR_LEARN_RULE_SPREAD);
    while (!dr_learn_rule_job_step(&job, &g_map, &cfg) && n++ < 20) {
    }
    CHECK_EQ(job.stage, DR_LEARN_RULE_DONE);
    CHECK_EQ(job.rc, 10 * 32 + 10);
    CHECK(g_map.cell[10 * 32 + 11].c[0] > base[0]); /* moved towards C's larger c_0 */
    /* the kernel table spans every squared distance of the largest window */
    CHECK_EQ(DR_LEARN_RULE_KERN_LEN, 2 * DR_MAP_SPREAD_MAX_RADIUS * DR_MAP_SPREAD_MAX_RADIUS + 1);
}

/* dr_learn_rule_job_start_rates: the rates given replace cfg's (a raised floor moves the cell
 * by it: f + 0.9 (C - f); a raised spreading gain spreads with it though cfg's gain is 0; a
 * wider kernel, sigma 3 cells and reach 4, spreads with its own weights and reaches a cell 4
 * columns away, which cfg's reach 3 leaves alone), and want_residual runs the read-out without
 * spreading (.spread set, .res = C - f^(q), no neighbour changed); cfg's own rates give the map
 * of dr_learn_rule_update. */
static void test_job_rates(dr_map_cfg_t cfg)
{
    cfg.readout = DR_READOUT_NEAREST;
    cfg.lr_floor = DR_Q16_RATIO(2, 10);
    cfg.spread_gain = 0;
    cfg.spread_sigma = DR_Q16_RATIO(3, 2);
    cfg.spread_radius = 3;
    const dr_act_q16_t base[DR_N_PRIMS] = {q16(0.5), q16(0.5), q16(0.5), q16(0.5)};
    const dr_act_q16_t c[DR_N_PRIMS] = {q16(0.9), q16(0.1), q16(0.5), q16(0.6)};
    double p, t;
    centre(&p, &t, &cfg, 10, 10);
    dr_learn_rule_job_t job;
    for (int pass = 0; pass < 4; pass++) {
        dr_map_reset(&g_map, &cfg);
        for (int v = 0; v < 10; v++) /* the cell seen 10 times, neighbours once */
            dr_learn_rule_update(&g_map, &cfg, q16(p), q16(t), base);
        dr_map_set(&g_map, &cfg, (uint16_t)(10 * 32 + 11), base, 1);
        dr_map_set(&g_map, &cfg, (uint16_t)(10 * 32 + 14), base, 1);
        dr_q16_t lr = pass == 0 ? cfg.lr_floor : DR_Q16_RATIO(9, 10);
        dr_q16_t gain = pass >= 2 ? DR_Q16_RATIO(5, 10) : 0;
        double sigma = pass == 3 ? 3.0 : 1.5;
        uint8_t radius = pass == 3 ? DR_MAP_SPREAD_MAX_RADIUS : cfg.spread_radius;
        dr_learn_rule_job_start_rates(&job, &g_map, &cfg, q16(p), q16(t), c, lr, gain,
                                      q16(sigma), radius, 1);
        CHECK(run_job(&job, &g_map, &cfg) > 0);
        CHECK_EQ(job.rc, 10 * 32 + 10);
        CHECK(job.spread);
        for (int m = 0; m < DR_N_PRIMS; m++) {
            CHECK_EQ(job.res[m], c[m] - base[m]); /* the read-out was the cell's base */
            CHECK_NEAR(g_map.cell[job.rc].c[m] / 65536.0,
                       d16(base[m]) + d16(lr) * (d16(c[m]) - d16(base[m])), 2.0 / 65536.0);
        }
        const dr_map_cell_t *nb = &g_map.cell[10 * 32 + 11], *far = &g_map.cell[10 * 32 + 14];
        double w = 0.5 * exp(-1.0 / (2.0 * sigma * sigma));
        double wf = 0.5 * exp(-16.0 / (2.0 * sigma * sigma));
        for (int m = 0; m < DR_N_PRIMS; m++) {
            CHECK_NEAR(nb->c[m] / 65536.0,
                       d16(base[m]) + (pass >= 2 ? w : 0.0) * (d16(c[m]) - d16(base[m])),
                       3.0 / 65536.0);
            CHECK_NEAR(far->c[m] / 65536.0,
                       d16(base[m]) + (pass == 3 ? wf : 0.0) * (d16(c[m]) - d16(base[m])),
                       3.0 / 65536.0);
        }
        if (pass == 0) { /* cfg's rates: the one-call update's map */
            memcpy(&g_map2, &g_map, sizeof g_map);
            dr_map_reset(&g_map, &cfg);
            for (int v = 0; v < 10; v++)
                dr_learn_rule_update(&g_map, &cfg, q16(p), q16(t), base);
            dr_map_set(&g_map, &cfg, (uint16_t)(10 * 32 + 11), base, 1);
            dr_map_set(&g_map, &cfg, (uint16_t)(10 * 32 + 14), base, 1);
            dr_learn_rule_update(&g_map, &cfg, q16(p), q16(t), c);
            CHECK(memcmp(&g_map, &g_map2, sizeof g_map) == 0);
        }
    }
}

/* The detector's kernel (learn.h: gain 0.5, sigma 4 cells, reach DR_MAP_SPREAD_MAX_RADIUS =
 * 8): a visited cell 8 columns away gets 0.5 exp(-64 / 32) of the residual, one 9 columns
 * away (outside the window) nothing. */
static void test_job_wide_reach(dr_map_cfg_t cfg)
{
    cfg.readout = DR_READOUT_NEAREST;
    const dr_act_q16_t base[DR_N_PRIMS] = {q16(0.5), q16(0.5), q16(0.5), q16(0.5)};
    const dr_act_q16_t c[DR_N_PRIMS] = {q16(0.9), q16(0.1), q16(0.5), q16(0.6)};
    double p, t;
    centre(&p, &t, &cfg, 10, 10);
    dr_map_reset(&g_map, &cfg);
    for (int v = 0; v < 10; v++)
        dr_learn_rule_update(&g_map, &cfg, q16(p), q16(t), base);
    dr_map_set(&g_map, &cfg, (uint16_t)(10 * 32 + 18), base, 1); /* 8 columns away */
    dr_map_set(&g_map, &cfg, (uint16_t)(10 * 32 + 19), base, 1); /* 9 columns away */
    dr_learn_rule_job_t job;
    dr_learn_rule_job_start_rates(&job, &g_map, &cfg, q16(p), q16(t), c, q16(0.5), q16(0.5),
                                  q16(4.0), DR_MAP_SPREAD_MAX_RADIUS, 1);
    CHECK(run_job(&job, &g_map, &cfg) > 0);
    CHECK_EQ(DR_MAP_SPREAD_MAX_RADIUS, 8);
    double w = 0.5 * exp(-64.0 / 32.0);
    for (int m = 0; m < DR_N_PRIMS; m++) {
        CHECK_NEAR(g_map.cell[10 * 32 + 18].c[m] / 65536.0,
                   d16(base[m]) + w * (d16(c[m]) - d16(base[m])), 3.0 / 65536.0);
        CHECK_EQ(g_map.cell[10 * 32 + 19].c[m], (uint16_t)base[m]);
    }
}

int main(void)
{
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    test_running_average(cfg);
    test_rate_floor(cfg);
    test_spread(cfg);
    test_job_equals_one_call(cfg);
    test_job_stages(cfg);
    test_job_rates(cfg);
    test_job_wide_reach(cfg);
    return dr_test_end();
}
