/* learn_rule.c: the learning rule of the motor-motor map (Eq. 16, its rate floor, the residual
 * spreading), as an update job (see learn_rule.h). */
#include "firmware/learn_rule.h"

#include "firmware/core.h"

#define Q14 16384

/* The loops of the update (over DR_N_PRIMS and DR_N_HEAD_AXES, in a fixation's control tick)
 * fully unrolled: GCC at -O2 keeps them rolled. */
#if defined(__GNUC__) && !defined(__clang__)
#define RULE_UNROLL _Pragma("GCC unroll 8")
#else
#define RULE_UNROLL
#endif

/* Out of line: inlined into dr_learn_rule_job_step (GCC does once the kernel's set-up moved out
 * of it) it costs that step's callers registers and the HAND fixation's tick 7 instructions. */
#if defined(__GNUC__)
#define RULE_NOINLINE __attribute__((noinline))
#else
#define RULE_NOINLINE
#endif

/* x + r (target - x) in Q16 rate r, rounded. */
static int32_t rule_blend(int32_t x, int32_t target, int32_t r)
{
    int64_t p = ((int64_t)target - x) * r;
    return (int32_t)(x + (p >= 0 ? p + 32768 : p - 32768) / 65536);
}

/* x + (target - x) / n, rounded to nearest (32-bit: |x|, |target| <= 2^16, 1 <= n <= 65535). */
static int32_t rule_avg(int32_t x, int32_t target, int32_t n)
{
    int32_t d = target - x;
    return x + (d >= 0 ? d + n / 2 : d - n / 2) / n;
}

/* Eq. 16 at the sample's cell with the clamped sample cs: f += max(1/n_v, floor) (C - f), the
 * mean gaze likewise (n_v counted first, dr_map_visit). Returns the cell's index. */
static int rule_update_cell(dr_map_t *map, const dr_map_cfg_t *cfg, const dr_map_loc_t *loc,
                            const int32_t cs[DR_N_PRIMS], dr_q16_t lr_floor)
{
    dr_map_cell_t *cell = &map->cell[loc->idx];
    int32_t nv = dr_map_visit(map, cfg, loc->idx);
    if ((int64_t)lr_floor * nv <= 65536) {
        /* Eq. 16 as written: f (n_v - 1)/n_v + C/n_v = f + (C - f)/n_v, rounded once */
        RULE_UNROLL for (int m = 0; m < DR_N_PRIMS; m++)
            cell->c[m] = (uint16_t)dr_clamp32(rule_avg(cell->c[m], cs[m], nv), 0, DR_MAP_C_MAX);
        RULE_UNROLL for (int a = 0; a < DR_N_HEAD_AXES; a++)
            cell->gaze[a] = (int16_t)dr_clamp32(rule_avg(cell->gaze[a], loc->gaze[a], nv), -Q14,
                                                Q14);
    } else {
        /* the floor: f + r (C - f) with r = lr_floor > 1/n_v */
        int32_t r = lr_floor;
        for (int m = 0; m < DR_N_PRIMS; m++)
            cell->c[m] = (uint16_t)dr_clamp32(rule_blend(cell->c[m], cs[m], r), 0, DR_MAP_C_MAX);
        for (int a = 0; a < DR_N_HEAD_AXES; a++)
            cell->gaze[a] = (int16_t)dr_clamp32(rule_blend(cell->gaze[a], loc->gaze[a], r), -Q14,
                                                Q14);
    }
    return loc->idx;
}

/* Spreading exponent per cell^2: 1 / (2 sigma^2) (Q16), saturated to 32 bits (a larger one
 * saturates the exponent of every d^2 >= 1 just the same). */
static int32_t rule_spread_per_d2(dr_q16_t sigma)
{
    int64_t s2 = (int64_t)sigma * sigma / 65536; /* Q16 cells^2 */
    return dr_sat32(((int64_t)65536 * 65536) / (2 * s2 + 1));
}

/* Residual spreading over window positions [p0, p1) of the (2 rad + 1)^2 window around cell
 * idx: each visited neighbour k gets f_k += g exp(-d^2 / (2 sigma^2)) res, the gain per
 * squared distance from the job's kernel. */
static void rule_spread_range(dr_map_t *map, const dr_map_cfg_t *cfg,
                              const dr_learn_rule_job_t *job, int p0, int p1)
{
    int rad = job->radius, side = 2 * rad + 1, idx = job->rc;
    int ip = idx % cfg->n_pan, it = idx / cfg->n_pan;
    for (int p = p0; p < p1; p++) {
        int di = p % side - rad, dj = p / side - rad;
        int i = ip + di, j = it + dj;
        if ((di == 0 && dj == 0) || i < 0 || j < 0 || i >= cfg->n_pan || j >= cfg->n_tilt)
            continue;
        dr_map_cell_t *nb = &map->cell[j * cfg->n_pan + i];
        if (!nb->visits)
            continue;
        dr_q16_t k = job->kern[di * di + dj * dj];
        for (int m = 0; m < DR_N_PRIMS; m++)
            nb->c[m] = (uint16_t)dr_clamp32(rule_blend(nb->c[m], nb->c[m] + job->res[m], k), 0,
                                            DR_MAP_C_MAX);
    }
}

/* Sample clamped, cell located; with spreading (and a visited cell to read) the read-out
 * first, else Eq. 16 at the first step. */
void dr_learn_rule_job_start(dr_learn_rule_job_t *job, const dr_map_t *map,
                             const dr_map_cfg_t *cfg, dr_rad_q16_t pan, dr_rad_q16_t tilt,
                             const dr_act_q16_t c[DR_N_PRIMS])
{
    dr_learn_rule_job_start_rates(job, map, cfg, pan, tilt, c, cfg->lr_floor, cfg->spread_gain,
                                  cfg->spread_sigma, cfg->spread_radius, 0);
}

/* As dr_learn_rule_job_start, the rates given (clamped to [0, 1]), the kernel's sigma (at
 * least 1/16 cell) and reach (at most DR_MAP_SPREAD_MAX_RADIUS). */
void dr_learn_rule_job_start_rates(dr_learn_rule_job_t *job, const dr_map_t *map,
                                   const dr_map_cfg_t *cfg, dr_rad_q16_t pan, dr_rad_q16_t tilt,
                                   const dr_act_q16_t c[DR_N_PRIMS], dr_q16_t lr_floor,
                                   dr_q16_t spread_gain, dr_q16_t spread_sigma, uint8_t radius,
                                   int want_residual)
{
    job->spread_sigma = spread_sigma > DR_Q16_ONE / 16 ? spread_sigma : DR_Q16_ONE / 16;
    job->radius = radius < DR_MAP_SPREAD_MAX_RADIUS ? radius : DR_MAP_SPREAD_MAX_RADIUS;
    job->spread = 0;
    job->pos = 0;
    job->lr_floor = dr_clamp32(lr_floor, 0, DR_Q16_ONE);
    job->spread_gain = dr_clamp32(spread_gain, 0, DR_Q16_ONE);
    if (dr_map_locate(&job->loc, cfg, pan, tilt)) {
        job->rc = DR_EMAP_RANGE;
        job->stage = DR_LEARN_RULE_DONE;
        return;
    }
    job->rc = 0;
    RULE_UNROLL for (int m = 0; m < DR_N_PRIMS; m++)
        job->cs[m] = dr_clamp32(c[m], 0, DR_MAP_C_MAX);
    if ((job->spread_gain > 0 || want_residual) && map->n_visited > 0) {
        dr_map_job_start(&job->read, cfg, pan, tilt, cfg->readout);
        job->stage = DR_LEARN_RULE_READ;
    } else {
        job->stage = DR_LEARN_RULE_UPDATE;
    }
}

/* The UPDATE stage: Eq. 16, then the kernel and the spreading if the read-out succeeded. */
RULE_NOINLINE static int rule_job_update(dr_learn_rule_job_t *job, dr_map_t *map, const dr_map_cfg_t *cfg)
{
    job->rc = rule_update_cell(map, cfg, &job->loc, job->cs, job->lr_floor);
    if (job->spread && job->spread_gain > 0) {
        job->pos = 0; /* the kernel's table is set up by the KERN stage's first step */
        job->stage = DR_LEARN_RULE_KERN;
        return 0;
    }
    job->stage = DR_LEARN_RULE_DONE;
    return 1;
}

/* One stage's share of work (learn_rule.h). */
int dr_learn_rule_job_step(dr_learn_rule_job_t *job, dr_map_t *map, const dr_map_cfg_t *cfg)
{
    switch (job->stage) {
    case DR_LEARN_RULE_READ:
        if (job->read.stage != DR_MAP_JOB_DONE) {
            /* one read-out step is this step's work (the result of its last one is used by
             * the next step, whether that one reported done or not) */
            (void)dr_map_job_step(&job->read, map, cfg);
            return 0;
        }
        if (job->read.rc >= 0) {
            job->spread = 1;
            for (int m = 0; m < DR_N_PRIMS; m++)
                job->res[m] = job->cs[m] - job->read.c[m];
        }
        return rule_job_update(job, map, cfg); /* Eq. 16 in this step */
    case DR_LEARN_RULE_UPDATE:
        return rule_job_update(job, map, cfg);
    case DR_LEARN_RULE_KERN: {
        /* g exp(-d^2 / (2 sigma^2)) for every d^2 = a^2 + b^2 > 0 of the window, 2 per step */
        int r1 = job->radius + 1, done = 0;
        if (job->pos == 0) {
            /* the first step: the table cleared for the squared distances of this job's
             * window, 0..2 radius^2 (not all DR_LEARN_RULE_KERN_LEN: 129 entries cost ~260
             * instructions), and the exponent per cell^2. Here and not in the Eq. 16 step,
             * which carries the detector's residual (learn.h) */
            int n2 = 2 * job->radius * job->radius + 1;
            for (int d2 = 0; d2 < n2; d2++)
                job->kern[d2] = -1;
            job->per_d2 = rule_spread_per_d2(job->spread_sigma);
        }
        while (job->pos < r1 * r1 && done < 2) {
            int ia = job->pos / r1, ib = job->pos % r1, d2 = ia * ia + ib * ib;
            job->pos++;
            if (d2 == 0 || job->kern[d2] >= 0)
                continue;
            job->kern[d2] = dr_q16_mul(job->spread_gain,
                                       dr_q16_exp_neg(dr_sat32((int64_t)job->per_d2 * d2)));
            done++;
        }
        if (job->pos >= r1 * r1) {
            job->pos = 0;
            job->stage = DR_LEARN_RULE_SPREAD;
        }
        return 0;
    }
    case DR_LEARN_RULE_SPREAD: {
        int n = (2 * job->radius + 1) * (2 * job->radius + 1);
        int end = job->pos + (int)DR_LEARN_RULE_SPREAD_PER_STEP;
        if (end > n)
            end = n;
        rule_spread_range(map, cfg, job, job->pos, end);
        job->pos = (uint16_t)end;
        if (end < n)
            return 0;
        job->stage = DR_LEARN_RULE_DONE;
        return 1;
    }
    default:
        return 1;
    }
}

/* The update job run to completion. */
int dr_learn_rule_update(dr_map_t *map, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                         dr_rad_q16_t tilt, const dr_act_q16_t c[DR_N_PRIMS])
{
    dr_learn_rule_job_t job;
    dr_learn_rule_job_start(&job, map, cfg, pan, tilt, c);
    while (!dr_learn_rule_job_step(&job, map, cfg)) {
    }
    return job.rc;
}
