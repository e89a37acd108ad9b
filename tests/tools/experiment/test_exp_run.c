/* test_exp_run.c: a short end-to-end run of the experiment (tools/experiment/exp_run.c): the
 * firmware on the simulated arm, 20 training trials, evaluations after 0 and 20 trials (3
 * targets x 3 reaches) and the oracle floor. Asserts that the error falls from the reflex-only
 * map, that results.json matches results.schema.json (and that the validator does reject a
 * broken document), and that the CSVs for the plots were written. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testlib.h"
#include "tools/experiment/exp.h"

static exp_opts_t o;
static exp_run_t r;

static long file_lines(const char *dir, const char *name)
{
    char path[EXP_PATH_MAX];
    snprintf(path, sizeof path, "%s/csv/%s", dir, name);
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    long n = 0;
    int ch;
    while ((ch = fgetc(f)) != EOF)
        n += ch == '\n';
    fclose(f);
    return n;
}

static int sh(const char *fmt, const char *a, const char *b, const char *c)
{
    char cmd[4 * EXP_PATH_MAX];
    snprintf(cmd, sizeof cmd, fmt, a, b, c);
    int st = system(cmd);
    return st == -1 ? -1 : (st >> 8) & 0xff;
}

int main(void)
{
    const char *out = DR_TEST_OUT;
    char *argv[] = {"devreach-experiment", "--trials", "20", "--checkpoints", "0,20",
                    "--reaches", "3", "--out", (char *)out, "--no-plots", "--no-track", "--no-compare",
                    "--no-progress", "--quiet", NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    CHECK_EQ(exp_cli_parse(&o, argc, argv, stderr), 0);
    char sub[EXP_PATH_MAX];
    snprintf(sub, sizeof sub, "%s/csv", out);
    CHECK_EQ(exp_mkdirs(sub), 0);
    CHECK_EQ(exp_run_inproc(&o, &r), 0);
    CHECK_EQ(r.n_results, 1);
    const exp_result_t *res = &r.results[0];
    CHECK_EQ(res->n_checkpoints, 2);
    CHECK_EQ(res->checkpoints[0].trials, 0);
    CHECK_EQ(res->checkpoints[1].trials, 20);
    CHECK_EQ(res->checkpoints[0].all.n, 9);
    CHECK_EQ(res->checkpoints[1].all.n, 9);
    for (int t = 0; t < EXP_N_TARGETS; t++)
        CHECK_EQ(res->checkpoints[1].per_target[t].n, 3);
    double e0 = exp_acc_mean(&res->checkpoints[0].all);
    double e1 = exp_acc_mean(&res->checkpoints[1].all);
    printf("test_exp_run: error %.1f mm before training, %.1f mm after 20 trials, oracle %.1f mm\n",
           e0, e1, exp_acc_mean(&res->oracle.all));
    CHECK(e0 > 0.0);
    CHECK(e1 < e0); /* learning helps: the error falls from the reflex-only map */
    CHECK(res->has_oracle);
    CHECK(exp_acc_mean(&res->oracle.all) > 0.0);
    CHECK(exp_acc_mean(&res->oracle.all) < e0);
    CHECK(res->train_miss.n >= 20);

    r.wall_s = 1.0;
    CHECK_EQ(exp_write_results_json(&o, &r), 0);
    CHECK_EQ(exp_write_table(&o, &r, NULL), 0);
    /* results.json against the schema, with the project's validator */
    const char *py = DR_TEST_PYTHON;
    CHECK_EQ(sh("%s " DR_SOURCE_DIR "/tools/experiment/validate.py " DR_SOURCE_DIR
                "/tools/experiment/results.schema.json %s/results.json%s",
                py, out, ""),
             0);
    /* the validator catches a broken document: drop the oracle and make a mean negative */
    CHECK_EQ(sh("%s -c \"import json,sys; d=json.load(open('%s/results.json')); del d['oracle']; "
                "d['checkpoints'][0]['mean_mm']=-1; json.dump(d,open('%s/broken.json','w'))\"",
                py, out, out),
             0);
    CHECK_EQ(sh("%s " DR_SOURCE_DIR "/tools/experiment/validate.py " DR_SOURCE_DIR
                "/tools/experiment/results.schema.json %s/broken.json >/dev/null%s",
                py, out, ""),
             1);
    /* the CSVs the plots are drawn from */
    CHECK(file_lines(out, "reaches.csv") >= 1 + 9 + 9 + 9 + 20);
    long cells = (long)o.learner.grid_pan * o.learner.grid_tilt;
    CHECK(file_lines(out, "map_before.csv") == 1 + cells);
    CHECK(file_lines(out, "map_after.csv") == 1 + cells);
    CHECK(file_lines(out, "basis.csv") > 1);
    CHECK(file_lines(out, "traj.csv") > 10);

    /* lockstep and seeded: the same run again gives the same reaches, byte for byte */
    char out2[EXP_PATH_MAX], cmd_cmp[3 * EXP_PATH_MAX];
    snprintf(out2, sizeof out2, "%s/again", out);
    CHECK_EQ(sh("%s --trials 20 --checkpoints 0,20 --reaches 3 --no-plots --no-track "
                "--no-compare --no-oracle --quiet --out %s%s",
                DR_TEST_EXE, out2, ""),
             0);
    snprintf(cmd_cmp, sizeof cmd_cmp,
             "grep -v ',oracle,' %s/csv/reaches.csv | cmp -s - %s/csv/reaches.csv", out, out2);
    CHECK_EQ(system(cmd_cmp), 0);

    /* the executable: --help exits 0, a bad flag or value 2 with a one-line message, --can on
     * a missing interface (or a kernel without SocketCAN) 1 */
    CHECK_EQ(sh("%s --help >/dev/null%s%s", DR_TEST_EXE, "", ""), 0);
    CHECK_EQ(sh("%s --trials x 2>/dev/null%s%s", DR_TEST_EXE, "", ""), 2);
    CHECK_EQ(sh("%s --map-config readout=cubic 2>/dev/null%s%s", DR_TEST_EXE, "", ""), 2);
    CHECK_EQ(sh("%s --can devreach-no-such0 --out %s/can --quiet 2>/dev/null%s", DR_TEST_EXE,
                out, ""),
             1);
    return dr_test_end();
}
