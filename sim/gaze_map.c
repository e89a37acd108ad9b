/* gaze_map.c: the tuned and the learned gaze map (gaze_map.h). */
#include "sim/gaze_map.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

#define DEG 0.017453292519943295
#define MIN_VISITS 0.5 /* a node with less sample weight reads out its nearest trained node */

static void errf(char *err, size_t n, const char *fmt, ...)
{
    if (!err || n == 0)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, n, fmt, ap);
    va_end(ap);
}

void sim_gaze_cfg_default(sim_gaze_cfg_t *c, double tilt_lo_rad, double tilt_hi_rad)
{
    memset(c, 0, sizeof *c);
    c->tilt_lo_rad = tilt_lo_rad;
    c->tilt_hi_rad = tilt_hi_rad;
    c->prior_var = 1e4;
    c->prior_var_quad = 1e4;
    c->forget = 1.0;
    c->max_disp_rad = 1.2;
    c->min_disp_rad = 1.0 * DEG;
    c->trust0_rad = 5 * DEG;
    c->trust_max_rad = 180 * DEG;
}

/* du = (-atan(x) / cos(tilt), atan(y)): the image error of Fig. 8 in joint angles. */
void sim_gaze_tuned(double du_rad[DR_N_HEAD_AXES], double x, double y, double tilt_rad)
{
    du_rad[0] = -atan(x) / cos(tilt_rad);
    du_rad[1] = atan(y);
}

/* v = r atan(|r|) / |r|: direction of r, length the angle from the optical axis. */
void sim_gaze_offset(double v_rad[2], double x, double y)
{
    double r = sqrt(x * x + y * y);
    double k = r > 1e-12 ? atan(r) / r : 1.0;
    v_rad[0] = k * x;
    v_rad[1] = k * y;
}

/* phi(v) = (v0, v1, v0^2, v0 v1, v1^2). */
static void features(double phi[SIM_GAZE_FEATS], const double v[2])
{
    phi[0] = v[0];
    phi[1] = v[1];
    phi[2] = v[0] * v[0];
    phi[3] = v[0] * v[1];
    phi[4] = v[1] * v[1];
}

static double node_tilt(const sim_gaze_cfg_t *c, int k)
{
    return c->tilt_lo_rad + (c->tilt_hi_rad - c->tilt_lo_rad) * k / (SIM_GAZE_NODES - 1);
}

/* The two nodes around tilt and the upper one's share f: t = node k0 + f (node k0+1 - k0). */
static int node_pos(const sim_gaze_cfg_t *c, double tilt_rad, double *f)
{
    double span = c->tilt_hi_rad - c->tilt_lo_rad;
    double s = span > 0 ? (tilt_rad - c->tilt_lo_rad) / span * (SIM_GAZE_NODES - 1) : 0;
    if (!(s > 0))
        s = 0;
    if (s > SIM_GAZE_NODES - 1)
        s = SIM_GAZE_NODES - 1;
    int k0 = (int)floor(s);
    if (k0 >= SIM_GAZE_NODES - 1)
        k0 = SIM_GAZE_NODES - 2;
    *f = s - k0;
    return k0;
}

/* The node whose weights node k reads out: itself if trained, else the nearest trained node
 * (the lower one on a tie), else itself (its prior). */
static int source_node(const sim_gaze_map_t *m, int k)
{
    if (m->visits[k] >= MIN_VISITS)
        return k;
    for (int d = 1; d < SIM_GAZE_NODES; d++) {
        if (k - d >= 0 && m->visits[k - d] >= MIN_VISITS)
            return k - d;
        if (k + d < SIM_GAZE_NODES && m->visits[k + d] >= MIN_VISITS)
            return k + d;
    }
    return k;
}

static void prior_node(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, int k)
{
    memset(m->w[k], 0, sizeof m->w[k]);
    m->w[k][0][0] = -1.0 / cos(node_tilt(c, k));
    m->w[k][1][1] = 1.0;
    memset(m->P[k], 0, sizeof m->P[k]);
    for (int i = 0; i < SIM_GAZE_FEATS; i++)
        m->P[k][i][i] = i < 2 ? c->prior_var : c->prior_var_quad;
    m->visits[k] = 0;
}

void sim_gaze_map_init(sim_gaze_map_t *m, const sim_gaze_cfg_t *c)
{
    memset(m, 0, sizeof *m);
    for (int k = 0; k < SIM_GAZE_NODES; k++)
        prior_node(m, c, k);
    m->trust_rad = c->trust0_rad;
}

/* du = W_k phi for the node k reads out. */
static void node_command(double du[DR_N_HEAD_AXES], const sim_gaze_map_t *m, int k,
                         const double phi[SIM_GAZE_FEATS])
{
    int s = source_node(m, k);
    for (int a = 0; a < DR_N_HEAD_AXES; a++) {
        double acc = 0;
        for (int i = 0; i < SIM_GAZE_FEATS; i++)
            acc += m->w[s][a][i] * phi[i];
        du[a] = acc;
    }
}

/* du = (1 - f) W_k0 phi + f W_k0+1 phi. */
void sim_gaze_map_command(double du_rad[DR_N_HEAD_AXES], const sim_gaze_map_t *m,
                          const sim_gaze_cfg_t *c, double x, double y, double tilt_rad)
{
    double v[2], phi[SIM_GAZE_FEATS], d0[DR_N_HEAD_AXES], d1[DR_N_HEAD_AXES], f;
    sim_gaze_offset(v, x, y);
    features(phi, v);
    int k0 = node_pos(c, tilt_rad, &f);
    node_command(d0, m, k0, phi);
    node_command(d1, m, k0 + 1, phi);
    for (int a = 0; a < DR_N_HEAD_AXES; a++)
        du_rad[a] = (1 - f) * d0[a] + f * d1[a];
}

/* Weighted RLS at node k, weight om: K = P phi / (lambda / om + phi^T P phi),
 * w_a += K (du_a - w_a phi), P = (P - K phi^T P) / lambda (the division skipped while the
 * trace is over its prior's: no wind-up without excitation). */
static void rls_node(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, int k, double om,
                     const double phi[SIM_GAZE_FEATS], const double du[DR_N_HEAD_AXES])
{
    if (m->visits[k] < MIN_VISITS) { /* first samples: start from what the node read out */
        int s = source_node(m, k);
        if (s != k)
            memcpy(m->w[k], m->w[s], sizeof m->w[k]);
    }
    double (*P)[SIM_GAZE_FEATS] = m->P[k];
    double Pphi[SIM_GAZE_FEATS], den = c->forget / om;
    for (int i = 0; i < SIM_GAZE_FEATS; i++) {
        double acc = 0;
        for (int j = 0; j < SIM_GAZE_FEATS; j++)
            acc += P[i][j] * phi[j];
        Pphi[i] = acc;
        den += phi[i] * acc;
    }
    for (int a = 0; a < DR_N_HEAD_AXES; a++) {
        double e = du[a];
        for (int i = 0; i < SIM_GAZE_FEATS; i++)
            e -= m->w[k][a][i] * phi[i];
        for (int i = 0; i < SIM_GAZE_FEATS; i++)
            m->w[k][a][i] += Pphi[i] / den * e;
    }
    double trace = 0;
    for (int i = 0; i < SIM_GAZE_FEATS; i++)
        for (int j = 0; j < SIM_GAZE_FEATS; j++) {
            P[i][j] -= Pphi[i] * Pphi[j] / den;
            if (i == j)
                trace += P[i][i];
        }
    double prior_trace = 2 * c->prior_var + (SIM_GAZE_FEATS - 2) * c->prior_var_quad;
    double scale = trace * (1.0 / c->forget) <= prior_trace ? 1.0 / c->forget : 1.0;
    for (int i = 0; i < SIM_GAZE_FEATS; i++)
        for (int j = i; j < SIM_GAZE_FEATS; j++) { /* symmetric, scaled */
            double s = 0.5 * (P[i][j] + P[j][i]) * scale;
            P[i][j] = P[j][i] = s;
        }
    m->visits[k] += om;
}

int sim_gaze_map_learn(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, double x0, double y0,
                       double x1, double y1, double tilt_rad, const double du_rad[DR_N_HEAD_AXES])
{
    double v0[2], v1[2], d[2], phi[SIM_GAZE_FEATS], f;
    if (!isfinite(x0) || !isfinite(y0) || !isfinite(x1) || !isfinite(y1) ||
        !isfinite(tilt_rad) || !isfinite(du_rad[0]) || !isfinite(du_rad[1])) {
        m->rejected++;
        return -1;
    }
    sim_gaze_offset(v0, x0, y0);
    sim_gaze_offset(v1, x1, y1);
    d[0] = v0[0] - v1[0];
    d[1] = v0[1] - v1[1];
    double n = sqrt(d[0] * d[0] + d[1] * d[1]);
    if (!(n <= c->max_disp_rad) || !(n >= c->min_disp_rad) || n < 1e-9) {
        m->rejected++;
        return -1;
    }
    features(phi, d);
    int k0 = node_pos(c, tilt_rad, &f);
    if (1 - f > 1e-6)
        rls_node(m, c, k0, 1 - f, phi, du_rad);
    if (f > 1e-6)
        rls_node(m, c, k0 + 1, f, phi, du_rad);
    m->samples++;
    return 0;
}

/* du *= min(1, trust / |du|). */
void sim_gaze_map_trust(double du_rad[DR_N_HEAD_AXES], const sim_gaze_map_t *m)
{
    double n = sqrt(du_rad[0] * du_rad[0] + du_rad[1] * du_rad[1]);
    if (n > m->trust_rad && n > 0) {
        du_rad[0] *= m->trust_rad / n;
        du_rad[1] *= m->trust_rad / n;
    }
}

/* trust *= 2 on progress, / 2 on a lost blob, within [trust0 / 4, trust_max]. */
void sim_gaze_map_outcome(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, int progress, int lost)
{
    if (lost)
        m->trust_rad *= 0.5;
    else if (progress)
        m->trust_rad *= 2.0;
    if (m->trust_rad > c->trust_max_rad)
        m->trust_rad = c->trust_max_rad;
    if (m->trust_rad < 0.25 * c->trust0_rad)
        m->trust_rad = 0.25 * c->trust0_rad;
}

int sim_gaze_map_save(const sim_gaze_map_t *m, FILE *f)
{
    if (fprintf(f, "# devreach gaze map: %d nodes; per line visits, then pan row, tilt row "
                   "(%d weights each)\n",
                SIM_GAZE_NODES, SIM_GAZE_FEATS) < 0)
        return -1;
    for (int k = 0; k < SIM_GAZE_NODES; k++) {
        fprintf(f, "%.17g", m->visits[k]);
        for (int a = 0; a < DR_N_HEAD_AXES; a++)
            for (int i = 0; i < SIM_GAZE_FEATS; i++)
                fprintf(f, " %.17g", m->w[k][a][i]);
        if (fprintf(f, "\n") < 0)
            return -1;
    }
    return ferror(f) ? -1 : 0;
}

int sim_gaze_map_load(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, FILE *f, char *err,
                      size_t errlen)
{
    sim_gaze_map_init(m, c);
    sim_gaze_map_t t = *m;
    char line[1024];
    int k = 0, lineno = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == '#' || line[0] == '\n')
            continue;
        if (k >= SIM_GAZE_NODES) {
            errf(err, errlen, "line %d: more than %d nodes", lineno, SIM_GAZE_NODES);
            return -1;
        }
        double v[1 + DR_N_HEAD_AXES * SIM_GAZE_FEATS];
        int n = 0, used = 0;
        const char *s = line;
        while (n < (int)(sizeof v / sizeof v[0]) && sscanf(s, "%lf%n", &v[n], &used) == 1) {
            if (!isfinite(v[n])) {
                errf(err, errlen, "line %d: value %d is not finite", lineno, n + 1);
                return -1;
            }
            s += used;
            n++;
        }
        while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
            s++;
        if (n != (int)(sizeof v / sizeof v[0]) || *s) {
            errf(err, errlen, "line %d: want %d numbers", lineno, (int)(sizeof v / sizeof v[0]));
            return -1;
        }
        if (v[0] < 0) {
            errf(err, errlen, "line %d: negative visits", lineno);
            return -1;
        }
        t.visits[k] = v[0];
        for (int a = 0; a < DR_N_HEAD_AXES; a++)
            for (int i = 0; i < SIM_GAZE_FEATS; i++)
                t.w[k][a][i] = v[1 + a * SIM_GAZE_FEATS + i];
        for (int i = 0; i < SIM_GAZE_FEATS; i++)
            t.P[k][i][i] = (i < 2 ? c->prior_var : c->prior_var_quad) /
                           (1.0 + v[0] * (i < 2 ? c->prior_var : c->prior_var_quad) * 1e-2);
        k++;
    }
    if (k != SIM_GAZE_NODES) {
        errf(err, errlen, "%d nodes, want %d", k, SIM_GAZE_NODES);
        return -1;
    }
    for (k = 0; k < SIM_GAZE_NODES; k++)
        if (t.visits[k] >= MIN_VISITS)
            t.trust_rad = c->trust_max_rad; /* a trained map is trusted at once */
    *m = t;
    return 0;
}
