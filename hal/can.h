/* can.h: the CAN bus contract. A port provides one hal_can_ops table; the core calls only the
 * inline wrappers below. Every call is non-blocking.
 *
 * Ports: hal/linux/can_socketcan.c (raw SocketCAN, any interface), hal/inproc/can_bus.c (in-memory
 * bus with several nodes and fault hooks), hal/cortexm/bxcan.c (STM32 bxCAN). */
#ifndef HAL_CAN_H
#define HAL_CAN_H

#include <stdint.h>

#include "common/fixed.h"
#include "hal/status.h"

#define HAL_CAN_EFF 0x01u /* 29-bit identifier */
#define HAL_CAN_RTR 0x02u /* remote request (ODrive "get" commands may use it) */
#define HAL_CAN_ERR 0x04u /* error frame made by the port; data[] holds the port's error class */

/* One classic CAN frame. id is 11-bit unless flags has HAL_CAN_EFF; dlc is 0..8. */
typedef struct {
    uint32_t id;
    uint8_t dlc;
    uint8_t flags;
    uint8_t data[8];
} hal_can_frame_t;

/* Acceptance filter: a frame passes when (frame.id & mask) == (id & mask). */
typedef struct {
    uint32_t id;
    uint32_t mask;
} hal_can_filter_t;

/* Controller state, in ISO 11898 order (error counters < 96, < 128, < 256, bus-off). */
typedef enum {
    HAL_CAN_ACTIVE = 0,
    HAL_CAN_WARNING = 1,
    HAL_CAN_PASSIVE = 2,
    HAL_CAN_BUS_OFF = 3,
    HAL_CAN_DOWN = 4 /* interface down or not open */
} hal_can_state_t;

/* Counters a port keeps since it was opened. */
typedef struct {
    uint32_t tx;          /* frames handed to the bus */
    uint32_t rx;          /* frames received (after filters) */
    uint32_t tx_dropped;  /* send() refused: queue full or bus off */
    uint32_t rx_overrun;  /* frames lost because the receive queue was full */
    uint32_t err_frames;  /* error frames seen */
    uint32_t restarts;    /* bus-off recoveries */
} hal_can_stats_t;

/* What a CAN port implements. ctx is the port's own object. */
typedef struct hal_can_ops {
    /* Queue f for transmission. HAL_OK, HAL_EAGAIN (queue full), HAL_ENETDOWN, HAL_EINVAL. */
    int (*send)(void *ctx, const hal_can_frame_t *f);
    /* Take one received frame: 1 when *f was filled, 0 when none is waiting, < 0 on error. */
    int (*recv)(void *ctx, hal_can_frame_t *f);
    /* Replace the acceptance filters (n == 0: accept all). HAL_EINVAL if n is too large. */
    int (*set_filters)(void *ctx, const hal_can_filter_t *filters, unsigned n);
    /* Current state; fills *stats when stats is not NULL. */
    hal_can_state_t (*state)(void *ctx, hal_can_stats_t *stats);
    /* Housekeeping at now_us (bus-off restart with backoff, error-frame intake). May be NULL. */
    void (*poll)(void *ctx, dr_us_t now_us);
} hal_can_ops_t;

typedef struct hal_can {
    const hal_can_ops_t *ops;
    void *ctx;
} hal_can_t;

/* Queue one frame for transmission (see hal_can_ops_t.send). */
static inline int hal_can_send(hal_can_t *c, const hal_can_frame_t *f)
{
    return c->ops->send(c->ctx, f);
}
/* Receive one frame if any: 1 got, 0 none, < 0 error. */
static inline int hal_can_recv(hal_can_t *c, hal_can_frame_t *f)
{
    return c->ops->recv(c->ctx, f);
}
/* Set acceptance filters; n == 0 accepts every frame. */
static inline int hal_can_set_filters(hal_can_t *c, const hal_can_filter_t *f, unsigned n)
{
    return c->ops->set_filters(c->ctx, f, n);
}
/* Bus state and optional counters. */
static inline hal_can_state_t hal_can_state(hal_can_t *c, hal_can_stats_t *stats)
{
    return c->ops->state(c->ctx, stats);
}
/* Port housekeeping at now_us; a no-op for ports that need none. */
static inline void hal_can_poll(hal_can_t *c, dr_us_t now_us)
{
    if (c->ops->poll)
        c->ops->poll(c->ctx, now_us);
}

#endif
