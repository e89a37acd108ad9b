/* test_exp_adapt.c: the adaptation path of the experiment (--change-body, exp_run.c): a short
 * run that trains 10 trials, lengthens the forearm by 10 %, trains 20 more with an evaluation
 * every 10, and reports the adaptation fields (results.json's "adaptation" entry, schema
 * checked); then recovery with the firmware's body-change detector on against off: over 3
 * seeds, a forearm 10 % longer after 80 trials (the detector armed after 60), the mean error
 * 10..30 trials after the change is smaller with it on, by a margin. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testlib.h"
#include "tools/experiment/exp.h"

static exp_opts_t o;
static exp_run_t r;

/* Mean error (mm) 10, 20 and 30 trials after the change for one seed, detector on or off;
 * *fired: the detector's firings. Negative on failure. */
static double adapt_curve(uint32_t seed, int on, unsigned long *fired)
{
    static exp_opts_t oo;
    static exp_run_t rr;
    char seedv[16], cfgv[128], out[EXP_PATH_MAX - 16];
    snprintf(seedv, sizeof seedv, "%u", seed);
    snprintf(cfgv, sizeof cfgv, "learner=devreach,adapt=%s,adapt_warmup=60", on ? "on" : "off");
    snprintf(out, sizeof out, "%s_%s_%u", DR_TEST_OUT, on ? "on" : "off", seed);
    char *argv[] = {"devreach-experiment", "--trials", "80", "--checkpoints", "80", "--reaches",
                    "3", "--seeds", seedv, "--map-config", cfgv, "--change-body",
                    "forearm=1.1@80", "--adapt-trials", "30", "--adapt-every", "10", "--out",
                    out, "--no-oracle", "--no-plots", "--no-track", "--no-compare",
                    "--no-progress", "--quiet", NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    if (exp_cli_parse(&oo, argc, argv, stderr) != 0)
        return -1;
    char sub[EXP_PATH_MAX + 8];
    snprintf(sub, sizeof sub, "%s/csv", out);
    if (exp_mkdirs(sub) != 0 || exp_run_inproc(&oo, &rr) != 0)
        return -1;
    const exp_result_t *res = &rr.results[0];
    if (!res->has_adapt || res->n_adapt != 4)
        return -1;
    *fired = res->adapt_fired;
    printf("test_exp_adapt: seed %u detector %s: %.1f mm before, %.1f / %.1f / %.1f / %.1f after "
           "0 / 10 / 20 / 30 trials, fired %lu\n",
           seed, on ? "on " : "off", res->adapt_pre_mm, res->adapt_mean_mm[0],
           res->adapt_mean_mm[1], res->adapt_mean_mm[2], res->adapt_mean_mm[3], *fired);
    return (res->adapt_mean_mm[1] + res->adapt_mean_mm[2] + res->adapt_mean_mm[3]) / 3.0;
}

/* The detector on against off over several seeds (sim; asserts on the means). */
static void test_detector_speeds_recovery(void)
{
    const uint32_t seeds[] = {1, 2, 3};
    const int n = (int)(sizeof seeds / sizeof seeds[0]);
    double on = 0, off = 0;
    unsigned long fired_on = 0, fired_off = 0;
    for (int k = 0; k < n; k++) {
        unsigned long f = 0;
        double a = adapt_curve(seeds[k], 1, &f);
        CHECK(a > 0);
        on += a / n;
        fired_on += f;
        double b = adapt_curve(seeds[k], 0, &f);
        CHECK(b > 0);
        off += b / n;
        fired_off += f;
    }
    printf("test_exp_adapt: mean error 10-30 trials after the change: %.1f mm with the detector, "
           "%.1f mm without\n",
           on, off);
    CHECK_EQ(fired_off, 0ul);
    CHECK(fired_on > 0ul); /* it fired (off, it never does) */
    CHECK(on < 0.85 * off);
}

int main(void)
{
    const char *out = DR_TEST_OUT;
    char *argv[] = {"devreach-experiment", "--trials", "10", "--checkpoints", "0,10",
                    "--reaches", "2", "--change-body", "forearm=1.1@10", "--adapt-trials",
                    "20", "--adapt-every", "10", "--out", (char *)out, "--no-oracle",
                    "--no-plots", "--no-track", "--no-compare", "--no-progress", "--quiet", NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    CHECK_EQ(exp_cli_parse(&o, argc, argv, stderr), 0);
    CHECK_EQ(o.change.enabled, 1);
    CHECK_EQ(o.change.link, 1);
    char sub[EXP_PATH_MAX];
    snprintf(sub, sizeof sub, "%s/csv", out);
    CHECK_EQ(exp_mkdirs(sub), 0);
    CHECK_EQ(exp_run_inproc(&o, &r), 0);
    const exp_result_t *res = &r.results[0];
    CHECK(res->has_adapt);
    CHECK_EQ(res->n_adapt, 3); /* 0, 10 and 20 trials after the change */
    CHECK_EQ(res->adapt_trials[0], 0);
    CHECK_EQ(res->adapt_trials[1], 10);
    CHECK_EQ(res->adapt_trials[2], 20);
    CHECK(res->adapt_pre_mm > 0.0);
    CHECK(res->adapt_post_mm > 0.0);
    CHECK_NEAR(res->adapt_post_mm, res->adapt_mean_mm[0], 1e-9);
    for (int k = 0; k < res->n_adapt; k++)
        CHECK(res->adapt_mean_mm[k] > 0.0);
    /* recovered_after is -1 (never) or the first evaluation point within 1.3 x (0: the change
     * did not raise the error that far) */
    CHECK(res->adapt_recovered_after == -1 || res->adapt_recovered_after == 0 ||
          res->adapt_recovered_after == 10 || res->adapt_recovered_after == 20);
    if (res->adapt_recovered_after >= 0) {
        int k = res->adapt_recovered_after / 10;
        CHECK(res->adapt_mean_mm[k] <= 1.3 * res->adapt_pre_mm);
    }
    printf("test_exp_adapt: %.1f mm before the change, %.1f right after, %.1f / %.1f after 10 / "
           "20 trials; recovered after %d\n",
           res->adapt_pre_mm, res->adapt_mean_mm[0], res->adapt_mean_mm[1],
           res->adapt_mean_mm[2], res->adapt_recovered_after);

    r.wall_s = 1.0;
    CHECK_EQ(exp_write_results_json(&o, &r), 0);
    char cmd[4 * EXP_PATH_MAX];
    snprintf(cmd, sizeof cmd,
             "%s " DR_SOURCE_DIR "/tools/experiment/validate.py " DR_SOURCE_DIR
             "/tools/experiment/results.schema.json %s/results.json",
             DR_TEST_PYTHON, out);
    CHECK_EQ(system(cmd), 0);
    snprintf(cmd, sizeof cmd,
             "%s -c \"import json,sys; a=json.load(open('%s/results.json'))['adaptation']; "
             "sys.exit(0 if a and a['link']=='forearm' and abs(a['scale']-1.1)<1e-9 and "
             "a['at_trial']==10 and len(a['curve'])==3 and 'recovered_after_trials' in a else 1)\"",
             DR_TEST_PYTHON, out);
    CHECK_EQ(system(cmd), 0);
    test_detector_speeds_recovery();
    return dr_test_end();
}
