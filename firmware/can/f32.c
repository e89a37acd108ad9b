/* f32.c: integer-only IEEE 754 binary32 <-> Q15.16 (see f32.h). */
#include "firmware/can/f32.h"

#define F32_SIGN 0x80000000u
#define F32_EXP_MASK 0x7F800000u
#define F32_FRAC_MASK 0x007FFFFFu

/* Number of significant bits of a (0 for a == 0): the CLZ instruction where there is one. */
static int bitlen64(uint64_t a)
{
#if defined(__GNUC__)
    return a ? 64 - __builtin_clzll(a) : 0;
#else
    int n = 0;
    while (a) {
        a >>= 1;
        n++;
    }
    return n;
#endif
}

/* float32 bits of (-1)^neg * (a + sticky * epsilon) * 2^exp2, rounded to nearest even; sticky
 * says the true value lies strictly above a (a truncated quotient). exp2 must keep the result
 * in float32's normal range, as every caller in this file does. */
static uint32_t f32_pack(int neg, uint64_t a, int exp2, int sticky)
{
    if (a == 0)
        return 0u;
    int n = bitlen64(a);
    uint64_t m;
    if (n > 24) {
        int sh = n - 24;
        uint64_t rem = a & ((1ull << sh) - 1u);
        uint64_t half = 1ull << (sh - 1);
        m = a >> sh;
        if (rem > half || (rem == half && (sticky || (m & 1u))))
            m++;
        exp2 += sh;
        if (m == (1ull << 24)) {
            m >>= 1;
            exp2++;
        }
    } else {
        m = a << (24 - n);
        exp2 -= 24 - n;
    }
    int biased = exp2 + 23 + 127;
    uint32_t s = neg ? F32_SIGN : 0u;
    if (biased >= 255)
        return s | F32_EXP_MASK;
    if (biased <= 0)
        return s;
    return s | ((uint32_t)biased << 23) | ((uint32_t)m & F32_FRAC_MASK);
}

/* NaN: exponent all ones, fraction non-zero. */
int dr_f32_is_nan(uint32_t bits)
{
    return (bits & F32_EXP_MASK) == F32_EXP_MASK && (bits & F32_FRAC_MASK) != 0u;
}

/* Inf: exponent all ones, fraction zero. */
int dr_f32_is_inf(uint32_t bits)
{
    return (bits & ~F32_SIGN) == F32_EXP_MASK;
}

/* out = round(f * 65536). */
int dr_f32_to_q16(dr_q16_t *out, uint32_t bits)
{
    return dr_f32_to_q16_scaled(out, bits, DR_Q16_ONE);
}

/* out = round(m * 2^e * scale): f = m * 2^e with a 24-bit m, one rounding to nearest even. */
int dr_f32_to_q16_scaled(dr_q16_t *out, uint32_t bits, dr_q16_t scale_q16)
{
    *out = 0;
    uint32_t bexp = (bits & F32_EXP_MASK) >> 23;
    if (bexp == 0xFFu) /* NaN (fraction non-zero) or Inf */
        return (bits & F32_FRAC_MASK) ? DR_F32_ENAN : DR_F32_EINF;
    uint32_t m = bits & F32_FRAC_MASK;
    int e;
    if (bexp == 0u) {
        e = -149; /* subnormal: 0.frac * 2^-126 */
    } else {
        m |= 0x00800000u;
        e = (int)bexp - 150;
    }
    int neg = ((bits & F32_SIGN) != 0u) != (scale_q16 < 0);
    uint32_t s = scale_q16 < 0 ? 0u - (uint32_t)scale_q16 : (uint32_t)scale_q16;
    uint64_t p = (uint64_t)m * s; /* < 2^55 */
    uint64_t lim = neg ? 2147483648u : 2147483647u;
    uint64_t r;
    if (p == 0u)
        return DR_F32_OK;
    if (e >= 0) {
        if (e > 40 || p > (lim >> e))
            goto saturate;
        r = p << e;
    } else {
        int sh = -e;
        if (sh > 60) {
            r = 0u; /* p / 2^sh < 2^-5 */
        } else {
            uint64_t rem = p & ((1ull << sh) - 1u);
            uint64_t half = 1ull << (sh - 1);
            r = p >> sh;
            if (rem > half || (rem == half && (r & 1u)))
                r++;
        }
        if (r > lim)
            goto saturate;
    }
    *out = neg ? (dr_q16_t)(-(int64_t)r) : (dr_q16_t)r;
    return DR_F32_OK;
saturate:
    *out = neg ? INT32_MIN : INT32_MAX;
    return DR_F32_ESAT;
}

/* out = float32(x * 2^-16). */
int dr_q16_to_f32(uint32_t *out, dr_q16_t x)
{
    uint64_t a = x < 0 ? (uint64_t)(-(int64_t)x) : (uint64_t)x;
    *out = f32_pack(x < 0, a, -16, 0);
    return DR_F32_OK;
}

/* out = float32(x * scale * 2^-32). */
int dr_q16_to_f32_scaled(uint32_t *out, dr_q16_t x, dr_q16_t scale_q16)
{
    int64_t p = (int64_t)x * scale_q16;
    uint64_t a = p < 0 ? (uint64_t)0 - (uint64_t)p : (uint64_t)p;
    *out = f32_pack(p < 0, a, -32, 0);
    return DR_F32_OK;
}

/* out = float32(x / d): q = floor(|x| * 2^k / |d|) with k chosen to give q >= 2^30 bits of
 * precision, the remainder kept as a sticky bit, then one rounding. */
int dr_q16_to_f32_div(uint32_t *out, dr_q16_t x, dr_q16_t div_q16)
{
    *out = 0u;
    if (div_q16 == 0)
        return DR_F32_EINF;
    uint64_t a = x < 0 ? (uint64_t)(-(int64_t)x) : (uint64_t)x;
    uint64_t d = div_q16 < 0 ? (uint64_t)(-(int64_t)div_q16) : (uint64_t)div_q16;
    if (a == 0u)
        return DR_F32_OK;
    int k = 62 - bitlen64(a); /* a << k < 2^62 */
    uint64_t n = a << k;
    uint64_t q = n / d;
    int sticky = (n % d) != 0u;
    *out = f32_pack((x < 0) != (div_q16 < 0), q, -k, sticky);
    return DR_F32_OK;
}

/* out = float32(v). */
int dr_i32_to_f32(uint32_t *out, int32_t v)
{
    uint64_t a = v < 0 ? (uint64_t)(-(int64_t)v) : (uint64_t)v;
    *out = f32_pack(v < 0, a, 0, 0);
    return DR_F32_OK;
}
