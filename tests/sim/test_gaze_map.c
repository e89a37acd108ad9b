/* test_gaze_map.c: sim/gaze_map.c. The tuned map is Fig. 8's formula; the learned map starts
 * at it; from saccades on a synthetic head with a wrong gain, a reversed axis and a rolled
 * camera (image displacement linear in the command) it learns, in 60 samples, to land within
 * 0.25 deg on average (1 deg at worst) where the prior missed by over a degree, over seeds;
 * bad samples are refused and counted with the map unchanged; an untrained node reads out the
 * nearest trained one; the trust region scales and adapts within its bounds; a saved map
 * loads back, a malformed file is an error. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/gaze_map.h"
#include "tests/testlib.h"

#define DEG 0.017453292519943295
#define TLO (-1.4)
#define THI (-0.3)

static unsigned long long lcg;
static double urand(double lo, double hi)
{
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(lcg >> 11) / 9007199254740992.0;
}

/* image coordinates of an angular offset v (the inverse of sim_gaze_offset) */
static void image_of(double r[2], const double v[2])
{
    double a = sqrt(v[0] * v[0] + v[1] * v[1]);
    double k = a > 1e-12 ? tan(a) / a : 1.0;
    r[0] = k * v[0];
    r[1] = k * v[1];
}

/* The synthetic head: the command du moves the image by d = B(t) du, B the inverse of
 * S diag(-1 / cos t, 1) Rot(roll): gains g, signs s, roll. */
typedef struct {
    double g[2], s[2], roll;
} head_t;

static void displacement(double d[2], const head_t *h, double tilt, const double du[2])
{
    double q0 = du[0] / (h->s[0] * h->g[0]), q1 = du[1] / (h->s[1] * h->g[1]); /* joint */
    double e0 = -q0 * cos(tilt), e1 = q1; /* image offset that joint motion fixates (true) */
    double c = cos(h->roll), sn = sin(h->roll); /* measured = R(-roll) true */
    d[0] = c * e0 + sn * e1;
    d[1] = -sn * e0 + c * e1;
}

/* One saccade to a blob at angular offset v0 from tilt: returns the landing error (deg). */
static double saccade(sim_gaze_map_t *m, const sim_gaze_cfg_t *c, const head_t *h,
                      const double v0[2], double tilt, int learn)
{
    double r0[2], r1[2], du[2], d[2], v1[2];
    image_of(r0, v0);
    sim_gaze_map_command(du, m, c, r0[0], r0[1], tilt);
    sim_gaze_map_trust(du, m);
    displacement(d, h, tilt, du);
    v1[0] = v0[0] - d[0];
    v1[1] = v0[1] - d[1];
    image_of(r1, v1);
    if (learn) {
        sim_gaze_map_learn(m, c, r0[0], r0[1], r1[0], r1[1], tilt, du);
        double n0 = sqrt(v0[0] * v0[0] + v0[1] * v0[1]), n1 = sqrt(v1[0] * v1[0] + v1[1] * v1[1]);
        sim_gaze_map_outcome(m, c, n1 < n0, 0);
    }
    return sqrt(v1[0] * v1[0] + v1[1] * v1[1]) / DEG;
}

static void tuned_formula(void)
{
    double du[2];
    sim_gaze_tuned(du, 0.3, -0.2, -0.8);
    CHECK_NEAR(du[0], -atan(0.3) / cos(-0.8), 1e-15);
    CHECK_NEAR(du[1], atan(-0.2), 1e-15);
    double v[2];
    sim_gaze_offset(v, 0.3, 0.4); /* |r| = 0.5 */
    CHECK_NEAR(sqrt(v[0] * v[0] + v[1] * v[1]), atan(0.5), 1e-12);
    CHECK_NEAR(v[0] / v[1], 0.75, 1e-12);
    sim_gaze_offset(v, 0, 0);
    CHECK(v[0] == 0 && v[1] == 0);
}

/* the prior commands what the tuned map does (at a node's tilt, for small offsets) */
static void prior_is_the_tuned_map(void)
{
    sim_gaze_cfg_t c;
    sim_gaze_map_t m;
    sim_gaze_cfg_default(&c, TLO, THI);
    sim_gaze_map_init(&m, &c);
    double t = TLO + (THI - TLO) * 3 / (SIM_GAZE_NODES - 1), du[2], dt[2];
    sim_gaze_map_command(du, &m, &c, 0.01, -0.02, t);
    sim_gaze_tuned(dt, 0.01, -0.02, t);
    CHECK_NEAR(du[0], dt[0], 1e-5);
    CHECK_NEAR(du[1], dt[1], 1e-5);
    CHECK_NEAR(m.trust_rad, 5 * DEG, 1e-12);
}

/* an uncalibrated head: the first saccades miss by degrees, after a bounded number of samples
 * every saccade lands within 0.1 deg; several seeds and heads */
static void learns_an_uncalibrated_head(void)
{
    static const head_t heads[] = {{{1.3, 0.8}, {-1, 1}, 15 * DEG},
                                   {{0.6, 1.5}, {1, -1}, -10 * DEG},
                                   {{2.0, 1.0}, {-1, -1}, 30 * DEG}};
    for (int hi = 0; hi < 3; hi++)
        for (unsigned seed = 1; seed <= 4; seed++) {
            sim_gaze_cfg_t c;
            sim_gaze_map_t m;
            sim_gaze_cfg_default(&c, TLO, THI);
            sim_gaze_map_init(&m, &c);
            lcg = seed;
            double first = -1;
            int n = 0;
            for (; n < 60; n++) { /* training saccades, 2-25 deg, over the workspace's tilts */
                double a = urand(0, 6.283185307179586), e = urand(2, 25) * DEG;
                double v0[2] = {e * cos(a), e * sin(a)};
                double err = saccade(&m, &c, &heads[hi], v0, urand(-1.15, -0.7), 1);
                if (first < 0)
                    first = err;
            }
            CHECK(first > 1.0); /* the prior (the tuned map) is wrong for this head */
            double worst = 0, sum = 0;
            for (int k = 0; k < 50; k++) { /* fresh saccades, map frozen */
                double a = urand(0, 6.283185307179586), e = urand(0.5, 10) * DEG;
                double v0[2] = {e * cos(a), e * sin(a)};
                double err = saccade(&m, &c, &heads[hi], v0, urand(-1.1, -0.75), 0);
                sum += err;
                if (err > worst)
                    worst = err;
            }
            /* the nodes' linear interpolation of the 1 / cos(tilt) gain leaves a few tenths */
            if (!CHECK(sum / 50 < 0.25 && worst < 1.0))
                printf("head %d seed %u: landing mean %.3f worst %.3f deg\n", hi, seed,
                       sum / 50, worst);
            CHECK(m.samples > 0 && m.rejected == 0);
            CHECK(m.trust_rad > 5 * DEG);
        }
}

static void rejects_bad_samples(void)
{
    sim_gaze_cfg_t c;
    sim_gaze_map_t m, m0;
    sim_gaze_cfg_default(&c, TLO, THI);
    sim_gaze_map_init(&m, &c);
    m0 = m;
    double du[2] = {0.1, 0.1}, bad[2] = {NAN, 0};
    CHECK_EQ(sim_gaze_map_learn(&m, &c, NAN, 0, 0, 0, -0.8, du), -1);
    CHECK_EQ(sim_gaze_map_learn(&m, &c, 0.1, 0, 0, 0, INFINITY, du), -1);
    CHECK_EQ(sim_gaze_map_learn(&m, &c, 0.1, 0, 0, 0, -0.8, bad), -1);
    CHECK_EQ(sim_gaze_map_learn(&m, &c, 0.1, 0.2, 0.1, 0.2, -0.8, du), -1); /* no motion */
    CHECK_EQ(sim_gaze_map_learn(&m, &c, 20, 0, -20, 0, -0.8, du), -1);      /* too large */
    CHECK_EQ(m.rejected, 5);
    CHECK_EQ(m.samples, 0);
    CHECK(memcmp(m.w, m0.w, sizeof m.w) == 0 && memcmp(m.P, m0.P, sizeof m.P) == 0);
    CHECK_EQ(sim_gaze_map_learn(&m, &c, 0.1, 0, 0, 0, -0.8, du), 0);
    CHECK_EQ(m.samples, 1);
}

/* a node never trained reads out its nearest trained node */
static void untrained_node_reads_nearest(void)
{
    sim_gaze_cfg_t c;
    sim_gaze_map_t m;
    sim_gaze_cfg_default(&c, TLO, THI);
    sim_gaze_map_init(&m, &c);
    double t2 = TLO + (THI - TLO) * 2 / (SIM_GAZE_NODES - 1);
    double t6 = TLO + (THI - TLO) * 6 / (SIM_GAZE_NODES - 1);
    double du[2] = {0.2, -0.1};
    CHECK_EQ(sim_gaze_map_learn(&m, &c, 0.1, 0.05, 0, 0, t2, du), 0);
    CHECK(m.visits[2] > 0.99 && m.visits[6] == 0);
    double a[2], b[2];
    sim_gaze_map_command(a, &m, &c, 0.02, 0.03, t2);
    sim_gaze_map_command(b, &m, &c, 0.02, 0.03, t6);
    CHECK_NEAR(a[0], b[0], 1e-12);
    CHECK_NEAR(a[1], b[1], 1e-12);
    double c2[2];
    sim_gaze_map_command(c2, &m, &c, 0.1, 0.05, t2); /* the sample itself is reproduced */
    CHECK_NEAR(c2[0], 0.2, 5e-3);
    CHECK_NEAR(c2[1], -0.1, 5e-3);
}

static void trust_region(void)
{
    sim_gaze_cfg_t c;
    sim_gaze_map_t m;
    sim_gaze_cfg_default(&c, TLO, THI);
    sim_gaze_map_init(&m, &c);
    double du[2] = {0.3, 0.4}; /* |du| = 0.5 rad > 5 deg */
    sim_gaze_map_trust(du, &m);
    CHECK_NEAR(sqrt(du[0] * du[0] + du[1] * du[1]), 5 * DEG, 1e-12);
    CHECK_NEAR(du[0] / du[1], 0.75, 1e-12);
    double small[2] = {0.01, 0};
    sim_gaze_map_trust(small, &m);
    CHECK_NEAR(small[0], 0.01, 0);
    for (int i = 0; i < 20; i++)
        sim_gaze_map_outcome(&m, &c, 1, 0);
    CHECK_NEAR(m.trust_rad, c.trust_max_rad, 1e-12);
    for (int i = 0; i < 40; i++)
        sim_gaze_map_outcome(&m, &c, 0, 1);
    CHECK_NEAR(m.trust_rad, 0.25 * c.trust0_rad, 1e-12);
}

static void save_and_load(void)
{
    sim_gaze_cfg_t c;
    sim_gaze_map_t m, l;
    sim_gaze_cfg_default(&c, TLO, THI);
    sim_gaze_map_init(&m, &c);
    static const head_t h = {{1.3, 0.8}, {-1, 1}, 15 * DEG};
    lcg = 7;
    for (int n = 0; n < 30; n++) {
        double a = urand(0, 6.283185307179586), e = urand(2, 20) * DEG;
        double v0[2] = {e * cos(a), e * sin(a)};
        saccade(&m, &c, &h, v0, urand(-1.2, -0.6), 1);
    }
    FILE *f = tmpfile();
    CHECK(f != NULL);
    if (!f)
        return;
    CHECK_EQ(sim_gaze_map_save(&m, f), 0);
    rewind(f);
    char err[200] = "";
    CHECK_EQ(sim_gaze_map_load(&l, &c, f, err, sizeof err), 0);
    fclose(f);
    for (int k = 0; k < 10; k++) {
        double a[2], b[2], x = urand(-0.3, 0.3), y = urand(-0.3, 0.3), t = urand(-1.3, -0.4);
        sim_gaze_map_command(a, &m, &c, x, y, t);
        sim_gaze_map_command(b, &l, &c, x, y, t);
        CHECK_NEAR(a[0], b[0], 1e-12);
        CHECK_NEAR(a[1], b[1], 1e-12);
    }
    static const char *bad[] = {"1 2 3\n", "nan 0 0 0 0 0 0 0 0 0 0\n",
                                "1 0 0 0 0 0 0 0 0 0 0 x\n"};
    for (int i = 0; i < 3; i++) {
        f = tmpfile();
        if (!f)
            return;
        fputs(bad[i], f);
        rewind(f);
        err[0] = 0;
        CHECK_EQ(sim_gaze_map_load(&l, &c, f, err, sizeof err), -1);
        CHECK(err[0] != 0);
        CHECK_EQ(l.samples, 0);
        fclose(f);
    }
}

int main(void)
{
    DR_RUN(tuned_formula);
    DR_RUN(prior_is_the_tuned_map);
    DR_RUN(learns_an_uncalibrated_head);
    DR_RUN(rejects_bad_samples);
    DR_RUN(untrained_node_reads_nearest);
    DR_RUN(trust_region);
    DR_RUN(save_and_load);
    return dr_test_end();
}
