/* test_safety.c: firmware/safety.c: torque saturation, the joint-limit guard, the watchdog. */
#include "firmware/core.h"
#include "firmware/safety.h"
#include "tests/testlib.h"

int main(void)
{
    dr_safety_cfg_t cfg;
    dr_safety_cfg_default(&cfg);
    CHECK_EQ(dr_safety_cfg_check(&cfg), 0);
    CHECK_EQ(cfg.watchdog_us, 50000u);
    dr_safety_report_t rep;
    const dr_rad_q16_t q_mid[DR_N_JOINTS] = {0, DR_Q16_INT(2)};

    /* saturation at +-torque_max, both signs, extreme values */
    dr_nm_q16_t t[DR_N_JOINTS] = {INT32_MAX, INT32_MIN};
    dr_safety_apply(t, &rep, &cfg, q_mid);
    CHECK_EQ(t[0], cfg.torque_max[0]);
    CHECK_EQ(t[1], -cfg.torque_max[1]);
    CHECK_EQ(rep.clamped, 3);
    CHECK_EQ(rep.guarded, 0);
    t[0] = cfg.torque_max[0];
    t[1] = -cfg.torque_max[1] + 1;
    dr_safety_apply(t, &rep, &cfg, q_mid);
    CHECK_EQ(rep.clamped, 0);
    CHECK_EQ(t[0], cfg.torque_max[0]);

    /* guard: past q_max no positive torque, past q_min no negative one; inward torque kept */
    const dr_rad_q16_t q_hi[DR_N_JOINTS] = {cfg.q_max[0] + 10, cfg.q_min[1] - 10};
    t[0] = DR_Q16_INT(1);
    t[1] = -DR_Q16_INT(1);
    dr_safety_apply(t, &rep, &cfg, q_hi);
    CHECK(t[0] == 0 && t[1] == 0);
    CHECK_EQ(rep.guarded, 3);
    CHECK_EQ(rep.past_hard, 0);
    t[0] = -DR_Q16_INT(1);
    t[1] = DR_Q16_INT(1);
    dr_safety_apply(t, &rep, &cfg, q_hi);
    CHECK(t[0] == -DR_Q16_INT(1) && t[1] == DR_Q16_INT(1));
    CHECK_EQ(rep.guarded, 0);
    /* past the limit by more than the margin: flagged */
    const dr_rad_q16_t q_far[DR_N_JOINTS] = {cfg.q_max[0] + cfg.limit_margin + 1, INT32_MIN};
    dr_safety_apply(t, &rep, &cfg, q_far);
    CHECK_EQ(rep.past_hard, 3);
    const dr_rad_q16_t q_edge[DR_N_JOINTS] = {cfg.q_max[0] + cfg.limit_margin, cfg.q_min[1] - cfg.limit_margin};
    dr_safety_apply(t, &rep, &cfg, q_edge);
    CHECK_EQ(rep.past_hard, 0);

    /* watchdog: armed at the first tick, per joint, wraps correctly */
    dr_safety_t s;
    dr_safety_reset(&s);
    dr_us_t t0 = 0xFFFF0000u; /* wraps 65 ms later */
    CHECK_EQ(dr_safety_feedback(&s, &cfg, 0, t0), 0);
    CHECK_EQ(s.have_q, 0);
    CHECK_EQ(dr_safety_feedback(&s, &cfg, 0, t0 + 50000u), 0);    /* exactly 50 ms: ok */
    CHECK_EQ(dr_safety_feedback(&s, &cfg, 0, t0 + 50001u), 1);    /* never seen: trips */
    dr_safety_reset(&s);
    CHECK_EQ(dr_safety_feedback(&s, &cfg, 3, t0), 0);
    CHECK_EQ(s.have_q, 3);
    int ok = 1;
    for (uint32_t k = 1; k <= 100; k++) /* joint 0 fresh every ms, joint 1 every 40 ms */
        ok &= dr_safety_feedback(&s, &cfg, (uint8_t)(1u | ((k % 40u) == 0 ? 2u : 0u)),
                                 t0 + 1000u * k) == 0;
    CHECK(ok);
    /* joint 1 then goes silent: trips 50 ms after its last estimate (at k = 80) */
    int tripped_at = -1;
    for (uint32_t k = 101; k <= 200 && tripped_at < 0; k++)
        if (dr_safety_feedback(&s, &cfg, 1u, t0 + 1000u * k))
            tripped_at = (int)k;
    CHECK_EQ(tripped_at, 131);

    /* configuration errors */
    dr_safety_cfg_t b = cfg;
    b.torque_max[1] = 0;
    CHECK_EQ(dr_safety_cfg_check(&b), DR_ECFG_SAFETY_TORQUE);
    b = cfg;
    b.q_min[0] = b.q_max[0];
    CHECK_EQ(dr_safety_cfg_check(&b), DR_ECFG_SAFETY_LIMITS);
    b = cfg;
    b.limit_margin = -1;
    CHECK_EQ(dr_safety_cfg_check(&b), DR_ECFG_SAFETY_LIMITS);
    b = cfg;
    b.watchdog_us = 0;
    CHECK_EQ(dr_safety_cfg_check(&b), DR_ECFG_SAFETY_WATCHDOG);
    return dr_test_end();
}
