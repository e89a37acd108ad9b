/* ramp.c: the activation ramp of Eq. 11. */
#include "firmware/ramp.h"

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
}

/* C_init = C_t, C_final = c_final, t = 0. */
void dr_ramp_start(dr_ramp_t *r, const dr_act_q16_t c_final[DR_N_PRIMS], uint32_t n_steps)
{
    for (int j = 0; j < DR_N_PRIMS; j++) {
        r->c_init[j] = r->c[j];
        r->c_final[j] = c_final[j];
    }
    r->step = 0u;
    r->n_steps = n_steps ? n_steps : 1u;
}

/* C_t = C_init + round((C_final - C_init) t / n) (Eq. 11, exact at t = n). */
int dr_ramp_step(dr_ramp_t *r)
{
    if (r->step >= r->n_steps)
        return 0;
    r->step++;
    for (int j = 0; j < DR_N_PRIMS; j++) {
        int64_t d = (int64_t)r->c_final[j] - r->c_init[j];
        int64_t num = d * (int64_t)r->step;
        int64_t n = (int64_t)r->n_steps;
        int64_t q = (num >= 0 ? num + n / 2 : num - n / 2) / n;
        r->c[j] = dr_sat32((int64_t)r->c_init[j] + q);
    }
    return r->step < r->n_steps;
}

/* step == n_steps. */
int dr_ramp_done(const dr_ramp_t *r)
{
    return r->step >= r->n_steps;
}
