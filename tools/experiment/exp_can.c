/* exp_can.c: --can IFACE: the experiment with the firmware as its own process, devreach-fw on
 * hal/linux, talking to the simulated body over SocketCAN (the ODrive frames) and LCM udpm (the
 * head's fixations out, the firmware's gaze requests in), in lockstep (tools/fw/fw_lockstep.h).
 *
 * This is a second backend of the one protocol driver (exp_run.c, exp_backend.h): this process
 * holds the simulator (dr_sim's sim_world, the same world devreach-sim runs: its two virtual
 * ODrive drivers on IFACE through a fence port, its head publishing DEVREACH_FIXATION), devreach-fw
 * holds the firmware, started once per learner and seed with the experiment's own configuration
 * (--plant, --map-config FILE with every key of the learner, --seed: exp_can_core_cfg on both
 * sides). One lockstep step is the in-process step (exp_stack.c) cut at the process boundary:
 *
 *   STEP(now, fixations so far) -> devreach-fw: fixations fenced in, dr_app_poll, dr_app_tick when
 *   the estimates are in, ACK(phase, trial, gaze seq) -> here: its frames to the drivers, its gaze
 *   request (LCM) fenced in, sim_world_step(now), now += dt.
 *
 * So the firmware sees the same frames and fixations at the same simulated times as in process
 * and the results are the same, bit for bit (the ODrive frames carry float32 both ways; the
 * fixations are doubles on LCM, the Q15.16 conversion is the same function). What the driver
 * reads from the firmware's core between scenarios (the map for the CSVs and the oracle swap, the
 * adaptation counters) is a snapshot: devreach-fw writes its dr_core_t to DIR/core.bin on
 * request; a map the driver changed in the snapshot is written to DIR/map.bin and loaded by
 * devreach-fw before the next scenario (the oracle floor). Only the trajectory samples differ
 * (traj.csv: the torques are the drivers' applied ones, qv is not known here).
 *
 * No wall clock decides anything: each side waits for the other's control frame; a peer that
 * makes no progress at all for --can-watchdog seconds (default 120) is reported with what this
 * side saw last (devreach-fw reports its side the same way) and the run fails.
 *
 * This host may have no SocketCAN: check_iface gives a clear error when the interface or the
 * protocol family is missing (tests/hil/ runs the two processes in a VM). */
#define _GNU_SOURCE
#include <errno.h>
#include <sched.h>
#include <lcm/lcm.h>
#include <net/if.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "common/fixed_host.h"
#include "hal/linux/can_socketcan.h"
#include "hal/linux/lcm_port.h"
#include "sim/world.h"
#include "tools/experiment/exp_backend.h"
#include "tools/experiment/exp_can.h"
#include "tools/experiment/exp_book.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_learner.h"
#include "tools/fw/fw_lockstep.h"

#ifndef PF_CAN
#define PF_CAN 29
#endif

#define GAZE_Q 16
#define TARGET_REREQUEST_US 2000000u /* exp_stack.c's: > the head's seek timeout */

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

/* The two processes take turns, never run at once: on one CPU a turn is a context switch, on
 * two a wake-up of the other CPU (in a TCG VM a whole host thread, milliseconds). This process
 * (its LCM thread, and devreach-fw, which inherits it) stays on the CPU it runs on now. */
static void pin_cpu(void)
{
    int cpu = sched_getcpu();
    if (cpu < 0)
        return;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET((size_t)cpu, &set);
    (void)sched_setaffinity(0, sizeof set, &set);
}

int exp_can_core_cfg(dr_core_cfg_t *cfg, const sim_plant_t *p, const exp_learner_t *l,
                     uint32_t seed)
{
    dr_core_cfg_default(cfg);
    exp_fit_cfg_to_plant(cfg, p);
    exp_apply_learner(cfg, l);
    cfg->seed = seed;
    cfg->learn.target_rerequest_us = TARGET_REREQUEST_US;
    return dr_core_cfg_check(cfg);
}

typedef struct {
    uint8_t look_at;
    uint16_t seq;
} gaze_t;

typedef struct {
    const exp_opts_t *o;
    sim_plant_t plant;
    sim_world_cfg_t wcfg;
    sim_world_t world;
    int world_ok;
    hal_socketcan_t sock;
    int sock_ok;
    fw_ls_port_t port;
    lcm_t *lcm;
    lcm_subscription_t *sub;
    dr_core_cfg_t cfg;
    dr_core_t mirror;     /* the firmware's core as of the last snapshot */
    dr_map_t synced_map;  /* the firmware's map as of the last snapshot or load */
    int snap_stale;       /* steps ran since the snapshot */
    dr_us_t now_us;
    exp_book_t book;      /* the scenario's reaches, trials and end */
    int failed;
    /* lockstep */
    pid_t fw_pid;
    char dir[EXP_PATH_MAX];
    uint8_t step_seq;
    uint64_t steps;
    uint32_t fix_pub;     /* fixations published */
    gaze_t gq[GAZE_Q];    /* gaze requests received, not yet taken */
    unsigned gq_n;
    uint16_t gaze_taken;  /* the firmware's gaze seq up to which requests were acted on */
    uint32_t gaze_rx, gaze_bad, bad_acks;
    fw_ls_ack_t ack;      /* the last answer */
    uint8_t phase;
    double watchdog_s;
} can_t;

/* ---- the firmware process ---- */

/* What this side saw last, for a stall report. */
static void report(const can_t *s, const char *what)
{
    fprintf(stderr,
            "\ndevreach-experiment: --can: %s; last seen here: step %llu (t=%.3f s simulated, "
            "STEP #%u sent), last answer op %u arg %u phase %u flags 0x%02x gaze seq %u faults "
            "0x%04x, %u fixations published, %u gaze requests received (%u waiting, taken up "
            "to seq %u, %u bad), %u bad answers, fence port: %u control frames, %u frames queued\n",
            what, (unsigned long long)s->steps, (double)s->now_us * 1e-6, s->step_seq, s->ack.op,
            s->ack.arg, s->ack.phase, s->ack.flags, s->ack.gaze_seq, s->ack.faults, s->fix_pub,
            s->gaze_rx, s->gq_n, s->gaze_taken, s->gaze_bad, s->bad_acks, s->port.ctl_frames,
            s->port.count);
}

/* 1 while devreach-fw runs; 0 (reported) when it has exited. */
static int fw_alive(can_t *s)
{
    if (s->fw_pid <= 0)
        return 0;
    int st = 0;
    pid_t r = waitpid(s->fw_pid, &st, WNOHANG);
    if (r == 0)
        return 1;
    char what[128];
    if (r == s->fw_pid && WIFEXITED(st))
        snprintf(what, sizeof what, "devreach-fw exited with %d", WEXITSTATUS(st));
    else if (r == s->fw_pid && WIFSIGNALED(st))
        snprintf(what, sizeof what, "devreach-fw was killed by signal %d", WTERMSIG(st));
    else
        snprintf(what, sizeof what, "devreach-fw is gone");
    s->fw_pid = -1;
    report(s, what);
    return 0;
}

/* Wait (no longer than the watchdog allows without progress) for something on the CAN socket or
 * LCM. 0, or -1 when the watchdog ran out or the firmware died (reported). */
static int wait_io(can_t *s, double *last_progress, const char *waiting_for)
{
    struct pollfd pfd[2] = {{s->sock.fd, POLLIN, 0}, {lcm_get_fileno(s->lcm), POLLIN, 0}};
    int r = poll(pfd, 2, 200);
    if (r > 0) {
        if (pfd[1].revents & POLLIN)
            lcm_handle(s->lcm);
        *last_progress = exp_now_s();
        return 0;
    }
    if (!fw_alive(s))
        return -1;
    if (exp_now_s() - *last_progress > s->watchdog_s) {
        char what[160];
        snprintf(what, sizeof what, "no progress for %.0f s (wall clock) waiting for %s",
                 s->watchdog_s, waiting_for);
        report(s, what);
        return -1;
    }
    return 0;
}

/* Take LCM messages that are already there (no wait). */
static void drain_lcm(can_t *s)
{
    struct pollfd p = {lcm_get_fileno(s->lcm), POLLIN, 0};
    while (poll(&p, 1, 0) > 0 && (p.revents & POLLIN))
        if (lcm_handle(s->lcm) != 0)
            break;
}

/* The firmware's answer to op (its frames before it queued for the drivers). 0 or -1. */
static int wait_ack(can_t *s, uint8_t op)
{
    double last = exp_now_s();
    for (;;) {
        hal_can_frame_t f;
        if (fw_ls_port_pump(&s->port, &f) == 1) {
            fw_ls_ack_t a;
            if (fw_ls_ack_decode(&a, &f) != 0) {
                s->bad_acks++;
                continue;
            }
            s->ack = a;
            if (a.op != op) {
                report(s, "devreach-fw answered another request");
                return -1;
            }
            if (a.flags & FW_LS_F_ERROR) {
                report(s, "devreach-fw could not carry out a request");
                return -1;
            }
            return 0;
        }
        char what[64];
        snprintf(what, sizeof what, "devreach-fw's answer to op %u", op);
        if (wait_io(s, &last, what) != 0)
            return -1;
    }
}

static int send_ctl(can_t *s, uint8_t op, uint8_t arg)
{
    fw_ls_ctl_t c = {op, arg, (uint16_t)s->fix_pub, s->now_us};
    hal_can_frame_t f;
    fw_ls_ctl_encode(&f, &c);
    /* after the frames the world sent in this turn, in one batch */
    int rc = hal_can_send(&s->port.can, &f);
    if (rc == HAL_OK)
        rc = fw_ls_port_flush(&s->port);
    if (rc != HAL_OK) {
        report(s, "cannot send a control frame");
        return -1;
    }
    return 0;
}

static int request(can_t *s, uint8_t op, uint8_t arg)
{
    if (send_ctl(s, op, arg) != 0 || wait_ack(s, op) != 0) {
        s->failed = 1;
        return -1;
    }
    return 0;
}

static void on_gaze_msg(const lcm_recv_buf_t *rbuf, const char *ch, void *user)
{
    (void)ch;
    can_t *s = user;
    devreach_gaze_request_t m;
    memset(&m, 0, sizeof m);
    int size = rbuf->data_size > 0x7FFFFFFF ? -1 : (int)rbuf->data_size;
    int n = size < 0 ? -1 : devreach_gaze_request_t_decode(rbuf->data, 0, size, &m);
    if (n != size || (m.look_at != HAL_GAZE_TARGET && m.look_at != HAL_GAZE_HAND)) {
        if (n >= 0)
            devreach_gaze_request_t_decode_cleanup(&m);
        s->gaze_bad++;
        return;
    }
    s->gaze_rx++;
    if (s->gq_n < GAZE_Q)
        s->gq[s->gq_n++] = (gaze_t){(uint8_t)m.look_at, (uint16_t)m.seq};
    devreach_gaze_request_t_decode_cleanup(&m);
}

/* ---- the world's callbacks and the step (exp_stack.c's, cut at the process boundary) ---- */

static void on_fixation(void *ctx, const sim_fixation_t *f)
{
    can_t *s = ctx;
    hal_fixation_t h;
    sim_fixation_to_hal(&h, f); /* what the in-process queue gets: doubles -> Q15.16 */
    devreach_fixation_t m;
    hal_lcm_fixation_to_msg(&m, &h); /* exact: Q15.16 -> double, read back the same */
    if (devreach_fixation_t_publish(s->lcm, HAL_LCM_CH_FIXATION, &m) == 0)
        s->fix_pub++;
}

static void on_reach(void *ctx, const sim_reach_t *r)
{
    exp_book_reach(&((can_t *)ctx)->book, r);
}

static void on_gaze(can_t *s, uint8_t look_at)
{
    if (s->book.done)
        return;
    int acted = sim_world_gaze_request(&s->world, look_at, s->now_us);
    exp_book_gaze(&s->book, &s->world, look_at, acted);
}

static void on_trial(can_t *s, int settled, int updated)
{
    exp_book_trial(&s->book, settled, updated);
}

/* The gaze request the firmware made in this step (its seq in the answer), from LCM. 0 or -1. */
static int take_gaze(can_t *s)
{
    double last = exp_now_s();
    for (;;) {
        for (unsigned i = 0; i < s->gq_n; i++) {
            if (s->gq[i].seq != s->ack.gaze_seq)
                continue;
            uint8_t look = s->gq[i].look_at;
            s->gq_n = 0; /* at most one request a tick: older ones were taken or repeats */
            s->gaze_taken = s->ack.gaze_seq;
            on_gaze(s, look);
            return 0;
        }
        if (wait_io(s, &last, "the firmware's gaze request on LCM") != 0)
            return -1;
    }
}

static void set_world_scenario(can_t *s, int kind, int count)
{
    sim_scenario_t sc = {kind, count > 0 ? count : 1};
    sim_world_set_scenario(&s->world, &sc);
}

/* One lockstep step. 0 or -1 (reported). */
static int step_loop(can_t *s)
{
    s->step_seq++;
    if (send_ctl(s, FW_LS_STEP, s->step_seq) != 0 || wait_ack(s, FW_LS_STEP) != 0)
        return -1;
    if (s->ack.arg != s->step_seq) {
        report(s, "devreach-fw answered another step");
        return -1;
    }
    s->phase = s->ack.phase;
    s->snap_stale = 1;
    drain_lcm(s);
    if (s->ack.gaze_seq != s->gaze_taken && take_gaze(s) != 0)
        return -1;
    if (s->ack.flags & FW_LS_F_TRIAL)
        on_trial(s, !!(s->ack.flags & FW_LS_F_SETTLED), !!(s->ack.flags & FW_LS_F_UPDATED));
    sim_world_step(&s->world, s->now_us);
    s->now_us += sim_world_dt_us(&s->world);
    s->steps++;
    return 0;
}

/* Bring the snapshot up to date. 0 or -1. */
static int snapshot(can_t *s)
{
    if (!s->snap_stale)
        return 0;
    if (request(s, FW_LS_SNAPSHOT, 0) != 0)
        return -1;
    char path[EXP_PATH_MAX + 16];
    snprintf(path, sizeof path, "%s/core.bin", s->dir);
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(&s->mirror, 1, sizeof s->mirror, f) : 0;
    if (f)
        fclose(f);
    if (n != sizeof s->mirror) {
        fprintf(stderr, "devreach-experiment: --can: %s: short or missing snapshot\n", path);
        s->failed = 1;
        return -1;
    }
    s->synced_map = s->mirror.map;
    s->snap_stale = 0;
    return 0;
}

/* A map the driver put into the snapshot (the oracle's, or the learned one back) goes to the
 * firmware. 0 or -1. */
static int push_map(can_t *s)
{
    if (s->snap_stale || memcmp(&s->mirror.map, &s->synced_map, sizeof s->synced_map) == 0)
        return 0;
    char path[EXP_PATH_MAX + 16];
    snprintf(path, sizeof path, "%s/map.bin", s->dir);
    FILE *f = fopen(path, "wb");
    size_t n = f ? fwrite(&s->mirror.map, 1, sizeof s->mirror.map, f) : 0;
    if (!f || fclose(f) != 0 || n != sizeof s->mirror.map) {
        fprintf(stderr, "devreach-experiment: --can: cannot write %s\n", path);
        return -1;
    }
    if (request(s, FW_LS_LOAD_MAP, 0) != 0)
        return -1;
    s->synced_map = s->mirror.map;
    return 0;
}

static int c_start(void *ctx, exp_sc_t sc, int n)
{
    can_t *s = ctx;
    if (s->failed || push_map(s) != 0)
        return -1;
    exp_book_start(&s->book, sc, n);
    dr_mode_t mode = sc == EXP_SC_TRAIN  ? DR_MODE_TRAIN
                     : sc == EXP_SC_EVAL ? DR_MODE_EVALUATE
                                         : DR_MODE_TRACK;
    if (request(s, FW_LS_MODE, (uint8_t)mode) != 0)
        return -1;
    set_world_scenario(s, sc == EXP_SC_TRAIN  ? SIM_SCEN_TRAIN
                          : sc == EXP_SC_EVAL ? SIM_SCEN_EVALUATE
                                              : SIM_SCEN_TRACK,
                       n);
    return 0;
}

static int c_step(void *ctx)
{
    can_t *s = ctx;
    if (s->failed)
        return -1;
    if (s->book.done)
        return 0;
    if (step_loop(s) != 0) {
        s->failed = 1;
        return -1;
    }
    int more = exp_book_train_more(&s->book, &s->world, s->phase);
    if (more > 0)
        set_world_scenario(s, SIM_SCEN_TRAIN, more);
    if (s->book.sc == EXP_SC_TRACK && sim_world_done(&s->world)) {
        s->book.done = 1;
        if (request(s, FW_LS_MODE, (uint8_t)DR_MODE_TRAIN) != 0)
            return -1;
    }
    if (s->phase == DR_PHASE_SAFE) {
        fprintf(stderr,
                "\ndevreach-experiment: the firmware went to its safe state (faults 0x%04x)\n",
                (unsigned)s->ack.faults);
        return -1;
    }
    return s->book.done ? 0 : 1;
}

static int c_poll(void *ctx, exp_rec_t *rec)
{
    return exp_book_poll(&((can_t *)ctx)->book, rec);
}

static dr_core_t *c_core(void *ctx)
{
    can_t *s = ctx;
    if (!s->failed)
        (void)snapshot(s);
    return &s->mirror;
}

static const dr_core_cfg_t *c_cfg(void *ctx)
{
    return &((can_t *)ctx)->cfg;
}

static void c_sample(void *ctx, exp_sample_t *o)
{
    can_t *s = ctx;
    sim_truth_t t;
    sim_world_truth(&s->world, &t);
    memset(o, 0, sizeof *o);
    o->t_s = (double)t.t_us * 1e-6;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        o->q_rad[j] = t.q_rad[j];
        o->qv_rad[j] = NAN; /* the firmware's ramp is in the other process */
        o->tau_nm[j] = s->world.tau_nm[j];
    }
    o->hand_mm[0] = t.hand_mm[0];
    o->hand_mm[1] = t.hand_mm[1];
    o->target_mm[0] = t.target_mm[0];
    o->target_mm[1] = t.target_mm[1];
    o->phase = s->phase;
}

static int c_change_body(void *ctx, const exp_change_t *c)
{
    return exp_change_world(&((can_t *)ctx)->world, c);
}

static double c_time(void *ctx)
{
    return (double)((can_t *)ctx)->now_us * 1e-6;
}

static void stop_fw(can_t *s)
{
    if (s->fw_pid <= 0)
        return;
    if (!s->failed)
        (void)request(s, FW_LS_QUIT, 0);
    /* it exits by itself after QUIT; a firmware that does not is told to */
    for (int i = 0; i < 500; i++) {
        int st;
        if (waitpid(s->fw_pid, &st, WNOHANG) != 0) {
            s->fw_pid = -1;
            return;
        }
        if (i == 250)
            kill(s->fw_pid, SIGTERM);
        struct timespec ts = {0, 20000000L};
        nanosleep(&ts, NULL);
    }
    kill(s->fw_pid, SIGKILL);
    waitpid(s->fw_pid, NULL, 0);
    s->fw_pid = -1;
}

static void c_destroy(void *ctx)
{
    can_t *s = ctx;
    stop_fw(s);
    if (s->world_ok)
        sim_world_free(&s->world);
    if (s->lcm) {
        if (s->sub)
            lcm_unsubscribe(s->lcm, s->sub);
        lcm_destroy(s->lcm);
    }
    if (s->sock_ok)
        hal_socketcan_close(&s->sock);
    free(s);
}

/* Start devreach-fw with this run's configuration and wait for its HELLO. 0 or -1. */
static int start_fw(can_t *s, const exp_learner_t *l, uint32_t seed)
{
    const exp_opts_t *o = s->o;
    char fw[EXP_PATH_MAX + 32], lfile[EXP_PATH_MAX + 16], seed_s[16];
    snprintf(fw, sizeof fw, "%s/tools/fw/devreach-fw", o->bin_dir);
    snprintf(lfile, sizeof lfile, "%s/learner.cfg", s->dir);
    snprintf(seed_s, sizeof seed_s, "%u", seed);
    FILE *f = fopen(lfile, "w");
    if (!f || exp_learner_write(f, l) != 0 || fclose(f) != 0) {
        fprintf(stderr, "devreach-experiment: --can: cannot write %s\n", lfile);
        return -1;
    }
    char *argv[20];
    int n = 0;
    argv[n++] = fw;
    argv[n++] = "--can";
    argv[n++] = (char *)o->can_iface;
    argv[n++] = "--lcm";
    argv[n++] = (char *)o->lcm_url;
    argv[n++] = "--exp-lockstep";
    argv[n++] = s->dir;
    argv[n++] = "--map-config";
    argv[n++] = lfile;
    argv[n++] = "--seed";
    argv[n++] = seed_s;
    argv[n++] = "--plant";
    argv[n++] = o->plant[0] ? (char *)o->plant : "default";
    argv[n++] = "--quiet";
    argv[n] = NULL;
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        FILE *nul = freopen("/dev/null", "w", stdout);
        (void)nul;
        execv(argv[0], argv);
        fprintf(stderr, "devreach-experiment: cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    s->fw_pid = pid;
    if (wait_ack(s, FW_LS_HELLO) != 0)
        return -1;
    s->gaze_taken = s->ack.gaze_seq;
    return 0;
}

int exp_can_create(exp_backend_t *be, const exp_opts_t *o, const sim_plant_t *p,
                   const exp_learner_t *l, uint32_t seed, int head_model)
{
    can_t *s = calloc(1, sizeof *s);
    if (!s)
        return -1;
    s->o = o;
    s->plant = *p;
    s->fw_pid = -1;
    s->snap_stale = 1;
    s->watchdog_s = o->can_watchdog_s > 0 ? o->can_watchdog_s : 120.0;
    pin_cpu();
    memset(be, 0, sizeof *be);
    be->name = "can";
    be->ctx = s;
    be->destroy = c_destroy;
    int rc = exp_can_core_cfg(&s->cfg, p, l, seed);
    if (rc != 0) {
        fprintf(stderr, "devreach-experiment: the firmware rejects this learner (code %d)\n", rc);
        goto fail;
    }
    char sub[EXP_PATH_MAX], name[64];
    snprintf(name, sizeof name, "seed%u_%s", seed, l->name);
    if (exp_path(sub, o->out, "can") != 0 || exp_mkdirs(sub) != 0 ||
        exp_path(s->dir, sub, name) != 0 || exp_mkdirs(s->dir) != 0) {
        fprintf(stderr, "devreach-experiment: --can: cannot create %s/can/%s\n", o->out, name);
        goto fail;
    }
    rc = hal_socketcan_open(&s->sock, o->can_iface);
    if (rc != HAL_OK) {
        fprintf(stderr, "devreach-experiment: --can %s: %s\n", o->can_iface,
                hal_socketcan_strerror(rc));
        goto fail;
    }
    s->sock_ok = 1;
    fw_ls_port_init_fd(&s->port, &s->sock.can, s->sock.fd, FW_LS_ID_ACK);
    s->lcm = lcm_create(o->lcm_url);
    if (!s->lcm) {
        fprintf(stderr, "devreach-experiment: --can: cannot open LCM '%s'\n", o->lcm_url);
        goto fail;
    }
    s->sub = lcm_subscribe(s->lcm, HAL_LCM_CH_GAZE, on_gaze_msg, s);
    sim_world_cfg_default(&s->wcfg);
    s->wcfg.plant = *p;
    s->wcfg.scenario.kind = SIM_SCEN_EVALUATE;
    s->wcfg.scenario.count = 1;
    s->wcfg.seed = seed;
    s->wcfg.can = &s->port.can;
    s->wcfg.on_fixation = on_fixation;
    s->wcfg.fix_ctx = s;
    s->wcfg.on_reach = on_reach;
    s->wcfg.reach_ctx = s;
    s->wcfg.head_model = head_model;
    /* the firmware first: the world's drivers publish their first estimates at init, which the
     * in-process firmware finds in its queue at its first poll */
    if (start_fw(s, l, seed) != 0)
        goto fail;
    char err[256];
    if (sim_world_init(&s->world, &s->wcfg, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-experiment: simulator: %s\n", err);
        goto fail;
    }
    s->world_ok = 1;
    s->book.done = 1;
    be->start = c_start;
    be->step = c_step;
    be->poll = c_poll;
    be->core = c_core;
    be->cfg = c_cfg;
    be->sample = c_sample;
    be->change_body = c_change_body;
    be->sim_time = c_time;
    return 0;
fail:
    s->failed = 1;
    c_destroy(s);
    memset(be, 0, sizeof *be);
    return -1;
}

int exp_run_can(const exp_opts_t *o, exp_run_t *r)
{
    if (check_iface(o->can_iface) != 0)
        return -1;
    char fw[EXP_PATH_MAX + 32];
    snprintf(fw, sizeof fw, "%s/tools/fw/devreach-fw", o->bin_dir);
    if (access(fw, X_OK) != 0) {
        fprintf(stderr, "devreach-experiment: --can: needs %s (build it)\n", fw);
        return -1;
    }
    int rc = exp_run_inproc(o, r);
    r->mode_can = 1;
    return rc;
}
