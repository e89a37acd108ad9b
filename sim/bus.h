/* bus.h: a minimal in-process CAN bus of the simulator (prefix sim_bus_): up to
 * SIM_BUS_NODES nodes, each a hal_can_t port; a frame sent by one node is queued at every
 * other node (no echo), in order, FIFO per node. It has no fault hooks and no timing: it
 * serves the simulator's own tests, its benchmark and single-process runs when no other
 * hal_can_t is given (hal/inproc/can_bus.h is the HAL's full in-process bus; the drivers work
 * on either). Storage is the caller's sim_bus_t: no heap. */
#ifndef SIM_BUS_H
#define SIM_BUS_H

#include <stdint.h>

#include "hal/can.h"

#define SIM_BUS_NODES 4
#define SIM_BUS_QUEUE 256 /* frames queued per node; more are counted in rx_overrun */

typedef struct sim_bus sim_bus_t;

typedef struct {
    sim_bus_t *bus;
    int index;
    hal_can_frame_t q[SIM_BUS_QUEUE];
    unsigned head, count;
    hal_can_filter_t filters[8];
    unsigned n_filters;
    hal_can_stats_t stats;
} sim_bus_node_t;

struct sim_bus {
    sim_bus_node_t node[SIM_BUS_NODES];
    hal_can_t port[SIM_BUS_NODES];
    int n_nodes;
};

/* Make a bus with n nodes (1..SIM_BUS_NODES); sim_bus_port(bus, i) is node i's port. */
void sim_bus_init(sim_bus_t *bus, int n);

/* Node i's hal_can_t (NULL if i is out of range). */
hal_can_t *sim_bus_port(sim_bus_t *bus, int i);

#endif
