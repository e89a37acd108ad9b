/* learn.c: the learning procedure of section 3.3 (see learn.h for the state machine). */
#include "firmware/learn.h"

#include "firmware/core.h"

/* Out of line: the detector's residual parts, inlined into the learning loop's functions
 * (dr_learn_step runs every tick), cost those functions registers on every call. */
#if defined(__GNUC__)
#define LEARN_NOINLINE __attribute__((noinline))
#else
#define LEARN_NOINLINE
#endif

/* Head postures (rad) and arm postures (rad) of the default ATNR reflexes, and the rest
 * posture: see learn.h. */
#define LEARN_N_REFLEX_DEFAULT 3
DR_STATIC_ASSERT(DR_N_JOINTS == 2 && DR_N_HEAD_AXES == 2,
                 "learn.c: give the default postures one angle per joint and head axis");
static const dr_rad_q16_t k_reflex_head[LEARN_N_REFLEX_DEFAULT][DR_N_HEAD_AXES] = {
    {DR_Q16_RATIO(278, 1000), DR_Q16_RATIO(-833, 1000)},
    {DR_Q16_RATIO(664, 1000), DR_Q16_RATIO(-854, 1000)},
    {DR_Q16_RATIO(1026, 1000), DR_Q16_RATIO(-803, 1000)}};
static const dr_rad_q16_t k_reflex_arm[LEARN_N_REFLEX_DEFAULT][DR_N_JOINTS] = {
    {DR_Q16_RATIO(-641, 1000), DR_Q16_RATIO(1838, 1000)},
    {DR_Q16_RATIO(-286, 1000), DR_Q16_RATIO(1900, 1000)},
    {DR_Q16_RATIO(154, 1000), DR_Q16_RATIO(1744, 1000)}};
static const dr_rad_q16_t k_rest_arm[DR_N_JOINTS] = {DR_Q16_RATIO(-1231, 1000),
                                                    DR_Q16_RATIO(2462, 1000)};

/* Timings of learn.h; c_rest and reflexes from dr_field_direction (inverse of Eq. 12). */
void dr_learn_cfg_default(dr_learn_cfg_t *cfg, const dr_field_cfg_t *fcfg)
{
    cfg->mode = DR_MODE_TRAIN;
    cfg->noise_amp = DR_Q16_RATIO(1, 10);
    cfg->reach_ramp_steps = 300u;
    cfg->return_ramp_steps = 300u;
    cfg->settle_speed = DR_Q16_RATIO(5, 100);
    cfg->settle_time_us = 150000u;
    cfg->settle_timeout_us = 2500000u;
    cfg->return_timeout_us = 2500000u;
    cfg->hand_timeout_us = 1000000u;
    cfg->target_rerequest_us = 0u;
    cfg->min_confidence = 0;
    cfg->n_reflex = LEARN_N_REFLEX_DEFAULT;
    cfg->reflex_visits = 1;
    dr_learn_adapt_cfg_on(&cfg->adapt, fcfg);
    cfg->adapt.ratio = 0; /* off */
    if (dr_field_direction(cfg->c_rest, fcfg, k_rest_arm) != 0)
        for (int m = 0; m < DR_N_PRIMS; m++)
            cfg->c_rest[m] = DR_Q16_ONE / DR_N_PRIMS;
    for (int k = 0; k < DR_MAX_REFLEX; k++) {
        int kk = k < LEARN_N_REFLEX_DEFAULT ? k : LEARN_N_REFLEX_DEFAULT - 1;
        cfg->reflex_pan[k] = k_reflex_head[kk][0];
        cfg->reflex_tilt[k] = k_reflex_head[kk][1];
        if (dr_field_direction(cfg->reflex_c[k], fcfg, k_reflex_arm[kk]) != 0)
            for (int m = 0; m < DR_N_PRIMS; m++)
                cfg->reflex_c[k][m] = DR_Q16_ONE / DR_N_PRIMS;
    }
}

/* The detector's settings of learn.h; eq_w[j][m] = sum_{i on j} I_mi kappa_i, eq_wq[j][m] =
 * sum_{i on j} I_mi kappa_i q0_i (Eq. 12 per primitive). */
void dr_learn_adapt_cfg_on(dr_learn_adapt_cfg_t *a, const dr_field_cfg_t *fcfg)
{
    a->ratio = DR_Q16_RATIO(5, 4);
    a->thresh = 3 * DR_Q16_ONE;
    a->clip = DR_Q16_RATIO(5, 2);
    a->boost_lr = DR_Q16_RATIO(3, 10);
    a->boost_gain = DR_Q16_RATIO(3, 10);
    a->boost_sigma = 2 * DR_Q16_ONE;
    a->boost_radius = 4u;
    a->slow_shift = 6u;
    a->decay_shift = 5u;
    a->warmup = 134u;
    a->sub_max = 2u; /* corrective submovements (learn.h) */
    a->sub_decay = 0u;
    a->sub_dist = DR_Q16_RATIO(1, 100);
    a->sub_min = DR_Q16_ONE / 4;
    for (int j = 0; j < DR_N_JOINTS; j++)
        for (int m = 0; m < DR_N_PRIMS; m++) {
            int64_t w = 0, wq = 0;
            for (int i = 0; i < DR_N_ACTS; i++)
                if (fcfg->conn[m][i] && fcfg->act_joint[i] == j) {
                    w += fcfg->kappa[i];
                    wq += ((int64_t)fcfg->kappa[i] * fcfg->q0[i]) >> 16;
                }
            a->eq_w[j][m] = dr_sat32(w);
            a->eq_wq[j][m] = dr_sat32(wq);
        }
}

/* q*_j = sum_m wq_m c_m / sum_m w_m c_m (Eq. 12, Q16 rad); 0 with *ok = 0 if sum w c <= 0. */
static int32_t learn_adapt_eq(const int32_t w[DR_N_PRIMS], const int32_t wq[DR_N_PRIMS],
                              const int32_t c[DR_N_PRIMS], int *ok)
{
    int64_t num = 0, den = 0;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        int32_t cm = c[m] > 0 ? c[m] : 0;
        num += (int64_t)wq[m] * cm;
        den += (int64_t)w[m] * cm;
    }
    *ok = den > 0;
    if (den >= ((int64_t)1 << 32)) { /* large stiffnesses: keep num * 2^16 in 64 bits */
        num /= 65536;
        den /= 65536;
    }
    return den > 0 ? dr_sat32(num * 65536 / den) : 0;
}

/* q_j = q*_j(c) per joint (learn_adapt_eq); bit j set when joint j has an equilibrium. */
unsigned dr_learn_adapt_posture(const dr_learn_adapt_cfg_t *a, const int32_t c[DR_N_PRIMS],
                                dr_rad_q16_t q_q16[DR_N_JOINTS])
{
    unsigned ok = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        int okj;
        q_q16[j] = learn_adapt_eq(a->eq_w[j], a->eq_wq[j], c, &okj);
        ok |= (unsigned)(okj != 0) << j;
    }
    return ok;
}

/* e = sum_{j in ok_c and ok_f} |qc_j - qf_j|. */
int32_t dr_learn_adapt_residual_of(const dr_rad_q16_t qc_q16[DR_N_JOINTS], unsigned ok_c,
                                   const dr_rad_q16_t qf_q16[DR_N_JOINTS], unsigned ok_f)
{
    int64_t e = 0;
    unsigned ok = ok_c & ok_f;
    for (int j = 0; j < DR_N_JOINTS; j++)
        if (ok & (1u << j)) {
            int64_t d = (int64_t)qc_q16[j] - qf_q16[j];
            e += d >= 0 ? d : -d;
        }
    return dr_sat32(e);
}

/* e = sum_j |q*_j(c) - q*_j(f)| (Eq. 12's postures, learn.h): its two halves. */
int32_t dr_learn_adapt_residual(const dr_learn_adapt_cfg_t *a, const int32_t c[DR_N_PRIMS],
                                const int32_t f[DR_N_PRIMS])
{
    dr_rad_q16_t qc[DR_N_JOINTS], qf[DR_N_JOINTS];
    unsigned okc = dr_learn_adapt_posture(a, c, qc);
    unsigned okf = dr_learn_adapt_posture(a, f, qf);
    return dr_learn_adapt_residual_of(qc, okc, qf, okf);
}

/* x = min(e, clip b) once b has DR_LEARN_ADAPT_CLIP_AFTER residuals; b += (x - b) / min(n, 2^slow) (a running mean first);
 * after the warmup S = max(0, S + x - ratio b), and S > thresh b fires: s = 1, S = 0; else
 * s -= s / 2^decay (learn.h). */
void dr_learn_adapt_feed(dr_learn_adapt_t *st, const dr_learn_adapt_cfg_t *a, int32_t e)
{
    if (a->ratio <= 0)
        return;
    e = dr_clamp32(e, 0, 64 * DR_Q16_ONE);
    if (st->n < 0xFFFFFFFFu)
        st->n++;
    int armed = st->n > a->warmup;
    if (st->n > DR_LEARN_ADAPT_CLIP_AFTER && a->clip > 0) {
        int64_t lim = ((int64_t)a->clip * st->slow) >> 16;
        if (e > lim)
            e = (int32_t)lim;
    }
    uint32_t slow_n = 1u << a->slow_shift;
    int32_t n = (int32_t)(st->n < slow_n ? st->n : slow_n);
    int32_t ds = e - st->slow;
    st->slow += (ds >= 0 ? ds + n / 2 : ds - n / 2) / n;
    int fire = 0;
    if (armed) {
        int64_t k = ((int64_t)a->ratio * st->slow) >> 16;
        int64_t cs = (int64_t)st->cusum + e - k;
        st->cusum = cs > 0 ? dr_sat32(cs) : 0;
        fire = ((int64_t)st->cusum << 16) > (int64_t)a->thresh * st->slow;
    }
    if (fire) {
        st->boost = DR_Q16_ONE;
        st->cusum = 0;
        st->fired++;
    } else {
        dr_learn_adapt_decay(st, a);
    }
}

/* s -= ceil(s / 2^decay). */
void dr_learn_adapt_decay(dr_learn_adapt_t *st, const dr_learn_adapt_cfg_t *a)
{
    st->boost -= (st->boost + (1 << a->decay_shift) - 1) >> a->decay_shift;
}

/* The issued C's half of the pending update's residual (learn.h, DR_LEARN_ADAPT_PART_QC):
 * q*(cs), cs = C clamped to [0, DR_MAP_C_MAX] as the update job clamps its sample. */
LEARN_NOINLINE static void learn_adapt_qc(dr_learn_t *l, const dr_learn_adapt_cfg_t *a,
                                          const int32_t c[DR_N_PRIMS])
{
    int32_t cs[DR_N_PRIMS];
    for (int m = 0; m < DR_N_PRIMS; m++)
        cs[m] = dr_clamp32(c[m], 0, DR_MAP_C_MAX);
    l->adapt_qc_ok = (uint8_t)dr_learn_adapt_posture(a, cs, l->adapt_qc_q16);
    l->adapt_part = DR_LEARN_ADAPT_PART_QC;
}

/* The read-out's half and e (DR_LEARN_ADAPT_PART_E): f = clamp(cs - res) = the read-out at
 * the hand's gaze before the update, e against q*(cs) (computed first if it is not yet). */
static void learn_adapt_e(dr_learn_t *l, const dr_learn_adapt_cfg_t *a)
{
    const dr_learn_rule_job_t *job = &l->job.update;
    if (l->adapt_part != DR_LEARN_ADAPT_PART_QC)
        learn_adapt_qc(l, a, job->cs);
    int32_t f[DR_N_PRIMS];
    dr_rad_q16_t qf[DR_N_JOINTS];
    for (int m = 0; m < DR_N_PRIMS; m++)
        f[m] = dr_clamp32(job->cs[m] - job->res[m], 0, DR_MAP_C_MAX);
    unsigned okf = dr_learn_adapt_posture(a, f, qf);
    l->adapt_e_q16 = dr_learn_adapt_residual_of(l->adapt_qc_q16, l->adapt_qc_ok, qf, okf);
    l->adapt_part = DR_LEARN_ADAPT_PART_E;
}

/* The detector's residual of a finished update (learn.h): the issued C (clamped) against
 * f = C - res, the read-out at the hand's gaze before the update = dr_learn_adapt_residual(cs,
 * f); the parts the earlier ticks computed are used. */
static int32_t learn_adapt_residual(dr_learn_t *l, const dr_learn_adapt_cfg_t *a)
{
    if (l->adapt_part != DR_LEARN_ADAPT_PART_E)
        learn_adapt_e(l, a);
    l->adapt_part = DR_LEARN_ADAPT_PART_NONE;
    return l->adapt_e_q16;
}

/* The detector after a finished update with a residual (learn.h): the trial's first reach
 * feeds it, a submovement's update decays its level with sub_decay. */
LEARN_NOINLINE static void learn_adapt_update(dr_learn_t *l, const dr_learn_adapt_cfg_t *a)
{
    if (l->sub_count == 0)
        dr_learn_adapt_feed(&l->adapt, a, learn_adapt_residual(l, a));
    else if (a->sub_decay)
        dr_learn_adapt_decay(&l->adapt, a);
}

/* This update's rate: base + s (boosted - base), Q16. */
static dr_q16_t learn_adapt_rate(dr_q16_t base, dr_q16_t boosted, dr_q16_t s)
{
    if (boosted <= base)
        return base;
    return base + (dr_q16_t)(((int64_t)(boosted - base) * s) >> 16);
}

/* 0 if every c_m in [0, 1] and sum > 0. */
static int learn_act_ok(const dr_act_q16_t c[DR_N_PRIMS])
{
    int64_t s = 0;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        if (c[m] < 0 || c[m] > DR_ACT_Q16_ONE)
            return 0;
        s += c[m];
    }
    return s > 0;
}

/* Mode, noise, ramp steps, timings, activations in [0, 1], reflexes inside the map. */
int dr_learn_cfg_check(const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg)
{
    if (!cfg || !mcfg)
        return DR_ECFG_NULL;
    if (cfg->mode > DR_MODE_IDLE)
        return DR_ECFG_LEARN_MODE;
    if (cfg->noise_amp < 0 || cfg->noise_amp > DR_ACT_Q16_ONE)
        return DR_ECFG_LEARN_NOISE;
    if (cfg->reach_ramp_steps == 0u || cfg->reach_ramp_steps > 1000000u ||
        cfg->return_ramp_steps == 0u || cfg->return_ramp_steps > 1000000u)
        return DR_ECFG_LEARN_RAMP;
    if (cfg->settle_speed <= 0 || cfg->settle_time_us == 0u || cfg->settle_timeout_us == 0u ||
        cfg->return_timeout_us == 0u || cfg->hand_timeout_us == 0u ||
        cfg->settle_time_us >= cfg->settle_timeout_us ||
        cfg->settle_timeout_us > 0x7FFFFFFFu || cfg->return_timeout_us > 0x7FFFFFFFu ||
        cfg->hand_timeout_us > 0x7FFFFFFFu || cfg->target_rerequest_us > 0x7FFFFFFFu)
        return DR_ECFG_LEARN_TIMING;
    if (cfg->min_confidence < 0 || cfg->min_confidence > DR_Q16_ONE)
        return DR_ECFG_LEARN_CONFIDENCE;
    if (!learn_act_ok(cfg->c_rest))
        return DR_ECFG_LEARN_ACT;
    if (cfg->n_reflex > DR_MAX_REFLEX)
        return DR_ECFG_LEARN_REFLEX;
    if (cfg->adapt.ratio < 0 ||
        (cfg->adapt.ratio > 0 &&
         (cfg->adapt.ratio <= DR_Q16_ONE || cfg->adapt.ratio > 16 * DR_Q16_ONE ||
          cfg->adapt.thresh <= 0 || cfg->adapt.thresh > 1024 * DR_Q16_ONE ||
          cfg->adapt.clip < 0 || cfg->adapt.clip > 1024 * DR_Q16_ONE ||
          (cfg->adapt.clip > 0 && cfg->adapt.clip < cfg->adapt.ratio) ||
          cfg->adapt.boost_lr < 0 || cfg->adapt.boost_lr > DR_Q16_ONE ||
          cfg->adapt.boost_gain < 0 || cfg->adapt.boost_gain > DR_Q16_ONE ||
          cfg->adapt.boost_sigma <= 0 || cfg->adapt.boost_sigma > 16 * DR_Q16_ONE ||
          cfg->adapt.boost_radius > DR_MAP_SPREAD_MAX_RADIUS ||
          cfg->adapt.slow_shift < 1u || cfg->adapt.slow_shift > 15u ||
          cfg->adapt.decay_shift < 1u ||
          cfg->adapt.decay_shift > 15u || cfg->adapt.sub_max > DR_LEARN_SUB_MAX ||
          cfg->adapt.sub_decay > 1u ||
          (cfg->adapt.sub_max > 0u &&
           (cfg->adapt.sub_dist <= 0 || cfg->adapt.sub_dist > DR_Q16_ONE ||
            cfg->adapt.sub_min <= 0 || cfg->adapt.sub_min > DR_Q16_ONE)))))
        return DR_ECFG_LEARN_ADAPT;
    for (int k = 0; k < cfg->n_reflex; k++) {
        if (!learn_act_ok(cfg->reflex_c[k]))
            return DR_ECFG_LEARN_ACT;
        if (dr_map_index(mcfg, cfg->reflex_pan[k], cfg->reflex_tilt[k]) < 0)
            return DR_ECFG_LEARN_REFLEX;
    }
    return 0;
}

/* Map emptied but for the reflex cells (section 3.1); C = c_rest; REST; TARGET requested. */
void dr_learn_init(dr_learn_t *l, const dr_learn_cfg_t *cfg, dr_map_t *map,
                   const dr_map_cfg_t *mcfg, dr_ramp_t *ramp)
{
    dr_map_reset(map, mcfg);
    for (int k = 0; k < cfg->n_reflex && k < DR_MAX_REFLEX; k++) {
        int idx = dr_map_index(mcfg, cfg->reflex_pan[k], cfg->reflex_tilt[k]);
        if (idx >= 0)
            (void)dr_map_set(map, mcfg, (uint16_t)idx, cfg->reflex_c[k], cfg->reflex_visits);
    }
    dr_ramp_reset(ramp, cfg->c_rest);
    l->mode = cfg->mode;
    l->pending_mode = cfg->mode;
    l->phase = DR_PHASE_REST;
    l->calm = 0;
    l->settled = 0;
    l->gaze_request = (uint8_t)(1 + HAL_GAZE_TARGET);
    l->have_seq = 0;
    l->trial_pending = 0;
    l->cell_pending = 0;
    l->sub_count = 0;
    l->adapt_part = DR_LEARN_ADAPT_PART_NONE;
    l->adapt_qc_ok = 0;
    for (int j = 0; j < DR_N_JOINTS; j++)
        l->adapt_qc_q16[j] = 0;
    l->adapt_e_q16 = 0;
    l->now_us = 0;
    l->t_phase_us = 0;
    l->t_calm_us = 0;
    l->t_request_us = 0;
    l->duration_us = 0;
    l->last_seq = 0;
    l->last_fix_t_us = 0;
    for (int m = 0; m < DR_N_PRIMS; m++)
        l->c_issued[m] = 0;
    l->target_pan = l->target_tilt = 0;
    l->trials = 0;
    l->train_trials = 0;
    l->fix.accepted = l->fix.ignored = 0;
    l->fix.rej_kind = l->fix.rej_order = l->fix.rej_stale = 0;
    l->fix.rej_range = l->fix.rej_confidence = 0;
    l->job_kind = DR_LEARN_JOB_NONE;
    l->job_fresh = 0;
    l->job.read.stage = DR_MAP_JOB_IDLE;
    l->adapt.n = 0;
    l->adapt.cusum = l->adapt.slow = 0;
    l->adapt.boost = 0;
    l->adapt.fired = 0;
    l->adapt.subs = 0;
}

/* Enter a phase at the last tick's time. */
static void learn_enter(dr_learn_t *l, uint8_t phase)
{
    l->phase = phase;
    l->t_phase_us = l->now_us;
    l->calm = 0;
}

/* Gaze request 1 + kind for the next tick. */
static void learn_request(dr_learn_t *l, uint8_t kind)
{
    l->gaze_request = (uint8_t)(1 + kind);
    l->t_request_us = l->now_us;
}

/* C = clamp(f + n, 0, 1) (Eq. 15), ramped from the current C (Eq. 11); phase REACH from now. */
static inline void learn_issue_c(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg,
                                 const dr_act_q16_t f[DR_N_PRIMS],
                                 const dr_act_q16_t n[DR_N_PRIMS])
{
    for (int m = 0; m < DR_N_PRIMS; m++) { /* = clamp(dr_q16_add(f, n), 0, 1), one clamp */
        int64_t v = (int64_t)f[m] + n[m];
        l->c_issued[m] = v < 0 ? 0 : (v > DR_ACT_Q16_ONE ? DR_ACT_Q16_ONE : (dr_act_q16_t)v);
    }
    dr_ramp_start(ramp, l->c_issued, cfg->reach_ramp_steps);
    learn_enter(l, DR_PHASE_REACH);
}

/* Trial record's contents of the movement that just ended (section 3.3 steps 2-5), not emitted. */
static void learn_trial_fill(dr_learn_t *l, const hal_fixation_t *hand, int cell,
                             uint16_t visits)
{
    hal_trial_t *t = &l->trial;
    t->mode = l->mode;
    t->settled = l->settled;
    t->updated = (uint8_t)(cell >= 0);
    t->target_pan = l->target_pan;
    t->target_tilt = l->target_tilt;
    t->hand_pan = hand ? hand->pan : 0;
    t->hand_tilt = hand ? hand->tilt : 0;
    for (int m = 0; m < DR_N_PRIMS; m++)
        t->c_issued[m] = l->c_issued[m];
    t->cell = cell >= 0 ? (uint16_t)cell : (uint16_t)0xFFFFu;
    t->cell_visits = cell >= 0 ? visits : 0;
    t->duration_us = l->duration_us;
}

/* Emit the trial record filled (learn_trial_fill) at the next tick, numbered, at now. */
static void learn_trial_emit(dr_learn_t *l)
{
    l->trial.t_us = l->now_us;
    l->trial.trial = ++l->trials;
    l->trial_pending = 1;
}

/* Trial record of the reach that just ended (section 3.3 steps 2-5). A trial with corrective
 * submovements whose last movement did not update the map (cell < 0) reports the last one that
 * did (its record filled then, learn.h). */
static void learn_trial(dr_learn_t *l, const hal_fixation_t *hand, int cell, uint16_t visits)
{
    if (cell >= 0 || l->sub_count == 0)
        learn_trial_fill(l, hand, cell, visits);
    learn_trial_emit(l);
}

/* Section 3.3 step 6: ramp to c_rest (Eq. 11), phase RETURN. */
static void learn_start_return(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg)
{
    l->job_kind = DR_LEARN_JOB_NONE;
    l->sub_count = 0;
    dr_ramp_start(ramp, cfg->c_rest, cfg->return_ramp_steps);
    learn_enter(l, DR_PHASE_RETURN);
}

/* A movement's map update at cell (< 0: none): its cell record; the trial's first update counts
 * in train_trials, a corrective submovement's in adapt.subs. Returns the cell's visits. */
static uint16_t learn_cell_done(dr_learn_t *l, const dr_map_t *map, int cell)
{
    if (cell < 0)
        return 0;
    const dr_map_cell_t *mc = &map->cell[cell];
    uint16_t visits = mc->visits;
    l->cell.index = (uint16_t)cell;
    l->cell.visits = visits;
    dr_map_cell_c(l->cell.c, mc);
    l->cell_pending = 1;
    if (l->sub_count == 0)
        l->train_trials++;
    else if (l->adapt.subs < 0xFFFFFFFFu)
        l->adapt.subs++;
    return visits;
}

/* The HAND fixation handled, the map updated at cell (< 0: no update): cell record, trial
 * record (section 3.3 step 5), return to rest. */
static void learn_hand_done(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg,
                            const dr_map_t *map, const hal_fixation_t *fix, int cell)
{
    uint16_t visits = learn_cell_done(l, map, cell);
    learn_trial(l, fix, cell, visits);
    learn_start_return(l, ramp, cfg);
}

/* A corrective submovement after this update (learn.h): submovements on, training, the map
 * updated at cell, fewer than sub_max made in this trial, the detector's level s >= sub_min and
 * the hand's gaze farther than sub_dist from the target's: |hand - target|^2 > sub_dist^2. */
static int learn_sub_wanted(const dr_learn_t *l, const dr_learn_cfg_t *cfg,
                            const hal_fixation_t *hand, int cell)
{
    const dr_learn_adapt_cfg_t *a = &cfg->adapt;
    if (a->ratio <= 0 || a->sub_max == 0u || cell < 0 || l->mode != DR_MODE_TRAIN ||
        l->sub_count >= a->sub_max || l->adapt.boost < a->sub_min)
        return 0;
    int64_t dp = (int64_t)hand->pan - l->target_pan, dt = (int64_t)hand->tilt - l->target_tilt;
    return dp * dp + dt * dt > (int64_t)a->sub_dist * a->sub_dist;
}

/* Start a corrective submovement: phase REACH, a DR_LEARN_JOB_SUB job whose first step (the
 * next tick's dr_learn_service; in_fix: the update finished in this tick's fixation, whose
 * service is skipped) draws the Eq. 15 noise and starts the read-out job at the target's gaze,
 * stepped from the tick after (C issued when it is done). The update's own tick pays only for
 * the decision. */
static void learn_sub_start(dr_learn_t *l, int in_fix)
{
    l->sub_count++;
    l->job_kind = DR_LEARN_JOB_SUB;
    l->job_fresh = (uint8_t)in_fix;
    learn_enter(l, DR_PHASE_REACH);
}

/* The TARGET's read-out job is done: C = f^(q) + n issued (f = c_rest if the read-out failed). */
static void learn_issue_done(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg)
{
    l->job_kind = DR_LEARN_JOB_NONE;
    if (l->job.read.rc < 0)
        for (int m = 0; m < DR_N_PRIMS; m++)
            l->job.read.c[m] = cfg->c_rest[m];
    learn_issue_c(l, ramp, cfg, l->job.read.c, l->job_noise);
}

/* The HAND's update job is done: the end of the HAND fixation hand (the trial's first reach
 * feeds the detector); then a corrective submovement or the trial's end. in_fix: the job
 * finished in this tick's fixation. */
static void learn_update_done(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg,
                              const dr_map_t *map, const hal_fixation_t *hand, int in_fix)
{
    l->job_kind = DR_LEARN_JOB_NONE;
    int cell = l->job.update.rc;
    if (cfg->adapt.ratio > 0 && l->job.update.spread)
        learn_adapt_update(l, &cfg->adapt);
    if (learn_sub_wanted(l, cfg, hand, cell)) {
        uint16_t visits = learn_cell_done(l, map, cell);
        learn_trial_fill(l, hand, cell, visits);
        learn_sub_start(l, in_fix);
        return;
    }
    learn_hand_done(l, ramp, cfg, map, hand, cell);
}

/* The HAND's update job has just finished in a tick after its fixation (the fixation l->hand).
 * If the detector is to be fed a residual not computed yet (an update whose Eq. 16 step was its
 * last: no spreading), its read-out half and e are computed now and the feed and the end of the
 * fixation wait for the next tick (DR_LEARN_JOB_FEED, learn.h): that work in one tick with the
 * Eq. 16 step would exceed the control tick's budget. Otherwise learn_update_done now. (With
 * the detector on, the update's read-out takes at least two steps, so a job that feeds it never
 * finishes in its fixation's tick.) */
static void learn_update_finished(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg,
                                  const dr_map_t *map)
{
    if (cfg->adapt.ratio > 0 && l->job.update.spread && l->sub_count == 0 &&
        l->adapt_part != DR_LEARN_ADAPT_PART_E) {
        learn_adapt_e(l, &cfg->adapt);
        l->job_kind = DR_LEARN_JOB_FEED;
        return;
    }
    learn_update_done(l, ramp, cfg, map, &l->hand, 0);
}

/* A job's later steps, one per tick (its first ran in the fixation's tick). */
void dr_learn_service(dr_learn_t *l, dr_ramp_t *ramp, dr_map_t *map, dr_prng_t *prng,
                      const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg, dr_us_t now_us)
{
    if (l->job_kind == DR_LEARN_JOB_NONE)
        return;
    l->now_us = now_us;
    if (l->job_fresh) { /* this tick's fixation already ran a step */
        l->job_fresh = 0;
        return;
    }
    if (l->job_kind == DR_LEARN_JOB_SUB) { /* a submovement: its noise, its read-out job */
        dr_prng_noise(l->job_noise, prng, cfg->noise_amp);
        dr_map_job_start(&l->job.read, mcfg, l->target_pan, l->target_tilt, mcfg->readout);
        l->job_kind = DR_LEARN_JOB_ISSUE;
    } else if (l->job_kind == DR_LEARN_JOB_ISSUE) {
        if (dr_map_job_step(&l->job.read, map, mcfg))
            learn_issue_done(l, ramp, cfg);
    } else if (l->job_kind == DR_LEARN_JOB_FEED) {
        learn_update_done(l, ramp, cfg, map, &l->hand, 0);
    } else if (dr_learn_rule_job_step(&l->job.update, map, mcfg)) {
        learn_update_finished(l, ramp, cfg, map);
    } else if (l->adapt_part == DR_LEARN_ADAPT_PART_QC && l->job.update.spread) {
        learn_adapt_e(l, &cfg->adapt); /* the residual's read-out half, off the last tick */
    }
}

/* C = f^(q) + n (Eq. 15) for a TARGET fixation through a read-out job: its first step now (an
 * O(1) read-out issues C at once), else REACH at once and C issued when the job is done. */
static void learn_issue(dr_learn_t *l, dr_ramp_t *ramp, const dr_map_t *map, dr_prng_t *prng,
                        const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg,
                        const hal_fixation_t *fix, int noisy)
{
    l->target_pan = fix->pan;
    l->target_tilt = fix->tilt;
    if (noisy)
        dr_prng_noise(l->job_noise, prng, cfg->noise_amp);
    else
        for (int m = 0; m < DR_N_PRIMS; m++)
            l->job_noise[m] = 0;
    dr_map_job_start(&l->job.read, mcfg, fix->pan, fix->tilt, mcfg->readout);
    if (dr_map_job_step(&l->job.read, map, mcfg)) {
        learn_issue_done(l, ramp, cfg);
        return;
    }
    l->job_kind = DR_LEARN_JOB_ISSUE;
    l->job_fresh = 1;
    learn_enter(l, DR_PHASE_REACH);
}

/* Validation: kind, order, staleness, confidence, range (counted). */
static int learn_validate(dr_learn_t *l, const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg,
                          const hal_fixation_t *fix)
{
    if (fix->kind != HAL_FIX_TARGET && fix->kind != HAL_FIX_HAND) {
        l->fix.rej_kind++;
        return DR_EFIX_KIND;
    }
    if (l->have_seq && (int32_t)(fix->seq - l->last_seq) <= 0) {
        l->fix.rej_order++;
        return DR_EFIX_ORDER;
    }
    if (l->have_seq && (int32_t)(fix->t_us - l->last_fix_t_us) < 0) {
        l->fix.rej_stale++;
        return DR_EFIX_STALE;
    }
    if (fix->confidence < cfg->min_confidence || fix->confidence > DR_Q16_ONE) {
        l->fix.rej_confidence++;
        return DR_EFIX_CONFIDENCE;
    }
    if (fix->pan < mcfg->pan_min || fix->pan > mcfg->pan_max || fix->tilt < mcfg->tilt_min ||
        fix->tilt > mcfg->tilt_max) { /* = dr_map_index(...) < 0, without the division */
        l->fix.rej_range++;
        return DR_EFIX_RANGE;
    }
    l->have_seq = 1;
    l->last_seq = fix->seq;
    l->last_fix_t_us = fix->t_us;
    return 0;
}

/* TARGET: C = f^(q) + n (Eq. 15) ramped (Eq. 11); HAND: Eq. 16 at the hand's gaze. */
int dr_learn_on_fixation(dr_learn_t *l, dr_ramp_t *ramp, dr_map_t *map, dr_prng_t *prng,
                         const dr_learn_cfg_t *cfg, const dr_map_cfg_t *mcfg,
                         const hal_fixation_t *fix)
{
    int rc = learn_validate(l, cfg, mcfg, fix);
    if (rc < 0)
        return rc;
    int used = 0;
    if (l->phase == DR_PHASE_REST)
        l->mode = l->pending_mode;
    if (l->phase == DR_PHASE_SAFE || l->mode == DR_MODE_IDLE) {
        used = 0;
    } else if (fix->kind == HAL_FIX_TARGET) {
        if (l->mode == DR_MODE_TRACK && l->pending_mode == DR_MODE_TRACK &&
            (l->phase == DR_PHASE_REST || l->phase == DR_PHASE_REACH)) {
            learn_issue(l, ramp, map, prng, cfg, mcfg, fix, 0);
            used = 1;
        } else if (l->mode != DR_MODE_TRACK && l->phase == DR_PHASE_REST) {
            learn_issue(l, ramp, map, prng, cfg, mcfg, fix, l->mode == DR_MODE_TRAIN);
            used = 1;
        }
    } else if (l->phase == DR_PHASE_LOOK_HAND && l->job_kind == DR_LEARN_JOB_NONE) {
        if (l->mode == DR_MODE_TRAIN) {
            /* Eq. 16 through an update job: its first step now (all of it without spreading) */
            if (cfg->adapt.ratio > 0) /* the detector's level raises this update's rates */
                dr_learn_rule_job_start_rates(
                    &l->job.update, map, mcfg, fix->pan, fix->tilt, l->c_issued,
                    learn_adapt_rate(mcfg->lr_floor, cfg->adapt.boost_lr, l->adapt.boost),
                    learn_adapt_rate(mcfg->spread_gain, cfg->adapt.boost_gain, l->adapt.boost),
                    learn_adapt_rate(mcfg->spread_sigma, cfg->adapt.boost_sigma, l->adapt.boost),
                    l->adapt.boost >= DR_Q16_ONE / 8 && cfg->adapt.boost_radius > mcfg->spread_radius
                        ? cfg->adapt.boost_radius
                        : mcfg->spread_radius,
                    1);
            else
                dr_learn_rule_job_start(&l->job.update, map, mcfg, fix->pan, fix->tilt,
                                        l->c_issued);
            if (dr_learn_rule_job_step(&l->job.update, map, mcfg)) {
                /* (with the detector on its read-out takes a step more: not done here) */
                learn_update_done(l, ramp, cfg, map, fix, 1);
            } else {
                l->job_kind = DR_LEARN_JOB_UPDATE;
                l->job_fresh = 1;
                l->hand = *fix;
            }
        } else {
            learn_hand_done(l, ramp, cfg, map, fix, -1);
        }
        used = 1;
    }
    if (used)
        l->fix.accepted++;
    else
        l->fix.ignored++;
    return used;
}

/* all |qd_j| < settle_speed */
static int learn_calm_now(const dr_learn_cfg_t *cfg, const dr_radps_q16_t qd[DR_N_JOINTS])
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        if (dr_abs32(qd[j]) >= cfg->settle_speed)
            return 0;
    return 1;
}

/* Settled: ramp done and calm for settle_time_us (tracks l->calm / t_calm_us). */
static int learn_settled(dr_learn_t *l, const dr_ramp_t *ramp, const dr_learn_cfg_t *cfg,
                         const dr_radps_q16_t qd[DR_N_JOINTS])
{
    if (!dr_ramp_done(ramp) || !learn_calm_now(cfg, qd)) {
        l->calm = 0;
        return 0;
    }
    if (!l->calm) {
        l->calm = 1;
        l->t_calm_us = l->now_us;
    }
    return dr_us_elapsed(l->now_us, l->t_calm_us) >= cfg->settle_time_us;
}

/* The reach settled (or timed out) in_phase us after its command: LOOK_HAND, the HAND gaze
 * requested, and the issued C's half of the coming update's detector residual (learn.h). */
LEARN_NOINLINE static void learn_look_hand(dr_learn_t *l, const dr_learn_cfg_t *cfg,
                                           uint32_t in_phase)
{
    l->settled = (uint8_t)(in_phase < cfg->settle_timeout_us);
    l->duration_us = in_phase;
    learn_enter(l, DR_PHASE_LOOK_HAND);
    learn_request(l, HAL_GAZE_HAND);
    if (cfg->adapt.ratio > 0 && l->mode == DR_MODE_TRAIN && l->sub_count == 0)
        learn_adapt_qc(l, &cfg->adapt, l->c_issued);
    else
        l->adapt_part = DR_LEARN_ADAPT_PART_NONE;
}

/* Ramp (Eq. 11), settling, timeouts and phase changes of section 3.3. */
void dr_learn_step(dr_learn_t *l, dr_ramp_t *ramp, const dr_learn_cfg_t *cfg, dr_us_t now_us,
                   const dr_radps_q16_t qd[DR_N_JOINTS])
{
    l->now_us = now_us;
    (void)dr_ramp_step(ramp);
    uint32_t in_phase = dr_us_elapsed(now_us, l->t_phase_us);
    switch (l->phase) {
    case DR_PHASE_REST:
        l->mode = l->pending_mode;
        if (cfg->target_rerequest_us && l->mode != DR_MODE_IDLE &&
            dr_us_elapsed(now_us, l->t_request_us) >= cfg->target_rerequest_us)
            learn_request(l, HAL_GAZE_TARGET);
        break;
    case DR_PHASE_REACH:
        if (l->mode == DR_MODE_TRACK) {
            if (l->pending_mode != DR_MODE_TRACK)
                learn_start_return(l, ramp, cfg);
            break;
        }
        if (l->job_kind != DR_LEARN_JOB_NONE)
            break; /* C not issued yet */
        if (learn_settled(l, ramp, cfg, qd) || in_phase >= cfg->settle_timeout_us)
            learn_look_hand(l, cfg, in_phase);
        break;
    case DR_PHASE_LOOK_HAND:
        if (l->job_kind == DR_LEARN_JOB_NONE && in_phase >= cfg->hand_timeout_us) {
            learn_trial(l, 0, -1, 0);
            learn_start_return(l, ramp, cfg);
        }
        break;
    case DR_PHASE_RETURN:
        if (learn_settled(l, ramp, cfg, qd) || in_phase >= cfg->return_timeout_us) {
            learn_enter(l, DR_PHASE_REST);
            l->mode = l->pending_mode;
            if (l->mode != DR_MODE_IDLE)
                learn_request(l, HAL_GAZE_TARGET);
        }
        break;
    default:
        break;
    }
}

/* pending_mode = mode (unknown modes ignored). */
void dr_learn_set_mode(dr_learn_t *l, uint8_t mode)
{
    if (mode > DR_MODE_IDLE)
        return;
    l->pending_mode = mode;
}

/* C = 0, phase SAFE, no gaze request. */
void dr_learn_enter_safe(dr_learn_t *l, dr_ramp_t *ramp)
{
    const dr_act_q16_t zero[DR_N_PRIMS] = {0};
    dr_ramp_reset(ramp, zero);
    l->job_kind = DR_LEARN_JOB_NONE;
    l->adapt_part = DR_LEARN_ADAPT_PART_NONE;
    learn_enter(l, DR_PHASE_SAFE);
    l->gaze_request = 0;
}

/* C from 0 to c_rest (Eq. 11), phase RETURN. */
void dr_learn_leave_safe(dr_learn_t *l, const dr_learn_cfg_t *cfg, dr_ramp_t *ramp)
{
    const dr_act_q16_t zero[DR_N_PRIMS] = {0};
    dr_ramp_reset(ramp, zero);
    learn_start_return(l, ramp, cfg);
}
