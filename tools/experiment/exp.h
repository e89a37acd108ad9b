/* exp.h: devreach-experiment, the developmental reaching experiment of Metta, Sandini & Konczak
 * (1999) section 3 end to end: the firmware core on the in-process HAL port, the simulator as a
 * library, lockstep. Host code (doubles are fine here; nothing here is firmware).
 *
 * Protocol (sections 3.3, 3.4): for each seed, evaluate the reflex-only map, train, evaluate at
 * each checkpoint (default 0, 51, 134 trials as in Table 1). An evaluation is the 3 calibrated
 * targets x N reaches (default 10), noise off, map frozen; the error is the Euclidean distance in
 * mm between the hand and the target centre when the reach has settled (the simulator's ground
 * truth at the moment the firmware asks for the HAND gaze).
 *
 * The oracle floor (a diagnostic on the simulator's side, never given to the firmware during
 * training): a map of the same size filled from the simulator's ground-truth inverse kinematics,
 * evaluated like the learned maps.
 *
 * Modules (prefix exp_):
 *   exp_cli.c      flags -> exp_opts_t, --help (sim/opt.h's scanner)
 *   exp_cfg.c      --map-config key=value parser, --change-body parser, list parsers
 *   exp_stats.c    mean / s.d. accumulators
 *   exp_json.c     a small JSON writer
 *   exp_out.c      results.json, table.md, CSVs
 *   exp_run.c      the protocol driver: phases, checkpoints, seeds, learners on one loop
 *   exp_oracle.c   the oracle map from ground-truth IK (exp_oracle.h)
 *   exp_fit.c      the plant loaded, the firmware's configuration fitted to it (exp_fit.h)
 *   exp_learner.c  a learner's settings into the firmware's configuration (exp_learner.h)
 *   exp_csv.c      the map and basis-field CSVs (exp_csv.h)
 *   exp_can.c      --can: the second backend, devreach-fw as its own process over SocketCAN +
 *                  LCM, the body here, in lockstep (exp_can.h)
 *   exp_progress.c the progress bar on stderr
 *   exp_lcm.c      --lcm: every devreach channel published on LCM while the run goes on
 *   exp_stack.c    the one loop: dr_app on hal/inproc + sim_world in lockstep, the world's
 *                  retina head or (--direct) its ideal head (exp_backend.h; exp_stack.h for
 *                  the fault tests: hooks, extra bus nodes, the bus and app)
 *   main.c         devreach-experiment */
#ifndef EXP_H
#define EXP_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "common/dims.h"

#define EXP_MAX_CHECKPOINTS 32
#define EXP_MAX_SEEDS 64
#define EXP_N_TARGETS 3
#define EXP_MAX_REACHES 100 /* per target per evaluation */
#define EXP_MAX_ADAPT_POINTS 128
#define EXP_PATH_MAX 1024

/* Read-out of the motor-motor map (mirrors firmware/map.h's DR_READOUT_*). */
typedef enum {
    EXP_READOUT_NEAREST = 0,     /* nearest visited cell (paper, section 3) */
    EXP_READOUT_BILINEAR = 1,    /* bilinear over visited cells */
    EXP_READOUT_LOCAL_LINEAR = 2 /* local-linear regression of C/sum(C) on the mean gaze */
} exp_readout_t;

/* The learner: the map's configuration that --map-config sets (a key=value list or file).
 * Keys: grid=NxM (pan x tilt cells), readout=nearest|bilinear|local-linear, lr_floor (Eq. 16's
 * 1/n_v floored at this, 0 = the paper's plain running mean), noise (Eq. 15's uniform noise
 * amplitude, a fraction of the activation range [0, 1]), spread_gain, spread_sigma (residual
 * spreading to visited neighbours, sigma in cells; gain 0 = off), adapt=on|off (the
 * firmware's body-change detector, learn.h), adapt_ratio, adapt_thresh, adapt_clip, adapt_boost, adapt_warmup, adapt_decay,
 * adapt_radius, adapt_sub, adapt_sub_dist, adapt_sub_min, adapt_sub_decay (corrective submovements after a
 * detected change, learn.h; adapt_sub=0, off, by default). */
typedef struct {
    char name[32];        /* "devreach" or "paper" or "custom" */
    int grid_pan;         /* cells along pan */
    int grid_tilt;        /* cells along tilt */
    exp_readout_t readout;
    double lr_floor;      /* [0, 1] */
    double noise;         /* [0, 1] amplitude of n in Eq. 15 */
    double spread_gain;   /* [0, 1) */
    double spread_sigma;  /* cells, > 0 */
    int adapt;            /* the firmware's body-change detector on (learn.h) */
    double adapt_ratio;   /* CUSUM reference of its residual, in baselines (learn.h) */
    double adapt_thresh;  /* CUSUM threshold, in baselines */
    double adapt_clip;    /* a residual counts at most this many baselines (0 = no clip) */
    double adapt_sigma;   /* spreading kernel sigma while fired (cells) */
    double adapt_boost;   /* rate floor and spreading gain while fired, [0, 1] */
    int adapt_warmup;     /* training updates before it may fire */
    int adapt_decay;      /* the boost decays by 2^-adapt_decay per update (1..15) */
    int adapt_radius;     /* spreading reach while fired (cells, 0..DR_MAP_SPREAD_MAX_RADIUS) */
    int adapt_sub;        /* corrective submovements per trial while fired (0 = off, 0..15) */
    double adapt_sub_dist; /* ... after a hand farther than this from the target (rad, gaze) */
    double adapt_sub_min; /* ... while the detector's level is at least this, (0, 1] */
    int adapt_sub_decay;  /* 1: a submovement's update decays the detector's boost too */
} exp_learner_t;

/* What a body change changes (issue 18's suite); link = the kind. */
#define EXP_CHANGE_UPPERARM 0 /* upper arm length x scale */
#define EXP_CHANGE_FOREARM 1  /* forearm length x scale */
#define EXP_CHANGE_HAND 2     /* hand mass x scale */
#define EXP_CHANGE_FRICTION 3 /* every joint's viscous and Coulomb friction x scale */
#define EXP_CHANGE_HEAD 4     /* the head moved by scale mm along x (forward) */
#define EXP_N_CHANGES 5

/* One body change after `at_trial` training trials. */
typedef struct {
    int enabled;
    int link;             /* EXP_CHANGE_*: 0 upper arm, 1 forearm, ... */
    double scale;         /* e.g. 1.1 (a length, mass or friction factor; mm for the head) */
    int at_trial;         /* training trials before the change */
    int every;            /* evaluate every this many trials after the change */
    int extra_trials;     /* training trials after the change */
    double recover_ratio; /* "back" = within this factor of the pre-change error (1.3) */
} exp_change_t;

/* Which head makes the fixations (--head): the world's built-in log-polar retina, devreach-head
 * in the loop (exp_headnode.h), or both side by side (each learner twice). */
typedef enum { EXP_HEAD_RETINA = 0, EXP_HEAD_NODE = 1, EXP_HEAD_BOTH = 2 } exp_head_t;

#define EXP_MAX_RESULTS 4 /* learners (2 with --compare) x heads (2 with --head both) */

/* Every flag of devreach-experiment. */
typedef struct {
    int trials;                               /* total training trials per seed */
    int n_checkpoints;
    int checkpoints[EXP_MAX_CHECKPOINTS];     /* ascending training-trial counts */
    int n_seeds;
    uint32_t seeds[EXP_MAX_SEEDS];
    int reaches;                              /* per target per evaluation (10) */
    char plant[EXP_PATH_MAX];                 /* "" = the simulator's default plant */
    char out[EXP_PATH_MAX];                   /* output folder */
    exp_learner_t learner;                    /* the learner (devreach's best by default) */
    int compare;                              /* also run the paper's learner beside it */
    int oracle;                               /* run the oracle floor (1) */
    int plots;                                /* run report.py (1) */
    int track;                                /* Fig. 13 tracking runs (1) */
    int progress;                             /* progress bar on stderr (1 if a tty) */
    int quiet;
    int direct;                               /* --direct: the world's ideal head */
    int gaze_map;                             /* --gaze-map: -1 the plant's head.gaze_map
                                                 (tuned by default), 0 tuned, 1 learned */
    int head;                                 /* --head: exp_head_t (retina, node, both) */
    char head_lcm[256];                       /* --head-lcm URL: the node's LCM (memq://) */
    int head_width, head_height;              /* --head-size WxH: the node's images */
    double head_hfov_deg;                     /* --head-hfov DEG */
    exp_change_t change;
    char can_iface[64];                       /* --can IFACE: two processes */
    char lcm_url[256];                        /* --lcm URL (--can's default without it) */
    double can_watchdog_s;                    /* --can-watchdog S: a peer with no progress at
                                                 all for S wall-clock s is reported (120) */
    int lcm_publish;                          /* --lcm given in-process: publish on lcm_url */
    char python[EXP_PATH_MAX];                /* interpreter for report.py */
    char report_py[EXP_PATH_MAX];             /* path of report.py */
    char bin_dir[EXP_PATH_MAX];               /* build tree root (for --can) */
} exp_opts_t;

/* ---- exp_cfg.c ---- */

/* Fill *l with devreach's best learner (see SCHEMA.md for the measured choice). */
void exp_learner_default(exp_learner_t *l);
/* Fill *l with the paper's learner: 16x16, nearest visited cell, Eq. 16, noise 0.1. */
void exp_learner_paper(exp_learner_t *l);
/* Apply one --map-config argument to *l: an existing file of key=value lines (# comments) or an
 * inline comma-separated list. 0 on success; -1 with a message in err naming the bad key. */
int exp_learner_parse(exp_learner_t *l, const char *arg, char *err, size_t errlen);
/* Write every key of *l as a --map-config file (exp_learner_parse reads it back into the same
 * learner, bit for bit: the --can backend hands devreach-fw its learner this way). 0 or -1. */
int exp_learner_write(FILE *f, const exp_learner_t *l);
/* Parse "forearm=1.1@134" (or upperarm=..., link1=, link2=) into *c. 0 or -1 with err. */
int exp_change_parse(exp_change_t *c, const char *arg, char *err, size_t errlen);

/* The change's name in --change-body and results.json (upperarm, forearm, hand_mass, friction,
 * head). */
const char *exp_change_name(int link);
/* Parse a list "1,2,5" or a range "1-10" (or both, "1-3,7") of positive integers into out.
 * Returns the count, or -1 with err (empty, not a number, too many, out of [lo, hi]). */
int exp_parse_int_list(int *out, int max, const char *arg, int lo, int hi, char *err,
                       size_t errlen);
/* Name of a read-out ("nearest", "bilinear", "local-linear"). */
const char *exp_readout_name(exp_readout_t r);

/* ---- exp_cli.c ---- */

/* Parse argv into *o (defaults first). Returns 0 to run, 1 when --help was printed, -1 on a bad
 * flag (message printed on err with the program name). */
int exp_cli_parse(exp_opts_t *o, int argc, char **argv, FILE *err);
/* Print the usage text. */
void exp_cli_usage(FILE *f, const char *prog);

/* ---- exp_stats.c ---- */

typedef struct {
    long n;
    double sum, sum2, min, max;
} exp_acc_t;

/* Reset an accumulator. */
void exp_acc_reset(exp_acc_t *a);
/* Add one sample. */
void exp_acc_add(exp_acc_t *a, double x);
/* Mean (0 when empty). */
double exp_acc_mean(const exp_acc_t *a);
/* Sample standard deviation, sqrt(sum (x - m)^2 / (n - 1)) (0 when n < 2). */
double exp_acc_sd(const exp_acc_t *a);

/* ---- results (exp_out.c) ---- */

typedef struct {
    double x_mm, y_mm;
} exp_xy_t;

/* One evaluation: 3 targets x reaches, per seed pooled. */
typedef struct {
    int trials;                               /* training trials before this evaluation */
    exp_acc_t all;                            /* every reach's error (mm) */
    exp_acc_t per_target[EXP_N_TARGETS];
    int n_seed_means;
    double seed_mean_mm[EXP_MAX_SEEDS];       /* one mean per seed */
    long timeouts;                            /* reaches that ended by the settle timeout */
    long missing;                             /* reaches with no ground-truth record */
} exp_eval_t;

/* One learner's whole result. */
typedef struct {
    exp_learner_t learner;
    int head_node;                            /* 1: devreach-head made the fixations */
    int n_checkpoints;
    exp_eval_t checkpoints[EXP_MAX_CHECKPOINTS];
    int has_oracle;
    exp_eval_t oracle;
    exp_acc_t train_miss;                     /* hand-target distance during training (mm) */
    /* adaptation (first seed only) */
    int has_adapt;
    double adapt_pre_mm;                      /* the evaluation just before the change */
    double adapt_post_mm;                     /* the first evaluation after the change */
    int n_adapt;
    int adapt_trials[EXP_MAX_ADAPT_POINTS];   /* trials after the change */
    double adapt_mean_mm[EXP_MAX_ADAPT_POINTS];
    double adapt_sd_mm[EXP_MAX_ADAPT_POINTS];
    int adapt_recovered_after;                /* trials after the change, -1 never */
    unsigned long adapt_fired;                /* updates the firmware's detector fired */
    unsigned long adapt_subs;                 /* corrective submovements' updates (learn.h) */
    int adapt_train_trials;                   /* training trials after the change */
    unsigned long adapt_updates;              /* map updates in them (with submovements') */
    double adapt_train_s;                     /* simulated s of that training */
    double adapt_floor_mm;                    /* oracle floor of the changed body (0: none) */
    double wall_s;
} exp_result_t;

/* The plant's description as the results file reports it (filled from the sim's plant). */
typedef struct {
    char file[EXP_PATH_MAX];                  /* "" default */
    double link_mm[DR_N_JOINTS];
    double head_mm[3];
    exp_xy_t rest_mm;
    exp_xy_t targets_mm[EXP_N_TARGETS];
    double pan_range_rad[2], tilt_range_rad[2];
    int gaze_map;                             /* the head's gaze map: 0 tuned, 1 learned */
    double servo_gain[DR_N_HEAD_AXES];        /* the head's calibration (plant) */
    int axis_sign[DR_N_HEAD_AXES];
    double camera_roll_deg;
} exp_plant_info_t;

/* Everything one run of devreach-experiment produced. */
typedef struct {
    exp_plant_info_t plant;
    int n_results;                            /* 1, 2 with --compare or --head both, 4 with both */
    exp_result_t results[EXP_MAX_RESULTS];
    double wall_s;
    int mode_can;                             /* 0 in-process, 1 --can */
} exp_run_t;

/* The paper's Table 1: trials 0, 51, 134: mean +- s.d. (mm). */
extern const int exp_paper_trials[3];
extern const double exp_paper_mean_mm[3];
extern const double exp_paper_sd_mm[3];

/* Write results.json into o->out. 0 or -1 (errno message on stderr). */
int exp_write_results_json(const exp_opts_t *o, const exp_run_t *r);
/* Write table.md (Table 1 beside the paper's figures, and the oracle floor). Also prints it on f
 * when f is not NULL. 0 or -1. */
int exp_write_table(const exp_opts_t *o, const exp_run_t *r, FILE *f);
/* Join dir and name into out (size EXP_PATH_MAX). 0 or -1 when too long. */
int exp_path(char *out, const char *dir, const char *name);
/* mkdir -p. 0 or -1. */
int exp_mkdirs(const char *dir);

/* ---- exp_progress.c ---- */

typedef struct {
    int enabled;
    long total, done;
    double t0;
    char label[64];
    int last_width;
} exp_progress_t;

/* Start a progress bar of `total` units (reaches) on stderr. */
void exp_progress_start(exp_progress_t *p, int enabled, long total);
/* Set the label and advance by `n` units; redraws at most every 1 %. */
void exp_progress_step(exp_progress_t *p, const char *label, long n);
/* Finish the bar (newline). */
void exp_progress_end(exp_progress_t *p);
/* Monotonic wall time in seconds. */
double exp_now_s(void);

/* ---- exp_run.c ---- */

/* Run the whole experiment in one process (lockstep). Fills *r. CSVs for the plots are written
 * into o->out. 0 on success, -1 with a message on stderr. */
int exp_run_inproc(const exp_opts_t *o, exp_run_t *r);
/* --can IFACE: exp_run_inproc's driver on the --can backend (exp_can.h): the same results. 0 or
 * -1 (clear error when the interface does not exist). */
int exp_run_can(const exp_opts_t *o, exp_run_t *r);

#endif
