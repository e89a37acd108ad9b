/* map.h: the motor-motor map C = f^(q) (paper section 3, Eq. 10): the table and its read-outs.
 *
 * A uniform grid over the head's (pan, tilt) joint angles, n_pan x n_tilt cells (default 32x32),
 * row-major: index = tilt_index * n_pan + pan_index. Each cell holds C (4 activations), a visit
 * count n_v and the running mean of the gaze (pan, tilt) of its samples. Read-outs:
 *   DR_READOUT_NEAREST       the value of the nearest visited cell (the paper);
 *   DR_READOUT_BILINEAR      bilinear interpolation over the visited ones of the 4 cells around
 *                            q, renormalised (nearest visited cell if none of the 4 is);
 *   DR_READOUT_LOCAL_LINEAR  devreach's best learner (learner findings): weighted local-linear
 *                            regression of the direction C/sum(C) on the cells' mean gaze over
 *                            the visited cells within DR_MAP_LL_RADIUS cells, the correction
 *                            shrunk so no activation goes below zero, times the weighted mean
 *                            of sum(C) (nearest visited cell if the window is empty). Weights
 *                            exp(-d^2 / (2 1.5^2)) (d in cells) times min(n_v, 16); a ridge of
 *                            0.1 cell^2 on the gaze covariance keeps 1-2 samples well-posed
 *                            (the fit then falls back to the weighted mean).
 * The learning rule that writes the table (Eq. 16, its rate floor and the residual spreading)
 * is firmware/learn_rule.h; its parameters are part of this configuration (lr_floor,
 * spread_*). The nearest-visited index of every cell is kept up to date when a cell is first
 * visited, so the nearest read-out is O(1): the first visited cell is written into every cell
 * at once; each later one is swept into the table over the next ticks (dr_map_service, 4 cells
 * per control tick from dr_core_step, which skips the ticks whose fixation ran a read-out or
 * an update and those of a multi-tick map job), and dr_map_nearest compares the cells not
 * swept yet with it, so reads are exact at any time and no control tick does O(cells) work
 * (a second new cell within one sweep finishes the first sweep at once).
 *
 * Every read-out is a job (dr_map_job_start / dr_map_job_step), the one implementation: the
 * O(1) read-outs (nearest, bilinear) finish in one step; the local-linear one (~8,000
 * Cortex-M4 instructions in all, over the control tick's budget) goes in steps of a few hundred
 * instructions, and the learning loop runs one step per control tick (learn.h). dr_map_read
 * runs the job to completion.
 *
 * Storage: 16 bytes per cell (C as Q0.16 uint16, visits uint16, mean gaze as int16 offsets
 * from the cell centre in Q1.14 cell widths, nearest index uint16): 16 KB at 32x32. */
#ifndef DR_MAP_H
#define DR_MAP_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"

/* Largest grid side (compile-time; 32 on the target, a host build may define 64). */
#ifndef DR_MAP_MAX_DIM
#define DR_MAP_MAX_DIM 32
#endif
#define DR_MAP_MAX_CELLS (DR_MAP_MAX_DIM * DR_MAP_MAX_DIM)
#define DR_MAP_NONE 0xFFFFu      /* no cell / no visited cell */
#define DR_MAP_LL_RADIUS 2       /* local-linear window: (2 R + 1)^2 cells */
#define DR_MAP_C_MAX 65535       /* largest stored activation: 1 - 2^-16 */
#define DR_MAP_SPREAD_MAX_RADIUS 8 /* largest residual-spreading reach (cells) */

#define DR_EMAP_RANGE (-30) /* (pan, tilt) outside the map's ranges */
#define DR_EMAP_EMPTY (-31) /* no visited cell to read from */
#define DR_EMAP_INDEX (-32) /* cell index outside the grid */

typedef enum {
    DR_READOUT_NEAREST = 0,
    DR_READOUT_BILINEAR = 1,
    DR_READOUT_LOCAL_LINEAR = 2
} dr_readout_t;

/* Map configuration (const after start-up). The ranges are the head's joint ranges. */
typedef struct {
    uint16_t n_pan, n_tilt;          /* grid size, 2..DR_MAP_MAX_DIM each */
    dr_rad_q16_t pan_min, pan_max;   /* pan range (rad), min < max */
    dr_rad_q16_t tilt_min, tilt_max; /* tilt range (rad), min < max */
    uint8_t readout;                 /* dr_readout_t */
    dr_q16_t lr_floor;               /* Eq. 16 rate floor in [0, 1]; 0 = off (the paper) */
    dr_q16_t spread_gain;            /* residual spreading gain in [0, 1]; 0 = off (default) */
    dr_q16_t spread_sigma;           /* spreading kernel sigma (cells), > 0 */
    uint8_t spread_radius;           /* spreading reach (cells), 0..DR_MAP_SPREAD_MAX_RADIUS */
} dr_map_cfg_t;

/* One cell. */
typedef struct {
    uint16_t c[DR_N_PRIMS]; /* C (activation, Q0.16: 65535 ~ 1) */
    uint16_t visits;        /* n_v, saturating at 65535; 0 = empty */
    int16_t gaze[DR_N_HEAD_AXES]; /* mean (pan, tilt) of the samples minus the cell centre, Q1.14
                               cell widths (within +-0.5 cell) */
    uint16_t nearest;       /* index of a nearest visited cell, DR_MAP_NONE if none; may lag
                               one newly visited cell: read it with dr_map_nearest */
} dr_map_cell_t;

/* The map (mutable state). */
typedef struct {
    dr_map_cell_t cell[DR_MAP_MAX_CELLS];
    uint16_t n_visited;  /* cells with visits > 0 */
    uint16_t sweep_cell; /* newly visited cell not yet in every .nearest, DR_MAP_NONE if none */
    uint16_t sweep_pos;  /* cells [0, sweep_pos) already account for it */
} dr_map_t;

/* Cells of the nearest-index sweep dr_core_step advances per control tick (none in a tick
 * whose fixation was acted on, none while a map job runs). */
#define DR_MAP_SWEEP_PER_TICK 4u

/* Window cells a local-linear read-out job accumulates per dr_map_job_step call (each ~250
 * Cortex-M4 instructions). */
#define DR_MAP_JOB_CELLS_PER_STEP 2u

/* Local-linear moments of a read-out job (map.c's; here for the job's storage): raw weighted
 * sums over the window while accumulating, centred (ridge included) once solved. */
typedef struct {
    int32_t W, sx, sy, sd[DR_N_PRIMS]; /* sum w, w x, w y, w d (Q14 cells, Q16 directions) */
    int64_t ss;                         /* sum w sum(C) */
    int64_t xx, xy, yy, xd[DR_N_PRIMS], yd[DR_N_PRIMS]; /* second moments */
    int32_t mx, my, md[DR_N_PRIMS];    /* weighted means */
    int64_t msum;                       /* weighted mean of sum(C) (Q16) */
    int64_t det, P, Q, corr[DR_N_PRIMS]; /* the 2x2 solve and the correction (Q16) */
} dr_map_ll_t;

/* Read-out job stages, in order (an O(1) read-out goes from CELL to DONE). */
#define DR_MAP_JOB_IDLE 0u   /* no job */
#define DR_MAP_JOB_CELL 1u   /* the query's cell: an O(1) read-out reads it and is done, the
                                local-linear one opens its window */
#define DR_MAP_JOB_SUM 2u    /* accumulating the window, DR_MAP_JOB_CELLS_PER_STEP per step */
#define DR_MAP_JOB_CENTRE 3u /* means and centred moments */
#define DR_MAP_JOB_SOLVE 4u  /* common shift, determinant */
#define DR_MAP_JOB_CORR 5u   /* correction, 2 primitives per step */
#define DR_MAP_JOB_OUT 6u    /* shrink and scale */
#define DR_MAP_JOB_DONE 7u   /* finished: .rc, .c */
#define DR_MAP_JOB_STAGES 8u

/* A read-out f^(q) in steps (dr_map_job_step), so that no control tick pays for the whole
 * (2 R + 1)^2 window of the local-linear read-out. The map must not be changed while a job
 * runs (the learning loop guarantees it; a caller restarts the job otherwise). Caller-owned
 * storage, no pointers kept. */
typedef struct {
    uint8_t stage;   /* DR_MAP_JOB_* */
    uint8_t readout; /* dr_readout_t */
    uint8_t pos;     /* next window position (SUM) or primitive (CORR) */
    uint8_t n;       /* visited cells in the local-linear window so far */
    uint16_t idx;    /* the query's cell */
    int32_t u, v;    /* the query's position (Q14 cell widths) */
    int rc;          /* DONE: the cell index the value came from (the query's cell for the
                        interpolating read-outs), DR_EMAP_RANGE or DR_EMAP_EMPTY */
    dr_act_q16_t c[DR_N_PRIMS]; /* DONE: the read-out f^(q) (activations, Q15.16; zero on an
                                   error) */
    dr_map_ll_t ll;
} dr_map_job_t;

/* Where a head posture falls in the grid (dr_map_locate). */
typedef struct {
    uint16_t idx;                    /* row-major cell index */
    int16_t gaze[DR_N_HEAD_AXES];    /* (pan, tilt) minus the cell centre, Q1.14 cell widths
                                        (within +-0.5 cell) */
} dr_map_loc_t;

/* Defaults: 32x32, pan [-1.2, 1.2] rad, tilt [-1.4, -0.3] rad, nearest read-out, no floor,
 * no spreading (gain 0.2, sigma 1.5 cells, radius 3 when turned on). */
void dr_map_cfg_default(dr_map_cfg_t *cfg);

/* 0 if usable, else a negative DR_ECFG_* code (core_types.h). */
int dr_map_cfg_check(const dr_map_cfg_t *cfg);

/* Empty every cell (visits 0, nearest NONE). */
void dr_map_reset(dr_map_t *map, const dr_map_cfg_t *cfg);

/* Cell index of (pan, tilt) (rad): floor((p - min) n / (max - min)), max mapped into the last
 * cell. Returns the row-major index, or DR_EMAP_RANGE outside [min, max]. */
int dr_map_index(const dr_map_cfg_t *cfg, dr_rad_q16_t pan, dr_rad_q16_t tilt);

/* Centre (rad) of cell index idx: min + (i + 1/2)(max - min)/n per axis. */
void dr_map_cell_center(dr_rad_q16_t *pan, dr_rad_q16_t *tilt, const dr_map_cfg_t *cfg,
                        uint16_t idx);

/* The cell of (pan, tilt) (rad) and the posture's offset from its centre, as dr_map_index.
 * Returns 0, or DR_EMAP_RANGE outside the ranges (loc unchanged). */
int dr_map_locate(dr_map_loc_t *loc, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                  dr_rad_q16_t tilt);

/* Read f^(q) at (pan, tilt) (rad) with cfg->readout into c (activations, Q15.16): the read-out
 * job run to completion. Returns the index of the cell the value came from (the query's cell
 * for the interpolating read-outs), DR_EMAP_RANGE or DR_EMAP_EMPTY (c zeroed). */
int dr_map_read(dr_act_q16_t c[DR_N_PRIMS], const dr_map_t *map, const dr_map_cfg_t *cfg,
                dr_rad_q16_t pan, dr_rad_q16_t tilt);

/* As dr_map_read with an explicit read-out (dr_readout_t; unknown values read the nearest). */
int dr_map_read_with(dr_act_q16_t c[DR_N_PRIMS], const dr_map_t *map, const dr_map_cfg_t *cfg,
                     dr_rad_q16_t pan, dr_rad_q16_t tilt, uint8_t readout);

/* Start a read-out job at (pan, tilt) (rad) with the given read-out (dr_readout_t): locates the
 * query (outside the ranges the job's first step finishes it with DR_EMAP_RANGE, c zeroed).
 * O(1); reads nothing from the map. */
void dr_map_job_start(dr_map_job_t *job, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                      dr_rad_q16_t tilt, uint8_t readout);

/* One step of a read-out job: one stage's share of work (the whole O(1) read-out, or at most
 * DR_MAP_JOB_CELLS_PER_STEP window cells, or one part of the solve). Returns 1 when the job is
 * DONE (or IDLE), 0 while it runs; the local-linear read-out's empty-window fallback (the
 * nearest cell) is ready after the window's last step and reported done by the next one. Pass
 * the map and cfg the job was started with. */
int dr_map_job_step(dr_map_job_t *job, const dr_map_t *map, const dr_map_cfg_t *cfg);

/* Count one visit of cell idx (< n_pan n_tilt; saturating at 65535); its first visit enters the
 * nearest-cell bookkeeping (n_visited, the nearest index). Returns the visit count n_v after
 * it. The learning rule's (learn_rule.c) access to the table's counts. */
uint16_t dr_map_visit(dr_map_t *map, const dr_map_cfg_t *cfg, uint16_t idx);

/* Set cell idx to C with the given visit count (>= 1) and its mean gaze at the cell centre
 * (the ATNR reflexes of section 3.1, and the loader). Returns 0 or DR_EMAP_INDEX. */
int dr_map_set(dr_map_t *map, const dr_map_cfg_t *cfg, uint16_t idx,
               const dr_act_q16_t c[DR_N_PRIMS], uint16_t visits);

/* Recompute every cell's nearest-visited index and n_visited from the visit counts (after
 * loading cells directly); O(cells x visited), no sweep left pending. */
void dr_map_rebuild_nearest(dr_map_t *map, const dr_map_cfg_t *cfg);

/* The nearest visited cell of cell idx (the paper's read-out), exact even while a sweep is
 * pending; DR_MAP_NONE when the map is empty or idx is outside the grid. O(1). Distances are
 * between cell centres, in rad up to a 1/512 rounding of the cells' aspect ratio; ties go to
 * the lower index. */
uint16_t dr_map_nearest(const dr_map_t *map, const dr_map_cfg_t *cfg, uint16_t idx);

/* Advance the pending nearest-index sweep by up to max_cells cells (see above). */
void dr_map_service(dr_map_t *map, const dr_map_cfg_t *cfg, uint32_t max_cells);

/* The cell's C as Q15.16 activations. */
void dr_map_cell_c(dr_act_q16_t c[DR_N_PRIMS], const dr_map_cell_t *cell);

#endif
