/* prng.c: PCG32 (XSH-RR) and Eq. 15's uniform exploration noise. */
#include "firmware/prng.h"

#define DR_PCG_MULT 6364136223846793005ull

/* state = 0, inc = 2 seq + 1; state = step(state + seed) (PCG32's srandom). */
void dr_prng_seed(dr_prng_t *p, uint32_t seed)
{
    p->state = 0u;
    p->inc = ((uint64_t)0xDA3E39CBu << 1) | 1u;
    (void)dr_prng_u32(p);
    p->state += (uint64_t)seed * 0x9E3779B97F4A7C15ull + 0x853C49E6748FEA9Bull;
    (void)dr_prng_u32(p);
}

/* state' = state * M + inc; out = rotr32(((state ^ state >> 18) >> 27), state >> 59). */
uint32_t dr_prng_u32(dr_prng_t *p)
{
    uint64_t old = p->state;
    p->state = old * DR_PCG_MULT + p->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
}

/* lo + floor(u32 * (hi - lo + 1) / 2^32). */
int32_t dr_prng_range(dr_prng_t *p, int32_t lo, int32_t hi)
{
    if (hi <= lo)
        return lo;
    uint64_t span = (uint64_t)((int64_t)hi - (int64_t)lo) + 1u;
    uint64_t r = ((uint64_t)dr_prng_u32(p) * span) >> 32;
    return (int32_t)((int64_t)lo + (int64_t)r);
}

/* n_j ~ U[-amp, amp] (Eq. 15): dr_prng_range(p, -amp, amp) each, the span 2 amp + 1 < 2^32
 * computed once and the sum in 32 bits (-amp + r <= amp). */
void dr_prng_noise(dr_act_q16_t n[DR_N_PRIMS], dr_prng_t *p, dr_act_q16_t amp)
{
    if (amp <= 0) {
        for (int j = 0; j < DR_N_PRIMS; j++)
            n[j] = 0;
        return;
    }
    uint32_t span = 2u * (uint32_t)amp + 1u;
    for (int j = 0; j < DR_N_PRIMS; j++) {
        uint32_t r = (uint32_t)(((uint64_t)dr_prng_u32(p) * span) >> 32);
        n[j] = (dr_act_q16_t)((int64_t)r - amp);
    }
}
