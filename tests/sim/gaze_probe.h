/* gaze_probe.h: sim/head.c's gaze control alone on points of the table (issue 18 part 3), for
 * tests/sim/test_head.c and tools/bench/bench_gaze.c. The head steps at the plant's dt, the
 * camera at camera.rate_hz; a point is seen where sim_retina_project puts it when it lies inside
 * the field of view, with the centre of gravity's noise of a log-polar retina (s.d.
 * GAZE_PROBE_NOISE0 + GAZE_PROBE_NOISE_K |r| in image units). Simulated time only: a verdict
 * never depends on the machine's speed. Static functions: include it in one file. */
#ifndef TESTS_SIM_GAZE_PROBE_H
#define TESTS_SIM_GAZE_PROBE_H

#include <math.h>
#include <string.h>

#include "sim/head.h"
#include "sim/plant.h"
#include "sim/retina.h"
#include "sim/rng.h"

#define GAZE_PROBE_NOISE0 0.0009  /* centroid noise at the fovea (image units, ~0.05 deg) */
#define GAZE_PROBE_NOISE_K 0.01   /* and its growth with eccentricity */
#define GAZE_PROBE_DEG 0.017453292519943295

typedef struct {
    sim_plant_t p;
    sim_head_t h;
    sim_rng_t rng;
    double t_s;
    long steps;
} gaze_probe_t;

/* One gaze request's outcome. */
typedef struct {
    int fixated;            /* a fixation was published before the timeout */
    double err_deg;         /* its angle to the point (ground truth), deg */
    unsigned long saccades; /* saccades the request took */
    double first_land_deg;  /* residual after its first saccade (-1: none landed) */
    double time_s;          /* simulated seconds to the fixation (or the timeout) */
} gaze_probe_look_t;

/* A probe on plant p (copied) with the head at rest, rng seeded with seed. */
static void gaze_probe_init(gaze_probe_t *s, const sim_plant_t *p, uint32_t seed)
{
    memset(s, 0, sizeof *s);
    s->p = *p;
    sim_head_init(&s->h, &s->p);
    sim_rng_seed(&s->rng, seed);
}

/* A random point of the training workspace (target.train_r_mm, target.train_angle_rad) on the
 * table at target.height_mm that the head's joints can point at (1 deg inside their ranges). */
static void gaze_probe_point(gaze_probe_t *s, double xyz[3])
{
    const sim_plant_t *p = &s->p;
    double m = GAZE_PROBE_DEG, pan, tilt;
    do {
        double r = sim_rng_range(&s->rng, p->train_r_mm[0], p->train_r_mm[1]);
        double a = sim_rng_range(&s->rng, p->train_angle_rad[0], p->train_angle_rad[1]);
        xyz[0] = r * cos(a);
        xyz[1] = r * sin(a);
        xyz[2] = p->target_height_mm;
        sim_head_angles(&pan, &tilt, p, xyz);
    } while (pan < p->pan_range_rad[0] + m || pan > p->pan_range_rad[1] - m ||
             tilt < p->tilt_range_rad[0] + m || tilt > p->tilt_range_rad[1] - m);
}

/* Angle between the optical axis at (pan, tilt) and the direction to xyz (deg). */
static double gaze_probe_error_deg(const sim_plant_t *p, double pan, double tilt,
                                   const double xyz[3])
{
    double pt, tt;
    sim_head_angles(&pt, &tt, p, xyz);
    double c = cos(tilt) * cos(tt) * cos(pan - pt) + sin(tilt) * sin(tt);
    return acos(c > 1 ? 1 : (c < -1 ? -1 : c)) / GAZE_PROBE_DEG;
}

/* One gaze request for the point xyz (a seek, kind TARGET), run to its fixation or timeout. */
static gaze_probe_look_t gaze_probe_look(gaze_probe_t *s, const double xyz[3])
{
    gaze_probe_look_t o = {0, -1, 0, -1, 0};
    sim_head_t *h = &s->h;
    int every = (int)lround(1.0 / (s->p.camera_rate_hz * s->p.dt_s));
    if (every < 1)
        every = 1;
    unsigned long sac0 = h->saccades, land0 = h->landings;
    double t0 = s->t_s, half = 0.5 * s->p.fov_deg * GAZE_PROBE_DEG;
    sim_head_look(h, SIM_CLS_GREEN, 0, 0, s->t_s);
    while (h->mode != SIM_HEAD_IDLE) {
        sim_head_step(h, s->p.dt_s);
        s->steps++;
        s->t_s += s->p.dt_s;
        if (s->steps % every)
            continue;
        double ixy[2];
        sim_blob_t b, *bp = NULL;
        if (sim_retina_project(ixy, s->p.head_mm, h->q[0], h->q[1], xyz) == 0 &&
            atan(sqrt(ixy[0] * ixy[0] + ixy[1] * ixy[1])) < half) {
            double sd = GAZE_PROBE_NOISE0 + GAZE_PROBE_NOISE_K * sqrt(ixy[0] * ixy[0] +
                                                                      ixy[1] * ixy[1]);
            memset(&b, 0, sizeof b);
            b.count = 10;
            b.confidence = 1;
            b.x = ixy[0] + sd * sim_rng_normal(&s->rng);
            b.y = ixy[1] + sd * sim_rng_normal(&s->rng);
            bp = &b;
        }
        if (sim_head_frame(h, bp, s->t_s)) {
            o.fixated = 1;
            o.err_deg = gaze_probe_error_deg(&s->p, h->q[0], h->q[1], xyz);
        }
        if (o.first_land_deg < 0 && h->landings > land0)
            o.first_land_deg = h->land_err_deg;
    }
    o.saccades = h->saccades - sac0;
    o.time_s = s->t_s - t0;
    return o;
}

#endif
