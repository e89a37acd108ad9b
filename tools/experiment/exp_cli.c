/* exp_cli.c: devreach-experiment's flags. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sim/opt.h"
#include "tools/experiment/exp.h"

#ifndef DR_SOURCE_DIR
#define DR_SOURCE_DIR "."
#endif
#ifndef DR_BINARY_DIR
#define DR_BINARY_DIR "build/release"
#endif

void exp_cli_usage(FILE *f, const char *prog)
{
    fprintf(f,
            "usage: %s [flags]\n"
            "The developmental reaching experiment of Metta, Sandini & Konczak (1999), section 3:\n"
            "the firmware core learns to reach on the simulated arm from three ATNR reflexes.\n"
            "One process, lockstep (firmware core on the in-process HAL port, simulator as a\n"
            "library). For each seed: evaluate the reflex-only map, train, evaluate at each\n"
            "checkpoint; an evaluation is the 3 calibrated targets x 10 reaches, noise off, map\n"
            "frozen. The oracle floor is the same evaluation with a map filled from the\n"
            "simulator's ground-truth inverse kinematics.\n"
            "\n"
            "Protocol:\n"
            "  --trials N            training trials per seed (default: the last checkpoint, 134)\n"
            "  --checkpoints LIST    evaluate after these trial counts (default 0,51,134; 0 is\n"
            "                        always evaluated)\n"
            "  --seeds LIST          seeds, a list and/or ranges: 1 (default), 1,2,3, 1-10\n"
            "  --reaches N           reaches per target per evaluation (default 10, 1..%d)\n"
            "Body and learner:\n"
            "  --plant FILE          the simulator's plant file (default sim/plants/default.ini)\n"
            "  --map-config ARG      the learner: a file of key=value lines or an inline list,\n"
            "                        e.g. grid=16x16,readout=nearest,noise=0.1. Keys: learner\n"
            "                        (paper|devreach), grid=NxM, readout=nearest|bilinear|\n"
            "                        local-linear, lr_floor, noise, spread_gain, spread_sigma.\n"
            "                        Repeatable; later keys win. Default: devreach's best learner.\n"
            "  --paper               the paper's learner (16x16, nearest visited cell, Eq. 16,\n"
            "                        noise 0.1), same as --map-config learner=paper\n"
            "  --compare             also run the paper's learner (or, with --paper, devreach's)\n"
            "                        and print both side by side (the default)\n"
            "  --no-compare          run the one learner only\n"
            "  --change-body SPEC    WHAT=VALUE@TRIALS, e.g. forearm=1.1@134: change the body\n"
            "                        after TRIALS training trials (first seed), keep training\n"
            "                        and evaluating, report the trials until the error is back.\n"
            "                        WHAT: upperarm, forearm (length x VALUE), hand_mass,\n"
            "                        friction (x VALUE), head (moved VALUE mm forward)\n"
            "  --adapt-trials N      training trials after the change (default 100)\n"
            "  --adapt-every K       evaluate every K trials after the change (default 10)\n"
            "Output:\n"
            "  --out DIR             output folder (default out/experiment): table.md,\n"
            "                        results.json (tools/experiment/SCHEMA.md), report/*.png, CSVs\n"
            "  --no-oracle           skip the oracle floor\n"
            "  --no-track            skip the tracking runs (Fig. 13)\n"
            "  --no-plots            skip the PNG report (tools/experiment/report.py)\n"
            "  --python PATH         interpreter for report.py (default .venv/bin/python)\n"
            "  --no-progress         no progress bar on stderr\n"
            "  --quiet               print nothing but errors\n"
            "  --direct              diagnostic: the simulator's ideal head (ground-truth head\n"
            "                        angles + fixation noise, no camera); fast\n",
            prog, EXP_MAX_REACHES);
    fputs("Head (issue 15, docs/head.md):\n"
            "  --head retina|node|both  who makes the fixations: the simulator's built-in\n"
            "                        log-polar retina (default), devreach-head in the loop (the\n"
            "                        simulator renders images, sim/render.c, on an LCM image\n"
            "                        channel; the node's fixations go to the firmware; lockstep),\n"
            "                        or both side by side in one table\n"
            "  --head-lcm URL        the node's LCM: memq:// (default, the node in this process)\n"
            "                        or udpm://... (the devreach-head program as a child process)\n"
            "  --head-size WxH       the rendered images (default 320x240)\n"
            "  --head-hfov DEG       their horizontal field of view (default 60)\n"
            "Monitoring:\n"
            "  --lcm URL             publish every devreach channel on LCM while the experiment\n"
            "                        runs, e.g. --lcm 'udpm://239.255.76.67:7667?ttl=0', then\n"
            "                        watch with tools/lcm-spy or record with tools/lcmlog/record:\n"
            "                        DEVREACH_STATUS (50 Hz), _TRIAL, _MAP_CELL, _GAZE (the\n"
            "                        firmware's telemetry), _FIXATION (the head), _SIM_TRUTH (the\n"
            "                        ground truth, 50 Hz). Off by default. utime is simulated time\n"
            "                        (us, growing over the run); lockstep runs faster than real\n"
            "                        time, which monitors and logs take fine; the results do not\n"
            "                        change.\n"
            "Two processes:\n"
            "  --can IFACE           the firmware as its own process (devreach-fw) over SocketCAN\n"
            "                        IFACE (vcan0) and LCM udpm (--lcm URL), in lockstep\n"
            "  --can-watchdog S      --can: stop if a process makes no progress for S s (120)\n"
            "  -h, --help            this text\n",
        f);
    fputs("Gaze map:\n"
          "  --gaze-map tuned|learned  the head's image-to-motor gaze map: tuned beforehand\n"
          "                        (the paper's, the default) or learned from its own saccades\n"
          "                        (sim/gaze_map.h; e.g. with --plant\n"
          "                        sim/plants/uncalibrated_head.ini); default: the plant's\n"
          "                        head.gaze_map (in-process only; with --can set that key)\n",
          f);
}

static void defaults(exp_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->trials = -1;
    o->n_checkpoints = 0;
    o->n_seeds = 1;
    o->seeds[0] = 1;
    o->reaches = 10;
    snprintf(o->out, sizeof o->out, "out/experiment");
    exp_learner_default(&o->learner);
    o->compare = 1;
    o->oracle = 1;
    o->plots = 1;
    o->track = 1;
    o->progress = isatty(2);
    o->head = EXP_HEAD_RETINA;
    snprintf(o->head_lcm, sizeof o->head_lcm, "memq://");
    o->head_width = 320;
    o->head_height = 240;
    o->head_hfov_deg = 60;
    o->change.every = 10;
    o->gaze_map = -1;
    o->change.extra_trials = 100;
    o->change.recover_ratio = 1.3;
    o->can_watchdog_s = 120.0;
    snprintf(o->lcm_url, sizeof o->lcm_url, "udpm://239.255.76.67:7667?ttl=0");
    snprintf(o->python, sizeof o->python, "%s/.venv/bin/python", DR_SOURCE_DIR);
    if (access(o->python, X_OK) != 0)
        snprintf(o->python, sizeof o->python, "python3");
    snprintf(o->report_py, sizeof o->report_py, "%s/tools/experiment/report.py", DR_SOURCE_DIR);
    snprintf(o->bin_dir, sizeof o->bin_dir, "%s", DR_BINARY_DIR);
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int copy_str(char *dst, size_t n, const char *src, const char *flag, FILE *err,
                    const char *prog)
{
    if (strlen(src) >= n || src[0] == '\0') {
        fprintf(err, "%s: %s: %s\n", prog, flag, src[0] ? "too long" : "empty");
        return -1;
    }
    snprintf(dst, n, "%s", src);
    return 0;
}

int exp_cli_parse(exp_opts_t *o, int argc, char **argv, FILE *err)
{
    const char *prog = argc > 0 ? argv[0] : "devreach-experiment";
    const char *p = strrchr(prog, '/');
    if (p)
        prog = p + 1;
    defaults(o);
    char msg[512];
    int have_ck = 0;
    int ck[EXP_MAX_CHECKPOINTS];
    int nck = 0;
    int paper_flag = 0;
    sim_opt_t op;
    sim_opt_init(&op, argc, argv, prog, err);
    while (sim_opt_next(&op)) {
        const char *v = NULL;
        const char *flag = op.flag;
#define NEED_VALUE()                                                                               \
    do {                                                                                           \
        if (sim_opt_value(&op, &v) != 0)                                                           \
            return -1;                                                                             \
    } while (0)
#define NO_VALUE()                                                                                 \
    do {                                                                                           \
        if (sim_opt_no_value(&op) != 0)                                                            \
            return -1;                                                                             \
    } while (0)
        if (strcmp(flag, "-h") == 0 || strcmp(flag, "--help") == 0) {
            exp_cli_usage(stdout, prog);
            return 1;
        } else if (strcmp(flag, "--trials") == 0) {
            NEED_VALUE();
            int t[1];
            if (exp_parse_int_list(t, 1, v, 0, 100000, msg, sizeof msg) != 1) {
                fprintf(err, "%s: --trials: want one integer in [0, 100000], got '%s'\n", prog,
                        v);
                return -1;
            }
            o->trials = t[0];
        } else if (strcmp(flag, "--checkpoints") == 0) {
            NEED_VALUE();
            nck = exp_parse_int_list(ck, EXP_MAX_CHECKPOINTS - 1, v, 0, 100000, msg, sizeof msg);
            if (nck < 0) {
                fprintf(err, "%s: --checkpoints: %s\n", prog, msg);
                return -1;
            }
            have_ck = 1;
        } else if (strcmp(flag, "--seeds") == 0) {
            NEED_VALUE();
            int s[EXP_MAX_SEEDS];
            int n = exp_parse_int_list(s, EXP_MAX_SEEDS, v, 1, 1000000000, msg, sizeof msg);
            if (n < 0) {
                fprintf(err, "%s: --seeds: %s\n", prog, msg);
                return -1;
            }
            o->n_seeds = n;
            for (int k = 0; k < n; k++)
                o->seeds[k] = (uint32_t)s[k];
        } else if (strcmp(flag, "--reaches") == 0) {
            NEED_VALUE();
            int t[1];
            if (exp_parse_int_list(t, 1, v, 1, EXP_MAX_REACHES, msg, sizeof msg) != 1) {
                fprintf(err, "%s: --reaches: want one integer in [1, %d], got '%s'\n", prog,
                        EXP_MAX_REACHES, v);
                return -1;
            }
            o->reaches = t[0];
        } else if (strcmp(flag, "--plant") == 0) {
            NEED_VALUE();
            if (copy_str(o->plant, sizeof o->plant, v, flag, err, prog) != 0)
                return -1;
            if (access(v, R_OK) != 0) {
                fprintf(err, "%s: --plant: cannot read '%s'\n", prog, v);
                return -1;
            }
        } else if (strcmp(flag, "--map-config") == 0) {
            NEED_VALUE();
            if (exp_learner_parse(&o->learner, v, msg, sizeof msg) != 0) {
                fprintf(err, "%s: --map-config: %s\n", prog, msg);
                return -1;
            }
        } else if (strcmp(flag, "--paper") == 0) {
            NO_VALUE();
            exp_learner_paper(&o->learner);
            paper_flag = 1;
        } else if (strcmp(flag, "--compare") == 0) {
            NO_VALUE();
            o->compare = 1;
        } else if (strcmp(flag, "--no-compare") == 0) {
            NO_VALUE();
            o->compare = 0;
        } else if (strcmp(flag, "--change-body") == 0) {
            NEED_VALUE();
            if (exp_change_parse(&o->change, v, msg, sizeof msg) != 0) {
                fprintf(err, "%s: --change-body: %s\n", prog, msg);
                return -1;
            }
        } else if (strcmp(flag, "--adapt-trials") == 0) {
            NEED_VALUE();
            int t[1];
            if (exp_parse_int_list(t, 1, v, 1, 100000, msg, sizeof msg) != 1) {
                fprintf(err, "%s: --adapt-trials: want one integer >= 1, got '%s'\n", prog, v);
                return -1;
            }
            o->change.extra_trials = t[0];
        } else if (strcmp(flag, "--adapt-every") == 0) {
            NEED_VALUE();
            int t[1];
            if (exp_parse_int_list(t, 1, v, 1, 100000, msg, sizeof msg) != 1) {
                fprintf(err, "%s: --adapt-every: want one integer >= 1, got '%s'\n", prog, v);
                return -1;
            }
            o->change.every = t[0];
        } else if (strcmp(flag, "--out") == 0) {
            NEED_VALUE();
            if (copy_str(o->out, sizeof o->out - 64, v, flag, err, prog) != 0)
                return -1;
        } else if (strcmp(flag, "--no-oracle") == 0) {
            NO_VALUE();
            o->oracle = 0;
        } else if (strcmp(flag, "--no-track") == 0) {
            NO_VALUE();
            o->track = 0;
        } else if (strcmp(flag, "--no-plots") == 0) {
            NO_VALUE();
            o->plots = 0;
        } else if (strcmp(flag, "--python") == 0) {
            NEED_VALUE();
            if (copy_str(o->python, sizeof o->python, v, flag, err, prog) != 0)
                return -1;
        } else if (strcmp(flag, "--progress") == 0) {
            NO_VALUE();
            o->progress = 1;
        } else if (strcmp(flag, "--no-progress") == 0) {
            NO_VALUE();
            o->progress = 0;
        } else if (strcmp(flag, "--quiet") == 0) {
            NO_VALUE();
            o->quiet = 1;
            o->progress = 0;
        } else if (strcmp(flag, "--direct") == 0) {
            NO_VALUE();
            o->direct = 1;
        } else if (strcmp(flag, "--gaze-map") == 0) {
            NEED_VALUE();
            if (strcmp(v, "tuned") == 0) {
                o->gaze_map = 0;
            } else if (strcmp(v, "learned") == 0) {
                o->gaze_map = 1;
            } else {
                fprintf(err, "%s: --gaze-map: want tuned or learned, got '%s'\n", prog, v);
                return -1;
            }
        } else if (strcmp(flag, "--head") == 0) {
            NEED_VALUE();
            if (strcmp(v, "retina") == 0)
                o->head = EXP_HEAD_RETINA;
            else if (strcmp(v, "node") == 0)
                o->head = EXP_HEAD_NODE;
            else if (strcmp(v, "both") == 0)
                o->head = EXP_HEAD_BOTH;
            else {
                fprintf(err, "%s: --head: retina, node or both, got '%s'\n", prog, v);
                return -1;
            }
        } else if (strcmp(flag, "--head-lcm") == 0) {
            NEED_VALUE();
            if (copy_str(o->head_lcm, sizeof o->head_lcm, v, flag, err, prog) != 0)
                return -1;
            if (strncmp(v, "memq://", 7) != 0 && strncmp(v, "udpm://", 7) != 0) {
                fprintf(err, "%s: --head-lcm: memq:// or udpm://..., got '%s'\n", prog, v);
                return -1;
            }
        } else if (strcmp(flag, "--head-size") == 0) {
            NEED_VALUE();
            char tail = 0;
            if (sscanf(v, "%dx%d%c", &o->head_width, &o->head_height, &tail) != 2 ||
                o->head_width < 16 || o->head_width > 4096 || o->head_height < 16 ||
                o->head_height > 4096) {
                fprintf(err, "%s: --head-size: WxH, 16..4096 each, got '%s'\n", prog, v);
                return -1;
            }
        } else if (strcmp(flag, "--head-hfov") == 0) {
            NEED_VALUE();
            char *end;
            o->head_hfov_deg = strtod(v, &end);
            if (end == v || *end || !(o->head_hfov_deg >= 10 && o->head_hfov_deg <= 150)) {
                fprintf(err, "%s: --head-hfov: degrees in [10, 150], got '%s'\n", prog, v);
                return -1;
            }
        } else if (strcmp(flag, "--can") == 0) {
            NEED_VALUE();
            if (copy_str(o->can_iface, sizeof o->can_iface, v, flag, err, prog) != 0)
                return -1;
        } else if (strcmp(flag, "--can-watchdog") == 0) {
            if (sim_opt_double(&op, &o->can_watchdog_s, 1.0, 86400.0) != 0)
                return -1;
        } else if (strcmp(flag, "--lcm") == 0) {
            NEED_VALUE();
            if (copy_str(o->lcm_url, sizeof o->lcm_url, v, flag, err, prog) != 0)
                return -1;
            o->lcm_publish = 1;
        } else {
            return sim_opt_unknown(&op);
        }
#undef NEED_VALUE
#undef NO_VALUE
    }
    (void)paper_flag;
    if (o->can_iface[0] && o->gaze_map >= 0) {
        fprintf(err, "%s: --gaze-map: not with --can (devreach-sim reads the plant file: set "
                     "head.gaze_map there)\n", prog);
        return -1;
    }
    if (o->head != EXP_HEAD_RETINA && (o->direct || o->can_iface[0])) {
        fprintf(err, "%s: --head %s: not with %s (the node replaces the retina in the in-process "
                     "loop)\n", prog, o->head == EXP_HEAD_NODE ? "node" : "both",
                o->direct ? "--direct" : "--can");
        return -1;
    }
    if (o->can_iface[0])
        o->lcm_publish = 0; /* the two processes publish on it themselves */

    /* Checkpoints and trials. */
    if (!have_ck) {
        static const int def[3] = {0, 51, 134};
        nck = 0;
        for (int k = 0; k < 3; k++)
            if (o->trials < 0 || def[k] <= o->trials)
                ck[nck++] = def[k];
        if (o->trials >= 0 && (nck == 0 || ck[nck - 1] != o->trials))
            ck[nck++] = o->trials;
    }
    qsort(ck, (size_t)nck, sizeof ck[0], cmp_int);
    o->n_checkpoints = 0;
    if (nck == 0 || ck[0] != 0)
        o->checkpoints[o->n_checkpoints++] = 0;
    for (int k = 0; k < nck; k++)
        if (o->n_checkpoints == 0 || o->checkpoints[o->n_checkpoints - 1] != ck[k])
            o->checkpoints[o->n_checkpoints++] = ck[k];
    int last = o->checkpoints[o->n_checkpoints - 1];
    if (o->trials < 0)
        o->trials = last;
    if (o->trials < last) {
        fprintf(err, "%s: --trials %d is below the last checkpoint %d\n", prog, o->trials, last);
        return -1;
    }
    if (o->change.enabled && o->change.at_trial < o->trials) {
        fprintf(err,
                "%s: --change-body after %d trials comes before the end of the protocol (%d "
                "trials): the change is made after it, on the first seed (use @%d or more)\n",
                prog, o->change.at_trial, o->trials, o->trials);
        return -1;
    }
    return 0;
}
