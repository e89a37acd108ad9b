/* inproc.h: hal/inproc, the in-process port, in one include: an in-memory CAN bus with several
 * nodes and fault hooks (can_bus.h), simulated clock (clock_sim.h), RAM storage with a torn-write
 * hook (storage_mem.h), fixation queue (fixq.h), telemetry sink (tlmq.h), log ring (log_buf.h).
 * Library dr_hal_inproc. Used by the single-process experiment, the simulator's tests and the
 * firmware's tests; host only, single-threaded. */
#ifndef HAL_INPROC_H
#define HAL_INPROC_H

#include "hal/inproc/can_bus.h"
#include "hal/inproc/clock_sim.h"
#include "hal/inproc/fixq.h"
#include "hal/inproc/log_buf.h"
#include "hal/inproc/storage_mem.h"
#include "hal/inproc/tlmq.h"

#endif
