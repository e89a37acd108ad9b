/* test_core.c: firmware/core.c, the whole core at 1 kHz against a two-joint plant simulated
 * here in double precision (inertia 0.05 kg m^2 and viscous friction 0.5 N m s/rad per joint,
 * no coupling): a training trial end to end with its gaze requests, trial and cell records;
 * the feedback watchdog, the joint-limit fault, app faults, latching and clearing; late,
 * bunched estimates checked as they arrive (no false jump; a real one latches); torque
 * saturation; evaluate and idle; status counters; bit-for-bit determinism; configuration; the
 * local-linear learner's map jobs against the one-call read-out and update. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/core.h"
#include "tests/testlib.h"

typedef struct {
    double q[DR_N_JOINTS], qd[DR_N_JOINTS];
} plant_t;

static dr_core_cfg_t g_cfg;
static dr_core_t g_core, g_core2;
static dr_core_out_t g_out;
static plant_t g_plant;
static dr_us_t g_now;
static uint32_t g_seq;
static int g_feedback = 1;   /* joint estimates arrive */
static uint16_t g_app_faults;
static int g_gaze, g_trials, g_cells;
static hal_trial_t g_last_trial;
static hal_map_cell_t g_last_cell;

static double d16(int32_t x)
{
    return (double)x / 65536.0;
}

static int32_t q16(double x)
{
    return (int32_t)lround(x * 65536.0);
}

static void plant_set(double q0, double q1)
{
    g_plant.q[0] = q0;
    g_plant.q[1] = q1;
    g_plant.qd[0] = g_plant.qd[1] = 0.0;
}

/* one 1 ms tick: core step on the plant's state, then the plant integrates the torque */
static void tick(void)
{
    g_now += 1000u;
    dr_core_in_t in;
    memset(&in, 0, sizeof in);
    in.now_us = g_now;
    in.joints_fresh = g_feedback ? 3u : 0u;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        in.q[j] = q16(g_plant.q[j]);
        in.qd[j] = q16(g_plant.qd[j]);
    }
    in.app_faults = g_app_faults;
    dr_core_step(&g_out, &g_cfg, &g_core, &in);
    if (g_out.gaze_request)
        g_gaze = g_out.gaze_request;
    if (g_out.trial_done) {
        g_trials++;
        g_last_trial = g_out.trial;
    }
    if (g_out.cell_updated) {
        g_cells++;
        g_last_cell = g_out.cell;
    }
    for (int j = 0; j < DR_N_JOINTS; j++) {
        double tau = g_out.armed ? d16(g_out.torque[j]) : 0.0;
        double acc = (tau - 0.5 * g_plant.qd[j]) / 0.05;
        g_plant.qd[j] += acc * 0.001;
        g_plant.q[j] += g_plant.qd[j] * 0.001;
    }
}

static int run_until_phase(uint8_t phase, int max)
{
    for (int i = 1; i <= max; i++) {
        tick();
        if (g_core.learn.phase == phase)
            return i;
    }
    return -1;
}

static int fix(uint8_t kind, dr_rad_q16_t pan, dr_rad_q16_t tilt)
{
    hal_fixation_t f = {g_now, ++g_seq, kind, pan, tilt, DR_Q16_ONE};
    return dr_core_on_fixation(&g_core, &g_cfg, &f);
}

static void reset(void)
{
    dr_core_cfg_default(&g_cfg);
    CHECK_EQ(dr_core_init(&g_core, &g_cfg), 0);
    plant_set(-1.231, 2.462); /* rest posture */
    g_now = 0;
    g_seq = 0;
    g_feedback = 1;
    g_app_faults = 0;
    g_gaze = g_trials = g_cells = 0;
}

/* The nearest-index sweep (map.h) pauses in a tick whose fixation was acted on and while a
 * map job runs, advances otherwise, and ends in the table a full rebuild gives. */
static void test_sweep_pause(void)
{
    reset();
    CHECK(g_core.map.sweep_cell != DR_MAP_NONE); /* the reflex cells left one pending */
    tick();
    uint16_t pos = g_core.map.sweep_pos;
    CHECK_EQ(pos, DR_MAP_SWEEP_PER_TICK);
    CHECK_EQ(fix(HAL_FIX_TARGET, g_cfg.learn.reflex_pan[0], g_cfg.learn.reflex_tilt[0]), 1);
    tick();
    CHECK_EQ(g_core.map.sweep_pos, pos); /* the read-out's tick: no sweep step */
    tick();
    CHECK_EQ(g_core.map.sweep_pos, pos + DR_MAP_SWEEP_PER_TICK);
    for (int i = 0; i < 2000 && g_core.map.sweep_cell != DR_MAP_NONE; i++)
        tick();
    CHECK(g_core.map.sweep_cell == DR_MAP_NONE);
    memcpy(&g_core2, &g_core, sizeof g_core);
    dr_map_rebuild_nearest(&g_core2.map, &g_cfg.map);
    int same = 1;
    for (uint32_t k = 0; k < (uint32_t)g_cfg.map.n_pan * g_cfg.map.n_tilt; k++)
        same &= g_core.map.cell[k].nearest == g_core2.map.cell[k].nearest;
    CHECK(same);
}

static void test_trial(void)
{
    reset();
    tick();
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET); /* ready at start-up */
    CHECK_EQ(g_out.armed, 1);
    for (int i = 0; i < 200; i++)
        tick();
    CHECK(fabs(g_plant.q[0] + 1.231) < 2e-3 && fabs(g_plant.q[1] - 2.462) < 2e-3);
    const dr_rad_q16_t tp = g_cfg.learn.reflex_pan[0], tt = g_cfg.learn.reflex_tilt[0];
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    g_gaze = 0;
    int n = run_until_phase(DR_PHASE_LOOK_HAND, 4000);
    CHECK(n > 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_HAND);
    /* the arm came to rest at the equilibrium point of the issued C (Eq. 12) */
    dr_rad_q16_t qe[DR_N_JOINTS];
    CHECK_EQ(dr_field_equilibrium(qe, &g_cfg.field, g_core.learn.c_issued), 0);
    printf("core: settled after %d ms at (%.4f, %.4f), EP (%.4f, %.4f)\n", n, g_plant.q[0],
           g_plant.q[1], d16(qe[0]), d16(qe[1]));
    CHECK(g_core.learn.settled == 1);
    CHECK(fabs(g_plant.q[0] - d16(qe[0])) < 0.01 && fabs(g_plant.q[1] - d16(qe[1])) < 0.01);
    CHECK_EQ(g_trials, 0);
    dr_rad_q16_t hp = tp - DR_Q16_RATIO(1, 10), ht = tt + DR_Q16_RATIO(1, 20);
    CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
    tick();
    CHECK_EQ(g_trials, 1);
    CHECK_EQ(g_cells, 1);
    CHECK_EQ(g_last_trial.updated, 1);
    CHECK_EQ(g_last_trial.trial, 1u);
    CHECK_EQ(g_last_trial.cell, dr_map_index(&g_cfg.map, hp, ht));
    CHECK_EQ(g_last_cell.index, g_last_trial.cell);
    CHECK_EQ(g_last_cell.visits, 1);
    for (int m = 0; m < DR_N_PRIMS; m++)
        CHECK_EQ(g_last_cell.c[m], dr_clamp32(g_last_trial.c_issued[m], 0, 65535));
    CHECK_EQ(g_core.learn.phase, DR_PHASE_RETURN);
    g_gaze = 0;
    CHECK(run_until_phase(DR_PHASE_REST, 4000) > 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET);
    CHECK(fabs(g_plant.q[0] + 1.231) < 0.01 && fabs(g_plant.q[1] - 2.462) < 0.01);
    hal_arm_status_t st;
    dr_core_status(&st, &g_core);
    CHECK_EQ(st.trials, 1u);
    CHECK_EQ(st.visited_cells, 4u);
    CHECK_EQ(st.fix_accepted, 2u);
    CHECK_EQ(st.fix_rejected, 0u);
    CHECK_EQ(st.phase, DR_PHASE_REST);
    CHECK_EQ(st.mode, DR_MODE_TRAIN);
    CHECK_EQ(st.faults, 0);
    CHECK_EQ(st.t_us, g_now);
    CHECK(memcmp(st.c, g_cfg.learn.c_rest, sizeof st.c) == 0);
    CHECK_EQ(g_core.cnt.map_updates, 1u);
    /* torques stayed within the limit all along */
    CHECK(g_core.cnt.torque_clamps == 0u);
}

static void test_watchdog(void)
{
    reset();
    for (int i = 0; i < 100; i++)
        tick();
    g_feedback = 0;
    int k = 0;
    while (g_core.learn.phase != DR_PHASE_SAFE && k < 1000) {
        tick();
        k++;
    }
    CHECK_EQ(k, 51); /* the estimate is older than 50 ms at the 51st silent tick */
    CHECK_EQ(g_out.armed, 0);
    CHECK(g_out.torque[0] == 0 && g_out.torque[1] == 0);
    CHECK(g_core.faults & DR_FAULT_FEEDBACK_WATCHDOG);
    CHECK_EQ(g_core.cnt.watchdog_trips, 1u);
    CHECK_EQ(fix(HAL_FIX_TARGET, 0, -DR_Q16_ONE), 0); /* ignored in SAFE */
    /* latched: feedback back, still SAFE */
    g_feedback = 1;
    for (int i = 0; i < 100; i++)
        tick();
    CHECK_EQ(g_core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(g_out.armed, 0);
    hal_arm_status_t st;
    dr_core_status(&st, &g_core);
    CHECK_EQ(st.watchdog_trips, 1u);
    CHECK(st.faults & DR_FAULT_FEEDBACK_WATCHDOG);
    /* cleared: return to rest from zero activation, then REST with a TARGET request */
    dr_core_clear_faults(&g_core);
    g_gaze = 0;
    tick();
    CHECK_EQ(g_core.learn.phase, DR_PHASE_RETURN);
    CHECK_EQ(g_out.armed, 1);
    CHECK(run_until_phase(DR_PHASE_REST, 4000) > 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET);
    /* cleared without feedback: trips again after the watchdog time */
    g_feedback = 0;
    dr_core_clear_faults(&g_core);
    for (int i = 0; i < 60; i++)
        tick();
    CHECK_EQ(g_core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(g_core.cnt.watchdog_trips, 2u);
    CHECK_EQ(g_core.cnt.safe_entries, 2u);
}

static void test_faults(void)
{
    /* an app fault (lost driver heartbeat) latches SAFE even when it goes away */
    reset();
    tick();
    g_app_faults = DR_FAULT_DRIVER_HEARTBEAT;
    tick();
    g_app_faults = 0;
    tick();
    CHECK_EQ(g_core.learn.phase, DR_PHASE_SAFE);
    CHECK(g_core.faults & DR_FAULT_DRIVER_HEARTBEAT);
    CHECK_EQ(g_core.cnt.app_fault_trips, 1u);
    CHECK_EQ(g_out.armed, 0);
    dr_core_clear_faults(&g_core);
    tick();
    CHECK_EQ(g_core.faults, 0);
    CHECK_EQ(g_out.armed, 1);
    /* a joint past its hard limit */
    reset();
    g_cfg.safety.speed_max = 0; /* the plant is teleported there: no jump check (test_safety) */
    tick();
    plant_set(g_cfg.safety.q_max[0] / 65536.0 + g_cfg.safety.limit_margin / 65536.0 + 0.01, 2.0);
    tick();
    CHECK_EQ(g_core.learn.phase, DR_PHASE_SAFE);
    CHECK(g_core.faults & DR_FAULT_JOINT_LIMIT);
    CHECK_EQ(g_core.cnt.joint_limit_trips, 1u);
    CHECK(g_out.torque[0] == 0 && g_out.armed == 0);
    /* torque saturation: a low limit and a far start */
    reset();
    g_cfg.safety.torque_max[0] = g_cfg.safety.torque_max[1] = DR_Q16_INT(2);
    CHECK_EQ(dr_core_cfg_check(&g_cfg), 0);
    plant_set(0.5, 1.0);
    int within = 1;
    for (int i = 0; i < 300; i++) {
        tick();
        within &= abs(g_out.torque[0]) <= DR_Q16_INT(2) && abs(g_out.torque[1]) <= DR_Q16_INT(2);
    }
    CHECK(within);
    CHECK(g_core.cnt.torque_clamps > 0u);
    hal_arm_status_t st;
    dr_core_status(&st, &g_core);
    CHECK_EQ(st.torque_clamps, g_core.cnt.torque_clamps);
    /* no torque before the first joint estimate */
    reset();
    g_feedback = 0;
    tick();
    CHECK_EQ(g_out.armed, 0);
    CHECK(g_out.torque[0] == 0 && g_out.torque[1] == 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET);
}

/* Issue 14: estimates that arrive late and bunched (a driver's 4 ms stream, 44 frames held
 * back 176 ms and delivered in two drains 2.9 ms apart), each handed to dr_core_on_estimate as
 * the app does, then a tick on the latest: no DR_FAULT_FEEDBACK_IMPLAUSIBLE; the same stream
 * with a 0.1 turn jump of joint 1 inside the burst latches it. */
static dr_us_t bunched_arrival(int k)
{
    const dr_us_t t0 = 1000000u, late = 5000u, stall_end = t0 + 576000u + late;
    if (k < 100)
        return t0 + 4000u * (dr_us_t)k + late;
    if (k < 106)
        return stall_end;
    if (k < 144)
        return stall_end + 2900u;
    return t0 + 4000u * (dr_us_t)k + late + 2900u;
}

static void bunched_ticks(int jump_k)
{
    reset();
    dr_core_in_t in;
    memset(&in, 0, sizeof in);
    for (int k = 0; k < 200;) {
        dr_us_t now = bunched_arrival(k);
        for (; k < 200 && bunched_arrival(k) == now; k++) { /* one drain */
            in.q[0] = q16(-0.5 - 0.004 * k);
            in.q[1] = q16(2.15 + 0.0023 * k + (jump_k >= 0 && k >= jump_k ? 0.6283 : 0.0));
            for (unsigned j = 0; j < DR_N_JOINTS; j++)
                CHECK(dr_core_on_estimate(&g_core, &g_cfg, j, in.q[j], now) >= 0);
        }
        in.now_us = now;
        in.joints_fresh = DR_JOINTS_ALL;
        in.qd[0] = -DR_Q16_INT(1);
        in.qd[1] = DR_Q16_RATIO(575, 1000);
        dr_core_step(&g_out, &g_cfg, &g_core, &in);
    }
}

static void test_bunched_estimates(void)
{
    bunched_ticks(-1);
    CHECK_EQ(g_core.faults, 0);
    CHECK_EQ(g_core.safety.lie_jumps, 0u);
    CHECK(g_core.learn.phase != DR_PHASE_SAFE);
    bunched_ticks(120);
    CHECK_EQ(g_core.faults, DR_FAULT_FEEDBACK_IMPLAUSIBLE);
    CHECK_EQ(g_core.safety.lie_jumps, 1u);
    CHECK_EQ(g_core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(dr_core_on_estimate(NULL, &g_cfg, 0, 0, 0), DR_ECFG_NULL);
    /* a slower control rate: the drivers' estimates are that far apart at least */
    dr_core_cfg_t c;
    dr_core_cfg_default(&c);
    CHECK_EQ(c.safety.est_period_us, 1000u);
    dr_core_cfg_set_rate(&c, 125u);
    CHECK_EQ(c.safety.est_period_us, 8000u);
    CHECK_EQ(dr_core_cfg_check(&c), 0);
    CHECK_EQ(dr_core_on_estimate(&g_core, &g_cfg, DR_N_JOINTS, 0, 0), DR_ECFG_NULL);
}

static void test_modes(void)
{
    reset();
    tick();
    dr_core_set_mode(&g_core, DR_MODE_IDLE);
    tick();
    CHECK_EQ(g_core.learn.mode, DR_MODE_IDLE);
    CHECK_EQ(g_out.armed, 0);
    CHECK_EQ(fix(HAL_FIX_TARGET, 0, -DR_Q16_ONE), 0);
    dr_core_set_mode(&g_core, DR_MODE_EVALUATE);
    tick();
    CHECK_EQ(g_out.armed, 1);
    CHECK_EQ(fix(HAL_FIX_TARGET, DR_Q16_RATIO(1, 2), -DR_Q16_RATIO(8, 10)), 1);
    CHECK(run_until_phase(DR_PHASE_LOOK_HAND, 4000) > 0);
    CHECK_EQ(fix(HAL_FIX_HAND, DR_Q16_RATIO(1, 2), -DR_Q16_RATIO(8, 10)), 1);
    tick();
    CHECK_EQ(g_trials, 1);
    CHECK_EQ(g_cells, 0);
    CHECK_EQ(g_last_trial.updated, 0);
    CHECK_EQ(g_core.map.n_visited, 3);
    /* rejected fixations are counted in the status */
    hal_fixation_t bad = {g_now, g_seq, HAL_FIX_TARGET, 0, -DR_Q16_ONE, DR_Q16_ONE};
    CHECK_EQ(dr_core_on_fixation(&g_core, &g_cfg, &bad), DR_EFIX_ORDER);
    bad.seq = g_seq + 100;
    bad.pan = DR_Q16_INT(3);
    CHECK_EQ(dr_core_on_fixation(&g_core, &g_cfg, &bad), DR_EFIX_RANGE);
    hal_arm_status_t st;
    dr_core_status(&st, &g_core);
    CHECK_EQ(st.fix_rejected, 2u);
    CHECK_EQ(dr_core_on_fixation(&g_core, &g_cfg, 0), DR_ECFG_NULL);
}

/* the local-linear learner with spreading through dr_core_step: the map jobs run one step per
 * tick; the trial's C is the one-call read-out + noise (evaluate: the read-out exactly), the
 * map after the HAND fixation is the one-call dr_learn_rule_update's, records and counters as
 * usual */
static void test_local_linear(void)
{
    static dr_map_t ref_map;
    reset();
    g_cfg.map.readout = DR_READOUT_LOCAL_LINEAR;
    g_cfg.map.spread_gain = DR_Q16_RATIO(2, 10);
    g_cfg.map.lr_floor = DR_Q16_RATIO(1, 20);
    CHECK_EQ(dr_core_init(&g_core, &g_cfg), 0);
    for (int i = 0; i < 200; i++)
        tick();
    for (int trial = 0; trial < 2; trial++) {
        if (trial == 1) {
            dr_core_set_mode(&g_core, DR_MODE_EVALUATE);
            tick();
        }
        const dr_rad_q16_t tp = g_cfg.learn.reflex_pan[1] + DR_Q16_RATIO(4, 100) * trial;
        const dr_rad_q16_t tt = g_cfg.learn.reflex_tilt[1];
        dr_act_q16_t f[DR_N_PRIMS], n[DR_N_PRIMS];
        CHECK(dr_map_read(f, &g_core.map, &g_cfg.map, tp, tt) >= 0);
        dr_prng_t p = g_core.prng;
        dr_prng_noise(n, &p, trial == 0 ? g_cfg.learn.noise_amp : 0);
        CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
        int k = 0;
        while (g_core.learn.job_kind != DR_LEARN_JOB_NONE && k < 100) {
            tick();
            k++;
        }
        CHECK(k > 2 && k < 100);
        for (int m = 0; m < DR_N_PRIMS; m++)
            CHECK_EQ(g_core.learn.c_issued[m], dr_clamp32(f[m] + n[m], 0, DR_ACT_Q16_ONE));
        CHECK(run_until_phase(DR_PHASE_LOOK_HAND, 4000) > 0);
        dr_rad_q16_t hp = tp - DR_Q16_RATIO(1, 20), ht = tt + DR_Q16_RATIO(1, 50);
        ref_map = g_core.map;
        int cell = trial == 0 ? dr_learn_rule_update(&ref_map, &g_cfg.map, hp, ht,
                                              g_core.learn.c_issued)
                              : -1;
        CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
        int trials = g_trials;
        k = 0;
        while (g_trials == trials && k < 100) {
            tick();
            k++;
        }
        printf("core: local-linear trial %d: record %d ticks after the HAND fixation\n", trial,
               k);
        CHECK(trial == 0 ? k > 10 : k == 1);
        /* the same cells (the nearest-index sweep advanced meanwhile: compare its reads) */
        int same = g_core.map.n_visited == ref_map.n_visited;
        for (uint16_t i = 0; i < g_cfg.map.n_pan * g_cfg.map.n_tilt; i++) {
            const dr_map_cell_t *a = &g_core.map.cell[i], *b = &ref_map.cell[i];
            same &= memcmp(a->c, b->c, sizeof a->c) == 0 && a->visits == b->visits &&
                    a->gaze[0] == b->gaze[0] && a->gaze[1] == b->gaze[1] &&
                    dr_map_nearest(&g_core.map, &g_cfg.map, i) ==
                        dr_map_nearest(&ref_map, &g_cfg.map, i);
        }
        CHECK(same);
        CHECK_EQ(g_last_trial.updated, trial == 0);
        CHECK_EQ(g_cells, 1);
        if (trial == 0) {
            CHECK_EQ(g_last_cell.index, cell);
            CHECK_EQ(g_last_trial.cell, cell);
        }
        CHECK_EQ(g_core.cnt.map_updates, 1u);
        CHECK_EQ(g_core.learn.phase, DR_PHASE_RETURN);
        CHECK(run_until_phase(DR_PHASE_REST, 4000) > 0);
    }
    /* a fault mid-job: SAFE cancels the job, no update */
    dr_core_set_mode(&g_core, DR_MODE_TRAIN);
    tick();
    CHECK_EQ(fix(HAL_FIX_TARGET, g_cfg.learn.reflex_pan[0], g_cfg.learn.reflex_tilt[0]), 1);
    tick();
    g_app_faults = DR_FAULT_DRIVER_ERROR;
    tick();
    g_app_faults = 0;
    CHECK_EQ(g_core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(g_core.learn.job_kind, DR_LEARN_JOB_NONE);
}

/* same inputs -> same outputs, bit for bit (what the target tests compare across platforms) */
static void test_determinism(int local_linear)
{
    dr_core_cfg_default(&g_cfg);
    if (local_linear) { /* the map jobs too */
        g_cfg.map.readout = DR_READOUT_LOCAL_LINEAR;
        g_cfg.map.spread_gain = DR_Q16_RATIO(2, 10);
    }
    CHECK_EQ(dr_core_init(&g_core, &g_cfg), 0);
    CHECK_EQ(dr_core_init(&g_core2, &g_cfg), 0);
    uint32_t x = 99u, diff = 0;
    dr_core_out_t a, b;
    for (int i = 0; i < 5000; i++) {
        dr_core_in_t in;
        memset(&in, 0, sizeof in);
        x = x * 1664525u + 1013904223u;
        in.now_us = (dr_us_t)(1000 * (i + 1));
        in.joints_fresh = (x >> 28) ? 3u : 1u;
        in.q[0] = q16(-1.2 + 0.0002 * (i % 500));
        in.q[1] = q16(2.4 - 0.0002 * (i % 700));
        in.qd[0] = (int32_t)((x >> 8) & 0x3FFFu) - 0x2000;
        in.qd[1] = (i % 3000) > 1500 ? 0 : 1000;
        if (i % 700 == 10) {
            hal_fixation_t f = {in.now_us, (uint32_t)i, (uint8_t)((i / 700) % 2),
                                q16(0.3 + 0.1 * (i % 5)), q16(-0.8), DR_Q16_ONE};
            diff += dr_core_on_fixation(&g_core, &g_cfg, &f) !=
                    dr_core_on_fixation(&g_core2, &g_cfg, &f);
        }
        dr_core_step(&a, &g_cfg, &g_core, &in);
        dr_core_step(&b, &g_cfg, &g_core2, &in);
        diff += a.torque[0] != b.torque[0] || a.torque[1] != b.torque[1] || a.armed != b.armed ||
                a.gaze_request != b.gaze_request || a.trial_done != b.trial_done ||
                a.cell_updated != b.cell_updated;
    }
    CHECK_EQ(diff, 0u);
    CHECK(memcmp(&g_core.map, &g_core2.map, sizeof g_core.map) == 0);
}

/* arbitrary inputs (any int32 angle or speed, any flags, any fixation): never a torque
 * outside the limits, never undefined behaviour (the sanitizer build checks that) */
static void test_bad_inputs(void)
{
    dr_core_cfg_default(&g_cfg);
    CHECK_EQ(dr_core_init(&g_core, &g_cfg), 0);
    uint32_t x = 12345u;
    int within = 1, rc_ok = 1;
    for (int i = 0; i < 20000; i++) {
        dr_core_in_t in;
        x = x * 1664525u + 1013904223u;
        in.now_us = x;
        in.joints_fresh = (uint8_t)(x >> 24);
        x = x * 1664525u + 1013904223u;
        in.q[0] = (int32_t)x;
        in.q[1] = (i & 1) ? (int32_t)(x >> 3) : INT32_MIN;
        x = x * 1664525u + 1013904223u;
        in.qd[0] = (int32_t)x;
        in.qd[1] = (i & 2) ? INT32_MAX : (int32_t)(x << 5);
        in.app_faults = (uint16_t)((i % 1000) == 999 ? x : 0u);
        if (i % 7 == 0) {
            x = x * 1664525u + 1013904223u;
            hal_fixation_t f = {x, x ^ 0x5555u, (uint8_t)(x >> 29), (int32_t)(x * 7u),
                                (int32_t)(x * 13u), (int32_t)(x >> 1)};
            int rc = dr_core_on_fixation(&g_core, &g_cfg, &f);
            rc_ok &= rc == 0 || rc == 1 || rc == DR_EFIX_KIND || rc == DR_EFIX_ORDER ||
                     rc == DR_EFIX_STALE || rc == DR_EFIX_RANGE || rc == DR_EFIX_CONFIDENCE;
        }
        if (i % 500 == 0)
            dr_core_clear_faults(&g_core);
        dr_core_step(&g_out, &g_cfg, &g_core, &in);
        for (int j = 0; j < DR_N_JOINTS; j++)
            within &= g_out.torque[j] >= -g_cfg.safety.torque_max[j] &&
                      g_out.torque[j] <= g_cfg.safety.torque_max[j];
        within &= g_out.armed || (g_out.torque[0] == 0 && g_out.torque[1] == 0);
    }
    CHECK(within);
    CHECK(rc_ok);
    hal_arm_status_t st;
    dr_core_status(&st, &g_core);
    CHECK(st.fix_rejected > 0u);
    CHECK(g_core.cnt.joint_limit_trips + g_core.cnt.watchdog_trips > 0u);
}

static void test_cfg(void)
{
    dr_core_cfg_t c;
    dr_core_cfg_default(&c);
    CHECK_EQ(dr_core_cfg_check(&c), 0);
    CHECK_EQ(c.control_hz, 1000u);
    CHECK_EQ(c.learn.reach_ramp_steps, 300u);
    CHECK_EQ(c.safety.watchdog_us, 50000u);
    CHECK_EQ(c.learn.settle_timeout_us, 2500000u);
    CHECK_EQ(c.learn.hand_timeout_us, 1000000u);
    printf("core: sizeof(dr_core_t) = %u bytes, dr_core_cfg_t = %u bytes\n",
           (unsigned)sizeof(dr_core_t), (unsigned)sizeof(dr_core_cfg_t));
    /* the Cortex-M4 RAM budget of the core's state: <= 20 KB with the 32x32 maximum */
    CHECK(sizeof(dr_core_t) <= 20u * 1024u + 16u * (DR_MAP_MAX_CELLS - 1024u));
    dr_core_cfg_set_rate(&c, 50u); /* the paper's 50 Hz */
    CHECK_EQ(c.control_hz, 50u);
    CHECK_EQ(c.learn.reach_ramp_steps, 15u);
    CHECK_EQ(dr_core_cfg_check(&c), 0);
    c.control_hz = 5u;
    CHECK_EQ(dr_core_cfg_check(&c), DR_ECFG_RATE);
    dr_core_cfg_default(&c);
    c.map.n_pan = 0;
    CHECK_EQ(dr_core_cfg_check(&c), DR_ECFG_MAP_DIMS);
    CHECK_EQ(dr_core_init(&g_core, &c), DR_ECFG_MAP_DIMS);
    dr_core_cfg_default(&c);
    c.safety.watchdog_us = 0;
    CHECK_EQ(dr_core_init(&g_core, &c), DR_ECFG_SAFETY_WATCHDOG);
    dr_core_cfg_default(&c);
    c.field.kappa[0] = -1;
    CHECK_EQ(dr_core_cfg_check(&c), DR_ECFG_FIELD_KAPPA);
    CHECK_EQ(dr_core_cfg_check(0), DR_ECFG_NULL);
    dr_core_cfg_default(&c);
    CHECK_EQ(dr_core_init(0, &c), DR_ECFG_NULL);
}

int main(void)
{
    test_trial();
    test_sweep_pause();
    test_watchdog();
    test_faults();
    test_bunched_estimates();
    test_modes();
    test_local_linear();
    test_determinism(0);
    test_determinism(1);
    test_bad_inputs();
    test_cfg();
    return dr_test_end();
}
