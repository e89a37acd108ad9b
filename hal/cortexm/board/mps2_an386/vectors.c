/* vectors.c: the vector table of the QEMU mps2-an386 images (16 system vectors + 32 IRQs).
 * A fault prints its vector number over semihosting and exits with status 1, so a crash in a
 * target test fails the test instead of hanging it. */
#include "hal/cortexm/board/mps2_an386/mps2.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/semihost.h"

#define N_IRQ 32
#define D hal_cm_default_handler

typedef HAL_CM_VECTOR_TABLE_T(N_IRQ) vector_table_t;

__attribute__((section(".isr_vector"), used)) static const vector_table_t vectors = {
    &_estack,
    {
        HAL_CM_SYSTEM_VECTORS,
        D, D, D, D, D, D, D, D,
        D, D, D, D, D, D, D, D,
        D, D, D, D, D, D, D, D,
        D, D, D, D, D, D, D, D,
    },
};

void hal_cm_fault_hook(uint32_t ipsr)
{
    static const char hex[] = "0123456789abcdef";
    char msg[] = "FAULT vector 0x000\n";
    msg[15] = hex[(ipsr >> 8) & 0xFu];
    msg[16] = hex[(ipsr >> 4) & 0xFu];
    msg[17] = hex[ipsr & 0xFu];
    hal_sh_puts(msg);
    hal_sh_exit(1);
}

/* CMSDK APB timer 0 (0x40000000) on the 25 MHz SYSCLK, free-running down from 2^32 - 1. */
#define TIMER0_CTRL (*(volatile uint32_t *)0x40000000u)
#define TIMER0_VALUE (*(volatile uint32_t *)0x40000004u)
#define TIMER0_RELOAD (*(volatile uint32_t *)0x40000008u)

void dr_mps2_timer_start(void)
{
    TIMER0_CTRL = 0u;
    TIMER0_RELOAD = 0xFFFFFFFFu;
    TIMER0_VALUE = 0xFFFFFFFFu;
    TIMER0_CTRL = 1u;
}

uint32_t dr_mps2_timer_ticks(void)
{
    return 0xFFFFFFFFu - TIMER0_VALUE;
}
