/* learn.h: the learning procedure of section 3.3 as an event-driven state machine.
 *
 *   REST --TARGET fixation--> REACH: C = f^(q_target) + n (Eq. 15, train) or f^(q) (evaluate),
 *        ramped from the current C over reach_ramp_steps ticks (Eq. 11)
 *   REACH --settled (|qd_j| < settle_speed for settle_time_us after the ramp) or
 *        settle_timeout_us after the command--> LOOK_HAND, HAND gaze requested
 *   LOOK_HAND --HAND fixation--> map update at the hand's gaze with the C issued (Eq. 16, train
 *        only), trial record; or hand_timeout_us --> trial record without update
 *   --> RETURN: ramp to c_rest over return_ramp_steps, settle (or return_timeout_us)
 *   --> REST, TARGET gaze requested ("ready for the next target"; also once at start-up).
 * Track mode: every accepted TARGET fixation re-issues C = f^(q) at once (ramping from the
 * current C), no HAND request, no update (Figs. 12, 13). A mode change takes effect at the next
 * REST (from track: the arm first returns to rest). Idle: the arm is held disarmed at REST.
 *
 * Phases are dr_phase_t and modes dr_mode_t (firmware/core.h), stored as uint8_t here. */
#ifndef DR_LEARN_H
#define DR_LEARN_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"
#include "firmware/field.h"
#include "firmware/learn_rule.h"
#include "firmware/map.h"
#include "firmware/prng.h"
#include "firmware/ramp.h"
#include "hal/fixation.h"
#include "hal/telemetry.h"

#define DR_MAX_REFLEX 4

/* Fixation rejection codes (dr_core_on_fixation's negative returns). */
#define DR_EFIX_KIND (-40)       /* kind is neither TARGET nor HAND */
#define DR_EFIX_ORDER (-41)      /* seq not newer than the last accepted one */
#define DR_EFIX_STALE (-42)      /* t_us older than the last accepted fixation's */
#define DR_EFIX_RANGE (-43)      /* pan or tilt outside the map's ranges */
#define DR_EFIX_CONFIDENCE (-44) /* confidence outside [min_confidence, 1] */

/* The body-change detector (section 3.3's "adaptive to kinematic and dynamic changes").
 *
 * What it watches: the residual of every training update, the issued C against the map's
 * read-out f^(q_hand) at the hand's fixation before the update (what the spreading of
 * learn_rule.h uses; the firmware sees nothing else of the body), as the distance of their
 * equilibrium postures (Eq. 12): e = sum_j |q*_j(C) - q*_j(f^)| (rad, Q16), q*_j(C) =
 * sum_m eq_wq[j][m] C_m / sum_m eq_w[j][m] C_m (field.h's closed form, folded into per-primitive
 * weights by dr_learn_adapt_cfg_on from the field in force). Why postures and not C: Eq. 15's
 * noise moves C in all four dimensions, Eq. 12 sees two of them (sum(C) sets the stiffness and
 * the direction (1, 1, -1, -1) of the paper's table drives no joint), so the residual of C
 * itself is dominated by noise no map can predict; measured (forearm x 1.1 after 134 trials,
 * seeds 1-5), the direction residual sum_m |C_m/sum(C) - f^_m/sum(f^)| did not rise at all
 * (0.14 before and after), the posture residual rose 3x (median 5-8x). Its outliers (a reach
 * stopped short by friction, a hand seen at the edge of the map) are clipped at clip baselines
 * once the baseline is set. The test is a one-sided CUSUM on a slow baseline:
 *   x = min(e, clip b) after the first DR_LEARN_ADAPT_CLIP_AFTER residuals (e before: the
 *   baseline must exist; clipping through the warmup keeps the first trials' outliers out of
 *   the baseline, which would otherwise stay too high to see a 10 % longer upper arm)
 *   baseline  b += (x - b) / min(n, 2^slow_shift)  (a running mean first, then an EMA)
 *   after the warmup: S = max(0, S + x - ratio b); S > thresh b fires: s = 1, S = 0
 *   otherwise the boost decays: s -= s / 2^decay_shift per update
 *   this update's rates: lr_floor + s (boost_lr - lr_floor), spread_gain + s (boost_gain -
 *   spread_gain), applied to the cells the update touches (its cell and the neighbours it
 *   spreads to), and its kernel: sigma + s (boost_sigma - sigma), reach boost_radius while
 *   s >= 1/8 (a change of the body moves the whole map smoothly, so one residual says much
 *   about the cells around it: a wide kernel corrects the neighbourhood of the evaluation's
 *   targets from hands that land a few cells away, where Eq. 16 alone would wait for a hand
 *   in each cell; as s decays the kernel shrinks back to the map's and the map averages).
 *   (With the corrective submovements below, on in dr_learn_adapt_cfg_on, the samples come
 *   where the reaches go and the kernel is narrower again: boost 0.3, sigma 2, reach 4. What
 *   follows is why the wide kernel was chosen without them.)
 *   Why a moderate boost (0.5) over a wide kernel (sigma 4, reach 8 cells) and not a high one
 *   over a narrow kernel (0.9, sigma 3, reach 4, the first version): one hand-fixation sample
 *   is noisy (friction stops the hand short of C's equilibrium, the fixation has 0.5 deg of
 *   noise), and a gain of 0.9 copies that noise onto the whole kernel, so the errors at the
 *   evaluation's targets jumped between 3 and 30 mm from one evaluation to the next; holding
 *   the boost at 1 while the residual stayed high (tried) made that worse. The cells that
 *   stayed wrong were those the training hands rarely reach: after the head moved 5 cm the
 *   third target sits in the map's last pan column, with no hand within 2 cells in 50 trials
 *   and 4 within 4 cells (seed 1); a reach of 8 cells corrects them from hands further away,
 *   and a gain of 0.5 averages a few samples per cell (seeds 1-5, tools/bench/README.md).
 * Why one global level and not a rate per cell: a change of the body (a link, a mass, the
 * friction, the head) is global, so every cell the hand visits shows it at once, while one
 * cell is visited about once in a few hundred trials (32 x 32 map): a per-cell detector would
 * need many samples per cell to fire, and a per-cell rate would add a byte to the 14 persisted
 * bytes of each cell (and change the map file format). The global level costs 20 bytes of
 * state (and 12 for the residual's parts, below), O(1) work per update (a few multiplies and 6
 * divisions, spread over three ticks: DR_LEARN_ADAPT_PART_*; no new job step with spreading,
 * one more tick without) and raises the
 * rate only of the cells the updates touch, so cells away from the hand's path keep their
 * averages. ratio = 0: off (the firmware's default; then the learner is exactly
 * learn_rule.h's). */
#define DR_LEARN_ADAPT_CLIP_AFTER 16u

/* Where the residual's work goes (the control tick's budget, issue 18). e needs Eq. 12's
 * posture of the issued C and of the read-out f^ = C - res (dr_learn_adapt_posture: two 64-bit
 * quotients each, ~600 Cortex-M4 instructions for both), which in the tick finishing the update
 * job, on top of its last spreading step, took that tick to 1836 instructions (budget 1500).
 * Each half is computed as soon as its input exists, in a tick with room for it:
 *   q*(C): when the reach has settled (REACH -> LOOK_HAND, the HAND gaze requested; a training
 *   trial's first reach with the detector on), from the issued C clamped to [0, DR_MAP_C_MAX],
 *   which is the sample C the update job starts from (.cs): DR_LEARN_ADAPT_PART_QC;
 *   q*(f^) and e: in the first step of the update job that has .res (its Eq. 16 step, the step
 *   after its read-out finished) if that step does not finish the job: DR_LEARN_ADAPT_PART_E;
 *   the tick finishing the job only feeds e (dr_learn_adapt_feed). A part not computed yet
 *   there (an update without spreading, whose Eq. 16 step is its last) is computed then.
 * The values are those of dr_learn_adapt_residual(cs, clamp(cs - res)) bit for bit, and no tick
 * changes: only which tick does the arithmetic. To make room in the Eq. 16 step, the spreading
 * kernel's set-up (clearing its table, 1 / (2 sigma^2)) is the KERN stage's first step
 * (learn_rule.h). Measured (bench_target, local-linear with spreading, the detector fired): the
 * settle tick ~1,200 instructions, the Eq. 16 step ~1,360, the first kernel step ~1,440, the
 * last ~1,220; the session's worst tick (1,494) is a spreading step, as without the detector.
 * An update with no spreading at all (map spread_gain 0 and s = 0, or boost_gain 0) ends in its
 * Eq. 16 step: that tick computes q*(f^) and e, and the feed and the end of the fixation (the
 * return to rest or a submovement) come one tick later (DR_LEARN_JOB_FEED); in one tick they
 * took ~1,740 instructions (~1,990 before the split). Only such updates take the extra tick;
 * with spreading no tick moves. */
#define DR_LEARN_ADAPT_PART_NONE 0u /* nothing of the pending update's residual computed */
#define DR_LEARN_ADAPT_PART_QC 1u   /* q*(C) in adapt_qc_q16 / adapt_qc_ok */
#define DR_LEARN_ADAPT_PART_E 2u    /* e in adapt_e_q16 */

/* Corrective submovements after a detected change (sub_max > 0; off by default).
 *
 * Section 3.3 learns one sample per trial: a noisy reach to the target (Eq. 15), the eyes fixate
 * the hand, one running-average update at the hand's gaze (Eq. 16); "instead of correcting the
 * error by moving the arm, the direction of gaze is redirected to the end-effector" (section
 * 3.3), and the corrective gaze shift becomes unnecessary "unless kinematic changes occur". An
 * infant's reach is made of several movement units, a first reach and corrective submovements;
 * this departs from section 3.3 only after a detected change. While the detector's level
 * s is at least sub_min (a body change was detected and its boost has not decayed yet), a
 * training trial whose hand is fixated farther than sub_dist from the target's gaze (Euclidean in
 * (pan, tilt)) is followed, in the same trial, by up to sub_max corrective submovements:
 *   read the just-updated map at the target's gaze again (a read-out job, map.h), issue
 *   C = f^(q_target) + n with a new Eq. 15 draw, ramped from the C in force (Eq. 11), settle,
 *   fixate the hand (a HAND gaze request), update the map at the hand's gaze (Eq. 16 at this
 *   update's boosted rates, as the first reach's), and again while the hand is still farther
 *   than sub_dist and fewer than sub_max submovements were made.
 * Each submovement is one more sample near the target, within the trial: after a body change the
 * learner is data-starved (the training hands give ~0.25 samples per visited cell in 50 trials,
 * tools/bench/README.md), and a reach that missed is where the map is wrong. Only the trial's
 * first reach feeds the detector (its baseline and CUSUM are of one reach per trial to a random
 * target; a submovement's residual, read where the first reach's update just corrected the map,
 * is of another distribution); with sub_decay 0 the boost decays per trial as without
 * submovements, with sub_decay 1 a submovement's update decays it too (s -= s / 2^decay_shift),
 * so the boosted rates fall with the samples taken, as Eq. 16's 1/n_v does. The
 * update's tick pays only for the decision (O(1), two products); the next tick draws the noise
 * and starts the read-out job (DR_LEARN_JOB_SUB), whose steps run from the tick after, so no
 * tick does more than a TARGET fixation's. A trial emits one trial record, at its
 * end: the last movement that updated the map (its hand, C, cell), updated = 1 if any did; every
 * update emits its cell record; train_trials counts trials, adapt.subs the submovements' updates.
 * State: a count in dr_learn_t (1 byte, in padding) and adapt.subs (4 bytes).
 * Measured (bench_adapt, seeds 1-10, tools/bench/README.md): with the detector's kernel as it is
 * (boost 0.5, sigma 4, reach 8) two submovements per trial (sub_dist 0.01 rad) halve the error
 * 10 trials after a change but leave the plateau at 50 trials about where it was (5-7 mm): one
 * noisy sample spread at gain 0.5 over 8 cells is copied onto the whole neighbourhood, and more
 * such samples copy more noise. With submovements the samples come where the reaches go, so the
 * kernel need not be wide: with boost 0.3, sigma 2, reach 4 every change of the suite recovers
 * within 50 trials (seeds 1-5 and 1-10), while that kernel without submovements is much worse
 * (5.2-12.5 mm at 50 trials against 4.1-5.6 with them). The cost: ~2.7 updates and ~1.7 x the
 * simulated time per trial while the submovements run (the experiment's settings: 5.5-6.0 s a
 * trial against 3.4-3.6); per simulated second they are not better than more plain trials.
 * dr_learn_adapt_cfg_on (and devreach's learner in the experiment) sets them: 2 submovements at
 * sub_dist 0.01 rad with boost 0.3, sigma 2, reach 4; sub_max 0 keeps the learner exactly as
 * without them. They start only after the detector fires, so Table 1's 134 trials are the same
 * with or without them. */
#define DR_LEARN_SUB_MAX 15u

typedef struct {
    dr_q16_t ratio;        /* CUSUM reference, in baselines (Q16, in (1, 16]; 0 = off) */
    dr_q16_t thresh;       /* CUSUM threshold, in baselines (Q16, in (0, 1024]) */
    dr_q16_t clip;         /* a residual counts at most this many baselines (Q16, in
                              [ratio, 1024]; 0 = no clipping) */
    dr_q16_t boost_lr;     /* rate floor while fired (Q16, [0, 1]) */
    dr_q16_t boost_gain;   /* spreading gain while fired (Q16, [0, 1]) */
    dr_q16_t boost_sigma;  /* spreading kernel sigma while fired (cells, Q16, (0, 16]) */
    uint8_t boost_radius;  /* spreading reach while s >= 1/8 (cells, 0..DR_MAP_SPREAD_MAX_RADIUS) */
    uint8_t slow_shift;    /* baseline's EMA 2^-slow_shift (1..15) */
    uint8_t decay_shift;   /* boost decay 2^-decay_shift per update (1..15) */
    uint16_t warmup;       /* updates before the detector may fire (the map's first learning) */
    uint8_t sub_max;       /* corrective submovements per training trial at most (0 = off,
                              the default; 0..DR_LEARN_SUB_MAX) */
    uint8_t sub_decay;     /* 1: a submovement's update decays the boost s as a first reach's
                              does (s counts samples); 0: only first reaches do (s counts
                              trials) */
    dr_rad_q16_t sub_dist; /* a submovement follows a hand fixated farther than this from the
                              target's gaze (rad, Q16, Euclidean in (pan, tilt), (0, 1]) */
    dr_q16_t sub_min;      /* ... while the detector's level s is at least this (Q16, (0, 1]) */
    /* Eq. 12 folded per primitive (dr_learn_adapt_cfg_on): q*_j = sum_m eq_wq[j][m] C_m /
     * sum_m eq_w[j][m] C_m, eq_w = sum_{i on j} I_mi kappa_i (N m/rad), eq_wq = sum_{i on j}
     * I_mi kappa_i q0_i (N m), Q16 */
    int32_t eq_w[DR_N_JOINTS][DR_N_PRIMS];
    int32_t eq_wq[DR_N_JOINTS][DR_N_PRIMS];
} dr_learn_adapt_cfg_t;

/* The body-change detector's state (dr_learn_t.adapt). */
typedef struct {
    uint32_t n;            /* residuals seen (saturating) */
    int32_t cusum, slow;   /* S and b (Q16) */
    dr_q16_t boost;        /* s (Q16) */
    uint32_t fired;        /* times it fired */
    uint32_t subs;         /* corrective submovements' map updates (saturating) */
} dr_learn_adapt_t;

/* Learning configuration (const after start-up). Times in us, steps in control ticks. */
typedef struct {
    uint8_t mode;                    /* initial dr_mode_t (default DR_MODE_TRAIN) */
    dr_act_q16_t noise_amp;          /* Eq. 15 amplitude: n uniform in [-amp, amp] (0.1) */
    uint32_t reach_ramp_steps;       /* Eq. 11 n_steps of a reach (300: 300 ms at 1 kHz) */
    uint32_t return_ramp_steps;      /* n_steps of the return to rest (300) */
    dr_radps_q16_t settle_speed;     /* settled: every |qd_j| below this (0.05 rad/s) ... */
    uint32_t settle_time_us;         /* ... for this long (150 ms) */
    uint32_t settle_timeout_us;      /* give up settling a reach, from the command (2.5 s) */
    uint32_t return_timeout_us;      /* give up settling at rest, from the return (2.5 s) */
    uint32_t hand_timeout_us;        /* wait for the HAND fixation (1 s) */
    uint32_t target_rerequest_us;    /* repeat the TARGET request at REST (0 = never) */
    dr_act_q16_t c_rest[DR_N_PRIMS]; /* rest activation (posture near (200, 0) mm) */
    dr_q16_t min_confidence;         /* fixations below this are rejected (0) */
    uint8_t n_reflex;                /* ATNR reflex cells (3), 0..DR_MAX_REFLEX */
    uint16_t reflex_visits;          /* visit count given to a reflex cell (1) */
    dr_rad_q16_t reflex_pan[DR_MAX_REFLEX];  /* head posture of reflex k (rad) */
    dr_rad_q16_t reflex_tilt[DR_MAX_REFLEX];
    dr_act_q16_t reflex_c[DR_MAX_REFLEX][DR_N_PRIMS]; /* its activation vector */
    dr_learn_adapt_cfg_t adapt;      /* the body-change detector (off by default) */
} dr_learn_cfg_t;

/* Fixation counters. */
typedef struct {
    uint32_t accepted;      /* used by the learning loop */
    uint32_t ignored;       /* valid but not wanted in this phase */
    uint32_t rej_kind, rej_order, rej_stale, rej_range, rej_confidence;
} dr_fix_counters_t;

/* Learning-loop state. */
typedef struct {
    uint8_t mode;              /* dr_mode_t in force */
    uint8_t pending_mode;      /* dr_mode_t to apply at the next REST */
    uint8_t phase;             /* dr_phase_t */
    uint8_t calm;              /* 1 while every |qd| < settle_speed (after the ramp) */
    uint8_t settled;           /* the reach settled (1) or timed out (0) */
    uint8_t gaze_request;      /* to emit at the next tick: 0 or 1 + hal_gaze_kind_t */
    uint8_t have_seq;          /* a fixation was accepted before */
    uint8_t trial_pending;     /* .trial to emit at the next tick */
    uint8_t cell_pending;      /* .cell to emit at the next tick */
    uint8_t sub_count;         /* corrective submovements started in this trial */
    uint8_t adapt_part;        /* the pending update's detector residual so far (learn.h):
                                  DR_LEARN_ADAPT_PART_* */
    uint8_t adapt_qc_ok;       /* bit j: q*_j(C) of adapt_qc_q16 exists */
    dr_us_t now_us;            /* time of the last tick */
    dr_us_t t_phase_us;        /* when this phase began (command time in REACH) */
    dr_us_t t_calm_us;         /* when the arm became calm */
    dr_us_t t_request_us;      /* when the last gaze request was made */
    uint32_t duration_us;      /* command to settle of the last reach */
    uint32_t last_seq;         /* last accepted fixation's seq */
    dr_us_t last_fix_t_us;     /* and its t_us (sender's clock) */
    dr_act_q16_t c_issued[DR_N_PRIMS]; /* C = f^(q) + n of the reach */
    dr_rad_q16_t target_pan, target_tilt;
    uint32_t trials;           /* trial records emitted */
    uint32_t train_trials;     /* training trials completed (map updated) */
    dr_fix_counters_t fix;
    hal_trial_t trial;
    hal_map_cell_t cell;
    uint8_t job_kind;          /* DR_LEARN_JOB_*: the map job in progress */
    uint8_t job_fresh;         /* the job's first step ran in this tick's fixation */
    dr_act_q16_t job_noise[DR_N_PRIMS]; /* Eq. 15 noise of the pending issue */
    hal_fixation_t hand;       /* the HAND fixation of a pending update */
    dr_learn_adapt_t adapt;    /* the body-change detector */
    dr_rad_q16_t adapt_qc_q16[DR_N_JOINTS]; /* Eq. 12's q*_j(C) of the issued C (clamped) */
    int32_t adapt_e_q16;       /* the residual e of the pending update (rad, Q16) */
    union {
        dr_map_job_t read;            /* DR_LEARN_JOB_ISSUE: the TARGET's read-out */
        dr_learn_rule_job_t update;   /* DR_LEARN_JOB_UPDATE: the HAND's Eq. 16 update */
    } job;
} dr_learn_t;

/* Map jobs of the learning loop (dr_learn_service). A TARGET fixation starts a read-out job
 * (map.h) and an accepted HAND fixation in training an update job (learn_rule.h); the job's
 * first step runs at once, in the fixation's tick, so an O(1) read-out issues C = f^(q) + n at
 * once and an update without spreading is done at once. A job that needs more steps (the
 * local-linear read-out, an update with residual spreading) runs one step per following tick:
 * for the read-out the phase becomes REACH at once, the arm keeps its C until the job is done
 * (a few ticks), then C = f^(q) + n is issued and ramped as usual (settling and its timeout
 * count from then); for the update LOOK_HAND lasts until the map is updated, then the trial
 * record and the return to rest follow. In track mode a TARGET fixation during the job
 * restarts it. SAFE and the return to rest cancel a job. A local-linear read-out job takes ~19
 * ticks (dr_map_job_step's stages): in track mode, TARGET fixations must come less often than
 * that (under ~50 Hz at 1 kHz), or every one restarts the job and no C is issued. */
#define DR_LEARN_JOB_NONE 0u
#define DR_LEARN_JOB_ISSUE 1u  /* the TARGET's read-out */
#define DR_LEARN_JOB_UPDATE 2u /* the HAND's Eq. 16 update */
#define DR_LEARN_JOB_SUB 3u    /* a corrective submovement's start: its noise, its read-out job */
#define DR_LEARN_JOB_FEED 4u   /* the update done, its residual e computed: the detector's feed
                                  and the fixation's end next tick (an update without spreading
                                  with the detector on, learn.h) */

/* Defaults (see the fields). c_rest and the reflexes come from dr_field_direction of postures
 * in field.h's geometry: rest q = (-1.231, 2.462) rad; reflexes at head (pan, tilt) =
 * (0.278, -0.833), (0.664, -0.854), (1.026, -0.803) rad with arm postures at (350, 100),
 * (275, 215), (200, 330) mm, i.e. q = (-0.641, 1.838), (-0.286, 1.900), (0.154, 1.744) rad;
 * each direction is scaled so sum(C) = 1. Needs the field's configuration for that. */
void dr_learn_cfg_default(dr_learn_cfg_t *cfg, const dr_field_cfg_t *fcfg);

/* 0 if usable, else a negative DR_ECFG_* code (core_types.h). The reflex postures must lie in
 * the map's ranges; the detector's fields in their ranges (DR_ECFG_LEARN_ADAPT) when on. */
int dr_learn_cfg_check(const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg);

/* Phase REST, mode cfg->mode, the map emptied but for the reflex cells (section 3.1), the
 * ramp at c_rest, a TARGET gaze request pending. */
void dr_learn_init(dr_learn_t *l, const dr_learn_cfg_t *cfg, dr_map_t *map,
                   const dr_map_cfg_t *mcfg, dr_ramp_t *ramp);

/* Hand one fixation (validated here: kind, order, staleness, range, confidence; rejections are
 * counted). Returns 1 accepted, 0 ignored in this phase/mode, < 0 a DR_EFIX_* code. */
int dr_learn_on_fixation(dr_learn_t *l, dr_ramp_t *ramp, dr_map_t *map, dr_prng_t *prng,
                         const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg,
                         const hal_fixation_t *fix);

/* One control tick at now_us with joint speeds qd (rad/s): advances the ramp (Eq. 11), detects
 * settling and timeouts, moves between phases (a settled training reach with the detector on:
 * its C's half of the coming update's residual, DR_LEARN_ADAPT_PART_QC). Not called in SAFE. */
void dr_learn_step(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg, dr_us_t now_us,
                   const dr_radps_q16_t qd[DR_N_JOINTS]);

/* Advance the map job (if any: a read-out job or an update job) by one step at now_us (none in
 * the tick whose fixation ran the job's first step), and when it is done issue the reach's C
 * (ramp, REACH) or finish the HAND fixation (cell record; then a corrective submovement's
 * read-out, prng drawing its Eq. 15 noise, or the trial record and RETURN; an update's step
 * that produced its residual C - f^ and did not finish it computes the detector's read-out half,
 * DR_LEARN_ADAPT_PART_E; one that finished it without that half computes it and leaves the feed
 * and the fixation's end to the next call, DR_LEARN_JOB_FEED). Called once per control tick
 * before dr_learn_step; not in SAFE. */
void dr_learn_service(dr_learn_t *l, dr_ramp_t *ramp, dr_map_t *map, dr_prng_t *prng,
                      const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg, dr_us_t now_us);

/* Detector settings when turned on (dr_learn_cfg_default leaves ratio 0: off): corrective
 * submovements sub_max 2, sub_dist 0.01 rad (~5 mm at the workspace's ~0.5 m), sub_min 1/4,
 * sub_decay 0; ratio 1.25, thresh 3, clip 2.5, boost_lr 0.3, boost_gain 0.3, boost_sigma 2
 * cells, boost_radius 4 cells (issue 18's suite over seeds 1-10, tools/bench/README.md),
 * slow 2^-6, decay 2^-5, warmup 134 updates
 * (Table 1's training: the map must be learnt before its residual is a baseline; earlier, while
 * the map still improves fast, the residual's swings fire it for nothing), and Eq. 12's weights
 * from the field fcfg (the one in force: call it again after changing the field). Measured on
 * the posture residual (after 134 trials, replayed offline): it fires 3 updates after a 10 %
 * longer forearm (seeds 1-5), 7 after a 10 % longer upper arm (seed 1; ratio 1.5 never fired
 * there), and not once in 3 x 50 updates of an unchanged body (ratio 1.2: twice). */
void dr_learn_adapt_cfg_on(dr_learn_adapt_cfg_t *a, const dr_field_cfg_t *fcfg);

/* The detector's residual e = sum_j |q*_j(c) - q*_j(f)| (rad, Q16) of an issued C c against a
 * read-out f (activations, Q16; negatives count as 0), with Eq. 12's weights of a; a joint that
 * either C leaves without activation adds nothing. The same as
 * dr_learn_adapt_residual_of(qc, dr_learn_adapt_posture(a, c, qc), qf,
 * dr_learn_adapt_posture(a, f, qf)), bit for bit. */
int32_t dr_learn_adapt_residual(const dr_learn_adapt_cfg_t *a, const int32_t c[DR_N_PRIMS],
                                const int32_t f[DR_N_PRIMS]);

/* One half of the residual: Eq. 12's equilibrium posture of the activations c (Q16; negatives
 * count as 0) with a's weights, q_q16[j] = q*_j(c) = sum_m eq_wq[j][m] c_m / sum_m eq_w[j][m]
 * c_m (rad, Q16, saturated; the 64-bit quotient truncated towards 0, both sums divided by 2^16
 * first when the denominator reaches 2^32); returns the joints that have an equilibrium, bit j
 * set when sum_m eq_w[j][m] c_m > 0 (q_q16[j] = 0 otherwise). 2 x (8 products, a 64-bit
 * division): most of the residual's cost, so the learning loop computes the issued C's half
 * while the reach settles and the read-out's half in a step of the update job (learn.h). */
unsigned dr_learn_adapt_posture(const dr_learn_adapt_cfg_t *a, const int32_t c[DR_N_PRIMS],
                                dr_rad_q16_t q_q16[DR_N_JOINTS]);

/* The residual from its halves (dr_learn_adapt_posture of c and of f): e = sum over the joints j
 * set in both ok_c and ok_f of |qc_q16[j] - qf_q16[j]| (rad, Q16, saturated to 32 bits). */
int32_t dr_learn_adapt_residual_of(const dr_rad_q16_t qc_q16[DR_N_JOINTS], unsigned ok_c,
                                   const dr_rad_q16_t qf_q16[DR_N_JOINTS], unsigned ok_f);

/* The residual e (rad, Q16) of a finished update fed to the detector (x, b, S, s as above). */
void dr_learn_adapt_feed(dr_learn_adapt_t *st, const dr_learn_adapt_cfg_t *a, int32_t e);

/* One decay step of the boost without a residual: s -= ceil(s / 2^decay_shift) (a corrective
 * submovement's update with sub_decay 1). */
void dr_learn_adapt_decay(dr_learn_adapt_t *st, const dr_learn_adapt_cfg_t *a);

/* Request a mode change (dr_mode_t; unknown values are ignored). It is applied at the next
 * REST; in track mode the next dr_learn_step starts the return to rest. */
void dr_learn_set_mode(dr_learn_t *l, uint8_t mode);

/* Enter SAFE: the phase becomes DR_PHASE_SAFE, the ramp is zeroed (no activation). */
void dr_learn_enter_safe(dr_learn_t *l, dr_ramp_t *ramp);

/* Leave SAFE: ramp from zero to c_rest (RETURN), then REST with a TARGET request. */
void dr_learn_leave_safe(dr_learn_t *l, const dr_learn_cfg_t *cfg, dr_ramp_t *ramp);

#endif
