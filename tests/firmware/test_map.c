/* test_map.c: firmware/map.c: nearest visited cell, bilinear and local-linear read-outs, Eq. 16
 * running averages, the learning-rate floor, residual spreading, the reflex start, ranges; the
 * read-out and update jobs (over several steps) against the one-shot functions, bit for bit.
 * References are written here in double precision; tolerances are stated at each check. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/core.h"
#include "firmware/map.h"
#include "tests/testlib.h"

static double d16(int32_t x)
{
    return (double)x / 65536.0;
}

static int32_t q16(double x)
{
    return (int32_t)lround(x * 65536.0);
}

static uint32_t g_rng = 88172645u;
static double urand(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return (g_rng >> 8) / 16777216.0;
}

static dr_map_t g_map; /* 16 KB: static, as on the target */

static double wpan(const dr_map_cfg_t *c)
{
    return d16(c->pan_max - c->pan_min) / c->n_pan;
}

static double wtilt(const dr_map_cfg_t *c)
{
    return d16(c->tilt_max - c->tilt_min) / c->n_tilt;
}

/* centre of cell (i, j) in rad, double */
static void centre(double *p, double *t, const dr_map_cfg_t *c, int i, int j)
{
    *p = d16(c->pan_min) + (i + 0.5) * wpan(c);
    *t = d16(c->tilt_min) + (j + 0.5) * wtilt(c);
}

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

/* Eq. 16 against f_n = f_{n-1} (n-1)/n + C/n, mean gaze, and the learning-rate floor */
static void test_eq16(dr_map_cfg_t cfg)
{
    dr_map_reset(&g_map, &cfg);
    double f[DR_N_PRIMS] = {0}, g[2] = {0};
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
        idx = dr_map_update(&g_map, &cfg, pq, tq, c);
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
    printf("map: Eq. 16 worst error %.3g (%.1f LSB), mean gaze %.3g cell\n", worst,
           worst * 65536.0, worst_g);
    CHECK_EQ(idx, 9 * 32 + 20);
    CHECK_EQ(g_map.cell[idx].visits, 200);
    CHECK(worst <= 6.0 / 65536.0); /* 0.5 LSB rounding per update, 200 updates: < 1e-4 */
    CHECK(worst_g <= 4e-3);
    /* the first sample is taken as is */
    dr_map_reset(&g_map, &cfg);
    const dr_act_q16_t c1[DR_N_PRIMS] = {100, 20000, 65535, 0};
    idx = dr_map_update(&g_map, &cfg, 0, -DR_Q16_ONE, c1);
    CHECK(g_map.cell[idx].c[0] == 100 && g_map.cell[idx].c[1] == 20000 &&
          g_map.cell[idx].c[2] == 65535 && g_map.cell[idx].c[3] == 0);
    /* activations outside [0, 1] are clamped */
    const dr_act_q16_t cbad[DR_N_PRIMS] = {-5, INT32_MAX, DR_Q16_ONE, 7};
    dr_map_reset(&g_map, &cfg);
    idx = dr_map_update(&g_map, &cfg, 0, -DR_Q16_ONE, cbad);
    CHECK(g_map.cell[idx].c[0] == 0 && g_map.cell[idx].c[1] == DR_MAP_C_MAX);
    CHECK_EQ(dr_map_update(&g_map, &cfg, DR_Q16_INT(2), -DR_Q16_ONE, c1), DR_EMAP_RANGE);

    /* learning-rate floor: rate max(1/n_v, floor), reference in double */
    cfg.lr_floor = DR_Q16_RATIO(1, 10);
    dr_map_reset(&g_map, &cfg);
    double fr = 0.0;
    worst = 0.0;
    for (int n = 1; n <= 150; n++) {
        double cv = n <= 100 ? 0.3 : 0.7; /* the body changed after 100 samples */
        dr_act_q16_t c[DR_N_PRIMS] = {q16(cv), q16(cv), q16(cv), q16(cv)};
        idx = dr_map_update(&g_map, &cfg, 0, -DR_Q16_ONE, c);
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
        idx = dr_map_update(&g_map, &cfg, 0, -DR_Q16_ONE, c);
    }
    CHECK_NEAR(g_map.cell[idx].c[0] / 65536.0, (100 * 0.3 + 50 * 0.7) / 150.0, 1e-3);
}

/* local-linear read-out: exact on a linear field of directions, no negative activation */
static void test_local_linear(const dr_map_cfg_t *cfg)
{
    dr_map_reset(&g_map, cfg);
    /* d(p, t) = d0 + Gp (p - p0) + Gt (t - t0), sum(d) = 1, sum(C) = 0.8 */
    const double d0[4] = {0.25, 0.25, 0.25, 0.25};
    const double gp[4] = {0.4, -0.2, -0.1, -0.1}, gt[4] = {-0.3, 0.5, -0.1, -0.1};
    const double p0 = 0.3, t0 = -0.8, S = 0.8;
    for (int n = 0; n < 300; n++) {
        double p = p0 - 0.35 + 0.7 * urand(), t = t0 - 0.15 + 0.3 * urand();
        dr_act_q16_t c[DR_N_PRIMS];
        for (int m = 0; m < 4; m++)
            c[m] = q16(S * (d0[m] + gp[m] * (p - p0) + gt[m] * (t - t0)));
        dr_map_update(&g_map, cfg, q16(p), q16(t), c);
    }
    double worst_ll = 0.0, worst_nn = 0.0;
    for (int n = 0; n < 100; n++) {
        double p = p0 - 0.25 + 0.5 * urand(), t = t0 - 0.1 + 0.2 * urand();
        dr_act_q16_t c[DR_N_PRIMS], cn[DR_N_PRIMS];
        CHECK(dr_map_read_with(c, &g_map, cfg, q16(p), q16(t), DR_READOUT_LOCAL_LINEAR) >= 0);
        dr_map_read_with(cn, &g_map, cfg, q16(p), q16(t), DR_READOUT_NEAREST);
        for (int m = 0; m < 4; m++) {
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
        dr_map_update(&g_map, cfg, q16(p), q16(t), c);
    }
    int nonneg = 1;
    for (int n = 0; n <= 20; n++) {
        double p = d16(cfg->pan_min) + n * 0.1 * wpan(cfg);
        dr_act_q16_t c[DR_N_PRIMS];
        CHECK(dr_map_read_with(c, &g_map, cfg, q16(p), q16(tc), DR_READOUT_LOCAL_LINEAR) >= 0);
        for (int m = 0; m < 4; m++)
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
    for (int m = 0; m < 4; m++)
        CHECK(abs(c[m] - one[m]) <= 2);
    centre(&pc, &tc, cfg, 20, 20); /* outside the window: nearest */
    dr_map_read_with(c, &g_map, cfg, q16(pc), q16(tc), DR_READOUT_LOCAL_LINEAR);
    CHECK(c[0] == one[0] && c[3] == one[3]);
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
    int idx = dr_map_update(&g_map, &cfg, q16(p), q16(t), c);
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
        for (int m = 0; m < 4; m++)
            CHECK_NEAR(cell->c[m] / 65536.0, d16(base[m]) + w * (d16(c[m]) - d16(f[m])),
                       3.0 / 65536.0);
        CHECK_EQ(cell->visits, 1);
    }
    CHECK_EQ(g_map.cell[far_j * 32 + far_i].c[1], base[1]);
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
static int run_job(dr_map_job_t *job, dr_map_t *map, const dr_map_cfg_t *cfg)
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
        for (int m = 0; m < 4; m++)
            c[m] = zero ? 0 : q16(urand() * (m == 0 && urand() < 0.2 ? 0.0 : 1.0));
        int n = 1 + (int)(urand() * 20);
        for (int r = 0; r < n; r++)
            dr_map_update(map, cfg, q16(pc + (urand() - 0.5) * 0.98 * wpan(cfg)),
                          q16(tc + (urand() - 0.5) * 0.98 * wtilt(cfg)), c);
    }
}

/* a random query, edges of the ranges included */
static void rand_query(dr_rad_q16_t *pan, dr_rad_q16_t *tilt, const dr_map_cfg_t *cfg)
{
    double r = urand();
    *pan = r < 0.1 ? cfg->pan_min : r < 0.2 ? cfg->pan_max
                                            : cfg->pan_min + (dr_rad_q16_t)(urand() *
                                                             (cfg->pan_max - cfg->pan_min));
    r = urand();
    *tilt = r < 0.1 ? cfg->tilt_min : r < 0.2 ? cfg->tilt_max
                                              : cfg->tilt_min + (dr_rad_q16_t)(urand() *
                                                               (cfg->tilt_max - cfg->tilt_min));
}

static dr_map_t g_map2; /* the one-shot's copy for the update jobs */

/* The local-linear read-out job against the one-shot read-out (the reference): bit-identical
 * C and return code over random maps of every density and queries (edges included), done in
 * more than one step and at most ceil(25 / cells-per-step) + 5 steps; errors at once. */
static void test_job_read(const dr_map_cfg_t *cfg)
{
    dr_map_job_t job;
    int same = 1, cases = 0, fallback = 0, max_steps = 0, min_steps = 1000;
    /* the window's steps, then centre, solve, 2 correction steps, out */
    const int bound = (25 + (int)DR_MAP_JOB_CELLS_PER_STEP - 1) / (int)DR_MAP_JOB_CELLS_PER_STEP
                      + 5;
    static const double dens[] = {0.005, 0.03, 0.1, 0.3, 0.7, 1.0};
    for (unsigned di = 0; di < sizeof dens / sizeof dens[0]; di++) {
        fill_random(&g_map, cfg, dens[di]);
        if (g_map.n_visited == 0)
            continue;
        for (int q = 0; q < 150; q++) {
            dr_rad_q16_t pan, tilt;
            rand_query(&pan, &tilt, cfg);
            dr_act_q16_t ref[DR_N_PRIMS];
            int rc = dr_map_read_with(ref, &g_map, cfg, pan, tilt, DR_READOUT_LOCAL_LINEAR);
            dr_map_job_read(&job, &g_map, cfg, pan, tilt);
            int steps = run_job(&job, &g_map, cfg);
            CHECK(steps > 0);
            max_steps = steps > max_steps ? steps : max_steps;
            min_steps = steps < min_steps ? steps : min_steps;
            fallback += rc != dr_map_index(cfg, pan, tilt);
            same &= job.rc == rc;
            for (int m = 0; m < 4; m++)
                same &= job.c[m] == ref[m];
            cases++;
        }
    }
    printf("map: job read-out = one-shot in %d cases (%d fell back on the nearest cell), "
           "%d..%d steps\n", cases, fallback, min_steps, max_steps);
    CHECK(same);
    CHECK(cases >= 600);
    CHECK(fallback > 0); /* the sparse maps exercised the empty-window fallback */
    CHECK(min_steps > 1);
    CHECK(max_steps <= bound);
    /* errors finish at once, c zeroed */
    dr_map_job_read(&job, &g_map, cfg, cfg->pan_max + 1, cfg->tilt_min);
    CHECK(dr_map_job_step(&job, &g_map, cfg));
    CHECK_EQ(job.rc, DR_EMAP_RANGE);
    CHECK_EQ(job.c[0], 0);
    dr_map_reset(&g_map, cfg);
    dr_map_job_read(&job, &g_map, cfg, 0, cfg->tilt_min);
    CHECK(dr_map_job_step(&job, &g_map, cfg));
    CHECK_EQ(job.rc, DR_EMAP_EMPTY);
}

/* The update job against dr_map_update (the reference): the same map byte for byte (cells,
 * nearest table, sweep) and the same return, with spreading and the local-linear read-out (in
 * steps), spreading with the nearest read-out (read at once), and without spreading. */
static void test_job_update(dr_map_cfg_t cfg)
{
    static const uint8_t readouts[] = {DR_READOUT_LOCAL_LINEAR, DR_READOUT_NEAREST,
                                       DR_READOUT_LOCAL_LINEAR};
    for (int v = 0; v < 3; v++) {
        cfg.readout = readouts[v];
        cfg.spread_gain = v < 2 ? DR_Q16_RATIO(2, 10) : 0;
        cfg.spread_sigma = DR_Q16_RATIO(3, 2);
        cfg.spread_radius = (uint8_t)(v == 0 ? 3 : 4);
        cfg.lr_floor = DR_Q16_RATIO(1, 20);
        int same = 1, n = 0, max_steps = 0;
        dr_map_job_t job;
        for (int round = 0; round < 3; round++) {
            fill_random(&g_map, &cfg, round == 0 ? 0.0 : round == 1 ? 0.05 : 0.8);
            g_map2 = g_map;
            for (int k = 0; k < 120; k++) {
                dr_rad_q16_t pan, tilt;
                rand_query(&pan, &tilt, &cfg);
                if (k % 40 == 39)
                    pan = cfg.pan_min - 1; /* out of range: no change */
                dr_act_q16_t c[DR_N_PRIMS];
                for (int m = 0; m < 4; m++)
                    c[m] = q16(urand() * 1.1 - 0.05); /* clamped to [0, 1] by the update */
                int rc = dr_map_update(&g_map2, &cfg, pan, tilt, c);
                dr_map_job_update(&job, &g_map, &cfg, pan, tilt, c);
                int steps = run_job(&job, &g_map, &cfg);
                CHECK(steps > 0);
                max_steps = steps > max_steps ? steps : max_steps;
                same &= job.rc == rc;
                same &= memcmp(&g_map, &g_map2, sizeof g_map) == 0;
                n++;
            }
        }
        printf("map: update job = dr_map_update in %d updates (readout %d, gain %d), at most "
               "%d steps\n", n, cfg.readout, cfg.spread_gain, max_steps);
        CHECK(same);
        CHECK(max_steps >= (v == 0 ? 20 : 1));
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
    CHECK_EQ(dr_map_update(&g_map, &cfg, cfg.pan_max, cfg.tilt_max, v), DR_MAP_MAX_CELLS - 1);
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
    test_eq16(cfg);
    test_local_linear(&cfg);
    test_spread(cfg);
    test_job_read(&cfg);
    test_job_update(cfg);
    test_small_grid();
    test_max_grid();
    return dr_test_end();
}
