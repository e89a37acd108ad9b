/* test_can_socketcan.c: hal/linux/can_socketcan.c without a SocketCAN kernel: error-frame
 * classification, filter translation, the open errors (no such interface, no PF_CAN, bad
 * name) and the behaviour of a port that is not open. vcan itself is tested in tests/hil. */
#include <fcntl.h>
#include <sys/socket.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "hal/linux/can_socketcan.h"
#include "tests/testlib.h"

int main(void)
{
    uint8_t d[8] = {0};
    uint32_t ovr = 0;
    /* classification */
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_BUSOFF, d, HAL_CAN_ACTIVE, &ovr),
             HAL_CAN_BUS_OFF);
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_RESTARTED, d, HAL_CAN_BUS_OFF, &ovr),
             HAL_CAN_ACTIVE);
    d[1] = CAN_ERR_CRTL_TX_PASSIVE;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CRTL, d, HAL_CAN_ACTIVE, &ovr),
             HAL_CAN_PASSIVE);
    d[1] = CAN_ERR_CRTL_RX_WARNING;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CRTL, d, HAL_CAN_ACTIVE, &ovr),
             HAL_CAN_WARNING);
    d[1] = CAN_ERR_CRTL_ACTIVE;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CRTL, d, HAL_CAN_PASSIVE, &ovr),
             HAL_CAN_ACTIVE);
    d[1] = CAN_ERR_CRTL_RX_OVERFLOW;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CRTL, d, HAL_CAN_WARNING, &ovr),
             HAL_CAN_WARNING);
    CHECK_EQ(ovr, 1u);
    d[1] = 0;
    d[6] = 130; /* tx error counter */
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CNT, d, HAL_CAN_ACTIVE, NULL),
             HAL_CAN_PASSIVE);
    d[6] = 100;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CNT, d, HAL_CAN_ACTIVE, NULL),
             HAL_CAN_WARNING);
    d[6] = 3;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CNT, d, HAL_CAN_PASSIVE, NULL),
             HAL_CAN_ACTIVE);
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CNT, d, HAL_CAN_BUS_OFF, NULL),
             HAL_CAN_BUS_OFF);
    /* protocol / ACK errors alone do not change the state */
    memset(d, 0, sizeof d);
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_ACK, d, HAL_CAN_ACTIVE,
                                    NULL), HAL_CAN_ACTIVE);
    /* bus-off wins over everything in the same frame */
    d[1] = CAN_ERR_CRTL_TX_PASSIVE;
    CHECK_EQ(hal_socketcan_classify(CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_BUSOFF, d,
                                    HAL_CAN_ACTIVE, NULL), HAL_CAN_BUS_OFF);

    /* filter translation */
    uint32_t k[HAL_SOCKETCAN_MAX_FILTERS][2];
    CHECK_EQ(hal_socketcan_filters_to_kernel(k, NULL, 0), 1);
    CHECK_EQ(k[0][0], 0u);
    CHECK_EQ(k[0][1], 0u);
    hal_can_filter_t f[2] = {{0x029, 0x01F}, {0x201 | 0x80000000u, 0xFFFFFFFFu}};
    CHECK_EQ(hal_socketcan_filters_to_kernel(k, f, 2), 2);
    CHECK_EQ(k[0][0], 0x009u);
    CHECK_EQ(k[0][1], 0x01Fu);
    CHECK_EQ(k[1][1], CAN_EFF_MASK); /* no flag bits: SFF and EFF frames both match */
    CHECK_EQ(k[1][0], 0x201u);
    CHECK((k[1][1] & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) == 0u);
    CHECK_EQ(hal_socketcan_filters_to_kernel(k, f, HAL_SOCKETCAN_MAX_FILTERS + 1), HAL_EINVAL);

    /* open errors */
    hal_socketcan_t s;
    CHECK_EQ(hal_socketcan_open(&s, "nosuchcan7"), HAL_ENODEV);
    CHECK_EQ(s.fd, -1);
    CHECK(strlen(hal_socketcan_strerror(HAL_ENODEV)) > 0);
    CHECK_EQ(hal_socketcan_open(&s, ""), HAL_EINVAL);
    CHECK_EQ(hal_socketcan_open(&s, "a_name_longer_than_ifnamsiz"), HAL_EINVAL);
    int rc = hal_socketcan_open(&s, "lo"); /* exists but is no CAN interface */
    CHECK(rc == HAL_ENOSYS || rc == HAL_ENODEV);
    CHECK(strstr(hal_socketcan_strerror(HAL_ENOSYS), "SocketCAN") != NULL);

    /* a port that is not open: down, sends refused and counted, nothing received */
    hal_can_frame_t fr = {.id = 0x123, .dlc = 1};
    CHECK_EQ(hal_can_state(&s.can, NULL), HAL_CAN_DOWN);
    CHECK_EQ(hal_can_send(&s.can, &fr), HAL_ENETDOWN);
    fr.dlc = 9;
    CHECK_EQ(hal_can_send(&s.can, &fr), HAL_EINVAL);
    CHECK_EQ(hal_can_recv(&s.can, &fr), 0);
    hal_can_stats_t st;
    hal_can_state(&s.can, &st);
    CHECK_EQ(st.tx_dropped, 1u);
    CHECK_EQ(hal_can_set_filters(&s.can, f, 2), HAL_OK);
    CHECK_EQ(hal_can_set_filters(&s.can, f, HAL_SOCKETCAN_MAX_FILTERS + 1), HAL_EINVAL);
    hal_can_poll(&s.can, 0);
    hal_socketcan_close(&s);

    /* backoff */
    CHECK_EQ(hal_socketcan_next_backoff(0), HAL_SOCKETCAN_BACKOFF_MIN_US);
    CHECK_EQ(hal_socketcan_next_backoff(100000u), 200000u);
    CHECK_EQ(hal_socketcan_next_backoff(3000000u), HAL_SOCKETCAN_BACKOFF_MAX_US);
    CHECK_EQ(hal_socketcan_next_backoff(HAL_SOCKETCAN_BACKOFF_MAX_US),
             HAL_SOCKETCAN_BACKOFF_MAX_US);

    /* the receive path, the error-frame path and bus-off recovery, on a port whose "socket"
     * is one end of a SOCK_SEQPACKET pair (the test plays the kernel at the other end, with
     * struct can_frame records) and whose interface does not exist (restarts fail) */
    CHECK_EQ(hal_socketcan_open(&s, "nosuchcan7"), HAL_ENODEV);
    int sp[2];
    CHECK_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sp), 0);
    s.fd = sp[0];
    s.state = HAL_CAN_ACTIVE;
    struct can_frame kf;
    memset(&kf, 0, sizeof kf);
    kf.can_id = 0x029;
    kf.can_dlc = 3;
    kf.data[0] = 0xAB;
    kf.data[5] = 0xEE; /* beyond the DLC */
    CHECK_EQ(write(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    kf.can_id = 0x1ABCDEFu | CAN_EFF_FLAG;
    kf.can_dlc = 8;
    CHECK_EQ(write(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    kf.can_id = 0x123u | CAN_RTR_FLAG;
    kf.can_dlc = 0;
    CHECK_EQ(write(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    memset(&kf, 0, sizeof kf); /* an error frame: consumed by the port, not handed up */
    kf.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
    kf.can_dlc = CAN_ERR_DLC;
    kf.data[1] = CAN_ERR_CRTL_RX_WARNING;
    CHECK_EQ(write(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    CHECK_EQ(write(sp[1], "xy", 2), 2); /* a short record: skipped */
    kf.can_id = 0x7FF;
    kf.can_dlc = 1;
    CHECK_EQ(write(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    hal_can_frame_t got;
    CHECK_EQ(hal_can_recv(&s.can, &got), 1);
    CHECK_EQ(got.id, 0x029u);
    CHECK_EQ(got.flags, 0);
    CHECK_EQ(got.dlc, 3);
    CHECK_EQ(got.data[0], 0xAB);
    CHECK_EQ(got.data[5], 0);
    CHECK_EQ(hal_can_recv(&s.can, &got), 1);
    CHECK_EQ(got.id, 0x1ABCDEFu);
    CHECK_EQ(got.flags, HAL_CAN_EFF);
    CHECK_EQ(hal_can_recv(&s.can, &got), 1);
    CHECK_EQ(got.id, 0x123u);
    CHECK_EQ(got.flags, HAL_CAN_RTR);
    CHECK_EQ(hal_can_recv(&s.can, &got), 1); /* error frame and short record skipped */
    CHECK_EQ(got.id, 0x7FFu);
    CHECK_EQ(hal_can_recv(&s.can, &got), 0);
    CHECK_EQ(hal_can_state(&s.can, &st), HAL_CAN_WARNING);
    CHECK_EQ(st.err_frames, 1u);
    CHECK_EQ(st.rx, 4u);
    /* what the port sends reaches the "kernel" as struct can_frame */
    hal_can_frame_t out = {.id = 0x00E, .dlc = 4, .data = {1, 2, 3, 4}};
    CHECK_EQ(hal_can_send(&s.can, &out), HAL_OK);
    CHECK_EQ(read(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    CHECK_EQ(kf.can_id, 0x00Eu);
    CHECK_EQ(kf.can_dlc, 4);
    CHECK_EQ(kf.data[3], 4);
    out.flags = HAL_CAN_EFF;
    out.id = 0x10000;
    CHECK_EQ(hal_can_send(&s.can, &out), HAL_OK);
    CHECK_EQ(read(sp[1], &kf, sizeof kf), (ssize_t)sizeof kf);
    CHECK_EQ(kf.can_id, 0x10000u | CAN_EFF_FLAG);
    s.state = HAL_CAN_ACTIVE;
    st.err_frames = 0;
    s.stats = (hal_can_stats_t){0};
    fr.dlc = 1;
    CHECK_EQ(hal_can_send(&s.can, &fr), HAL_OK);
    CHECK_EQ(hal_can_recv(&s.can, &fr), 0);
    memset(d, 0, sizeof d);
    d[1] = CAN_ERR_CRTL_TX_PASSIVE;
    hal_socketcan_on_error_frame(&s, CAN_ERR_FLAG | CAN_ERR_CRTL, d);
    CHECK_EQ(hal_can_state(&s.can, &st), HAL_CAN_PASSIVE);
    CHECK_EQ(st.err_frames, 1u);
    CHECK_EQ(hal_can_send(&s.can, &fr), HAL_OK); /* error passive still sends */
    hal_socketcan_on_error_frame(&s, CAN_ERR_FLAG | CAN_ERR_BUSOFF, d);
    CHECK_EQ(hal_can_state(&s.can, &st), HAL_CAN_BUS_OFF);
    CHECK_EQ(hal_can_send(&s.can, &fr), HAL_ENETDOWN);
    CHECK(s.retry_armed);
    CHECK_EQ(s.backoff_us, HAL_SOCKETCAN_BACKOFF_MIN_US);
    hal_can_poll(&s.can, 0); /* too early: nothing */
    CHECK_EQ(s.backoff_us, HAL_SOCKETCAN_BACKOFF_MIN_US);
    struct timespec ts = {0, 120 * 1000 * 1000};
    nanosleep(&ts, NULL);
    hal_can_poll(&s.can, 0); /* due: the restart fails (no interface), the backoff doubles */
    CHECK_EQ(s.backoff_us, 2u * HAL_SOCKETCAN_BACKOFF_MIN_US);
    CHECK_EQ(hal_can_state(&s.can, &st), HAL_CAN_BUS_OFF);
    CHECK_EQ(st.restarts, 0u);
    /* the kernel restarted the controller (restart-ms): back to active */
    hal_socketcan_on_error_frame(&s, CAN_ERR_FLAG | CAN_ERR_RESTARTED, d);
    CHECK_EQ(hal_can_state(&s.can, &st), HAL_CAN_ACTIVE);
    CHECK_EQ(st.restarts, 1u);
    CHECK(!s.retry_armed);
    CHECK_EQ(hal_can_send(&s.can, &fr), HAL_OK);
    hal_can_state(&s.can, &st);
    CHECK_EQ(st.tx, 3u);
    CHECK_EQ(st.tx_dropped, 1u);
    hal_socketcan_close(&s);
    close(sp[1]);
    return dr_test_end();
}
