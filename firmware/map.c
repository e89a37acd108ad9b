/* map.c: the motor-motor map (Eq. 10): the table, its indexing, the nearest-cell bookkeeping and
 * the read-out job (the learning rule that writes it, Eq. 16, is learn_rule.c). */
#include "firmware/map.h"

#include "firmware/core.h"

#define Q14 16384
#define MAP_HALF_CELL 8192
#define MAP_BILINEAR_SIDE 2 /* the bilinear read-out's 2 x 2 cells around q per axis pair */
/* Local-linear ridge: 0.1 cell^2 (Q28) per unit weight, keeps the 2x2 system invertible
 * with 1 or 2 samples. */
#define MAP_LL_RIDGE_Q28 26843546
/* Local-linear weight cap on a cell's visit count. */
#define MAP_LL_VISIT_CAP 16
/* 64 exp(-d2 / (2 1.5^2)) for the squared cell distance d2 = 0..2 R^2 (local-linear kernel). */
static const uint16_t k_ll_kernel[2 * DR_MAP_LL_RADIUS * DR_MAP_LL_RADIUS + 1] = {
    64, 51, 41, 33, 26, 21, 17, 14, 11};
DR_STATIC_ASSERT(sizeof k_ll_kernel / sizeof k_ll_kernel[0] == 9,
                 "map.c: tabulate the local-linear kernel for every d^2 of the window");
/* The grid is over the head's two axes (pan, tilt): u, v and the cells' gaze pairs. */
DR_STATIC_ASSERT(DR_N_HEAD_AXES == 2, "map.c: the grid and its read-outs are 2-D (pan, tilt)");

/* Per-tick loops over DR_N_PRIMS fully unrolled: GCC at -O2 keeps them rolled (tools/bench). */
#if defined(__GNUC__) && !defined(__clang__)
#define MAP_UNROLL _Pragma("GCC unroll 8")
#else
#define MAP_UNROLL
#endif

/* 32x32, pan [-1.2, 1.2], tilt [-1.4, -0.3] rad, nearest, no floor, no spreading. */
void dr_map_cfg_default(dr_map_cfg_t *cfg)
{
    cfg->n_pan = 32;
    cfg->n_tilt = 32;
    cfg->pan_min = DR_Q16_RATIO(-12, 10);
    cfg->pan_max = DR_Q16_RATIO(12, 10);
    cfg->tilt_min = DR_Q16_RATIO(-14, 10);
    cfg->tilt_max = DR_Q16_RATIO(-3, 10);
    cfg->readout = DR_READOUT_NEAREST;
    cfg->lr_floor = 0;
    cfg->spread_gain = 0;
    cfg->spread_sigma = DR_Q16_RATIO(3, 2);
    cfg->spread_radius = 3;
}

/* Grid 2..DR_MAP_MAX_DIM, ranges min < max <= min + 2 pi, read-out, rates in [0, 1]. */
int dr_map_cfg_check(const dr_map_cfg_t *cfg)
{
    if (!cfg)
        return DR_ECFG_NULL;
    if (cfg->n_pan < 2 || cfg->n_pan > DR_MAP_MAX_DIM || cfg->n_tilt < 2 ||
        cfg->n_tilt > DR_MAP_MAX_DIM)
        return DR_ECFG_MAP_DIMS;
    if (cfg->pan_min >= cfg->pan_max || cfg->tilt_min >= cfg->tilt_max ||
        (int64_t)cfg->pan_max - cfg->pan_min > DR_RAD_Q16_2PI ||
        (int64_t)cfg->tilt_max - cfg->tilt_min > DR_RAD_Q16_2PI)
        return DR_ECFG_MAP_RANGE;
    if (cfg->readout > DR_READOUT_LOCAL_LINEAR)
        return DR_ECFG_MAP_READOUT;
    if (cfg->lr_floor < 0 || cfg->lr_floor > DR_Q16_ONE || cfg->spread_gain < 0 ||
        cfg->spread_gain > DR_Q16_ONE || cfg->spread_radius > DR_MAP_SPREAD_MAX_RADIUS ||
        (cfg->spread_gain > 0 && cfg->spread_sigma <= 0))
        return DR_ECFG_MAP_LR;
    return 0;
}

/* Every cell empty: visits 0, nearest NONE; no sweep. */
void dr_map_reset(dr_map_t *map, const dr_map_cfg_t *cfg)
{
    (void)cfg;
    for (uint32_t k = 0; k < DR_MAP_MAX_CELLS; k++) {
        dr_map_cell_t *c = &map->cell[k];
        for (int j = 0; j < DR_N_PRIMS; j++)
            c->c[j] = 0;
        c->visits = 0;
        for (int a = 0; a < DR_N_HEAD_AXES; a++)
            c->gaze[a] = 0;
        c->nearest = DR_MAP_NONE;
    }
    map->n_visited = 0;
    map->sweep_cell = DR_MAP_NONE;
    map->sweep_pos = 0;
}

/* u = (x - min) n 2^14 / (max - min): position in cell widths, Q14; -1 outside [min, max]. */
static int32_t map_axis_pos(dr_rad_q16_t x, dr_rad_q16_t lo, dr_rad_q16_t hi, uint16_t n)
{
    if (x < lo || x > hi)
        return -1;
    uint32_t span = (uint32_t)((int64_t)hi - lo), off = (uint32_t)((int64_t)x - lo);
    if (span >= (1u << 24) || n > 64u) /* not a checked configuration: the 64-bit way */
        return (int32_t)(((int64_t)off * n * Q14) / span);
    /* floor(off n 2^14 / span) in 32-bit steps (long division in base 2^7, exact) */
    uint32_t a = off * n, q = a / span, r = a % span;
    uint32_t f1 = (r << 7) / span, r1 = (r << 7) % span, f2 = (r1 << 7) / span;
    return (int32_t)((q << 14) + (f1 << 7) + f2);
}

/* cell index along an axis from a Q14 position (max mapped into the last cell). */
static int map_axis_index(int32_t u, uint16_t n)
{
    int i = u / Q14;
    return i >= n ? n - 1 : i;
}

/* Q14 positions of (pan, tilt); 0 or DR_EMAP_RANGE. */
static int map_pos(int32_t *u, int32_t *v, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                   dr_rad_q16_t tilt)
{
    *u = map_axis_pos(pan, cfg->pan_min, cfg->pan_max, cfg->n_pan);
    *v = map_axis_pos(tilt, cfg->tilt_min, cfg->tilt_max, cfg->n_tilt);
    return (*u < 0 || *v < 0) ? DR_EMAP_RANGE : 0;
}

/* Row-major index of the cell of (pan, tilt) (Eq. 10's uniform grid). */
int dr_map_index(const dr_map_cfg_t *cfg, dr_rad_q16_t pan, dr_rad_q16_t tilt)
{
    int32_t u, v;
    if (map_pos(&u, &v, cfg, pan, tilt))
        return DR_EMAP_RANGE;
    return map_axis_index(v, cfg->n_tilt) * cfg->n_pan + map_axis_index(u, cfg->n_pan);
}

/* The cell of (pan, tilt) and (u - i - 1/2, v - j - 1/2) in Q14 cell widths. */
int dr_map_locate(dr_map_loc_t *loc, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                  dr_rad_q16_t tilt)
{
    int32_t u, v;
    if (map_pos(&u, &v, cfg, pan, tilt))
        return DR_EMAP_RANGE;
    int ip = map_axis_index(u, cfg->n_pan), it = map_axis_index(v, cfg->n_tilt);
    loc->idx = (uint16_t)(it * cfg->n_pan + ip);
    loc->gaze[0] = (int16_t)(u - ip * Q14 - MAP_HALF_CELL); /* within +-2^13 */
    loc->gaze[1] = (int16_t)(v - it * Q14 - MAP_HALF_CELL);
    return 0;
}

/* centre = min + (2 i + 1)(max - min) / (2 n). */
void dr_map_cell_center(dr_rad_q16_t *pan, dr_rad_q16_t *tilt, const dr_map_cfg_t *cfg,
                        uint16_t idx)
{
    int ip = idx % cfg->n_pan, it = idx / cfg->n_pan;
    int64_t sp = (int64_t)cfg->pan_max - cfg->pan_min, st = (int64_t)cfg->tilt_max - cfg->tilt_min;
    *pan = (dr_rad_q16_t)(cfg->pan_min + ((2 * ip + 1) * sp) / (2 * cfg->n_pan));
    *tilt = (dr_rad_q16_t)(cfg->tilt_min + ((2 * it + 1) * st) / (2 * cfg->n_tilt));
}

/* C of a cell as Q15.16 activations. */
void dr_map_cell_c(dr_act_q16_t c[DR_N_PRIMS], const dr_map_cell_t *cell)
{
    for (int j = 0; j < DR_N_PRIMS; j++)
        c[j] = cell->c[j];
}

/* The metric of "nearest": squared distance between cell centres, (di a)^2 + (dj b)^2, with
 * a : b the ratio of the cell widths in rad (pan : tilt), the larger scaled to 512. Fits 32
 * bits for grids up to 64x64; the same for the sweep, the read correction and the rebuild. */
typedef struct {
    uint32_t a, b;
} map_metric_t;

/* Metric weights a : b = cell width pan : tilt, larger = 512. */
static map_metric_t map_metric(const dr_map_cfg_t *cfg)
{
    /* cell widths (Q16 rad, < 2^19 for a checked configuration), 32-bit arithmetic */
    uint32_t wp = (uint32_t)((int64_t)cfg->pan_max - cfg->pan_min) / cfg->n_pan;
    uint32_t wt = (uint32_t)((int64_t)cfg->tilt_max - cfg->tilt_min) / cfg->n_tilt;
    uint32_t mx = wp > wt ? wp : wt;
    map_metric_t mt = {1u, 1u};
    if (mx > 0u && mx < (1u << 22)) {
        mt.a = (wp * 512u + mx / 2u) / mx;
        mt.b = (wt * 512u + mx / 2u) / mx;
    }
    mt.a = mt.a ? mt.a : 1u;
    mt.b = mt.b ? mt.b : 1u;
    return mt;
}

/* (di a)^2 + (dj b)^2. */
static inline uint32_t map_d2(map_metric_t mt, int di, int dj)
{
    uint32_t x = (uint32_t)(di < 0 ? -di : di) * mt.a, y = (uint32_t)(dj < 0 ? -dj : dj) * mt.b;
    return x * x + y * y;
}

/* k is a better nearest visited cell than cur for the cell at (i, j): closer, or as close with
 * a lower index (so the table depends only on the set of visited cells). */
static int map_better(const dr_map_cfg_t *cfg, map_metric_t mt, int i, int j, int k, int cur)
{
    if (cur == DR_MAP_NONE)
        return 1;
    int np = cfg->n_pan;
    uint32_t dk = map_d2(mt, i - k % np, j - k / np), dc = map_d2(mt, i - cur % np, j - cur / np);
    return dk < dc || (dk == dc && k < cur);
}

/* Advance the pending sweep of map->sweep_cell over up to max_cells cells (the same test as
 * map_better, written out with local copies: this loop runs in control ticks). */
static void map_sweep(dr_map_t *map, const dr_map_cfg_t *cfg, uint32_t max_cells)
{
    if (map->sweep_cell == DR_MAP_NONE)
        return;
    const int np = cfg->n_pan;
    const uint32_t n = (uint32_t)np * cfg->n_tilt;
    const map_metric_t mt = map_metric(cfg);
    const int k = map->sweep_cell, ik = k % np, jk = k / np;
    dr_map_cell_t *cell = map->cell;
    uint32_t m = map->sweep_pos, end = n - m < max_cells ? n : m + max_cells;
    int i = (int)(m % (uint32_t)np), j = (int)(m / (uint32_t)np);
    for (; m < end; m++) {
        uint16_t cur = cell[m].nearest;
        uint32_t dk = map_d2(mt, i - ik, j - jk);
        if (cur == DR_MAP_NONE) {
            cell[m].nearest = (uint16_t)k;
        } else {
            uint32_t dc = map_d2(mt, i - cur % np, j - cur / np);
            if (dk < dc || (dk == dc && k < cur))
                cell[m].nearest = (uint16_t)k;
        }
        if (++i == np) {
            i = 0;
            j++;
        }
    }
    map->sweep_pos = (uint16_t)m;
    if (m >= n) {
        map->sweep_cell = DR_MAP_NONE;
        map->sweep_pos = 0;
    }
}

/* Cell k became visited (n_visited already counts it). The first visited cell is every
 * cell's nearest at once; later ones start a sweep that dr_map_service spreads over the
 * control ticks (a pending one is finished first), dr_map_nearest correcting for the cells
 * not swept yet: reads stay exact and O(1). */
static void map_add_nearest(dr_map_t *map, const dr_map_cfg_t *cfg, int k)
{
    uint32_t n = (uint32_t)cfg->n_pan * cfg->n_tilt;
    if (map->n_visited <= 1u) {
        for (uint32_t m = 0; m < n; m++)
            map->cell[m].nearest = (uint16_t)k;
        map->sweep_cell = DR_MAP_NONE;
        map->sweep_pos = 0;
        return;
    }
    map_sweep(map, cfg, n);
    map->sweep_cell = (uint16_t)k;
    map->sweep_pos = 0;
}

/* Sweep up to max_cells cells of the pending nearest-index update. */
void dr_map_service(dr_map_t *map, const dr_map_cfg_t *cfg, uint32_t max_cells)
{
    map_sweep(map, cfg, max_cells);
}

/* Stored nearest, corrected by the pending sweep cell for cells not swept yet. */
uint16_t dr_map_nearest(const dr_map_t *map, const dr_map_cfg_t *cfg, uint16_t idx)
{
    if (idx >= (uint32_t)cfg->n_pan * cfg->n_tilt)
        return DR_MAP_NONE;
    uint16_t cur = map->cell[idx].nearest;
    if (map->sweep_cell != DR_MAP_NONE && idx >= map->sweep_pos &&
        map_better(cfg, map_metric(cfg), idx % cfg->n_pan, idx / cfg->n_pan, map->sweep_cell,
                   cur))
        cur = map->sweep_cell;
    return cur;
}

/* Sparse maps (<= 48 visited): each visited cell swept in, O(cells x visited). Denser ones:
 * per cell, a search in square rings of growing Chebyshev radius r until r times the smaller
 * metric weight exceeds the best distance found, O(cells) for a dense map. The same table. */
void dr_map_rebuild_nearest(dr_map_t *map, const dr_map_cfg_t *cfg)
{
    int np = cfg->n_pan, nt = cfg->n_tilt, n = np * nt;
    map_metric_t mt = map_metric(cfg);
    uint32_t wmin = mt.a < mt.b ? mt.a : mt.b;
    int rmax = np > nt ? np : nt;
    map->n_visited = 0;
    map->sweep_cell = DR_MAP_NONE;
    map->sweep_pos = 0;
    for (int k = 0; k < n; k++)
        map->n_visited = (uint16_t)(map->n_visited + (map->cell[k].visits > 0));
    if (map->n_visited <= 48u) {
        /* sparse: cells x visited comparisons beat the ring search */
        uint16_t seen = 0;
        for (int m = 0; m < n; m++)
            map->cell[m].nearest = DR_MAP_NONE;
        for (int k = 0; k < n; k++) {
            if (!map->cell[k].visits)
                continue;
            if (seen++ == 0) {
                for (int m = 0; m < n; m++)
                    map->cell[m].nearest = (uint16_t)k;
            } else {
                map->sweep_cell = (uint16_t)k;
                map->sweep_pos = 0;
                map_sweep(map, cfg, (uint32_t)n);
            }
        }
        return;
    }
    for (int m = 0; m < n; m++) {
        int i = m % np, j = m / np, best = -1;
        uint32_t bestd = 0;
        for (int r = 0; r <= rmax; r++) {
            if (best >= 0 && (uint64_t)((uint32_t)r * wmin) * ((uint32_t)r * wmin) > bestd)
                break;
            for (int dj = -r; dj <= r; dj++) {
                int jj = j + dj;
                if (jj < 0 || jj >= nt)
                    continue;
                int step = (dj == -r || dj == r || r == 0) ? 1 : 2 * r;
                for (int di = -r; di <= r; di += step) {
                    int ii = i + di, k = jj * np + ii;
                    if (ii < 0 || ii >= np || !map->cell[k].visits)
                        continue;
                    uint32_t d = map_d2(mt, di, dj);
                    if (best < 0 || d < bestd || (d == bestd && k < best)) {
                        best = k;
                        bestd = d;
                    }
                }
            }
        }
        map->cell[m].nearest = best < 0 ? (uint16_t)DR_MAP_NONE : (uint16_t)best;
    }
}

/* Nearest visited cell (the paper): O(1) through the nearest index. */
static int map_read_nearest(dr_act_q16_t c[DR_N_PRIMS], const dr_map_t *map,
                            const dr_map_cfg_t *cfg, int idx)
{
    uint16_t k = dr_map_nearest(map, cfg, (uint16_t)idx);
    if (k == DR_MAP_NONE)
        return DR_EMAP_EMPTY;
    dr_map_cell_c(c, &map->cell[k]);
    return k;
}

/* Bilinear over the visited ones of the 4 cells around (u, v), renormalised. */
static int map_read_bilinear(dr_act_q16_t c[DR_N_PRIMS], const dr_map_t *map,
                             const dr_map_cfg_t *cfg, int32_t u, int32_t v, int idx)
{
    int32_t fu = u - MAP_HALF_CELL, fv = v - MAP_HALF_CELL; /* cell centres at integers */
    int32_t i0 = fu >= 0 ? fu / Q14 : -1, j0 = fv >= 0 ? fv / Q14 : -1;
    uint32_t tu = (uint32_t)(fu - i0 * Q14), tv = (uint32_t)(fv - j0 * Q14); /* [0, 2^14) */
    uint32_t sw = 0, swc[DR_N_PRIMS];
    MAP_UNROLL for (int m = 0; m < DR_N_PRIMS; m++)
        swc[m] = 0;
    MAP_UNROLL for (int dj = 0; dj < MAP_BILINEAR_SIDE; dj++) {
        MAP_UNROLL for (int di = 0; di < MAP_BILINEAR_SIDE; di++) {
            int i = dr_clamp32(i0 + di, 0, cfg->n_pan - 1);
            int j = dr_clamp32(j0 + dj, 0, cfg->n_tilt - 1);
            const dr_map_cell_t *cell = &map->cell[j * cfg->n_pan + i];
            if (!cell->visits)
                continue;
            /* Q14 weight (sum of the four <= 2^14 + 2), so sum w c < 2^31 */
            uint32_t w = ((di ? tu : Q14 - tu) * (dj ? tv : Q14 - tv) + (1u << 13)) >> 14;
            sw += w;
            MAP_UNROLL for (int m = 0; m < DR_N_PRIMS; m++)
                swc[m] += w * cell->c[m];
        }
    }
    if (sw == 0)
        return map_read_nearest(c, map, cfg, idx);
    MAP_UNROLL for (int m = 0; m < DR_N_PRIMS; m++)
        c[m] = (dr_act_q16_t)((swc[m] + sw / 2u) / sw);
    return idx;
}

/* One window cell of the local-linear read-out: weight w = kernel(d^2) min(n_v, 16), gaze
 * offset (x, y) from the query (Q14 cells), direction d = C/sum(C) (Q16), s = sum(C). Returns 0
 * for a cell outside the grid, empty or with sum(C) = 0 (skipped). */
static int map_ll_sample(int32_t *w, int32_t *x, int32_t *y, int32_t d[DR_N_PRIMS],
                         int32_t *s_out, const dr_map_t *map, const dr_map_cfg_t *cfg,
                         int32_t u, int32_t v, int iq, int jq, int di, int dj)
{
    int i = iq + di, j = jq + dj;
    if (i < 0 || j < 0 || i >= cfg->n_pan || j >= cfg->n_tilt)
        return 0;
    const dr_map_cell_t *cell = &map->cell[j * cfg->n_pan + i];
    int32_t s = 0;
    for (int m = 0; m < DR_N_PRIMS; m++)
        s += cell->c[m];
    if (!cell->visits || s <= 0)
        return 0;
    uint16_t vis = cell->visits < MAP_LL_VISIT_CAP ? cell->visits : MAP_LL_VISIT_CAP;
    *w = (int32_t)k_ll_kernel[di * di + dj * dj] * vis;
    *x = i * Q14 + MAP_HALF_CELL + cell->gaze[0] - u; /* Q14 cells */
    *y = j * Q14 + MAP_HALF_CELL + cell->gaze[1] - v;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        /* round(c 2^16 / s) in 32 bits: c <= 65535, so c 2^16 < 2^32 */
        uint32_t num = (uint32_t)cell->c[m] << 16, us = (uint32_t)s;
        uint32_t q = num / us, r = num % us;
        d[m] = (int32_t)(q + (2u * r >= us ? 1u : 0u)); /* Q16 */
    }
    *s_out = s;
    return 1;
}

/* Add a sample to the first moments (W, w x, w y, w s, w d). */
static void map_ll_add1(dr_map_ll_t *a, int32_t w, int32_t x, int32_t y,
                        const int32_t d[DR_N_PRIMS], int32_t s)
{
    a->W += w;
    a->sx += w * x;
    a->sy += w * y;
    a->ss += (int64_t)w * s;
    for (int m = 0; m < DR_N_PRIMS; m++)
        a->sd[m] += w * d[m];
}

/* Means: m = sum(w .) / W (x, y truncated, d and sum(C) rounded). */
static void map_ll_means(dr_map_ll_t *a)
{
    a->mx = a->sx / a->W;
    a->my = a->sy / a->W;
    a->msum = (a->ss + a->W / 2) / a->W;
    for (int m = 0; m < DR_N_PRIMS; m++)
        a->md[m] = (a->sd[m] + a->W / 2) / a->W;
}

/* Solve, part 1: one common right shift brings every centred moment (in a->xx ..) under
 * 2^20; det = Cxx Cyy - Cxy^2, P = mx Cyy - my Cxy, Q = my Cxx - mx Cxy; xd, yd shifted too. */
static void map_ll_solve(dr_map_ll_t *a)
{
    uint64_t big = (uint64_t)(a->xx > a->yy ? a->xx : a->yy);
    uint64_t a_cxy = (uint64_t)(a->xy < 0 ? -a->xy : a->xy);
    big = a_cxy > big ? a_cxy : big;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        uint64_t a1 = (uint64_t)(a->xd[m] < 0 ? -a->xd[m] : a->xd[m]);
        uint64_t a2 = (uint64_t)(a->yd[m] < 0 ? -a->yd[m] : a->yd[m]);
        big = a1 > big ? a1 : big;
        big = a2 > big ? a2 : big;
    }
    int sh = 0;
    while ((big >> sh) >= ((uint64_t)1 << 20))
        sh++;
    int64_t cxx = a->xx >> sh, cyy = a->yy >> sh, cxy = a->xy >> sh;
    a->det = cxx * cyy - cxy * cxy; /* < 2^40 */
    a->P = (int64_t)a->mx * cyy - (int64_t)a->my * cxy;
    a->Q = (int64_t)a->my * cxx - (int64_t)a->mx * cxy;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        a->xd[m] >>= sh;
        a->yd[m] >>= sh;
    }
}

/* Solve, part 2, primitive m: corr_m = -(P Cxd_m + Q Cyd_m) / det (Q16: d at the query minus
 * d_mean; 0 if det <= 0). */
static void map_ll_corr(dr_map_ll_t *a, int m)
{
    a->corr[m] = a->det > 0 ? -(a->P * a->xd[m] + a->Q * a->yd[m]) / a->det : 0;
}

/* Solve, part 3: shrink the correction so that no activation goes below zero, then C =
 * direction / sum(direction) times the mean sum(C). Returns 0, or -1 if the direction sums to
 * zero (the caller falls back on the nearest cell). */
static int map_ll_out(dr_act_q16_t c[DR_N_PRIMS], const dr_map_ll_t *a)
{
    int64_t lam = 65536, pred[DR_N_PRIMS];
    for (int m = 0; m < DR_N_PRIMS; m++) {
        if (a->corr[m] < 0 && a->md[m] + a->corr[m] < 0) {
            int64_t l = ((int64_t)a->md[m] * 65536) / -a->corr[m];
            if (l < lam)
                lam = l;
        }
    }
    int64_t psum = 0;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        pred[m] = a->md[m] + (a->corr[m] * lam) / 65536;
        if (pred[m] < 0)
            pred[m] = 0;
        psum += pred[m];
    }
    if (psum <= 0)
        return -1;
    /* one division */
    int64_t scale = (a->msum * 65536 + psum / 2) / psum; /* Q16 */
    for (int m = 0; m < DR_N_PRIMS; m++) {
        int64_t cm = (pred[m] * scale + 32768) >> 16;
        c[m] = (dr_act_q16_t)(cm > DR_MAP_C_MAX ? DR_MAP_C_MAX : cm);
    }
    return 0;
}

/* Empty moments. */
static void map_ll_clear(dr_map_ll_t *a)
{
    a->W = a->sx = a->sy = 0;
    a->ss = a->xx = a->xy = a->yy = 0;
    for (int m = 0; m < DR_N_PRIMS; m++) {
        a->sd[m] = 0;
        a->xd[m] = a->yd[m] = 0;
    }
}

/* ---- the read-out job: every read-out, the local-linear one over several steps ---- */

/* Locate the query: position, cell; outside the ranges the first step finishes the job. */
void dr_map_job_start(dr_map_job_t *job, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                      dr_rad_q16_t tilt, uint8_t readout)
{
    job->readout = readout;
    if (map_pos(&job->u, &job->v, cfg, pan, tilt)) {
        job->idx = 0;
        job->rc = DR_EMAP_RANGE;
        for (int m = 0; m < DR_N_PRIMS; m++)
            job->c[m] = 0;
        job->stage = DR_MAP_JOB_DONE;
        return;
    }
    job->idx = (uint16_t)(map_axis_index(job->v, cfg->n_tilt) * cfg->n_pan +
                          map_axis_index(job->u, cfg->n_pan));
    job->stage = DR_MAP_JOB_CELL;
}

/* The job's result: rc and DONE. */
static int map_job_done(dr_map_job_t *job, int rc)
{
    job->rc = rc;
    job->stage = DR_MAP_JOB_DONE;
    return 1;
}

/* One stage's share of work (map.h). The local-linear read-out is a weighted regression of
 * C/sum(C) on the mean gaze over the window (see map.h): d(q) = d_mean + G (q - x_mean),
 * G = Cxx^-1 Cxd; at the query (x = 0) the correction is -x_mean^T Cxx^-1 Cxd = -(P Cxd +
 * Q Cyd) / det with P = mx Cyy - my Cxy, Q = my Cxx - mx Cxy, which is invariant to a common
 * scale of the moments: they are not divided by the weight sum (the ridge is scaled by it
 * instead), only shifted right together to stay in range. */
int dr_map_job_step(dr_map_job_t *job, const dr_map_t *map, const dr_map_cfg_t *cfg)
{
    dr_map_ll_t *a = &job->ll;
    const int side = 2 * DR_MAP_LL_RADIUS + 1;
    switch (job->stage) {
    case DR_MAP_JOB_CELL:
        if (map->n_visited == 0) {
            for (int m = 0; m < DR_N_PRIMS; m++)
                job->c[m] = 0;
            return map_job_done(job, DR_EMAP_EMPTY);
        }
        if (job->readout == DR_READOUT_BILINEAR)
            return map_job_done(job,
                                map_read_bilinear(job->c, map, cfg, job->u, job->v, job->idx));
        if (job->readout == DR_READOUT_LOCAL_LINEAR) {
            map_ll_clear(a);
            job->n = 0;
            job->pos = 0;
            job->stage = DR_MAP_JOB_SUM;
            return 0;
        }
        return map_job_done(job, map_read_nearest(job->c, map, cfg, job->idx));
    case DR_MAP_JOB_SUM: {
        /* raw moments: the centred ones follow exactly, sum w (x - mx)(y - my) = sum w x y
         * - my sum w x - mx sum w y + mx my W in integers (no rounding); per sample weight
         * <= 2^10, gaze offsets |x|, |y| < 2^16 (Q14 cells), direction d in [0, 2^16] */
        int iq = job->idx % cfg->n_pan, jq = job->idx / cfg->n_pan;
        int end = job->pos + (int)DR_MAP_JOB_CELLS_PER_STEP;
        if (end > side * side)
            end = side * side;
        for (int p = job->pos; p < end; p++) {
            int32_t w, x, y, d[DR_N_PRIMS], s;
            if (!map_ll_sample(&w, &x, &y, d, &s, map, cfg, job->u, job->v, iq, jq,
                               p % side - DR_MAP_LL_RADIUS, p / side - DR_MAP_LL_RADIUS))
                continue;
            map_ll_add1(a, w, x, y, d, s);
            job->n++;
            int32_t wx = w * x, wy = w * y; /* < 2^26 */
            a->xx += (int64_t)wx * x;
            a->xy += (int64_t)wx * y;
            a->yy += (int64_t)wy * y;
            for (int m = 0; m < DR_N_PRIMS; m++) {
                a->xd[m] += (int64_t)wx * d[m];
                a->yd[m] += (int64_t)wy * d[m];
            }
        }
        job->pos = (uint8_t)end;
        if (end >= side * side) {
            job->pos = 0;
            if (job->n == 0) {
                /* empty window: the nearest cell, ready now, reported done at the next step */
                job->rc = map_read_nearest(job->c, map, cfg, job->idx);
                job->stage = DR_MAP_JOB_DONE;
            } else {
                job->stage = DR_MAP_JOB_CENTRE;
            }
        }
        return 0;
    }
    case DR_MAP_JOB_CENTRE: {
        /* centred second moments (units w Q28 and w Q30), ridge 0.1 cell^2 per unit weight */
        map_ll_means(a);
        int64_t W = a->W, mx = a->mx, my = a->my, sx = a->sx, sy = a->sy;
        a->xx = (int64_t)MAP_LL_RIDGE_Q28 * W + a->xx - 2 * mx * sx + mx * mx * W;
        a->yy = (int64_t)MAP_LL_RIDGE_Q28 * W + a->yy - 2 * my * sy + my * my * W;
        a->xy = a->xy - my * sx - mx * sy + mx * my * W;
        for (int m = 0; m < DR_N_PRIMS; m++) {
            int64_t md = a->md[m], sd = a->sd[m];
            a->xd[m] = a->xd[m] - md * sx - mx * sd + mx * md * W;
            a->yd[m] = a->yd[m] - md * sy - my * sd + my * md * W;
        }
        job->stage = DR_MAP_JOB_SOLVE;
        return 0;
    }
    case DR_MAP_JOB_SOLVE:
        map_ll_solve(a);
        job->stage = DR_MAP_JOB_CORR;
        job->pos = 0;
        return 0;
    case DR_MAP_JOB_CORR:
        map_ll_corr(a, job->pos);
        map_ll_corr(a, job->pos + 1);
        job->pos = (uint8_t)(job->pos + 2);
        if (job->pos >= DR_N_PRIMS) {
            job->pos = 0;
            job->stage = DR_MAP_JOB_OUT;
        }
        return 0;
    case DR_MAP_JOB_OUT:
        if (map_ll_out(job->c, a))
            return map_job_done(job, map_read_nearest(job->c, map, cfg, job->idx));
        return map_job_done(job, job->idx);
    default:
        return 1;
    }
}

/* The job run to completion (a few steps for the local-linear read-out, one otherwise). */
int dr_map_read_with(dr_act_q16_t c[DR_N_PRIMS], const dr_map_t *map, const dr_map_cfg_t *cfg,
                     dr_rad_q16_t pan, dr_rad_q16_t tilt, uint8_t readout)
{
    dr_map_job_t job;
    dr_map_job_start(&job, cfg, pan, tilt, readout);
    while (!dr_map_job_step(&job, map, cfg)) {
    }
    for (int m = 0; m < DR_N_PRIMS; m++)
        c[m] = job.c[m];
    return job.rc;
}

/* f^(q) (Eq. 10) by the configured read-out. */
int dr_map_read(dr_act_q16_t c[DR_N_PRIMS], const dr_map_t *map, const dr_map_cfg_t *cfg,
                dr_rad_q16_t pan, dr_rad_q16_t tilt)
{
    return dr_map_read_with(c, map, cfg, pan, tilt, cfg->readout);
}

/* visits + 1 (saturating); a first visit: n_visited + 1 and the nearest index (above). */
uint16_t dr_map_visit(dr_map_t *map, const dr_map_cfg_t *cfg, uint16_t idx)
{
    dr_map_cell_t *cell = &map->cell[idx];
    if (cell->visits == 0u) {
        cell->visits = 1u;
        map->n_visited++;
        map_add_nearest(map, cfg, idx);
    } else if (cell->visits < 0xFFFFu) {
        cell->visits++;
    }
    return cell->visits;
}

/* Cell idx = C with visits (reflexes, section 3.1), gaze at its centre. */
int dr_map_set(dr_map_t *map, const dr_map_cfg_t *cfg, uint16_t idx,
               const dr_act_q16_t c[DR_N_PRIMS], uint16_t visits)
{
    if (idx >= cfg->n_pan * cfg->n_tilt)
        return DR_EMAP_INDEX;
    dr_map_cell_t *cell = &map->cell[idx];
    int first = cell->visits == 0;
    for (int m = 0; m < DR_N_PRIMS; m++)
        cell->c[m] = (uint16_t)dr_clamp32(c[m], 0, DR_MAP_C_MAX);
    cell->visits = visits ? visits : 1u;
    for (int a = 0; a < DR_N_HEAD_AXES; a++)
        cell->gaze[a] = 0;
    if (first) {
        map->n_visited++;
        map_add_nearest(map, cfg, idx);
    }
    return 0;
}
