/* render.c: one ray per pixel into an analytic scene (plane, boxes, cylinder, capsules). */
#include "sim/render.h"

#include <math.h>
#include <string.h>

#include "sim/retina.h"

#define DEG 0.017453292519943295

/* Albedo per sim_render_cls_t: the retina's colours (sim/retina.c). */
static const double ALBEDO[5][3] = {
    {0.05, 0.05, 0.10}, /* sky: dark */
    {0.80, 0.75, 0.60}, /* table: beige */
    {0.50, 0.50, 0.50}, /* grey */
    {0.15, 0.75, 0.20}, /* green */
    {0.85, 0.12, 0.10}, /* red */
};

void sim_render_intr_default(sim_render_intr_t *in)
{
    (void)sim_render_intr_fov(in, 640, 480, 60.0);
}

int sim_render_intr_fov(sim_render_intr_t *in, int width, int height, double hfov_deg)
{
    if (width < 1 || width > 4096 || height < 1 || height > 4096 || !(hfov_deg >= 1) ||
        !(hfov_deg <= 170))
        return -1;
    in->width = width;
    in->height = height;
    in->fx = in->fy = 0.5 * width / tan(0.5 * hfov_deg * DEG);
    in->cx = 0.5 * width;
    in->cy = 0.5 * height;
    return 0;
}

void sim_render_light_default(sim_render_light_t *l)
{
    memset(l, 0, sizeof *l);
    l->gain = 1.0;
    l->ambient = 0.55;
    l->diffuse = 0.45;
    l->light_dir[0] = -0.3;
    l->light_dir[1] = 0.2;
    l->light_dir[2] = 1.0;
    l->noise = 0.02;
}

static void box_set(double mn[3], double mx[3], double x0, double y0, double x1, double y1,
                    double z1)
{
    mn[0] = x0 < x1 ? x0 : x1;
    mx[0] = x0 < x1 ? x1 : x0;
    mn[1] = y0 < y1 ? y0 : y1;
    mx[1] = y0 < y1 ? y1 : y0;
    mn[2] = 0;
    mx[2] = z1;
}

void sim_render_scene_from_plant(sim_render_scene_t *s, const sim_plant_t *p,
                                 const double q_rad[DR_N_JOINTS], const double *target_mm)
{
    memset(s, 0, sizeof *s);
    double hand[2], elbow[2];
    sim_plant_fk(hand, elbow, p, q_rad);
    double z = p->link_z_mm;
    /* links: shoulder -> elbow, elbow -> tip minus the marker (sim/arm.c link_span) */
    double len1 = p->link_mm[1];
    double tip = len1 - (p->marker_radius_mm + p->link_radius_mm);
    if (tip < 0.2 * len1)
        tip = 0.2 * len1;
    double ux = (hand[0] - elbow[0]) / len1, uy = (hand[1] - elbow[1]) / len1;
    double pts[DR_N_JOINTS][2][2] = {
        {{0, 0}, {elbow[0], elbow[1]}},
        {{elbow[0], elbow[1]}, {elbow[0] + tip * ux, elbow[1] + tip * uy}}};
    for (int j = 0; j < DR_N_JOINTS; j++) {
        s->link_p0[j][0] = pts[j][0][0];
        s->link_p0[j][1] = pts[j][0][1];
        s->link_p0[j][2] = z;
        s->link_p1[j][0] = pts[j][1][0];
        s->link_p1[j][1] = pts[j][1][1];
        s->link_p1[j][2] = z;
    }
    s->link_radius = p->link_radius_mm;
    s->marker_xy[0] = hand[0];
    s->marker_xy[1] = hand[1];
    s->marker_radius = p->marker_radius_mm;
    s->marker_height = p->marker_height_mm;
    box_set(s->torso_min, s->torso_max, p->body_min_mm[0], p->body_min_mm[1], p->body_max_mm[0],
            p->body_max_mm[1], p->body_height_mm);
    if (target_mm) {
        double h = 0.5 * p->target_mm;
        s->has_target = 1;
        box_set(s->target_min, s->target_max, target_mm[0] - h, target_mm[1] - h,
                target_mm[0] + h, target_mm[1] + h, p->target_height_mm);
    }
}

/* Ray-box (slab method): nearest entry t > 0 and its face normal. */
static int hit_box(double *t, double n[3], const double o[3], const double d[3],
                   const double mn[3], const double mx[3])
{
    double t0 = -1e300, t1 = 1e300;
    int axis = -1;
    double sgn = 0;
    for (int i = 0; i < 3; i++) {
        if (fabs(d[i]) < 1e-12) {
            if (o[i] < mn[i] || o[i] > mx[i])
                return 0;
            continue;
        }
        double a = (mn[i] - o[i]) / d[i], b = (mx[i] - o[i]) / d[i];
        double s = -1;
        if (a > b) {
            double c = a;
            a = b;
            b = c;
            s = 1;
        }
        if (a > t0) {
            t0 = a;
            axis = i;
            sgn = s;
        }
        if (b < t1)
            t1 = b;
    }
    if (t0 > t1 || t0 <= 0 || axis < 0)
        return 0;
    *t = t0;
    n[0] = n[1] = n[2] = 0;
    n[axis] = sgn;
    return 1;
}

/* Ray - vertical cylinder (axis z, centre c, radius r, z in [0, h]): side and top cap. */
static int hit_cyl(double *t, double n[3], const double o[3], const double d[3],
                   const double c[2], double r, double h)
{
    double best = 1e300;
    int got = 0;
    double px = o[0] - c[0], py = o[1] - c[1];
    double a = d[0] * d[0] + d[1] * d[1];
    if (a > 1e-12) {
        double b = px * d[0] + py * d[1], cc = px * px + py * py - r * r;
        double disc = b * b - a * cc;
        if (disc >= 0) {
            double tt = (-b - sqrt(disc)) / a;
            double zz = o[2] + tt * d[2];
            if (tt > 0 && zz >= 0 && zz <= h) {
                best = tt;
                n[0] = (px + tt * d[0]) / r;
                n[1] = (py + tt * d[1]) / r;
                n[2] = 0;
                got = 1;
            }
        }
    }
    if (fabs(d[2]) > 1e-12) {
        double tt = (h - o[2]) / d[2];
        double x = px + tt * d[0], y = py + tt * d[1];
        if (tt > 0 && tt < best && x * x + y * y <= r * r) {
            best = tt;
            n[0] = n[1] = 0;
            n[2] = 1;
            got = 1;
        }
    }
    if (got)
        *t = best;
    return got;
}

/* Ray - capsule (segment a-b, radius r): distance from the ray to the segment, solved as the
 * nearest of the infinite cylinder's entry (clipped to the segment) and the two end spheres. */
static int hit_sphere(double *t, const double o[3], const double d[3], const double c[3],
                      double r)
{
    double m[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
    double b = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
    double cc = m[0] * m[0] + m[1] * m[1] + m[2] * m[2] - r * r;
    double disc = b * b - cc; /* |d| = 1 */
    if (disc < 0)
        return 0;
    double tt = -b - sqrt(disc);
    if (tt <= 0)
        return 0;
    *t = tt;
    return 1;
}

static int hit_capsule(double *t, double n[3], const double o[3], const double d[3],
                       const double a[3], const double b[3], double r)
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double L2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double best = 1e300;
    int got = 0;
    if (L2 > 1e-12) {
        double ao[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
        double dab = d[0] * ab[0] + d[1] * ab[1] + d[2] * ab[2];
        double aoab = ao[0] * ab[0] + ao[1] * ab[1] + ao[2] * ab[2];
        double aod = ao[0] * d[0] + ao[1] * d[1] + ao[2] * d[2];
        double aoao = ao[0] * ao[0] + ao[1] * ao[1] + ao[2] * ao[2];
        double A = L2 - dab * dab, B = L2 * aod - aoab * dab;
        double C = L2 * aoao - aoab * aoab - r * r * L2;
        double disc = B * B - A * C;
        if (A > 1e-12 && disc >= 0) {
            double tt = (-B - sqrt(disc)) / A;
            double s = (aoab + tt * dab) / L2;
            if (tt > 0 && s >= 0 && s <= 1) {
                best = tt;
                got = 1;
            }
        }
    }
    double ts;
    if (hit_sphere(&ts, o, d, a, r) && ts < best) {
        best = ts;
        got = 1;
    }
    if (hit_sphere(&ts, o, d, b, r) && ts < best) {
        best = ts;
        got = 1;
    }
    if (!got)
        return 0;
    *t = best;
    /* normal: from the nearest point of the segment to the hit point */
    double p[3] = {o[0] + best * d[0], o[1] + best * d[1], o[2] + best * d[2]};
    double s = L2 > 1e-12
                   ? ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1] + (p[2] - a[2]) * ab[2]) / L2
                   : 0;
    s = s < 0 ? 0 : (s > 1 ? 1 : s);
    for (int i = 0; i < 3; i++)
        n[i] = (p[i] - (a[i] + s * ab[i])) / r;
    return 1;
}

/* Scene objects in trace order (index into the per-object screen rectangles). */
enum {
    OBJ_TARGET,
    OBJ_TORSO,
    OBJ_OCCLUDER,
    OBJ_MARKER,
    OBJ_LINK0,
    OBJ_N = OBJ_LINK0 + DR_N_JOINTS
};

/* First hit along the unit ray among the objects whose bit is set in cand: class, normal. */
static int trace(double n[3], const sim_render_scene_t *s, const double o[3], const double d[3],
                 unsigned cand)
{
    double best = 1e300, t, nn[3];
    int cls = SIM_RENDER_SKY;
    if (d[2] < -1e-12) {
        best = -o[2] / d[2];
        cls = SIM_RENDER_TABLE;
        n[0] = n[1] = 0;
        n[2] = 1;
    }
#define TAKE(c)                                                                                    \
    do {                                                                                           \
        if (t < best) {                                                                            \
            best = t;                                                                              \
            cls = (c);                                                                             \
            memcpy(n, nn, sizeof nn);                                                              \
        }                                                                                          \
    } while (0)
    if ((cand & (1u << OBJ_TARGET)) && hit_box(&t, nn, o, d, s->target_min, s->target_max))
        TAKE(SIM_RENDER_GREEN);
    if ((cand & (1u << OBJ_TORSO)) && hit_box(&t, nn, o, d, s->torso_min, s->torso_max))
        TAKE(SIM_RENDER_GREY);
    if ((cand & (1u << OBJ_OCCLUDER)) && hit_box(&t, nn, o, d, s->occluder_min, s->occluder_max))
        TAKE(SIM_RENDER_GREY);
    if ((cand & (1u << OBJ_MARKER)) &&
        hit_cyl(&t, nn, o, d, s->marker_xy, s->marker_radius, s->marker_height))
        TAKE(SIM_RENDER_RED);
    for (int j = 0; j < DR_N_JOINTS; j++)
        if ((cand & (1u << (OBJ_LINK0 + j))) &&
            hit_capsule(&t, nn, o, d, s->link_p0[j], s->link_p1[j], s->link_radius))
            TAKE(SIM_RENDER_GREY);
#undef TAKE
    return cls;
}

/* Pixel rectangle [u0, u1] x [v0, v1] that holds an axis-aligned box's image: its 8 corners
 * projected, one pixel of margin; the whole image when a corner is behind the camera. Returns 0
 * when the box is off the image. */
static int box_rect(int r[4], const double mn[3], const double mx[3], const sim_render_intr_t *in,
                    const double f[3], const double rt[3], const double up[3], const double o[3])
{
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (int c = 0; c < 8; c++) {
        double p[3] = {(c & 1) ? mx[0] : mn[0], (c & 2) ? mx[1] : mn[1], (c & 4) ? mx[2] : mn[2]};
        double w[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
        double z = w[0] * f[0] + w[1] * f[1] + w[2] * f[2];
        if (z <= 1e-6) {
            r[0] = 0;
            r[1] = in->width - 1;
            r[2] = 0;
            r[3] = in->height - 1;
            return 1;
        }
        double x = (w[0] * rt[0] + w[1] * rt[1] + w[2] * rt[2]) / z;
        double y = (w[0] * up[0] + w[1] * up[1] + w[2] * up[2]) / z;
        double u = in->cx + in->fx * x - 0.5, v = in->cy - in->fy * y - 0.5;
        u0 = u < u0 ? u : u0;
        u1 = u > u1 ? u : u1;
        v0 = v < v0 ? v : v0;
        v1 = v > v1 ? v : v1;
    }
    if (u1 < -1 || v1 < -1 || u0 > in->width || v0 > in->height)
        return 0;
    r[0] = u0 - 1 < 0 ? 0 : (int)(u0 - 1);
    r[1] = u1 + 1 > in->width - 1 ? in->width - 1 : (int)(u1 + 1);
    r[2] = v0 - 1 < 0 ? 0 : (int)(v0 - 1);
    r[3] = v1 + 1 > in->height - 1 ? in->height - 1 : (int)(v1 + 1);
    return 1;
}

/* Pixel noise: 8192 standard normal deviates drawn from rng each frame are indexed by an
 * xorshift32 seeded from rng, three per pixel (a million Box-Muller draws per 640x480 frame
 * would cost more than the rendering). */
#define NOISE_N 8192u

static uint32_t xs32(uint32_t *x)
{
    uint32_t v = *x;
    v ^= v << 13;
    v ^= v >> 17;
    v ^= v << 5;
    *x = v;
    return v;
}

static uint8_t q8(double v)
{
    v = v < 0 ? 0 : (v > 1 ? 1 : v);
    return (uint8_t)(v * 255.0 + 0.5);
}

int sim_render(uint8_t *rgb, size_t stride, uint8_t *cls, const sim_render_intr_t *in,
               const sim_render_light_t *l, const sim_render_scene_t *s, const double head_mm[3],
               double pan_rad, double tilt_rad, sim_rng_t *rng)
{
    if (in->width < 1 || in->width > 4096 || in->height < 1 || in->height > 4096 ||
        !(in->fx > 0) || !(in->fy > 0) || stride < (size_t)in->width * 3u)
        return -1;
    double f[3], rt[3], up[3];
    sim_retina_basis(f, rt, up, pan_rad, tilt_rad);
    double L[3] = {l->light_dir[0], l->light_dir[1], l->light_dir[2]};
    double ln = sqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
    for (int i = 0; i < 3; i++)
        L[i] = ln > 0 ? L[i] / ln : 0;
    /* each object's pixel rectangle: rays outside it skip the object */
    int rect[OBJ_N][4];
    unsigned live = 0;
    double mn[3], mx[3];
    if (s->has_target && box_rect(rect[OBJ_TARGET], s->target_min, s->target_max, in, f, rt, up,
                                  head_mm))
        live |= 1u << OBJ_TARGET;
    if (box_rect(rect[OBJ_TORSO], s->torso_min, s->torso_max, in, f, rt, up, head_mm))
        live |= 1u << OBJ_TORSO;
    if (s->has_occluder && box_rect(rect[OBJ_OCCLUDER], s->occluder_min, s->occluder_max, in, f,
                                    rt, up, head_mm))
        live |= 1u << OBJ_OCCLUDER;
    mn[0] = s->marker_xy[0] - s->marker_radius;
    mn[1] = s->marker_xy[1] - s->marker_radius;
    mn[2] = 0;
    mx[0] = s->marker_xy[0] + s->marker_radius;
    mx[1] = s->marker_xy[1] + s->marker_radius;
    mx[2] = s->marker_height;
    if (box_rect(rect[OBJ_MARKER], mn, mx, in, f, rt, up, head_mm))
        live |= 1u << OBJ_MARKER;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        for (int i = 0; i < 3; i++) {
            double a = s->link_p0[j][i], b = s->link_p1[j][i];
            mn[i] = (a < b ? a : b) - s->link_radius;
            mx[i] = (a < b ? b : a) + s->link_radius;
        }
        if (box_rect(rect[OBJ_LINK0 + j], mn, mx, in, f, rt, up, head_mm))
            live |= 1u << (OBJ_LINK0 + j);
    }
    float noise[NOISE_N];
    uint32_t xs = 1;
    int noisy = rng && l->noise > 0;
    if (noisy) {
        for (unsigned i = 0; i < NOISE_N; i++)
            noise[i] = (float)(l->noise * sim_rng_normal(rng));
        xs = (uint32_t)(sim_rng_u64(rng) | 1u);
    }
    for (int v = 0; v < in->height; v++) {
        double y = -(v + 0.5 - in->cy) / in->fy;
        uint8_t *row = rgb + (size_t)v * stride;
        unsigned row_cand = 0;
        for (int k = 0; k < OBJ_N; k++)
            if ((live & (1u << k)) && v >= rect[k][2] && v <= rect[k][3])
                row_cand |= 1u << k;
        for (int u = 0; u < in->width; u++) {
            double x = (u + 0.5 - in->cx) / in->fx;
            double d[3];
            for (int k = 0; k < 3; k++)
                d[k] = f[k] + x * rt[k] + y * up[k];
            double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int k = 0; k < 3; k++)
                d[k] /= dn;
            unsigned cand = 0;
            for (int k = 0; row_cand >> k; k++)
                if ((row_cand & (1u << k)) && u >= rect[k][0] && u <= rect[k][1])
                    cand |= 1u << k;
            double n[3] = {0, 0, 1};
            int c = trace(n, s, head_mm, d, cand);
            double nl = n[0] * L[0] + n[1] * L[1] + n[2] * L[2];
            double shade = c == SIM_RENDER_SKY ? 1.0 : l->ambient + l->diffuse * (nl > 0 ? nl : 0);
            for (int k = 0; k < 3; k++) {
                double val = ALBEDO[c][k] * shade * l->gain + l->offset;
                if (noisy)
                    val += noise[xs32(&xs) & (NOISE_N - 1u)];
                row[3 * u + k] = q8(val);
            }
            if (cls)
                cls[(size_t)v * (size_t)in->width + (size_t)u] = (uint8_t)c;
        }
    }
    return 0;
}

int sim_render_project_px(double uv[2], const sim_render_intr_t *in, const double head_mm[3],
                          double pan_rad, double tilt_rad, const double xyz_mm[3])
{
    double ixy[2];
    if (sim_retina_project(ixy, head_mm, pan_rad, tilt_rad, xyz_mm) != 0)
        return -1;
    uv[0] = in->cx + in->fx * ixy[0] - 0.5;
    uv[1] = in->cy - in->fy * ixy[1] - 0.5;
    return 0;
}
