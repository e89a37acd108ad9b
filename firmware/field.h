/* field.h: actuators, motor primitives and the joint torque field (paper section 2.1.1).
 *
 * Actuator i is a linear spring on joint act_joint[i]: tau_i = -a_i kappa_i (q - q0_i) (Eq. 1).
 * Primitive j activates actuator i when conn[j][i] = 1 (the matrix I of Eq. 5; the paper's
 * table by default), so a_i = sum_j I_ji C_j and T(q, C) = sum_j sum_i I_ji tau_i(q, C_j)
 * (Eqs. 4, 6), plus an optional viscous term -b_j qd_j. The equilibrium point of a C (Eq. 12)
 * has a closed form because each actuator acts on one joint:
 *     q*_j = sum_{i on j} a_i kappa_i q0_i / sum_{i on j} a_i kappa_i.
 * With the default geometry (equal kappa per joint) this is the learner findings' form
 *     q*_0 = q0_2 + (q0_1 - q0_2)(C1 + C3)/sum(C),  q*_1 = q0_4 + (q0_3 - q0_4)(C1 + C4)/sum(C)
 * (1-based names). sum(C) sets the stiffness only; the direction C/sum(C) sets the equilibrium.
 *
 * Units: angles rad, kappa N m/rad, damping N m s/rad, torque N m, activations 1 (all Q15.16). */
#ifndef DR_FIELD_H
#define DR_FIELD_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"

/* Error codes of this module. */
#define DR_EFIELD_ZERO (-60)  /* sum of the activations on a joint is zero: no equilibrium */
#define DR_EFIELD_TABLE (-61) /* the connection matrix is not one actuator pair per joint with
                                 the four primitives the four (joint 0 x joint 1) pairings */

/* Default geometry (one place, documented; the simulator's default plant matches it):
 * links 300 mm + 300 mm, shoulder at the origin, x forward, y to the side; rest near (200, 0) mm
 * is q = (-1.231, 2.462) rad, targets span (350, 100)..(200, 330) mm, i.e. shoulder
 * [-0.64, 0.15] rad and elbow [1.74, 1.84] rad. The actuators' resting positions sit at the
 * two ends of ranges that cover all of that with margin:
 *     actuator 1: shoulder, q0 =  0.60 rad     actuator 2: shoulder, q0 = -1.50 rad
 *     actuator 3: elbow,    q0 =  1.00 rad     actuator 4: elbow,    q0 =  2.80 rad
 * kappa = 4 N m/rad each, so with sum(C) = 1 each joint is a 4 N m/rad spring (a few N m at the
 * start of a reach); damping 0.2 N m s/rad per joint. */
#define DR_FIELD_Q0_SHOULDER_HI DR_Q16_RATIO(60, 100)
#define DR_FIELD_Q0_SHOULDER_LO DR_Q16_RATIO(-150, 100)
#define DR_FIELD_Q0_ELBOW_LO DR_Q16_RATIO(100, 100)
#define DR_FIELD_Q0_ELBOW_HI DR_Q16_RATIO(280, 100)
#define DR_FIELD_KAPPA_DEFAULT DR_Q16_INT(4)
#define DR_FIELD_DAMPING_DEFAULT DR_Q16_RATIO(2, 10)

/* Field configuration (const after start-up). */
typedef struct {
    uint8_t act_joint[DR_N_ACTS];         /* joint (0 shoulder, 1 elbow) actuator i acts on */
    dr_nmprad_q16_t kappa[DR_N_ACTS];     /* stiffness kappa_i (N m/rad), > 0 */
    dr_rad_q16_t q0[DR_N_ACTS];           /* resting position q0_i (rad) */
    uint8_t conn[DR_N_PRIMS][DR_N_ACTS];  /* I_ji of Eq. 5: 1 if primitive j activates act. i */
    dr_nmsprad_q16_t damping[DR_N_JOINTS];/* viscous term b_j (N m s/rad), >= 0; 0 = none */
} dr_field_cfg_t;

/* Fill *cfg with the defaults above and the paper's table of I (section 2.1.1). */
void dr_field_cfg_default(dr_field_cfg_t *cfg);

/* 0 if cfg is usable (joints in range, kappa > 0, every joint has an actuator, I is 0/1 and
 * every actuator is driven by some primitive), else a negative DR_ECFG_* code (core_types.h). */
int dr_field_cfg_check(const dr_field_cfg_t *cfg);

/* a_i = sum_j I_ji C_j (Eqs. 4-5): actuator activations (1, Q15.16) from primitive ones. */
void dr_field_act(dr_act_q16_t a[DR_N_ACTS], const dr_field_cfg_t *cfg,
                  const dr_act_q16_t c[DR_N_PRIMS]);

/* T_j(q, C) = -sum_{i on j} a_i kappa_i (q_j - q0_i) - b_j qd_j (Eqs. 1, 6): joint torques (N m),
 * saturated to the Q15.16 range. qd (rad/s) may be NULL: no damping term. */
void dr_field_torque(dr_nm_q16_t tau[DR_N_JOINTS], const dr_field_cfg_t *cfg,
                     const dr_act_q16_t c[DR_N_PRIMS], const dr_rad_q16_t q[DR_N_JOINTS],
                     const dr_radps_q16_t qd[DR_N_JOINTS]);

/* q*_j = sum_{i on j} a_i kappa_i q0_i / sum_{i on j} a_i kappa_i (Eq. 12, closed form): the
 * equilibrium point (rad) of C. Returns 0, or DR_EFIELD_ZERO (q left unchanged for that joint)
 * when a joint gets no activation. */
int dr_field_equilibrium(dr_rad_q16_t q[DR_N_JOINTS], const dr_field_cfg_t *cfg,
                         const dr_act_q16_t c[DR_N_PRIMS]);

/* The inverse of Eq. 12: the direction d = C/sum(C) (sum(d) = 1, d >= 0) whose equilibrium is
 * q (rad), each joint clamped to its actuators' span. With w_j the share of actuator A_j's
 * torque on joint j, s_j = w_j kappa_B / (w_j kappa_B + (1 - w_j) kappa_A) and
 * d_p = (s_0 or 1 - s_0)(s_1 or 1 - s_1) by which actuators primitive p drives (the product
 * form; unique up to the null direction of I). Returns 0, or DR_EFIELD_TABLE if I is not of the
 * paper's kind (then d is zero). Used for the rest activation, the reflexes and the oracle. */
int dr_field_direction(dr_act_q16_t d[DR_N_PRIMS], const dr_field_cfg_t *cfg,
                       const dr_rad_q16_t q[DR_N_JOINTS]);

#endif
