/* rng.h: the simulator's own deterministic PRNG (prefix sim_rng_): xoshiro256** seeded by
 * splitmix64, uniform and normal deviates. No global state, no time of day: a seed gives the
 * same sequence on every run and machine. */
#ifndef SIM_RNG_H
#define SIM_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} sim_rng_t;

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
