/* crt.h: the C run-time start of devreach's Cortex-M images (hal/cortexm/crt.c) and the
 * exception handlers every board's vector table names. Handlers not defined by a board or an
 * image are weak aliases of hal_cm_default_handler (which spins, or exits under semihosting in
 * the QEMU images). */
#ifndef HAL_CM_CRT_H
#define HAL_CM_CRT_H

#include <stdint.h>

/* One vector-table entry. */
typedef void (*hal_cm_handler_t)(void);

/* Linker-script symbols (see the board folders' linker scripts). */
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;

/* Reset: copy .data from flash, zero .bss, call main(); spins if main returns. */
void hal_cm_reset_handler(void);
/* What unused vectors run: hal_cm_fault_hook(vector number), then a spin. */
void hal_cm_default_handler(void);
/* Called by the default handler with the active vector number (IPSR); weak, no-op. */
void hal_cm_fault_hook(uint32_t ipsr);

void NMI_Handler(void);
void HardFault_Handler(void);
void MemManage_Handler(void);
void BusFault_Handler(void);
void UsageFault_Handler(void);
void SVC_Handler(void);
void DebugMon_Handler(void);
void PendSV_Handler(void);
void SysTick_Handler(void);

int main(void);

/* A vector table with n_irq IRQs (ARMv7-M): the initial stack pointer, then 15 system vectors
 * (HAL_CM_SYSTEM_VECTORS), then n_irq IRQ handlers. Each board's vectors.c defines one. */
#define HAL_CM_VECTOR_TABLE_T(n_irq)                                                               \
    struct {                                                                                       \
        uint32_t *sp;                                                                              \
        hal_cm_handler_t vec[15 + (n_irq)];                                                        \
    }

/* The 15 system vectors (1 reset .. 15 SysTick; 7-10 and 13 reserved), the same on every
 * board. */
#define HAL_CM_SYSTEM_VECTORS                                                                      \
    hal_cm_reset_handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler,     \
        UsageFault_Handler, 0, 0, 0, 0, SVC_Handler, DebugMon_Handler, 0, PendSV_Handler,          \
        SysTick_Handler

#endif
