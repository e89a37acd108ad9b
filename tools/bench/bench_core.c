/* bench_core.c: host nanoseconds per control tick of the firmware core (not a test).
 *
 * For each read-out (nearest, bilinear, local-linear) on a 32x32 map with 600 trained samples,
 * runs a closed-loop session at 1 kHz against a simple two-joint plant (double precision, in
 * this file) and times:
 *   tick        dr_core_step alone (ramp, field, safety, learning-loop timers), mean ns;
 *   track tick  dr_core_on_fixation (TARGET, track mode: one map read-out) + dr_core_step, the
 *               worst case of the control rate, mean ns;
 *   read-out    dr_map_read alone, mean ns;
 *   update      dr_learn_rule_update (Eq. 16, plus the first-visit nearest-index sweep when it
 *               happens), mean ns.
 * Usage: bench_core [ticks]  (default 200000 per measurement). Prints one line per read-out. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "firmware/core.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static dr_core_cfg_t g_cfg;
static dr_core_t g_core;
static volatile int32_t g_sink;

typedef struct {
    double q[2], qd[2];
} plant_t;

static void plant_step(plant_t *p, const dr_core_out_t *o)
{
    for (int j = 0; j < 2; j++) {
        double tau = o->armed ? o->torque[j] / 65536.0 : 0.0;
        p->qd[j] += (tau - 0.5 * p->qd[j]) / 0.05 * 0.001;
        p->q[j] += p->qd[j] * 0.001;
    }
}

static void fill_in(dr_core_in_t *in, const plant_t *p, dr_us_t now)
{
    memset(in, 0, sizeof *in);
    in->now_us = now;
    in->joints_fresh = 3u;
    for (int j = 0; j < 2; j++) {
        in->q[j] = (int32_t)(p->q[j] * 65536.0);
        in->qd[j] = (int32_t)(p->qd[j] * 65536.0);
    }
}

static uint32_t g_rng = 2024u;
static uint32_t rnd(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return g_rng;
}

static dr_rad_q16_t rnd_in(dr_rad_q16_t lo, dr_rad_q16_t hi)
{
    return lo + (dr_rad_q16_t)(rnd() % (uint32_t)(hi - lo));
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? strtol(argv[1], NULL, 10) : 200000L;
    if (n < 1000 || n > 100000000L) {
        fprintf(stderr, "usage: %s [ticks >= 1000]\n", argv[0]);
        return 2;
    }
    static const char *const names[3] = {"nearest", "bilinear", "local-linear"};
    /* the cost of reading the clock twice, subtracted from the per-tick figures */
    double ovh = 0.0;
    for (int i = 0; i < 100000; i++) {
        double a = now_ns();
        ovh += now_ns() - a;
    }
    ovh /= 100000.0;
    printf("bench_core: %ld ticks per measurement, 32x32 map, 600 samples, clock overhead "
           "%.1f ns (subtracted)\n", n, ovh);
    for (uint8_t ro = 0; ro < 3; ro++) {
        dr_core_cfg_default(&g_cfg);
        g_cfg.map.readout = ro;
        if (dr_core_init(&g_core, &g_cfg) != 0) {
            fprintf(stderr, "bench_core: bad configuration\n");
            return 1;
        }
        /* a trained map: 600 samples around the workspace's head postures */
        g_rng = 2024u;
        double t0 = now_ns();
        int updates = 0;
        for (int k = 0; k < 600; k++) {
            dr_act_q16_t c[DR_N_PRIMS];
            for (int m = 0; m < DR_N_PRIMS; m++)
                c[m] = (dr_act_q16_t)(rnd() % 30000u);
            if (dr_learn_rule_update(&g_core.map, &g_cfg.map, rnd_in(DR_Q16_RATIO(1, 10), DR_Q16_RATIO(11, 10)),
                              rnd_in(-DR_Q16_RATIO(95, 100), -DR_Q16_RATIO(7, 10)), c) >= 0)
                updates++;
        }
        double t_upd = (now_ns() - t0) / updates;
        /* read-out alone */
        dr_act_q16_t c[DR_N_PRIMS];
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            dr_map_read(c, &g_core.map, &g_cfg.map,
                        DR_Q16_RATIO(3, 10) + (dr_rad_q16_t)(i & 0x3FFF) * 3,
                        -DR_Q16_RATIO(85, 100) + (dr_rad_q16_t)(i & 0x1FFF));
            g_sink += c[0];
        }
        double t_read = (now_ns() - t0) / (double)n;
        /* plain ticks of training sessions (reach, hand timeout, return, rest) */
        plant_t p = {{-1.231, 2.462}, {0.0, 0.0}};
        dr_core_in_t in;
        dr_core_out_t out;
        memset(&out, 0, sizeof out);
        dr_us_t now = 0;
        uint32_t seq = 0;
        double t_tick = 0.0;
        for (long i = 0; i < n; i++) {
            now += 1000u;
            if (i == 0 || out.gaze_request == 1 + HAL_GAZE_TARGET) {
                hal_fixation_t f = {now, ++seq, HAL_FIX_TARGET,
                                    rnd_in(DR_Q16_RATIO(2, 10), DR_Q16_RATIO(10, 10)),
                                    rnd_in(-DR_Q16_RATIO(9, 10), -DR_Q16_RATIO(75, 100)),
                                    DR_Q16_ONE};
                (void)dr_core_on_fixation(&g_core, &g_cfg, &f);
            }
            fill_in(&in, &p, now);
            double a = now_ns();
            dr_core_step(&out, &g_cfg, &g_core, &in);
            t_tick += now_ns() - a;
            plant_step(&p, &out);
        }
        t_tick = t_tick / (double)n - ovh;
        /* track mode: a TARGET fixation and its read-out every tick */
        dr_core_set_mode(&g_core, DR_MODE_TRACK);
        double t_track = 0.0;
        for (long i = 0; i < n; i++) {
            now += 1000u;
            hal_fixation_t f = {now, ++seq, HAL_FIX_TARGET,
                                DR_Q16_RATIO(3, 10) + (dr_rad_q16_t)(i & 0x3FFF) * 3,
                                -DR_Q16_RATIO(85, 100) + (dr_rad_q16_t)(i & 0x1FFF), DR_Q16_ONE};
            fill_in(&in, &p, now);
            double a = now_ns();
            (void)dr_core_on_fixation(&g_core, &g_cfg, &f);
            dr_core_step(&out, &g_cfg, &g_core, &in);
            t_track += now_ns() - a;
            plant_step(&p, &out);
        }
        t_track = t_track / (double)n - ovh;
        printf("%-13s tick %6.1f ns   track tick %6.1f ns   read-out %6.1f ns   update %7.1f ns"
               "   (trials %u, faults 0x%x)\n",
               names[ro], t_tick, t_track, t_read, t_upd, g_core.learn.trials, g_core.faults);
    }
    return 0;
}
