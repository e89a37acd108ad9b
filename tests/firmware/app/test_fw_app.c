/* test_fw_app.c: firmware/app/fw_app.c on hal/inproc with two fake ODrive drivers on the
 * in-process bus: arming, lockstep readiness, torques, telemetry, controller frames, every
 * rejection counter, heartbeat loss -> SAFE and disarm, clear, bus-off, map save/load,
 * shutdown. */
#include <stdio.h>
#include <string.h>

#include "firmware/app/fw_app.h"
#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "firmware/persist.h"
#include "hal/inproc/inproc.h"
#include "tests/testlib.h"

typedef struct {
    uint8_t node;
    uint32_t state;        /* requested axis state */
    uint32_t ctrl_mode, input_mode;
    uint32_t torque_frames, idle_requests, clear_requests, mode_frames;
    dr_nm_q16_t last_torque;
    uint32_t axis_error;
    int beat;              /* send heartbeats */
    int estimates;         /* send estimates */
    dr_rad_q16_t q;
} fake_drv_t;

static hal_bus_t g_bus;
static fake_drv_t g_drv[2];
static uint32_t g_ctrl_hb, g_ctrl_status;
static dr_app_t g_app;

/* The fake driver node: read the commands, answer with heartbeat and estimates. */
static void drv_step(fake_drv_t *d, hal_can_t *c, dr_us_t now, int send_hb)
{
    hal_can_frame_t f;
    while (hal_can_recv(c, &f) == 1) {
        uint8_t node;
        uint32_t a, b;
        dr_nm_q16_t t;
        if (f.id == 0x201u) {
            if (d->node == 0)
                g_ctrl_hb++;
            continue;
        }
        if (f.id >= 0x202u && f.id <= 0x204u) {
            if (d->node == 0)
                g_ctrl_status++;
            continue;
        }
        if (DR_ODRV_NODE_OF(f.id) != d->node)
            continue;
        if (dr_odrv_decode_set_axis_state(&a, &node, &f) == DR_CAN_OK) {
            d->state = a;
            if (a == DR_ODRV_AXIS_STATE_IDLE)
                d->idle_requests++;
        } else if (dr_odrv_decode_set_controller_mode(&a, &b, &node, &f) == DR_CAN_OK) {
            d->ctrl_mode = a;
            d->input_mode = b;
            d->mode_frames++;
        } else if (dr_odrv_decode_set_input_torque(&t, &node, &f) == DR_CAN_OK) {
            d->torque_frames++;
            d->last_torque = t;
        } else if (dr_odrv_decode_clear_errors(&node, &f) == DR_CAN_OK) {
            d->clear_requests++;
            d->axis_error = 0;
        }
    }
    (void)now;
    if (send_hb && d->beat) {
        dr_odrv_heartbeat_t hb = {d->axis_error, (uint8_t)d->state, 0, 0};
        if (hb.axis_state == 0)
            hb.axis_state = DR_ODRV_AXIS_STATE_IDLE;
        dr_odrv_encode_heartbeat(&f, d->node, &hb);
        hal_can_send(c, &f);
    }
    if (d->estimates) {
        dr_odrv_estimates_t e = {d->q, 0};
        dr_odrv_encode_estimates(&f, d->node, &e);
        hal_can_send(c, &f);
    }
}

static hal_clock_sim_t g_clk;
static hal_fixq_t g_fixq;
static hal_tlmq_t g_tlmq;
static hal_log_buf_t g_log;
static hal_storage_mem_t g_sto;
static uint8_t g_sto_buf[2 * 65536];

/* Run n ticks of 1 ms in lockstep: drivers, poll, tick when ready (or anyway when forced). */
static unsigned run(unsigned n, int force)
{
    unsigned ticked = 0;
    for (unsigned i = 0; i < n; i++) {
        hal_clock_sim_advance(&g_clk, 1000);
        dr_us_t now = g_clk.now_us;
        int hb = (now / 1000u) % 100u == 0u;
        drv_step(&g_drv[0], hal_bus_node(&g_bus, 1), now, hb);
        drv_step(&g_drv[1], hal_bus_node(&g_bus, 2), now, hb);
        hal_bus_tick(&g_bus);
        dr_app_poll(&g_app, now);
        if (dr_app_tick_ready(&g_app) || force) {
            dr_app_tick(&g_app, now);
            ticked++;
        }
    }
    return ticked;
}

int main(void)
{
    static dr_core_cfg_t ccfg;
    dr_core_cfg_default(&ccfg);
    dr_app_cfg_t acfg;
    dr_app_cfg_default(&acfg);
    acfg.can_status_period_us = 100000u;
    CHECK(acfg.profile == &dr_odrv_profile);

    hal_bus_init(&g_bus, 3, 7);
    hal_t hal = {
        .can = hal_bus_node(&g_bus, 0),
        .clock = hal_clock_sim_init(&g_clk, 0),
        .storage = hal_storage_mem_init(&g_sto, g_sto_buf, 65536),
        .fix = hal_fixq_init(&g_fixq),
        .tlm = hal_tlmq_init(&g_tlmq, NULL),
        .log = hal_log_buf_init(&g_log, -1),
    };
    hal_t bad = hal;
    bad.can = NULL;
    CHECK_EQ(dr_app_init(&g_app, &acfg, &ccfg, &bad), HAL_EINVAL);
    CHECK_EQ(dr_app_init(&g_app, &acfg, &ccfg, &hal), 0);
    for (int j = 0; j < 2; j++) {
        g_drv[j] = (fake_drv_t){.node = (uint8_t)j, .beat = 1, .estimates = 1};
    }
    /* rest posture of the core's defaults (learn.h): q = (-1.231, 2.462) rad */
    g_drv[0].q = (dr_rad_q16_t)(-1.231 * 65536);
    g_drv[1].q = (dr_rad_q16_t)(2.462 * 65536);

    /* lockstep: every tick has a complete set; the drivers get armed, torques flow */
    CHECK_EQ(run(500, 0), 500u);
    CHECK_EQ(g_app.cnt.lockstep_incomplete, 0u);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK_EQ(g_app.axis[0].state, DR_AXIS_ARMED);
    CHECK_EQ(g_app.axis[1].state, DR_AXIS_ARMED);
    CHECK_EQ(g_drv[0].state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    CHECK_EQ(g_drv[1].ctrl_mode, DR_ODRV_CONTROL_MODE_TORQUE);
    CHECK_EQ(g_drv[1].input_mode, DR_ODRV_INPUT_MODE_PASSTHROUGH);
    CHECK(g_drv[0].torque_frames > 300u);
    /* armed for about 450 ms: the arm sequence's mode, then a refresh every 200 ms */
    CHECK(g_drv[0].mode_frames >= 2u && g_drv[0].mode_frames <= 4u);
    CHECK(g_drv[1].torque_frames > 300u);
    CHECK_EQ(g_app.cnt.can_unknown, 0u);
    CHECK_EQ(g_app.cnt.rej_dlc + g_app.cnt.rej_nan + g_app.cnt.rej_range, 0u);
    /* telemetry: status at 50 Hz, the first TARGET gaze request, controller frames */
    CHECK(g_tlmq.n_status >= 24u && g_tlmq.n_status <= 26u);
    CHECK(g_tlmq.n_gaze >= 1u);
    hal_tlmq_gaze_t gz;
    CHECK_EQ(hal_tlmq_pop_gaze(&g_tlmq, &gz), 1);
    CHECK_EQ(gz.look_at, HAL_GAZE_TARGET);
    CHECK_EQ(gz.seq, 1u);
    CHECK(g_ctrl_hb >= 1u);
    CHECK(g_ctrl_status >= 12u);
    hal_arm_status_t st;
    dr_app_status(&st, &g_app);
    CHECK_EQ(st.can_rx, g_app.cnt.can_rx);
    CHECK(st.can_rx >= 1000u);
    CHECK_NEAR(st.q[1], g_drv[1].q, 2);

    /* a fixation through the fixation port reaches the core */
    hal_fixation_t fx = {.t_us = g_clk.now_us, .seq = 1, .kind = HAL_FIX_TARGET,
                         .pan = (dr_rad_q16_t)(0.5 * 65536), .tilt = (dr_rad_q16_t)(-0.8 * 65536),
                         .confidence = 65536};
    hal_fixq_push(&g_fixq, &fx);
    run(1, 0);
    CHECK_EQ(g_app.cnt.fix_accepted + g_app.cnt.fix_ignored + g_app.cnt.fix_rejected, 1u);

    /* rejections, each by its code, and unknown ids */
    hal_can_t *d0 = hal_bus_node(&g_bus, 1);
    hal_can_frame_t f;
    dr_odrv_estimates_t e = {0, 0};
    dr_odrv_encode_estimates(&f, 0, &e);
    f.data[3] = 0x7F; f.data[2] = 0xC0; f.data[1] = 0; f.data[0] = 0; /* NaN */
    hal_can_send(d0, &f);
    f.data[2] = 0x80; /* +Inf */
    hal_can_send(d0, &f);
    f.data[3] = 0x4F; /* 4.3e9 turns */
    hal_can_send(d0, &f);
    f.dlc = 6;
    hal_can_send(d0, &f);
    hal_can_frame_t u = {.id = 0x7F0, .dlc = 2};
    hal_can_send(d0, &u);
    u.id = 0x1ABCDE;
    u.flags = HAL_CAN_EFF;
    hal_can_send(d0, &u);
    dr_odrv_heartbeat_t hb = {0, 99, 0, 0};
    dr_odrv_encode_heartbeat(&f, 1, &hb);
    f.data[4] = 99; /* an axis state ODrive may define one day: tolerated, counted */
    hal_can_send(d0, &f);
    hal_fixation_t hf = {.kind = HAL_FIX_TARGET};
    dr_frm_fix_encode(&f, &hf); /* CAN fixations are off by default: ignored */
    hal_can_send(d0, &f);
    run(1, 0);
    CHECK_EQ(g_app.cnt.rej_nan, 1u);
    CHECK_EQ(g_app.cnt.rej_inf, 1u);
    CHECK_EQ(g_app.cnt.rej_range, 1u);
    CHECK_EQ(g_app.cnt.drv_unknown_states, 1u);
    CHECK_EQ(g_app.cnt.rej_dlc, 1u);
    CHECK_EQ(g_app.cnt.can_unknown, 2u);
    CHECK(g_app.cnt.can_ignored >= 1u);
    dr_app_status(&st, &g_app);
    CHECK_EQ(st.can_rejected, 4u);
    CHECK_EQ(st.drv_unknown_states, 1u);
    CHECK_EQ(st.can_unknown, 2u);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK_NEAR(g_app.q[0], g_drv[0].q, 2); /* the bad estimates changed nothing */

    /* lockstep: dropped elbow estimates -> not ready */
    hal_bus_hook_t drop = {.kind = HAL_BUS_DROP, .id = DR_ODRV_ID(1, DR_ODRV_GET_ENCODER_ESTIMATES),
                           .mask = 0x7FF, .from_node = -1, .prob_q16 = 65536, .max_hits = 3};
    hal_bus_add_hook(&g_bus, &drop);
    CHECK_EQ(run(5, 0), 2u);
    hal_bus_clear_hooks(&g_bus);

    /* a driver's heartbeat lost: DR_FAULT_DRIVER_HEARTBEAT, SAFE, disarm, no torque */
    g_drv[1].beat = 0;
    uint32_t idle0 = g_drv[0].idle_requests, idle1 = g_drv[1].idle_requests;
    run(250, 0);
    CHECK_EQ(g_app.core.faults, 0); /* 500 ms timeout: not yet */
    run(350, 0);
    CHECK(g_app.core.faults & DR_FAULT_DRIVER_HEARTBEAT);
    CHECK_EQ(g_app.core.learn.phase, DR_PHASE_SAFE);
    CHECK_EQ(g_app.armed, 0);
    CHECK(g_drv[0].idle_requests > idle0);
    CHECK(g_drv[1].idle_requests > idle1);
    CHECK_EQ(g_app.axis[1].state, DR_AXIS_FAULT);
    uint32_t tf = g_drv[0].torque_frames + g_drv[1].torque_frames;
    run(50, 0);
    CHECK_EQ(g_drv[0].torque_frames + g_drv[1].torque_frames, tf);

    /* back: clear faults, drivers re-armed */
    g_drv[1].beat = 1;
    run(100, 0);
    dr_app_clear_faults(&g_app, g_clk.now_us);
    run(400, 0);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK(g_drv[1].clear_requests >= 1u);
    CHECK_EQ(g_app.axis[1].state, DR_AXIS_ARMED);
    CHECK(g_drv[1].torque_frames > tf / 2u);

    /* an axis error -> DR_FAULT_DRIVER_ERROR */
    g_drv[0].axis_error = DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED;
    run(150, 0);
    CHECK(g_app.core.faults & DR_FAULT_DRIVER_ERROR);
    dr_app_clear_faults(&g_app, g_clk.now_us);
    run(400, 0);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK_EQ(g_drv[0].axis_error, 0u);

    /* error passive: logged, no fault (the bus still works) */
    hal_bus_set_state(&g_bus, 0, HAL_CAN_PASSIVE, 0);
    run(5, 0);
    CHECK_EQ(g_app.can_state, HAL_CAN_PASSIVE);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK(hal_log_buf_count(&g_log, "can: state") >= 1u);
    hal_bus_set_state(&g_bus, 0, HAL_CAN_ACTIVE, 0);
    run(5, 0);

    /* bus-off -> DR_FAULT_BUS_OFF */
    hal_bus_set_state(&g_bus, 0, HAL_CAN_BUS_OFF, 20000);
    run(5, 1);
    CHECK(g_app.core.faults & DR_FAULT_BUS_OFF);
    CHECK_EQ(g_app.cnt.bus_off, 1u);
    CHECK(g_app.cnt.can_tx_fail > 0u);
    CHECK(hal_log_buf_count(&g_log, "bus-off") >= 1u);
    dr_app_clear_faults(&g_app, g_clk.now_us); /* cleared while still off: raised again */
    run(2, 1);
    CHECK(g_app.core.faults & DR_FAULT_BUS_OFF);
    CHECK_EQ(g_app.cnt.bus_off, 1u);
    run(50, 1);
    CHECK_EQ(hal_can_state(hal.can, NULL), HAL_CAN_ACTIVE);
    dr_app_clear_faults(&g_app, g_clk.now_us);
    run(400, 0);
    CHECK_EQ(g_app.core.faults, 0);

    /* map save/load through the two slots */
    CHECK(dr_persist_size(&ccfg.map) <= 65536u);
    CHECK_EQ(dr_app_save_map(&g_app), 0);
    CHECK_EQ(g_app.map_generation, 1u);
    static dr_map_t saved;
    saved = g_app.core.map;
    dr_map_reset(&g_app.core.map, &ccfg.map);
    CHECK_EQ(dr_app_load_map(&g_app), 0);
    CHECK_EQ(g_app.core.map.n_visited, saved.n_visited);
    CHECK(memcmp(&g_app.core.map.cell[0], &saved.cell[0], sizeof saved.cell[0]) == 0);
    CHECK_EQ(dr_app_save_map(&g_app), 0);
    CHECK_EQ(g_app.map_generation, 2u);
    hal_t nosto = hal;
    nosto.storage = NULL;
    const hal_t *keep = g_app.hal;
    g_app.hal = &nosto;
    CHECK_EQ(dr_app_save_map(&g_app), HAL_ENOSYS);
    CHECK_EQ(dr_app_load_map(&g_app), HAL_ENOSYS);
    g_app.hal = keep;

    /* targets without LCM: HEAD_FIXATION frames reach the core when enabled; a malformed one
     * is counted; gaze requests go out as GAZE_REQUEST frames too */
    acfg.can_fixations = 1;
    acfg.can_gaze = 1;
    {
        uint32_t before = g_app.cnt.fix_accepted + g_app.cnt.fix_ignored + g_app.cnt.fix_rejected;
        uint32_t range0 = g_app.cnt.rej_range;
        hal_fixation_t cf = {.seq = 9, .kind = HAL_FIX_TARGET, .pan = 65536 / 2,
                             .tilt = -65536 / 2, .confidence = 65536};
        dr_frm_fix_encode(&f, &cf);
        hal_can_send(d0, &f);
        f.data[0] = 7; /* kind 7: out of range */
        hal_can_send(d0, &f);
        run(1, 0);
        CHECK_EQ(g_app.cnt.fix_accepted + g_app.cnt.fix_ignored + g_app.cnt.fix_rejected,
                 before + 1u);
        CHECK_EQ(g_app.cnt.rej_range, range0 + 1u);
        g_app.core.learn.gaze_request = 1 + HAL_GAZE_HAND; /* as the core would ask */
        uint32_t seen = 0;
        hal_can_frame_t r;
        run(1, 0);
        while (hal_can_recv(hal_bus_node(&g_bus, 2), &r) == 1) {
            uint8_t look;
            uint32_t seq;
            if (dr_frm_gaze_decode(&look, &seq, &r) == DR_CAN_OK) {
                CHECK_EQ(look, HAL_GAZE_HAND);
                CHECK_EQ(seq, g_app.gaze_seq);
                seen++;
            }
        }
        CHECK_EQ(seen, 1u);
    }
    acfg.can_fixations = 0;
    acfg.can_gaze = 0;

    /* shutdown: disarm frames for both drivers */
    idle0 = g_drv[0].idle_requests;
    idle1 = g_drv[1].idle_requests;
    CHECK_EQ(dr_app_shutdown(&g_app, g_clk.now_us), 4);
    drv_step(&g_drv[0], hal_bus_node(&g_bus, 1), g_clk.now_us, 0);
    drv_step(&g_drv[1], hal_bus_node(&g_bus, 2), g_clk.now_us, 0);
    CHECK_EQ(g_drv[0].idle_requests, idle0 + 1u);
    CHECK_EQ(g_drv[1].idle_requests, idle1 + 1u);
    CHECK_EQ(g_drv[0].last_torque, 0);
    CHECK_EQ(g_drv[0].state, DR_ODRV_AXIS_STATE_IDLE);

    /* a drive train: elbow motor geared 2:1 and reversed, joint offset 0.5 rad: q, qd and the
     * torque are converted at the app's edge, the core sees joint quantities */
    hal_bus_init(&g_bus, 3, 11);
    hal.can = hal_bus_node(&g_bus, 0);
    acfg.gear_q16[1] = -2 * 65536;
    acfg.q_offset[1] = 65536 / 2;
    CHECK_EQ(dr_app_init(&g_app, &acfg, &ccfg, &hal), 0);
    for (int j = 0; j < 2; j++)
        g_drv[j] = (fake_drv_t){.node = (uint8_t)j, .beat = 1, .estimates = 1};
    g_drv[0].q = (dr_rad_q16_t)(-1.231 * 65536);
    g_drv[1].q = (dr_rad_q16_t)(-2.0 * (2.0 - 0.5) * 65536); /* motor side; joint 2.0 rad */
    run(400, 0);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK_NEAR(g_app.q[1] / 65536.0, 2.0, 1e-4);
    CHECK_NEAR(g_app.q[0] / 65536.0, -1.231, 1e-4);
    CHECK_EQ(g_app.axis[1].state, DR_AXIS_ARMED);
    drv_step(&g_drv[1], hal_bus_node(&g_bus, 2), g_clk.now_us, 0);
    CHECK(g_drv[1].torque_frames > 100u);
    CHECK(g_app.core.torque[1] != 0); /* off its rest posture: the field pulls it back */
    CHECK_NEAR(g_drv[1].last_torque, -g_app.core.torque[1] / 2.0, 1.0);
    printf("gear test: joint torque %d, motor torque %d (Q16)\n", g_app.core.torque[1],
           g_drv[1].last_torque);

    /* the range check is on the joint side: a 1:50 gear whose motor is 100 turns from zero
     * (the joint 2 turns) is fine; a joint estimate beyond the configured range is rejected */
    hal_bus_init(&g_bus, 3, 11);
    hal.can = hal_bus_node(&g_bus, 0);
    acfg.gear_q16[1] = 50 * 65536;
    acfg.q_offset[1] = 0;
    acfg.q_est_max[1] = 3 * DR_RAD_Q16_2PI; /* joint within +-3 turns */
    acfg.q_est_min[1] = -3 * DR_RAD_Q16_2PI;
    CHECK_EQ(dr_app_init(&g_app, &acfg, &ccfg, &hal), 0);
    for (int j = 0; j < 2; j++)
        g_drv[j] = (fake_drv_t){.node = (uint8_t)j, .beat = 1, .estimates = 1};
    g_drv[0].q = (dr_rad_q16_t)(-1.231 * 65536);
    g_drv[1].q = 100 * DR_RAD_Q16_2PI; /* motor: 100 turns */
    run(20, 1);
    CHECK_EQ(g_app.cnt.est_out_of_range, 0u);
    CHECK_NEAR(g_app.q[1] / 65536.0, 2 * 6.283185307, 1e-3);
    g_drv[1].q = 200 * DR_RAD_Q16_2PI; /* joint 4 turns: beyond the range */
    run(5, 1);
    CHECK(g_app.cnt.est_out_of_range >= 4u);
    CHECK(g_app.cnt.rej_range >= 4u);
    CHECK_NEAR(g_app.q[1] / 65536.0, 2 * 6.283185307, 1e-3); /* the last good one kept */

    /* homing by capture: the first estimate is the configured posture */
    hal_bus_init(&g_bus, 3, 11);
    hal.can = hal_bus_node(&g_bus, 0);
    acfg.gear_q16[1] = 10 * 65536;
    acfg.q_est_max[1] = 4 * DR_RAD_Q16_2PI;
    acfg.q_est_min[1] = -4 * DR_RAD_Q16_2PI;
    acfg.home_mode[1] = DR_HOME_CAPTURE;
    acfg.home_q[1] = (dr_rad_q16_t)(2.462 * 65536);
    CHECK_EQ(dr_app_init(&g_app, &acfg, &ccfg, &hal), 0);
    CHECK_EQ(g_app.homed, 1u); /* the shoulder: no homing */
    for (int j = 0; j < 2; j++)
        g_drv[j] = (fake_drv_t){.node = (uint8_t)j, .beat = 1, .estimates = 1};
    g_drv[0].q = (dr_rad_q16_t)(-1.231 * 65536);
    g_drv[1].q = 37 * DR_RAD_Q16_2PI; /* wherever the motor powered up: 37 turns */
    run(300, 0);
    CHECK_EQ(g_app.homed, 3u);
    CHECK_EQ(g_app.cnt.homed, 1u);
    CHECK_NEAR(g_app.q[1] / 65536.0, 2.462, 1e-3);
    CHECK_EQ(g_app.core.faults, 0);
    CHECK(hal_log_buf_count(&g_log, "homed by capture") >= 1u);

    /* homing with Set_Absolute_Position (0.6): (home_q - q_offset) x gear in motor turns */
    hal_bus_init(&g_bus, 3, 11);
    hal.can = hal_bus_node(&g_bus, 0);
    acfg.home_mode[1] = DR_HOME_SET_ABS;
    acfg.q_offset[1] = 65536 / 2;
    CHECK_EQ(dr_app_init(&g_app, &acfg, &ccfg, &hal), 0);
    hal_clock_sim_advance(&g_clk, 1000);
    dr_app_tick(&g_app, g_clk.now_us);
    hal_bus_tick(&g_bus);
    hal_can_frame_t sa;
    int got_sa = 0;
    while (hal_can_recv(hal_bus_node(&g_bus, 2), &sa) == 1) {
        dr_rad_q16_t pos;
        uint8_t nd;
        if (dr_odrv_decode_set_absolute_position(&pos, &nd, &sa) == DR_CAN_OK) {
            got_sa++;
            CHECK_EQ(nd, 1);
            CHECK_NEAR(pos / 65536.0, (2.462 - 0.5) * 10.0, 1e-3);
        }
    }
    CHECK_EQ(got_sa, 1);
    CHECK_EQ(g_app.homed, 3u);
    return dr_test_end();
}
