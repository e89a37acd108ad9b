/* test_learn.c: firmware/learn.c, the learning loop of section 3.3 as a state machine, driven
 * tick by tick at 1 kHz with joint speeds given by the test: transitions, gaze requests,
 * settling and its timeout, the HAND timeout, evaluate and track modes, fixation rejections,
 * the ATNR start (section 3.1); the map jobs: with the local-linear learner the read-out and
 * spreading update over several ticks against the one-call functions (train, evaluate, track
 * with a new target mid-job); with an O(1) read-out C issued in the fixation's own step and a
 * spreading update over the next ticks. */
#include <stdio.h>
#include <string.h>

#include "firmware/core.h"
#include "firmware/learn.h"
#include "tests/testlib.h"

static dr_core_cfg_t g_cfg;
static dr_map_t g_map;
static dr_learn_t g_l;
static dr_ramp_t g_ramp;
static dr_prng_t g_prng;
static dr_us_t g_now;
static uint32_t g_seq;
static int g_gaze;        /* last gaze request seen (0 none) */
static dr_us_t g_gaze_t;  /* when */

static const dr_radps_q16_t k_still[DR_N_JOINTS] = {0, 0};

/* one 1 ms tick with joint speeds qd; records the gaze request the core would emit */
static void tick(const dr_radps_q16_t qd[DR_N_JOINTS])
{
    g_now += 1000u;
    dr_learn_service(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, g_now); /* as core.c */
    dr_learn_step(&g_l, &g_ramp, &g_cfg.learn, g_now, qd);
    if (g_l.gaze_request) {
        g_gaze = g_l.gaze_request;
        g_gaze_t = g_now;
        g_l.gaze_request = 0;
    }
}

static void ticks(int n, const dr_radps_q16_t qd[DR_N_JOINTS])
{
    for (int i = 0; i < n; i++)
        tick(qd);
}

/* run until phase (or max ticks); returns ticks taken or -1 */
static int run_until(uint8_t phase, int max, const dr_radps_q16_t qd[DR_N_JOINTS])
{
    for (int i = 1; i <= max; i++) {
        tick(qd);
        if (g_l.phase == phase)
            return i;
    }
    return -1;
}

static int fix(uint8_t kind, dr_rad_q16_t pan, dr_rad_q16_t tilt)
{
    hal_fixation_t f = {g_now, ++g_seq, kind, pan, tilt, DR_Q16_ONE};
    return dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &f);
}

static void reset(void)
{
    dr_core_cfg_default(&g_cfg);
    dr_learn_init(&g_l, &g_cfg.learn, &g_map, &g_cfg.map, &g_ramp);
    dr_prng_seed(&g_prng, 5u);
    g_now = 0;
    g_seq = 0;
    g_gaze = 0;
    tick(k_still);
}

static void test_start(void)
{
    reset();
    /* ATNR start: three reflex cells, everything else empty; TARGET requested at start-up */
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET);
    CHECK_EQ(g_l.phase, DR_PHASE_REST);
    CHECK_EQ(g_l.mode, DR_MODE_TRAIN);
    CHECK_EQ(g_map.n_visited, 3);
    int visited = 0, ok = 1;
    for (int k = 0; k < 32 * 32; k++)
        visited += g_map.cell[k].visits > 0;
    CHECK_EQ(visited, 3);
    for (int r = 0; r < 3; r++) {
        int idx = dr_map_index(&g_cfg.map, g_cfg.learn.reflex_pan[r], g_cfg.learn.reflex_tilt[r]);
        ok &= idx >= 0 && g_map.cell[idx].visits == 1;
        for (int m = 0; m < DR_N_PRIMS; m++)
            ok &= idx >= 0 && g_map.cell[idx].c[m] ==
                                  (uint16_t)dr_clamp32(g_cfg.learn.reflex_c[r][m], 0, 65535);
    }
    CHECK(ok);
    /* the ramp sits on the rest activation */
    CHECK(memcmp(g_ramp.c, g_cfg.learn.c_rest, sizeof g_ramp.c) == 0);
}

static void test_train_trial(void)
{
    reset();
    const dr_rad_q16_t tp = g_cfg.learn.reflex_pan[1], tt = g_cfg.learn.reflex_tilt[1];
    dr_act_q16_t f[DR_N_PRIMS];
    dr_map_read(f, &g_map, &g_cfg.map, tp, tt);
    CHECK_EQ(fix(HAL_FIX_HAND, tp, tt), 0); /* a HAND fixation at REST is ignored */
    CHECK_EQ(g_l.fix.ignored, 1u);
    dr_us_t t_cmd = g_now;
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    CHECK_EQ(g_l.phase, DR_PHASE_REACH);
    /* C = f^(q) + n (Eq. 15), |n| <= amp, within [0, 1] */
    int noisy = 0, bounded = 1;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        int32_t n = g_l.c_issued[m] - f[m];
        bounded &= (n >= -g_cfg.learn.noise_amp && n <= g_cfg.learn.noise_amp) ||
                   g_l.c_issued[m] == 0;
        noisy |= n != 0;
    }
    CHECK(bounded && noisy);
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 0); /* busy: ignored */
    /* the ramp reaches C after reach_ramp_steps ticks exactly */
    ticks((int)g_cfg.learn.reach_ramp_steps - 1, k_still);
    CHECK(!dr_ramp_done(&g_ramp));
    tick(k_still);
    CHECK(dr_ramp_done(&g_ramp));
    CHECK(memcmp(g_ramp.c, g_l.c_issued, sizeof g_ramp.c) == 0);
    /* still arm: settled settle_time after the ramp ended -> LOOK_HAND, HAND requested */
    g_gaze = 0;
    int n = run_until(DR_PHASE_LOOK_HAND, 3000, k_still);
    CHECK_EQ(n, 150);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_HAND);
    CHECK_EQ(g_l.settled, 1);
    CHECK_EQ(g_l.duration_us, g_now - t_cmd);
    /* the HAND fixation updates the cell of that head posture with the C issued (Eq. 16) */
    dr_rad_q16_t hp = tp + DR_Q16_RATIO(1, 5), ht = tt - DR_Q16_RATIO(1, 20);
    int hidx = dr_map_index(&g_cfg.map, hp, ht);
    CHECK(hidx >= 0 && g_map.cell[hidx].visits == 0);
    CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
    CHECK_EQ(g_map.cell[hidx].visits, 1);
    for (int m = 0; m < DR_N_PRIMS; m++)
        CHECK_EQ(g_map.cell[hidx].c[m], dr_clamp32(g_l.c_issued[m], 0, 65535));
    CHECK_EQ(g_map.n_visited, 4);
    CHECK(g_l.trial_pending && g_l.cell_pending);
    CHECK_EQ(g_l.trial.trial, 1u);
    CHECK_EQ(g_l.trial.updated, 1);
    CHECK_EQ(g_l.trial.settled, 1);
    CHECK_EQ(g_l.trial.cell, hidx);
    CHECK_EQ(g_l.trial.cell_visits, 1);
    CHECK_EQ(g_l.trial.target_pan, tp);
    CHECK_EQ(g_l.trial.hand_tilt, ht);
    CHECK_EQ(g_l.cell.index, hidx);
    CHECK_EQ(g_l.train_trials, 1u);
    /* return to rest: ramp to c_rest, settle, then REST with a TARGET request */
    CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
    g_gaze = 0;
    n = run_until(DR_PHASE_REST, 3000, k_still);
    CHECK_EQ(n, (int)g_cfg.learn.return_ramp_steps + 150);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET);
    CHECK(memcmp(g_ramp.c, g_cfg.learn.c_rest, sizeof g_ramp.c) == 0);
    CHECK_EQ(g_l.fix.accepted, 2u);
}

static void test_timeouts(void)
{
    reset();
    const dr_radps_q16_t moving[DR_N_JOINTS] = {0, g_cfg.learn.settle_speed}; /* never under */
    const dr_radps_q16_t slow[DR_N_JOINTS] = {-g_cfg.learn.settle_speed + 1,
                                              g_cfg.learn.settle_speed - 1};
    CHECK_EQ(fix(HAL_FIX_TARGET, g_cfg.learn.reflex_pan[0], g_cfg.learn.reflex_tilt[0]), 1);
    /* the arm keeps moving: LOOK_HAND after settle_timeout, settled = 0 */
    int n = run_until(DR_PHASE_LOOK_HAND, 5000, moving);
    CHECK_EQ(n, (int)(g_cfg.learn.settle_timeout_us / 1000u));
    CHECK_EQ(g_l.settled, 0);
    /* no HAND fixation: after hand_timeout a trial without update, then RETURN */
    n = run_until(DR_PHASE_RETURN, 5000, slow);
    CHECK_EQ(n, (int)(g_cfg.learn.hand_timeout_us / 1000u));
    CHECK(g_l.trial_pending);
    CHECK_EQ(g_l.trial.updated, 0);
    CHECK_EQ(g_l.trial.cell, 0xFFFF);
    CHECK_EQ(g_l.trial.hand_pan, 0);
    CHECK_EQ(g_map.n_visited, 3);
    /* speeds just under the threshold count as still */
    n = run_until(DR_PHASE_REST, 5000, slow);
    CHECK_EQ(n, (int)g_cfg.learn.return_ramp_steps + 150);
    /* calm interrupted: the settle clock restarts */
    CHECK_EQ(fix(HAL_FIX_TARGET, g_cfg.learn.reflex_pan[0], g_cfg.learn.reflex_tilt[0]), 1);
    ticks((int)g_cfg.learn.reach_ramp_steps + 100, k_still);
    tick(moving);
    n = run_until(DR_PHASE_LOOK_HAND, 5000, k_still);
    CHECK_EQ(n, 151); /* first calm tick + 150 ms */
    /* a return that never settles gives up after return_timeout */
    CHECK_EQ(fix(HAL_FIX_HAND, 0, -DR_Q16_ONE), 1);
    n = run_until(DR_PHASE_REST, 5000, moving);
    CHECK_EQ(n, (int)(g_cfg.learn.return_timeout_us / 1000u));
}

static void test_evaluate(void)
{
    reset();
    dr_learn_set_mode(&g_l, DR_MODE_EVALUATE);
    tick(k_still);
    CHECK_EQ(g_l.mode, DR_MODE_EVALUATE);
    const dr_rad_q16_t tp = DR_Q16_RATIO(1, 2), tt = -DR_Q16_RATIO(7, 10);
    dr_act_q16_t f[DR_N_PRIMS];
    dr_map_read(f, &g_map, &g_cfg.map, tp, tt);
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    CHECK(memcmp(f, g_l.c_issued, sizeof f) == 0); /* noise off */
    g_gaze = 0;
    CHECK(run_until(DR_PHASE_LOOK_HAND, 3000, k_still) > 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_HAND); /* evaluate asks for the hand too */
    CHECK_EQ(fix(HAL_FIX_HAND, tp, tt), 1);
    CHECK_EQ(g_map.n_visited, 3); /* map frozen */
    CHECK(g_l.trial_pending && !g_l.cell_pending);
    CHECK_EQ(g_l.trial.updated, 0);
    CHECK_EQ(g_l.trial.mode, DR_MODE_EVALUATE);
    CHECK_EQ(g_l.trial.hand_pan, tp);
    CHECK_EQ(g_l.train_trials, 0u);
}

static void test_track(void)
{
    reset();
    dr_learn_set_mode(&g_l, DR_MODE_TRACK);
    /* applied at REST, even before the next tick */
    const dr_rad_q16_t p0 = g_cfg.learn.reflex_pan[0], t0 = g_cfg.learn.reflex_tilt[0];
    const dr_rad_q16_t p2 = g_cfg.learn.reflex_pan[2], t2 = g_cfg.learn.reflex_tilt[2];
    CHECK_EQ(fix(HAL_FIX_TARGET, p0, t0), 1);
    CHECK_EQ(g_l.mode, DR_MODE_TRACK);
    dr_act_q16_t f0[DR_N_PRIMS], f2[DR_N_PRIMS];
    dr_map_read(f0, &g_map, &g_cfg.map, p0, t0);
    dr_map_read(f2, &g_map, &g_cfg.map, p2, t2);
    CHECK(memcmp(f0, g_l.c_issued, sizeof f0) == 0);
    ticks(100, k_still);
    dr_act_q16_t mid[DR_N_PRIMS];
    memcpy(mid, g_ramp.c, sizeof mid);
    /* a new target mid-ramp re-issues C at once, ramping from the current C */
    CHECK_EQ(fix(HAL_FIX_TARGET, p2, t2), 1);
    CHECK(memcmp(f2, g_l.c_issued, sizeof f2) == 0);
    CHECK(memcmp(mid, g_ramp.c_init, sizeof mid) == 0);
    CHECK_EQ(g_ramp.step, 0u);
    /* settled: no HAND request, no trial, phase stays REACH */
    g_gaze = 0;
    ticks(3000, k_still);
    CHECK_EQ(g_gaze, 0);
    CHECK_EQ(g_l.phase, DR_PHASE_REACH);
    CHECK(!g_l.trial_pending);
    CHECK_EQ(fix(HAL_FIX_HAND, p2, t2), 0);
    CHECK_EQ(g_map.n_visited, 3);
    /* leaving track: back to rest first, then the new mode at REST */
    dr_learn_set_mode(&g_l, DR_MODE_TRAIN);
    CHECK_EQ(fix(HAL_FIX_TARGET, p0, t0), 0); /* no re-issue once a change is pending */
    tick(k_still);
    CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
    CHECK(run_until(DR_PHASE_REST, 3000, k_still) > 0);
    CHECK_EQ(g_l.mode, DR_MODE_TRAIN);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_TARGET);
    /* idle: fixations ignored, no TARGET request */
    dr_learn_set_mode(&g_l, DR_MODE_IDLE);
    dr_learn_set_mode(&g_l, 9); /* unknown: ignored */
    tick(k_still);
    CHECK_EQ(g_l.mode, DR_MODE_IDLE);
    CHECK_EQ(fix(HAL_FIX_TARGET, p0, t0), 0);
    CHECK_EQ(g_l.phase, DR_PHASE_REST);
}

/* set up the local-linear learner with spreading (train) and a few cells near the targets */
static void reset_ll(void)
{
    reset();
    g_cfg.map.readout = DR_READOUT_LOCAL_LINEAR;
    g_cfg.map.spread_gain = DR_Q16_RATIO(2, 10);
    g_cfg.map.lr_floor = DR_Q16_RATIO(1, 20);
    for (int k = 0; k < 12; k++) {
        dr_act_q16_t c[DR_N_PRIMS] = {DR_Q16_RATIO(3, 10) + 900 * k, DR_Q16_RATIO(2, 10),
                                      DR_Q16_RATIO(25, 100) - 700 * k, DR_Q16_RATIO(1, 10)};
        (void)dr_learn_rule_update(&g_map, &g_cfg.map, DR_Q16_RATIO(30 + 7 * k, 100),
                            -DR_Q16_RATIO(80 + (k % 4) * 3, 100), c);
    }
}

/* ticks until the map job is done (-1 after max) */
static int run_job(int max)
{
    for (int i = 1; i <= max; i++) {
        tick(k_still);
        if (g_l.job_kind == DR_LEARN_JOB_NONE)
            return i;
    }
    return -1;
}

/* local-linear learner: the TARGET's read-out and the HAND's spreading update run as map jobs
 * over several ticks; C issued = one-call read-out + noise, map = one-call dr_learn_rule_update */
static void test_ll_train(void)
{
    static dr_map_t ref_map;
    reset_ll();
    const dr_rad_q16_t tp = DR_Q16_RATIO(55, 100), tt = -DR_Q16_RATIO(82, 100);
    dr_act_q16_t f[DR_N_PRIMS], n[DR_N_PRIMS], c0[DR_N_PRIMS];
    CHECK(dr_map_read(f, &g_map, &g_cfg.map, tp, tt) >= 0); /* the one-call reference */
    dr_prng_t p = g_prng;
    dr_prng_noise(n, &p, g_cfg.learn.noise_amp);
    memcpy(c0, g_ramp.c, sizeof c0);
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    CHECK_EQ(g_l.phase, DR_PHASE_REACH);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_ISSUE);
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 0); /* train: one target per reach */
    int nt = run_job(100);
    printf("learn: local-linear C issued after %d ticks\n", nt);
    CHECK(nt > 2 && nt <= 25);
    CHECK(memcmp(c0, g_ramp.c_init, sizeof c0) == 0); /* the arm held its C meanwhile */
    for (int m = 0; m < DR_N_PRIMS; m++)
        CHECK_EQ(g_l.c_issued[m], dr_clamp32(f[m] + n[m], 0, DR_ACT_Q16_ONE));
    CHECK_EQ(g_l.t_phase_us, g_now); /* the reach (and its timeout) counts from the issue */
    CHECK(memcmp(g_ramp.c_final, g_l.c_issued, sizeof f) == 0);
    CHECK_EQ(g_ramp.step, 1u);
    /* settles as usual */
    g_gaze = 0;
    CHECK(run_until(DR_PHASE_LOOK_HAND, 3000, k_still) > 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_HAND);
    const dr_rad_q16_t hp = tp + DR_Q16_RATIO(3, 100), ht = tt - DR_Q16_RATIO(2, 100);
    ref_map = g_map;
    int ref_cell = dr_learn_rule_update(&ref_map, &g_cfg.map, hp, ht, g_l.c_issued);
    CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_UPDATE);
    CHECK(!g_l.trial_pending);
    CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 0); /* a second HAND fixation during the update */
    tick(k_still);
    CHECK_EQ(g_l.phase, DR_PHASE_LOOK_HAND);
    int nu = run_job(200);
    printf("learn: spreading update done after %d ticks\n", nu + 1);
    CHECK(nu > 10 && nu <= 60);
    CHECK(memcmp(&g_map, &ref_map, sizeof g_map) == 0);
    CHECK(g_l.trial_pending && g_l.cell_pending);
    CHECK_EQ(g_l.trial.cell, ref_cell);
    CHECK_EQ(g_l.trial.updated, 1);
    CHECK_EQ(g_l.trial.hand_pan, hp);
    CHECK_EQ(g_l.cell.index, ref_cell);
    CHECK_EQ(g_l.train_trials, 1u);
    CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
    /* SAFE mid-job cancels it */
    CHECK(run_until(DR_PHASE_REST, 3000, k_still) > 0);
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    tick(k_still);
    dr_learn_enter_safe(&g_l, &g_ramp);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_NONE);
}

/* evaluate: the job's C is the one-call read-out exactly (no noise); HAND: no update job */
static void test_ll_evaluate(void)
{
    reset_ll();
    dr_learn_set_mode(&g_l, DR_MODE_EVALUATE);
    tick(k_still);
    const dr_rad_q16_t tp = DR_Q16_RATIO(48, 100), tt = -DR_Q16_RATIO(84, 100);
    dr_act_q16_t f[DR_N_PRIMS];
    CHECK(dr_map_read(f, &g_map, &g_cfg.map, tp, tt) >= 0);
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    CHECK(run_job(100) > 2);
    CHECK(memcmp(f, g_l.c_issued, sizeof f) == 0);
    CHECK(run_until(DR_PHASE_LOOK_HAND, 3000, k_still) > 0);
    uint16_t visited = g_map.n_visited;
    CHECK_EQ(fix(HAL_FIX_HAND, tp, tt), 1);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_NONE);
    CHECK(g_l.trial_pending && !g_l.cell_pending);
    CHECK_EQ(g_l.trial.updated, 0);
    CHECK_EQ(g_map.n_visited, visited);
    CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
}

/* track: a new TARGET mid-job restarts the job; the C issued is the new target's */
static void test_ll_track(void)
{
    reset_ll();
    dr_learn_set_mode(&g_l, DR_MODE_TRACK);
    const dr_rad_q16_t p0 = DR_Q16_RATIO(40, 100), t0 = -DR_Q16_RATIO(81, 100);
    const dr_rad_q16_t p1 = DR_Q16_RATIO(70, 100), t1 = -DR_Q16_RATIO(85, 100);
    dr_act_q16_t f0[DR_N_PRIMS], f1[DR_N_PRIMS];
    CHECK(dr_map_read(f0, &g_map, &g_cfg.map, p0, t0) >= 0);
    CHECK(dr_map_read(f1, &g_map, &g_cfg.map, p1, t1) >= 0);
    CHECK(memcmp(f0, f1, sizeof f0) != 0);
    CHECK_EQ(fix(HAL_FIX_TARGET, p0, t0), 1);
    ticks(4, k_still);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_ISSUE);
    CHECK(g_l.job.read.stage == DR_MAP_JOB_SUM && g_l.job.read.pos > 0);
    CHECK_EQ(fix(HAL_FIX_TARGET, p1, t1), 1); /* restarts the job at p1 */
    CHECK(g_l.job.read.stage == DR_MAP_JOB_SUM && g_l.job.read.pos == 0);
    CHECK(run_job(100) > 2);
    CHECK(memcmp(f1, g_l.c_issued, sizeof f1) == 0);
    /* a new target after the issue: a new job, ramping from the current C when done */
    ticks(50, k_still);
    CHECK_EQ(fix(HAL_FIX_TARGET, p0, t0), 1);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_ISSUE);
    CHECK(run_job(100) > 2);
    CHECK(memcmp(f0, g_l.c_issued, sizeof f0) == 0);
    CHECK_EQ(g_ramp.step, 1u);
    /* no HAND request, no update in track mode; leaving track mid-job cancels the job */
    ticks(3000, k_still);
    CHECK_EQ(g_l.phase, DR_PHASE_REACH);
    CHECK(!g_l.trial_pending);
    CHECK_EQ(fix(HAL_FIX_TARGET, p1, t1), 1);
    tick(k_still);
    dr_learn_set_mode(&g_l, DR_MODE_TRAIN);
    tick(k_still);
    CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_NONE);
    CHECK(memcmp(g_ramp.c_final, g_cfg.learn.c_rest, sizeof f0) == 0);
}

/* The jobs with an O(1) read-out: the TARGET's read-out finishes in the fixation's own step (C
 * issued at once, no job left); with residual spreading the HAND's update is a job over the
 * next ticks (LOOK_HAND until it is done), the map then equal to the one-call update's. */
static void test_o1_jobs(void)
{
    static dr_map_t ref_map;
    for (uint8_t ro = DR_READOUT_NEAREST; ro <= DR_READOUT_BILINEAR; ro++) {
        reset();
        g_cfg.map.readout = ro;
        g_cfg.map.spread_gain = DR_Q16_RATIO(2, 10);
        const dr_rad_q16_t tp = g_cfg.learn.reflex_pan[1], tt = g_cfg.learn.reflex_tilt[1];
        dr_act_q16_t f[DR_N_PRIMS], n[DR_N_PRIMS];
        CHECK(dr_map_read(f, &g_map, &g_cfg.map, tp, tt) >= 0);
        dr_prng_t p = g_prng;
        dr_prng_noise(n, &p, g_cfg.learn.noise_amp);
        CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
        CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_NONE); /* one step: done in the fixation */
        CHECK_EQ(g_l.job.read.stage, DR_MAP_JOB_DONE);
        for (int m = 0; m < DR_N_PRIMS; m++)
            CHECK_EQ(g_l.c_issued[m], dr_clamp32(f[m] + n[m], 0, DR_ACT_Q16_ONE));
        CHECK(memcmp(g_ramp.c_final, g_l.c_issued, sizeof f) == 0);
        CHECK(run_until(DR_PHASE_LOOK_HAND, 3000, k_still) > 0);
        const dr_rad_q16_t hp = tp + DR_Q16_RATIO(3, 100), ht = tt - DR_Q16_RATIO(2, 100);
        ref_map = g_map;
        int ref_cell = dr_learn_rule_update(&ref_map, &g_cfg.map, hp, ht, g_l.c_issued);
        CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
        CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_UPDATE); /* spreading: steps over the next ticks */
        CHECK(!g_l.trial_pending);
        int nu = run_job(100);
        printf("learn: read-out %u, spreading update done after %d ticks\n", (unsigned)ro, nu);
        CHECK(nu > 5 && nu <= 40);
        CHECK(memcmp(&g_map, &ref_map, sizeof g_map) == 0);
        CHECK(g_l.trial_pending && g_l.cell_pending);
        CHECK_EQ(g_l.trial.cell, ref_cell);
        CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
    }
    /* without spreading the HAND's update is done in the fixation's step */
    reset();
    const dr_rad_q16_t tp = g_cfg.learn.reflex_pan[0], tt = g_cfg.learn.reflex_tilt[0];
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    CHECK(run_until(DR_PHASE_LOOK_HAND, 3000, k_still) > 0);
    CHECK_EQ(fix(HAL_FIX_HAND, tp, tt), 1);
    CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_NONE);
    CHECK_EQ(g_l.job.update.stage, DR_LEARN_RULE_DONE);
    CHECK(g_l.trial_pending && g_l.trial.updated);
}

static void test_rejections(void)
{
    reset();
    hal_fixation_t f = {5000u, 10u, HAL_FIX_HAND, 0, -DR_Q16_ONE, DR_Q16_ONE};
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &f), 0);
    hal_fixation_t b = f;
    b.kind = 7;
    b.seq = 11;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_KIND);
    b = f; /* same seq */
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_ORDER);
    b.seq = 9;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_ORDER);
    b.seq = 11;
    b.t_us = 4999u;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_STALE);
    b.t_us = 6000u;
    b.pan = g_cfg.map.pan_max + 1;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_RANGE);
    b.pan = 0;
    b.tilt = INT32_MIN;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_RANGE);
    b.tilt = -DR_Q16_ONE;
    b.confidence = DR_Q16_ONE + 1;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_CONFIDENCE);
    b.confidence = -1;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_CONFIDENCE);
    CHECK_EQ(g_l.fix.rej_kind, 1u);
    CHECK_EQ(g_l.fix.rej_order, 2u);
    CHECK_EQ(g_l.fix.rej_stale, 1u);
    CHECK_EQ(g_l.fix.rej_range, 2u);
    CHECK_EQ(g_l.fix.rej_confidence, 2u);
    CHECK_EQ(g_l.phase, DR_PHASE_REST);
    /* seq is compared across its wrap at 2^32 */
    b.confidence = DR_Q16_HALF;
    b.kind = HAL_FIX_TARGET;
    b.seq = 0x7FFFFFFFu;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), 1);
    b.kind = HAL_FIX_HAND;
    b.seq = 0xFFFFFFF0u;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), 0);
    b.seq = 5u;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), 0);
    b.seq = 3u;
    CHECK_EQ(dr_learn_on_fixation(&g_l, &g_ramp, &g_map, &g_prng, &g_cfg.learn, &g_cfg.map, &b), DR_EFIX_ORDER);
    CHECK_EQ(g_l.fix.ignored, 3u);
}

static void test_cfg(void)
{
    dr_core_cfg_t c;
    dr_core_cfg_default(&c);
    CHECK_EQ(dr_learn_cfg_check(&c.learn, &c.map), 0);
    dr_learn_cfg_t b = c.learn;
    b.mode = 4;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_MODE);
    b = c.learn;
    b.noise_amp = -1;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_NOISE);
    b = c.learn;
    b.reach_ramp_steps = 0;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_RAMP);
    b = c.learn;
    b.settle_time_us = b.settle_timeout_us;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_TIMING);
    b = c.learn;
    b.c_rest[2] = DR_Q16_ONE + 1;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_ACT);
    b = c.learn;
    b.reflex_c[1][0] = b.reflex_c[1][1] = b.reflex_c[1][2] = b.reflex_c[1][3] = 0;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_ACT);
    b = c.learn;
    b.reflex_pan[0] = c.map.pan_max + 1;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_REFLEX);
    b = c.learn;
    b.n_reflex = DR_MAX_REFLEX + 1;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_REFLEX);
    b = c.learn;
    b.min_confidence = DR_Q16_ONE + 1;
    CHECK_EQ(dr_learn_cfg_check(&b, &c.map), DR_ECFG_LEARN_CONFIDENCE);
    /* default rest and reflex activations put the equilibrium where learn.h says (1e-3 rad) */
    dr_rad_q16_t q[DR_N_JOINTS];
    CHECK_EQ(dr_field_equilibrium(q, &c.field, c.learn.c_rest), 0);
    CHECK_NEAR(q[0] / 65536.0, -1.231, 1e-3);
    CHECK_NEAR(q[1] / 65536.0, 2.462, 1e-3);
    CHECK_EQ(dr_field_equilibrium(q, &c.field, c.learn.reflex_c[2]), 0);
    CHECK_NEAR(q[0] / 65536.0, 0.154, 1e-3);
    CHECK_NEAR(q[1] / 65536.0, 1.744, 1e-3);
}

/* The detector's residual (dr_learn_adapt_residual) is the distance of Eq. 12's postures: 0
 * for the same C, for C with another stiffness (2 C) and for C moved along the paper's null
 * direction (1, 1, -1, -1); for another posture it is sum_j |q*_j - q*'_j| of
 * dr_field_equilibrium. */
static void test_adapt_residual(void)
{
    dr_field_cfg_t f;
    dr_field_cfg_default(&f);
    dr_learn_adapt_cfg_t a;
    dr_learn_adapt_cfg_on(&a, &f);
    const int32_t c[DR_N_PRIMS] = {DR_Q16_RATIO(3, 10), DR_Q16_RATIO(2, 10),
                                   DR_Q16_RATIO(25, 100), DR_Q16_RATIO(25, 100)};
    int32_t twice[DR_N_PRIMS], nul[DR_N_PRIMS], other[DR_N_PRIMS];
    const int32_t dn[DR_N_PRIMS] = {1, 1, -1, -1};
    for (int m = 0; m < DR_N_PRIMS; m++) {
        twice[m] = 2 * c[m];
        nul[m] = c[m] + dn[m] * DR_Q16_RATIO(1, 10);
        other[m] = c[m] + (m == 0 ? DR_Q16_RATIO(2, 10) : 0);
    }
    CHECK_EQ(dr_learn_adapt_residual(&a, c, c), 0);
    CHECK(dr_learn_adapt_residual(&a, c, twice) <= 2);
    CHECK(dr_learn_adapt_residual(&a, c, nul) <= 2);
    dr_rad_q16_t q1[DR_N_JOINTS], q2[DR_N_JOINTS];
    CHECK_EQ(dr_field_equilibrium(q1, &f, c), 0);
    CHECK_EQ(dr_field_equilibrium(q2, &f, other), 0);
    int32_t want = 0;
    for (int j = 0; j < DR_N_JOINTS; j++)
        want += dr_abs32(q1[j] - q2[j]);
    CHECK(want > DR_Q16_RATIO(1, 10));
    CHECK(dr_abs32(dr_learn_adapt_residual(&a, c, other) - want) <= 4);
    const int32_t zero[DR_N_PRIMS] = {0, 0, 0, 0};
    CHECK_EQ(dr_learn_adapt_residual(&a, c, zero), 0); /* no equilibrium: nothing counted */
}

/* The residual as firmware/learn.c computed it in one piece before it was split into halves
 * (23225c6): the reference the halves must equal bit for bit. */
static int32_t ref_adapt_eq(const int32_t w[DR_N_PRIMS], const int32_t wq[DR_N_PRIMS],
                            const int32_t c[DR_N_PRIMS], int *ok)
{
    int64_t num = 0, den = 0;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        int32_t cm = c[m] > 0 ? c[m] : 0;
        num += (int64_t)wq[m] * cm;
        den += (int64_t)w[m] * cm;
    }
    *ok = den > 0;
    if (den >= ((int64_t)1 << 32)) {
        num /= 65536;
        den /= 65536;
    }
    return den > 0 ? dr_sat32(num * 65536 / den) : 0;
}

static int32_t ref_adapt_residual(const dr_learn_adapt_cfg_t *a, const int32_t c[DR_N_PRIMS],
                                  const int32_t f[DR_N_PRIMS])
{
    int64_t e = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        int okc, okf;
        int32_t qc = ref_adapt_eq(a->eq_w[j], a->eq_wq[j], c, &okc);
        int32_t qf = ref_adapt_eq(a->eq_w[j], a->eq_wq[j], f, &okf);
        if (okc && okf) {
            int64_t d = (int64_t)qc - qf;
            e += d >= 0 ? d : -d;
        }
    }
    return dr_sat32(e);
}

/* The residual's halves (dr_learn_adapt_posture, dr_learn_adapt_residual_of): their sum is
 * dr_learn_adapt_residual and the one-piece reference above bit for bit, over 4,000 pseudo-random
 * pairs of activations in [-0.25, 1.25] (negatives, zeros, the > 2^32 denominators that are
 * scaled first and the smaller ones), with the default field's weights and with stiffnesses
 * 1/64 and 64 x theirs; the posture is Eq. 12's (dr_field_equilibrium, 1e-3 rad) and a joint
 * without activation has no bit. */
static void test_adapt_posture(void)
{
    dr_field_cfg_t fc;
    dr_field_cfg_default(&fc);
    dr_learn_adapt_cfg_t a0, a;
    dr_learn_adapt_cfg_on(&a0, &fc);
    uint32_t x = 12345u;
    int bad = 0, n_ok = 0;
    for (int scale = 0; scale < 3; scale++) {
        a = a0;
        for (int j = 0; j < DR_N_JOINTS; j++)
            for (int m = 0; m < DR_N_PRIMS; m++) {
                if (scale == 1) {
                    a.eq_w[j][m] /= 64;
                    a.eq_wq[j][m] /= 64;
                } else if (scale == 2) {
                    a.eq_w[j][m] = dr_sat32((int64_t)a.eq_w[j][m] * 64);
                    a.eq_wq[j][m] = dr_sat32((int64_t)a.eq_wq[j][m] * 64);
                }
            }
        for (int k = 0; k < 4000; k++) {
            int32_t c[DR_N_PRIMS], f[DR_N_PRIMS];
            for (int m = 0; m < DR_N_PRIMS; m++) {
                x = x * 1664525u + 1013904223u;
                c[m] = (int32_t)(x >> 15) % (3 * DR_Q16_ONE / 2) - DR_Q16_ONE / 4;
                x = x * 1664525u + 1013904223u;
                f[m] = (int32_t)(x >> 15) % (3 * DR_Q16_ONE / 2) - DR_Q16_ONE / 4;
                if (k % 17 == 0)
                    f[m] = 0; /* no activation at all */
                if (k % 13 == 0 && m < 2)
                    c[m] = 0;
            }
            dr_rad_q16_t qc[DR_N_JOINTS], qf[DR_N_JOINTS];
            unsigned okc = dr_learn_adapt_posture(&a, c, qc);
            unsigned okf = dr_learn_adapt_posture(&a, f, qf);
            int32_t e = dr_learn_adapt_residual_of(qc, okc, qf, okf);
            int32_t ref = ref_adapt_residual(&a, c, f);
            bad += e != ref || dr_learn_adapt_residual(&a, c, f) != ref;
            n_ok += okc == 3u && okf == 3u;
            for (int j = 0; j < DR_N_JOINTS; j++) {
                int okj;
                bad += qc[j] != ref_adapt_eq(a.eq_w[j], a.eq_wq[j], c, &okj);
                bad += ((okc >> j) & 1u) != (unsigned)okj;
            }
        }
    }
    CHECK_EQ(bad, 0);
    CHECK(n_ok > 6000); /* most pairs have both postures */
    const int32_t c[DR_N_PRIMS] = {DR_Q16_RATIO(3, 10), DR_Q16_RATIO(2, 10),
                                   DR_Q16_RATIO(25, 100), DR_Q16_RATIO(25, 100)};
    dr_rad_q16_t q[DR_N_JOINTS], qe[DR_N_JOINTS];
    CHECK_EQ(dr_learn_adapt_posture(&a0, c, q), 3u);
    CHECK_EQ(dr_field_equilibrium(qe, &fc, c), 0);
    for (int j = 0; j < DR_N_JOINTS; j++)
        CHECK_NEAR(q[j] / 65536.0, qe[j] / 65536.0, 1e-3);
    const int32_t zero[DR_N_PRIMS] = {0, 0, 0, 0};
    CHECK_EQ(dr_learn_adapt_posture(&a0, zero, q), 0u);
    CHECK_EQ(q[0], 0);
    CHECK_EQ(q[1], 0);
}

/* The body-change detector (dr_learn_adapt_feed): off it does nothing; on, a stationary
 * residual (alternating 0.5 b .. 1.5 b about a mean b) never fires it, nor does one outlier of
 * 50 b (clipped); a 50 % rise of the mean fires it within a few updates (s = 1), and with the
 * rise gone the boost decays to 0; nothing fires during the warmup; the configuration check. */
static void test_adapt(void)
{
    dr_field_cfg_t fc;
    dr_field_cfg_default(&fc);
    dr_learn_adapt_cfg_t a;
    dr_learn_adapt_t st;
    memset(&st, 0, sizeof st);
    dr_learn_adapt_cfg_on(&a, &fc);
    a.ratio = 0;
    dr_learn_adapt_feed(&st, &a, DR_Q16_ONE);
    CHECK_EQ(st.n, 0u);
    CHECK_EQ(st.boost, 0);

    dr_learn_adapt_cfg_on(&a, &fc);
    a.warmup = 100u;
    memset(&st, 0, sizeof st);
    const int32_t b = DR_Q16_RATIO(1, 10);
    for (int k = 0; k < 400; k++) /* stationary: b/2, 3b/2, b/2, ... (mean b) */
        dr_learn_adapt_feed(&st, &a, k % 2 ? b / 2 : 3 * b / 2);
    CHECK_EQ(st.fired, 0u);
    CHECK_EQ(st.boost, 0);
    CHECK(st.slow > b * 9 / 10 && st.slow < b * 11 / 10);
    dr_learn_adapt_feed(&st, &a, 50 * b); /* one outlier: clipped to 2.5 b */
    for (int k = 0; k < 100; k++)
        dr_learn_adapt_feed(&st, &a, k % 2 ? b / 2 : 3 * b / 2);
    CHECK_EQ(st.fired, 0u);
    int first = -1;
    for (int k = 0; k < 40 && first < 0; k++) { /* the mean rises by 50 % */
        dr_learn_adapt_feed(&st, &a, k % 2 ? 3 * b / 4 : 9 * b / 4);
        if (st.fired)
            first = k;
    }
    CHECK(first >= 0 && first < 30);
    CHECK_EQ(st.boost, DR_Q16_ONE);
    for (int k = 0; k < 400; k++) /* back to the old level: the boost decays away */
        dr_learn_adapt_feed(&st, &a, k % 2 ? b / 2 : 3 * b / 2);
    CHECK_EQ(st.boost, 0);

    memset(&st, 0, sizeof st); /* the warmup: a step at update 50 of 100 does not fire */
    for (int k = 0; k < 100; k++)
        dr_learn_adapt_feed(&st, &a, k < 50 ? b : 4 * b);
    CHECK_EQ(st.fired, 0u);
    CHECK_EQ(st.boost, 0);

    /* the configuration: off by default, the fields checked when on */
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    CHECK_EQ(cfg.learn.adapt.ratio, 0);
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), 0);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), 0);
    cfg.learn.adapt.ratio = DR_Q16_ONE; /* must exceed 1 */
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), DR_ECFG_LEARN_ADAPT);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    cfg.learn.adapt.boost_lr = DR_Q16_ONE + 1;
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), DR_ECFG_LEARN_ADAPT);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    cfg.learn.adapt.decay_shift = 0;
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), DR_ECFG_LEARN_ADAPT);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    cfg.learn.adapt.clip = DR_Q16_ONE; /* below the reference */
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), DR_ECFG_LEARN_ADAPT);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    cfg.learn.adapt.boost_radius = DR_MAP_SPREAD_MAX_RADIUS + 1;
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), DR_ECFG_LEARN_ADAPT);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    cfg.learn.adapt.boost_sigma = 0;
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), DR_ECFG_LEARN_ADAPT);
}

/* One training movement to the HAND request: from REACH (its read-out job run), settle. */
static void sub_settle(void)
{
    g_gaze = 0;
    CHECK(run_until(DR_PHASE_LOOK_HAND, 5000, k_still) > 0);
    CHECK_EQ(g_gaze, 1 + HAL_GAZE_HAND);
}

/* Ticks until the HAND's update has ended: its job's steps, and the detector's feed a tick later
 * when its residual could not be computed before the job's last step (DR_LEARN_JOB_FEED). */
static void update_ticks(void)
{
    while (g_l.job_kind == DR_LEARN_JOB_UPDATE || g_l.job_kind == DR_LEARN_JOB_FEED)
        tick(k_still);
}

/* A trial just after a detected change (s = 1): the TARGET fixation at (tp, tt), the reach, the
 * HAND fixation at (hp, ht) and its update job run to its end. */
static void sub_trial(dr_rad_q16_t tp, dr_rad_q16_t tt, dr_rad_q16_t hp, dr_rad_q16_t ht)
{
    g_l.adapt.boost = DR_Q16_ONE;
    CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
    sub_settle();
    CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
    update_ticks();
}

/* Corrective submovements after a detected change (learn.h, sub_max > 0): with the detector's
 * level s below sub_min (no detected change) a missed reach ends its trial as before (one update,
 * RETURN); with s >= sub_min a hand fixated farther than sub_dist from the target is followed,
 * in the same trial, by up to sub_max submovements: the map read again at the target's gaze
 * (after the update: the read-out's first step in the next tick), C = f^ + n (a new Eq. 15
 * draw) ramped from the C in force, a HAND request, an update each (cell records; adapt.subs
 * counts them, train_trials the trial once), one trial record at the end; a hand within sub_dist
 * stops them; a HAND timeout in a submovement ends the trial with the last update's record.
 * For the nearest read-out (an O(1) read-out job) and the local-linear one with spreading (the
 * read-out over ticks); with the detector on, the update is a job over ticks in both. */
static void test_submoves(void)
{
    for (int ll = 0; ll <= 1; ll++) {
        if (ll)
            reset_ll();
        else
            reset();
        dr_learn_adapt_cfg_on(&g_cfg.learn.adapt, &g_cfg.field);
        g_cfg.learn.adapt.sub_max = 2u;
        g_cfg.learn.adapt.sub_dist = DR_Q16_RATIO(2, 100);
        g_cfg.learn.adapt.sub_min = DR_Q16_ONE / 4;
        CHECK_EQ(dr_learn_cfg_check(&g_cfg.learn, &g_cfg.map), 0);
        const dr_rad_q16_t tp = ll ? DR_Q16_RATIO(55, 100) : g_cfg.learn.reflex_pan[1];
        const dr_rad_q16_t tt = ll ? -DR_Q16_RATIO(82, 100) : g_cfg.learn.reflex_tilt[1];
        const dr_rad_q16_t far_p = tp + DR_Q16_RATIO(5, 100), far_t = tt - DR_Q16_RATIO(1, 100);
        const dr_rad_q16_t near_p = tp + DR_Q16_RATIO(1, 100), near_t = tt;

        /* no detected change (s = 0): a miss of 0.05 rad ends the trial, one update */
        CHECK_EQ(g_l.adapt.boost, 0);
        CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
        sub_settle();
        CHECK_EQ(fix(HAL_FIX_HAND, far_p, far_t), 1);
        update_ticks();
        CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
        CHECK(g_l.trial_pending);
        CHECK_EQ(g_l.trial.trial, 1u);
        CHECK_EQ(g_l.train_trials, 1u);
        CHECK_EQ(g_l.adapt.subs, 0u);
        g_l.trial_pending = 0;
        CHECK(run_until(DR_PHASE_REST, 5000, k_still) > 0);

        /* a detected change (s = 1, as if the detector had just fired) */
        g_l.adapt.boost = DR_Q16_ONE;
        CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
        sub_settle();
        int fidx = dr_map_index(&g_cfg.map, far_p, far_t);
        uint16_t v0 = g_map.cell[fidx].visits;
        dr_act_q16_t c_prev[DR_N_PRIMS];
        memcpy(c_prev, g_l.c_issued, sizeof c_prev);
        dr_prng_t pr = g_prng; /* the submovement's noise is drawn when it starts */
        CHECK_EQ(fix(HAL_FIX_HAND, far_p, far_t), 1);
        /* with the detector on, the update reads f^ for its residual: a job over ticks */
        CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_UPDATE);
        update_ticks();
        /* the update is done and a submovement started: its noise and read-out next tick */
        CHECK_EQ(g_map.cell[fidx].visits, v0 + 1);
        CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_SUB);
        CHECK(memcmp(g_l.c_issued, c_prev, sizeof c_prev) == 0); /* C not issued yet */
        CHECK_EQ(g_l.phase, DR_PHASE_REACH);
        CHECK_EQ(g_l.sub_count, 1);
        CHECK(!g_l.trial_pending);
        CHECK(g_l.cell_pending);
        CHECK_EQ(g_l.train_trials, 2u);
        g_l.cell_pending = 0;
        /* its C: the map just updated, read at the target, plus a new Eq. 15 draw, ramped */
        dr_act_q16_t f[DR_N_PRIMS], n[DR_N_PRIMS], c_before[DR_N_PRIMS];
        CHECK(dr_map_read(f, &g_map, &g_cfg.map, tp, tt) >= 0);
        dr_prng_noise(n, &pr, g_cfg.learn.noise_amp);
        memcpy(c_before, g_ramp.c, sizeof c_before);
        tick(k_still);
        CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_ISSUE); /* the read-out job started, not stepped */
        CHECK(memcmp(g_l.c_issued, c_prev, sizeof c_prev) == 0);
        while (g_l.job_kind == DR_LEARN_JOB_ISSUE)
            tick(k_still);
        for (int m = 0; m < DR_N_PRIMS; m++)
            CHECK_EQ(g_l.c_issued[m], dr_clamp32(f[m] + n[m], 0, DR_ACT_Q16_ONE));
        CHECK(memcmp(g_ramp.c_final, g_l.c_issued, sizeof f) == 0);
        CHECK(memcmp(g_ramp.c, c_before, sizeof f) != 0 ||
              memcmp(c_before, g_l.c_issued, sizeof f) == 0); /* ramping from the C in force */
        sub_settle();
        CHECK_EQ(fix(HAL_FIX_HAND, far_p, far_t), 1); /* still far: the second submovement */
        update_ticks();
        CHECK_EQ(g_map.cell[fidx].visits, v0 + 2);
        CHECK_EQ(g_l.sub_count, 2);
        CHECK_EQ(g_l.adapt.subs, 1u);
        CHECK(!g_l.trial_pending);
        sub_settle();
        CHECK_EQ(fix(HAL_FIX_HAND, far_p, far_t), 1); /* sub_max reached: the trial ends */
        update_ticks();
        CHECK_EQ(g_map.cell[fidx].visits, v0 + 3);
        CHECK_EQ(g_l.adapt.subs, 2u);
        CHECK_EQ(g_l.train_trials, 2u); /* trials, not updates */
        CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
        CHECK(g_l.trial_pending && g_l.trial.updated);
        CHECK_EQ(g_l.trial.trial, 2u);
        CHECK_EQ(g_l.trial.cell, fidx);
        CHECK_EQ(g_l.sub_count, 0);
        g_l.trial_pending = 0;
        CHECK(run_until(DR_PHASE_REST, 5000, k_still) > 0);

        /* a hand within sub_dist of the target: no submovement */
        sub_trial(tp, tt, near_p, near_t);
        CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
        CHECK_EQ(g_l.adapt.subs, 2u);
        CHECK(g_l.trial_pending);
        g_l.trial_pending = 0;
        CHECK(run_until(DR_PHASE_REST, 5000, k_still) > 0);

        /* a submovement whose hand is not seen: the trial ends at the HAND timeout with the
         * record of its last update (updated) */
        sub_trial(tp, tt, far_p, far_t);
        CHECK_EQ(g_l.sub_count, 1);
        sub_settle();
        CHECK(run_until(DR_PHASE_RETURN, 5000, k_still) > 0);
        CHECK(g_l.trial_pending);
        CHECK_EQ(g_l.trial.updated, 1);
        CHECK_EQ(g_l.trial.cell, fidx);
        CHECK_EQ(g_l.trial.hand_pan, far_p);
        CHECK_EQ(g_l.trial.trial, 4u);
        CHECK_EQ(g_l.train_trials, 4u);
        CHECK_EQ(g_l.adapt.subs, 2u);
        g_l.trial_pending = 0;
        CHECK(run_until(DR_PHASE_REST, 5000, k_still) > 0);

        /* the configuration: sub_dist and sub_min must be in (0, 1] when on, sub_max bounded */
        g_cfg.learn.adapt.sub_min = 0;
        CHECK_EQ(dr_learn_cfg_check(&g_cfg.learn, &g_cfg.map), DR_ECFG_LEARN_ADAPT);
        g_cfg.learn.adapt.sub_min = DR_Q16_ONE / 4;
        g_cfg.learn.adapt.sub_dist = 0;
        CHECK_EQ(dr_learn_cfg_check(&g_cfg.learn, &g_cfg.map), DR_ECFG_LEARN_ADAPT);
        g_cfg.learn.adapt.sub_dist = DR_Q16_RATIO(2, 100);
        g_cfg.learn.adapt.sub_max = DR_LEARN_SUB_MAX + 1;
        CHECK_EQ(dr_learn_cfg_check(&g_cfg.learn, &g_cfg.map), DR_ECFG_LEARN_ADAPT);
    }
    /* the detector's settings when on (dr_learn_adapt_cfg_on) include 2 submovements at
     * 0.01 rad; the firmware's own default (detector off) makes none */
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    CHECK_EQ(cfg.learn.adapt.ratio, 0);
    dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    CHECK_EQ(cfg.learn.adapt.sub_max, 2);
    CHECK_EQ(cfg.learn.adapt.sub_dist, DR_Q16_RATIO(1, 100));
    CHECK_EQ(dr_learn_cfg_check(&cfg.learn, &cfg.map), 0);
}

/* The detector's residual in parts through the learning loop (learn.h, DR_LEARN_ADAPT_PART_*):
 * q*(C) when the reach settles (from the issued C clamped, = the update job's sample .cs);
 * e in the update job's first step with .res (its Eq. 16 step) when that step does not finish
 * the job, so the tick finishing it only feeds e; with an update without spreading (its Eq. 16
 * step the last) q*(f^) and e in that last tick; with q*(C) not there at the HAND fixation
 * (cleared by the test) everything in the last tick. In every case the detector's state after
 * the update is dr_learn_adapt_feed of dr_learn_adapt_residual(cs, clamp(cs - res)) (the values
 * of before the split), the map is the one the update job alone leaves, and the update takes as
 * many ticks as the job has steps (the loop adds none: the return to rest starts when it did)
 * when e was computed before the job's last step; otherwise (no spreading, or q*(C) missing)
 * the last step's tick computes e and the feed comes one tick later (DR_LEARN_JOB_FEED).
 * Nearest, bilinear and local-linear read-outs, spreading on and off, s = 0 and s = 1. */
static void test_adapt_parts(void)
{
    static dr_map_t ref_map;
    static dr_learn_rule_job_t ref_job;
    for (int v = 0; v < 24; v++) {
        int ro = v % 3, spread = (v / 3) % 2, fallback = (v / 6) % 2, fired = v / 12;
        if (ro == DR_READOUT_LOCAL_LINEAR)
            reset_ll();
        else
            reset();
        g_cfg.map.readout = (uint8_t)ro;
        g_cfg.map.spread_gain = spread ? DR_Q16_RATIO(2, 10) : 0;
        dr_learn_adapt_cfg_on(&g_cfg.learn.adapt, &g_cfg.field);
        if (!spread)
            g_cfg.learn.adapt.boost_gain = 0; /* no spreading at s = 1 either */
        g_cfg.learn.adapt.sub_max = 0;
        CHECK_EQ(dr_learn_cfg_check(&g_cfg.learn, &g_cfg.map), 0);
        const dr_learn_adapt_cfg_t *a = &g_cfg.learn.adapt;
        const dr_rad_q16_t tp = ro == DR_READOUT_LOCAL_LINEAR ? DR_Q16_RATIO(55, 100)
                                                              : g_cfg.learn.reflex_pan[1];
        const dr_rad_q16_t tt = ro == DR_READOUT_LOCAL_LINEAR ? -DR_Q16_RATIO(82, 100)
                                                              : g_cfg.learn.reflex_tilt[1];
        for (int trial = 0; trial < 3; trial++) {
            g_l.adapt.boost = fired ? DR_Q16_ONE : 0;
            CHECK_EQ(fix(HAL_FIX_TARGET, tp, tt), 1);
            sub_settle();
            /* q*(C) at the settle, from the issued C as the update job will clamp it */
            int32_t cs[DR_N_PRIMS], f[DR_N_PRIMS] = {0, 0, 0, 0};
            for (int m = 0; m < DR_N_PRIMS; m++)
                cs[m] = dr_clamp32(g_l.c_issued[m], 0, DR_MAP_C_MAX);
            dr_rad_q16_t qc[DR_N_JOINTS];
            unsigned okc = dr_learn_adapt_posture(a, cs, qc);
            CHECK_EQ(g_l.adapt_part, DR_LEARN_ADAPT_PART_QC);
            CHECK_EQ(g_l.adapt_qc_ok, okc);
            CHECK_EQ(g_l.adapt_qc_q16[0], qc[0]);
            CHECK_EQ(g_l.adapt_qc_q16[1], qc[1]);
            if (fallback)
                g_l.adapt_part = DR_LEARN_ADAPT_PART_NONE;
            dr_learn_adapt_t st0 = g_l.adapt;
            const dr_rad_q16_t hp = tp + DR_Q16_RATIO(3 + trial, 100);
            const dr_rad_q16_t ht = tt - DR_Q16_RATIO(2, 100);
            CHECK_EQ(fix(HAL_FIX_HAND, hp, ht), 1);
            CHECK_EQ(g_l.job_kind, DR_LEARN_JOB_UPDATE); /* the residual's read-out: a job */
            for (int m = 0; m < DR_N_PRIMS; m++)
                CHECK_EQ(g_l.job.update.cs[m], cs[m]);
            ref_job = g_l.job.update; /* the job alone, from its second step */
            ref_map = g_map;
            int steps = 1;
            while (!dr_learn_rule_job_step(&ref_job, &ref_map, &g_cfg.map))
                steps++;
            int ticks = 0, e_before_end = 0, e_ok = 1, feed_ticks = 0;
            while ((g_l.job_kind == DR_LEARN_JOB_UPDATE || g_l.job_kind == DR_LEARN_JOB_FEED) &&
                   ticks < 200) {
                if (g_l.job_kind == DR_LEARN_JOB_FEED) { /* e computed, the feed next tick */
                    feed_ticks++;
                    CHECK_EQ(g_l.adapt_part, DR_LEARN_ADAPT_PART_E);
                    CHECK_EQ(g_l.adapt.n, st0.n);
                }
                if (g_l.job.update.spread)
                    for (int m = 0; m < DR_N_PRIMS; m++)
                        f[m] = dr_clamp32(g_l.job.update.cs[m] - g_l.job.update.res[m], 0,
                                          DR_MAP_C_MAX);
                if (g_l.adapt_part == DR_LEARN_ADAPT_PART_E) {
                    e_before_end |= g_l.job_kind == DR_LEARN_JOB_UPDATE;
                    e_ok &= g_l.adapt_e_q16 == ref_adapt_residual(a, cs, f);
                }
                tick(k_still);
                ticks++;
            }
            /* the fixation's own tick (its step), then one each; one more to feed e when it
             * could not be computed before the last step */
            CHECK_EQ(feed_ticks, !(spread && !fallback));
            CHECK_EQ(ticks, 1 + steps + feed_ticks);
            for (int m = 0; m < DR_N_PRIMS; m++) /* the finished job (no submovement after it) */
                f[m] = dr_clamp32(g_l.job.update.cs[m] - g_l.job.update.res[m], 0, DR_MAP_C_MAX);
            CHECK(memcmp(&g_map, &ref_map, sizeof g_map) == 0);
            CHECK(ref_job.spread);
            CHECK(e_ok);
            CHECK_EQ(e_before_end, spread && !fallback);
            CHECK_EQ(g_l.adapt_part, DR_LEARN_ADAPT_PART_NONE);
            dr_learn_adapt_t want = st0;
            int32_t e = ref_adapt_residual(a, cs, f);
            CHECK(e > 0);
            dr_learn_adapt_feed(&want, a, e);
            CHECK_EQ(g_l.adapt.n, want.n);
            CHECK_EQ(g_l.adapt.n, (uint32_t)trial + 1u);
            CHECK_EQ(g_l.adapt.slow, want.slow);
            CHECK_EQ(g_l.adapt.cusum, want.cusum);
            CHECK_EQ(g_l.adapt.boost, want.boost);
            CHECK_EQ(g_l.adapt.fired, want.fired);
            CHECK_EQ(g_l.phase, DR_PHASE_RETURN);
            g_l.trial_pending = g_l.cell_pending = 0;
            CHECK(run_until(DR_PHASE_REST, 5000, k_still) > 0);
        }
    }
    /* the detector off: nothing of the residual is computed */
    reset();
    CHECK_EQ(fix(HAL_FIX_TARGET, g_cfg.learn.reflex_pan[0], g_cfg.learn.reflex_tilt[0]), 1);
    sub_settle();
    CHECK_EQ(g_l.adapt_part, DR_LEARN_ADAPT_PART_NONE);
}

int main(void)
{
    test_start();
    test_train_trial();
    test_timeouts();
    test_evaluate();
    test_track();
    test_ll_train();
    test_ll_evaluate();
    test_ll_track();
    test_o1_jobs();
    test_rejections();
    test_cfg();
    test_adapt_residual();
    test_adapt_posture();
    test_adapt();
    test_submoves();
    test_adapt_parts();
    return dr_test_end();
}
