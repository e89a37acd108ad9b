/* test_odrive.c: firmware/can/odrive.c: typed ODrive CANSimple frames (byte layout as ODrive
 * sends it, float32 fields against the C library), the profile's arm/disarm/decode. */
#include <math.h>
#include <string.h>

#include "firmware/can/odrive.h"
#include "tests/testlib.h"

#define DR_TEST_PI 3.14159265358979323846

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return b;
}

static float f32_at(const hal_can_frame_t *f, unsigned off)
{
    uint32_t b = (uint32_t)f->data[off] | (uint32_t)f->data[off + 1] << 8 |
                 (uint32_t)f->data[off + 2] << 16 | (uint32_t)f->data[off + 3] << 24;
    float v;
    memcpy(&v, &b, 4);
    return v;
}

static void put_f32(hal_can_frame_t *f, unsigned off, float v)
{
    uint32_t b = bits_of(v);
    for (unsigned i = 0; i < 4; i++)
        f->data[off + i] = (uint8_t)(b >> (8 * i));
}

int main(void)
{
    hal_can_frame_t f;
    uint8_t node = 0xFF;

    /* heartbeat: the bytes an ODrive sends */
    dr_odrv_heartbeat_t hb = {DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED, 8, 0, 1}, hb2;
    CHECK_EQ(dr_odrv_encode_heartbeat(&f, DR_NODE_ELBOW, &hb), 0);
    CHECK_EQ(f.id, 0x21u);
    CHECK_EQ(f.dlc, 8);
    const uint8_t want_hb[8] = {0, 0, 0, 1, 8, 0, 1, 0};
    CHECK(memcmp(f.data, want_hb, 8) == 0);
    CHECK_EQ(dr_odrv_decode_heartbeat(&hb2, &node, &f), DR_CAN_OK);
    CHECK_EQ(node, DR_NODE_ELBOW);
    CHECK_EQ(hb2.axis_error, hb.axis_error);
    CHECK_EQ(hb2.axis_state, 8);
    CHECK_EQ(hb2.traj_done, 1);
    f.data[4] = 15; /* HARMONIC_CALIBRATION (0.6.11), and states ODrive may add: decoded */
    CHECK_EQ(dr_odrv_decode_heartbeat(&hb2, &node, &f), DR_CAN_OK);
    CHECK_EQ(hb2.axis_state, 15);
    f.data[4] = 200;
    CHECK_EQ(dr_odrv_decode_heartbeat(&hb2, &node, &f), DR_CAN_OK);
    f.data[4] = 8;
    f.dlc = 6; /* the bytes the signals cover: 7 */
    CHECK_EQ(dr_odrv_decode_heartbeat(&hb2, &node, &f), DR_CAN_EDLC);

    /* encoder estimates: float32 turns from a real float, decoded to rad */
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(DR_NODE_SHOULDER, DR_ODRV_GET_ENCODER_ESTIMATES);
    f.dlc = 8;
    put_f32(&f, 0, 0.25f);
    put_f32(&f, 4, -1.5f);
    dr_odrv_estimates_t e;
    CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_OK);
    CHECK_EQ(node, DR_NODE_SHOULDER);
    CHECK_NEAR(e.pos / 65536.0, 0.25 * 2 * DR_TEST_PI, 2e-5);
    CHECK_NEAR(e.vel / 65536.0, -1.5 * 2 * DR_TEST_PI, 3e-5);
    for (float turns = -3.9f; turns < 3.9f; turns += 0.0137f) {
        put_f32(&f, 0, turns);
        CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_OK);
        CHECK_NEAR(e.pos / 65536.0, (double)turns * 2 * DR_TEST_PI, 1.5e-5 + fabs(turns) * 5e-6);
        hal_can_frame_t g;
        CHECK_EQ(dr_odrv_encode_estimates(&g, DR_NODE_SHOULDER, &e), 0);
        CHECK_NEAR(f32_at(&g, 0), turns, 4e-6);
    }
    put_f32(&f, 0, NAN);
    CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_ENAN);
    put_f32(&f, 0, INFINITY);
    CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_EINF);
    put_f32(&f, 0, 0.0f);
    put_f32(&f, 4, 17.0f); /* motor side: 17 turns/s is fine (the joint side is the app's) */
    CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_OK);
    put_f32(&f, 0, 4000.0f); /* a geared motor far from zero */
    CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_OK);
    CHECK_NEAR(e.pos / 65536.0, 4000.0 * 2 * DR_TEST_PI, 4000.0 * 2 * DR_TEST_PI * 1e-6);
    put_f32(&f, 0, 5001.0f); /* beyond what Q15.16 rad holds */
    CHECK_EQ(dr_odrv_decode_estimates(&e, &node, &f), DR_CAN_ERANGE);

    /* commands */
    uint32_t a, b;
    CHECK_EQ(dr_odrv_encode_set_axis_state(&f, 1, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL), 0);
    CHECK_EQ(f.id, 0x27u);
    CHECK_EQ(f.dlc, 8); /* ODrive's DBC */
    for (unsigned i = 4; i < 8; i++)
        CHECK_EQ(f.data[i], 0);
    CHECK_EQ(f.data[0], 8);
    CHECK_EQ(dr_odrv_decode_set_axis_state(&a, &node, &f), DR_CAN_OK);
    CHECK_EQ(a, 8u);
    f.dlc = 4; /* older tools send 4 bytes: ODrive reads the u32 */
    CHECK_EQ(dr_odrv_decode_set_axis_state(&a, &node, &f), DR_CAN_OK);
    f.dlc = 3;
    CHECK_EQ(dr_odrv_decode_set_axis_state(&a, &node, &f), DR_CAN_EDLC);
    CHECK_EQ(dr_odrv_encode_set_controller_mode(&f, 0, DR_ODRV_CONTROL_MODE_TORQUE,
                                                DR_ODRV_INPUT_MODE_PASSTHROUGH), 0);
    CHECK_EQ(f.id, 0x0Bu);
    CHECK_EQ(f.data[0], 1);
    CHECK_EQ(f.data[4], 1);
    CHECK_EQ(dr_odrv_decode_set_controller_mode(&a, &b, &node, &f), DR_CAN_OK);
    CHECK_EQ(a, 1u);
    CHECK_EQ(b, 1u);
    dr_nm_q16_t t;
    CHECK_EQ(dr_odrv_encode_set_input_torque(&f, 1, -3 * 65536 / 4), 0);
    CHECK_EQ(f.id, 0x2Eu);
    CHECK_EQ(f.dlc, 8);
    CHECK_EQ(bits_of(f32_at(&f, 0)), bits_of(-0.75f));
    CHECK_EQ(dr_odrv_decode_set_input_torque(&t, &node, &f), DR_CAN_OK);
    CHECK_EQ(t, -3 * 65536 / 4);
    f.dlc = 4;
    CHECK_EQ(dr_odrv_decode_set_input_torque(&t, &node, &f), DR_CAN_OK);
    CHECK_EQ(t, -3 * 65536 / 4);
    CHECK_EQ(dr_odrv_encode_set_input_torque(&f, 1, INT32_MAX), 1); /* clamped to 50 N m */
    CHECK_EQ(bits_of(f32_at(&f, 0)), bits_of(50.0f));
    CHECK_EQ(dr_odrv_encode_clear_errors(&f, 1), 0);
    CHECK_EQ(f.id, 0x38u);
    CHECK_EQ(f.dlc, 1);
    CHECK_EQ(dr_odrv_decode_clear_errors(&node, &f), DR_CAN_OK);
    f.dlc = 0;
    CHECK_EQ(dr_odrv_decode_clear_errors(&node, &f), DR_CAN_OK);
    f.dlc = 8;
    CHECK_EQ(dr_odrv_decode_clear_errors(&node, &f), DR_CAN_OK);
    CHECK_EQ(dr_odrv05_encode_clear_errors(&f, 1), 0);
    CHECK_EQ(f.id, 0x38u);
    CHECK_EQ(f.dlc, 0);
    f.dlc = 9;
    CHECK_EQ(dr_odrv_decode_clear_errors(&node, &f), DR_CAN_EDLC);

    /* 0.5 heartbeat: flags at bits 40, 48, 56, trajectory done at bit 63 */
    dr_odrv05_heartbeat_t h5 = {DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED, 8, 1, 0, 1, 1}, h5b;
    CHECK_EQ(dr_odrv05_encode_heartbeat(&f, 0, &h5), 0);
    const uint8_t want_h5[8] = {0x00, 0x08, 0, 0, 8, 1, 0, 0x81};
    CHECK(memcmp(f.data, want_h5, 8) == 0);
    CHECK_EQ(dr_odrv05_decode_heartbeat(&h5b, &node, &f), DR_CAN_OK);
    CHECK_EQ(h5b.axis_error, DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED);
    CHECK_EQ(h5b.motor_error, 1);
    CHECK_EQ(h5b.controller_error, 1);
    CHECK_EQ(h5b.traj_done, 1);

    /* Get_Version: RTR request and answer */
    CHECK_EQ(dr_odrv_encode_get_version_request(&f, 1), 0);
    CHECK_EQ(f.id, 0x20u);
    CHECK(f.flags & HAL_CAN_RTR);
    dr_odrv_version_t ver = {2, 4, 4, 58, 0, 6, 11, 0}, ver2;
    CHECK_EQ(dr_odrv_encode_version(&f, 1, &ver), 0);
    const uint8_t want_v[8] = {2, 4, 4, 58, 0, 6, 11, 0};
    CHECK(memcmp(f.data, want_v, 8) == 0);
    CHECK_EQ(dr_odrv_decode_version(&ver2, &node, &f), DR_CAN_OK);
    CHECK_EQ(ver2.fw_minor, 6);
    CHECK_EQ(ver2.fw_revision, 11);

    /* Set_Absolute_Position: turns */
    dr_rad_q16_t pos;
    CHECK_EQ(dr_odrv_encode_set_absolute_position(&f, 0, DR_RAD_Q16_2PI / 2), 0);
    CHECK_EQ(f.id, 0x19u);
    CHECK_EQ(f.dlc, 8);
    CHECK_NEAR(f32_at(&f, 0), 0.5f, 3e-6); /* 2 pi / 2 in Q16, rounded */
    CHECK_EQ(dr_odrv_decode_set_absolute_position(&pos, &node, &f), DR_CAN_OK);
    CHECK_NEAR(pos, DR_RAD_Q16_2PI / 2, 1);
    CHECK_EQ(dr_odrv_encode_estop(&f, 0), 0);
    CHECK_EQ(f.id, 0x02u);
    CHECK_EQ(f.dlc, 0);

    /* profile */
    const dr_drv_profile_t *p = &dr_odrv_profile;
    hal_can_frame_t out[DR_DRV_MAX_FRAMES];
    CHECK_EQ(p->arm(out, DR_DRV_MAX_FRAMES, 1), 3u);
    CHECK_EQ(out[0].id, DR_ODRV_ID(1, DR_ODRV_SET_CONTROLLER_MODE));
    CHECK_EQ(out[2].id, DR_ODRV_ID(1, DR_ODRV_SET_AXIS_STATE));
    CHECK_EQ(out[2].data[0], DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    CHECK_EQ(p->arm(out, 2, 1), 0u);
    CHECK_EQ(p->disarm(out, DR_DRV_MAX_FRAMES, 0), 2u);
    CHECK_EQ(out[1].data[0], DR_ODRV_AXIS_STATE_IDLE);
    CHECK_EQ(bits_of(f32_at(&out[0], 0)), 0u);
    CHECK_EQ(p->clear_errors(out, DR_DRV_MAX_FRAMES, 0), 1u);
    CHECK_EQ(out[0].id, DR_ODRV_ID(0, DR_ODRV_CLEAR_ERRORS));
    dr_drv_event_t ev;
    hb.axis_error = 0;
    hb.axis_state = 8;
    dr_odrv_encode_heartbeat(&f, 1, &hb);
    CHECK_EQ(p->decode(&ev, &f), 1);
    CHECK_EQ(ev.kind, DR_DRV_EV_HEARTBEAT);
    CHECK_EQ(ev.node, 1);
    CHECK_EQ(ev.closed_loop, 1);
    CHECK_EQ(ev.error, 0u);
    e.pos = 65536;
    e.vel = -65536;
    dr_odrv_encode_estimates(&f, 0, &e);
    CHECK_EQ(p->decode(&ev, &f), 1);
    CHECK_EQ(ev.kind, DR_DRV_EV_ESTIMATE);
    CHECK_NEAR(ev.pos, 65536, 1);
    CHECK_NEAR(ev.vel, -65536, 1);
    f.flags = HAL_CAN_RTR;
    CHECK_EQ(p->decode(&ev, &f), 0);
    f.flags = 0;
    f.dlc = 4;
    CHECK_EQ(p->decode(&ev, &f), DR_CAN_EDLC);
    dr_odrv_encode_set_input_torque(&f, 0, 0); /* host->driver: not an event */
    CHECK_EQ(p->decode(&ev, &f), 0);
    dr_frm_ctrl_hb_t chb = {0};
    dr_frm_ctrl_hb_encode(&f, &chb); /* devreach's own frame */
    CHECK_EQ(p->decode(&ev, &f), 0);
    /* unknown state: an event, flagged */
    hb.axis_state = 16;
    dr_odrv_encode_heartbeat(&f, 1, &hb);
    CHECK_EQ(p->decode(&ev, &f), 1);
    CHECK_EQ(ev.unknown_state, 0); /* 16 is known (HARMONIC_CALIBRATION_COMMUTATION) */
    hb.axis_state = 17;
    dr_odrv_encode_heartbeat(&f, 1, &hb);
    CHECK_EQ(p->decode(&ev, &f), 1);
    CHECK_EQ(ev.unknown_state, 1);
    CHECK_EQ(ev.closed_loop, 0);
    /* version answer -> event; the 0.5 profile reads its own heartbeat layout */
    dr_odrv_encode_version(&f, 1, &ver);
    CHECK_EQ(p->decode(&ev, &f), 1);
    CHECK_EQ(ev.kind, DR_DRV_EV_VERSION);
    CHECK_EQ(ev.ver_minor, 6);
    const dr_drv_profile_t *p5 = dr_odrv_profile_of(DR_ODRV_V05);
    CHECK(p5 == &dr_odrv05_profile);
    CHECK(p5->query_version == NULL && p5->set_position == NULL);
    CHECK_EQ(p5->clear_errors(out, DR_DRV_MAX_FRAMES, 1), 1u);
    CHECK_EQ(out[0].dlc, 0);
    h5.axis_state = 8;
    h5.axis_error = 0;
    dr_odrv05_encode_heartbeat(&f, 1, &h5);
    CHECK_EQ(p5->decode(&ev, &f), 1);
    CHECK_EQ(ev.closed_loop, 1);
    CHECK(dr_odrv_profile_of(7) == NULL);
    return dr_test_end();
}
