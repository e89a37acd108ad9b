/* test_fw_ls_sync.c: the strict lockstep's bus-free decisions (tools/fw/fw_ls_sync.c): the
 * firmware ticks on a complete set of estimates, or after two control periods of simulated time
 * without one, never otherwise, also across the 32-bit wrap of the simulated clock; periodic
 * events count simulated time; the gaze fence acts on the request an answer announces, not
 * before it arrives, and only once (repeats and older requests discarded, a full fence keeps the
 * newest); answers are classified (a repeated HELLO skipped, another step's answer wrong); the
 * progress watchdog expires only after its whole limit without progress; the real-time pacing
 * keeps its schedule through a sleep's overshoot, never catches up after a stall, and lets at
 * most W / period + 2 STEPs start in any wall-clock window W, at any machine speed. */
#include "tests/testlib.h"
#include "tools/fw/fw_lockstep.h"
#include "tools/fw/fw_ls_sync.h"

static void tick_rule(void)
{
    const uint32_t period = 2000u; /* 500 Hz */
    /* a complete set: a tick whatever the time */
    CHECK(fw_ls_tick_due(1, 1000u, 1000u, period));
    CHECK(fw_ls_tick_due(1, 3000u, 1000u, period));
    /* no set: no tick for less than two periods of simulated time */
    for (uint32_t dt = 0; dt < 2u * period; dt += 500u)
        CHECK(!fw_ls_tick_due(0, 1000u + dt, 1000u, period));
    CHECK(fw_ls_tick_due(0, 1000u + 2u * period, 1000u, period));
    CHECK(fw_ls_tick_due(0, 1000u + 7u * period, 1000u, period));
    /* across the wrap of the 32-bit microsecond clock */
    const uint32_t last = 0xFFFFF000u; /* 4096 us before the wrap */
    CHECK(!fw_ls_tick_due(0, last + 3000u, last, period));
    CHECK(fw_ls_tick_due(0, last + 4000u, last, period)); /* = 0x00000FA0 */
    CHECK(fw_ls_tick_due(0, 0x00001000u, last, period));
    /* a run of steps without estimates: a tick every second period exactly */
    uint32_t now = 0, last_tick = 0;
    int ticks = 0;
    for (int k = 1; k <= 100; k++) {
        now += 1000u; /* 1 ms steps */
        if (fw_ls_tick_due(0, now, last_tick, period)) {
            ticks++;
            CHECK_EQ(now - last_tick, 2u * period);
            last_tick = now;
        }
    }
    CHECK_EQ(ticks, 100 / 4);
}

static void periods(void)
{
    CHECK(!fw_ls_elapsed(999999u, 0u, 1000000u));
    CHECK(fw_ls_elapsed(1000000u, 0u, 1000000u));
    CHECK(fw_ls_elapsed(5u, 0xFFFFFFF0u, 20u));  /* 21 us across the wrap */
    CHECK(!fw_ls_elapsed(3u, 0xFFFFFFF0u, 20u)); /* 19 us */
}

static void gaze_fence(void)
{
    fw_ls_gaze_t g;
    uint8_t look = 99;
    fw_ls_gaze_init(&g, 7); /* the firmware made 7 requests before its HELLO */
    CHECK_EQ(g.n, 0);
    CHECK_EQ(fw_ls_gaze_take(&g, 7, &look), 0); /* none owed */
    CHECK_EQ(look, 99);
    /* announced, not arrived: wait */
    CHECK_EQ(fw_ls_gaze_take(&g, 8, &look), -1);
    CHECK_EQ(g.taken, 7);
    /* an older one (a repeat of 7) arrives first: still waiting for 8 */
    fw_ls_gaze_push(&g, 1, 7);
    CHECK_EQ(fw_ls_gaze_take(&g, 8, &look), -1);
    fw_ls_gaze_push(&g, 0, 8);
    CHECK_EQ(fw_ls_gaze_take(&g, 8, &look), 1);
    CHECK_EQ(look, 0);
    CHECK_EQ(g.taken, 8);
    CHECK_EQ(g.n, 0);
    /* taken once: the same seq again owes nothing; a late repeat is discarded next time */
    CHECK_EQ(fw_ls_gaze_take(&g, 8, &look), 0);
    fw_ls_gaze_push(&g, 0, 8);
    fw_ls_gaze_push(&g, 1, 9);
    CHECK_EQ(fw_ls_gaze_take(&g, 9, &look), 1);
    CHECK_EQ(look, 1);
    CHECK_EQ(g.n, 0);
    /* two requests within one step: the answer's (the newest) is taken */
    fw_ls_gaze_push(&g, 0, 10);
    fw_ls_gaze_push(&g, 1, 11);
    CHECK_EQ(fw_ls_gaze_take(&g, 11, &look), 1);
    CHECK_EQ(look, 1);
    CHECK_EQ(g.taken, 11);
    /* the 16-bit seq wraps */
    fw_ls_gaze_init(&g, 0xFFFF);
    fw_ls_gaze_push(&g, 1, 0);
    CHECK_EQ(fw_ls_gaze_take(&g, 0, &look), 1);
    CHECK_EQ(look, 1);
    /* a flood of repeats fills the fence: the oldest go, the newest stays */
    fw_ls_gaze_init(&g, 0);
    for (unsigned i = 0; i < 3u * FW_LS_GAZE_Q; i++)
        fw_ls_gaze_push(&g, 0, 0);
    fw_ls_gaze_push(&g, 1, 1);
    CHECK_EQ(g.n, FW_LS_GAZE_Q);
    CHECK_EQ(g.dropped, 2u * FW_LS_GAZE_Q + 1u);
    CHECK_EQ(fw_ls_gaze_take(&g, 1, &look), 1);
    CHECK_EQ(look, 1);
}

static void answers(void)
{
    CHECK_EQ(fw_ls_ack_match(FW_LS_HELLO, 0, 0, FW_LS_HELLO, 0), FW_LS_ACK_OK);
    CHECK_EQ(fw_ls_ack_match(FW_LS_STEP, 5, FW_LS_F_TICKED, FW_LS_STEP, 5), FW_LS_ACK_OK);
    CHECK_EQ(fw_ls_ack_match(FW_LS_QUIT, 0, 0, FW_LS_QUIT, 0), FW_LS_ACK_OK);
    /* a HELLO repeated while a step is waited for (the firmware announcing itself) */
    CHECK_EQ(fw_ls_ack_match(FW_LS_HELLO, 0, 0, FW_LS_STEP, 5), FW_LS_ACK_SKIP);
    CHECK_EQ(fw_ls_ack_match(FW_LS_HELLO, 0, 0, FW_LS_QUIT, 0), FW_LS_ACK_SKIP);
    /* another step's answer, another op, a failed op */
    CHECK_EQ(fw_ls_ack_match(FW_LS_STEP, 4, 0, FW_LS_STEP, 5), FW_LS_ACK_WRONG);
    CHECK_EQ(fw_ls_ack_match(FW_LS_STEP, 5, 0, FW_LS_QUIT, 0), FW_LS_ACK_WRONG);
    CHECK_EQ(fw_ls_ack_match(FW_LS_MODE, 0, FW_LS_F_ERROR, FW_LS_MODE, 0), FW_LS_ACK_WRONG);
    /* the arg matters for STEP only */
    CHECK_EQ(fw_ls_ack_match(FW_LS_QUIT, 9, 0, FW_LS_QUIT, 0), FW_LS_ACK_OK);
}

static void watchdog(void)
{
    fw_ls_watchdog_t w;
    fw_ls_watchdog_init(&w, 120.0, 1000.0);
    CHECK(!fw_ls_watchdog_expired(&w, 1000.0));
    CHECK(!fw_ls_watchdog_expired(&w, 1120.0)); /* the whole limit, not more */
    CHECK(fw_ls_watchdog_expired(&w, 1120.5));
    fw_ls_watchdog_progress(&w, 1100.0);
    CHECK(!fw_ls_watchdog_expired(&w, 1219.0));
    CHECK(fw_ls_watchdog_expired(&w, 1221.0));
    CHECK_NEAR(w.limit_s, 120.0, 0.0);
}

/* A step's wall-clock work (s): mostly below the period, now and then a stall of many periods
 * (a loaded host), from a fixed LCG so the run is the same every time. */
static double pace_work(uint32_t *x, double period_s, int slow)
{
    *x = *x * 1664525u + 1013904223u;
    double u = (double)(*x >> 8) / 16777216.0;
    if (u < 0.02)
        return period_s * (5.0 + 40.0 * u / 0.02);
    return period_s * (slow ? 1.5 + u : 0.6 * u);
}

static void pacing(void)
{
    const double p = 0.008; /* a STEP every 8 ms of simulated time */
    /* on time or late by a sleep's overshoot (less than a period): the schedule holds */
    CHECK_NEAR(fw_ls_pace_next(10.0, 10.0, p), 10.008, 1e-12);
    CHECK_NEAR(fw_ls_pace_next(10.0, 10.003, p), 10.008, 1e-12);
    /* late by more than a period (a stall): restart there, no catch-up burst */
    CHECK_NEAR(fw_ls_pace_next(10.0, 10.5, p), 10.5, 1e-12);
    for (int slow = 0; slow <= 1; slow++) {
        /* a loop that starts each STEP at max(due, when the last one's work ended) */
        static double start[4000];
        uint32_t x = 12345u;
        double due = 0.0, now = 0.0;
        int n = (int)(sizeof start / sizeof start[0]);
        for (int k = 0; k < n; k++) {
            double s = now > due ? now : due;
            CHECK(s >= due); /* never before its time */
            start[k] = s;
            now = s + pace_work(&x, p, slow);
            due = fw_ls_pace_next(due, s, p);
        }
        /* every window from a STEP's start: at most W / p + 2 starts in it */
        int worst_excess = -1000;
        for (int i = 0; i < n; i++) {
            for (int j = i; j < n; j += 7) {
                double w = start[j] - start[i];
                int allowed = (int)(w / p + 1e-9) + 2;
                int excess = (j - i + 1) - allowed;
                if (excess > worst_excess)
                    worst_excess = excess;
            }
        }
        CHECK(worst_excess <= 0);
        /* the simulated time never gets ahead of the wall clock by more than 2 periods */
        for (int k = 0; k < n; k++)
            CHECK(k * p <= start[k] - start[0] + 2 * p + 1e-9);
        /* fast: the simulated time keeps up with the wall clock but for the stalls (no drift
         * from the overshoots); slow: it falls behind, and stays behind */
        double behind = start[n - 1] - start[0] - (n - 1) * p;
        CHECK(behind >= 0.0);
        if (slow)
            CHECK(behind > (n - 1) * p * 0.4);
    }
}

int main(void)
{
    DR_RUN(tick_rule);
    DR_RUN(periods);
    DR_RUN(gaze_fence);
    DR_RUN(answers);
    DR_RUN(watchdog);
    DR_RUN(pacing);
    return dr_test_end();
}
