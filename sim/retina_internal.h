/* retina_internal.h: what sim/retina.c (layout, the ODE reference renderer, segmentation) and
 * sim/retina_analytic.c (the analytic renderer) share; not part of the simulator's API. */
#ifndef SIM_RETINA_INTERNAL_H
#define SIM_RETINA_INTERNAL_H

#include "sim/retina.h"

#define SIM_RETINA_RAY_M 10.0 /* length of the camera's rays (m), as the ODE ray geom's */

/* Noiseless colour of each class sim_cls_t, [0, 1] per channel. */
extern const float sim_retina_colours[5][3];

/* Colour segmentation of one receptor's colour: bit SIM_CLS_GREEN and/or SIM_CLS_RED. */
uint8_t sim_retina_segment(const float c[3]);

/* Index of a segmentation among sim_retina_noise_p's outcomes: 0 none, 1 green, 2 red. */
static inline int sim_retina_outcome(uint8_t seg)
{
    return seg & (1u << SIM_CLS_GREEN) ? 1 : seg & (1u << SIM_CLS_RED) ? 2 : 0;
}

/* The camera basis at (pan, tilt) and the head in metres, as the reference renderer uses them. */
typedef struct {
    double f[3], rt[3], u[3]; /* forward, right, up */
    double o[3];              /* the head (m) */
} sim_retina_view_t;

void sim_retina_view(sim_retina_view_t *v, const double head_mm[3], double pan_rad,
                     double tilt_rad);

/* Bounding spheres of the scene's geoms from their AABBs (the reference's cull). */
void sim_retina_cull_spheres(const sim_scene_t *scene, double sc[][3], double sr[]);

/* The reference's unit ray d (world frame) of receptor i. */
void sim_retina_ref_dir(double d[3], const sim_retina_t *r, const sim_retina_view_t *v, int i);

/* The reference's ray of receptor i, cast with ODE against the scene culled by the spheres
 * sc, sr: its first hit's class (the table when nothing is nearer) and the classes it meets
 * (bits). */
int sim_retina_ray_ode(sim_retina_t *r, const sim_scene_t *scene, const sim_retina_view_t *v,
                       int i, double sc[][3], const double sr[], uint8_t *meets);

/* Colour noise of receptor i of class cls, exactly as the reference draws it (6 draws). */
void sim_retina_noisy_rgb(float out[3], int cls, double pixel_noise, sim_rng_t *rng);

#endif
