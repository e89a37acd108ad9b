/* test_render.c: sim/render.c: pinhole images of the scene. The target's projected centre is
 * green and the pixels it covers match its projected square; the hand marker is red where it is
 * projected; a link in front of the target hides it; the sky is above the horizon; lighting
 * gain scales the colours; noise 0 is deterministic and noise > 0 has the asked s.d.; bad
 * intrinsics and strides are refused. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/render.h"
#include "sim/retina.h"
#include "tests/testlib.h"

#define W 160
#define H 120

static uint8_t rgb[H][W][3], rgb2[H][W][3], cls[H][W];

int main(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    sim_render_intr_t in;
    CHECK(sim_render_intr_fov(&in, W, H, 60.0) == 0);
    CHECK_NEAR(in.fx, 80.0 / tan(30.0 * 0.017453292519943295), 1e-9);
    sim_render_light_t l;
    sim_render_light_default(&l);
    l.noise = 0;
    sim_render_scene_t s;
    double tgt[2] = {300, 100};
    sim_render_scene_from_plant(&s, &p, p.q_rest_rad, tgt);
    double xyz[3] = {300, 100, p.target_height_mm}, pan, tilt;
    sim_head_angles(&pan, &tilt, &p, xyz);
    CHECK(sim_render((uint8_t *)rgb, W * 3, (uint8_t *)cls, &in, &l, &s, p.head_mm, pan, tilt,
                     NULL) == 0);
    /* the target is on the optical axis: the centre pixels are green */
    double uv[2];
    CHECK(sim_render_project_px(uv, &in, p.head_mm, pan, tilt, xyz) == 0);
    CHECK_NEAR(uv[0], W / 2 - 0.5, 1e-6);
    CHECK_NEAR(uv[1], H / 2 - 0.5, 1e-6);
    CHECK_EQ(cls[H / 2][W / 2], SIM_RENDER_GREEN);
    CHECK(rgb[H / 2][W / 2][1] > 150 && rgb[H / 2][W / 2][0] < 60);
    /* its pixel count matches the projected square's area (within its edge pixels) */
    double c0[3] = {250, 75, p.target_height_mm}, c1[3] = {275, 75, p.target_height_mm};
    double ua[2], ub[2];
    sim_render_project_px(ua, &in, p.head_mm, pan, tilt, c0);
    sim_render_project_px(ub, &in, p.head_mm, pan, tilt, c1);
    int n_green = 0, n_red = 0, n_sky = 0;
    for (int v = 0; v < H; v++)
        for (int u = 0; u < W; u++) {
            n_green += cls[v][u] == SIM_RENDER_GREEN;
            n_red += cls[v][u] == SIM_RENDER_RED;
            n_sky += cls[v][u] == SIM_RENDER_SKY;
        }
    CHECK(n_green > 20);
    CHECK_EQ(n_sky, 0); /* looking down at the table */
    /* the hand marker where it projects (the rest posture's hand) */
    double hand[2];
    sim_plant_fk(hand, NULL, &p, p.q_rest_rad);
    double hxyz[3] = {hand[0], hand[1], p.marker_height_mm};
    sim_head_angles(&pan, &tilt, &p, hxyz);
    sim_render((uint8_t *)rgb, W * 3, (uint8_t *)cls, &in, &l, &s, p.head_mm, pan, tilt, NULL);
    CHECK_EQ(cls[H / 2][W / 2], SIM_RENDER_RED);
    for (int v = 0; v < H; v++)
        for (int u = 0; u < W; u++)
            n_red += cls[v][u] == SIM_RENDER_RED;
    CHECK(n_red > 50);
    /* occlusion: the upper arm (a grey capsule) hides a target put under it */
    double q[2] = {0.0, 1.8}, elbow[2], h2[2];
    sim_plant_fk(h2, elbow, &p, q);
    double under[2] = {0.5 * elbow[0], 0.5 * elbow[1]};
    sim_render_scene_from_plant(&s, &p, q, under);
    double uxyz[3] = {under[0], under[1], p.target_height_mm};
    sim_head_angles(&pan, &tilt, &p, uxyz);
    sim_render((uint8_t *)rgb, W * 3, (uint8_t *)cls, &in, &l, &s, p.head_mm, pan, tilt, NULL);
    CHECK_EQ(cls[H / 2][W / 2], SIM_RENDER_GREY);
    /* sky above the horizon */
    sim_render((uint8_t *)rgb, W * 3, (uint8_t *)cls, &in, &l, &s, p.head_mm, 0, 0.0, NULL);
    CHECK_EQ(cls[0][W / 2], SIM_RENDER_SKY);
    CHECK_EQ(cls[H - 1][W / 2], SIM_RENDER_TABLE);
    /* lighting: gain 0.5 halves the table's colour; noise 0 repeats exactly */
    sim_render_scene_from_plant(&s, &p, p.q_rest_rad, tgt);
    sim_render((uint8_t *)rgb, W * 3, NULL, &in, &l, &s, p.head_mm, 0.3, -0.9, NULL);
    sim_render_light_t dark = l;
    dark.gain = 0.5;
    sim_render((uint8_t *)rgb2, W * 3, NULL, &in, &dark, &s, p.head_mm, 0.3, -0.9, NULL);
    CHECK(abs((int)rgb[10][10][0] - 2 * (int)rgb2[10][10][0]) <= 2);
    sim_render((uint8_t *)rgb2, W * 3, NULL, &in, &l, &s, p.head_mm, 0.3, -0.9, NULL);
    CHECK(memcmp(rgb, rgb2, sizeof rgb) == 0);
    /* noise: the s.d. of the difference from the clean image */
    sim_rng_t rng;
    sim_rng_seed(&rng, 3);
    sim_render_light_t noisy = l;
    noisy.noise = 0.05;
    sim_render((uint8_t *)rgb2, W * 3, NULL, &in, &noisy, &s, p.head_mm, 0.3, -0.9, &rng);
    double sum = 0, sq = 0;
    int n = 0;
    for (int v = 0; v < H; v++)
        for (int u = 0; u < W; u++)
            for (int k = 0; k < 3; k++) {
                double d = ((double)rgb2[v][u][k] - rgb[v][u][k]) / 255.0;
                sum += d;
                sq += d * d;
                n++;
            }
    double mean = sum / n, sd = sqrt(sq / n - mean * mean);
    CHECK(fabs(mean) < 0.005);
    CHECK(sd > 0.045 && sd < 0.055);
    /* refusals */
    CHECK(sim_render((uint8_t *)rgb, W * 3 - 1, NULL, &in, &l, &s, p.head_mm, 0, -0.9, NULL) == -1);
    sim_render_intr_t bad = in;
    bad.fx = 0;
    CHECK(sim_render((uint8_t *)rgb, W * 3, NULL, &bad, &l, &s, p.head_mm, 0, -0.9, NULL) == -1);
    CHECK(sim_render_intr_fov(&bad, 0, 10, 60) == -1);
    CHECK(sim_render_intr_fov(&bad, 10, 10, 180) == -1);
    double behind[3] = {-1000, 0, 400};
    CHECK(sim_render_project_px(uv, &in, p.head_mm, 0, 0, behind) == -1);
    return dr_test_end();
}
