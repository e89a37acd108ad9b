/* conv.c: double <-> Q15.16 (conv.h). */
#include "sim/conv.h"

#include <math.h>

int32_t sim_q16(double x)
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

double sim_q16_to_d(int32_t q)
{
    return (double)q / 65536.0;
}
