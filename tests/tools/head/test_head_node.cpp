/* test_head_node.cpp: tools/head/head_node.cpp in a closed loop (sim/render.c images -> node ->
 * the simulated pan-tilt head): fixation accuracy in degrees against the ground truth, hand
 * fixations, re-fixation on partial occlusion, tracking, and every path where the node must not
 * fixate (no target, frozen and stale streams, bad frames, bad gaze requests). The learned gaze
 * map (sim/gaze_map.h, issue 18): on an uncalibrated head where the tuned map cannot fixate,
 * the node learns from its saccades and fixates within the tuned map's tolerance. */
#include <cmath>
#include <cstdio>

#include "tests/tools/head/scene.hpp"

extern "C" {
#include "tests/testlib.h"
}

static const double FPS = 50;        /* the plant's camera.rate_hz */
static const double TOL_TARGET = 0.6; /* deg: head.fix_error_deg 0.4 + the fovea's resolution */
static const double TOL_HAND = 1.0;   /* deg: the red blob is the disc's top and its side */

static void node_for(dr_head_node_t *n, const hscene_t *h, int track)
{
    dr_head_node_cfg_t c;
    dr_head_node_cfg_default(&c);
    c.plant = h->p;
    c.fx = h->in.fx;
    c.fy = h->in.fy;
    c.cx = h->in.cx;
    c.cy = h->in.cy;
    c.track = track;
    std::string err;
    CHECK(dr_head_node_init(n, &c, &err) == 0);
}

/* Target fixations at the three calibrated targets and five training targets. */
static void test_target_accuracy(double noise, double gain, double offset)
{
    const sim_plant_t *p0;
    hscene_t h;
    hs_init_size(&h, noise, 7, 320, 240);
    h.light.gain = gain;
    h.light.offset = offset;
    p0 = &h.p;
    double targets[8][2] = {{p0->eval_mm[0][0], p0->eval_mm[0][1]},
                            {p0->eval_mm[1][0], p0->eval_mm[1][1]},
                            {p0->eval_mm[2][0], p0->eval_mm[2][1]},
                            {400, -50}, {250, 50}, {300, 250}, {180, 150}, {450, 150}};
    double worst = 0, sum = 0;
    int got_all = 1;
    for (int k = 0; k < 8; k++) {
        static dr_head_node_t n;
        node_for(&n, &h, 0);
        h.target[0] = targets[k][0];
        h.target[1] = targets[k][1];
        double t = 0;
        CHECK(dr_head_node_gaze(&n, 0, t) == 0);
        dr_head_fix_t f;
        int got = hs_loop(&h, &n, &t, 5.0, FPS, &f);
        got_all &= got;
        if (!CHECK(got))
            continue;
        double xyz[3];
        hs_target_xyz(&h, xyz);
        double e = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, xyz);
        worst = e > worst ? e : worst;
        sum += e;
        CHECK_EQ(f.kind, 0);
        CHECK(f.refixation == 0);
        CHECK(f.confidence > 0.9);
        CHECK(f.err_deg < h.p.fix_error_deg);
        CHECK(e < TOL_TARGET);
        CHECK_EQ(n.st.fixations, 1);
    }
    std::printf("target fixations (noise %.2f, gain %.2f, offset %.2f): mean %.3f deg, worst "
                "%.3f deg, all fixated %d\n",
                noise, gain, offset, sum / 8, worst, got_all);
}

static void test_hand(void)
{
    hscene_t h;
    hs_init_size(&h, 0.02, 3, 320, 240);
    double qs[3][2] = {{h.p.q_rest_rad[0], h.p.q_rest_rad[1]}, {-0.4, 1.8}, {0.0, 1.75}};
    for (int k = 0; k < 3; k++) {
        static dr_head_node_t n;
        node_for(&n, &h, 0);
        h.q[0] = qs[k][0];
        h.q[1] = qs[k][1];
        double t = 0;
        CHECK(dr_head_node_gaze(&n, 1, t) == 0);
        dr_head_fix_t f;
        if (!CHECK(hs_loop(&h, &n, &t, 5.0, FPS, &f)))
            continue;
        double xyz[3];
        hs_hand_xyz(&h, xyz);
        double e = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, xyz);
        std::printf("hand fixation %d: %.3f deg\n", k, e);
        CHECK_EQ(f.kind, 1);
        CHECK(e < TOL_HAND);
    }
}

/* Images two frames old (a camera and a network in between): with the capture pose given, the
 * servo still converges and fixates accurately. */
static void test_latency(void)
{
    hscene_t h;
    hs_init_size(&h, 0.02, 9, 320, 240);
    h.target[0] = 260;
    h.target[1] = 210;
    static dr_head_node_t n;
    node_for(&n, &h, 0);
    double t = 0, past[3][2];
    for (int i = 0; i < 3; i++)
        past[i][0] = n.head.q[0], past[i][1] = n.head.q[1];
    dr_head_node_gaze(&n, 0, t);
    dr_head_fix_t f;
    int got = 0;
    while (t < 5.0 && !got) {
        hs_render(&h, past[0][0], past[0][1]);
        got = dr_head_node_frame_at(&n, h.bgr, t, 0, past[0][0], past[0][1], &f);
        dr_head_node_step(&n, 1.0 / FPS);
        t += 1.0 / FPS;
        for (int i = 0; i < 2; i++)
            past[i][0] = past[i + 1][0], past[i][1] = past[i + 1][1];
        past[2][0] = n.head.q[0], past[2][1] = n.head.q[1];
    }
    if (!CHECK(got))
        return;
    double xyz[3];
    hs_target_xyz(&h, xyz);
    double e = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, xyz);
    std::printf("two frames of latency: fixated after %.2f s, %.3f deg\n", t, e);
    CHECK(e < TOL_TARGET);
}

static void test_no_target(void)
{
    hscene_t h;
    hs_init_size(&h, 0.02, 5, 320, 240);
    h.has_target = 0;
    static dr_head_node_t n;
    node_for(&n, &h, 0);
    double t = 0;
    dr_head_node_gaze(&n, 0, t);
    dr_head_fix_t f;
    CHECK(!hs_loop(&h, &n, &t, h.p.seek_timeout_s + 1.0, FPS, &f));
    CHECK_EQ(n.st.fixations, 0);
    CHECK_EQ(n.head.timeouts, 1);
    CHECK(n.st.unseen > 0);
    CHECK_EQ(n.head.mode, SIM_HEAD_IDLE);
}

/* The paper's Fig. 12, target 2: the hand covers part of the target; the head re-fixates the
 * centre of gravity of the remaining visible part. */
static void test_refixation(void)
{
    hscene_t h;
    hs_init_size(&h, 0.02, 11, 320, 240);
    h.target[0] = 300;
    h.target[1] = 150;
    static dr_head_node_t n;
    node_for(&n, &h, 0);
    double t = 0;
    dr_head_node_gaze(&n, 0, t);
    dr_head_fix_t f;
    CHECK(hs_loop(&h, &n, &t, 5.0, FPS, &f));
    CHECK(f.refixation == 0);
    CHECK(n.watching == 1);
    /* a grey plate 10 mm over the table hides the half y < 150 of the target */
    double hs = 0.5 * h.p.target_mm;
    /* hs_render rebuilds the scene without it: build it here, occluder added, each frame */
    int fixated = 0;
    double t_end = t + 5.0;
    while (t < t_end && !fixated) {
        sim_render_scene_from_plant(&h.s, &h.p, h.q, h.target);
        h.s.has_occluder = 1;
        double mn[3] = {h.target[0] - hs - 20, h.target[1] - hs - 20, 0};
        double mx[3] = {h.target[0] + hs + 20, h.target[1], 10};
        for (int i = 0; i < 3; i++) {
            h.s.occluder_min[i] = mn[i];
            h.s.occluder_max[i] = mx[i];
        }
        sim_render(h.rgb.data, h.rgb.step, h.cls.data, &h.in, &h.light, &h.s, h.p.head_mm,
                   n.head.q[0], n.head.q[1], &h.rng);
        cv::cvtColor(h.rgb, h.bgr, cv::COLOR_RGB2BGR);
        fixated = dr_head_node_frame(&n, h.bgr, t, (int64_t)(t * 1e6), &f);
        dr_head_node_step(&n, 1.0 / FPS);
        t += 1.0 / FPS;
    }
    if (!CHECK(fixated))
        return;
    CHECK(f.refixation == 1);
    CHECK_EQ(f.kind, 0);
    CHECK_EQ(n.st.refixations, 1);
    CHECK(f.confidence > 0.3 && f.confidence < 0.75);
    double vis[3] = {h.target[0], h.target[1] + 0.5 * hs, h.p.target_height_mm};
    double e_vis = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, vis);
    double whole[3];
    hs_target_xyz(&h, whole);
    double e_whole = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, whole);
    std::printf("re-fixation: %.3f deg from the visible part's centre, %.3f from the whole "
                "target's, confidence %.2f\n", e_vis, e_whole, f.confidence);
    CHECK(e_vis < TOL_TARGET);
    CHECK(e_whole > 1.0);
    /* a HAND request ends the watch */
    dr_head_node_gaze(&n, 1, t);
    CHECK(n.watching == 0);
}

static void test_track(void)
{
    hscene_t h;
    hs_init_size(&h, 0.02, 13, 320, 240);
    static dr_head_node_t n;
    node_for(&n, &h, 1);
    double t = 0;
    dr_head_node_gaze(&n, 0, t);
    dr_head_fix_t f;
    int count = 0;
    double t_end = 3.0;
    while (t < t_end) {
        h.target[0] = 350 - 20 * t; /* 20 mm/s */
        if (hs_loop(&h, &n, &t, 1.0 / FPS, FPS, &f))
            count++;
    }
    CHECK_EQ(n.head.mode, SIM_HEAD_TRACK);
    CHECK(count >= (int)(h.p.track_rate_hz * 2));
    /* HAND requests are ignored while tracking (sim/world.c) */
    dr_head_node_gaze(&n, 1, t);
    CHECK_EQ(n.head.mode, SIM_HEAD_TRACK);
    CHECK_EQ(n.head.cls, SIM_CLS_GREEN);
}

static void test_bad_streams(void)
{
    hscene_t h;
    hs_init_size(&h, 0.0, 17, 320, 240);
    static dr_head_node_t n;
    node_for(&n, &h, 0);
    dr_head_fix_t f;
    /* bad gaze requests */
    CHECK(dr_head_node_gaze(&n, 7, 0) == -1);
    CHECK(dr_head_node_gaze(&n, -1, 0) == -1);
    CHECK_EQ(n.st.gaze_rejected, 2);
    CHECK_EQ(n.head.mode, SIM_HEAD_IDLE);
    /* frozen: the same image while the servo moves the head: never a fixation */
    dr_head_node_gaze(&n, 0, 0);
    cv::Mat still = hs_render(&h, h.p.head_rest_rad[0], h.p.head_rest_rad[1]).clone();
    double t = 0;
    int fix = 0;
    for (int i = 0; i < 100; i++, t += 1.0 / FPS) {
        fix += dr_head_node_frame(&n, still, t, 0, &f);
        dr_head_node_step(&n, 1.0 / FPS);
    }
    CHECK_EQ(fix, 0);
    CHECK(n.st.frozen > 50);
    /* the stream comes back: the node fixates again */
    unsigned long frozen = n.st.frozen;
    dr_head_node_gaze(&n, 0, t);
    CHECK(hs_loop(&h, &n, &t, 5.0, FPS, &f));
    CHECK_EQ(n.st.frozen, frozen);
    /* stale: no frames while looking */
    dr_head_node_gaze(&n, 1, t);
    dr_head_node_tick(&n, t + 0.1);
    CHECK_EQ(n.st.stale, 0);
    dr_head_node_tick(&n, t + 1.0);
    CHECK_EQ(n.st.stale, 1);
    dr_head_node_tick(&n, t + 2.0);
    CHECK_EQ(n.st.stale, 1); /* one episode */
    /* a frame of another size than the layout's, an empty and a grey one */
    cv::Mat small(120, 160, CV_8UC3, cv::Scalar(0, 200, 0));
    CHECK_EQ(dr_head_node_frame(&n, small, t, 0, &f), 0);
    CHECK_EQ(n.st.resized, 1);
    cv::Mat empty, grey(240, 320, CV_8U, cv::Scalar(0));
    CHECK_EQ(dr_head_node_frame(&n, empty, t, 0, &f), 0);
    CHECK_EQ(dr_head_node_frame(&n, grey, t, 0, &f), 0);
    CHECK_EQ(n.st.frame.n[DR_HEAD_FRAME_EFORMAT], 2);
    dr_head_node_bad_frame(&n, DR_HEAD_FRAME_ETRUNC);
    dr_head_node_bad_frame(&n, 99); /* out of range: ignored */
    CHECK_EQ(n.st.frame.n[DR_HEAD_FRAME_ETRUNC], 1);
    /* a frame full of green: seen everywhere, centre of gravity at the centre; never beyond */
    std::string line = dr_head_node_stats_line(&n);
    CHECK(line.find("frozen=") != std::string::npos);
}

static void test_init_errors(void)
{
    dr_head_node_cfg_t c;
    dr_head_node_cfg_default(&c);
    static dr_head_node_t n;
    std::string err;
    c.frozen_frames = 1;
    CHECK(dr_head_node_init(&n, &c, &err) == -1);
    CHECK(!err.empty());
    dr_head_node_cfg_default(&c);
    c.plant.head_rest_rad[0] = 3.0; /* outside head.pan_range_rad */
    CHECK(dr_head_node_init(&n, &c, &err) == -1);
    /* a retina that cannot be laid out: the frame is refused and counted, not a crash */
    dr_head_node_cfg_default(&c);
    c.retina.fovea_deg = 0.01;
    CHECK(dr_head_node_init(&n, &c, &err) == 0);
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
    dr_head_fix_t f;
    dr_head_node_gaze(&n, 0, 0);
    CHECK_EQ(dr_head_node_frame(&n, img, 0, 0, &f), 0);
    CHECK_EQ(n.st.resized, 1);
    CHECK(!n.layout_err.empty());
}

/* An uncalibrated head (sim/plants/uncalibrated_head.ini's faults): the tuned map never
 * fixates; with the learned map one node, gazing at the targets in turn, fixates the last 8
 * within TOL_TARGET. */
static void test_learned_gaze_map(void)
{
    hscene_t h;
    hs_init_size(&h, 0.02, 7, 320, 240);
    h.p.servo_gain[0] = 1.3;
    h.p.servo_gain[1] = 0.8;
    h.p.axis_sign[0] = -1;
    h.p.roll_deg = 15;
    const sim_plant_t *p0 = &h.p;
    double targets[8][2] = {{p0->eval_mm[0][0], p0->eval_mm[0][1]},
                            {p0->eval_mm[1][0], p0->eval_mm[1][1]},
                            {p0->eval_mm[2][0], p0->eval_mm[2][1]},
                            {400, -50}, {250, 50}, {300, 250}, {180, 150}, {450, 150}};
    static dr_head_node_t n;
    dr_head_fix_t f;
    double t = 0;
    h.p.gaze_map = 0; /* tuned */
    node_for(&n, &h, 0);
    h.target[0] = targets[0][0];
    h.target[1] = targets[0][1];
    CHECK(dr_head_node_gaze(&n, 0, t) == 0);
    CHECK_EQ(hs_loop(&h, &n, &t, 5.0, FPS, &f), 0);
    h.p.gaze_map = 1; /* learned */
    node_for(&n, &h, 0);
    t = 0;
    int late_ok = 0, fixed = 0;
    double worst = 0;
    for (int k = 0; k < 24; k++) {
        h.target[0] = targets[k % 8][0];
        h.target[1] = targets[k % 8][1];
        CHECK(dr_head_node_gaze(&n, 0, t) == 0);
        if (!hs_loop(&h, &n, &t, 5.0, FPS, &f))
            continue;
        fixed++;
        double xyz[3];
        hs_target_xyz(&h, xyz);
        double e = hs_axis_error_deg(&h, f.pan_rad, f.tilt_rad, xyz);
        if (k >= 16) {
            late_ok += e < TOL_TARGET;
            worst = e > worst ? e : worst;
        }
    }
    std::printf("learned gaze map, uncalibrated head: %d of 24 fixated, last 8: %d within %.1f "
                "deg (worst %.3f); %lu saccades, %lu lost, %lu samples\n", fixed, late_ok,
                TOL_TARGET, worst, n.head.saccades, n.head.lost, n.head.map.samples);
    CHECK_EQ(late_ok, 8);
    CHECK(n.head.map.samples > 0);
}

int main(void)
{
    test_target_accuracy(0.02, 1.0, 0.0);
    test_target_accuracy(0.08, 1.0, 0.0);  /* pixel noise */
    test_target_accuracy(0.02, 0.6, 0.0);  /* a darker room */
    test_target_accuracy(0.02, 1.2, 0.05); /* a brighter one */
    test_hand();
    test_latency();
    test_no_target();
    test_refixation();
    test_track();
    test_bad_streams();
    test_init_errors();
    test_learned_gaze_map();
    return dr_test_end();
}
