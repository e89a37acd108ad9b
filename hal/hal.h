/* hal.h: the whole HAL contract, bundled. The firmware application (firmware/app/) is given one
 * hal_t by the executable that picked the ports; it never includes a port header itself.
 *
 * | service  | header            | what it is                                      |
 * |----------|-------------------|-------------------------------------------------|
 * | can      | hal/can.h         | CAN bus to the motor drivers                    |
 * | clock    | hal/clock.h       | monotonic microseconds                          |
 * | storage  | hal/storage.h     | two slots for the motor-motor map               |
 * | fix      | hal/fixation.h    | fixations from the head (LCM or CAN)            |
 * | tlm      | hal/telemetry.h   | gaze requests, status, trials, map cells out    |
 * | log      | hal/log.h         | short log lines                                 |
 *
 * hal/template/ is the documented porting template; hal/inproc, hal/linux and hal/cortexm are
 * the ports. */
#ifndef HAL_HAL_H
#define HAL_HAL_H

#include "hal/can.h"
#include "hal/clock.h"
#include "hal/fixation.h"
#include "hal/log.h"
#include "hal/status.h"
#include "hal/storage.h"
#include "hal/telemetry.h"

typedef struct hal {
    hal_can_t *can;
    hal_clock_t *clock;
    hal_storage_t *storage; /* may be NULL: no persistence */
    hal_fix_t *fix;
    hal_tlm_t *tlm;
    hal_log_t *log;         /* may be NULL */
} hal_t;

#endif
