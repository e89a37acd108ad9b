/* board.c: clock tree and CAN pins of the STM32F407 reference board (see board.h). */
#include "hal/cortexm/board/stm32f407/board.h"

#include "hal/cortexm/stm32f4_regs.h"

#define SPIN 1000000u

static int wait_bit(volatile uint32_t *reg, uint32_t bit)
{
    for (uint32_t i = 0; i < SPIN; i++)
        if (*reg & bit)
            return 1;
    return 0;
}

/* SYSCLK = f_in / M * N / P = 168 MHz; APB1 = /4, APB2 = /2 (RM0090 section 6.3.2). */
uint32_t dr_board_clock_init(void)
{
    RCC_CR |= RCC_CR_HSION;
    (void)wait_bit(&RCC_CR, RCC_CR_HSIRDY);
    RCC_CR |= RCC_CR_HSEON;
    int hse = wait_bit(&RCC_CR, RCC_CR_HSERDY);
    uint32_t m = hse ? 8u : 16u;
    RCC_APB1ENR |= RCC_APB1ENR_PWR;
    FLASH_ACR = FLASH_ACR_LATENCY_5WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    RCC_CFGR = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2; /* AHB /1, still on HSI */
    RCC_CR &= ~RCC_CR_PLLON;
    /* PLLM [5:0], PLLN [14:6], PLLP [17:16] (0 = /2), PLLSRC [22], PLLQ [27:24] = 7 (48 MHz) */
    RCC_PLLCFGR = m | (336u << 6) | (0u << 16) | (hse ? RCC_PLLCFGR_SRC_HSE : 0u) | (7u << 24);
    RCC_CR |= RCC_CR_PLLON;
    if (!wait_bit(&RCC_CR, RCC_CR_PLLRDY))
        return 16000000u; /* stay on HSI 16 MHz */
    RCC_CFGR = (RCC_CFGR & ~0x3u) | RCC_CFGR_SW_PLL;
    for (uint32_t i = 0; i < SPIN && (RCC_CFGR & RCC_CFGR_SWS_MASK) != RCC_CFGR_SWS_PLL; i++) {
    }
    if (!hse)
        RCC_CR &= ~RCC_CR_HSEON;
    return (RCC_CFGR & RCC_CFGR_SWS_MASK) == RCC_CFGR_SWS_PLL ? DR_BOARD_SYSCLK_HZ : 16000000u;
}

/* PB8/PB9: MODER 10 (AF), AFRH AF9, very high speed, pull-up on RX. */
void dr_board_can_pins(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOB;
    RCC_APB1ENR |= RCC_APB1ENR_CAN1;
    RCC_APB1RSTR |= RCC_APB1ENR_CAN1;
    RCC_APB1RSTR &= ~RCC_APB1ENR_CAN1;
    uint32_t b = GPIOB_BASE;
    GPIO_MODER(b) = (GPIO_MODER(b) & ~(0xFu << 16)) | (0xAu << 16);
    GPIO_OSPEEDR(b) |= 0xFu << 16;
    GPIO_PUPDR(b) = (GPIO_PUPDR(b) & ~(0xFu << 16)) | (0x1u << 16);
    GPIO_AFRH(b) = (GPIO_AFRH(b) & ~0xFFu) | 0x99u;
}

void dr_board_can_irq_enable(void)
{
    NVIC_IPR_BYTE(CAN1_RX0_IRQn) = 0x50u;
    NVIC_ISER(CAN1_RX0_IRQn / 32u) = 1u << (CAN1_RX0_IRQn % 32u);
}
