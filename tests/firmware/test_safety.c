/* test_safety.c: firmware/safety.c: torque saturation, the joint-limit guard, the watchdog, and
 * the plausibility of the estimates (jump, speed, frozen under torque; a burst after a gap is
 * tolerated). */
#include "firmware/core.h"
#include "firmware/safety.h"
#include "tests/testlib.h"

/* The plausibility checks on one joint's stream of estimates, 1 ms apart. */
static void test_plausible(void)
{
    dr_safety_cfg_t cfg;
    dr_safety_cfg_default(&cfg);
    CHECK_EQ(cfg.freeze_us, 0u); /* off by default */
    cfg.freeze_us = DR_SAFETY_FREEZE_US_ARM;
    CHECK_EQ(dr_safety_cfg_check(&cfg), 0);
    dr_safety_t s;
    dr_safety_init(&s);
    dr_rad_q16_t q[DR_N_JOINTS] = {0, DR_Q16_INT(2)};
    dr_radps_q16_t qd[DR_N_JOINTS] = {DR_Q16_INT(1), 0};
    const dr_nm_q16_t tau0[DR_N_JOINTS] = {0, 0};
    const dr_nm_q16_t tau1[DR_N_JOINTS] = {DR_Q16_INT(1), -DR_Q16_INT(1)};
    dr_us_t t = 1000;
    /* a joint moving at 1 rad/s (q += 1 mrad per ms): plausible for a long time */
    uint8_t any = 0;
    for (int k = 0; k < 2000; k++, t += 1000) {
        any |= dr_safety_plausible(&s, &cfg, q, qd, tau1, 3, t);
        q[0] += DR_Q16_RATIO(1, 1000);
        q[1] += (k & 1) ? 1 : -1; /* jitter of one Q16 step: not frozen */
    }
    CHECK_EQ(any, 0);
    /* a jump: 0.06 rad in 1 ms (allowed 20 rad/s x 1 ms + 0.05 = 0.07 rad: not yet), 0.2 rad */
    q[0] += DR_Q16_RATIO(6, 100);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t), 0);
    t += 1000;
    q[0] += DR_Q16_RATIO(20, 100);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t), DR_SAFETY_LIE_JUMP);
    CHECK_EQ(s.lie_jumps, 1u);
    /* after a 40 ms gap (a burst: only the latest counts) 0.8 rad is plausible: 20 x 0.04 */
    t += 40000;
    q[0] += DR_Q16_RATIO(80, 100);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t), 0);
    /* a speed beyond speed_max */
    t += 1000;
    qd[0] = DR_Q16_INT(25);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t), DR_SAFETY_LIE_SPEED);
    qd[0] = -DR_Q16_INT(25);
    t += 1000;
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t), DR_SAFETY_LIE_SPEED);
    qd[0] = 0;
    /* frozen under torque: identical estimates for 100 ms with |tau| >= 0.25 N m */
    uint8_t r = 0;
    int k_found = -1;
    for (int k = 0; k < 150 && !r; k++) {
        t += 1000;
        r = dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t);
        if (r)
            k_found = k;
    }
    CHECK_EQ(r, DR_SAFETY_LIE_FROZEN);
    CHECK(k_found >= 99 && k_found <= 101);
    CHECK_EQ(s.lie_frozen, 1u);
    /* the same estimates without torque (an arm at rest): tolerated */
    r = 0;
    for (int k = 0; k < 300; k++, t += 1000)
        r |= dr_safety_plausible(&s, &cfg, q, qd, tau0, 1, t);
    CHECK_EQ(r, 0);
    /* torque that drops below freeze_torque restarts the run */
    r = 0;
    for (int k = 0; k < 300; k++, t += 1000)
        r |= dr_safety_plausible(&s, &cfg, q, qd, (k % 80) ? tau1 : tau0, 1, t);
    CHECK_EQ(r, 0);
    /* freeze check off: never frozen */
    cfg.freeze_us = 0;
    r = 0;
    for (int k = 0; k < 300; k++, t += 1000)
        r |= dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t);
    CHECK_EQ(r, 0);
    /* not fresh: nothing checked, nothing recorded; reset forgets the previous estimate */
    q[0] += DR_Q16_INT(1);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 0, t), 0);
    dr_safety_reset(&s);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t), 0);
    /* speed_max 0: no jump or speed check */
    cfg.speed_max = 0;
    q[0] += DR_Q16_INT(1);
    qd[0] = DR_Q16_INT(100);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, t + 1000), 0);
    /* extreme values do not overflow: INT32 range jumps after the longest gap */
    dr_safety_reset(&s);
    dr_safety_cfg_default(&cfg);
    cfg.speed_max = INT32_MAX;
    q[0] = INT32_MIN;
    (void)dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, 0);
    q[0] = INT32_MAX;
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau1, 1, 1) & DR_SAFETY_LIE_JUMP,
             DR_SAFETY_LIE_JUMP);
    cfg.speed_max = -1;
    CHECK(dr_safety_cfg_check(&cfg) < 0);
}

int main(void)
{
    test_plausible();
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
    dr_safety_init(&s);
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
