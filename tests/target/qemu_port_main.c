/* qemu_port_main.c: the Cortex-M port's SysTick clock and semihosting, on QEMU mps2-an386
 * (run by test_target_port, label target). The board-independent parts of hal/cortexm run here
 * on an emulated Cortex-M4: SysTick programming and its interrupt, hal_systick_now_us against
 * the CMSDK timer (both on the 25 MHz SYSCLK), wait_until, tick taking and overrun counting,
 * the semihosting log. Prints one line per check and "ALL PASS" or "FAILED n", then exits with
 * the status. */
#include "hal/cortexm/board/mps2_an386/mps2.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/semihost.h"
#include "hal/cortexm/systick.h"
#include "tests/target/qemu_harness.h"

static hal_systick_t st;

void SysTick_Handler(void)
{
    hal_systick_isr(&st);
}

int main(void)
{
    dr_qh_check(hal_systick_init(&st, DR_MPS2_SYSCLK_HZ + 1u, 1000u) == HAL_EINVAL,
                "init rejects a clock that is not whole MHz", 0);
    dr_qh_check(hal_systick_init(&st, DR_MPS2_SYSCLK_HZ, 0u) == HAL_EINVAL, "init rejects 0 Hz", 0);
    dr_qh_check(hal_systick_init(&st, DR_MPS2_SYSCLK_HZ, 7u) == HAL_EINVAL,
                "init rejects a rate not dividing 1 MHz", 7);
    dr_qh_check(hal_systick_init(&st, DR_MPS2_SYSCLK_HZ, 1u) == HAL_EINVAL,
                "init rejects a reload above 2^24", 1);
    dr_qh_check(hal_systick_init(&st, DR_MPS2_SYSCLK_HZ, 1000u) == HAL_OK, "init 1 kHz on 25 MHz",
                st.reload);
    dr_mps2_timer_start();
    hal_clock_t clk = hal_systick_clock(&st);

    /* monotonic, and in step with the CMSDK timer over ~30 ms */
    dr_us_t first = hal_clock_now_us(&clk), prev = first;
    uint32_t t0 = dr_mps2_timer_ticks();
    uint32_t backwards = 0, samples = 0;
    while (dr_us_elapsed(prev, first) < 30000u && samples < 5000000u) {
        dr_us_t now = hal_clock_now_us(&clk);
        if ((int32_t)(now - prev) < 0)
            backwards++;
        prev = now;
        samples++;
    }
    uint32_t timer_us = (dr_mps2_timer_ticks() - t0) / (DR_MPS2_SYSCLK_HZ / 1000000u);
    uint32_t clock_us = dr_us_elapsed(prev, first);
    dr_qh_check(backwards == 0u, "now_us never goes backwards (samples)", samples);
    dr_qh_check(clock_us >= 30000u, "30 ms elapsed on the SysTick clock (us)", clock_us);
    dr_qh_check(clock_us + 5u >= timer_us && clock_us <= timer_us + 5u,
                "SysTick clock agrees with the CMSDK timer within 5 us (timer us)", timer_us);
    dr_qh_check(st.ticks >= 29u && st.ticks <= 32u, "about one interrupt per ms (ticks)", st.ticks);

    /* wait_until */
    dr_us_t target = hal_clock_now_us(&clk) + 5000u;
    dr_qh_check(hal_clock_wait_until(&clk, target) == HAL_OK, "wait_until returns OK", 0);
    dr_us_t after = hal_clock_now_us(&clk);
    dr_qh_check((int32_t)(after - target) >= 0 && after - target < 1100u,
                "wait_until wakes within a tick after the target (us late)", after - target);

    /* ticks taken by the loop; a late loop counts overruns */
    (void)hal_systick_take(&st);
    uint32_t ov0 = st.overruns;
    (void)hal_clock_wait_until(&clk, hal_clock_now_us(&clk) + 3500u);
    dr_qh_check(hal_systick_take(&st) == 1, "a pending tick is taken", 0);
    dr_qh_check(st.overruns - ov0 >= 2u, "a late loop counts the ticks it missed",
                st.overruns - ov0);
    dr_qh_check(hal_systick_take(&st) == 0, "nothing pending right after a take", 0);

    hal_log_t log = hal_sh_log();
    hal_log(&log, HAL_LOG_INFO, "semihosting log line, value", -42);

    dr_qh_finish();
}
