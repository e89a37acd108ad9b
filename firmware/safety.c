/* safety.c: torque saturation, joint-limit guard, feedback watchdog, plausibility. */
#include "firmware/safety.h"

#include "firmware/core.h"

/* Default soft limits (rad) per joint: shoulder, elbow (one pair per joint of common/dims.h). */
DR_STATIC_ASSERT(DR_N_JOINTS == 2, "safety.c: give every joint its default limits");
static const dr_rad_q16_t k_q_min[DR_N_JOINTS] = {DR_Q16_RATIO(-160, 100), DR_Q16_RATIO(90, 100)};
static const dr_rad_q16_t k_q_max[DR_N_JOINTS] = {DR_Q16_RATIO(70, 100), DR_Q16_RATIO(290, 100)};

/* 8 N m, soft limits = actuator span + 0.1 rad, margin 0.2 rad, watchdog 50 ms; 20 rad/s,
 * 0.05 rad, estimates >= 1 ms apart, freeze check off (0.05 N m). */
void dr_safety_cfg_default(dr_safety_cfg_t *cfg)
{
    for (int j = 0; j < DR_N_JOINTS; j++) {
        cfg->torque_max[j] = DR_Q16_INT(8);
        cfg->q_min[j] = k_q_min[j];
        cfg->q_max[j] = k_q_max[j];
    }
    cfg->limit_margin = DR_Q16_RATIO(20, 100);
    cfg->watchdog_us = 50000u;
    cfg->speed_max = DR_Q16_INT(20);
    cfg->jump_margin = DR_Q16_RATIO(5, 100);
    cfg->est_period_us = 1000u;
    cfg->freeze_us = 0u;
    cfg->freeze_torque = DR_Q16_RATIO(5, 100);
}

/* torque_max > 0, q_min < q_max, margin >= 0, watchdog > 0. */
int dr_safety_cfg_check(const dr_safety_cfg_t *cfg)
{
    if (!cfg)
        return DR_ECFG_NULL;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        if (cfg->torque_max[j] <= 0)
            return DR_ECFG_SAFETY_TORQUE;
        if (cfg->q_min[j] >= cfg->q_max[j])
            return DR_ECFG_SAFETY_LIMITS;
    }
    if (cfg->limit_margin < 0)
        return DR_ECFG_SAFETY_LIMITS;
    if (cfg->watchdog_us == 0u)
        return DR_ECFG_SAFETY_WATCHDOG;
    if (cfg->speed_max < 0 || cfg->jump_margin < 0 || cfg->freeze_torque < 0)
        return DR_ECFG_SAFETY_WATCHDOG; /* the plausibility checks watch the feedback too */
    return 0;
}

/* reset + counters zero. */
void dr_safety_init(dr_safety_t *s)
{
    dr_safety_reset(s);
    for (int j = 0; j < DR_N_JOINTS; j++) {
        s->est_q[j] = 0;
        s->est_qd[j] = 0;
        s->est_us[j] = 0u;
        s->same_since_us[j] = 0u;
        s->frm_q[j] = 0;
        s->frm_us[j] = 0u;
    }
    s->framed = 0u;
    s->lie_jumps = s->lie_speeds = s->lie_frozen = 0u;
}

/* No feedback seen; the watchdog starts at the next dr_safety_feedback. */
void dr_safety_reset(dr_safety_t *s)
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        s->last_fresh_us[j] = 0u;
    s->have_q = 0u;
    s->armed = 0u;
    s->have_est = 0u;
    s->same = 0u;
    s->have_frm = 0u;
    s->frm_found = 0u;
}

/* expired = exists j: now - last_fresh_j > watchdog_us. */
int dr_safety_feedback(dr_safety_t *s, const dr_safety_cfg_t *cfg, uint8_t fresh, dr_us_t now_us)
{
    if (!s->armed) {
        for (int j = 0; j < DR_N_JOINTS; j++)
            s->last_fresh_us[j] = now_us;
        s->armed = 1u;
    }
    int expired = 0;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        if (fresh & (1u << j)) {
            s->last_fresh_us[j] = now_us;
            s->have_q = (uint8_t)(s->have_q | (1u << j));
        } else if (dr_us_elapsed(now_us, s->last_fresh_us[j]) > cfg->watchdog_us) {
            expired = 1;
        }
    }
    return expired;
}

/* 2^32 / 1e6 rounded up (x / 1e6 = (x * 4295) >> 32 within 1e-5), read as a volatile. */
static const volatile uint32_t k_inv_1e6_q32 = 4295u;

/* v_max dt + m (Q16 rad) for dt <= 2^20 us: Q16 rad/s x us / 1e6 = Q16 rad, without a 64-bit
 * division (the M4 has none): x / 1e6 = (x * 4295) >> 32 within 1e-5 relative, x * 4295 in 64
 * bits (speed < 2^31, dt <= 2^20); taken from x's halves, exact: two multiplies by a constant
 * GCC cannot see (it expands a constant product into ~25 shifts and adds). */
static inline int64_t safety_allowed_jump(uint32_t vmax, uint32_t dt_cap, int32_t margin)
{
    uint64_t x = (uint64_t)vmax * dt_cap;
    uint32_t xl = (uint32_t)x, xh = (uint32_t)(x >> 32), k = k_inv_1e6_q32;
    uint32_t hi = xh * k + (uint32_t)(((uint64_t)xl * k) >> 32);
    return (int64_t)hi + (int64_t)margin;
}

/* |x - y| of two 32-bit values, exact in 32 bits (< 2^32). */
static inline uint32_t absdiff32(int32_t x, int32_t y)
{
    return x >= y ? (uint32_t)x - (uint32_t)y : (uint32_t)y - (uint32_t)x;
}

/* |x| > lim for lim > 0, in 32 bits (|INT32_MIN| = 2^31 > any lim). */
static inline int abs_over(int32_t x, int32_t lim)
{
    return x > lim || x < -lim;
}

/* |x| >= lim, in 32 bits (always for lim <= 0). */
static inline int abs_at_least(int32_t x, int32_t lim)
{
    uint32_t a = x < 0 ? 0u - (uint32_t)x : (uint32_t)x;
    return lim <= 0 || a >= (uint32_t)lim;
}

/* jump: |q - q_prev| > v_max max(dt, T_est) + m, dt the arrival interval, T_est the least
 * interval of the driver's estimates: a burst's frames are checked one after the other. */
uint8_t dr_safety_estimate(dr_safety_t *s, const dr_safety_cfg_t *cfg, unsigned j,
                           dr_rad_q16_t q, dr_us_t now_us)
{
    if (j >= DR_N_JOINTS)
        return 0u;
    uint8_t bit = (uint8_t)(1u << j), found = 0u;
    const int32_t vmax = cfg->speed_max; /* >= 0 (a checked configuration) */
    s->framed = (uint8_t)(s->framed | bit);
    if ((s->have_frm & bit) && vmax > 0) {
        uint32_t dt_us = dr_us_elapsed(now_us, s->frm_us[j]);
        if (dt_us < cfg->est_period_us)
            dt_us = cfg->est_period_us;
        uint32_t dt_cap = dt_us < (1u << 20) ? dt_us : (1u << 20); /* as dr_safety_plausible */
        if ((int64_t)absdiff32(q, s->frm_q[j]) >
            safety_allowed_jump((uint32_t)vmax, dt_cap, cfg->jump_margin)) {
            found = DR_SAFETY_LIE_JUMP;
            s->lie_jumps++;
            s->frm_found = (uint8_t)(s->frm_found | found);
        }
    }
    s->frm_q[j] = q;
    s->frm_us[j] = now_us;
    s->have_frm = (uint8_t)(s->have_frm | bit);
    return found;
}

/* jump: |dq| > v_max dt + m (joints without dr_safety_estimate; theirs: what it found); speed: |qd| > v_max; frozen: (q, qd) = prev for freeze_us under
 * |tau| >= freeze_torque. This runs in every control tick: 32-bit arithmetic where it is exact
 * (the M4 tick budget), the same verdicts as the 64-bit form. */
uint8_t dr_safety_plausible(dr_safety_t *s, const dr_safety_cfg_t *cfg,
                            const dr_rad_q16_t q[DR_N_JOINTS], const dr_radps_q16_t qd[DR_N_JOINTS],
                            const dr_nm_q16_t tau_prev[DR_N_JOINTS], uint8_t fresh,
                            dr_us_t now_us)
{
    uint8_t found = s->frm_found;
    s->frm_found = 0u;
    const int32_t vmax = cfg->speed_max; /* >= 0 (a checked configuration) */
    uint32_t dt_prev = 0xFFFFFFFFu; /* the last joint's capped dt and its allowed jump: the */
    int64_t allowed = 0;            /* joints' estimates usually come in the same tick */
    for (int j = 0; j < DR_N_JOINTS; j++) {
        uint8_t bit = (uint8_t)(1u << j);
        if (!(fresh & bit))
            continue;
        if (s->have_est & bit) {
            if (vmax > 0 && !(s->framed & bit)) {
                /* dt capped at 2^20 us (1.05 s, where the allowed jump already exceeds any
                 * joint's range) */
                uint32_t dt_us = dr_us_elapsed(now_us, s->est_us[j]);
                uint32_t dt_cap = dt_us < (1u << 20) ? dt_us : (1u << 20);
                if (dt_cap != dt_prev) {
                    dt_prev = dt_cap;
                    allowed = safety_allowed_jump((uint32_t)vmax, dt_cap, cfg->jump_margin);
                }
                if ((int64_t)absdiff32(q[j], s->est_q[j]) > allowed) {
                    found |= DR_SAFETY_LIE_JUMP;
                    s->lie_jumps++;
                }
            }
            if (cfg->freeze_us == 0u || q[j] != s->est_q[j] || qd[j] != s->est_qd[j] ||
                !abs_at_least(tau_prev[j], cfg->freeze_torque)) {
                s->same = (uint8_t)(s->same & ~bit);
            } else if (!(s->same & bit)) {
                s->same = (uint8_t)(s->same | bit);
                s->same_since_us[j] = s->est_us[j];
            } else if (dr_us_elapsed(now_us, s->same_since_us[j]) >= cfg->freeze_us) {
                found |= DR_SAFETY_LIE_FROZEN;
                s->lie_frozen++;
                s->same = (uint8_t)(s->same & ~bit);
            }
        }
        if (vmax > 0 && abs_over(qd[j], vmax)) {
            found |= DR_SAFETY_LIE_SPEED;
            s->lie_speeds++;
        }
        s->est_q[j] = q[j];
        s->est_qd[j] = qd[j];
        s->est_us[j] = now_us;
        s->have_est = (uint8_t)(s->have_est | bit);
    }
    return found;
}

/* tau_j = 0 if pushing past a soft limit; tau_j = clamp(tau_j, +-torque_max_j). */
void dr_safety_apply(dr_nm_q16_t tau[DR_N_JOINTS], dr_safety_report_t *rep,
                     const dr_safety_cfg_t *cfg, const dr_rad_q16_t q[DR_N_JOINTS])
{
    rep->clamped = rep->guarded = rep->past_hard = 0u;
    for (int j = 0; j < DR_N_JOINTS; j++) {
        uint8_t bit = (uint8_t)(1u << j);
        if ((q[j] > cfg->q_max[j] && tau[j] > 0) || (q[j] < cfg->q_min[j] && tau[j] < 0)) {
            tau[j] = 0;
            rep->guarded |= bit;
        }
        /* q > q_max + margin or q < q_min - margin, in 32 bits for margin >= 0 (a checked
         * configuration; |q - limit| is exact as uint32) */
        int32_t mg = cfg->limit_margin;
        if (mg >= 0 ? (q[j] > cfg->q_max[j] && (uint32_t)q[j] - (uint32_t)cfg->q_max[j] > (uint32_t)mg) ||
                          (q[j] < cfg->q_min[j] && (uint32_t)cfg->q_min[j] - (uint32_t)q[j] > (uint32_t)mg)
                    : ((int64_t)q[j] > (int64_t)cfg->q_max[j] + mg ||
                       (int64_t)q[j] < (int64_t)cfg->q_min[j] - mg))
            rep->past_hard |= bit;
        if (tau[j] > cfg->torque_max[j] || tau[j] < -cfg->torque_max[j]) {
            tau[j] = dr_clamp32(tau[j], -cfg->torque_max[j], cfg->torque_max[j]);
            rep->clamped |= bit;
        }
    }
}
