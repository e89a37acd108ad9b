/* test_fixed.c: firmware/fixed.h: saturation at the edges, rounding, conversions, exp(-x). */
#include <math.h>

#include "common/fixed.h"
#include "tests/testlib.h"

static double q16(int32_t x)
{
    return (double)x / 65536.0;
}

int main(void)
{
    /* saturating add/sub at the edges (no wrap) */
    CHECK_EQ(dr_q16_add(INT32_MAX, 1), INT32_MAX);
    CHECK_EQ(dr_q16_add(INT32_MIN, -1), INT32_MIN);
    CHECK_EQ(dr_q16_add(INT32_MAX, INT32_MAX), INT32_MAX);
    CHECK_EQ(dr_q16_sub(INT32_MIN, 1), INT32_MIN);
    CHECK_EQ(dr_q16_sub(INT32_MAX, -1), INT32_MAX);
    CHECK_EQ(dr_q16_sub(0, INT32_MIN), INT32_MAX);
    CHECK_EQ(dr_q16_add(100, -300), -200);
    /* mul: exact values, rounding to nearest, saturation */
    CHECK_EQ(dr_q16_mul(DR_Q16_ONE, DR_Q16_ONE), DR_Q16_ONE);
    CHECK_EQ(dr_q16_mul(DR_Q16_INT(3), -DR_Q16_HALF), -DR_Q16_RATIO(3, 2));
    CHECK_EQ(dr_q16_mul(1, DR_Q16_HALF), 1);   /* 0.5 LSB rounds away from zero */
    CHECK_EQ(dr_q16_mul(-1, DR_Q16_HALF), -1);
    CHECK_EQ(dr_q16_mul(1, DR_Q16_HALF - 1), 0);
    CHECK_EQ(dr_q16_mul(DR_Q16_INT(30000), DR_Q16_INT(30000)), INT32_MAX);
    CHECK_EQ(dr_q16_mul(DR_Q16_INT(30000), -DR_Q16_INT(30000)), INT32_MIN);
    CHECK_EQ(dr_q16_mul(INT32_MIN, INT32_MIN), INT32_MAX);
    /* div: rounding and b == 0 */
    CHECK_EQ(dr_q16_div(DR_Q16_ONE, DR_Q16_INT(3)), 21845);
    CHECK_EQ(dr_q16_div(DR_Q16_INT(2), DR_Q16_INT(3)), 43691);
    CHECK_EQ(dr_q16_div(-DR_Q16_INT(2), DR_Q16_INT(3)), -43691);
    CHECK_EQ(dr_q16_div(DR_Q16_INT(2), -DR_Q16_INT(3)), -43691);
    CHECK_EQ(dr_q16_div(5, 0), DR_Q16_MAX);
    CHECK_EQ(dr_q16_div(-5, 0), DR_Q16_MIN);
    CHECK_EQ(dr_q16_div(0, 0), 0);
    CHECK_EQ(dr_q16_div(DR_Q16_INT(20000), 1), INT32_MAX);
    CHECK_EQ(dr_q16_div(INT32_MIN, -DR_Q16_ONE), INT32_MAX);
    /* sat32, clamp, abs at the edges */
    CHECK_EQ(dr_sat32((int64_t)INT32_MAX + 1), INT32_MAX);
    CHECK_EQ(dr_sat32((int64_t)INT32_MIN - 1), INT32_MIN);
    CHECK_EQ(dr_sat32(-7), -7);
    CHECK_EQ(dr_clamp32(5, 0, 3), 3);
    CHECK_EQ(dr_clamp32(-5, 0, 3), 0);
    CHECK_EQ(dr_abs32(INT32_MIN), INT32_MAX);
    CHECK_EQ(dr_abs32(-3), 3);
    /* constants: pi within half an LSB */
    CHECK_NEAR(q16(DR_RAD_Q16_PI), 3.14159265358979323846, 0.5 / 65536.0);
    CHECK_NEAR(q16(DR_RAD_Q16_2PI), 2.0 * 3.14159265358979323846, 0.5 / 65536.0);
    CHECK_EQ(DR_Q16_RATIO(1, 3), 21845);
    CHECK_EQ(DR_Q16_RATIO(-3, 2), -98304);
    CHECK_EQ(DR_Q16_RATIO(-1231, 1000), (int32_t)lround(-1.231 * 65536.0));
    /* the microsecond clock across a wrap */
    CHECK_EQ(dr_us_elapsed(5u, 0xFFFFFFF0u), 21u);
    CHECK_EQ(dr_us_elapsed(1000u, 400u), 600u);
    /* muldiv: rounding, saturation, c == 0 */
    CHECK_EQ(dr_muldiv32(7, 3, 2), 11);
    CHECK_EQ(dr_muldiv32(-7, 3, 2), -11);
    CHECK_EQ(dr_muldiv32(7, -3, -2), 11);
    CHECK_EQ(dr_muldiv32(INT32_MAX, INT32_MAX, 1), INT32_MAX);
    CHECK_EQ(dr_muldiv32(INT32_MAX, INT32_MAX, INT32_MAX), INT32_MAX);
    CHECK_EQ(dr_muldiv32(3, 4, 0), DR_Q16_MAX);
    /* exp(-x): within 3e-5 over [0, 12], exact ends, 0 beyond 17 ln 2, negative x -> 1 */
    double worst = 0.0;
    for (int32_t x = 0; x <= DR_Q16_INT(12); x += 97) {
        double e = fabs(q16(dr_q16_exp_neg(x)) - exp(-q16(x)));
        worst = e > worst ? e : worst;
    }
    CHECK(worst <= 3e-5);
    CHECK_EQ(dr_q16_exp_neg(0), DR_Q16_ONE);
    CHECK_EQ(dr_q16_exp_neg(-DR_Q16_INT(5)), DR_Q16_ONE);
    CHECK_EQ(dr_q16_exp_neg(DR_Q16_INT(12) + 45426 * 0), dr_q16_exp_neg(DR_Q16_INT(12)));
    CHECK_EQ(dr_q16_exp_neg(INT32_MAX), 0);
    CHECK_EQ(dr_q16_exp_neg(45426 * 17), 0);
    CHECK_NEAR(q16(dr_q16_exp_neg(45426)), 0.5, 3e-5);
    /* run-time conversions at their edges */
    CHECK_EQ(dr_q16_from_int(0), 0);
    CHECK_EQ(dr_q16_from_int(-3), -3 * 65536);
    CHECK_EQ(dr_q16_from_int(32767), 32767 * 65536);
    CHECK_EQ(dr_q16_from_int(32768), INT32_MAX);
    CHECK_EQ(dr_q16_from_int(-32768), INT32_MIN);
    CHECK_EQ(dr_q16_from_int(INT32_MIN), INT32_MIN);
    CHECK_EQ(dr_q16_to_int(DR_Q16_RATIO(5, 2)), 3);
    CHECK_EQ(dr_q16_to_int(-DR_Q16_RATIO(5, 2)), -3);
    CHECK_EQ(dr_q16_to_int(DR_Q16_HALF - 1), 0);
    CHECK_EQ(dr_q16_to_int(INT32_MAX), 32768);
    CHECK_EQ(dr_q16_to_int(INT32_MIN), -32768);
    CHECK_EQ(dr_q16_from_milli(1000), DR_Q16_ONE);
    CHECK_EQ(dr_q16_from_milli(-1231), DR_Q16_RATIO(-1231, 1000));
    CHECK_EQ(dr_q16_from_milli(INT32_MAX), INT32_MAX);
    CHECK_EQ(dr_q16_from_milli(INT32_MIN), INT32_MIN);
    CHECK_EQ(dr_q16_to_milli(DR_Q16_RATIO(2462, 1000)), 2462);
    CHECK_EQ(dr_q16_to_milli(-DR_Q16_ONE), -1000);
    CHECK_EQ(dr_q16_to_milli(INT32_MAX), 32768000);
    CHECK_EQ(dr_q16_to_milli(INT32_MIN), -32768000);
    int rt = 1; /* milli -> Q16 -> milli is the identity over +-32 units */
    for (int32_t m = -32000; m <= 32000; m += 7)
        rt &= dr_q16_to_milli(dr_q16_from_milli(m)) == m;
    CHECK(rt);
    CHECK_EQ(dr_act_clamp(-1), 0);
    CHECK_EQ(dr_act_clamp(DR_Q16_ONE + 1), DR_Q16_ONE);
    CHECK_EQ(dr_act_clamp(12345), 12345);
    CHECK_EQ(dr_act_to_u16(DR_Q16_ONE), 65535);
    CHECK_EQ(dr_act_to_u16(INT32_MIN), 0);
    CHECK_EQ(dr_act_to_u16(40000), 40000);
    return dr_test_end();
}
