/* test_contact.c: sim/contact.c, a capsule's or a disc's penetration into a rectangle in the
 * plane. Cases worked by hand (a face, a corner, a centre inside, a capsule across a corner,
 * along a face, across a thin strip); then over random overlapping shapes: the translation by
 * depth along the normal separates the shapes (just), 0.98 of it along any of 64 directions does
 * not (the translation is the shortest), the point lies between the surfaces; and libccd's MPR
 * on the same shapes as 3-D solids (the box taller than the shapes, as for the torso), which
 * made the contacts before, agrees on most shallow ones and points the same way on all. */
#include <ccd/ccd.h>
#include <ccd/vec3.h>
#include <math.h>
#include <stdio.h>

#include "sim/contact.h"
#include "sim/shape.h"
#include "sim/rng.h"
#include "tests/testlib.h"

#define PI_D 3.14159265358979323846

static const double lo[2] = {-0.10, 0.05}, hi[2] = {0.10, 0.25}; /* 200 x 200 mm, m */

static int near(double x, double y, double tol)
{
    return fabs(x - y) <= tol;
}

static void worked_cases(void)
{
    sim_contact_t c;
    /* a disc 5 mm off the top face, radius 20 mm: 15 mm deep, normal +y */
    double p[2] = {0.02, 0.255};
    CHECK_EQ(sim_contact_capsule_rect(&c, p, p, 0.020, lo, hi), 1);
    CHECK(near(c.depth_m, 0.015, 1e-12) && near(c.normal[0], 0, 1e-12) &&
          near(c.normal[1], 1, 1e-12));
    CHECK(near(c.pos_m[0], 0.02, 1e-12) && near(c.pos_m[1], 0.25 - 0.0075, 1e-12));
    /* the same disc 25 mm off: apart */
    p[1] = 0.275;
    CHECK_EQ(sim_contact_capsule_rect(&c, p, p, 0.020, lo, hi), 0);
    /* off the corner (0.1, 0.25) by (3, 4) mm, radius 10 mm: 5 mm deep along (0.6, 0.8) */
    double q[2] = {0.103, 0.254};
    CHECK_EQ(sim_contact_capsule_rect(&c, q, q, 0.010, lo, hi), 1);
    CHECK(near(c.depth_m, 0.005, 1e-12) && near(c.normal[0], 0.6, 1e-12) &&
          near(c.normal[1], 0.8, 1e-12));
    /* a centre inside, 10 mm from the left face (30 from the others at least): r + 10 mm */
    double s[2] = {-0.09, 0.15};
    CHECK_EQ(sim_contact_capsule_rect(&c, s, s, 0.010, lo, hi), 1);
    CHECK(near(c.depth_m, 0.020, 1e-12) && near(c.normal[0], -1, 1e-12) &&
          near(c.normal[1], 0, 1e-12));
    /* a capsule along the bottom face, 4 mm inside, radius 10: 14 mm deep along -y */
    double a[2] = {-0.05, 0.054}, b[2] = {0.05, 0.054};
    CHECK_EQ(sim_contact_capsule_rect(&c, a, b, 0.010, lo, hi), 1);
    CHECK(near(c.depth_m, 0.014, 1e-12) && near(c.normal[1], -1, 1e-12));
    /* a capsule cutting the corner (0.1, 0.25) at 45 degrees, its axis 5 mm inside the corner
     * along the diagonal: the segment's normal is the shortest way out, 5 + r */
    double d = 0.005, h = 0.1;
    double ca[2] = {0.1 - d / sqrt(2.0) - h, 0.25 - d / sqrt(2.0) + h};
    double cb[2] = {0.1 - d / sqrt(2.0) + h, 0.25 - d / sqrt(2.0) - h};
    CHECK_EQ(sim_contact_capsule_rect(&c, ca, cb, 0.010, lo, hi), 1);
    CHECK(near(c.depth_m, 0.015, 1e-12));
    CHECK(near(c.normal[0], 1 / sqrt(2.0), 1e-12) && near(c.normal[1], 1 / sqrt(2.0), 1e-12));
    /* across a strip 10 mm wide, 10 mm from its end: out over the end (10 + r), not sideways
     * (the capsule's 200 mm half-length) */
    const double slo[2] = {-0.005, -0.5}, shi[2] = {0.005, 0.5};
    double ta[2] = {-0.2, 0.49}, tb[2] = {0.2, 0.49};
    CHECK_EQ(sim_contact_capsule_rect(&c, ta, tb, 0.005, slo, shi), 1);
    CHECK(near(c.depth_m, 0.015, 1e-12) && near(c.normal[0], 0, 1e-12) &&
          near(c.normal[1], 1, 1e-12));
}

/* 1 if the capsule a-b (radius r) overlaps lo..hi by more than tol (m). */
static int overlaps(const double a[2], const double b[2], double r, double tol)
{
    sim_contact_t c;
    return sim_contact_capsule_rect(&c, a, b, r, lo, hi) && c.depth_m > tol;
}

static void random_shapes(void)
{
    sim_rng_t rng;
    sim_rng_seed(&rng, 7);
    int n = 0, not_sep = 0, not_short = 0, pos_bad = 0, mpr_n = 0, mpr_bad = 0, mpr_opposed = 0;
    double mpr_worst_depth = 0, mpr_worst_angle = 0;
    sim_shape_t box = {.kind = SIM_SHAPE_BOX,
                       .c = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.2},
                       .e = {0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.2}};
    while (n < 4000) {
        int disc = n % 2;
        double r = sim_rng_range(&rng, 0.01, 0.04);
        double a[2] = {sim_rng_range(&rng, lo[0] - 0.1, hi[0] + 0.1),
                       sim_rng_range(&rng, lo[1] - 0.1, hi[1] + 0.1)};
        double th = sim_rng_range(&rng, -PI_D, PI_D), len = disc ? 0 : sim_rng_range(&rng, 0, 0.3);
        double b[2] = {a[0] + len * cos(th), a[1] + len * sin(th)};
        sim_contact_t c;
        if (!sim_contact_capsule_rect(&c, a, b, r, lo, hi))
            continue;
        n++;
        CHECK(c.depth_m > 0 && near(hypot(c.normal[0], c.normal[1]), 1, 1e-12));
        /* moved by depth (+ 1 um) along the normal: apart (to rounding) */
        double e = c.depth_m + 1e-6;
        double a1[2] = {a[0] + e * c.normal[0], a[1] + e * c.normal[1]};
        double b1[2] = {b[0] + e * c.normal[0], b[1] + e * c.normal[1]};
        not_sep += overlaps(a1, b1, r, 1e-9);
        /* moved by 0.98 depth along any direction: still overlapping */
        for (int k = 0; k < 64; k++) {
            double u = 2 * PI_D * k / 64, f = 0.98 * c.depth_m;
            double a2[2] = {a[0] + f * cos(u), a[1] + f * sin(u)};
            double b2[2] = {b[0] + f * cos(u), b[1] + f * sin(u)};
            if (!overlaps(a2, b2, r, 0)) {
                not_short++;
                break;
            }
        }
        /* the point: within depth / 2 (+ rounding) of the rectangle's outline or inside it */
        double dx = fmax(fmax(lo[0] - c.pos_m[0], 0), c.pos_m[0] - hi[0]);
        double dy = fmax(fmax(lo[1] - c.pos_m[1], 0), c.pos_m[1] - hi[1]);
        pos_bad += hypot(dx, dy) > 0.5 * c.depth_m + 1e-9;
        /* libccd's MPR on the solids, for shallow contacts (MPR's own approximation grows with
         * depth) */
        if (c.depth_m < 0.005) {
            sim_shape_t sh = {.kind = disc ? SIM_SHAPE_CYLINDER : SIM_SHAPE_CAPSULE,
                              .a = {a[0], a[1], 0.1}, .b = {b[0], b[1], 0.1},
                              .c = {a[0], a[1], 0.1}, .r = r, .h = 0.02};
            ccd_t cc;
            sim_shape_ccd(&cc);
            ccd_real_t depth;
            ccd_vec3_t dir, pos;
            if (ccdMPRPenetration(&box, &sh, &cc, &depth, &dir, &pos) == 0) {
                mpr_n++;
                double nx = ccdVec3X(&dir), ny = ccdVec3Y(&dir), nn = hypot(nx, ny);
                double ang = nn > 0 ? acos(fmin(1, (nx * c.normal[0] + ny * c.normal[1]) / nn)) : PI_D;
                double dd = fabs(depth - c.depth_m);
                mpr_worst_depth = fmax(mpr_worst_depth, dd);
                mpr_worst_angle = fmax(mpr_worst_angle, ang);
                mpr_bad += dd > 2e-4 || ang > 0.05;
                mpr_opposed += ang > PI_D / 2;
            }
        }
    }
    printf("contact: %d overlapping shapes: %d not apart after the translation, %d apart after "
           "0.98 of it in some direction, %d points off; MPR on %d shallow ones: %d beyond "
           "0.2 mm or 0.05 rad (worst %.2e m, %.3f rad), %d pointing the other way\n",
           n, not_sep, not_short, pos_bad, mpr_n, mpr_bad, mpr_worst_depth, mpr_worst_angle,
           mpr_opposed);
    CHECK_EQ(not_sep, 0);
    CHECK_EQ(not_short, 0);
    CHECK_EQ(pos_bad, 0);
    CHECK(mpr_n > 200);
    /* MPR's depth and direction approximate the shortest translation (it stops at a portal of
     * the Minkowski difference, not at its nearest face): most agree closely, none points the
     * other way (the same sign of the normal as the contacts made with MPR before) */
    CHECK(mpr_bad * 4 < mpr_n);
    CHECK_EQ(mpr_opposed, 0);
}

int main(void)
{
    DR_RUN(worked_cases);
    DR_RUN(random_shapes);
    return dr_test_end();
}
