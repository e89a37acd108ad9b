/* head_vision.cpp: HSV segmentation, calibration, the log-polar retina (cv::warpPolar). */
#include "tools/head/head_vision.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

static const double PI = 3.14159265358979323846;
static const double DEG = PI / 180.0;

dr_head_hsv_t dr_head_hsv_default(int colour)
{
    if (colour == DR_HEAD_HAND)
        return dr_head_hsv_t{170, 10, 120, 255, 50, 255};
    return dr_head_hsv_t{40, 85, 100, 255, 40, 255};
}

int dr_head_hsv_parse(dr_head_hsv_t *out, const char *text, std::string *err)
{
    long v[6];
    const char *p = text;
    for (int i = 0; i < 6; i++) {
        char *end;
        while (*p == ' ' || *p == '\t')
            p++;
        v[i] = std::strtol(p, &end, 10);
        if (end == p) {
            if (err)
                *err = "HSV thresholds: want 6 integers h_lo,h_hi,s_lo,s_hi,v_lo,v_hi";
            return -1;
        }
        p = end;
        while (*p == ' ' || *p == '\t')
            p++;
        if (i < 5) {
            if (*p != ',') {
                if (err)
                    *err = "HSV thresholds: want 6 comma-separated integers";
                return -1;
            }
            p++;
        }
    }
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
        p++;
    if (*p) {
        if (err)
            *err = "HSV thresholds: trailing text";
        return -1;
    }
    if (v[0] < 0 || v[0] > 179 || v[1] < 0 || v[1] > 179) {
        if (err)
            *err = "HSV thresholds: hue out of 0..179";
        return -1;
    }
    for (int i = 2; i < 6; i++)
        if (v[i] < 0 || v[i] > 255) {
            if (err)
                *err = "HSV thresholds: saturation / value out of 0..255";
            return -1;
        }
    if (v[2] > v[3] || v[4] > v[5]) {
        if (err)
            *err = "HSV thresholds: saturation or value low above high";
        return -1;
    }
    *out = dr_head_hsv_t{(int)v[0], (int)v[1], (int)v[2], (int)v[3], (int)v[4], (int)v[5]};
    return 0;
}

std::string dr_head_hsv_format(const dr_head_hsv_t &t)
{
    char b[64];
    std::snprintf(b, sizeof b, "%d,%d,%d,%d,%d,%d", t.h_lo, t.h_hi, t.s_lo, t.s_hi, t.v_lo,
                  t.v_hi);
    return b;
}

void dr_head_segment(cv::Mat &mask, const cv::Mat &bgr, const dr_head_hsv_t &t, int open)
{
    cv::Mat hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    if (t.h_lo <= t.h_hi) {
        cv::inRange(hsv, cv::Scalar(t.h_lo, t.s_lo, t.v_lo), cv::Scalar(t.h_hi, t.s_hi, t.v_hi),
                    mask);
    } else {
        cv::Mat a, b;
        cv::inRange(hsv, cv::Scalar(t.h_lo, t.s_lo, t.v_lo), cv::Scalar(179, t.s_hi, t.v_hi), a);
        cv::inRange(hsv, cv::Scalar(0, t.s_lo, t.v_lo), cv::Scalar(t.h_hi, t.s_hi, t.v_hi), b);
        cv::bitwise_or(a, b, mask);
    }
    if (open)
        cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                         cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
}

static int pct(std::vector<int> &v, double q)
{
    size_t k = (size_t)std::floor(q * (double)(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + (long)k, v.end());
    return v[k];
}

int dr_head_calibrate(dr_head_hsv_t *out, const cv::Mat &bgr, const cv::Rect &roi,
                      std::string *err)
{
    cv::Rect r = roi & cv::Rect(0, 0, bgr.cols, bgr.rows);
    if (r.area() <= 0 || r != roi) {
        if (err)
            *err = "calibration region empty or outside the image";
        return -1;
    }
    cv::Mat hsv;
    cv::cvtColor(bgr(r), hsv, cv::COLOR_BGR2HSV);
    std::vector<int> h, s, v;
    double cs = 0, sn = 0;
    for (int y = 0; y < hsv.rows; y++)
        for (int x = 0; x < hsv.cols; x++) {
            cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
            h.push_back(p[0]);
            s.push_back(p[1]);
            v.push_back(p[2]);
            cs += std::cos(p[0] * 2 * DEG);
            sn += std::sin(p[0] * 2 * DEG);
        }
    std::vector<int> s2 = s;
    if (pct(s2, 0.5) < 40) {
        if (err)
            *err = "calibration region too grey to define a colour (median saturation < 40)";
        return -1;
    }
    /* circular mean hue, then the hues re-centred on 90 so that red does not wrap */
    int mean = (int)std::lround(std::atan2(sn, cs) / DEG / 2.0);
    mean = (mean % 180 + 180) % 180;
    int shift = 90 - mean;
    std::vector<int> hs(h.size());
    for (size_t i = 0; i < h.size(); i++)
        hs[i] = ((h[i] + shift) % 180 + 180) % 180;
    std::vector<int> hs2 = hs;
    int lo = pct(hs, 0.02) - 5, hi = pct(hs2, 0.98) + 5;
    lo = std::max(lo, 0);
    hi = std::min(hi, 179);
    out->h_lo = ((lo - shift) % 180 + 180) % 180;
    out->h_hi = ((hi - shift) % 180 + 180) % 180;
    out->s_lo = std::max(30, (int)(0.6 * pct(s, 0.02)));
    out->s_hi = 255;
    out->v_lo = std::max(20, (int)(0.5 * pct(v, 0.02)));
    out->v_hi = 255;
    return 0;
}

void dr_head_retina_cfg_default(dr_head_retina_cfg_t *c)
{
    c->rings = 64;
    c->fovea_rings = 6;
    c->sectors = 32;
    c->fovea_deg = 2.0;
    c->rmax_px = 0;
    c->samples = 6;
    c->min_blob = 3;
}

int dr_head_retina_n(const dr_head_retina_t *r)
{
    return r->cfg.rings * r->cfg.sectors;
}

static int fail(std::string *err, const char *m)
{
    if (err)
        *err = m;
    return -1;
}

int dr_head_retina_init(dr_head_retina_t *r, const dr_head_retina_cfg_t *cfg, int width,
                        int height, double fx, double cx, double cy, std::string *err)
{
    const dr_head_retina_cfg_t &c = *cfg;
    if (c.rings < 2 || c.fovea_rings < 1 || c.fovea_rings >= c.rings || c.sectors < 3 ||
        c.rings * c.sectors > 16384 || c.samples < 1 || c.samples > 32)
        return fail(err, "retina: rings 2.., fovea_rings 1..rings-1, sectors 3.., at most 16384 "
                         "receptors, samples 1..32");
    if (width < 8 || height < 8 || width > 4096 || height > 4096 || !(fx > 0))
        return fail(err, "retina: image 8..4096 pixels a side and fx > 0");
    if (!(c.fovea_deg > 0 && c.fovea_deg < 90) || !(c.min_blob > 0))
        return fail(err, "retina: fovea_deg in (0, 90), min_blob > 0");
    r->cfg = c;
    r->width = width;
    r->height = height;
    r->fx = fx;
    r->cx = cx;
    r->cy = cy;
    double rmax = c.rmax_px > 0 ? c.rmax_px : 0.5 * std::hypot((double)width, (double)height);
    double rf = fx * std::tan(0.5 * c.fovea_deg * DEG);
    if (rf < 1.5)
        return fail(err, "retina: fovea under 1.5 pixels in radius (fovea_deg too small for fx)");
    if (rmax <= rf * 1.01)
        return fail(err, "retina: outer radius not beyond the fovea");
    /* warpPolar log: column c <-> radius rmax^(c / W); the periphery is columns [c0, W) with
     * W - c0 = m (R - F); W rounded, so the fovea's radius becomes rmax^(c0 / W). */
    int m = c.samples, np = c.rings - c.fovea_rings;
    double W = m * np * std::log(rmax) / (std::log(rmax) - std::log(rf));
    r->log_w = (int)std::lround(W);
    r->log_c0 = r->log_w - m * np;
    if (r->log_c0 < 1)
        return fail(err, "retina: fovea too small for the log-polar warp");
    rf = std::exp(std::log(rmax) * r->log_c0 / r->log_w);
    r->rf_px = rf;
    r->rmax_px = rmax;
    int n = c.rings * c.sectors;
    r->x.assign((size_t)n, 0);
    r->y.assign((size_t)n, 0);
    r->w.assign((size_t)n, 0);
    r->sr.assign((size_t)n, 0);
    double q = std::pow(rmax / rf, 1.0 / np), dphi = 2 * PI / c.sectors;
    for (int ring = 0; ring < c.rings; ring++) {
        double r0, r1;
        if (ring < c.fovea_rings) {
            r0 = rf * ring / c.fovea_rings;
            r1 = rf * (ring + 1) / c.fovea_rings;
        } else {
            r0 = rf * std::pow(q, ring - c.fovea_rings);
            r1 = r0 * q;
        }
        /* area centroid of the annular sector */
        double rc = (2.0 / 3.0) * (r1 * r1 * r1 - r0 * r0 * r0) / (r1 * r1 - r0 * r0) *
                    std::sin(0.5 * dphi) / (0.5 * dphi);
        double area = 0.5 * (r1 * r1 - r0 * r0) * dphi / (fx * fx);
        for (int s = 0; s < c.sectors; s++) {
            double phi = (s + 0.5) * dphi; /* from +u towards +v (down) */
            size_t i = (size_t)(ring * c.sectors + s);
            r->x[i] = (float)(rc * std::cos(phi) / fx);
            r->y[i] = (float)(-rc * std::sin(phi) / fx);
            r->w[i] = (float)area;
            double t2 = rc * rc / (fx * fx);
            r->sr[i] = (float)(area / std::pow(1 + t2, 1.5));
        }
    }
    r->cover = cv::Mat::zeros(c.sectors, c.rings, CV_8UC3);
    return 0;
}

void dr_head_retina_sample(dr_head_retina_t *r, const cv::Mat &target_mask,
                           const cv::Mat &hand_mask)
{
    const dr_head_retina_cfg_t &c = r->cfg;
    int m = c.samples, F = c.fovea_rings, S = c.sectors;
    cv::Mat planes[3] = {target_mask, hand_mask,
                         cv::Mat(target_mask.size(), CV_8U, cv::Scalar(255))};
    cv::Mat src;
    cv::merge(planes, 3, src);
    cv::Point2f ctr((float)(r->cx - 0.5), (float)(r->cy - 0.5));
    cv::Mat fov, fov_small, per, per_small;
    cv::warpPolar(src, fov, cv::Size(F * m, S * m), ctr, r->rf_px,
                  cv::INTER_LINEAR | cv::WARP_FILL_OUTLIERS);
    cv::resize(fov, fov_small, cv::Size(F, S), 0, 0, cv::INTER_AREA);
    cv::warpPolar(src, per, cv::Size(r->log_w, S * m), ctr, r->rmax_px,
                  cv::INTER_LINEAR | cv::WARP_FILL_OUTLIERS | cv::WARP_POLAR_LOG);
    cv::resize(per.colRange(r->log_c0, r->log_w), per_small, cv::Size(c.rings - F, S), 0, 0,
               cv::INTER_AREA);
    cv::hconcat(fov_small, per_small, r->cover);
}

int dr_head_retina_blob(const dr_head_retina_t *r, int colour, dr_head_blob_t *out)
{
    const dr_head_retina_cfg_t &c = r->cfg;
    double sw = 0, sx = 0, sy = 0, cnt = 0, ssr = 0;
    for (int ring = 0; ring < c.rings; ring++)
        for (int s = 0; s < c.sectors; s++) {
            double cov = r->cover.at<cv::Vec3b>(s, ring)[colour] / 255.0;
            if (cov <= 0)
                continue;
            size_t i = (size_t)(ring * c.sectors + s);
            double w = cov * r->w[i];
            cnt += cov;
            ssr += cov * r->sr[i];
            sw += w;
            sx += w * r->x[i];
            sy += w * r->y[i];
        }
    out->count = cnt;
    out->area = sw;
    out->solid_sr = ssr;
    out->seen = cnt >= c.min_blob && sw > 0;
    out->x = sw > 0 ? sx / sw : 0;
    out->y = sw > 0 ? sy / sw : 0;
    return out->seen;
}

double dr_head_mask_cog(double *x, double *y, const cv::Mat &mask, double fx, double fy,
                        double cx, double cy)
{
    cv::Moments mo = cv::moments(mask, true);
    if (mo.m00 <= 0) {
        *x = *y = 0;
        return 0;
    }
    double u = mo.m10 / mo.m00, v = mo.m01 / mo.m00;
    *x = (u + 0.5 - cx) / fx;
    *y = -(v + 0.5 - cy) / fy;
    return mo.m00;
}
