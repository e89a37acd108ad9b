/* test_field.c: firmware/field.c against Eqs. 1, 4-6 and 12 written here in double precision.
 * Tolerances: torque within 0.1 % of full scale (full scale = the default torque limit, 8 N m:
 * 8e-3 N m; the fixed-point error is in fact < 1e-4 N m and that is asserted too); equilibrium
 * point within 1e-3 rad; the inverse (direction) round trip within 1e-3 rad. */
#include <math.h>
#include <stdio.h>

#include "firmware/core.h"
#include "firmware/field.h"
#include "tests/testlib.h"

static double d16(int32_t x)
{
    return (double)x / 65536.0;
}

static int32_t q16(double x)
{
    return (int32_t)lround(x * 65536.0);
}

/* Eq. 1 + Eq. 6: T_j = sum_i [act i on j] (sum_p I_pi C_p) (-kappa_i (q_j - q0_i)) - b_j qd_j */
static void ref_torque(double tau[2], const dr_field_cfg_t *cfg, const double c[4],
                       const double q[2], const double qd[2])
{
    tau[0] = tau[1] = 0.0;
    for (int i = 0; i < 4; i++) {
        double a = 0.0;
        for (int p = 0; p < 4; p++)
            a += cfg->conn[p][i] * c[p];
        int j = cfg->act_joint[i];
        tau[j] += -a * d16(cfg->kappa[i]) * (q[j] - d16(cfg->q0[i]));
    }
    for (int j = 0; j < 2; j++)
        tau[j] -= d16(cfg->damping[j]) * qd[j];
}

/* Eq. 12 solved in double: q*_j = sum a_i k_i q0_i / sum a_i k_i. */
static void ref_equilibrium(double qs[2], const dr_field_cfg_t *cfg, const double c[4])
{
    double num[2] = {0, 0}, den[2] = {0, 0};
    for (int i = 0; i < 4; i++) {
        double a = 0.0;
        for (int p = 0; p < 4; p++)
            a += cfg->conn[p][i] * c[p];
        num[cfg->act_joint[i]] += a * d16(cfg->kappa[i]) * d16(cfg->q0[i]);
        den[cfg->act_joint[i]] += a * d16(cfg->kappa[i]);
    }
    qs[0] = num[0] / den[0];
    qs[1] = num[1] / den[1];
}

static uint32_t g_rng = 2463534242u;
static double urand(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return (g_rng >> 8) / 16777216.0;
}

/* The integer field as first written (64-bit, branchy): the fast dr_field_torque must give
 * these torques bit for bit, for any input and any configuration, checked or not. */
static void int_torque(int32_t tau[2], const dr_field_cfg_t *cfg, const int32_t c[4],
                       const int32_t q[2], const int32_t *qd)
{
    int32_t cc[4], a[4];
    int64_t acc[2] = {0, 0};
    for (int j = 0; j < 4; j++)
        cc[j] = dr_clamp32(c[j], 0, DR_ACT_Q16_ONE);
    for (int i = 0; i < 4; i++) {
        int32_t s = 0;
        for (int j = 0; j < 4; j++)
            s += cfg->conn[j][i] ? cc[j] : 0;
        a[i] = s;
    }
    for (int i = 0; i < 4; i++) {
        int j = cfg->act_joint[i] < 2 ? cfg->act_joint[i] : 0;
        int32_t k = cfg->kappa[i] > 0 ? cfg->kappa[i] : 0;
        int32_t ak = dr_sat32(((int64_t)a[i] * k + 32768) >> 16);
        int32_t dq = dr_q16_sub(q[j], cfg->q0[i]);
        int64_t p = (int64_t)ak * dq;
        acc[j] -= p >= 0 ? (p + 32768) >> 16 : -((-p + 32768) >> 16);
    }
    for (int j = 0; j < 2; j++) {
        if (qd)
            acc[j] -= (int64_t)dr_q16_mul(cfg->damping[j], qd[j]);
        tau[j] = dr_sat32(acc[j]);
    }
}

/* A 32-bit word with its magnitude spread over every scale (and the extremes). */
static int32_t any32(void)
{
    static const int32_t edge[] = {0, 1, -1, 32767, 32768, -32768, 65536, -65536,
                                   INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1};
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    uint32_t r = g_rng;
    if ((r & 15u) == 0u)
        return edge[(r >> 4) % (sizeof edge / sizeof edge[0])];
    int sh = (int)((r >> 4) & 31u);
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return (int32_t)(g_rng >> sh) * ((r & 1u) ? -1 : 1);
}

int main(void)
{
    dr_field_cfg_t cfg;
    dr_field_cfg_default(&cfg);
    CHECK_EQ(dr_field_cfg_check(&cfg), 0);
    /* the paper's table */
    CHECK(cfg.conn[0][0] && cfg.conn[0][2] && cfg.conn[1][1] && cfg.conn[1][3]);
    CHECK(cfg.conn[2][0] && cfg.conn[2][3] && cfg.conn[3][1] && cfg.conn[3][2]);

    /* Eq. 6 over a grid of q, random C, random qd */
    double worst_t = 0.0, worst_e = 0.0, worst_closed = 0.0;
    for (int n = 0; n < 400; n++) {
        double c[4], q[2], qd[2], tr[2], qs[2];
        dr_act_q16_t ci[4];
        dr_rad_q16_t qi[2], qsi[2];
        dr_radps_q16_t qdi[2];
        dr_nm_q16_t t[2];
        for (int p = 0; p < 4; p++) {
            ci[p] = q16(urand());
            c[p] = d16(ci[p]);
        }
        qi[0] = q16(-1.6 + 2.3 * (n % 20) / 19.0);
        qi[1] = q16(0.9 + 2.0 * (n / 20) / 19.0);
        qdi[0] = q16(4.0 * urand() - 2.0);
        qdi[1] = q16(4.0 * urand() - 2.0);
        for (int j = 0; j < 2; j++) {
            q[j] = d16(qi[j]);
            qd[j] = d16(qdi[j]);
        }
        dr_field_torque(t, &cfg, ci, qi, qdi);
        ref_torque(tr, &cfg, c, q, qd);
        for (int j = 0; j < 2; j++)
            worst_t = fmax(worst_t, fabs(d16(t[j]) - tr[j]));
        /* Eq. 12 */
        CHECK_EQ(dr_field_equilibrium(qsi, &cfg, ci), 0);
        ref_equilibrium(qs, &cfg, c);
        /* the findings' closed form (1-based names) */
        double s = c[0] + c[1] + c[2] + c[3];
        double q1 = d16(cfg.q0[1]) + (d16(cfg.q0[0]) - d16(cfg.q0[1])) * (c[0] + c[2]) / s;
        double q2 = d16(cfg.q0[3]) + (d16(cfg.q0[2]) - d16(cfg.q0[3])) * (c[0] + c[3]) / s;
        for (int j = 0; j < 2; j++)
            worst_e = fmax(worst_e, fabs(d16(qsi[j]) - qs[j]));
        worst_closed = fmax(worst_closed, fmax(fabs(qs[0] - q1), fabs(qs[1] - q2)));
        /* the field vanishes at the equilibrium (no damping) */
        dr_nm_q16_t t0[2];
        dr_field_torque(t0, &cfg, ci, qsi, 0);
        CHECK(fabs(d16(t0[0])) < 1e-3 && fabs(d16(t0[1])) < 1e-3);
    }
    printf("field: worst torque error %.3g N m, equilibrium %.3g rad\n", worst_t, worst_e);
    CHECK(worst_t <= 0.001 * 8.0);
    CHECK(worst_t <= 1e-4);
    CHECK(worst_e <= 1e-3);
    CHECK(worst_closed <= 1e-12);

    /* no damping term when qd is NULL; damping alone at q = q0 balance */
    {
        const dr_act_q16_t z[4] = {0, 0, 0, 0};
        const dr_rad_q16_t q[2] = {0, DR_Q16_ONE};
        const dr_radps_q16_t qd[2] = {DR_Q16_ONE, -DR_Q16_INT(2)};
        dr_nm_q16_t t[2];
        dr_field_torque(t, &cfg, z, q, qd);
        CHECK_EQ(t[0], -cfg.damping[0]);
        CHECK_EQ(t[1], 2 * cfg.damping[1]);
        dr_field_torque(t, &cfg, z, q, 0);
        CHECK(t[0] == 0 && t[1] == 0);
    }
    /* activations outside [0, 1] are clamped, extreme q saturates instead of wrapping */
    {
        const dr_act_q16_t big[4] = {INT32_MAX, INT32_MAX, INT32_MAX, INT32_MAX};
        const dr_act_q16_t one[4] = {DR_Q16_ONE, DR_Q16_ONE, DR_Q16_ONE, DR_Q16_ONE};
        const dr_act_q16_t neg[4] = {INT32_MIN, -1, -5, INT32_MIN};
        const dr_rad_q16_t q[2] = {INT32_MAX, INT32_MIN};
        dr_nm_q16_t t1[2], t2[2];
        dr_field_torque(t1, &cfg, big, q, 0);
        dr_field_torque(t2, &cfg, one, q, 0);
        CHECK(t1[0] == t2[0] && t1[1] == t2[1]);
        CHECK(t1[0] < 0 && t1[1] > 0);
        dr_field_torque(t1, &cfg, neg, q, 0);
        CHECK(t1[0] == 0 && t1[1] == 0);
        dr_rad_q16_t qs[2] = {123, 456};
        CHECK_EQ(dr_field_equilibrium(qs, &cfg, neg), DR_EFIELD_ZERO);
        CHECK(qs[0] == 123 && qs[1] == 456);
    }

    /* inverse of Eq. 12: direction round trip over the actuators' span, sum exactly 1 */
    double worst_inv = 0.0;
    int sums = 1, nonneg = 1;
    for (int a = 0; a <= 20; a++) {
        for (int b = 0; b <= 20; b++) {
            dr_rad_q16_t q[2] = {q16(-1.5 + 2.1 * a / 20.0), q16(1.0 + 1.8 * b / 20.0)}, qs[2];
            dr_act_q16_t d[4];
            CHECK_EQ(dr_field_direction(d, &cfg, q), 0);
            sums &= d[0] + d[1] + d[2] + d[3] == DR_Q16_ONE;
            nonneg &= d[0] >= 0 && d[1] >= 0 && d[2] >= 0 && d[3] >= 0;
            if (a > 0 && a < 20 && b > 0 && b < 20) {
                CHECK_EQ(dr_field_equilibrium(qs, &cfg, d), 0);
                worst_inv = fmax(worst_inv, fmax(fabs(d16(qs[0] - q[0])), fabs(d16(qs[1] - q[1]))));
            }
        }
    }
    printf("field: worst inverse round trip %.3g rad\n", worst_inv);
    CHECK(sums && nonneg);
    CHECK(worst_inv <= 1e-3);
    /* outside the span: clamped to the nearest end */
    {
        dr_rad_q16_t q[2] = {DR_Q16_INT(3), DR_Q16_INT(-3)}, qs[2];
        dr_act_q16_t d[4];
        CHECK_EQ(dr_field_direction(d, &cfg, q), 0);
        dr_field_equilibrium(qs, &cfg, d);
        CHECK_NEAR(d16(qs[0]), d16(cfg.q0[0]), 1e-3);
        CHECK_NEAR(d16(qs[1]), d16(cfg.q0[2]), 1e-3);
    }
    /* unequal stiffnesses: the inverse accounts for kappa */
    {
        dr_field_cfg_t k = cfg;
        k.kappa[0] = DR_Q16_INT(2);
        k.kappa[1] = DR_Q16_INT(7);
        k.kappa[2] = DR_Q16_RATIO(5, 2);
        k.kappa[3] = DR_Q16_INT(9);
        CHECK_EQ(dr_field_cfg_check(&k), 0);
        double w = 0.0;
        for (int n = 0; n < 50; n++) {
            dr_rad_q16_t q[2] = {q16(-1.4 + 1.8 * urand()), q16(1.1 + 1.6 * urand())}, qs[2];
            dr_act_q16_t d[4];
            double dd[4], qr[2];
            CHECK_EQ(dr_field_direction(d, &k, q), 0);
            for (int p = 0; p < 4; p++)
                dd[p] = d16(d[p]);
            ref_equilibrium(qr, &k, dd);
            dr_field_equilibrium(qs, &k, d);
            w = fmax(w, fmax(fabs(qr[0] - d16(q[0])), fabs(qr[1] - d16(q[1]))));
            w = fmax(w, fmax(fabs(d16(qs[0] - q[0])), fabs(d16(qs[1] - q[1]))));
        }
        CHECK(w <= 1e-3);
    }
    /* a connection matrix not of the paper's kind has no product-form inverse */
    {
        dr_field_cfg_t bad = cfg;
        bad.conn[1][1] = 0;
        bad.conn[1][0] = 1; /* primitive 2 = primitive 1 + ... : duplicate pairing */
        bad.conn[1][3] = 0;
        bad.conn[1][2] = 1;
        dr_act_q16_t d[4] = {1, 1, 1, 1};
        const dr_rad_q16_t q[2] = {0, DR_Q16_INT(2)};
        CHECK_EQ(dr_field_direction(d, &bad, q), DR_EFIELD_TABLE);
        CHECK(d[0] == 0 && d[1] == 0 && d[2] == 0 && d[3] == 0);
    }
    /* configuration checks name the bad field */
    {
        dr_field_cfg_t b = cfg;
        b.act_joint[2] = 2;
        CHECK_EQ(dr_field_cfg_check(&b), DR_ECFG_FIELD_JOINT);
        b = cfg;
        b.act_joint[2] = 0;
        b.act_joint[3] = 0;
        CHECK_EQ(dr_field_cfg_check(&b), DR_ECFG_FIELD_JOINT);
        b = cfg;
        b.kappa[1] = 0;
        CHECK_EQ(dr_field_cfg_check(&b), DR_ECFG_FIELD_KAPPA);
        b = cfg;
        b.conn[0][0] = 2;
        CHECK_EQ(dr_field_cfg_check(&b), DR_ECFG_FIELD_CONN);
        b = cfg;
        b.conn[0][0] = b.conn[2][0] = 0;
        CHECK_EQ(dr_field_cfg_check(&b), DR_ECFG_FIELD_CONN);
        b = cfg;
        b.damping[1] = -1;
        CHECK_EQ(dr_field_cfg_check(&b), DR_ECFG_FIELD_DAMPING);
        CHECK_EQ(dr_field_cfg_check(0), DR_ECFG_NULL);
    }
    /* the fast field = the integer field as first written, bit for bit (random and extreme
     * activations, angles, speeds, stiffnesses, connections and joints) */
    {
        long differ = 0, n = 0;
        for (int it = 0; it < 200000; it++) {
            dr_field_cfg_t f = cfg;
            if (it % 4 == 1) {
                for (int i = 0; i < 4; i++) {
                    f.kappa[i] = any32();
                    f.q0[i] = any32();
                }
                f.damping[0] = any32();
                f.damping[1] = any32();
            }
            if (it % 8 == 3)
                for (int i = 0; i < 4; i++) {
                    f.act_joint[i] = (uint8_t)(any32() & 3);
                    for (int j = 0; j < 4; j++)
                        f.conn[j][i] = (uint8_t)(any32() % 3);
                }
            int32_t c[4], q[2], qd[2], t_fast[2], t_ref[2];
            for (int m = 0; m < 4; m++)
                c[m] = (it & 1) ? any32() : (int32_t)(any32() & 0x1FFFF);
            for (int j = 0; j < 2; j++) {
                q[j] = any32();
                qd[j] = any32();
            }
            const int32_t *qdp = (it % 5 == 0) ? 0 : qd;
            int_torque(t_ref, &f, c, q, qdp);
            dr_field_torque(t_fast, &f, c, q, qdp);
            differ += t_fast[0] != t_ref[0] || t_fast[1] != t_ref[1];
            n++;
        }
        printf("field: fast vs first integer form: %ld of %ld differ\n", differ, n);
        CHECK_EQ(differ, 0);
    }
    return dr_test_end();
}
