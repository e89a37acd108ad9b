/* test_exp_headnode.c: `devreach experiment --head node` (tools/experiment/exp_headnode.c):
 * devreach-head's node in the experiment's loop instead of the built-in retina, the simulator's
 * rendered images (sim/render.c) on an LCM image channel.
 *   - a short run in-process (memq://, 160x120 images): every evaluation reach is measured,
 *     the error falls from the reflex-only map after 16 trials, results.json says "head":
 *     "node" and matches the schema;
 *   - lockstep: the same tiny run with the devreach-head program as a child process on udpm
 *     gives the same reaches, byte for byte, as the in-process node on memq;
 *   - the flags: --head with --direct, an unknown head, a bad --head-lcm exit 2. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "tests/testlib.h"
#include "tools/experiment/exp.h"

static exp_opts_t o;
static exp_run_t r;

static int sh(const char *cmd)
{
    int st = system(cmd);
    return st == -1 ? -1 : (st >> 8) & 0xff;
}

int main(void)
{
    const char *out = DR_TEST_OUT;
    /* 160x120 images: a quarter of the default's rendering and vision (a debug build) */
    char *argv[] = {"devreach-experiment", "--head", "node", "--head-size", "160x120",
                    "--trials", "16", "--checkpoints", "0,16", "--reaches", "3", "--out",
                    (char *)out, "--no-plots", "--no-track", "--no-compare", "--no-oracle",
                    "--no-progress", "--quiet", NULL};
    int argc = (int)(sizeof argv / sizeof argv[0]) - 1;
    CHECK_EQ(exp_cli_parse(&o, argc, argv, stderr), 0);
    CHECK_EQ(o.head, EXP_HEAD_NODE);
    char sub[EXP_PATH_MAX], cmd[4 * EXP_PATH_MAX];
    snprintf(sub, sizeof sub, "%s/csv", out);
    CHECK_EQ(exp_mkdirs(sub), 0);
    CHECK_EQ(exp_run_inproc(&o, &r), 0);
    CHECK_EQ(r.n_results, 1);
    const exp_result_t *res = &r.results[0];
    CHECK_EQ(res->head_node, 1);
    CHECK_EQ(res->n_checkpoints, 2);
    CHECK_EQ(res->checkpoints[0].all.n, 9);
    CHECK_EQ(res->checkpoints[1].all.n, 9);
    CHECK_EQ(res->checkpoints[1].missing, 0);
    double e0 = exp_acc_mean(&res->checkpoints[0].all);
    double e1 = exp_acc_mean(&res->checkpoints[1].all);
    printf("test_exp_headnode: devreach-head in the loop: %.1f mm before training, %.1f mm "
           "after 16 trials\n", e0, e1);
    CHECK(e0 > 0.0);
    CHECK(e1 < e0); /* it learns with the node's fixations */
    CHECK(res->train_miss.n >= 16);
    r.wall_s = 1.0;
    CHECK_EQ(exp_write_results_json(&o, &r), 0);
    snprintf(cmd, sizeof cmd, "grep -q '\"head\": \"node\"' %s/results.json", out);
    CHECK_EQ(sh(cmd), 0);
    snprintf(cmd, sizeof cmd,
             "%s " DR_SOURCE_DIR "/tools/experiment/validate.py " DR_SOURCE_DIR
             "/tools/experiment/results.schema.json %s/results.json",
             DR_TEST_PYTHON, out);
    CHECK_EQ(sh(cmd), 0);

    /* memq (in-process node) and udpm (the devreach-head program) give the same reaches */
    const char *tiny = "--head node --head-size 160x120 --trials 2 --checkpoints 2 --reaches 1 "
                       "--no-plots --no-track --no-compare --no-oracle --no-progress --quiet";
    snprintf(cmd, sizeof cmd, "%s %s --out %s/memq", DR_TEST_EXE, tiny, out);
    CHECK_EQ(sh(cmd), 0);
    int port = 7700 + (int)(getpid() % 250); /* not the default group's port: no crosstalk */
    snprintf(cmd, sizeof cmd,
             "%s %s --head-lcm 'udpm://239.255.76.68:%d?ttl=0&recv_buf_size=8388608' "
             "--out %s/udpm",
             DR_TEST_EXE, tiny, port, out);
    int rc = sh(cmd);
    if (rc != 0)
        printf("test_exp_headnode: the udpm run failed (%d): is multicast on loopback off?\n",
               rc);
    CHECK_EQ(rc, 0);
    snprintf(cmd, sizeof cmd, "cmp %s/memq/csv/reaches.csv %s/udpm/csv/reaches.csv", out, out);
    CHECK_EQ(sh(cmd), 0);
    snprintf(cmd, sizeof cmd, "test $(wc -l < %s/memq/csv/reaches.csv) -ge 4", out);
    CHECK_EQ(sh(cmd), 0);

    /* flags */
    snprintf(cmd, sizeof cmd, "%s --head node --direct --out %s/x 2>/dev/null", DR_TEST_EXE, out);
    CHECK_EQ(sh(cmd), 2);
    snprintf(cmd, sizeof cmd, "%s --head eye --out %s/x 2>/dev/null", DR_TEST_EXE, out);
    CHECK_EQ(sh(cmd), 2);
    snprintf(cmd, sizeof cmd, "%s --head node --head-lcm tcpq://x --out %s/x 2>/dev/null",
             DR_TEST_EXE, out);
    CHECK_EQ(sh(cmd), 2);
    snprintf(cmd, sizeof cmd, "%s --head node --head-size 8x8 --out %s/x 2>/dev/null",
             DR_TEST_EXE, out);
    CHECK_EQ(sh(cmd), 2);
    return dr_test_end();
}
