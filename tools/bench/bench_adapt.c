/* bench_adapt.c: the body-change suite (issue 18): for each body change and each learner
 * (devreach's, with its body-change detector, and the paper's), over several seeds, the error
 * before the change, right after it and every --every trials after it, and the trials to
 * recovery: the first evaluation whose error is within max(1.5 x the pre-change error, the
 * oracle floor of the changed body) (firmware/learn.h, tools/experiment/SCHEMA.md). Prints one
 * table per learner (a row per seed and the mean curve) and a summary table: the trials after
 * which the mean curve over the seeds is within the mean threshold ("> N": not within the
 * trials run) and how many seeds recovered on their own. Not a test: build with the release
 * preset and run
 *   build/release/tools/bench/bench_adapt [SEEDS] [--trials N] [--every K] [--only CHANGE]
 *       [--learner devreach|paper] [--jobs J] [--csv FILE] [--no-detector] [--map-config KV]
 * (default seeds 1-5, 50 trials after the change, an evaluation every 10, 2 runs at a time);
 * --csv writes every curve for tools/bench/plot_adapt.py (the PNG). --map-config KV appends
 * key=value pairs to devreach's learner (e.g. adapt_boost=0.9,adapt_sigma=3,adapt_radius=4, the
 * detector's first settings). --no-detector runs
 * devreach's learner with its body-change detector off (the comparison). The changes (after the
 * 134 trials of Table 1's protocol): each link 10 % shorter and longer, the hand's mass x 2,
 * the joints' friction x 2, the head moved 5 cm forward. Each run is a child process (the
 * experiment's state is static) and evaluates after 0 trials and around the change only (no
 * Table 1 checkpoints: bench_experiment has those). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tools/experiment/exp.h"

#define MAX_POINTS 64

static const char *const k_changes[] = {"upperarm=0.9@134", "upperarm=1.1@134",
                                        "forearm=0.9@134",  "forearm=1.1@134",
                                        "hand_mass=2@134",  "friction=2@134",
                                        "head=50@134"};
#define N_CHANGES ((int)(sizeof k_changes / sizeof k_changes[0]))
#define N_LEARNERS 2
static const char *const k_learners[N_LEARNERS] = {"devreach", "paper"};

/* One run's result (written by its child into a file). */
typedef struct {
    int ok;
    double pre, floor_mm;
    int n_points;
    unsigned long fired;
    int train_trials;      /* training trials after the change */
    unsigned long updates; /* map updates in them (corrective submovements' included) */
    double train_s;        /* their simulated time (s) */
    double curve[MAX_POINTS];
} run_t;

static exp_opts_t o;
static exp_run_t r;
static const char *g_extra; /* --map-config: appended to devreach's learner */

/* One seed, one learner, one change, in this (child) process. 0 or -1. */
static int run_one(run_t *out, const char *change, const char *learner, int no_detector,
                   uint32_t seed, int trials, int every, const char *dir)
{
    char seedv[16], tv[16], ev[16], cfgv[512], outd[512];
    snprintf(seedv, sizeof seedv, "%u", seed);
    snprintf(tv, sizeof tv, "%d", trials);
    snprintf(ev, sizeof ev, "%d", every);
    int dev = strcmp(learner, "devreach") == 0;
    snprintf(cfgv, sizeof cfgv, "learner=%s%s%s%s", learner, no_detector ? ",adapt=off" : "",
             dev && g_extra ? "," : "", dev && g_extra ? g_extra : "");
    snprintf(outd, sizeof outd, "%s/run.%d", dir, (int)getpid());
    char *argv[] = {"bench_adapt", "--seeds", seedv, "--map-config", cfgv, "--change-body",
                    (char *)change, "--adapt-trials", tv, "--adapt-every", ev, "--checkpoints",
                    "0", "--out", outd,
                    "--no-plots", "--no-track", "--no-compare", "--no-progress", "--quiet",
                    NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    if (exp_cli_parse(&o, argc, argv, stderr) != 0)
        return -1;
    char sub[600];
    snprintf(sub, sizeof sub, "%s/csv", outd);
    if (exp_mkdirs(sub) != 0)
        return -1;
    memset(&r, 0, sizeof r);
    if (exp_run_inproc(&o, &r) != 0)
        return -1;
    const exp_result_t *res = &r.results[0];
    if (!res->has_adapt)
        return -1;
    out->pre = res->adapt_pre_mm;
    out->floor_mm = res->adapt_floor_mm;
    out->fired = res->adapt_fired;
    out->train_trials = res->adapt_train_trials;
    out->updates = res->adapt_updates;
    out->train_s = res->adapt_train_s;
    out->n_points = res->n_adapt < MAX_POINTS ? res->n_adapt : MAX_POINTS;
    for (int k = 0; k < out->n_points; k++)
        out->curve[k] = res->adapt_mean_mm[k];
    out->ok = 1;
    return 0;
}

/* First point within the threshold, in trials after the change; -1 none. */
static int recovery(const double *curve, int n, double thr, int every)
{
    for (int k = 0; k < n; k++)
        if (curve[k] <= thr)
            return k * every;
    return -1;
}

int main(int argc, char **argv)
{
    const char *seeds_arg = "1-5", *only = NULL, *only_learner = NULL, *csv = NULL;
    int trials = 50, every = 10, jobs = 2, no_detector = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--trials") == 0 && i + 1 < argc)
            trials = atoi(argv[++i]);
        else if (strcmp(argv[i], "--every") == 0 && i + 1 < argc)
            every = atoi(argv[++i]);
        else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc)
            only = argv[++i];
        else if (strcmp(argv[i], "--learner") == 0 && i + 1 < argc)
            only_learner = argv[++i];
        else if (strcmp(argv[i], "--jobs") == 0 && i + 1 < argc)
            jobs = atoi(argv[++i]);
        else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc)
            csv = argv[++i];
        else if (strcmp(argv[i], "--no-detector") == 0)
            no_detector = 1;
        else if (strcmp(argv[i], "--map-config") == 0 && i + 1 < argc)
            g_extra = argv[++i];
        else if (argv[i][0] != '-')
            seeds_arg = argv[i];
        else {
            fprintf(stderr, "usage: bench_adapt [SEEDS] [--trials N] [--every K] [--only CHANGE] "
                            "[--learner devreach|paper] [--jobs J] [--csv FILE] "
                            "[--no-detector] [--map-config KV]\n");
            return 2;
        }
    }
    if (trials < 1 || every < 1 || trials / every + 1 > MAX_POINTS || jobs < 1 || jobs > 64) {
        fprintf(stderr, "bench_adapt: --trials/--every/--jobs out of range\n");
        return 2;
    }
    int seeds[EXP_MAX_SEEDS];
    char err[256];
    int n_seeds =
        exp_parse_int_list(seeds, EXP_MAX_SEEDS, seeds_arg, 1, 1000000, err, sizeof err);
    if (n_seeds < 0) {
        fprintf(stderr, "bench_adapt: %s\n", err);
        return 2;
    }
    char dir[] = "/tmp/bench_adapt.XXXXXX";
    if (!mkdtemp(dir)) {
        perror("bench_adapt: mkdtemp");
        return 1;
    }
    /* the runs: (learner, change, seed), each in a child, up to `jobs` at a time */
    int n_runs = N_LEARNERS * N_CHANGES * n_seeds;
    static run_t runs[N_LEARNERS * N_CHANGES * EXP_MAX_SEEDS];
    int running = 0;
    for (int k = 0; k <= n_runs; k++) {
        while (running > 0 && (running >= jobs || k == n_runs)) {
            if (wait(NULL) > 0)
                running--;
            else
                break;
        }
        if (k == n_runs)
            break;
        int li = k / (N_CHANGES * n_seeds), ci = k / n_seeds % N_CHANGES, si = k % n_seeds;
        if ((only && strcmp(only, k_changes[ci]) != 0) ||
            (only_learner && strcmp(only_learner, k_learners[li]) != 0))
            continue;
        fflush(stdout);
        pid_t pid = fork();
        if (pid < 0) {
            perror("bench_adapt: fork");
            return 1;
        }
        if (pid == 0) {
            run_t res;
            memset(&res, 0, sizeof res);
            if (run_one(&res, k_changes[ci], k_learners[li], li == 0 && no_detector,
                        (uint32_t)seeds[si], trials, every, dir) != 0)
                fprintf(stderr, "bench_adapt: %s, %s, seed %d failed\n", k_changes[ci],
                        k_learners[li], seeds[si]);
            char path[600];
            snprintf(path, sizeof path, "%s/res.%d", dir, k);
            FILE *f = fopen(path, "wb");
            if (f) {
                fwrite(&res, sizeof res, 1, f);
                fclose(f);
            }
            _exit(res.ok ? 0 : 1);
        }
        running++;
    }
    for (int k = 0; k < n_runs; k++) {
        char path[600];
        snprintf(path, sizeof path, "%s/res.%d", dir, k);
        FILE *f = fopen(path, "rb");
        if (f) {
            if (fread(&runs[k], sizeof runs[k], 1, f) != 1)
                runs[k].ok = 0;
            fclose(f);
            remove(path);
        }
    }
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "bench_adapt: could not remove %s\n", dir);

    FILE *cf = csv ? fopen(csv, "w") : NULL;
    if (csv && !cf) {
        perror(csv);
        return 1;
    }
    if (cf)
        fprintf(cf, "learner,change,seed,pre_mm,threshold_mm,fired,trials_after_change,mean_mm\n");
    static double summary[N_LEARNERS][N_CHANGES][4]; /* mean-curve recovery, seeds, runs, mean */
    int failed = 0;
    for (int li = 0; li < N_LEARNERS; li++) {
        if (only_learner && strcmp(only_learner, k_learners[li]) != 0)
            continue;
        printf("\n%s's learner%s: error (mm) before the change, 0 / %d / ... trials after it, "
               "threshold max(1.5 x pre, changed oracle floor), detector fires, map updates per "
               "training trial and simulated s per training trial after the change, trials to "
               "recovery\n",
               k_learners[li], li == 0 && no_detector ? " (detector off)" : "", every);
        for (int ci = 0; ci < N_CHANGES; ci++) {
            if (only && strcmp(only, k_changes[ci]) != 0)
                continue;
            int n_rec = 0, n_ok = 0, np = 0;
            double mean_curve[MAX_POINTS] = {0}, mean_pre = 0, mean_thr = 0, rec_sum = 0;
            double mean_upt = 0, mean_spt = 0;
            for (int si = 0; si < n_seeds; si++) {
                const run_t *u = &runs[(li * N_CHANGES + ci) * n_seeds + si];
                if (!u->ok) {
                    failed++;
                    continue;
                }
                n_ok++;
                np = u->n_points;
                double thr = 1.5 * u->pre > u->floor_mm ? 1.5 * u->pre : u->floor_mm;
                int rec = recovery(u->curve, np, thr, every);
                double upt = u->train_trials > 0 ? (double)u->updates / u->train_trials : 0;
                double spt = u->train_trials > 0 ? u->train_s / u->train_trials : 0;
                mean_upt += upt;
                mean_spt += spt;
                printf("  %-17s seed %3d  pre %5.1f  thr %5.1f  fired %3lu  upd/tr %4.2f  "
                       "s/tr %4.2f |",
                       k_changes[ci], seeds[si], u->pre, thr, u->fired, upt, spt);
                for (int k = 0; k < np; k++) {
                    printf(" %5.1f", u->curve[k]);
                    if (cf)
                        fprintf(cf, "%s%s,%s,%d,%.3f,%.3f,%lu,%d,%.3f\n", k_learners[li],
                                li == 0 && no_detector ? "-off" : "", k_changes[ci], seeds[si],
                                u->pre, thr, u->fired, k * every, u->curve[k]);
                }
                printf(rec >= 0 ? " | %d\n" : " | -\n", rec);
                if (rec >= 0) {
                    n_rec++;
                    rec_sum += rec;
                } else {
                    rec_sum += trials + every; /* not within the run: counted as one step past */
                }
                mean_pre += u->pre;
                mean_thr += thr;
                for (int k = 0; k < np; k++)
                    mean_curve[k] += u->curve[k];
            }
            if (n_ok == 0)
                continue;
            mean_pre /= n_ok;
            mean_thr /= n_ok;
            for (int k = 0; k < np; k++)
                mean_curve[k] /= n_ok;
            int mrec = recovery(mean_curve, np, mean_thr, every);
            mean_upt /= n_ok;
            mean_spt /= n_ok;
            printf("  %-17s mean      pre %5.1f  thr %5.1f             upd/tr %4.2f  s/tr %4.2f |",
                   k_changes[ci], mean_pre, mean_thr, mean_upt, mean_spt);
            for (int k = 0; k < np; k++)
                printf(" %5.1f", mean_curve[k]);
            printf(mrec >= 0 ? " | %d\n" : " | -\n", mrec);
            summary[li][ci][0] = mrec;
            summary[li][ci][1] = n_rec;
            summary[li][ci][2] = n_ok;
            summary[li][ci][3] = rec_sum / n_ok;
        }
    }
    if (cf)
        fclose(cf);
    printf("\nTrials to recovery after each change (%d seeds; mean curve within the mean "
           "threshold; seeds that recovered on their own; mean of the seeds' trials, a seed "
           "not recovered counted as %d)\n\n",
           n_seeds, trials + every);
    printf("| change | devreach%s: mean curve | seeds | seeds' mean | paper: mean curve | seeds "
           "| seeds' mean |\n|---|---|---|---|---|---|---|\n",
           no_detector ? " (detector off)" : "");
    for (int ci = 0; ci < N_CHANGES; ci++) {
        if (only && strcmp(only, k_changes[ci]) != 0)
            continue;
        printf("| %s |", k_changes[ci]);
        for (int li = 0; li < N_LEARNERS; li++) {
            if (summary[li][ci][2] == 0) {
                printf(" | | |");
                continue;
            }
            if (summary[li][ci][0] >= 0)
                printf(" %.0f |", summary[li][ci][0]);
            else
                printf(" > %d |", trials);
            printf(" %.0f / %.0f | %.0f |", summary[li][ci][1], summary[li][ci][2],
                   summary[li][ci][3]);
        }
        printf("\n");
    }
    if (failed)
        fprintf(stderr, "bench_adapt: %d runs failed\n", failed);
    return failed ? 1 : 0;
}
