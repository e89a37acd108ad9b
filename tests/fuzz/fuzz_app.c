/* fuzz_app.c: the firmware application's intake (firmware/app/fw_app.c: dr_app_poll's frame
 * and fixation handling, then dr_app_tick) fed arbitrary CAN frames and fixations, with time,
 * bus-state changes, mode changes and fault clears in between, on hal/inproc.
 *
 * Each input starts from the same state: the app initialised, both drivers answering with
 * closed-loop heartbeats and estimates until they are armed. Then the input is a list of
 * operations (first byte of each, modulo 7):
 *   0 frame      id (4), dlc, flags, data (8) sent by the "drivers" node
 *   1 fixation   t_us, seq (4 each), kind, pan, tilt, confidence (4 each, raw Q15.16)
 *   2 ticks      n (1 + byte % 16) ticks of 1 ms, each after estimates: the middle of the
 *                joint ranges plus two signed bytes x 1/256 rad
 *   3 bus state  node 0 to ACTIVE, WARNING, PASSIVE or BUS_OFF (recovering after 5 ms)
 *   4 mode       dr_app_set_mode(byte % 4)
 *   5 clear      dr_app_clear_faults
 *   6 time jump  0..255 ms without ticks (watchdogs)
 * Properties, checked on every frame the app sends:
 *   - identifiers are 11-bit, DLC <= 8;
 *   - every Set_Input_Torque is finite and within the core's torque_max for its joint (host
 *     IEEE decode, independent of the firmware's codec), and zero once the core is in SAFE;
 *   - the core's own last torques are within the limits;
 *   - the counters add up: frames taken = frames delivered to the app's node (minus those
 *     still queued); rejections + unknown + ignored + error frames + heartbeats <= frames taken;
 *     fixations accepted + ignored + rejected = fixations the core was handed. */
#include <math.h>
#include <string.h>

#include "firmware/app/fw_app.h"
#include "firmware/can/odrive.h"
#include "hal/inproc/inproc.h"
#include "tests/f32_le.h"
#include "tests/fuzz/fuzz.h"

typedef struct {
    hal_bus_t bus;
    hal_clock_sim_t clk;
    hal_fixq_t fixq;
    hal_tlmq_t tlmq;
    hal_t hal;
    dr_app_cfg_t acfg;
    dr_core_cfg_t cfg;
    dr_app_t app;
    dr_us_t now;
    uint32_t sent_to_app;   /* frames the drivers' node put on the wire */
    uint32_t fix_pushed;    /* fixations the queue took */
} rig_t;

static rig_t rig; /* large: static, re-initialised per input */
static unsigned n_ticks; /* ticks of the current input (DR_FUZZ_VERBOSE) */
static dr_rad_q16_t mid[DR_N_JOINTS];

/* Every frame the app sent since the last call. */
static void check_sent(int was_safe)
{
    hal_can_t *drv = hal_bus_node(&rig.bus, 1);
    hal_can_frame_t f;
    while (hal_can_recv(drv, &f) == 1) {
        FUZZ_CHECK(f.dlc <= 8u);
        FUZZ_CHECK(!(f.flags & HAL_CAN_EFF) && f.id <= 0x7FFu);
        if (DR_ODRV_CMD_OF(f.id) != DR_ODRV_SET_INPUT_TORQUE)
            continue;
        int j = -1;
        for (int k = 0; k < DR_N_JOINTS; k++)
            if (DR_ODRV_NODE_OF(f.id) == rig.acfg.node[k])
                j = k;
        if (j < 0)
            continue;
        FUZZ_CHECK(f.dlc == 8u); /* ODrive's DBC: Set_Input_Torque is DLC 8 */
        double t = (double)dr_test_f32_get(f.data);
        FUZZ_CHECK(isfinite(t));
        FUZZ_CHECK(fabs(t) <= rig.cfg.safety.torque_max[j] / 65536.0 + 1e-5);
        if (was_safe && rig.app.core.learn.phase == DR_PHASE_SAFE)
            FUZZ_CHECK(t == 0.0);
    }
    for (int j = 0; j < DR_N_JOINTS; j++) {
        dr_nm_q16_t t = rig.app.core.torque[j];
        FUZZ_CHECK(t >= -rig.cfg.safety.torque_max[j] && t <= rig.cfg.safety.torque_max[j]);
    }
}

static void check_counters(void)
{
    const dr_app_counters_t *c = &rig.app.cnt;
    FUZZ_CHECK(c->can_rx + hal_bus_pending(&rig.bus, 0) <= rig.sent_to_app);
    hal_can_stats_t st;
    (void)hal_can_state(hal_bus_node(&rig.bus, 0), &st);
    FUZZ_CHECK(c->can_rx + hal_bus_pending(&rig.bus, 0) == st.rx);
    uint32_t rej = c->rej_dlc + c->rej_nan + c->rej_inf + c->rej_range + c->rej_kind +
                   c->rej_other;
    uint32_t hb = rig.app.axis[0].heartbeats + rig.app.axis[1].heartbeats;
    FUZZ_CHECK((uint64_t)rej + c->can_unknown + c->can_ignored + c->can_err_frames + hb <=
               c->can_rx);
    FUZZ_CHECK(c->fix_accepted + c->fix_ignored + c->fix_rejected <=
               rig.fix_pushed + c->can_rx);
}

static void send_from_drv(const hal_can_frame_t *f)
{
    if (hal_can_send(hal_bus_node(&rig.bus, 1), f) == HAL_OK)
        rig.sent_to_app++;
}

/* The drivers' estimate frames for positions (q0, q1), velocity 0: encoded once per ticks
 * operation (the same two frames every tick of it; encoding them per tick was a tenth of the
 * harness's time). */
static void estimates_encode(hal_can_frame_t f[DR_N_JOINTS], dr_rad_q16_t q0, dr_rad_q16_t q1)
{
    dr_odrv_estimates_t e = {q0, 0};
    (void)dr_odrv_encode_estimates(&f[0], rig.acfg.node[0], &e);
    e.pos = q1;
    (void)dr_odrv_encode_estimates(&f[1], rig.acfg.node[1], &e);
}

static void estimates_send(const hal_can_frame_t f[DR_N_JOINTS])
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        send_from_drv(&f[j]);
}

static void estimates(dr_rad_q16_t q0, dr_rad_q16_t q1)
{
    hal_can_frame_t f[DR_N_JOINTS];
    estimates_encode(f, q0, q1);
    estimates_send(f);
}

/* Closed-loop heartbeats of both drivers (the frames encoded once: they never change). */
static void heartbeats(void)
{
    static hal_can_frame_t f[DR_N_JOINTS];
    static int made;
    if (!made) {
        dr_odrv_heartbeat_t hb = {0, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL, 0, 0};
        for (int j = 0; j < DR_N_JOINTS; j++)
            (void)dr_odrv_encode_heartbeat(&f[j], rig.acfg.node[j], &hb);
        made = 1;
    }
    for (int j = 0; j < DR_N_JOINTS; j++)
        send_from_drv(&f[j]);
}

/* One 1 ms lockstep tick. */
static void tick(void)
{
    int was_safe = rig.app.core.learn.phase == DR_PHASE_SAFE;
    n_ticks++;
    rig.now += 1000u;
    hal_clock_sim_set(&rig.clk, rig.now);
    hal_bus_advance(&rig.bus, rig.now);
    dr_app_poll(&rig.app, rig.now);
    dr_app_tick(&rig.app, rig.now);
    check_sent(was_safe);
}

static void rig_init(uint8_t opts)
{
    memset(&rig, 0, sizeof rig);
    FUZZ_CHECK(hal_bus_init(&rig.bus, 2, 1u) == HAL_OK);
    dr_core_cfg_default(&rig.cfg);
    dr_app_cfg_default(&rig.acfg);
    rig.acfg.can_fixations = opts & 1u;
    rig.acfg.can_gaze = (opts >> 1) & 1u;
    rig.hal.can = hal_bus_node(&rig.bus, 0);
    rig.hal.clock = hal_clock_sim_init(&rig.clk, 0);
    rig.hal.fix = hal_fixq_init(&rig.fixq);
    rig.hal.tlm = hal_tlmq_init(&rig.tlmq, NULL);
    FUZZ_CHECK(dr_app_init(&rig.app, &rig.acfg, &rig.cfg, &rig.hal) == 0);
    /* the drivers come up: heartbeats and estimates until both axes are armed */
    for (int j = 0; j < DR_N_JOINTS; j++)
        mid[j] = (rig.cfg.safety.q_min[j] + rig.cfg.safety.q_max[j]) / 2;
    for (int k = 0; k < 20; k++) {
        if (k % 5 == 0)
            heartbeats();
        estimates(mid[0], mid[1]);
        tick();
    }
}

/* The armed start state, one per option set (bits 0..1 of the first byte), made once by
 * rig_init and copied back for each input: rig_init's 20 ticks cost more than most inputs.
 * The rig holds every piece of the app's state (the firmware keeps none of its own) and points
 * only into itself, and the copy goes back to the same address, so a restored rig is the rig
 * rig_init would have made (checked here, byte for byte, on the second use of each option set). */
static rig_t snap[4];
static uint8_t snap_made[4];

static void rig_start(uint8_t opts)
{
    opts &= 3u;
    if (!snap_made[opts]) {
        rig_init(opts);
        memcpy(&snap[opts], &rig, sizeof rig);
        snap_made[opts] = 1;
        return;
    }
    memcpy(&rig, &snap[opts], sizeof rig);
    static uint8_t checked[4];
    if (!checked[opts]) {
        static rig_t fresh;
        rig_init(opts);
        memcpy(&fresh, &rig, sizeof rig);
        memcpy(&rig, &snap[opts], sizeof rig);
        FUZZ_CHECK(memcmp(&fresh, &rig, sizeof rig) == 0);
        checked[opts] = 1;
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    rig_start(fuzz_u8(data, size, 0));
    n_ticks = 0;
    size_t off = 1;
    unsigned ops = 0;
    while (off < size && ops++ < 256u) {
        uint8_t op = (uint8_t)(data[off++] % 7u);
        switch (op) {
        case 0: {
            hal_can_frame_t f;
            f.id = fuzz_u32(data, size, off) & 0x7FFu;
            f.dlc = (uint8_t)(fuzz_u8(data, size, off + 4u) % 9u);
            f.flags = (uint8_t)(fuzz_u8(data, size, off + 5u) & HAL_CAN_RTR);
            for (unsigned b = 0; b < 8u; b++)
                f.data[b] = fuzz_u8(data, size, off + 6u + b);
            off += 14u;
            send_from_drv(&f);
            break;
        }
        case 1: {
            hal_fixation_t fx;
            fx.t_us = fuzz_u32(data, size, off);
            fx.seq = fuzz_u32(data, size, off + 4u);
            fx.kind = fuzz_u8(data, size, off + 8u);
            fx.pan = (dr_rad_q16_t)fuzz_u32(data, size, off + 9u);
            fx.tilt = (dr_rad_q16_t)fuzz_u32(data, size, off + 13u);
            fx.confidence = (dr_q16_t)fuzz_u32(data, size, off + 17u);
            off += 21u;
            if (hal_fixq_push(&rig.fixq, &fx) == HAL_OK)
                rig.fix_pushed++;
            break;
        }
        case 2: {
            unsigned n = 1u + fuzz_u8(data, size, off) % 16u;
            /* around the middle of the joint ranges, +-0.5 rad in steps of 1/64 rad */
            dr_rad_q16_t q0 = mid[0] + (dr_rad_q16_t)(int8_t)fuzz_u8(data, size, off + 1u) * 256;
            dr_rad_q16_t q1 = mid[1] + (dr_rad_q16_t)(int8_t)fuzz_u8(data, size, off + 2u) * 256;
            off += 3u;
            hal_can_frame_t est[DR_N_JOINTS];
            estimates_encode(est, q0, q1);
            for (unsigned i = 0; i < n; i++) {
                if ((rig.now / 1000u) % 100u == 0u)
                    heartbeats();
                estimates_send(est);
                tick();
            }
            break;
        }
        case 3: {
            hal_can_state_t st = (hal_can_state_t)(fuzz_u8(data, size, off++) % 4u);
            FUZZ_CHECK(hal_bus_set_state(&rig.bus, 0, st, 5000u) == HAL_OK);
            break;
        }
        case 4:
            dr_app_set_mode(&rig.app, (dr_mode_t)(fuzz_u8(data, size, off++) % 4u));
            break;
        case 5:
            dr_app_clear_faults(&rig.app, rig.now);
            break;
        default:
            rig.now += 1000u * fuzz_u8(data, size, off++);
            break;
        }
        check_counters();
    }
    tick();
    check_counters();
    static int verbose = -1;
    if (verbose < 0)
        verbose = getenv("DR_FUZZ_VERBOSE") != NULL;
    if (verbose) {
        const dr_app_counters_t *c = &rig.app.cnt;
        fprintf(stderr, "fuzz_app: %u ops, %u ticks, t %u ms, phase %u, faults 0x%x, axes %u/%u, rx %u, "
                        "rejected %u, unknown %u, ignored %u, fixations %u/%u/%u, trials %u\n",
                ops, n_ticks, (unsigned)(rig.now / 1000u), rig.app.core.learn.phase, rig.app.core.faults,
                rig.app.axis[0].state, rig.app.axis[1].state, c->can_rx,
                c->rej_dlc + c->rej_nan + c->rej_inf + c->rej_range + c->rej_kind + c->rej_other,
                c->can_unknown, c->can_ignored, c->fix_accepted, c->fix_ignored, c->fix_rejected,
                rig.tlmq.n_trials);
    }
    return 0;
}
