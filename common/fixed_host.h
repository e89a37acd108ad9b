/* fixed_host.h: Q15.16 (common/fixed.h) to and from double, for host code only: the simulator,
 * the Linux port, the tools, the tests and the benchmarks. The one double <-> Q16 conversion of
 * devreach; firmware/ never includes it (it has no double: tests/firmware/test_rules.c). */
#ifndef DR_FIXED_HOST_H
#define DR_FIXED_HOST_H

#include <math.h>
#include <stdint.h>

/* x (in its unit) as Q15.16: round(x * 65536), halves towards +inf (floor(x * 65536 + 0.5)),
 * saturated to int32 (NaN: 0). */
static inline int32_t dr_q16_of_double(double x)
{
    double v = floor(x * 65536.0 + 0.5);
    if (v != v)
        return 0; /* NaN */
    if (v > 2147483647.0)
        v = 2147483647.0;
    if (v < -2147483648.0)
        v = -2147483648.0;
    return (int32_t)v;
}

/* Q15.16 as a double in its unit: q / 65536. */
static inline double dr_q16_to_double(int32_t q)
{
    return (double)q / 65536.0;
}

#endif
