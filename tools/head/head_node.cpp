/* head_node.cpp: frames -> retina blobs -> sim/head.c's gaze servo -> fixations. */
#include "tools/head/head_node.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

static const double DEG = 0.017453292519943295;

void dr_head_node_cfg_default(dr_head_node_cfg_t *c)
{
    std::memset(c, 0, sizeof *c);
    sim_plant_default(&c->plant);
    dr_head_retina_cfg_default(&c->retina);
    c->hsv[DR_HEAD_TARGET] = dr_head_hsv_default(DR_HEAD_TARGET);
    c->hsv[DR_HEAD_HAND] = dr_head_hsv_default(DR_HEAD_HAND);
    c->open = 1;
    c->refixate = 1;
    c->refix_deg = 0; /* 0: 2 x head.fix_error_deg */
    c->frozen_frames = 10;
    c->frozen_deg = 1.0;
    c->stale_s = 0.5;
    c->hfov_deg = 60.0;
}

int dr_head_node_init(dr_head_node_t *n, const dr_head_node_cfg_t *cfg, std::string *err)
{
    char perr[256];
    if (sim_plant_check(&cfg->plant, perr, sizeof perr) != 0) {
        if (err)
            *err = std::string("plant: ") + perr;
        return -1;
    }
    if (cfg->frozen_frames < 2 || !(cfg->stale_s > 0) ||
        !(cfg->hfov_deg > 1 && cfg->hfov_deg < 170)) {
        if (err)
            *err = "node: frozen_frames >= 2, stale_s > 0, hfov_deg in (1, 170)";
        return -1;
    }
    n->cfg = *cfg;
    if (!(n->cfg.refix_deg > 0))
        n->cfg.refix_deg = 2.0 * n->cfg.plant.fix_error_deg;
    sim_head_init(&n->head, &n->cfg.plant);
    n->have_layout = 0;
    n->layout_err.clear();
    std::memset(&n->st, 0, sizeof n->st);
    n->seq = 0;
    n->watching = 0;
    n->max_area = 0;
    n->last_hash = 0;
    n->same_count = 0;
    n->same_q[0] = n->same_q[1] = 0;
    n->frozen = 0;
    n->t_last_frame_s = -1e300;
    n->t_request_s = -1e300;
    n->stale = 0;
    n->pending_refix = 0;
    std::memset(n->last_blob, 0, sizeof n->last_blob);
    return 0;
}

int dr_head_node_gaze(dr_head_node_t *n, int look_at, double t_s)
{
    if (look_at != 0 && look_at != 1) {
        n->st.gaze_rejected++;
        return -1;
    }
    n->st.gaze_requests++;
    n->watching = 0;
    n->pending_refix = 0;
    n->max_area = 0;
    n->t_request_s = t_s;
    n->stale = 0;
    int track = n->cfg.track;
    if (look_at == 0) {
        if (!(track && n->head.mode == SIM_HEAD_TRACK))
            sim_head_look(&n->head, SIM_CLS_GREEN, 0, track, t_s);
    } else if (!track) {
        sim_head_look(&n->head, SIM_CLS_RED, 1, 0, t_s);
    }
    return 0;
}

void dr_head_node_set_joints(dr_head_node_t *n, const double q_rad[2], const double qd_radps[2])
{
    for (int ax = 0; ax < 2; ax++) {
        n->head.q[ax] = q_rad[ax];
        n->head.qd[ax] = qd_radps[ax];
    }
}

void dr_head_node_step(dr_head_node_t *n, double dt_s)
{
    if (!(dt_s > 0))
        return;
    int k = (int)std::ceil(dt_s / 0.001 - 1e-9);
    if (k < 1)
        k = 1;
    for (int i = 0; i < k; i++)
        sim_head_step(&n->head, dt_s / k);
}

void dr_head_node_command(const dr_head_node_t *n, double ep_rad[2])
{
    sim_head_ep(&n->head, ep_rad);
}

void dr_head_node_bad_frame(dr_head_node_t *n, int code)
{
    if (code >= 0 && code < DR_HEAD_FRAME_N_CODES)
        n->st.frame.n[code]++;
}

void dr_head_node_tick(dr_head_node_t *n, double t_s)
{
    int looking = n->head.mode != SIM_HEAD_IDLE || n->watching;
    double since = n->t_last_frame_s > n->t_request_s ? n->t_last_frame_s : n->t_request_s;
    if (looking && !n->stale && t_s - since > n->cfg.stale_s) {
        n->stale = 1;
        n->st.stale++;
    }
}

/* 64-bit FNV-1a over the image's bytes, 8 at a time (frozen-stream detection). */
static uint64_t frame_hash(const cv::Mat &m)
{
    uint64_t h = 1469598103934665603ull;
    for (int y = 0; y < m.rows; y++) {
        const uint8_t *p = m.ptr<uint8_t>(y);
        size_t nb = (size_t)m.cols * m.elemSize(), i = 0;
        for (; i + 8 <= nb; i += 8) {
            uint64_t v;
            std::memcpy(&v, p + i, 8);
            h = (h ^ v) * 1099511628211ull;
        }
        for (; i < nb; i++)
            h = (h ^ p[i]) * 1099511628211ull;
    }
    return h;
}

static int ensure_layout(dr_head_node_t *n, const cv::Mat &bgr)
{
    if (n->have_layout)
        return n->retina.width == bgr.cols && n->retina.height == bgr.rows ? 0 : -1;
    double fx = n->cfg.fx, cx = n->cfg.cx, cy = n->cfg.cy;
    if (!(fx > 0)) {
        fx = 0.5 * bgr.cols / std::tan(0.5 * n->cfg.hfov_deg * DEG);
        cx = 0.5 * bgr.cols;
        cy = 0.5 * bgr.rows;
    }
    if (dr_head_retina_init(&n->retina, &n->cfg.retina, bgr.cols, bgr.rows, fx, cx, cy,
                            &n->layout_err) != 0)
        return -1;
    n->have_layout = 1;
    return 0;
}

/* Image coordinates at the current pose of a point seen at (x, y) from the capture pose:
 * d = fwd_c + x right_c + y up_c, x' = d . right / d . fwd, y' = d . up / d . fwd. 0, or -1 if
 * the point is behind the current camera. */
static int carry_blob(double *x, double *y, double pan_c, double tilt_c, double pan, double tilt)
{
    double fc[3], rc[3], uc[3], f[3], r[3], u[3], d[3];
    sim_retina_basis(fc, rc, uc, pan_c, tilt_c);
    sim_retina_basis(f, r, u, pan, tilt);
    for (int k = 0; k < 3; k++)
        d[k] = fc[k] + *x * rc[k] + *y * uc[k];
    double z = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
    if (z <= 1e-6)
        return -1;
    *x = (d[0] * r[0] + d[1] * r[1] + d[2] * r[2]) / z;
    *y = (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]) / z;
    return 0;
}

int dr_head_node_frame(dr_head_node_t *n, const cv::Mat &bgr, double t_s, int64_t utime,
                       dr_head_fix_t *fix)
{
    return dr_head_node_frame_at(n, bgr, t_s, utime, NAN, NAN, fix);
}

int dr_head_node_frame_at(dr_head_node_t *n, const cv::Mat &bgr, double t_s, int64_t utime,
                          double pan_rad, double tilt_rad, dr_head_fix_t *fix)
{
    int carry = std::isfinite(pan_rad) && std::isfinite(tilt_rad);
    if (bgr.empty() || bgr.type() != CV_8UC3) {
        n->st.frame.n[DR_HEAD_FRAME_EFORMAT]++;
        return 0;
    }
    if (ensure_layout(n, bgr) != 0) {
        n->st.resized++;
        return 0;
    }
    n->t_last_frame_s = t_s;
    n->stale = 0;
    /* frozen stream: the same image while the head moved */
    uint64_t h = frame_hash(bgr);
    if (n->st.frames > 0 && h == n->last_hash) {
        n->same_count++;
    } else {
        n->same_count = 0;
        n->same_q[0] = n->head.q[0];
        n->same_q[1] = n->head.q[1];
        n->frozen = 0;
    }
    n->last_hash = h;
    n->st.frames++;
    if (n->same_count + 1 >= n->cfg.frozen_frames) {
        double dp = (n->head.q[0] - n->same_q[0]) / DEG, dt = (n->head.q[1] - n->same_q[1]) / DEG;
        if (std::sqrt(dp * dp + dt * dt) > n->cfg.frozen_deg)
            n->frozen = 1;
    }
    if (n->frozen) {
        n->st.frozen++;
        return 0;
    }
    int looking = n->head.mode != SIM_HEAD_IDLE;
    if (!looking && !n->watching)
        return 0;
    cv::Mat mt, mh;
    dr_head_segment(mt, bgr, n->cfg.hsv[DR_HEAD_TARGET], n->cfg.open);
    dr_head_segment(mh, bgr, n->cfg.hsv[DR_HEAD_HAND], n->cfg.open);
    dr_head_retina_sample(&n->retina, mt, mh);
    for (int c = 0; c < DR_HEAD_N_COLOURS; c++) {
        dr_head_blob_t *b = &n->last_blob[c];
        dr_head_retina_blob(&n->retina, c, b);
        if (b->seen && carry &&
            carry_blob(&b->x, &b->y, pan_rad, tilt_rad, n->head.q[0], n->head.q[1]) != 0)
            b->seen = 0;
    }
    if (!looking) {
        /* watching a fixated target: re-fixate when its visible part's centre moves away */
        const dr_head_blob_t &b = n->last_blob[DR_HEAD_TARGET];
        if (b.seen) {
            double e = std::atan(std::sqrt(b.x * b.x + b.y * b.y)) / DEG;
            if (e > n->cfg.refix_deg) {
                n->watching = 0;
                n->pending_refix = 1;
                sim_head_look(&n->head, SIM_CLS_GREEN, 0, 0, t_s);
            }
        }
        return 0;
    }
    int colour = n->head.cls == SIM_CLS_RED ? DR_HEAD_HAND : DR_HEAD_TARGET;
    const dr_head_blob_t &b = n->last_blob[colour];
    sim_blob_t sb;
    std::memset(&sb, 0, sizeof sb);
    if (b.seen) {
        if (b.solid_sr > n->max_area)
            n->max_area = b.solid_sr;
        sb.count = (int)std::lround(b.count);
        sb.x = b.x;
        sb.y = b.y;
        sb.area = b.area;
        sb.confidence = n->max_area > 0 ? b.solid_sr / n->max_area : 0;
    } else {
        n->st.unseen++;
    }
    int kind = n->head.kind;
    int track = n->head.mode == SIM_HEAD_TRACK;
    if (!sim_head_frame(&n->head, b.seen ? &sb : nullptr, t_s))
        return 0;
    /* sim_head_frame fixates only on a seen blob (it returns 0 when blob is NULL) */
    fix->utime = utime;
    fix->seq = ++n->seq;
    fix->kind = kind;
    fix->pan_rad = n->head.q[0];
    fix->tilt_rad = n->head.q[1];
    double c = sb.confidence;
    fix->confidence = c < 0 ? 0 : (c > 1 ? 1 : c);
    fix->refixation = n->pending_refix;
    fix->err_deg = n->head.err_deg;
    n->st.fixations++;
    if (n->pending_refix)
        n->st.refixations++;
    n->pending_refix = 0;
    if (kind == 0 && !track && n->cfg.refixate)
        n->watching = 1;
    return 1;
}

std::string dr_head_node_stats_line(const dr_head_node_t *n)
{
    const dr_head_node_stats_t &s = n->st;
    char b[512];
    std::snprintf(b, sizeof b,
                  "frames=%lu ok=%lu bad_message=%lu bad_size=%lu bad_stride=%lu truncated=%lu "
                  "bad_format=%lu bad_decode=%lu resized=%lu frozen=%lu stale=%lu unseen=%lu "
                  "fixations=%lu refixations=%lu timeouts=%lu gaze=%lu gaze_rejected=%lu",
                  s.frames, s.frame.n[DR_HEAD_FRAME_OK], s.frame.n[DR_HEAD_FRAME_EMSG],
                  s.frame.n[DR_HEAD_FRAME_ESIZE], s.frame.n[DR_HEAD_FRAME_ESTRIDE],
                  s.frame.n[DR_HEAD_FRAME_ETRUNC], s.frame.n[DR_HEAD_FRAME_EFORMAT],
                  s.frame.n[DR_HEAD_FRAME_EDECODE], s.resized, s.frozen, s.stale, s.unseen,
                  s.fixations, s.refixations, n->head.timeouts, s.gaze_requests,
                  s.gaze_rejected);
    return b;
}
