/* clock.h: the clock contract: monotonic microseconds and a wait for the next tick.
 * Ports: hal/linux/clock_posix.c (CLOCK_MONOTONIC), hal/inproc/clock_sim.c (simulated time,
 * advanced by the lockstep loop), hal/cortexm (SysTick). */
#ifndef HAL_CLOCK_H
#define HAL_CLOCK_H

#include "common/fixed.h"
#include "hal/status.h"

typedef struct hal_clock_ops {
    /* Monotonic time in microseconds (wraps at 2^32). */
    dr_us_t (*now_us)(void *ctx);
    /* Block until now_us() >= t_us (wrap-safe). Ports without blocking return HAL_ENOSYS.
     * Only executables call this; the firmware core never blocks. */
    int (*wait_until)(void *ctx, dr_us_t t_us);
} hal_clock_ops_t;

typedef struct hal_clock {
    const hal_clock_ops_t *ops;
    void *ctx;
} hal_clock_t;

/* Monotonic microseconds. */
static inline dr_us_t hal_clock_now_us(hal_clock_t *c)
{
    return c->ops->now_us(c->ctx);
}
/* Wait until t_us (executables only). */
static inline int hal_clock_wait_until(hal_clock_t *c, dr_us_t t_us)
{
    return c->ops->wait_until ? c->ops->wait_until(c->ctx, t_us) : HAL_ENOSYS;
}

#endif
