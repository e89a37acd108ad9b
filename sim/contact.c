/* contact.c: a capsule's or a disc's penetration into a rectangle, in the plane (contact.h). */
#include "sim/contact.h"

#include <math.h>

/* The part of segment a + t d, t in [0, 1], inside lo..hi (Liang-Barsky): 1 with t0 <= t1, or 0
 * if the segment misses the rectangle. */
static int clip(const double a[2], const double d[2], const double lo[2], const double hi[2],
                double *t0, double *t1)
{
    *t0 = 0;
    *t1 = 1;
    for (int i = 0; i < 2; i++) {
        if (d[i] == 0) {
            if (a[i] < lo[i] || a[i] > hi[i])
                return 0;
            continue;
        }
        double u = (lo[i] - a[i]) / d[i], v = (hi[i] - a[i]) / d[i];
        if (u > v) {
            double w = u;
            u = v;
            v = w;
        }
        *t0 = fmax(*t0, u);
        *t1 = fmin(*t1, v);
        if (*t0 > *t1)
            return 0;
    }
    return 1;
}

/* The closest points of a segment outside a rectangle: a segment end and its clamp into the
 * rectangle, or a corner and its projection onto the segment (the closest pair of two disjoint
 * convex polygons has a vertex of one of them). Returns the distance (> 0). */
static double closest(const double a[2], const double d[2], const double lo[2],
                      const double hi[2], double ps[2], double pr[2])
{
    double best = INFINITY;
    ps[0] = pr[0] = a[0];
    ps[1] = pr[1] = a[1];
    for (int e = 0; e < 2; e++) {
        double p[2] = {a[0] + e * d[0], a[1] + e * d[1]};
        double q[2] = {fmin(fmax(p[0], lo[0]), hi[0]), fmin(fmax(p[1], lo[1]), hi[1])};
        double dist = hypot(p[0] - q[0], p[1] - q[1]);
        if (dist < best) {
            best = dist;
            ps[0] = p[0], ps[1] = p[1], pr[0] = q[0], pr[1] = q[1];
        }
    }
    double l2 = d[0] * d[0] + d[1] * d[1];
    if (l2 > 0)
        for (int k = 0; k < 4; k++) {
            double cx = k & 1 ? hi[0] : lo[0], cy = k & 2 ? hi[1] : lo[1];
            double t = ((cx - a[0]) * d[0] + (cy - a[1]) * d[1]) / l2;
            t = fmin(1.0, fmax(0.0, t));
            double p[2] = {a[0] + t * d[0], a[1] + t * d[1]};
            double dist = hypot(p[0] - cx, p[1] - cy);
            if (dist < best) {
                best = dist;
                ps[0] = p[0], ps[1] = p[1], pr[0] = cx, pr[1] = cy;
            }
        }
    return best;
}

int sim_contact_capsule_rect(sim_contact_t *c, const double a[DR_N_PLANE],
                             const double b[DR_N_PLANE], double r_m, const double lo[DR_N_PLANE],
                             const double hi[DR_N_PLANE])
{
    double d[2] = {b[0] - a[0], b[1] - a[1]}, t0, t1;
    if (!clip(a, d, lo, hi, &t0, &t1)) {
        /* the cores apart: depth = r - distance, along the closest points */
        double ps[2], pr[2];
        double dist = closest(a, d, lo, hi, ps, pr);
        if (!(dist < r_m) || !(dist > 0))
            return 0;
        c->depth_m = r_m - dist;
        for (int i = 0; i < 2; i++) {
            c->normal[i] = (ps[i] - pr[i]) / dist;
            c->pos_m[i] = 0.5 * (pr[i] + ps[i] - r_m * c->normal[i]);
        }
        return 1;
    }
    /* the cores meet: the least of the overlaps along +-x, +-y and the segment's normal; the
     * deepest point of the segment's part inside, r further along -u */
    double in[2][2] = {{a[0] + t0 * d[0], a[1] + t0 * d[1]}, {a[0] + t1 * d[0], a[1] + t1 * d[1]}};
    double axes[6][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {0, 0}, {0, 0}};
    int n_axes = 4;
    double len = hypot(d[0], d[1]);
    if (len > 0) {
        axes[4][0] = -d[1] / len, axes[4][1] = d[0] / len;
        axes[5][0] = d[1] / len, axes[5][1] = -d[0] / len;
        n_axes = 6;
    }
    double best = INFINITY;
    int best_k = 0;
    for (int k = 0; k < n_axes; k++) {
        const double *u = axes[k];
        double rect_max = fmax(u[0] * lo[0], u[0] * hi[0]) + fmax(u[1] * lo[1], u[1] * hi[1]);
        double seg_min = fmin(u[0] * a[0] + u[1] * a[1], u[0] * b[0] + u[1] * b[1]);
        double t = rect_max - seg_min + r_m;
        if (t < best) {
            best = t;
            best_k = k;
        }
    }
    const double *u = axes[best_k];
    double p[2];
    if (best_k >= 4) { /* along the segment's normal: the middle of the part inside */
        p[0] = 0.5 * (in[0][0] + in[1][0]);
        p[1] = 0.5 * (in[0][1] + in[1][1]);
    } else {
        int e = u[0] * in[0][0] + u[1] * in[0][1] <= u[0] * in[1][0] + u[1] * in[1][1] ? 0 : 1;
        p[0] = in[e][0];
        p[1] = in[e][1];
    }
    c->depth_m = best;
    for (int i = 0; i < 2; i++) {
        c->normal[i] = u[i];
        c->pos_m[i] = p[i] - r_m * u[i] + 0.5 * best * u[i];
    }
    return 1;
}
