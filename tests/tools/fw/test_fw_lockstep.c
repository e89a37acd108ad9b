/* test_fw_lockstep.c: the lockstep's control frames and fence port (tools/fw/fw_lockstep.c):
 * control frames and answers read back field for field (a STEP's 32-bit time and 16-bit
 * fixation count at their extremes); frames of another id, length, an extended id or an unknown
 * op are refused; the fence port, on hal/inproc's bus as the lower port, hands the consumer
 * every frame before a control frame in order, holds the control frame back for the pump,
 * applies the consumer's acceptance filters in software and passes sends through. */
#include <string.h>

#include "hal/inproc/can_bus.h"
#include "tests/testlib.h"
#include "tools/fw/fw_lockstep.h"

static hal_bus_t bus;

static hal_can_frame_t frame(uint32_t id, uint8_t b0)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.dlc = 8;
    f.data[0] = b0;
    return f;
}

int main(void)
{
    /* codec */
    fw_ls_ctl_t c = {FW_LS_STEP, 0xAB, 0xFFFE, 0xFFFFFFF0u}, c2;
    hal_can_frame_t f;
    fw_ls_ctl_encode(&f, &c);
    CHECK_EQ(f.id, FW_LS_ID_CTL);
    CHECK_EQ(f.dlc, 8);
    CHECK_EQ(fw_ls_ctl_decode(&c2, &f), 0);
    CHECK_EQ(c2.op, FW_LS_STEP);
    CHECK_EQ(c2.arg, 0xAB);
    CHECK_EQ(c2.fix_count, 0xFFFE);
    CHECK_EQ(c2.now_us, 0xFFFFFFF0u);
    fw_ls_ack_t a = {FW_LS_SNAPSHOT, 3, FW_LS_F_TRIAL | FW_LS_F_UPDATED, 7, 0x1234, 0x8001}, a2;
    fw_ls_ack_encode(&f, &a);
    CHECK_EQ(fw_ls_ack_decode(&a2, &f), 0);
    CHECK(memcmp(&a, &a2, sizeof a) == 0);
    CHECK_EQ(fw_ls_ctl_decode(&c2, &f), -1); /* an answer is no control frame */
    fw_ls_ctl_encode(&f, &c);
    f.dlc = 7;
    CHECK_EQ(fw_ls_ctl_decode(&c2, &f), -1);
    fw_ls_ctl_encode(&f, &c);
    f.flags = HAL_CAN_EFF;
    CHECK_EQ(fw_ls_ctl_decode(&c2, &f), -1);
    fw_ls_ctl_encode(&f, &c);
    f.data[0] = 99;
    CHECK_EQ(fw_ls_ctl_decode(&c2, &f), -1);
    f.data[0] = FW_LS_HELLO; /* HELLO is an answer only */
    CHECK_EQ(fw_ls_ctl_decode(&c2, &f), -1);

    /* fence port: node 0 the far side, node 1 behind the port */
    CHECK_EQ(hal_bus_init(&bus, 2, 1), 0);
    hal_can_t *far = hal_bus_node(&bus, 0);
    fw_ls_port_t port;
    hal_can_t *can = fw_ls_port_init(&port, hal_bus_node(&bus, 1), FW_LS_ID_CTL);
    hal_can_frame_t got, ctl;
    CHECK_EQ(fw_ls_port_pump(&port, &ctl), 0); /* nothing yet */
    CHECK_EQ(hal_can_recv(can, &got), 0);
    hal_can_frame_t e1 = frame(0x009, 1), e2 = frame(0x029, 2), other = frame(0x123, 3);
    CHECK_EQ(hal_can_send(far, &e1), HAL_OK);
    CHECK_EQ(hal_can_send(far, &other), HAL_OK);
    CHECK_EQ(hal_can_send(far, &e2), HAL_OK);
    fw_ls_ctl_encode(&f, &c);
    CHECK_EQ(hal_can_send(far, &f), HAL_OK);
    hal_can_frame_t after = frame(0x009, 4);
    CHECK_EQ(hal_can_send(far, &after), HAL_OK);
    /* the consumer's filters: the ODrive nodes 0 and 1 only (ids 0x000..0x03F) */
    hal_can_filter_t flt = {0x000, 0x7C0};
    CHECK_EQ(hal_can_set_filters(can, &flt, 1), HAL_OK);
    CHECK_EQ(fw_ls_port_pump(&port, &ctl), 1);
    CHECK_EQ(fw_ls_ctl_decode(&c2, &ctl), 0);
    CHECK_EQ(c2.now_us, c.now_us);
    CHECK_EQ(port.filtered, 1);      /* 0x123 */
    CHECK_EQ(hal_can_recv(can, &got), 1);
    CHECK_EQ(got.data[0], 1);
    CHECK_EQ(hal_can_recv(can, &got), 1);
    CHECK_EQ(got.data[0], 2);
    CHECK_EQ(hal_can_recv(can, &got), 0); /* the frame after the control frame waits */
    CHECK_EQ(fw_ls_port_pump(&port, &ctl), 0);
    CHECK_EQ(hal_can_recv(can, &got), 1);
    CHECK_EQ(got.data[0], 4);
    /* sends go through to the far side; no batch without a descriptor */
    CHECK_EQ(hal_can_send(can, &e1), HAL_OK);
    CHECK_EQ(fw_ls_port_flush(&port), HAL_OK);
    CHECK_EQ(hal_can_recv(far, &got), 1);
    CHECK_EQ(got.id, 0x009u);
    CHECK_EQ(port.ctl_frames, 1);
    return dr_test_end();
}
