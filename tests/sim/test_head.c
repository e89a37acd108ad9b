/* test_head.c: sim/head.c through the world: gaze control fixates the calibrated targets and
 * the hand; the fixation point of the published angles lands on them within the retina's
 * resolution; a hand out of view gives no fixation; tracking publishes at its rate; the ideal
 * head (no camera) fixates the ground truth within the fixation noise after its saccade.
 * The learned gaze map (issue 18 part 3): an uncalibrated head (wrong servo gains, the pan axis
 * reversed, the camera rolled 15 deg), where the tuned map never fixates, learns to fixate
 * within 0.5 deg in a bounded number of saccades over several seeds (tests/sim/gaze_probe.h:
 * the head on projected points, simulated time only), and fixates the calibrated targets and
 * the hand through the world's retina. */
#include <math.h>
#include <stdio.h>

#include "sim/world.h"
#include "tests/sim/gaze_probe.h"
#include "tests/testlib.h"

static sim_fixation_t last;
static int n_fix;

static void on_fix(void *ctx, const sim_fixation_t *f)
{
    (void)ctx;
    last = *f;
    n_fix++;
}

/* Step until a fixation arrives or max_s pass; returns the seconds it took (or -1). */
static double wait_fix(sim_world_t *w, double max_s)
{
    int n0 = n_fix;
    dr_us_t t0 = sim_world_now_us(w);
    while (n_fix == n0 && sim_world_now_us(w) - t0 < (dr_us_t)(max_s * 1e6))
        sim_world_step(w, sim_world_now_us(w));
    return n_fix > n0 ? (sim_world_now_us(w) - t0) * 1e-6 : -1;
}

static sim_world_t w; /* large: static */

/* The default world on evaluate:2 with its fixations to on_fix. */
static void eval_cfg(sim_world_cfg_t *cfg)
{
    sim_world_cfg_default(cfg);
    cfg->scenario.kind = SIM_SCEN_EVALUATE;
    cfg->scenario.count = 2;
    cfg->on_fixation = on_fix;
}

/* TARGET: each calibrated target twice, the published angles point at its centre; HAND:
 * the reach is recorded, then the marker is fixated. */
static void fixates_targets_and_hand(void)
{
    sim_world_cfg_t cfg;
    eval_cfg(&cfg);
    char err[256];
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    const sim_plant_t *p = &w.plant;

    /* TARGET: each calibrated target twice; the published angles point at its centre */
    double worst = 0, sum = 0;
    uint32_t seq = 0;
    for (int i = 0; i < 6; i++) {
        CHECK_EQ(sim_world_gaze_request(&w, 0, sim_world_now_us(&w)), 1);
        double t = wait_fix(&w, 2.0);
        CHECK(t > 0 && t < 1.0);
        CHECK_EQ(last.kind, 0);
        CHECK(last.seq == seq + 1);
        seq = last.seq;
        double xy[2];
        CHECK_EQ(sim_head_point(xy, p, last.pan_rad, last.tilt_rad, p->target_height_mm), 0);
        double e = hypot(xy[0] - w.scen.target_mm[0], xy[1] - w.scen.target_mm[1]);
        printf("TARGET %d at (%.0f, %.0f): fixated in %.3f s, point error %.2f mm, conf %.2f\n",
               w.scen.target_index + 1, w.scen.target_mm[0], w.scen.target_mm[1], t, e,
               last.confidence);
        CHECK(e < 8.0);
        CHECK(last.confidence > 0.95);
        sum += e;
        if (e > worst)
            worst = e;
        /* only one fixation per request */
        CHECK(wait_fix(&w, 0.3) < 0);
    }
    printf("fixation point error: mean %.2f mm, worst %.2f mm\n", sum / 6, worst);

    /* HAND: records the reach, then fixates the marker */
    CHECK_EQ(sim_world_gaze_request(&w, 1, sim_world_now_us(&w)), 1);
    CHECK_EQ(sim_world_n_reaches(&w), 1);
    double t = wait_fix(&w, 2.0);
    CHECK(t > 0);
    CHECK_EQ(last.kind, 1);
    double hand[2], xy[2];
    sim_arm_hand_mm(&w.arm, hand);
    CHECK_EQ(sim_head_point(xy, p, last.pan_rad, last.tilt_rad, p->marker_height_mm), 0);
    printf("HAND at (%.1f, %.1f): fixated in %.3f s, point error %.2f mm\n", hand[0], hand[1], t,
           hypot(xy[0] - hand[0], xy[1] - hand[1]));
    CHECK(hypot(xy[0] - hand[0], xy[1] - hand[1]) < 8.0);
    const sim_reach_t *r = sim_world_reach(&w, 0);
    CHECK(r != NULL);
    if (r) {
        CHECK_NEAR(r->error_mm, hypot(r->hand_mm[0] - r->target_mm[0],
                                      r->hand_mm[1] - r->target_mm[1]), 1e-9);
        CHECK_NEAR(r->hand_mm[0], hand[0], 1e-6);
    }
    sim_world_free(&w);
}

/* A hand the head cannot bring into view (outside its pan range by more than the field of
 * view): it searches, publishes nothing, and the request times out. */
static void hand_out_of_view_times_out(void)
{
    sim_world_cfg_t cfg;
    char err[256];
    eval_cfg(&cfg);
    cfg.plant.fov_deg = 16;
    cfg.plant.fovea_deg = 1;
    cfg.plant.pan_range_rad[0] = 0.6;
    cfg.plant.head_rest_rad[0] = 0.9;
    n_fix = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    CHECK_EQ(sim_world_gaze_request(&w, 1, 0), 1);
    CHECK(wait_fix(&w, cfg.plant.seek_timeout_s + 0.5) < 0);
    CHECK_EQ(w.head.timeouts, 1);
    CHECK_EQ(w.head.mode, SIM_HEAD_IDLE);
    CHECK(w.head.frames_unseen > 10); /* it did search */
    sim_world_free(&w);
}

/* Tracking: fixations at head.track_rate_hz while the target moves at 80 mm/s. */
static void tracks_at_its_rate(void)
{
    sim_world_cfg_t cfg;
    char err[256];
    double xy[2];
    sim_world_cfg_default(&cfg);
    cfg.scenario.kind = SIM_SCEN_TRACK;
    cfg.on_fixation = on_fix;
    n_fix = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    CHECK_EQ(sim_world_gaze_request(&w, 0, 0), 1);
    double worst_track = 0;
    int n_prev = 0;
    while (!sim_world_done(&w) && sim_world_now_us(&w) < 8000000) {
        sim_world_step(&w, sim_world_now_us(&w));
        if (n_fix != n_prev && sim_world_now_us(&w) > 1000000) {
            sim_head_point(xy, &w.plant, last.pan_rad, last.tilt_rad, w.plant.target_height_mm);
            double e = hypot(xy[0] - w.scen.target_mm[0], xy[1] - w.scen.target_mm[1]);
            if (e > worst_track)
                worst_track = e;
        }
        n_prev = n_fix;
    }
    double path = hypot(w.plant.track_to_mm[0] - w.plant.track_from_mm[0],
                        w.plant.track_to_mm[1] - w.plant.track_from_mm[1]);
    double dur = path / w.plant.track_speed_mmps + 1.0;
    printf("tracking: done %d after %.2f s, %d fixations (%.1f Hz), worst lag %.1f mm\n",
           sim_world_done(&w), sim_world_now_us(&w) * 1e-6, n_fix, n_fix / dur, worst_track);
    CHECK(sim_world_done(&w));
    CHECK_NEAR(n_fix / dur, w.plant.track_rate_hz, 0.6);
    CHECK(worst_track < 25.0);
    sim_world_free(&w);
}

/* The ideal head (SIM_HEAD_MODEL_IDEAL): no camera frame; a fixation SIM_HEAD_IDEAL_SACCADE_US
 * after each request, its angles the ground truth towards the target's or the marker's top
 * within +-head.fix_error_deg per axis, confidence 1; tracking at head.track_rate_hz. */
static void ideal_head(void)
{
    sim_world_cfg_t cfg;
    char err[256];
    eval_cfg(&cfg);
    cfg.head_model = SIM_HEAD_MODEL_IDEAL;
    n_fix = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    const sim_plant_t *p = &w.plant;
    double a = p->fix_error_deg * 0.017453292519943295;
    for (int i = 0; i < 3; i++) {
        CHECK_EQ(sim_world_gaze_request(&w, 0, sim_world_now_us(&w)), 1);
        double t = wait_fix(&w, 1.0);
        CHECK_NEAR(t, SIM_HEAD_IDEAL_SACCADE_US * 1e-6, 1.5 * p->dt_s);
        CHECK_EQ(last.kind, 0);
        CHECK(last.confidence == 1.0);
        double pan, tilt, xyz[3] = {w.scen.target_mm[0], w.scen.target_mm[1],
                                    p->target_height_mm};
        sim_head_angles(&pan, &tilt, p, xyz);
        CHECK(fabs(last.pan_rad - pan) <= a && fabs(last.tilt_rad - tilt) <= a);
        CHECK(wait_fix(&w, 0.3) < 0); /* one per request */
    }
    CHECK_EQ(sim_world_gaze_request(&w, 1, sim_world_now_us(&w)), 1);
    CHECK_EQ(sim_world_n_reaches(&w), 1);
    double hand[2];
    sim_arm_hand_mm(&w.arm, hand);
    CHECK(wait_fix(&w, 1.0) > 0);
    CHECK_EQ(last.kind, 1);
    double pan, tilt, xyz[3] = {hand[0], hand[1], p->marker_height_mm};
    sim_head_angles(&pan, &tilt, p, xyz);
    CHECK(fabs(last.pan_rad - pan) <= a && fabs(last.tilt_rad - tilt) <= a);
    CHECK_EQ(w.frames, 0); /* no camera */
    sim_world_free(&w);

    /* the same seed gives the same fixations */
    sim_fixation_t first[2];
    for (int run = 0; run < 2; run++) {
        CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
        sim_world_gaze_request(&w, 0, 0);
        wait_fix(&w, 1.0);
        first[run] = last;
        sim_world_free(&w);
    }
    CHECK(first[0].pan_rad == first[1].pan_rad && first[0].tilt_rad == first[1].tilt_rad);

    cfg.scenario.kind = SIM_SCEN_TRACK;
    n_fix = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    CHECK_EQ(sim_world_gaze_request(&w, 0, 0), 1);
    while (!sim_world_done(&w) && sim_world_now_us(&w) < 8000000)
        sim_world_step(&w, sim_world_now_us(&w));
    double path = hypot(p->track_to_mm[0] - p->track_from_mm[0],
                        p->track_to_mm[1] - p->track_from_mm[1]);
    double dur = path / p->track_speed_mmps + 1.0;
    CHECK(sim_world_done(&w));
    CHECK_NEAR(n_fix / dur, p->track_rate_hz, 0.6);
    sim_world_free(&w);

    cfg.head_model = 7; /* unknown */
    err[0] = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), -1);
    CHECK(err[0] != 0);
}

/* sim/plants/uncalibrated_head.ini's faults on the default plant. */
static void uncalibrated(sim_plant_t *p, int gaze_map)
{
    sim_plant_default(p);
    p->servo_gain[0] = 1.3;
    p->servo_gain[1] = 0.8;
    p->axis_sign[0] = -1;
    p->roll_deg = 15;
    p->gaze_map = gaze_map;
}

#define ACC_RUN 10        /* gaze requests in a row within 0.5 deg: "accurate" */
#define ACC_SACCADES 150  /* saccades it may take to get there, the ACC_RUN requests' own
                           * included (seeds 1-5 measured 30..70; bench_gaze, which counts the
                           * saccades before the run, 7..23 over seeds 1-10) */

static gaze_probe_t probe; /* large: static */

/* Learned map, uncalibrated head, seeds 1-5: within ACC_SACCADES saccades it fixates
 * ACC_RUN requests in a row within 0.5 deg; its last 30 requests all fixate, at least 29 of
 * them within 0.5 deg and all within 0.6 deg (a fixation is the measured centre under
 * head.fix_error_deg, 0.4 deg; the centroid's noise puts a rare one just past 0.5), in under
 * 3.5 saccades each on average; the saccades' residuals shrank. */
static void uncalibrated_head_learns_to_fixate(void)
{
    sim_plant_t p;
    uncalibrated(&p, 1);
    for (uint32_t seed = 1; seed <= 5; seed++) {
        gaze_probe_init(&probe, &p, seed);
        int run = 0, n_req = 120;
        long acc_at = -1;
        unsigned long sac_last = 0;
        int fixed_last = 0, acc_last = 0;
        double land_first = 0, land_last = 0, worst_last = 0;
        int n_land_first = 0, n_land_last = 0;
        for (int i = 0; i < n_req; i++) {
            double xyz[3];
            gaze_probe_point(&probe, xyz);
            gaze_probe_look_t o = gaze_probe_look(&probe, xyz);
            int ok = o.fixated && o.err_deg <= 0.5;
            run = ok ? run + 1 : 0;
            if (run == ACC_RUN && acc_at < 0)
                acc_at = (long)probe.h.saccades;
            if (i < 10 && o.first_land_deg >= 0) {
                land_first += o.first_land_deg;
                n_land_first++;
            }
            if (i >= n_req - 30) {
                sac_last += o.saccades;
                fixed_last += o.fixated;
                acc_last += ok;
                if (o.fixated && o.err_deg > worst_last)
                    worst_last = o.err_deg;
                if (o.first_land_deg >= 0) {
                    land_last += o.first_land_deg;
                    n_land_last++;
                }
            }
        }
        printf("seed %u: accurate after %ld saccades; last 30: %d fixated, %d within 0.5 deg "
               "(worst %.2f deg), %.2f saccades each, first-saccade residual %.2f deg (first 10: "
               "%.2f); %lu lost, %lu samples\n",
               seed, acc_at, fixed_last, acc_last, worst_last, (double)sac_last / 30,
               n_land_last ? land_last / n_land_last : -1,
               n_land_first ? land_first / n_land_first : -1, probe.h.lost,
               probe.h.map.samples);
        CHECK(acc_at >= 0 && acc_at <= ACC_SACCADES);
        CHECK_EQ(fixed_last, 30);
        CHECK(acc_last >= 29 && worst_last < 0.6);
        CHECK((double)sac_last / 30 < 3.5);
        CHECK(n_land_first > 0 && n_land_last > 0);
        CHECK(land_last / n_land_last < land_first / n_land_first);
        CHECK(probe.h.map.samples > 0);
    }
}

/* The same head with the tuned map, or with the learned map's prior frozen, never fixates:
 * what the learning is for. */
static void uncalibrated_head_without_learning_fails(void)
{
    sim_plant_t p;
    for (int mode = 0; mode < 2; mode++) {
        uncalibrated(&p, mode); /* 0 tuned, 1 learned (frozen below) */
        gaze_probe_init(&probe, &p, 3);
        probe.h.learn = 0;
        int fixed = 0;
        for (int i = 0; i < 5; i++) {
            double xyz[3];
            gaze_probe_point(&probe, xyz);
            fixed += gaze_probe_look(&probe, xyz).fixated;
        }
        CHECK_EQ(fixed, 0);
        CHECK_EQ(probe.h.timeouts, 5);
        CHECK_EQ(probe.h.map.samples, 0);
    }
}

/* The learned map's saccades start only from a blob seen at the same place on two still
 * frames in a row: the first frame of a request, or a blob that jumped for one frame, starts
 * none (counted in jumps), and the saccade that follows starts from the confirmed position. */
static void saccade_waits_for_a_steady_blob(void)
{
    sim_plant_t p;
    sim_plant_default(&p); /* calibrated (no roll: the map sees the blob as given) */
    p.gaze_map = 1;
    static sim_head_t h;
    sim_head_init(&h, &p);
    sim_blob_t b = {10, 0.1, 0.0, 0.01, 1.0}, jump = {10, -0.2, 0.15, 0.01, 1.0};
    sim_head_look(&h, SIM_CLS_GREEN, 0, 0, 0.0);
    sim_head_frame(&h, &b, 0.02); /* first frame: nothing to compare with */
    CHECK_EQ(h.saccades, 0);
    sim_head_frame(&h, &jump, 0.04); /* jumped: put off */
    CHECK_EQ(h.saccades, 0);
    CHECK_EQ(h.jumps, 1);
    sim_head_frame(&h, &b, 0.06); /* back: a jump again from the last frame */
    CHECK_EQ(h.saccades, 0);
    CHECK_EQ(h.jumps, 2);
    sim_head_frame(&h, &b, 0.08); /* the same place twice: the saccade */
    CHECK_EQ(h.saccades, 1);
    CHECK_EQ(h.sac, SIM_SAC_FLYING);
    CHECK_NEAR(h.sac_r0[0], 0.1, 1e-12);
    CHECK_NEAR(h.sac_r0[1], 0.0, 1e-12);
}

/* Through the world's log-polar retina: the uncalibrated head with the learned map, after
 * some requests to learn on, fixates each calibrated target and the hand, the published
 * angles pointing at them as the calibrated head's do (test fixates_targets_and_hand). */
static void learned_map_in_the_world(void)
{
    sim_world_cfg_t cfg;
    char err[256];
    eval_cfg(&cfg);
    cfg.scenario.count = 10;
    uncalibrated(&cfg.plant, 1);
    n_fix = 0;
    CHECK_EQ(sim_world_init(&w, &cfg, err, sizeof err), 0);
    const sim_plant_t *p = &w.plant;
    int fixed = 0, late_ok = 0;
    for (int i = 0; i < 24; i++) {
        CHECK_EQ(sim_world_gaze_request(&w, 0, sim_world_now_us(&w)), 1);
        double t = wait_fix(&w, p->seek_timeout_s + 0.5);
        if (t < 0)
            continue;
        fixed++;
        double xy[2];
        CHECK_EQ(sim_head_point(xy, p, last.pan_rad, last.tilt_rad, p->target_height_mm), 0);
        double e = hypot(xy[0] - w.scen.target_mm[0], xy[1] - w.scen.target_mm[1]);
        if (i >= 12 && e < 8.0 && t < 1.5)
            late_ok++;
        CHECK(wait_fix(&w, 0.3) < 0); /* one fixation per request */
    }
    printf("learned map in the world: %d of 24 fixated, last 12: %d within 8 mm and 1.5 s; "
           "%lu saccades, %lu lost, %lu samples\n", fixed, late_ok, w.head.saccades,
           w.head.lost, w.head.map.samples);
    CHECK_EQ(late_ok, 12);
    CHECK(w.head.map.samples > 0);
    CHECK_EQ(sim_world_gaze_request(&w, 1, sim_world_now_us(&w)), 1);
    double t = wait_fix(&w, 2.0);
    CHECK(t > 0);
    CHECK_EQ(last.kind, 1);
    double hand[2], xy[2];
    sim_arm_hand_mm(&w.arm, hand);
    CHECK_EQ(sim_head_point(xy, p, last.pan_rad, last.tilt_rad, p->marker_height_mm), 0);
    CHECK(hypot(xy[0] - hand[0], xy[1] - hand[1]) < 8.0);
    sim_world_free(&w);
}

int main(void)
{
    DR_RUN(fixates_targets_and_hand);
    DR_RUN(hand_out_of_view_times_out);
    DR_RUN(tracks_at_its_rate);
    DR_RUN(ideal_head);
    DR_RUN(uncalibrated_head_learns_to_fixate);
    DR_RUN(uncalibrated_head_without_learning_fails);
    DR_RUN(saccade_waits_for_a_steady_blob);
    DR_RUN(learned_map_in_the_world);
    return dr_test_end();
}
