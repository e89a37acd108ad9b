/* lcm_fixture_pub.c: the test input of devreach's monitoring tools (tests/tools/).
 *
 * Publishes one message of every devreach LCM type on its channel per "round" (DEVREACH_STATUS,
 * DEVREACH_SIM_TRUTH, DEVREACH_FIXATION, DEVREACH_GAZE, DEVREACH_TRIAL, DEVREACH_MAP_CELL), with
 * a deterministic toy reaching session in the fields (20 ms of simulated time per round, a trial
 * every 10 rounds, the trial error shrinking trial after trial, one map cell updated per round),
 * so that the plots made from a recording of it have something to show. The field values are a
 * function of the round number k only (see fixture_* below; tests/tools/java/DecodeAll.java
 * and tests/tools/test_lcmlog.py recompute some of them from utime to check decoding).
 *
 *   lcm_fixture_pub [--url URL] [--rounds N] [--period-ms MS] [--log FILE]
 *     --url URL      LCM provider (default: LCM_DEFAULT_URL or LCM's default)
 *     --rounds N     rounds to publish (default 50; 0: until killed)
 *     --period-ms MS wall-clock pause between rounds (default 0)
 *     --log FILE     write the events into an LCM log file instead of publishing
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_sim_truth_t.h"
#include "devreach_trial_t.h"

#define FIX_T0_US 1000000LL    /* utime of round 0 (us) */
#define FIX_ROUND_US 20000LL   /* simulated time per round (us): the 50 Hz status rate */
#define FIX_ROUNDS_PER_TRIAL 10
#define FIX_MAP_CELLS 1024     /* 32 x 32 map */
#define FIX_L1_MM 300.0        /* toy arm: upper arm and forearm lengths (mm) */
#define FIX_L2_MM 250.0
#define FIX_PI 3.14159265358979323846

typedef struct {
    lcm_t *lcm;            /* publish through this when log == NULL */
    lcm_eventlog_t *log;   /* or write events here */
    int64_t event_number;
    int errors;
} sink_t;

static uint8_t g_buf[4096];

/* Publish or log one encoded message: channel, data[0..len). */
static void sink_put(sink_t *s, int64_t utime, const char *channel, int len)
{
    if (len < 0) {
        fprintf(stderr, "lcm_fixture_pub: encoding for %s failed\n", channel);
        s->errors++;
        return;
    }
    if (s->log) {
        lcm_eventlog_event_t ev;
        memset(&ev, 0, sizeof ev);
        ev.eventnum = s->event_number++;
        ev.timestamp = utime;
        ev.channellen = (int32_t)strlen(channel);
        ev.channel = (char *)(uintptr_t)channel;
        ev.datalen = len;
        ev.data = g_buf;
        if (lcm_eventlog_write_event(s->log, &ev) != 0) {
            fprintf(stderr, "lcm_fixture_pub: writing the log failed\n");
            s->errors++;
        }
    } else if (lcm_publish(s->lcm, channel, g_buf, (unsigned int)len) != 0) {
        fprintf(stderr, "lcm_fixture_pub: lcm_publish %s failed\n", channel);
        s->errors++;
    }
}

#define SINK_PUT(s, type, channel, msg)                                                            \
    sink_put((s), (msg)->utime, (channel),                                                         \
             type##_encode(g_buf, 0, (int)sizeof g_buf, (msg)))

/* Joint angles of round k (rad): q0 = 0.5 + 0.4 sin(2 pi k / 50), q1 = 1.0 + 0.3 cos(2 pi k / 50). */
static void fixture_q(double q[2], int64_t k)
{
    double ph = 2.0 * FIX_PI * (double)k / 50.0;
    q[0] = 0.5 + 0.4 * sin(ph);
    q[1] = 1.0 + 0.3 * cos(ph);
}

/* Activation of primitive i in round k: c_i = 0.5 + 0.4 sin(k / 10 + i). */
static double fixture_c(int64_t k, int i)
{
    return 0.5 + 0.4 * sin((double)k / 10.0 + (double)i);
}

/* Target head angles of trial n (rad): a point on a circle around (0.2, -0.3). */
static void fixture_target(double pt[2], int64_t n)
{
    pt[0] = 0.2 + 0.25 * cos(1.3 * (double)n);
    pt[1] = -0.3 + 0.15 * sin(1.3 * (double)n);
}

/* Trial error of trial n (rad): e = 0.3 exp(-n / 5) along angle 0.7 n. */
static void fixture_error(double e[2], int64_t n)
{
    double m = 0.3 * exp(-(double)n / 5.0);
    e[0] = m * cos(0.7 * (double)n);
    e[1] = m * sin(0.7 * (double)n);
}

static void publish_round(sink_t *s, int64_t k)
{
    const int64_t t = FIX_T0_US + k * FIX_ROUND_US;
    const int64_t n = k / FIX_ROUNDS_PER_TRIAL;
    double q[2], pt[2], e[2];
    fixture_q(q, k);
    fixture_target(pt, n);
    fixture_error(e, n);

    devreach_arm_status_t st;
    memset(&st, 0, sizeof st);
    st.utime = t;
    st.mode = (int8_t)(n >= 8 ? 1 : 0);
    st.phase = (int8_t)(k % 4);
    st.faults = 0;
    st.q_rad[0] = q[0];
    st.q_rad[1] = q[1];
    /* dq/dt with 50 rounds of 20 ms per period (1 s) */
    st.qd_radps[0] = 0.4 * 2.0 * FIX_PI * cos(2.0 * FIX_PI * (double)k / 50.0);
    st.qd_radps[1] = -0.3 * 2.0 * FIX_PI * sin(2.0 * FIX_PI * (double)k / 50.0);
    for (int i = 0; i < 4; i++)
        st.c[i] = fixture_c(k, i);
    st.torque_nm[0] = 2.0 * (st.c[0] - st.c[1]);
    st.torque_nm[1] = 1.5 * (st.c[2] - st.c[3]);
    st.trials = (int32_t)n;
    st.visited_cells = (int32_t)(k + 1 < FIX_MAP_CELLS ? k + 1 : FIX_MAP_CELLS);
    st.can_rx = (int32_t)(4 * k);
    st.can_tx = (int32_t)(2 * k);
    st.fix_accepted = (int32_t)(k / 5);
    SINK_PUT(s, devreach_arm_status_t, "DEVREACH_STATUS", &st);

    devreach_sim_truth_t tr;
    memset(&tr, 0, sizeof tr);
    tr.utime = t;
    tr.q_rad[0] = q[0];
    tr.q_rad[1] = q[1];
    tr.hand_mm[0] = FIX_L1_MM * cos(q[0]) + FIX_L2_MM * cos(q[0] + q[1]);
    tr.hand_mm[1] = FIX_L1_MM * sin(q[0]) + FIX_L2_MM * sin(q[0] + q[1]);
    tr.target_mm[0] = 350.0 + 100.0 * cos(1.3 * (double)n);
    tr.target_mm[1] = 250.0 + 80.0 * sin(1.3 * (double)n);
    tr.head_pan_rad = pt[0];
    tr.head_tilt_rad = pt[1];
    tr.trial = (int32_t)n;
    SINK_PUT(s, devreach_sim_truth_t, "DEVREACH_SIM_TRUTH", &tr);

    devreach_fixation_t fx;
    memset(&fx, 0, sizeof fx);
    fx.utime = t;
    fx.seq = (int32_t)k;
    fx.kind = (int8_t)(k % 2 ? DEVREACH_FIXATION_T_HAND : DEVREACH_FIXATION_T_TARGET);
    fx.pan_rad = k % 2 ? pt[0] + e[0] : pt[0];
    fx.tilt_rad = k % 2 ? pt[1] + e[1] : pt[1];
    fx.confidence = 0.9;
    SINK_PUT(s, devreach_fixation_t, "DEVREACH_FIXATION", &fx);

    devreach_gaze_request_t gz;
    memset(&gz, 0, sizeof gz);
    gz.utime = t;
    gz.seq = (int32_t)k;
    gz.look_at = (int8_t)(k % 2);
    SINK_PUT(s, devreach_gaze_request_t, "DEVREACH_GAZE", &gz);

    if (k % FIX_ROUNDS_PER_TRIAL == FIX_ROUNDS_PER_TRIAL - 1) {
        devreach_trial_t tl;
        memset(&tl, 0, sizeof tl);
        tl.utime = t;
        tl.trial = (int32_t)n;
        tl.mode = st.mode;
        tl.settled = (int8_t)(n % 7 != 3);
        tl.updated = (int8_t)(st.mode == 0);
        tl.target_pan_rad = pt[0];
        tl.target_tilt_rad = pt[1];
        tl.hand_pan_rad = pt[0] + e[0];
        tl.hand_tilt_rad = pt[1] + e[1];
        for (int i = 0; i < 4; i++)
            tl.c_issued[i] = fixture_c(k, i);
        tl.cell = (int32_t)((n * 37) % FIX_MAP_CELLS);
        tl.cell_visits = (int32_t)(1 + n / 3);
        tl.duration_us = (int32_t)(400000 + 1000 * n);
        SINK_PUT(s, devreach_trial_t, "DEVREACH_TRIAL", &tl);
    }

    devreach_map_cell_t mc;
    memset(&mc, 0, sizeof mc);
    mc.utime = t;
    mc.index = (int32_t)((k * 37) % FIX_MAP_CELLS);
    mc.visits = (int32_t)(1 + k / FIX_MAP_CELLS);
    for (int i = 0; i < 4; i++)
        mc.c[i] = fixture_c(k, i);
    SINK_PUT(s, devreach_map_cell_t, "DEVREACH_MAP_CELL", &mc);
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static void usage(FILE *f)
{
    fputs("usage: lcm_fixture_pub [--url URL] [--rounds N] [--period-ms MS] [--log FILE]\n", f);
}

int main(int argc, char **argv)
{
    const char *url = NULL, *log_path = NULL;
    long rounds = 50, period_ms = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(a, "--url") == 0 && v) {
            url = v;
            i++;
        } else if (strcmp(a, "--log") == 0 && v) {
            log_path = v;
            i++;
        } else if (strcmp(a, "--rounds") == 0 && v && parse_long(v, 0, 1000000, &rounds) == 0) {
            i++;
        } else if (strcmp(a, "--period-ms") == 0 && v &&
                   parse_long(v, 0, 10000, &period_ms) == 0) {
            i++;
        } else {
            fprintf(stderr, "lcm_fixture_pub: bad argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }

    sink_t s;
    memset(&s, 0, sizeof s);
    if (log_path) {
        s.log = lcm_eventlog_create(log_path, "w");
        if (!s.log) {
            fprintf(stderr, "lcm_fixture_pub: cannot create %s\n", log_path);
            return 1;
        }
    } else {
        s.lcm = lcm_create(url);
        if (!s.lcm) {
            fprintf(stderr, "lcm_fixture_pub: lcm_create(%s) failed\n", url ? url : "default");
            return 1;
        }
    }

    for (int64_t k = 0; rounds == 0 || k < rounds; k++) {
        publish_round(&s, k);
        if (period_ms > 0) {
            struct timespec ts = {period_ms / 1000, (period_ms % 1000) * 1000000L};
            nanosleep(&ts, NULL);
        }
    }

    if (s.log)
        lcm_eventlog_destroy(s.log);
    if (s.lcm)
        lcm_destroy(s.lcm);
    return s.errors ? 1 : 0;
}
