/* map_testutil.h: helpers shared by the tests of the map and its learning rule (test_map.c,
 * test_learn_rule.c): Q16 <-> double, a xorshift32 uniform generator, the grid's geometry in
 * double precision, random queries. Test code only (double is fine here). */
#ifndef DR_MAP_TESTUTIL_H
#define DR_MAP_TESTUTIL_H

#include <math.h>
#include <stdint.h>

#include "firmware/map.h"

static inline double d16(int32_t x)
{
    return (double)x / 65536.0;
}

static inline int32_t q16(double x)
{
    return (int32_t)lround(x * 65536.0);
}

/* Uniform in [0, 1) from a xorshift32 state (nonzero). */
static inline double urand_from(uint32_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 17;
    *s ^= *s << 5;
    return (*s >> 8) / 16777216.0;
}

/* cell widths (rad) */
static inline double wpan(const dr_map_cfg_t *c)
{
    return d16(c->pan_max - c->pan_min) / c->n_pan;
}

static inline double wtilt(const dr_map_cfg_t *c)
{
    return d16(c->tilt_max - c->tilt_min) / c->n_tilt;
}

/* centre of cell (i, j) in rad, double */
static inline void centre(double *p, double *t, const dr_map_cfg_t *c, int i, int j)
{
    *p = d16(c->pan_min) + (i + 0.5) * wpan(c);
    *t = d16(c->tilt_min) + (j + 0.5) * wtilt(c);
}

/* a random posture in the map's ranges, the edges included (one in ten each) */
static inline void rand_query_from(uint32_t *s, dr_rad_q16_t *pan, dr_rad_q16_t *tilt,
                                   const dr_map_cfg_t *cfg)
{
    double r = urand_from(s);
    *pan = r < 0.1   ? cfg->pan_min
           : r < 0.2 ? cfg->pan_max
                     : cfg->pan_min + (dr_rad_q16_t)(urand_from(s) * (cfg->pan_max - cfg->pan_min));
    r = urand_from(s);
    *tilt = r < 0.1   ? cfg->tilt_min
            : r < 0.2 ? cfg->tilt_max
                      : cfg->tilt_min +
                            (dr_rad_q16_t)(urand_from(s) * (cfg->tilt_max - cfg->tilt_min));
}

#endif
