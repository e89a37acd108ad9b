/* test_conv.c: sim/conv.c and the conversions of sim/world.c and sim/lcm_conv.c: Q15.16 rounds
 * to nearest (halves up), saturates, maps NaN to 0 and reads back within half an LSB; a
 * fixation becomes a hal_fixation_t with its confidence clamped to [0, 1]; the truth and
 * fixation LCM messages carry the record's values unrounded. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "common/fixed_host.h"
#include "sim/lcm_conv.h"
#include "sim/world.h"
#include "tests/testlib.h"

static void q16_rounding(void)
{
    CHECK_EQ(dr_q16_of_double(0.0), 0);
    CHECK_EQ(dr_q16_of_double(1.0), 65536);
    CHECK_EQ(dr_q16_of_double(-1.0), -65536);
    CHECK_EQ(dr_q16_of_double(0.5 / 65536), 1);         /* half up */
    CHECK_EQ(dr_q16_of_double(-0.5 / 65536), 0);        /* half up towards +inf */
    CHECK_EQ(dr_q16_of_double(0.49 / 65536), 0);
    CHECK_EQ(dr_q16_of_double(1e12), INT32_MAX);
    CHECK_EQ(dr_q16_of_double(-1e12), INT32_MIN);
    CHECK_EQ(dr_q16_of_double(NAN), 0);
    int ok = 1;
    for (double x = -3.2; x < 3.2; x += 0.0137)
        ok &= fabs(dr_q16_to_double(dr_q16_of_double(x)) - x) <= 0.5 / 65536 + 1e-15;
    CHECK(ok);
    CHECK(dr_q16_to_double(65536) == 1.0);
    CHECK(dr_q16_to_double(INT32_MIN) == -32768.0);
}

static void fixation_to_hal(void)
{
    sim_fixation_t f = {1000, 7, 1, 0.25, -0.75, 1.3};
    hal_fixation_t h;
    sim_fixation_to_hal(&h, &f);
    CHECK_EQ(h.t_us, 1000);
    CHECK_EQ(h.seq, 7);
    CHECK_EQ(h.kind, 1);
    CHECK_EQ(h.pan, dr_q16_of_double(0.25));
    CHECK_EQ(h.tilt, dr_q16_of_double(-0.75));
    CHECK_EQ(h.confidence, 65536); /* clamped to 1 */
    f.confidence = -0.2;
    sim_fixation_to_hal(&h, &f);
    CHECK_EQ(h.confidence, 0);
    f.confidence = 0.5;
    sim_fixation_to_hal(&h, &f);
    CHECK_EQ(h.confidence, 32768);
}

static void truth_to_lcm(void)
{
    sim_truth_t t;
    memset(&t, 0, sizeof t);
    t.t_us = 5;
    t.trial = 9;
    for (int j = 0; j < DR_N_JOINTS; j++)
        t.q_rad[j] = 0.1 * (j + 1);
    for (int k = 0; k < DR_N_PLANE; k++) {
        t.hand_mm[k] = 100.0 + k;
        t.target_mm[k] = 200.0 + k;
    }
    t.pan_rad = 0.3;
    t.tilt_rad = -0.9;
    devreach_sim_truth_t m;
    sim_lcm_truth(&m, &t, 123456789012345);
    CHECK(m.utime == 123456789012345);
    CHECK_EQ(m.trial, 9);
    for (int j = 0; j < DR_N_JOINTS; j++)
        CHECK(m.q_rad[j] == t.q_rad[j]);
    for (int k = 0; k < DR_N_PLANE; k++) {
        CHECK(m.hand_mm[k] == t.hand_mm[k]);
        CHECK(m.target_mm[k] == t.target_mm[k]);
    }
    CHECK(m.head_pan_rad == 0.3 && m.head_tilt_rad == -0.9);
}

static void fixation_to_lcm(void)
{
    sim_fixation_t f = {1000, 7, 0, 0.123456789, -0.5, 0.875};
    devreach_fixation_t m;
    sim_lcm_fixation(&m, &f, 77);
    CHECK(m.utime == 77);
    CHECK_EQ(m.seq, 7);
    CHECK_EQ(m.kind, DEVREACH_FIXATION_T_TARGET);
    CHECK(m.pan_rad == 0.123456789 && m.tilt_rad == -0.5 && m.confidence == 0.875);
}

int main(void)
{
    DR_RUN(q16_rounding);
    DR_RUN(fixation_to_hal);
    DR_RUN(truth_to_lcm);
    DR_RUN(fixation_to_lcm);
    return dr_test_end();
}
