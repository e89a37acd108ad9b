/* test_exp_lcm.c: `devreach-experiment --lcm URL` (tools/experiment/exp_lcm.c) publishes every
 * devreach channel while the in-process experiment runs. A short run (4 training trials,
 * evaluations after 0 and 4 trials, 1 reach per target) is started as a child process twice:
 *
 *   - on LCM's log-file provider (file://...?mode=w, the format lcm-logger writes), read back
 *     with lcm_eventlog and decoded with dr_lcmtypes. Nothing is lost there, so every count
 *     must equal what the run says it published, and every message must be sane (below);
 *   - on a udpm URL of its own (loopback, ttl=0, a port from the pid) while this process
 *     subscribes to the six channels. UDP drops datagrams when the receiver falls behind a
 *     run that publishes ~3000 messages in a tenth of a second (how many depends on the
 *     machine's load, so no share is asserted): every channel must arrive, no channel more
 *     than was published, every message sane, and the run must publish the same counts as
 *     the logged one.
 *
 * A third run without --lcm writes the same reaches byte for byte (publishing changes nothing).
 *
 *   STATUS     mode and phase valid, no fault, joint angles inside +-pi, activations in [0, 1],
 *              the training-trial count reaching 4, CAN frames counted, utime growing
 *   TRIAL      4 updated training trials with a map cell in the 32x32 grid, 3 evaluation
 *              trials not updating the map, c_issued in [0, 1]
 *   MAP_CELL   index in the grid, visits >= 1, c in [0, 1]
 *   GAZE       both TARGET and HAND requests, seq growing
 *   FIXATION   both kinds, angles inside +-pi, confidence in (0, 1]
 *   SIM_TRUTH  the hand within the arm's reach (600 mm), a target (NaN while none is shown),
 *              one every 20 ms of simulated time */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_sim_truth_t.h"
#include "devreach_trial_t.h"
#include "tests/testlib.h"

#define TRIALS 4
#define GRID_CELLS 1024 /* the default learner's 32 x 32 */
#define PI_D 3.14159265358979323846
#define QUEUE 100000 /* per subscription */

typedef struct {
    /* counts */
    int status, trial, cell, gaze, fix, truth;
    /* STATUS */
    int status_bad, status_faults, status_back;
    int max_trials, max_can_rx;
    int64_t status_last;
    /* TRIAL */
    int trial_updated, trial_eval, trial_bad;
    /* MAP_CELL */
    int cell_bad;
    /* GAZE */
    int gaze_kind[2], gaze_bad, gaze_back;
    int32_t gaze_seq;
    /* FIXATION */
    int fix_kind[2], fix_bad;
    /* SIM_TRUTH */
    int truth_bad, truth_step_20ms, truth_back, truth_target;
    int64_t truth_last;
} seen_t;

static seen_t g;

static int unit(double x)
{
    return isfinite(x) && x >= 0.0 && x <= 1.0;
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const devreach_arm_status_t *m,
                      void *u)
{
    (void)rb, (void)ch, (void)u;
    g.status++;
    int ok = m->mode >= 0 && m->mode <= 3 && m->phase >= 0 && m->phase <= 4;
    for (int j = 0; j < 2; j++)
        ok = ok && isfinite(m->q_rad[j]) && fabs(m->q_rad[j]) <= PI_D &&
             isfinite(m->torque_nm[j]) && isfinite(m->qd_radps[j]);
    for (int i = 0; i < 4; i++)
        ok = ok && unit(m->c[i]);
    g.status_bad += !ok;
    g.status_faults += m->faults != 0;
    if (m->utime < g.status_last)
        g.status_back++;
    g.status_last = m->utime;
    if (m->trials > g.max_trials)
        g.max_trials = m->trials;
    if (m->can_rx > g.max_can_rx)
        g.max_can_rx = m->can_rx;
}

static void on_trial(const lcm_recv_buf_t *rb, const char *ch, const devreach_trial_t *m, void *u)
{
    (void)rb, (void)ch, (void)u;
    g.trial++;
    int ok = (m->settled == 0 || m->settled == 1) && fabs(m->target_pan_rad) <= PI_D &&
             fabs(m->target_tilt_rad) <= PI_D && m->duration_us > 0;
    for (int i = 0; i < 4; i++)
        ok = ok && unit(m->c_issued[i]);
    if (m->updated) {
        g.trial_updated++;
        ok = ok && m->mode == 0 && m->cell >= 0 && m->cell < GRID_CELLS && m->cell_visits >= 1;
    } else if (m->mode == 1) {
        g.trial_eval++;
    }
    g.trial_bad += !ok;
}

static void on_cell(const lcm_recv_buf_t *rb, const char *ch, const devreach_map_cell_t *m,
                    void *u)
{
    (void)rb, (void)ch, (void)u;
    g.cell++;
    int ok = m->index >= 0 && m->index < GRID_CELLS && m->visits >= 1;
    for (int i = 0; i < 4; i++)
        ok = ok && unit(m->c[i]);
    g.cell_bad += !ok;
}

static void on_gaze(const lcm_recv_buf_t *rb, const char *ch, const devreach_gaze_request_t *m,
                    void *u)
{
    (void)rb, (void)ch, (void)u;
    if (g.gaze > 0 && m->seq <= g.gaze_seq)
        g.gaze_back++;
    g.gaze_seq = m->seq;
    g.gaze++;
    if (m->look_at == 0 || m->look_at == 1)
        g.gaze_kind[m->look_at]++;
    else
        g.gaze_bad++;
}

static void on_fix(const lcm_recv_buf_t *rb, const char *ch, const devreach_fixation_t *m,
                   void *u)
{
    (void)rb, (void)ch, (void)u;
    g.fix++;
    int ok = (m->kind == 0 || m->kind == 1) && fabs(m->pan_rad) <= PI_D &&
             fabs(m->tilt_rad) <= PI_D && m->confidence > 0.0 && m->confidence <= 1.0;
    if (ok)
        g.fix_kind[m->kind]++;
    g.fix_bad += !ok;
}

static void on_truth(const lcm_recv_buf_t *rb, const char *ch, const devreach_sim_truth_t *m,
                     void *u)
{
    (void)rb, (void)ch, (void)u;
    int ok = isfinite(m->q_rad[0]) && isfinite(m->q_rad[1]) && isfinite(m->hand_mm[0]) &&
             isfinite(m->hand_mm[1]) && hypot(m->hand_mm[0], m->hand_mm[1]) <= 600.0 + 1e-6 &&
             isfinite(m->target_mm[0]) == isfinite(m->target_mm[1]) &&
             !isinf(m->target_mm[0]) && !isinf(m->target_mm[1]);
    g.truth_target += isfinite(m->target_mm[0]); /* NaN: no target shown */
    if (!ok && g.truth_bad++ == 0)
        printf("first bad SIM_TRUTH: q %g %g hand %g %g target %g %g\n", m->q_rad[0],
               m->q_rad[1], m->hand_mm[0], m->hand_mm[1], m->target_mm[0], m->target_mm[1]);
    if (g.truth > 0) {
        if (m->utime == g.truth_last + 20000)
            g.truth_step_20ms++;
        if (m->utime <= g.truth_last)
            g.truth_back++;
    }
    g.truth_last = m->utime;
    g.truth++;
}

/* Run the experiment into out (with --lcm url when url is not NULL), pumping lcm (when not NULL)
 * meanwhile; its stderr goes to errpath. Returns the exit status (-1: could not run). */
static int run_experiment(lcm_t *lcm, const char *url, const char *out, const char *errpath)
{
    char *argv[32];
    int n = 0;
    argv[n++] = DR_TEST_EXE;
    const char *fixed[] = {"--trials", "4", "--checkpoints", "0,4", "--reaches", "1",
                           "--no-compare", "--no-oracle", "--no-track", "--no-plots",
                           "--no-progress", "--seeds", "1"};
    for (size_t k = 0; k < sizeof fixed / sizeof fixed[0]; k++)
        argv[n++] = (char *)fixed[k];
    argv[n++] = "--out";
    argv[n++] = (char *)out;
    if (url) {
        argv[n++] = "--lcm";
        argv[n++] = (char *)url;
    }
    argv[n] = NULL;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (!freopen(errpath, "w", stderr) || !freopen("/dev/null", "w", stdout))
            _exit(126);
        execv(argv[0], argv);
        _exit(127);
    }
    int st = 0;
    for (;;) {
        if (lcm)
            (void)lcm_handle_timeout(lcm, 20);
        else {
            struct timespec ts = {0, 20000000L};
            nanosleep(&ts, NULL);
        }
        pid_t r = waitpid(pid, &st, WNOHANG);
        if (r == pid)
            break;
        if (r < 0)
            return -1;
    }
    /* what is still in the socket */
    if (lcm)
        for (int k = 0; k < 50 && lcm_handle_timeout(lcm, 20) > 0;)
            k = 0;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static char *slurp(const char *path, long *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    if (b)
        b[n] = '\0';
    *len = n;
    return b;
}

/* What a run's stderr says it published on each channel. */
typedef struct {
    unsigned st, tr, mc, gz, fx, gt, fail;
} published_t;

/* The runs' paths and URLs, what they published and what arrived (set by the cases in order). */
static char url_udpm[128], url_file[1200], log_path[1100];
static char out_file[1024], out_udpm[1024], out_plain[1024];
static char err_file[1100], err_udpm[1100], err_plain[1100];
static published_t pub_file = {.fail = 9}, pub_udpm = {.fail = 9};
static seen_t seen_file, seen_udpm;

/* Parse the "published on URL: ..." line of a run's stderr into *p; 0 if found. */
static int read_published(published_t *p, const char *errpath)
{
    long len = 0;
    char *err = slurp(errpath, &len);
    const char *line = err ? strstr(err, "published on ") : NULL;
    const char *colon = line ? strstr(line, ": ") : NULL;
    int n = colon ? sscanf(colon, ": %u status, %u trials, %u map cells, %u gaze requests, %u "
                                  "fixations, %u ground truth (%u failed)",
                           &p->st, &p->tr, &p->mc, &p->gz, &p->fx, &p->gt, &p->fail)
                  : 0;
    if (err && n != 7)
        printf("stderr of the run (%s):\n%s\n", errpath, err);
    free(err);
    return n == 7 ? 0 : -1;
}

/* Print what arrived against what was published. */
static void print_counts(const char *what, const seen_t *s, const published_t *p)
{
    printf("test_exp_lcm: %s, received / published: status %d/%u, trial %d/%u, map cell %d/%u, "
           "gaze %d/%u, fixation %d/%u, sim truth %d/%u (%u failed)\n",
           what, s->status, p->st, s->trial, p->tr, s->cell, p->mc, s->gaze, p->gz, s->fix,
           p->fx, s->truth, p->gt, p->fail);
}

/* Decode one logged event and hand it to the channel's handler, as lcm_handle would; 0 if the
 * channel is one of ours and the payload decoded. */
static int dispatch(const lcm_eventlog_event_t *e)
{
    lcm_recv_buf_t rb = {.data = e->data, .data_size = (uint32_t)e->datalen,
                         .recv_utime = e->timestamp, .lcm = NULL};
    const char *ch = e->channel;
    int n = -1;
#define DR_DISPATCH(name, type, handler)                                                        \
    if (strcmp(ch, name) == 0) {                                                                 \
        type m;                                                                                  \
        n = type##_decode(e->data, 0, e->datalen, &m);                                           \
        if (n == e->datalen)                                                                     \
            handler(&rb, ch, &m, NULL);                                                          \
        if (n >= 0)                                                                              \
            type##_decode_cleanup(&m);                                                           \
        return n == e->datalen ? 0 : -1;                                                         \
    }
    DR_DISPATCH("DEVREACH_STATUS", devreach_arm_status_t, on_status)
    DR_DISPATCH("DEVREACH_TRIAL", devreach_trial_t, on_trial)
    DR_DISPATCH("DEVREACH_MAP_CELL", devreach_map_cell_t, on_cell)
    DR_DISPATCH("DEVREACH_GAZE", devreach_gaze_request_t, on_gaze)
    DR_DISPATCH("DEVREACH_FIXATION", devreach_fixation_t, on_fix)
    DR_DISPATCH("DEVREACH_SIM_TRUTH", devreach_sim_truth_t, on_truth)
#undef DR_DISPATCH
    return -1;
}

/* The run on LCM's log-file provider; the log read back event by event. Nothing can be lost. */
static void logged_run(void)
{
    memset(&g, 0, sizeof g);
    unlink(log_path);
    CHECK_EQ(run_experiment(NULL, url_file, out_file, err_file), 0);
    CHECK_EQ(read_published(&pub_file, err_file), 0);
    lcm_eventlog_t *log = lcm_eventlog_create(log_path, "r");
    CHECK(log != NULL);
    int events = 0, foreign = 0;
    for (lcm_eventlog_event_t *e; log && (e = lcm_eventlog_read_next_event(log)) != NULL;) {
        events++;
        foreign += dispatch(e) != 0;
        lcm_eventlog_free_event(e);
    }
    if (log)
        lcm_eventlog_destroy(log);
    seen_file = g;
    print_counts("logged", &seen_file, &pub_file);
    CHECK(events > 100);
    CHECK_EQ(foreign, 0); /* every event on one of the six channels, decoded whole */
}

/* Logged: every message the run published, and only those. */
static void logged_counts_equal_published(void)
{
    const seen_t *s = &seen_file;
    const published_t *p = &pub_file;
    CHECK_EQ(p->fail, 0);
    CHECK_EQ(s->status, (int)p->st);
    CHECK_EQ(s->trial, (int)p->tr);
    CHECK_EQ(s->cell, (int)p->mc);
    CHECK_EQ(s->gaze, (int)p->gz);
    CHECK_EQ(s->fix, (int)p->fx);
    CHECK_EQ(s->truth, (int)p->gt);
    /* the run: 4 training trials and 3 evaluation reaches at each of 2 checkpoints */
    CHECK_EQ(p->tr, TRIALS + 2 * 3);
    CHECK_EQ(s->trial_updated, TRIALS);
    CHECK_EQ(s->trial_eval, 2 * 3);
    CHECK(p->mc >= TRIALS);
    CHECK(p->gz >= 2 * p->tr && p->fx >= 2 * p->tr);
    CHECK(p->gt > 100);
    /* 50 Hz of simulated time: consecutive messages 20 ms apart, all of them */
    CHECK_EQ(s->truth_step_20ms, s->truth - 1);
}

/* Sane values on every channel of *s, whatever was lost. */
static void check_sane(const seen_t *s)
{
    CHECK_EQ(s->status_bad, 0);
    CHECK_EQ(s->status_faults, 0);
    CHECK_EQ(s->status_back, 0);
    CHECK(s->max_trials >= 1 && s->max_trials <= TRIALS);
    CHECK(s->max_can_rx > 1000);
    CHECK_EQ(s->trial_bad, 0);
    CHECK_EQ(s->cell_bad, 0);
    CHECK_EQ(s->gaze_bad, 0);
    CHECK_EQ(s->gaze_back, 0);
    CHECK_EQ(s->fix_bad, 0);
    CHECK_EQ(s->truth_bad, 0);
    CHECK_EQ(s->truth_back, 0);
}

/* Logged: sane values, both kinds of gaze request and fixation, a shown target. */
static void logged_values_sane(void)
{
    check_sane(&seen_file);
    CHECK_EQ(seen_file.max_trials, TRIALS);
    CHECK(seen_file.gaze_kind[0] > 0 && seen_file.gaze_kind[1] > 0);
    CHECK(seen_file.fix_kind[0] > 0 && seen_file.fix_kind[1] > 0);
    CHECK(seen_file.truth_target > 0);
}

/* The run on udpm, received by our own subscriptions while it runs. */
static void udpm_run(void)
{
    memset(&g, 0, sizeof g);
    lcm_t *lcm = lcm_create(url_udpm);
    CHECK(lcm != NULL);
    if (!lcm)
        return;
    /* LCM keeps 30 unhandled messages per subscription by default: the run bursts */
    devreach_arm_status_t_subscription_t *s_st =
        devreach_arm_status_t_subscribe(lcm, "DEVREACH_STATUS", on_status, NULL);
    devreach_trial_t_subscription_t *s_tr =
        devreach_trial_t_subscribe(lcm, "DEVREACH_TRIAL", on_trial, NULL);
    devreach_map_cell_t_subscription_t *s_mc =
        devreach_map_cell_t_subscribe(lcm, "DEVREACH_MAP_CELL", on_cell, NULL);
    devreach_gaze_request_t_subscription_t *s_gz =
        devreach_gaze_request_t_subscribe(lcm, "DEVREACH_GAZE", on_gaze, NULL);
    devreach_fixation_t_subscription_t *s_fx =
        devreach_fixation_t_subscribe(lcm, "DEVREACH_FIXATION", on_fix, NULL);
    devreach_sim_truth_t_subscription_t *s_gt =
        devreach_sim_truth_t_subscribe(lcm, "DEVREACH_SIM_TRUTH", on_truth, NULL);
    CHECK(s_st && s_tr && s_mc && s_gz && s_fx && s_gt);
    devreach_arm_status_t_subscription_set_queue_capacity(s_st, QUEUE);
    devreach_trial_t_subscription_set_queue_capacity(s_tr, QUEUE);
    devreach_map_cell_t_subscription_set_queue_capacity(s_mc, QUEUE);
    devreach_gaze_request_t_subscription_set_queue_capacity(s_gz, QUEUE);
    devreach_fixation_t_subscription_set_queue_capacity(s_fx, QUEUE);
    devreach_sim_truth_t_subscription_set_queue_capacity(s_gt, QUEUE);

    CHECK_EQ(run_experiment(lcm, url_udpm, out_udpm, err_udpm), 0);
    devreach_arm_status_t_unsubscribe(lcm, s_st);
    devreach_trial_t_unsubscribe(lcm, s_tr);
    devreach_map_cell_t_unsubscribe(lcm, s_mc);
    devreach_gaze_request_t_unsubscribe(lcm, s_gz);
    devreach_fixation_t_unsubscribe(lcm, s_fx);
    devreach_sim_truth_t_unsubscribe(lcm, s_gt);
    lcm_destroy(lcm);
    seen_udpm = g;
    CHECK_EQ(read_published(&pub_udpm, err_udpm), 0);
    print_counts("udpm", &seen_udpm, &pub_udpm);
}

/* udpm: the same publications as the logged run; every channel arrived, none more than sent. */
static void udpm_every_channel_arrived(void)
{
    const seen_t *s = &seen_udpm;
    const published_t *p = &pub_udpm;
    CHECK_EQ(p->fail, 0);
    CHECK(memcmp(p, &pub_file, sizeof *p) == 0); /* the run is deterministic */
    CHECK(s->status > 0 && s->status <= (int)p->st);
    CHECK(s->trial > 0 && s->trial <= (int)p->tr);
    CHECK(s->cell > 0 && s->cell <= (int)p->mc);
    CHECK(s->gaze > 0 && s->gaze <= (int)p->gz);
    CHECK(s->fix > 0 && s->fix <= (int)p->fx);
    CHECK(s->truth > 0 && s->truth <= (int)p->gt);
    check_sane(s);
}

/* Publishing changes nothing: the same run without --lcm, the same reaches as both runs. */
static void publishing_changes_nothing(void)
{
    CHECK_EQ(run_experiment(NULL, NULL, out_plain, err_plain), 0);
    const char *outs[3] = {out_plain, out_file, out_udpm};
    char *d[3];
    long len[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        char path[1100];
        snprintf(path, sizeof path, "%s/csv/reaches.csv", outs[k]);
        d[k] = slurp(path, &len[k]);
        CHECK(d[k] != NULL);
    }
    CHECK(len[0] > 100);
    for (int k = 1; k < 3; k++)
        CHECK(d[0] && d[k] && len[0] == len[k] && memcmp(d[0], d[k], (size_t)len[0]) == 0);
    for (int k = 0; k < 3; k++)
        free(d[k]);
}

int main(void)
{
    snprintf(url_udpm, sizeof url_udpm, "udpm://239.255.76.67:%d?ttl=0",
             20000 + (int)(getpid() % 40000));
    snprintf(log_path, sizeof log_path, "%s/run.lcmlog", DR_TEST_OUT);
    snprintf(url_file, sizeof url_file, "file://%s?mode=w", log_path);
    snprintf(out_file, sizeof out_file, "%s/logged", DR_TEST_OUT);
    snprintf(out_udpm, sizeof out_udpm, "%s/udpm", DR_TEST_OUT);
    snprintf(out_plain, sizeof out_plain, "%s/without", DR_TEST_OUT);
    snprintf(err_file, sizeof err_file, "%s/logged.stderr", DR_TEST_OUT);
    snprintf(err_udpm, sizeof err_udpm, "%s/udpm.stderr", DR_TEST_OUT);
    snprintf(err_plain, sizeof err_plain, "%s/without.stderr", DR_TEST_OUT);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", DR_TEST_OUT);
    CHECK_EQ(system(cmd), 0);
    DR_RUN(logged_run);
    DR_RUN(logged_counts_equal_published);
    DR_RUN(logged_values_sane);
    DR_RUN(udpm_run);
    DR_RUN(udpm_every_channel_arrived);
    DR_RUN(publishing_changes_nothing);
    return dr_test_end();
}
