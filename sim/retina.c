/* retina.c: log-polar receptor layout, the reference renderer (ray casting with ODE rays),
 * colour segmentation. The analytic renderer is sim/retina_analytic.c. */
#include "sim/retina.h"

#include <math.h>
#include <string.h>

#include "sim/retina_internal.h"

#define MM 0.001
#define DEG 0.017453292519943295
#define PI2 6.28318530717958648

const float sim_retina_colours[5][3] = {
    {0.05f, 0.05f, 0.10f}, /* none */
    {0.80f, 0.75f, 0.60f}, /* table: beige */
    {0.50f, 0.50f, 0.50f}, /* grey */
    {0.15f, 0.75f, 0.20f}, /* green */
    {0.85f, 0.12f, 0.10f}, /* red */
};
#define COLOURS sim_retina_colours

static int g_default_renderer = SIM_RETINA_ANALYTIC;

void sim_retina_set_default_renderer(int renderer)
{
    g_default_renderer = renderer == SIM_RETINA_ODE ? SIM_RETINA_ODE : SIM_RETINA_ANALYTIC;
}

int sim_retina_default_renderer(void)
{
    return g_default_renderer;
}

void sim_retina_analytic_setup(sim_retina_t *r); /* sim/retina_analytic.c */

int sim_retina_init(sim_retina_t *r, const sim_plant_t *p)
{
    memset(r, 0, sizeof *r);
    int R = p->rings, S = p->sectors, F = p->fovea_rings;
    if (R * S > SIM_RETINA_MAX || F >= R)
        return -1;
    r->n = R * S;
    r->rings = R;
    r->sectors = S;
    r->classes = SIM_RETINA_ALL;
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
        if (ring < 1024) {
            r->ring_ecc[ring] = (float)atan(tr);
            r->ring_cos[ring] = cos((double)r->ring_ecc[ring]);
            r->ring_sin[ring] = sin((double)r->ring_ecc[ring]);
        }
        for (int s = 0; s < S; s++, i++) {
            double phi = dphi * (s + 0.5 * (1 + (ring & 1)));
            r->ix[i] = (float)(tr * cos(phi));
            r->iy[i] = (float)(tr * sin(phi));
            r->w[i] = (float)area;
            /* the receptor map: its ray in the camera frame */
            double x = r->ix[i], y = r->iy[i], nn = sqrt(x * x + y * y + 1.0);
            r->cx[i] = x / nn;
            r->cy[i] = y / nn;
            r->cz[i] = 1.0 / nn;
        }
    }
    r->renderer = g_default_renderer;
    sim_retina_analytic_setup(r);
    r->ray = dCreateRay(0, SIM_RETINA_RAY_M);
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

void sim_retina_view(sim_retina_view_t *v, const double head_mm[3], double pan_rad,
                     double tilt_rad)
{
    sim_retina_basis(v->f, v->rt, v->u, pan_rad, tilt_rad);
    for (int k = 0; k < 3; k++)
        v->o[k] = head_mm[k] * MM;
}

/* Bounding spheres of the scene's geoms (from their AABBs), for a cheap reject per ray. */
void sim_retina_cull_spheres(const sim_scene_t *scene, double sc[][3], double sr[])
{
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
}

/* The reference's ray of receptor i: its unit direction d (world frame). */
void sim_retina_ref_dir(double d[3], const sim_retina_t *r, const sim_retina_view_t *v, int i)
{
    for (int k = 0; k < 3; k++)
        d[k] = v->f[k] + r->ix[i] * v->rt[k] + r->iy[i] * v->u[k];
    double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int k = 0; k < 3; k++)
        d[k] /= dn;
}

/* One ray from o along d against the table and the scene: first hit's class, classes met. */
static int ray_ode(sim_retina_t *r, const sim_scene_t *scene, const double o[3],
                   const double d[3], double sc[][3], const double sr[], uint8_t *meets_out)
{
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
    *meets_out = meets;
    return cls;
}

int sim_retina_ray_ode(sim_retina_t *r, const sim_scene_t *scene, const sim_retina_view_t *v,
                       int i, double sc[][3], const double sr[], uint8_t *meets)
{
    double d[3];
    sim_retina_ref_dir(d, r, v, i);
    return ray_ode(r, scene, v->o, d, sc, sr, meets);
}

void sim_retina_noisy_rgb(float out[3], int cls, double pixel_noise, sim_rng_t *rng)
{
    for (int k = 0; k < 3; k++) {
        double v = COLOURS[cls][k];
        v += pixel_noise * sim_rng_normal(rng);
        out[k] = (float)(v < 0 ? 0 : (v > 1 ? 1 : v));
    }
}

void sim_retina_render(sim_retina_t *r, const sim_scene_t *scene, const double head_mm[3],
                       double pan_rad, double tilt_rad, sim_rng_t *rng, unsigned classes)
{
    if (r->renderer == SIM_RETINA_ODE)
        sim_retina_render_ode(r, scene, head_mm, pan_rad, tilt_rad, rng);
    else
        sim_retina_render_analytic(r, scene, head_mm, pan_rad, tilt_rad, rng, classes);
}

void sim_retina_render_ode(sim_retina_t *r, const sim_scene_t *scene, const double head_mm[3],
                           double pan_rad, double tilt_rad, sim_rng_t *rng)
{
    sim_retina_view_t v;
    sim_retina_view(&v, head_mm, pan_rad, tilt_rad);
    double sc[SIM_SCENE_MAX][3], sr[SIM_SCENE_MAX];
    sim_retina_cull_spheres(scene, sc, sr);
    int noisy = rng && r->pixel_noise > 0;
    if (noisy)
        r->rng0 = *rng;
    r->noisy = noisy;
    for (int i = 0; i < r->n; i++) {
        double d[3];
        sim_retina_ref_dir(d, r, &v, i);
        uint8_t meets;
        int cls = ray_ode(r, scene, v.o, d, sc, sr, &meets);
        r->cls[i] = (uint8_t)cls;
        r->meets[i] = meets;
        if (noisy)
            sim_retina_noisy_rgb(r->rgb[i], cls, r->pixel_noise, rng);
        else
            memcpy(r->rgb[i], COLOURS[cls], sizeof r->rgb[i]);
        r->seg[i] = sim_retina_segment(r->rgb[i]);
    }
    r->classes = SIM_RETINA_ALL;
    r->frames++;
}

void sim_retina_rgb(const sim_retina_t *r, int i, float rgb[3])
{
    if (r->renderer == SIM_RETINA_ODE || i < 0 || i >= r->n) {
        memcpy(rgb, r->rgb[i < 0 || i >= r->n ? 0 : i], 3 * sizeof(float));
        return;
    }
    int cls = r->cls[i];
    if (!r->noisy) {
        memcpy(rgb, COLOURS[cls], 3 * sizeof(float));
        return;
    }
    /* the colour noise given the segmentation: rejection from a stream of this receptor's */
    sim_rng_t g;
    sim_rng_seed(&g, r->rng0.s[0] ^ r->rng0.s[2] ^ (0x9E3779B97F4A7C15ull * (uint64_t)(unsigned)(i + 1)));
    for (long k = 0; k < 1000000; k++) {
        sim_retina_noisy_rgb(rgb, cls, r->pixel_noise, &g);
        if (sim_retina_segment(rgb) == r->seg[i])
            return;
    }
    int c = r->seg[i] & (1u << SIM_CLS_GREEN) ? SIM_CLS_GREEN
            : r->seg[i] & (1u << SIM_CLS_RED) ? SIM_CLS_RED
                                               : cls;
    memcpy(rgb, COLOURS[c], 3 * sizeof(float));
}

/* Phi(z), the standard normal distribution function. */
static double norm_cdf(double z)
{
    return 0.5 * erfc(-z / sqrt(2.0));
}

/* P(colour cls is segmented as test class t): c_b > 0.45, c_b - c_o1 > 0.3, c_b - c_o2 > 0.3
 * (is_cls) with c_k = clamp(col_k + sigma N_k): given c_b = x in (0.45, 1], each other channel
 * passes with Phi((x - 0.3 - col_o) / sigma) (x - 0.3 lies in (0, 1), where the clamp does not
 * change the comparison); c_b has a density on (0, 1) and a mass at 1. */
static double p_is_cls(const float col[3], int b, int o1, int o2, double sigma)
{
    double lo = (double)0.45f, th = (double)0.3f;
    double a = fmax(lo, (double)col[b] - 12 * sigma), z = fmin(1.0, (double)col[b] + 12 * sigma);
    double p = 0;
    if (a < z) {
        const int n = 4096;
        double h = (z - a) / n, sum = 0;
        for (int k = 0; k <= n; k++) {
            double x = a + h * k, u = (x - col[b]) / sigma;
            double f = exp(-0.5 * u * u) / (sigma * 2.5066282746310002) *
                       norm_cdf((x - th - col[o1]) / sigma) * norm_cdf((x - th - col[o2]) / sigma);
            sum += f * (k == 0 || k == n ? 1 : (k & 1) ? 4 : 2);
        }
        p = sum * h / 3;
    }
    p += (1 - norm_cdf((1.0 - col[b]) / sigma)) * norm_cdf((1.0 - th - col[o1]) / sigma) *
         norm_cdf((1.0 - th - col[o2]) / sigma);
    return p;
}

void sim_retina_noise_p(double p[3], int cls, double pixel_noise)
{
    const float *col = COLOURS[cls < 0 || cls > 4 ? 0 : cls];
    if (!(pixel_noise > 0)) {
        uint8_t s = sim_retina_segment(col);
        p[0] = s ? 0 : 1;
        p[1] = s & (1u << SIM_CLS_GREEN) ? 1 : 0;
        p[2] = s & (1u << SIM_CLS_RED) ? 1 : 0;
        return;
    }
    p[1] = p_is_cls(col, 1, 0, 2, pixel_noise); /* green: channel 1 bright */
    p[2] = p_is_cls(col, 0, 1, 2, pixel_noise); /* red: channel 0 */
    p[0] = fmax(0.0, 1.0 - p[1] - p[2]);        /* the two are exclusive */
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

uint8_t sim_retina_segment(const float c[3])
{
    return (uint8_t)((is_cls(c, SIM_CLS_GREEN) << SIM_CLS_GREEN) |
                     (is_cls(c, SIM_CLS_RED) << SIM_CLS_RED));
}

int sim_retina_blob(const sim_retina_t *r, int cls, sim_blob_t *out)
{
    if (cls < 0 || cls > 4 || !((r->classes >> cls) & 1u)) {
        memset(out, 0, sizeof *out);
        return -1;
    }
    double sw = 0, sx = 0, sy = 0;
    int n = 0, meets = 0, seen_true = 0;
    /* 8 receptors at a time while none of them meets the class or is segmented as it */
    const uint64_t bits8 = cls >= 0 && cls < 8 ? 0x0101010101010101ull * (1u << cls) : 0u;
    for (int i = 0; i < r->n; i++) {
        if ((i & 7) == 0 && i + 8 <= r->n) {
            uint64_t a, b;
            memcpy(&a, &r->meets[i], 8);
            memcpy(&b, &r->seg[i], 8);
            if (!((a | b) & bits8)) {
                i += 7;
                continue;
            }
        }
        if (r->meets[i] & (1u << cls)) {
            meets++;
            if (r->cls[i] == cls)
                seen_true++;
        }
        if (!(r->seg[i] & (1u << cls)))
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
