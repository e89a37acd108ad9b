/* test_drivers.c: sim/drivers.c against the firmware's own ODrive codec (firmware/can/odrive.h,
 * integer float32): the virtual drivers' frames decode, the firmware's commands drive them; the
 * axis state machine, torque limit, bad frames, rates and the command watchdog; ODrive's
 * semantics: any frame feeds the watchdog, Get_Version (0.6 only), Reboot, Set_Absolute_Position,
 * the 0.5 heartbeat layout and error bits; fault injection (sim_inj_*, devreach-sim --inject):
 * the parser, and each kind on the bus as a board or a lying bus shows it. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/can/odrive.h"
#include "sim/bus.h"
#include "sim/drivers.h"
#include "tests/testlib.h"

static sim_bus_t bus;
static sim_drv_bank_t bank;
static hal_can_t *host;
static int n_version;

static void host_send(const hal_can_frame_t *f)
{
    CHECK_EQ(hal_can_send(host, f), HAL_OK);
}

static void arm(uint8_t node, dr_us_t now)
{
    hal_can_frame_t f;
    dr_odrv_encode_set_controller_mode(&f, node, DR_ODRV_CONTROL_MODE_TORQUE,
                                       DR_ODRV_INPUT_MODE_PASSTHROUGH);
    host_send(&f);
    dr_odrv_encode_set_input_torque(&f, node, 0);
    host_send(&f);
    dr_odrv_encode_set_axis_state(&f, node, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    host_send(&f);
    sim_drv_bank_poll(&bank, now);
}

static void torque(uint8_t node, double nm, dr_us_t now)
{
    hal_can_frame_t f;
    dr_odrv_encode_set_input_torque(&f, node, (dr_nm_q16_t)lround(nm * 65536.0));
    host_send(&f);
    sim_drv_bank_poll(&bank, now);
}

/* Drain the host's queue; decode everything with the firmware codec. Returns the last
 * heartbeat of node (state in *hb) and counts frames per kind. */
static void drain(uint8_t node, dr_odrv_heartbeat_t *hb, dr_odrv_estimates_t *est, int *n_hb,
                  int *n_est)
{
    hal_can_frame_t f;
    while (hal_can_recv(host, &f) == 1) {
        uint8_t nd = 0xFF;
        if (DR_ODRV_CMD_OF(f.id) == DR_ODRV_HEARTBEAT) {
            dr_odrv_heartbeat_t h;
            CHECK_EQ(dr_odrv_decode_heartbeat(&h, &nd, &f), DR_CAN_OK);
            if (nd == node) {
                if (hb)
                    *hb = h;
                if (n_hb)
                    (*n_hb)++;
            }
        } else if (DR_ODRV_CMD_OF(f.id) == DR_ODRV_GET_ENCODER_ESTIMATES) {
            dr_odrv_estimates_t e;
            CHECK_EQ(dr_odrv_decode_estimates(&e, &nd, &f), DR_CAN_OK);
            if (nd == node) {
                if (est)
                    *est = e;
                if (n_est)
                    (*n_est)++;
            }
        } else if (DR_ODRV_CMD_OF(f.id) == DR_ODRV_GET_VERSION) {
            n_version++;
        } else {
            CHECK(0); /* drivers send nothing else */
        }
    }
}

/* Parse: good specs and their fields, bad ones rejected with a reason. */
static void test_inject_parse(void)
{
    sim_inj_t in;
    char err[256];
    CHECK_EQ(sim_inj_parse(&in, "estop@2.5:1", err, sizeof err), 0);
    CHECK_EQ(in.kind, SIM_INJ_ESTOP);
    CHECK_EQ(in.at_us, 2500000u);
    CHECK_EQ(in.node, 1);
    CHECK_EQ(sim_inj_parse(&in, "error:0x2000@3", err, sizeof err), 0);
    CHECK_EQ(in.kind, SIM_INJ_ERROR);
    CHECK_EQ(in.arg_u, 0x2000u);
    CHECK_EQ(in.node, -1);
    CHECK_EQ(sim_inj_parse(&in, "state:42@0:0", err, sizeof err), 0);
    CHECK_EQ(in.arg_u, 42u);
    CHECK_EQ(sim_inj_parse(&in, "jump:-0.25@1:1", err, sizeof err), 0);
    CHECK_NEAR(in.arg, -0.25, 0);
    CHECK_EQ(sim_inj_parse(&in, "wrong-node@1:1", err, sizeof err), 0);
    CHECK_EQ(in.arg_u, SIM_INJ_OTHER_NODE);
    CHECK_EQ(sim_inj_parse(&in, "wrong-node:9@1:1", err, sizeof err), 0);
    CHECK_EQ(in.arg_u, 9u);
    CHECK_EQ(sim_inj_parse(&in, "burst:0.1@4", err, sizeof err), 0);
    CHECK_EQ(sim_inj_parse(&in, "freeze:2@4:0", err, sizeof err), 0);
    CHECK_EQ(sim_inj_parse(&in, "reboot@1", err, sizeof err), 0);
    const char *bad[] = {"estop",        "estop@",        "estop@-1",    "estop@1:64",
                         "estop:1@1",    "error@1",       "error:0@1",   "error:-1@1",
                         "state:256@1",  "jump:0@1",      "jump:nan@1",  "freeze:0@1",
                         "burst@1",      "wrong-node@1",  "wrong-node:64@1:0", "melt@1",
                         "estop@1:0:1",  "estop@4001",    "error:0x1g@1", ""};
    for (unsigned i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = 0;
        int rc = sim_inj_parse(&in, bad[i], err, sizeof err);
        if (rc == 0)
            printf("accepted bad spec '%s'\n", bad[i]);
        CHECK_EQ(rc, -1);
        CHECK(err[0] != 0);
    }
    printf("parse error example: %s\n", err);
}

/* Publish one estimate of each node at t (forcing the schedule) and drain node's. */
static void one_estimate(uint8_t node, dr_us_t t, const double q[2], const double qd[2],
                         dr_odrv_estimates_t *est, int *n_est)
{
    bank.drv[0].next_enc_us = bank.drv[1].next_enc_us = t;
    bank.drv[0].next_hb_us = bank.drv[1].next_hb_us = t + 1000000u;
    sim_drv_bank_poll(&bank, t);
    sim_drv_bank_publish(&bank, t, q, qd);
    drain(node, NULL, est, NULL, n_est);
}

/* Each kind on a fresh bank, through the firmware's decoder. */
static void test_inject_kinds(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    sim_bus_init(&bus, 2);
    host = sim_bus_port(&bus, 0);
    sim_drv_bank_init(&bank, &p, sim_bus_port(&bus, 1), 0);
    const uint8_t n0 = (uint8_t)p.node_id[0], n1 = (uint8_t)p.node_id[1];
    const double q[2] = {0.5, 1.5}, qd[2] = {0, 0};
    sim_inj_t in;
    char err[256];
    const char *specs[] = {"estop@0.1:0", "error:0x2000@0.2:1", "state:42@0.3:0",
                           "reboot@0.4:1", "jump:0.1@1.5:1",    "freeze:0.05@1.6:0",
                           "wrong-node@1.7:1", "burst:0.02@1.8"};
    for (unsigned i = 0; i < sizeof specs / sizeof specs[0]; i++) {
        CHECK_EQ(sim_inj_parse(&in, specs[i], err, sizeof err), 0);
        CHECK_EQ(sim_drv_bank_inject(&bank, &in), 0);
    }
    CHECK_EQ(sim_inj_parse(&in, "estop@1:9", err, sizeof err), 0);
    CHECK_EQ(sim_drv_bank_inject(&bank, &in), -1); /* node 9 is none of the bank's */
    arm(n0, 1000);
    arm(n1, 1000);
    dr_odrv_heartbeat_t hb;
    dr_odrv_estimates_t est;
    int nest = 0;
    hal_can_frame_t f;

    /* estop: ESTOP_REQUESTED latched, IDLE; stays over a re-arm until Clear_Errors */
    torque(n1, 0.5, 50000);
    torque(n1, 0.5, 100000);
    CHECK_EQ(bank.n_fired, 1u);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(bank.drv[0].axis_error, DR_ODRV_ERROR_ESTOP_REQUESTED);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    arm(n0, 110000);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    dr_odrv_encode_clear_errors(&f, n0);
    host_send(&f);
    arm(n0, 120000);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);

    /* error:MOTOR_OVER_TEMP: latched, IDLE, shown in the heartbeat, cleared by Clear_Errors */
    torque(n1, 0.5, 150000);
    torque(n1, 0.5, 190000);
    sim_drv_bank_poll(&bank, 200000);
    CHECK_EQ(bank.drv[1].axis_error, DR_ODRV_ERROR_MOTOR_OVER_TEMP);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_NEAR(sim_drv_torque(&bank.drv[1]), 0, 0);
    bank.drv[1].next_hb_us = 200000;
    sim_drv_bank_publish(&bank, 200000, q, qd);
    drain(n1, &hb, NULL, NULL, NULL);
    CHECK_EQ(hb.axis_error, DR_ODRV_ERROR_MOTOR_OVER_TEMP);
    dr_odrv_encode_clear_errors(&f, n1);
    host_send(&f);
    arm(n1, 210000);
    CHECK_EQ(bank.drv[1].axis_error, 0u);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);

    /* state:42: the heartbeat says 42 (the firmware's decoder counts it unknown), no torque,
     * no error; a request for closed loop ends it */
    torque(n0, 0.5, 290000);
    sim_drv_bank_poll(&bank, 300000);
    CHECK_EQ(bank.drv[0].axis_state, 42u);
    CHECK_EQ(bank.drv[0].axis_error, 0u);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), 0, 0);
    sim_drv_heartbeat_frame(&bank.drv[0], &f);
    dr_drv_event_t ev;
    CHECK(dr_odrv_profile.decode(&ev, &f) > 0);
    CHECK_EQ(ev.unknown_state, 1);
    CHECK_EQ(ev.closed_loop, 0);
    arm(n0, 310000);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);

    /* reboot: silent, then IDLE with no error */
    sim_drv_bank_poll(&bank, 400000);
    CHECK_EQ(bank.drv[1].stats.reboots, 1u);
    CHECK_EQ(bank.drv[1].rebooting, 1);
    drain(n1, NULL, NULL, NULL, NULL);
    nest = 0;
    one_estimate(n1, 500000, q, qd, &est, &nest);
    CHECK_EQ(nest, 0);
    sim_drv_bank_poll(&bank, 400000 + SIM_DRV_REBOOT_US);
    CHECK_EQ(bank.drv[1].rebooting, 0);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(bank.drv[1].axis_error, 0u);
    one_estimate(n1, 400000 + SIM_DRV_REBOOT_US, q, qd, &est, &nest);
    CHECK_EQ(nest, 1);
    CHECK_NEAR(est.pos / 65536.0, q[1], 1e-3);
    arm(n1, 1450000);

    /* jump: the elbow's estimates 0.1 turn off from then on, the shoulder's untouched */
    dr_odrv_estimates_t e0;
    one_estimate(n1, 1500000, q, qd, &est, NULL);
    CHECK_EQ(bank.n_fired, 5u);
    CHECK_NEAR(est.pos / 65536.0, q[1] + 0.1 * 6.283185307, 1e-3);
    one_estimate(n1, 1501000, q, qd, &est, NULL);
    CHECK_NEAR(est.pos / 65536.0, q[1] + 0.1 * 6.283185307, 1e-3);
    one_estimate(n0, 1502000, q, qd, &e0, NULL);
    CHECK_NEAR(e0.pos / 65536.0, q[0], 1e-3);

    /* freeze: the shoulder repeats its first frozen payload for 50 ms, the heartbeat goes on */
    const double q2[2] = {0.9, 1.5}, q3[2] = {1.1, 1.5};
    one_estimate(n0, 1600000, q, qd, &e0, NULL);
    one_estimate(n0, 1610000, q2, qd, &e0, NULL);
    CHECK_NEAR(e0.pos / 65536.0, q[0], 1e-3);
    bank.drv[0].next_hb_us = 1620000;
    sim_drv_bank_publish(&bank, 1620000, q2, qd);
    int nhb = 0;
    drain(n0, &hb, NULL, &nhb, NULL);
    CHECK_EQ(nhb, 1);
    one_estimate(n0, 1660000, q3, qd, &e0, NULL);
    CHECK_NEAR(e0.pos / 65536.0, q3[0], 1e-3); /* 50 ms later: it moves again */

    /* wrong-node: the elbow's estimates come with the shoulder's node id */
    int n0_est = 0, n1_est = 0;
    one_estimate(n1, 1700000, q3, qd, NULL, &n1_est);
    CHECK_EQ(n1_est, 0);
    one_estimate(n0, 1701000, q3, qd, NULL, &n0_est);
    CHECK_EQ(n0_est, 2);
    CHECK(bank.drv[1].lie.lied > 0u);

    /* burst: 20 ms of nothing from either node, then every held frame at once */
    n0_est = 0;
    for (dr_us_t t = 1800000; t < 1820000; t += 1000)
        one_estimate(n0, t, q3, qd, NULL, &n0_est);
    CHECK_EQ(n0_est, 0);
    one_estimate(n0, 1820000, q3, qd, NULL, &n0_est);
    CHECK_EQ(n0_est, 2 * 21); /* 20 held of each driver (the elbow's say node 0) + 1 each */
    CHECK_EQ(bank.drv[0].lie.held_dropped, 0u);
    CHECK_EQ(bank.n_fired, 8u);
    CHECK_EQ(bank.drv[1].stats.tx_dropped, 0u);
}

int main(void)
{
    test_inject_parse();
    test_inject_kinds();
    sim_plant_t p;
    sim_plant_default(&p);
    sim_bus_init(&bus, 2);
    host = sim_bus_port(&bus, 0);
    sim_drv_bank_init(&bank, &p, sim_bus_port(&bus, 1), 0);
    const uint8_t n0 = (uint8_t)p.node_id[0], n1 = (uint8_t)p.node_id[1];
    const double q[2] = {1.2345, -0.5432}, qd[2] = {0.75, -2.5};

    /* at start: heartbeats say IDLE with no error; estimates decode to q, qd */
    dr_odrv_heartbeat_t hb;
    dr_odrv_estimates_t est;
    int nhb = 0, nest = 0;
    sim_drv_bank_publish(&bank, 0, q, qd);
    memset(&hb, 0xAA, sizeof hb);
    drain(n1, &hb, &est, &nhb, &nest);
    CHECK_EQ(nhb, 1);
    CHECK_EQ(nest, 1);
    CHECK_EQ(hb.axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(hb.axis_error, 0);
    CHECK_NEAR(est.pos / 65536.0, q[1], 6.2832 / p.encoder_cpr + 1e-4);
    CHECK_NEAR(est.vel / 65536.0, qd[1], 1e-4);

    /* torque before closed loop is not applied */
    torque(n0, 1.0, 1000);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), 0, 0);

    /* the firmware's arm sequence closes the loop; torques pass, clamped to the limit */
    arm(n0, 2000);
    arm(n1, 2000);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    torque(n0, 1.5, 3000);
    torque(n1, -0.25, 3000);
    double tau[2];
    sim_drv_bank_torque(&bank, tau);
    CHECK_NEAR(tau[0], 1.5, 1e-4);
    CHECK_NEAR(tau[1], -0.25, 1e-4);
    torque(n0, 10.0, 4000);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), p.torque_limit_nm[0], 1e-9);
    CHECK_EQ(bank.drv[0].stats.clamped, 1);
    torque(n1, -10.0, 4000);
    CHECK_NEAR(sim_drv_torque(&bank.drv[1]), -p.torque_limit_nm[1], 1e-9);

    /* bad frames are counted, never applied */
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(n0, DR_ODRV_SET_INPUT_TORQUE);
    f.dlc = 2;
    host_send(&f);
    f.dlc = 4;
    f.data[0] = 0x00; /* quiet NaN, little-endian 0x7FC00000 */
    f.data[1] = 0x00;
    f.data[2] = 0xC0;
    f.data[3] = 0x7F;
    host_send(&f);
    f.id = DR_ODRV_ID(n0, 0x1Fu);
    host_send(&f);
    f.id = DR_ODRV_ID(0x20u, DR_ODRV_SET_INPUT_TORQUE); /* another node */
    host_send(&f);
    sim_drv_bank_poll(&bank, 5000);
    CHECK_EQ(bank.drv[0].stats.rejected, 2);
    CHECK_EQ(bank.drv[0].stats.unknown, 1);
    CHECK_EQ(bank.foreign, 1);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), p.torque_limit_nm[0], 1e-9);

    /* rates over one second: heartbeat 10 Hz, estimates 1 kHz per node; heartbeat shows 8 */
    drain(n0, NULL, NULL, NULL, NULL);
    nhb = nest = 0;
    for (dr_us_t t = 10000; t < 1010000; t += 1000) {
        if (t % 20000 == 0) {
            torque(n0, 0.5, t);
            torque(n1, 0.5, t);
        }
        sim_drv_bank_poll(&bank, t);
        sim_drv_bank_publish(&bank, t, q, qd);
        drain(n0, &hb, NULL, &nhb, &nest);
    }
    printf("1 s: %d heartbeats, %d estimates from node %u\n", nhb, nest, n0);
    CHECK_EQ(nhb, 10);
    CHECK_EQ(nest, 1000);
    CHECK_EQ(hb.axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    CHECK_EQ(bank.drv[0].stats.watchdog_trips, 0);

    /* watchdog: commands stop at t0; the axis trips after watchdog_ms, not before */
    dr_us_t t0 = 1010000;
    torque(n0, 0.5, t0);
    torque(n1, 0.5, t0);
    dr_us_t wd = (dr_us_t)(p.watchdog_ms * 1000);
    sim_drv_bank_poll(&bank, t0 + wd);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    torque(n1, 0.5, t0 + wd); /* the elbow keeps being fed */
    sim_drv_bank_poll(&bank, t0 + wd + 1000);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(bank.drv[0].axis_error, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), 0, 0);
    CHECK_EQ(bank.drv[0].stats.watchdog_trips, 1);
    /* the heartbeat reports it through the firmware codec */
    drain(n0, NULL, NULL, NULL, NULL);
    bank.drv[0].next_hb_us = t0 + wd + 2000;
    sim_drv_bank_publish(&bank, t0 + wd + 2000, q, qd);
    drain(n0, &hb, NULL, NULL, NULL);
    CHECK_EQ(hb.axis_error, DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
    CHECK_EQ(hb.axis_state, DR_ODRV_AXIS_STATE_IDLE);
    /* commands do nothing until Clear_Errors; re-arming is refused while the error is latched */
    torque(n0, 1.0, t0 + wd + 3000);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), 0, 0);
    arm(n0, t0 + wd + 4000);
    CHECK_EQ(bank.drv[0].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(bank.drv[0].stats.refused, 1);
    dr_odrv_encode_clear_errors(&f, n0);
    host_send(&f);
    sim_drv_bank_poll(&bank, t0 + wd + 5000);
    CHECK_EQ(bank.drv[0].axis_error, 0);
    arm(n0, t0 + wd + 6000);
    torque(n0, 1.0, t0 + wd + 6000);
    CHECK_NEAR(sim_drv_torque(&bank.drv[0]), 1.0, 1e-4);

    /* Estop latches ESTOP_REQUESTED and idles the axis */
    dr_odrv_encode_estop(&f, n1);
    host_send(&f);
    sim_drv_bank_poll(&bank, t0 + wd + 7000);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK(bank.drv[1].axis_error & SIM_DRV_ERROR_ESTOP_REQUESTED);

    /* RTR Get_Encoder_Estimates is answered at the next publish, off-schedule */
    drain(n0, NULL, NULL, NULL, NULL);
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(n1, DR_ODRV_GET_ENCODER_ESTIMATES);
    f.flags = HAL_CAN_RTR;
    host_send(&f);
    sim_drv_bank_poll(&bank, t0 + wd + 7100);
    bank.drv[0].next_enc_us = bank.drv[1].next_enc_us = t0 + wd + 50000;
    nest = 0;
    sim_drv_bank_publish(&bank, t0 + wd + 7100, q, qd);
    drain(n1, NULL, &est, NULL, &nest);
    CHECK_EQ(nest, 1);

    /* ODrive's watchdog is fed by every frame to the axis, not only torques */
    dr_us_t t1 = t0 + wd + 10000;
    dr_odrv_encode_clear_errors(&f, n1);
    host_send(&f);
    sim_drv_bank_poll(&bank, t1);
    arm(n1, t1);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    for (dr_us_t t = t1; t < t1 + 3 * wd; t += wd / 2) {
        dr_odrv_encode_set_controller_mode(&f, n1, DR_ODRV_CONTROL_MODE_TORQUE,
                                           DR_ODRV_INPUT_MODE_PASSTHROUGH);
        host_send(&f);
        sim_drv_bank_poll(&bank, t);
    }
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    CHECK_EQ(bank.drv[1].stats.watchdog_trips, 0);

    /* Get_Version (RTR): answered by a 0.6 driver with protocol 2, firmware 0.6.x */
    drain(n0, NULL, NULL, NULL, NULL);
    dr_odrv_encode_get_version_request(&f, n1);
    host_send(&f);
    dr_us_t t2 = t1 + 3 * wd;
    sim_drv_bank_poll(&bank, t2);
    bank.drv[0].next_enc_us = bank.drv[1].next_enc_us = t2 + 50000;
    bank.drv[0].next_hb_us = bank.drv[1].next_hb_us = t2 + 50000;
    n_version = 0;
    sim_drv_bank_publish(&bank, t2, q, qd);
    drain(n1, NULL, NULL, NULL, NULL);
    CHECK_EQ(n_version, 1);
    CHECK_EQ(bank.drv[1].stats.version_answers, 1u);

    /* Set_Absolute_Position: the estimates report the new position from then on */
    dr_odrv_encode_set_absolute_position(&f, n1, 3 * DR_RAD_Q16_2PI); /* 3 turns */
    host_send(&f);
    sim_drv_bank_poll(&bank, t2 + 1000);
    bank.drv[1].next_enc_us = t2 + 1000;
    sim_drv_bank_publish(&bank, t2 + 1000, q, qd);
    drain(n1, NULL, &est, NULL, NULL);
    CHECK_NEAR(est.pos / 65536.0, 3.0 * 6.283185307, 1e-3);

    /* Reboot: silent (no heartbeat, commands ignored) for reboot_us, then IDLE, no error */
    dr_us_t t3 = t2 + 10000;
    bank.drv[1].axis_error = DR_ODRV_ERROR_ESTOP_REQUESTED;
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(n1, DR_ODRV_REBOOT);
    f.dlc = 1; /* Action 0: reboot */
    host_send(&f);
    sim_drv_bank_poll(&bank, t3);
    CHECK_EQ(bank.drv[1].stats.reboots, 1u);
    nhb = nest = 0;
    for (dr_us_t t = t3; t < t3 + SIM_DRV_REBOOT_US - 1000; t += 10000) {
        arm(n1, t);
        sim_drv_bank_publish(&bank, t, q, qd);
        drain(n1, NULL, NULL, &nhb, &nest);
    }
    CHECK_EQ(nhb + nest, 0);
    CHECK_EQ(bank.drv[1].axis_state, DR_ODRV_AXIS_STATE_IDLE);
    sim_drv_bank_poll(&bank, t3 + SIM_DRV_REBOOT_US);
    sim_drv_bank_publish(&bank, t3 + SIM_DRV_REBOOT_US, q, qd);
    drain(n1, &hb, &est, &nhb, NULL);
    CHECK_EQ(nhb, 1);
    CHECK_EQ(hb.axis_state, DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(hb.axis_error, 0u);
    CHECK_NEAR(est.pos / 65536.0, q[1], 1e-3); /* the absolute position is forgotten */

    /* 0.5: its heartbeat layout, its watchdog bit, no Get_Version answer */
    sim_drv_cfg_t c5 = bank.drv[0].cfg;
    c5.version = DR_ODRV_V05;
    sim_drv_init(&bank.drv[0], &c5, 0);
    arm(n0, 1000);
    sim_drv_bank_poll(&bank, 1000 + wd + 1000);
    CHECK_EQ(bank.drv[0].axis_error, DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED);
    hal_can_frame_t h;
    sim_drv_heartbeat_frame(&bank.drv[0], &h);
    dr_odrv05_heartbeat_t h5;
    uint8_t nd;
    CHECK_EQ(dr_odrv05_decode_heartbeat(&h5, &nd, &h), DR_CAN_OK);
    CHECK_EQ(h5.axis_error, DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED);
    CHECK_EQ(h5.traj_done, 1);
    CHECK_EQ(h5.motor_error, 0);
    drain(n0, NULL, NULL, NULL, NULL);
    dr_odrv_encode_get_version_request(&f, n0);
    host_send(&f);
    sim_drv_bank_poll(&bank, 3000000);
    n_version = 0;
    sim_drv_bank_publish(&bank, 3000000, q, qd);
    drain(n0, NULL, NULL, NULL, NULL);
    CHECK_EQ(n_version, 0);
    dr_odrv05_encode_clear_errors(&f, n0); /* DLC 0 */
    host_send(&f);
    sim_drv_bank_poll(&bank, 3001000);
    CHECK_EQ(bank.drv[0].axis_error, 0u);
    return dr_test_end();
}
