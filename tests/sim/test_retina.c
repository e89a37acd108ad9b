/* test_retina.c: sim/retina.c: receptor layout, the camera's centroid against ground truth
 * (the projection of the target's and the marker's centres), occlusion by the arm (Fig. 12). */
#include <math.h>
#include <stdio.h>

#include "sim/world.h"
#include "tests/testlib.h"

#define DEG 0.017453292519943295

static sim_world_t w;

static void put_target(double x, double y)
{
    dGeomSetPosition(w.target_geom, x * 0.001, y * 0.001, 0.5 * w.plant.target_height_mm * 0.001);
}

/* Render with the head at (pan, tilt) and return the blob of cls; *truth gets the projection
 * of the point xyz. */
static int look(double pan, double tilt, int cls, const double xyz[3], sim_blob_t *b,
                double truth[2])
{
    sim_retina_render(&w.retina, &w.scene, w.plant.head_mm, pan, tilt, &w.rng, SIM_RETINA_ALL);
    CHECK_EQ(sim_retina_project(truth, w.plant.head_mm, pan, tilt, xyz), 0);
    return sim_retina_blob(&w.retina, cls, b);
}

int main(void)
{
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    char err[256];
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    const sim_plant_t *p = &w.plant;

    /* about 2000 receptors, none outside the field of view, fovea denser than periphery */
    CHECK_EQ(w.retina.n, p->rings * p->sectors);
    CHECK(w.retina.n >= 1500 && w.retina.n <= 2500);
    double tmax = tan(0.5 * p->fov_deg * DEG);
    for (int i = 0; i < w.retina.n; i++)
        CHECK(hypot(w.retina.ix[i], w.retina.iy[i]) <= tmax);
    CHECK(w.retina.w[0] < w.retina.w[w.retina.n - 1]);

    /* the target's centroid against its projected centre: on the axis and off it */
    const double tgt[3][2] = {{350, 100}, {260, 210}, {200, 330}};
    const double offs_deg[4] = {0, 3, 8, 15};
    double worst_rel = 0;
    for (int t = 0; t < 3; t++) {
        put_target(tgt[t][0], tgt[t][1]);
        double c[3] = {tgt[t][0], tgt[t][1], p->target_height_mm};
        double pan0, tilt0;
        sim_head_angles(&pan0, &tilt0, p, c);
        for (int k = 0; k < 4; k++) {
            double pan = pan0 + offs_deg[k] * DEG * 0.8, tilt = tilt0 - offs_deg[k] * DEG * 0.6;
            sim_blob_t b;
            double tr[2];
            int seen = look(pan, tilt, SIM_CLS_GREEN, c, &b, tr);
            CHECK_EQ(seen, 1);
            double ecc = hypot(tr[0], tr[1]);
            double e = hypot(b.x - tr[0], b.y - tr[1]);
            /* tolerance: the receptors' size there (a share of the eccentricity) */
            double tol = 0.004 + 0.06 * ecc;
            printf("target %d offset %4.1f deg: centroid error %.2f deg (ecc %.1f deg), "
                   "%d receptors, conf %.2f\n",
                   t + 1, offs_deg[k], atan(e) / DEG, atan(ecc) / DEG, b.count, b.confidence);
            CHECK(e < tol);
            CHECK_NEAR(b.confidence, 1.0, 1e-9);
            if (ecc > 0.01 && e / ecc > worst_rel)
                worst_rel = e / ecc;
        }
    }
    printf("worst centroid error off-axis: %.1f %% of eccentricity\n", 100 * worst_rel);

    /* the red marker's centroid against the hand's projected position */
    double hand[2];
    sim_arm_hand_mm(&w.arm, hand);
    double hc[3] = {hand[0], hand[1], p->marker_height_mm};
    double pan, tilt, tr[2];
    sim_head_angles(&pan, &tilt, p, hc);
    sim_blob_t b;
    CHECK_EQ(look(pan, tilt, SIM_CLS_RED, hc, &b, tr), 1);
    printf("marker: centroid error %.2f deg, %d receptors\n", atan(hypot(b.x - tr[0], b.y - tr[1])) / DEG,
           b.count);
    CHECK(hypot(b.x - tr[0], b.y - tr[1]) < 0.006);
    CHECK(b.confidence > 0.9);

    /* occlusion: a target half under the forearm is partly hidden; its centroid moves to the
     * visible part, away from the link */
    double q[2], elbow[2], mid[2];
    sim_arm_q(&w.arm, q);
    sim_plant_fk(hand, elbow, p, q);
    mid[0] = 0.5 * (hand[0] + elbow[0]);
    mid[1] = 0.5 * (hand[1] + elbow[1]);
    /* unit normal to the forearm in the plane */
    double fx = hand[0] - elbow[0], fy = hand[1] - elbow[1], fl = hypot(fx, fy);
    double nx = -fy / fl, ny = fx / fl;
    /* slide the target across the link's shadow until it is partly hidden */
    double off = -120, conf = 1;
    double tc[3] = {0, 0, p->target_height_mm};
    for (; off <= 120; off += 2) {
        tc[0] = mid[0] + nx * off;
        tc[1] = mid[1] + ny * off;
        put_target(tc[0], tc[1]);
        sim_head_angles(&pan, &tilt, p, tc);
        if (look(pan, tilt, SIM_CLS_GREEN, tc, &b, tr) && b.confidence > 0.3 &&
            b.confidence < 0.7)
            break;
    }
    conf = b.confidence;
    CHECK(off <= 120);
    /* which side is hidden: 5 mm further along +n hides more or less? */
    sim_blob_t b2;
    double t2[3] = {tc[0] + nx * 5, tc[1] + ny * 5, tc[2]}, tr2[2];
    put_target(t2[0], t2[1]);
    look(pan, tilt, SIM_CLS_GREEN, t2, &b2, tr2);
    double side = b2.confidence < conf ? -1.0 : 1.0; /* visible side along n */
    put_target(tc[0], tc[1]);
    CHECK_EQ(look(pan, tilt, SIM_CLS_GREEN, tc, &b, tr), 1);
    double far_pt[3] = {tc[0] + side * nx * 20, tc[1] + side * ny * 20, tc[2]}, fi[2];
    sim_retina_project(fi, p->head_mm, pan, tilt, far_pt);
    double sx = fi[0] - tr[0], sy = fi[1] - tr[1];
    double shift = ((b.x - tr[0]) * sx + (b.y - tr[1]) * sy) / hypot(sx, sy);
    printf("occluded at %.0f mm across the forearm: confidence %.2f, centroid shifted %.2f deg "
           "towards the visible side\n", off, b.confidence, atan(shift) / DEG);
    CHECK(b.confidence > 0.3 && b.confidence < 0.7);
    CHECK(shift > 0.002);

    /* a target out of the field of view is not seen */
    put_target(350, 100);
    double c1[3] = {350, 100, p->target_height_mm};
    sim_head_angles(&pan, &tilt, p, c1);
    CHECK_EQ(look(pan + 1.2, tilt, SIM_CLS_GREEN, c1, &b, tr), 0);
    sim_world_free(&w);
    return dr_test_end();
}
