/* systick.h: hal/clock.h on the Cortex-M SysTick timer, and the control loop's tick.
 *
 * SysTick counts down from reload = f_core / tick_hz - 1 on the processor clock and interrupts
 * at tick_hz (1 kHz by default: the control rate). now_us = ticks * (1e6 / tick_hz) +
 * (cycles since the counter's 1 -> 0 step) / (f_core / 1e6): microseconds, wrapping at 2^32
 * like dr_us_t.
 * f_core must be a whole number of MHz and 1e6 a multiple of tick_hz. */
#ifndef HAL_CM_SYSTICK_H
#define HAL_CM_SYSTICK_H

#include <stdint.h>

#include "hal/clock.h"

typedef struct {
    uint32_t core_hz;           /* processor clock (Hz) */
    uint32_t tick_hz;           /* SysTick interrupt rate (Hz) */
    uint32_t reload;            /* SYST_RVR */
    uint32_t us_per_tick;       /* 1e6 / tick_hz */
    uint32_t cycles_per_us;     /* core_hz / 1e6 */
    volatile uint32_t ticks;    /* interrupts since start (written by the ISR) */
    volatile uint32_t pending;  /* ticks not yet taken by hal_systick_take() */
    uint32_t overruns;          /* ticks lost because the loop was late (> 1 pending) */
    dr_us_t last_us;            /* last time returned (now_us never goes backwards) */
} hal_systick_t;

/* Program SysTick for tick_hz on a core_hz processor clock and enable its interrupt.
 * HAL_OK, or HAL_EINVAL when the rates do not divide as required or reload > 2^24. */
int hal_systick_init(hal_systick_t *t, uint32_t core_hz, uint32_t tick_hz);

/* SysTick_Handler body: ticks++ and pending++. */
void hal_systick_isr(hal_systick_t *t);

/* Microseconds since init (wraps at 2^32), never backwards. Call from one context (the main
 * loop): it keeps the last value returned. */
dr_us_t hal_systick_now_us(hal_systick_t *t);

/* 1 when at least one tick is pending (it is taken, and overruns counted), else 0. */
int hal_systick_take(hal_systick_t *t);

/* A hal_clock_t over t; wait_until sleeps (WFI) between interrupts. */
hal_clock_t hal_systick_clock(hal_systick_t *t);

#endif
