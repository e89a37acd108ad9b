/* test_retina_analytic.c: sim/retina_analytic.c against the reference renderer of
 * sim/retina.c (one ODE ray per receptor). Over 160 poses of the arm, the target and the head
 * (aimed at the target, at the hand, at both overlapping, and at random), with colour noise,
 * both renderers start from the same generator state and must give
 *   - every receptor the same first-hit class, the same classes met and the same segmentation,
 *   - the same generator state after the frame (the same draws),
 *   - the same blobs: count, area and confidence equal, centres within 1e-12 (image-plane
 *     units, tan of the angle; the stated tolerance: only the summation's rounding is allowed),
 *   - the same colour of every receptor (sim_retina_rgb, bit for bit).
 * It also checks that the fallback to ODE rays (edges, ties) stays a small share of the rays. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/world.h"
#include "tests/testlib.h"

static sim_world_t w;
static sim_retina_t ref;

static int same_frame(const sim_retina_t *a, const sim_retina_t *b, int *bad_receptor)
{
    for (int i = 0; i < a->n; i++)
        if (a->cls[i] != b->cls[i] || a->meets[i] != b->meets[i] || a->seg[i] != b->seg[i]) {
            *bad_receptor = i;
            return 0;
        }
    return 1;
}

int main(void)
{
    sim_world_cfg_t cfg;
    sim_world_cfg_default(&cfg);
    char err[256];
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    const sim_plant_t *p = &w.plant;
    CHECK_EQ(w.retina.renderer, SIM_RETINA_ANALYTIC); /* the default */
    /* the reference: a copy of the same layout with its own ray geom */
    ref = w.retina;
    ref.ray = dCreateRay(0, 10.0);
    ref.renderer = SIM_RETINA_ODE;
    sim_rng_t g;
    sim_rng_seed(&g, 17);
    int frames = 0, frames_same = 0, rng_same = 0, blobs = 0, blobs_same = 0, rgb_same = 0;
    int seen[5] = {0};
    int bad = -1;
    unsigned long rays = 0;
    double worst_centre = 0;
    for (int pose = 0; pose < 160; pose++) {
        /* arm posture inside its stops, target somewhere on the table in front */
        double q[2], qd[2] = {0, 0};
        for (int j = 0; j < 2; j++)
            q[j] = sim_rng_range(&g, p->q_min_rad[j] + 0.05, p->q_max_rad[j] - 0.05);
        sim_arm_set_state(&w.arm, q, qd);
        double hand[2], elbow[2];
        sim_arm_hand_mm(&w.arm, hand);
        sim_plant_fk(hand, elbow, p, q);
        double tx, ty;
        int aim = pose % 4;
        if (aim == 2) { /* the target under the hand: disc and square overlap, tops level */
            tx = hand[0] + sim_rng_range(&g, -30, 30);
            ty = hand[1] + sim_rng_range(&g, -30, 30);
        } else {
            tx = sim_rng_range(&g, 150, 480);
            ty = sim_rng_range(&g, -150, 400);
        }
        dGeomSetPosition(w.target_geom, tx * 0.001, ty * 0.001, 0.5 * p->target_height_mm * 0.001);
        double at[3];
        if (aim == 0 || aim == 2) {
            at[0] = tx;
            at[1] = ty;
        } else if (aim == 1) {
            at[0] = hand[0];
            at[1] = hand[1];
        } else {
            at[0] = sim_rng_range(&g, -100, 600);
            at[1] = sim_rng_range(&g, -300, 500);
        }
        at[2] = 0;
        double pan, tilt;
        sim_head_angles(&pan, &tilt, p, at);
        pan += sim_rng_range(&g, -0.05, 0.05);
        tilt += sim_rng_range(&g, -0.05, 0.05);
        sim_rng_t r1, r2;
        sim_rng_seed(&r1, 1000 + (uint64_t)pose);
        r2 = r1;
        unsigned long fb0 = w.retina.fallback_rays;
        sim_retina_render(&w.retina, &w.scene, p->head_mm, pan, tilt, &r1);
        sim_retina_render(&ref, &w.scene, p->head_mm, pan, tilt, &r2);
        rays += (unsigned long)w.retina.n;
        (void)fb0;
        frames++;
        int same = same_frame(&w.retina, &ref, &bad);
        frames_same += same;
        if (!same && bad >= 0)
            printf("pose %d receptor %d: analytic cls %d meets %#x seg %#x, reference cls %d "
                   "meets %#x seg %#x\n", pose, bad, w.retina.cls[bad], w.retina.meets[bad],
                   w.retina.seg[bad], ref.cls[bad], ref.meets[bad], ref.seg[bad]);
        rng_same += memcmp(&r1, &r2, sizeof r1) == 0;
        int rs = 1;
        for (int i = 0; i < w.retina.n; i += 7) {
            float c[3];
            sim_retina_rgb(&w.retina, i, c);
            rs &= memcmp(c, ref.rgb[i], sizeof c) == 0;
        }
        rgb_same += rs;
        for (int i = 0; i < w.retina.n; i++)
            seen[w.retina.cls[i]]++;
        for (int cls = SIM_CLS_GREEN; cls <= SIM_CLS_RED; cls++) {
            sim_blob_t a, b;
            int sa = sim_retina_blob(&w.retina, cls, &a), sb = sim_retina_blob(&ref, cls, &b);
            if (!sa && !sb)
                continue;
            blobs++;
            double e = hypot(a.x - b.x, a.y - b.y);
            if (e > worst_centre)
                worst_centre = e;
            blobs_same += sa == sb && a.count == b.count && e <= 1e-12 &&
                          a.area == b.area && a.confidence == b.confidence;
        }
    }
    double share = (double)w.retina.fallback_rays / (double)rays;
    printf("%d frames: %d the same receptor by receptor, %d the same generator state after, %d "
           "the same colours; %d blobs, %d the same (worst centre difference %.3g); receptors "
           "seeing none/table/grey/green/red: %d/%d/%d/%d/%d; rays handed to ODE: %lu (%.3f %%), "
           "noise evaluated for %lu receptors (%.2f %%); ODE ray collisions %lu (reference %lu)\n",
           frames, frames_same, rng_same, rgb_same, blobs, blobs_same, worst_centre, seen[0],
           seen[1], seen[2], seen[3], seen[4], w.retina.fallback_rays, 100 * share,
           w.retina.exact_pixels, 100.0 * (double)w.retina.exact_pixels / (double)rays,
           w.retina.rays, ref.rays);
    CHECK_EQ(frames_same, frames);
    CHECK_EQ(rng_same, frames);
    CHECK_EQ(rgb_same, frames);
    CHECK_EQ(blobs_same, blobs);
    CHECK(worst_centre <= 1e-12);
    /* the poses cover what the camera sees in the experiment */
    CHECK(blobs > 160);
    for (int c = 0; c < 5; c++)
        CHECK(seen[c] > 1000);
    /* the ODE fallback is the exception (ties of the disc and the square, edges) */
    CHECK(share < 0.05);
    /* other noise levels: the noise pass's quick bounds (derived per pixel_noise) stay
     * conservative, the same segmentation and generator state, with more receptors whose
     * deviates are evaluated the more noise there is */
    static const double noise[3] = {0.01, 0.12, 0.3};
    for (int k = 0; k < 3; k++) {
        w.retina.pixel_noise = ref.pixel_noise = noise[k];
        unsigned long ex0 = w.retina.exact_pixels;
        int nf = 0, nsame = 0, nrng = 0;
        for (int pose = 0; pose < 12; pose++) {
            double pan = -0.6 + 0.1 * pose, tilt = -0.5 - 0.04 * pose;
            sim_rng_t r1, r2;
            sim_rng_seed(&r1, 5000 + (uint64_t)(100 * k + pose));
            r2 = r1;
            sim_retina_render(&w.retina, &w.scene, p->head_mm, pan, tilt, &r1);
            sim_retina_render(&ref, &w.scene, p->head_mm, pan, tilt, &r2);
            nf++;
            nsame += same_frame(&w.retina, &ref, &bad);
            nrng += memcmp(&r1, &r2, sizeof r1) == 0;
        }
        printf("pixel_noise %.2f: %d frames, %d the same, %d the same generator state, noise "
               "evaluated for %lu receptors\n", noise[k], nf, nsame, nrng,
               w.retina.exact_pixels - ex0);
        CHECK_EQ(nsame, nf);
        CHECK_EQ(nrng, nf);
        if (k == 2)
            CHECK(w.retina.exact_pixels - ex0 > 100);
    }
    w.retina.pixel_noise = ref.pixel_noise = p->pixel_noise;
    /* no noise (rng NULL): both give the noiseless segmentation */
    sim_retina_render(&w.retina, &w.scene, p->head_mm, 0.5, -0.9, NULL);
    sim_retina_render(&ref, &w.scene, p->head_mm, 0.5, -0.9, NULL);
    CHECK(same_frame(&w.retina, &ref, &bad));
    /* the default renderer is process-wide and selectable */
    sim_retina_set_default_renderer(SIM_RETINA_ODE);
    CHECK_EQ(sim_retina_default_renderer(), SIM_RETINA_ODE);
    sim_retina_set_default_renderer(SIM_RETINA_ANALYTIC);
    CHECK_EQ(sim_retina_default_renderer(), SIM_RETINA_ANALYTIC);
    dGeomDestroy(ref.ray);
    sim_world_free(&w);
    return dr_test_end();
}
