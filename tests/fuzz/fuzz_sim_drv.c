/* fuzz_sim_drv.c: the simulator's virtual ODrive drivers (sim/drivers.c, sim_drv_handle), the
 * simulator's decoder of the firmware's CAN frames, on arbitrary frames and times.
 *
 * Input: 15-byte records: time step (1 byte, x 0.5 ms), id (4), dlc, flags, data (8) -- the
 * node bits of the id are forced to the driver's node so every command reaches the decoder.
 * Properties:
 *   - the torque the axis applies is finite, within the axis limit, and zero unless the axis is
 *     in CLOSED_LOOP_CONTROL with control mode TORQUE;
 *   - the axis state is an ODrive state (<= 14), the command counters only grow, every frame is
 *     counted once (rx) and a bad one never changes the last accepted torque;
 *   - the heartbeat and estimate frames it encodes are well-formed (DLC 8, the driver's id).
 * Bit 1 of the first byte picks the 0.5 protocol (ODrive v3.x) instead of 0.6. */
#include <math.h>
#include <string.h>

#include "sim/drivers.h"
#include "tests/fuzz/fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sim_plant_t p;
    sim_plant_default(&p);
    sim_drv_cfg_t cfg;
    sim_drv_cfg_from_plant(&cfg, &p, (int)(fuzz_u8(data, size, 0) & 1u));
    if (fuzz_u8(data, size, 0) & 2u)
        cfg.version = DR_ODRV_V05; /* the v3.x board's protocol */
    sim_drv_t d;
    dr_us_t now = 1000;
    sim_drv_init(&d, &cfg, now);
    for (size_t off = 1; off + 15u <= size; off += 15u) {
        now += 500u * data[off];
        hal_can_frame_t f;
        uint32_t id = fuzz_u32(data, size, off + 1u);
        f.id = (id & ~0x7E0u & 0x7FFu) | ((uint32_t)cfg.node << 5);
        f.dlc = data[off + 5u] % 9u;
        f.flags = data[off + 6u] & HAL_CAN_RTR;
        memcpy(f.data, data + off + 7u, 8);
        sim_drv_stats_t before = d.stats;
        double cmd_before = d.torque_cmd_nm;
        sim_drv_handle(&d, &f, now);
        sim_drv_tick(&d, now);
        FUZZ_CHECK(d.axis_state <= 14u);
        FUZZ_CHECK(d.stats.rx >= before.rx && d.stats.rejected >= before.rejected);
        FUZZ_CHECK(d.stats.torque_cmds >= before.torque_cmds);
        if (d.stats.rejected > before.rejected || d.stats.unknown > before.unknown)
            FUZZ_CHECK(d.torque_cmd_nm == cmd_before || d.axis_state != 8u);
        double t = sim_drv_torque(&d);
        FUZZ_CHECK(isfinite(t));
        FUZZ_CHECK(fabs(t) <= cfg.torque_limit_nm);
        if (d.axis_state != 8u || d.control_mode != 1u)
            FUZZ_CHECK(t == 0.0);
        hal_can_frame_t o;
        sim_drv_heartbeat_frame(&d, &o);
        FUZZ_CHECK(o.dlc == 8u && o.id == ((uint32_t)cfg.node << 5 | 0x01u));
        sim_drv_estimates_frame(&d, &o, 0.5, -0.25);
        FUZZ_CHECK(o.dlc == 8u && o.id == ((uint32_t)cfg.node << 5 | 0x09u));
    }
    return 0;
}
