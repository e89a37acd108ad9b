/* systick.c: SysTick clock and control tick (see systick.h). */
#include "hal/cortexm/systick.h"

#include "hal/cortexm/stm32f4_regs.h"

/* reload = f_core / tick_hz - 1 (24-bit). */
int hal_systick_init(hal_systick_t *t, uint32_t core_hz, uint32_t tick_hz)
{
    if (tick_hz == 0u || core_hz % 1000000u != 0u || 1000000u % tick_hz != 0u ||
        core_hz % tick_hz != 0u || core_hz / tick_hz - 1u > 0xFFFFFFu || core_hz / tick_hz < 2u)
        return HAL_EINVAL;
    t->core_hz = core_hz;
    t->tick_hz = tick_hz;
    t->reload = core_hz / tick_hz - 1u;
    t->us_per_tick = 1000000u / tick_hz;
    t->cycles_per_us = core_hz / 1000000u;
    t->ticks = 0u;
    t->pending = 0u;
    t->overruns = 0u;
    SYST_CSR = 0u;
    SYST_RVR = t->reload;
    SYST_CVR = 0u;
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x40u << 24); /* SysTick priority 4 of 16 */
    /* start without the interrupt, let the counter load RVR, drop a pending tick (an emulator
     * may pend one for the 0 -> reload step), then enable the interrupt */
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_ENABLE;
    for (uint32_t i = 0; i < 1000u && SYST_CVR == 0u; i++) {
    }
    SCB_ICSR = SCB_ICSR_PENDSTCLR;
    t->last_us = 0u;
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
    return HAL_OK;
}

void hal_systick_isr(hal_systick_t *t)
{
    t->ticks = t->ticks + 1u;
    t->pending = t->pending + 1u;
}

/* now = ticks * us_per_tick + (cycles into the period) / cycles_per_us, ticks read around VAL. */
dr_us_t hal_systick_now_us(hal_systick_t *t)
{
    uint32_t a, v, b;
    do {
        a = t->ticks;
        v = SYST_CVR;
        b = t->ticks;
    } while (a != b);
    /* the interrupt (ticks++) comes with the 1 -> 0 step of the counter, which starts a
     * period: VAL then reads 0, reload, reload - 1, ..., 1 (ARMv7-M ARM B3.3) */
    uint32_t cycles = v == 0u ? 0u : t->reload + 1u - v;
    dr_us_t now = a * t->us_per_tick + cycles / t->cycles_per_us;
    /* never backwards: VAL may have wrapped before the interrupt counted the period (interrupt
     * latency, masked interrupts, or QEMU, whose SysTick pends after the reload); hold the last
     * value until the interrupt has run. (The ICSR pending bit is no help: QEMU reports it
     * stale.) */
    if ((int32_t)(now - t->last_us) < 0 && t->last_us - now < t->us_per_tick)
        now = t->last_us;
    t->last_us = now;
    return now;
}

int hal_systick_take(hal_systick_t *t)
{
    uint32_t p;
    __asm__ volatile("cpsid i" ::: "memory");
    p = t->pending;
    t->pending = 0u;
    __asm__ volatile("cpsie i" ::: "memory");
    if (p > 1u)
        t->overruns += p - 1u;
    return p > 0u;
}

static dr_us_t st_now(void *ctx)
{
    return hal_systick_now_us(ctx);
}

static int st_wait_until(void *ctx, dr_us_t t_us)
{
    while ((int32_t)(hal_systick_now_us(ctx) - t_us) < 0)
        __asm__ volatile("wfi");
    return HAL_OK;
}

static const hal_clock_ops_t systick_ops = { .now_us = st_now, .wait_until = st_wait_until };

hal_clock_t hal_systick_clock(hal_systick_t *t)
{
    return (hal_clock_t){ .ops = &systick_ops, .ctx = t };
}
