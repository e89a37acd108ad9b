/* test_exp_cfg.c: the experiment's flags and learner configuration (tools/experiment/exp_cfg.c,
 * exp_cli.c): defaults, the paper's learner, key=value lists and files, bad input named. */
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

int main(void)
{
    static exp_opts_t o;
    char err[256];

    /* Defaults: Table 1's checkpoints, one seed, 10 reaches, devreach's learner. */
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

    /* --trials alone keeps the default checkpoints below it and adds it. */
    CHECK_EQ(parse(&o, "--trials", "60", NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 3);
    CHECK_EQ(o.checkpoints[2], 60);
    CHECK_EQ(parse(&o, "--trials=20", NULL, NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 2);
    CHECK_EQ(o.checkpoints[1], 20);
    CHECK_EQ(o.trials, 20);

    /* --checkpoints: sorted, 0 added, duplicates dropped; trials follow the last. */
    CHECK_EQ(parse(&o, "--checkpoints", "30,10,10", NULL, NULL), 0);
    CHECK_EQ(o.n_checkpoints, 3);
    CHECK_EQ(o.checkpoints[0], 0);
    CHECK_EQ(o.checkpoints[1], 10);
    CHECK_EQ(o.checkpoints[2], 30);
    CHECK_EQ(o.trials, 30);
    CHECK_EQ(parse(&o, "--checkpoints", "30", "--trials", "10"), -1); /* trials below it */

    /* Seeds: lists and ranges. */
    CHECK_EQ(parse(&o, "--seeds", "1-3,7", NULL, NULL), 0);
    CHECK_EQ(o.n_seeds, 4);
    CHECK_EQ(o.seeds[2], 3);
    CHECK_EQ(o.seeds[3], 7);
    CHECK_EQ(parse(&o, "--seeds", "0", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--seeds", "3-1", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--seeds", "x", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--seeds", "1-100", NULL, NULL), -1); /* more than EXP_MAX_SEEDS */

    /* Bad flags and values give -1, --help gives 1. */
    CHECK_EQ(parse(&o, "--bogus", NULL, NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--trials", NULL, NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--trials", "-5", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--reaches", "0", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--plant", "/nonexistent/plant.ini", NULL, NULL), -1);
    CHECK_EQ(parse(&o, "--compare=1", NULL, NULL, NULL), -1);

    /* The paper's learner. */
    CHECK_EQ(parse(&o, "--paper", NULL, NULL, NULL), 0);
    CHECK(strcmp(o.learner.name, "paper") == 0);
    CHECK_EQ(o.learner.grid_pan, 16);
    CHECK_EQ(o.learner.grid_tilt, 16);
    CHECK_EQ(o.learner.readout, EXP_READOUT_NEAREST);
    CHECK_NEAR(o.learner.noise, 0.1, 1e-12);
    CHECK_NEAR(o.learner.lr_floor, 0.0, 1e-12);

    /* Inline key=value lists; a changed preset becomes "custom". */
    exp_learner_t l;
    exp_learner_default(&l);
    CHECK_EQ(exp_learner_parse(&l, "grid=24x20, readout=bilinear ,lr_floor=0.05;noise=0.2", err,
                               sizeof err),
             0);
    CHECK_EQ(l.grid_pan, 24);
    CHECK_EQ(l.grid_tilt, 20);
    CHECK_EQ(l.readout, EXP_READOUT_BILINEAR);
    CHECK_NEAR(l.lr_floor, 0.05, 1e-12);
    CHECK_NEAR(l.noise, 0.2, 1e-12);
    CHECK(strcmp(l.name, "custom") == 0);
    CHECK_EQ(exp_learner_parse(&l, "learner=paper", err, sizeof err), 0);
    CHECK(strcmp(l.name, "paper") == 0);
    CHECK_EQ(exp_learner_parse(&l, "grid=8", err, sizeof err), 0);
    CHECK_EQ(l.grid_pan, 8);
    CHECK_EQ(l.grid_tilt, 8);

    /* Bad keys and values are named and leave the learner as it was. */
    exp_learner_default(&l);
    CHECK_EQ(exp_learner_parse(&l, "grid=99x99", err, sizeof err), -1);
    CHECK(strstr(err, "grid") != NULL);
    CHECK_EQ(exp_learner_parse(&l, "readout=cubic", err, sizeof err), -1);
    CHECK(strstr(err, "cubic") != NULL);
    CHECK_EQ(exp_learner_parse(&l, "noise=1.5", err, sizeof err), -1);
    CHECK(strstr(err, "noise") != NULL);
    CHECK_EQ(exp_learner_parse(&l, "grid=8,colour=red", err, sizeof err), -1);
    CHECK(strstr(err, "colour") != NULL);
    CHECK_EQ(exp_learner_parse(&l, "lr_floor=nan", err, sizeof err), -1);
    CHECK_EQ(l.grid_pan, 32); /* unchanged after the failures */
    CHECK(strcmp(l.name, "devreach") == 0);

    /* A file of key=value lines with comments; errors name the line. */
    char path[] = "/tmp/test_exp_cfg_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    if (fd >= 0) {
        FILE *f = fdopen(fd, "w");
        fprintf(f, "# the paper's learner on a finer grid\nlearner = paper\n\ngrid = 20x20  # "
                   "finer\n");
        fclose(f);
        exp_learner_default(&l);
        CHECK_EQ(exp_learner_parse(&l, path, err, sizeof err), 0);
        CHECK_EQ(l.grid_pan, 20);
        CHECK_EQ(l.readout, EXP_READOUT_NEAREST);
        f = fopen(path, "w");
        fprintf(f, "grid = 20x20\nspread_gain 0.2\n");
        fclose(f);
        CHECK_EQ(exp_learner_parse(&l, path, err, sizeof err), -1);
        CHECK(strstr(err, "line 2") != NULL);
        remove(path);
    }
    CHECK_EQ(exp_learner_parse(&l, "/nonexistent/learner.cfg", err, sizeof err), -1);

    /* The learner files shipped in tools/experiment/learners/. */
    exp_learner_t ref;
    exp_learner_paper(&ref);
    exp_learner_default(&l);
    CHECK_EQ(exp_learner_parse(&l, DR_SOURCE_DIR "/tools/experiment/learners/paper.cfg", err,
                               sizeof err),
             0);
    CHECK(memcmp(&l, &ref, sizeof l) == 0);
    exp_learner_default(&ref);
    exp_learner_paper(&l);
    CHECK_EQ(exp_learner_parse(&l, DR_SOURCE_DIR "/tools/experiment/learners/devreach.cfg", err,
                               sizeof err),
             0);
    CHECK(memcmp(&l, &ref, sizeof l) == 0); /* the file spells out the default */

    /* --change-body */
    exp_change_t c;
    memset(&c, 0, sizeof c);
    CHECK_EQ(exp_change_parse(&c, "forearm=1.1@134", err, sizeof err), 0);
    CHECK_EQ(c.enabled, 1);
    CHECK_EQ(c.link, 1);
    CHECK_NEAR(c.scale, 1.1, 1e-12);
    CHECK_EQ(c.at_trial, 134);
    CHECK_EQ(exp_change_parse(&c, "upperarm=0.9@0", err, sizeof err), 0);
    CHECK_EQ(c.link, 0);
    CHECK_EQ(exp_change_parse(&c, "hand=1.1@10", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "forearm=5@10", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "forearm=1.1", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "forearm=1.1@-3", err, sizeof err), -1);
    CHECK_EQ(parse(&o, "--trials", "20", "--change-body", "forearm=1.1@10"), -1);
    CHECK_EQ(parse(&o, "--trials", "20", "--change-body", "forearm=1.1@30"), 0);
    CHECK_EQ(parse(&o, "--trials", "20", "--change-body", "forearm=1.1@20"), 0);
    CHECK_EQ(o.change.enabled, 1);

    /* Statistics: mean and sample s.d. */
    exp_acc_t a;
    exp_acc_reset(&a);
    CHECK_NEAR(exp_acc_mean(&a), 0.0, 0.0);
    exp_acc_add(&a, 2.0);
    exp_acc_add(&a, 4.0);
    exp_acc_add(&a, 9.0);
    CHECK_NEAR(exp_acc_mean(&a), 5.0, 1e-12);
    CHECK_NEAR(exp_acc_sd(&a), 3.605551275463989, 1e-9); /* sqrt(((-3)^2+1+16)/2) */
    return dr_test_end();
}
