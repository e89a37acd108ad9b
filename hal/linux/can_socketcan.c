/* can_socketcan.c: SocketCAN raw port (see can_socketcan.h). */
#include "hal/linux/can_socketcan.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#ifndef ARPHRD_CAN
#define ARPHRD_CAN 280
#endif

#include "hal/linux/clock_posix.h"

hal_can_state_t hal_socketcan_classify(uint32_t can_id, const uint8_t data[8],
                                       hal_can_state_t cur, uint32_t *overruns)
{
    hal_can_state_t st = cur;
    if (can_id & CAN_ERR_RESTARTED)
        st = HAL_CAN_ACTIVE;
    if (can_id & CAN_ERR_CRTL) {
        uint8_t c = data[1];
        if (c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW))
            if (overruns)
                (*overruns)++;
        if (c & CAN_ERR_CRTL_ACTIVE)
            st = HAL_CAN_ACTIVE;
        if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING))
            st = HAL_CAN_WARNING;
        if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE))
            st = HAL_CAN_PASSIVE;
    }
    if (can_id & CAN_ERR_CNT) {
        /* error counters: data[6] tx, data[7] rx (ISO 11898: 96 warning, 128 passive) */
        unsigned e = data[6] > data[7] ? data[6] : data[7];
        if (!(can_id & CAN_ERR_CRTL) && st != HAL_CAN_BUS_OFF)
            st = e >= 128u ? HAL_CAN_PASSIVE : (e >= 96u ? HAL_CAN_WARNING : HAL_CAN_ACTIVE);
    }
    if (can_id & CAN_ERR_BUSOFF)
        st = HAL_CAN_BUS_OFF;
    return st;
}

int hal_socketcan_filters_to_kernel(uint32_t out[][2], const hal_can_filter_t *in, unsigned n)
{
    if (n > HAL_SOCKETCAN_MAX_FILTERS)
        return HAL_EINVAL;
    if (n == 0u) {
        out[0][0] = 0u;
        out[0][1] = 0u;
        return 1;
    }
    for (unsigned i = 0; i < n; i++) {
        uint32_t mask = in[i].mask & CAN_EFF_MASK;
        out[i][0] = in[i].id & mask;
        out[i][1] = mask;
    }
    return (int)n;
}

const char *hal_socketcan_strerror(int rc)
{
    switch (rc) {
    case HAL_OK: return "ok";
    case HAL_ENODEV: return "no such CAN interface";
    case HAL_ENOSYS: return "this kernel has no SocketCAN (CONFIG_CAN is not set)";
    case HAL_ENETDOWN: return "the CAN interface is down (ip link set IFACE up)";
    case HAL_EINVAL: return "bad interface name";
    default: return "cannot open the CAN interface";
    }
}

static int apply_filters(hal_socketcan_t *s)
{
    uint32_t k[HAL_SOCKETCAN_MAX_FILTERS][2];
    struct can_filter cf[HAL_SOCKETCAN_MAX_FILTERS];
    int n = hal_socketcan_filters_to_kernel(k, s->filters, s->n_filters);
    if (n < 0)
        return n;
    for (int i = 0; i < n; i++) {
        cf[i].can_id = k[i][0];
        cf[i].can_mask = k[i][1];
    }
    if (setsockopt(s->fd, SOL_CAN_RAW, CAN_RAW_FILTER, cf, (socklen_t)((size_t)n * sizeof cf[0])))
        return HAL_EIO;
    return HAL_OK;
}

/* dst[0..IFNAMSIZ) = src, truncated and NUL-terminated (dst was zeroed by the caller). */
static void copy_ifname(char dst[IFNAMSIZ], const char *src)
{
    size_t n = strnlen(src, IFNAMSIZ - 1);
    memcpy(dst, src, n);
    dst[n] = '\0';
}

/* 1 up, 0 down, < 0 gone. */
static int iface_up(const char *ifname)
{
    int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return -1;
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    copy_ifname(ifr.ifr_name, ifname);
    int rc = ioctl(fd, SIOCGIFFLAGS, &ifr);
    close(fd);
    if (rc < 0)
        return -1;
    return (ifr.ifr_flags & IFF_UP) ? 1 : 0;
}

/* Socket, options, bind. */
static int open_socket(hal_socketcan_t *s)
{
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0)
        return (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT || errno == EINVAL)
                   ? HAL_ENOSYS : HAL_EIO;
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    copy_ifname(ifr.ifr_name, s->ifname);
    if (ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
        close(fd);
        return HAL_ENODEV;
    }
    can_err_mask_t em = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                        CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED |
                        CAN_ERR_CNT;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em)) {
        close(fd);
        return HAL_EIO;
    }
    int one = 1;
    (void)setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one); /* drop counts: optional */
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = s->ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr)) {
        int e = errno;
        close(fd);
        return e == ENODEV ? HAL_ENODEV : (e == ENETDOWN ? HAL_ENETDOWN : HAL_EIO);
    }
    s->fd = fd;
    int rc = apply_filters(s);
    if (rc != HAL_OK) {
        close(fd);
        s->fd = -1;
    }
    return rc;
}

static void enter_retry(hal_socketcan_t *s, hal_can_state_t st)
{
    s->state = st;
    if (!s->retry_armed) {
        s->retry_armed = 1;
        s->backoff_us = HAL_SOCKETCAN_BACKOFF_MIN_US;
        s->next_try_us = hal_clock_posix_now_us() + s->backoff_us;
    }
}

/* SO_RXQ_OVFL: the kernel's count of frames dropped because our socket's queue was full. */
static void rxq_drops(hal_socketcan_t *s, struct msghdr *mh)
{
    for (struct cmsghdr *c = CMSG_FIRSTHDR(mh); c; c = CMSG_NXTHDR(mh, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
            uint32_t d;
            memcpy(&d, CMSG_DATA(c), sizeof d);
            s->stats.rx_overrun += d - s->kernel_drops;
            s->kernel_drops = d;
        }
    }
}

void hal_socketcan_on_error_frame(hal_socketcan_t *s, uint32_t can_id, const uint8_t data[8])
{
    s->stats.err_frames++;
    s->last_err_class = can_id & CAN_ERR_MASK;
    hal_can_state_t was = s->state;
    s->state = hal_socketcan_classify(can_id, data, s->state, &s->stats.rx_overrun);
    if (s->state == HAL_CAN_BUS_OFF && was != HAL_CAN_BUS_OFF) {
        s->retry_armed = 0;
        enter_retry(s, HAL_CAN_BUS_OFF);
    }
    if (s->state != HAL_CAN_BUS_OFF && was == HAL_CAN_BUS_OFF) {
        s->stats.restarts++; /* the kernel restarted the controller (restart-ms) */
        s->retry_armed = 0;
    }
}

uint32_t hal_socketcan_next_backoff(uint32_t cur_us)
{
    if (cur_us < HAL_SOCKETCAN_BACKOFF_MIN_US)
        return HAL_SOCKETCAN_BACKOFF_MIN_US;
    return cur_us >= HAL_SOCKETCAN_BACKOFF_MAX_US / 2u ? HAL_SOCKETCAN_BACKOFF_MAX_US
                                                        : cur_us * 2u;
}

static int sc_send(void *ctx, const hal_can_frame_t *f)
{
    hal_socketcan_t *s = ctx;
    if (f->dlc > 8u || (!(f->flags & HAL_CAN_EFF) && f->id > CAN_SFF_MASK) || f->id > CAN_EFF_MASK)
        return HAL_EINVAL;
    if (s->fd < 0 || s->state == HAL_CAN_BUS_OFF || s->state == HAL_CAN_DOWN) {
        s->stats.tx_dropped++;
        return HAL_ENETDOWN;
    }
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id | ((f->flags & HAL_CAN_EFF) ? CAN_EFF_FLAG : 0u) |
                ((f->flags & HAL_CAN_RTR) ? CAN_RTR_FLAG : 0u);
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, f->dlc);
    ssize_t n = write(s->fd, &cf, sizeof cf);
    if (n == (ssize_t)sizeof cf) {
        s->stats.tx++;
        return HAL_OK;
    }
    s->stats.tx_dropped++;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK))
        return HAL_EAGAIN;
    if (n < 0 && (errno == ENETDOWN || errno == ENXIO || errno == ENODEV)) {
        enter_retry(s, HAL_CAN_DOWN);
        return HAL_ENETDOWN;
    }
    return HAL_EIO;
}

static int sc_recv(void *ctx, hal_can_frame_t *f)
{
    hal_socketcan_t *s = ctx;
    if (s->fd < 0)
        return 0;
    for (unsigned guard = 0; guard < 256u; guard++) { /* error frames are consumed here */
        struct can_frame cf;
        struct iovec iov = {&cf, sizeof cf};
        union {
            char buf[CMSG_SPACE(sizeof(uint32_t))];
            struct cmsghdr align;
        } ctl;
        struct msghdr mh;
        memset(&mh, 0, sizeof mh);
        mh.msg_iov = &iov;
        mh.msg_iovlen = 1;
        mh.msg_control = ctl.buf;
        mh.msg_controllen = sizeof ctl.buf;
        ssize_t n = recvmsg(s->fd, &mh, 0);
        if (n > 0)
            rxq_drops(s, &mh);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)
                return 0;
            if (errno == ENETDOWN || errno == ENODEV || errno == ENXIO) {
                enter_retry(s, HAL_CAN_DOWN);
                return 0;
            }
            return HAL_EIO;
        }
        if (n == 0)
            return 0;
        if (n != (ssize_t)sizeof cf)
            continue; /* not a classic CAN frame */
        if (cf.can_id & CAN_ERR_FLAG) {
            hal_socketcan_on_error_frame(s, cf.can_id, cf.data);
            continue;
        }
        f->flags = (uint8_t)(((cf.can_id & CAN_EFF_FLAG) ? HAL_CAN_EFF : 0u) |
                             ((cf.can_id & CAN_RTR_FLAG) ? HAL_CAN_RTR : 0u));
        f->id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
        f->dlc = cf.can_dlc > 8u ? 8u : cf.can_dlc;
        memset(f->data, 0, sizeof f->data);
        memcpy(f->data, cf.data, f->dlc);
        s->stats.rx++;
        return 1;
    }
    return 0;
}

static int sc_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned n)
{
    hal_socketcan_t *s = ctx;
    if (n > HAL_SOCKETCAN_MAX_FILTERS || (n && !filters))
        return HAL_EINVAL;
    for (unsigned i = 0; i < n; i++)
        s->filters[i] = filters[i];
    s->n_filters = n;
    return s->fd >= 0 ? apply_filters(s) : HAL_OK;
}

static hal_can_state_t sc_state(void *ctx, hal_can_stats_t *stats)
{
    hal_socketcan_t *s = ctx;
    if (stats)
        *stats = s->stats;
    return s->fd < 0 ? HAL_CAN_DOWN : s->state;
}

/* Bus-off or down: at the backoff time, reopen; double the backoff for the next time. */
static void sc_poll(void *ctx, dr_us_t now_us)
{
    hal_socketcan_t *s = ctx;
    (void)now_us; /* the port keeps its own monotonic time for the backoff */
    if (!s->retry_armed || (s->state != HAL_CAN_BUS_OFF && s->state != HAL_CAN_DOWN))
        return;
    dr_us_t now = hal_clock_posix_now_us();
    if ((int32_t)(now - s->next_try_us) < 0)
        return;
    s->backoff_us = hal_socketcan_next_backoff(s->backoff_us);
    s->next_try_us = now + s->backoff_us;
    if (iface_up(s->ifname) != 1)
        return;
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
    if (open_socket(s) == HAL_OK) {
        s->state = HAL_CAN_ACTIVE;
        s->stats.restarts++;
        s->retry_armed = 0;
    }
}

static const hal_can_ops_t g_sc_ops = {
    .send = sc_send,
    .recv = sc_recv,
    .set_filters = sc_set_filters,
    .state = sc_state,
    .poll = sc_poll,
};

int hal_socketcan_open(hal_socketcan_t *s, const char *ifname)
{
    memset(s, 0, sizeof *s);
    s->fd = -1;
    s->state = HAL_CAN_DOWN;
    s->can.ops = &g_sc_ops;
    s->can.ctx = s;
    if (!ifname || !ifname[0] || strlen(ifname) >= sizeof s->ifname || strlen(ifname) >= IFNAMSIZ)
        return HAL_EINVAL;
    strcpy(s->ifname, ifname);
    unsigned idx = if_nametoindex(ifname);
    if (idx == 0u)
        return HAL_ENODEV;
    s->ifindex = (int)idx;
    int up = iface_up(ifname);
    int rc = open_socket(s);
    if (rc != HAL_OK)
        return rc;
    if (up == 0) {
        close(s->fd);
        s->fd = -1;
        return HAL_ENETDOWN;
    }
    s->state = HAL_CAN_ACTIVE;
    return HAL_OK;
}

void hal_socketcan_close(hal_socketcan_t *s)
{
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
    s->state = HAL_CAN_DOWN;
}
