/* safety.c: torque saturation, joint-limit guard, feedback watchdog. */
#include "firmware/safety.h"

#include "firmware/core.h"

/* Default soft limits (rad) per joint: shoulder, elbow (one pair per joint of common/dims.h). */
DR_STATIC_ASSERT(DR_N_JOINTS == 2, "safety.c: give every joint its default limits");
static const dr_rad_q16_t k_q_min[DR_N_JOINTS] = {DR_Q16_RATIO(-160, 100), DR_Q16_RATIO(90, 100)};
static const dr_rad_q16_t k_q_max[DR_N_JOINTS] = {DR_Q16_RATIO(70, 100), DR_Q16_RATIO(290, 100)};

/* 8 N m, soft limits = actuator span + 0.1 rad, margin 0.2 rad, watchdog 50 ms. */
void dr_safety_cfg_default(dr_safety_cfg_t *cfg)
{
    for (int j = 0; j < DR_N_JOINTS; j++) {
        cfg->torque_max[j] = DR_Q16_INT(8);
        cfg->q_min[j] = k_q_min[j];
        cfg->q_max[j] = k_q_max[j];
    }
    cfg->limit_margin = DR_Q16_RATIO(20, 100);
    cfg->watchdog_us = 50000u;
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
    return 0;
}

/* No feedback seen; the watchdog starts at the next dr_safety_feedback. */
void dr_safety_reset(dr_safety_t *s)
{
    for (int j = 0; j < DR_N_JOINTS; j++)
        s->last_fresh_us[j] = 0u;
    s->have_q = 0u;
    s->armed = 0u;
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
        if ((int64_t)q[j] > (int64_t)cfg->q_max[j] + cfg->limit_margin ||
            (int64_t)q[j] < (int64_t)cfg->q_min[j] - cfg->limit_margin)
            rep->past_hard |= bit;
        if (tau[j] > cfg->torque_max[j] || tau[j] < -cfg->torque_max[j]) {
            tau[j] = dr_clamp32(tau[j], -cfg->torque_max[j], cfg->torque_max[j]);
            rep->clamped |= bit;
        }
    }
}
