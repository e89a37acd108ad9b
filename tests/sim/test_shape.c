/* test_shape.c: sim/shape.c, the arm's convex shapes for libccd. Support points worked by hand
 * for each kind (a capsule's end pushed out by its radius, a cylinder's rim and cap, a box's
 * corner), centres, and libccd's GJK and MPR on them: a disc beside a box apart, overlapping,
 * and its depth into it. */
#include <ccd/ccd.h>
#include <ccd/vec3.h>
#include <math.h>

#include "sim/shape.h"
#include "tests/testlib.h"

static int at(const ccd_vec3_t *v, double x, double y, double z)
{
    return fabs(ccdVec3X(v) - x) < 1e-12 && fabs(ccdVec3Y(v) - y) < 1e-12 &&
           fabs(ccdVec3Z(v) - z) < 1e-12;
}

static void support_points(void)
{
    ccd_vec3_t d, p;
    sim_shape_t cap = {.kind = SIM_SHAPE_CAPSULE, .a = {0, 0, 0}, .b = {1, 0, 0}, .r = 0.1};
    ccdVec3Set(&d, 1, 0, 0);
    sim_shape_support(&cap, &d, &p);
    CHECK(at(&p, 1.1, 0, 0));
    ccdVec3Set(&d, -3, 4, 0); /* the a end, r along (-0.6, 0.8) */
    sim_shape_support(&cap, &d, &p);
    CHECK(at(&p, -0.06, 0.08, 0));
    sim_shape_center(&cap, &p);
    CHECK(at(&p, 0.5, 0, 0));
    sim_shape_t cyl = {.kind = SIM_SHAPE_CYLINDER, .c = {1, 2, 0.5}, .r = 0.2, .h = 0.5};
    ccdVec3Set(&d, 0, 1, 1); /* the rim at the top */
    sim_shape_support(&cyl, &d, &p);
    CHECK(at(&p, 1, 2.2, 1.0));
    ccdVec3Set(&d, 0, 0, -1); /* straight down: the bottom cap's centre */
    sim_shape_support(&cyl, &d, &p);
    CHECK(at(&p, 1, 2, 0));
    sim_shape_t box = {.kind = SIM_SHAPE_BOX, .c = {0, 0, 1}, .e = {1, 2, 1}};
    ccdVec3Set(&d, -1, 1, -1);
    sim_shape_support(&box, &d, &p);
    CHECK(at(&p, -1, 2, 0));
    sim_shape_center(&box, &p);
    CHECK(at(&p, 0, 0, 1));
}

static void gjk_and_mpr(void)
{
    ccd_t c;
    sim_shape_ccd(&c);
    CHECK(c.support1 == sim_shape_support && c.center2 == sim_shape_center);
    sim_shape_t box = {.kind = SIM_SHAPE_BOX, .c = {0, 0, 0.2}, .e = {0.1, 0.1, 0.2}};
    sim_shape_t disc = {.kind = SIM_SHAPE_CYLINDER, .c = {0.13, 0, 0.01}, .r = 0.02, .h = 0.01};
    CHECK_EQ(ccdGJKIntersect(&box, &disc, &c), 0); /* 10 mm apart */
    disc.c[0] = 0.11;                              /* 10 mm in */
    CHECK(ccdGJKIntersect(&box, &disc, &c) != 0);
    ccd_real_t depth;
    ccd_vec3_t dir, pos;
    CHECK_EQ(ccdMPRPenetration(&box, &disc, &c, &depth, &dir, &pos), 0);
    CHECK(fabs(depth - 0.010) < 1e-6);
    CHECK(fabs(ccdVec3X(&dir) - 1) < 1e-6); /* out of the box's +x face */
}

int main(void)
{
    DR_RUN(support_points);
    DR_RUN(gjk_and_mpr);
    return dr_test_end();
}
