/* main.c: devreach's firmware on the STM32F407 reference board.
 *
 *   SysTick at the core's control rate (1 kHz) --> dr_app_poll + dr_app_tick (firmware/app)
 *   bxCAN1 at 1 Mbit/s: the ODrive drivers (nodes 0, 1) and devreach's own frames; head
 *   fixations (HEAD_FIXATION 0x221) come in and gaze requests (GAZE_REQUEST 0x205) go out
 *   through hal/cortexm/can_head.c; the app sends the controller heartbeat and status frames.
 *   The map: two slots in flash sectors 10 and 11 (hal/cortexm/flash_f4.c), loaded at start.
 *
 * Saving the map erases a 128 KB sector (1-2 s with the CPU stalled), so it is only done while
 * the drivers are disarmed: in SAFE, or in IDLE mode, when the map changed since the last save.
 * Without a clock or CAN controller the board stays in a loop with nothing armed. */
#include "firmware/app/fw_app.h"
#include "firmware/can/odrive.h"
#include "firmware/can/odrive_proto.h"
#include "hal/cortexm/board/stm32f407/board.h"
#include "hal/cortexm/bxcan.h"
#include "hal/cortexm/can_head.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/flash_f4.h"
#include "hal/cortexm/stm32f4_regs.h"
#include "hal/cortexm/systick.h"

static hal_systick_t systick;
static hal_bxcan_t can1;
static hal_flash_f4_t flash;
static hal_cm_head_t head;
static hal_can_t can_lower, can_app;
static hal_clock_t clk;
static hal_storage_t storage;
static hal_fix_t fix;
static hal_tlm_t tlm;
static hal_t hal;
static dr_core_cfg_t core_cfg;
static dr_app_cfg_t app_cfg;
static dr_app_t app;

void SysTick_Handler(void)
{
    hal_systick_isr(&systick);
}

void CAN1_RX0_IRQHandler(void)
{
    hal_bxcan_rx_isr(&can1);
}

static void halt(void)
{
    for (;;)
        __asm__ volatile("wfi");
}

/* Save when disarmed (SAFE or IDLE) and the map changed since the last save or load. */
static void maybe_save(uint32_t *saved_updates)
{
    const dr_core_t *c = &app.core;
    int disarmed = c->learn.phase == DR_PHASE_SAFE || c->learn.mode == DR_MODE_IDLE;
    if (disarmed && c->cnt.map_updates != *saved_updates) {
        (void)dr_app_save_map(&app);
        *saved_updates = c->cnt.map_updates;
        systick.pending = 0u; /* the ticks missed while flash was busy are not made up */
    }
}

int main(void)
{
    uint32_t sysclk = dr_board_clock_init();
    dr_core_cfg_default(&core_cfg);
    dr_app_cfg_default(&app_cfg);
    app_cfg.status_period_us = 0u; /* no LCM here: status goes out as the app's CAN frames */

    if (hal_systick_init(&systick, sysclk, core_cfg.control_hz) != HAL_OK)
        halt();
    clk = hal_systick_clock(&systick);

    dr_board_can_pins();
    hal_bxcan_cfg_t ccfg = { .base = CAN1_BASE, .f_apb1_hz = sysclk / 4u,
                             .bitrate_bps = 1000000u, .sample_permille = 875u, .loopback = 0u };
    if (hal_bxcan_init(&can1, &ccfg) != HAL_OK)
        halt();
    can_lower = hal_bxcan_port(&can1);
    hal_cm_head_init(&head, &can_lower, &clk);
    can_app = hal_cm_head_can(&head);
    fix = hal_cm_head_fix(&head);
    tlm = hal_cm_head_tlm(&head);
    /* accept the two driver nodes (id >> 5 == node) and the operator clear (docs/odrive.md:
     * the faults the recovery policy leaves latched); the tap adds HEAD_FIXATION */
    const hal_can_filter_t filters[] = {
        { DR_ODRV_ID(DR_NODE_SHOULDER, 0u), 0x7E0u },
        { DR_ODRV_ID(DR_NODE_ELBOW, 0u), 0x7E0u },
        { DR_ODRV_ID(DR_NODE_CONTROLLER, 0x06u), 0x7FFu }, /* OPERATOR_CLEAR */
    };
    (void)hal_can_set_filters(&can_app, filters, 3u);
    dr_board_can_irq_enable();

    hal_flash_f4_cfg_t fcfg;
    hal_flash_f4_cfg_default(&fcfg);
    hal_flash_f4_init(&flash, &fcfg);
    storage = hal_flash_f4_port(&flash);

    hal = (hal_t){ .can = &can_app, .clock = &clk, .storage = &storage, .fix = &fix,
                   .tlm = &tlm, .log = 0 };
    if (dr_app_init(&app, &app_cfg, &core_cfg, &hal) != 0)
        halt();
    (void)dr_app_load_map(&app); /* no valid map yet: start from the reflexes */
    uint32_t saved_updates = app.core.cnt.map_updates;

    for (;;) {
        /* sleep until the next tick; with interrupts masked around the test, a tick that
         * arrives between the test and WFI still wakes it (WFI wakes on a pending interrupt) */
        __asm__ volatile("cpsid i" ::: "memory");
        if (systick.pending == 0u)
            __asm__ volatile("wfi");
        __asm__ volatile("cpsie i" ::: "memory");
        if (!hal_systick_take(&systick))
            continue;
        dr_us_t now = hal_systick_now_us(&systick);
        dr_app_poll(&app, now);
        dr_app_tick(&app, now);
        maybe_save(&saved_updates);
    }
}
