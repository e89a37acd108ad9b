/* test_exp_can.c: the two-process path of the experiment (tools/experiment/exp_can.c) as far as
 * this host allows: devreach-fw gets the experiment's learner through a file that reads back
 * into the same learner, bit for bit (exp_learner_write / exp_learner_parse: devreach's, the
 * paper's and a custom one with awkward decimals); the shared configuration (exp_can_core_cfg)
 * carries the learner, the plant fit and the noise seed; and --can on an interface that does
 * not exist (or a kernel without SocketCAN) fails cleanly. The two processes themselves run in
 * the hil tests' VM (tests/hil/cases/experiment_can.sh compares their results.json with the
 * in-process one, field by field). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/fixed_host.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_can.h"
#include "tools/experiment/exp_learner.h"

static exp_opts_t o;
static exp_run_t r;

/* The learner's numbers equal (the name aside: a parsed file may call itself "custom"). */
static int same_learner(const exp_learner_t *a, const exp_learner_t *b)
{
    return a->grid_pan == b->grid_pan && a->grid_tilt == b->grid_tilt &&
           a->readout == b->readout && a->lr_floor == b->lr_floor && a->noise == b->noise &&
           a->spread_gain == b->spread_gain && a->spread_sigma == b->spread_sigma &&
           a->adapt == b->adapt && a->adapt_ratio == b->adapt_ratio &&
           a->adapt_thresh == b->adapt_thresh && a->adapt_boost == b->adapt_boost &&
           a->adapt_warmup == b->adapt_warmup && a->adapt_decay == b->adapt_decay &&
           a->adapt_clip == b->adapt_clip && a->adapt_sigma == b->adapt_sigma &&
           a->adapt_radius == b->adapt_radius && a->adapt_sub == b->adapt_sub &&
           a->adapt_sub_dist == b->adapt_sub_dist && a->adapt_sub_min == b->adapt_sub_min &&
           a->adapt_sub_decay == b->adapt_sub_decay;
}

static void round_trip(const exp_learner_t *l, int from_paper)
{
    char path[] = "/tmp/test_exp_can_learner_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    FILE *f = fdopen(fd, "w");
    CHECK(f != NULL);
    CHECK_EQ(exp_learner_write(f, l), 0);
    CHECK_EQ(fclose(f), 0);
    /* devreach-fw starts from devreach's learner (or the paper's with --paper) */
    exp_learner_t back;
    if (from_paper)
        exp_learner_paper(&back);
    else
        exp_learner_default(&back);
    char err[256];
    CHECK_EQ(exp_learner_parse(&back, path, err, sizeof err), 0);
    CHECK(same_learner(&back, l));
    remove(path);
}

int main(void)
{
    exp_learner_t dev, paper, custom;
    exp_learner_default(&dev);
    exp_learner_paper(&paper);
    round_trip(&dev, 0);
    round_trip(&dev, 1);
    round_trip(&paper, 0);
    custom = dev;
    char err[256];
    CHECK_EQ(exp_learner_parse(&custom,
                               "grid=20x24,readout=bilinear,noise=0.123456789012345,"
                               "lr_floor=0.1,spread_sigma=0.7,adapt=off,adapt_decay=3",
                               err, sizeof err),
             0);
    CHECK(!same_learner(&custom, &dev));
    round_trip(&custom, 0);

    /* the configuration both processes make */
    sim_plant_t plant;
    sim_plant_default(&plant);
    static dr_core_cfg_t a, b; /* zeroed padding: memcmp below */
    CHECK_EQ(exp_can_core_cfg(&a, &plant, &custom, 7u), 0);
    CHECK_EQ(a.seed, 7u);
    CHECK_EQ(a.map.n_pan, 20);
    CHECK_EQ(a.map.n_tilt, 24);
    CHECK_EQ(a.learn.noise_amp, dr_q16_of_double(0.123456789012345));
    CHECK_EQ(a.learn.target_rerequest_us, 2000000u);
    CHECK_EQ(exp_can_core_cfg(&b, &plant, &custom, 8u), 0);
    CHECK(a.seed != b.seed);
    b.seed = a.seed;
    CHECK(memcmp(&a, &b, sizeof a) == 0); /* the seed is all that differs */

    char *argv[] = {"devreach-experiment", "--can", "devreach-none0", "--out",
                    "/tmp/test_exp_can_out", "--quiet", NULL};
    CHECK_EQ(exp_cli_parse(&o, 6, argv, stderr), 0);
    CHECK_EQ(o.can_watchdog_s, 120.0);
    CHECK_EQ(exp_run_can(&o, &r), -1);
    return dr_test_end();
}
