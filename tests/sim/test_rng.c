/* test_rng.c: sim/rng.c: a seed gives the same sequence every time, different seeds different
 * ones (seed 0 included); uniform deviates stay in [0, 1) and [lo, hi) with the right mean and
 * spread; normal deviates have mean 0 and variance 1. */
#include <math.h>
#include <stdint.h>

#include "sim/rng.h"
#include "tests/testlib.h"

#define N 200000

static void reproducible_per_seed(void)
{
    sim_rng_t a, b;
    sim_rng_seed(&a, 42);
    sim_rng_seed(&b, 42);
    int same = 1;
    for (int i = 0; i < 1000; i++)
        same &= sim_rng_u64(&a) == sim_rng_u64(&b);
    CHECK(same);
}

static void seeds_differ(void)
{
    uint64_t seeds[] = {0, 1, 2, 42, 0xFFFFFFFFFFFFFFFFull};
    uint64_t first[5];
    for (int k = 0; k < 5; k++) {
        sim_rng_t r;
        sim_rng_seed(&r, seeds[k]);
        first[k] = sim_rng_u64(&r);
        CHECK(first[k] != 0 || sim_rng_u64(&r) != 0); /* seed 0 is not a dead state */
    }
    for (int i = 0; i < 5; i++)
        for (int j = i + 1; j < 5; j++)
            CHECK(first[i] != first[j]);
}

static void uniform_in_range(void)
{
    sim_rng_t r;
    sim_rng_seed(&r, 7);
    double sum = 0, sum2 = 0, lo = 1, hi = 0;
    int in = 1;
    for (int i = 0; i < N; i++) {
        double u = sim_rng_uniform(&r);
        in &= u >= 0.0 && u < 1.0;
        sum += u;
        sum2 += u * u;
        lo = u < lo ? u : lo;
        hi = u > hi ? u : hi;
    }
    CHECK(in);
    double m = sum / N, v = sum2 / N - m * m;
    /* mean 1/2, variance 1/12; 5 standard errors */
    CHECK_NEAR(m, 0.5, 5 * sqrt(1.0 / 12 / N));
    CHECK_NEAR(v, 1.0 / 12, 0.002);
    CHECK(lo < 1e-3 && hi > 1 - 1e-3);
    int ok = 1;
    for (int i = 0; i < 10000; i++) {
        double x = sim_rng_range(&r, -3.0, 5.0);
        ok &= x >= -3.0 && x < 5.0;
    }
    CHECK(ok);
    CHECK(sim_rng_range(&r, 2.0, 2.0) == 2.0);
}

static void uniform_bits_balanced(void)
{
    sim_rng_t r;
    sim_rng_seed(&r, 3);
    long ones[64] = {0};
    for (int i = 0; i < 20000; i++) {
        uint64_t x = sim_rng_u64(&r);
        for (int b = 0; b < 64; b++)
            ones[b] += (long)((x >> b) & 1u);
    }
    int ok = 1;
    for (int b = 0; b < 64; b++)
        ok &= fabs((double)ones[b] / 20000.0 - 0.5) < 0.02; /* > 5 standard errors */
    CHECK(ok);
}

static void normal_moments(void)
{
    sim_rng_t r;
    sim_rng_seed(&r, 11);
    double sum = 0, sum2 = 0;
    int finite = 1, beyond3 = 0;
    for (int i = 0; i < N; i++) {
        double x = sim_rng_normal(&r);
        finite &= isfinite(x);
        sum += x;
        sum2 += x * x;
        beyond3 += fabs(x) > 3 ? 1 : 0;
    }
    CHECK(finite);
    double m = sum / N, v = sum2 / N - m * m;
    CHECK_NEAR(m, 0.0, 5 * sqrt(1.0 / N));
    CHECK_NEAR(v, 1.0, 0.02);
    /* P(|x| > 3) = 0.0027 */
    CHECK(beyond3 > N * 0.0015 && beyond3 < N * 0.004);
}

int main(void)
{
    DR_RUN(reproducible_per_seed);
    DR_RUN(seeds_differ);
    DR_RUN(uniform_in_range);
    DR_RUN(uniform_bits_balanced);
    DR_RUN(normal_moments);
    return dr_test_end();
}
