/* clock_sim.h: hal/inproc's simulated clock: time is what the lockstep loop sets. wait_until
 * jumps the time forward (never back), so an executable written for real time runs as fast as
 * the CPU allows. */
#ifndef HAL_INPROC_CLOCK_SIM_H
#define HAL_INPROC_CLOCK_SIM_H

#include "hal/clock.h"

typedef struct {
    dr_us_t now_us;
    hal_clock_t clock; /* ops + ctx = this object */
} hal_clock_sim_t;

/* Start at start_us; returns &c->clock. */
hal_clock_t *hal_clock_sim_init(hal_clock_sim_t *c, dr_us_t start_us);
/* Set the time (the lockstep loop). */
void hal_clock_sim_set(hal_clock_sim_t *c, dr_us_t now_us);
/* Advance the time by dt_us. */
void hal_clock_sim_advance(hal_clock_sim_t *c, uint32_t dt_us);

#endif
