/* semihost.h: ARM semihosting (BKPT 0xAB) for the QEMU images and a debugger-attached board:
 * text to the host's stdout and the exit status. Only call it when a semihosting host is
 * attached (QEMU -semihosting-config enable=on, or OpenOCD "arm semihosting enable"): without
 * one, BKPT is a HardFault. */
#ifndef HAL_CM_SEMIHOST_H
#define HAL_CM_SEMIHOST_H

#include <stdint.h>

#include "hal/log.h"

/* Write n bytes to the host's stdout (SYS_OPEN ":tt" + SYS_WRITE). 0 on success. */
int hal_sh_write(const char *s, uint32_t n);

/* Write a NUL-terminated string to the host's stdout. */
void hal_sh_puts(const char *s);

/* End the program: status 0 -> ADP_Stopped_ApplicationExit (QEMU exits 0), else
 * ADP_Stopped_RunTimeErrorUnknown (QEMU exits 1). Does not return. */
__attribute__((noreturn)) void hal_sh_exit(int status);

/* A hal_log_t writing "LEVEL msg value\n" lines through semihosting. */
hal_log_t hal_sh_log(void);

#endif
