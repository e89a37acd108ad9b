/* test_exp_learner.c: tools/experiment/exp_learner.c: a learner's grid, read-out, rate floor,
 * noise and spreading land in the firmware's configuration (Q16 where fixed point), and the
 * default and paper learners give configurations the firmware accepts. */
#include "firmware/core.h"
#include "common/fixed_host.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_learner.h"

static void settings_applied(void)
{
    exp_learner_t l;
    exp_learner_default(&l);
    l.grid_pan = 24;
    l.grid_tilt = 12;
    l.readout = EXP_READOUT_BILINEAR;
    l.lr_floor = 0.25;
    l.noise = 0.05;
    l.spread_gain = 0.5;
    l.spread_sigma = 2.0;
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    exp_apply_learner(&cfg, &l);
    CHECK_EQ(cfg.map.n_pan, 24);
    CHECK_EQ(cfg.map.n_tilt, 12);
    CHECK_EQ(cfg.map.readout, DR_READOUT_BILINEAR);
    CHECK_EQ(cfg.map.lr_floor, dr_q16_of_double(0.25));
    CHECK_EQ(cfg.learn.noise_amp, dr_q16_of_double(0.05));
    CHECK_EQ(cfg.map.spread_gain, dr_q16_of_double(0.5));
    CHECK_EQ(cfg.map.spread_sigma, dr_q16_of_double(2.0));
}

static void presets_accepted(void)
{
    exp_learner_t l;
    dr_core_cfg_t cfg;
    exp_learner_default(&l);
    dr_core_cfg_default(&cfg);
    exp_apply_learner(&cfg, &l);
    CHECK_EQ(dr_core_cfg_check(&cfg), 0);
    exp_learner_paper(&l);
    dr_core_cfg_default(&cfg);
    exp_apply_learner(&cfg, &l);
    CHECK_EQ(dr_core_cfg_check(&cfg), 0);
    CHECK_EQ(cfg.map.n_pan, 16);
    CHECK_EQ(cfg.map.lr_floor, 0);
}

int main(void)
{
    DR_RUN(settings_applied);
    DR_RUN(presets_accepted);
    return dr_test_end();
}
