/* test_lcm_port.c: hal/linux/lcm_port.c over a real LCM (memq:// and udpm:// on loopback, the
 * URL is argv[1]): every devreach type published and received with its values; the fixation
 * input's rejections (decode, non-finite, kind, range, stale, seq jump, overflow) counted,
 * reported and logged rate-limited, never printed per message; a signal during the wait (the
 * cause of issue 20's fuzz failure: libFuzzer's SIGALRM) is not an error; operator clears
 * (DEVREACH_OPERATOR_CLEAR) taken only when enabled, or-ed, and the bad ones counted. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/time.h>
#include <unistd.h>

#include "devreach_sim_truth_t.h"
#include "hal/linux/clock_posix.h"
#include "hal/linux/lcm_port.h"
#include "tests/testlib.h"

static devreach_gaze_request_t g_gaze;
static devreach_arm_status_t g_status;
static devreach_trial_t g_trial;
static devreach_map_cell_t g_cell;
static devreach_sim_truth_t g_truth;
static int g_n[5];

static void on_gaze(const lcm_recv_buf_t *r, const char *c, const devreach_gaze_request_t *m,
                    void *u)
{
    (void)r; (void)c; (void)u;
    g_gaze = *m;
    g_n[0]++;
}
static void on_status(const lcm_recv_buf_t *r, const char *c, const devreach_arm_status_t *m,
                      void *u)
{
    (void)r; (void)c; (void)u;
    g_status = *m;
    g_n[1]++;
}
static void on_trial(const lcm_recv_buf_t *r, const char *c, const devreach_trial_t *m, void *u)
{
    (void)r; (void)c; (void)u;
    g_trial = *m;
    g_n[2]++;
}
static void on_cell(const lcm_recv_buf_t *r, const char *c, const devreach_map_cell_t *m,
                    void *u)
{
    (void)r; (void)c; (void)u;
    g_cell = *m;
    g_n[3]++;
}
static void on_truth(const lcm_recv_buf_t *r, const char *c, const devreach_sim_truth_t *m,
                     void *u)
{
    (void)r; (void)c; (void)u;
    g_truth = *m;
    g_n[4]++;
}

/* Pump until `count` reaches want or ~2 s pass. */
static void wait_for(hal_lcm_t *p, int *count, int want)
{
    for (int i = 0; i < 200 && *count < want; i++)
        hal_lcm_pump(p, 10);
}

/* A log that counts its lines and keeps the last value. */
typedef struct {
    int lines;
    int32_t last_value;
    const char *last_msg;
} cap_log_t;

static void cap_write(void *ctx, hal_log_level_t level, const char *msg, int32_t value)
{
    (void)level;
    cap_log_t *c = ctx;
    c->lines++;
    c->last_value = value;
    c->last_msg = msg;
}
static const hal_log_ops_t g_cap_ops = {.write = cap_write};

static void on_alarm(int sig)
{
    (void)sig;
}

/* Pump until the port received `want` messages in all, or ~2 s. */
static void wait_received(hal_lcm_t *p, uint32_t want)
{
    for (int i = 0; i < 200 && p->received < want; i++)
        hal_lcm_pump(p, 10);
}

/* Issue 20's input: what the LCM fuzzer was running when the property failed (two mutated
 * fixation messages in one payload, 101 bytes). The input was not the cause. */
static const uint8_t g_issue20[] = {
    0x4c, 0x99, 0x65, 0xb3, 0x2e, 0x51, 0x54, 0x39, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x01, 0x00, 0x00, 0x00, 0x3f, 0xd3, 0x33, 0x33, 0x33, 0x33, 0x33, 0x33, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x8f, 0x00, 0x00, 0x00, 0x03, 0xe8, 0x00, 0x00,
    0x4c, 0x99, 0x65, 0xb3, 0x2e, 0x51, 0x54, 0x39, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};

/* The intake under signals, malformed and hostile messages, on a fresh port. */
static void test_robustness(const char *url)
{
    static hal_lcm_t p;
    CHECK_EQ(hal_lcm_open(&p, url), HAL_OK);
    if (!p.lcm)
        return;
    cap_log_t cap = {0};
    hal_log_t log = {&g_cap_ops, &cap};
    hal_lcm_set_log(&p, &log);

    /* a signal during the wait (no SA_RESTART: poll and select are never restarted): the wait
     * goes on, no error. Before the fix hal_lcm_pump returned HAL_EIO here (LCM 1.3.1's
     * lcm_handle_timeout returns select's -1/EINTR) */
    struct sigaction sa, old;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm;
    sigemptyset(&sa.sa_mask);
    CHECK_EQ(sigaction(SIGALRM, &sa, &old), 0);
    struct itimerval it = {{0, 0}, {0, 5000}}; /* once, after 5 ms */
    CHECK_EQ(setitimer(ITIMER_REAL, &it, NULL), 0);
    int rc = hal_lcm_pump(&p, 200);
    CHECK_EQ(rc, 0);
    CHECK(p.pump_interrupted >= 1u);
    CHECK_EQ(p.pump_errors, 0u);
    sigaction(SIGALRM, &old, NULL);

    /* malformed messages: counted by reason, one log line per second per reason at most, and
     * nothing on stderr (LCM's generated handler would print "error -1 decoding ...") */
    fflush(stderr);
    int saved = dup(2);
    FILE *tmp = tmpfile();
    CHECK(saved >= 0 && tmp);
    dup2(fileno(tmp), 2);
    int64_t t0 = hal_clock_posix_now_us64();
    const uint8_t junk[3] = {1, 2, 3};
    enum { N_BAD = 200 };
    uint32_t base = p.received;
    for (int i = 0; i < N_BAD; i++) {
        CHECK_EQ(lcm_publish(p.lcm, HAL_LCM_CH_FIXATION, i % 2 ? junk : g_issue20,
                             i % 2 ? (unsigned)sizeof junk : (unsigned)sizeof g_issue20), 0);
        if (i % 16 == 15)
            wait_received(&p, base + (uint32_t)i + 1u);
    }
    wait_received(&p, base + N_BAD);
    int64_t elapsed_s = (hal_clock_posix_now_us64() - t0) / 1000000;
    fflush(stderr);
    long printed = lseek(2, 0, SEEK_END);
    dup2(saved, 2);
    close(saved);
    fclose(tmp);
    CHECK_EQ(printed, 0);
    CHECK_EQ(p.received, base + N_BAD);
    CHECK_EQ(p.rej_decode, (uint32_t)N_BAD);
    CHECK_EQ(p.pump_errors, 0u);
    CHECK(cap.lines >= 1 && cap.lines <= 1 + (int)elapsed_s);
    CHECK_EQ(p.rl[HAL_LCM_REJ_DECODE].events, (uint32_t)N_BAD);
    hal_fixation_t fx;
    uint32_t rej = 0;
    CHECK_EQ(hal_fix_poll(&p.fix, &fx, &rej), 0);
    CHECK_EQ(rej, (uint32_t)N_BAD);

    /* the issue's bytes split into two messages: both rejected as decode errors */
    lcm_publish(p.lcm, HAL_LCM_CH_FIXATION, g_issue20, 45);
    lcm_publish(p.lcm, HAL_LCM_CH_FIXATION, g_issue20 + 45, (unsigned)sizeof g_issue20 - 45u);
    wait_received(&p, base + N_BAD + 2u);
    CHECK_EQ(p.rej_kind + p.rej_decode, (uint32_t)N_BAD + 2u); /* kind 63 / no fingerprint */

    /* a forged seq jump: refused; the real stream goes on */
    devreach_fixation_t fm = {.utime = 1000, .seq = 10, .kind = DEVREACH_FIXATION_T_TARGET,
                              .pan_rad = 0.1, .tilt_rad = -0.2, .confidence = 1.0};
    uint32_t n0 = p.received;
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    fm.seq = 10 + (1 << 30);
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    fm.seq = 11;
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    wait_received(&p, n0 + 3u);
    CHECK_EQ(p.rej_seq, 1u);
    int polled = 0;
    while (hal_fix_poll(&p.fix, &fx, &rej) == 1)
        CHECK_EQ(fx.seq, 10u + (uint32_t)polled++);
    CHECK_EQ(polled, 2);

    /* the age limit (CLOCK_MONOTONIC): old and future fixations refused, a fresh one passes */
    hal_lcm_cfg_t cfg;
    hal_lcm_cfg_default(&cfg);
    cfg.max_age_us = 500000;
    hal_lcm_set_cfg(&p, &cfg);
    int64_t now = hal_clock_posix_now_us64();
    n0 = p.received;
    fm.seq = 12;
    fm.utime = now - 5000000;
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    fm.utime = now + 5000000;
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    fm.utime = INT64_MIN; /* the sender's any int64: no overflow in the check */
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    fm.utime = INT64_MAX;
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    fm.utime = now;
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    wait_received(&p, n0 + 5u);
    CHECK_EQ(p.rej_stale, 4u);
    CHECK_EQ(hal_fix_poll(&p.fix, &fx, &rej), 1);
    CHECK_EQ(fx.seq, 12u);
    CHECK_EQ(hal_fix_poll(&p.fix, &fx, &rej), 0);
    CHECK_EQ(p.received, hal_lcm_rejected_total(&p) + 3u);
    hal_lcm_close(&p);
}

/* Operator clears: off until enabled; then each joint mask arrives (0 and ALL: every driver),
 * several before a take are or-ed, and what is not an operator clear, a joint bit beyond the
 * arm's, or (with an age limit) a stale one is counted and not taken. */
static void test_operator_clear(const char *url)
{
    static hal_lcm_t p;
    CHECK_EQ(hal_lcm_open(&p, url), HAL_OK);
    if (!p.lcm)
        return;
    hal_lcm_set_log(&p, NULL);
    uint8_t j = 0x55;
    devreach_operator_clear_t m = {.utime = hal_clock_posix_now_us64(), .joints = 2};
    CHECK_EQ(devreach_operator_clear_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m), 0);
    for (int i = 0; i < 20; i++)
        (void)hal_lcm_pump(&p, 5);
    CHECK_EQ(hal_lcm_take_operator_clear(&p, &j), 0); /* not subscribed: nothing taken */
    CHECK_EQ(p.clear_received, 0u);
    CHECK_EQ(j, 0x55);

    CHECK_EQ(hal_lcm_enable_operator_clear(&p), HAL_OK);
    CHECK_EQ(hal_lcm_enable_operator_clear(&p), HAL_OK); /* twice: one subscription */
    const int8_t masks[3] = {1, 0, DEVREACH_OPERATOR_CLEAR_T_ALL};
    const uint8_t want[3] = {1u, 0xFFu, 0xFFu};
    for (int k = 0; k < 3; k++) {
        m.joints = masks[k];
        uint32_t n0 = p.clear_received;
        CHECK_EQ(devreach_operator_clear_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m), 0);
        for (int i = 0; i < 200 && p.clear_received == n0; i++)
            (void)hal_lcm_pump(&p, 10);
        CHECK_EQ(hal_lcm_take_operator_clear(&p, &j), 1);
        CHECK_EQ(j, want[k]);
        CHECK_EQ(hal_lcm_take_operator_clear(&p, &j), 0); /* taken once */
    }
    /* two before a take: or-ed */
    m.joints = 1;
    devreach_operator_clear_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m);
    m.joints = 2;
    devreach_operator_clear_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m);
    for (int i = 0; i < 200 && p.clear_received < 5u; i++)
        (void)hal_lcm_pump(&p, 10);
    CHECK_EQ(hal_lcm_take_operator_clear(&p, &j), 1);
    CHECK_EQ(j, 3u);
    /* refused: a joint beyond the arm's, a fixation on the channel, a short message, a stale
     * one under an age limit; none is taken, each counted */
    m.joints = (int8_t)(1u << DR_N_JOINTS);
    devreach_operator_clear_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m);
    devreach_fixation_t fm = {.utime = 1, .seq = 1, .kind = 0, .confidence = 1.0};
    devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &fm);
    const uint8_t junk[5] = {1, 2, 3, 4, 5};
    lcm_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, junk, sizeof junk);
    hal_lcm_cfg_t cfg;
    hal_lcm_cfg_default(&cfg);
    cfg.max_age_us = 1000000u;
    hal_lcm_set_cfg(&p, &cfg);
    m.joints = 1;
    m.utime = hal_clock_posix_now_us64() - 10000000; /* a replay from 10 s ago */
    devreach_operator_clear_t_publish(p.lcm, HAL_LCM_CH_OPERATOR_CLEAR, &m);
    for (int i = 0; i < 200 && p.clear_received < 9u; i++)
        (void)hal_lcm_pump(&p, 10);
    CHECK_EQ(p.clear_received, 9u);
    CHECK_EQ(p.clear_rejected, 4u);
    CHECK_EQ(hal_lcm_take_operator_clear(&p, &j), 0);
    CHECK_EQ(hal_lcm_rejected_total(&p), 0u); /* not counted as fixation rejections */
    /* the helper alone */
    devreach_operator_clear_t h = {.utime = 0, .joints = 4};
    CHECK_EQ(hal_lcm_operator_clear_from_msg(&j, &h), HAL_LCM_ERANGE);
    CHECK_EQ(j, 3u); /* untouched */
    hal_lcm_close(&p);
}

int main(int argc, char **argv)
{
    const char *url = argc > 1 ? argv[1] : "memq://";
    test_robustness(url);
    test_operator_clear(url);
    static hal_lcm_t p;
    CHECK_EQ(hal_lcm_open(&p, url), HAL_OK);
    if (!p.lcm)
        return dr_test_end();
    CHECK(hal_lcm_fileno(&p) >= 0 || strncmp(url, "memq", 4) == 0);
    devreach_gaze_request_t_subscription_t *s0 =
        devreach_gaze_request_t_subscribe(p.lcm, HAL_LCM_CH_GAZE, on_gaze, NULL);
    devreach_arm_status_t_subscription_t *s1 =
        devreach_arm_status_t_subscribe(p.lcm, HAL_LCM_CH_STATUS, on_status, NULL);
    devreach_trial_t_subscription_t *s2 =
        devreach_trial_t_subscribe(p.lcm, HAL_LCM_CH_TRIAL, on_trial, NULL);
    devreach_map_cell_t_subscription_t *s3 =
        devreach_map_cell_t_subscribe(p.lcm, HAL_LCM_CH_MAP_CELL, on_cell, NULL);
    devreach_sim_truth_t_subscription_t *s4 =
        devreach_sim_truth_t_subscribe(p.lcm, "DEVREACH_SIM_TRUTH", on_truth, NULL);
    CHECK(s0 && s1 && s2 && s3 && s4);

    /* fixation in: a good one, then each rejection */
    devreach_fixation_t fm = {.utime = 123456789, .seq = 42, .kind = DEVREACH_FIXATION_T_HAND,
                              .pan_rad = 0.5, .tilt_rad = -0.75, .confidence = 0.875};
    CHECK_EQ(devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm), 0);
    hal_fixation_t fx;
    uint32_t rej = 0;
    int got = 0;
    for (int i = 0; i < 200 && !got; i++) {
        got = hal_fix_poll(&p.fix, &fx, &rej);
        if (!got)
            hal_lcm_pump(&p, 10);
    }
    CHECK_EQ(got, 1);
    CHECK_EQ(fx.t_us, 123456789u);
    CHECK_EQ(fx.seq, 42u);
    CHECK_EQ(fx.kind, HAL_FIX_HAND);
    CHECK_EQ(fx.pan, 32768);
    CHECK_EQ(fx.tilt, -49152);
    CHECK_EQ(fx.confidence, 57344);
    devreach_fixation_t badm[5];
    for (int i = 0; i < 5; i++)
        badm[i] = fm;
    badm[0].pan_rad = NAN;
    badm[1].confidence = INFINITY;
    badm[2].kind = 7;
    badm[3].tilt_rad = 3.2;
    badm[4].confidence = 1.5;
    for (int i = 0; i < 5; i++)
        devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &badm[i]);
    for (int i = 0; i < 200 && p.received < 6u; i++)
        hal_lcm_pump(&p, 10);
    CHECK_EQ(p.received, 6u);
    CHECK_EQ(hal_fix_poll(&p.fix, &fx, &rej), 0);
    CHECK_EQ(rej, 5u);
    CHECK_EQ(p.rej_nonfinite, 2u);
    CHECK_EQ(p.rej_kind, 1u);
    CHECK_EQ(p.rej_range, 2u);
    /* a full input queue drops (and counts) the excess */
    for (unsigned i = 0; i < HAL_LCM_FIXQ_LEN + 3u; i++) {
        fm.seq = (int32_t)(100 + i);
        devreach_fixation_t_publish(p.lcm, HAL_LCM_CH_FIXATION, &fm);
    }
    for (int i = 0; i < 300 && p.received < 6u + HAL_LCM_FIXQ_LEN + 3u; i++)
        hal_lcm_pump(&p, 10);
    CHECK_EQ(p.received, 6u + HAL_LCM_FIXQ_LEN + 3u);
    CHECK_EQ(p.rej_overflow, 3u);
    unsigned polled = 0;
    rej = 0;
    while (hal_fix_poll(&p.fix, &fx, &rej) == 1)
        CHECK_EQ(fx.seq, 100u + polled++);
    CHECK_EQ(polled, HAL_LCM_FIXQ_LEN);
    CHECK_EQ(rej, 3u);

    /* conversion helpers both ways */
    devreach_fixation_t back;
    hal_fixation_t h2;
    hal_lcm_fixation_to_msg(&back, &fx);
    CHECK_EQ(hal_lcm_fixation_from_msg(&h2, &back), HAL_LCM_OK);
    CHECK_EQ(h2.pan, fx.pan);
    CHECK_EQ(hal_lcm_fixation_from_msg(&h2, &badm[0]), HAL_LCM_ENONFINITE);

    /* telemetry out through the port's hal_tlm_t */
    CHECK_EQ(hal_tlm_gaze_request(&p.tlm, HAL_GAZE_HAND, 77), HAL_OK);
    hal_arm_status_t s = {0};
    s.mode = 1;
    s.phase = 2;
    s.faults = 0x12;
    s.q[0] = 65536;
    s.qd[1] = -32768;
    s.c[3] = 16384;
    s.torque[0] = -3 * 65536;
    s.trials = 134;
    s.can_rx = 1000;
    s.can_unknown = 3;
    s.fix_rejected = 4;
    s.drv_rec_attempts = 5;
    s.drv_recovered = 4;
    s.drv_latched = 1;
    s.drv_unknown_states = 6;
    CHECK_EQ(hal_tlm_arm_status(&p.tlm, &s), HAL_OK);
    hal_trial_t t = {0};
    t.trial = 51;
    t.settled = 1;
    t.updated = 1;
    t.target_pan = 65536 / 4;
    t.hand_tilt = -65536 / 2;
    t.c_issued[1] = 65536 / 8;
    t.cell = 0xFFFF;
    t.duration_us = 850000;
    CHECK_EQ(hal_tlm_trial(&p.tlm, &t), HAL_OK);
    hal_map_cell_t c = {.index = 300, .visits = 9, .c = {65536, 0, 32768, 8192}};
    CHECK_EQ(hal_tlm_map_cell(&p.tlm, &c), HAL_OK);
    devreach_sim_truth_t tr = {.utime = 5, .q_rad = {0.1, 0.2}, .hand_mm = {300, 120},
                               .target_mm = {310, 100}, .head_pan_rad = 0.3,
                               .head_tilt_rad = -0.4, .trial = 8};
    CHECK_EQ(devreach_sim_truth_t_publish(p.lcm, "DEVREACH_SIM_TRUTH", &tr), 0);
    for (int k = 0; k < 5; k++)
        wait_for(&p, &g_n[k], 1);
    CHECK_EQ(g_n[0], 1);
    CHECK_EQ(g_gaze.seq, 77);
    CHECK_EQ(g_gaze.look_at, DEVREACH_GAZE_REQUEST_T_HAND);
    CHECK(g_gaze.utime > 0);
    CHECK_EQ(g_n[1], 1);
    CHECK_EQ(g_status.mode, 1);
    CHECK_EQ(g_status.phase, 2);
    CHECK_EQ(g_status.faults, 0x12);
    CHECK_NEAR(g_status.q_rad[0], 1.0, 1e-12);
    CHECK_NEAR(g_status.qd_radps[1], -0.5, 1e-12);
    CHECK_NEAR(g_status.c[3], 0.25, 1e-12);
    CHECK_NEAR(g_status.torque_nm[0], -3.0, 1e-12);
    CHECK_EQ(g_status.trials, 134);
    CHECK_EQ(g_status.can_rx, 1000);
    CHECK_EQ(g_status.can_unknown, 3);
    CHECK_EQ(g_status.fix_rejected, 4);
    CHECK_EQ(g_status.drv_rec_attempts, 5);
    CHECK_EQ(g_status.drv_recovered, 4);
    CHECK_EQ(g_status.drv_latched, 1);
    CHECK_EQ(g_status.drv_unknown_states, 6);
    CHECK_EQ(g_n[2], 1);
    CHECK_EQ(g_trial.trial, 51);
    CHECK_EQ(g_trial.settled, 1);
    CHECK_NEAR(g_trial.target_pan_rad, 0.25, 1e-12);
    CHECK_NEAR(g_trial.hand_tilt_rad, -0.5, 1e-12);
    CHECK_NEAR(g_trial.c_issued[1], 0.125, 1e-12);
    CHECK_EQ(g_trial.cell, -1);
    CHECK_EQ(g_trial.duration_us, 850000);
    CHECK_EQ(g_n[3], 1);
    CHECK_EQ(g_cell.index, 300);
    CHECK_EQ(g_cell.visits, 9);
    CHECK_NEAR(g_cell.c[2], 0.5, 1e-12);
    CHECK_EQ(g_n[4], 1);
    CHECK_NEAR(g_truth.hand_mm[0], 300.0, 1e-12);
    CHECK_EQ(g_truth.trial, 8);
    CHECK_EQ(p.published, 4u);
    CHECK_EQ(p.publish_failed, 0u);
    devreach_gaze_request_t_unsubscribe(p.lcm, s0);
    devreach_arm_status_t_unsubscribe(p.lcm, s1);
    devreach_trial_t_unsubscribe(p.lcm, s2);
    devreach_map_cell_t_unsubscribe(p.lcm, s3);
    devreach_sim_truth_t_unsubscribe(p.lcm, s4);
    hal_lcm_close(&p);
    printf("url %s\n", url);
    return dr_test_end();
}
