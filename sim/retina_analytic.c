/* retina_analytic.c: the camera's analytic renderer (sim/retina.h, SIM_RETINA_ANALYTIC).
 *
 * Rays: receptor i looks along the precomputed unit ray (cx, cy, cz)[i] of the camera frame;
 * per frame each object of the scene is moved into that frame once (its bounding sphere's
 * centre and the rotation that takes camera-frame rays into the object's frame), then every ray
 * is culled against the bounding spheres and intersected analytically with the few objects it
 * may meet, in the object's frame:
 *   box      slabs: t = max_i min(t_i-, t_i+) <= min_i max(t_i-, t_i+)
 *   capsule  |q_perp(t)| = r on the body (|z| <= l/2), |q(t) -+ l/2 z| = r on the caps
 *   cylinder |q_perp(t)| = r with |z| <= h/2, z = +-h/2 with |q_perp| <= r
 *   sphere   |q(t)| = r;  table: z = 0, t = -o_z / d_z
 * A ray whose hit is within EPS_M of an edge, a silhouette or the ray's end, or whose first
 * hit is within EPS_M of another object's, asks ODE about those objects along the reference's
 * own ray, so that both renderers choose alike where rounding decides (the hand's disc and the
 * target share the height of their tops). A ray starting inside an object, parallel to the
 * table or meeting a geom class not listed is cast entirely the reference's way.
 *
 * Noise: the reference adds N_k = sqrt(-2 ln u_k) cos(2 pi v_k) times pixel_noise to each
 * channel (6 draws per receptor) and segments the clamped colour. Here the segmentation has the
 * same distribution, not the same realisation: a receptor's colour is its class's constant plus
 * independent noise, so the probability of each segmentation outcome per class is a constant of
 * the frame (sim_retina_noise_p); each receptor keeps its class's noiseless segmentation, and
 * the rare flips (at the default pixel_noise 0.05 about 1.4e-4 of the table's receptors, 2.1e-4
 * of the target's: ~0.3 per frame) are sampled by geometric skips. The generator then jumps
 * over the reference's 6 draws per receptor, so everything drawn after a frame (targets,
 * fixation noise) sees the numbers it sees with the reference.
 *
 * A frame limited to some classes (the world asks its head's camera for one colour's blob)
 * renders only the receptors whose culling masks hold an object of those classes, and the
 * skipped receptors that the flips pick as candidates (late_ray: the class decides a flip's
 * probability); the others read as sky. Those classes' blobs and the generator's state are then
 * the whole frame's, bit for bit. */
#include <math.h>
#include <string.h>

#include "sim/retina_internal.h"

#define EPS_M 1e-9 /* edge and tie tolerance (m): far above rounding, far below a receptor */
#define EPS_IMG 1e-7 /* silhouette edge tolerance (image plane, tan units) */

/* The colour noise's per-class probabilities (sim_retina_noise_p) for r->pixel_noise. */
static void noise_setup(sim_retina_t *r)
{
    r->noise_sigma = r->pixel_noise;
    r->noise_q = 0;
    for (int c = 0; c < 5; c++) {
        sim_retina_noise_p(r->noise_p[c], c, r->pixel_noise);
        r->noise_flip[c] = fmax(0.0, 1.0 - r->noise_p[c][sim_retina_outcome(r->seg0[c])]);
        r->noise_q = fmax(r->noise_q, r->noise_flip[c]);
    }
}

/* The generator's jump: xoshiro256** is linear over GF(2)^256, so n of its steps are a 256 x 256
 * bit matrix T^n; held as 64 nibble tables (nibble j of the state selects the XOR of the images
 * of its 4 bits), 32 KB, built once per step count (by squaring, a few ms). */
static struct {
    long steps;
    uint64_t tab[64][16][4];
} g_jump = {-1, {{{0}}}};

/* y = M x for M given by the images col[b] of the unit vectors. */
static void gf2_apply(uint64_t y[4], uint64_t (*col)[4], const uint64_t x[4])
{
    uint64_t t[4] = {0, 0, 0, 0};
    for (int b = 0; b < 256; b++)
        if ((x[b >> 6] >> (b & 63)) & 1u)
            for (int k = 0; k < 4; k++)
                t[k] ^= col[b][k];
    memcpy(y, t, sizeof t);
}

/* out = A B (columns); out may be A or B. */
static void gf2_mul(uint64_t (*out)[4], uint64_t (*A)[4], uint64_t (*B)[4])
{
    static uint64_t t[256][4];
    for (int b = 0; b < 256; b++)
        gf2_apply(t[b], A, B[b]);
    memcpy(out, t, sizeof t);
}

static void jump_build(long steps)
{
    static uint64_t T[256][4], M[256][4];
    for (int b = 0; b < 256; b++) {
        uint64_t s[4] = {0, 0, 0, 0};
        s[b >> 6] = 1ull << (b & 63);
        (void)sim_rng_step(s);
        memcpy(T[b], s, sizeof s);
    }
    memset(M, 0, sizeof M);
    for (int b = 0; b < 256; b++)
        M[b][b >> 6] = 1ull << (b & 63); /* the identity */
    for (long n = steps; n > 0; n >>= 1) {
        if (n & 1)
            gf2_mul(M, T, M);
        if (n > 1)
            gf2_mul(T, T, T);
    }
    for (int j = 0; j < 64; j++)
        for (int v = 0; v < 16; v++) {
            uint64_t x[4] = {0, 0, 0, 0};
            for (int q = 0; q < 4; q++)
                if ((v >> q) & 1)
                    for (int k = 0; k < 4; k++)
                        x[k] ^= M[4 * j + q][k];
            memcpy(g_jump.tab[j][v], x, sizeof x);
        }
    g_jump.steps = steps;
}

/* s <- T^steps s: the same state as that many sim_rng_step calls. */
static void jump_apply(uint64_t s[4], long steps)
{
    if (g_jump.steps != steps)
        jump_build(steps);
    uint64_t y[4] = {0, 0, 0, 0};
    for (int j = 0; j < 64; j++) {
        const uint64_t *t = g_jump.tab[j][(s[j >> 4] >> ((j & 15) * 4)) & 15u];
        y[0] ^= t[0];
        y[1] ^= t[1];
        y[2] ^= t[2];
        y[3] ^= t[3];
    }
    memcpy(s, y, sizeof y);
}

void sim_retina_analytic_setup(sim_retina_t *r);

/* The noiseless segmentation per class; the noise's probabilities (a few ms of integrals) wait
 * for the first noisy frame (noise_sigma -1). */
void sim_retina_analytic_setup(sim_retina_t *r)
{
    for (int c = 0; c < 5; c++)
        r->seg0[c] = sim_retina_segment(sim_retina_colours[c]);
    r->noise_sigma = -1;
}

/* one object moved into the camera frame */
enum { K_BOX, K_CAPSULE, K_CYLINDER, K_SPHERE, K_OTHER };

typedef struct {
    int kind, cls;
    double wc[3], w2;  /* bounding sphere centre minus the head, camera frame; |wc|^2 */
    double rad2;       /* (bounding radius)^2, slightly enlarged */
    double rad;
    double M[3][3];    /* camera-frame ray -> object-frame ray */
    double s[3];       /* the head in the object's frame */
    double h[3];       /* box: half sides */
    double r, hl;      /* capsule/cylinder/sphere radius; half length (capsule, cylinder) */
    double rin2, rout2; /* cylinder: (r -+ 4e-9)^2 (1 -+ 1e-15), squared radii that decide a
                           cap's rim test without its sqrt (EPS_M = 1e-9) */
    dReal p[3], R[12]; /* the geom's position and rotation (ODE's 3x4), as ODE holds them */
    dReal side[3], lz; /* box: ODE's side lengths; cylinder: ODE's length */
    int sil;           /* box: its silhouette below is valid (all corners in front, < the ray) */
    int n_edge;        /* silhouette: convex polygon in the image plane, n_edge edges */
    double ex[8], ey[8], ec[8]; /* edge k: ex x + ey y + ec = signed distance (inside > 0) */
    double bx0, bx1, by0, by1;  /* its bounding rectangle */
} obj_t;

/* result of one intersection: 0 miss, 1 hit at *t, -1 ask ODE */
static int hit_box(const obj_t *b, const double d[3], double *t)
{
    double lo = -1e300, hi = 1e300;
    for (int i = 0; i < 3; i++) {
        double s = b->s[i], h = b->h[i];
        if (fabs(d[i]) < 1e-300) {
            if (fabs(s) > h + EPS_M)
                return 0;
            if (fabs(s) >= h - EPS_M)
                return -1;
            continue;
        }
        double inv = 1.0 / d[i];
        double t1 = (-h - s) * inv, t2 = (h - s) * inv;
        if (t1 > t2) {
            double x = t1;
            t1 = t2;
            t2 = x;
        }
        if (t1 > lo)
            lo = t1;
        if (t2 < hi)
            hi = t2;
    }
    if (lo > hi + EPS_M)
        return 0;
    if (lo >= hi - EPS_M)
        return -1;
    if (hi < -EPS_M)
        return 0;
    if (lo <= EPS_M) /* starts inside or at the surface */
        return -1;
    *t = lo;
    return 1;
}

/* ray from s along d against the sphere |x - c| = rad: first hit or -1 when ambiguous */
static int hit_sphere_at(const double s[3], const double d[3], const double c[3], double rad,
                         double *t)
{
    double q[3] = {s[0] - c[0], s[1] - c[1], s[2] - c[2]};
    double b = q[0] * d[0] + q[1] * d[1] + q[2] * d[2];
    double cc = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - rad * rad;
    double disc = b * b - cc; /* = rad^2 - (distance of the line to c)^2 */
    if (disc < -2 * rad * EPS_M)
        return 0;
    if (disc <= 2 * rad * EPS_M)
        return -1;
    double k = sqrt(disc);
    double t0 = -b - k;
    if (-b + k < -EPS_M)
        return 0;
    if (t0 <= EPS_M)
        return -1;
    *t = t0;
    return 1;
}

/* the infinite cylinder x^2 + y^2 = rad^2 of the object frame: entry t and its z */
static int hit_side(const double s[3], const double d[3], double rad, double *t, double *z)
{
    double A = d[0] * d[0] + d[1] * d[1];
    if (A < 1e-12) /* along the axis: the caller decides by the caps */
        return -2;
    double B = s[0] * d[0] + s[1] * d[1];
    double C = s[0] * s[0] + s[1] * s[1] - rad * rad;
    double disc = B * B - A * C; /* / A = rad^2 - (distance of the line to the axis)^2 */
    if (disc < -2 * rad * EPS_M * A)
        return 0;
    if (disc <= 2 * rad * EPS_M * A)
        return -1;
    double t0 = (-B - sqrt(disc)) / A;
    if (t0 <= EPS_M)
        return -1;
    *t = t0;
    *z = s[2] + t0 * d[2];
    return 1;
}

static int hit_capsule(const obj_t *o, const double d[3], double *t)
{
    double ts, z;
    int k = hit_side(o->s, d, o->r, &ts, &z);
    if (k == 0)
        return 0; /* the capsule lies inside the infinite cylinder */
    if (k < 0)
        return -1;
    if (fabs(z) <= o->hl) {
        *t = ts;
        return 1;
    }
    /* beyond the body: the cap on that side is met first, if at all */
    double c[3] = {0, 0, z > 0 ? o->hl : -o->hl};
    return hit_sphere_at(o->s, d, c, o->r, t);
}

/* The ray misses capsule or cylinder o for sure: it passes its axis's line farther than the
 * radius (the caps lie inside that infinite cylinder too), decided as hit_capsule and
 * hit_cylinder decide it (the same direction in the object's frame, hit_side's own test), so
 * that slow_ray would have found nothing either. */
static inline int axis_missed(const obj_t *o, const double dc[3])
{
    double d0 = o->M[0][0] * dc[0] + o->M[0][1] * dc[1] + o->M[0][2] * dc[2];
    double d1 = o->M[1][0] * dc[0] + o->M[1][1] * dc[1] + o->M[1][2] * dc[2];
    const double *s = o->s;
    double A = d0 * d0 + d1 * d1; /* hit_side's arithmetic, to its miss verdict */
    if (A < 1e-12)
        return 0;
    double B = s[0] * d0 + s[1] * d1;
    double C = s[0] * s[0] + s[1] * s[1] - o->r * o->r;
    double disc = B * B - A * C;
    return disc < -2 * o->r * EPS_M * A;
}

static int hit_cylinder(const obj_t *o, const double d[3], double *t, int *top)
{
    double best = 1e300;
    int any = 0;
    double ts, z;
    int k = hit_side(o->s, d, o->r, &ts, &z);
    if (k == 0)
        return 0; /* the caps lie inside the infinite cylinder too */
    if (k == -1)
        return -1;
    if (k == 1) {
        double e = fabs(z) - o->hl;
        if (fabs(e) <= EPS_M)
            return -1;
        if (e < 0) {
            best = ts;
            any = 1;
        }
        *top = 0;
    }
    if (fabs(d[2]) > 1e-12) {
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            double tc = (sgn * o->hl - o->s[2]) / d[2];
            double x = o->s[0] + tc * d[0], y = o->s[1] + tc * d[1];
            double q = x * x + y * y, e;
            if (q < o->rin2)
                e = -1.0; /* sqrt(q) - r < -3e-9: well inside the rim, as the test below finds */
            else if (q > o->rout2)
                e = 1.0; /* well outside */
            else
                e = sqrt(q) - o->r;
            if (fabs(e) <= EPS_M)
                return -1;
            if (e < 0) {
                if (tc <= EPS_M)
                    return -1;
                if (tc < best) {
                    best = tc;
                    *top = sgn > 0;
                }
                any = 1;
            }
        }
    } else if (k == -2) {
        return -1;
    }
    if (!any)
        return 0;
    *t = best;
    return 1;
}

static int hit_obj(const obj_t *o, const double dc[3], double *t, int *top)
{
    *top = 0;
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = o->M[k][0] * dc[0] + o->M[k][1] * dc[1] + o->M[k][2] * dc[2];
    switch (o->kind) {
    case K_BOX:
        return hit_box(o, d, t);
    case K_CAPSULE:
        return hit_capsule(o, d, t);
    case K_CYLINDER:
        return hit_cylinder(o, d, t, top);
    case K_SPHERE: {
        static const double c0[3] = {0, 0, 0};
        return hit_sphere_at(o->s, d, c0, o->r, t);
    }
    default:
        return -1;
    }
}

/* A box's silhouette from the head: the convex hull of its 8 corners projected on the image
 * plane (x = X / Z, y = Y / Z in the camera frame). A ray meets the box iff its image point is
 * inside: valid when every corner is in front of the head and nearer than the ray's end. */
static void silhouette(obj_t *ob, const dReal *p, const dReal *R, const sim_retina_view_t *v)
{
    double px[8], py[8];
    ob->sil = 0;
    for (int c = 0; c < 8; c++) {
        double l[3] = {c & 1 ? ob->h[0] : -ob->h[0], c & 2 ? ob->h[1] : -ob->h[1],
                       c & 4 ? ob->h[2] : -ob->h[2]};
        double q[3];
        for (int i = 0; i < 3; i++)
            q[i] = p[i] + R[i * 4 + 0] * l[0] + R[i * 4 + 1] * l[1] + R[i * 4 + 2] * l[2] -
                   v->o[i];
        double X = q[0] * v->rt[0] + q[1] * v->rt[1] + q[2] * v->rt[2];
        double Y = q[0] * v->u[0] + q[1] * v->u[1] + q[2] * v->u[2];
        double Z = q[0] * v->f[0] + q[1] * v->f[1] + q[2] * v->f[2];
        if (Z < 1e-3 || q[0] * q[0] + q[1] * q[1] + q[2] * q[2] > 0.8 * SIM_RETINA_RAY_M * 0.8 * SIM_RETINA_RAY_M)
            return;
        px[c] = X / Z;
        py[c] = Y / Z;
    }
    /* the head outside the box (by 1 mm) */
    for (int i = 0; i < 3; i++)
        if (fabs(ob->s[i]) < ob->h[i] + 1e-3) {
            int out = 0;
            for (int k = 0; k < 3; k++)
                out |= fabs(ob->s[k]) > ob->h[k] + 1e-3;
            if (!out)
                return;
        }
    /* Andrew's monotone chain over the 8 points, counter-clockwise */
    int idx[8];
    for (int c = 0; c < 8; c++)
        idx[c] = c;
    for (int a = 1; a < 8; a++) /* sort by x, then y */
        for (int b = a; b > 0; b--) {
            int i0 = idx[b - 1], i1 = idx[b];
            if (px[i0] > px[i1] || (px[i0] == px[i1] && py[i0] > py[i1])) {
                idx[b - 1] = i1;
                idx[b] = i0;
            } else {
                break;
            }
        }
    int hull[16], m = 0;
    for (int pass = 0; pass < 2; pass++) {
        int base = m;
        for (int a = 0; a < 8; a++) {
            int c = idx[pass == 0 ? a : 7 - a];
            while (m >= base + 2) {
                int i0 = hull[m - 2], i1 = hull[m - 1];
                double cr = (px[i1] - px[i0]) * (py[c] - py[i0]) -
                            (py[i1] - py[i0]) * (px[c] - px[i0]);
                if (cr > 0)
                    break;
                m--;
            }
            hull[m++] = c;
        }
        m--; /* the last point starts the other chain */
    }
    if (m < 3 || m > 8)
        return;
    ob->bx0 = ob->by0 = 1e300;
    ob->bx1 = ob->by1 = -1e300;
    for (int k = 0; k < m; k++) {
        int a = hull[k], b = hull[(k + 1) % m];
        double dx = px[b] - px[a], dy = py[b] - py[a], len = sqrt(dx * dx + dy * dy);
        if (!(len > 1e-12))
            return;
        /* inside (left of a->b): (b - a) x (q - a) > 0 */
        ob->ex[k] = -dy / len;
        ob->ey[k] = dx / len;
        ob->ec[k] = (dy * px[a] - dx * py[a]) / len;
        ob->bx0 = fmin(ob->bx0, px[a]);
        ob->bx1 = fmax(ob->bx1, px[a]);
        ob->by0 = fmin(ob->by0, py[a]);
        ob->by1 = fmax(ob->by1, py[a]);
    }
    ob->n_edge = m;
    ob->sil = 1;
}

/* Move object g into the camera frame of view v. */
static void obj_setup(obj_t *ob, const sim_scene_obj_t *so, const sim_retina_view_t *v)
{
    memset(ob, 0, sizeof *ob);
    dGeomID g = so->geom;
    ob->cls = so->cls;
    const dReal *p = dGeomGetPosition(g);
    const dReal *R = dGeomGetRotation(g); /* 3x4 row-major; column j: local axis j */
    double rad;
    switch (dGeomGetClass(g)) {
    case dBoxClass: {
        dVector3 l;
        dGeomBoxGetLengths(g, l);
        ob->kind = K_BOX;
        for (int i = 0; i < 3; i++) {
            ob->h[i] = 0.5 * l[i];
            ob->side[i] = l[i];
        }
        rad = sqrt(ob->h[0] * ob->h[0] + ob->h[1] * ob->h[1] + ob->h[2] * ob->h[2]);
        break;
    }
    case dCapsuleClass: {
        dReal cr, cl;
        dGeomCapsuleGetParams(g, &cr, &cl);
        ob->kind = K_CAPSULE;
        ob->r = cr;
        ob->hl = 0.5 * cl;
        rad = ob->hl + ob->r;
        break;
    }
    case dCylinderClass: {
        dReal cr, cl;
        dGeomCylinderGetParams(g, &cr, &cl);
        ob->kind = K_CYLINDER;
        ob->r = cr;
        ob->hl = 0.5 * cl;
        ob->lz = cl;
        ob->rin2 = ob->r > 4e-9 ? (ob->r - 4e-9) * (ob->r - 4e-9) * (1 - 1e-15) : -1.0;
        ob->rout2 = (ob->r + 4e-9) * (ob->r + 4e-9) * (1 + 1e-15);
        rad = sqrt(ob->r * ob->r + ob->hl * ob->hl);
        break;
    }
    case dSphereClass:
        ob->kind = K_SPHERE;
        ob->r = dGeomSphereGetRadius(g);
        rad = ob->r;
        break;
    default: { /* anything else: the AABB's sphere, and ODE for every ray that meets it */
        dReal aabb[6];
        dGeomGetAABB(g, aabb);
        double c[3], e2 = 0;
        for (int i = 0; i < 3; i++) {
            c[i] = 0.5 * (aabb[2 * i] + aabb[2 * i + 1]);
            double e = 0.5 * (aabb[2 * i + 1] - aabb[2 * i]);
            e2 += e * e;
        }
        ob->kind = K_OTHER;
        double w[3] = {c[0] - v->o[0], c[1] - v->o[1], c[2] - v->o[2]};
        rad = sqrt(e2);
        ob->wc[0] = w[0] * v->rt[0] + w[1] * v->rt[1] + w[2] * v->rt[2];
        ob->wc[1] = w[0] * v->u[0] + w[1] * v->u[1] + w[2] * v->u[2];
        ob->wc[2] = w[0] * v->f[0] + w[1] * v->f[1] + w[2] * v->f[2];
        ob->w2 = ob->wc[0] * ob->wc[0] + ob->wc[1] * ob->wc[1] + ob->wc[2] * ob->wc[2];
        ob->rad = rad * 1.001 + 1e-6;
        ob->rad2 = ob->rad * ob->rad;
        return;
    }
    }
    for (int i = 0; i < 3; i++)
        ob->p[i] = p[i];
    memcpy(ob->R, R, sizeof ob->R);
    double w[3] = {p[0] - v->o[0], p[1] - v->o[1], p[2] - v->o[2]};
    ob->wc[0] = w[0] * v->rt[0] + w[1] * v->rt[1] + w[2] * v->rt[2];
    ob->wc[1] = w[0] * v->u[0] + w[1] * v->u[1] + w[2] * v->u[2];
    ob->wc[2] = w[0] * v->f[0] + w[1] * v->f[1] + w[2] * v->f[2];
    ob->w2 = ob->wc[0] * ob->wc[0] + ob->wc[1] * ob->wc[1] + ob->wc[2] * ob->wc[2];
    ob->rad = rad * 1.001 + 1e-6;
    ob->rad2 = ob->rad * ob->rad;
    /* s = R^T (o - p); M = R^T [rt u f] */
    for (int j = 0; j < 3; j++) {
        ob->s[j] = -(R[0 * 4 + j] * w[0] + R[1 * 4 + j] * w[1] + R[2 * 4 + j] * w[2]);
        const double *cam[3] = {v->rt, v->u, v->f};
        for (int c = 0; c < 3; c++)
            ob->M[j][c] = R[0 * 4 + j] * cam[c][0] + R[1 * 4 + j] * cam[c][1] +
                          R[2 * 4 + j] * cam[c][2];
    }
    if (ob->kind == K_BOX)
        silhouette(ob, p, R, v);
}

/* ODE 0.16's arithmetic for the two surfaces that tie when a plant sets them level (the tops
 * of the hand's disc and of the target, marker_height_mm = target.height_mm; the default plant
 * has the disc 1 mm higher, so that the camera sees no coplanar surfaces): ODE's dGeomRaySet
 * normalises the ray's direction again (dxSafeNormalize3: scale by the largest component, then
 * by 1 / sqrt(1 + a^2 + b^2)); dCollideRayBox runs the slab test in the box's frame
 * (s = R^T (o - p), v = R^T d, mirrored to v >= 0); dCollideRayCylinder meets the +z cap at
 * t = (h u - (o - c)) . u / (u . v) when it lies inside the rim. Written from ODE's formulas
 * in the same order of operations, so that rounding decides ties as it does for the reference;
 * test_sim_retina_analytic compares the frames receptor by receptor on poses where the disc
 * lies on the square. */
static void ode_normalize3(double out[3], const double a[3])
{
    double b0 = fabs(a[0]), b1 = fabs(a[1]), b2 = fabs(a[2]);
    int idx;
    if (b1 > b0)
        idx = b2 > b1 ? 2 : 1;
    else if (b2 > b0)
        idx = 2;
    else
        idx = 0;
    int j = idx == 0 ? 1 : 0, k = idx == 2 ? 1 : 2;
    double rc = 1.0 / (idx == 0 ? b0 : idx == 1 ? b1 : b2);
    double aj = a[j] * rc, ak = a[k] * rc;
    double l = 1.0 / sqrt(1.0 + aj * aj + ak * ak);
    out[j] = aj * l;
    out[k] = ak * l;
    out[idx] = copysign(l, a[idx]);
}

static int ode_ray_box(double *depth, const double O[3], const double V[3], const obj_t *ob)
{
    const dReal *P = ob->p, *R = ob->R;
    double tmp[3] = {O[0] - P[0], O[1] - P[1], O[2] - P[2]}, s[3], v[3], h[3];
    for (int i = 0; i < 3; i++) {
        s[i] = R[i] * tmp[0] + R[4 + i] * tmp[1] + R[8 + i] * tmp[2];
        v[i] = R[i] * V[0] + R[4 + i] * V[1] + R[8 + i] * V[2];
    }
    for (int i = 0; i < 3; i++) {
        if (v[i] < 0) {
            s[i] = -s[i];
            v[i] = -v[i];
        }
        h[i] = 0.5 * ob->side[i];
    }
    if ((s[0] < -h[0] && v[0] <= 0) || s[0] > h[0] || (s[1] < -h[1] && v[1] <= 0) ||
        s[1] > h[1] || (s[2] < -h[2] && v[2] <= 0) || s[2] > h[2] ||
        (v[0] == 0 && v[1] == 0 && v[2] == 0))
        return 0;
    double lo = -INFINITY, hi = INFINITY;
    for (int i = 0; i < 3; i++)
        if (v[i] != 0) {
            double k = (-h[i] - s[i]) / v[i];
            if (k > lo)
                lo = k;
            k = (h[i] - s[i]) / v[i];
            if (k < hi)
                hi = k;
        }
    if (lo > hi)
        return 0;
    double alpha = lo >= 0 ? lo : hi;
    if (alpha < 0 || alpha > SIM_RETINA_RAY_M)
        return 0;
    *depth = alpha;
    return 1;
}

static int ode_ray_cyl_top(double *depth, const double O[3], const double V[3],
                           const obj_t *ob)
{
    const dReal *C = ob->p, *R = ob->R;
    double h = ob->lz * 0.5, r2 = ob->r * ob->r;
    double u[3] = {R[2], R[6], R[10]};
    double CO[3] = {O[0] - C[0], O[1] - C[1], O[2] - C[2]};
    double c = u[0] * V[0] + u[1] * V[1] + u[2] * V[2];
    double OC1[3] = {-CO[0] + h * u[0], -CO[1] + h * u[1], -CO[2] + h * u[2]};
    double sp = OC1[0] * u[0] + OC1[1] * u[1] + OC1[2] * u[2];
    if (!(c != 0.0 && (c < 0.0) == (sp < 0.0)))
        return -1;
    double t = sp / c;
    double dv = OC1[0] * V[0] + OC1[1] * V[1] + OC1[2] * V[2];
    double diff = (OC1[0] * OC1[0] + OC1[1] * OC1[1] + OC1[2] * OC1[2]) + t * (t - 2.0 * dv) - r2;
    if (!(diff < 0.0 && t < SIM_RETINA_RAY_M))
        return -1;
    *depth = t;
    return 1;
}

/* What a frame's rays share. */
typedef struct {
    sim_retina_t *r;
    const sim_scene_t *scene;
    sim_retina_view_t v;
    int n_obj;
    obj_t ob[SIM_SCENE_MAX];
    double sc[SIM_SCENE_MAX][3], sr[SIM_SCENE_MAX]; /* the reference's cull spheres */
    int spheres;                                     /* ... filled on first need */
    /* culling per ring (eccentricity) and per sector (polar angle), see ring_masks */
    double ecc_lo[SIM_SCENE_MAX], ecc_hi[SIM_SCENE_MAX];
    double sec_cos_ec[SIM_SCENE_MAX], sec_sin_ec[SIM_SCENE_MAX], sec_phi[SIM_SCENE_MAX];
    double sec_cal[SIM_SCENE_MAX];
    int sec_ok;        /* objects culled per sector */
    double az[3];      /* the table z = 0 along a camera-frame ray: world d_z = az . dc */
    double az_xy;      /* |az_rt, az_u| */
    int want;          /* objects of the frame's classes (every object: the whole frame) */
    int roi;           /* the frame is limited to some classes */
    uint64_t skipped[SIM_RETINA_MAX / 64]; /* roi: receptors not rendered (bit i) */
} frame_t;

/* A ray that may meet an object (in obj_mask): its class and classes met. */
static __attribute__((noinline)) int slow_ray(frame_t *F, int i, const double dc[3], double dz,
                                              int obj_mask, uint8_t *meets_out)
{
    sim_retina_t *r = F->r;
    const sim_scene_t *scene = F->scene;
    const sim_retina_view_t v = F->v;
    const int n_obj = F->n_obj;
    const obj_t *ob = F->ob;
    double (*sc)[3] = F->sc;
    double *sr = F->sr;
    double t[SIM_SCENE_MAX];
    int state[SIM_SCENE_MAX]; /* 0 miss, 1 hit, -1 ask ODE (-2: a clean hit in a tie) */
    int top[SIM_SCENE_MAX];   /* a cylinder's hit is on its +z cap */
    int ask = 0, whole = fabs(dz) < 1e-9;
    double best = 1e30;
    int cls = SIM_CLS_NONE;
    uint8_t meets = 0;
    if (dz < 0) {
        best = -v.o[2] / dz;
        cls = SIM_CLS_TABLE;
        meets = 1u << SIM_CLS_TABLE;
    }
    for (int g = 0; g < n_obj; g++) {
        const obj_t *o = &ob[g];
        state[g] = 0;
        if (!((obj_mask >> g) & 1))
            continue;
        double along = o->wc[0] * dc[0] + o->wc[1] * dc[1] + o->wc[2] * dc[2];
        if (along + o->rad < 0 || o->w2 - along * along > o->rad2)
            continue;
        int k = hit_obj(o, dc, &t[g], &top[g]);
        if (k == 1 && t[g] > SIM_RETINA_RAY_M - EPS_M)
            k = t[g] > SIM_RETINA_RAY_M + EPS_M ? 0 : -1;
        state[g] = k;
        if (k < 0) {
            ask = 1;
            if (o->kind == K_OTHER)
                whole = 1;
        }
    }
    /* first hit, and ties within EPS_M of it */
    for (int g = 0; g < n_obj; g++)
        if (state[g] == 1 && t[g] < best) {
            best = t[g];
            cls = ob[g].cls;
        }
    int table_tie = 0;
    if (dz < 0 && cls != SIM_CLS_TABLE && -v.o[2] / dz < best + EPS_M)
        table_tie = ask = 1;
    for (int g = 0; g < n_obj; g++)
        if (state[g] == 1 && t[g] < best + EPS_M &&
            (t[g] != best || ob[g].cls != cls || table_tie)) {
            /* more than one surface at the first hit's depth */
            for (int h = 0; h < n_obj; h++)
                if (state[h] == 1 && t[h] < best + EPS_M)
                    state[h] = -2;
            ask = 1;
            break;
        }
    if (ask && !whole) {
        /* the undecided objects along the reference's own ray, with its cull */
        if (!F->spheres) {
            sim_retina_cull_spheres(scene, sc, sr);
            F->spheres = 1;
        }
        double d[3];
        sim_retina_ref_dir(d, r, &v, i);
        if ((d[2] < 0) != (dz < 0)) {
            whole = 1;
        } else {
            r->fallback_rays++;
            best = 1e30;
            cls = SIM_CLS_NONE;
            meets = 0;
            if (d[2] < 0) {
                best = -v.o[2] / d[2];
                cls = SIM_CLS_TABLE;
                meets = 1u << SIM_CLS_TABLE;
            }
            int ray_set = 0, vn_set = 0;
            double vn[3];
            for (int g = 0; g < n_obj; g++) {
                double dep;
                if (state[g] == 1) {
                    dep = t[g];
                } else if (state[g] < 0) {
                    double w[3] = {sc[g][0] - v.o[0], sc[g][1] - v.o[1], sc[g][2] - v.o[2]};
                    double along = w[0] * d[0] + w[1] * d[1] + w[2] * d[2];
                    double perp2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - along * along;
                    if (along + sr[g] < 0 || perp2 > sr[g] * sr[g])
                        continue;
                    if (state[g] == -2 && (ob[g].kind == K_BOX ||
                                           (ob[g].kind == K_CYLINDER && top[g]))) {
                        /* a tie of clean hits: ODE's own arithmetic along ODE's own ray */
                        if (!vn_set) {
                            ode_normalize3(vn, d);
                            vn_set = 1;
                        }
                        int hit = ob[g].kind == K_BOX ? ode_ray_box(&dep, v.o, vn, &ob[g])
                                                      : ode_ray_cyl_top(&dep, v.o, vn, &ob[g]);
                        if (hit > 0)
                            goto have_depth;
                    }
                    if (!ray_set) {
                        dGeomRaySet(r->ray, v.o[0], v.o[1], v.o[2], d[0], d[1], d[2]);
                        ray_set = 1;
                    }
                    dContactGeom c;
                    r->rays++;
                    if (dCollide(r->ray, scene->obj[g].geom, 1, &c, sizeof c) <= 0)
                        continue;
                    dep = c.depth;
                } else {
                    continue;
                }
            have_depth:
                meets |= (uint8_t)(1u << ob[g].cls);
                if (dep < best) {
                    best = dep;
                    cls = ob[g].cls;
                }
            }
        }
    } else {
        for (int g = 0; g < n_obj; g++)
            if (state[g] == 1)
                meets |= (uint8_t)(1u << ob[g].cls);
    }
    if (whole) {
        if (!F->spheres) {
            sim_retina_cull_spheres(scene, sc, sr);
            F->spheres = 1;
        }
        r->fallback_rays++;
        cls = sim_retina_ray_ode(r, scene, &v, i, sc, sr, &meets);
    }
    *meets_out = meets;
    return cls;
}

/* A ray near a few objects (mask near) and inside box box_g's silhouette (-1: none), every
 * other object cleanly missed: intersect them (hit_obj, as slow_ray does) and take the first
 * hit, the table included. Returns 0, deciding nothing, whenever slow_ray would not decide on
 * these intersections alone: an intersection that asks ODE, a hit near the ray's end, or two
 * surfaces (the table's among them) within EPS_M of the first hit. */
static int quick_ray(int *cls_out, uint8_t *meets_out, const frame_t *F, const double dc[3],
                     double dz, int near, int box_g)
{
    const obj_t *ob = F->ob;
    double best = 1e30, second = 1e30;
    int cls = SIM_CLS_NONE;
    uint8_t meets = 0;
    if (dz < 0) {
        best = -F->v.o[2] / dz;
        cls = SIM_CLS_TABLE;
        meets = 1u << SIM_CLS_TABLE;
    }
    for (int m = near | (box_g >= 0 ? 1 << box_g : 0); m; m &= m - 1) {
        int g = __builtin_ctz((unsigned)m), top;
        double t;
        int k = hit_obj(&ob[g], dc, &t, &top);
        if (k < 0 || (k == 0 && g == box_g))
            return 0;
        if (k == 0)
            continue;
        if (!(t < SIM_RETINA_RAY_M - EPS_M))
            return 0;
        meets |= (uint8_t)(1u << ob[g].cls);
        if (t < best) {
            second = best;
            best = t;
            cls = ob[g].cls;
        } else if (t < second) {
            second = t;
        }
    }
    if (second < best + EPS_M)
        return 0;
    *cls_out = cls;
    *meets_out = meets;
    return 1;
}

/* Receptor i's outcome: its class cls (SIM_CLS_*), the segmentation the noiseless pixel of
 * that class gives, and the classes its ray meets (bits). */
static inline void put_ray(sim_retina_t *r, int i, int cls, uint8_t meets)
{
    r->cls[i] = (uint8_t)cls;
    r->seg[i] = r->seg0[cls];
    r->meets[i] = meets;
}

/* Sector culling: receptor s of a ring at eccentricity e looks (to the float rounding of its
 * ray, ~1e-7 rad) along polar angle phi_s = dphi (s + (1 + odd) / 2); its angle theta to the
 * direction (ec, phi_c) of a bounding sphere's centre has
 *   cos theta = cos e cos ec + sin e sin ec cos(phi_s - phi_c),
 * so it can be within al + SEC_MARGIN of it only if cos(phi_s - phi_c) >= K = (cos(al +
 * SEC_MARGIN) - cos e cos ec) / (sin e sin ec), |phi_s - phi_c| <= acos K. The sectors kept are
 * those within acos K + SEC_DPHI_MARGIN (1e-4 rad: above acos's error near K = +-1, at most
 * sqrt(2 dK) = 5e-5 rad for the dK ~ 1e-15 / (sin e sin ec) <= 1e-9 of its argument, as
 * sin e sin ec > 1e-6 here; every sector otherwise); every other ray is more than al +
 * SEC_MARGIN - 1e-7 from the centre, where the sphere test fails, so dropping the object for
 * it changes nothing. Objects of ring_mask not in sec (near the head) are kept in every
 * sector. */
#define SEC_MARGIN 1e-5
#define SEC_DPHI_MARGIN 1e-4
static void sector_masks(uint8_t *mask, int ring_mask, int sec, double ce, double se, int odd,
                         int S, double dphi, const double *cos_ec, const double *sin_ec,
                         const double *phi_c, const double *cal)
{
    uint8_t all = (uint8_t)(ring_mask & ~sec);
    memset(mask, all, (size_t)S);
    double off = 0.5 * (1 + odd);
    for (int m = sec; m; m &= m - 1) {
        int g = __builtin_ctz((unsigned)m);
        uint8_t bit = (uint8_t)(1u << g);
        double den = se * sin_ec[g];
        double K = den > 1e-6 ? (cal[g] - ce * cos_ec[g]) / den : -2.0;
        if (K > 1.0)
            continue; /* no receptor of the ring is near */
        double hw = K < -1.0 ? 12.566370614359172 : acos(K) + SEC_DPHI_MARGIN;
        double lo = ceil((phi_c[g] - hw) / dphi - off);
        double hi = floor((phi_c[g] + hw) / dphi - off);
        if (hi < lo)
            continue;
        if (!(hi - lo + 1.0 < (double)S)) {
            for (int s = 0; s < S; s++)
                mask[s] |= bit;
            continue;
        }
        int s0 = (int)lo, s1 = (int)hi;
        int s = ((s0 % S) + S) % S;
        for (int k = s0; k <= s1; k++) {
            mask[s] |= bit;
            if (++s == S)
                s = 0;
        }
    }
}

/* Ring ring's culling: returns the objects its rays may meet (a ray at eccentricity e is at
 * least |e - e_c| from the direction of a bounding sphere's centre at eccentricity e_c, which it
 * can meet only within asin(rad / |w|)); sec_mask[s] the objects sector s's ray may meet
 * (sector_masks); *ring_dz -1 if every ray of the ring meets the table's plane (d_z < -1e-6),
 * 1 if none does (d_z > 1e-6), 0 to decide per ray (d_z = a . dc in az_f cos e +- |az_rt,u|
 * sin e, to the float rounding of the rays, ~1e-7). */
static int ring_masks(const frame_t *F, int ring, uint8_t *sec_mask, int *ring_dz)
{
    const sim_retina_t *r = F->r;
    const int S = r->sectors;
    double ecc = ring < 1024 ? r->ring_ecc[ring] : 0;
    int ring_mask = 0;
    for (int g = 0; g < F->n_obj; g++)
        if (ring >= 1024 || (ecc >= F->ecc_lo[g] && ecc <= F->ecc_hi[g]))
            ring_mask |= 1 << g;
    int ring_sec = ring < 1024 ? ring_mask & F->sec_ok : 0; /* the ring's objects culled per sector */
    if (ring_sec)
        sector_masks(sec_mask, ring_mask, ring_sec, r->ring_cos[ring], r->ring_sin[ring],
                     ring & 1, S, 6.283185307179586 / S, F->sec_cos_ec, F->sec_sin_ec,
                     F->sec_phi, F->sec_cal);
    else
        memset(sec_mask, ring_mask, (size_t)S);
    *ring_dz = 0;
    if (ring < 1024) {
        double zc = F->az[2] * r->ring_cos[ring], zr = F->az_xy * r->ring_sin[ring];
        *ring_dz = zc + zr < -1e-6 ? -1 : zc - zr > 1e-6 ? 1 : 0;
    }
    return ring_mask;
}

/* Receptor i's ray, which may meet the objects obj_mask (ring_masks) of its ring (ring_dz):
 * its class, segmentation and classes met (put_ray); az: F->az. */
static inline __attribute__((always_inline)) void receptor(frame_t *F, int i, int obj_mask,
                                                           int ring_dz, const double az[3])
{
    sim_retina_t *r = F->r;
    const obj_t *ob = F->ob;
    if (obj_mask == 0 && ring_dz != 0) { /* no object near, the table or the sky */
        put_ray(r, i, ring_dz < 0 ? SIM_CLS_TABLE : SIM_CLS_NONE,
                ring_dz < 0 ? (uint8_t)(1u << SIM_CLS_TABLE) : 0);
        return;
    }
    const double dc[3] = {r->cx[i], r->cy[i], r->cz[i]};
    double dz = az[0] * dc[0] + az[1] * dc[1] + az[2] * dc[2];
    if (obj_mask == 0 && fabs(dz) >= 1e-9) { /* no object near: the table or the sky */
        put_ray(r, i, dz < 0 ? SIM_CLS_TABLE : SIM_CLS_NONE,
                dz < 0 ? (uint8_t)(1u << SIM_CLS_TABLE) : 0);
        return;
    }
    /* one box at most, seen well inside or outside its silhouette, and the other objects
     * near (near: intersected below) */
    int simple = fabs(dz) >= 1e-9, n_in = 0, in_g = -1, near = 0;
    const double x = r->ix[i], y = r->iy[i];
    for (int m = obj_mask; m && simple; m &= m - 1) {
        int g = __builtin_ctz((unsigned)m);
        const obj_t *o = &ob[g];
        if (!o->sil) {
            double along = o->wc[0] * dc[0] + o->wc[1] * dc[1] + o->wc[2] * dc[2];
            if (!(along + o->rad < 0 || o->w2 - along * along > o->rad2) &&
                !((o->kind == K_CAPSULE || o->kind == K_CYLINDER) && axis_missed(o, dc)))
                near |= 1 << g;
            continue;
        }
        if (x < o->bx0 - EPS_IMG || x > o->bx1 + EPS_IMG || y < o->by0 - EPS_IMG ||
            y > o->by1 + EPS_IMG)
            continue;
        double dmin = 1e300;
        for (int k = 0; k < o->n_edge; k++) {
            double e = o->ex[k] * x + o->ey[k] * y + o->ec[k];
            dmin = e < dmin ? e : dmin;
        }
        if (dmin > EPS_IMG) {
            n_in++;
            in_g = g;
        } else if (dmin >= -EPS_IMG) {
            simple = 0;
        }
    }
    if (simple && near && n_in <= 1) {
        int c0;
        uint8_t mt;
        if (quick_ray(&c0, &mt, F, dc, dz, near, n_in ? in_g : -1)) {
            put_ray(r, i, c0, mt);
            return;
        }
        simple = 0;
    }
    if (simple && n_in <= 1) {
        int c0 = n_in ? ob[in_g].cls : dz < 0 ? SIM_CLS_TABLE : SIM_CLS_NONE;
        unsigned mt = (dz < 0 ? 1u << SIM_CLS_TABLE : 0) | (n_in ? 1u << ob[in_g].cls : 0);
        put_ray(r, i, c0, (uint8_t)mt);
        return;
    }
    uint8_t meets;
    int cls = slow_ray(F, i, dc, dz, obj_mask, &meets);
    put_ray(r, i, cls, meets);
}

/* Receptors i0 .. i0 + n - 1 not rendered (a frame limited to some classes, none of whose
 * objects their rays may meet): they read as sky, with no class met. */
static void skip_rays(frame_t *F, int i0, int n)
{
    sim_retina_t *r = F->r;
    memset(&r->cls[i0], SIM_CLS_NONE, (size_t)n);
    memset(&r->seg[i0], r->seg0[SIM_CLS_NONE], (size_t)n);
    memset(&r->meets[i0], 0, (size_t)n);
    for (int i = i0, end = i0 + n; i < end;) { /* the bits, a word at a time */
        int b = i & 63, k = end - i < 64 - b ? end - i : 64 - b;
        F->skipped[i >> 6] |= (k == 64 ? ~0ull : (1ull << k) - 1u) << b;
        i += k;
    }
    r->skipped_rays += (unsigned long)n;
}

/* skip_rays(F, i, 1) */
static inline void skip_ray(frame_t *F, int i)
{
    sim_retina_t *r = F->r;
    r->cls[i] = SIM_CLS_NONE;
    r->seg[i] = r->seg0[SIM_CLS_NONE];
    r->meets[i] = 0;
    F->skipped[i >> 6] |= 1ull << (i & 63);
    r->skipped_rays++;
}

/* Receptor i rendered after all (a flip candidate among the skipped ones), as the loop of
 * sim_retina_render_analytic renders it. */
static void late_ray(frame_t *F, int i)
{
    static uint8_t mask[SIM_RETINA_MAX];
    const int S = F->r->sectors;
    int ring_dz;
    (void)ring_masks(F, i / S, mask, &ring_dz);
    receptor(F, i, mask[i % S], ring_dz, F->az);
    F->skipped[i >> 6] &= ~(1ull << (i & 63));
    F->r->skipped_rays--;
    F->r->late_rays++;
}

/* The flips of one frame: receptor i keeps seg0 of its class unless a flip (probability
 * noise_flip of its class) gives it another outcome, drawn by that class's noise_p. Flips are
 * found by geometric skips at the largest rate q = noise_q, each candidate kept with
 * probability noise_flip / q (thinning), from a stream seeded by the generator's state. A
 * candidate the frame skipped (skip_rays) is rendered first (late_ray). */
static void noise_flips(frame_t *F, const uint64_t s0[4])
{
    sim_retina_t *r = F->r;
    double q = r->noise_q;
    if (!(q > 0))
        return;
    static const uint8_t OUT[3] = {0, 1u << SIM_CLS_GREEN, 1u << SIM_CLS_RED};
    sim_rng_t f;
    sim_rng_seed(&f, s0[0] ^ sim_rng_rotl64(s0[1], 17) ^ sim_rng_rotl64(s0[2], 31) ^
                         sim_rng_rotl64(s0[3], 47) ^ 0x666c6970ull /* "flip" */);
    double lq = q < 1 ? log1p(-q) : -INFINITY;
    long i = -1;
    for (;;) {
        /* the gap to the next candidate: floor(ln u / ln(1 - q)), u in (0, 1] */
        double u = 1.0 - sim_rng_uniform(&f);
        double gap = q < 1 ? floor(log(u) / lq) : 0;
        if (!(gap < (double)r->n))
            break;
        i += 1 + (long)gap;
        if (i >= r->n)
            break;
        if (F->roi && ((F->skipped[i >> 6] >> (i & 63)) & 1u))
            late_ray(F, (int)i);
        int c = r->cls[i];
        if (sim_rng_uniform(&f) * q >= r->noise_flip[c])
            continue;
        /* an outcome other than seg0, by its probability */
        double x = sim_rng_uniform(&f) * r->noise_flip[c];
        int pick = -1, last = -1;
        int k0 = sim_retina_outcome(r->seg0[c]);
        for (int k = 0; k < 3; k++) {
            if (k == k0 || r->noise_p[c][k] <= 0)
                continue;
            last = k;
            if (pick < 0 && x < r->noise_p[c][k])
                pick = k;
            x -= r->noise_p[c][k];
        }
        if (pick < 0)
            pick = last;
        if (pick < 0)
            continue;
        r->seg[i] = OUT[pick];
        r->noise_flips++;
    }
}

void sim_retina_render_analytic(sim_retina_t *r, const sim_scene_t *scene,
                                const double head_mm[3], double pan_rad, double tilt_rad,
                                sim_rng_t *rng, unsigned classes)
{
    static frame_t F; /* one frame at a time (the simulator is single-threaded) */
    F.r = r;
    F.scene = scene;
    F.spheres = 0;
    sim_retina_view(&F.v, head_mm, pan_rad, tilt_rad);
    const sim_retina_view_t v = F.v;
    int n_obj = scene->n < SIM_SCENE_MAX ? scene->n : SIM_SCENE_MAX;
    F.n_obj = n_obj;
    obj_t *ob = F.ob;
    F.want = 0;
    for (int g = 0; g < n_obj; g++) {
        obj_setup(&ob[g], &scene->obj[g], &v);
        if ((classes >> (unsigned)ob[g].cls) & 1u)
            F.want |= 1 << g;
    }
    F.roi = (classes & SIM_RETINA_ALL) != SIM_RETINA_ALL;
    r->classes = F.roi ? classes & SIM_RETINA_ALL : SIM_RETINA_ALL;
    if (F.roi)
        memset(F.skipped, 0, sizeof F.skipped);
    F.az[0] = v.rt[2];
    F.az[1] = v.u[2];
    F.az[2] = v.f[2];
    F.az_xy = sqrt(F.az[0] * F.az[0] + F.az[1] * F.az[1]);
    int noisy = rng && r->pixel_noise > 0;
    if (noisy) {
        if (r->noise_sigma != r->pixel_noise)
            noise_setup(r);
        r->rng0 = *rng;
    }
    r->noisy = noisy;
    /* the culling's per-object figures (ring_masks, sector_masks) */
    F.sec_ok = 0;
    for (int g = 0; g < n_obj; g++) {
        double wn = sqrt(ob[g].w2);
        if (wn <= ob[g].rad * 1.01) {
            F.ecc_lo[g] = -1;
            F.ecc_hi[g] = 10;
            continue;
        }
        double ec = acos(fmax(-1.0, fmin(1.0, ob[g].wc[2] / wn)));
        double al = asin(ob[g].rad / wn);
        F.ecc_lo[g] = ec - al - 1e-6;
        F.ecc_hi[g] = ec + al + 1e-6;
        /* sector culling, for an object well away from the head (|w| > 2 rad: the sphere test
         * then fails for every ray more than al from its centre's direction) */
        if (wn > 2.0 * ob[g].rad) {
            F.sec_ok |= 1 << g;
            F.sec_cos_ec[g] = ob[g].wc[2] / wn;
            F.sec_sin_ec[g] = sqrt(fmax(0.0, 1.0 - F.sec_cos_ec[g] * F.sec_cos_ec[g]));
            F.sec_phi[g] = atan2(ob[g].wc[1], ob[g].wc[0]);
            F.sec_cal[g] = cos(al + SEC_MARGIN);
        }
    }
    const int S = r->sectors, roi = F.roi, want = F.want;
    const double az[3] = {F.az[0], F.az[1], F.az[2]};
    static uint8_t sec_mask[SIM_RETINA_MAX]; /* the ring's objects per sector */
    for (int ring = 0, i = 0; ring < r->rings; ring++, i += S) {
        if (F.roi) {
            /* no object of the frame's classes near the ring's rays: skipped as a whole */
            double ecc = ring < 1024 ? r->ring_ecc[ring] : 0;
            int near = 0;
            for (int m = F.want; m; m &= m - 1) {
                int g = __builtin_ctz((unsigned)m);
                near |= ring >= 1024 || (ecc >= F.ecc_lo[g] && ecc <= F.ecc_hi[g]);
            }
            if (!near) {
                skip_rays(&F, i, S);
                continue;
            }
        }
        int ring_dz;
        (void)ring_masks(&F, ring, sec_mask, &ring_dz);
        if (roi) {
            for (int sct = 0; sct < S; sct++) {
                const int obj_mask = sec_mask[sct];
                if (!(obj_mask & want))
                    skip_ray(&F, i + sct); /* none of the frame's classes near the ray */
                else
                    receptor(&F, i + sct, obj_mask, ring_dz, az);
            }
        } else {
            for (int sct = 0; sct < S; sct++)
                receptor(&F, i + sct, sec_mask[sct], ring_dz, az);
        }
    }
    /* the colour noise: flips by their probability, the generator past the reference's draws */
    if (noisy) {
        noise_flips(&F, rng->s);
        jump_apply(rng->s, 6L * r->n);
    }
    r->frames++;
}
