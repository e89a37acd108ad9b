/* exp_can.c: --can IFACE: the same protocol with devreach-fw and devreach-sim as two processes
 * over SocketCAN (the ODrive frames) and LCM udpm (fixations, gaze requests), in lockstep
 * (devreach-fw --lockstep; devreach-sim steps once the commands for a step arrived).
 *
 * Each phase of the protocol is one pair of processes: devreach-sim --scenario train:N or
 * evaluate:R writes its reaches CSV and exits when the scenario is done; devreach-fw --mode
 * train|evaluate keeps the map in FILE.0/FILE.1 (loaded at start, saved at SIGTERM), so the map
 * carries over from phase to phase; it starts with the experiment's ATNR reflex cells
 * (exp_can_write_start_map). The errors come from the simulator's reaches CSV.
 * Limits (said in the output): devreach-fw runs its built-in configuration (the learner of
 * --map-config and the oracle are in-process only), and its noise seed is its own.
 *
 * This host has no SocketCAN: check_iface gives a clear error when the interface or the
 * protocol family is missing (tests/hil/ runs the two processes in a VM). */
#include <errno.h>
#include <net/if.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "firmware/persist.h"
#include "hal/inproc/storage_mem.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_can.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_learner.h"

#ifndef PF_CAN
#define PF_CAN 29
#endif

/* 0 if IFACE exists and the kernel speaks CAN, else -1 with a one-line reason. */
static int check_iface(const char *iface)
{
    int s = socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
    if (s < 0) {
        fprintf(stderr,
                "devreach-experiment: --can %s: this kernel has no SocketCAN (%s); run the "
                "in-process experiment (no --can) or use a machine or VM with vcan "
                "(tests/hil/hil-run)\n",
                iface, strerror(errno));
        return -1;
    }
    close(s);
    if (if_nametoindex(iface) == 0) {
        fprintf(stderr,
                "devreach-experiment: --can %s: no such interface (sudo ip link add dev %s type "
                "vcan && sudo ip link set %s up)\n",
                iface, iface, iface);
        return -1;
    }
    return 0;
}

static pid_t spawn(char *const argv[], int quiet)
{
    pid_t pid = fork();
    if (pid == 0) {
        if (quiet) {
            FILE *n = freopen("/dev/null", "w", stdout);
            (void)n;
        }
        execv(argv[0], argv);
        fprintf(stderr, "devreach-experiment: cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    return pid;
}

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

/* Wait for pid up to timeout_s; -1 on timeout (the process is then killed), else its status. */
static int wait_for(pid_t pid, double timeout_s)
{
    double t0 = exp_now_s();
    for (;;) {
        int st = 0;
        pid_t r = waitpid(pid, &st, WNOHANG);
        if (r == pid)
            return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
        if (r < 0)
            return -1;
        if (exp_now_s() - t0 > timeout_s) {
            kill(pid, SIGKILL);
            waitpid(pid, &st, 0);
            return -1;
        }
        sleep_s(0.02);
    }
}

/* One phase: devreach-sim with `scenario`, devreach-fw in `mode`; reaches into csv. 0 or -1. */
static int phase(const exp_opts_t *o, uint32_t seed, const char *scenario, const char *mode,
                 const char *map, const char *csv, double timeout_s)
{
    char fw[EXP_PATH_MAX + 32], sim[EXP_PATH_MAX + 32], seed_s[16];
    snprintf(fw, sizeof fw, "%s/tools/fw/devreach-fw", o->bin_dir);
    snprintf(sim, sizeof sim, "%s/sim/devreach-sim", o->bin_dir);
    snprintf(seed_s, sizeof seed_s, "%u", seed);
    char *sargv[16];
    int n = 0;
    sargv[n++] = sim;
    sargv[n++] = "--can";
    sargv[n++] = (char *)o->can_iface;
    sargv[n++] = "--lcm";
    sargv[n++] = (char *)o->lcm_url;
    sargv[n++] = "--scenario";
    sargv[n++] = (char *)scenario;
    sargv[n++] = "--seed";
    sargv[n++] = seed_s;
    sargv[n++] = "--reaches";
    sargv[n++] = (char *)csv;
    if (o->plant[0]) {
        sargv[n++] = "--plant";
        sargv[n++] = (char *)o->plant;
    }
    sargv[n] = NULL;
    char *fargv[] = {fw,     "--can",  (char *)o->can_iface, "--lcm",   (char *)o->lcm_url,
                     "--map", (char *)map, "--mode",       (char *)mode, "--lockstep",
                     "--quiet", NULL};
    /* the simulator first: its drivers wait for the firmware's commands, its head for the
     * firmware's first TARGET gaze request */
    pid_t ps = spawn(sargv, 1);
    if (ps < 0)
        return -1;
    sleep_s(0.3);
    pid_t pf = spawn(fargv, 1);
    if (pf < 0) {
        kill(ps, SIGTERM);
        wait_for(ps, 5);
        return -1;
    }
    int rs = wait_for(ps, timeout_s);
    kill(pf, SIGTERM);
    int rf = wait_for(pf, 10.0);
    if (rs != 0) {
        fprintf(stderr, "devreach-experiment: --can: devreach-sim --scenario %s %s (%d)\n",
                scenario, rs < 0 ? "timed out" : "failed", rs);
        return -1;
    }
    if (rf != 0)
        fprintf(stderr, "devreach-experiment: --can: devreach-fw exited with %d\n", rf);
    return 0;
}

long exp_can_read_reaches(exp_eval_t *ev, exp_acc_t *seed_acc, const char *csv)
{
    FILE *f = fopen(csv, "r");
    if (!f)
        return -1;
    char line[512];
    long n = 0;
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return 0;
    }
    while (fgets(line, sizeof line, f)) {
        double t_us, tx, ty, hx, hy, err;
        int trial, ti;
        if (sscanf(line, "%lf,%d,%d,%lf,%lf,%lf,%lf,%lf", &t_us, &trial, &ti, &tx, &ty, &hx, &hy,
                   &err) != 8)
            continue;
        if (!ev) {
            n++;
            continue;
        }
        if (ti < 0 || ti >= EXP_N_TARGETS)
            continue;
        exp_acc_add(&ev->all, err);
        exp_acc_add(&ev->per_target[ti], err);
        exp_acc_add(seed_acc, err);
        n++;
    }
    fclose(f);
    return n;
}

/* Write devreach-fw's starting map into FILE.0/FILE.1: its own configuration (the defaults)
 * with the experiment's ATNR reflex cells (exp_fit_cfg_to_plant), so that both ways of running
 * start from the same reflexes. 0, 1 when the plant's head ranges are not devreach-fw's (it
 * then starts from its built-in reflexes), -1 on an error. */
int exp_can_write_start_map(const char *map, const sim_plant_t *plant)
{
    static dr_core_cfg_t def, cfg;
    static dr_core_t st;
    dr_core_cfg_default(&def);
    cfg = def;
    exp_fit_cfg_to_plant(&cfg, plant);
    if (memcmp(&cfg.map, &def.map, sizeof cfg.map) != 0 ||
        memcmp(&cfg.field, &def.field, sizeof cfg.field) != 0)
        return 1;
    if (dr_core_init(&st, &cfg) != 0)
        return -1;
    /* persist into two RAM slots, then store each slot the way hal/linux's storage_file does
     * (FILE.N holds the slot's bytes up to the last one that is not erased, 0xFF) */
    uint32_t size = dr_persist_size(&cfg.map);
    static uint8_t buf[2u * 65536u];
    if (2u * size > sizeof buf)
        return -1;
    static hal_storage_mem_t sto;
    hal_storage_mem_init(&sto, buf, size);
    uint32_t gen = 0;
    if (dr_persist_save(&sto.storage, &cfg.map, &st.map, &gen) != 0)
        return -1;
    for (unsigned k = 0; k < 2; k++) {
        const uint8_t *slot = hal_storage_mem_slot(&sto, k);
        uint32_t used = size;
        while (used > 0 && slot[used - 1] == 0xFF)
            used--;
        char name[EXP_PATH_MAX + 8];
        snprintf(name, sizeof name, "%s.%u", map, k);
        if (used == 0) {
            remove(name);
            continue;
        }
        FILE *f = fopen(name, "wb");
        if (!f)
            return -1;
        size_t w = fwrite(slot, 1, used, f);
        if (fclose(f) != 0 || w != used)
            return -1;
    }
    return 0;
}

int exp_run_can(const exp_opts_t *o, exp_run_t *r)
{
    if (check_iface(o->can_iface) != 0)
        return -1;
    char fw[EXP_PATH_MAX + 32], sim[EXP_PATH_MAX + 32];
    snprintf(fw, sizeof fw, "%s/tools/fw/devreach-fw", o->bin_dir);
    snprintf(sim, sizeof sim, "%s/sim/devreach-sim", o->bin_dir);
    if (access(fw, X_OK) != 0 || access(sim, X_OK) != 0) {
        fprintf(stderr, "devreach-experiment: --can: needs %s and %s (build them)\n", fw, sim);
        return -1;
    }
    if (strcmp(o->learner.name, "devreach") != 0 || o->compare || o->change.enabled)
        fprintf(stderr, "devreach-experiment: --can: devreach-fw runs its built-in learner; "
                        "--map-config, --paper, --compare and --change-body are in-process "
                        "only and are ignored\n");
    sim_plant_t plant;
    if (exp_load_plant(&plant, o) != 0)
        return -1;
    memset(&r->plant, 0, sizeof r->plant);
    snprintf(r->plant.file, sizeof r->plant.file, "%s", o->plant);
    for (int k = 0; k < 2; k++) {
        r->plant.link_mm[k] = plant.link_mm[k];
        r->plant.pan_range_rad[k] = plant.pan_range_rad[k];
        r->plant.tilt_range_rad[k] = plant.tilt_range_rad[k];
    }
    for (int k = 0; k < 3; k++)
        r->plant.head_mm[k] = plant.head_mm[k];
    double xy[DR_N_PLANE];
    sim_plant_fk(xy, NULL, &plant, plant.q_rest_rad);
    r->plant.rest_mm.x_mm = xy[0];
    r->plant.rest_mm.y_mm = xy[1];
    for (int t = 0; t < EXP_N_TARGETS; t++) {
        r->plant.targets_mm[t].x_mm = plant.eval_mm[t][0];
        r->plant.targets_mm[t].y_mm = plant.eval_mm[t][1];
    }
    r->mode_can = 1;
    r->n_results = 1;
    exp_result_t *res = &r->results[0];
    memset(res, 0, sizeof *res);
    res->learner = o->learner;
    res->n_checkpoints = o->n_checkpoints;
    for (int k = 0; k < o->n_checkpoints; k++) {
        res->checkpoints[k].trials = o->checkpoints[k];
        exp_acc_reset(&res->checkpoints[k].all);
        for (int t = 0; t < EXP_N_TARGETS; t++)
            exp_acc_reset(&res->checkpoints[k].per_target[t]);
    }
    exp_acc_reset(&res->train_miss);
    char dir[EXP_PATH_MAX];
    if (exp_path(dir, o->out, "can") != 0 || exp_mkdirs(dir) != 0)
        return -1;
    double t0 = exp_now_s();
    for (int si = 0; si < o->n_seeds; si++) {
        uint32_t seed = o->seeds[si];
        char map[EXP_PATH_MAX], csv[EXP_PATH_MAX], scen[64], name[64];
        snprintf(name, sizeof name, "seed%u.map", seed);
        if (exp_path(map, dir, name) != 0)
            return -1;
        for (int k = 0; k < 2; k++) {
            char slot[EXP_PATH_MAX + 4];
            snprintf(slot, sizeof slot, "%s.%d", map, k);
            remove(slot);
        }
        int wm = exp_can_write_start_map(map, &plant);
        if (wm < 0) {
            fprintf(stderr, "devreach-experiment: --can: cannot write the starting map %s\n",
                    map);
            return -1;
        }
        if (wm > 0 && !o->quiet)
            fprintf(stderr, "devreach-experiment: --can: this plant's head ranges are not "
                            "devreach-fw's: it starts from its built-in reflexes\n");
        int trained = 0;
        for (int k = 0; k < o->n_checkpoints; k++) {
            int n = o->checkpoints[k] - trained;
            if (n > 0) {
                snprintf(scen, sizeof scen, "train:%d", n);
                snprintf(name, sizeof name, "seed%u_train_%d.csv", seed, o->checkpoints[k]);
                if (exp_path(csv, dir, name) != 0 ||
                    phase(o, seed, scen, "train", map, csv, 60.0 + 20.0 * n) != 0)
                    return -1;
                trained = o->checkpoints[k];
            }
            snprintf(scen, sizeof scen, "evaluate:%d", o->reaches);
            snprintf(name, sizeof name, "seed%u_eval_%d.csv", seed, o->checkpoints[k]);
            if (exp_path(csv, dir, name) != 0 ||
                phase(o, seed, scen, "evaluate", map, csv, 60.0 + 60.0 * o->reaches) != 0)
                return -1;
            exp_acc_t acc;
            exp_acc_reset(&acc);
            exp_eval_t *ev = &res->checkpoints[k];
            if (exp_can_read_reaches(ev, &acc, csv) <= 0) {
                fprintf(stderr, "devreach-experiment: --can: no reach in %s\n", csv);
                return -1;
            }
            if (ev->n_seed_means < EXP_MAX_SEEDS)
                ev->seed_mean_mm[ev->n_seed_means++] = exp_acc_mean(&acc);
            if (!o->quiet)
                fprintf(stderr, "devreach-experiment: --can: seed %u, %d trials: %.1f mm\n", seed,
                        o->checkpoints[k], exp_acc_mean(&acc));
        }
    }
    res->wall_s = exp_now_s() - t0;
    return 0;
}
