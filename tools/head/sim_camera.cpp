/* sim_camera.cpp: the simulator's scene as a webcam would see it (sim/render.c), on LCM.
 *
 *   sim_camera [options]                 DEVREACH_IMAGE at --rate Hz, looking from the head pose
 *                                        of DEVREACH_HEAD_STATE (devreach-head's head)
 *   sim_camera --write FILE [options]    one image to FILE (png, jpg, ppm), no LCM
 *   sim_camera --v4l2-out DEV [options]  the frames as YUYV to a V4L2 output device (MMAP
 *                                        streaming, e.g. vivid's HDMI output looped to its capture:
 *                                        tests/hil/cases/vivid.sh) instead of LCM images
 *   sim_camera --print-truth [options]   the head angles towards the target's top, then exit
 *
 * The scene: the plant's table, torso, arm at --q (or DEVREACH_SIM_TRUTH's joint angles with
 * --follow-truth) and the green target at --target (or the truth's). docs/head.md. */
#include <lcm/lcm.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include <cerrno>
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include "devreach_head_state_t.h"
#include "devreach_image_t.h"
#include "devreach_sim_truth_t.h"
#include "tools/head/head_frame.h"

extern "C" {
#include "sim/plant.h"
#include "sim/render.h"
#include "sim/rng.h"
}

static const char USAGE[] =
    "usage: sim_camera [--write FILE] [options]\n"
    "  --plant FILE        plant file (scene geometry, head position; default plant)\n"
    "  --size WxH          image size (640x480); --hfov DEG horizontal field of view (60)\n"
    "  --noise S           pixel noise s.d., colours in [0, 1] (0.02)\n"
    "  --gain G --offset O lighting: colour x G + O (1, 0)\n"
    "  --target X,Y        green target centre (mm; default the plant's eval1); --no-target\n"
    "  --q Q0,Q1           arm joint angles (rad; default the plant's rest)\n"
    "  --pan P --tilt T    head pose until DEVREACH_HEAD_STATE says otherwise (plant's rest)\n"
    "  --follow-truth      arm and target from DEVREACH_SIM_TRUTH (a running devreach-sim)\n"
    "  --pose-from-truth   head pose from DEVREACH_SIM_TRUTH's pan and tilt instead of\n"
    "                      DEVREACH_HEAD_STATE (devreach-sim --head odrive: the head's joints\n"
    "                      are the simulator's virtual ODrive axes); frames then follow the\n"
    "                      simulator's clock: one per --rate period of its time (at most one\n"
    "                      per truth message), stamped with it\n"
    "  --format rgb|yuyv|mjpeg   pixel format on LCM (rgb)\n"
    "  --rate HZ           frames per second (30); --frames N stop after N\n"
    "  --channel NAME      LCM channel (DEVREACH_IMAGE); --lcm URL provider\n"
    "  --v4l2-out DEV      write YUYV frames to V4L2 output DEV instead of LCM images\n"
    "  --render-scale N    ray-cast 1/N of the size and enlarge (a slow machine; 1)\n"
    "  --print-truth       print the head angles towards the target's top and exit\n"
    "  --seed N            noise seed (1)\n";

/* A V4L2 output device fed by MMAP streaming: N_OUT_BUFS buffers queued; each frame is copied
 * into the next free one (dequeued as the device releases them). */
#define N_OUT_BUFS 4
struct vout_t {
    int fd = -1;
    void *mem[N_OUT_BUFS] = {};
    size_t len[N_OUT_BUFS] = {};
    int n = 0, queued = 0, streaming = 0;
    int err = 0; /* errno of the last failure */
};

static int vout_start(vout_t *v)
{
    v4l2_requestbuffers rb;
    std::memset(&rb, 0, sizeof rb);
    rb.count = N_OUT_BUFS;
    rb.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    rb.memory = V4L2_MEMORY_MMAP;
    if (ioctl(v->fd, VIDIOC_REQBUFS, &rb) != 0 || rb.count < 2)
        return v->err = errno, -1;
    v->n = (int)(rb.count < N_OUT_BUFS ? rb.count : N_OUT_BUFS);
    for (int i = 0; i < v->n; i++) {
        v4l2_buffer b;
        std::memset(&b, 0, sizeof b);
        b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = (uint32_t)i;
        if (ioctl(v->fd, VIDIOC_QUERYBUF, &b) != 0)
            return v->err = errno, -1;
        v->len[i] = b.length;
        v->mem[i] = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, v->fd, b.m.offset);
        if (v->mem[i] == MAP_FAILED)
            return v->mem[i] = nullptr, v->err = errno, -1;
    }
    return 0;
}

/* Queue one frame (bytes, size): a never-queued buffer first, then whichever the device has
 * released (waits up to 1 s for one). 0, or -1 (v->err). */
static int vout_put(vout_t *v, const uint8_t *bytes, size_t size)
{
    v4l2_buffer b;
    std::memset(&b, 0, sizeof b);
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (v->queued < v->n) {
        b.index = (uint32_t)v->queued;
    } else {
        pollfd pf = {v->fd, POLLOUT, 0};
        if (poll(&pf, 1, 1000) <= 0 || ioctl(v->fd, VIDIOC_DQBUF, &b) != 0)
            return v->err = errno ? errno : ETIMEDOUT, -1;
    }
    size_t n = size < v->len[b.index] ? size : v->len[b.index];
    std::memcpy(v->mem[b.index], bytes, n);
    b.bytesused = (uint32_t)n;
    b.field = V4L2_FIELD_NONE;
    if (ioctl(v->fd, VIDIOC_QBUF, &b) != 0)
        return v->err = errno, -1;
    if (v->queued < v->n)
        v->queued++;
    if (!v->streaming) {
        int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        if (ioctl(v->fd, VIDIOC_STREAMON, &type) != 0)
            return v->err = errno, -1;
        v->streaming = 1;
    }
    return 0;
}

static int parse2(const char *s, double o[2])
{
    char *e;
    o[0] = std::strtod(s, &e);
    if (e == s || *e != ',')
        return -1;
    const char *t = e + 1;
    o[1] = std::strtod(t, &e);
    return e == t || *e || !std::isfinite(o[0]) || !std::isfinite(o[1]) ? -1 : 0;
}

struct cam_t {
    sim_plant_t plant;
    double q[2], target[2], pan, tilt;
    int has_target;
    int follow_truth;
    int pose_from_truth;
    int64_t truth_utime = -1;    /* the last truth's time (the simulator's clock, us) */
};

static void on_state(const lcm_recv_buf_t *rbuf, const char *, void *user)
{
    cam_t *c = (cam_t *)user;
    devreach_head_state_t s;
    if (c->pose_from_truth)
        return;
    if (devreach_head_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &s) < 0)
        return;
    if (std::isfinite(s.pan_rad) && std::isfinite(s.tilt_rad)) {
        c->pan = s.pan_rad;
        c->tilt = s.tilt_rad;
    }
}

static void on_truth(const lcm_recv_buf_t *rbuf, const char *, void *user)
{
    cam_t *c = (cam_t *)user;
    devreach_sim_truth_t t;
    if ((!c->follow_truth && !c->pose_from_truth) ||
        devreach_sim_truth_t_decode(rbuf->data, 0, (int)rbuf->data_size, &t) < 0)
        return;
    if (c->pose_from_truth && std::isfinite(t.head_pan_rad) && std::isfinite(t.head_tilt_rad)) {
        c->pan = t.head_pan_rad;
        c->tilt = t.head_tilt_rad;
        c->truth_utime = t.utime;
    }
    if (!c->follow_truth)
        return;
    if (std::isfinite(t.q_rad[0]) && std::isfinite(t.q_rad[1])) {
        c->q[0] = t.q_rad[0];
        c->q[1] = t.q_rad[1];
    }
    c->has_target = std::isfinite(t.target_mm[0]) && std::isfinite(t.target_mm[1]);
    if (c->has_target) {
        c->target[0] = t.target_mm[0];
        c->target[1] = t.target_mm[1];
    }
}

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int) { g_stop = 1; }

int main(int argc, char **argv)
{
    static cam_t c;
    sim_plant_default(&c.plant);
    std::string plant_path, write_path, channel = "DEVREACH_IMAGE", url, format = "rgb";
    int w = 640, h = 480;
    double hfov = 60, rate = 30, pan = NAN, tilt = NAN, q[2] = {NAN, NAN}, tgt[2] = {NAN, NAN};
    long frames = -1;
    unsigned long seed = 1;
    int no_target = 0, print_truth = 0, render_scale = 1;
    std::string v4l2_out;
    sim_render_light_t light;
    sim_render_light_default(&light);
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : nullptr;
        int bad = 0;
        if (!std::strcmp(o, "--help") || !std::strcmp(o, "-h")) {
            std::fputs(USAGE, stdout);
            return 0;
        } else if (!std::strcmp(o, "--follow-truth")) {
            c.follow_truth = 1;
        } else if (!std::strcmp(o, "--no-target")) {
            no_target = 1;
        } else if (!std::strcmp(o, "--pose-from-truth")) {
            c.pose_from_truth = 1;
        } else if (!std::strcmp(o, "--print-truth")) {
            print_truth = 1;
        } else if (!v) {
            bad = 1;
        } else if (!std::strcmp(o, "--plant")) {
            plant_path = v;
        } else if (!std::strcmp(o, "--write")) {
            write_path = v;
        } else if (!std::strcmp(o, "--size")) {
            bad = std::sscanf(v, "%dx%d", &w, &h) != 2;
        } else if (!std::strcmp(o, "--hfov")) {
            hfov = std::atof(v);
        } else if (!std::strcmp(o, "--noise")) {
            light.noise = std::atof(v);
            bad = !(light.noise >= 0 && light.noise <= 1);
        } else if (!std::strcmp(o, "--gain")) {
            light.gain = std::atof(v);
            bad = !(light.gain >= 0 && light.gain <= 10);
        } else if (!std::strcmp(o, "--offset")) {
            light.offset = std::atof(v);
            bad = !(light.offset >= -1 && light.offset <= 1);
        } else if (!std::strcmp(o, "--target")) {
            bad = parse2(v, tgt);
        } else if (!std::strcmp(o, "--q")) {
            bad = parse2(v, q);
        } else if (!std::strcmp(o, "--pan")) {
            pan = std::atof(v);
        } else if (!std::strcmp(o, "--tilt")) {
            tilt = std::atof(v);
        } else if (!std::strcmp(o, "--format")) {
            format = v;
            bad = format != "rgb" && format != "yuyv" && format != "mjpeg";
        } else if (!std::strcmp(o, "--rate")) {
            rate = std::atof(v);
            bad = !(rate > 0 && rate <= 1000);
        } else if (!std::strcmp(o, "--frames")) {
            frames = std::atol(v);
        } else if (!std::strcmp(o, "--render-scale")) {
            render_scale = std::atoi(v);
            bad = render_scale < 1 || render_scale > 8;
        } else if (!std::strcmp(o, "--v4l2-out")) {
            v4l2_out = v;
        } else if (!std::strcmp(o, "--channel")) {
            channel = v;
        } else if (!std::strcmp(o, "--lcm")) {
            url = v;
        } else if (!std::strcmp(o, "--seed")) {
            seed = std::strtoul(v, nullptr, 10);
        } else {
            bad = 1;
        }
        if (bad) {
            std::fprintf(stderr, "sim_camera: bad or unknown option %s %s\n%s", o, v ? v : "",
                         USAGE);
            return 2;
        }
        if (v && std::strcmp(o, "--follow-truth") && std::strcmp(o, "--no-target") &&
            std::strcmp(o, "--pose-from-truth") &&
            std::strcmp(o, "--print-truth"))
            i++;
    }
    char perr[256];
    if (!plant_path.empty() && sim_plant_load(plant_path.c_str(), &c.plant, perr, sizeof perr)) {
        std::fprintf(stderr, "sim_camera: %s\n", perr);
        return 2;
    }
    sim_render_intr_t in;
    if (sim_render_intr_fov(&in, w, h, hfov) != 0 || (format == "yuyv" && (w & 1)) ||
        w / render_scale < 1 || h / render_scale < 1) {
        std::fprintf(stderr, "sim_camera: bad --size or --hfov (yuyv needs an even width)\n");
        return 2;
    }
    const sim_plant_t *p = &c.plant;
    c.q[0] = std::isfinite(q[0]) ? q[0] : p->q_rest_rad[0];
    c.q[1] = std::isfinite(q[1]) ? q[1] : p->q_rest_rad[1];
    c.target[0] = std::isfinite(tgt[0]) ? tgt[0] : p->eval_mm[0][0];
    c.target[1] = std::isfinite(tgt[1]) ? tgt[1] : p->eval_mm[0][1];
    c.has_target = !no_target;
    c.pan = std::isfinite(pan) ? pan : p->head_rest_rad[0];
    c.tilt = std::isfinite(tilt) ? tilt : p->head_rest_rad[1];
    if (print_truth) {
        double xyz[3] = {c.target[0], c.target[1], p->target_height_mm}, pan_t, tilt_t;
        sim_head_angles(&pan_t, &tilt_t, p, xyz);
        std::printf("truth pan=%.5f tilt=%.5f\n", pan_t, tilt_t);
        return 0;
    }
    sim_rng_t rng;
    sim_rng_seed(&rng, seed);
    /* --render-scale N: ray-cast (w/N) x (h/N) pixels with the intrinsics scaled, then
     * enlarge (bilinear) to w x h: the same view, N^2 times cheaper (a slow VM) */
    sim_render_intr_t rin = in;
    rin.width = w / render_scale;
    rin.height = h / render_scale;
    rin.fx = in.fx / render_scale, rin.fy = in.fy / render_scale;
    rin.cx = in.cx / render_scale, rin.cy = in.cy / render_scale;
    cv::Mat rgb(h, w, CV_8UC3), small(rin.height, rin.width, CV_8UC3), bgr;
    auto render = [&]() {
        sim_render_scene_t s;
        sim_render_scene_from_plant(&s, p, c.q, c.has_target ? c.target : nullptr);
        if (render_scale == 1) {
            sim_render(rgb.data, rgb.step, nullptr, &in, &light, &s, p->head_mm, c.pan, c.tilt,
                       &rng);
        } else {
            sim_render(small.data, small.step, nullptr, &rin, &light, &s, p->head_mm, c.pan,
                       c.tilt, &rng);
            cv::resize(small, rgb, rgb.size(), 0, 0, cv::INTER_LINEAR);
        }
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    };
    if (!write_path.empty()) {
        render();
        if (!cv::imwrite(write_path, bgr)) {
            std::fprintf(stderr, "sim_camera: cannot write %s\n", write_path.c_str());
            return 1;
        }
        double uv[2], xyz[3] = {c.target[0], c.target[1], p->target_height_mm};
        if (c.has_target && sim_render_project_px(uv, &in, p->head_mm, c.pan, c.tilt, xyz) == 0)
            std::printf("target centre at pixel (%.1f, %.1f)\n", uv[0], uv[1]);
        return 0;
    }
    lcm_t *lcm = lcm_create(url.empty() ? nullptr : url.c_str());
    if (!lcm) {
        std::fprintf(stderr, "sim_camera: cannot open LCM\n");
        return 1;
    }
    int vfd = -1;
    vout_t vout;
    size_t v_bpl = 0;
    unsigned long v_written = 0, v_failed = 0;
    if (!v4l2_out.empty()) { /* the output's format: YUYV w x h, progressive */
        vfd = open(v4l2_out.c_str(), O_RDWR);
        v4l2_format f;
        std::memset(&f, 0, sizeof f);
        f.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
        if (vfd < 0 || ioctl(vfd, VIDIOC_G_FMT, &f) != 0) {
            std::fprintf(stderr, "sim_camera: %s is not a V4L2 output device\n", v4l2_out.c_str());
            lcm_destroy(lcm);
            return 1;
        }
        f.fmt.pix.width = (uint32_t)w;
        f.fmt.pix.height = (uint32_t)h;
        f.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
        f.fmt.pix.field = V4L2_FIELD_NONE;
        f.fmt.pix.bytesperline = (uint32_t)(2 * w);
        if (ioctl(vfd, VIDIOC_S_FMT, &f) != 0 || f.fmt.pix.width != (uint32_t)w ||
            f.fmt.pix.height != (uint32_t)h || f.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV ||
            f.fmt.pix.bytesperline < (uint32_t)(2 * w)) {
            std::fprintf(stderr, "sim_camera: %s refuses YUYV %dx%d (it offers %ux%u)\n",
                         v4l2_out.c_str(), w, h, f.fmt.pix.width, f.fmt.pix.height);
            close(vfd);
            lcm_destroy(lcm);
            return 1;
        }
        v_bpl = f.fmt.pix.bytesperline;
        vout.fd = vfd;
        if (vout_start(&vout) != 0) {
            std::fprintf(stderr, "sim_camera: %s: no MMAP output buffers: %s\n",
                         v4l2_out.c_str(), std::strerror(vout.err));
            close(vfd);
            lcm_destroy(lcm);
            return 1;
        }
        std::fprintf(stderr, "sim_camera: writing YUYV %dx%d to %s\n", w, h, v4l2_out.c_str());
    }
    lcm_subscribe(lcm, "DEVREACH_HEAD_STATE", on_state, &c);
    lcm_subscribe(lcm, "DEVREACH_SIM_TRUTH", on_truth, &c);
    using clk = std::chrono::steady_clock;
    auto next = clk::now();
    auto period =
        std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(1.0 / rate));
    int32_t seq = 0;
    std::vector<uint8_t> vbuf; /* the last frame for the V4L2 output, row stride v_bpl */
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const int64_t period_us = (int64_t)std::llround(1e6 / rate);
    int64_t frame_utime = -1; /* --pose-from-truth: the simulator's time of the last frame */
    while (!g_stop && (frames < 0 || seq < frames)) {
        /* --pose-from-truth: the next frame when the simulator's clock has moved on by a period
         * (its speed against the wall clock does not change what the node sees per frame) */
        while (c.pose_from_truth && !g_stop &&
               (c.truth_utime < 0 ||
                (frame_utime >= 0 && c.truth_utime < frame_utime + period_us)))
            lcm_handle_timeout(lcm, 50);
        for (; !g_stop && !c.pose_from_truth;) {
            auto now = clk::now();
            if (now >= next)
                break;
            if (vfd >= 0 && !vbuf.empty()) {
                /* a V4L2 output consumes frames at its own rate (vivid's HDMI: the DV
                 * timings' 60 Hz) and loops nothing while its queue is empty: keep it fed
                 * with the last frame (vout_put waits for a buffer the device releases) */
                if (vout_put(&vout, vbuf.data(), vbuf.size()) == 0)
                    v_written++;
                else
                    v_failed++;
                lcm_handle_timeout(lcm, 0);
                continue;
            }
            int ms = (int)std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count();
            lcm_handle_timeout(lcm, ms > 0 ? ms : 1);
        }
        next += period;
        /* the latest head pose, even when rendering is slower than --rate (no wait above) */
        while (lcm_handle_timeout(lcm, 0) > 0) {
        }
        render();
        if (c.pose_from_truth)
            frame_utime = c.truth_utime; /* the time of the pose just rendered */
        if (vfd >= 0) {
            std::vector<uint8_t> yuyv = dr_head_frame_encode_yuyv(bgr);
            vbuf.assign(v_bpl * (size_t)h, 0);
            for (int r = 0; r < h; r++)
                std::memcpy(&vbuf[v_bpl * (size_t)r], &yuyv[(size_t)(2 * w) * (size_t)r],
                            (size_t)(2 * w));
            if (vout_put(&vout, vbuf.data(), vbuf.size()) == 0)
                v_written++;
            else
                v_failed++;
            if (++seq % 10 == 1)
                std::fprintf(stderr, "sim_camera: frame %d at pan %.4f tilt %.4f\n", seq, c.pan,
                             c.tilt);
            continue;
        }
        std::vector<uint8_t> payload;
        devreach_image_t m;
        std::memset(&m, 0, sizeof m);
        m.utime = c.pose_from_truth ? frame_utime
                                    : std::chrono::duration_cast<std::chrono::microseconds>(
                                          std::chrono::system_clock::now().time_since_epoch())
                                          .count();
        m.seq = ++seq;
        m.width = w;
        m.height = h;
        m.fx = in.fx, m.fy = in.fy, m.cx = in.cx, m.cy = in.cy;
        m.pan_rad = c.pan, m.tilt_rad = c.tilt;
        if (format == "rgb") {
            m.pixel_format = DEVREACH_IMAGE_T_RGB24;
            m.stride = (int32_t)rgb.step;
            payload.assign(rgb.data, rgb.data + rgb.step * (size_t)h);
        } else if (format == "yuyv") {
            m.pixel_format = DEVREACH_IMAGE_T_YUYV;
            m.stride = 2 * w;
            payload = dr_head_frame_encode_yuyv(bgr);
        } else {
            m.pixel_format = DEVREACH_IMAGE_T_MJPEG;
            cv::imencode(".jpg", bgr, payload, {cv::IMWRITE_JPEG_QUALITY, 90});
        }
        m.size = (int32_t)payload.size();
        m.data = payload.data();
        devreach_image_t_publish(lcm, channel.c_str(), &m);
    }
    if (vfd >= 0) {
        std::fprintf(stderr, "sim_camera: %lu frames written to %s, %lu failed%s%s\n", v_written,
                     v4l2_out.c_str(), v_failed, v_failed ? ": " : "",
                     v_failed ? std::strerror(vout.err) : "");
        close(vfd);
    }
    lcm_destroy(lcm);
    return 0;
}
