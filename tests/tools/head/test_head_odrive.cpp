/* test_head_odrive.cpp: tools/head/head_odrive.c: the Set_Input_Pos layout (ODrive CANSimple
 * 0x00C), arming and disarming frames through firmware/can's codec, estimates and heartbeats
 * into joint angles, rejected and foreign frames, clamped commands, a bus that refuses. */
#include <cmath>
#include <cstring>
#include <deque>

#include "tools/head/head_odrive.h"

extern "C" {
#include "firmware/can/odrive.h"
#include "tests/testlib.h"
}

/* A bus that records what is sent and hands back what the test queued. */
struct fake_bus_t {
    std::deque<hal_can_frame_t> rx, tx;
    int refuse = 0;
};

static int fb_send(void *ctx, const hal_can_frame_t *f)
{
    fake_bus_t *b = (fake_bus_t *)ctx;
    if (b->refuse)
        return HAL_EAGAIN;
    b->tx.push_back(*f);
    return HAL_OK;
}

static int fb_recv(void *ctx, hal_can_frame_t *f)
{
    fake_bus_t *b = (fake_bus_t *)ctx;
    if (b->rx.empty())
        return 0;
    *f = b->rx.front();
    b->rx.pop_front();
    return 1;
}

static int fb_filters(void *, const hal_can_filter_t *, unsigned) { return HAL_OK; }
static hal_can_state_t fb_state(void *, hal_can_stats_t *) { return HAL_CAN_ACTIVE; }
static const hal_can_ops_t FB_OPS = {fb_send, fb_recv, fb_filters, fb_state, nullptr};

static void test_set_input_pos(void)
{
    hal_can_frame_t f;
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 2, 0.25, 1.5, -0.2), 0);
    CHECK_EQ(f.id, (2u << 5) | 0x0Cu);
    CHECK_EQ(f.dlc, 8);
    CHECK_EQ(f.flags, 0);
    float p;
    std::memcpy(&p, f.data, 4); /* little-endian host */
    CHECK(p == 0.25f);
    CHECK_EQ((int16_t)(f.data[4] | f.data[5] << 8), 1500);
    CHECK_EQ((int16_t)(f.data[6] | f.data[7] << 8), -200);
    double pos, vff, tff;
    uint8_t node;
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &f) == 0);
    CHECK(pos == 0.25 && node == 2);
    CHECK_NEAR(vff, 1.5, 1e-9);
    CHECK_NEAR(tff, -0.2, 1e-9);
    /* clamped feed-forwards, refused values */
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 3, 0, 100, -100), 2);
    CHECK_EQ((int16_t)(f.data[4] | f.data[5] << 8), 32767);
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 64, 0, 0, 0), -1);
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 2, NAN, 0, 0), -1);
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 2, 1e300, 0, 0), -1);
    f.dlc = 4;
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &f) == -1);
}

static void test_axes(void)
{
    fake_bus_t bus;
    hal_can_t can = {&FB_OPS, &bus};
    dr_head_odrv_cfg_t c;
    dr_head_odrv_cfg_default(&c);
    c.gear[1] = 2.0;
    c.dir[1] = -1.0;
    c.zero_rad[1] = -0.5;
    dr_head_odrv_t o;
    dr_head_odrv_init(&o, &c, &can);
    CHECK_EQ(dr_head_odrv_arm(&o), 0);
    CHECK_EQ(bus.tx.size(), 6u);
    uint32_t state, cm, im;
    uint8_t node;
    CHECK_EQ(dr_odrv_decode_set_controller_mode(&cm, &im, &node, &bus.tx[1]), DR_CAN_OK);
    CHECK(cm == DR_HEAD_ODRV_CONTROL_MODE_POSITION && im == DR_HEAD_ODRV_INPUT_MODE_POS_FILTER);
    CHECK_EQ(node, 2);
    CHECK_EQ(dr_odrv_decode_set_axis_state(&state, &node, &bus.tx[5]), DR_CAN_OK);
    CHECK(state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL && node == 3);
    bus.tx.clear();
    CHECK(!dr_head_odrv_ready(&o));
    /* commands: joint -> motor turns; tilt through gear 2, reversed, zero -0.5 rad */
    double cmd[2] = {0.3, -0.9};
    CHECK_EQ(dr_head_odrv_command(&o, cmd), 0);
    CHECK_EQ(bus.tx.size(), 2u);
    double pos, vff, tff;
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &bus.tx[0]) == 0);
    CHECK(node == 2);
    CHECK_NEAR(pos, 0.3 / (2 * M_PI), 1e-6);
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &bus.tx[1]) == 0);
    CHECK(node == 3);
    CHECK_NEAR(pos, (-0.9 + 0.5) * 2.0 * -1.0 / (2 * M_PI), 1e-6);
    /* out of range: clamped to the head's limits and counted; NaN: not sent */
    bus.tx.clear();
    double wild[2] = {5.0, NAN};
    dr_head_odrv_command(&o, wild);
    CHECK_EQ(bus.tx.size(), 1u);
    CHECK_EQ(o.commands_clamped, 2);
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &bus.tx[0]) == 0);
    CHECK_NEAR(pos, c.max_rad[0] / (2 * M_PI), 1e-6);
    /* estimates and heartbeats back */
    hal_can_frame_t f;
    dr_odrv_estimates_t e = {(dr_rad_q16_t)(0.4 * 65536), (dr_radps_q16_t)(0.1 * 65536)};
    dr_odrv_encode_estimates(&f, 2, &e);
    bus.rx.push_back(f);
    e.pos = (dr_rad_q16_t)(-0.8 * 65536);
    e.vel = 0;
    dr_odrv_encode_estimates(&f, 3, &e);
    bus.rx.push_back(f);
    dr_odrv_heartbeat_t hb = {0, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL, 0, 0};
    dr_odrv_encode_heartbeat(&f, 2, &hb);
    bus.rx.push_back(f);
    dr_odrv_encode_heartbeat(&f, 3, &hb);
    bus.rx.push_back(f);
    /* another node's frame (the arm's node 0): ignored; a short estimate: rejected */
    dr_odrv_encode_estimates(&f, 0, &e);
    bus.rx.push_back(f);
    dr_odrv_encode_estimates(&f, 2, &e);
    f.dlc = 3;
    bus.rx.push_back(f);
    CHECK_EQ(dr_head_odrv_poll(&o), 6);
    CHECK_EQ(o.estimates, 2);
    CHECK_EQ(o.heartbeats, 2);
    CHECK_EQ(o.rx_rejected, 1);
    CHECK_NEAR(o.q_rad[0], 0.4, 1e-4);
    CHECK_NEAR(o.qd_radps[0], 0.1, 1e-4);
    CHECK_NEAR(o.q_rad[1], -0.5 + (-1.0 / 2.0) * -0.8, 1e-4);
    CHECK(dr_head_odrv_ready(&o));
    /* an axis error: not ready */
    hb.axis_error = DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED;
    dr_odrv_encode_heartbeat(&f, 3, &hb);
    bus.rx.push_back(f);
    dr_head_odrv_poll(&o);
    CHECK(!dr_head_odrv_ready(&o));
    /* a bus that refuses: counted */
    bus.refuse = 1;
    CHECK_EQ(dr_head_odrv_disarm(&o), 2);
    CHECK_EQ(o.tx_failed, 2);
}

int main(void)
{
    test_set_input_pos();
    test_axes();
    return dr_test_end();
}
