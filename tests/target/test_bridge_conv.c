/* test_bridge_conv.c (label unit): devreach-bridge's conversions (tools/bridge/bridge_conv.c):
 * LCM fixations to HEAD_FIXATION frames, gaze requests both ways, the controller's heartbeat and
 * status frames to an LCM status, and every rejection path. */
#include <math.h>
#include <string.h>

#include "firmware/can/frames.h"
#include "tests/testlib.h"
#include "tools/bridge/bridge_conv.h"

static devreach_fixation_t fix(int8_t kind, double pan, double tilt, double conf, int32_t seq)
{
    devreach_fixation_t m;
    memset(&m, 0, sizeof m);
    m.utime = 1234567890123LL;
    m.seq = seq;
    m.kind = kind;
    m.pan_rad = pan;
    m.tilt_rad = tilt;
    m.confidence = conf;
    return m;
}

static void test_fixation(void)
{
    hal_fixation_t fx;
    devreach_fixation_t m = fix(DEVREACH_FIXATION_T_HAND, 0.5, -0.8, 0.75, 42);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_OK);
    CHECK_EQ(fx.kind, HAL_FIX_HAND);
    CHECK_EQ(fx.seq, 42);
    CHECK_EQ(fx.pan, 32768);
    CHECK_EQ(fx.tilt, -52429); /* -0.8 * 65536 = -52428.8 */
    CHECK_EQ(fx.confidence, 49152);
    CHECK_EQ(fx.t_us, (dr_us_t)(1234567890123ULL & 0xFFFFFFFFu));

    /* through the frame and back: within the frame's 1e-4 resolution */
    static const double pans[] = { 0.0, 1e-5, -1.234567, 3.1416, -3.1416, 2.0, 0.278 };
    for (unsigned i = 0; i < sizeof pans / sizeof pans[0]; i++) {
        hal_can_frame_t f;
        m = fix(DEVREACH_FIXATION_T_TARGET, pans[i], -pans[i] / 3.0, 0.9, (int32_t)(300 + i));
        CHECK_EQ(dr_bridge_fix_to_frame(&f, &m), DR_BRIDGE_OK);
        CHECK_EQ(f.id, dr_msg_can_id(DR_MSG_HEAD_FIXATION, 0));
        uint32_t seq_state = 0xFFFFFFFFu;
        hal_fixation_t back;
        CHECK_EQ(dr_frm_fix_decode(&back, &f, 777u, &seq_state), DR_CAN_OK);
        CHECK_EQ(back.kind, HAL_FIX_TARGET);
        CHECK_EQ(back.seq & 0xFFu, (uint32_t)(300 + i) & 0xFFu);
        CHECK_NEAR(back.pan / 65536.0, pans[i], 0.51e-4 + 1.0 / 65536.0);
        CHECK_NEAR(back.tilt / 65536.0, -pans[i] / 3.0, 0.51e-4 + 1.0 / 65536.0);
        CHECK_NEAR(back.confidence / 65536.0, 0.9, 0.51e-4 + 1.0 / 65536.0);
    }

    /* rejections, each with its own code */
    m = fix(0, NAN, 0.0, 1.0, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_ENAN);
    m = fix(0, 0.0, INFINITY, 1.0, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_ENAN);
    m = fix(0, 0.0, 0.0, -INFINITY, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_ENAN);
    m = fix(2, 0.0, 0.0, 1.0, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_EKIND);
    m = fix(-1, 0.0, 0.0, 1.0, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_EKIND);
    m = fix(0, 3.2, 0.0, 1.0, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_ERANGE);
    m = fix(0, 0.0, -1e9, 1.0, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_ERANGE);
    m = fix(0, 0.0, 0.0, 1.0001, 1);
    CHECK_EQ(dr_bridge_fix_from_lcm(&fx, &m), DR_BRIDGE_ERANGE);
    m = fix(0, 0.0, 0.0, -0.01, 1);
    CHECK_EQ(dr_bridge_fix_to_frame(&(hal_can_frame_t){ 0 }, &m), DR_BRIDGE_ERANGE);

    /* the rounding helper saturates */
    CHECK_EQ(dr_bridge_q16(1e12), INT32_MAX);
    CHECK_EQ(dr_bridge_q16(-1e12), INT32_MIN);
    CHECK_EQ(dr_bridge_q16(-0.5 / 65536.0), 0);
    CHECK_EQ(dr_bridge_q16(1.5 / 65536.0), 2);
}

static void test_gaze(void)
{
    devreach_gaze_request_t g = { .utime = 5, .seq = 123456, .look_at = 1 }, back;
    hal_can_frame_t f;
    CHECK_EQ(dr_bridge_gaze_to_frame(&f, &g), DR_BRIDGE_OK);
    CHECK_EQ(f.id, dr_msg_can_id(DR_MSG_GAZE_REQUEST, 0));
    CHECK_EQ(dr_bridge_gaze_from_frame(&back, &f, 99), DR_BRIDGE_OK);
    CHECK_EQ(back.look_at, 1);
    CHECK_EQ(back.seq, 123456);
    CHECK_EQ(back.utime, 99);
    g.look_at = 3;
    CHECK_EQ(dr_bridge_gaze_to_frame(&f, &g), DR_BRIDGE_EKIND);
    /* a wrong DLC, another id, an extended frame */
    hal_can_frame_t bad = f;
    bad.dlc = 3;
    CHECK_EQ(dr_bridge_gaze_from_frame(&back, &bad, 0), DR_BRIDGE_EFRAME);
    bad = f;
    bad.id = 0x123;
    CHECK_EQ(dr_bridge_gaze_from_frame(&back, &bad, 0), DR_BRIDGE_EID);
    bad = f;
    bad.flags = HAL_CAN_EFF;
    CHECK_EQ(dr_bridge_gaze_from_frame(&back, &bad, 0), DR_BRIDGE_EID);
    bad = f;
    bad.data[0] = 9; /* look_at out of range */
    CHECK_EQ(dr_bridge_gaze_from_frame(&back, &bad, 0), DR_BRIDGE_EFRAME);
}

static void test_status(void)
{
    hal_arm_status_t s;
    memset(&s, 0, sizeof s);
    s.mode = 1;
    s.phase = 2;
    s.faults = 0x0011;
    s.trials = 77;
    s.q[0] = dr_bridge_q16(-1.2345);
    s.q[1] = dr_bridge_q16(2.4);
    s.qd[0] = dr_bridge_q16(0.5);
    s.qd[1] = dr_bridge_q16(-3.25);
    for (int i = 0; i < 4; i++)
        s.c[i] = dr_bridge_q16(0.1 * (i + 1));
    s.torque[0] = dr_bridge_q16(1.5);
    s.torque[1] = dr_bridge_q16(-0.75);
    s.can_rejected = 12;
    s.fix_rejected = 3;

    hal_can_frame_t f[4];
    dr_frm_ctrl_hb_t hb = { .mode = s.mode, .phase = s.phase, .faults = s.faults,
                            .trials = s.trials };
    CHECK(dr_frm_ctrl_hb_encode(&f[0], &hb) >= 0);
    CHECK(dr_frm_status_encode(&f[1], &s) >= 0);

    dr_bridge_status_t st;
    dr_bridge_status_init(&st);
    CHECK_EQ(dr_bridge_status_take(&st, &f[1]), 0); /* joints */
    CHECK_EQ(dr_bridge_status_take(&st, &f[2]), 0); /* activation */
    CHECK_EQ(dr_bridge_status_take(&st, &f[3]), 1); /* torque ends the set */
    CHECK_EQ(dr_bridge_status_take(&st, &f[0]), 1); /* heartbeat */
    CHECK_EQ(st.have, 0xF);
    CHECK_EQ(st.frames, 4);

    devreach_arm_status_t m;
    dr_bridge_status_to_lcm(&m, &st, 4242);
    CHECK_EQ(m.utime, 4242);
    CHECK_EQ(m.mode, 1);
    CHECK_EQ(m.phase, 2);
    CHECK_EQ(m.faults, 0x11);
    CHECK_EQ(m.trials, 77);
    CHECK_NEAR(m.q_rad[0], -1.2345, 1e-4);
    CHECK_NEAR(m.q_rad[1], 2.4, 1e-4);
    CHECK_NEAR(m.qd_radps[0], 0.5, 0.01);
    CHECK_NEAR(m.qd_radps[1], -3.25, 0.01);
    for (int i = 0; i < 4; i++)
        CHECK_NEAR(m.c[i], 0.1 * (i + 1), 1e-4);
    CHECK_NEAR(m.torque_nm[0], 1.5, 0.01);
    CHECK_NEAR(m.torque_nm[1], -0.75, 0.01);
    CHECK_EQ(m.can_rejected, 12);
    CHECK_EQ(m.fix_rejected, 3);

    /* malformed and foreign frames */
    hal_can_frame_t bad = f[1];
    bad.dlc = 7;
    CHECK_EQ(dr_bridge_status_take(&st, &bad), DR_BRIDGE_EFRAME);
    bad = f[0];
    bad.dlc = 2;
    CHECK_EQ(dr_bridge_status_take(&st, &bad), DR_BRIDGE_EFRAME);
    bad = f[0];
    bad.data[0] = 200; /* mode out of range */
    CHECK_EQ(dr_bridge_status_take(&st, &bad), DR_BRIDGE_EFRAME);
    bad = f[0];
    bad.id = 0x7FF;
    CHECK_EQ(dr_bridge_status_take(&st, &bad), DR_BRIDGE_EID);
    bad = f[0];
    bad.flags = HAL_CAN_ERR;
    CHECK_EQ(dr_bridge_status_take(&st, &bad), DR_BRIDGE_EID);
    hal_can_frame_t gz;
    CHECK_EQ(dr_frm_gaze_encode(&gz, 0, 1), 0);
    CHECK_EQ(dr_bridge_status_take(&st, &gz), DR_BRIDGE_EID);
    CHECK_EQ(st.frames, 4); /* nothing counted by the rejections */
}

int main(void)
{
    test_fixation();
    test_gaze();
    test_status();
    return dr_test_end();
}
