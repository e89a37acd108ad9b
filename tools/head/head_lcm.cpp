/* head_lcm.cpp: devreach-head's node behind its LCM channels (head_lcm.hpp). */
#include "tools/head/head_lcm.hpp"

#include <cstdio>

#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_head_state_t.h"
#include "devreach_image_t.h"
#include "tools/head/head_frame.h"

static void on_gaze(const lcm_recv_buf_t *rbuf, const char *, void *user)
{
    dr_head_lcm_t *a = (dr_head_lcm_t *)user;
    devreach_gaze_request_t g;
    if (devreach_gaze_request_t_decode(rbuf->data, 0, (int)rbuf->data_size, &g) < 0) {
        a->node.st.gaze_rejected++;
        return;
    }
    dr_head_node_gaze(&a->node, g.look_at, a->t_prev >= 0 ? a->t_prev : 0);
    devreach_gaze_request_t_decode_cleanup(&g);
}

static void on_image(const lcm_recv_buf_t *rbuf, const char *, void *user)
{
    dr_head_lcm_t *a = (dr_head_lcm_t *)user;
    devreach_image_t meta;
    cv::Mat bgr;
    int expect_w = a->node.have_layout ? a->node.retina.width : 0;
    int expect_h = a->node.have_layout ? a->node.retina.height : 0;
    int rc = dr_head_frame_decode_msg(bgr, &meta, (const uint8_t *)rbuf->data,
                                      (size_t)rbuf->data_size, expect_w, expect_h,
                                      &a->node.st.frame);
    if (rc != DR_HEAD_FRAME_OK)
        return;
    if (!a->node.have_layout && meta.fx > 0 && meta.fy > 0 && !(a->node.cfg.fx > 0)) {
        a->node.cfg.fx = meta.fx;
        a->node.cfg.fy = meta.fy;
        a->node.cfg.cx = meta.cx;
        a->node.cfg.cy = meta.cy;
    }
    a->pending = bgr;
    a->have_pending = 1;
    a->pending_utime = meta.utime;
    a->pending_t = (double)meta.utime * 1e-6;
    a->pending_pose[0] = meta.pan_rad;
    a->pending_pose[1] = meta.tilt_rad;
}

void dr_head_lcm_attach(dr_head_lcm_t *a, lcm_t *lcm, int images)
{
    a->lcm = lcm;
    lcm_subscribe(lcm, "DEVREACH_GAZE", on_gaze, a);
    if (images)
        lcm_subscribe(lcm, a->image_channel.c_str(), on_image, a);
}

static void publish(dr_head_lcm_t *a, const dr_head_fix_t &f)
{
    devreach_fixation_t m;
    m.utime = f.utime;
    m.seq = f.seq;
    m.kind = (int8_t)f.kind;
    m.pan_rad = f.pan_rad;
    m.tilt_rad = f.tilt_rad;
    m.confidence = f.confidence;
    if (a->lcm && devreach_fixation_t_publish(a->lcm, "DEVREACH_FIXATION", &m) == 0)
        a->published_fix++;
    if (!a->quiet) {
        std::printf("fixation seq=%d kind=%s pan=%.5f tilt=%.5f confidence=%.3f err=%.3fdeg%s\n",
                    f.seq, f.kind ? "hand" : "target", f.pan_rad, f.tilt_rad, f.confidence,
                    f.err_deg, f.refixation ? " refixation" : "");
        std::fflush(stdout);
    }
}

static void publish_state(dr_head_lcm_t *a, int64_t utime)
{
    if (!a->lcm)
        return;
    devreach_head_state_t s;
    double ep[2];
    dr_head_node_command(&a->node, ep);
    s.utime = utime;
    s.pan_rad = a->node.head.q[0];
    s.tilt_rad = a->node.head.q[1];
    s.ep_pan_rad = ep[0];
    s.ep_tilt_rad = ep[1];
    s.mode = (int8_t)a->node.head.mode;
    s.looking_at = (int8_t)a->node.head.kind;
    s.error_deg = a->node.head.err_deg;
    if (devreach_head_state_t_publish(a->lcm, "DEVREACH_HEAD_STATE", &s) == 0)
        a->published_state++;
}

void dr_head_lcm_run_frame(dr_head_lcm_t *a, const cv::Mat &bgr, double t, int64_t utime,
                           const double *pose)
{
    if (a->gaze_pending >= 0) { /* --gaze: on the first frame's clock */
        dr_head_node_gaze(&a->node, a->gaze_pending, t);
        a->gaze_pending = -1;
    }
    int have_est = a->odrv && a->odrv->have_est[0] && a->odrv->have_est[1];
    if (a->sim_head) {
        if (a->t_prev >= 0 && t > a->t_prev)
            dr_head_node_step(&a->node, t - a->t_prev);
    } else if (a->odrv) {
        dr_head_odrv_poll(a->odrv);
        have_est = a->odrv->have_est[0] && a->odrv->have_est[1];
        if (have_est)
            dr_head_node_set_joints(&a->node, a->odrv->q_rad, a->odrv->qd_radps);
    }
    a->t_prev = t;
    dr_head_fix_t f;
    /* a real head that has not reported its angles yet cannot fixate */
    int can_fix = a->sim_head || have_est;
    if (dr_head_node_frame_at(&a->node, bgr, t, utime, pose ? pose[0] : NAN,
                              pose ? pose[1] : NAN, &f) && can_fix)
        publish(a, f);
    if (!a->sim_head && a->odrv) {
        double ep[2];
        dr_head_node_command(&a->node, ep);
        dr_head_odrv_command(a->odrv, ep);
    }
    publish_state(a, utime);
}

int dr_head_lcm_run_pending(dr_head_lcm_t *a)
{
    if (!a->have_pending)
        return 0;
    a->have_pending = 0;
    dr_head_lcm_run_frame(a, a->pending, a->pending_t, a->pending_utime, a->pending_pose);
    return 1;
}

/* ---- the C interface (head_lcm_c.h) ---- */

#include <opencv2/core/utility.hpp>

#include "tools/head/head_lcm_c.h"

struct dr_head_lcm_node {
    dr_head_lcm_t h;
};

extern "C" dr_head_lcm_node_t *dr_head_lcm_node_new(lcm_t *lcm, const sim_plant_t *p,
                                                    char *err, size_t errlen)
{
    cv::setNumThreads(1);
    dr_head_lcm_node_t *n = new dr_head_lcm_node_t;
    dr_head_node_cfg_t cfg;
    dr_head_node_cfg_default(&cfg);
    cfg.plant = *p;
    std::string e;
    if (dr_head_node_init(&n->h.node, &cfg, &e) != 0) {
        std::snprintf(err, errlen, "%s", e.c_str());
        delete n;
        return nullptr;
    }
    dr_head_lcm_attach(&n->h, lcm, 1);
    return n;
}

extern "C" int dr_head_lcm_node_run_pending(dr_head_lcm_node_t *n)
{
    return dr_head_lcm_run_pending(&n->h);
}

extern "C" void dr_head_lcm_node_set_track(dr_head_lcm_node_t *n, int track)
{
    n->h.node.cfg.track = track != 0;
}

extern "C" void dr_head_lcm_node_stats(const dr_head_lcm_node_t *n, char *buf, size_t len)
{
    std::snprintf(buf, len, "%s", dr_head_node_stats_line(&n->h.node).c_str());
}

extern "C" void dr_head_lcm_node_free(dr_head_lcm_node_t *n)
{
    delete n;
}
