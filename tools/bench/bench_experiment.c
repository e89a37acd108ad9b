/* bench_experiment.c: prints the figures of the developmental reaching experiment (see
 * tools/bench/experiment.cmake): the default run with the reference camera (ODE rays) and with
 * the analytic camera in the same process, as simulated seconds per wall second and per CPU
 * second, their ratio against the 4x target, the wall time of the default run against its 30 s
 * budget; then (unless --no-seeds) the errors after 0, 51 and 134 trials of the paper's learner
 * and of devreach's best beside the paper's Table 1 and the oracle floors, over the seeds given
 * (default 1-10).
 *
 * Usage: bench_experiment [SEEDS] [--no-seeds] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "sim/arm.h"
#include "sim/retina.h"
#include "tools/experiment/exp.h"

static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static exp_opts_t o;
static exp_run_t r;

static int run(const char *seeds, int compare, const char *out)
{
    char *argv[16];
    int argc = 0;
    argv[argc++] = "bench_experiment";
    argv[argc++] = "--seeds";
    argv[argc++] = (char *)seeds;
    argv[argc++] = "--out";
    argv[argc++] = (char *)out;
    argv[argc++] = "--no-plots";
    argv[argc++] = "--quiet";
    if (compare)
        argv[argc++] = "--compare";
    argv[argc] = NULL;
    if (exp_cli_parse(&o, argc, argv, stderr) != 0)
        return -1;
    char sub[EXP_PATH_MAX];
    if (exp_path(sub, out, "csv") != 0 || exp_mkdirs(sub) != 0)
        return -1;
    memset(&r, 0, sizeof r);
    double t0 = exp_now_s();
    if (exp_run_inproc(&o, &r) != 0)
        return -1;
    r.wall_s = exp_now_s() - t0;
    return 0;
}

static void row(const char *name, const exp_result_t *res)
{
    printf("  %-44s", name);
    for (int k = 0; k < res->n_checkpoints; k++)
        printf(" %6.1f +- %5.1f", exp_acc_mean(&res->checkpoints[k].all),
               exp_acc_sd(&res->checkpoints[k].all));
    if (res->has_oracle)
        printf("   oracle %5.1f +- %4.1f   last/oracle %.2f", exp_acc_mean(&res->oracle.all),
               exp_acc_sd(&res->oracle.all),
               exp_acc_mean(&res->checkpoints[res->n_checkpoints - 1].all) /
                   exp_acc_mean(&res->oracle.all));
    printf("\n");
}

/* The default run with one camera: simulated s per wall s and per CPU s. */
static int run_camera(int renderer, double *sim_per_wall, double *sim_per_cpu, double *wall)
{
    sim_retina_set_default_renderer(renderer);
    unsigned long long s0 = sim_arm_steps_total();
    double c0 = cpu_s();
    int rc = run("1", 0, renderer == SIM_RETINA_ODE ? "out/bench_experiment/default-ode"
                                                    : "out/bench_experiment/default");
    double dc = cpu_s() - c0;
    sim_retina_set_default_renderer(SIM_RETINA_ANALYTIC);
    if (rc != 0)
        return -1;
    double sim_s = (double)(sim_arm_steps_total() - s0) * 1e-3; /* plant dt: 1 ms */
    *sim_per_wall = sim_s / r.wall_s;
    *sim_per_cpu = sim_s / dc;
    *wall = r.wall_s;
    printf("bench_experiment: default run, %s camera: %.0f s simulated in %.2f s wall (%.2f s "
           "CPU): %.0f simulated s per wall s, %.0f per CPU s\n",
           renderer == SIM_RETINA_ODE ? "reference (ODE rays)" : "analytic", sim_s, r.wall_s, dc,
           *sim_per_wall, *sim_per_cpu);
    return 0;
}

int main(int argc, char **argv)
{
    const char *seeds = "1-10";
    int do_seeds = 1;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--no-seeds"))
            do_seeds = 0;
        else
            seeds = argv[i];
    }
    double rw, rc, rwall, aw, ac, awall;
    if (run_camera(SIM_RETINA_ODE, &rw, &rc, &rwall) != 0 ||
        run_camera(SIM_RETINA_ANALYTIC, &aw, &ac, &awall) != 0)
        return 1;
    printf("bench_experiment: default run (1 seed, both learners, %d trials, %zu evaluations + "
           "oracle each, tracking, full stack): %.2f s wall (budget 30 s: %s)\n",
           o.trials, (size_t)o.n_checkpoints, awall, awall < 30.0 ? "PASS" : "FAIL");
    printf("target: the default experiment >= 4 x faster with the analytic camera than with the "
           "reference: %.2f x by the wall clock, %.2f x by CPU time: %s\n", aw / rw, ac / rc,
           ac / rc >= 4 ? "met" : "NOT met");
    if (!do_seeds)
        return 0;
    if (run(seeds, 1, "out/bench_experiment/compare") != 0)
        return 1;
    printf("bench_experiment: seeds %s, 3 targets x %d reaches per evaluation, %.1f s wall\n",
           seeds, o.reaches, r.wall_s);
    printf("  %-44s", "trials");
    for (int k = 0; k < r.results[0].n_checkpoints; k++)
        printf(" %15d", r.results[0].checkpoints[k].trials);
    printf("\n  %-44s", "paper (1999), Table 1");
    for (int k = 0; k < 3; k++)
        printf(" %6.1f +- %5.1f", exp_paper_mean_mm[k], exp_paper_sd_mm[k]);
    printf("\n");
    for (int i = 0; i < r.n_results; i++) {
        char name[96];
        const exp_learner_t *l = &r.results[i].learner;
        snprintf(name, sizeof name, "%s learner (%dx%d %s, noise %.2g)", l->name, l->grid_pan,
                 l->grid_tilt, exp_readout_name(l->readout), l->noise);
        row(name, &r.results[i]);
    }
    return 0;
}
