/* test_ramp.c: firmware/ramp.c against Eq. 11 in double precision: C_t within 0.5 LSB of
 * C_init + (C_final - C_init) t / n at every step, exactly C_final at t = n, restart mid-ramp. */
#include <math.h>

#include "firmware/ramp.h"
#include "tests/testlib.h"

static int check_ramp(dr_ramp_t *r, const dr_act_q16_t from[DR_N_PRIMS],
                      const dr_act_q16_t to[DR_N_PRIMS], uint32_t n)
{
    int ok = 1;
    for (uint32_t t = 1; t <= n; t++) {
        int moving = dr_ramp_step(r);
        ok &= moving == (t < n);
        for (int m = 0; m < DR_N_PRIMS; m++) {
            /* Eq. 11 summed: C_t = C_init + t (C_final - C_init) / n_steps */
            double ref = from[m] + (double)t * ((double)to[m] - (double)from[m]) / n;
            ok &= fabs(r->c[m] - ref) <= 0.5;
        }
    }
    for (int m = 0; m < DR_N_PRIMS; m++)
        ok &= r->c[m] == to[m];
    ok &= dr_ramp_done(r);
    ok &= dr_ramp_step(r) == 0;
    return ok;
}

int main(void)
{
    dr_ramp_t r;
    const dr_act_q16_t a[DR_N_PRIMS] = {0, DR_Q16_ONE, 12345, 40000};
    const dr_act_q16_t b[DR_N_PRIMS] = {DR_Q16_ONE, 0, 12346, 3};
    dr_ramp_reset(&r, a);
    CHECK(dr_ramp_done(&r));
    CHECK_EQ(r.c[2], 12345);
    const uint32_t ns[] = {1, 2, 3, 7, 50, 300, 1000};
    for (unsigned k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        dr_ramp_reset(&r, a);
        dr_ramp_start(&r, b, ns[k]);
        CHECK(check_ramp(&r, a, b, ns[k]));
    }
    /* n_steps 0 is taken as 1 */
    dr_ramp_reset(&r, a);
    dr_ramp_start(&r, b, 0);
    CHECK(check_ramp(&r, a, b, 1));
    /* a new command mid-ramp starts from the current C */
    dr_ramp_reset(&r, a);
    dr_ramp_start(&r, b, 10);
    for (int t = 0; t < 4; t++)
        (void)dr_ramp_step(&r);
    dr_act_q16_t mid[DR_N_PRIMS];
    for (int m = 0; m < DR_N_PRIMS; m++)
        mid[m] = r.c[m];
    CHECK_EQ(mid[0], 26214); /* round(65536 * 4 / 10) */
    dr_ramp_start(&r, a, 6);
    for (int m = 0; m < DR_N_PRIMS; m++)
        CHECK_EQ(r.c_init[m], mid[m]);
    CHECK(check_ramp(&r, mid, a, 6));
    /* extreme values do not wrap */
    const dr_act_q16_t lo[DR_N_PRIMS] = {INT32_MIN, INT32_MAX, 0, -5};
    const dr_act_q16_t hi[DR_N_PRIMS] = {INT32_MAX, INT32_MIN, -1, 5};
    dr_ramp_reset(&r, lo);
    dr_ramp_start(&r, hi, 3);
    CHECK(check_ramp(&r, lo, hi, 3));
    return dr_test_end();
}
