/* bench_head.cpp: devreach-head's speed and accuracy on the simulator's images.
 *
 *   bench_head [--targets N] [--noise S] [--seed N]
 *
 * 1. Frames per second at 640x480 (one thread's CPU time, OpenCV on one thread): the node's
 *    per-frame vision (two HSV segmentations, the
 *    warpPolar retina, two centres of gravity), and the frame decoders (RGB24 and MJPEG LCM
 *    messages), timed on rendered frames; the renderer's own time beside.
 * 2. Fixation error: N training targets (the plant's train_r_mm x train_angle_rad, reachable
 *    ones the head can look at: points beyond its pan / tilt ranges are counted and skipped) and N
 *    hand postures, each fixated in a closed loop (sim/render.c -> node ->
 *    simulated head at camera.rate_hz); the angle between the fixated optical axis and the
 *    true centre (target top, marker top), mean and 95th percentile in degrees. */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <time.h>
#include <vector>

#include "tools/head/head_frame.h"
#include "tools/head/head_node.hpp"

extern "C" {
#include "sim/plant.h"
#include "sim/render.h"
#include "sim/rng.h"
}

static const double DEG = 0.017453292519943295;

/* This thread's CPU time (s): the figures hold on a loaded machine (OpenCV runs on one thread
 * here, cv::setNumThreads(1)). */
static double now_s()
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double axis_err_deg(const sim_plant_t *p, double pan, double tilt, const double xyz[3])
{
    double f[3] = {std::cos(tilt) * std::cos(pan), std::cos(tilt) * std::sin(pan), std::sin(tilt)};
    double v[3] = {xyz[0] - p->head_mm[0], xyz[1] - p->head_mm[1], xyz[2] - p->head_mm[2]};
    double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double c = (f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / n;
    return std::acos(std::min(1.0, std::max(-1.0, c))) / DEG;
}

struct stats_t {
    std::vector<double> e;
    int missed = 0;
    double mean() const
    {
        double s = 0;
        for (double x : e)
            s += x;
        return e.empty() ? 0 : s / (double)e.size();
    }
    double p95() const
    {
        if (e.empty())
            return 0;
        std::vector<double> v = e;
        std::sort(v.begin(), v.end());
        size_t k = (size_t)std::ceil(0.95 * (double)v.size()) - 1;
        return v[std::min(k, v.size() - 1)];
    }
};

int main(int argc, char **argv)
{
    int n_targets = 40;
    double noise = 0.02;
    unsigned long seed = 1;
    for (int i = 1; i < argc; i++) {
        if (!std::strcmp(argv[i], "--targets") && i + 1 < argc)
            n_targets = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--noise") && i + 1 < argc)
            noise = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
            seed = std::strtoul(argv[++i], nullptr, 10);
        else {
            std::fprintf(stderr, "usage: bench_head [--targets N] [--noise S] [--seed N]\n");
            return 2;
        }
    }
    cv::setNumThreads(1);
    sim_plant_t p;
    sim_plant_default(&p);
    sim_render_intr_t in;
    sim_render_intr_default(&in);
    sim_render_light_t light;
    sim_render_light_default(&light);
    light.noise = noise;
    sim_rng_t rng;
    sim_rng_seed(&rng, seed);
    dr_head_node_cfg_t cfg;
    dr_head_node_cfg_default(&cfg);
    cfg.plant = p;
    cfg.fx = in.fx, cfg.fy = in.fy, cfg.cx = in.cx, cfg.cy = in.cy;
    static dr_head_node_t node;
    std::string err;
    if (dr_head_node_init(&node, &cfg, &err) != 0) {
        std::fprintf(stderr, "bench_head: %s\n", err.c_str());
        return 1;
    }
    cv::Mat rgb(in.height, in.width, CV_8UC3), bgr;
    sim_render_scene_t scene;
    double tgt[2] = {p.eval_mm[1][0], p.eval_mm[1][1]};
    sim_render_scene_from_plant(&scene, &p, p.q_rest_rad, tgt);

    /* 1. speed */
    const int NF = 40;
    std::vector<cv::Mat> frames;
    double t0 = now_s();
    for (int k = 0; k < NF; k++) {
        double pan = p.head_rest_rad[0] + 0.01 * k, tilt = p.head_rest_rad[1] - 0.005 * k;
        sim_render(rgb.data, rgb.step, nullptr, &in, &light, &scene, p.head_mm, pan, tilt, &rng);
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
        frames.push_back(bgr.clone());
    }
    double t_render = (now_s() - t0) / NF;
    dr_head_retina_t &ret = node.retina;
    dr_head_retina_init(&ret, &cfg.retina, in.width, in.height, in.fx, in.cx, in.cy, &err);
    cv::Mat mt, mh;
    dr_head_blob_t b;
    const int REP = 5;
    t0 = now_s();
    for (int r = 0; r < REP; r++)
        for (const cv::Mat &f : frames) {
            dr_head_segment(mt, f, cfg.hsv[DR_HEAD_TARGET], cfg.open);
            dr_head_segment(mh, f, cfg.hsv[DR_HEAD_HAND], cfg.open);
            dr_head_retina_sample(&ret, mt, mh);
            dr_head_retina_blob(&ret, DR_HEAD_TARGET, &b);
            dr_head_retina_blob(&ret, DR_HEAD_HAND, &b);
        }
    double t_vision = (now_s() - t0) / (REP * NF);
    /* decoders: one RGB24 and one MJPEG message per frame */
    std::vector<std::vector<uint8_t>> msg_rgb, msg_jpg;
    for (const cv::Mat &f : frames) {
        for (int j = 0; j < 2; j++) {
            cv::Mat rgbf;
            std::vector<uint8_t> px;
            devreach_image_t m;
            std::memset(&m, 0, sizeof m);
            m.width = f.cols, m.height = f.rows;
            if (j == 0) {
                cv::cvtColor(f, rgbf, cv::COLOR_BGR2RGB);
                px.assign(rgbf.data, rgbf.data + rgbf.total() * 3);
                m.pixel_format = DEVREACH_IMAGE_T_RGB24;
            } else {
                cv::imencode(".jpg", f, px, {cv::IMWRITE_JPEG_QUALITY, 90});
                m.pixel_format = DEVREACH_IMAGE_T_MJPEG;
            }
            m.size = (int32_t)px.size();
            m.data = px.data();
            std::vector<uint8_t> buf((size_t)devreach_image_t_encoded_size(&m));
            devreach_image_t_encode(buf.data(), 0, (int)buf.size(), &m);
            (j == 0 ? msg_rgb : msg_jpg).push_back(buf);
        }
    }
    double t_dec[2];
    for (int j = 0; j < 2; j++) {
        const auto &msgs = j == 0 ? msg_rgb : msg_jpg;
        t0 = now_s();
        for (const auto &m : msgs) {
            cv::Mat out;
            dr_head_frame_decode_msg(out, nullptr, m.data(), m.size(), 0, 0, nullptr);
        }
        t_dec[j] = (now_s() - t0) / (double)msgs.size();
    }
    std::printf("bench_head: 640x480, retina %d receptors (%d rings x %d sectors), OpenCV %s\n",
                dr_head_retina_n(&ret), cfg.retina.rings, cfg.retina.sectors,
                CV_VERSION);
    std::printf("  vision (2 x HSV segmentation + warpPolar retina + 2 CoG): %.2f ms/frame = "
                "%.0f fps\n", t_vision * 1e3, 1.0 / t_vision);
    std::printf("  + RGB24 LCM decode: %.2f ms -> %.0f fps;  + MJPEG LCM decode: %.2f ms -> "
                "%.0f fps\n", t_dec[0] * 1e3, 1.0 / (t_vision + t_dec[0]), t_dec[1] * 1e3,
                1.0 / (t_vision + t_dec[1]));
    std::printf("  (sim/render.c: %.1f ms per 640x480 frame)\n", t_render * 1e3);

    /* 2. fixation error in a closed loop */
    double fps = p.camera_rate_hz;
    stats_t st[2];
    double t_fix_sum[2] = {0, 0};
    int out_of_range[2] = {0, 0};
    for (int kind = 0; kind < 2; kind++) {
        int done = 0, tries = 0;
        while (done < n_targets && tries < 20 * n_targets) {
            tries++;
            double xy[2], q[2];
            double r = sim_rng_range(&rng, p.train_r_mm[0], p.train_r_mm[1]);
            double a = sim_rng_range(&rng, p.train_angle_rad[0], p.train_angle_rad[1]);
            xy[0] = r * std::cos(a);
            xy[1] = r * std::sin(a);
            if (sim_plant_ik(q, &p, xy, p.train_margin_rad) != 0)
                continue;
            /* a point the head cannot look at (beyond its joint ranges) is not counted */
            double pan_t, tilt_t, pt[3] = {xy[0], xy[1], 0};
            if (kind == 1) {
                double hand[2];
                sim_plant_fk(hand, nullptr, &p, q);
                pt[0] = hand[0], pt[1] = hand[1];
            }
            sim_head_angles(&pan_t, &tilt_t, &p, pt);
            if (pan_t < p.pan_range_rad[0] + 0.02 || pan_t > p.pan_range_rad[1] - 0.02 ||
                tilt_t < p.tilt_range_rad[0] + 0.02 || tilt_t > p.tilt_range_rad[1] - 0.02) {
                out_of_range[kind]++;
                continue;
            }
            done++;
            double arm_q[2] = {p.q_rest_rad[0], p.q_rest_rad[1]};
            if (kind == 1) { /* the hand at that point, the target elsewhere (off the table) */
                arm_q[0] = q[0];
                arm_q[1] = q[1];
            }
            sim_render_scene_from_plant(&scene, &p, arm_q, kind == 0 ? xy : nullptr);
            dr_head_node_init(&node, &cfg, &err);
            double t = 0;
            dr_head_node_gaze(&node, kind, t);
            dr_head_fix_t f;
            int got = 0;
            while (t < 6.0 && !got) {
                sim_render(rgb.data, rgb.step, nullptr, &in, &light, &scene, p.head_mm,
                           node.head.q[0], node.head.q[1], &rng);
                cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
                got = dr_head_node_frame(&node, bgr, t, 0, &f);
                dr_head_node_step(&node, 1.0 / fps);
                t += 1.0 / fps;
            }
            if (!got) {
                std::printf("  missed %s at (%.0f, %.0f) mm: %s\n", kind ? "hand" : "target",
                            xy[0], xy[1],
                            dr_head_node_stats_line(&node).c_str());
                st[kind].missed++;
                continue;
            }
            double xyz[3] = {xy[0], xy[1], kind == 0 ? p.target_height_mm : p.marker_height_mm};
            if (kind == 1) {
                double hand[2];
                sim_plant_fk(hand, nullptr, &p, arm_q);
                xyz[0] = hand[0], xyz[1] = hand[1];
            }
            st[kind].e.push_back(axis_err_deg(&p, f.pan_rad, f.tilt_rad, xyz));
            t_fix_sum[kind] += t;
        }
    }
    for (int kind = 0; kind < 2; kind++)
        std::printf("  fixation error, %s (%zu fixated, %d missed, %d beyond the head's ranges "
                    "skipped, noise %.2f): mean %.3f deg, 95th percentile %.3f deg, time to "
                    "fixate %.2f s (simulated)\n",
                    kind ? "hand  " : "target", st[kind].e.size(), st[kind].missed,
                    out_of_range[kind], noise,
                    st[kind].mean(), st[kind].p95(),
                    st[kind].e.empty() ? 0 : t_fix_sum[kind] / (double)st[kind].e.size());
    return 0;
}
