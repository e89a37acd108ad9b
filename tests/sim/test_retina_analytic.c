/* test_retina_analytic.c: sim/retina_analytic.c against the reference renderer of
 * sim/retina.c (one ODE ray per receptor). Over 160 poses of the arm, the target and the head
 * (aimed at the target, at the hand, at both overlapping, and at random), with colour noise,
 * both renderers start from the same generator state and must give
 *   - every receptor the same first-hit class and the same classes met,
 *   - the same generator state after the frame (the analytic renderer jumps over the
 *     reference's draws),
 *   - the same segmentation wherever neither renderer's noise flipped a receptor, and then the
 *     same blobs (count, area, confidence equal, centres within 1e-12 image-plane units: the
 *     stated tolerance, only the summation's rounding), in at least 40 % of the frames at the
 *     default pixel_noise (0.05: ~0.3 flips per frame and renderer);
 *   - colours (sim_retina_rgb) that segment as the receptor is segmented;
 *   - for frames limited to one colour (sim_retina_render's classes, as the world renders for
 *     its head), that colour's blob bit for bit and the generator state of the whole frame,
 *     every receptor the whole frame's or skipped where the whole frame has nothing of that
 *     colour, most receptors skipped, and skipped noise-flip candidates rendered late.
 * The noise itself is checked by its statistics: at pixel_noise 0.12 and 0.3, the receptors
 * of each class segmented otherwise than their noiseless colour, and as what, counted over
 * many frames, agree with sim_retina_noise_p's probabilities within 5 standard deviations, for
 * the analytic renderer and for the reference's own draws alike. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/retina_internal.h"
#include "sim/world.h"
#include "tests/testlib.h"

static sim_world_t w;
static sim_retina_t ref;

static int same_seg(const sim_retina_t *a, const sim_retina_t *b)
{
    return memcmp(a->seg, b->seg, (size_t)a->n) == 0;
}

/* |k - n p| within 5 sd of a binomial (and 3 counts for rare outcomes). */
static int binomial_ok(long k, long n, double p)
{
    double mu = (double)n * p, sd = sqrt((double)n * p * (1 - p));
    return fabs((double)k - mu) <= 5 * sd + 3;
}

/* The frame limited to class cls (sim_retina_render's classes) against the whole frame full,
 * both from the generator state g0: the same blob of cls (bit for bit, and its return value),
 * the same generator state after, every receptor either the whole frame's or skipped (sky, no
 * class met) where the whole frame neither sees, meets nor segments cls; the blob of the other
 * colour is refused. Adds the receptors skipped to *skipped. */
static sim_retina_t roi_full;
static int roi_check(const sim_scene_t *scene, const double head_mm[3], double pan, double tilt,
                     const sim_rng_t *g0, int cls, unsigned long *skipped)
{
    sim_rng_t a = *g0, b = *g0;
    sim_retina_render(&roi_full, scene, head_mm, pan, tilt, &a, SIM_RETINA_ALL);
    unsigned long sk0 = w.retina.skipped_rays;
    sim_retina_render(&w.retina, scene, head_mm, pan, tilt, &b, 1u << cls);
    unsigned long sk = w.retina.skipped_rays - sk0;
    *skipped += sk;
    int ok = memcmp(&a, &b, sizeof a) == 0;
    sim_blob_t bf, br;
    int sf = sim_retina_blob(&roi_full, cls, &bf), sr = sim_retina_blob(&w.retina, cls, &br);
    ok &= sf == sr && memcmp(&bf, &br, sizeof bf) == 0;
    ok &= sim_retina_blob(&w.retina, cls == SIM_CLS_GREEN ? SIM_CLS_RED : SIM_CLS_GREEN, &br) == -1;
    ok &= br.count == 0 && sim_retina_blob(&roi_full, SIM_CLS_RED, &br) >= 0;
    unsigned long differ = 0;
    const unsigned bit = 1u << cls;
    for (int i = 0; i < roi_full.n; i++) {
        if (roi_full.cls[i] == w.retina.cls[i] && roi_full.meets[i] == w.retina.meets[i] &&
            roi_full.seg[i] == w.retina.seg[i])
            continue;
        differ++;
        ok &= w.retina.cls[i] == SIM_CLS_NONE && w.retina.meets[i] == 0 && w.retina.seg[i] == 0;
        ok &= roi_full.cls[i] != cls && !(roi_full.meets[i] & bit) && !(roi_full.seg[i] & bit);
    }
    ok &= differ <= sk;
    return ok;
}

static int same_frame(const sim_retina_t *a, const sim_retina_t *b, int *bad_receptor)
{
    for (int i = 0; i < a->n; i++)
        if (a->cls[i] != b->cls[i] || a->meets[i] != b->meets[i]) {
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
    int seg_same = 0, seg_same_blobs_differ = 0;
    int seen[5] = {0};
    int bad = -1;
    unsigned long rays = 0, roi_skipped = 0;
    int roi_frames = 0, roi_same = 0;
    roi_full = w.retina;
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
        sim_retina_render(&w.retina, &w.scene, p->head_mm, pan, tilt, &r1, SIM_RETINA_ALL);
        sim_retina_render(&ref, &w.scene, p->head_mm, pan, tilt, &r2, SIM_RETINA_ALL);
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
        int ss = same_seg(&w.retina, &ref);
        seg_same += ss;
        int rs = 1;
        for (int i = 0; i < w.retina.n; i += 7) {
            float c[3];
            sim_retina_rgb(&w.retina, i, c);
            rs &= sim_retina_segment(c) == w.retina.seg[i];
        }
        rgb_same += rs;
        for (int i = 0; i < w.retina.n; i++)
            seen[w.retina.cls[i]]++;
        for (int cls = SIM_CLS_GREEN; cls <= SIM_CLS_RED; cls++) {
            sim_blob_t a, b;
            int sa = sim_retina_blob(&w.retina, cls, &a), sb = sim_retina_blob(&ref, cls, &b);
            sim_rng_t g0;
            sim_rng_seed(&g0, 1000 + (uint64_t)pose);
            static sim_retina_t keep; /* the whole frame, while roi_check renders */
            keep = w.retina;
            roi_same += roi_check(&w.scene, p->head_mm, pan, tilt, &g0, cls, &roi_skipped);
            roi_frames++;
            keep.skipped_rays = w.retina.skipped_rays;
            keep.late_rays = w.retina.late_rays;
            keep.noise_flips = w.retina.noise_flips;
            keep.fallback_rays = w.retina.fallback_rays;
            keep.rays = w.retina.rays;
            keep.frames = w.retina.frames;
            w.retina = keep;
            if (!sa && !sb)
                continue;
            blobs++;
            double e = hypot(a.x - b.x, a.y - b.y);
            int same_blob = sa == sb && a.count == b.count && e <= 1e-12 && a.area == b.area &&
                            a.confidence == b.confidence;
            if (ss) {
                if (e > worst_centre)
                    worst_centre = e;
                blobs_same += same_blob;
                seg_same_blobs_differ += !same_blob;
            }
        }
    }
    double share = (double)w.retina.fallback_rays / (double)rays;
    printf("%d frames: %d the same classes and classes met receptor by receptor, %d the same "
           "generator state after, %d the same segmentation (in those, %d blobs the same, %d not, "
           "worst centre difference %.3g), %d with consistent colours; %d blobs; receptors "
           "seeing none/table/grey/green/red: %d/%d/%d/%d/%d; rays handed to ODE: %lu (%.3f %%), "
           "segmentation flipped by the noise for %lu receptors; ODE ray collisions %lu "
           "(reference %lu)\n",
           frames, frames_same, rng_same, seg_same, blobs_same, seg_same_blobs_differ,
           worst_centre, rgb_same, blobs, seen[0], seen[1], seen[2], seen[3], seen[4],
           w.retina.fallback_rays, 100 * share, w.retina.noise_flips, w.retina.rays, ref.rays);
    /* frames limited to one colour: that colour's blob and the generator as the whole frame's,
     * most receptors skipped, and skipped flip candidates rendered late */
    printf("frames limited to one colour: %d, %d with the whole frame's blob, generator and "
           "receptors; %lu receptors skipped (%.1f %%), %lu of them rendered late (noise flip "
           "candidates)\n", roi_frames, roi_same, roi_skipped,
           100.0 * (double)roi_skipped / ((double)roi_frames * w.retina.n), w.retina.late_rays);
    CHECK_EQ(roi_same, roi_frames);
    CHECK(roi_skipped > (unsigned long)roi_frames * (unsigned long)w.retina.n / 2);
    CHECK(w.retina.late_rays > 0);
    CHECK_EQ(frames_same, frames);
    CHECK_EQ(rng_same, frames);
    CHECK_EQ(rgb_same, frames);
    CHECK_EQ(seg_same_blobs_differ, 0);
    CHECK(seg_same >= frames * 4 / 10);
    CHECK(worst_centre <= 1e-12);
    /* the poses cover what the camera sees in the experiment */
    CHECK(blobs > 160);
    for (int c = 0; c < 5; c++)
        CHECK(seen[c] > 1000);
    /* the ODE fallback is the exception (edges; ties only where two tops are level) */
    CHECK(share < 0.05);
    /* the noise's statistics: per true class, how often and as what the segmentation differs
     * from the noiseless colour's, against sim_retina_noise_p, for both renderers */
    static const double noise[2] = {0.12, 0.3};
    for (int k = 0; k < 2; k++) {
        w.retina.pixel_noise = ref.pixel_noise = noise[k];
        long n_cls[5] = {0}, k_out[2][5][3] = {{{0}}};
        int nrng = 0, nf = 0;
        for (int pose = 0; pose < 40; pose++) {
            double pan = -0.6 + 0.03 * pose, tilt = -0.5 - 0.012 * pose;
            sim_rng_t r1, r2;
            sim_rng_seed(&r1, 5000 + (uint64_t)(100 * k + pose));
            r2 = r1;
            sim_retina_render(&w.retina, &w.scene, p->head_mm, pan, tilt, &r1, SIM_RETINA_ALL);
            sim_retina_render(&ref, &w.scene, p->head_mm, pan, tilt, &r2, SIM_RETINA_ALL);
            nf++;
            nrng += memcmp(&r1, &r2, sizeof r1) == 0;
            CHECK(same_frame(&w.retina, &ref, &bad));
            for (int i = 0; i < w.retina.n; i++) {
                int c = w.retina.cls[i];
                n_cls[c]++;
                k_out[0][c][sim_retina_outcome(w.retina.seg[i])]++;
                k_out[1][c][sim_retina_outcome(ref.seg[i])]++;
            }
        }
        CHECK_EQ(nrng, nf);
        int flips_seen = 0;
        for (int c = 0; c < 5; c++) {
            double pc[3];
            sim_retina_noise_p(pc, c, noise[k]);
            for (int o = 0; o < 3; o++) {
                printf("pixel_noise %.2f class %d: %ld receptors, outcome %d: expected %.1f, "
                       "analytic %ld, reference %ld\n", noise[k], c, n_cls[c], o,
                       (double)n_cls[c] * pc[o], k_out[0][c][o], k_out[1][c][o]);
                CHECK(binomial_ok(k_out[0][c][o], n_cls[c], pc[o]));
                CHECK(binomial_ok(k_out[1][c][o], n_cls[c], pc[o]));
                if (o != sim_retina_outcome(w.retina.seg0[c]))
                    flips_seen += k_out[0][c][o] > 0;
            }
        }
        CHECK(flips_seen >= 3); /* the statistics were tested on real flips */
    }
    w.retina.pixel_noise = ref.pixel_noise = p->pixel_noise;
    /* no noise (rng NULL): both give the noiseless segmentation */
    sim_retina_render(&w.retina, &w.scene, p->head_mm, 0.5, -0.9, NULL, SIM_RETINA_ALL);
    sim_retina_render(&ref, &w.scene, p->head_mm, 0.5, -0.9, NULL, SIM_RETINA_ALL);
    CHECK(same_frame(&w.retina, &ref, &bad));
    CHECK(same_seg(&w.retina, &ref));
    /* the default renderer is process-wide and selectable */
    sim_retina_set_default_renderer(SIM_RETINA_ODE);
    CHECK_EQ(sim_retina_default_renderer(), SIM_RETINA_ODE);
    sim_retina_set_default_renderer(SIM_RETINA_ANALYTIC);
    CHECK_EQ(sim_retina_default_renderer(), SIM_RETINA_ANALYTIC);
    dGeomDestroy(ref.ray);
    sim_world_free(&w);
    /* a plant with the disc's top level with the target's (coplanar tops): the rays where they
     * tie take ODE's arithmetic and agree with the reference receptor by receptor */
    cfg.plant.marker_height_mm = cfg.plant.target_height_mm;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    ref = w.retina;
    ref.ray = dCreateRay(0, 10.0);
    ref.renderer = SIM_RETINA_ODE;
    int lv_frames = 0, lv_same = 0;
    unsigned long fb1 = w.retina.fallback_rays;
    for (int pose = 0; pose < 40; pose++) {
        double q[2], qd[2] = {0, 0};
        for (int j = 0; j < 2; j++)
            q[j] = sim_rng_range(&g, w.plant.q_min_rad[j] + 0.05, w.plant.q_max_rad[j] - 0.05);
        sim_arm_set_state(&w.arm, q, qd);
        double hand[2];
        sim_arm_hand_mm(&w.arm, hand);
        double at[3] = {hand[0] + sim_rng_range(&g, -30, 30), hand[1] + sim_rng_range(&g, -30, 30),
                        0};
        dGeomSetPosition(w.target_geom, at[0] * 0.001, at[1] * 0.001,
                         0.5 * w.plant.target_height_mm * 0.001);
        double pan, tilt;
        sim_head_angles(&pan, &tilt, &w.plant, at);
        sim_retina_render(&w.retina, &w.scene, w.plant.head_mm, pan, tilt, NULL, SIM_RETINA_ALL);
        sim_retina_render(&ref, &w.scene, w.plant.head_mm, pan, tilt, NULL, SIM_RETINA_ALL);
        lv_frames++;
        lv_same += same_frame(&w.retina, &ref, &bad) && same_seg(&w.retina, &ref);
    }
    printf("level tops: %d frames, %d the same receptor by receptor; %lu rays took the "
           "reference's arithmetic\n", lv_frames, lv_same, w.retina.fallback_rays - fb1);
    CHECK_EQ(lv_same, lv_frames);
    CHECK(w.retina.fallback_rays - fb1 > 100); /* the ties were there */
    dGeomDestroy(ref.ray);
    sim_world_free(&w);
    return dr_test_end();
}
