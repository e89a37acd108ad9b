/* can_bus.c: the in-memory CAN bus with fault hooks (see can_bus.h). */
#include "hal/inproc/can_bus.h"

#include <string.h>

/* xorshift64*: the bus' own PRNG, so fault patterns repeat for a seed. */
static uint64_t bus_rand(hal_bus_t *bus)
{
    uint64_t x = bus->rng;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    bus->rng = x;
    return x * 0x2545F4914F6CDD1Dull;
}

/* The bytes kept of a payload of DLC d (d = 0..8), in memory order. */
static const uint8_t g_keep[9][8] = {
    {0}, {0xFF}, {0xFF, 0xFF}, {0xFF, 0xFF, 0xFF}, {0xFF, 0xFF, 0xFF, 0xFF},
    {0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF},
    {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}};

/* *dst = *src field by field, the payload in two 4-byte halves (zeroed past the DLC when norm:
 * the frame as it is on the wire, flags EFF and RTR only): a frame its sender has just written
 * byte by byte is read in pieces no wider than those writes, where one 16-byte copy would wait
 * for them to reach the cache (a store-forwarding stall: most of this bus' time in the
 * experiment). */
static void frame_copy(hal_can_frame_t *dst, const hal_can_frame_t *src, int norm)
{
    uint32_t lo, hi;
    memcpy(&lo, src->data, 4);
    memcpy(&hi, src->data + 4, 4);
    uint8_t dlc = src->dlc, flags = src->flags;
    if (norm) {
        uint32_t klo, khi;
        memcpy(&klo, g_keep[dlc < 8u ? dlc : 8u], 4);
        memcpy(&khi, g_keep[dlc < 8u ? dlc : 8u] + 4, 4);
        lo &= klo;
        hi &= khi;
        flags &= (uint8_t)(HAL_CAN_EFF | HAL_CAN_RTR);
    }
    memset(dst, 0, sizeof *dst); /* the padding too */
    dst->id = src->id;
    dst->dlc = dlc;
    dst->flags = flags;
    memcpy(dst->data, &lo, 4);
    memcpy(dst->data + 4, &hi, 4);
}

static int filters_pass(const hal_bus_node_t *n, const hal_can_frame_t *f)
{
    if (n->n_filters == 0u)
        return 1;
    for (unsigned i = 0; i < n->n_filters; i++)
        if ((f->id & n->filters[i].mask) == (n->filters[i].id & n->filters[i].mask))
            return 1;
    return 0;
}

static void rx_push(hal_bus_node_t *n, const hal_can_frame_t *f)
{
    if (n->state == HAL_CAN_BUS_OFF || n->state == HAL_CAN_DOWN || !filters_pass(n, f))
        return;
    if (n->rx_count >= HAL_BUS_RXQ) {
        n->stats.rx_overrun++;
        return;
    }
    frame_copy(&n->rxq[(n->rx_head + n->rx_count) % HAL_BUS_RXQ], f, 0);
    n->rx_count++;
    n->stats.rx++;
}

static void deliver(hal_bus_t *bus, uint8_t from, const hal_can_frame_t *f)
{
    for (unsigned i = 0; i < bus->n_nodes; i++)
        if (i != from)
            rx_push(&bus->nodes[i], f);
}

static int node_send(void *ctx, const hal_can_frame_t *f)
{
    hal_bus_node_t *n = ctx;
    hal_bus_t *bus = n->bus;
    if (f->dlc > 8u || (!(f->flags & HAL_CAN_EFF) && f->id > 0x7FFu) || f->id > 0x1FFFFFFFu)
        return HAL_EINVAL;
    if (n->state == HAL_CAN_BUS_OFF || n->state == HAL_CAN_DOWN) {
        n->stats.tx_dropped++;
        return HAL_ENETDOWN;
    }
    n->stats.tx++;
    bus->frames++;
    hal_can_frame_t fr;
    frame_copy(&fr, f, 1);
    int drop = 0, dup = 0, delay = 0, kept = 0;
    uint32_t delay_us = 0, delay_ticks = 0;
    for (unsigned h = 0; h < bus->n_hooks; h++) {
        const hal_bus_hook_t *k = &bus->hooks[h];
        if ((fr.id & k->mask) != (k->id & k->mask))
            continue;
        if (k->from_node >= 0 && (unsigned)k->from_node != n->index)
            continue;
        if (k->max_hits && bus->hook_hits[h] >= k->max_hits)
            continue;
        if ((uint32_t)(bus_rand(bus) >> 48) >= k->prob_q16)
            continue;
        switch (k->kind) {
        case HAL_BUS_DROP:
            drop = 1;
            break;
        case HAL_BUS_DUP:
            dup = 1;
            break;
        case HAL_BUS_DELAY:
            delay = 1;
            if (k->delay_us > delay_us)
                delay_us = k->delay_us;
            if (k->delay_ticks > delay_ticks)
                delay_ticks = k->delay_ticks;
            break;
        case HAL_BUS_MUTATE:
            if (!k->mutate)
                continue;
            if (!k->mutate(k->user, bus, &fr, n->index, bus->now_us)) {
                kept = 1;
            } else if (fr.dlc > 8u || (!(fr.flags & HAL_CAN_EFF) && fr.id > 0x7FFu) ||
                       fr.id > 0x1FFFFFFFu) {
                kept = 1; /* the function made an invalid frame: nothing on the wire */
            }
            break;
        case HAL_BUS_CORRUPT: {
            unsigned nbits = 8u * fr.dlc;
            if (nbits == 0u)
                continue; /* nothing to corrupt: not counted */
            unsigned bit = k->bit == HAL_BUS_BIT_RANDOM ? (unsigned)(bus_rand(bus) % nbits)
                                                        : (unsigned)k->bit % nbits;
            fr.data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
            break;
        }
        default:
            continue;
        }
        bus->hook_hits[h]++;
        bus->injected[k->kind]++;
    }
    if (drop || kept)
        return HAL_OK; /* lost on the wire (or kept by a MUTATE hook): the sender cannot tell */
    int copies = dup ? 2 : 1;
    for (int c = 0; c < copies; c++) {
        if (delay && bus->n_delayed < HAL_BUS_DELAYQ) {
            hal_bus_delayed_t *d = &bus->delayed[bus->n_delayed++];
            d->f = fr;
            d->from = n->index;
            d->by_tick = delay_us == 0u;
            d->due_us = bus->now_us + delay_us;
            d->due_tick = bus->tick + delay_ticks;
        } else {
            if (delay)
                bus->delay_overflow++;
            deliver(bus, n->index, &fr);
        }
    }
    return HAL_OK;
}

static int node_recv(void *ctx, hal_can_frame_t *f)
{
    hal_bus_node_t *n = ctx;
    if (n->rx_count == 0u)
        return 0;
    frame_copy(f, &n->rxq[n->rx_head], 0);
    n->rx_head = (n->rx_head + 1u) % HAL_BUS_RXQ;
    n->rx_count--;
    return 1;
}

static int node_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned count)
{
    hal_bus_node_t *n = ctx;
    if (count > HAL_BUS_MAX_FILTERS || (count && !filters))
        return HAL_EINVAL;
    for (unsigned i = 0; i < count; i++)
        n->filters[i] = filters[i];
    n->n_filters = count;
    return HAL_OK;
}

static hal_can_state_t node_state(void *ctx, hal_can_stats_t *stats)
{
    hal_bus_node_t *n = ctx;
    if (stats)
        *stats = n->stats;
    return n->state;
}

static void node_poll(void *ctx, dr_us_t now_us)
{
    hal_bus_node_t *n = ctx;
    hal_bus_advance(n->bus, now_us);
}

static const hal_can_ops_t g_node_ops = {
    .send = node_send,
    .recv = node_recv,
    .set_filters = node_set_filters,
    .state = node_state,
    .poll = node_poll,
};

int hal_bus_init(hal_bus_t *bus, unsigned n_nodes, uint64_t seed)
{
    if (n_nodes == 0u || n_nodes > HAL_BUS_MAX_NODES)
        return HAL_EINVAL;
    memset(bus, 0, sizeof *bus);
    bus->n_nodes = n_nodes;
    bus->rng = seed ? seed : 0x853C49E6748FEA9Bull;
    for (unsigned i = 0; i < n_nodes; i++) {
        hal_bus_node_t *n = &bus->nodes[i];
        n->bus = bus;
        n->index = (uint8_t)i;
        n->state = HAL_CAN_ACTIVE;
        n->can.ops = &g_node_ops;
        n->can.ctx = n;
    }
    return HAL_OK;
}

hal_can_t *hal_bus_node(hal_bus_t *bus, unsigned i)
{
    return i < bus->n_nodes ? &bus->nodes[i].can : 0;
}

int hal_bus_inject(hal_bus_t *bus, unsigned from, const hal_can_frame_t *f)
{
    if (from >= bus->n_nodes || f->dlc > 8u || (!(f->flags & HAL_CAN_EFF) && f->id > 0x7FFu) ||
        f->id > 0x1FFFFFFFu)
        return HAL_EINVAL;
    hal_can_frame_t fr;
    frame_copy(&fr, f, 1);
    bus->frames++;
    deliver(bus, (uint8_t)from, &fr);
    return HAL_OK;
}

int hal_bus_add_hook(hal_bus_t *bus, const hal_bus_hook_t *hook)
{
    if (bus->n_hooks >= HAL_BUS_MAX_HOOKS || hook->kind >= HAL_BUS_N_FAULTS ||
        (hook->kind == HAL_BUS_MUTATE && !hook->mutate))
        return HAL_EINVAL;
    bus->hooks[bus->n_hooks] = *hook;
    bus->hook_hits[bus->n_hooks] = 0;
    return (int)bus->n_hooks++;
}

void hal_bus_clear_hooks(hal_bus_t *bus)
{
    bus->n_hooks = 0;
}

/* Deliver delayed entries that are due, in the order they were sent. */
static void flush_due(hal_bus_t *bus)
{
    unsigned w = 0;
    for (unsigned r = 0; r < bus->n_delayed; r++) {
        hal_bus_delayed_t *d = &bus->delayed[r];
        int due = d->by_tick ? (int32_t)(bus->tick - d->due_tick) >= 0
                             : (int32_t)(bus->now_us - d->due_us) >= 0;
        if (due)
            deliver(bus, d->from, &d->f);
        else
            bus->delayed[w++] = *d;
    }
    bus->n_delayed = w;
}

void hal_bus_advance(hal_bus_t *bus, dr_us_t now_us)
{
    bus->now_us = now_us;
    for (unsigned i = 0; i < bus->n_nodes; i++) {
        hal_bus_node_t *n = &bus->nodes[i];
        if (n->state == HAL_CAN_BUS_OFF && n->auto_recover &&
            (int32_t)(now_us - n->recover_at_us) >= 0) {
            n->state = HAL_CAN_ACTIVE;
            n->auto_recover = 0;
            n->stats.restarts++;
        }
    }
    flush_due(bus);
}

void hal_bus_tick(hal_bus_t *bus)
{
    bus->tick++;
    flush_due(bus);
}

int hal_bus_set_state(hal_bus_t *bus, unsigned i, hal_can_state_t st, uint32_t recover_us)
{
    if (i >= bus->n_nodes || (unsigned)st > (unsigned)HAL_CAN_DOWN)
        return HAL_EINVAL;
    hal_bus_node_t *n = &bus->nodes[i];
    if (st == HAL_CAN_BUS_OFF || st == HAL_CAN_PASSIVE || st == HAL_CAN_WARNING)
        n->stats.err_frames++;
    n->state = st;
    n->auto_recover = st == HAL_CAN_BUS_OFF && recover_us > 0u;
    n->recover_at_us = bus->now_us + recover_us;
    return HAL_OK;
}

unsigned hal_bus_pending(const hal_bus_t *bus, unsigned i)
{
    return i < bus->n_nodes ? bus->nodes[i].rx_count : 0u;
}
