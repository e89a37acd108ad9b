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
    for (int j = 0; j < DR_N_PRIMS; j++)
        r->quo[j] = r->rem[j] = r->dquo[j] = r->drem[j] = 0u;
}

/* C_init = C_t, C_final = c_final, t = 0: quotient 0, remainder n/2; per tick |d| / n. */
void dr_ramp_start(dr_ramp_t *r, const dr_act_q16_t c_final[DR_N_PRIMS], uint32_t n_steps)
{
    r->step = 0u;
    r->n_steps = n_steps ? (n_steps > 0x80000000u ? 0x80000000u : n_steps) : 1u;
    for (int j = 0; j < DR_N_PRIMS; j++) {
        r->c_init[j] = r->c[j];
        r->c_final[j] = c_final[j];
        int64_t d = (int64_t)c_final[j] - r->c[j];
        uint32_t ad = (uint32_t)(d >= 0 ? d : -d); /* < 2^32 */
        r->dquo[j] = ad / r->n_steps;
        r->drem[j] = ad % r->n_steps;
        r->quo[j] = 0u;
        r->rem[j] = r->n_steps / 2u;
    }
}

/* C_t = C_init + sign(d) floor((|d| t + n/2) / n), d = C_final - C_init (Eq. 11, exact at
 * t = n), the quotient advanced incrementally. */
int dr_ramp_step(dr_ramp_t *r)
{
    if (r->step >= r->n_steps)
        return 0;
    r->step++;
    for (int j = 0; j < DR_N_PRIMS; j++) {
        r->quo[j] += r->dquo[j];
        r->rem[j] += r->drem[j]; /* < 2 n <= 2e6 */
        if (r->rem[j] >= r->n_steps) {
            r->rem[j] -= r->n_steps;
            r->quo[j]++;
        }
        int64_t v = r->c_final[j] >= r->c_init[j] ? (int64_t)r->c_init[j] + r->quo[j]
                                                   : (int64_t)r->c_init[j] - r->quo[j];
        r->c[j] = dr_sat32(v);
    }
    return r->step < r->n_steps;
}

/* step == n_steps. */
int dr_ramp_done(const dr_ramp_t *r)
{
    return r->step >= r->n_steps;
}
