/* shape.h: the arm's convex shapes as libccd sees them (its MPR for a torso contact out of the
 * plane, its GJK for the hand on the target): a capsule, a vertical cylinder, an axis-aligned
 * box, each by its support point in a direction. Metres, the world frame. */
#ifndef SIM_SHAPE_H
#define SIM_SHAPE_H

#include <ccd/ccd.h>

enum { SIM_SHAPE_CAPSULE, SIM_SHAPE_CYLINDER, SIM_SHAPE_BOX };

/* A shape; each kind reads only its own fields. */
typedef struct {
    int kind;          /* SIM_SHAPE_* */
    double a[3], b[3]; /* capsule: the segment's ends */
    double c[3];       /* cylinder, box: the centre */
    double e[3];       /* box: the half sizes */
    double r;          /* capsule, cylinder: the radius */
    double h;          /* cylinder: the half height (its axis is z) */
} sim_shape_t;

/* libccd's support function: out = the point of *obj (a sim_shape_t) farthest along dir. */
void sim_shape_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out);

/* libccd's centre function: a point inside *obj (a sim_shape_t). */
void sim_shape_center(const void *obj, ccd_vec3_t *out);

/* *c set up for two sim_shape_t: their support and centre functions, 100 iterations, MPR and
 * EPA tolerances 1e-7 m. */
void sim_shape_ccd(ccd_t *c);

#endif
