/* clock_posix.c: CLOCK_MONOTONIC clock (see clock_posix.h). */
#include "hal/linux/clock_posix.h"

#include <errno.h>
#include <time.h>

int64_t hal_clock_posix_now_us64(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

dr_us_t hal_clock_posix_now_us(void)
{
    return (dr_us_t)(uint64_t)hal_clock_posix_now_us64();
}

static dr_us_t posix_now(void *ctx)
{
    (void)ctx;
    return hal_clock_posix_now_us();
}

/* target64 = now64 + (t - now32) when that is in the future (wrap-safe); sleep until it. */
static int posix_wait_until(void *ctx, dr_us_t t_us)
{
    (void)ctx;
    int64_t now64 = hal_clock_posix_now_us64();
    int32_t d = (int32_t)(t_us - (dr_us_t)(uint64_t)now64);
    if (d <= 0)
        return HAL_OK;
    int64_t target = now64 + d;
    struct timespec ts = {(time_t)(target / 1000000), (long)(target % 1000000) * 1000};
    int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, 0);
    return rc == 0 ? HAL_OK : (rc == EINTR ? HAL_EAGAIN : HAL_EIO);
}

static const hal_clock_ops_t g_posix_ops = {.now_us = posix_now, .wait_until = posix_wait_until};
static hal_clock_t g_posix_clock = {&g_posix_ops, 0};

hal_clock_t *hal_clock_posix(void)
{
    return &g_posix_clock;
}
