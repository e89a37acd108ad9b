/* dims.h: the fixed dimensions of devreach's arm model (also defined, identically, in core.h).
 * 2 joints (shoulder q[0], elbow q[1]), 4 linear elastic actuators, 4 motor primitives
 * (paper section 2.1.1, Eqs. 1-6). */
#ifndef DR_DIMS_H
#define DR_DIMS_H

#define DR_N_JOINTS 2
#define DR_N_ACTS 4
#define DR_N_PRIMS 4

#endif
