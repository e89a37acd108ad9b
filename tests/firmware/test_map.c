/* test_map.c: firmware/map.c: indexing, nearest visited cell, bilinear and local-linear
 * read-outs, ranges; the read-out job (the one implementation) stepped against the one-call
 * read-out for every read-out type, in one step for the O(1) ones (the learning rule that fills
 * the maps here is tested in test_learn_rule.c).
 * References are written here in double precision; tolerances are stated at each check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/core.h"
#include "firmware/map.h"
#include "tests/firmware/map_testutil.h"
#include "tests/testlib.h"

static uint32_t g_rng = 88172645u;
static double urand(void)
{
    return urand_from(&g_rng);
}

static dr_map_t g_map; /* 16 KB: static, as on the target */

static void test_index(const dr_map_cfg_t *cfg)
{
    CHECK_EQ(dr_map_index(cfg, cfg->pan_min, cfg->tilt_min), 0);
    CHECK_EQ(dr_map_index(cfg, cfg->pan_max, cfg->tilt_max), 32 * 32 - 1);
    CHECK_EQ(dr_map_index(cfg, cfg->pan_max, cfg->tilt_min), 31);
    CHECK_EQ(dr_map_index(cfg, cfg->pan_min - 1, cfg->tilt_min), DR_EMAP_RANGE);
    CHECK_EQ(dr_map_index(cfg, cfg->pan_min, cfg->tilt_max + 1), DR_EMAP_RANGE);
    CHECK_EQ(dr_map_index(cfg, INT32_MIN, INT32_MAX), DR_EMAP_RANGE);
    /* every cell centre maps to its own cell */
    int ok = 1;
    for (int k = 0; k < 32 * 32; k++) {
        dr_rad_q16_t p, t;
        dr_map_cell_center(&p, &t, cfg, (uint16_t)k);
        double pr, tr;
        centre(&pr, &tr, cfg, k % 32, k / 32);
        ok &= dr_map_index(cfg, p, t) == k;
        ok &= fabs(d16(p) - pr) < 2e-5 && fabs(d16(t) - tr) < 2e-5;
    }
    CHECK(ok);
}

/* nearest visited cell against a brute-force search (distance in rad between centres) */
static void test_nearest(const dr_map_cfg_t *cfg)
{
    dr_map_reset(&g_map, cfg);
    dr_act_q16_t c[DR_N_PRIMS];
    CHECK_EQ(dr_map_read(c, &g_map, cfg, 0, -DR_Q16_ONE), DR_EMAP_EMPTY);
    CHECK(c[0] == 0 && c[3] == 0);
    int visited[40], nv = 0, ok = 1;
    for (int s = 0; s < 40; s++) {
        int k = (int)(urand() * 1024.0) % 1024;
        dr_act_q16_t v[DR_N_PRIMS] = {q16(urand()), q16(urand()), k, s};
        int first = g_map.cell[k].visits == 0;
        CHECK_EQ(dr_map_set(&g_map, cfg, (uint16_t)k, v, 1), 0);
        if (first)
            visited[nv++] = k;
        /* the sweep of the new cell into the table advances by a few cells at a time; reads
         * must be exact whatever its progress */
        dr_map_service(&g_map, cfg, (uint32_t)(s % 4) * 100u);
        CHECK_EQ(g_map.n_visited, nv);
        /* after each new visit: every query's read-out is from a nearest visited cell */
        for (int m = 0; m < 1024; m += 7) {
            double pm, tm, best = 1e30;
            centre(&pm, &tm, cfg, m % 32, m / 32);
            for (int a = 0; a < nv; a++) {
                double pa, ta;
                centre(&pa, &ta, cfg, visited[a] % 32, visited[a] / 32);
                best = fmin(best, (pa - pm) * (pa - pm) + (ta - tm) * (ta - tm));
            }
            int got = dr_map_read_with(c, &g_map, cfg, q16(pm), q16(tm), DR_READOUT_NEAREST);
            ok &= got >= 0 && g_map.cell[got].visits > 0;
            if (got >= 0) {
                double pg, tg;
                centre(&pg, &tg, cfg, got % 32, got / 32);
                /* nearest up to the metric's 1/512 rounding of the cells' aspect ratio */
                ok &= (pg - pm) * (pg - pm) + (tg - tm) * (tg - tm) <= best * 1.005 + 1e-12;
                ok &= c[2] == g_map.cell[got].c[2] && c[0] == g_map.cell[got].c[0];
            }
        }
    }
    CHECK(ok);
    /* rebuilding from the visit counts gives the same table */
    /* once the sweep is done the stored table is the exact one */
    for (int i = 0; i < 1024 / (int)DR_MAP_SWEEP_PER_TICK; i++)
        dr_map_service(&g_map, cfg, DR_MAP_SWEEP_PER_TICK);
    CHECK_EQ(g_map.sweep_cell, DR_MAP_NONE);
    uint16_t before[1024];
    int exact = 1;
    for (int k = 0; k < 1024; k++) {
        before[k] = g_map.cell[k].nearest;
        exact &= before[k] == dr_map_nearest(&g_map, cfg, (uint16_t)k);
    }
    CHECK(exact);
    CHECK_EQ(dr_map_nearest(&g_map, cfg, 1024), DR_MAP_NONE);
    /* a pending sweep: raw entries lag, dr_map_nearest does not */
    {
        static dr_map_t m2;
        m2 = g_map;
        int fresh = -1;
        for (int k = 0; k < 1024 && fresh < 0; k++)
            if (!m2.cell[k].visits)
                fresh = k;
        const dr_act_q16_t v[DR_N_PRIMS] = {1, 2, 3, 4};
        dr_map_set(&m2, cfg, (uint16_t)fresh, v, 1);
        CHECK_EQ(m2.sweep_cell, fresh);
        CHECK(m2.cell[fresh].nearest != fresh);          /* not swept yet */
        CHECK_EQ(dr_map_nearest(&m2, cfg, (uint16_t)fresh), fresh); /* but read exactly */
        int ticks = 0;
        while (m2.sweep_cell != DR_MAP_NONE && ticks < 2000) {
            dr_map_service(&m2, cfg, DR_MAP_SWEEP_PER_TICK);
            ticks++;
        }
        CHECK_EQ(ticks, 1024 / (int)DR_MAP_SWEEP_PER_TICK);
        CHECK_EQ(m2.cell[fresh].nearest, fresh);
    }
    dr_map_rebuild_nearest(&g_map, cfg);
    /* (ties go to the lower index, so the table depends only on the visited set) */
    int same = g_map.n_visited == nv;
    for (int k = 0; k < 1024; k++)
        same &= before[k] == g_map.cell[k].nearest;
    CHECK(same);
    /* a denser map (> 48 visited: the rebuild's ring search) gives the same table too */
    for (int s = 0; s < 300; s++) {
        const dr_act_q16_t v[DR_N_PRIMS] = {1, 2, 3, 4};
        dr_map_set(&g_map, cfg, (uint16_t)((unsigned)(urand() * 1024.0) % 1024u), v, 1);
        dr_map_service(&g_map, cfg, 50);
    }
    CHECK(g_map.n_visited > 48);
    uint16_t inc[1024];
    for (int k = 0; k < 1024; k++)
        inc[k] = dr_map_nearest(&g_map, cfg, (uint16_t)k);
    dr_map_rebuild_nearest(&g_map, cfg);
    int dense_same = 1;
    for (int k = 0; k < 1024; k++)
        dense_same &= inc[k] == g_map.cell[k].nearest;
    CHECK(dense_same);
    const dr_act_q16_t z[DR_N_PRIMS] = {0};
    CHECK_EQ(dr_map_set(&g_map, cfg, 1024, z, 1), DR_EMAP_INDEX);
}

/* bilinear over visited cells against a double reference */
static void test_bilinear(const dr_map_cfg_t *cfg)
{
    dr_map_reset(&g_map, cfg);
    /* a block of visited cells with one hole */
    for (int j = 10; j < 14; j++)
        for (int i = 5; i < 9; i++) {
            if (i == 6 && j == 11)
                continue;
            dr_act_q16_t v[DR_N_PRIMS] = {q16(0.1 + 0.05 * i), q16(0.9 - 0.03 * j),
                                          q16(urand()), q16(0.5)};
            dr_map_set(&g_map, cfg, (uint16_t)(j * 32 + i), v, 1);
        }
    double worst = 0.0;
    for (int n = 0; n < 300; n++) {
        double fu = 5.5 + 3.0 * urand(), fv = 10.5 + 3.0 * urand(); /* cell units */
        double p = d16(cfg->pan_min) + fu * wpan(cfg), t = d16(cfg->tilt_min) + fv * wtilt(cfg);
        dr_rad_q16_t pq = q16(p), tq = q16(t);
        dr_act_q16_t c[DR_N_PRIMS];
        CHECK(dr_map_read_with(c, &g_map, cfg, pq, tq, DR_READOUT_BILINEAR) >= 0);
        /* reference from the quantised query */
        fu = (d16(pq) - d16(cfg->pan_min)) / wpan(cfg) - 0.5;
        fv = (d16(tq) - d16(cfg->tilt_min)) / wtilt(cfg) - 0.5;
        int i0 = (int)floor(fu), j0 = (int)floor(fv);
        double tu = fu - i0, tv = fv - j0, sw = 0.0, sc[DR_N_PRIMS] = {0};
        for (int dj = 0; dj < 2; dj++)
            for (int di = 0; di < 2; di++) {
                const dr_map_cell_t *cell = &g_map.cell[(j0 + dj) * 32 + i0 + di];
                if (!cell->visits)
                    continue;
                double w = (di ? tu : 1 - tu) * (dj ? tv : 1 - tv);
                sw += w;
                for (int m = 0; m < DR_N_PRIMS; m++)
                    sc[m] += w * cell->c[m] / 65536.0;
            }
        for (int m = 0; m < DR_N_PRIMS; m++)
            worst = fmax(worst, fabs(d16(c[m]) - sc[m] / sw));
    }
    printf("map: bilinear worst error %.3g\n", worst);
    CHECK(worst <= 2e-4); /* query quantisation to Q14 cell units: < 1e-4 of a cell */
    /* far from the block: falls back to the nearest visited cell */
    dr_act_q16_t c[DR_N_PRIMS], cn[DR_N_PRIMS];
    double p, t;
    centre(&p, &t, cfg, 25, 25);
    int a = dr_map_read_with(c, &g_map, cfg, q16(p), q16(t), DR_READOUT_BILINEAR);
    int b = dr_map_read_with(cn, &g_map, cfg, q16(p), q16(t), DR_READOUT_NEAREST);
    CHECK(a >= 0 && b >= 0);
    CHECK(c[0] == cn[0] && c[1] == cn[1] && c[2] == cn[2] && c[3] == cn[3]);
    /* exactly at a visited cell's centre: its value */
    centre(&p, &t, cfg, 7, 12);
    dr_map_read_with(c, &g_map, cfg, q16(p), q16(t), DR_READOUT_BILINEAR);
    CHECK(abs(c[1] - g_map.cell[12 * 32 + 7].c[1]) <= 2);
}

/* local-linear read-out: exact on a linear field of directions, no negative activation */
static void test_local_linear(const dr_map_cfg_t *cfg)
{
    dr_map_reset(&g_map, cfg);
    /* d(p, t) = d0 + Gp (p - p0) + Gt (t - t0), sum(d) = 1, sum(C) = 0.8 */
    const double d0[DR_N_PRIMS] = {0.25, 0.25, 0.25, 0.25};
    const double gp[DR_N_PRIMS] = {0.4, -0.2, -0.1, -0.1}, gt[DR_N_PRIMS] = {-0.3, 0.5, -0.1, -0.1};
    const double p0 = 0.3, t0 = -0.8, S = 0.8;
    for (int n = 0; n < 300; n++) {
        double p = p0 - 0.35 + 0.7 * urand(), t = t0 - 0.15 + 0.3 * urand();
        dr_act_q16_t c[DR_N_PRIMS];
        for (int m = 0; m < DR_N_PRIMS; m++)
            c[m] = q16(S * (d0[m] + gp[m] * (p - p0) + gt[m] * (t - t0)));
        dr_learn_rule_update(&g_map, cfg, q16(p), q16(t), c);
    }
    double worst_ll = 0.0, worst_nn = 0.0;
    for (int n = 0; n < 100; n++) {
        double p = p0 - 0.25 + 0.5 * urand(), t = t0 - 0.1 + 0.2 * urand();
        dr_act_q16_t c[DR_N_PRIMS], cn[DR_N_PRIMS];
        CHECK(dr_map_read_with(c, &g_map, cfg, q16(p), q16(t), DR_READOUT_LOCAL_LINEAR) >= 0);
        dr_map_read_with(cn, &g_map, cfg, q16(p), q16(t), DR_READOUT_NEAREST);
        for (int m = 0; m < DR_N_PRIMS; m++) {
            double ref = S * (d0[m] + gp[m] * (p - p0) + gt[m] * (t - t0));
            worst_ll = fmax(worst_ll, fabs(d16(c[m]) - ref));
            worst_nn = fmax(worst_nn, fabs(d16(cn[m]) - ref));
        }
    }
    printf("map: local-linear worst error %.3g (nearest cell: %.3g)\n", worst_ll, worst_nn);
    CHECK(worst_ll <= 3e-3);
    CHECK(worst_ll < worst_nn / 4.0);
    /* a steep field that would extrapolate below zero: the correction is shrunk */
    dr_map_reset(&g_map, cfg);
    double pc, tc;
    centre(&pc, &tc, cfg, 2, 2);
    for (int i = 2; i <= 4; i++) {
        double p, t;
        centre(&p, &t, cfg, i, 2);
        double a = 0.05 + 0.45 * (i - 2); /* C1 falls towards the low-pan edge */
        dr_act_q16_t c[DR_N_PRIMS] = {q16(a), q16(0.5), q16(0.25), q16(0.25)};
        dr_learn_rule_update(&g_map, cfg, q16(p), q16(t), c);
    }
    int nonneg = 1;
    for (int n = 0; n <= 20; n++) {
        double p = d16(cfg->pan_min) + n * 0.1 * wpan(cfg);
        dr_act_q16_t c[DR_N_PRIMS];
        CHECK(dr_map_read_with(c, &g_map, cfg, q16(p), q16(tc), DR_READOUT_LOCAL_LINEAR) >= 0);
        for (int m = 0; m < DR_N_PRIMS; m++)
            nonneg &= c[m] >= 0;
    }
    CHECK(nonneg);
    /* a lone visited cell: local-linear gives its value */
    dr_map_reset(&g_map, cfg);
    const dr_act_q16_t one[DR_N_PRIMS] = {q16(0.1), q16(0.2), q16(0.3), q16(0.4)};
    dr_map_set(&g_map, cfg, 3 * 32 + 3, one, 1);
    dr_act_q16_t c[DR_N_PRIMS];
    centre(&pc, &tc, cfg, 4, 3);
    dr_map_read_with(c, &g_map, cfg, q16(pc), q16(tc), DR_READOUT_LOCAL_LINEAR);
    for (int m = 0; m < DR_N_PRIMS; m++)
        CHECK(abs(c[m] - one[m]) <= 2);
    centre(&pc, &tc, cfg, 20, 20); /* outside the window: nearest */
    dr_map_read_with(c, &g_map, cfg, q16(pc), q16(tc), DR_READOUT_LOCAL_LINEAR);
    CHECK(c[0] == one[0] && c[3] == one[3]);
}

static void test_cfg(const dr_map_cfg_t *cfg)
{
    dr_map_cfg_t b = *cfg;
    CHECK_EQ(dr_map_cfg_check(&b), 0);
    b.n_pan = 1;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_DIMS);
    b = *cfg;
    b.n_tilt = DR_MAP_MAX_DIM + 1;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_DIMS);
    b = *cfg;
    b.pan_max = b.pan_min;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_RANGE);
    b = *cfg;
    b.tilt_min = INT32_MIN;
    b.tilt_max = INT32_MAX;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_RANGE);
    b = *cfg;
    b.readout = 3;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_READOUT);
    b = *cfg;
    b.lr_floor = DR_Q16_ONE + 1;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_LR);
    b = *cfg;
    b.spread_gain = DR_Q16_RATIO(1, 5);
    b.spread_sigma = 0;
    CHECK_EQ(dr_map_cfg_check(&b), DR_ECFG_MAP_LR);
    CHECK_EQ(dr_map_cfg_check(0), DR_ECFG_NULL);
}

/* a smaller, non-square grid works the same way */
static void test_small_grid(void)
{
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    cfg.n_pan = 5;
    cfg.n_tilt = 3;
    CHECK_EQ(dr_map_cfg_check(&cfg), 0);
    dr_map_reset(&g_map, &cfg);
    const dr_act_q16_t v[DR_N_PRIMS] = {1, 2, 3, 4};
    dr_map_set(&g_map, &cfg, 14, v, 1); /* corner (4, 2) */
    for (int k = 0; k < 15; k++)
        CHECK_EQ(g_map.cell[k].nearest, 14);
    CHECK_EQ(dr_map_index(&cfg, cfg.pan_max, cfg.tilt_max), 14);
    dr_act_q16_t c[DR_N_PRIMS];
    CHECK_EQ(dr_map_read(c, &g_map, &cfg, cfg.pan_min, cfg.tilt_min), 14);
    CHECK_EQ(c[3], 4);
}

/* Run a job to the end; returns the number of steps (-1 past a bound). */
static int run_job(dr_map_job_t *job, const dr_map_t *map, const dr_map_cfg_t *cfg)
{
    int steps = 0;
    while (!dr_map_job_step(job, map, cfg))
        if (++steps > 200)
            return -1;
    return steps + 1;
}

/* Fill a map with density p (fraction of cells visited), random C (some all zero: skipped
 * by the local-linear window), random gaze offsets and visit counts. */
static void fill_random(dr_map_t *map, const dr_map_cfg_t *cfg, double p)
{
    dr_map_reset(map, cfg);
    for (int k = 0; k < cfg->n_pan * cfg->n_tilt; k++) {
        if (urand() >= p)
            continue;
        double pc, tc;
        centre(&pc, &tc, cfg, k % cfg->n_pan, k / cfg->n_pan);
        dr_act_q16_t c[DR_N_PRIMS];
        int zero = urand() < 0.03;
        for (int m = 0; m < DR_N_PRIMS; m++)
            c[m] = zero ? 0 : q16(urand() * (m == 0 && urand() < 0.2 ? 0.0 : 1.0));
        int n = 1 + (int)(urand() * 20);
        for (int r = 0; r < n; r++)
            dr_learn_rule_update(map, cfg, q16(pc + (urand() - 0.5) * 0.98 * wpan(cfg)),
                          q16(tc + (urand() - 0.5) * 0.98 * wtilt(cfg)), c);
    }
}

/* a random query, edges of the ranges included */
static void rand_query(dr_rad_q16_t *pan, dr_rad_q16_t *tilt, const dr_map_cfg_t *cfg)
{
    rand_query_from(&g_rng, pan, tilt, cfg);
}

/* Every read-out type, over random maps of every density and random queries (edges included):
 * dr_map_read_with equals its job stepped here to completion (C and return code), an O(1)
 * read-out's job finishes in its first step, the local-linear one's in more than one and at
 * most 1 + ceil(25 / cells-per-step) + 5 steps (the cell, the window's steps, then centre,
 * solve, 2 correction steps, out; the empty-window fallback one step after the window). */
static void test_job_equals_one_call(const dr_map_cfg_t *cfg)
{
    static const uint8_t readouts[] = {DR_READOUT_NEAREST, DR_READOUT_BILINEAR,
                                       DR_READOUT_LOCAL_LINEAR};
    const int bound = 1 + (25 + (int)DR_MAP_JOB_CELLS_PER_STEP - 1) /
                              (int)DR_MAP_JOB_CELLS_PER_STEP + 5;
    static const double dens[] = {0.005, 0.03, 0.1, 0.3, 0.7, 1.0};
    for (unsigned r = 0; r < sizeof readouts; r++) {
        int same = 1, cases = 0, fallback = 0, max_steps = 0, min_steps = 1000;
        for (unsigned di = 0; di < sizeof dens / sizeof dens[0]; di++) {
            fill_random(&g_map, cfg, dens[di]);
            if (g_map.n_visited == 0)
                continue;
            for (int q = 0; q < 100; q++) {
                dr_rad_q16_t pan, tilt;
                rand_query(&pan, &tilt, cfg);
                dr_act_q16_t one[DR_N_PRIMS];
                int rc = dr_map_read_with(one, &g_map, cfg, pan, tilt, readouts[r]);
                dr_map_job_t job;
                dr_map_job_start(&job, cfg, pan, tilt, readouts[r]);
                int steps = run_job(&job, &g_map, cfg);
                CHECK(steps > 0);
                max_steps = steps > max_steps ? steps : max_steps;
                min_steps = steps < min_steps ? steps : min_steps;
                fallback += rc != dr_map_index(cfg, pan, tilt);
                same &= job.rc == rc && job.stage == DR_MAP_JOB_DONE;
                for (int m = 0; m < DR_N_PRIMS; m++)
                    same &= job.c[m] == one[m];
                cases++;
            }
        }
        printf("map: read-out %u: one call = job in %d cases (%d from another cell), %d..%d "
               "steps\n", (unsigned)readouts[r], cases, fallback, min_steps, max_steps);
        CHECK(same);
        CHECK(cases >= 500);
        if (readouts[r] == DR_READOUT_LOCAL_LINEAR) {
            CHECK(fallback > 0); /* the sparse maps exercised the empty-window fallback */
            CHECK(min_steps > 1);
            CHECK(max_steps <= bound);
        } else {
            CHECK_EQ(max_steps, 1); /* O(1): one step */
            CHECK_EQ(min_steps, 1);
        }
    }
}

/* An O(1) read-out's job: done after exactly one step, the value of the cell it names. */
static void test_job_o1_one_step(const dr_map_cfg_t *cfg)
{
    dr_map_reset(&g_map, cfg);
    const dr_act_q16_t v[DR_N_PRIMS] = {q16(0.1), q16(0.2), q16(0.3), q16(0.4)};
    dr_map_set(&g_map, cfg, 5 * 32 + 7, v, 3);
    double p, t;
    centre(&p, &t, cfg, 9, 6);
    for (uint8_t r = DR_READOUT_NEAREST; r <= DR_READOUT_BILINEAR; r++) {
        dr_map_job_t job;
        dr_map_job_start(&job, cfg, q16(p), q16(t), r);
        CHECK_EQ(job.stage, DR_MAP_JOB_CELL);
        CHECK_EQ(dr_map_job_step(&job, &g_map, cfg), 1);
        CHECK_EQ(job.stage, DR_MAP_JOB_DONE);
        CHECK_EQ(job.rc, 5 * 32 + 7); /* the bilinear window is empty: the nearest cell */
        for (int m = 0; m < DR_N_PRIMS; m++)
            CHECK_EQ(job.c[m], v[m]);
        CHECK_EQ(dr_map_job_step(&job, &g_map, cfg), 1); /* DONE stays done */
    }
    /* the local-linear job is still running after its first step */
    dr_map_job_t job;
    dr_map_job_start(&job, cfg, q16(p), q16(t), DR_READOUT_LOCAL_LINEAR);
    CHECK_EQ(dr_map_job_step(&job, &g_map, cfg), 0);
    CHECK_EQ(job.stage, DR_MAP_JOB_SUM);
}

/* Errors finish every read-out's job in its first step, c zeroed: out of range, empty map. */
static void test_job_errors(const dr_map_cfg_t *cfg)
{
    for (uint8_t r = DR_READOUT_NEAREST; r <= DR_READOUT_LOCAL_LINEAR; r++) {
        dr_map_job_t job;
        fill_random(&g_map, cfg, 0.3);
        dr_map_job_start(&job, cfg, cfg->pan_max + 1, cfg->tilt_min, r);
        CHECK(dr_map_job_step(&job, &g_map, cfg));
        CHECK_EQ(job.rc, DR_EMAP_RANGE);
        CHECK_EQ(job.c[0], 0);
        dr_act_q16_t c[DR_N_PRIMS] = {1, 1, 1, 1};
        CHECK_EQ(dr_map_read_with(c, &g_map, cfg, cfg->pan_min, cfg->tilt_min - 1, r),
                 DR_EMAP_RANGE);
        CHECK(c[0] == 0 && c[3] == 0);
        dr_map_reset(&g_map, cfg);
        dr_map_job_start(&job, cfg, 0, cfg->tilt_min, r);
        CHECK(dr_map_job_step(&job, &g_map, cfg));
        CHECK_EQ(job.rc, DR_EMAP_EMPTY);
        CHECK_EQ(job.c[3], 0);
    }
}

/* the largest grid the build allows (64x64 when a host build raises DR_MAP_MAX_DIM) */
static void test_max_grid(void)
{
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    cfg.n_pan = cfg.n_tilt = DR_MAP_MAX_DIM;
    CHECK_EQ(dr_map_cfg_check(&cfg), 0);
    dr_map_reset(&g_map, &cfg);
    CHECK_EQ(dr_map_index(&cfg, cfg.pan_max, cfg.tilt_max), DR_MAP_MAX_CELLS - 1);
    const dr_act_q16_t v[DR_N_PRIMS] = {9, 8, 7, 6};
    CHECK_EQ(dr_learn_rule_update(&g_map, &cfg, cfg.pan_max, cfg.tilt_max, v),
             DR_MAP_MAX_CELLS - 1);
    dr_act_q16_t c[DR_N_PRIMS];
    CHECK_EQ(dr_map_read(c, &g_map, &cfg, cfg.pan_min, cfg.tilt_min), DR_MAP_MAX_CELLS - 1);
    CHECK_EQ(c[0], 9);
}

int main(void)
{
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    CHECK_EQ(cfg.n_pan, 32);
    CHECK_EQ(cfg.n_tilt, 32);
    CHECK_EQ(sizeof(dr_map_cell_t), 16u);
    /* 16 bytes a cell: 16 KB at the target's 32x32 maximum */
    CHECK(sizeof(dr_map_t) <= 16u * DR_MAP_MAX_CELLS + 16u);
    test_cfg(&cfg);
    test_index(&cfg);
    test_nearest(&cfg);
    test_bilinear(&cfg);
    test_local_linear(&cfg);
    test_job_equals_one_call(&cfg);
    test_job_o1_one_step(&cfg);
    test_job_errors(&cfg);
    test_small_grid();
    test_max_grid();
    return dr_test_end();
}
