/* ramp.c: the activation ramp of Eq. 11. */
#include "firmware/ramp.h"

/* The loops over DR_N_PRIMS of the tick fully unrolled (GCC at -O2 keeps it rolled). */
#if defined(__GNUC__) && !defined(__clang__)
#define RAMP_UNROLL _Pragma("GCC unroll 8")
#else
#define RAMP_UNROLL
#endif

/* C_t = C_init = C_final = c. */
void dr_ramp_reset(dr_ramp_t *r, const dr_act_q16_t c[DR_N_PRIMS])
{
    for (int j = 0; j < DR_N_PRIMS; j++) {
        r->c[j] = c[j];
        r->c_init[j] = c[j];
        r->c_final[j] = c[j];
    }
    r->step = 1u;
    r->n_steps = 1u;
    for (int j = 0; j < DR_N_PRIMS; j++)
        r->quo[j] = r->rem[j] = r->dquo[j] = r->drem[j] = 0u;
}

/* C_init = C_t, C_final = c_final, t = 0: quotient 0, remainder n/2; per tick |d| / n
 * (|d| < 2^32 exact in 32 bits). */
void dr_ramp_start(dr_ramp_t *r, const dr_act_q16_t c_final[DR_N_PRIMS], uint32_t n_steps)
{
    const uint32_t n = n_steps ? (n_steps > 0x80000000u ? 0x80000000u : n_steps) : 1u;
    const uint32_t half = n / 2u;
    r->step = 0u;
    r->n_steps = n;
    RAMP_UNROLL for (int j = 0; j < DR_N_PRIMS; j++) {
        int32_t c0 = r->c[j], c1 = c_final[j];
        uint32_t ad = c1 >= c0 ? (uint32_t)c1 - (uint32_t)c0 : (uint32_t)c0 - (uint32_t)c1;
        r->c_init[j] = c0;
        r->c_final[j] = c1;
        r->dquo[j] = ad / n;
        r->drem[j] = ad % n;
        r->quo[j] = 0u;
        r->rem[j] = half;
    }
}

/* C_t = C_init + sign(d) floor((|d| t + n/2) / n), d = C_final - C_init (Eq. 11, exact at
 * t = n), the quotient advanced incrementally. quo <= |d| for t <= n, so C_t lies between
 * C_init and C_final: the sum never leaves 32 bits (it ran in 64 bits, saturated, before). */
int dr_ramp_step(dr_ramp_t *r)
{
    if (r->step >= r->n_steps)
        return 0;
    r->step++;
    const uint32_t n = r->n_steps;
    RAMP_UNROLL for (int j = 0; j < DR_N_PRIMS; j++) {
        uint32_t quo = r->quo[j] + r->dquo[j], rem = r->rem[j] + r->drem[j]; /* < 2 n <= 2e6 */
        if (rem >= n) {
            rem -= n;
            quo++;
        }
        r->quo[j] = quo;
        r->rem[j] = rem;
        uint32_t ci = (uint32_t)r->c_init[j];
        r->c[j] = (dr_act_q16_t)(r->c_final[j] >= r->c_init[j] ? ci + quo : ci - quo);
    }
    return r->step < r->n_steps;
}

/* step == n_steps. */
int dr_ramp_done(const dr_ramp_t *r)
{
    return r->step >= r->n_steps;
}
