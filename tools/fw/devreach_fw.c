/* devreach_fw.c: devreach-fw, the Linux firmware process: the firmware application (dr_app) on
 * hal/linux: SocketCAN to the motor drivers, LCM for fixations and telemetry, two files for
 * the map. A status line every second on stdout; SIGINT or SIGTERM saves the map and disarms
 * the drivers; SIGUSR1 is the operator clear (faults that stay latched, docs/odrive.md). Bad
 * flags: one line on stderr, exit 2; a CAN interface or LCM URL that cannot be opened: one line,
 * exit 1. See usage() for the flags. */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/fixed_host.h"
#include "firmware/app/fw_app.h"
#include "firmware/can/odrive.h"
#include "firmware/persist.h"
#include "hal/inproc/clock_sim.h"
#include "hal/linux/linux.h"
#include "sim/plant.h"
#include "tools/experiment/exp.h"
#include "tools/experiment/exp_can.h"
#include "tools/fw/fw_lockstep.h"
#include "tools/fw/fw_ls_sync.h"

#define PROG "devreach-fw"

static volatile sig_atomic_t g_stop, g_operator_clear;

static void on_signal(int sig)
{
    g_stop = sig;
}

static void on_usr1(int sig)
{
    (void)sig;
    g_operator_clear = 1;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: " PROG " --can IFACE [options]\n"
            "The devreach firmware on Linux: drives two ODrive (CANSimple) motor drivers, nodes 0\n"
            "(shoulder) and 1 (elbow), on a SocketCAN interface; takes fixations from LCM\n"
            "(DEVREACH_FIXATION) and publishes DEVREACH_GAZE, DEVREACH_STATUS, DEVREACH_TRIAL and\n"
            "DEVREACH_MAP_CELL; prints a status line every second. SIGINT/SIGTERM save the map\n"
            "and disarm the drivers.\n"
            "\n"
            "  --can IFACE      SocketCAN interface (vcan0, can0); required\n"
            "  --lcm URL        LCM URL (default: LCM's default, $LCM_DEFAULT_URL or\n"
            "                   udpm://239.255.76.67:7667?ttl=0)\n"
            "  --map FILE       keep the motor-motor map in FILE.0 and FILE.1 (loaded at start,\n"
            "                   saved at exit); default: no persistence\n"
            "  --mode MODE      train (default), evaluate or track\n"
            "  --rate HZ        control rate, 10..10000 (default 1000)\n"
            "  --lockstep       tick when a complete set of encoder estimates has arrived, as\n"
            "                   fast as they come, instead of on the clock; after two periods\n"
            "                   (wall clock) without one, tick anyway: for devreach-sim's default\n"
            "                   mode (a step per torque command) and hand-driven drivers; not\n"
            "                   deterministic under load (use --lockstep-strict)\n"
            "  --lockstep-strict  strict lockstep with devreach-sim --lockstep-strict: time comes\n"
            "                   only from its STEP frames (CAN id 0x7F0, tools/fw/fw_ls_sync.h),\n"
            "                   each answered (0x7F1) after the step; a tick on each complete set\n"
            "                   of estimates, or after two control periods of simulated time\n"
            "                   without one; every timeout, the status line and --duration count\n"
            "                   simulated time; the fixations announced by a STEP are waited for.\n"
            "                   No wall clock decides anything; see --progress-watchdog\n");
    fprintf(out,
            "  --exp-lockstep DIR  the experiment's lockstep (devreach-experiment --can): time\n"
            "                   comes from the simulator's STEP frames on CAN (id 0x7F0), each\n"
            "                   answered (0x7F1) after the tick; snapshots of the core and map\n"
            "                   swaps go through DIR (tools/fw/fw_lockstep.h). No wall clock\n"
            "                   decides anything; see --progress-watchdog\n"
            "  --progress-watchdog S  --exp-lockstep, --lockstep-strict: no control frame at all\n"
            "                   (nor an announced fixation) for S wall-clock\n"
            "                   seconds: say what was seen last and exit 1 (default 120)\n"
            "  --plant FILE     fit the configuration to the simulator's plant FILE (or\n"
            "                   'default') the way devreach-experiment does (exp_can_core_cfg);\n"
            "                   with it the learner is the experiment's (devreach by default)\n"
            "  --map-config ARG the experiment's learner keys (a file or key=value,...; see\n"
            "                   devreach-experiment --help), applied in order; implies --plant\n"
            "                   default when --plant is not given\n"
            "  --paper          start from the paper's learner instead of devreach's\n"
            "  --seed N         seed of the exploration noise (Eq. 15), 0..4294967295\n"
            "  --can-fixations  also accept HEAD_FIXATION frames on CAN (no-LCM heads)\n"
            "  --duration S     exit after S seconds (default: run until a signal)\n"
            "  --watchdog-ms MS feedback watchdog: safe state when a joint's estimates stop for\n"
            "                   MS ms, 1..5000 (default: the core's, 50)\n"
            "  --hb-timeout-ms MS  safe state when a driver's heartbeat stops for MS ms,\n"
            "                   1..5000 (default 500: 5 of an ODrive's 100 ms periods)\n"
            "  --freeze-ms MS   plausibility: safe state when a joint's estimate stays\n"
            "                   bit-identical for MS ms under torque (a frozen encoder), 1..5000;\n"
            "                   100 for an arm (default: off, firmware/safety.h)\n"
            "  --gear G1,G2     motor turns per joint turn of the shoulder and elbow drivers\n"
            "                   (negative: reversed), 0.01..1000 in size (default 1,1)\n"
            "  --q-offset A1,A2 joint angles (rad) at motor position 0 (default 0,0)\n"
            "  --odrive V       ODrive protocol: 0.6 (Pro, S1, Micro; default) or 0.5 (v3.x)\n"
            "  --version-check  ask the drivers' firmware version (0.6 Get_Version) and refuse\n"
            "                   to arm on a mismatch with --odrive\n"
            "  --q-min A1,A2    soft joint limits (rad) of the shoulder and elbow (default: the\n"
            "  --q-max A1,A2    core's, shoulder [-1.6, 0.7], elbow [0.9, 2.9])\n"
            "  --home MODE      homing at start: none (default: --q-offset is the truth, e.g. an\n"
            "                   absolute encoder), capture (the arm is at --home-q when started)\n"
            "                   or set-abs (0.6: Set_Absolute_Position to (home - offset) x gear)\n"
            "  --home-q A1,A2   the joint angles (rad) of the homing posture (default 0,0)\n"
            "  --recover-tries N  recovery of driver faults: at most N tries (Clear_Errors and\n"
            "                   re-arm) a minute, 0..16; 0: off, faults stay latched (default 5)\n"
            "  --recover-backoff-ms MS  wait before the first try, doubled after each failed\n"
            "                   one up to 16x (default 1000)\n"
            "  --recover-stable-s S  a try holds when no fault comes back for S s (default 10)\n"
            "  --fix-max-age-ms MS  refuse (and count) LCM fixations whose utime is more than\n"
            "                   MS ms from this host's CLOCK_MONOTONIC, 1..60000 (default: no\n"
            "                   age limit: the simulator stamps fixations with simulated time)\n"
            "  --no-lcm-clear   ignore operator clears on LCM (DEVREACH_OPERATOR_CLEAR): on a\n"
            "                   network where others can reach the LCM group\n"
            "  --quiet          no status line\n"
            "  --help           this text\n"
            "\n"
            "Faults that stay latched (estop, over-temperature, DC-bus over-voltage, ...) are\n"
            "cleared by an operator: kill -USR1 <pid>, devreach-operator-clear (LCM), or the\n"
            "OPERATOR_CLEAR frame: cansend IFACE 206#4452434CFF000000   (docs/odrive.md)\n"
            "Watch it: candump -L IFACE | tools/candecode (tools/devreach.dbc; 0.5:\n"
            "tools/devreach-odrive05.dbc), lcm-spy (tools/lcm-spy).\n");
}

typedef struct {
    const char *can, *lcm, *map;
    int mode;
    unsigned rate;
    int lockstep, can_fix, quiet;
    int strict;           /* --lockstep-strict */
    double duration;
    unsigned watchdog_ms; /* 0: the core's default */
    unsigned hb_timeout_ms; /* 0: the app's default */
    unsigned freeze_ms;   /* 0: the freeze check off */
    double gear[2], q_offset[2];
    unsigned odrive;      /* DR_ODRV_V05 / DR_ODRV_V06 */
    int version_check;
    int have_qmin, have_qmax;
    double q_min[2], q_max[2], home_q[2];
    int home;             /* dr_home_mode_t */
    unsigned rec_tries, rec_backoff_ms, rec_stable_s;
    unsigned fix_max_age_ms; /* 0: no age limit on LCM fixations */
    int no_lcm_clear;     /* 1: ignore DEVREACH_OPERATOR_CLEAR */
    const char *exp_dir;  /* --exp-lockstep DIR, NULL off */
    double watchdog_s;    /* --progress-watchdog */
    const char *plant;    /* --plant FILE or "default"; NULL: the built-in configuration */
    const char *map_cfg[8];
    int n_map_cfg;
    int paper;
    int have_seed;
    uint32_t seed;
} opts_t;

/* "A,B" -> x[0], x[1]; 0 or -1. */
static int two_numbers(const char *v, double x[2])
{
    char *end;
    x[0] = strtod(v, &end);
    if (end == v || *end != ',')
        return -1;
    const char *v2 = end + 1;
    x[1] = strtod(v2, &end);
    if (end == v2 || *end || !isfinite(x[0]) || !isfinite(x[1]))
        return -1;
    return 0;
}

/* An unsigned integer in [lo, hi], or -1. */
static long bounded(const char *v, long lo, long hi)
{
    char *end;
    errno = 0;
    long r = strtol(v, &end, 10);
    if (errno || *end || end == v || r < lo || r > hi)
        return -1;
    return r;
}

static int bad_flag(const char *fmt, const char *arg)
{
    fprintf(stderr, PROG ": ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (try --help)\n");
    return 2;
}

/* 0 ok, 1 help printed, 2 bad flags. */
static int parse(opts_t *o, int argc, char **argv)
{
    *o = (opts_t){.mode = DR_MODE_TRAIN, .rate = 1000, .gear = {1.0, 1.0},
                  .odrive = DR_ODRV_V06, .home = DR_HOME_NONE, .rec_tries = 5,
                  .rec_backoff_ms = 1000, .rec_stable_s = 10, .watchdog_s = 120.0};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int needs = !strcmp(a, "--can") || !strcmp(a, "--lcm") || !strcmp(a, "--map") ||
                    !strcmp(a, "--mode") || !strcmp(a, "--rate") || !strcmp(a, "--duration") ||
                    !strcmp(a, "--watchdog-ms") || !strcmp(a, "--freeze-ms") ||
                    !strcmp(a, "--hb-timeout-ms") ||
                    !strcmp(a, "--gear") ||
                    !strcmp(a, "--q-offset") || !strcmp(a, "--odrive") ||
                    !strcmp(a, "--q-min") || !strcmp(a, "--q-max") || !strcmp(a, "--home") ||
                    !strcmp(a, "--home-q") || !strcmp(a, "--recover-tries") ||
                    !strcmp(a, "--recover-backoff-ms") || !strcmp(a, "--recover-stable-s") ||
                    !strcmp(a, "--fix-max-age-ms") || !strcmp(a, "--exp-lockstep") ||
                    !strcmp(a, "--progress-watchdog") || !strcmp(a, "--plant") ||
                    !strcmp(a, "--map-config") || !strcmp(a, "--seed");
        if (needs && !v)
            return bad_flag("%s needs a value", a);
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 1;
        } else if (!strcmp(a, "--can")) {
            o->can = v;
        } else if (!strcmp(a, "--lcm")) {
            o->lcm = v;
        } else if (!strcmp(a, "--map")) {
            o->map = v;
        } else if (!strcmp(a, "--mode")) {
            if (!strcmp(v, "train"))
                o->mode = DR_MODE_TRAIN;
            else if (!strcmp(v, "evaluate"))
                o->mode = DR_MODE_EVALUATE;
            else if (!strcmp(v, "track"))
                o->mode = DR_MODE_TRACK;
            else
                return bad_flag("--mode '%s': use train, evaluate or track", v);
        } else if (!strcmp(a, "--rate")) {
            char *end;
            errno = 0;
            unsigned long r = strtoul(v, &end, 10);
            if (errno || *end || end == v || v[0] == '-' || r < 10 || r > 10000)
                return bad_flag("--rate '%s': an integer from 10 to 10000 Hz", v);
            o->rate = (unsigned)r;
        } else if (!strcmp(a, "--duration")) {
            char *end;
            double d = strtod(v, &end);
            if (*end || end == v || !(d > 0.0) || d > 1e7)
                return bad_flag("--duration '%s': seconds, > 0", v);
            o->duration = d;
        } else if (!strcmp(a, "--watchdog-ms")) {
            char *end;
            errno = 0;
            unsigned long w = strtoul(v, &end, 10);
            if (errno || *end || end == v || v[0] == '-' || w < 1 || w > 5000)
                return bad_flag("--watchdog-ms '%s': an integer from 1 to 5000 ms", v);
            o->watchdog_ms = (unsigned)w;
        } else if (!strcmp(a, "--hb-timeout-ms")) {
            long r = bounded(v, 1, 5000);
            if (r < 0)
                return bad_flag("--hb-timeout-ms '%s': an integer from 1 to 5000 ms", v);
            o->hb_timeout_ms = (unsigned)r;
        } else if (!strcmp(a, "--freeze-ms")) {
            long r = bounded(v, 1, 5000);
            if (r < 0)
                return bad_flag("--freeze-ms '%s': an integer from 1 to 5000 ms", v);
            o->freeze_ms = (unsigned)r;
        } else if (!strcmp(a, "--gear") || !strcmp(a, "--q-offset")) {
            int gear = !strcmp(a, "--gear");
            double x[2];
            char *end;
            x[0] = strtod(v, &end);
            if (end == v || *end != ',')
                return bad_flag(gear ? "--gear '%s': two numbers, G1,G2"
                                     : "--q-offset '%s': two angles in rad, A1,A2", v);
            const char *v2 = end + 1;
            x[1] = strtod(v2, &end);
            if (end == v2 || *end)
                return bad_flag(gear ? "--gear '%s': two numbers, G1,G2"
                                     : "--q-offset '%s': two angles in rad, A1,A2", v);
            for (int j = 0; j < 2; j++) {
                double m = fabs(x[j]);
                if (gear ? !(m >= 0.01 && m <= 1000.0) : !(m <= 3.14159265358979))
                    return bad_flag(gear ? "--gear '%s': each between 0.01 and 1000 in size"
                                         : "--q-offset '%s': each within +-pi rad", v);
                if (gear)
                    o->gear[j] = x[j];
                else
                    o->q_offset[j] = x[j];
            }
        } else if (!strcmp(a, "--odrive")) {
            if (!strcmp(v, "0.5"))
                o->odrive = DR_ODRV_V05;
            else if (!strcmp(v, "0.6"))
                o->odrive = DR_ODRV_V06;
            else
                return bad_flag("--odrive '%s': 0.5 (ODrive v3) or 0.6 (Pro, S1, Micro)", v);
        } else if (!strcmp(a, "--version-check")) {
            o->version_check = 1;
        } else if (!strcmp(a, "--q-min") || !strcmp(a, "--q-max") || !strcmp(a, "--home-q")) {
            double x[2];
            if (two_numbers(v, x) != 0 || fabs(x[0]) > 6.3 || fabs(x[1]) > 6.3)
                return bad_flag("%s: two angles in rad, A1,A2, each within +-6.3", a);
            double *dst = !strcmp(a, "--q-min") ? o->q_min
                          : (!strcmp(a, "--q-max") ? o->q_max : o->home_q);
            dst[0] = x[0];
            dst[1] = x[1];
            o->have_qmin |= !strcmp(a, "--q-min");
            o->have_qmax |= !strcmp(a, "--q-max");
        } else if (!strcmp(a, "--home")) {
            if (!strcmp(v, "none"))
                o->home = DR_HOME_NONE;
            else if (!strcmp(v, "capture"))
                o->home = DR_HOME_CAPTURE;
            else if (!strcmp(v, "set-abs"))
                o->home = DR_HOME_SET_ABS;
            else
                return bad_flag("--home '%s': none, capture or set-abs", v);
        } else if (!strcmp(a, "--recover-tries")) {
            long r = bounded(v, 0, DR_APP_REC_WINDOW);
            if (r < 0)
                return bad_flag("--recover-tries '%s': an integer from 0 (off) to 16", v);
            o->rec_tries = (unsigned)r;
        } else if (!strcmp(a, "--recover-backoff-ms")) {
            long r = bounded(v, 10, 600000);
            if (r < 0)
                return bad_flag("--recover-backoff-ms '%s': 10 to 600000 ms", v);
            o->rec_backoff_ms = (unsigned)r;
        } else if (!strcmp(a, "--recover-stable-s")) {
            long r = bounded(v, 1, 3600);
            if (r < 0)
                return bad_flag("--recover-stable-s '%s': 1 to 3600 s", v);
            o->rec_stable_s = (unsigned)r;
        } else if (!strcmp(a, "--fix-max-age-ms")) {
            long r = bounded(v, 1, 60000);
            if (r < 0)
                return bad_flag("--fix-max-age-ms '%s': 1 to 60000 ms", v);
            o->fix_max_age_ms = (unsigned)r;
        } else if (!strcmp(a, "--exp-lockstep")) {
            o->exp_dir = v;
        } else if (!strcmp(a, "--progress-watchdog")) {
            char *end;
            double d = strtod(v, &end);
            if (*end || end == v || !(d >= 1.0) || d > 86400.0)
                return bad_flag("--progress-watchdog '%s': seconds, 1 to 86400", v);
            o->watchdog_s = d;
        } else if (!strcmp(a, "--plant")) {
            o->plant = v;
        } else if (!strcmp(a, "--map-config")) {
            if (o->n_map_cfg >= 8)
                return bad_flag("%s: at most 8 of them", a);
            o->map_cfg[o->n_map_cfg++] = v;
        } else if (!strcmp(a, "--paper")) {
            o->paper = 1;
        } else if (!strcmp(a, "--seed")) {
            char *end;
            errno = 0;
            unsigned long long r = strtoull(v, &end, 10);
            if (errno || *end || end == v || v[0] == '-' || r > 0xFFFFFFFFull)
                return bad_flag("--seed '%s': an integer from 0 to 4294967295", v);
            o->seed = (uint32_t)r;
            o->have_seed = 1;
        } else if (!strcmp(a, "--lockstep")) {
            o->lockstep = 1;
        } else if (!strcmp(a, "--lockstep-strict")) {
            o->strict = 1;
        } else if (!strcmp(a, "--can-fixations")) {
            o->can_fix = 1;
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--no-lcm-clear")) {
            o->no_lcm_clear = 1;
        } else {
            return bad_flag("unknown flag '%s'", a);
        }
        if (needs)
            i++;
    }
    if (!o->can)
        return bad_flag("%s", "--can IFACE is required");
    if (o->strict && (o->lockstep || o->exp_dir))
        return bad_flag("%s", "--lockstep-strict: not with --lockstep or --exp-lockstep");
    if (o->strict && o->fix_max_age_ms)
        return bad_flag("%s", "--fix-max-age-ms: not with --lockstep-strict (its clock is the "
                              "simulator's)");
    if (o->home == DR_HOME_SET_ABS && o->odrive == DR_ODRV_V05)
        return bad_flag("%s", "--home set-abs needs --odrive 0.6 (0.5 has no "
                              "Set_Absolute_Position): use --home capture");
    return 0;
}

static const char *mode_name(unsigned m)
{
    static const char *const n[] = {"train", "evaluate", "track", "idle"};
    return m < 4u ? n[m] : "?";
}

static const char *phase_name(unsigned p)
{
    static const char *const n[] = {"rest", "reach", "look-hand", "return", "safe"};
    return p < 5u ? n[p] : "?";
}

static const char *can_state_name(hal_can_state_t s)
{
    static const char *const n[] = {"active", "warning", "passive", "bus-off", "down"};
    return (unsigned)s < 5u ? n[s] : "?";
}

static void status_line(const dr_app_t *app, double t_s, uint32_t ticks_per_s)
{
    hal_arm_status_t s;
    dr_app_status(&s, app);
    printf("t=%.1fs mode=%s phase=%s faults=0x%04x trials=%u q=(%.3f,%.3f) tau=(%.2f,%.2f) "
           "drv=(%u,%u) can=%s rx=%u tx=%u txfail=%u rxerr=%u rej=%u unk=%u ign=%u fix=%u/%u "
           "rec=%u/%u%s ticks/s=%u\n",
           t_s, mode_name(s.mode), phase_name(s.phase), (unsigned)s.faults, (unsigned)s.trials,
           dr_q16_to_double(s.q[0]), dr_q16_to_double(s.q[1]), dr_q16_to_double(s.torque[0]),
           dr_q16_to_double(s.torque[1]),
           (unsigned)app->axis[0].state, (unsigned)app->axis[1].state,
           can_state_name(app->can_state), (unsigned)s.can_rx, (unsigned)s.can_tx,
           (unsigned)app->cnt.can_tx_fail, (unsigned)app->cnt.can_rx_errors,
           (unsigned)s.can_rejected, (unsigned)s.can_unknown, (unsigned)app->cnt.can_ignored,
           (unsigned)s.fix_accepted,
           (unsigned)s.fix_rejected, (unsigned)s.drv_rec_attempts, (unsigned)s.drv_recovered,
           s.drv_latched ? " LATCHED(operator clear: SIGUSR1)" : "", (unsigned)ticks_per_s);
    fflush(stdout);
}

static hal_socketcan_t g_can;
static hal_lcm_t g_lcm;
static hal_storage_file_t g_sto;
static hal_log_stderr_t g_log;
static dr_core_cfg_t g_ccfg;
static dr_app_cfg_t g_acfg;
static dr_app_t g_app;

static fw_ls_port_t g_port;
static hal_clock_sim_t g_clk;
static dr_us_t g_t0;

/* --exp-lockstep: the telemetry to LCM, and what the tick reported kept for the answer. */
typedef struct {
    hal_tlm_t *lower;
    uint8_t flags; /* FW_LS_F_TRIAL | _SETTLED | _UPDATED of this step */
    hal_tlm_t tlm;
} tee_t;

static tee_t g_tee;

static int tee_gaze(void *ctx, uint8_t look_at, uint32_t seq)
{
    tee_t *t = ctx;
    return hal_tlm_gaze_request(t->lower, look_at, seq);
}

static int tee_status(void *ctx, const hal_arm_status_t *s)
{
    tee_t *t = ctx;
    return hal_tlm_arm_status(t->lower, s);
}

static int tee_trial(void *ctx, const hal_trial_t *tr)
{
    tee_t *t = ctx;
    t->flags |= FW_LS_F_TRIAL;
    if (tr->settled)
        t->flags |= FW_LS_F_SETTLED;
    if (tr->updated)
        t->flags |= FW_LS_F_UPDATED;
    return hal_tlm_trial(t->lower, tr);
}

static int tee_cell(void *ctx, const hal_map_cell_t *c)
{
    tee_t *t = ctx;
    return hal_tlm_map_cell(t->lower, c);
}

static const hal_tlm_ops_t g_tee_ops = {tee_gaze, tee_status, tee_trial, tee_cell};

static double wall_s(void)
{
    return (double)hal_clock_posix_now_us64() * 1e-6;
}

/* What this side saw last, for a stall report (flag: the mode, --exp-lockstep or
 * --lockstep-strict). */
static void ls_report(const char *flag, const char *what, const fw_ls_ctl_t *c, uint64_t steps,
                      uint32_t bad)
{
    fprintf(stderr,
            PROG ": %s: %s; last seen here: control op %u arg %u (t=%.3f s "
            "simulated, %u fixations announced), %llu steps, %u fixations received (%u "
            "rejected), %u gaze requests made, phase %u, faults 0x%04x, %u bad control "
            "frames, %u frames queued for the firmware\n",
            flag, what, c->op, c->arg, (double)c->now_us * 1e-6, c->fix_count,
            (unsigned long long)steps, (unsigned)g_lcm.received,
            (unsigned)hal_lcm_rejected_total(&g_lcm), (unsigned)g_app.gaze_seq,
            (unsigned)g_app.core.learn.phase, (unsigned)g_app.core.faults, (unsigned)bad,
            g_port.count);
}

static int ls_file(char *path, size_t n, const char *dir, const char *name)
{
    return dir && snprintf(path, n, "%s/%s", dir, name) < (int)n ? 0 : -1;
}

static int ls_send_hello(void)
{
    fw_ls_ack_t a = {FW_LS_HELLO, (uint8_t)g_app.core.learn.phase, 0, 0,
                     (uint16_t)g_app.gaze_seq, (uint16_t)g_app.core.faults};
    hal_can_frame_t f;
    fw_ls_ack_encode(&f, &a);
    return hal_can_send(&g_port.can, &f) != HAL_OK || fw_ls_port_flush(&g_port) != HAL_OK ? -1
                                                                                         : 0;
}

/* The lockstep of devreach-experiment --can (--exp-lockstep, tools/fw/fw_lockstep.h) and of
 * devreach-sim --lockstep-strict (fw_ls_sync.h): each STEP is the in-process loop's firmware half
 * (exp_stack.c: poll, tick when the estimates are in) at the simulator's time. Strict adds, all
 * in simulated time: a tick after two control periods without a complete set of estimates
 * (fw_ls_tick_due), the operator clears, the status line every simulated second, --duration;
 * and HELLO repeated every wall-clock second until the first control frame (the simulator may
 * start later). 0 after QUIT, --duration or a signal, 1 when the watchdog ran out. */
static int exp_lockstep(const opts_t *o)
{
    const int strict = o->strict;
    const char *flag = strict ? "--lockstep-strict" : "--exp-lockstep";
    g_tee.tlm.ops = &g_tee_ops;
    g_tee.tlm.ctx = &g_tee;
    if (ls_send_hello() != 0) {
        fprintf(stderr, PROG ": %s: cannot send on %s\n", flag, o->can);
        return 1;
    }
    hal_can_frame_t f;
    fw_ls_ack_t a;
    fw_ls_ctl_t c = {0, 0, 0, 0};
    uint64_t steps = 0;
    uint32_t bad = 0;
    fw_ls_watchdog_t wd;
    fw_ls_watchdog_init(&wd, o->watchdog_s, wall_s());
    /* strict only */
    const uint32_t period = 1000000u / o->rate;
    dr_us_t last_tick = 0, status_at = 0, prev_now = 0;
    uint64_t sim_us = 0; /* simulated time since the first STEP */
    uint32_t ticks_at_status = 0;
    int seen_ctl = 0;
    double hello_at = wall_s();
    while (!g_stop) {
        if (fw_ls_port_pump(&g_port, &f) != 1) {
            struct pollfd p = {g_can.fd, POLLIN, 0};
            if (poll(&p, 1, 200) <= 0 && fw_ls_watchdog_expired(&wd, wall_s())) {
                char what[96];
                snprintf(what, sizeof what, "no control frame for %.0f s (wall clock)",
                         o->watchdog_s);
                ls_report(flag, what, &c, steps, bad);
                return 1;
            }
            if (strict && !seen_ctl && wall_s() - hello_at >= 1.0) {
                (void)ls_send_hello(); /* not deciding anything: the simulator skips repeats */
                hello_at = wall_s();
            }
            continue;
        }
        fw_ls_watchdog_progress(&wd, wall_s());
        fw_ls_ctl_t in;
        if (fw_ls_ctl_decode(&in, &f) != 0) {
            bad++;
            continue;
        }
        c = in;
        seen_ctl = 1;
        a = (fw_ls_ack_t){c.op, 0, 0, c.arg, 0, 0};
        int quit = 0;
        char path[1100];
        if (c.op == FW_LS_STEP) {
            /* the fixations the simulator published before this step, all of them */
            while ((uint16_t)g_lcm.received != c.fix_count && !g_stop) {
                if (hal_lcm_pump(&g_lcm, 200) > 0) {
                    fw_ls_watchdog_progress(&wd, wall_s());
                } else if (fw_ls_watchdog_expired(&wd, wall_s())) {
                    char what[96];
                    snprintf(what, sizeof what, "the announced fixations did not come for %.0f s",
                             o->watchdog_s);
                    ls_report(flag, what, &c, steps, bad);
                    return 1;
                }
            }
            hal_clock_sim_set(&g_clk, c.now_us);
            g_tee.flags = 0;
            if (strict) {
                if (steps > 0)
                    sim_us += dr_us_elapsed(c.now_us, prev_now);
                prev_now = c.now_us;
                if (g_operator_clear) {
                    g_operator_clear = 0;
                    dr_app_operator_clear(&g_app, 0, c.now_us);
                    fprintf(stderr, PROG ": SIGUSR1: operator clear\n");
                }
                uint8_t clear_joints;
                if (hal_lcm_take_operator_clear(&g_lcm, &clear_joints)) {
                    dr_app_operator_clear(&g_app, clear_joints, c.now_us);
                    fprintf(stderr, PROG ": %s: operator clear (joints 0x%02x)\n",
                            HAL_LCM_CH_OPERATOR_CLEAR, clear_joints);
                }
            }
            dr_app_poll(&g_app, c.now_us);
            int ready = dr_app_tick_ready(&g_app);
            if (strict ? fw_ls_tick_due(ready, c.now_us, last_tick, period) : ready) {
                dr_app_tick(&g_app, c.now_us);
                a.flags |= FW_LS_F_TICKED;
                last_tick = c.now_us;
            }
            a.flags |= g_tee.flags;
            if (strict && steps == 0)
                status_at = c.now_us;
            steps++;
            if (strict && fw_ls_elapsed(c.now_us, status_at, 1000000u)) {
                if (!o->quiet)
                    status_line(&g_app, (double)sim_us * 1e-6, g_app.cnt.ticks - ticks_at_status);
                ticks_at_status = g_app.cnt.ticks;
                status_at += 1000000u;
            }
            if (strict && o->duration > 0.0 && (double)sim_us >= o->duration * 1e6)
                quit = 1;
        } else if (c.op == FW_LS_MODE) {
            if (c.arg > (uint8_t)DR_MODE_IDLE)
                a.flags |= FW_LS_F_ERROR;
            else
                dr_app_set_mode(&g_app, (dr_mode_t)c.arg);
        } else if (c.op == FW_LS_SNAPSHOT) {
            FILE *sf = NULL;
            size_t n = 0;
            if (ls_file(path, sizeof path, o->exp_dir, "core.bin") == 0 &&
                (sf = fopen(path, "wb")) != NULL)
                n = fwrite(&g_app.core, 1, sizeof g_app.core, sf);
            if (!sf || fclose(sf) != 0 || n != sizeof g_app.core)
                a.flags |= FW_LS_F_ERROR;
        } else if (c.op == FW_LS_LOAD_MAP) {
            static dr_map_t m;
            FILE *mf = NULL;
            size_t n = 0;
            if (ls_file(path, sizeof path, o->exp_dir, "map.bin") == 0 &&
                (mf = fopen(path, "rb")) != NULL) {
                n = fread(&m, 1, sizeof m, mf);
                fclose(mf);
            }
            if (n != sizeof m)
                a.flags |= FW_LS_F_ERROR;
            else
                g_app.core.map = m;
        } else if (c.op == FW_LS_QUIT) {
            quit = 1;
        }
        a.phase = (uint8_t)g_app.core.learn.phase;
        a.gaze_seq = (uint16_t)g_app.gaze_seq;
        a.faults = (uint16_t)g_app.core.faults;
        fw_ls_ack_encode(&f, &a);
        /* after the firmware's frames of this turn, in one batch */
        if (hal_can_send(&g_port.can, &f) != HAL_OK || fw_ls_port_flush(&g_port) != HAL_OK)
            fprintf(stderr, PROG ": %s: an answer could not be sent\n", flag);
        if (quit)
            break;
    }
    return 0;
}

/* Disarm, save the map (--map), print the last status line, close. The exit code: rc, or 1
 * when the map could not be saved. */
static int finish(const opts_t *o, hal_t *hal, int rc)
{
    dr_us_t now = hal_clock_now_us(hal->clock);
    int n = dr_app_shutdown(&g_app, now);
    if (o->exp_dir || o->strict)
        (void)fw_ls_port_flush(&g_port);
    fprintf(stderr, PROG ": %s: drivers disarmed (%d frames)\n",
            g_stop == SIGINT ? "SIGINT" : (g_stop == SIGTERM ? "SIGTERM" : "done"), n);
    int exit_code = rc;
    if (o->map) {
        rc = dr_app_save_map(&g_app);
        if (rc == 0) {
            fprintf(stderr, PROG ": map saved to %s (generation %u)\n", o->map,
                    (unsigned)g_app.map_generation);
        } else {
            fprintf(stderr, PROG ": saving the map to %s failed (code %d)\n", o->map, rc);
            exit_code = 1;
        }
        hal_storage_file_close(&g_sto);
    }
    if (!o->quiet)
        status_line(&g_app, (double)dr_us_elapsed(now, g_t0) / 1e6, 0);
    hal_lcm_close(&g_lcm);
    hal_socketcan_close(&g_can);
    return exit_code;
}

int main(int argc, char **argv)
{
    opts_t o;
    int rc = parse(&o, argc, argv);
    if (rc == 1)
        return 0;
    if (rc)
        return rc;

    dr_core_cfg_default(&g_ccfg);
    static sim_plant_t plant;
    int exp_cfg = o.plant || o.n_map_cfg || o.paper;
    if (exp_cfg) {
        /* the experiment's configuration: its plant fit, learner and noise seed */
        char err[512];
        sim_plant_default(&plant);
        if (o.plant && strcmp(o.plant, "default") != 0 &&
            sim_plant_load(o.plant, &plant, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": --plant: %s\n", err);
            return 2;
        }
        if (sim_plant_check(&plant, err, sizeof err) != 0) {
            fprintf(stderr, PROG ": --plant: %s\n", err);
            return 2;
        }
        exp_learner_t l;
        if (o.paper)
            exp_learner_paper(&l);
        else
            exp_learner_default(&l);
        for (int k = 0; k < o.n_map_cfg; k++)
            if (exp_learner_parse(&l, o.map_cfg[k], err, sizeof err) != 0) {
                fprintf(stderr, PROG ": --map-config: %s\n", err);
                return 2;
            }
        if ((rc = exp_can_core_cfg(&g_ccfg, &plant, &l, o.have_seed ? o.seed : g_ccfg.seed)) !=
            0) {
            fprintf(stderr, PROG ": the core rejects the experiment's configuration (code %d)\n",
                    rc);
            return 2;
        }
    } else {
        dr_core_cfg_set_rate(&g_ccfg, o.rate);
        if (o.have_seed)
            g_ccfg.seed = o.seed;
        /* a TARGET gaze request unanswered for 10 s at rest is repeated: the request is one LCM
         * datagram (UDP), lost when devreach-sim subscribes after the firmware's first tick,
         * and nothing else would ever start a trial (hil lie_freeze: 0 gaze requests reached
         * devreach-sim in 532 s); 10 s is well above a head's seek (4 s by default), and the
         * experiment's configuration above repeats it after 2 s (exp_can_core_cfg) */
        g_ccfg.learn.target_rerequest_us = 10000000u;
    }
    if (o.watchdog_ms)
        g_ccfg.safety.watchdog_us = (uint32_t)o.watchdog_ms * 1000u;
    g_ccfg.safety.freeze_us = (uint32_t)o.freeze_ms * 1000u;
    for (int j = 0; j < 2; j++) {
        if (o.have_qmin)
            g_ccfg.safety.q_min[j] = dr_q16_of_double(o.q_min[j]);
        if (o.have_qmax)
            g_ccfg.safety.q_max[j] = dr_q16_of_double(o.q_max[j]);
    }
    if ((rc = dr_core_cfg_check(&g_ccfg)) != 0) {
        fprintf(stderr, PROG ": the core rejects the configuration (code %d)\n", rc);
        return 2;
    }
    dr_app_cfg_default(&g_acfg);
    g_acfg.can_fixations = (uint8_t)o.can_fix;
    if (o.hb_timeout_ms)
        g_acfg.axis.hb_timeout_us = (uint32_t)o.hb_timeout_ms * 1000u;
    g_acfg.profile = dr_odrv_profile_of(o.odrive);
    g_acfg.version_check = (uint8_t)o.version_check;
    g_acfg.recovery.enabled = o.rec_tries > 0;
    g_acfg.recovery.max_per_min = (uint8_t)(o.rec_tries ? o.rec_tries : 1);
    g_acfg.recovery.backoff_us = o.rec_backoff_ms * 1000u;
    g_acfg.recovery.backoff_max_us = 16u * g_acfg.recovery.backoff_us;
    g_acfg.recovery.stable_us = o.rec_stable_s * 1000000u;
    for (int j = 0; j < 2; j++) {
        g_acfg.gear_q16[j] = dr_q16_of_double(o.gear[j]);
        g_acfg.q_offset[j] = dr_q16_of_double(o.q_offset[j]);
        g_acfg.home_mode[j] = (uint8_t)o.home;
        g_acfg.home_q[j] = dr_q16_of_double(o.home_q[j]);
    }
    if (o.exp_dir) /* the experiment's loop: dr_app's defaults, as in process (exp_stack.c) */
        dr_app_cfg_default(&g_acfg);
    if (exp_cfg)
        for (int j = 0; j < 2; j++)
            g_acfg.node[j] = (uint8_t)plant.node_id[j];

    rc = hal_socketcan_open(&g_can, o.can);
    if (rc != HAL_OK) {
        fprintf(stderr, PROG ": --can %s: %s\n", o.can, hal_socketcan_strerror(rc));
        return 1;
    }
    if (hal_lcm_open(&g_lcm, o.lcm) != HAL_OK) {
        fprintf(stderr, PROG ": --lcm %s: cannot open LCM\n", o.lcm ? o.lcm : "(default)");
        hal_socketcan_close(&g_can);
        return 1;
    }
    if (o.fix_max_age_ms) {
        hal_lcm_cfg_t lc;
        hal_lcm_cfg_default(&lc);
        lc.max_age_us = o.fix_max_age_ms * 1000u;
        hal_lcm_set_cfg(&g_lcm, &lc);
    }
    if (!o.no_lcm_clear && !o.exp_dir && hal_lcm_enable_operator_clear(&g_lcm) != HAL_OK) {
        fprintf(stderr, PROG ": cannot subscribe to %s\n", HAL_LCM_CH_OPERATOR_CLEAR);
        hal_lcm_close(&g_lcm);
        hal_socketcan_close(&g_can);
        return 1;
    }
    const int ls = o.exp_dir || o.strict; /* a lockstep on STEP frames */
    if (ls) {
        fw_ls_port_init_fd(&g_port, &g_can.can, g_can.fd, FW_LS_ID_CTL);
        g_tee.lower = &g_lcm.tlm;
    }
    hal_t hal = {
        .can = ls ? &g_port.can : &g_can.can,
        .clock = ls ? hal_clock_sim_init(&g_clk, 0) : hal_clock_posix(),
        .storage = NULL,
        .fix = &g_lcm.fix,
        .tlm = ls ? &g_tee.tlm : &g_lcm.tlm,
        .log = hal_log_stderr_init(&g_log, PROG, HAL_LOG_INFO),
    };
    if (o.map) {
        if (hal_storage_file_open(&g_sto, o.map, dr_persist_size(&g_ccfg.map)) != HAL_OK) {
            fprintf(stderr, PROG ": --map %s: cannot read the map files\n", o.map);
            return 1;
        }
        hal.storage = &g_sto.storage;
    }
    if ((rc = dr_app_init(&g_app, &g_acfg, &g_ccfg, &hal)) != 0) {
        fprintf(stderr, PROG ": cannot start the firmware (code %d)\n", rc);
        return 1;
    }
    dr_app_set_mode(&g_app, (dr_mode_t)o.mode);
    if (o.map) {
        rc = dr_app_load_map(&g_app);
        if (rc == 0)
            fprintf(stderr, PROG ": map loaded from %s (generation %u, %u cells visited)\n",
                    o.map, (unsigned)g_app.map_generation, (unsigned)g_app.core.map.n_visited);
        else if (rc == DR_EPERSIST_EMPTY || rc == DR_EPERSIST_MAGIC)
            fprintf(stderr, PROG ": no map in %s yet: starting with the reflexes only\n", o.map);
        else
            fprintf(stderr, PROG ": map in %s unusable (code %d): starting with the reflexes "
                            "only; the next save writes the older slot\n", o.map, rc);
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sa.sa_handler = on_usr1;
    sigaction(SIGUSR1, &sa, NULL);

    if (o.exp_dir) {
        fprintf(stderr, PROG ": running on %s in the experiment's lockstep (%s), seed %u\n",
                o.can, exp_cfg ? "its configuration" : "the built-in configuration",
                (unsigned)g_ccfg.seed);
        rc = exp_lockstep(&o);
        return finish(&o, &hal, rc);
    }
    if (o.strict) {
        fprintf(stderr, PROG ": running on %s at %u Hz (strict lockstep: devreach-sim "
                        "--lockstep-strict's STEP frames), mode %s, %s, recovery %s\n",
                o.can, o.rate, mode_name((unsigned)o.mode), g_acfg.profile->name,
                o.rec_tries ? "on" : "off");
        rc = exp_lockstep(&o);
        return finish(&o, &hal, rc);
    }
    fprintf(stderr, PROG ": running on %s at %u Hz (%s), mode %s, %s, recovery %s\n", o.can,
            o.rate, o.lockstep ? "lockstep" : "real time", mode_name((unsigned)o.mode),
            g_acfg.profile->name, o.rec_tries ? "on" : "off");
    const uint32_t period = 1000000u / o.rate;
    const dr_us_t t0 = hal_clock_now_us(hal.clock);
    g_t0 = t0;
    dr_us_t next_tick = t0 + period, last_tick = t0, next_status = t0 + 1000000u;
    uint32_t ticks_at_status = 0;
    struct pollfd pfd[2] = {{g_can.fd, POLLIN, 0}, {hal_lcm_fileno(&g_lcm), POLLIN, 0}};
    while (!g_stop) {
        dr_us_t now = hal_clock_now_us(hal.clock);
        if (g_operator_clear) {
            g_operator_clear = 0;
            dr_app_operator_clear(&g_app, 0, now);
            fprintf(stderr, PROG ": SIGUSR1: operator clear\n");
        }
        uint8_t clear_joints;
        if (hal_lcm_take_operator_clear(&g_lcm, &clear_joints)) {
            dr_app_operator_clear(&g_app, clear_joints, now);
            fprintf(stderr, PROG ": %s: operator clear (joints 0x%02x)\n",
                    HAL_LCM_CH_OPERATOR_CLEAR, clear_joints);
        }
        /* drain the whole backlog (bounded) before a tick: after a stall of this process, a
         * backlog split over several ticks would show the joints' motion over the stall
         * within one tick's dt, a spurious DR_FAULT_FEEDBACK_IMPLAUSIBLE jump (found by the
         * hil lie_burst case on a loaded VM); the latest estimate is the one to use */
        for (int k = 0; k < 32; k++) {
            uint32_t rx0 = g_app.cnt.can_rx;
            dr_app_poll(&g_app, now);
            if (g_app.cnt.can_rx - rx0 < DR_APP_MAX_RX_PER_POLL)
                break;
        }
        if (o.lockstep) {
            /* tick on a complete set; after two periods without one, tick anyway so the core's
             * feedback watchdog and the driver heartbeat checks keep running */
            if (dr_app_tick_ready(&g_app) || dr_us_elapsed(now, last_tick) >= 2u * period) {
                dr_app_tick(&g_app, now);
                last_tick = now;
            } else {
                pfd[0].fd = g_can.fd;
                (void)poll(pfd, 2, 1);
            }
        } else {
            if ((int32_t)(now - next_tick) >= 0) {
                dr_app_tick(&g_app, now);
                next_tick += period;
                if ((int32_t)(now - next_tick) > (int32_t)(10u * period))
                    next_tick = now + period; /* fell far behind: don't burst */
            } else {
                (void)hal_clock_wait_until(hal.clock, next_tick);
            }
        }
        if ((int32_t)(now - next_status) >= 0) {
            if (!o.quiet)
                status_line(&g_app, (double)dr_us_elapsed(now, t0) / 1e6,
                            g_app.cnt.ticks - ticks_at_status);
            ticks_at_status = g_app.cnt.ticks;
            next_status += 1000000u;
        }
        if (o.duration > 0.0 && (double)dr_us_elapsed(now, t0) >= o.duration * 1e6)
            break;
    }

    return finish(&o, &hal, 0);
}
