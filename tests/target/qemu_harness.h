/* qemu_harness.h: what every QEMU mps2-an386 test image (tests/target/qemu_*_main.c) and the
 * benchmark image (tools/bench/bench_target_image.c) print and end with, through semihosting:
 * one line per check ("pass <what> <value>" / "FAIL <what> <value>"), then "ALL PASS" and exit
 * status 0 or "FAILED <n>" and status 1; and the stack high-water mark (paint the unused stack,
 * later find the deepest word overwritten). The host side (test_target_qemu.c, bench_target.c)
 * reads that output. Compiled into each image (cortex-m4 build only). */
#ifndef DR_QEMU_HARNESS_H
#define DR_QEMU_HARNESS_H

#include <stdint.h>

/* Print v in decimal (no newline). */
void dr_qh_put_u(uint32_t v);

/* Print "pass "/"FAIL ", what, " ", value, newline; count a failure when !ok. */
void dr_qh_check(int ok, const char *what, uint32_t value);

/* The failures counted so far. */
unsigned dr_qh_failures(void);

/* Print "ALL PASS" and exit 0 when nothing failed, else "FAILED <n>" and exit 1. */
__attribute__((noreturn)) void dr_qh_finish(void);

/* Fill the stack below the caller's frame (from _sstack to sp - 64) with a pattern. */
void dr_qh_stack_paint(void);

/* Bytes of stack used since dr_qh_stack_paint: _estack minus the lowest word overwritten. */
uint32_t dr_qh_stack_used(void);

#endif
