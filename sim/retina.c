/* retina.c: log-polar receptor layout, ray casting with ODE rays, colour segmentation. */
#include "sim/retina.h"

#include <math.h>
#include <string.h>

#define MM 0.001
#define DEG 0.017453292519943295
#define PI2 6.28318530717958648

static const float COLOURS[5][3] = {
    {0.05f, 0.05f, 0.10f}, /* none */
    {0.80f, 0.75f, 0.60f}, /* table: beige */
    {0.50f, 0.50f, 0.50f}, /* grey */
    {0.15f, 0.75f, 0.20f}, /* green */
    {0.85f, 0.12f, 0.10f}, /* red */
};

int sim_retina_init(sim_retina_t *r, const sim_plant_t *p)
{
    memset(r, 0, sizeof *r);
    int R = p->rings, S = p->sectors, F = p->fovea_rings;
    if (R * S > SIM_RETINA_MAX || F >= R)
        return -1;
    r->n = R * S;
    r->rings = R;
    r->sectors = S;
    r->pixel_noise = p->pixel_noise;
    r->min_blob = p->min_blob;
    double rf = 0.5 * p->fovea_deg * DEG, rmax = 0.5 * p->fov_deg * DEG;
    double k = pow(rmax / rf, 1.0 / (R - F));
    int i = 0;
    for (int ring = 0; ring < R; ring++) {
        double b0, b1; /* ring boundaries (angle from the axis) */
        if (ring < F) {
            b0 = rf * ring / F;
            b1 = rf * (ring + 1) / F;
        } else {
            b0 = rf * pow(k, ring - F);
            b1 = b0 * k;
        }
        double rho = ring < F ? 0.5 * (b0 + b1) : sqrt(b0 * b1);
        double t0 = tan(b0), t1 = tan(b1), tr = tan(rho);
        double dphi = PI2 / S;
        double area = 0.5 * (t1 * t1 - t0 * t0) * dphi;
        for (int s = 0; s < S; s++, i++) {
            double phi = dphi * (s + 0.5 * (1 + (ring & 1)));
            r->ix[i] = (float)(tr * cos(phi));
            r->iy[i] = (float)(tr * sin(phi));
            r->w[i] = (float)area;
        }
    }
    r->ray = dCreateRay(0, 10.0);
    return 0;
}

void sim_retina_free(sim_retina_t *r)
{
    if (r->ray)
        dGeomDestroy(r->ray);
    r->ray = 0;
}

void sim_retina_basis(double fwd[3], double right[3], double up[3], double pan_rad,
                      double tilt_rad)
{
    double cp = cos(pan_rad), sp = sin(pan_rad), ct = cos(tilt_rad), st = sin(tilt_rad);
    fwd[0] = ct * cp;
    fwd[1] = ct * sp;
    fwd[2] = st;
    right[0] = sp; /* minus the left vector (-sin pan, cos pan, 0) */
    right[1] = -cp;
    right[2] = 0;
    /* up = fwd x left */
    up[0] = -st * cp;
    up[1] = -st * sp;
    up[2] = ct;
}

int sim_retina_project(double ixy[2], const double head_mm[3], double pan_rad, double tilt_rad,
                       const double xyz_mm[3])
{
    double f[3], rt[3], u[3], v[3];
    sim_retina_basis(f, rt, u, pan_rad, tilt_rad);
    for (int i = 0; i < 3; i++)
        v[i] = xyz_mm[i] - head_mm[i];
    double z = v[0] * f[0] + v[1] * f[1] + v[2] * f[2];
    if (z <= 0)
        return -1;
    ixy[0] = (v[0] * rt[0] + v[1] * rt[1] + v[2] * rt[2]) / z;
    ixy[1] = (v[0] * u[0] + v[1] * u[1] + v[2] * u[2]) / z;
    return 0;
}

void sim_retina_render(sim_retina_t *r, const sim_scene_t *scene, const double head_mm[3],
                       double pan_rad, double tilt_rad, sim_rng_t *rng)
{
    double f[3], rt[3], u[3];
    sim_retina_basis(f, rt, u, pan_rad, tilt_rad);
    double o[3] = {head_mm[0] * MM, head_mm[1] * MM, head_mm[2] * MM};
    /* bounding spheres of the scene's geoms, for a cheap reject per ray */
    double sc[SIM_SCENE_MAX][3], sr[SIM_SCENE_MAX];
    for (int g = 0; g < scene->n; g++) {
        dReal aabb[6];
        dGeomGetAABB(scene->obj[g].geom, aabb);
        double ext = 0;
        for (int i = 0; i < 3; i++) {
            sc[g][i] = 0.5 * (aabb[2 * i] + aabb[2 * i + 1]);
            double e = 0.5 * (aabb[2 * i + 1] - aabb[2 * i]);
            ext += e * e;
        }
        sr[g] = sqrt(ext);
    }
    for (int i = 0; i < r->n; i++) {
        double d[3];
        for (int k = 0; k < 3; k++)
            d[k] = f[k] + r->ix[i] * rt[k] + r->iy[i] * u[k];
        double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; k++)
            d[k] /= dn;
        double best = 1e30;
        int cls = SIM_CLS_NONE;
        uint8_t meets = 0;
        if (d[2] < 0) {
            best = -o[2] / d[2];
            cls = SIM_CLS_TABLE;
            meets |= 1u << SIM_CLS_TABLE;
        }
        int ray_set = 0;
        for (int g = 0; g < scene->n; g++) {
            double w[3] = {sc[g][0] - o[0], sc[g][1] - o[1], sc[g][2] - o[2]};
            double along = w[0] * d[0] + w[1] * d[1] + w[2] * d[2];
            double perp2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - along * along;
            if (along + sr[g] < 0 || perp2 > sr[g] * sr[g])
                continue;
            if (!ray_set) {
                dGeomRaySet(r->ray, o[0], o[1], o[2], d[0], d[1], d[2]);
                ray_set = 1;
            }
            dContactGeom c;
            r->rays++;
            if (dCollide(r->ray, scene->obj[g].geom, 1, &c, sizeof c) > 0) {
                meets |= (uint8_t)(1u << scene->obj[g].cls);
                if (c.depth < best) {
                    best = c.depth;
                    cls = scene->obj[g].cls;
                }
            }
        }
        r->cls[i] = (uint8_t)cls;
        r->meets[i] = meets;
        for (int k = 0; k < 3; k++) {
            double v = COLOURS[cls][k];
            if (rng && r->pixel_noise > 0)
                v += r->pixel_noise * sim_rng_normal(rng);
            r->rgb[i][k] = (float)(v < 0 ? 0 : (v > 1 ? 1 : v));
        }
    }
    r->frames++;
}

/* Colour segmentation: a receptor is green (red) when that channel is bright and clearly
 * above both others. */
static int is_cls(const float *c, int cls)
{
    if (cls == SIM_CLS_GREEN)
        return c[1] > 0.45f && c[1] - c[0] > 0.3f && c[1] - c[2] > 0.3f;
    if (cls == SIM_CLS_RED)
        return c[0] > 0.45f && c[0] - c[1] > 0.3f && c[0] - c[2] > 0.3f;
    return 0;
}

int sim_retina_blob(const sim_retina_t *r, int cls, sim_blob_t *out)
{
    double sw = 0, sx = 0, sy = 0;
    int n = 0, meets = 0, seen_true = 0;
    for (int i = 0; i < r->n; i++) {
        if (r->meets[i] & (1u << cls)) {
            meets++;
            if (r->cls[i] == cls)
                seen_true++;
        }
        if (!is_cls(r->rgb[i], cls))
            continue;
        n++;
        sw += r->w[i];
        sx += (double)r->w[i] * r->ix[i];
        sy += (double)r->w[i] * r->iy[i];
    }
    memset(out, 0, sizeof *out);
    out->count = n;
    out->area = sw;
    out->confidence = meets > 0 ? (double)seen_true / meets : 0;
    if (n < r->min_blob || sw <= 0)
        return 0;
    out->x = sx / sw;
    out->y = sy / sw;
    return 1;
}
