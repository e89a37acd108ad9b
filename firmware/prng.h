/* prng.h: a seeded deterministic PRNG (PCG32, O'Neill 2014: 64-bit LCG state, XSH-RR output)
 * and the exploration noise of the learning procedure (paper section 3.3, Eq. 15:
 * C = f^(q) + n, n zero-mean uniform). Same seed -> same sequence on every platform. */
#ifndef DR_PRNG_H
#define DR_PRNG_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"

typedef struct {
    uint64_t state;
    uint64_t inc; /* odd */
} dr_prng_t;

/* Seed the generator (any seed, including 0, is valid). */
void dr_prng_seed(dr_prng_t *p, uint32_t seed);

/* Next uniformly distributed 32-bit value. */
uint32_t dr_prng_u32(dr_prng_t *p);

/* Uniform integer in [lo, hi] (inclusive; lo <= hi), by 64-bit multiply-shift. */
int32_t dr_prng_range(dr_prng_t *p, int32_t lo, int32_t hi);

/* n_j uniform in [-amp, amp] (Q15.16, amp >= 0) for each primitive (Eq. 15's n). amp <= 0
 * gives zeros and draws nothing. */
void dr_prng_noise(dr_act_q16_t n[DR_N_PRIMS], dr_prng_t *p, dr_act_q16_t amp);

#endif
