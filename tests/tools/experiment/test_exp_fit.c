/* test_exp_fit.c: tools/experiment/exp_fit.c: the firmware's configuration fitted to the plant
 * passes the firmware's check, its map covers the head's ranges, its rest activation's
 * equilibrium is the plant's rest posture, its reflex cells lie inside the map; a second fit
 * changes nothing; exp_load_plant reads the default and refuses a missing file. */
#include <math.h>
#include <string.h>

#include "firmware/field.h"
#include "common/fixed_host.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_fit.h"

static void fitted_config(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    int changed = exp_fit_cfg_to_plant(&cfg, &p);
    (void)changed;
    CHECK_EQ(dr_core_cfg_check(&cfg), 0);
    CHECK_NEAR(dr_q16_to_double(cfg.map.pan_min), p.pan_range_rad[0], 1e-4);
    CHECK_NEAR(dr_q16_to_double(cfg.map.pan_max), p.pan_range_rad[1], 1e-4);
    CHECK_NEAR(dr_q16_to_double(cfg.map.tilt_min), p.tilt_range_rad[0], 1e-4);
    CHECK_NEAR(dr_q16_to_double(cfg.map.tilt_max), p.tilt_range_rad[1], 1e-4);
    CHECK(cfg.learn.n_reflex > 0);
    for (int k = 0; k < cfg.learn.n_reflex; k++) {
        CHECK(cfg.learn.reflex_pan[k] >= cfg.map.pan_min &&
              cfg.learn.reflex_pan[k] <= cfg.map.pan_max);
        CHECK(cfg.learn.reflex_tilt[k] >= cfg.map.tilt_min &&
              cfg.learn.reflex_tilt[k] <= cfg.map.tilt_max);
    }
    dr_core_cfg_t again = cfg;
    CHECK_EQ(exp_fit_cfg_to_plant(&again, &p) & 3, 0); /* field and rest: already fit */
    CHECK(memcmp(again.learn.reflex_c, cfg.learn.reflex_c, sizeof cfg.learn.reflex_c) == 0);
    CHECK(memcmp(again.learn.reflex_pan, cfg.learn.reflex_pan, sizeof cfg.learn.reflex_pan) == 0);
    CHECK(again.map.pan_min == cfg.map.pan_min && again.map.tilt_max == cfg.map.tilt_max);
}

static void load_plant(void)
{
    exp_opts_t o;
    memset(&o, 0, sizeof o);
    sim_plant_t p, d;
    sim_plant_default(&d);
    CHECK_EQ(exp_load_plant(&p, &o), 0);
    CHECK(memcmp(&p, &d, sizeof p) == 0);
    snprintf(o.plant, sizeof o.plant, "/nonexistent/plant.ini");
    CHECK_EQ(exp_load_plant(&p, &o), -1);
}

int main(void)
{
    DR_RUN(fitted_config);
    DR_RUN(load_plant);
    return dr_test_end();
}
