/* rng.c: xoshiro256** (Blackman and Vigna) with splitmix64 seeding. */
#include "sim/rng.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void sim_rng_seed(sim_rng_t *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x);
}

uint64_t sim_rng_u64(sim_rng_t *r)
{
    return sim_rng_step(r->s);
}

double sim_rng_uniform(sim_rng_t *r)
{
    return sim_rng_uniform_of(sim_rng_u64(r));
}

double sim_rng_range(sim_rng_t *r, double lo, double hi)
{
    return lo + (hi - lo) * sim_rng_uniform(r);
}

double sim_rng_normal(sim_rng_t *r)
{
    double u = 1.0 - sim_rng_uniform(r); /* (0, 1] */
    double v = sim_rng_uniform(r);
    return sqrt(-2.0 * log(u)) * cos(6.28318530717958648 * v);
}
