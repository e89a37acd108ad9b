/* stm32f4_regs.h: the few STM32F405/407 and Cortex-M4 registers devreach's port touches
 * (RM0090 rev 19, PM0214). Written out here instead of pulling in CMSIS; names follow the
 * reference manual. Only included by hal/cortexm/ sources built for the target. */
#ifndef HAL_STM32F4_REGS_H
#define HAL_STM32F4_REGS_H

#include <stdint.h>

#define REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

/* ---- Cortex-M4 system control space ---- */
#define SYST_CSR REG32(0xE000E010u)
#define SYST_RVR REG32(0xE000E014u)
#define SYST_CVR REG32(0xE000E018u)
#define SYST_CSR_ENABLE 0x1u
#define SYST_CSR_TICKINT 0x2u
#define SYST_CSR_CLKSOURCE 0x4u
#define SYST_CSR_COUNTFLAG 0x10000u
#define NVIC_ISER(n) REG32(0xE000E100u + 4u * (n))
#define NVIC_ICER(n) REG32(0xE000E180u + 4u * (n))
#define NVIC_IPR_BYTE(irq) (*(volatile uint8_t *)(uintptr_t)(0xE000E400u + (irq)))
#define SCB_ICSR REG32(0xE000ED04u)
#define SCB_ICSR_PENDSTSET 0x04000000u
#define SCB_ICSR_PENDSTCLR 0x02000000u
#define SCB_VTOR REG32(0xE000ED08u)
#define SCB_AIRCR REG32(0xE000ED0Cu)
#define SCB_SHPR3 REG32(0xE000ED20u)

/* ---- RCC (0x40023800) ---- */
#define RCC_BASE 0x40023800u
#define RCC_CR REG32(RCC_BASE + 0x00u)
#define RCC_PLLCFGR REG32(RCC_BASE + 0x04u)
#define RCC_CFGR REG32(RCC_BASE + 0x08u)
#define RCC_AHB1ENR REG32(RCC_BASE + 0x30u)
#define RCC_APB1ENR REG32(RCC_BASE + 0x40u)
#define RCC_APB1RSTR REG32(RCC_BASE + 0x20u)
#define RCC_CR_HSION 0x1u
#define RCC_CR_HSIRDY 0x2u
#define RCC_CR_HSEON 0x10000u
#define RCC_CR_HSERDY 0x20000u
#define RCC_CR_PLLON 0x1000000u
#define RCC_CR_PLLRDY 0x2000000u
#define RCC_PLLCFGR_SRC_HSE 0x400000u
#define RCC_CFGR_SW_PLL 0x2u
#define RCC_CFGR_SWS_MASK 0xCu
#define RCC_CFGR_SWS_PLL 0x8u
#define RCC_CFGR_PPRE1_DIV4 (0x5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (0x4u << 13)
#define RCC_AHB1ENR_GPIOB 0x2u
#define RCC_APB1ENR_CAN1 0x2000000u
#define RCC_APB1ENR_PWR 0x10000000u

/* ---- GPIO ---- */
#define GPIOB_BASE 0x40020400u
#define GPIO_MODER(b) REG32((b) + 0x00u)
#define GPIO_OSPEEDR(b) REG32((b) + 0x08u)
#define GPIO_PUPDR(b) REG32((b) + 0x0Cu)
#define GPIO_AFRL(b) REG32((b) + 0x20u)
#define GPIO_AFRH(b) REG32((b) + 0x24u)

/* ---- FLASH interface (0x40023C00) ---- */
#define FLASH_BASE_R 0x40023C00u
#define FLASH_ACR REG32(FLASH_BASE_R + 0x00u)
#define FLASH_KEYR REG32(FLASH_BASE_R + 0x04u)
#define FLASH_SR REG32(FLASH_BASE_R + 0x0Cu)
#define FLASH_CR REG32(FLASH_BASE_R + 0x10u)
#define FLASH_KEY1 0x45670123u
#define FLASH_KEY2 0xCDEF89ABu
#define FLASH_ACR_LATENCY_5WS 0x5u
#define FLASH_ACR_PRFTEN 0x100u
#define FLASH_ACR_ICEN 0x200u
#define FLASH_ACR_DCEN 0x400u
#define FLASH_ACR_ICRST 0x800u
#define FLASH_ACR_DCRST 0x1000u
#define FLASH_SR_EOP 0x1u
#define FLASH_SR_OPERR 0x2u
#define FLASH_SR_WRPERR 0x10u
#define FLASH_SR_PGAERR 0x20u
#define FLASH_SR_PGPERR 0x40u
#define FLASH_SR_PGSERR 0x80u
#define FLASH_SR_BSY 0x10000u
#define FLASH_SR_ERRORS 0xF2u
#define FLASH_CR_PG 0x1u
#define FLASH_CR_SER 0x2u
#define FLASH_CR_SNB_SHIFT 3u
#define FLASH_CR_PSIZE_X8 (0x0u << 8)
#define FLASH_CR_PSIZE_X32 (0x2u << 8)
#define FLASH_CR_STRT 0x10000u
#define FLASH_CR_LOCK 0x80000000u

/* ---- bxCAN1 (0x40006400) ---- */
#define CAN1_BASE 0x40006400u
#define CAN_MCR(b) REG32((b) + 0x000u)
#define CAN_MSR(b) REG32((b) + 0x004u)
#define CAN_TSR(b) REG32((b) + 0x008u)
#define CAN_RF0R(b) REG32((b) + 0x00Cu)
#define CAN_IER(b) REG32((b) + 0x014u)
#define CAN_ESR(b) REG32((b) + 0x018u)
#define CAN_BTR(b) REG32((b) + 0x01Cu)
#define CAN_TIR(b, m) REG32((b) + 0x180u + 0x10u * (m))
#define CAN_TDTR(b, m) REG32((b) + 0x184u + 0x10u * (m))
#define CAN_TDLR(b, m) REG32((b) + 0x188u + 0x10u * (m))
#define CAN_TDHR(b, m) REG32((b) + 0x18Cu + 0x10u * (m))
#define CAN_RIR(b, f) REG32((b) + 0x1B0u + 0x10u * (f))
#define CAN_RDTR(b, f) REG32((b) + 0x1B4u + 0x10u * (f))
#define CAN_RDLR(b, f) REG32((b) + 0x1B8u + 0x10u * (f))
#define CAN_RDHR(b, f) REG32((b) + 0x1BCu + 0x10u * (f))
#define CAN_FMR(b) REG32((b) + 0x200u)
#define CAN_FM1R(b) REG32((b) + 0x204u)
#define CAN_FS1R(b) REG32((b) + 0x20Cu)
#define CAN_FFA1R(b) REG32((b) + 0x214u)
#define CAN_FA1R(b) REG32((b) + 0x21Cu)
#define CAN_FR1(b, k) REG32((b) + 0x240u + 8u * (k))
#define CAN_FR2(b, k) REG32((b) + 0x244u + 8u * (k))
#define CAN_MCR_INRQ 0x1u
#define CAN_MCR_SLEEP 0x2u
#define CAN_MCR_TXFP 0x4u
#define CAN_MCR_ABOM 0x40u
#define CAN_MCR_RESET 0x8000u
#define CAN_MSR_INAK 0x1u
#define CAN_MSR_SLAK 0x2u
#define CAN_TSR_TME0 0x04000000u
#define CAN_TSR_ABRQ(m) (0x80u << (8u * (m)))
#define CAN_TSR_CODE_SHIFT 24u
#define CAN_RF0R_FMP_MASK 0x3u
#define CAN_RF0R_FOVR 0x10u
#define CAN_RF0R_RFOM 0x20u
#define CAN_IER_FMPIE0 0x2u
#define CAN_IER_FOVIE0 0x8u
#define CAN_TIR_TXRQ 0x1u
#define CAN_TIR_RTR 0x2u
#define CAN_TIR_IDE 0x4u
#define CAN_FMR_FINIT 0x1u
#define CAN_ESR_LEC_MASK 0x70u
#define CAN1_RX0_IRQn 20u
#define CAN1_SCE_IRQn 22u

#endif
