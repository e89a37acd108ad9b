/* test_safety.c: firmware/safety.c: torque saturation, the joint-limit guard, the watchdog, and
 * the plausibility of the estimates (jump, speed, frozen under torque; a burst after a gap is
 * tolerated; a delayed, bunched burst of valid estimates checked frame by frame is no jump, a
 * jump inside it is). */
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

/* A stream of a driver's estimates, one per 4 ms of its clock (frame k at 4k ms), arriving
 * 5 ms late, as in issue 14's netem run in the hil VM: joint 0 moving at -1 rad/s, joint 1 at
 * 0.575 rad/s; frames 100..143 (176 ms of the driver's time) held back by a stall and then
 * delivered in two bunches 2.9 ms apart (6 frames, then 38), the firmware's tick seeing each
 * bunch; from frame jump_k on (-1: none), joint 1 reads 0.1 turn more (an encoder that jumps). */
#define BN_FRAMES 200
typedef struct {
    dr_us_t at;                    /* arrival (the tick that drains it) */
    dr_rad_q16_t q[DR_N_JOINTS];
} bn_frame_t;

static void bunched_stream(bn_frame_t fr[BN_FRAMES], int jump_k)
{
    const dr_us_t t0 = 1000000u, late = 5000u, stall_end = t0 + 576000u + late;
    for (int k = 0; k < BN_FRAMES; k++) {
        dr_us_t sent = t0 + 4000u * (dr_us_t)k;
        if (k < 100)
            fr[k].at = sent + late;
        else if (k < 106)
            fr[k].at = stall_end;
        else if (k < 144)
            fr[k].at = stall_end + 2900u;
        else
            fr[k].at = sent + late + 2900u;
        fr[k].q[0] = DR_Q16_RATIO(-50, 100) - k * DR_Q16_RATIO(4, 1000);
        fr[k].q[1] = DR_Q16_RATIO(215, 100) + k * DR_Q16_RATIO(23, 10000);
        if (jump_k >= 0 && k >= jump_k)
            fr[k].q[1] += DR_Q16_RATIO(6283, 10000); /* 0.1 turn */
    }
}

/* Feed the stream as the app does: every arriving frame to dr_safety_estimate (per_frame 1;
 * 0: the per-tick check alone), then a tick with the latest of each joint at each arrival
 * time. Returns the DR_SAFETY_LIE_* bits of all ticks; *ticks_found: ticks that found some. */
static uint8_t bunched_run(dr_safety_t *s, const dr_safety_cfg_t *cfg, const bn_frame_t fr[BN_FRAMES],
                           int per_frame, int *ticks_found)
{
    const dr_nm_q16_t tau[DR_N_JOINTS] = {DR_Q16_INT(1), DR_Q16_INT(1)};
    dr_radps_q16_t qd[DR_N_JOINTS] = {-DR_Q16_INT(1), DR_Q16_RATIO(575, 1000)};
    dr_rad_q16_t q[DR_N_JOINTS] = {0, 0};
    uint8_t all = 0u;
    *ticks_found = 0;
    dr_safety_init(s);
    for (int k = 0; k < BN_FRAMES;) {
        dr_us_t now = fr[k].at;
        for (; k < BN_FRAMES && fr[k].at == now; k++) /* one drain: the same now for all */
            for (unsigned j = 0; j < DR_N_JOINTS; j++) {
                if (per_frame)
                    (void)dr_safety_estimate(s, cfg, j, fr[k].q[j], now);
                q[j] = fr[k].q[j];
            }
        uint8_t r = dr_safety_plausible(s, cfg, q, qd, tau, DR_JOINTS_ALL, now);
        all |= r;
        *ticks_found += r != 0u;
    }
    return all;
}

/* Issue 14: a delayed, bunched burst of valid estimates is no jump; a jump still is. */
static void test_bunched(void)
{
    dr_safety_cfg_t cfg;
    dr_safety_cfg_default(&cfg);
    CHECK_EQ(cfg.est_period_us, 1000u);
    static bn_frame_t fr[BN_FRAMES];
    dr_safety_t s;
    int n;
    bunched_stream(fr, -1);
    /* the cause: the per-tick check takes the motion over the held-back 152 ms (0.152 rad of
     * joint 0) for 2.9 ms of it (allowed 20 x 0.0029 + 0.05 = 0.108 rad) */
    CHECK_EQ(bunched_run(&s, &cfg, fr, 0, &n), DR_SAFETY_LIE_JUMP);
    CHECK_EQ(n, 1);
    CHECK_EQ(s.lie_jumps, 1u);
    /* checked frame by frame: nothing found */
    CHECK_EQ(bunched_run(&s, &cfg, fr, 1, &n), 0);
    CHECK_EQ(s.lie_jumps + s.lie_speeds + s.lie_frozen, 0u);
    CHECK_EQ(s.framed, DR_JOINTS_ALL);
    /* a real jump of 0.1 turn is caught once, inside the burst (frame 120 arrives with 37
     * others, 106 first of its bunch) as on time (50, 150), and reported by the tick that
     * drained it (at frame 100, after the 180 ms gap, 0.63 rad is within 20 rad/s x 0.18 s:
     * the tolerance safety.h documents) */
    const int jumps_at[] = {120, 106, 50, 150};
    for (unsigned i = 0; i < sizeof jumps_at / sizeof jumps_at[0]; i++) {
        bunched_stream(fr, jumps_at[i]);
        CHECK_EQ(bunched_run(&s, &cfg, fr, 1, &n), DR_SAFETY_LIE_JUMP);
        CHECK_EQ(n, 1);
        CHECK_EQ(s.lie_jumps, 1u);
    }
    /* the floor est_period_us: two estimates in one drain are 1 ms apart in the driver's
     * clock at least: 0.06 rad allowed (20 x 0.001 + 0.05), 0.08 rad not */
    const dr_nm_q16_t tau[DR_N_JOINTS] = {0, 0};
    dr_rad_q16_t q[DR_N_JOINTS] = {0, DR_Q16_INT(2)};
    const dr_radps_q16_t qd[DR_N_JOINTS] = {0, 0};
    dr_safety_init(&s);
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, 0, 5000), 0);
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, DR_Q16_RATIO(6, 100), 5000), 0);
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, DR_Q16_RATIO(14, 100), 5000), DR_SAFETY_LIE_JUMP);
    CHECK_EQ(s.lie_jumps, 1u);
    /* the tick reports it (once), for a joint that was not fresh too */
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 0u, 5000), DR_SAFETY_LIE_JUMP);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 0u, 6000), 0);
    /* a 125 Hz encoder (8 ms) and a joint at 10 rad/s: 0.08 rad between two estimates that
     * arrive in one drain; a jump for a 1 ms floor (0.07 rad allowed), none for the encoder's
     * own period (20 x 0.008 + 0.05 = 0.21 rad; issue 14's second netem failure, a return at
     * the hil's slow rates) */
    {
        dr_safety_t s8;
        dr_safety_cfg_t c8 = cfg;
        dr_safety_init(&s8);
        CHECK_EQ(dr_safety_estimate(&s8, &c8, 1, DR_Q16_INT(2), 9000), 0);
        CHECK_EQ(dr_safety_estimate(&s8, &c8, 1, DR_Q16_INT(2) + DR_Q16_RATIO(8, 100), 9000),
                 DR_SAFETY_LIE_JUMP);
        c8.est_period_us = 8000u;
        CHECK_EQ(dr_safety_estimate(&s8, &c8, 1, DR_Q16_INT(2) + DR_Q16_RATIO(16, 100), 9000), 0);
        CHECK_EQ(dr_safety_estimate(&s8, &c8, 1, DR_Q16_INT(2) + DR_Q16_RATIO(40, 100), 9000),
                 DR_SAFETY_LIE_JUMP);
    }
    /* est_period_us 0: the arrival interval only (0.06 rad in no time is a jump) */
    cfg.est_period_us = 0u;
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, DR_Q16_RATIO(20, 100), 5000), DR_SAFETY_LIE_JUMP);
    /* the per-tick jump check is off for a framed joint (q[0] far from the tick's last), on
     * for the other; reset forgets the previous arrival and what was found */
    q[0] = DR_Q16_INT(1);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 3u, 7000), DR_SAFETY_LIE_JUMP);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 3u, 8000), 0);
    q[0] = -DR_Q16_INT(1);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 1u, 9000), 0);
    q[1] = DR_Q16_INT(1);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 2u, 10000), DR_SAFETY_LIE_JUMP);
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, DR_Q16_INT(1), 11000), DR_SAFETY_LIE_JUMP);
    dr_safety_reset(&s);
    CHECK_EQ(dr_safety_plausible(&s, &cfg, q, qd, tau, 0u, 11000), 0);
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, -DR_Q16_INT(1), 11000), 0);
    /* speed_max 0: no jump check here either; a joint index out of range is ignored */
    cfg.speed_max = 0;
    CHECK_EQ(dr_safety_estimate(&s, &cfg, 0, DR_Q16_INT(1), 11000), 0);
    CHECK_EQ(dr_safety_estimate(&s, &cfg, DR_N_JOINTS, DR_Q16_INT(1), 11000), 0);
}

int main(void)
{
    test_plausible();
    test_bunched();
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
