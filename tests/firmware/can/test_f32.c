/* test_f32.c: firmware/can/f32.c against the C library's float over edge cases and random
 * bit patterns: zero, subnormals, infinities, NaN, ties, the limits of each Q15.16 format. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "firmware/can/f32.h"
#include "tests/testlib.h"

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return b;
}

static float float_of(uint32_t b)
{
    float f;
    memcpy(&f, &b, 4);
    return f;
}

static uint64_t g_rng = 0x9E3779B97F4A7C15ull;
static uint32_t rnd32(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (uint32_t)(g_rng >> 16);
}

/* Reference: rint(f * scale) in long double (exact product), saturated. */
static int ref_to_q16(int32_t *out, uint32_t b, int32_t scale)
{
    float f = float_of(b);
    *out = 0;
    if (isnan(f))
        return DR_F32_ENAN;
    if (isinf(f))
        return DR_F32_EINF;
    long double v = rintl((long double)f * (long double)scale);
    if (v > 2147483647.0L) {
        *out = INT32_MAX;
        return DR_F32_ESAT;
    }
    if (v < -2147483648.0L) {
        *out = INT32_MIN;
        return DR_F32_ESAT;
    }
    *out = (int32_t)v;
    return DR_F32_OK;
}

static int n_mismatch;
static void check_to_q16(uint32_t b, int32_t scale)
{
    int32_t got, want;
    int rc = dr_f32_to_q16_scaled(&got, b, scale);
    int rrc = ref_to_q16(&want, b, scale);
    if (rc != rrc || got != want) {
        if (n_mismatch++ < 10)
            fprintf(stderr, "to_q16(0x%08x = %.9g, scale %d): got %d rc %d, want %d rc %d\n", b,
                    (double)float_of(b), scale, got, rc, want, rrc);
    }
    CHECK_EQ(rc, rrc);
    CHECK_EQ(got, want);
}

static void check_from_q16(int32_t x)
{
    uint32_t got;
    CHECK_EQ(dr_q16_to_f32(&got, x), DR_F32_OK);
    uint32_t want = bits_of((float)((double)x / 65536.0));
    if (got != want && n_mismatch++ < 10)
        fprintf(stderr, "q16_to_f32(%d): got 0x%08x want 0x%08x\n", x, got, want);
    CHECK_EQ(got, want);
}

static void check_from_q16_scaled(int32_t x, int32_t s)
{
    uint32_t got;
    CHECK_EQ(dr_q16_to_f32_scaled(&got, x, s), DR_F32_OK);
    uint32_t want = bits_of((float)((long double)x * (long double)s / 4294967296.0L));
    if (x == 0 || s == 0)
        want = 0u; /* the port gives +0 for any zero */
    CHECK_EQ(got, want);
}

static void check_from_q16_div(int32_t x, int32_t d)
{
    uint32_t got;
    CHECK_EQ(dr_q16_to_f32_div(&got, x, d), DR_F32_OK);
    long double exact = (long double)x / (long double)d;
    uint32_t want = x == 0 ? 0u : bits_of((float)exact);
    /* long double -> float can round twice: allow one ulp, but only when the exact quotient is
     * within 2^-40 relative of the midpoint that made the difference */
    int64_t diff = (int64_t)got - (int64_t)want;
    CHECK(diff >= -1 && diff <= 1);
    if (got != want) {
        float a = float_of(got), w = float_of(want);
        long double mid = ((long double)a + (long double)w) / 2;
        CHECK(fabsl(exact - mid) <= fabsl(exact) * 1e-12L);
    }
}

int main(void)
{
    /* classification */
    CHECK(dr_f32_is_nan(DR_F32_BITS_QNAN));
    CHECK(dr_f32_is_nan(0x7F800001u)); /* signalling */
    CHECK(dr_f32_is_nan(0xFFC00000u)); /* negative quiet */
    CHECK(!dr_f32_is_nan(DR_F32_BITS_PINF));
    CHECK(dr_f32_is_inf(DR_F32_BITS_PINF));
    CHECK(dr_f32_is_inf(DR_F32_BITS_NINF));
    CHECK(!dr_f32_is_inf(bits_of(FLT_MAX)));
    CHECK_EQ(bits_of(1.0f), DR_F32_BITS_ONE);

    /* distinct codes, zeroed output */
    int32_t q = 123;
    CHECK_EQ(dr_f32_to_q16(&q, DR_F32_BITS_QNAN), DR_F32_ENAN);
    CHECK_EQ(q, 0);
    CHECK_EQ(dr_f32_to_q16(&q, 0x7F800001u), DR_F32_ENAN);
    CHECK_EQ(dr_f32_to_q16(&q, DR_F32_BITS_PINF), DR_F32_EINF);
    CHECK_EQ(dr_f32_to_q16(&q, DR_F32_BITS_NINF), DR_F32_EINF);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(FLT_MAX)), DR_F32_ESAT);
    CHECK_EQ(q, INT32_MAX);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(-FLT_MAX)), DR_F32_ESAT);
    CHECK_EQ(q, INT32_MIN);

    /* exact values */
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(1.0f)), DR_F32_OK);
    CHECK_EQ(q, 65536);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(-0.0f)), DR_F32_OK);
    CHECK_EQ(q, 0);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(-32768.0f)), DR_F32_OK);
    CHECK_EQ(q, INT32_MIN);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(32768.0f)), DR_F32_ESAT);
    CHECK_EQ(q, INT32_MAX);
    /* ties to even: 0.5 LSB -> 0, 1.5 LSB -> 2, 2.5 LSB -> 2 */
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(ldexpf(1.0f, -17))), DR_F32_OK);
    CHECK_EQ(q, 0);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(ldexpf(3.0f, -17))), DR_F32_OK);
    CHECK_EQ(q, 2);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(ldexpf(5.0f, -17))), DR_F32_OK);
    CHECK_EQ(q, 2);
    CHECK_EQ(dr_f32_to_q16(&q, bits_of(-ldexpf(3.0f, -17))), DR_F32_OK);
    CHECK_EQ(q, -2);

    /* turns -> rad */
    CHECK_EQ(dr_f32_to_q16_scaled(&q, bits_of(1.0f), DR_RAD_Q16_2PI), DR_F32_OK);
    CHECK_EQ(q, DR_RAD_Q16_2PI);
    CHECK_EQ(dr_f32_to_q16_scaled(&q, bits_of(0.5f), DR_RAD_Q16_2PI), DR_F32_OK);
    CHECK_NEAR(q, 205887.5, 0.5);

    /* edge-case table against the reference, for several scales */
    const float edges[] = {0.0f, -0.0f, FLT_MIN, -FLT_MIN, FLT_TRUE_MIN, -FLT_TRUE_MIN,
                           ldexpf(0x7FFFFF, -149), 1e-30f, 1e-5f, 1.52587890625e-05f,
                           7.62939453125e-06f, 0.1f, 0.5f, 1.0f, -1.0f, 3.14159265f,
                           -3.14159265f, 6.2831853f, 100.0f, -100.0f, 1000.0f, -1000.0f,
                           32767.0f, 32767.99998f, 32767.999f, -32767.999f, 32768.0f, -32768.0f,
                           -32768.004f, 65536.0f, 1e9f, -1e9f, FLT_MAX, -FLT_MAX, 4.0f, -4.0f,
                           16.0f, -16.0f, 50.0f, -50.0f, 5215.0f, 5216.0f};
    const int32_t scales[] = {DR_Q16_ONE, DR_RAD_Q16_2PI, -DR_Q16_ONE, 1, 10430, INT32_MAX,
                              INT32_MIN + 1};
    for (unsigned s = 0; s < sizeof scales / sizeof scales[0]; s++) {
        for (unsigned i = 0; i < sizeof edges / sizeof edges[0]; i++)
            check_to_q16(bits_of(edges[i]), scales[s]);
        check_to_q16(DR_F32_BITS_QNAN, scales[s]);
        check_to_q16(DR_F32_BITS_PINF, scales[s]);
        check_to_q16(DR_F32_BITS_NINF, scales[s]);
        for (int i = 0; i < 20000; i++)
            check_to_q16(rnd32(), scales[s]);
        /* values in the useful range: exponents around 2^-20 .. 2^16 */
        for (int i = 0; i < 20000; i++) {
            uint32_t e = 107u + rnd32() % 40u;
            check_to_q16((rnd32() & 0x807FFFFFu) | (e << 23), scales[s]);
        }
    }

    /* Q16 -> float32 */
    const int32_t qedges[] = {0, 1, -1, 2, 65535, 65536, -65536, 65537, DR_RAD_Q16_PI,
                              -DR_RAD_Q16_PI, DR_RAD_Q16_2PI, 100 * 65536, -100 * 65536,
                              1000 * 65536, 16777215, 16777216, 16777217, 16777219, 33554435,
                              INT32_MAX, INT32_MIN, INT32_MIN + 1, INT32_MAX - 1};
    for (unsigned i = 0; i < sizeof qedges / sizeof qedges[0]; i++) {
        check_from_q16(qedges[i]);
        check_from_q16_scaled(qedges[i], DR_Q16_ONE);
        check_from_q16_scaled(qedges[i], 10430);
        check_from_q16_scaled(qedges[i], INT32_MIN);
        check_from_q16_div(qedges[i], DR_RAD_Q16_2PI);
        check_from_q16_div(qedges[i], -3);
        check_from_q16_div(qedges[i], INT32_MAX);
        uint32_t b;
        CHECK_EQ(dr_i32_to_f32(&b, qedges[i]), DR_F32_OK);
        CHECK_EQ(b, bits_of((float)qedges[i]));
    }
    for (int i = 0; i < 50000; i++) {
        int32_t x = (int32_t)rnd32();
        int32_t s = (int32_t)rnd32();
        check_from_q16(x);
        check_from_q16(x >> (rnd32() % 31u));
        check_from_q16_scaled(x, s);
        if (s != 0)
            check_from_q16_div(x, s >> (rnd32() % 31u) | 1);
    }
    uint32_t b = 1;
    CHECK_EQ(dr_q16_to_f32_div(&b, 65536, 0), DR_F32_EINF);
    CHECK_EQ(b, 0u);

    /* round trip Q16 -> f32 -> Q16 is exact for |x| < 2^24 (24-bit significand) */
    for (int i = 0; i < 20000; i++) {
        int32_t x = (int32_t)(rnd32() % 33554432u) - 16777216;
        CHECK_EQ(dr_q16_to_f32(&b, x), DR_F32_OK);
        CHECK_EQ(dr_f32_to_q16(&q, b), DR_F32_OK);
        CHECK_EQ(q, x);
    }
    /* rad -> turns -> rad within one LSB over the joint range */
    for (int32_t x = -4 * DR_RAD_Q16_2PI; x <= 4 * DR_RAD_Q16_2PI; x += 977) {
        CHECK_EQ(dr_q16_to_f32_div(&b, x, DR_RAD_Q16_2PI), DR_F32_OK);
        CHECK_EQ(dr_f32_to_q16_scaled(&q, b, DR_RAD_Q16_2PI), DR_F32_OK);
        CHECK(q - x <= 1 && x - q <= 1);
    }
    printf("reference mismatches: %d\n", n_mismatch);
    return dr_test_end();
}
