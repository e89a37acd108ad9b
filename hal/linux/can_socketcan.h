/* can_socketcan.h: hal/linux's CAN port: a raw SocketCAN socket on a named interface (vcan0,
 * can0, ...), non-blocking, implementing hal/can.h.
 *
 * - Filters: hal filters become CAN_RAW_FILTER entries (hal_socketcan_filters_to_kernel).
 * - Errors: CAN_RAW_ERR_FILTER asks the kernel for error frames (controller warnings and
 *   passive, bus-off, restarted, protocol, ACK, ...); the port consumes them (they never reach
 *   the caller), counts them and tracks the controller state (hal_socketcan_classify).
 * - Bus-off: sends are refused with HAL_ENETDOWN; poll() retries with exponential backoff
 *   (100 ms doubling to 5 s): it reopens the socket and goes back to ACTIVE, and a controller
 *   still off reports bus-off again. On real hardware also let the kernel restart the
 *   controller: `ip link set can0 type can bitrate 1000000 restart-ms 100`. A vcan never goes
 *   bus-off; its state is only tracked.
 * - An interface that goes down gives HAL_CAN_DOWN; poll() watches for it to come back.
 * - rx_overrun counts the controller's overflows (error frames) and the frames the kernel
 *   dropped because the socket's queue was full (SO_RXQ_OVFL).
 * Open errors are distinct: HAL_ENODEV (no such interface, or not a CAN interface),
 * HAL_ENOSYS (the kernel has no SocketCAN: CONFIG_CAN unset, socket(PF_CAN) fails),
 * HAL_ENETDOWN (the interface exists but is down), HAL_EINVAL (bad name), HAL_EIO (other). */
#ifndef HAL_LINUX_CAN_SOCKETCAN_H
#define HAL_LINUX_CAN_SOCKETCAN_H

#include <stdint.h>

#include "hal/can.h"

#define HAL_SOCKETCAN_MAX_FILTERS 32u
#define HAL_SOCKETCAN_BACKOFF_MIN_US 100000u
#define HAL_SOCKETCAN_BACKOFF_MAX_US 5000000u

typedef struct {
    int fd;
    char ifname[16];
    int ifindex;
    hal_can_state_t state;
    hal_can_stats_t stats;
    hal_can_filter_t filters[HAL_SOCKETCAN_MAX_FILTERS];
    unsigned n_filters;
    uint32_t backoff_us;      /* current restart backoff */
    dr_us_t next_try_us;      /* bus-off / down: next restart attempt */
    uint8_t retry_armed;      /* next_try_us is valid */
    uint32_t last_err_class;  /* can_id & CAN_ERR_MASK of the last error frame */
    uint32_t kernel_drops;    /* SO_RXQ_OVFL: frames the kernel dropped (socket queue full),
                                 added to stats.rx_overrun */
    hal_can_t can;            /* ops + ctx = this object */
} hal_socketcan_t;

/* Open ifname. Returns HAL_OK (s->can usable) or a code listed above; on error s->fd is -1 and
 * hal_socketcan_strerror(rc) names the problem. */
int hal_socketcan_open(hal_socketcan_t *s, const char *ifname);

/* Close the socket (the hal_can_t then reports HAL_CAN_DOWN and refuses sends). */
void hal_socketcan_close(hal_socketcan_t *s);

/* Take one error frame (can_id with CAN_ERR_FLAG, data[8]) as recv() does: count it, track
 * the state, arm the restart backoff on entering bus-off. Public so that the bus-off path can
 * be tested without a CAN controller. */
void hal_socketcan_on_error_frame(hal_socketcan_t *s, uint32_t can_id, const uint8_t data[8]);

/* The next restart backoff after cur: doubled, within [BACKOFF_MIN, BACKOFF_MAX]. */
uint32_t hal_socketcan_next_backoff(uint32_t cur_us);

/* A one-line explanation of an open error code. */
const char *hal_socketcan_strerror(int rc);

/* Controller state after one error frame (can_id with CAN_ERR_FLAG, data[8]) in state cur;
 * *overruns (may be NULL) is incremented for controller RX/TX overflows. Pure function. */
hal_can_state_t hal_socketcan_classify(uint32_t can_id, const uint8_t data[8],
                                       hal_can_state_t cur, uint32_t *overruns);

/* Translate n hal filters into kernel struct can_filter entries (out, as uint32 pairs
 * id, mask): the masks keep only identifier bits so standard and extended frames both match
 * as in hal/can.h; n == 0 gives one accept-all entry. Returns the number of entries written,
 * or HAL_EINVAL when n > HAL_SOCKETCAN_MAX_FILTERS. Pure function. */
int hal_socketcan_filters_to_kernel(uint32_t out[][2], const hal_can_filter_t *in, unsigned n);

#endif
