/* linux.h: hal/linux, the Linux port, in one include: SocketCAN (can_socketcan.h), LCM
 * fixations and telemetry (lcm_port.h), files for the map's two slots (storage_file.h),
 * CLOCK_MONOTONIC (clock_posix.h), stderr log (log_stderr.h). Library dr_hal_linux. */
#ifndef HAL_LINUX_H
#define HAL_LINUX_H

#include "hal/linux/can_socketcan.h"
#include "hal/linux/clock_posix.h"
#include "hal/linux/lcm_port.h"
#include "hal/linux/log_stderr.h"
#include "hal/linux/storage_file.h"

#endif
