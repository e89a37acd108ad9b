/* test_can_bus.c: hal/inproc/can_bus.c: delivery to every other node, filters, queue overflow,
 * and each fault hook (drop, delay by us and by ticks, duplicate, corrupt) with its counters,
 * probabilities, limits and bus-off with recovery. */
#include <string.h>

#include "hal/inproc/can_bus.h"
#include "tests/testlib.h"

static hal_bus_t g_bus;

static hal_can_frame_t frame(uint32_t id, uint8_t b0)
{
    hal_can_frame_t f = {.id = id, .dlc = 8};
    f.data[0] = b0;
    return f;
}

static unsigned drain(hal_can_t *c)
{
    hal_can_frame_t f;
    unsigned n = 0;
    while (hal_can_recv(c, &f) == 1)
        n++;
    return n;
}

/* MUTATE: odd payloads get id 0x321, b0 == 0x55 is kept (returned later by inject), b0 ==
 * 0x66 is made invalid (id beyond 11 bits: dropped). */
static hal_can_frame_t g_kept;
static int g_n_kept;
static int mutate(void *user, hal_bus_t *bus, hal_can_frame_t *f, unsigned from, dr_us_t now)
{
    (void)user;
    (void)bus;
    (void)from;
    (void)now;
    if (f->data[0] == 0x55u) {
        g_kept = *f;
        g_n_kept++;
        return 0;
    }
    if (f->data[0] == 0x66u)
        f->id = 0x800u;
    else if (f->data[0] & 1u)
        f->id = 0x321u;
    return 1;
}

/* The MUTATE hook and hal_bus_inject (a driver that lies, tests/faults/test_lying_bus.c). */
static void test_mutate(void)
{
    hal_bus_t *bus = &g_bus;
    CHECK_EQ(hal_bus_init(bus, 3, 7), HAL_OK);
    hal_can_t *a = hal_bus_node(bus, 0), *b = hal_bus_node(bus, 1), *c = hal_bus_node(bus, 2);
    hal_bus_hook_t h = {.kind = HAL_BUS_MUTATE, .id = 0x100, .mask = 0x700, .from_node = 0,
                        .prob_q16 = 65536u};
    CHECK_EQ(hal_bus_add_hook(bus, &h), HAL_EINVAL); /* no function */
    h.mutate = mutate;
    CHECK_EQ(hal_bus_add_hook(bus, &h), 0);
    hal_can_frame_t f = frame(0x101, 3), g;
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x321u); /* rewritten */
    CHECK_EQ(drain(c), 1u);
    f = frame(0x102, 0x55);
    CHECK_EQ(hal_can_send(a, &f), HAL_OK); /* kept: nothing on the wire */
    CHECK_EQ(drain(b) + drain(c), 0u);
    CHECK_EQ(g_n_kept, 1);
    f = frame(0x103, 0x66);
    CHECK_EQ(hal_can_send(a, &f), HAL_OK); /* made invalid: dropped */
    CHECK_EQ(drain(b) + drain(c), 0u);
    f = frame(0x104, 2);
    CHECK_EQ(hal_can_send(b, &f), HAL_OK); /* from node 1: the hook does not apply */
    CHECK_EQ(hal_can_recv(a, &g), 1);
    CHECK_EQ(g.id, 0x104u);
    CHECK_EQ(drain(c), 1u);
    /* the kept frame handed on later, as node 0 sent it: no hook, everyone but node 0 */
    CHECK_EQ(hal_bus_inject(bus, 0, &g_kept), HAL_OK);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x102u);
    CHECK_EQ(g.data[0], 0x55u);
    CHECK_EQ(drain(c), 1u);
    CHECK_EQ(drain(a), 0u);
    CHECK_EQ(g_n_kept, 1);
    g_kept.id = 0x900u;
    CHECK_EQ(hal_bus_inject(bus, 0, &g_kept), HAL_EINVAL);
    CHECK_EQ(hal_bus_inject(bus, 5, &f), HAL_EINVAL);
    CHECK_EQ(bus->injected[HAL_BUS_MUTATE], 3u);
}

int main(void)
{
    test_mutate();
    hal_bus_t *bus = &g_bus;
    CHECK_EQ(hal_bus_init(bus, 0, 1), HAL_EINVAL);
    CHECK_EQ(hal_bus_init(bus, HAL_BUS_MAX_NODES + 1, 1), HAL_EINVAL);
    CHECK_EQ(hal_bus_init(bus, 3, 42), HAL_OK);
    hal_can_t *a = hal_bus_node(bus, 0), *b = hal_bus_node(bus, 1), *c = hal_bus_node(bus, 2);
    CHECK(hal_bus_node(bus, 3) == NULL);

    /* delivery: every other node, not the sender, in order */
    hal_can_frame_t f = frame(0x123, 7), g;
    f.dlc = 3;
    f.data[5] = 0xAA; /* beyond the DLC: zeroed on the wire */
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    f.data[0] = 8;
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    CHECK_EQ(hal_can_recv(a, &g), 0);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x123u);
    CHECK_EQ(g.dlc, 3);
    CHECK_EQ(g.data[0], 7);
    CHECK_EQ(g.data[5], 0);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.data[0], 8);
    CHECK_EQ(drain(c), 2u);
    hal_can_stats_t st;
    CHECK_EQ(hal_can_state(a, &st), HAL_CAN_ACTIVE);
    CHECK_EQ(st.tx, 2u);
    CHECK_EQ(hal_can_state(b, &st), HAL_CAN_ACTIVE);
    CHECK_EQ(st.rx, 2u);

    /* bad frames */
    f.dlc = 9;
    CHECK_EQ(hal_can_send(a, &f), HAL_EINVAL);
    f.dlc = 8;
    f.id = 0x800;
    CHECK_EQ(hal_can_send(a, &f), HAL_EINVAL);
    f.flags = HAL_CAN_EFF;
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    CHECK_EQ(drain(b), 1u);
    drain(c);

    /* filters */
    hal_can_filter_t flt[2] = {{0x009, 0x01F}, {0x201, 0x7FF}};
    CHECK_EQ(hal_can_set_filters(b, flt, 2), HAL_OK);
    CHECK_EQ(hal_can_set_filters(b, flt, HAL_BUS_MAX_FILTERS + 1), HAL_EINVAL);
    f = frame(0x029, 0);
    hal_can_send(a, &f);
    f = frame(0x02E, 0);
    hal_can_send(a, &f);
    f = frame(0x201, 0);
    hal_can_send(a, &f);
    CHECK_EQ(drain(b), 2u);
    CHECK_EQ(drain(c), 3u);
    CHECK_EQ(hal_can_set_filters(b, NULL, 0), HAL_OK);

    /* overflow */
    for (unsigned i = 0; i < HAL_BUS_RXQ + 5; i++)
        hal_can_send(a, &f);
    CHECK_EQ(hal_bus_pending(bus, 1), HAL_BUS_RXQ);
    hal_can_state(b, &st);
    CHECK_EQ(st.rx_overrun, 5u);
    drain(b);
    drain(c);

    /* drop always, only frames of node 1's estimates, only from node 0 */
    hal_bus_hook_t h = {.kind = HAL_BUS_DROP, .id = 0x029, .mask = 0x7FF, .from_node = 0,
                        .prob_q16 = 65536};
    CHECK_EQ(hal_bus_add_hook(bus, &h), 0);
    f = frame(0x029, 1);
    hal_can_send(a, &f);
    hal_can_send(c, &f); /* another sender: not dropped */
    f = frame(0x009, 1);
    hal_can_send(a, &f); /* another id: not dropped */
    CHECK_EQ(drain(b), 2u);
    CHECK_EQ(bus->injected[HAL_BUS_DROP], 1u);
    CHECK_EQ(bus->hook_hits[0], 1u);
    hal_bus_clear_hooks(bus);
    drain(a);
    drain(c);

    /* drop with probability 1/4: close to a quarter, and repeatable for a seed */
    h = (hal_bus_hook_t){.kind = HAL_BUS_DROP, .id = 0, .mask = 0, .from_node = -1,
                         .prob_q16 = 65536 / 4};
    hal_bus_add_hook(bus, &h);
    unsigned got = 0;
    for (int i = 0; i < 4000; i++) {
        hal_can_send(a, &f);
        got += drain(b);
    }
    drain(c);
    CHECK(got > 2800 && got < 3200);
    CHECK_EQ(bus->injected[HAL_BUS_DROP], 1u + (4000u - got));
    hal_bus_clear_hooks(bus);
    {
        static hal_bus_t b2;
        hal_bus_init(&b2, 2, 42);
        hal_bus_add_hook(&b2, &h);
        hal_bus_t *b3 = bus;
        hal_bus_init(b3, 2, 42);
        hal_bus_add_hook(b3, &h);
        for (int i = 0; i < 500; i++) {
            hal_can_send(hal_bus_node(&b2, 0), &f);
            hal_can_send(hal_bus_node(b3, 0), &f);
        }
        CHECK_EQ(b2.injected[HAL_BUS_DROP], b3->injected[HAL_BUS_DROP]);
        CHECK(b2.injected[HAL_BUS_DROP] > 0u);
    }
    hal_bus_init(bus, 3, 42);
    a = hal_bus_node(bus, 0);
    b = hal_bus_node(bus, 1);
    c = hal_bus_node(bus, 2);

    /* max_hits */
    h = (hal_bus_hook_t){.kind = HAL_BUS_DROP, .mask = 0, .from_node = -1, .prob_q16 = 65536,
                         .max_hits = 3};
    hal_bus_add_hook(bus, &h);
    for (int i = 0; i < 10; i++)
        hal_can_send(a, &f);
    CHECK_EQ(drain(b), 7u);
    CHECK_EQ(drain(c), 7u);
    hal_bus_clear_hooks(bus);

    /* duplicate */
    h = (hal_bus_hook_t){.kind = HAL_BUS_DUP, .id = 0x009, .mask = 0x7FF, .from_node = -1,
                         .prob_q16 = 65536};
    hal_bus_add_hook(bus, &h);
    hal_can_send(a, &f);
    CHECK_EQ(drain(b), 2u);
    CHECK_EQ(drain(c), 2u);
    CHECK_EQ(bus->injected[HAL_BUS_DUP], 1u);
    hal_bus_clear_hooks(bus);

    /* corrupt a chosen bit, then a random one (exactly one bit differs) */
    h = (hal_bus_hook_t){.kind = HAL_BUS_CORRUPT, .mask = 0, .from_node = -1, .prob_q16 = 65536,
                         .bit = 9};
    hal_bus_add_hook(bus, &h);
    f = frame(0x009, 0);
    hal_can_send(a, &f);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.data[1], 0x02);
    CHECK_EQ(g.data[0], 0);
    drain(c);
    hal_bus_clear_hooks(bus);
    h.bit = HAL_BUS_BIT_RANDOM;
    hal_bus_add_hook(bus, &h);
    for (int i = 0; i < 50; i++) {
        hal_can_send(a, &f);
        CHECK_EQ(hal_can_recv(b, &g), 1);
        unsigned diff = 0;
        for (int k = 0; k < 8; k++)
            for (int bit = 0; bit < 8; bit++)
                diff += (unsigned)((g.data[k] ^ f.data[k]) >> bit) & 1u;
        CHECK_EQ(diff, 1u);
    }
    drain(c);
    hal_can_frame_t z = {.id = 0x002, .dlc = 0};
    unsigned before = bus->injected[HAL_BUS_CORRUPT];
    hal_can_send(a, &z); /* DLC 0: nothing to flip, not counted */
    CHECK_EQ(bus->injected[HAL_BUS_CORRUPT], before);
    drain(b);
    drain(c);
    hal_bus_clear_hooks(bus);

    /* delay by bus time */
    hal_bus_advance(bus, 1000);
    h = (hal_bus_hook_t){.kind = HAL_BUS_DELAY, .id = 0x009, .mask = 0x7FF, .from_node = -1,
                         .prob_q16 = 65536, .delay_us = 500};
    hal_bus_add_hook(bus, &h);
    f = frame(0x009, 1);
    hal_can_send(a, &f);
    f = frame(0x00A, 2);
    hal_can_send(a, &f); /* not delayed: overtakes */
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x00Au);
    CHECK_EQ(hal_can_recv(b, &g), 0);
    hal_can_poll(b, 1499);
    CHECK_EQ(hal_can_recv(b, &g), 0);
    hal_can_poll(b, 1500);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x009u);
    CHECK_EQ(bus->injected[HAL_BUS_DELAY], 1u);
    drain(c);
    hal_bus_clear_hooks(bus);

    /* delay by ticks */
    h.delay_us = 0;
    h.delay_ticks = 2;
    hal_bus_add_hook(bus, &h);
    f = frame(0x009, 3);
    hal_can_send(a, &f);
    hal_bus_tick(bus);
    CHECK_EQ(drain(b), 0u);
    hal_bus_tick(bus);
    CHECK_EQ(drain(b), 1u);
    drain(c);
    hal_bus_clear_hooks(bus);

    /* error passive still talks; bus-off refuses, recovers after 1 ms */
    CHECK_EQ(hal_bus_set_state(bus, 0, HAL_CAN_PASSIVE, 0), HAL_OK);
    CHECK_EQ(hal_can_state(a, NULL), HAL_CAN_PASSIVE);
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    CHECK_EQ(drain(b), 1u);
    hal_bus_advance(bus, 10000);
    CHECK_EQ(hal_bus_set_state(bus, 0, HAL_CAN_BUS_OFF, 1000), HAL_OK);
    CHECK_EQ(hal_can_send(a, &f), HAL_ENETDOWN);
    hal_can_send(b, &f);
    CHECK_EQ(drain(a), 0u); /* a bus-off node hears nothing */
    hal_can_poll(a, 10999);
    CHECK_EQ(hal_can_state(a, &st), HAL_CAN_BUS_OFF);
    CHECK_EQ(st.tx_dropped, 1u);
    hal_can_poll(a, 11000);
    CHECK_EQ(hal_can_state(a, &st), HAL_CAN_ACTIVE);
    CHECK_EQ(st.restarts, 1u);
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    CHECK_EQ(hal_bus_set_state(bus, 7, HAL_CAN_ACTIVE, 0), HAL_EINVAL);
    CHECK_EQ(hal_bus_add_hook(bus, &(hal_bus_hook_t){.kind = 9}), HAL_EINVAL);
    return dr_test_end();
}
