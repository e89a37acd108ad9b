/* test_exp_cfg.c: the experiment's learner configuration and body change
 * (tools/experiment/exp_cfg.c): key=value lists and files, the shipped learner files, bad
 * input named and leaving the learner unchanged, --change-body specs. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testlib.h"
#include "tools/experiment/exp.h"

/* Inline key=value lists; a changed preset becomes "custom". */
static void inline_lists(void)
{
    char err[256];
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
}

/* Bad keys and values are named and leave the learner as it was. */
static void bad_keys_named(void)
{
    char err[256];
    exp_learner_t l;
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
}

/* A file of key=value lines with comments; errors name the line. */
static void learner_file(void)
{
    char err[256];
    exp_learner_t l;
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
}

/* The learner files shipped in tools/experiment/learners/. */
static void shipped_learner_files(void)
{
    char err[256];
    exp_learner_t l;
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
}

/* --change-body specs: WHAT=VALUE@TRIALS (links, hand mass, friction, head in mm). */
static void change_body_spec(void)
{
    char err[256];
    exp_change_t c;
    memset(&c, 0, sizeof c);
    CHECK_EQ(exp_change_parse(&c, "forearm=1.1@134", err, sizeof err), 0);
    CHECK_EQ(c.enabled, 1);
    CHECK_EQ(c.link, 1);
    CHECK_NEAR(c.scale, 1.1, 1e-12);
    CHECK_EQ(c.at_trial, 134);
    CHECK_EQ(exp_change_parse(&c, "upperarm=0.9@0", err, sizeof err), 0);
    CHECK_EQ(c.link, 0);
    CHECK_EQ(exp_change_parse(&c, "hand_mass=2@134", err, sizeof err), 0);
    CHECK_EQ(c.link, EXP_CHANGE_HAND);
    CHECK_NEAR(c.scale, 2.0, 1e-12);
    CHECK_EQ(exp_change_parse(&c, "friction=2@134", err, sizeof err), 0);
    CHECK_EQ(c.link, EXP_CHANGE_FRICTION);
    CHECK_EQ(exp_change_parse(&c, "head=50@134", err, sizeof err), 0);
    CHECK_EQ(c.link, EXP_CHANGE_HEAD);
    CHECK_NEAR(c.scale, 50.0, 1e-12);
    CHECK_EQ(exp_change_parse(&c, "head=500@134", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "friction=9@134", err, sizeof err), -1);
    CHECK(strstr(err, "friction") != NULL);
    CHECK_EQ(exp_change_parse(&c, "hand=1.1@10", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "forearm=5@10", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "forearm=1.1", err, sizeof err), -1);
    CHECK_EQ(exp_change_parse(&c, "forearm=1.1@-3", err, sizeof err), -1);
}

int main(void)
{
    DR_RUN(inline_lists);
    DR_RUN(bad_keys_named);
    DR_RUN(learner_file);
    DR_RUN(shipped_learner_files);
    DR_RUN(change_body_spec);
    return dr_test_end();
}
