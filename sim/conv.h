/* conv.h: the simulator's numeric conversions towards the HAL (prefix sim_q16_): doubles in a
 * unit (rad, N m, rad/s, the [0, 1] confidence) to and from Q15.16 fixed point
 * (common/fixed.h). The one double <-> Q16 conversion of the host side of devreach: the
 * experiment, the fault tests and the benchmarks use it too (hal/linux/lcm_port.c keeps its
 * own, hal_lcm_q16, for the LCM port). */
#ifndef SIM_CONV_H
#define SIM_CONV_H

#include <stdint.h>

/* x (in its unit) as Q15.16: round(x * 65536), halves towards +inf (floor(x * 65536 + 0.5)),
 * saturated to int32 (NaN: 0). */
int32_t sim_q16(double x);

/* Q15.16 as a double in its unit: q / 65536. */
double sim_q16_to_d(int32_t q);

#endif
