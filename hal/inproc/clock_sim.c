/* clock_sim.c: simulated time (see clock_sim.h). */
#include "hal/inproc/clock_sim.h"

static dr_us_t sim_now(void *ctx)
{
    return ((hal_clock_sim_t *)ctx)->now_us;
}

static int sim_wait_until(void *ctx, dr_us_t t_us)
{
    hal_clock_sim_t *c = ctx;
    if ((int32_t)(t_us - c->now_us) > 0)
        c->now_us = t_us;
    return HAL_OK;
}

static const hal_clock_ops_t g_sim_clock_ops = {.now_us = sim_now, .wait_until = sim_wait_until};

hal_clock_t *hal_clock_sim_init(hal_clock_sim_t *c, dr_us_t start_us)
{
    c->now_us = start_us;
    c->clock.ops = &g_sim_clock_ops;
    c->clock.ctx = c;
    return &c->clock;
}

void hal_clock_sim_set(hal_clock_sim_t *c, dr_us_t now_us)
{
    c->now_us = now_us;
}

void hal_clock_sim_advance(hal_clock_sim_t *c, uint32_t dt_us)
{
    c->now_us += dt_us;
}
