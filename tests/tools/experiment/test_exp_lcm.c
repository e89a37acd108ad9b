/* test_exp_lcm.c: `devreach-experiment --lcm URL` (tools/experiment/exp_lcm.c) publishes every
 * devreach channel while the in-process experiment runs. A short run (4 training trials,
 * evaluations after 0 and 4 trials, 1 reach per target) is started as a child process on a udpm
 * URL of its own (loopback, ttl=0, a port from the pid) while this process subscribes to the
 * six channels with dr_lcmtypes. Asserts that every channel arrived and decoded with sane
 * values (below), that the counts match what the run says it published (UDP may lose a few:
 * at least 90 %, and every trial), and that the same run without --lcm writes the same reaches
 * byte for byte (publishing changes nothing).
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

/* Run the experiment into out (with --lcm url when url is not NULL), pumping lcm meanwhile;
 * its stderr goes to errpath. Returns the exit status (-1: could not run). */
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

/* The run's paths and what its stderr says it published (set by the cases in order). */
static char url[128], out_lcm[1024], out_plain[1024], err_lcm[1100], err_plain[1100];
static unsigned p_st, p_tr, p_mc, p_gz, p_fx, p_gt, p_fail = 9;

/* One short run with --lcm: every channel's messages received on a udpm URL of our own. */
static void run_with_lcm(void)
{
    lcm_t *lcm = lcm_create(url);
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

    CHECK_EQ(run_experiment(lcm, url, out_lcm, err_lcm), 0);
    devreach_arm_status_t_unsubscribe(lcm, s_st);
    devreach_trial_t_unsubscribe(lcm, s_tr);
    devreach_map_cell_t_unsubscribe(lcm, s_mc);
    devreach_gaze_request_t_unsubscribe(lcm, s_gz);
    devreach_fixation_t_unsubscribe(lcm, s_fx);
    devreach_sim_truth_t_unsubscribe(lcm, s_gt);
    lcm_destroy(lcm);
}

/* What the run says it published, against what arrived. */
static void published_and_received(void)
{
    long len = 0;
    char *err = slurp(err_lcm, &len);
    CHECK(err != NULL);
    const char *line = err ? strstr(err, "published on ") : NULL;
    const char *colon = line ? strstr(line, ": ") : NULL;
    CHECK(colon != NULL);
    if (colon)
        CHECK_EQ(sscanf(colon, ": %u status, %u trials, %u map cells, %u gaze requests, %u "
                               "fixations, %u ground truth (%u failed)",
                        &p_st, &p_tr, &p_mc, &p_gz, &p_fx, &p_gt, &p_fail),
                 7);
    if (err && !colon)
        printf("stderr of the run:\n%s\n", err);
    free(err);

    printf("test_exp_lcm: received / published: status %d/%u, trial %d/%u, map cell %d/%u, "
           "gaze %d/%u, fixation %d/%u, sim truth %d/%u (%u failed)\n",
           g.status, p_st, g.trial, p_tr, g.cell, p_mc, g.gaze, p_gz, g.fix, p_fx, g.truth, p_gt,
           p_fail);
    CHECK_EQ(p_fail, 0);
    /* every channel arrived; UDP on loopback may lose a few */
    CHECK(g.status > 0 && g.status >= (int)(0.9 * p_st) && g.status <= (int)p_st);
    CHECK(g.truth > 0 && g.truth >= (int)(0.9 * p_gt) && g.truth <= (int)p_gt);
    CHECK(g.trial > 0 && g.trial <= (int)p_tr);
    CHECK(g.cell > 0 && g.cell <= (int)p_mc);
    CHECK(g.gaze > 0 && g.gaze <= (int)p_gz);
    CHECK(g.fix > 0 && g.fix <= (int)p_fx);
    /* the run: 4 training trials and 3 evaluation reaches at each of 2 checkpoints */
    CHECK_EQ(p_tr, TRIALS + 2 * 3);
    CHECK(p_mc >= TRIALS);
    CHECK(p_gz >= 2 * p_tr && p_fx >= 2 * p_tr);
    CHECK(p_gt > 100);
}

/* Sane values on every channel. */
static void sane_values(void)
{
    CHECK_EQ(g.status_bad, 0);
    CHECK_EQ(g.status_faults, 0);
    CHECK_EQ(g.status_back, 0);
    CHECK_EQ(g.max_trials, TRIALS);
    CHECK(g.max_can_rx > 1000);
    CHECK_EQ(g.trial_bad, 0);
    if (g.trial == (int)p_tr) { /* none lost */
        CHECK_EQ(g.trial_updated, TRIALS);
        CHECK_EQ(g.trial_eval, 2 * 3);
    }
    CHECK(g.trial_updated >= 1);
    CHECK_EQ(g.cell_bad, 0);
    CHECK_EQ(g.gaze_bad, 0);
    CHECK_EQ(g.gaze_back, 0);
    CHECK(g.gaze_kind[0] > 0 && g.gaze_kind[1] > 0);
    CHECK_EQ(g.fix_bad, 0);
    CHECK(g.fix_kind[0] > 0 && g.fix_kind[1] > 0);
    CHECK_EQ(g.truth_bad, 0);
    CHECK_EQ(g.truth_back, 0);
    CHECK(g.truth_target > 0);
    /* 50 Hz of simulated time: consecutive messages 20 ms apart (but across a loss) */
    CHECK(g.truth_step_20ms >= (int)(0.9 * (g.truth - 1)));
}

/* Publishing changes nothing: the same run without --lcm, the same reaches. */
static void publishing_changes_nothing(void)
{
    CHECK_EQ(run_experiment(NULL, NULL, out_plain, err_plain), 0);
    char a[1100], b[1100];
    snprintf(a, sizeof a, "%s/csv/reaches.csv", out_lcm);
    snprintf(b, sizeof b, "%s/csv/reaches.csv", out_plain);
    long la = 0, lb = 0;
    char *da = slurp(a, &la), *db = slurp(b, &lb);
    CHECK(da != NULL && db != NULL);
    CHECK(la > 100);
    CHECK(da && db && la == lb && memcmp(da, db, (size_t)la) == 0);
    free(da);
    free(db);
}

int main(void)
{
    snprintf(url, sizeof url, "udpm://239.255.76.67:%d?ttl=0", 20000 + (int)(getpid() % 40000));
    snprintf(out_lcm, sizeof out_lcm, "%s/with_lcm", DR_TEST_OUT);
    snprintf(out_plain, sizeof out_plain, "%s/without", DR_TEST_OUT);
    snprintf(err_lcm, sizeof err_lcm, "%s/with_lcm.stderr", DR_TEST_OUT);
    snprintf(err_plain, sizeof err_plain, "%s/without.stderr", DR_TEST_OUT);
    char cmd[1200];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s'", DR_TEST_OUT);
    CHECK_EQ(system(cmd), 0);
    DR_RUN(run_with_lcm);
    DR_RUN(published_and_received);
    DR_RUN(sane_values);
    DR_RUN(publishing_changes_nothing);
    return dr_test_end();
}
