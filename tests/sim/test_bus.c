/* test_bus.c: sim/bus.c: a frame sent by one node reaches every other node (no echo), in
 * order; filters select by identifier and mask; a full queue counts overruns without losing
 * the queued frames; a bad dlc is refused; ports out of range are NULL. */
#include <string.h>

#include "sim/bus.h"
#include "tests/testlib.h"

static hal_can_frame_t frame(uint32_t id, uint8_t b0)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = 1;
    f.data[0] = b0;
    return f;
}

static void broadcast_no_echo(void)
{
    static sim_bus_t bus;
    sim_bus_init(&bus, 3);
    hal_can_t *a = sim_bus_port(&bus, 0), *b = sim_bus_port(&bus, 1), *c = sim_bus_port(&bus, 2);
    hal_can_frame_t f = frame(0x10, 1), g;
    CHECK_EQ(hal_can_send(a, &f), HAL_OK);
    CHECK_EQ(hal_can_recv(a, &g), 0); /* no echo */
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x10);
    CHECK_EQ(g.data[0], 1);
    CHECK_EQ(hal_can_recv(c, &g), 1);
    CHECK_EQ(hal_can_recv(b, &g), 0);
    hal_can_stats_t st;
    hal_can_state(a, &st);
    CHECK_EQ(st.tx, 1);
    hal_can_state(b, &st);
    CHECK_EQ(st.rx, 1);
}

static void fifo_order(void)
{
    static sim_bus_t bus;
    sim_bus_init(&bus, 2);
    hal_can_t *a = sim_bus_port(&bus, 0), *b = sim_bus_port(&bus, 1);
    for (int i = 0; i < 10; i++) {
        hal_can_frame_t f = frame(0x100u + (uint32_t)i, (uint8_t)i);
        hal_can_send(a, &f);
    }
    int in_order = 1;
    hal_can_frame_t g;
    for (int i = 0; i < 10; i++)
        in_order &= hal_can_recv(b, &g) == 1 && g.data[0] == i && g.id == 0x100u + (uint32_t)i;
    CHECK(in_order);
}

static void filters_select(void)
{
    static sim_bus_t bus;
    sim_bus_init(&bus, 2);
    hal_can_t *a = sim_bus_port(&bus, 0), *b = sim_bus_port(&bus, 1);
    hal_can_filter_t flt = {0};
    flt.id = 0x020;
    flt.mask = 0x7E0; /* node 1 of CANSimple: ids 0x020..0x03F */
    CHECK_EQ(hal_can_set_filters(b, &flt, 1), HAL_OK);
    hal_can_frame_t in = frame(0x029, 1), out = frame(0x049, 2), g;
    hal_can_send(a, &out);
    hal_can_send(a, &in);
    CHECK_EQ(hal_can_recv(b, &g), 1);
    CHECK_EQ(g.id, 0x029);
    CHECK_EQ(hal_can_recv(b, &g), 0);
    hal_can_filter_t many[9];
    memset(many, 0, sizeof many);
    CHECK(hal_can_set_filters(b, many, 9) != HAL_OK);
    CHECK_EQ(hal_can_set_filters(b, NULL, 0), HAL_OK); /* no filter: everything */
    hal_can_send(a, &out);
    CHECK_EQ(hal_can_recv(b, &g), 1);
}

static void overrun_counted(void)
{
    static sim_bus_t bus;
    sim_bus_init(&bus, 2);
    hal_can_t *a = sim_bus_port(&bus, 0), *b = sim_bus_port(&bus, 1);
    for (int i = 0; i < SIM_BUS_QUEUE + 5; i++) {
        hal_can_frame_t f = frame(1, (uint8_t)i);
        hal_can_send(a, &f);
    }
    hal_can_stats_t st;
    hal_can_state(b, &st);
    CHECK_EQ(st.rx_overrun, 5);
    int n = 0, first_kept = 1;
    hal_can_frame_t g;
    while (hal_can_recv(b, &g) == 1) {
        if (n == 0)
            first_kept = g.data[0] == 0;
        n++;
    }
    CHECK_EQ(n, SIM_BUS_QUEUE);
    CHECK(first_kept);
}

static void bad_input(void)
{
    static sim_bus_t bus;
    sim_bus_init(&bus, 2);
    hal_can_frame_t f = frame(1, 0);
    f.dlc = 9;
    CHECK(hal_can_send(sim_bus_port(&bus, 0), &f) != HAL_OK);
    hal_can_frame_t g;
    CHECK_EQ(hal_can_recv(sim_bus_port(&bus, 1), &g), 0);
    CHECK(sim_bus_port(&bus, -1) == NULL);
    CHECK(sim_bus_port(&bus, 2) == NULL);
    sim_bus_init(&bus, 99); /* clamped to SIM_BUS_NODES */
    CHECK(sim_bus_port(&bus, SIM_BUS_NODES - 1) != NULL);
    CHECK(sim_bus_port(&bus, SIM_BUS_NODES) == NULL);
    sim_bus_init(&bus, 0); /* clamped to 1 */
    CHECK(sim_bus_port(&bus, 0) != NULL);
    CHECK(sim_bus_port(&bus, 1) == NULL);
}

int main(void)
{
    DR_RUN(broadcast_no_echo);
    DR_RUN(fifo_order);
    DR_RUN(filters_select);
    DR_RUN(overrun_counted);
    DR_RUN(bad_input);
    return dr_test_end();
}
