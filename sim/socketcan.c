/* socketcan.c: raw SocketCAN port of the simulator (Linux). */
#define _DEFAULT_SOURCE
#include "sim/socketcan.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

static int sc_send(void *ctx, const hal_can_frame_t *f)
{
    sim_socketcan_t *s = ctx;
    if (f->dlc > 8)
        return HAL_EINVAL;
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id & ((f->flags & HAL_CAN_EFF) ? CAN_EFF_MASK : CAN_SFF_MASK);
    if (f->flags & HAL_CAN_EFF)
        cf.can_id |= CAN_EFF_FLAG;
    if (f->flags & HAL_CAN_RTR)
        cf.can_id |= CAN_RTR_FLAG;
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, f->dlc);
    ssize_t n = write(s->fd, &cf, sizeof cf);
    if (n != (ssize_t)sizeof cf) {
        s->stats.tx_dropped++;
        if (n < 0 && (errno == EAGAIN || errno == ENOBUFS))
            return HAL_EAGAIN;
        return errno == ENETDOWN ? HAL_ENETDOWN : HAL_EIO;
    }
    s->stats.tx++;
    return HAL_OK;
}

static int sc_recv(void *ctx, hal_can_frame_t *f)
{
    sim_socketcan_t *s = ctx;
    for (;;) {
        struct can_frame cf;
        ssize_t n = read(s->fd, &cf, sizeof cf);
        if (n < 0)
            return (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : HAL_EIO;
        if (n != (ssize_t)sizeof cf)
            continue;
        memset(f, 0, sizeof *f);
        if (cf.can_id & CAN_ERR_FLAG) {
            s->stats.err_frames++;
            continue;
        }
        f->flags = (uint8_t)(((cf.can_id & CAN_EFF_FLAG) ? HAL_CAN_EFF : 0) |
                             ((cf.can_id & CAN_RTR_FLAG) ? HAL_CAN_RTR : 0));
        f->id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
        f->dlc = cf.can_dlc > 8 ? 8 : cf.can_dlc;
        memcpy(f->data, cf.data, f->dlc);
        s->stats.rx++;
        return 1;
    }
}

static int sc_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned n)
{
    sim_socketcan_t *s = ctx;
    struct can_filter cf[16];
    if (n > 16)
        return HAL_EINVAL;
    for (unsigned i = 0; i < n; i++) {
        cf[i].can_id = filters[i].id;
        cf[i].can_mask = filters[i].mask;
    }
    if (n == 0) {
        cf[0].can_id = 0;
        cf[0].can_mask = 0;
        n = 1;
    }
    if (setsockopt(s->fd, SOL_CAN_RAW, CAN_RAW_FILTER, cf, (socklen_t)(n * sizeof cf[0])) != 0)
        return HAL_EIO;
    return HAL_OK;
}

static hal_can_state_t sc_state(void *ctx, hal_can_stats_t *stats)
{
    sim_socketcan_t *s = ctx;
    if (stats)
        *stats = s->stats;
    return s->fd >= 0 ? HAL_CAN_ACTIVE : HAL_CAN_DOWN;
}

static const hal_can_ops_t SC_OPS = {sc_send, sc_recv, sc_set_filters, sc_state, NULL};

int sim_socketcan_open(sim_socketcan_t *s, const char *iface, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    s->fd = -1;
    if (strlen(iface) >= IFNAMSIZ) {
        snprintf(err, errlen, "CAN interface name '%s' is too long", iface);
        return -1;
    }
    int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (fd < 0) {
        snprintf(err, errlen, "socket(PF_CAN): %s", strerror(errno));
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    memcpy(ifr.ifr_name, iface, strlen(iface));
    if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        snprintf(err, errlen, "CAN interface '%s': %s", iface, strerror(errno));
        close(fd);
        return -1;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
        snprintf(err, errlen, "bind to '%s': %s", iface, strerror(errno));
        close(fd);
        return -1;
    }
    can_err_mask_t em = CAN_ERR_MASK;
    setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &em, sizeof em);
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
    s->fd = fd;
    s->port.ops = &SC_OPS;
    s->port.ctx = s;
    return 0;
}

void sim_socketcan_close(sim_socketcan_t *s)
{
    if (s->fd >= 0)
        close(s->fd);
    s->fd = -1;
}
