/* semihost.c: semihosting calls (see semihost.h). */
#include "hal/cortexm/semihost.h"

#define SYS_OPEN 0x01u
#define SYS_WRITE 0x05u
#define SYS_WRITE0 0x04u
#define SYS_EXIT 0x18u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUNTIME_ERROR 0x20023u

static uint32_t sh_call(uint32_t op, const void *arg)
{
    uint32_t ret;
    __asm__ volatile("mov r0, %1\n\tmov r1, %2\n\tbkpt 0xAB\n\tmov %0, r0"
                     : "=r"(ret)
                     : "r"(op), "r"(arg)
                     : "r0", "r1", "memory");
    return ret;
}

static int32_t stdout_handle = -1;

int hal_sh_write(const char *s, uint32_t n)
{
    if (stdout_handle < 0) {
        static const char tt[] = ":tt";
        uint32_t args[3] = { (uint32_t)(uintptr_t)tt, 4u /* "w" */, 3u };
        stdout_handle = (int32_t)sh_call(SYS_OPEN, args);
        if (stdout_handle < 0)
            return -1;
    }
    uint32_t args[3] = { (uint32_t)stdout_handle, (uint32_t)(uintptr_t)s, n };
    return sh_call(SYS_WRITE, args) == 0u ? 0 : -1; /* returns bytes NOT written */
}

void hal_sh_puts(const char *s)
{
    uint32_t n = 0;
    while (s[n])
        n++;
    (void)hal_sh_write(s, n);
}

void hal_sh_exit(int status)
{
    uint32_t reason = status == 0 ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR;
    __asm__ volatile("mov r0, %0\n\tmov r1, %1\n\tbkpt 0xAB"
                     :
                     : "r"(SYS_EXIT), "r"(reason)
                     : "r0", "r1", "memory");
    for (;;) {
    }
}

static void sh_log_write(void *ctx, hal_log_level_t level, const char *msg, int32_t value)
{
    static const char *const names[] = { "DEBUG ", "INFO ", "WARN ", "ERROR " };
    char num[13];
    unsigned i = sizeof num - 1u;
    uint32_t u = value < 0 ? 0u - (uint32_t)value : (uint32_t)value;
    (void)ctx;
    num[i] = '\0';
    do {
        num[--i] = (char)('0' + u % 10u);
        u /= 10u;
    } while (u && i > 1u);
    if (value < 0)
        num[--i] = '-';
    hal_sh_puts(names[(unsigned)level & 3u]);
    hal_sh_puts(msg);
    hal_sh_puts(" ");
    hal_sh_puts(&num[i]);
    hal_sh_puts("\n");
}

static const hal_log_ops_t sh_log_ops = { .write = sh_log_write };

hal_log_t hal_sh_log(void)
{
    return (hal_log_t){ .ops = &sh_log_ops, .ctx = 0 };
}
