/* qemu_harness.c: check lines, the verdict and the stack high-water mark of the QEMU images
 * (see qemu_harness.h). */
#include "tests/target/qemu_harness.h"

#include "hal/cortexm/crt.h"
#include "hal/cortexm/semihost.h"

#define STACK_PAINT 0xC5C5C5C5u

static unsigned failures;

void dr_qh_put_u(uint32_t v)
{
    char d[11];
    unsigned i = 10;
    d[10] = '\0';
    do {
        d[--i] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v && i);
    hal_sh_puts(&d[i]);
}

void dr_qh_check(int ok, const char *what, uint32_t value)
{
    hal_sh_puts(ok ? "pass " : "FAIL ");
    hal_sh_puts(what);
    hal_sh_puts(" ");
    dr_qh_put_u(value);
    hal_sh_puts("\n");
    if (!ok)
        failures++;
}

unsigned dr_qh_failures(void)
{
    return failures;
}

void dr_qh_finish(void)
{
    if (failures == 0u) {
        hal_sh_puts("ALL PASS\n");
        hal_sh_exit(0);
    }
    hal_sh_puts("FAILED ");
    dr_qh_put_u(failures);
    hal_sh_puts("\n");
    hal_sh_exit(1);
}

void dr_qh_stack_paint(void)
{
    uint32_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *p = &_sstack; (uintptr_t)p < sp - 64u; p++)
        *(volatile uint32_t *)p = STACK_PAINT;
}

uint32_t dr_qh_stack_used(void)
{
    const uint32_t *p = &_sstack;
    while ((uintptr_t)p < (uintptr_t)&_estack && *(const volatile uint32_t *)p == STACK_PAINT)
        p++;
    return (uint32_t)((uintptr_t)&_estack - (uintptr_t)p);
}
