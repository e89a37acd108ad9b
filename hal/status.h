/* status.h: return codes shared by every HAL service (negative errno-like values). */
#ifndef HAL_STATUS_H
#define HAL_STATUS_H

#define HAL_OK 0
#define HAL_EIO (-5)      /* the device failed (write error, bus error, torn write) */
#define HAL_EAGAIN (-11)  /* would block: queue full or nothing yet; try again later */
#define HAL_ENODEV (-19)  /* no such interface or device */
#define HAL_EINVAL (-22)  /* bad argument (slot, offset, length, filter count) */
#define HAL_ENOSYS (-38)  /* not implemented by this port */
#define HAL_ENETDOWN (-100) /* the interface exists but is down, or the bus is off */

#endif
