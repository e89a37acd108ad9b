/* scene.hpp: the tests' camera on the simulator's scene: sim/render.c images as BGR cv::Mat,
 * the ground truth of where things are, and a closed loop renderer -> node -> simulated head. */
#ifndef DR_TEST_HEAD_SCENE_HPP
#define DR_TEST_HEAD_SCENE_HPP

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tools/head/head_node.hpp"

extern "C" {
#include "sim/plant.h"
#include "sim/render.h"
#include "sim/rng.h"
}

static const double T_DEG = 0.017453292519943295;

struct hscene_t {
    sim_plant_t p;
    sim_render_intr_t in;
    sim_render_light_t light;
    sim_render_scene_t s;
    sim_rng_t rng;
    double q[2];
    double target[2];
    int has_target;
    cv::Mat rgb, bgr, cls;
};

/* width x height at a 60 degree horizontal field of view (the closed loops run at 320 x 240:
 * the node is the same at any size, and the renderer is the tests' cost). */
static inline void hs_init_size(hscene_t *h, double noise, unsigned seed, int width, int height)
{
    sim_plant_default(&h->p);
    sim_render_intr_fov(&h->in, width, height, 60.0);
    sim_render_light_default(&h->light);
    h->light.noise = noise;
    sim_rng_seed(&h->rng, seed);
    h->q[0] = h->p.q_rest_rad[0];
    h->q[1] = h->p.q_rest_rad[1];
    h->target[0] = h->p.eval_mm[0][0];
    h->target[1] = h->p.eval_mm[0][1];
    h->has_target = 1;
    h->rgb.create(h->in.height, h->in.width, CV_8UC3);
    h->cls.create(h->in.height, h->in.width, CV_8U);
}

static inline void hs_init(hscene_t *h, double noise, unsigned seed)
{
    hs_init_size(h, noise, seed, 640, 480);
}

/* Render from (pan, tilt) into h->bgr (and h->cls: each pixel's sim_render_cls_t). */
static inline const cv::Mat &hs_render(hscene_t *h, double pan, double tilt)
{
    sim_render_scene_from_plant(&h->s, &h->p, h->q, h->has_target ? h->target : nullptr);
    sim_render(h->rgb.data, h->rgb.step, h->cls.data, &h->in, &h->light, &h->s, h->p.head_mm,
               pan, tilt, h->light.noise > 0 ? &h->rng : nullptr);
    cv::cvtColor(h->rgb, h->bgr, cv::COLOR_RGB2BGR);
    return h->bgr;
}

/* The target's top centre and the hand marker's top centre (mm). */
static inline void hs_target_xyz(const hscene_t *h, double xyz[3])
{
    xyz[0] = h->target[0];
    xyz[1] = h->target[1];
    xyz[2] = h->p.target_height_mm;
}

static inline void hs_hand_xyz(const hscene_t *h, double xyz[3])
{
    double hand[2];
    sim_plant_fk(hand, nullptr, &h->p, h->q);
    xyz[0] = hand[0];
    xyz[1] = hand[1];
    xyz[2] = h->p.marker_height_mm;
}

/* Angle (deg) between the optical axis at (pan, tilt) and the direction to xyz. */
static inline double hs_axis_error_deg(const hscene_t *h, double pan, double tilt,
                                       const double xyz[3])
{
    double f[3] = {std::cos(tilt) * std::cos(pan), std::cos(tilt) * std::sin(pan), std::sin(tilt)};
    double v[3] = {xyz[0] - h->p.head_mm[0], xyz[1] - h->p.head_mm[1], xyz[2] - h->p.head_mm[2]};
    double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double c = (f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / n;
    return std::acos(c > 1 ? 1 : (c < -1 ? -1 : c)) / T_DEG;
}

/* Image coordinates (tan units, y up) of the centroid of the pixels of class c in h->cls;
 * returns their count. */
static inline int hs_cls_centroid(const hscene_t *h, int c, double *x, double *y)
{
    double su = 0, sv = 0;
    int n = 0;
    for (int v = 0; v < h->cls.rows; v++)
        for (int u = 0; u < h->cls.cols; u++)
            if (h->cls.at<uint8_t>(v, u) == c) {
                su += u;
                sv += v;
                n++;
            }
    if (n == 0)
        return 0;
    *x = (su / n + 0.5 - h->in.cx) / h->in.fx;
    *y = -(sv / n + 0.5 - h->in.cy) / h->in.fy;
    return n;
}

/* Closed loop at fps: render at the head's pose, run the node, step the simulated head, for
 * at most max_s seconds from t0. Returns 1 with *fix at the first fixation. */
static inline int hs_loop(hscene_t *h, dr_head_node_t *n, double *t, double max_s, double fps,
                          dr_head_fix_t *fix)
{
    double t_end = *t + max_s;
    while (*t < t_end) {
        hs_render(h, n->head.q[0], n->head.q[1]);
        int got = dr_head_node_frame(n, h->bgr, *t, (int64_t)(*t * 1e6), fix);
        dr_head_node_step(n, 1.0 / fps);
        *t += 1.0 / fps;
        if (got)
            return 1;
    }
    return 0;
}

#endif
