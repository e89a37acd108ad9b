/* crt.c: C run-time start for the Cortex-M images (see crt.h). */
#include "hal/cortexm/crt.h"

#include <string.h>

/* Copy .data (LMA _sidata -> VMA [_sdata, _edata)), zero [_sbss, _ebss), run main. */
void hal_cm_reset_handler(void)
{
    size_t n_data = (size_t)((uintptr_t)&_edata - (uintptr_t)&_sdata);
    size_t n_bss = (size_t)((uintptr_t)&_ebss - (uintptr_t)&_sbss);
    memcpy(&_sdata, &_sidata, n_data);
    memset(&_sbss, 0, n_bss);
    (void)main();
    for (;;) {
    }
}

__attribute__((weak)) void hal_cm_fault_hook(uint32_t ipsr)
{
    (void)ipsr;
}

void hal_cm_default_handler(void)
{
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    hal_cm_fault_hook(ipsr & 0x1FFu);
    for (;;) {
    }
}

#define WEAK_ALIAS __attribute__((weak, alias("hal_cm_default_handler")))
void NMI_Handler(void) WEAK_ALIAS;
void HardFault_Handler(void) WEAK_ALIAS;
void MemManage_Handler(void) WEAK_ALIAS;
void BusFault_Handler(void) WEAK_ALIAS;
void UsageFault_Handler(void) WEAK_ALIAS;
void SVC_Handler(void) WEAK_ALIAS;
void DebugMon_Handler(void) WEAK_ALIAS;
void PendSV_Handler(void) WEAK_ALIAS;
void SysTick_Handler(void) WEAK_ALIAS;
