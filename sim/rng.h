/* rng.h: the simulator's own deterministic PRNG (prefix sim_rng_): xoshiro256** seeded by
 * splitmix64, uniform and normal deviates. No global state, no time of day: a seed gives the
 * same sequence on every run and machine. */
#ifndef SIM_RNG_H
#define SIM_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} sim_rng_t;

/* x rotated left by k (1..63): the generator's rotation. */
static inline uint64_t sim_rng_rotl64(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

/* The generator's step on a state (xoshiro256**): the next 64 bits. Inline for hot loops that
 * keep the state in locals (sim/retina_analytic.c); sim_rng_u64 is this on r->s. */
static inline uint64_t sim_rng_step(uint64_t s[4])
{
    uint64_t out = sim_rng_rotl64(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = sim_rng_rotl64(s[3], 45);
    return out;
}

/* 64 random bits as a uniform in [0, 1): their top 53 bits / 2^53. */
static inline double sim_rng_uniform_of(uint64_t bits)
{
    return (double)(bits >> 11) * (1.0 / 9007199254740992.0);
}

/* Seed the generator (any 64-bit value, 0 included). */
void sim_rng_seed(sim_rng_t *r, uint64_t seed);

/* Next 64 random bits. */
uint64_t sim_rng_u64(sim_rng_t *r);

/* Uniform in [0, 1): 53 random bits. */
double sim_rng_uniform(sim_rng_t *r);

/* Uniform in [lo, hi). */
double sim_rng_range(sim_rng_t *r, double lo, double hi);

/* Standard normal deviate (Box-Muller, one value per call). */
double sim_rng_normal(sim_rng_t *r);

#endif
