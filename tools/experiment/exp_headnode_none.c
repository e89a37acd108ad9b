/* exp_headnode_none.c: `--head node` where exp_headnode.cpp is not linked (a build without
 * OpenCV, or a program that does not link dr_experiment_head): a clear error. Weak: the
 * object library's definitions win where they are linked. */
#include <stdio.h>
#include <string.h>

#include "tools/experiment/exp_headnode.h"

__attribute__((weak)) void exp_headnode_cfg_default(exp_headnode_cfg_t *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->url, sizeof c->url, "memq://");
    c->width = 320;
    c->height = 240;
    c->hfov_deg = 60;
    c->noise = 0.02;
}

__attribute__((weak)) int exp_headnode_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                        uint32_t seed, struct exp_lcm *lcm, const exp_headnode_cfg_t *hc)
{
    (void)be, (void)p, (void)cfg, (void)seed, (void)lcm, (void)hc;
    fprintf(stderr, "devreach-experiment: --head node: this build has no devreach-head "
                    "(OpenCV not found: apt-get install libopencv-dev, then rebuild)\n");
    return -1;
}

__attribute__((weak)) int exp_headnode_available(void)
{
    return 0;
}
