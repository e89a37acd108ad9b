/* ramp.h: the activation ramp (paper section 3.2, Eq. 11).
 *
 * C_{t+1} = C_t + (C_final - C_initial)/n_steps: C moves linearly from its value when the command
 * arrived (C_initial) to C_final over n_steps control ticks. devreach computes each step as
 * C_t = C_initial + round((C_final - C_initial) t / n_steps), which is Eq. 11 without the
 * accumulated rounding: after exactly n_steps ticks C equals C_final bit for bit. A new command
 * mid-ramp starts from the current C_t. */
#ifndef DR_RAMP_H
#define DR_RAMP_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"

/* Ramp state (activations 1, Q15.16). */
typedef struct {
    dr_act_q16_t c[DR_N_PRIMS];       /* C_t, the current activation */
    dr_act_q16_t c_init[DR_N_PRIMS];  /* C_initial */
    dr_act_q16_t c_final[DR_N_PRIMS]; /* C_final */
    uint32_t step;                    /* ticks done, 0..n_steps */
    uint32_t n_steps;                 /* ticks of this ramp (>= 1) */
    /* (|C_final - C_init| t + n/2) / n kept as quotient and remainder, advanced by
     * |C_final - C_init| / n and its remainder each tick: no division in the tick */
    uint32_t quo[DR_N_PRIMS], rem[DR_N_PRIMS], dquo[DR_N_PRIMS], drem[DR_N_PRIMS];
} dr_ramp_t;

/* C_t = C_initial = C_final = c: a ramp at rest on c. */
void dr_ramp_reset(dr_ramp_t *r, const dr_act_q16_t c[DR_N_PRIMS]);

/* Start a ramp from the current C_t to c_final over n_steps ticks (0 is taken as 1, more
 * than 2^31 as 2^31). */
void dr_ramp_start(dr_ramp_t *r, const dr_act_q16_t c_final[DR_N_PRIMS], uint32_t n_steps);

/* One tick of Eq. 11: C_t = C_init + (C_final - C_init) t / n_steps, t = step + 1 (saturating
 * at n_steps). Returns 1 while the ramp moves, 0 once C_t == C_final. */
int dr_ramp_step(dr_ramp_t *r);

/* 1 if the ramp reached C_final. */
int dr_ramp_done(const dr_ramp_t *r);

#endif
