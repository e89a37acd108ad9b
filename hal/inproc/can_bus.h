/* can_bus.h: hal/inproc's in-memory CAN bus: one bus object, N nodes, each node a hal_can_t.
 *
 * A frame a node sends is delivered to every OTHER node whose acceptance filters pass it (no
 * loopback), into that node's receive queue (HAL_BUS_RXQ frames; overflow counted in
 * rx_overrun). Fault hooks on the bus act on chosen frames at send time:
 *
 *   hal_bus_hook_t h = {.kind = HAL_BUS_DROP, .id = 0x009, .mask = 0x01F,
 *                       .prob_q16 = DR_Q16_ONE / 10};     // drop 10 % of encoder estimates
 *   hal_bus_add_hook(&bus, &h);
 *
 * kinds: DROP (not delivered), DELAY (delivered by hal_bus_advance after delay_us of bus time,
 * or after delay_ticks calls of hal_bus_tick), DUP (delivered twice), CORRUPT (one payload bit
 * flipped: `bit`, or a random one when bit == HAL_BUS_BIT_RANDOM), MUTATE (the hook's function
 * may rewrite the frame, id included, or keep it to itself: a driver that lies; with
 * hal_bus_inject it can hand kept frames on later, e.g. in a burst). Matching: (id & mask) ==
 * (h.id & mask), sender == from_node (or any when from_node < 0), a seeded PRNG draw below
 * prob_q16 (65536 = always), at most max_hits times (0 = no limit). Counters per kind and per
 * hook. A node can be put in error-passive or bus-off (send refused with HAL_ENETDOWN) with an
 * automatic recovery time, like `ip link set canX type can restart-ms`.
 *
 * Single-threaded: the lockstep loop, the firmware and the simulator's drivers call it from one
 * thread. The bus object is large (caller-owned, static is best). */
#ifndef HAL_INPROC_CAN_BUS_H
#define HAL_INPROC_CAN_BUS_H

#include <stdint.h>

#include "hal/can.h"

#define HAL_BUS_MAX_NODES 8u
#define HAL_BUS_RXQ 512u
#define HAL_BUS_MAX_FILTERS 16u
#define HAL_BUS_MAX_HOOKS 16u
#define HAL_BUS_DELAYQ 1024u
#define HAL_BUS_BIT_RANDOM 0xFFu

typedef enum {
    HAL_BUS_DROP = 0,
    HAL_BUS_DELAY = 1,
    HAL_BUS_DUP = 2,
    HAL_BUS_CORRUPT = 3,
    HAL_BUS_MUTATE = 4
} hal_bus_fault_t;
#define HAL_BUS_N_FAULTS 5u

struct hal_bus;
/* MUTATE: called with the frame as sent by node `from` at bus time now_us; may change *f (a
 * valid frame: DLC <= 8, a standard id <= 0x7FF unless EFF). Returns 1 to deliver *f, 0 to
 * deliver nothing (the function keeps or discards it). */
typedef int (*hal_bus_mutate_fn)(void *user, struct hal_bus *bus, hal_can_frame_t *f,
                                 unsigned from, dr_us_t now_us);

typedef struct {
    uint8_t kind;          /* hal_bus_fault_t */
    uint32_t id, mask;     /* frames with (id & mask) == (this.id & mask) */
    int8_t from_node;      /* sender index, or -1 for any */
    uint32_t prob_q16;     /* probability, Q16 (65536 = every matching frame) */
    uint32_t delay_us;     /* DELAY: bus time to wait (used when non-zero) */
    uint32_t delay_ticks;  /* DELAY: hal_bus_tick calls to wait (when delay_us == 0) */
    uint8_t bit;           /* CORRUPT: payload bit 0..63 (within the DLC), or HAL_BUS_BIT_RANDOM */
    uint32_t max_hits;     /* stop after this many injections (0: never) */
    hal_bus_mutate_fn mutate; /* MUTATE: the function (required) and its user pointer */
    void *user;
} hal_bus_hook_t;

typedef struct hal_bus_node {
    struct hal_bus *bus;
    uint8_t index;
    hal_can_frame_t rxq[HAL_BUS_RXQ];
    unsigned rx_head, rx_count;
    hal_can_filter_t filters[HAL_BUS_MAX_FILTERS];
    unsigned n_filters;
    hal_can_stats_t stats;
    hal_can_state_t state;
    dr_us_t recover_at_us;   /* bus-off: back to ACTIVE at this bus time (if auto) */
    uint8_t auto_recover;
    hal_can_t can;           /* ops + ctx = this node */
} hal_bus_node_t;

typedef struct {
    hal_can_frame_t f;
    uint8_t from;
    dr_us_t due_us;
    uint32_t due_tick;
    uint8_t by_tick;
} hal_bus_delayed_t;

typedef struct hal_bus {
    hal_bus_node_t nodes[HAL_BUS_MAX_NODES];
    unsigned n_nodes;
    hal_bus_hook_t hooks[HAL_BUS_MAX_HOOKS];
    uint32_t hook_hits[HAL_BUS_MAX_HOOKS];
    unsigned n_hooks;
    hal_bus_delayed_t delayed[HAL_BUS_DELAYQ];
    unsigned n_delayed;
    uint32_t injected[HAL_BUS_N_FAULTS]; /* faults injected, per hal_bus_fault_t */
    uint32_t delay_overflow;             /* DELAY wanted but the delay queue was full: sent now */
    uint32_t frames;                     /* frames sent on the bus (before faults) */
    dr_us_t now_us;
    uint32_t tick;
    uint64_t rng;
} hal_bus_t;

/* Make a bus of n_nodes (<= HAL_BUS_MAX_NODES) nodes, no hooks, time 0, PRNG seeded by seed.
 * Returns HAL_OK or HAL_EINVAL. */
int hal_bus_init(hal_bus_t *bus, unsigned n_nodes, uint64_t seed);

/* The hal_can_t of node i (NULL if i is out of range). */
hal_can_t *hal_bus_node(hal_bus_t *bus, unsigned i);

/* Add a fault hook; returns its index (>= 0) or HAL_EINVAL (bad kind, table full). */
int hal_bus_add_hook(hal_bus_t *bus, const hal_bus_hook_t *hook);

/* Remove every hook (counters kept). */
void hal_bus_clear_hooks(hal_bus_t *bus);

/* Set the bus time and deliver the delayed frames due by then (also done by each node's poll
 * op, hal_can_poll). Bus-off nodes with auto recovery come back when their time is reached. */
void hal_bus_advance(hal_bus_t *bus, dr_us_t now_us);

/* One lockstep tick: deliver the frames delayed by ticks that are due. */
void hal_bus_tick(hal_bus_t *bus);

/* Put node i in state st (ACTIVE, WARNING, PASSIVE, BUS_OFF, DOWN). For BUS_OFF, recover_us > 0
 * brings it back to ACTIVE after that much bus time (counted in stats.restarts); 0 keeps it
 * off until set again. Returns HAL_OK or HAL_EINVAL. */
int hal_bus_set_state(hal_bus_t *bus, unsigned i, hal_can_state_t st, uint32_t recover_us);

/* Deliver f to every node but `from` now, as if node `from` sent it, with no hook applied (a
 * MUTATE function handing kept frames on). Counted in frames. HAL_OK or HAL_EINVAL. */
int hal_bus_inject(hal_bus_t *bus, unsigned from, const hal_can_frame_t *f);

/* Frames waiting in node i's receive queue. */
unsigned hal_bus_pending(const hal_bus_t *bus, unsigned i);

#endif
