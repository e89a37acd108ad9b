/* test_head_drv.c: sim/head_drv.c, the head's virtual ODrive axes in position control, on the
 * simulator's bus. The host side writes its frames by hand from ODrive's CANSimple
 * documentation (id = node << 5 | cmd, little-endian; Set_Controller_Mode 0x00B u32 control mode,
 * u32 input mode; Set_Axis_State 0x007 u32; Set_Input_Pos 0x00C f32 turns, i16 Vel_FF x 0.001,
 * i16 Torque_FF x 0.001; Get_Encoder_Estimates 0x009 f32 turns, f32 turns/s; Heartbeat 0x001 u32
 * error, u8 state), not through any codec of devreach. Checks: arming, settling on position
 * commands in both input modes, holding on entering closed loop, the velocity limit, the end
 * stops, gear, direction and zero, bad frames counted and never applied, foreign frames, the
 * watchdog, the overspeed error, the configuration parser; and the world with its head on the
 * axes (SIM_HEAD_MODEL_ODRIVE): the joints follow commands from the head's host port, the ground
 * truth reports them, gaze requests present targets and the world publishes no fixation. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/bus.h"
#include "sim/head_drv.h"
#include "sim/world.h"
#include "tests/testlib.h"

#define TWO_PI 6.28318530717958648

static sim_bus_t bus;
static sim_hdrv_bank_t bank;
static hal_can_t *host;
static sim_plant_t plant;
static dr_us_t now;

static void put_u32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

static void put_f32(uint8_t *p, float x)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    put_u32(p, u);
}

static float get_f32(const uint8_t *p)
{
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                 (uint32_t)p[3] << 24;
    float x;
    memcpy(&x, &u, 4);
    return x;
}

static void send_raw(uint32_t id, uint8_t dlc, const uint8_t *data, uint8_t flags)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = dlc;
    f.flags = flags;
    if (data)
        memcpy(f.data, data, dlc);
    CHECK_EQ(hal_can_send(host, &f), HAL_OK);
}

static void controller_mode(uint8_t node, uint32_t cm, uint32_t im)
{
    uint8_t d[8];
    put_u32(d, cm);
    put_u32(d + 4, im);
    send_raw((uint32_t)node << 5 | 0x0Bu, 8, d, 0);
}

static void axis_state(uint8_t node, uint32_t s)
{
    uint8_t d[8] = {0};
    put_u32(d, s);
    send_raw((uint32_t)node << 5 | 0x07u, 8, d, 0);
}

static void input_pos(uint8_t node, float turns, int16_t vel_ff_milli, int16_t torque_ff_milli)
{
    uint8_t d[8];
    put_f32(d, turns);
    d[4] = (uint8_t)((uint16_t)vel_ff_milli & 0xFF);
    d[5] = (uint8_t)((uint16_t)vel_ff_milli >> 8);
    d[6] = (uint8_t)((uint16_t)torque_ff_milli & 0xFF);
    d[7] = (uint8_t)((uint16_t)torque_ff_milli >> 8);
    send_raw((uint32_t)node << 5 | 0x0Cu, 8, d, 0);
}

/* The last estimates and heartbeat of node on the host's side. */
typedef struct {
    int n_est, n_hb;
    double pos_turns, vel_turnsps;
    uint32_t error;
    uint8_t state;
} seen_t;

static void drain(seen_t *s, uint8_t node)
{
    hal_can_frame_t f;
    while (hal_can_recv(host, &f) == 1) {
        if ((f.id >> 5) != node)
            continue;
        if ((f.id & 0x1F) == 0x09 && f.dlc == 8) {
            s->n_est++;
            s->pos_turns = get_f32(f.data);
            s->vel_turnsps = get_f32(f.data + 4);
        } else if ((f.id & 0x1F) == 0x01 && f.dlc == 8) {
            s->n_hb++;
            s->error = (uint32_t)f.data[0] | (uint32_t)f.data[1] << 8 |
                       (uint32_t)f.data[2] << 16 | (uint32_t)f.data[3] << 24;
            s->state = f.data[4];
        }
    }
}

/* Run the bank for seconds s in 1 ms steps (the world's step); peak |joint speed| in *peak. */
static void run(double s, seen_t *seen, uint8_t node, double peak[DR_N_HEAD_AXES])
{
    int n = (int)lround(s * 1000);
    for (int i = 0; i < n; i++) {
        double q[DR_N_HEAD_AXES], qd[DR_N_HEAD_AXES];
        sim_hdrv_bank_poll(&bank, now);
        sim_hdrv_bank_step(&bank, 0.001, q, qd);
        now += 1000;
        sim_hdrv_bank_publish(&bank, now);
        if (peak)
            for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
                if (fabs(qd[ax]) > peak[ax])
                    peak[ax] = fabs(qd[ax]);
        if (seen)
            drain(seen, node);
        else
            while (hal_can_recv(host, &(hal_can_frame_t){0}) == 1) {
            }
    }
}

static void setup(const sim_hdrv_cfg_t *c0, const sim_hdrv_cfg_t *c1)
{
    sim_bus_init(&bus, 2);
    host = sim_bus_port(&bus, 0);
    sim_hdrv_cfg_t c[DR_N_HEAD_AXES];
    sim_hdrv_cfg_default(&c[0], &plant, 0);
    sim_hdrv_cfg_default(&c[1], &plant, 1);
    if (c0)
        c[0] = *c0;
    if (c1)
        c[1] = *c1;
    now = 0;
    sim_hdrv_bank_init(&bank, c, plant.head_rest_rad, sim_bus_port(&bus, 1), now);
}

static double joint(int ax)
{
    double q;
    sim_hdrv_joint(&bank.ax[ax], &q, NULL);
    return q;
}

static void arm(uint8_t node, uint32_t input_mode)
{
    controller_mode(node, 3, input_mode);
    axis_state(node, 8);
}

static void test_defaults(void)
{
    sim_hdrv_cfg_t c;
    char err[256];
    sim_hdrv_cfg_default(&c, &plant, 0);
    CHECK_EQ(c.node, 2);
    CHECK_EQ(sim_hdrv_cfg_check(&c, err, sizeof err), 0);
    CHECK(c.min_rad == plant.pan_range_rad[0] && c.max_rad == plant.pan_range_rad[1]);
    sim_hdrv_cfg_default(&c, &plant, 1);
    CHECK_EQ(c.node, 3);
    CHECK(c.min_rad == plant.tilt_range_rad[0] && c.max_rad == plant.tilt_range_rad[1]);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "gear=4.5", err, sizeof err), 0);
    CHECK(c.gear == 4.5);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "node=9", err, sizeof err), 0);
    CHECK_EQ(c.node, 9);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "encoder_rate_hz=50", err, sizeof err), 0);
    CHECK_EQ(c.enc_period_us, 20000u);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "watchdog_ms=250", err, sizeof err), 0);
    CHECK_EQ(c.watchdog_us, 250000u);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "vel_limit=0.5", err, sizeof err), 0);
    CHECK(c.vel_limit == 0.5);
    /* refused: unknown key, no '=', not a number, out of range, fractional node */
    CHECK_EQ(sim_hdrv_cfg_set(&c, "speed=1", err, sizeof err), -1);
    CHECK(strstr(err, "not a head drive key") != NULL);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "gear", err, sizeof err), -1);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "gear=abc", err, sizeof err), -1);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "gear=1x", err, sizeof err), -1);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "vel_limit=-1", err, sizeof err), -1);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "node=64", err, sizeof err), -1);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "node=2.5", err, sizeof err), -1);
    CHECK_EQ(sim_hdrv_cfg_set(&c, "loop_hz=nan", err, sizeof err), -1);
    CHECK(c.gear == 4.5 && c.node == 9); /* untouched by the refused ones */
    /* a configuration that cannot be */
    c.gear = 0;
    CHECK_EQ(sim_hdrv_cfg_check(&c, err, sizeof err), -1);
    c.gear = 1;
    c.dir = 0.5;
    CHECK_EQ(sim_hdrv_cfg_check(&c, err, sizeof err), -1);
    c.dir = -1;
    c.min_rad = c.max_rad;
    CHECK_EQ(sim_hdrv_cfg_check(&c, err, sizeof err), -1);
}

/* Arming, then position steps: the joint settles on the command, in both input modes; the
 * estimates on the bus say the same in motor turns. */
static void test_settle(uint32_t input_mode)
{
    setup(NULL, NULL);
    seen_t s = {0};
    double q0 = joint(0);
    CHECK_NEAR(q0, plant.head_rest_rad[0], 1e-9);
    /* IDLE: a position command is taken but nothing moves */
    input_pos(2, 0.05f, 0, 0);
    run(0.2, &s, 2, NULL);
    CHECK_NEAR(joint(0), q0, 1e-9);
    CHECK(s.n_hb >= 1 && s.state == 1);
    CHECK(s.n_est >= 15); /* 100 Hz */
    /* closed loop: holds where it is (the earlier command is forgotten) */
    arm(2, input_mode);
    arm(3, input_mode);
    run(0.3, &s, 2, NULL);
    CHECK_NEAR(joint(0), q0, 1e-4);
    CHECK_EQ(s.state, 8);
    CHECK_EQ(s.error, 0u);
    /* a step of 0.2 rad on pan, -0.1 rad on tilt */
    double goal0 = q0 + 0.2, goal1 = plant.head_rest_rad[1] - 0.1;
    input_pos(2, (float)(goal0 / TWO_PI), 0, 0);
    input_pos(3, (float)(goal1 / TWO_PI), 0, 0);
    run(0.5, &s, 2, NULL);
    CHECK_NEAR(joint(0), goal0, 0.002); /* 0.1 degree in half a second */
    CHECK_NEAR(joint(1), goal1, 0.002);
    run(0.5, &s, 2, NULL);
    CHECK_NEAR(joint(0), goal0, 2e-4);
    double qd;
    sim_hdrv_joint(&bank.ax[0], NULL, &qd);
    CHECK(fabs(qd) < 1e-3);
    CHECK_NEAR(s.pos_turns, goal0 / TWO_PI, 2.0 / 16384); /* the estimates: motor turns */
    CHECK(fabs(s.vel_turnsps) < 1e-3);
    CHECK_EQ(bank.ax[0].stats.pos_cmds, 2u);
    CHECK_EQ(bank.ax[0].drv.stats.rejected, 0u);
    CHECK_EQ(bank.ax[0].stats.stop_hits, 0u);
}

/* The velocity limit bounds the speed: a 1 rad step at vel_limit 0.25 turns/s takes at least
 * 1 / (2 pi 0.25) s, and the joint never exceeds the limit (plus the controller's overshoot of
 * a few percent). */
static void test_vel_limit(void)
{
    sim_hdrv_cfg_t c;
    sim_hdrv_cfg_default(&c, &plant, 0);
    c.vel_limit = 0.25;
    setup(&c, NULL);
    arm(2, 1); /* PASSTHROUGH: the step goes straight to the position loop */
    run(0.05, NULL, 2, NULL);
    double q0 = joint(0), goal = q0 - 1.0;
    input_pos(2, (float)(goal / TWO_PI), 0, 0);
    double peak[DR_N_HEAD_AXES] = {0, 0};
    run(0.5, NULL, 2, peak);
    double vmax = 0.25 * TWO_PI;
    CHECK(peak[0] <= vmax * 1.05);
    CHECK(peak[0] >= vmax * 0.9); /* it did run at the limit */
    CHECK(fabs(joint(0) - goal) > 0.1); /* 1 rad needs 0.64 s at the limit */
    run(1.0, NULL, 2, NULL);
    CHECK_NEAR(joint(0), goal, 1e-3);
    CHECK_EQ(bank.ax[0].stats.overspeed, 0u);
    CHECK_EQ(bank.ax[0].drv.axis_state, 8u);
}

/* The end stops of the head: a command beyond the tilt range stops the joint at the limit;
 * counted once per contact. Gear, direction and zero on the tilt. */
static void test_stops_and_gear(void)
{
    sim_hdrv_cfg_t c;
    sim_hdrv_cfg_default(&c, &plant, 1);
    c.gear = 3.0;
    c.dir = -1.0;
    c.zero_rad = -0.8;
    c.vel_limit = 6.0;
    setup(NULL, &c);
    double q0 = joint(1);
    CHECK_NEAR(q0, plant.head_rest_rad[1], 1e-9);
    CHECK_NEAR(bank.ax[1].pos_turns, (q0 + 0.8) * 3.0 * -1.0 / TWO_PI, 1e-12);
    arm(3, 3);
    run(0.1, NULL, 3, NULL);
    /* a joint angle above the range, in motor turns */
    double beyond = plant.tilt_range_rad[1] + 0.3;
    input_pos(3, (float)((beyond + 0.8) * 3.0 * -1.0 / TWO_PI), 0, 0);
    run(1.5, NULL, 3, NULL);
    CHECK_NEAR(joint(1), plant.tilt_range_rad[1], 1e-9);
    CHECK_EQ(bank.ax[1].stats.stop_hits, 1u);
    /* back inside: it leaves the stop and settles */
    double goal = plant.tilt_range_rad[1] - 0.2;
    input_pos(3, (float)((goal + 0.8) * 3.0 * -1.0 / TWO_PI), 0, 0);
    /* the velocity integrator wound up against the stop (ODrive's has no limit by default):
     * it leaves with a lag that unwinds over seconds */
    run(0.5, NULL, 3, NULL);
    CHECK_NEAR(joint(1), goal, 0.01);
    run(2.5, NULL, 3, NULL);
    CHECK_NEAR(joint(1), goal, 1e-4);
    CHECK_EQ(bank.ax[1].stats.stop_hits, 1u);
    CHECK_EQ(bank.ax[1].at_stop, 0);
}

/* Bad frames: counted, never applied; other nodes' frames ignored; unsupported modes refused. */
static void test_bad_frames(void)
{
    setup(NULL, NULL);
    arm(2, 3);
    run(0.1, NULL, 2, NULL);
    double q0 = joint(0);
    uint8_t d[8] = {0};
    put_f32(d, 0.1f);
    send_raw(2u << 5 | 0x0Cu, 2, d, 0);                     /* DLC 2 */
    put_f32(d, NAN);
    send_raw(2u << 5 | 0x0Cu, 8, d, 0);                     /* NaN */
    put_f32(d, INFINITY);
    send_raw(2u << 5 | 0x0Cu, 8, d, 0);                     /* infinity */
    put_f32(d, 0.1f);
    send_raw(2u << 5 | 0x0Cu, 8, d, HAL_CAN_EFF);           /* a 29-bit id: not ours */
    send_raw(0u << 5 | 0x0Cu, 8, d, 0);                     /* the arm's node 0 */
    send_raw(2u << 5 | 0x0Cu, 8, d, HAL_CAN_RTR);           /* an RTR: no command */
    send_raw(2u << 5 | 0x1Eu, 8, d, 0);                     /* an unknown command */
    controller_mode(2, 2, 2);                               /* VELOCITY, VEL_RAMP: not modelled */
    controller_mode(2, 3, 5);                               /* TRAP_TRAJ: not modelled */
    run(0.5, NULL, 2, NULL);
    CHECK_NEAR(joint(0), q0, 1e-4);
    CHECK_EQ(bank.ax[0].stats.pos_cmds, 0u);
    CHECK_EQ(bank.ax[0].drv.stats.rejected, 3u);
    CHECK_EQ(bank.ax[0].drv.stats.unknown, 2u); /* the RTR and the unknown command */
    CHECK_EQ(bank.ax[0].stats.mode_refused, 2u);
    CHECK_EQ(bank.ax[0].drv.control_mode, 3u);
    CHECK_EQ(bank.ax[0].drv.input_mode, 3u);
    CHECK_EQ(bank.foreign, 2u);
    CHECK_EQ(bank.ax[0].drv.axis_state, 8u);
    /* a good one after them still works; a short one (DLC 4: no feed-forwards) too */
    send_raw(2u << 5 | 0x0Cu, 4, d, 0);
    run(1.0, NULL, 2, NULL);
    CHECK_NEAR(joint(0), 0.1 * TWO_PI, 1e-3);
    CHECK_EQ(bank.ax[0].stats.pos_cmds, 1u);
}

/* The command watchdog and Estop: the axis drops to IDLE with the error latched (heartbeat),
 * and stays there until Clear_Errors. */
static void test_watchdog_estop(void)
{
    sim_hdrv_cfg_t c;
    sim_hdrv_cfg_default(&c, &plant, 0);
    c.watchdog_us = 200000;
    setup(&c, NULL);
    seen_t s = {0};
    arm(2, 3);
    for (int i = 0; i < 10; i++) { /* fed every 100 ms */
        input_pos(2, (float)(joint(0) / TWO_PI), 0, 0);
        run(0.1, &s, 2, NULL);
    }
    CHECK_EQ(s.state, 8);
    run(0.4, &s, 2, NULL); /* starved */
    CHECK_EQ(s.state, 1);
    CHECK(s.error & 0x01000000u);
    CHECK_EQ(bank.ax[0].drv.stats.watchdog_trips, 1u);
    axis_state(2, 8); /* refused while the error is latched */
    run(0.05, &s, 2, NULL);
    CHECK_EQ(bank.ax[0].drv.stats.refused, 1u);
    send_raw(2u << 5 | 0x18u, 1, (const uint8_t[]){0}, 0); /* Clear_Errors */
    arm(2, 3);
    run(0.05, &s, 2, NULL);
    CHECK_EQ(s.state, 8);
    CHECK_EQ(s.error, 0u);
    send_raw(2u << 5 | 0x02u, 0, NULL, 0); /* Estop */
    run(0.15, &s, 2, NULL);
    CHECK_EQ(s.state, 1);
    CHECK(s.error & 0x02000000u);
}

/* An overspeed (a tolerance under 1 with a step that runs at the limit): VELOCITY_LIMIT_VIOLATION
 * latched, IDLE. */
static void test_overspeed(void)
{
    sim_hdrv_cfg_t c;
    sim_hdrv_cfg_default(&c, &plant, 0);
    c.vel_limit = 0.5;
    c.vel_limit_tolerance = 0.8; /* trips as soon as it runs at 80 % of its limit */
    setup(&c, NULL);
    arm(2, 1);
    run(0.05, NULL, 2, NULL);
    input_pos(2, (float)((joint(0) - 1.0) / TWO_PI), 0, 0);
    run(0.5, NULL, 2, NULL);
    CHECK_EQ(bank.ax[0].stats.overspeed, 1u);
    CHECK(bank.ax[0].drv.axis_error & SIM_HDRV_ERROR_VELOCITY_LIMIT_VIOLATION);
    CHECK_EQ(bank.ax[0].drv.axis_state, 1u);
}

static int n_fix;

static void on_fix(void *ctx, const sim_fixation_t *f)
{
    (void)ctx;
    (void)f;
    n_fix++;
}

static void test_world(void)
{
    static sim_world_t w;
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    cfg.head_model = SIM_HEAD_MODEL_ODRIVE;
    cfg.on_fixation = on_fix;
    char err[256];
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    hal_can_t *hh = sim_world_head_host_can(&w);
    CHECK(hh != NULL);
    CHECK(sim_world_head_host_can(&w) != sim_world_host_can(&w));
    host = hh;
    arm(2, 3);
    arm(3, 3);
    double goal[2] = {0.1, -0.7};
    input_pos(2, (float)(goal[0] / TWO_PI), 0, 0);
    input_pos(3, (float)(goal[1] / TWO_PI), 0, 0);
    CHECK_EQ(sim_world_gaze_request(&w, 0, sim_world_now_us(&w)), 1);
    seen_t s = {0};
    for (int i = 0; i < 1000; i++) {
        sim_world_step(&w, sim_world_now_us(&w));
        drain(&s, 3);
    }
    sim_truth_t t;
    sim_world_truth(&w, &t);
    CHECK_NEAR(t.pan_rad, goal[0], 2e-4);
    CHECK_NEAR(t.tilt_rad, goal[1], 2e-4);
    CHECK(isfinite(t.target_mm[0])); /* the target is presented */
    CHECK_EQ(n_fix, 0);              /* the node outside fixates, not the world */
    CHECK(s.n_est >= 90 && s.n_hb >= 9);
    CHECK_NEAR(s.pos_turns, goal[1] / TWO_PI, 2.0 / 16384);
    CHECK_EQ(s.state, 8);
    /* the firmware's side of the bus sees the head's frames too (one bus) */
    hal_can_frame_t f;
    int head_frames = 0;
    while (hal_can_recv(sim_world_host_can(&w), &f) == 1)
        head_frames += (f.id >> 5) == 2 || (f.id >> 5) == 3;
    CHECK(head_frames > 0);
    /* a head drive configuration that cannot be: refused with a reason */
    sim_world_free(&w);
    cfg.head_drv_set = 1;
    sim_hdrv_cfg_default(&cfg.head_drv[0], &cfg.plant, 0);
    sim_hdrv_cfg_default(&cfg.head_drv[1], &cfg.plant, 1);
    cfg.head_drv[1].gear = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), -1);
    CHECK(strstr(err, "gear") != NULL);
}

int main(void)
{
    sim_plant_default(&plant);
    test_defaults();
    test_settle(3); /* POS_FILTER */
    test_settle(1); /* PASSTHROUGH */
    test_vel_limit();
    test_stops_and_gear();
    test_bad_frames();
    test_watchdog_estop();
    test_overspeed();
    test_world();
    return dr_test_end();
}
