/* test_head_vision.cpp: tools/head/head_vision.cpp on sim/render.c images (640 x 480): HSV
 * segmentation against the renderer's per-pixel truth, the retina's centre of gravity against
 * the true centroid of the visible blob, under pixel noise, darker and brighter light and
 * partial occlusion; calibration from a marked region; the retina's layout; threshold parsing.
 *
 * Tolerances (stated, not tuned per case): the retina's centre of gravity lies within
 * 0.1 degree + 4 % of the blob's eccentricity of the truth (receptors grow with eccentricity:
 * the outer rings are 6.6 % of their radius deep); the full-resolution moments within 0.05
 * degree; segmentation finds at least 93 % of the blob's pixels and at most 0.2 % of the rest. */
#include <cmath>
#include <cstdio>

#include "tests/tools/head/scene.hpp"

extern "C" {
#include "tests/testlib.h"
}

/* Angle (deg) between the directions of image points a and b (tan units). */
static double img_angle_deg(double ax, double ay, double bx, double by)
{
    double a[3] = {ax, ay, 1}, b[3] = {bx, by, 1};
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + 1);
    double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + 1);
    double c = d / (na * nb);
    return std::acos(c > 1 ? 1 : c) / T_DEG;
}

struct seg_q_t {
    double recall, false_rate;
};

static seg_q_t seg_quality(const hscene_t *h, const cv::Mat &mask, int cls)
{
    long tp = 0, pos = 0, fp = 0, neg = 0;
    for (int v = 0; v < mask.rows; v++)
        for (int u = 0; u < mask.cols; u++) {
            int truth = h->cls.at<uint8_t>(v, u) == cls, m = mask.at<uint8_t>(v, u) != 0;
            pos += truth;
            neg += !truth;
            tp += truth && m;
            fp += !truth && m;
        }
    return seg_q_t{pos ? (double)tp / (double)pos : 0, neg ? (double)fp / (double)neg : 0};
}

/* Segment and locate target and hand in the frame just rendered; check both against the truth. */
static void check_frame(hscene_t *h, dr_head_retina_t *r, const char *what, int occluded)
{
    cv::Mat mt, mh;
    dr_head_node_cfg_t c;
    dr_head_node_cfg_default(&c);
    dr_head_segment(mt, h->bgr, c.hsv[DR_HEAD_TARGET], 1);
    dr_head_segment(mh, h->bgr, c.hsv[DR_HEAD_HAND], 1);
    dr_head_retina_sample(r, mt, mh);
    const int cls[2] = {SIM_RENDER_GREEN, SIM_RENDER_RED};
    const cv::Mat *masks[2] = {&mt, &mh};
    for (int k = 0; k < 2; k++) {
        double tx = 0, ty = 0;
        int npx = hs_cls_centroid(h, cls[k], &tx, &ty);
        if (npx < 200) /* not in view (or barely): nothing to compare */
            continue;
        seg_q_t q = seg_quality(h, *masks[k], cls[k]);
        dr_head_blob_t b;
        int seen = dr_head_retina_blob(r, k, &b);
        double ecc = img_angle_deg(tx, ty, 0, 0);
        double e_ret = img_angle_deg(b.x, b.y, tx, ty);
        double mx = 0, my = 0;
        dr_head_mask_cog(&mx, &my, *masks[k], h->in.fx, h->in.fy, h->in.cx, h->in.cy);
        double e_mom = img_angle_deg(mx, my, tx, ty);
        double tol = 0.1 + 0.04 * ecc;
        std::printf("%-28s %s: %6d px at %5.1f deg: recall %.3f false %.5f | retina %.3f deg "
                    "(tol %.3f), moments %.3f deg\n", what, k ? "hand  " : "target", npx, ecc,
                    q.recall, q.false_rate, e_ret, tol, e_mom);
        /* beyond ~15 degrees a 50 mm blob covers fewer than min_blob receptors: the coarse
         * periphery reports it unseen (the head searches), its centre of gravity still holds */
        CHECK(seen || ecc > 15);
        CHECK(q.recall >= 0.93);
        CHECK(q.false_rate <= 0.002);
        CHECK(e_ret <= tol);
        CHECK(e_mom <= 0.05);
        (void)occluded;
    }
}

static void test_rendered(void)
{
    hscene_t h;
    hs_init(&h, 0.02, 21);
    h.q[0] = -0.3;
    h.q[1] = 1.8;
    h.target[0] = 300;
    h.target[1] = 120;
    static dr_head_retina_t r;
    dr_head_retina_cfg_t rc;
    dr_head_retina_cfg_default(&rc);
    std::string err;
    CHECK(dr_head_retina_init(&r, &rc, h.in.width, h.in.height, h.in.fx, h.in.cx, h.in.cy,
                              &err) == 0);
    double xyz[3], pan0, tilt0;
    hs_target_xyz(&h, xyz);
    sim_head_angles(&pan0, &tilt0, &h.p, xyz);
    /* the target on the axis, then 2, 6, 12 and 20 degrees off it */
    const double offs[5][2] = {{0, 0}, {2, -1}, {-6, 3}, {12, 4}, {-20, -8}};
    for (int i = 0; i < 5; i++) {
        hs_render(&h, pan0 + offs[i][0] * T_DEG, tilt0 + offs[i][1] * T_DEG);
        char name[64];
        std::snprintf(name, sizeof name, "rendered, offset %+.0f,%+.0f", offs[i][0], offs[i][1]);
        check_frame(&h, &r, name, 0);
    }
    /* degraded: noise, a darker and a brighter room (same poses as the second and third) */
    struct {
        const char *name;
        double noise, gain, offset;
    } deg[3] = {{"pixel noise 0.08", 0.08, 1, 0}, {"darker (gain 0.6)", 0.02, 0.6, 0},
                {"brighter (1.25, +0.05)", 0.02, 1.25, 0.05}};
    for (int d = 0; d < 3; d++) {
        h.light.noise = deg[d].noise;
        h.light.gain = deg[d].gain;
        h.light.offset = deg[d].offset;
        for (int i = 0; i < 3; i++) {
            hs_render(&h, pan0 + offs[i][0] * T_DEG, tilt0 + offs[i][1] * T_DEG);
            check_frame(&h, &r, deg[d].name, 0);
        }
    }
    sim_render_light_default(&h.light);
    /* partial occlusion: a grey plate over half the target; the truth is the visible part */
    double hs = 0.5 * h.p.target_mm;
    sim_render_scene_from_plant(&h.s, &h.p, h.q, h.target);
    h.s.has_occluder = 1;
    double mn[3] = {h.target[0] - hs - 10, h.target[1] - hs - 10, 0};
    double mx[3] = {h.target[0] + hs + 10, h.target[1] - 0.2 * hs, 8};
    for (int i = 0; i < 3; i++) {
        h.s.occluder_min[i] = mn[i];
        h.s.occluder_max[i] = mx[i];
    }
    sim_render(h.rgb.data, h.rgb.step, h.cls.data, &h.in, &h.light, &h.s, h.p.head_mm, pan0,
               tilt0, &h.rng);
    cv::cvtColor(h.rgb, h.bgr, cv::COLOR_RGB2BGR);
    double vx = 0, vy = 0, wx, wy;
    int vis = hs_cls_centroid(&h, SIM_RENDER_GREEN, &vx, &vy);
    check_frame(&h, &r, "partial occlusion (60 %)", 1);
    /* and the visible part's centre is well away from the whole target's */
    double ixy[2];
    sim_retina_project(ixy, h.p.head_mm, pan0, tilt0, xyz);
    wx = ixy[0], wy = ixy[1];
    CHECK(vis > 100);
    CHECK(img_angle_deg(vx, vy, wx, wy) > 1.0);
}

static void test_calibration(void)
{
    hscene_t h;
    hs_init(&h, 0.03, 23);
    h.q[0] = -0.6; /* the forearm clear of the line of sight to the target */
    h.q[1] = 2.2;
    double xyz[3], pan0, tilt0;
    hs_target_xyz(&h, xyz);
    sim_head_angles(&pan0, &tilt0, &h.p, xyz);
    hs_render(&h, pan0, tilt0);
    /* a 12 x 12 region at the target's centre (the principal point) */
    dr_head_hsv_t t;
    std::string err;
    cv::Rect roi((int)h.in.cx - 6, (int)h.in.cy - 6, 12, 12);
    if (!CHECK(dr_head_calibrate(&t, h.bgr, roi, &err) == 0))
        std::printf("calibration: %s\n", err.c_str());
    cv::Mat m;
    dr_head_segment(m, h.bgr, t, 1);
    seg_q_t q = seg_quality(&h, m, SIM_RENDER_GREEN);
    std::printf("calibrated target = %s: recall %.3f false %.5f\n", dr_head_hsv_format(t).c_str(),
                q.recall, q.false_rate);
    CHECK(q.recall >= 0.93 && q.false_rate <= 0.002);
    /* the hand: its marker's image, found through the truth */
    double hxyz[3], hu[2];
    hs_hand_xyz(&h, hxyz);
    CHECK(sim_render_project_px(hu, &h.in, h.p.head_mm, pan0, tilt0, hxyz) == 0);
    cv::Rect hroi((int)hu[0] - 4, (int)hu[1] - 4, 8, 8);
    CHECK(dr_head_calibrate(&t, h.bgr, hroi, &err) == 0);
    CHECK(t.h_lo > t.h_hi); /* red wraps through 0 */
    dr_head_segment(m, h.bgr, t, 1);
    q = seg_quality(&h, m, SIM_RENDER_RED);
    std::printf("calibrated hand = %s: recall %.3f false %.5f\n", dr_head_hsv_format(t).c_str(),
                q.recall, q.false_rate);
    CHECK(q.recall >= 0.93 && q.false_rate <= 0.002);
    /* refusals: a grey region (the table), an empty one, one off the image */
    CHECK(dr_head_calibrate(&t, h.bgr, cv::Rect(5, 5, 10, 10), &err) == -1 ||
          t.s_lo >= 30); /* the beige table is pale: either refused or a weak colour */
    cv::Mat grey(100, 100, CV_8UC3, cv::Scalar(128, 128, 128));
    CHECK(dr_head_calibrate(&t, grey, cv::Rect(10, 10, 20, 20), &err) == -1);
    CHECK(!err.empty());
    CHECK(dr_head_calibrate(&t, grey, cv::Rect(10, 10, 0, 20), &err) == -1);
    CHECK(dr_head_calibrate(&t, grey, cv::Rect(90, 90, 20, 20), &err) == -1);
}

static void test_layout(void)
{
    static dr_head_retina_t r;
    dr_head_retina_cfg_t c;
    dr_head_retina_cfg_default(&c);
    std::string err;
    double fx = 554.26;
    CHECK(dr_head_retina_init(&r, &c, 640, 480, fx, 320, 240, &err) == 0);
    CHECK_EQ(dr_head_retina_n(&r), 2048);
    /* fovea: 2 degrees across, up to the rounding of the log-polar width */
    CHECK_NEAR(r.rf_px, fx * std::tan(1.0 * T_DEG), 0.5);
    CHECK_NEAR(r.rmax_px, 400.0, 1e-9);
    /* the receptors tile the disc of radius rmax */
    double sw = 0;
    for (float w : r.w)
        sw += w;
    CHECK_NEAR(sw, M_PI * 400.0 * 400.0 / (fx * fx), 1e-3);
    /* a mask covering the whole image: every in-image receptor fully covered, centroid at the
     * centre (the image is symmetric about the principal point) */
    cv::Mat full(480, 640, CV_8U, cv::Scalar(255)), none(480, 640, CV_8U, cv::Scalar(0));
    dr_head_retina_sample(&r, full, none);
    dr_head_blob_t b;
    CHECK(dr_head_retina_blob(&r, DR_HEAD_TARGET, &b));
    CHECK(std::fabs(b.x) < 1e-3 && std::fabs(b.y) < 1e-3);
    CHECK(!dr_head_retina_blob(&r, DR_HEAD_HAND, &b));
    CHECK(b.count == 0);
    /* a small square 100 px right and 50 px up: found there */
    cv::Mat sq(480, 640, CV_8U, cv::Scalar(0));
    cv::rectangle(sq, cv::Rect(320 + 100 - 15, 240 - 50 - 15, 30, 30), cv::Scalar(255), cv::FILLED);
    dr_head_retina_sample(&r, sq, none);
    CHECK(dr_head_retina_blob(&r, DR_HEAD_TARGET, &b));
    CHECK_NEAR(b.x * fx, 100 - 0.5, 4.0);
    CHECK_NEAR(b.y * fx, 50 + 0.5, 4.0);
    /* bad layouts */
    dr_head_retina_cfg_t bad = c;
    bad.fovea_rings = bad.rings;
    CHECK(dr_head_retina_init(&r, &bad, 640, 480, fx, 320, 240, &err) == -1);
    bad = c;
    bad.rings = 1000, bad.sectors = 1000;
    CHECK(dr_head_retina_init(&r, &bad, 640, 480, fx, 320, 240, &err) == -1);
    bad = c;
    bad.fovea_deg = 0.1;
    CHECK(dr_head_retina_init(&r, &bad, 640, 480, fx, 320, 240, &err) == -1);
    bad = c;
    bad.rmax_px = 5;
    CHECK(dr_head_retina_init(&r, &bad, 640, 480, fx, 320, 240, &err) == -1);
    CHECK(dr_head_retina_init(&r, &c, 4, 480, fx, 2, 240, &err) == -1);
    CHECK(dr_head_retina_init(&r, &c, 640, 480, -1, 320, 240, &err) == -1);
}

static void test_hsv_parse(void)
{
    dr_head_hsv_t t;
    std::string err;
    CHECK(dr_head_hsv_parse(&t, "40,85,100,255,40,255", &err) == 0);
    CHECK(t.h_lo == 40 && t.h_hi == 85 && t.s_lo == 100 && t.v_hi == 255);
    CHECK(dr_head_hsv_parse(&t, " 170, 10 ,120,255,50,255\n", &err) == 0);
    CHECK(dr_head_hsv_format(t) == "170,10,120,255,50,255");
    const char *bad[] = {"", "1,2,3", "1,2,3,4,5,6,7", "180,10,0,255,0,255", "0,10,0,256,0,255",
                         "0,10,200,100,0,255", "a,b,c,d,e,f", "0,10,0,255,0,255x",
                         "-1,10,0,255,0,255"};
    for (const char *s : bad) {
        dr_head_hsv_t u = t;
        CHECK(dr_head_hsv_parse(&u, s, &err) == -1);
        CHECK(u.h_lo == t.h_lo && u.s_hi == t.s_hi); /* untouched */
    }
}

int main(void)
{
    test_layout();
    test_hsv_parse();
    test_rendered();
    test_calibration();
    return dr_test_end();
}
