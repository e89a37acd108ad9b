/* bench_sim.c: how much faster than real time the simulator runs in lockstep on this machine.
 *
 *   arm alone:  physics (ODE, 1 kHz) + both virtual drivers + the CAN frames of a 1 kHz
 *               controller (2 torque commands in, 2 encoder estimates out per step, decoded)
 *   world:      the same plus head, camera (ray-cast log-polar retina while a gaze is active),
 *               scenario and ground truth, with a scripted stand-in for the firmware
 *               (tests/sim/scripted_fw.c) running the evaluation scenario
 *   camera:     one retina frame alone
 *
 * Usage: bench_sim [sim_seconds]   (default 60; the arm alone runs it as 5 runs of a fifth).
 * Prints the figures; asserts nothing. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "scripted_fw.h"
#include "sim/world.h"

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* CPU time of this process: less sensitive than wall time to other loads on the machine. */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void put_torque(hal_can_t *c, int node, double nm)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(node, DR_ODRV_SET_INPUT_TORQUE);
    f.dlc = 4;
    float t = (float)nm;
    memcpy(f.data, &t, 4);
    hal_can_send(c, &f);
}

static void put_u32(hal_can_t *c, int node, uint32_t cmd, uint32_t a, uint32_t b, uint8_t dlc)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(node, cmd);
    f.dlc = dlc;
    memcpy(f.data, &a, 4);
    memcpy(f.data + 4, &b, 4);
    hal_can_send(c, &f);
}

static double bench_arm(double sim_s)
{
    static sim_world_t w;
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    cfg.no_camera = 1;
    char err[256];
    if (sim_world_init(&w, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        exit(1);
    }
    hal_can_t *c = sim_world_host_can(&w);
    const sim_plant_t *p = &w.plant;
    for (int j = 0; j < 2; j++) {
        put_u32(c, p->node_id[j], DR_ODRV_SET_CONTROLLER_MODE, DR_ODRV_CONTROL_MODE_TORQUE,
                DR_ODRV_INPUT_MODE_PASSTHROUGH, 8);
        put_u32(c, p->node_id[j], DR_ODRV_SET_AXIS_STATE, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL, 0,
                4);
    }
    double q[2] = {p->q_rest_rad[0], p->q_rest_rad[1]}, qd[2] = {0, 0};
    const double goals[2][2] = {{0.6, 1.4}, {1.5, 2.2}};
    uint64_t n = (uint64_t)(sim_s / p->dt_s), frames = 0;
    double t0 = wall_s(), c0 = cpu_s();
    dr_us_t now = 0;
    for (uint64_t k = 0; k < n; k++) {
        hal_can_frame_t f;
        while (hal_can_recv(c, &f) == 1) {
            frames++;
            if (DR_ODRV_CMD_OF(f.id) != DR_ODRV_GET_ENCODER_ESTIMATES)
                continue;
            int j = DR_ODRV_NODE_OF(f.id) == (unsigned)p->node_id[0] ? 0 : 1;
            float pos, vel;
            memcpy(&pos, f.data, 4);
            memcpy(&vel, f.data + 4, 4);
            q[j] = pos * 6.283185307179586;
            qd[j] = vel * 6.283185307179586;
        }
        const double *g = goals[(k / 2000) % 2]; /* a new posture every 2 s */
        for (int j = 0; j < 2; j++)
            put_torque(c, p->node_id[j], 8.0 * (g[j] - q[j]) - 1.0 * qd[j]);
        sim_world_step(&w, now);
        now += sim_world_dt_us(&w);
    }
    double dt = wall_s() - t0, dc = cpu_s() - c0;
    double rtf = sim_s / dt;
    printf("arm alone:  %.0f s simulated in %.3f s wall (%.3f s CPU): %.0f x real time by the "
           "wall clock, %.0f x by CPU time (%.2f us/step, %llu frames to the controller, "
           "%u watchdog trips)\n",
           sim_s, dt, dc, rtf, sim_s / dc, dt / (double)n * 1e6, (unsigned long long)frames,
           w.drv.drv[0].stats.watchdog_trips + w.drv.drv[1].stats.watchdog_trips);
    sim_world_free(&w);
    return rtf;
}

static void bench_world(double sim_s)
{
    static sim_world_t w;
    static scripted_fw_t o;
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    cfg.scenario.kind = SIM_SCEN_EVALUATE;
    cfg.scenario.count = 1000;
    cfg.on_fixation = scripted_fw_on_fixation;
    cfg.fix_ctx = &o;
    char err[256];
    if (sim_world_init(&w, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        exit(1);
    }
    scripted_fw_init(&o, &w, sim_world_host_can(&w));
    uint64_t n = (uint64_t)(sim_s / w.plant.dt_s);
    double t0 = wall_s(), c0 = cpu_s();
    dr_us_t now = 0;
    for (uint64_t k = 0; k < n && !sim_world_done(&w); k++) {
        scripted_fw_tick(&o, now);
        sim_world_step(&w, now);
        now += sim_world_dt_us(&w);
    }
    double dt = wall_s() - t0, dc = cpu_s() - c0;
    double mean, sd;
    sim_world_error_stats(&w, &mean, &sd);
    printf("world:      %.0f s simulated in %.3f s wall (%.3f s CPU): %.0f x real time by the "
           "wall clock, %.0f x by CPU time (%lu camera frames, %d reaches, scripted-firmware error %.1f +- "
           "%.1f mm; includes the script's own time)\n",
           now * 1e-6, dt, dc, now * 1e-6 / dt, now * 1e-6 / dc, w.frames,
           sim_world_n_reaches(&w), mean, sd);
    /* one camera frame alone */
    int frames = 200;
    t0 = wall_s();
    for (int i = 0; i < frames; i++)
        sim_retina_render(&w.retina, &w.scene, w.plant.head_mm, w.head.q[0], w.head.q[1], &w.rng);
    dt = wall_s() - t0;
    printf("camera:     %.3f ms per frame of %d receptors (%.0f frames/s)\n",
           dt / frames * 1e3, w.retina.n, frames / dt);
    sim_world_free(&w);
}

int main(int argc, char **argv)
{
    double sim_s = argc > 1 ? atof(argv[1]) : 60.0;
    if (!(sim_s > 0) || sim_s > 1e6) {
        fprintf(stderr, "usage: bench_sim [sim_seconds > 0]\n");
        return 2;
    }
    /* the arm alone, 5 runs of a fifth each: the best one is the machine's figure when nothing
     * else runs on its cores; the median shows the effect of other loads */
    double r[5];
    for (int i = 0; i < 5; i++) {
        r[i] = bench_arm(sim_s / 5);
        for (int k = i; k > 0 && r[k] < r[k - 1]; k--) {
            double t = r[k];
            r[k] = r[k - 1];
            r[k - 1] = t;
        }
    }
    double rtf = r[4];
    printf("arm alone over 5 runs: best %.0f x, median %.0f x, worst %.0f x real time (wall "
           "clock)\n", r[4], r[2], r[0]);
    bench_world(sim_s);
    printf("target: arm alone >= 500 x real time (best wall-clock run): %s%s\n",
           rtf >= 500 ? "met" : "NOT met",
           rtf >= 500 ? "" : " (is the machine busy? compare the CPU-time figures)");
    return 0;
}
