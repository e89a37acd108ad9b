/* test_head_odrive.cpp: tools/head/head_odrive.c: the Set_Input_Pos layout (ODrive CANSimple
 * 0x00C), arming and disarming frames through firmware/can's codec, checked byte for byte against
 * frames written out from ODrive's CANSimple documentation; estimates and heartbeats into joint
 * angles, rejected and foreign frames, clamped commands, a bus that refuses; the closed loop with
 * a first-order stand-in and with the simulator's virtual ODrive axes (sim/head_drv.h) on the
 * simulator's bus. */
#include <cmath>
#include <cstring>
#include <deque>

#include "tests/tools/head/scene.hpp"
#include "tools/head/head_odrive.h"

extern "C" {
#include "firmware/can/odrive.h"
#include "sim/bus.h"
#include "sim/head_drv.h"
#include "tests/testlib.h"
}
#include <cstdio>

/* A bus that records what is sent and hands back what the test queued. */
struct fake_bus_t {
    std::deque<hal_can_frame_t> rx, tx;
    int refuse = 0;
    hal_can_filter_t filters[8] = {};
    unsigned n_filters = 0;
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

static int fb_filters(void *ctx, const hal_can_filter_t *f, unsigned n)
{
    fake_bus_t *b = (fake_bus_t *)ctx;
    if (n > 8)
        return HAL_EINVAL;
    for (unsigned i = 0; i < n; i++)
        b->filters[i] = f[i];
    b->n_filters = n;
    return HAL_OK;
}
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
    CHECK_NEAR(vff, 1.5, 1e-4); /* the codec's firmware values are Q16 */
    CHECK_NEAR(tff, -0.2, 1e-4);
    /* clamped feed-forwards, refused values */
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 3, 0, 100, -100), 2);
    CHECK_EQ((int16_t)(f.data[4] | f.data[5] << 8), 32767);
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 64, 0, 0, 0), -1);
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 2, NAN, 0, 0), -1);
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 2, 1e300, 0, 0), -1);
    f.dlc = 4;
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &f) == -1);
}

/* The frames devreach-head sends, against bytes derived by hand from ODrive's CANSimple
 * documentation (docs.odriverobotics.com, "CAN Protocol"; odrive-cansimple DBC): CAN id =
 * node_id << 5 | cmd_id, 11-bit, little-endian signals.
 *   Set_Input_Pos 0x00C: Input_Pos float32 bits 0-31 (rev), Vel_FF int16 bits 32-47 factor
 *     0.001 (rev/s), Torque_FF int16 bits 48-63 factor 0.001 (Nm);
 *   Set_Controller_Mode 0x00B: Control_Mode uint32 bits 0-31 (POSITION_CONTROL = 3), Input_Mode
 *     uint32 bits 32-63 (PASSTHROUGH = 1, POS_FILTER = 3);
 *   Set_Axis_State 0x007: Axis_Requested_State uint32 bits 0-31 (IDLE = 1,
 *     CLOSED_LOOP_CONTROL = 8);
 *   Clear_Errors 0x018: Identify uint8 bit 0 (0). */
static void test_documented_frames(void)
{
    hal_can_frame_t f;
    /* node 2, 0.25 rev (IEEE 754 0x3E800000), 1.5 rev/s (1500 = 0x05DC), -0.2 Nm (-200 = 0xFF38) */
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 2, 0.25, 1.5, -0.2), 0);
    const uint8_t want_pos[8] = {0x00, 0x00, 0x80, 0x3E, 0xDC, 0x05, 0x38, 0xFF};
    CHECK_EQ(f.id, 0x04Cu);
    CHECK_EQ(f.dlc, 8);
    CHECK(std::memcmp(f.data, want_pos, 8) == 0);
    /* node 3, -1.5 rev (0xBFC00000), no feed-forwards */
    CHECK_EQ(dr_head_odrv_encode_set_input_pos(&f, 3, -1.5, 0, 0), 0);
    const uint8_t want_neg[8] = {0x00, 0x00, 0xC0, 0xBF, 0, 0, 0, 0};
    CHECK_EQ(f.id, 0x06Cu);
    CHECK(std::memcmp(f.data, want_neg, 8) == 0);
    /* arming node 3 with POS_FILTER: Clear_Errors 0x078, Set_Controller_Mode 0x06B,
     * Set_Axis_State 0x067 */
    fake_bus_t bus;
    hal_can_t can = {&FB_OPS, &bus};
    dr_head_odrv_cfg_t c;
    dr_head_odrv_cfg_default(&c);
    dr_head_odrv_t o;
    dr_head_odrv_init(&o, &c, &can);
    CHECK_EQ(dr_head_odrv_arm(&o), 0);
    if (!CHECK_EQ(bus.tx.size(), 6u))
        return;
    CHECK_EQ(bus.tx[3].id, 0x078u);
    CHECK(bus.tx[3].dlc <= 8 && (bus.tx[3].dlc == 0 || bus.tx[3].data[0] == 0));
    const uint8_t want_mode[8] = {3, 0, 0, 0, 3, 0, 0, 0};
    CHECK_EQ(bus.tx[4].id, 0x06Bu);
    CHECK_EQ(bus.tx[4].dlc, 8);
    CHECK(std::memcmp(bus.tx[4].data, want_mode, 8) == 0);
    const uint8_t want_cl[4] = {8, 0, 0, 0};
    CHECK_EQ(bus.tx[5].id, 0x067u);
    CHECK(bus.tx[5].dlc >= 4);
    CHECK(std::memcmp(bus.tx[5].data, want_cl, 4) == 0);
    CHECK_EQ(bus.tx[0].id, 0x058u); /* node 2 first */
    /* acceptance filters: the two nodes' ids, node << 5 under mask 0x7E0 */
    CHECK_EQ(dr_head_odrv_filter(&o), HAL_OK);
    CHECK(bus.n_filters == 2 && bus.filters[0].id == 0x040u && bus.filters[0].mask == 0x7E0u &&
          bus.filters[1].id == 0x060u && bus.filters[1].mask == 0x7E0u);
    /* PASSTHROUGH when configured so */
    bus.tx.clear();
    c.input_mode = DR_HEAD_ODRV_INPUT_MODE_PASSTHROUGH;
    dr_head_odrv_init(&o, &c, &can);
    dr_head_odrv_arm(&o);
    const uint8_t want_pt[8] = {3, 0, 0, 0, 1, 0, 0, 0};
    CHECK(bus.tx.size() == 6u && std::memcmp(bus.tx[1].data, want_pt, 8) == 0);
    /* disarm: Set_Axis_State IDLE (1) to both */
    bus.tx.clear();
    dr_head_odrv_disarm(&o);
    CHECK(bus.tx.size() == 2u && bus.tx[0].id == 0x047u && bus.tx[0].data[0] == 1 &&
          bus.tx[1].id == 0x067u && bus.tx[1].data[0] == 1);
    /* a joint command: pan 0.3 rad at gear 1 is 0.3 / 2 pi rev, in float32 (to the codec's
     * Q16 step of 1 / 65536 rev) */
    bus.tx.clear();
    double cmd[2] = {0.3, -0.9};
    dr_head_odrv_command(&o, cmd);
    if (!CHECK_EQ(bus.tx.size(), 2u))
        return;
    uint32_t u = (uint32_t)bus.tx[0].data[0] | (uint32_t)bus.tx[0].data[1] << 8 |
                 (uint32_t)bus.tx[0].data[2] << 16 | (uint32_t)bus.tx[0].data[3] << 24;
    float rev;
    std::memcpy(&rev, &u, 4);
    CHECK_NEAR(rev, 0.3 / (2 * M_PI), 1.0 / 65536);
    CHECK_EQ(bus.tx[0].id, 0x04Cu);
    CHECK(bus.tx[0].data[4] == 0 && bus.tx[0].data[5] == 0 && bus.tx[0].data[6] == 0 &&
          bus.tx[0].data[7] == 0);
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
    CHECK_NEAR(pos, 0.3 / (2 * M_PI), 1.0 / 65536); /* Q16 turns */
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &bus.tx[1]) == 0);
    CHECK(node == 3);
    CHECK_NEAR(pos, (-0.9 + 0.5) * 2.0 * -1.0 / (2 * M_PI), 1.0 / 65536);
    /* out of range: clamped to the head's limits and counted; NaN: not sent */
    bus.tx.clear();
    double wild[2] = {5.0, NAN};
    dr_head_odrv_command(&o, wild);
    CHECK_EQ(bus.tx.size(), 1u);
    CHECK_EQ(o.commands_clamped, 2);
    CHECK(dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &bus.tx[0]) == 0);
    CHECK_NEAR(pos, c.max_rad[0] / (2 * M_PI), 1.0 / 65536);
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

/* The real head's path in a closed loop: the node's equilibrium point goes out as Set_Input_Pos,
 * two virtual ODrive axes in position control (first order, 40 ms, estimates every frame) answer
 * with estimates, the node reads its joints from them, the renderer looks from there. */
/* The camera node for scene h: its plant and the scene camera's intrinsics (pixels). */
static void node_init_for_scene(dr_head_node_t *n, const hscene_t *h)
{
    dr_head_node_cfg_t nc;
    dr_head_node_cfg_default(&nc);
    nc.plant = h->p;
    nc.fx = h->in.fx, nc.fy = h->in.fy, nc.cx = h->in.cx, nc.cy = h->in.cy;
    std::string err;
    CHECK(dr_head_node_init(n, &nc, &err) == 0);
}

static void test_closed_loop(void)
{
    fake_bus_t bus;
    hal_can_t can = {&FB_OPS, &bus};
    dr_head_odrv_cfg_t c;
    dr_head_odrv_cfg_default(&c);
    dr_head_odrv_t o;
    dr_head_odrv_init(&o, &c, &can);
    hscene_t h;
    hs_init_size(&h, 0.02, 31, 320, 240);
    h.target[0] = 260;
    h.target[1] = 210;
    static dr_head_node_t n;
    node_init_for_scene(&n, &h);
    double q[2] = {h.p.head_rest_rad[0], h.p.head_rest_rad[1]}, qd[2] = {0, 0};
    double target_turns[2] = {q[0] / (2 * M_PI), q[1] / (2 * M_PI)};
    const double dt = 0.02, tau = 0.04;
    dr_head_odrv_arm(&o);
    bus.tx.clear();
    dr_head_node_gaze(&n, 0, 0);
    dr_head_fix_t f;
    int got = 0;
    double t = 0;
    while (t < 5.0 && !got) {
        /* the drives: follow the last Set_Input_Pos, report estimates */
        for (const hal_can_frame_t &fr : bus.tx) {
            double pos, vff, tff;
            uint8_t node;
            if (dr_head_odrv_decode_set_input_pos(&pos, &vff, &tff, &node, &fr) == 0 && node >= 2 &&
                node <= 3)
                target_turns[node - 2] = pos;
        }
        bus.tx.clear();
        for (int ax = 0; ax < 2; ax++) {
            double goal = target_turns[ax] * 2 * M_PI;
            double dq = (goal - q[ax]) * (1 - std::exp(-dt / tau));
            q[ax] += dq;
            qd[ax] = dq / dt;
            hal_can_frame_t e;
            dr_odrv_estimates_t est = {(dr_rad_q16_t)std::lround(q[ax] * 65536),
                                       (dr_radps_q16_t)std::lround(qd[ax] * 65536)};
            dr_odrv_encode_estimates(&e, c.node[ax], &est);
            bus.rx.push_back(e);
        }
        /* devreach-head's run_frame with the ODrive head */
        dr_head_odrv_poll(&o);
        dr_head_node_set_joints(&n, o.q_rad, o.qd_radps);
        hs_render(&h, q[0], q[1]);
        got = dr_head_node_frame(&n, h.bgr, t, 0, &f);
        double ep[2];
        dr_head_node_command(&n, ep);
        dr_head_odrv_command(&o, ep);
        t += dt;
    }
    if (!CHECK(got))
        return;
    double xyz[3];
    hs_target_xyz(&h, xyz);
    double e = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, xyz);
    std::printf("ODrive head closed loop: fixated after %.2f s, %.3f deg from the target\n", t, e);
    CHECK(e < 0.6);
    CHECK_EQ(o.rx_rejected, 0);
}

/* devreach-head's ODrive head against the simulator's virtual ODrive axes (sim/head_drv.c) on
 * the simulator's bus: arming brings both to closed loop, the node fixates the target through
 * them within the same tolerance, in both input modes, and nothing is rejected either way. */
static void test_virtual_odrive(uint32_t input_mode)
{
    static sim_bus_t sbus;
    sim_bus_init(&sbus, 2);
    hscene_t h;
    hs_init_size(&h, 0.02, 37, 320, 240);
    h.target[0] = 300;
    h.target[1] = 150;
    dr_head_odrv_cfg_t c;
    dr_head_odrv_cfg_default(&c);
    c.input_mode = input_mode;
    c.gear[1] = 2.0; /* a geared, reversed tilt with an offset zero: both sides agree */
    c.dir[1] = -1.0;
    c.zero_rad[1] = -0.8;
    dr_head_odrv_t o;
    dr_head_odrv_init(&o, &c, sim_bus_port(&sbus, 0));
    static sim_hdrv_bank_t bank;
    sim_hdrv_cfg_t hc[2];
    for (int ax = 0; ax < 2; ax++) {
        sim_hdrv_cfg_default(&hc[ax], &h.p, ax);
        hc[ax].gear = c.gear[ax];
        hc[ax].dir = c.dir[ax];
        hc[ax].zero_rad = c.zero_rad[ax];
    }
    sim_hdrv_bank_init(&bank, hc, h.p.head_rest_rad, sim_bus_port(&sbus, 1), 0);
    static dr_head_node_t n;
    node_init_for_scene(&n, &h);
    CHECK_EQ(dr_head_odrv_arm(&o), 0);
    dr_us_t now = 0;
    const double dt = 0.02; /* 50 Hz camera; the axes step at 1 ms */
    auto run_axes = [&](double s) {
        for (int i = 0; i < (int)std::lround(s * 1000); i++) {
            double q[2], qd[2];
            sim_hdrv_bank_poll(&bank, now);
            sim_hdrv_bank_step(&bank, 0.001, q, qd);
            now += 1000;
            sim_hdrv_bank_publish(&bank, now);
        }
    };
    run_axes(0.1);
    dr_head_odrv_poll(&o);
    CHECK(dr_head_odrv_ready(&o));
    CHECK_NEAR(o.q_rad[0], h.p.head_rest_rad[0], 1e-3);
    CHECK_NEAR(o.q_rad[1], h.p.head_rest_rad[1], 1e-3);
    dr_head_node_gaze(&n, 0, 0);
    dr_head_fix_t f;
    int got = 0;
    double t = 0;
    while (t < 8.0 && !got) {
        dr_head_odrv_poll(&o);
        dr_head_node_set_joints(&n, o.q_rad, o.qd_radps);
        double q[2];
        for (int ax = 0; ax < 2; ax++)
            sim_hdrv_joint(&bank.ax[ax], &q[ax], nullptr);
        hs_render(&h, q[0], q[1]); /* the camera sits on the true joints */
        got = dr_head_node_frame(&n, h.bgr, t, 0, &f);
        double ep[2];
        dr_head_node_command(&n, ep);
        dr_head_odrv_command(&o, ep);
        run_axes(dt);
        t += dt;
    }
    if (!CHECK(got))
        return;
    double xyz[3];
    hs_target_xyz(&h, xyz);
    double e = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, xyz);
    std::printf("virtual ODrive axes (%s): fixated after %.2f s, %.3f deg from the target, "
                "%u + %u position commands\n",
                input_mode == DR_HEAD_ODRV_INPUT_MODE_PASSTHROUGH ? "passthrough" : "pos filter",
                t, e, bank.ax[0].stats.pos_cmds, bank.ax[1].stats.pos_cmds);
    CHECK(e < 0.6);
    CHECK_EQ(o.rx_rejected, 0);
    for (int ax = 0; ax < 2; ax++) {
        CHECK_EQ(bank.ax[ax].drv.stats.rejected, 0u);
        CHECK_EQ(bank.ax[ax].drv.stats.unknown, 0u);
        CHECK_EQ(bank.ax[ax].stats.mode_refused, 0u);
        CHECK_EQ(bank.ax[ax].drv.axis_state, (uint32_t)DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
        CHECK(bank.ax[ax].stats.pos_cmds > 0);
    }
}

int main(void)
{
    test_documented_frames();
    test_virtual_odrive(DR_HEAD_ODRV_INPUT_MODE_POS_FILTER);
    test_virtual_odrive(DR_HEAD_ODRV_INPUT_MODE_PASSTHROUGH);
    test_set_input_pos();
    test_axes();
    test_closed_loop();
    return dr_test_end();
}
