/* devreach_head.cpp: devreach-head, the camera node (docs/head.md).
 *
 *   devreach-head [run] (--camera DEV | --video FILE | --images DIR | --lcm-image [CHANNEL])
 *                 [options]              frames in, DEVREACH_FIXATION out, DEVREACH_GAZE obeyed
 *   devreach-head calibrate IMAGE X,Y,W,H [--colour target|hand]
 *                                        HSV thresholds from a marked region of a reference
 *   devreach-head --help
 *
 * Exit status: 0 (end of the input or SIGINT/SIGTERM), 1 runtime failure, 2 usage error. */
#include <lcm/lcm.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tools/head/head_frame.h"
#include "tools/head/head_lcm.hpp"
#include "tools/head/head_node.hpp"
#include "tools/head/head_odrive.h"
#include "tools/head/head_source.hpp"

extern "C" {
#include "hal/linux/can_socketcan.h"
}

static const char USAGE[] =
    "usage: devreach-head [run] INPUT [options]\n"
    "       devreach-head calibrate IMAGE X,Y,W,H [--colour target|hand]\n"
    "input (one):\n"
    "  --camera DEV          V4L2 camera (/dev/video0 or 0); --fourcc YUYV|MJPG, --size WxH,\n"
    "                        --fps N request a mode (v4l2-ctl --list-formats-ext lists them)\n"
    "  --video FILE          a video file (any FFmpeg format)\n"
    "  --images DIR          a folder of png/jpg/ppm images, in name order (--fps sets time)\n"
    "  --lcm-image [CHANNEL] DEVREACH_IMAGE messages (sim_camera, another bridge)\n"
    "  --loop                start a file or folder again at its end\n"
    "  --snapshot FILE       save the 30th frame (exposure settled) to FILE (png, jpg) and exit:\n"
    "                        the reference image for calibrate\n"
    "vision:\n"
    "  --target-hsv H,H,S,S,V,V  --hand-hsv H,H,S,S,V,V   thresholds (OpenCV HSV, hue 0..179)\n"
    "  --hsv-file FILE       'target = ...' / 'hand = ...' lines, as calibrate prints them\n"
    "  --hfov DEG            horizontal field of view when intrinsics are unknown (60)\n"
    "  --intrinsics FX,FY,CX,CY  pinhole intrinsics in pixels (LCM images carry their own)\n"
    "  --rings N --sectors N --fovea-rings N --fovea-deg D   retina layout (64, 32, 6, 2)\n"
    "head:\n"
    "  --plant FILE          plant file whose [head] section configures the gaze servo\n"
    "  --can IFACE           ODrive pan-tilt head on SocketCAN IFACE (without: simulated head)\n"
    "  --nodes P,T           its CAN node ids (2,3); --gear G,G motor turns per joint turn\n"
    "                        (1,1) or --turns-per-rad T,T (= gear / 2 pi); --dir D,D (+1 or -1);\n"
    "                        --zero Z,Z joint angle (rad) at motor position 0 (0,0)\n"
    "  --input-mode filter|passthrough   ODrive input mode it arms the axes with (filter:\n"
    "                        POS_FILTER, set input_filter_bandwidth on the ODrive; docs/head.md)\n"
    "  --track               TARGET requests keep tracking (the tracking scenario)\n"
    "  --no-refixate         no re-fixation when the hand covers part of the target\n"
    "  --gaze target|hand    issue one gaze request at start (no firmware needed)\n"
    "  --gaze-map tuned|learned  image-to-motor gaze map (sim/gaze_map.h; default: the\n"
    "                        plant's head.gaze_map, tuned); --gaze-map-file FILE: the learned\n"
    "                        map starts from FILE if it exists and is saved there at exit\n"
    "lcm and run:\n"
    "  --lcm URL             LCM provider (default: LCM's own default)\n"
    "  --max-frames N        stop after N frames; --stats-every S: counters to stderr (5)\n"
    "  --quiet               no fixation lines on stdout\n";

static std::atomic<int> g_stop{0};
static void on_signal(int) { g_stop = 1; }

static double mono_s()
{
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

static int64_t wall_us()
{
    using namespace std::chrono;
    return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

static int parse_doubles(const char *s, double *out, int n)
{
    for (int i = 0; i < n; i++) {
        char *end;
        out[i] = std::strtod(s, &end);
        if (end == s || !std::isfinite(out[i]))
            return -1;
        s = end;
        if (i < n - 1) {
            if (*s != ',')
                return -1;
            s++;
        }
    }
    return *s ? -1 : 0;
}

static int load_hsv_file(dr_head_node_cfg_t *c, const char *path, std::string *err)
{
    std::ifstream f(path);
    if (!f) {
        *err = std::string("cannot read ") + path;
        return -1;
    }
    std::string line;
    int lineno = 0;
    while (std::getline(f, line)) {
        lineno++;
        size_t h = line.find_first_of("#;");
        if (h != std::string::npos)
            line.erase(h);
        size_t eq = line.find('=');
        std::string key = line.substr(0, eq);
        key.erase(0, key.find_first_not_of(" \t"));
        key.erase(key.find_last_not_of(" \t\r") + 1);
        if (key.empty() && eq == std::string::npos)
            continue;
        int colour = key == "target" ? DR_HEAD_TARGET : key == "hand" ? DR_HEAD_HAND : -1;
        std::string e;
        if (colour < 0 || eq == std::string::npos ||
            dr_head_hsv_parse(&c->hsv[colour], line.c_str() + eq + 1, &e) != 0) {
            *err = std::string(path) + ":" + std::to_string(lineno) +
                   (colour < 0 ? ": want 'target = ...' or 'hand = ...'" : ": " + e);
            return -1;
        }
    }
    return 0;
}

static int cmd_calibrate(int argc, char **argv)
{
    if (argc < 4) {
        std::fputs(USAGE, stderr);
        return 2;
    }
    const char *colour = "target";
    for (int i = 4; i < argc; i++) {
        if (!std::strcmp(argv[i], "--colour") && i + 1 < argc)
            colour = argv[++i];
        else {
            std::fprintf(stderr, "devreach-head calibrate: unknown argument %s\n", argv[i]);
            return 2;
        }
    }
    if (std::strcmp(colour, "target") && std::strcmp(colour, "hand")) {
        std::fprintf(stderr, "devreach-head calibrate: --colour target or hand\n");
        return 2;
    }
    double r[4];
    if (parse_doubles(argv[3], r, 4) != 0 || r[2] < 1 || r[3] < 1) {
        std::fprintf(stderr, "devreach-head calibrate: region X,Y,W,H in pixels\n");
        return 2;
    }
    cv::Mat img = cv::imread(argv[2], cv::IMREAD_COLOR);
    if (img.empty()) {
        std::fprintf(stderr, "devreach-head calibrate: cannot read image %s\n", argv[2]);
        return 1;
    }
    dr_head_hsv_t t;
    std::string err;
    cv::Rect roi((int)r[0], (int)r[1], (int)r[2], (int)r[3]);
    if (dr_head_calibrate(&t, img, roi, &err) != 0) {
        std::fprintf(stderr, "devreach-head calibrate: %s\n", err.c_str());
        return 1;
    }
    cv::Mat mask;
    dr_head_segment(mask, img, t, 1);
    double inside = cv::countNonZero(mask(roi)) / (double)roi.area();
    double total = cv::countNonZero(mask);
    std::printf("%s = %s\n", colour, dr_head_hsv_format(t).c_str());
    std::fprintf(stderr,
                 "# %.0f %% of the region and %.0f pixels outside it match (%.0f in all)\n",
                 100 * inside, total - cv::countNonZero(mask(roi)), total);
    return 0;
}

struct app_t {
    dr_head_lcm_t h;             /* the node behind its LCM channels (head_lcm.hpp) */
    dr_head_odrv_t odrv;
    hal_socketcan_t can;
};

static int usage_error(const char *m, const char *arg)
{
    std::fprintf(stderr, "devreach-head: %s%s%s\n(devreach-head --help)\n", m, arg ? " " : "",
                 arg ? arg : "");
    return 2;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !std::strcmp(argv[1], "calibrate"))
        return cmd_calibrate(argc, argv);
    static app_t a;
    dr_head_node_cfg_t cfg;
    dr_head_node_cfg_default(&cfg);
    dr_head_odrv_cfg_t ocfg;
    dr_head_odrv_cfg_default(&ocfg);
    dr_head_source_t src;
    src.loop = 0;
    src.fourcc = 0;
    src.width = src.height = 0;
    src.fps = 0;
    src.reopen_s = 1.0;
    int kind = -1;
    std::string path, lcm_url, plant_path, can_if, gaze, snapshot, gaze_map_file;
    int gaze_map = -1;
    long max_frames = -1;
    int quiet = 0;
    double stats_every = 5, fps = 30;
    int first = argc > 1 && !std::strcmp(argv[1], "run") ? 2 : 1;
    for (int i = first; i < argc; i++) {
        const char *o = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : nullptr;
        std::string e;
        if (!std::strcmp(o, "--help") || !std::strcmp(o, "-h")) {
            std::fputs(USAGE, stdout);
            return 0;
        } else if (!std::strcmp(o, "--camera") && v) {
            kind = DR_HEAD_SRC_CAMERA, path = v, i++;
        } else if (!std::strcmp(o, "--video") && v) {
            kind = DR_HEAD_SRC_VIDEO, path = v, i++;
        } else if (!std::strcmp(o, "--images") && v) {
            kind = DR_HEAD_SRC_IMAGES, path = v, i++;
        } else if (!std::strcmp(o, "--lcm-image")) {
            kind = 99;
            if (v && v[0] != '-')
                a.h.image_channel = v, i++;
        } else if (!std::strcmp(o, "--snapshot") && v) {
            snapshot = v, i++;
        } else if (!std::strcmp(o, "--loop")) {
            src.loop = 1;
        } else if (!std::strcmp(o, "--fourcc") && v) {
            if (!(src.fourcc = dr_head_fourcc(v)))
                return usage_error("--fourcc wants four letters (YUYV, MJPG):", v);
            i++;
        } else if (!std::strcmp(o, "--size") && v) {
            if (std::sscanf(v, "%dx%d", &src.width, &src.height) != 2 || src.width < 1 ||
                src.height < 1)
                return usage_error("--size WxH:", v);
            i++;
        } else if (!std::strcmp(o, "--fps") && v) {
            if (parse_doubles(v, &fps, 1) != 0 || !(fps > 0 && fps <= 1000))
                return usage_error("--fps in (0, 1000]:", v);
            src.fps = fps, i++;
        } else if ((!std::strcmp(o, "--target-hsv") || !std::strcmp(o, "--hand-hsv")) && v) {
            int c = !std::strcmp(o, "--hand-hsv") ? DR_HEAD_HAND : DR_HEAD_TARGET;
            if (dr_head_hsv_parse(&cfg.hsv[c], v, &e) != 0)
                return usage_error(e.c_str(), v);
            i++;
        } else if (!std::strcmp(o, "--hsv-file") && v) {
            if (load_hsv_file(&cfg, v, &e) != 0)
                return usage_error(e.c_str(), nullptr);
            i++;
        } else if (!std::strcmp(o, "--hfov") && v) {
            if (parse_doubles(v, &cfg.hfov_deg, 1) != 0)
                return usage_error("--hfov DEG:", v);
            i++;
        } else if (!std::strcmp(o, "--intrinsics") && v) {
            double k[4];
            if (parse_doubles(v, k, 4) != 0 || !(k[0] > 0) || !(k[1] > 0))
                return usage_error("--intrinsics FX,FY,CX,CY (pixels):", v);
            cfg.fx = k[0], cfg.fy = k[1], cfg.cx = k[2], cfg.cy = k[3], i++;
        } else if ((!std::strcmp(o, "--rings") || !std::strcmp(o, "--sectors") ||
                    !std::strcmp(o, "--fovea-rings")) && v) {
            int n = std::atoi(v);
            if (!std::strcmp(o, "--rings"))
                cfg.retina.rings = n;
            else if (!std::strcmp(o, "--sectors"))
                cfg.retina.sectors = n;
            else
                cfg.retina.fovea_rings = n;
            i++;
        } else if (!std::strcmp(o, "--fovea-deg") && v) {
            if (parse_doubles(v, &cfg.retina.fovea_deg, 1) != 0)
                return usage_error("--fovea-deg D:", v);
            i++;
        } else if (!std::strcmp(o, "--plant") && v) {
            plant_path = v, i++;
        } else if (!std::strcmp(o, "--gaze-map") && v) {
            if (!std::strcmp(v, "tuned"))
                gaze_map = 0;
            else if (!std::strcmp(v, "learned"))
                gaze_map = 1;
            else
                return usage_error("--gaze-map tuned or learned:", v);
            i++;
        } else if (!std::strcmp(o, "--gaze-map-file") && v) {
            gaze_map_file = v, i++;
        } else if (!std::strcmp(o, "--can") && v) {
            can_if = v, i++;
        } else if (!std::strcmp(o, "--nodes") && v) {
            double k[2];
            if (parse_doubles(v, k, 2) != 0 || k[0] < 0 || k[0] > 63 || k[1] < 0 || k[1] > 63 ||
                k[0] == k[1])
                return usage_error("--nodes P,T: two CAN node ids 0..63:", v);
            ocfg.node[0] = (uint8_t)k[0], ocfg.node[1] = (uint8_t)k[1], i++;
        } else if (!std::strcmp(o, "--gear") && v) {
            if (parse_doubles(v, ocfg.gear, 2) != 0 || !(std::fabs(ocfg.gear[0]) > 1e-6) ||
                !(std::fabs(ocfg.gear[1]) > 1e-6))
                return usage_error("--gear G,G (non-zero):", v);
            i++;
        } else if (!std::strcmp(o, "--turns-per-rad") && v) {
            double tpr[2];
            if (parse_doubles(v, tpr, 2) != 0 || !(std::fabs(tpr[0]) > 1e-7) ||
                !(std::fabs(tpr[1]) > 1e-7) || !std::isfinite(tpr[0]) || !std::isfinite(tpr[1]))
                return usage_error("--turns-per-rad T,T (non-zero):", v);
            ocfg.gear[0] = tpr[0] * 2 * M_PI;
            ocfg.gear[1] = tpr[1] * 2 * M_PI;
            i++;
        } else if (!std::strcmp(o, "--input-mode") && v) {
            if (!std::strcmp(v, "filter"))
                ocfg.input_mode = DR_HEAD_ODRV_INPUT_MODE_POS_FILTER;
            else if (!std::strcmp(v, "passthrough"))
                ocfg.input_mode = DR_HEAD_ODRV_INPUT_MODE_PASSTHROUGH;
            else
                return usage_error("--input-mode filter|passthrough:", v);
            i++;
        } else if (!std::strcmp(o, "--dir") && v) {
            if (parse_doubles(v, ocfg.dir, 2) != 0 || std::fabs(ocfg.dir[0]) != 1 ||
                std::fabs(ocfg.dir[1]) != 1)
                return usage_error("--dir D,D (each +1 or -1):", v);
            i++;
        } else if (!std::strcmp(o, "--zero") && v) {
            if (parse_doubles(v, ocfg.zero_rad, 2) != 0)
                return usage_error("--zero Z,Z (rad):", v);
            i++;
        } else if (!std::strcmp(o, "--track")) {
            cfg.track = 1;
        } else if (!std::strcmp(o, "--no-refixate")) {
            cfg.refixate = 0;
        } else if (!std::strcmp(o, "--gaze") && v) {
            gaze = v, i++;
            if (gaze != "target" && gaze != "hand")
                return usage_error("--gaze target or hand:", v);
        } else if (!std::strcmp(o, "--lcm") && v) {
            lcm_url = v, i++;
        } else if (!std::strcmp(o, "--max-frames") && v) {
            max_frames = std::atol(v), i++;
        } else if (!std::strcmp(o, "--stats-every") && v) {
            if (parse_doubles(v, &stats_every, 1) != 0)
                return usage_error("--stats-every S:", v);
            i++;
        } else if (!std::strcmp(o, "--quiet")) {
            quiet = 1;
        } else {
            return usage_error("unknown or incomplete option", o);
        }
    }
    if (kind < 0)
        return usage_error("no input: --camera, --video, --images or --lcm-image", nullptr);
    if (kind == 99 && !snapshot.empty())
        return usage_error("--snapshot takes a camera, a video or a folder, not --lcm-image",
                           nullptr);
    if (!plant_path.empty()) {
        char perr[256];
        if (sim_plant_load(plant_path.c_str(), &cfg.plant, perr, sizeof perr) != 0)
            return usage_error(perr, nullptr);
    }
    if (gaze_map >= 0)
        cfg.plant.gaze_map = gaze_map;
    for (int ax = 0; ax < 2; ax++) {
        const double *r = ax == 0 ? cfg.plant.pan_range_rad : cfg.plant.tilt_range_rad;
        ocfg.min_rad[ax] = r[0];
        ocfg.max_rad[ax] = r[1];
    }
    std::string err;
    if (dr_head_node_init(&a.h.node, &cfg, &err) != 0)
        return usage_error(err.c_str(), nullptr);
    if (!gaze_map_file.empty()) { /* the learned gaze map carries over between runs */
        FILE *gf = std::fopen(gaze_map_file.c_str(), "r");
        if (gf) {
            char gerr[256] = "";
            int grc = sim_gaze_map_load(&a.h.node.head.map, &a.h.node.head.map_cfg, gf, gerr,
                                        sizeof gerr);
            std::fclose(gf);
            if (grc != 0)
                return usage_error(("--gaze-map-file " + gaze_map_file + ": " + gerr).c_str(),
                                   nullptr);
        }
    }
    int use_lcm_image = kind == 99;
    a.h.quiet = quiet;
    lcm_t *lcm = lcm_create(lcm_url.empty() ? nullptr : lcm_url.c_str());
    if (!lcm) {
        std::fprintf(stderr, "devreach-head: cannot open LCM %s\n", lcm_url.c_str());
        return 1;
    }
    dr_head_lcm_attach(&a.h, lcm, use_lcm_image);
    if (!use_lcm_image && dr_head_source_open(&src, kind, path, &err) != 0) {
        std::fprintf(stderr, "devreach-head: %s\n", err.c_str());
        lcm_destroy(lcm);
        return 1;
    }
    if (!can_if.empty()) {
        int rc = hal_socketcan_open(&a.can, can_if.c_str());
        if (rc != HAL_OK) {
            std::fprintf(stderr, "devreach-head: CAN %s: %s\n", can_if.c_str(),
                         hal_socketcan_strerror(rc));
            lcm_destroy(lcm);
            return 1;
        }
        dr_head_odrv_init(&a.odrv, &ocfg, &a.can.can);
        if (dr_head_odrv_filter(&a.odrv) != HAL_OK)
            std::fprintf(stderr, "devreach-head: CAN %s: cannot set the acceptance filters (every "
                                 "frame on the bus is read)\n", can_if.c_str());
        a.h.odrv = &a.odrv;
        a.h.sim_head = 0;
        if (dr_head_odrv_arm(&a.odrv) != 0)
            std::fprintf(stderr, "devreach-head: CAN %s refused arming frames\n", can_if.c_str());
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::fprintf(stderr, "devreach-head: %s head, input %s\n",
                 a.h.sim_head ? "simulated" : "ODrive",
                 use_lcm_image ? a.h.image_channel.c_str() : path.c_str());
    a.h.gaze_pending = gaze.empty() ? -1 : (gaze == "hand" ? 1 : 0);
    double t0 = mono_s(), t_stats = t0;
    long n_frames = 0;
    int rc = 0;
    while (!g_stop && (max_frames < 0 || n_frames < max_frames)) {
        double now = mono_s();
        if (!a.h.sim_head)
            dr_head_odrv_poll(&a.odrv); /* the latest estimates, between frames too */
        if (use_lcm_image) {
            lcm_handle_timeout(lcm, 50);
            if (dr_head_lcm_run_pending(&a.h)) {
                n_frames++;
            } else {
                dr_head_node_tick(&a.h.node, a.h.t_prev >= 0 ? a.h.t_prev + (mono_s() - now) : 0);
            }
        } else {
            while (lcm_handle_timeout(lcm, 0) > 0) {
            }
            cv::Mat bgr;
            int r = dr_head_source_read(&src, bgr, now);
            if (r < 0)
                break;
            if (r == 0) {
                dr_head_node_tick(&a.h.node, now - t0);
                lcm_handle_timeout(lcm, 10);
                continue;
            }
            a.h.node.st.frame.n[DR_HEAD_FRAME_OK]++; /* decoded by OpenCV's capture */
            /* files and folders: time from the frame index (repeatable); cameras: the clock */
            double t = src.kind == DR_HEAD_SRC_CAMERA ? now - t0 : (double)n_frames / fps;
            if (!snapshot.empty()) { /* the reference image: no vision, no head */
                if (++n_frames < 30)
                    continue;
                if (!cv::imwrite(snapshot, bgr)) {
                    std::fprintf(stderr, "devreach-head: cannot write %s\n", snapshot.c_str());
                    rc = 1;
                } else {
                    std::fprintf(stderr, "devreach-head: frame %ld (%dx%d) saved to %s\n",
                                 n_frames, bgr.cols, bgr.rows, snapshot.c_str());
                }
                snapshot.clear();
                break;
            }
            dr_head_lcm_run_frame(&a.h, bgr, t, wall_us(), nullptr);
            n_frames++;
        }
        if (stats_every > 0 && mono_s() - t_stats >= stats_every) {
            t_stats = mono_s();
            std::fprintf(stderr, "devreach-head: %s lost=%lu bad_files=%lu\n",
                         dr_head_node_stats_line(&a.h.node).c_str(), src.lost, src.bad_files);
        }
    }
    if (!snapshot.empty()) {
        std::fprintf(stderr, "devreach-head: --snapshot: the input ended after %ld frames\n",
                     n_frames);
        rc = 1;
    }
    if (!a.h.sim_head) {
        const dr_head_odrv_t *o = &a.odrv;
        std::fprintf(stderr,
                     "devreach-head: odrive: nodes %u,%u rx=%lu rx_rejected=%lu heartbeats=%lu "
                     "estimates=%lu tx=%lu tx_failed=%lu commands_clamped=%lu ready=%d "
                     "q=%.5f,%.5f\n",
                     (unsigned)o->cfg.node[0], (unsigned)o->cfg.node[1], o->rx, o->rx_rejected,
                     o->heartbeats, o->estimates, o->tx, o->tx_failed, o->commands_clamped,
                     dr_head_odrv_ready(o), o->q_rad[0], o->q_rad[1]);
        dr_head_odrv_disarm(&a.odrv);
        hal_socketcan_close(&a.can);
    }
    std::fprintf(stderr, "devreach-head: done: %s lost=%lu bad_files=%lu\n",
                 dr_head_node_stats_line(&a.h.node).c_str(), src.lost, src.bad_files);
    if (!a.h.node.layout_err.empty())
        std::fprintf(stderr, "devreach-head: retina: %s\n", a.h.node.layout_err.c_str());
    if (a.h.node.cfg.plant.gaze_map == 1) {
        const sim_head_t &h = a.h.node.head;
        std::fprintf(stderr, "devreach-head: learned gaze map: saccades=%lu landed=%lu lost=%lu "
                     "samples=%lu rejected=%lu saccades_per_fixation=%.2f\n", h.saccades,
                     h.landings, h.lost, h.map.samples, h.map.rejected,
                     h.fixations ? (double)h.fix_saccades / (double)h.fixations : 0.0);
        if (!gaze_map_file.empty()) {
            FILE *gf = std::fopen(gaze_map_file.c_str(), "w");
            if (!gf || sim_gaze_map_save(&h.map, gf) != 0) {
                std::fprintf(stderr, "devreach-head: cannot save %s\n", gaze_map_file.c_str());
                rc = 1;
            }
            if (gf)
                std::fclose(gf);
        }
    }
    lcm_destroy(lcm);
    return rc;
}
