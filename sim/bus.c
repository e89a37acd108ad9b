/* bus.c: the simulator's in-process CAN bus (broadcast to every other node, FIFO queues). */
#include "sim/bus.h"

#include <string.h>

static int accepts(const sim_bus_node_t *n, const hal_can_frame_t *f)
{
    if (n->n_filters == 0)
        return 1;
    for (unsigned i = 0; i < n->n_filters; i++)
        if ((f->id & n->filters[i].mask) == (n->filters[i].id & n->filters[i].mask))
            return 1;
    return 0;
}

static int bus_send(void *ctx, const hal_can_frame_t *f)
{
    sim_bus_node_t *self = ctx;
    if (f->dlc > 8)
        return HAL_EINVAL;
    sim_bus_t *b = self->bus;
    for (int i = 0; i < b->n_nodes; i++) {
        sim_bus_node_t *n = &b->node[i];
        if (n == self || !accepts(n, f))
            continue;
        if (n->count == SIM_BUS_QUEUE) {
            n->stats.rx_overrun++;
            continue;
        }
        n->q[(n->head + n->count) % SIM_BUS_QUEUE] = *f;
        n->count++;
    }
    self->stats.tx++;
    return HAL_OK;
}

static int bus_recv(void *ctx, hal_can_frame_t *f)
{
    sim_bus_node_t *n = ctx;
    if (n->count == 0)
        return 0;
    *f = n->q[n->head];
    n->head = (n->head + 1) % SIM_BUS_QUEUE;
    n->count--;
    n->stats.rx++;
    return 1;
}

static int bus_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned n)
{
    sim_bus_node_t *node = ctx;
    if (n > sizeof node->filters / sizeof node->filters[0])
        return HAL_EINVAL;
    if (n)
        memcpy(node->filters, filters, n * sizeof *filters);
    node->n_filters = n;
    return HAL_OK;
}

static hal_can_state_t bus_state(void *ctx, hal_can_stats_t *stats)
{
    sim_bus_node_t *n = ctx;
    if (stats)
        *stats = n->stats;
    return HAL_CAN_ACTIVE;
}

static const hal_can_ops_t BUS_OPS = {bus_send, bus_recv, bus_set_filters, bus_state, NULL};

void sim_bus_init(sim_bus_t *bus, int n)
{
    memset(bus, 0, sizeof *bus);
    if (n < 1)
        n = 1;
    if (n > SIM_BUS_NODES)
        n = SIM_BUS_NODES;
    bus->n_nodes = n;
    for (int i = 0; i < n; i++) {
        bus->node[i].bus = bus;
        bus->node[i].index = i;
        bus->port[i].ops = &BUS_OPS;
        bus->port[i].ctx = &bus->node[i];
    }
}

hal_can_t *sim_bus_port(sim_bus_t *bus, int i)
{
    if (i < 0 || i >= bus->n_nodes)
        return NULL;
    return &bus->port[i];
}
