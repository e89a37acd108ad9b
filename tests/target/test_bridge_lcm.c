/* test_bridge_lcm.c (label lcm): devreach-bridge's forwarding loop (tools/bridge/bridge.c) end
 * to end over LCM memq:// and an in-process CAN bus (hal/inproc) standing for the flash
 * target's bus: LCM fixations come out as HEAD_FIXATION frames, the controller's gaze requests
 * and heartbeat/status frames come out on LCM DEVREACH_GAZE / DEVREACH_STATUS, bad input is
 * counted, and with --gaze-from-lcm LCM gaze requests go to CAN and nothing loops; LCM operator
 * clears come out as OPERATOR_CLEAR frames; a message that is not its channel's type is counted
 * (decode_rej), never printed by LCM. */
#include <lcm/lcm.h>
#include <math.h>
#include <string.h>

#include "firmware/can/frames.h"
#include "hal/inproc/can_bus.h"
#include "tests/testlib.h"
#include "tools/bridge/bridge.h"

static struct {
    devreach_gaze_request_t gaze[16];
    unsigned n_gaze;
    devreach_arm_status_t status[16];
    unsigned n_status;
} got;

static void on_gaze(const lcm_recv_buf_t *rb, const char *ch, const devreach_gaze_request_t *m,
                    void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    if (got.n_gaze < 16u)
        got.gaze[got.n_gaze++] = *m;
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const devreach_arm_status_t *m,
                      void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    if (got.n_status < 16u)
        got.status[got.n_status++] = *m;
}

static devreach_fixation_t fix(int8_t kind, double pan, double tilt, int32_t seq)
{
    devreach_fixation_t m;
    memset(&m, 0, sizeof m);
    m.utime = 1000 + seq;
    m.seq = seq;
    m.kind = kind;
    m.pan_rad = pan;
    m.tilt_rad = tilt;
    m.confidence = 0.8;
    return m;
}

static hal_bus_t bus;

int main(void)
{
    lcm_t *lcm = lcm_create("memq://");
    CHECK(lcm != NULL);
    if (!lcm)
        return dr_test_end();
    CHECK_EQ(hal_bus_init(&bus, 2u, 1u), HAL_OK);
    hal_can_t *bridge_can = hal_bus_node(&bus, 0), *mcu = hal_bus_node(&bus, 1);
    devreach_gaze_request_t_subscription_t *sg =
        devreach_gaze_request_t_subscribe(lcm, DR_BRIDGE_CH_GAZE, on_gaze, NULL);
    devreach_arm_status_t_subscription_t *ss =
        devreach_arm_status_t_subscribe(lcm, DR_BRIDGE_CH_STATUS, on_status, NULL);

    static dr_bridge_t b;
    CHECK_EQ(dr_bridge_open(&b, bridge_can, lcm, 0), 0);

    /* LCM fixations -> CAN */
    devreach_fixation_t m = fix(DEVREACH_FIXATION_T_TARGET, 0.5, -0.8, 7);
    CHECK_EQ(devreach_fixation_t_publish(lcm, DR_BRIDGE_CH_FIXATION, &m), 0);
    m = fix(DEVREACH_FIXATION_T_HAND, NAN, -0.8, 8); /* rejected */
    CHECK_EQ(devreach_fixation_t_publish(lcm, DR_BRIDGE_CH_FIXATION, &m), 0);
    m = fix(DEVREACH_FIXATION_T_HAND, -0.25, -1.0, 9);
    CHECK_EQ(devreach_fixation_t_publish(lcm, DR_BRIDGE_CH_FIXATION, &m), 0);
    CHECK(dr_bridge_pump(&b, 0, 100u, 100) >= 2);
    CHECK_EQ(b.cnt.fix_fwd, 2);
    CHECK_EQ(b.cnt.fix_rej, 1);
    hal_can_frame_t f;
    uint32_t seq_state = 0xFFFFFFFFu;
    hal_fixation_t fx;
    CHECK_EQ(hal_can_recv(mcu, &f), 1);
    CHECK_EQ(dr_frm_fix_decode(&fx, &f, 55u, &seq_state), DR_CAN_OK);
    CHECK_EQ(fx.kind, HAL_FIX_TARGET);
    CHECK_EQ(fx.seq & 0xFFu, 7);
    CHECK_NEAR(fx.pan / 65536.0, 0.5, 1e-4);
    CHECK_EQ(hal_can_recv(mcu, &f), 1);
    CHECK_EQ(dr_frm_fix_decode(&fx, &f, 56u, &seq_state), DR_CAN_OK);
    CHECK_EQ(fx.kind, HAL_FIX_HAND);
    CHECK_NEAR(fx.tilt / 65536.0, -1.0, 1e-4);
    CHECK_EQ(hal_can_recv(mcu, &f), 0);

    /* LCM operator clears -> CAN OPERATOR_CLEAR; a bad mask and undecodable messages counted */
    devreach_operator_clear_t oc = {.utime = 5, .joints = 2};
    CHECK_EQ(devreach_operator_clear_t_publish(lcm, DR_BRIDGE_CH_OPERATOR_CLEAR, &oc), 0);
    oc.joints = 0x40; /* no joint 6 */
    CHECK_EQ(devreach_operator_clear_t_publish(lcm, DR_BRIDGE_CH_OPERATOR_CLEAR, &oc), 0);
    oc.joints = DEVREACH_OPERATOR_CLEAR_T_ALL;
    CHECK_EQ(devreach_operator_clear_t_publish(lcm, DR_BRIDGE_CH_OPERATOR_CLEAR, &oc), 0);
    const uint8_t junk[7] = {0xde, 0xad, 0xbe, 0xef, 1, 2, 3};
    CHECK_EQ(lcm_publish(lcm, DR_BRIDGE_CH_OPERATOR_CLEAR, junk, sizeof junk), 0);
    CHECK_EQ(lcm_publish(lcm, DR_BRIDGE_CH_FIXATION, junk, sizeof junk), 0);
    CHECK_EQ(devreach_operator_clear_t_publish(lcm, DR_BRIDGE_CH_FIXATION, &oc), 0); /* wrong type */
    (void)dr_bridge_pump(&b, 0, 150u, 150);
    CHECK_EQ(b.cnt.clear_fwd, 2);
    CHECK_EQ(b.cnt.clear_rej, 1);
    CHECK_EQ(b.cnt.decode_rej, 3);
    CHECK_EQ(b.cnt.fix_fwd, 2); /* unchanged */
    uint8_t cj = 0;
    CHECK_EQ(hal_can_recv(mcu, &f), 1);
    CHECK_EQ(dr_frm_operator_clear_decode(&cj, &f), DR_CAN_OK);
    CHECK_EQ(cj, 2);
    CHECK_EQ(hal_can_recv(mcu, &f), 1);
    CHECK_EQ(dr_frm_operator_clear_decode(&cj, &f), DR_CAN_OK);
    CHECK_EQ(cj, 0xFF);
    CHECK_EQ(hal_can_recv(mcu, &f), 0);

    /* the controller's frames -> LCM */
    CHECK_EQ(dr_frm_gaze_encode(&f, HAL_GAZE_HAND, 41), 0);
    CHECK_EQ(hal_can_send(mcu, &f), HAL_OK);
    hal_arm_status_t s;
    memset(&s, 0, sizeof s);
    s.q[0] = 65536 / 2;
    s.torque[1] = -65536;
    s.c[2] = 65536 / 4;
    hal_can_frame_t st[3];
    CHECK(dr_frm_status_encode(st, &s) >= 0);
    for (unsigned i = 0; i < 3u; i++)
        CHECK_EQ(hal_can_send(mcu, &st[i]), HAL_OK);
    dr_frm_ctrl_hb_t hb = { .mode = 0, .phase = 1, .faults = 0, .trials = 12 };
    CHECK(dr_frm_ctrl_hb_encode(&f, &hb) >= 0);
    CHECK_EQ(hal_can_send(mcu, &f), HAL_OK);
    hal_can_frame_t drv = { .id = DR_ODRV_ID(0, DR_ODRV_HEARTBEAT), .dlc = 8 };
    CHECK_EQ(hal_can_send(mcu, &drv), HAL_OK); /* driver traffic: not forwarded */
    hal_can_frame_t bad = st[0];
    bad.dlc = 2;
    CHECK_EQ(hal_can_send(mcu, &bad), HAL_OK);
    (void)dr_bridge_pump(&b, 0, 200u, 200);
    (void)dr_bridge_pump(&b, 0, 201u, 201); /* deliver what the bridge published */
    CHECK_EQ(b.cnt.gaze_to_lcm, 1);
    CHECK_EQ(b.cnt.status_pub, 2); /* torque frame and heartbeat */
    CHECK_EQ(b.cnt.other_frames, 1);
    CHECK_EQ(b.cnt.frame_rej, 1);
    CHECK_EQ(got.n_gaze, 1);
    CHECK_EQ(got.gaze[0].look_at, DEVREACH_GAZE_REQUEST_T_HAND);
    CHECK_EQ(got.gaze[0].seq, 41);
    CHECK_EQ(got.n_status, 2);
    CHECK_NEAR(got.status[0].q_rad[0], 0.5, 1e-4);
    CHECK_NEAR(got.status[0].torque_nm[1], -1.0, 0.01);
    CHECK_NEAR(got.status[0].c[2], 0.25, 1e-4);
    CHECK_EQ(got.status[1].trials, 12);
    CHECK_EQ(got.status[1].phase, 1);
    dr_bridge_close(&b);

    /* --gaze-from-lcm: LCM gaze -> CAN; a gaze frame on CAN is not published back */
    static dr_bridge_t b2;
    got.n_gaze = 0;
    CHECK_EQ(dr_bridge_open(&b2, bridge_can, lcm, 1), 0);
    devreach_gaze_request_t g = { .utime = 1, .seq = 5, .look_at = DEVREACH_GAZE_REQUEST_T_TARGET };
    CHECK_EQ(devreach_gaze_request_t_publish(lcm, DR_BRIDGE_CH_GAZE, &g), 0);
    g.look_at = 4; /* rejected */
    CHECK_EQ(devreach_gaze_request_t_publish(lcm, DR_BRIDGE_CH_GAZE, &g), 0);
    (void)dr_bridge_pump(&b2, 0, 300u, 300);
    CHECK_EQ(b2.cnt.gaze_to_can, 1);
    CHECK_EQ(b2.cnt.gaze_rej, 1);
    uint8_t look;
    uint32_t gseq;
    CHECK_EQ(hal_can_recv(mcu, &f), 1);
    CHECK_EQ(dr_frm_gaze_decode(&look, &gseq, &f), DR_CAN_OK);
    CHECK_EQ(look, HAL_GAZE_TARGET);
    CHECK_EQ(gseq, 5);
    CHECK_EQ(hal_can_send(mcu, &f), HAL_OK);
    (void)dr_bridge_pump(&b2, 0, 301u, 301);
    (void)dr_bridge_pump(&b2, 0, 302u, 302);
    CHECK_EQ(b2.cnt.gaze_to_lcm, 0);
    CHECK_EQ(got.n_gaze, 2); /* the test's own two publications, nothing from the bridge */
    dr_bridge_close(&b2);
    devreach_gaze_request_t_unsubscribe(lcm, sg);
    devreach_arm_status_t_unsubscribe(lcm, ss);
    lcm_destroy(lcm);
    return dr_test_end();
}
