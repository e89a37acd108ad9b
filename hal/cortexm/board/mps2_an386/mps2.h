/* mps2.h: the QEMU mps2-an386 board services the target images use. */
#ifndef HAL_CM_MPS2_H
#define HAL_CM_MPS2_H

#include <stdint.h>

/* SYSCLK of the AN386 image (Hz): the CMSDK timers and SysTick count at this rate. Under
 * qemu -icount shift=0 one instruction is 1 ns of virtual time, so one timer tick is 40
 * instructions. */
#define DR_MPS2_SYSCLK_HZ 25000000u

/* Start CMSDK timer 0 free-running (ticks at DR_MPS2_SYSCLK_HZ). */
void dr_mps2_timer_start(void);

/* Timer 0 ticks since dr_mps2_timer_start (wraps at 2^32). */
uint32_t dr_mps2_timer_ticks(void);

#endif
