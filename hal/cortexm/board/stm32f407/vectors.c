/* vectors.c: the STM32F405/407 vector table (16 system vectors + 82 IRQs, RM0090 table 61).
 * devreach uses SysTick (the control tick) and CAN1_RX0 (IRQ 20, bxCAN FIFO 0); every other
 * vector is the weak default handler (crt.c), which spins: a fault leaves the drivers without
 * torque set-points, and the ODrive watchdog then disarms them. */
#include "hal/cortexm/board/stm32f407/board.h"
#include "hal/cortexm/crt.h"

#define N_IRQ 82
#define D hal_cm_default_handler

typedef HAL_CM_VECTOR_TABLE_T(N_IRQ) vector_table_t;

__attribute__((section(".isr_vector"), used)) static const vector_table_t vectors = {
    &_estack,
    {
        HAL_CM_SYSTEM_VECTORS,
        /* IRQ 0..19 */
        D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D,
        /* IRQ 20 CAN1_RX0, 21 CAN1_RX1, 22 CAN1_SCE, 23.. */
        CAN1_RX0_IRQHandler, D, D, D, D, D, D, D, D, D,
        /* IRQ 30..81 (52 entries) */
        D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D,
        D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D,
    },
};
