/* retina.h: the head's space-variant camera (paper section 3: "about 2000 pixels in a
 * log-polar format"), prefix sim_retina_. camera.rings x camera.sectors receptors: the first
 * camera.fovea_rings rings are spaced linearly inside the fovea, the others geometrically out
 * to the edge of the field of view. Each frame casts one ODE ray (dGeomRay + dCollide) per
 * receptor from the head into the scene (green target square, red hand marker, grey links and
 * torso that occlude, the table behind), adds colour noise, segments by colour and gives each
 * colour blob's centre of gravity in image coordinates.
 *
 * Image coordinates: the tangent plane at unit distance, x to the right of the optical axis,
 * y up (a point at angle rho from the axis lies at radius tan(rho)). */
#ifndef SIM_RETINA_H
#define SIM_RETINA_H

#include <ode/ode.h>
#include <stdint.h>

#include "sim/plant.h"
#include "sim/rng.h"

#define SIM_RETINA_MAX 4096 /* receptors at most (rings x sectors) */
#define SIM_SCENE_MAX 8

/* What a ray can hit. */
typedef enum {
    SIM_CLS_NONE = 0,   /* nothing: sky */
    SIM_CLS_TABLE = 1,  /* the table plane z = 0 */
    SIM_CLS_GREY = 2,   /* links, torso */
    SIM_CLS_GREEN = 3,  /* the target */
    SIM_CLS_RED = 4     /* the hand's marker */
} sim_cls_t;

typedef struct {
    dGeomID geom; /* an ODE geom (body-attached or static), in metres */
    int cls;      /* sim_cls_t */
} sim_scene_obj_t;

/* The scene the camera sees (besides the table). */
typedef struct {
    sim_scene_obj_t obj[SIM_SCENE_MAX];
    int n;
} sim_scene_t;

/* One colour blob. */
typedef struct {
    int count;          /* receptors segmented as this colour */
    double x, y;        /* centre of gravity (image coordinates), area-weighted */
    double area;        /* its area in the image plane (tan units^2) */
    double confidence;  /* share of the receptors whose ray meets the object that see it */
} sim_blob_t;

typedef struct {
    int n;                                /* receptors */
    int rings, sectors;
    float ix[SIM_RETINA_MAX], iy[SIM_RETINA_MAX];   /* receptor centre, image coordinates */
    float w[SIM_RETINA_MAX];              /* receptor area in the image plane */
    float rgb[SIM_RETINA_MAX][3];         /* last frame, [0, 1] per channel */
    uint8_t cls[SIM_RETINA_MAX];          /* last frame: what each ray hit first (truth) */
    uint8_t meets[SIM_RETINA_MAX];        /* last frame: bit c set if the ray meets class c */
    double pixel_noise;
    double min_blob;
    dGeomID ray;
    unsigned long frames, rays;
} sim_retina_t;

/* Lay out the receptors from the plant's [camera] section. 0, or -1 if there are too many. */
int sim_retina_init(sim_retina_t *r, const sim_plant_t *p);

/* Free the ray geom. */
void sim_retina_free(sim_retina_t *r);

/* Camera basis at (pan, tilt): forward, right and up unit vectors (world frame). */
void sim_retina_basis(double fwd[3], double right[3], double up[3], double pan_rad,
                      double tilt_rad);

/* Render one frame from head_mm at (pan, tilt): one ray per receptor, first hit wins;
 * colour noise from rng (may be NULL: none). */
void sim_retina_render(sim_retina_t *r, const sim_scene_t *scene, const double head_mm[3],
                       double pan_rad, double tilt_rad, sim_rng_t *rng);

/* Segment the last frame for colour cls (SIM_CLS_GREEN or SIM_CLS_RED) and compute its blob:
 * centroid x = sum(w_i x_i) / sum(w_i) over segmented receptors. Returns 1 if the blob has at
 * least camera.min_blob receptors, 0 if it is not seen. */
int sim_retina_blob(const sim_retina_t *r, int cls, sim_blob_t *out);

/* Image coordinates of a world point seen from head_mm at (pan, tilt); -1 if behind. */
int sim_retina_project(double ixy[2], const double head_mm[3], double pan_rad, double tilt_rad,
                       const double xyz_mm[3]);

#endif
