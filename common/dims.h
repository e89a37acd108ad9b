/* dims.h: the one place that says how big devreach's arm model is. Every array of joints,
 * actuators, primitives, head axes or plane coordinates is sized from these, and every copy
 * elsewhere (the HAL contract, the LCM types, the persisted map cell, the simulator) is tied
 * to them by a static assert, so a third joint is a change the compiler leads you through.
 *
 * Paper section 2.1.1, Eqs. 1-6: 2 joints (shoulder q[0], elbow q[1]), 4 linear elastic
 * actuators, 4 motor primitives; section 3.2: a head with 2 axes (pan, tilt). */
#ifndef DR_DIMS_H
#define DR_DIMS_H

#define DR_N_JOINTS 2     /* arm joints: 0 shoulder, 1 elbow */
#define DR_N_ACTS 4       /* spring-like actuators (Eq. 1) */
#define DR_N_PRIMS 4      /* motor primitives, the length of C (Eqs. 4-6) */
#define DR_N_HEAD_AXES 2  /* head axes: 0 pan, 1 tilt (the map's input, Eq. 10) */
#define DR_N_PLANE 2      /* coordinates of a point in the arm's plane: 0 x, 1 y */

/* A static assertion usable in C11 and in headers (one per line). */
#define DR_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)

/* The bit mask with one bit per joint (all joints fresh). */
#define DR_JOINTS_ALL ((1u << DR_N_JOINTS) - 1u)

#endif
