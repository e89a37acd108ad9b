/* bench_sim.c: how much faster than real time the simulator runs in lockstep on this machine,
 * each figure beside its reference measured in the same run (issue 17):
 *
 *   arm alone:  physics (ODE's rows solved by sim/arm.c, 1 kHz) + both virtual drivers + the
 *               CAN frames of a 1 kHz controller (2 torque commands in, 2 encoder estimates out
 *               per step, decoded); its script presses the joints on their stops and the
 *               forearm on the torso for about half of its steps in runs of 12 s
 *   peer:       the same 2-link arm (masses, inertias, friction, stops, dt) stepped bare in
 *               MuJoCo (tools/bench/mujoco_peer.py, PyPI mujoco), beside devreach's cost per
 *               step with its drivers and CAN frames
 *   ODE floor:  ODE's dWorldStep alone on the arm's world (no drivers, CAN, friction or contact
 *               test), free and at a stop: the fastest any arm on ODE's step can run
 *   world:      the same plus head, camera (log-polar retina while a gaze is active), scenario
 *               and ground truth, with a scripted stand-in for the firmware (tests/sim/scripted_fw.c)
 *               running the evaluation scenario; with the reference camera (ODE rays) and with
 *               the analytic one
 *   camera:     one retina frame alone, both renderers on the same poses, interleaved
 *
 * Usage: bench_sim [sim_seconds] [--python PATH | --no-peer] [--camera-only | --arm-only]
 *   sim_seconds  default 60 (the arm alone runs it as 5 runs of a fifth)
 *   --python     the interpreter with mujoco (default: $DEVREACH_MUJOCO_PYTHON, else the
 *                source tree's .venv/bin/python)
 *   --camera-only  the analytic world run (for its frames), then the camera alone
 *   --arm-only     the arm alone and the ODE floor, nothing else (for a profiler)
 * Prints the figures and the targets met or not; asserts nothing. */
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

typedef struct {
    double wall_rtf, cpu_rtf, us_per_step_cpu;
} arm_fig_t;

/* The default world without its camera (the arm, its drivers and the bus), or exit. */
static void arm_world(sim_world_t *w)
{
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    cfg.no_camera = 1;
    char err[256];
    if (sim_world_init(w, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        exit(1);
    }
}

static arm_fig_t bench_arm(double sim_s)
{
    static sim_world_t w;
    arm_world(&w);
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
    uint64_t contact_steps = 0, stop_steps = 0; /* steps a special-cased ODE step would not
                                                   cover: a torso contact, a joint at a stop */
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
        unsigned long contacts = w.arm.contacts_made;
        sim_world_step(&w, now);
        now += sim_world_dt_us(&w);
        contact_steps += w.arm.contacts_made != contacts;
        int at_stop = 0; /* by the encoder estimates, within 1 mrad */
        for (int j = 0; j < 2; j++)
            at_stop |= q[j] <= p->q_min_rad[j] + 1e-3 || q[j] >= p->q_max_rad[j] - 1e-3;
        stop_steps += (uint64_t)at_stop;
    }
    double dt = wall_s() - t0, dc = cpu_s() - c0;
    double rtf = sim_s / dt;
    arm_fig_t fig = {rtf, sim_s / dc, dc / (double)n * 1e6};
    printf("arm alone:  %.0f s simulated in %.3f s wall (%.3f s CPU): %.0f x real time by the "
           "wall clock, %.0f x by CPU time (%.2f us/step, %llu frames to the controller, "
           "%u watchdog trips; %.1f %% of the steps with a torso contact, %.1f %% with a joint "
           "within 1 mrad of a stop; %.1f %% solved with stop or contact rows by the own LCP, "
           "%lu through dWorldStep)\n",
           sim_s, dt, dc, rtf, sim_s / dc, dt / (double)n * 1e6, (unsigned long long)frames,
           w.drv.drv[0].stats.watchdog_trips + w.drv.drv[1].stats.watchdog_trips,
           100.0 * (double)contact_steps / (double)n, 100.0 * (double)stop_steps / (double)n,
           100.0 * (double)w.arm.lcp_steps / (double)n, w.arm.ode_steps);
    sim_world_free(&w);
    return fig;
}

typedef struct {
    double wall_rtf, cpu_rtf;
} world_fig_t;

/* The camera frames of the world run (analytic camera), for bench_camera to replay. */
#define MAX_REPLAY 4096
typedef struct {
    double pan, tilt, target[3], q[2];
    int cls; /* the colour the head looked for (the world renders its frames for it) */
} replay_t;
static replay_t g_replay[MAX_REPLAY];
static int g_n_replay;

/* The floor ODE itself sets: its dWorldStep on this arm's world and nothing else (no drivers,
 * no CAN, no friction torques, no contact test), the arm at rest with every hinge row unbounded
 * (mid-range: ODE's cheapest path, one LDLT) and with the elbow pressed on its upper stop (a
 * stop row: the pivoting dLCP, as in about half of bench_arm's steps). No arm stepped by
 * dWorldStep at 1 kHz runs faster than 1 / (this step) x real time. Beside it, sim_arm_step
 * mid-range (friction, contact test, the step) with the hinges' own step and with dWorldStep
 * (ode_step_only). Best of 5 interleaved rounds, CPU time; us per step into us[4]: dWorldStep
 * free, dWorldStep at a stop, sim_arm_step own, sim_arm_step through dWorldStep. */
static void bench_ode_floor(double sim_s, double us[4])
{
    static sim_world_t w;
    arm_world(&w);
    const sim_plant_t *p = &w.plant;
    sim_arm_t *a = &w.arm;
    uint64_t n = (uint64_t)(sim_s / 5 / p->dt_s);
    for (int c = 0; c < 4; c++)
        us[c] = 1e30;
    const double tau0[DR_N_JOINTS] = {0, 0};
    for (int round = 0; round < 5; round++) {
        for (int c = 0; c < 4; c++) {
            double q[DR_N_JOINTS];
            for (int j = 0; j < DR_N_JOINTS; j++)
                q[j] = 0.5 * (p->q_min_rad[j] + p->q_max_rad[j]);
            if (c == 1)
                q[1] = p->q_max_rad[1];
            sim_arm_set_state(a, q, NULL);
            a->ode_step_only = c == 3;
            double c0 = cpu_s();
            for (uint64_t k = 0; k < n; k++) {
                if (c >= 2) {
                    sim_arm_step(a, tau0);
                    continue;
                }
                if (c == 1)
                    dJointAddHingeTorque(a->hinge[1], 1.0);
                dWorldStep(a->world, p->dt_s);
            }
            double u = (cpu_s() - c0) / (double)n * 1e6;
            if (u < us[c])
                us[c] = u;
        }
    }
    sim_world_free(&w);
}

static world_fig_t bench_world(double sim_s, int renderer)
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
    sim_retina_set_default_renderer(renderer);
    if (sim_world_init(&w, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        exit(1);
    }
    scripted_fw_init(&o, &w, sim_world_host_can(&w));
    uint64_t n = (uint64_t)(sim_s / w.plant.dt_s);
    double t0 = wall_s(), c0 = cpu_s();
    dr_us_t now = 0;
    unsigned long frames = 0;
    for (uint64_t k = 0; k < n && !sim_world_done(&w); k++) {
        scripted_fw_tick(&o, now);
        sim_world_step(&w, now);
        now += sim_world_dt_us(&w);
        if (w.frames != frames && renderer == SIM_RETINA_ANALYTIC && g_n_replay < MAX_REPLAY) {
            replay_t *rp = &g_replay[g_n_replay++];
            rp->pan = w.head.q[0];
            rp->tilt = w.head.q[1];
            rp->cls = w.head.cls;
            const dReal *tp = dGeomGetPosition(w.target_geom);
            for (int i = 0; i < 3; i++)
                rp->target[i] = tp[i];
            sim_arm_q(&w.arm, rp->q);
        }
        frames = w.frames;
    }
    double dt = wall_s() - t0, dc = cpu_s() - c0;
    double mean, sd;
    sim_world_error_stats(&w, &mean, &sd);
    world_fig_t fig = {now * 1e-6 / dt, now * 1e-6 / dc};
    printf("world (%s camera): %.0f s simulated in %.3f s wall (%.3f s CPU): %.0f x real time by "
           "the wall clock, %.0f x by CPU time (%lu camera frames, %d reaches, scripted firmware error %.1f "
           "+- %.1f mm; includes the scripted firmware's own time)\n",
           renderer == SIM_RETINA_ODE ? "reference" : "analytic", now * 1e-6, dt, dc,
           fig.wall_rtf, fig.cpu_rtf, w.frames, sim_world_n_reaches(&w), mean, sd);
    sim_world_free(&w);
    sim_retina_set_default_renderer(SIM_RETINA_ANALYTIC);
    return fig;
}

/* One camera frame alone: both renderers on the camera frames of the world run (the arm, the
 * target and the head as they were), replayed in interleaved rounds; the best round of each
 * is its figure. Returns new / reference. */
static double bench_camera(void)
{
    static sim_world_t w;
    static sim_retina_t ref;
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    char err[256];
    if (sim_world_init(&w, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        exit(1);
    }
    const sim_plant_t *p = &w.plant;
    ref = w.retina;
    ref.ray = dCreateRay(0, 10.0);
    ref.renderer = SIM_RETINA_ODE;
    enum { ROUNDS = 5 };
    int n = g_n_replay;
    double best[3] = {1e30, 1e30, 1e30};
    unsigned long fb = 0, ex = 0, sk = 0; /* the whole analytic frames' fallbacks and flips, the
                                             limited frames' skipped receptors */
    for (int round = 0; round < ROUNDS; round++)
        for (int which = 0; which < 3; which++) { /* reference, analytic, limited to a colour */
            sim_retina_t *r = which == 0 ? &ref : &w.retina;
            unsigned long fb0 = r->fallback_rays, ex0 = r->noise_flips, sk0 = r->skipped_rays;
            double spent = 0;
            for (int k = 0; k < n; k++) {
                const replay_t *rp = &g_replay[k];
                sim_arm_set_state(&w.arm, rp->q, NULL);
                dGeomSetPosition(w.target_geom, rp->target[0], rp->target[1], rp->target[2]);
                unsigned classes = which == 2 ? 1u << rp->cls : SIM_RETINA_ALL;
                double c0 = cpu_s();
                sim_retina_render(r, &w.scene, p->head_mm, rp->pan, rp->tilt, &w.rng, classes);
                spent += cpu_s() - c0;
            }
            if (which == 1) {
                fb += r->fallback_rays - fb0;
                ex += r->noise_flips - ex0;
            } else if (which == 2) {
                sk += r->skipped_rays - sk0;
            }
            double per = spent / (n > 0 ? n : 1);
            if (per < best[which])
                best[which] = per;
        }
    double frames = (double)ROUNDS * n;
    printf("camera:     reference (ODE rays) %.3f ms per frame, analytic %.4f ms per frame of %d "
           "receptors (CPU time, best of %d interleaved rounds over the %d frames of the world "
           "run): ratio %.3f (analytic took the reference's own ray for %.2f %% of its rays, edges and "
           "ties; the noise flipped the segmentation of "
           "%.4f %% of its receptors)\n",
           best[0] * 1e3, best[1] * 1e3, w.retina.n, ROUNDS, n, best[1] / best[0],
           100.0 * (double)fb / (frames * w.retina.n), 100.0 * (double)ex / (frames * w.retina.n));
    printf("camera:     analytic, each frame limited to the colour the head looked for (as the "
           "world renders): %.4f ms per frame, ratio to the reference %.3f (%.1f %% of the "
           "receptors skipped)\n",
           best[2] * 1e3, best[2] / best[0],
           100.0 * (double)sk / (frames * w.retina.n));
    dGeomDestroy(ref.ray);
    sim_world_free(&w);
    return best[1] / best[0];
}

#ifndef DR_SOURCE_DIR
#define DR_SOURCE_DIR "."
#endif

/* The MuJoCo peer: runs tools/bench/mujoco_peer.py; its "mujoco: <us> us/step" line.
 * Returns the bare step's cost (us), or -1 if it could not run. */
static double bench_peer(const char *python, double sim_s)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' '%s/tools/bench/mujoco_peer.py' --plant '%s/sim/plants/default.ini' "
             "--seconds %g 2>&1", python, DR_SOURCE_DIR, DR_SOURCE_DIR, sim_s);
    FILE *f = popen(cmd, "r");
    if (!f)
        return -1;
    char line[1024];
    double us = -1;
    while (fgets(line, sizeof line, f)) {
        fputs("  | ", stdout);
        fputs(line, stdout);
        double v;
        if (sscanf(line, "mujoco: %lf us/step", &v) == 1)
            us = v;
    }
    int rc = pclose(f);
    return rc == 0 ? us : -1;
}

/* The arm's target line: the best run's real-time factor by CPU time against 1000 x. */
static void print_arm_target(double rtf_cpu)
{
    printf("target: arm alone >= 1000 x real time by CPU time (best run): %.0f x, %s\n", rtf_cpu,
           rtf_cpu >= 1000 ? "met" : "NOT met");
}

int main(int argc, char **argv)
{
    double sim_s = 60.0;
    const char *python = getenv("DEVREACH_MUJOCO_PYTHON");
    char venv[1024];
    snprintf(venv, sizeof venv, "%s/.venv/bin/python", DR_SOURCE_DIR);
    if (!python || !*python)
        python = venv;
    int peer = 1, camera_only = 0, arm_only = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--python") && i + 1 < argc)
            python = argv[++i];
        else if (!strcmp(argv[i], "--no-peer"))
            peer = 0;
        else if (!strcmp(argv[i], "--camera-only"))
            camera_only = 1;
        else if (!strcmp(argv[i], "--arm-only"))
            arm_only = 1;
        else if (argv[i][0] != '-')
            sim_s = atof(argv[i]);
        else
            sim_s = -1;
    }
    if (!(sim_s > 0) || sim_s > 1e6) {
        fprintf(stderr, "usage: bench_sim [sim_seconds > 0] [--python PATH | --no-peer] "
                "[--camera-only | --arm-only]\n");
        return 2;
    }
    if (camera_only) { /* the analytic world run (for its frames), then the camera alone */
        bench_world(sim_s, SIM_RETINA_ANALYTIC);
        double cam = bench_camera();
        printf("target: camera frame <= 0.1 x the reference: %.3f, %s\n", cam,
               cam <= 0.1 ? "met" : "NOT met");
        return 0;
    }
    /* the arm alone, 5 runs of a fifth each: the best one is the machine's figure when nothing
     * else runs on its cores; the median shows the effect of other loads */
    double r[5], rc[5], us_best = 1e30;
    for (int i = 0; i < 5; i++) {
        arm_fig_t f = bench_arm(sim_s / 5);
        r[i] = f.wall_rtf;
        rc[i] = f.cpu_rtf;
        if (f.us_per_step_cpu < us_best)
            us_best = f.us_per_step_cpu;
        for (int k = i; k > 0 && r[k] < r[k - 1]; k--) {
            double t = r[k];
            r[k] = r[k - 1];
            r[k - 1] = t;
        }
        for (int k = i; k > 0 && rc[k] < rc[k - 1]; k--) {
            double t = rc[k];
            rc[k] = rc[k - 1];
            rc[k - 1] = t;
        }
    }
    printf("arm alone over 5 runs: best %.0f x, median %.0f x, worst %.0f x real time (wall "
           "clock); by CPU time best %.0f x, median %.0f x\n", r[4], r[2], r[0], rc[4], rc[2]);
    double ode_us[4];
    bench_ode_floor(sim_s, ode_us);
    printf("ode floor:  ODE's dWorldStep alone on this arm (no drivers, CAN, friction or contact "
           "test; CPU time, best of 5): %.2f us/step with every hinge row unbounded, %.2f us/step "
           "with a joint at its stop, against %.2f us/step for the arm alone: no arm on ODE's "
           "step runs faster than %.0f x real time (%.0f x at a stop)\n", ode_us[0], ode_us[1],
           us_best, 1e3 / ode_us[0], 1e3 / ode_us[1]);
    printf("own step:   sim_arm_step mid-range (friction, contact test, the step) %.2f us/step with "
           "the hinges' own step, %.2f us/step through dWorldStep: ratio %.2f\n", ode_us[2],
           ode_us[3], ode_us[2] / ode_us[3]);
    if (arm_only) {
        print_arm_target(rc[4]);
        return 0;
    }
    double peer_us = -1;
    if (peer) {
        peer_us = bench_peer(python, sim_s / 5);
        if (peer_us > 0)
            printf("peer:       devreach %.3f us/step (ODE + 2 drivers + 4 CAN frames, CPU time, "
                   "best run) beside MuJoCo %.3f us/step (bare mj_step, same arm): ratio %.2f\n",
                   us_best, peer_us, us_best / peer_us);
        else
            printf("peer:       MuJoCo could not run with %s (pip install mujoco==4.1.0; or "
                   "--python PATH)\n", python);
    }
    world_fig_t wr = bench_world(sim_s, SIM_RETINA_ODE);
    world_fig_t wa = bench_world(sim_s, SIM_RETINA_ANALYTIC);
    printf("world:      analytic camera / reference camera: %.2f x faster by CPU time (%.2f x by "
           "the wall clock)\n", wa.cpu_rtf / wr.cpu_rtf, wa.wall_rtf / wr.wall_rtf);
    double cam = bench_camera();
    printf("target: camera frame <= 0.1 x the reference: %.3f, %s\n", cam,
           cam <= 0.1 ? "met" : "NOT met");
    print_arm_target(rc[4]);
    if (peer_us > 0)
        printf("target: devreach's step within 2 x MuJoCo's: %.2f, %s\n", us_best / peer_us,
               us_best <= 2 * peer_us ? "met" : "NOT met");
    else if (peer)
        printf("target: devreach's step within 2 x MuJoCo's: not measured (no MuJoCo)\n");
    return 0;
}
