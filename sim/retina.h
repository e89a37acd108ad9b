/* retina.h: the head's space-variant camera (paper section 3: "about 2000 pixels in a
 * log-polar format"), prefix sim_retina_. camera.rings x camera.sectors receptors: the first
 * camera.fovea_rings rings are spaced linearly inside the fovea, the others geometrically out
 * to the edge of the field of view. Each frame casts one ray per receptor from the head into
 * the scene (green target square, red hand marker, grey links and torso that occlude, the
 * table behind), adds colour noise, segments by colour and gives each colour blob's centre of
 * gravity in image coordinates.
 *
 * Two renderers give the same geometry and the same distribution of segmentations
 * (sim_retina_renderer_t, r->renderer):
 *   SIM_RETINA_ODE       the reference: one ODE ray (dGeomRay + dCollide) per receptor, then
 *                        3 normal deviates per receptor for its colour noise;
 *   SIM_RETINA_ANALYTIC  the default (sim/retina_analytic.c): the receptors' rays are
 *                        precomputed in the camera frame (the receptor map), each frame culls
 *                        them against the scene's bounding spheres and intersects the rest
 *                        with the primitives analytically (ray-box, ray-capsule, ray-cylinder,
 *                        ray-sphere, ray-plane); a ray that grazes an edge or meets two colours
 *                        at the same depth within 1e-9 m is cast with ODE as the reference
 *                        does, so every receptor sees the same class. The colour noise is
 *                        sampled by its distribution: the rare receptors whose segmentation it
 *                        changes are drawn with their class's probability (sim_retina_noise_p),
 *                        and the generator jumps over the reference's draws, so it leaves each
 *                        frame in the reference's state. A frame asked for some colours only
 *                        (sim_retina_render's classes) renders only the receptors near objects
 *                        of those colours, with the same blobs of them.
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

/* Every class (sim_retina_render's classes: the whole frame). */
#define SIM_RETINA_ALL 0x1Fu

/* Which renderer sim_retina_render uses. */
typedef enum {
    SIM_RETINA_ANALYTIC = 0, /* analytic ray-primitive intersection (the default) */
    SIM_RETINA_ODE = 1       /* one ODE ray per receptor (the reference) */
} sim_retina_renderer_t;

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
    int renderer;                         /* sim_retina_renderer_t: set by sim_retina_init to
                                             sim_retina_default_renderer(), may be changed */
    float ix[SIM_RETINA_MAX], iy[SIM_RETINA_MAX];   /* receptor centre, image coordinates */
    float w[SIM_RETINA_MAX];              /* receptor area in the image plane */
    double cx[SIM_RETINA_MAX], cy[SIM_RETINA_MAX], cz[SIM_RETINA_MAX]; /* the receptor map:
                                             unit ray (ix, iy, 1) / norm in the camera frame
                                             (right, up, forward) */
    float rgb[SIM_RETINA_MAX][3];         /* last frame, [0, 1] per channel (the ODE renderer
                                             only; sim_retina_rgb gives it for both) */
    uint8_t cls[SIM_RETINA_MAX];          /* last frame: what each ray hit first (truth) */
    uint8_t meets[SIM_RETINA_MAX];        /* last frame: bit c set if the ray meets class c */
    uint8_t seg[SIM_RETINA_MAX];          /* last frame: bit c set if segmented as colour c */
    double pixel_noise;
    double min_blob;
    uint8_t seg0[5];                      /* per class: segmentation of the noiseless colour */
    double noise_p[5][3];                 /* analytic, per class: P(segmentation = none, green,
                                             red) under the colour noise (sim_retina_noise_p) */
    double noise_flip[5];                 /* per class: P(segmentation != seg0) */
    double noise_q;                       /* the largest noise_flip (the flips' skip rate) */
    double noise_sigma;                   /* the pixel_noise these are for (-1: not yet) */
    float ring_ecc[1024];                 /* eccentricity of each ring's receptors (rad) */
    double ring_cos[1024], ring_sin[1024]; /* cos and sin of ring_ecc (the analytic renderer's
                                             culling per ring) */
    sim_rng_t rng0;                       /* the generator at the last frame's start */
    int noisy;                            /* the last frame drew colour noise from rng0 */
    dGeomID ray;
    unsigned long frames, rays;           /* frames rendered; ODE ray-geom collisions made */
    unsigned long fallback_rays;          /* analytic: rays handed to ODE (edges, ties) */
    unsigned long noise_flips;            /* analytic: receptors whose segmentation the noise
                                             changed */
    unsigned classes;                     /* last frame: the classes (bit c: class c) whose
                                             blobs it holds (SIM_RETINA_ALL: every receptor
                                             rendered) */
    unsigned long skipped_rays;           /* analytic: receptors frames limited to some
                                             classes did not render */
    unsigned long late_rays;              /* analytic: skipped receptors rendered after all
                                             (flip candidates) */
} sim_retina_t;

/* Lay out the receptors from the plant's [camera] section. 0, or -1 if there are too many. */
int sim_retina_init(sim_retina_t *r, const sim_plant_t *p);

/* Free the ray geom. */
void sim_retina_free(sim_retina_t *r);

/* Camera basis at (pan, tilt): forward, right and up unit vectors (world frame). */
void sim_retina_basis(double fwd[3], double right[3], double up[3], double pan_rad,
                      double tilt_rad);

/* The renderer sim_retina_init gives a new retina (process-wide; SIM_RETINA_ANALYTIC unless
 * changed): for benchmarks and tests that compare both renderers through whole worlds. */
void sim_retina_set_default_renderer(int renderer);
int sim_retina_default_renderer(void);

/* Render one frame from head_mm at (pan, tilt) with r->renderer: one ray per receptor, first
 * hit wins; colour noise from rng (may be NULL: none). classes (bit c: class c; SIM_RETINA_ALL:
 * the whole frame) are the colours whose blobs will be asked of this frame (sim_retina_blob):
 * the analytic renderer then renders only the receptors whose rays may meet an object of those
 * classes, and the flip candidates of the colour noise, so that these blobs, and the generator's
 * state after the frame, are those of the whole frame; the other receptors read as sky. The
 * reference renders every receptor whatever classes says. */
void sim_retina_render(sim_retina_t *r, const sim_scene_t *scene, const double head_mm[3],
                       double pan_rad, double tilt_rad, sim_rng_t *rng, unsigned classes);

/* The reference renderer: one ODE ray per receptor (dGeomRay + dCollide), then the colour
 * noise of every receptor: rgb_k = clamp(colour_k + pixel_noise N(0, 1)). */
void sim_retina_render_ode(sim_retina_t *r, const sim_scene_t *scene, const double head_mm[3],
                           double pan_rad, double tilt_rad, sim_rng_t *rng);

/* The analytic renderer (sim/retina_analytic.c): the same classes and classes met as
 * sim_retina_render_ode, receptor by receptor, by ray-primitive intersection of the receptor map
 * (the reference's ray for edge and tie cases); the same distribution of segmentations under the
 * colour noise, not the same draws: each receptor keeps its class's noiseless segmentation
 * unless a flip, sampled with the class's probability (noise_flip) from a stream seeded by the
 * generator's state at the frame's start, changes it; the generator is then advanced by the
 * reference's 6 draws per receptor at once (a precomputed jump), so it leaves the frame in the
 * reference's state. classes: as sim_retina_render's (a receptor is skipped when the culling
 * finds no object of those classes near its ray: every other receptor and every blob of those
 * classes is the whole frame's, bit for bit). */
void sim_retina_render_analytic(sim_retina_t *r, const sim_scene_t *scene,
                                const double head_mm[3], double pan_rad, double tilt_rad,
                                sim_rng_t *rng, unsigned classes);

/* Colour of receptor i in the last frame. The reference's, as drawn; the analytic renderer's,
 * drawn from the colour noise conditioned on the receptor's segmentation (rejection from a
 * stream of its own: the same distribution as the reference's colours of that segmentation;
 * after 10^6 rejections, the noiseless colour of a class segmented that way). */
void sim_retina_rgb(const sim_retina_t *r, int i, float rgb[3]);

/* Segment the last frame for colour cls (SIM_CLS_GREEN or SIM_CLS_RED) and compute its blob:
 * centroid x = sum(w_i x_i) / sum(w_i) over segmented receptors. Returns 1 if the blob has at
 * least camera.min_blob receptors, 0 if it is not seen, -1 (and *out zeroed) if the frame was
 * rendered without class cls (sim_retina_render's classes). */
int sim_retina_blob(const sim_retina_t *r, int cls, sim_blob_t *out);

/* P(segmentation = none, green, red) of a receptor of class cls under colour noise
 * pixel_noise: rgb_k = clamp(colour_k + pixel_noise N(0, 1)), independent per channel, then
 * sim_retina_segment's tests. One-dimensional integrals over the tested bright channel
 * (Simpson's rule, 4096 intervals over +-12 sigma, the clamp's mass at 1 added): to ~1e-12,
 * the float rounding of the tests aside. */
void sim_retina_noise_p(double p[3], int cls, double pixel_noise);

/* Image coordinates of a world point seen from head_mm at (pan, tilt); -1 if behind. */
int sim_retina_project(double ixy[2], const double head_mm[3], double pan_rad, double tilt_rad,
                       const double xyz_mm[3]);

#endif
