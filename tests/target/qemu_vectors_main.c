/* qemu_vectors_main.c: the target side of the target tests: every vector group printed through
 * semihosting on QEMU mps2-an386, then SYS_EXIT 0 (see tv.h). */
#include "hal/cortexm/semihost.h"
#include "tests/target/tv.h"

static void sh_sink(void *ctx, const char *s, uint32_t n)
{
    (void)ctx;
    if (hal_sh_write(s, n) != 0)
        hal_sh_exit(1);
}

int main(void)
{
    static dr_tv_t tv;
    dr_tv_init(&tv, sh_sink, 0);
    dr_tv_all(&tv);
    hal_sh_exit(0);
}
