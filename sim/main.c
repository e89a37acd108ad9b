/* main.c: devreach-sim, the simulator process: the virtual drivers on a SocketCAN interface,
 * the head on LCM (fixations out on DEVREACH_FIXATION, gaze requests in on DEVREACH_GAZE,
 * ground truth out on DEVREACH_SIM_TRUTH and to CSV files). See usage() and sim/README.md. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <limits.h>
#include <lcm/lcm.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_sim_truth_t.h"
#include "hal/linux/can_socketcan.h"
#include "sim/lcm_conv.h"
#include "sim/opt.h"
#include "sim/world.h"
#include "tools/fw/fw_lockstep.h"
#include "tools/fw/fw_ls_sync.h"

static volatile sig_atomic_t g_stop;

static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static void usage(FILE *f)
{
    fputs("usage: devreach-sim --can IFACE [options]\n"
          "The simulated robot of Metta, Sandini & Konczak (1999), section 3: an ODE arm whose\n"
          "two virtual ODrive drivers speak CANSimple on IFACE, and a pan/tilt head with a\n"
          "log-polar camera that publishes fixations on LCM. The firmware never sees its ground\n"
          "truth; that goes to DEVREACH_SIM_TRUTH and the CSV files only.\n"
          "\n"
          "  --can IFACE       SocketCAN interface of the drivers (e.g. vcan0); required\n"
          "  --lcm URL         LCM provider (default: $LCM_DEFAULT_URL or LCM's default)\n"
          "  --plant FILE      plant file (default: built-in, = sim/plants/default.ini)\n"
          "  --scenario S      train[:N] (default train:134), evaluate[:R] (3 targets x R,\n"
          "                    default 10) or track (8 cm/s from (350,100) to (200,330) mm)\n"
          "  --seed N          seed of the simulator's PRNG (default 1)\n"
          "  --realtime        pace physics by the wall clock; default is lockstep: a step runs\n"
          "                    once every armed axis got its torque command for it\n"
          "  --lockstep-strict the strict lockstep with devreach-fw --lockstep-strict: each\n"
          "                    step is a STEP frame (CAN id 0x7F0: its simulated time and the\n"
          "                    fixations published so far) that the firmware answers (0x7F1)\n"
          "                    after its tick; its gaze requests are acted on at the step its\n"
          "                    answer announces them. Waits for the firmware's HELLO first; at\n"
          "                    the end it sends QUIT. No wall clock decides anything\n"
          "                    (tools/fw/fw_ls_sync.h). A STEP every K physics steps, K the\n"
          "                    encoder period over dt (the steps a set of estimates comes on;\n"
          "                    the torques hold in between, as on a real bus)\n"
          "  --step-every K    --lockstep-strict: a STEP every K physics steps instead, 1..1000\n"
          "  --pace            --lockstep-strict: never ahead of the wall clock (a STEP a\n"
          "                    period after the last at the earliest; no catch-up): a bus delay\n"
          "                    of D s is D + 2 periods of simulated time at most (netem)\n"
          "  --progress-watchdog S  --lockstep-strict: no progress at all (no frame, no LCM\n"
          "                    message) for S wall-clock seconds: say what was seen last and\n"
          "                    exit 1 (default 120)\n"
          "  --truth FILE      ground-truth samples CSV (sim.truth_rate_hz rows/s)\n"
          "  --reaches FILE    one CSV row per reach (at each HAND gaze request)\n"
          "  --truth-hz HZ     DEVREACH_SIM_TRUTH rate (default 50, 0: off)\n"
          "  --duration S      stop after S simulated seconds (default: when the scenario ends)\n"
          "  --head servo|odrive  the head's motors: servo (default) the built-in antagonist\n"
          "                    servo and its log-polar camera, which publishes fixations;\n"
          "                    odrive two virtual ODrive axes in position control on IFACE\n"
          "                    (nodes 2 pan, 3 tilt; sim/head_drv.h) driven by devreach-head\n"
          "                    --can IFACE, which then fixates: no camera, no fixations here\n"
          "  --head-drive [pan.|tilt.]KEY=VALUE  a head axis setting (repeatable; no prefix:\n"
          "                    both): node, gear, dir, zero_rad, pos_gain, vel_gain,\n"
          "                    vel_integrator_gain, vel_limit, input_filter_bandwidth,\n"
          "                    torque_limit_nm, inertia_kgm2, watchdog_ms, ... (docs/head.md)\n"
          "  --inject SPEC     fault injection (repeatable, up to 16): KIND@SECONDS[:NODE] at\n"
          "                    SECONDS of simulated time on driver NODE (default: every one):\n"
          "                    estop, reboot, error:BITS, state:N, jump:TURNS, freeze:S,\n"
          "                    wrong-node[:ID], burst:S (sim/README.md); each is logged when\n"
          "                    it fires, with the wall clock (CLOCK_REALTIME, us)\n"
          "  --print-plant     print the default plant file (every key documented) and exit\n"
          "  --help            this text\n"
          "\n"
          "Exit status: 0 scenario done (or --duration reached), 1 runtime error (or the\n"
          "progress watchdog ran out), 2 bad usage.\n",
          f);
}

typedef struct {
    sim_world_t *w;
    lcm_t *lcm;
    int32_t last_gaze_seq;
    int have_seq;
    unsigned long gaze_rx, gaze_bad;   /* accepted; refused (bad look_at or undecodable) */
    unsigned long gaze_undecodable;    /* of gaze_bad: not a devreach_gaze_request_t */
    unsigned long bad_unreported;      /* refused since the last log line */
    double last_bad_log_s;             /* wall clock of that line */
    int strict;                        /* --lockstep-strict: gaze requests wait in the fence */
} app_t;

/* --lockstep-strict: this side of the lockstep (tools/fw/fw_ls_sync.h). */
typedef struct {
    fw_ls_port_t port;     /* in front of the SocketCAN port: holds the answers back */
    int can_fd;
    fw_ls_gaze_t gaze;     /* gaze requests received, acted on when an answer announces them */
    fw_ls_watchdog_t wd;   /* wall clock: no progress at all */
    uint8_t seq;           /* STEP counter mod 256 */
    uint64_t steps;        /* STEPs answered */
    uint32_t fix_pub;      /* fixations published */
    fw_ls_ack_t ack;       /* the last answer */
    uint32_t bad_acks, hellos_skipped;
    dr_us_t now_us;        /* the last STEP's time */
    int pending;           /* a STEP sent, its answer not taken yet */
} strict_t;

static strict_t g_ls;

static double wall_s(void);

/* A refused gaze request: counted; one log line a second at most, with the count since the
 * last one (a flooder cannot flood the log). */
static void gaze_refused(app_t *a, const char *why)
{
    a->gaze_bad++;
    a->bad_unreported++;
    double now = wall_s();
    if (a->last_bad_log_s == 0 || now - a->last_bad_log_s >= 1.0) {
        fprintf(stderr, "devreach-sim: %lu gaze request(s) refused on DEVREACH_GAZE (last: %s; "
                        "%lu refused in all)\n",
                a->bad_unreported, why, a->gaze_bad);
        a->bad_unreported = 0;
        a->last_bad_log_s = now;
    }
}

static void on_fix(void *ctx, const sim_fixation_t *f)
{
    app_t *a = ctx;
    devreach_fixation_t m;
    sim_lcm_fixation(&m, f, (int64_t)f->t_us);
    if (a->lcm && devreach_fixation_t_publish(a->lcm, "DEVREACH_FIXATION", &m) == 0)
        g_ls.fix_pub++; /* the count the next STEP announces (--lockstep-strict) */
}

static void on_gaze(const lcm_recv_buf_t *rbuf, const char *ch, const devreach_gaze_request_t *m,
                    void *ctx)
{
    (void)rbuf;
    (void)ch;
    app_t *a = ctx;
    if (m->look_at != DEVREACH_GAZE_REQUEST_T_TARGET && m->look_at != DEVREACH_GAZE_REQUEST_T_HAND) {
        gaze_refused(a, "look_at neither TARGET nor HAND");
        return;
    }
    if (a->have_seq && m->seq == a->last_gaze_seq)
        return; /* a repeat of the same request */
    a->have_seq = 1;
    a->last_gaze_seq = m->seq;
    a->gaze_rx++;
    if (a->strict)
        fw_ls_gaze_push(&g_ls.gaze, (uint8_t)m->look_at, (uint16_t)m->seq);
    else
        sim_world_gaze_request(a->w, m->look_at, sim_world_now_us(a->w));
}

/* DEVREACH_GAZE subscribed raw and decoded here: LCM's generated handler prints "error -1
 * decoding ..." for each malformed message; here each is counted (gaze_refused). */
static void on_gaze_raw(const lcm_recv_buf_t *rbuf, const char *ch, void *ctx)
{
    app_t *a = ctx;
    devreach_gaze_request_t m;
    memset(&m, 0, sizeof m);
    int size = rbuf->data_size > (uint32_t)INT_MAX ? -1 : (int)rbuf->data_size;
    int n = size < 0 ? -1 : devreach_gaze_request_t_decode(rbuf->data, 0, size, &m);
    if (n != size) {
        if (n >= 0)
            devreach_gaze_request_t_decode_cleanup(&m);
        a->gaze_undecodable++;
        gaze_refused(a, "not a devreach_gaze_request_t");
        return;
    }
    on_gaze(rbuf, ch, &m, ctx);
    devreach_gaze_request_t_decode_cleanup(&m);
}

/* Log the injections fired since the last call (one line each, with CLOCK_REALTIME in us,
 * the clock candump -L stamps frames with). */
static void report_fired(const sim_drv_bank_t *b, dr_us_t sim_now_us)
{
    static uint8_t told[SIM_INJ_MAX];
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    for (unsigned i = 0; i < b->n_inj; i++) {
        const sim_inj_t *in = &b->inj[i];
        if (!in->fired || told[i])
            continue;
        told[i] = 1;
        fprintf(stderr, "devreach-sim: injected %s (%g, 0x%x) on node %d, due at %.3f s, "
                        "fired by %.3f s simulated (wall %lld us)\n",
                sim_inj_kind_name(in->kind), in->arg, (unsigned)in->arg_u, in->node,
                in->at_us * 1e-6, sim_now_us * 1e-6,
                (long long)ts.tv_sec * 1000000 + ts.tv_nsec / 1000);
    }
}

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void handle_lcm(lcm_t *l, int timeout_us)
{
    if (!l)
        return;
    int fd = lcm_get_fileno(l);
    for (;;) {
        fd_set rs;
        FD_ZERO(&rs);
        FD_SET(fd, &rs);
        struct timeval tv = {0, timeout_us};
        if (select(fd + 1, &rs, NULL, NULL, &tv) <= 0)
            return;
        lcm_handle(l);
        timeout_us = 0;
    }
}

/* --lockstep-strict: what this side saw last, for a stall report. */
static void ls_report(const app_t *a, const char *what)
{
    fprintf(stderr,
            "devreach-sim: --lockstep-strict: %s; last seen here: step %llu (t=%.3f s simulated, "
            "STEP #%u sent), last answer op %u arg %u phase %u flags 0x%02x gaze seq %u faults "
            "0x%04x, %u fixations published, %lu gaze requests received (%u waiting, taken up to "
            "seq %u), %u bad answers, %u repeated HELLOs, fence port: %u control frames, %u "
            "frames queued for the drivers\n",
            what, (unsigned long long)g_ls.steps, (double)g_ls.now_us * 1e-6, g_ls.seq,
            g_ls.ack.op, g_ls.ack.arg, g_ls.ack.phase, g_ls.ack.flags, g_ls.ack.gaze_seq,
            g_ls.ack.faults, g_ls.fix_pub, a->gaze_rx, g_ls.gaze.n, g_ls.gaze.taken,
            g_ls.bad_acks, g_ls.hellos_skipped, g_ls.port.ctl_frames, g_ls.port.count);
}

/* Wait up to 200 ms for a frame or an LCM message (handled). 0; -1 when the progress watchdog
 * ran out (reported) or a signal came. */
static int ls_wait_io(app_t *a, const char *waiting_for)
{
    struct pollfd p[2] = {{g_ls.can_fd, POLLIN, 0}, {lcm_get_fileno(a->lcm), POLLIN, 0}};
    int r = poll(p, 2, 200);
    if (r > 0) {
        if (p[1].revents & POLLIN)
            lcm_handle(a->lcm);
        fw_ls_watchdog_progress(&g_ls.wd, wall_s());
        return 0;
    }
    if (g_stop)
        return -1;
    if (fw_ls_watchdog_expired(&g_ls.wd, wall_s())) {
        char what[160];
        snprintf(what, sizeof what, "no progress for %.0f s (wall clock) waiting for %s",
                 g_ls.wd.limit_s, waiting_for);
        ls_report(a, what);
        return -1;
    }
    return 0;
}

/* The firmware's answer to (op, arg): its frames before it are queued for the drivers. 0 or
 * -1 (reported). */
static int ls_wait_ack(app_t *a, uint8_t op, uint8_t arg)
{
    for (;;) {
        hal_can_frame_t f;
        if (fw_ls_port_pump(&g_ls.port, &f) == 1) {
            fw_ls_ack_t k;
            if (fw_ls_ack_decode(&k, &f) != 0) {
                g_ls.bad_acks++;
                continue;
            }
            int m = fw_ls_ack_match(k.op, k.arg, k.flags, op, arg);
            if (m == FW_LS_ACK_SKIP) {
                g_ls.hellos_skipped++;
                continue;
            }
            g_ls.ack = k;
            if (m != FW_LS_ACK_OK) {
                ls_report(a, "devreach-fw answered another request (or could not carry it out)");
                return -1;
            }
            fw_ls_watchdog_progress(&g_ls.wd, wall_s());
            return 0;
        }
        char what[64];
        snprintf(what, sizeof what, "devreach-fw's answer to op %u", op);
        if (ls_wait_io(a, what) != 0)
            return -1;
    }
}

/* Send a control frame (after the frames the world sent in this turn, in one batch). 0 or -1. */
static int ls_send(app_t *a, uint8_t op, uint8_t arg)
{
    fw_ls_ctl_t c = {op, arg, (uint16_t)g_ls.fix_pub, g_ls.now_us};
    hal_can_frame_t f;
    fw_ls_ctl_encode(&f, &c);
    int rc = hal_can_send(&g_ls.port.can, &f);
    if (rc == HAL_OK)
        rc = fw_ls_port_flush(&g_ls.port);
    if (rc != HAL_OK) {
        ls_report(a, "cannot send a control frame");
        return -1;
    }
    return 0;
}

/* The firmware's half of one step: STEP(now, fixations so far), its answer, the gaze request
 * it announces (from LCM, waited for). The caller then steps the world at now. 0 or -1. */
static int ls_step(app_t *a)
{
    g_ls.now_us = sim_world_now_us(a->w);
    g_ls.seq++;
    if (ls_send(a, FW_LS_STEP, g_ls.seq) != 0)
        return -1;
    g_ls.pending = 1;
    if (ls_wait_ack(a, FW_LS_STEP, g_ls.seq) != 0)
        return -1;
    g_ls.pending = 0;
    g_ls.steps++;
    handle_lcm(a->lcm, 0);
    for (;;) {
        uint8_t look;
        int r = fw_ls_gaze_take(&g_ls.gaze, g_ls.ack.gaze_seq, &look);
        if (r == 0)
            return 0;
        if (r == 1) {
            sim_world_gaze_request(a->w, look, g_ls.now_us);
            return 0;
        }
        if (ls_wait_io(a, "the firmware's gaze request on LCM") != 0)
            return -1;
    }
}

int main(int argc, char **argv)
{
    const char *iface = NULL, *url = NULL, *plant_path = NULL, *truth_path = NULL,
               *reach_path = NULL;
    const char *scen = "train:134";
    unsigned long long seed = 1;
    int realtime = 0, strict = 0, pace = 0;
    double duration = 0, truth_hz = 50, watchdog_s = 120, step_every_d = 0;
    static sim_inj_t inj[SIM_INJ_MAX];
    unsigned n_inj = 0;
    char ierr[256];
    int head_odrive = 0;
    static const char *head_kv[64];
    unsigned n_head_kv = 0;
    sim_opt_t op;
    sim_opt_init(&op, argc, argv, "devreach-sim", stderr);
    while (sim_opt_next(&op)) {
        int bad = 0;
        if (sim_opt_is(&op, "--help") || sim_opt_is(&op, "-h")) {
            usage(stdout);
            return 0;
        } else if (sim_opt_is(&op, "--print-plant")) {
            sim_plant_write_ini(stdout);
            return 0;
        } else if (sim_opt_is(&op, "--realtime")) {
            bad = sim_opt_no_value(&op);
            realtime = 1;
        } else if (sim_opt_is(&op, "--lockstep-strict")) {
            bad = sim_opt_no_value(&op);
            strict = 1;
        } else if (sim_opt_is(&op, "--pace")) {
            bad = sim_opt_no_value(&op);
            pace = 1;
        } else if (sim_opt_is(&op, "--step-every")) {
            bad = sim_opt_double(&op, &step_every_d, 1, 1000);
            if (!bad && step_every_d != floor(step_every_d)) {
                fprintf(stderr, "devreach-sim: --step-every: an integer, 1..1000\n");
                bad = 1;
            }
        } else if (sim_opt_is(&op, "--progress-watchdog")) {
            bad = sim_opt_double(&op, &watchdog_s, 1, 86400);
        } else if (sim_opt_is(&op, "--can")) {
            bad = sim_opt_value(&op, &iface);
        } else if (sim_opt_is(&op, "--lcm")) {
            bad = sim_opt_value(&op, &url);
        } else if (sim_opt_is(&op, "--plant")) {
            bad = sim_opt_value(&op, &plant_path);
        } else if (sim_opt_is(&op, "--scenario")) {
            bad = sim_opt_value(&op, &scen);
        } else if (sim_opt_is(&op, "--truth")) {
            bad = sim_opt_value(&op, &truth_path);
        } else if (sim_opt_is(&op, "--reaches")) {
            bad = sim_opt_value(&op, &reach_path);
        } else if (sim_opt_is(&op, "--seed")) {
            bad = sim_opt_u64(&op, &seed, 0, ULLONG_MAX);
        } else if (sim_opt_is(&op, "--duration")) {
            bad = sim_opt_double(&op, &duration, 0, 1e9);
        } else if (sim_opt_is(&op, "--truth-hz")) {
            bad = sim_opt_double(&op, &truth_hz, 0, 1000);
        } else if (sim_opt_is(&op, "--head")) {
            const char *v = NULL;
            bad = sim_opt_value(&op, &v);
            if (!bad && !strcmp(v, "odrive")) {
                head_odrive = 1;
            } else if (!bad && !strcmp(v, "servo")) {
                head_odrive = 0;
            } else if (!bad) {
                fprintf(stderr, "devreach-sim: --head %s: servo or odrive\n", v);
                bad = 1;
            }
        } else if (sim_opt_is(&op, "--head-drive")) {
            const char *v = NULL;
            bad = sim_opt_value(&op, &v);
            if (!bad && n_head_kv >= sizeof head_kv / sizeof head_kv[0]) {
                fprintf(stderr, "devreach-sim: --head-drive: at most 64\n");
                bad = 1;
            } else if (!bad) {
                head_kv[n_head_kv++] = v;
            }
        } else if (sim_opt_is(&op, "--inject")) {
            const char *v = NULL;
            bad = sim_opt_value(&op, &v);
            if (!bad && n_inj >= SIM_INJ_MAX) {
                fprintf(stderr, "devreach-sim: --inject: at most %d\n", SIM_INJ_MAX);
                bad = 1;
            } else if (!bad && sim_inj_parse(&inj[n_inj], v, ierr, sizeof ierr) != 0) {
                fprintf(stderr, "devreach-sim: --inject %s (try --help)\n", ierr);
                bad = 1;
            } else if (!bad) {
                n_inj++;
            }
        } else {
            bad = sim_opt_unknown(&op);
        }
        if (bad)
            return 2;
    }
    if (!iface) {
        fprintf(stderr, "devreach-sim: no CAN interface: give --can IFACE (e.g. vcan0)\n");
        return 2;
    }
    if (strict && realtime) {
        fprintf(stderr, "devreach-sim: --lockstep-strict and --realtime exclude each other\n");
        return 2;
    }
    if (pace && !strict) {
        fprintf(stderr, "devreach-sim: --pace needs --lockstep-strict\n");
        return 2;
    }
    char err[512];
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    if (plant_path && sim_plant_load(plant_path, &cfg.plant, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-sim: %s\n", err);
        return 2;
    }
    if (sim_scenario_parse(&cfg.scenario, scen, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-sim: --scenario: %s\n", err);
        return 2;
    }
    cfg.seed = seed;
    if (n_head_kv && !head_odrive) {
        fprintf(stderr, "devreach-sim: --head-drive needs --head odrive\n");
        return 2;
    }
    if (head_odrive) { /* the head's axes: defaults, then each --head-drive */
        cfg.head_model = SIM_HEAD_MODEL_ODRIVE;
        cfg.head_drv_set = 1;
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++)
            sim_hdrv_cfg_default(&cfg.head_drv[ax], &cfg.plant, ax);
        for (unsigned i = 0; i < n_head_kv; i++) {
            const char *kv = head_kv[i];
            int only = -1;
            if (!strncmp(kv, "pan.", 4))
                only = 0, kv += 4;
            else if (!strncmp(kv, "tilt.", 5))
                only = 1, kv += 5;
            for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
                if (only >= 0 && ax != only)
                    continue;
                if (sim_hdrv_cfg_set(&cfg.head_drv[ax], kv, err, sizeof err) != 0) {
                    fprintf(stderr, "devreach-sim: --head-drive %s\n", err);
                    return 2;
                }
            }
        }
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
            if (sim_hdrv_cfg_check(&cfg.head_drv[ax], err, sizeof err) != 0) {
                fprintf(stderr, "devreach-sim: --head-drive: %s\n", err);
                return 2;
            }
            for (int j = 0; j < SIM_N_JOINTS; j++)
                if (cfg.head_drv[ax].node == (uint8_t)cfg.plant.node_id[j]) {
                    fprintf(stderr, "devreach-sim: --head-drive: node %u is the arm's\n",
                            (unsigned)cfg.head_drv[ax].node);
                    return 2;
                }
        }
        if (cfg.head_drv[0].node == cfg.head_drv[1].node) {
            fprintf(stderr, "devreach-sim: --head-drive: pan and tilt need two node ids\n");
            return 2;
        }
    }
    static hal_socketcan_t sc, hsc;
    int crc = hal_socketcan_open(&sc, iface);
    if (crc != HAL_OK) {
        fprintf(stderr, "devreach-sim: CAN interface '%s': %s\n", iface,
                hal_socketcan_strerror(crc));
        return 1;
    }
    cfg.can = &sc.can;
    if (head_odrive) { /* a second socket on the same bus: the head's axes */
        crc = hal_socketcan_open(&hsc, iface);
        if (crc != HAL_OK) {
            fprintf(stderr, "devreach-sim: CAN interface '%s' (head): %s\n", iface,
                    hal_socketcan_strerror(crc));
            return 1;
        }
        cfg.head_can = &hsc.can;
        hal_can_filter_t hf[DR_N_HEAD_AXES]; /* only the head's nodes: id node << 5, 0x7E0 */
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
            hf[ax].id = (uint32_t)cfg.head_drv[ax].node << 5;
            hf[ax].mask = 0x7E0u;
        }
        if (hal_can_set_filters(&hsc.can, hf, DR_N_HEAD_AXES) != HAL_OK)
            fprintf(stderr, "devreach-sim: CAN interface '%s' (head): no acceptance filters\n",
                    iface);
    }
    if (strict) {
        fw_ls_port_init_fd(&g_ls.port, &sc.can, sc.fd, FW_LS_ID_ACK);
        g_ls.can_fd = sc.fd;
        cfg.can = &g_ls.port.can;
    }
    FILE *tf = NULL, *rf = NULL;
    if (truth_path && !(tf = fopen(truth_path, "w"))) {
        fprintf(stderr, "devreach-sim: --truth %s: %s\n", truth_path, strerror(errno));
        return 1;
    }
    if (reach_path && !(rf = fopen(reach_path, "w"))) {
        fprintf(stderr, "devreach-sim: --reaches %s: %s\n", reach_path, strerror(errno));
        return 1;
    }
    cfg.truth_csv = tf;
    cfg.reach_csv = rf;
    static app_t app;
    app.lcm = lcm_create(url);
    if (!app.lcm) {
        fprintf(stderr, "devreach-sim: cannot open LCM '%s'\n", url ? url : "(default)");
        return 1;
    }
    cfg.on_fixation = on_fix;
    cfg.fix_ctx = &app;
    app.strict = strict;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    if (strict) {
        /* the firmware first: the world's drivers publish their first estimates at init */
        fprintf(stderr, "devreach-sim: --lockstep-strict: waiting for devreach-fw's HELLO\n");
        fw_ls_watchdog_init(&g_ls.wd, watchdog_s, wall_s());
        if (ls_wait_ack(&app, FW_LS_HELLO, 0) != 0) {
            if (!g_stop)
                ls_report(&app, "no HELLO from devreach-fw --lockstep-strict");
            return 1;
        }
        fw_ls_gaze_init(&g_ls.gaze, g_ls.ack.gaze_seq);
    }
    static sim_world_t w;
    if (sim_world_init(&w, &cfg, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-sim: %s\n", err);
        return 1;
    }
    app.w = &w;
    for (unsigned i = 0; i < n_inj; i++) {
        if (sim_drv_bank_inject(&w.drv, &inj[i]) != 0) {
            fprintf(stderr, "devreach-sim: --inject: node %d is none of the plant's drivers\n",
                    inj[i].node);
            return 2;
        }
    }
    if (!lcm_subscribe(app.lcm, "DEVREACH_GAZE", on_gaze_raw, &app)) {
        fprintf(stderr, "devreach-sim: cannot subscribe to DEVREACH_GAZE\n");
        return 1;
    }
    /* --lockstep-strict: a STEP on the steps a set of estimates comes on */
    uint64_t step_every = step_every_d > 0 ? (uint64_t)step_every_d
                                            : (uint64_t)llround(1.0 / (w.plant.encoder_rate_hz *
                                                                       w.plant.dt_s));
    if (step_every < 1)
        step_every = 1;
    fprintf(stderr, "devreach-sim: %s on %s, scenario %s, seed %llu, %s",
            plant_path ? plant_path : "default plant", iface, scen, seed,
            strict ? "strict lockstep" : (realtime ? "real time" : "lockstep"));
    if (strict)
        fprintf(stderr, ", a STEP every %llu physics steps (%.1f ms)%s",
                (unsigned long long)step_every, (double)step_every * w.plant.dt_s * 1e3,
                pace ? ", paced: never ahead of the wall clock" : "");
    fprintf(stderr, ", head %s\n",
            head_odrive ? "on ODrive axes (nodes from --head-drive, default 2, 3)" : "servo");

    const double dt = w.plant.dt_s;
    const uint64_t truth_every = truth_hz > 0 ? (uint64_t)llround(1.0 / (truth_hz * dt)) : 0;
    double t0 = wall_s(), wait_start = t0;
    /* --pace: when the next STEP may start, and how long STEPs waited for it (wall clock) */
    const double step_period_s = (double)step_every * dt;
    double pace_due = t0, paced_s = 0;
    unsigned long paced_late = 0;
    unsigned long forced = 0;
    unsigned fired_seen = 0;
    int starved = 0, failed = 0;
    while (!g_stop && !sim_world_done(&w) &&
           (duration <= 0 || sim_world_now_us(&w) * 1e-6 < duration)) {
        if (strict) {
            /* the firmware's turn on a STEP step (LCM is drained there); in between the
             * world steps on with the torques it has */
            if (w.steps % step_every == 0) {
                if (pace) {
                    double now = wall_s();
                    if (now < pace_due) {
                        struct timespec ts = {(time_t)(pace_due - now),
                                              (long)(fmod(pace_due - now, 1.0) * 1e9)};
                        nanosleep(&ts, NULL);
                        paced_s += pace_due - now;
                    }
                    double start = wall_s();
                    if (start > pace_due + step_period_s)
                        paced_late++;
                    pace_due = fw_ls_pace_next(pace_due, start, step_period_s);
                }
                hal_can_poll(&sc.can, sim_world_now_us(&w)); /* bus-off restart, simulated */
                if (head_odrive)
                    hal_can_poll(&hsc.can, sim_world_now_us(&w));
                if (ls_step(&app) != 0) {
                    failed = !g_stop;
                    break;
                }
            }
        } else if (realtime) {
            handle_lcm(app.lcm, 0);
            hal_can_poll(&sc.can, (dr_us_t)(uint64_t)(wall_s() * 1e6)); /* bus-off restart */
            if (head_odrive)
                hal_can_poll(&hsc.can, (dr_us_t)(uint64_t)(wall_s() * 1e6));
            double due = t0 + (double)(w.steps + 1) * dt, now = wall_s();
            if (now < due) {
                handle_lcm(app.lcm, (int)((due - now) * 1e6));
                continue;
            }
        } else {
            handle_lcm(app.lcm, 0);
            hal_can_poll(&sc.can, (dr_us_t)(uint64_t)(wall_s() * 1e6)); /* bus-off restart */
            if (head_odrive)
                hal_can_poll(&hsc.can, (dr_us_t)(uint64_t)(wall_s() * 1e6));
            /* lockstep: take the commands now on the bus; step once every armed axis has its
             * command. Disarmed, the world runs at wall-clock pace; a firmware that stops
             * sending is waited for 100 ms, then time goes on at wall-clock pace (its drivers'
             * watchdogs trip) until its commands come back. */
            sim_drv_bank_poll(&w.drv, sim_world_now_us(&w));
            int armed = 0;
            for (int j = 0; j < SIM_N_JOINTS; j++)
                armed |= w.drv.drv[j].axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL;
            double now = wall_s();
            if (armed && !starved) {
                if (!sim_drv_bank_commands_in(&w.drv)) {
                    if (now - wait_start < 0.1) {
                        handle_lcm(app.lcm, 50);
                        continue;
                    }
                    forced++;
                    starved = 1; /* go on at wall-clock pace until commands come back */
                }
            } else if (armed && sim_drv_bank_commands_in(&w.drv)) {
                starved = 0;
            } else if (now < wait_start + dt) {
                handle_lcm(app.lcm, (int)((wait_start + dt - now) * 1e6));
                continue;
            }
            wait_start = wall_s();
        }
        sim_world_step(&w, sim_world_now_us(&w));
        if (w.drv.n_fired != fired_seen) {
            report_fired(&w.drv, sim_world_now_us(&w));
            fired_seen = w.drv.n_fired;
        }
        if (truth_every && w.steps % truth_every == 0) {
            sim_truth_t t;
            sim_world_truth(&w, &t);
            devreach_sim_truth_t m;
            sim_lcm_truth(&m, &t, (int64_t)t.t_us);
            devreach_sim_truth_t_publish(app.lcm, "DEVREACH_SIM_TRUTH", &m);
        }
    }
    if (strict && !failed) {
        /* the firmware ends too (drivers disarmed, its map saved); a stop before the answer
         * is reported by the watchdog */
        volatile sig_atomic_t stop0 = g_stop;
        g_stop = 0;
        g_ls.now_us = sim_world_now_us(&w);
        fw_ls_watchdog_init(&g_ls.wd, watchdog_s < 10 ? watchdog_s : 10, wall_s());
        if ((g_ls.pending && ls_wait_ack(&app, FW_LS_STEP, g_ls.seq) != 0) ||
            ls_send(&app, FW_LS_QUIT, 0) != 0 || ls_wait_ack(&app, FW_LS_QUIT, 0) != 0)
            failed = 1;
        g_stop = stop0;
    }
    if (strict)
        fprintf(stderr, "devreach-sim: --lockstep-strict: %s, %llu steps answered, %u "
                        "fixations published, gaze taken up to seq %u (%u dropped from the "
                        "fence)\n",
                sim_world_done(&w) ? "scenario done" : "scenario not done",
                (unsigned long long)g_ls.steps, g_ls.fix_pub, g_ls.gaze.taken,
                g_ls.gaze.dropped);
    if (pace)
        fprintf(stderr, "devreach-sim: --pace: %.2f s waited for the wall clock, %lu STEPs "
                        "started more than a period late (slower than real time there)\n",
                paced_s, paced_late);
    double mean, sd;
    sim_world_error_stats(&w, &mean, &sd);
    fprintf(stderr,
            "devreach-sim: %.2f s simulated in %.2f s, %d reaches, error %.1f +- %.1f mm, "
            "%lu gaze requests (%lu refused, %lu undecodable), %lu forced steps, watchdog "
            "trips %u/%u, rejected frames %u/%u, unknown %u/%u, torque commands %u/%u\n",
            sim_world_now_us(&w) * 1e-6, wall_s() - t0, sim_world_n_reaches(&w), mean, sd,
            app.gaze_rx, app.gaze_bad, app.gaze_undecodable, forced,
            w.drv.drv[0].stats.watchdog_trips, w.drv.drv[1].stats.watchdog_trips, w.drv.drv[0].stats.rejected,
            w.drv.drv[1].stats.rejected, w.drv.drv[0].stats.unknown, w.drv.drv[1].stats.unknown,
            w.drv.drv[0].stats.torque_cmds, w.drv.drv[1].stats.torque_cmds);
    if (head_odrive)
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
            const sim_hdrv_t *a = &w.hdrv.ax[ax];
            fprintf(stderr,
                    "devreach-sim: head axis %s (node %u): joint %.5f rad, state %u, error 0x%x, "
                    "%u position "
                    "commands, %u rejected, %u unknown, %u modes refused, %u end-stop hits, "
                    "%u watchdog trips, %u overspeed\n",
                    ax == 0 ? "pan" : "tilt", (unsigned)a->cfg.node, w.head.q[ax],
                    (unsigned)a->drv.axis_state,
                    (unsigned)a->drv.axis_error, a->stats.pos_cmds, a->drv.stats.rejected,
                    a->drv.stats.unknown, a->stats.mode_refused, a->stats.stop_hits,
                    a->drv.stats.watchdog_trips, a->stats.overspeed);
        }
    if (tf)
        fclose(tf);
    if (rf)
        fclose(rf);
    sim_world_free(&w);
    lcm_destroy(app.lcm);
    hal_socketcan_close(&sc);
    if (head_odrive)
        hal_socketcan_close(&hsc);
    return failed ? 1 : 0;
}
