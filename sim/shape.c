/* shape.c: the arm's convex shapes for libccd (shape.h). */
#include "sim/shape.h"

#include <ccd/vec3.h>
#include <math.h>

void sim_shape_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const sim_shape_t *s = obj;
    double d[3] = {ccdVec3X(dir), ccdVec3Y(dir), ccdVec3Z(dir)};
    double p[3];
    if (s->kind == SIM_SHAPE_CAPSULE) {
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]); /* the capsule's alone */
        double da = d[0] * s->a[0] + d[1] * s->a[1] + d[2] * s->a[2];
        double db = d[0] * s->b[0] + d[1] * s->b[1] + d[2] * s->b[2];
        const double *e = da > db ? s->a : s->b;
        for (int i = 0; i < 3; i++)
            p[i] = e[i] + (n > 0 ? s->r * d[i] / n : 0);
    } else if (s->kind == SIM_SHAPE_CYLINDER) {
        double nxy = sqrt(d[0] * d[0] + d[1] * d[1]);
        p[0] = s->c[0] + (nxy > 0 ? s->r * d[0] / nxy : 0);
        p[1] = s->c[1] + (nxy > 0 ? s->r * d[1] / nxy : 0);
        p[2] = s->c[2] + (d[2] >= 0 ? s->h : -s->h);
    } else {
        for (int i = 0; i < 3; i++)
            p[i] = s->c[i] + (d[i] >= 0 ? s->e[i] : -s->e[i]);
    }
    ccdVec3Set(out, p[0], p[1], p[2]);
}

void sim_shape_center(const void *obj, ccd_vec3_t *out)
{
    const sim_shape_t *s = obj;
    if (s->kind == SIM_SHAPE_CAPSULE)
        ccdVec3Set(out, 0.5 * (s->a[0] + s->b[0]), 0.5 * (s->a[1] + s->b[1]),
                   0.5 * (s->a[2] + s->b[2]));
    else
        ccdVec3Set(out, s->c[0], s->c[1], s->c[2]);
}

void sim_shape_ccd(ccd_t *c)
{
    CCD_INIT(c);
    c->support1 = sim_shape_support;
    c->support2 = sim_shape_support;
    c->center1 = sim_shape_center;
    c->center2 = sim_shape_center;
    c->max_iterations = 100;
    c->mpr_tolerance = 1e-7;
    c->epa_tolerance = 1e-7;
}
