/* bench_adapt.c: the body-change suite (issue 18): for each body change and each learner
 * (devreach's, with its body-change detector, and the paper's), over several seeds, the error
 * before the change, right after it and every --every trials after it, and the trials to
 * recovery: the first evaluation whose error is within max(1.5 x the pre-change error, the
 * oracle floor of the changed body) (firmware/learn.h, tools/experiment/SCHEMA.md). Prints one
 * table per learner and a summary table (mean over seeds; "-" = not within the trials run).
 * Not a test: build with the release preset and run
 *   build/release/tools/bench/bench_adapt [SEEDS] [--trials N] [--every K] [--only CHANGE]
 * (default seeds 1-5, 50 trials after the change, an evaluation every 10). The changes are the
 * ones the world can make at run time (sim_world_set_link_mm): each link 10 % shorter and
 * longer, after the 134 trials of Table 1's protocol. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tools/experiment/exp.h"

#define MAX_POINTS 64

static const char *const k_changes[] = {"upperarm=0.9@134", "upperarm=1.1@134",
                                        "forearm=0.9@134", "forearm=1.1@134"};
#define N_CHANGES ((int)(sizeof k_changes / sizeof k_changes[0]))

static exp_opts_t o;
static exp_run_t r;

/* One seed, one learner, one change; fills the curve. 0 or -1. */
static int run_one(const char *change, const char *learner, uint32_t seed, int trials, int every,
                   double *pre, double *floor_mm, double curve[MAX_POINTS], int *n_points)
{
    char seedv[16], tv[16], ev[16], cfgv[64], out[256];
    snprintf(seedv, sizeof seedv, "%u", seed);
    snprintf(tv, sizeof tv, "%d", trials);
    snprintf(ev, sizeof ev, "%d", every);
    snprintf(cfgv, sizeof cfgv, "learner=%s", learner);
    snprintf(out, sizeof out, "/tmp/bench_adapt.%d", (int)getpid());
    char *argv[] = {"bench_adapt", "--seeds", seedv, "--map-config", cfgv, "--change-body",
                    (char *)change, "--adapt-trials", tv, "--adapt-every", ev, "--out", out,
                    "--no-plots", "--no-track", "--no-compare", "--no-progress", "--quiet",
                    NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    if (exp_cli_parse(&o, argc, argv, stderr) != 0)
        return -1;
    char sub[512];
    snprintf(sub, sizeof sub, "%s/csv", out);
    if (exp_mkdirs(sub) != 0)
        return -1;
    memset(&r, 0, sizeof r);
    if (exp_run_inproc(&o, &r) != 0)
        return -1;
    const exp_result_t *res = &r.results[0];
    if (!res->has_adapt)
        return -1;
    *pre = res->adapt_pre_mm;
    *floor_mm = res->adapt_floor_mm;
    *n_points = res->n_adapt < MAX_POINTS ? res->n_adapt : MAX_POINTS;
    for (int k = 0; k < *n_points; k++)
        curve[k] = res->adapt_mean_mm[k];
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
    const char *seeds_arg = "1-5", *only = NULL;
    int trials = 50, every = 10;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--trials") == 0 && i + 1 < argc)
            trials = atoi(argv[++i]);
        else if (strcmp(argv[i], "--every") == 0 && i + 1 < argc)
            every = atoi(argv[++i]);
        else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc)
            only = argv[++i];
        else if (argv[i][0] != '-')
            seeds_arg = argv[i];
        else {
            fprintf(stderr,
                    "usage: bench_adapt [SEEDS] [--trials N] [--every K] [--only CHANGE]\n");
            return 2;
        }
    }
    if (trials < 1 || every < 1 || trials / every + 1 > MAX_POINTS) {
        fprintf(stderr, "bench_adapt: --trials/--every out of range\n");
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
    static const char *const learners[] = {"devreach", "paper"};
    static double summary[2][N_CHANGES][3]; /* mean recovery (trials), recovered seeds, runs */
    for (int li = 0; li < 2; li++) {
        printf("\n%s's learner: error (mm) before the change, 0 / %d / ... trials after it, "
               "threshold max(1.5 x pre, changed oracle floor), trials to recovery\n",
               learners[li], every);
        for (int ci = 0; ci < N_CHANGES; ci++) {
            if (only && strcmp(only, k_changes[ci]) != 0)
                continue;
            double rec_sum = 0;
            int n_rec = 0, n_runs = 0;
            double mean_curve[MAX_POINTS] = {0}, mean_pre = 0, mean_thr = 0;
            int np = 0;
            for (int si = 0; si < n_seeds; si++) {
                double pre, fl, curve[MAX_POINTS];
                if (run_one(k_changes[ci], learners[li], (uint32_t)seeds[si], trials, every,
                            &pre, &fl, curve, &np) != 0) {
                    fprintf(stderr, "bench_adapt: %s, %s, seed %d failed\n", k_changes[ci],
                            learners[li], seeds[si]);
                    return 1;
                }
                double thr = 1.5 * pre > fl ? 1.5 * pre : fl;
                int rec = recovery(curve, np, thr, every);
                printf("  %-17s seed %3d  pre %5.1f  thr %5.1f |", k_changes[ci], seeds[si], pre,
                       thr);
                for (int k = 0; k < np; k++)
                    printf(" %5.1f", curve[k]);
                if (rec >= 0)
                    printf(" | %d\n", rec);
                else
                    printf(" | -\n");
                n_runs++;
                if (rec >= 0) {
                    n_rec++;
                    rec_sum += rec;
                }
                mean_pre += pre / n_seeds;
                mean_thr += thr / n_seeds;
                for (int k = 0; k < np; k++)
                    mean_curve[k] += curve[k] / n_seeds;
            }
            int mrec = recovery(mean_curve, np, mean_thr, every);
            printf("  %-17s mean      pre %5.1f  thr %5.1f |", k_changes[ci], mean_pre, mean_thr);
            for (int k = 0; k < np; k++)
                printf(" %5.1f", mean_curve[k]);
            printf(" | %s\n", mrec >= 0 ? "" : "-");
            if (mrec >= 0)
                printf("    (mean curve within the mean threshold after %d trials)\n", mrec);
            summary[li][ci][0] = mrec;
            summary[li][ci][1] = n_rec;
            summary[li][ci][2] = n_runs;
            (void)rec_sum;
        }
    }
    printf("\n| change | devreach: trials to recovery (mean curve) | seeds recovered | paper: "
           "trials to recovery | seeds recovered |\n|---|---|---|---|---|\n");
    for (int ci = 0; ci < N_CHANGES; ci++) {
        if (only && strcmp(only, k_changes[ci]) != 0)
            continue;
        printf("| %s |", k_changes[ci]);
        for (int li = 0; li < 2; li++) {
            if (summary[li][ci][0] >= 0)
                printf(" %.0f |", summary[li][ci][0]);
            else
                printf(" > %d |", trials);
            printf(" %.0f / %.0f |", summary[li][ci][1], summary[li][ci][2]);
        }
        printf("\n");
    }
    return 0;
}
