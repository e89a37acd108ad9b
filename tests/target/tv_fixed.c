/* tv_fixed.c: vectors of firmware/fixed.h (saturating Q15.16 arithmetic) over edge values. */
#include "common/fixed.h"
#include "tests/target/tv.h"

static const int32_t edge[] = {
    0, 1, -1, 2, -2, 32767, 32768, -32768, 65535, 65536, -65536, 65537, 98304, -98304,
    DR_RAD_Q16_PI, -DR_RAD_Q16_PI, DR_RAD_Q16_2PI, 1 << 20, -(1 << 20), 0x00FFFFFF, 0x7FFF0000,
    (int32_t)0x80010000, INT32_MAX, INT32_MIN, INT32_MAX - 1, INT32_MIN + 1, 12345678, -7654321,
};
#define N_EDGE (sizeof edge / sizeof edge[0])

static uint32_t u(int32_t v)
{
    return (uint32_t)v;
}

void dr_tv_fixed(dr_tv_t *tv)
{
    dr_tv_begin(tv, "fixed_mul");
    for (unsigned i = 0; i < N_EDGE; i++)
        for (unsigned j = 0; j < N_EDGE; j++)
            dr_tv_u32(tv, u(dr_q16_mul(edge[i], edge[j])));
    dr_tv_end(tv);
    dr_tv_begin(tv, "fixed_div");
    for (unsigned i = 0; i < N_EDGE; i++)
        for (unsigned j = 0; j < N_EDGE; j++)
            dr_tv_u32(tv, u(dr_q16_div(edge[i], edge[j])));
    dr_tv_end(tv);
    dr_tv_begin(tv, "fixed_addsub");
    for (unsigned i = 0; i < N_EDGE; i++)
        for (unsigned j = 0; j < N_EDGE; j++) {
            dr_tv_u32(tv, u(dr_q16_add(edge[i], edge[j])));
            dr_tv_u32(tv, u(dr_q16_sub(edge[i], edge[j])));
        }
    dr_tv_end(tv);
    dr_tv_begin(tv, "fixed_misc");
    for (unsigned i = 0; i < N_EDGE; i++) {
        dr_tv_u32(tv, u(dr_abs32(edge[i])));
        dr_tv_u32(tv, u(dr_clamp32(edge[i], -65536, 98304)));
        dr_tv_u32(tv, u(dr_sat32((int64_t)edge[i] * 3)));
        dr_tv_u32(tv, dr_us_elapsed((dr_us_t)edge[i], 0xFFFFFF00u));
    }
    dr_tv_end(tv);
}
