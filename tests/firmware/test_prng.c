/* test_prng.c: firmware/prng.c: PCG32 determinism, range bounds, Eq. 15 noise bounds and mean. */
#include <math.h>

#include "firmware/prng.h"
#include "tests/testlib.h"

int main(void)
{
    dr_prng_t a, b;
    dr_prng_seed(&a, 42u);
    dr_prng_seed(&b, 42u);
    int same = 1;
    for (int i = 0; i < 1000; i++)
        same &= dr_prng_u32(&a) == dr_prng_u32(&b);
    CHECK(same);
    dr_prng_seed(&b, 43u);
    int differ = 0;
    for (int i = 0; i < 16; i++)
        differ += dr_prng_u32(&a) != dr_prng_u32(&b);
    CHECK(differ >= 15);
    /* seed 0 is valid and not degenerate */
    dr_prng_seed(&a, 0u);
    uint32_t x0 = dr_prng_u32(&a), x1 = dr_prng_u32(&a);
    CHECK(x0 != x1);
    /* u32: bit balance over 20000 draws (each bit ~ 0.5 within 0.02) */
    int ones[32] = {0};
    dr_prng_seed(&a, 7u);
    for (int i = 0; i < 20000; i++) {
        uint32_t v = dr_prng_u32(&a);
        for (int k = 0; k < 32; k++)
            ones[k] += (int)((v >> k) & 1u);
    }
    int balanced = 1;
    for (int k = 0; k < 32; k++)
        balanced &= fabs(ones[k] / 20000.0 - 0.5) < 0.02;
    CHECK(balanced);
    /* range: bounds inclusive, both ends reached, degenerate ranges */
    int lo_seen = 0, hi_seen = 0, in = 1;
    for (int i = 0; i < 5000; i++) {
        int32_t r = dr_prng_range(&a, -3, 3);
        in &= r >= -3 && r <= 3;
        lo_seen |= r == -3;
        hi_seen |= r == 3;
    }
    CHECK(in && lo_seen && hi_seen);
    CHECK_EQ(dr_prng_range(&a, 5, 5), 5);
    CHECK_EQ(dr_prng_range(&a, 5, 4), 5);
    int32_t e = dr_prng_range(&a, INT32_MIN, INT32_MAX);
    CHECK(e >= INT32_MIN && e <= INT32_MAX);
    /* Eq. 15 noise: |n| <= amp, mean ~ 0 (within 4 standard errors), variance ~ amp^2/3 */
    const dr_act_q16_t amp = DR_Q16_RATIO(1, 10);
    double sum = 0.0, sum2 = 0.0;
    int bounded = 1;
    const int N = 20000;
    for (int i = 0; i < N; i++) {
        dr_act_q16_t n[DR_N_PRIMS];
        dr_prng_noise(n, &a, amp);
        for (int m = 0; m < DR_N_PRIMS; m++) {
            bounded &= n[m] >= -amp && n[m] <= amp;
            sum += n[m] / 65536.0;
            sum2 += (n[m] / 65536.0) * (n[m] / 65536.0);
        }
    }
    double cnt = (double)N * DR_N_PRIMS, sd = 0.1 / sqrt(3.0);
    CHECK(bounded);
    CHECK_NEAR(sum / cnt, 0.0, 4.0 * sd / sqrt(cnt));
    CHECK_NEAR(sum2 / cnt, 0.01 / 3.0, 0.0002);
    dr_act_q16_t z[DR_N_PRIMS] = {1, 1, 1, 1};
    dr_prng_noise(z, &a, 0);
    CHECK(z[0] == 0 && z[1] == 0 && z[2] == 0 && z[3] == 0);
    /* the noise is dr_prng_range(-amp, amp) per primitive, draw for draw (any amp > 0) */
    {
        const dr_act_q16_t amps[] = {1, 2, 3, DR_Q16_RATIO(1, 10), DR_Q16_ONE, 123456789,
                                     INT32_MAX - 1, INT32_MAX};
        int as_range = 1;
        for (unsigned k = 0; k < sizeof amps / sizeof amps[0]; k++) {
            dr_prng_t x, y;
            dr_prng_seed(&x, 7u + k);
            y = x;
            for (int i = 0; i < 2000; i++) {
                dr_act_q16_t n[DR_N_PRIMS];
                dr_prng_noise(n, &x, amps[k]);
                for (int m = 0; m < DR_N_PRIMS; m++)
                    as_range &= n[m] == dr_prng_range(&y, -amps[k], amps[k]);
            }
            as_range &= x.state == y.state;
        }
        CHECK(as_range);
    }
    return dr_test_end();
}
