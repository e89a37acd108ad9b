/* test_recovery.c: the recovery policy of firmware/app (fw_app.h) against the simulator's
 * virtual ODrives (sim/drivers.c: errors latch until Clear_Errors, ODrive's watchdog, estop,
 * reboot) on the in-process bus, one path per test:
 *   a restarted firmware (the drivers' watchdog tripped while it was gone) re-arms them;
 *   an estop stays latched until an operator clear frame (0x206);
 *   a driver reboot mid-reach: safe state, then re-armed once it is heard again;
 *   an over-temperature stays latched until dr_app_operator_clear;
 *   a heartbeat with an unknown axis state is counted, not a fault;
 *   a driver that keeps failing gets at most max_per_min tries a minute, with a growing backoff;
 *   the 0.5 profile against a 0.5 virtual driver, and a Get_Version mismatch that latches. */
#include <stdio.h>
#include <string.h>

#include "firmware/app/fw_app.h"
#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "hal/inproc/inproc.h"
#include "sim/drivers.h"
#include "tests/testlib.h"

static hal_bus_t g_bus;
static sim_drv_bank_t g_bank;
static hal_clock_sim_t g_clk;
static hal_fixq_t g_fixq;
static hal_tlmq_t g_tlmq;
static hal_log_buf_t g_log;
static dr_core_cfg_t g_ccfg;
static dr_app_cfg_t g_acfg;
static dr_app_t g_app;
static hal_t g_hal;
static int g_app_alive = 1;
static const double g_q[SIM_N_JOINTS] = {-1.231, 2.462}; /* the core's rest posture */
static const double g_qd[SIM_N_JOINTS] = {0, 0};

/* Bring up bus (app 0, drivers 1, operator 2), drivers of version ver, the app. */
static void setup(unsigned ver, const dr_drv_profile_t *prof)
{
    hal_bus_init(&g_bus, 3, 11);
    g_hal = (hal_t){
        .can = hal_bus_node(&g_bus, 0),
        .clock = hal_clock_sim_init(&g_clk, 1000),
        .storage = NULL,
        .fix = hal_fixq_init(&g_fixq),
        .tlm = hal_tlmq_init(&g_tlmq, NULL),
        .log = hal_log_buf_init(&g_log, -1),
    };
    memset(&g_bank, 0, sizeof g_bank);
    g_bank.can = hal_bus_node(&g_bus, 1);
    for (int j = 0; j < SIM_N_JOINTS; j++) {
        sim_drv_cfg_t c = {.node = (uint8_t)j, .torque_limit_nm = 8, .enc_period_us = 1000,
                           .hb_period_us = 100000, .watchdog_us = 100000, .encoder_cpr = 0,
                           .version = (uint8_t)ver, .reboot_us = 800000};
        sim_drv_init(&g_bank.drv[j], &c, g_clk.now_us);
    }
    dr_core_cfg_default(&g_ccfg);
    dr_app_cfg_default(&g_acfg);
    g_acfg.profile = prof;
    g_acfg.recovery.backoff_us = 200000u;
    g_acfg.recovery.backoff_max_us = 1600000u;
    g_acfg.recovery.stable_us = 1000000u;
    g_acfg.recovery.max_per_min = 3;
    CHECK_EQ(dr_app_init(&g_app, &g_acfg, &g_ccfg, &g_hal), 0);
    g_app_alive = 1;
}

/* ms milliseconds of 1 ms steps: drivers, bus, app (when alive). */
static void run_ms(unsigned ms)
{
    for (unsigned i = 0; i < ms; i++) {
        hal_clock_sim_advance(&g_clk, 1000);
        dr_us_t now = g_clk.now_us;
        sim_drv_bank_poll(&g_bank, now);
        sim_drv_bank_publish(&g_bank, now, g_q, g_qd);
        hal_bus_advance(&g_bus, now);
        hal_bus_tick(&g_bus);
        if (g_app_alive) {
            dr_app_poll(&g_app, now);
            dr_app_tick(&g_app, now);
        } else {
            hal_can_frame_t f; /* a dead process reads nothing: drop what piles up */
            while (hal_can_recv(hal_bus_node(&g_bus, 0), &f) == 1) {
            }
        }
    }
}

static int both_closed_loop(void)
{
    return g_bank.drv[0].axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL &&
           g_bank.drv[1].axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL &&
           g_app.core.faults == 0;
}

/* Run until both drivers are in closed loop with no fault (at most ms); elapsed ms or -1. */
static int until_armed(unsigned ms)
{
    for (unsigned t = 0; t < ms; t += 10) {
        if (both_closed_loop())
            return (int)t;
        run_ms(10);
    }
    return -1;
}

static void send_from_operator(const hal_can_frame_t *f)
{
    CHECK_EQ(hal_can_send(hal_bus_node(&g_bus, 2), f), HAL_OK);
}

static void drain_operator(void)
{
    hal_can_frame_t f;
    while (hal_can_recv(hal_bus_node(&g_bus, 2), &f) == 1) {
    }
}

static void test_restart_rearms(void)
{
    setup(DR_ODRV_V06, &dr_odrv_profile);
    CHECK(until_armed(2000) >= 0);
    /* the firmware dies: the drivers' watchdog trips (ODrive: IDLE + WATCHDOG_TIMER_EXPIRED) */
    g_app_alive = 0;
    run_ms(400);
    for (int j = 0; j < SIM_N_JOINTS; j++) {
        CHECK_EQ(g_bank.drv[j].axis_state, DR_ODRV_AXIS_STATE_IDLE);
        CHECK(g_bank.drv[j].axis_error & DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
        CHECK_EQ(g_bank.drv[j].stats.watchdog_trips, 1u);
    }
    /* it restarts: a fresh app sees the latched watchdog error, clears it and re-arms */
    CHECK_EQ(dr_app_init(&g_app, &g_acfg, &g_ccfg, &g_hal), 0);
    g_app_alive = 1;
    int t = until_armed(5000);
    CHECK(t >= 0);
    CHECK(g_app.cnt.rec_attempts >= 1u && g_app.cnt.rec_attempts <= 2u);
    CHECK(g_bank.drv[0].stats.clears >= 1u && g_bank.drv[1].stats.clears >= 1u);
    CHECK_EQ(g_bank.drv[0].axis_error, 0u);
    CHECK(hal_log_buf_count(&g_log, "recovery: Clear_Errors and re-arm") >= 1u);
    run_ms(1200); /* stable_us without a fault: recovered */
    CHECK_EQ(g_app.cnt.rec_recovered, 1u);
    hal_arm_status_t s;
    dr_app_status(&s, &g_app);
    CHECK_EQ(s.drv_rec_attempts, g_app.cnt.rec_attempts);
    CHECK_EQ(s.drv_recovered, 1u);
    CHECK_EQ(s.drv_latched, 0);
    printf("restart: re-armed %d ms after the restart, %u tries\n", t,
           (unsigned)g_app.cnt.rec_attempts);
}

static void test_estop_latched(void)
{
    setup(DR_ODRV_V06, &dr_odrv_profile);
    CHECK(until_armed(2000) >= 0);
    hal_can_frame_t f;
    dr_odrv_encode_estop(&f, 0); /* somebody pressed the estop of the shoulder */
    send_from_operator(&f);
    run_ms(5000);
    CHECK(g_bank.drv[0].axis_error & SIM_DRV_ERROR_ESTOP_REQUESTED);
    CHECK(g_app.core.faults & DR_FAULT_DRIVER_ERROR);
    CHECK_EQ(g_app.core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(g_app.cnt.rec_attempts, 0u);
    CHECK_EQ(g_app.cnt.rec_latched, 1u);
    CHECK_EQ(g_bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_IDLE); /* the whole arm is safe */
    hal_arm_status_t s;
    dr_app_status(&s, &g_app);
    CHECK_EQ(s.drv_latched, 1);
    /* a wrong magic is rejected */
    dr_frm_operator_clear_encode(&f, 0);
    f.data[0] ^= 1u;
    send_from_operator(&f);
    run_ms(500);
    CHECK_EQ(g_app.cnt.operator_rejected, 1u);
    CHECK_EQ(g_app.core.learn.phase, DR_PHASE_SAFE);
    /* the operator clears it */
    dr_frm_operator_clear_encode(&f, 0);
    send_from_operator(&f);
    CHECK(until_armed(2000) >= 0);
    CHECK_EQ(g_app.cnt.operator_clears, 1u);
    CHECK_EQ(g_bank.drv[0].axis_error, 0u);
    drain_operator();
}

static void test_reboot_mid_reach(void)
{
    setup(DR_ODRV_V06, &dr_odrv_profile);
    CHECK(until_armed(2000) >= 0);
    hal_fixation_t fx = {.t_us = g_clk.now_us, .seq = 1, .kind = HAL_FIX_TARGET,
                         .pan = (g_ccfg.map.pan_min + g_ccfg.map.pan_max) / 2,
                         .tilt = (g_ccfg.map.tilt_min + g_ccfg.map.tilt_max) / 2,
                         .confidence = 65536};
    hal_fixq_push(&g_fixq, &fx);
    run_ms(5);
    CHECK_EQ(g_app.core.learn.phase, DR_PHASE_REACH);
    sim_drv_reboot(&g_bank.drv[1], g_clk.now_us); /* elbow browns out mid-reach */
    run_ms(600);
    CHECK(g_app.core.faults & (DR_FAULT_DRIVER_HEARTBEAT | DR_FAULT_FEEDBACK_WATCHDOG));
    CHECK_EQ(g_app.core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(g_bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_IDLE); /* safe state first */
    CHECK_EQ(g_app.cnt.rec_attempts, 0u); /* no try while the elbow is silent */
    int t = until_armed(6000);
    CHECK(t >= 0);
    CHECK(g_app.cnt.rec_attempts >= 1u);
    CHECK_EQ(g_bank.drv[1].stats.reboots, 1u);
    printf("reboot: re-armed %d ms after the fault was seen, %u tries\n", t + 600,
           (unsigned)g_app.cnt.rec_attempts);
}

static void test_over_temp_latched(void)
{
    setup(DR_ODRV_V06, &dr_odrv_profile);
    CHECK(until_armed(2000) >= 0);
    g_bank.drv[1].axis_error |= DR_ODRV_ERROR_MOTOR_OVER_TEMP; /* the motor overheats */
    g_bank.drv[1].axis_state = DR_ODRV_AXIS_STATE_IDLE;
    run_ms(10000);
    CHECK(g_app.core.faults & DR_FAULT_DRIVER_ERROR);
    CHECK_EQ(g_app.cnt.rec_attempts, 0u);
    CHECK_EQ(g_app.cnt.rec_latched, 1u);
    CHECK_EQ(g_bank.drv[1].stats.clears, 0u); /* never cleared by itself */
    CHECK(hal_log_buf_count(&g_log, "recovery: latched until an operator clears it") == 1u);
    dr_app_operator_clear(&g_app, 0, g_clk.now_us);
    CHECK(until_armed(2000) >= 0);
    CHECK_EQ(g_app.cnt.operator_clears, 1u);
}

static void test_unknown_state(void)
{
    setup(DR_ODRV_V06, &dr_odrv_profile);
    CHECK(until_armed(2000) >= 0);
    hal_can_frame_t f;
    dr_odrv_heartbeat_t hb = {0, 17, 0, 0}; /* an axis state newer than devreach */
    for (int i = 0; i < 20; i++) {
        dr_odrv_encode_heartbeat(&f, 1, &hb);
        send_from_operator(&f);
        run_ms(50);
    }
    CHECK_EQ(g_app.cnt.drv_unknown_states, 20u);
    CHECK_EQ(g_app.axis[1].unknown_states, 20u);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK_EQ(g_app.cnt.rej_range, 0u);
    run_ms(500);
    CHECK(both_closed_loop());
    drain_operator();
}

static void test_rate_limit(void)
{
    setup(DR_ODRV_V06, &dr_odrv_profile);
    CHECK(until_armed(2000) >= 0);
    /* a driver that keeps reporting a recoverable error (an undervoltage that comes back) */
    unsigned tries_at_30s = 0;
    dr_us_t last_try = 0;
    uint32_t gaps[8] = {0}, n_gaps = 0, seen = 0;
    for (unsigned ms = 0; ms < 90000; ms += 20) {
        if (g_bank.drv[0].axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL) {
            g_bank.drv[0].axis_error |= DR_ODRV_ERROR_DC_BUS_UNDER_VOLTAGE;
            g_bank.drv[0].axis_state = DR_ODRV_AXIS_STATE_IDLE;
        }
        run_ms(20);
        if (g_app.cnt.rec_attempts != seen) {
            seen = g_app.cnt.rec_attempts;
            if (last_try && n_gaps < 8)
                gaps[n_gaps++] = dr_us_elapsed(g_clk.now_us, last_try);
            last_try = g_clk.now_us;
        }
        if (ms == 30000)
            tries_at_30s = g_app.cnt.rec_attempts;
    }
    CHECK_EQ(tries_at_30s, 3u); /* max_per_min 3 in the first minute */
    CHECK(g_app.cnt.rec_attempts >= 4u && g_app.cnt.rec_attempts <= 6u);
    CHECK(g_app.cnt.rec_rate_limited >= 1u);
    CHECK(g_app.cnt.rec_failed >= 3u);
    CHECK(n_gaps >= 2u && gaps[1] > gaps[0]); /* backoff grows */
    printf("rate limit: %u tries in 90 s, gaps %u, %u ms\n", (unsigned)g_app.cnt.rec_attempts,
           (unsigned)(gaps[0] / 1000u), (unsigned)(gaps[1] / 1000u));
}

static void test_v05_and_version(void)
{
    /* 0.5 profile, 0.5 drivers: heartbeat layout, DLC-0 Clear_Errors, watchdog bit 0x800 */
    setup(DR_ODRV_V05, &dr_odrv05_profile);
    CHECK(until_armed(2000) >= 0);
    g_app_alive = 0;
    run_ms(400);
    CHECK(g_bank.drv[0].axis_error & DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED);
    CHECK_EQ(dr_app_init(&g_app, &g_acfg, &g_ccfg, &g_hal), 0);
    g_app_alive = 1;
    CHECK(until_armed(5000) >= 0);
    CHECK(g_bank.drv[0].stats.clears >= 1u);

    /* 0.6 drivers answer Get_Version with 0.6.11: the 0.6 profile accepts it */
    setup(DR_ODRV_V06, &dr_odrv_profile);
    g_acfg.version_check = 1;
    CHECK_EQ(dr_app_init(&g_app, &g_acfg, &g_ccfg, &g_hal), 0);
    CHECK(until_armed(2000) >= 0);
    CHECK_EQ(g_app.cnt.version_ok, 2u);
    CHECK_EQ(g_app.cnt.version_mismatch, 0u);
    /* a 0.6 board on a bus configured for 0.5: the answer latches a fault, no arming */
    setup(DR_ODRV_V06, &dr_odrv05_profile);
    g_acfg.version_check = 1; /* 0.5 has no query: a board that answers is not 0.5 */
    CHECK_EQ(dr_app_init(&g_app, &g_acfg, &g_ccfg, &g_hal), 0);
    hal_can_frame_t f;
    dr_odrv_encode_get_version_request(&f, 0);
    send_from_operator(&f); /* somebody asks (odrivetool, candump -R): the board answers */
    run_ms(3000);
    CHECK_EQ(g_app.cnt.version_mismatch, 1u);
    CHECK(g_app.core.faults & DR_FAULT_DRIVER_ERROR);
    CHECK_EQ(g_app.cnt.rec_latched, 1u);
    drain_operator();
}

int main(void)
{
    test_restart_rearms();
    test_estop_latched();
    test_reboot_mid_reach();
    test_over_temp_latched();
    test_unknown_state();
    test_rate_limit();
    test_v05_and_version();
    return dr_test_end();
}
