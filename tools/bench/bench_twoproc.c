/* bench_twoproc.c: prints the lockstep loop's steps per second in one process and as two
 * processes over SocketCAN + LCM (see tools/bench/twoproc.cmake), side by side, and whether the
 * two reached the same state (simulated time, reaches and their errors, bit for bit).
 *
 * Usage: bench_twoproc [--can IFACE] [--lcm URL] [--steps N] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sim/head.h"
#include "tools/experiment/exp.h"
#include "tools/experiment/exp_backend.h"
#include "tools/experiment/exp_can.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_stack.h"

static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

typedef struct {
    double wall_s, cpu_s, sim_s;
    long steps, reaches;
    double err_sum; /* sum of the measured reaches' errors (mm): equal runs, equal sums */
} fig_t;

/* Train for `steps` lockstep steps (or until the scenario ends). 0 or -1. */
static int run(fig_t *f, exp_backend_t *be, long steps)
{
    memset(f, 0, sizeof *f);
    if (be->start(be->ctx, EXP_SC_TRAIN, 134) != 0)
        return -1;
    double w0 = exp_now_s(), c0 = cpu_s();
    for (long i = 0; i < steps; i++) {
        int r = be->step(be->ctx);
        if (r < 0)
            return -1;
        f->steps++;
        exp_rec_t rec;
        while (be->poll(be->ctx, &rec) == 1) {
            f->reaches++;
            if (rec.measured)
                f->err_sum += rec.error_mm;
        }
        if (r == 0)
            break;
    }
    f->wall_s = exp_now_s() - w0;
    f->cpu_s = cpu_s() - c0;
    f->sim_s = be->sim_time(be->ctx);
    return 0;
}

static exp_opts_t o;

int main(int argc, char **argv)
{
    const char *iface = getenv("HIL_CAN") ? getenv("HIL_CAN") : "vcan0";
    const char *url = getenv("HIL_LCM") ? getenv("HIL_LCM") : "udpm://239.255.76.67:7667?ttl=0";
    long steps = 5000;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--can") && i + 1 < argc)
            iface = argv[++i];
        else if (!strcmp(argv[i], "--lcm") && i + 1 < argc)
            url = argv[++i];
        else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
            steps = atol(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_twoproc [--can IFACE] [--lcm URL] [--steps N]\n");
            return 2;
        }
    }
    if (steps <= 0)
        steps = 5000;
    char *eargv[] = {"bench_twoproc", "--can", (char *)iface, "--lcm", (char *)url, "--out",
                     "/tmp/bench_twoproc", "--quiet", NULL};
    if (exp_cli_parse(&o, 8, eargv, stderr) != 0)
        return 2;
    char out[EXP_PATH_MAX];
    snprintf(out, sizeof out, "%s/bench_twoproc", getenv("HIL_OUT") ? getenv("HIL_OUT") : "/tmp");
    snprintf(o.out, sizeof o.out, "%s", out);
    exp_mkdirs(o.out);
    sim_plant_t plant;
    if (exp_load_plant(&plant, &o) != 0)
        return 1;
    dr_core_cfg_t cfg;
    if (exp_can_core_cfg(&cfg, &plant, &o.learner, 1u) != 0)
        return 1;
    printf("bench_twoproc: %ld lockstep steps of training (seed 1, default plant and learner), "
           "in process and as two processes (devreach-fw on %s + LCM %s)\n",
           steps, iface, url);
    printf("%-8s %-12s %10s %10s %10s %8s %10s\n", "head", "loop", "steps", "steps/s",
           "sim s/wall", "reaches", "same");
    int status = 0;
    for (int direct = 0; direct <= 1; direct++) {
        int hm = direct ? SIM_HEAD_MODEL_IDEAL : SIM_HEAD_MODEL_RETINA;
        const char *head = direct ? "ideal" : "camera";
        exp_stack_opts_t so;
        exp_stack_opts_default(&so);
        so.head_model = hm;
        exp_backend_t be;
        fig_t a, b;
        if (exp_stack_create_opts(&be, &plant, &cfg, 1u, &so) != 0)
            return 1;
        int ra = run(&a, &be, steps);
        be.destroy(be.ctx);
        if (ra != 0)
            return 1;
        printf("%-8s %-12s %10ld %10.0f %10.2f %8ld %10s\n", head, "in-process", a.steps,
               (double)a.steps / a.wall_s, a.sim_s / a.wall_s, a.reaches, "-");
        if (exp_can_create(&be, &o, &plant, &o.learner, 1u, hm) != 0) {
            printf("%-8s %-12s (no two-process figure: no SocketCAN interface %s here; run "
                   "it through tests/hil/hil-run --exec)\n",
                   head, "two-process", iface);
            status = 77;
            continue;
        }
        int rb = run(&b, &be, steps);
        be.destroy(be.ctx);
        if (rb != 0)
            return 1;
        int same = a.steps == b.steps && a.sim_s == b.sim_s && a.reaches == b.reaches &&
                   a.err_sum == b.err_sum;
        printf("%-8s %-12s %10ld %10.0f %10.2f %8ld %10s\n", head, "two-process", b.steps,
               (double)b.steps / b.wall_s, b.sim_s / b.wall_s, b.reaches, same ? "yes" : "NO");
        printf("%-8s two-process / in-process: %.3f of the speed\n", head,
               ((double)b.steps / b.wall_s) / ((double)a.steps / a.wall_s));
        if (!same)
            status = 1;
    }
    return status;
}
