/* test_exp_out.c: tools/experiment/exp_out.c: results.json and table.md of a run made up here:
 * the checkpoints' means and s.d.s appear in both (JSON to full precision, the table to 0.1 mm
 * beside the paper's row), the oracle floor is reported, the JSON's braces balance, and an
 * unwritable folder is an error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/testlib.h"
#include "tools/experiment/exp.h"

static exp_opts_t g_o;
static exp_run_t g_r; /* large: static */
static char g_dir[] = "/tmp/test_exp_out_XXXXXX";

static char *slurp(const char *name)
{
    char path[EXP_PATH_MAX];
    if (exp_path(path, g_dir, name) != 0)
        return NULL;
    FILE *f = fopen(path, "r");
    if (!f)
        return NULL;
    static char buf[1 << 17];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

/* A run of one learner: checkpoints 0 and 51 with errors {60, 70} and {10, 14}, an oracle. */
static void make_run(void)
{
    char *argv[] = {(char *)"devreach-experiment", (char *)"--no-compare", (char *)"--out",
                    g_dir, (char *)"--checkpoints", (char *)"51", NULL};
    FILE *devnull = fopen("/dev/null", "w");
    CHECK_EQ(exp_cli_parse(&g_o, 6, argv, devnull), 0);
    if (devnull)
        fclose(devnull);
    memset(&g_r, 0, sizeof g_r);
    g_r.n_results = 1;
    exp_result_t *res = &g_r.results[0];
    res->learner = g_o.learner;
    res->n_checkpoints = 2;
    const double e[2][2] = {{60, 70}, {10, 14}};
    for (int k = 0; k < 2; k++) {
        exp_eval_t *ev = &res->checkpoints[k];
        ev->trials = k ? 51 : 0;
        exp_acc_reset(&ev->all);
        for (int t = 0; t < EXP_N_TARGETS; t++)
            exp_acc_reset(&ev->per_target[t]);
        for (int i = 0; i < 2; i++) {
            exp_acc_add(&ev->all, e[k][i]);
            exp_acc_add(&ev->per_target[i], e[k][i]);
        }
        ev->n_seed_means = 1;
        ev->seed_mean_mm[0] = exp_acc_mean(&ev->all);
    }
    res->has_oracle = 1;
    res->oracle = res->checkpoints[1];
    exp_acc_reset(&res->train_miss);
}

static void results_json(void)
{
    CHECK_EQ(exp_write_results_json(&g_o, &g_r), 0);
    const char *j = slurp("results.json");
    CHECK(j != NULL);
    if (!j)
        return;
    CHECK(strstr(j, "\"schema_version\": 1") != NULL);
    CHECK(strstr(j, "\"mode\": \"inproc\"") != NULL);
    CHECK(strstr(j, "\"mean_mm\": 65") != NULL); /* checkpoint 0 */
    CHECK(strstr(j, "\"mean_mm\": 12") != NULL); /* checkpoint 51 and the oracle */
    char sd[32];
    snprintf(sd, sizeof sd, "%g", sqrt(8.0)); /* s.d. of {10, 14} */
    CHECK(strstr(j, sd) != NULL);
    int depth = 0, min_depth = 0;
    for (const char *c = j; *c; c++) {
        depth += (*c == '{' || *c == '[') - (*c == '}' || *c == ']');
        min_depth = depth < min_depth ? depth : min_depth;
    }
    CHECK_EQ(depth, 0);
    CHECK_EQ(min_depth, 0);
}

static void table_md(void)
{
    CHECK_EQ(exp_write_table(&g_o, &g_r, NULL), 0);
    const char *t = slurp("table.md");
    CHECK(t != NULL);
    if (!t)
        return;
    CHECK(strstr(t, "| 0 | 77.8 ± 15.0 | 65.0 ± 7.1 |") != NULL);
    CHECK(strstr(t, "| 51 | 39.5 ± 12.0 | 12.0 ± 2.8 |") != NULL);
    CHECK(strstr(t, "oracle floor") != NULL);
}

static void unwritable_folder(void)
{
    exp_opts_t o = g_o;
    snprintf(o.out, sizeof o.out, "/nonexistent/dir");
    CHECK_EQ(exp_write_results_json(&o, &g_r), -1);
    CHECK_EQ(exp_write_table(&o, &g_r, NULL), -1);
}

int main(void)
{
    CHECK(mkdtemp(g_dir) != NULL);
    make_run();
    DR_RUN(results_json);
    DR_RUN(table_md);
    DR_RUN(unwritable_folder);
    char cmd[EXP_PATH_MAX + 16];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", g_dir);
    return dr_test_end();
}
