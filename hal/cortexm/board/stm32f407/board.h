/* board.h: devreach's STM32F407 reference board (an STM32F4-Discovery-class board with a CAN
 * transceiver on CAN1, PB8 = CAN1_RX, PB9 = CAN1_TX, alternate function 9).
 *
 * Clocks: HSE 8 MHz -> PLL (M 8, N 336, P 2) -> SYSCLK 168 MHz, AHB 168 MHz, APB1 42 MHz
 * (CAN), APB2 84 MHz, flash 5 wait states. If HSE does not start, HSI 16 MHz -> PLL (M 16)
 * gives the same frequencies. */
#ifndef HAL_CM_BOARD_STM32F407_H
#define HAL_CM_BOARD_STM32F407_H

#include <stdint.h>

#define DR_BOARD_SYSCLK_HZ 168000000u
#define DR_BOARD_APB1_HZ 42000000u

/* Clock tree as above. Returns SYSCLK in Hz: DR_BOARD_SYSCLK_HZ, or 16 MHz (HSI, no PLL)
 * when the PLL did not lock. APB1 = SYSCLK / 4 either way. */
uint32_t dr_board_clock_init(void);

/* GPIOB 8/9 to CAN1 (AF9), CAN1 clock on and reset released. */
void dr_board_can_pins(void);

/* Enable the CAN1 RX0 interrupt in the NVIC (priority 5 of 16, below SysTick). */
void dr_board_can_irq_enable(void);

/* CAN1 FIFO 0 interrupt (vector table entry, defined by the board's main). */
void CAN1_RX0_IRQHandler(void);

#endif
