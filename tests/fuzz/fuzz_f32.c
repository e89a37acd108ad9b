/* fuzz_f32.c: firmware/can/f32.c (integer-only float32 <-> Q15.16) against the host's IEEE
 * arithmetic, on arbitrary bit patterns, Q15.16 values and scale factors.
 *
 * Input: 12-byte records: a float32 bit pattern or a Q15.16 value (4 bytes), a scale or divisor
 * (4 bytes), an int32 (4 bytes). Properties (the references are exact: a 24-bit significand
 * times a 31-bit factor fits long double's 64-bit significand, and rintl/(float) round to
 * nearest even like f32.h promises):
 *   - NaN and infinity give DR_F32_ENAN / DR_F32_EINF and 0; finite values give round(f *
 *     scale) or, outside int32, DR_F32_ESAT and the saturated limit;
 *   - dr_q16_to_f32, _scaled and dr_i32_to_f32 equal the correctly rounded float;
 *   - dr_q16_to_f32_div gives a float no neighbour of which is nearer to x / div (div 0:
 *     DR_F32_EINF and 0). */
#include <math.h>
#include <string.h>

#include "firmware/can/f32.h"
#include "tests/fuzz/fuzz.h"

#define REC 12u

static float f_of(uint32_t bits)
{
    float f;
    memcpy(&f, &bits, sizeof f);
    return f;
}

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b;
}

static void check_to_q16(uint32_t bits, dr_q16_t scale)
{
    dr_q16_t q = 12345;
    int rc = scale == DR_Q16_ONE ? dr_f32_to_q16(&q, bits) : dr_f32_to_q16_scaled(&q, bits, scale);
    float f = f_of(bits);
    FUZZ_CHECK(dr_f32_is_nan(bits) == (isnan(f) != 0));
    FUZZ_CHECK(dr_f32_is_inf(bits) == (isinf(f) != 0));
    if (isnan(f)) {
        FUZZ_CHECK(rc == DR_F32_ENAN && q == 0);
        return;
    }
    if (isinf(f)) {
        FUZZ_CHECK(rc == DR_F32_EINF && q == 0);
        return;
    }
    long double ref = rintl((long double)f * (long double)scale);
    if (ref > 2147483647.0L) {
        FUZZ_CHECK(rc == DR_F32_ESAT && q == INT32_MAX);
    } else if (ref < -2147483648.0L) {
        FUZZ_CHECK(rc == DR_F32_ESAT && q == INT32_MIN);
    } else {
        FUZZ_CHECK(rc == DR_F32_OK);
        FUZZ_CHECK((long double)q == ref);
    }
}

static int same_float(uint32_t a, uint32_t b)
{
    return a == b || ((a | b) & 0x7FFFFFFFu) == 0u; /* +0 == -0 */
}

static void check_from_q16(dr_q16_t x, dr_q16_t scale, int32_t v)
{
    uint32_t out;
    FUZZ_CHECK(dr_q16_to_f32(&out, x) == DR_F32_OK);
    FUZZ_CHECK(same_float(out, bits_of((float)((double)x / 65536.0))));

    FUZZ_CHECK(dr_q16_to_f32_scaled(&out, x, scale) == DR_F32_OK);
    long double p = (long double)x * (long double)scale / 4294967296.0L;
    FUZZ_CHECK(same_float(out, bits_of((float)p)));

    FUZZ_CHECK(dr_i32_to_f32(&out, v) == DR_F32_OK);
    FUZZ_CHECK(same_float(out, bits_of((float)v)));

    int rc = dr_q16_to_f32_div(&out, x, scale);
    if (scale == 0) {
        FUZZ_CHECK(rc == DR_F32_EINF && out == 0u);
        return;
    }
    FUZZ_CHECK(rc == DR_F32_OK);
    float r = f_of(out);
    FUZZ_CHECK(isfinite(r));
    /* |r div - x| no larger than for either neighbour of r (exact in long double) */
    long double e = fabsl((long double)r * scale - (long double)x);
    float up = nextafterf(r, INFINITY), dn = nextafterf(r, -INFINITY);
    FUZZ_CHECK(e <= fabsl((long double)up * scale - (long double)x));
    FUZZ_CHECK(e <= fabsl((long double)dn * scale - (long double)x));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (size_t off = 0; off < size; off += REC) {
        uint32_t a = fuzz_u32(data, size, off);
        dr_q16_t s = (dr_q16_t)fuzz_u32(data, size, off + 4u);
        int32_t v = (int32_t)fuzz_u32(data, size, off + 8u);
        check_to_q16(a, DR_Q16_ONE);
        check_to_q16(a, DR_RAD_Q16_2PI);
        check_to_q16(a, s);
        check_from_q16((dr_q16_t)a, s, v);
        check_from_q16((dr_q16_t)a, DR_RAD_Q16_2PI, v);
    }
    return 0;
}
