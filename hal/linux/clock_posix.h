/* clock_posix.h: hal/linux's clock: CLOCK_MONOTONIC in microseconds (the low 32 bits, like
 * every dr_us_t), and a wait that sleeps with clock_nanosleep(TIMER_ABSTIME). A signal ends
 * the wait early with HAL_EAGAIN, so a loop can notice SIGINT/SIGTERM. */
#ifndef HAL_LINUX_CLOCK_POSIX_H
#define HAL_LINUX_CLOCK_POSIX_H

#include <stdint.h>

#include "hal/clock.h"

/* The port's hal_clock_t (stateless; one for the process). */
hal_clock_t *hal_clock_posix(void);
/* CLOCK_MONOTONIC in us, low 32 bits. */
dr_us_t hal_clock_posix_now_us(void);
/* CLOCK_MONOTONIC in us, 64 bits (for LCM utime). */
int64_t hal_clock_posix_now_us64(void);

#endif
