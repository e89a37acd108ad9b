/* render.h: pinhole images of the simulator's scene (issue 15), prefix sim_render_.
 *
 * The retina (sim/retina.h) casts 2048 receptor rays; this renderer casts one ray per pixel of a
 * pinhole camera at the head's rotation centre and writes an 8-bit RGB image, the image a real
 * webcam on the pan-tilt head would take, for devreach-head (tools/head, docs/head.md). The scene
 * is analytic (no ODE): the table plane z = 0, the green target box, the red hand marker
 * (vertical cylinder), the two link capsules and the torso box, with the same sizes and colours
 * as the retina's ODE scene (sim/world.c, sim/arm.c). sim_render_scene_from_plant builds it from
 * a plant, the arm's joint angles and the target's position, so a caller does not need the ODE
 * world.
 *
 * Camera: the basis of sim_retina_basis at (pan, tilt); pixel (u, v) (u right, v down, centre
 * of pixel at +0.5) looks along fwd + x right + y up with x = (u + 0.5 - cx) / fx and
 * y = -(v + 0.5 - cy) / fy, the retina's image coordinates (sim_retina_project).
 *
 * Shading: colour = albedo (ambient + diffuse max(0, n . l)) gain + offset, plus Gaussian noise
 * of s.d. noise per channel, clamped to [0, 1] and quantised to 8 bits. */
#ifndef SIM_RENDER_H
#define SIM_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "common/dims.h"
#include "sim/plant.h"
#include "sim/rng.h"

/* Pinhole intrinsics (pixels). */
typedef struct {
    int width, height;   /* image size, 1..4096 each */
    double fx, fy;       /* focal lengths (pixels) */
    double cx, cy;       /* principal point (pixels from the top-left corner) */
} sim_render_intr_t;

/* Lighting and noise. */
typedef struct {
    double gain;         /* multiplies every colour (1: as designed; 0.5: a darker room) */
    double offset;       /* added to every channel after the gain [-1, 1] */
    double ambient;      /* share of light that reaches every surface */
    double diffuse;      /* Lambertian share */
    double light_dir[3]; /* towards the light (world frame), need not be unit */
    double noise;        /* s.d. of the pixel noise per channel, colours in [0, 1] */
} sim_render_light_t;

/* The scene, in millimetres (world frame of sim/plant.h). */
typedef struct {
    int has_target;
    double target_min[3], target_max[3];    /* green box */
    double marker_xy[2];                    /* red disc centre */
    double marker_radius, marker_height;
    double link_p0[DR_N_JOINTS][3];         /* grey capsules: segment ends and radius */
    double link_p1[DR_N_JOINTS][3];
    double link_radius;
    double torso_min[3], torso_max[3];      /* grey box */
    double occluder_min[3], occluder_max[3]; /* extra grey box (tests: partial occlusion) */
    int has_occluder;
} sim_render_scene_t;

/* What a pixel shows (the truth a test compares segmentation with). */
typedef enum {
    SIM_RENDER_SKY = 0,
    SIM_RENDER_TABLE = 1,
    SIM_RENDER_GREY = 2,
    SIM_RENDER_GREEN = 3,
    SIM_RENDER_RED = 4
} sim_render_cls_t;

/* 640 x 480, 60 degrees horizontal field of view, principal point at the centre. */
void sim_render_intr_default(sim_render_intr_t *in);

/* Intrinsics for a width x height image with hfov_deg horizontal field of view (square
 * pixels, centred principal point): fx = fy = (width / 2) / tan(hfov / 2). 0, or -1 if out of
 * range (sizes 1..4096, hfov 1..170 degrees). */
int sim_render_intr_fov(sim_render_intr_t *in, int width, int height, double hfov_deg);

/* Room light: gain 1, offset 0, ambient 0.55, diffuse 0.45 from above and behind the head,
 * noise 0.02. */
void sim_render_light_default(sim_render_light_t *l);

/* The scene of plant p with the arm at q_rad and the target centred at target_mm (NULL: no
 * target on the table); geometry as sim/arm.c and sim/world.c build it. */
void sim_render_scene_from_plant(sim_render_scene_t *s, const sim_plant_t *p,
                                 const double q_rad[DR_N_JOINTS], const double *target_mm);

/* Render one RGB24 image (rows of stride >= 3 width bytes) from head_mm at (pan, tilt); cls
 * (may be NULL, width x height bytes) receives each pixel's sim_render_cls_t. rng may be NULL
 * (no noise). Returns 0, or -1 on bad intrinsics or stride. */
int sim_render(uint8_t *rgb, size_t stride, uint8_t *cls, const sim_render_intr_t *in,
               const sim_render_light_t *l, const sim_render_scene_t *s, const double head_mm[3],
               double pan_rad, double tilt_rad, sim_rng_t *rng);

/* Pixel (u, v) where the world point xyz_mm projects: u = cx + fx x - 0.5, v = cy - fy y - 0.5
 * in pixel-index coordinates (the centre of pixel (0, 0) is (0, 0)). 0, or -1 if behind. */
int sim_render_project_px(double uv[2], const sim_render_intr_t *in, const double head_mm[3],
                          double pan_rad, double tilt_rad, const double xyz_mm[3]);

#endif
