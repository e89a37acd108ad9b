/* test_drv.c: firmware/can/drv.c: the per-axis driver state machine with the ODrive profile:
 * arming with retries, ARMED on the closed-loop heartbeat, heartbeat loss, axis error,
 * disarm, clear. */
#include "firmware/can/drv.h"
#include "firmware/can/odrive.h"
#include "tests/testlib.h"

static dr_drv_event_t hb(uint8_t node, int closed, uint32_t err)
{
    dr_drv_event_t ev = {0};
    ev.kind = DR_DRV_EV_HEARTBEAT;
    ev.node = node;
    ev.closed_loop = (uint8_t)closed;
    ev.error = err;
    return ev;
}

int main(void)
{
    dr_axis_cfg_t cfg;
    dr_axis_cfg_default(&cfg);
    CHECK_EQ(cfg.clear_grace_us, 150000u);
    cfg.clear_grace_us = 0; /* the grace after a clear is tested at the end */
    CHECK_EQ(cfg.hb_timeout_us, 500000u);
    CHECK_EQ(cfg.refresh_us, 200000u);
    /* the sequence below uses a 300 ms timeout and no refresh (refresh is tested at the end) */
    cfg.hb_timeout_us = 300000u;
    cfg.refresh_us = 0;
    const dr_drv_profile_t *p = &dr_odrv_profile;
    dr_axis_t ax;
    hal_can_frame_t out[8];
    dr_us_t t = 1000;
    dr_axis_init(&ax, 1, t);
    CHECK_EQ(ax.state, DR_AXIS_DISARMED);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 0, t), 0u);

    /* arm: 3 frames, then nothing until retry, then again */
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t), 3u);
    CHECK_EQ(out[2].id, DR_ODRV_ID(1, DR_ODRV_SET_AXIS_STATE));
    CHECK_EQ(ax.state, DR_AXIS_ARMING);
    dr_drv_event_t ev = hb(1, 0, 0);
    dr_axis_on_event(&ax, &cfg, &ev, t + 100000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 100000), 0u);
    dr_axis_on_event(&ax, &cfg, &ev, t + 200000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 200000), 3u); /* retry */
    ev = hb(0, 1, 0); /* another node's heartbeat changes nothing */
    dr_axis_on_event(&ax, &cfg, &ev, t + 250000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 250000), 0u);
    CHECK_EQ(ax.state, DR_AXIS_ARMING);
    ev = hb(1, 1, 0);
    dr_axis_on_event(&ax, &cfg, &ev, t + 300000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 300000), 0u);
    CHECK_EQ(ax.state, DR_AXIS_ARMED);
    CHECK_EQ(ax.faults, 0);

    /* driver fell back to idle: re-arm */
    ev = hb(1, 0, 0);
    dr_axis_on_event(&ax, &cfg, &ev, t + 400000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 400000), 3u);
    CHECK_EQ(ax.state, DR_AXIS_ARMING);
    ev = hb(1, 1, 0);
    dr_axis_on_event(&ax, &cfg, &ev, t + 450000);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 450000);
    CHECK_EQ(ax.state, DR_AXIS_ARMED);

    /* heartbeat lost: fault, disarm frames once, then silence */
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 450000 + 300000), 0u);
    CHECK_EQ(ax.state, DR_AXIS_ARMED);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 450000 + 300001), 2u);
    CHECK_EQ(out[1].data[0], DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(ax.state, DR_AXIS_FAULT);
    CHECK_EQ(ax.faults, DR_AXIS_FAULT_HEARTBEAT);
    CHECK_EQ(ax.hb_lost, 1u);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 900000), 0u);
    /* a heartbeat comes back: the fault stays latched until cleared */
    dr_axis_on_event(&ax, &cfg, &ev, t + 950000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 950000), 0u);
    CHECK_EQ(ax.state, DR_AXIS_FAULT);
    dr_axis_clear(&ax, t + 960000);
    CHECK_EQ(ax.state, DR_AXIS_DISARMED);
    /* clear-errors then the arm frames */
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 960000), 4u);
    CHECK_EQ(out[0].id, DR_ODRV_ID(1, DR_ODRV_CLEAR_ERRORS));
    CHECK_EQ(ax.state, DR_AXIS_ARMING);

    /* axis error while armed */
    dr_axis_on_event(&ax, &cfg, &ev, t + 970000);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 970000);
    CHECK_EQ(ax.state, DR_AXIS_ARMED);
    ev = hb(1, 1, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
    dr_axis_on_event(&ax, &cfg, &ev, t + 980000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 980000), 2u);
    CHECK_EQ(ax.faults, DR_AXIS_FAULT_ERROR);
    CHECK_EQ(ax.axis_error, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
    CHECK_EQ(ax.error_faults, 1u);

    /* disarm on request */
    dr_axis_clear(&ax, t + 990000);
    ev = hb(1, 1, 0);
    dr_axis_on_event(&ax, &cfg, &ev, t + 990000);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 990000);
    dr_axis_on_event(&ax, &cfg, &ev, t + 995000);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, t + 995000);
    CHECK_EQ(ax.state, DR_AXIS_ARMED);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 0, t + 996000), 2u);
    CHECK_EQ(ax.state, DR_AXIS_DISARMED);
    /* the output array bound is respected */
    CHECK_EQ(dr_axis_step(out, 2, &cfg, p, &ax, 1, t + 997000), 0u);

    /* refresh while ARMED: Set_Controller_Mode every refresh_us (the heartbeat cannot tell a
     * lost mode command), nothing in between */
    cfg.refresh_us = 200000u;
    dr_axis_init(&ax, 1, 0);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, 0);
    ev = hb(1, 1, 0);
    dr_axis_on_event(&ax, &cfg, &ev, 50000);
    CHECK_EQ(dr_axis_step(out, 8, &cfg, p, &ax, 1, 50000), 0u);
    CHECK_EQ(ax.state, DR_AXIS_ARMED);
    unsigned refreshes = 0;
    for (dr_us_t now = 51000; now <= 1050000; now += 1000) {
        if (now % 100000u == 0u)
            dr_axis_on_event(&ax, &cfg, &ev, now);
        unsigned n = dr_axis_step(out, 8, &cfg, p, &ax, 1, now);
        CHECK(n <= 1u);
        if (n == 1u) {
            uint32_t cm = 0, im = 0;
            uint8_t node = 0;
            CHECK_EQ(dr_odrv_decode_set_controller_mode(&cm, &im, &node, &out[0]), DR_CAN_OK);
            CHECK_EQ(cm, DR_ODRV_CONTROL_MODE_TORQUE);
            CHECK_EQ(im, DR_ODRV_INPUT_MODE_PASSTHROUGH);
            CHECK_EQ(node, 1);
            refreshes++;
        }
    }
    CHECK_EQ(refreshes, 5u); /* at 250, 450, 650, 850, 1050 ms */
    CHECK_EQ(ax.state, DR_AXIS_ARMED);

    /* watchdog across the 32-bit clock wrap */
    dr_axis_init(&ax, 0, 0xFFFFFF00u);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, 0xFFFFFF00u);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, 1000u);
    CHECK_EQ(ax.faults, 0);
    dr_axis_step(out, 8, &cfg, p, &ax, 1, 400000u);
    CHECK_EQ(ax.faults, DR_AXIS_FAULT_HEARTBEAT);

    /* clear grace: a heartbeat the driver sent before it took Clear_Errors still carries the
     * old error; within clear_grace_us of the clear it is ignored, after it latches again */
    cfg.clear_grace_us = 150000u;
    dr_axis_init(&ax, 1, 0);
    ev = hb(1, 0, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
    dr_axis_on_event(&ax, &cfg, &ev, 10000);
    CHECK_EQ(ax.faults, DR_AXIS_FAULT_ERROR);
    CHECK_EQ(ax.errors_seen, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
    dr_axis_clear(&ax, 20000);
    CHECK_EQ(ax.errors_seen, 0u);
    dr_axis_on_event(&ax, &cfg, &ev, 100000);      /* in flight before the clear */
    CHECK_EQ(ax.faults, 0);
    dr_axis_on_event(&ax, &cfg, &ev, 20000 + 150000); /* the driver still reports it */
    CHECK_EQ(ax.faults, DR_AXIS_FAULT_ERROR);
    /* an unknown axis state (ODrive 0.6.11: 15, 16; later ones) is counted, not a fault */
    dr_axis_init(&ax, 1, 0);
    ev = hb(1, 0, 0);
    ev.state = 17;
    ev.unknown_state = 1;
    dr_axis_on_event(&ax, &cfg, &ev, 1000);
    CHECK_EQ(ax.unknown_states, 1u);
    CHECK_EQ(ax.faults, 0);
    return dr_test_end();
}
