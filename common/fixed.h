/* fixed.h: the fixed-point formats of devreach's firmware, with their units and ranges.
 *
 * firmware/ has no float and no double. Every physical quantity is a signed 32-bit integer in
 * Q15.16 (16 fractional bits, resolution 2^-16 ~ 1.53e-5, range [-32768, 32768) of its unit);
 * the type name says the unit and the format. Arithmetic saturates at INT32_MIN/INT32_MAX
 * instead of wrapping. Conversions to and from other units are integer-only.
 *
 * | type              | unit                | format | range used                     |
 * |-------------------|---------------------|--------|--------------------------------|
 * | dr_q16_t          | none                | Q15.16 | generic                        |
 * | dr_rad_q16_t      | rad (angle)         | Q15.16 | joints and head: [-pi, pi]     |
 * | dr_radps_q16_t    | rad/s (velocity)    | Q15.16 | +-100 rad/s                    |
 * | dr_act_q16_t      | activation (1)      | Q15.16 | [0, 1] = [0, 65536]            |
 * | dr_nmprad_q16_t   | N m / rad (stiff.)  | Q15.16 | [0, 1000]                      |
 * | dr_nmsprad_q16_t  | N m s / rad (damp.) | Q15.16 | [0, 100]                       |
 * | dr_nm_q16_t       | N m (torque)        | Q15.16 | +-1000, clamped per joint      |
 * | dr_us_t           | microseconds        | uint32 | wraps after 71.6 min; compare  |
 * |                   |                     |        | with dr_us_elapsed()           |
 * | (map cells)       | activation (1)      | Q0.16  | uint16 [0, 65535/65536]        |
 *
 * Conversions: DR_Q16_INT / DR_Q16_RATIO for constants; dr_q16_from_int / _to_int,
 * dr_q16_from_milli / _to_milli (thousandths: mrad, mN m), dr_act_clamp, dr_act_to_u16 at run
 * time, all saturating. CAN's float32 fields are converted in firmware/can (integer-only).
 */
#ifndef DR_FIXED_H
#define DR_FIXED_H

#include <stdint.h>

typedef int32_t dr_q16_t;
typedef int32_t dr_rad_q16_t;
typedef int32_t dr_radps_q16_t;
typedef int32_t dr_act_q16_t;
typedef int32_t dr_nmprad_q16_t;
typedef int32_t dr_nmsprad_q16_t;
typedef int32_t dr_nm_q16_t;
typedef uint32_t dr_us_t;

#define DR_Q16_ONE ((dr_q16_t)65536)
#define DR_Q16_HALF ((dr_q16_t)32768)
#define DR_Q16_MAX INT32_MAX
#define DR_Q16_MIN INT32_MIN
#define DR_ACT_Q16_ONE DR_Q16_ONE
/* pi in Q15.16, rounded: 3.14159265 * 65536 = 205887.4 */
#define DR_RAD_Q16_PI ((dr_rad_q16_t)205887)
#define DR_RAD_Q16_2PI ((dr_rad_q16_t)411775)

/* Integer constant x (in the unit of the type) as Q15.16. Compile-time only. */
#define DR_Q16_INT(x) ((dr_q16_t)((x) * 65536))
/* Rational constant num/den (den > 0) as Q15.16, rounded to nearest, ties away from zero
 * (for either sign of num). Compile-time only. */
#define DR_Q16_RATIO(num, den)                                                                     \
    ((dr_q16_t)(((int64_t)(num) * 65536 * 2 + ((num) >= 0 ? (int64_t)(den) : -(int64_t)(den))) /  \
                (2 * (int64_t)(den))))

/* sat32(x) = clamp(x, INT32_MIN, INT32_MAX). */
static inline int32_t dr_sat32(int64_t x)
{
    return x > INT32_MAX ? INT32_MAX : (x < INT32_MIN ? INT32_MIN : (int32_t)x);
}

/* a + b, saturated. */
static inline dr_q16_t dr_q16_add(dr_q16_t a, dr_q16_t b)
{
    return dr_sat32((int64_t)a + b);
}

/* a - b, saturated. */
static inline dr_q16_t dr_q16_sub(dr_q16_t a, dr_q16_t b)
{
    return dr_sat32((int64_t)a - b);
}

/* a * b in Q15.16, rounded to nearest (ties away from zero), saturated. */
static inline dr_q16_t dr_q16_mul(dr_q16_t a, dr_q16_t b)
{
    int64_t p = (int64_t)a * b;
    p += (p >= 0) ? 32768 : -32768;
    return dr_sat32(p / 65536);
}

/* a / b in Q15.16, rounded to nearest, saturated; b == 0 gives +-DR_Q16_MAX (0 for a == 0). */
static inline dr_q16_t dr_q16_div(dr_q16_t a, dr_q16_t b)
{
    if (b == 0)
        return a > 0 ? DR_Q16_MAX : (a < 0 ? DR_Q16_MIN : 0);
    int64_t n = (int64_t)a * 65536;
    int64_t half = (b > 0 ? b : -(int64_t)b) / 2;
    n += ((n >= 0) == (b > 0)) ? (b > 0 ? half : -half) : (b > 0 ? -half : half);
    return dr_sat32(n / b);
}

/* clamp(x, lo, hi). */
static inline int32_t dr_clamp32(int32_t x, int32_t lo, int32_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* |x|, saturated (|INT32_MIN| gives INT32_MAX). */
static inline int32_t dr_abs32(int32_t x)
{
    return x == INT32_MIN ? INT32_MAX : (x < 0 ? -x : x);
}

/* Microseconds from `since` to `now`, correct across one wrap of the 32-bit clock. */
static inline uint32_t dr_us_elapsed(dr_us_t now, dr_us_t since)
{
    return (uint32_t)(now - since);
}

/* exp(-x) for x >= 0 in Q15.16 (x < 0 is taken as 0): x = n ln2 + r, r in [0, ln2),
 * exp(-r) by its Taylor series to r^6 (error < 2^-16), then shifted right by n; 0 for
 * x >= 17 ln2. Within 2 LSB (3e-5) of the exact value. Division-free but for one 32-bit
 * division (1/k by Q30 reciprocals). */
static inline dr_q16_t dr_q16_exp_neg(dr_q16_t x)
{
    static const int64_t inv_k[7] = {0, 1073741824, 536870912, 357913941, 268435456,
                                     214748365, 178956971}; /* round(2^30 / k) */
    const uint32_t ln2 = 45426u; /* ln 2 * 65536 */
    if (x <= 0)
        return DR_Q16_ONE;
    uint32_t n = (uint32_t)x / ln2;
    if (n >= 17u)
        return 0;
    int64_t r = (int64_t)((uint32_t)x - n * ln2); /* Q16, [0, ln2) */
    /* Horner in Q30: 1 - r (1 - r/2 (1 - r/3 (1 - r/4 (1 - r/5 (1 - r/6))))) */
    int64_t rq = r << 14; /* Q30 */
    int64_t one = (int64_t)1 << 30;
    int64_t t = one;
    for (int k = 6; k >= 1; k--)
        t = one - ((((rq * t) >> 30) * inv_k[k]) >> 30);
    int64_t res = (t + ((int64_t)1 << 13)) >> 14; /* Q16 */
    return (dr_q16_t)((res + ((n > 0u) ? ((int64_t)1 << (n - 1u)) : 0)) >> n);
}

/* a * b / c with a 64-bit intermediate, rounded to nearest, saturated; c == 0 gives
 * +-DR_Q16_MAX (0 if a * b == 0). Unit: that of a * b / c. */
static inline int32_t dr_muldiv32(int32_t a, int32_t b, int32_t c)
{
    int64_t p = (int64_t)a * b;
    if (c == 0)
        return p > 0 ? DR_Q16_MAX : (p < 0 ? DR_Q16_MIN : 0);
    int64_t h = (c > 0 ? (int64_t)c : -(int64_t)c) / 2;
    p += ((p >= 0) == (c > 0)) ? (c > 0 ? h : -h) : (c > 0 ? -h : h);
    return dr_sat32(p / c);
}

/* ---- conversions (integer-only, saturating, rounded to nearest with ties away from 0) ---- */

/* x (an integer in the unit of the type) as Q15.16: x 2^16, saturated. */
static inline dr_q16_t dr_q16_from_int(int32_t x)
{
    return dr_sat32((int64_t)x * 65536);
}

/* Q15.16 to the nearest integer of its unit. */
static inline int32_t dr_q16_to_int(dr_q16_t q)
{
    int64_t v = q;
    return (int32_t)(v >= 0 ? (v + 32768) >> 16 : -((-v + 32768) >> 16));
}

/* A value in thousandths of the unit (mrad, mrad/s, mN m, ...) as Q15.16: milli 2^16 / 1000,
 * saturated. */
static inline dr_q16_t dr_q16_from_milli(int32_t milli)
{
    int64_t n = (int64_t)milli * 65536;
    return dr_sat32((n >= 0 ? n + 500 : n - 500) / 1000);
}

/* Q15.16 in thousandths of its unit: q 1000 / 2^16. */
static inline int32_t dr_q16_to_milli(dr_q16_t q)
{
    int64_t n = (int64_t)q * 1000;
    return (int32_t)(n >= 0 ? (n + 32768) >> 16 : -((-n + 32768) >> 16));
}

/* An activation clamped to its range [0, 1]. */
static inline dr_act_q16_t dr_act_clamp(dr_act_q16_t a)
{
    return dr_clamp32(a, 0, DR_ACT_Q16_ONE);
}

/* An activation as Q0.16 storage (the map's cells): clamp(a, 0, 65535), 1.0 stored as 65535. */
static inline uint16_t dr_act_to_u16(dr_act_q16_t a)
{
    return (uint16_t)dr_clamp32(a, 0, 65535);
}

#endif
