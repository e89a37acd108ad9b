/* field.c: actuators, primitives, torque field and equilibrium point (Eqs. 1, 4-6, 12). */
#include "firmware/field.h"

#include "firmware/core.h"

/* Default geometry (field.h) and the paper's I (Eq. 5 table). */
void dr_field_cfg_default(dr_field_cfg_t *cfg)
{
    /* The paper's table of I (section 2.1.1): rows primitives, columns actuators 1..4. */
    static const uint8_t k_conn[DR_N_PRIMS][DR_N_ACTS] = {
        {1, 0, 1, 0}, {0, 1, 0, 1}, {1, 0, 0, 1}, {0, 1, 1, 0}};
    static const uint8_t k_joint[DR_N_ACTS] = {0, 0, 1, 1};
    const dr_rad_q16_t q0[DR_N_ACTS] = {DR_FIELD_Q0_SHOULDER_HI, DR_FIELD_Q0_SHOULDER_LO,
                                        DR_FIELD_Q0_ELBOW_LO, DR_FIELD_Q0_ELBOW_HI};
    for (int i = 0; i < DR_N_ACTS; i++) {
        cfg->act_joint[i] = k_joint[i];
        cfg->kappa[i] = DR_FIELD_KAPPA_DEFAULT;
        cfg->q0[i] = q0[i];
        for (int j = 0; j < DR_N_PRIMS; j++)
            cfg->conn[j][i] = k_conn[j][i];
    }
    for (int j = 0; j < DR_N_JOINTS; j++)
        cfg->damping[j] = DR_FIELD_DAMPING_DEFAULT;
}

/* Joints, kappa in (0, 1000] N m/rad, |q0| <= 2 pi, I of 0/1 driving every actuator. */
int dr_field_cfg_check(const dr_field_cfg_t *cfg)
{
    if (!cfg)
        return DR_ECFG_NULL;
    uint8_t joints_used = 0;
    for (int i = 0; i < DR_N_ACTS; i++) {
        if (cfg->act_joint[i] >= DR_N_JOINTS)
            return DR_ECFG_FIELD_JOINT;
        joints_used = (uint8_t)(joints_used | (1u << cfg->act_joint[i]));
        if (cfg->kappa[i] <= 0 || cfg->kappa[i] > DR_Q16_INT(1000))
            return DR_ECFG_FIELD_KAPPA;
        if (cfg->q0[i] < -DR_RAD_Q16_2PI || cfg->q0[i] > DR_RAD_Q16_2PI)
            return DR_ECFG_FIELD_JOINT;
        int driven = 0;
        for (int j = 0; j < DR_N_PRIMS; j++) {
            if (cfg->conn[j][i] > 1)
                return DR_ECFG_FIELD_CONN;
            driven += cfg->conn[j][i];
        }
        if (!driven)
            return DR_ECFG_FIELD_CONN;
    }
    if (joints_used != DR_JOINTS_ALL)
        return DR_ECFG_FIELD_JOINT;
    for (int j = 0; j < DR_N_JOINTS; j++)
        if (cfg->damping[j] < 0 || cfg->damping[j] > DR_Q16_INT(100))
            return DR_ECFG_FIELD_DAMPING;
    return 0;
}

/* The per-tick loops below (over DR_N_PRIMS and DR_N_ACTS) fully unrolled: GCC at -O2 keeps
 * them rolled, which cost the Cortex-M4 control tick ~150 instructions (tools/bench). */
#if defined(__GNUC__) && !defined(__clang__)
#define FIELD_UNROLL _Pragma("GCC unroll 8")
#else
#define FIELD_UNROLL
#endif

/* a_i = sum_j I_ji clamp(C_j, 0, 1) (Eqs. 4-5); I_ji != 0 counts as 1. This runs in every
 * control tick: when every I_ji is 0 or 1 (a checked configuration) as a multiply-add. */
static inline void field_act(int32_t a[DR_N_ACTS], const dr_field_cfg_t *cfg,
                             const dr_act_q16_t c[DR_N_PRIMS])
{
    uint32_t cc[DR_N_PRIMS], big = 0u;
    FIELD_UNROLL for (int j = 0; j < DR_N_PRIMS; j++)
        cc[j] = (uint32_t)dr_clamp32(c[j], 0, DR_ACT_Q16_ONE);
    /* the multiply-add and the 0/1 test in one pass over I (each entry loaded once) */
    FIELD_UNROLL for (int i = 0; i < DR_N_ACTS; i++) {
        uint32_t s = 0u; /* <= DR_N_PRIMS 2^16 */
        FIELD_UNROLL for (int j = 0; j < DR_N_PRIMS; j++) {
            uint32_t k = cfg->conn[j][i];
            s += cc[j] * k;
            big |= k;
        }
        a[i] = (int32_t)s;
    }
    if (big > 1u) /* an I_ji > 1 (not a checked configuration): it counts as 1 */
        FIELD_UNROLL for (int i = 0; i < DR_N_ACTS; i++) {
            uint32_t s = 0u;
            FIELD_UNROLL for (int j = 0; j < DR_N_PRIMS; j++)
                s += cfg->conn[j][i] ? cc[j] : 0u;
            a[i] = (int32_t)s;
        }
}

/* a_i = sum_j I_ji clamp(C_j, 0, 1) (Eqs. 4-5). */
void dr_field_act(dr_act_q16_t a[DR_N_ACTS], const dr_field_cfg_t *cfg,
                  const dr_act_q16_t c[DR_N_PRIMS])
{
    field_act(a, cfg, c);
}

/* x - y saturated to 32 bits (= dr_q16_sub), in 32-bit arithmetic: it overflowed iff x and
 * y differ in sign and the difference's sign is not x's. */
static inline int32_t field_sub_sat(int32_t x, int32_t y)
{
    uint32_t d = (uint32_t)x - (uint32_t)y;
    if ((int32_t)(((uint32_t)x ^ (uint32_t)y) & ((uint32_t)x ^ d)) < 0)
        return x < 0 ? INT32_MIN : INT32_MAX;
    return (int32_t)d;
}

/* round(p / 2^16), ties away from zero (= p >= 0 ? (p + 2^15) >> 16 : -((-p + 2^15) >> 16)),
 * |p| < 2^62: for p < 0, -floor((-p + 2^15) / 2^16) = floor((p + 2^15 - 1) / 2^16). */
static inline int64_t field_round16(int64_t p)
{
    return (p + 32768 - (p < 0)) >> 16;
}

/* T_j = -sum_{i on j} a_i kappa_i (q_j - q0_i) - b_j qd_j (Eqs. 1, 6). */
void dr_field_torque(dr_nm_q16_t tau[DR_N_JOINTS], const dr_field_cfg_t *cfg,
                     const dr_act_q16_t c[DR_N_PRIMS], const dr_rad_q16_t q[DR_N_JOINTS],
                     const dr_radps_q16_t qd[DR_N_JOINTS])
{
    int32_t a[DR_N_ACTS];
    int64_t acc[DR_N_JOINTS];
    FIELD_UNROLL for (int j = 0; j < DR_N_JOINTS; j++)
        acc[j] = 0;
    field_act(a, cfg, c);
    /* acc[j] is indexed by each actuator's joint: kept in registers, each actuator's term
     * added to the joint it drives by comparison (DR_N_JOINTS is small) */
    FIELD_UNROLL for (int i = 0; i < DR_N_ACTS; i++) {
        int j = cfg->act_joint[i] < DR_N_JOINTS ? cfg->act_joint[i] : 0;
        uint32_t k = cfg->kappa[i] > 0 ? (uint32_t)cfg->kappa[i] : 0u;
        /* a <= 4 (2^18), kappa <= 2^31: a kappa in Q16 saturated to 32 bits (>= 0) */
        uint64_t ak64 = (uint64_t)(uint32_t)a[i] * k + 32768u; /* < 2^50 */
        uint32_t hi = (uint32_t)(ak64 >> 32), lo = (uint32_t)ak64;
        int32_t ak = hi >= 0x8000u ? INT32_MAX : (int32_t)((hi << 16) | (lo >> 16));
        int32_t dq = field_sub_sat(q[j], cfg->q0[i]); /* Q16 rad */
        int64_t t = field_round16((int64_t)ak * dq);  /* Q32 N m (32x32) to Q16 */
        FIELD_UNROLL for (int jj = 0; jj < DR_N_JOINTS; jj++)
            if (jj == j)
                acc[jj] -= t;
    }
    FIELD_UNROLL for (int j = 0; j < DR_N_JOINTS; j++) {
        if (qd) /* dr_q16_mul(b_j, qd_j): rounded, saturated */
            acc[j] -= dr_sat32(field_round16((int64_t)cfg->damping[j] * qd[j]));
        tau[j] = dr_sat32(acc[j]);
    }
}

/* q*_j = sum a_i kappa_i q0_i / sum a_i kappa_i over the actuators on joint j (Eq. 12). */
int dr_field_equilibrium(dr_rad_q16_t q[DR_N_JOINTS], const dr_field_cfg_t *cfg,
                         const dr_act_q16_t c[DR_N_PRIMS])
{
    dr_act_q16_t a[DR_N_ACTS];
    int64_t num[DR_N_JOINTS] = {0}, den[DR_N_JOINTS] = {0};
    int rc = 0;
    dr_field_act(a, cfg, c);
    for (int i = 0; i < DR_N_ACTS; i++) {
        int j = cfg->act_joint[i] < DR_N_JOINTS ? cfg->act_joint[i] : 0;
        int64_t k = cfg->kappa[i] > 0 ? cfg->kappa[i] : 0;
        int64_t ak = ((int64_t)a[i] * k) >> 8; /* Q24, <= 2^36 */
        num[j] += ak * cfg->q0[i];             /* Q40, <= 2^57 */
        den[j] += ak;
    }
    for (int j = 0; j < DR_N_JOINTS; j++) {
        if (den[j] <= 0) {
            rc = DR_EFIELD_ZERO;
            continue;
        }
        int64_t h = den[j] / 2;
        q[j] = dr_sat32((num[j] >= 0 ? num[j] + h : num[j] - h) / den[j]);
    }
    return rc;
}

/* The two actuators (A, B) on joint j; 0 if not exactly two with distinct q0. */
static int field_pair(int *ia, int *ib, const dr_field_cfg_t *cfg, int j)
{
    int n = 0;
    for (int i = 0; i < DR_N_ACTS; i++) {
        if (cfg->act_joint[i] != j)
            continue;
        if (n == 0)
            *ia = i;
        else if (n == 1)
            *ib = i;
        n++;
    }
    return n == 2 && cfg->q0[*ia] != cfg->q0[*ib];
}

/* d_p = f_0(p) f_1(p), f_j = s_j or 1 - s_j (inverse of Eq. 12, see field.h). */
int dr_field_direction(dr_act_q16_t d[DR_N_PRIMS], const dr_field_cfg_t *cfg,
                       const dr_rad_q16_t q[DR_N_JOINTS])
{
    int ia[DR_N_JOINTS], ib[DR_N_JOINTS];
    int64_t s[DR_N_JOINTS];
    dr_act_q16_t out[DR_N_PRIMS];
    uint8_t seen = 0;
    for (int p = 0; p < DR_N_PRIMS; p++)
        d[p] = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        if (!field_pair(&ia[j], &ib[j], cfg, j))
            return DR_EFIELD_TABLE;
        /* w = (q - q0_B)/(q0_A - q0_B) in [0, 1]: share of A's torque at equilibrium. */
        int64_t span = (int64_t)cfg->q0[ia[j]] - cfg->q0[ib[j]];
        int64_t off = (int64_t)q[j] - cfg->q0[ib[j]];
        int64_t w = (off * 65536 + (((off >= 0) == (span > 0)) ? span / 2 : -span / 2)) / span;
        w = w < 0 ? 0 : (w > 65536 ? 65536 : w);
        int64_t ka = cfg->kappa[ia[j]] > 0 ? cfg->kappa[ia[j]] : 1;
        int64_t kb = cfg->kappa[ib[j]] > 0 ? cfg->kappa[ib[j]] : 1;
        int64_t nu = w * kb, de = w * kb + (65536 - w) * ka; /* Q32, <= 2^43 */
        s[j] = (nu * 65536 + de / 2) / de;
    }
    for (int p = 0; p < DR_N_PRIMS; p++) {
        int64_t f[DR_N_JOINTS];
        int code = 0;
        for (int i = 0; i < DR_N_ACTS; i++) {
            if (!cfg->conn[p][i])
                continue;
            int j = cfg->act_joint[i];
            if (i != ia[j] && i != ib[j])
                return DR_EFIELD_TABLE;
            code += (i == ia[j] ? 0 : 1) << j;
        }
        int n_on = 0;
        for (int i = 0; i < DR_N_ACTS; i++)
            n_on += cfg->conn[p][i];
        if (n_on != DR_N_JOINTS || (seen & (1u << code)))
            return DR_EFIELD_TABLE;
        /* each joint exactly once: both actuators of a primitive on different joints */
        for (int j = 0; j < DR_N_JOINTS; j++) {
            int on_a = cfg->conn[p][ia[j]], on_b = cfg->conn[p][ib[j]];
            if (on_a + on_b != 1)
                return DR_EFIELD_TABLE;
            f[j] = on_a ? s[j] : 65536 - s[j];
        }
        seen = (uint8_t)(seen | (1u << code));
        out[p] = (dr_act_q16_t)((f[0] * f[1] + 32768) >> 16);
    }
    /* make sum(d) exactly 1 by correcting the largest component (rounding, <= 2 LSB) */
    int32_t sum = 0;
    int big = 0;
    for (int p = 0; p < DR_N_PRIMS; p++) {
        sum += out[p];
        if (out[p] > out[big])
            big = p;
    }
    out[big] += DR_ACT_Q16_ONE - sum;
    for (int p = 0; p < DR_N_PRIMS; p++)
        d[p] = out[p];
    return 0;
}
