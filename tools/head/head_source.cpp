/* head_source.cpp: V4L2 cameras, video files and image folders through OpenCV. */
#include "tools/head/head_source.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

int dr_head_fourcc(const char *s)
{
    if (!s || std::char_traits<char>::length(s) != 4)
        return 0;
    return cv::VideoWriter::fourcc(s[0], s[1], s[2], s[3]);
}

static int open_camera(dr_head_source_t *s)
{
    const std::string &p = s->path;
    bool numeric = !p.empty() && std::all_of(p.begin(), p.end(), [](char c) {
        return std::isdigit((unsigned char)c) != 0;
    });
    bool ok = numeric ? s->cap.open(std::atoi(p.c_str()), cv::CAP_V4L2)
                      : s->cap.open(p, cv::CAP_V4L2);
    if (!ok || !s->cap.isOpened())
        return -1;
    if (s->fourcc)
        s->cap.set(cv::CAP_PROP_FOURCC, s->fourcc);
    if (s->width > 0)
        s->cap.set(cv::CAP_PROP_FRAME_WIDTH, s->width);
    if (s->height > 0)
        s->cap.set(cv::CAP_PROP_FRAME_HEIGHT, s->height);
    if (s->fps > 0)
        s->cap.set(cv::CAP_PROP_FPS, s->fps);
    /* the fewest driver buffers: a node slower than the camera gets its newest frames, not
     * ones queued a few frames ago (latency in a servo loop) */
    s->cap.set(cv::CAP_PROP_BUFFERSIZE, 1);
    return 0;
}

int dr_head_source_open(dr_head_source_t *s, int kind, const std::string &path,
                        std::string *err)
{
    s->kind = kind;
    s->path = path;
    s->next = 0;
    s->t_lost_s = -1;
    if (!(s->reopen_s > 0))
        s->reopen_s = 1.0;
    s->frames = s->lost = s->reopened = s->bad_files = 0;
    if (kind == DR_HEAD_SRC_CAMERA) {
        if (open_camera(s) != 0) {
            if (err)
                *err = "cannot open V4L2 camera " + path + " (v4l2-ctl --list-devices)";
            return -1;
        }
        return 0;
    }
    if (kind == DR_HEAD_SRC_VIDEO) {
        if (!s->cap.open(path, cv::CAP_FFMPEG) || !s->cap.isOpened()) {
            if (err)
                *err = "cannot open video file " + path;
            return -1;
        }
        return 0;
    }
    if (kind == DR_HEAD_SRC_IMAGES) {
        std::vector<cv::String> all;
        try {
            cv::glob(path, all, false);
        } catch (const cv::Exception &) {
            all.clear();
        }
        s->files.clear();
        for (const cv::String &f : all) {
            std::string low = f;
            std::transform(low.begin(), low.end(), low.begin(),
                           [](unsigned char c) { return (char)std::tolower(c); });
            static const char *const ext[] = {".png", ".jpg", ".jpeg", ".ppm", ".pgm", ".bmp"};
            for (const char *e : ext) {
                size_t n = std::char_traits<char>::length(e);
                if (low.size() > n && low.compare(low.size() - n, n, e) == 0) {
                    s->files.push_back(f);
                    break;
                }
            }
        }
        std::sort(s->files.begin(), s->files.end());
        if (s->files.empty()) {
            if (err)
                *err = "no images (png, jpg, ppm, pgm, bmp) in " + path;
            return -1;
        }
        return 0;
    }
    if (err)
        *err = "unknown source kind";
    return -1;
}

int dr_head_source_read(dr_head_source_t *s, cv::Mat &bgr, double t_s)
{
    bgr.release();
    if (s->kind == DR_HEAD_SRC_IMAGES) {
        if (s->next >= s->files.size()) {
            if (!s->loop)
                return -1;
            s->next = 0;
        }
        cv::Mat img = cv::imread(s->files[s->next++], cv::IMREAD_COLOR);
        if (img.empty() || img.type() != CV_8UC3) {
            s->bad_files++;
            return 0;
        }
        bgr = img;
        s->frames++;
        return 1;
    }
    if (s->kind == DR_HEAD_SRC_CAMERA && s->t_lost_s >= 0) {
        if (t_s - s->t_lost_s < s->reopen_s)
            return 0;
        if (open_camera(s) != 0) {
            s->t_lost_s = t_s;
            return 0;
        }
        s->t_lost_s = -1;
        s->reopened++;
    }
    bool ok = false;
    try {
        ok = s->cap.read(bgr);
    } catch (const cv::Exception &) {
        ok = false;
    }
    if (ok && !bgr.empty() && bgr.type() == CV_8UC3) {
        s->frames++;
        return 1;
    }
    bgr.release();
    if (s->kind == DR_HEAD_SRC_VIDEO) {
        if (s->loop && s->cap.set(cv::CAP_PROP_POS_FRAMES, 0))
            return 0;
        return -1;
    }
    /* the camera stopped delivering: release, reopen later */
    s->lost++;
    s->cap.release();
    s->t_lost_s = t_s;
    return 0;
}
