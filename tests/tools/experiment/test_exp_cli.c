/* test_exp_cli.c: the experiment's command line (tools/experiment/exp_cli.c): defaults,
 * --trials and --checkpoints, seed lists, the paper's learner, --change-body against the
 * protocol's end, bad flags and values refused. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testlib.h"
#include "tools/experiment/exp.h"

static int parse(exp_opts_t *o, const char *a1, const char *a2, const char *a3, const char *a4)
{
    char *argv[6] = {(char *)"devreach-experiment", (char *)a1, (char *)a2, (char *)a3,
                     (char *)a4, NULL};
    int argc = 1;
    while (argc < 5 && argv[argc])
        argc++;
    FILE *devnull = fopen("/dev/null", "w");
    int rc = exp_cli_parse(o, argc, argv, devnull ? devnull : stderr);
    if (devnull)
        fclose(devnull);
    return rc;
}

/* Defaults: Table 1's checkpoints, one seed, 10 reaches, devreach's learner. */
static void defaults(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, NULL, NULL, NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 3);
    CHECK_EQ(o.checkpoints[0], 0);
    CHECK_EQ(o.checkpoints[1], 51);
    CHECK_EQ(o.checkpoints[2], 134);
    CHECK_EQ(o.trials, 134);
    CHECK_EQ(o.n_seeds, 1);
    CHECK_EQ(o.seeds[0], 1);
    CHECK_EQ(o.reaches, 10);
    CHECK(strcmp(o.out, "out/experiment") == 0);
    CHECK(strcmp(o.learner.name, "devreach") == 0);
    CHECK_EQ(o.compare, 1);
    CHECK_EQ(parse(&o, "--no-compare", NULL, NULL, NULL), 0);
    CHECK_EQ(o.compare, 0);
}

/* --trials alone keeps the default checkpoints below it and adds it. */
static void trials_add_a_checkpoint(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, "--trials", "60", NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 3);
    CHECK_EQ(o.checkpoints[2], 60);
    CHECK_EQ(parse(&o, "--trials=20", NULL, NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 2);
    CHECK_EQ(o.checkpoints[1], 20);
    CHECK_EQ(o.trials, 20);
}

/* --checkpoints: sorted, 0 added, duplicates dropped; trials follow the last. */
static void checkpoints_sorted(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, "--checkpoints", "30,10,10", NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 3);
    CHECK_EQ(o.checkpoints[0], 0);
    CHECK_EQ(o.checkpoints[1], 10);
    CHECK_EQ(o.checkpoints[2], 30);
    CHECK_EQ(o.trials, 30);
    CHECK_EQ(parse(&o, "--checkpoints", "30", "--trials", "10"), -1); /* trials below it */
}

/* Seeds: lists and ranges. */
static void seeds_lists_and_ranges(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, "--seeds", "1-3,7", NULL, NULL), 0);
    CHECK_EQ(o.n_seeds, 4);
    CHECK_EQ(o.seeds[2], 3);
    CHECK_EQ(o.seeds[3], 7);
    CHECK_EQ(parse(&o, "--seeds", "0", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--seeds", "3-1", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--seeds", "x", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--seeds", "1-100", NULL, NULL), -1); /* more than EXP_MAX_SEEDS */
}

/* Bad flags and values give -1, --help gives 1. */
static void bad_flags(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, "--bogus", NULL, NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--trials", NULL, NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--trials", "-5", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--reaches", "0", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--plant", "/nonexistent/plant.ini", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--compare=1", NULL, NULL, NULL), -1);
}

/* The paper's learner. */
static void paper_learner(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, "--paper", NULL, NULL, NULL), 0);
    CHECK(strcmp(o.learner.name, "paper") == 0);
    CHECK_EQ(o.learner.grid_pan, 16);
    CHECK_EQ(o.learner.grid_tilt, 16);
    CHECK_EQ(o.learner.readout, EXP_READOUT_NEAREST);
    CHECK_NEAR(o.learner.noise, 0.1, 1e-12);
    CHECK_NEAR(o.learner.lr_floor, 0.0, 1e-12);
}

/* --change-body must come at or after the protocol's last trial. */
static void change_body_after_protocol(void)
{
    static exp_opts_t o;
    CHECK_EQ(parse(&o, "--trials", "20", "--change-body", "forearm=1.1@10"), -1);
    CHECK_EQ(parse(&o, "--trials", "20", "--change-body", "forearm=1.1@30"), 0);
    CHECK_EQ(parse(&o, "--trials", "20", "--change-body", "forearm=1.1@20"), 0);
    CHECK_EQ(o.change.enabled, 1);
}

int main(void)
{
    DR_RUN(defaults);
    DR_RUN(trials_add_a_checkpoint);
    DR_RUN(checkpoints_sorted);
    DR_RUN(seeds_lists_and_ranges);
    DR_RUN(bad_flags);
    DR_RUN(paper_learner);
    DR_RUN(change_body_after_protocol);
    return dr_test_end();
}
