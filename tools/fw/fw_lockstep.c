/* fw_lockstep.c: the experiment's lockstep control frames and the fence port (fw_lockstep.h). */
#define _GNU_SOURCE
#include "tools/fw/fw_lockstep.h"

#include <string.h>
#ifdef __linux__
#include <errno.h>
#include <linux/can.h>
#include <sys/socket.h>
#endif

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, uint32_t v)
{
    put16(p, (uint16_t)v);
    put16(p + 2, (uint16_t)(v >> 16));
}

static uint16_t get16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)get16(p) | ((uint32_t)get16(p + 2) << 16);
}

static int plain(const hal_can_frame_t *f, uint32_t id)
{
    return f->id == id && f->dlc == 8u && !(f->flags & (HAL_CAN_EFF | HAL_CAN_RTR | HAL_CAN_ERR));
}

void fw_ls_ctl_encode(hal_can_frame_t *f, const fw_ls_ctl_t *c)
{
    memset(f, 0, sizeof *f);
    f->id = FW_LS_ID_CTL;
    f->dlc = 8;
    f->data[0] = c->op;
    f->data[1] = c->arg;
    put16(&f->data[2], c->fix_count);
    put32(&f->data[4], c->now_us);
}

void fw_ls_ack_encode(hal_can_frame_t *f, const fw_ls_ack_t *a)
{
    memset(f, 0, sizeof *f);
    f->id = FW_LS_ID_ACK;
    f->dlc = 8;
    f->data[0] = a->op;
    f->data[1] = a->phase;
    f->data[2] = a->flags;
    f->data[3] = a->arg;
    put16(&f->data[4], a->gaze_seq);
    put16(&f->data[6], a->faults);
}

int fw_ls_ctl_decode(fw_ls_ctl_t *out, const hal_can_frame_t *f)
{
    if (!plain(f, FW_LS_ID_CTL) || f->data[0] < FW_LS_STEP || f->data[0] > FW_LS_QUIT)
        return -1;
    out->op = f->data[0];
    out->arg = f->data[1];
    out->fix_count = get16(&f->data[2]);
    out->now_us = get32(&f->data[4]);
    return 0;
}

int fw_ls_ack_decode(fw_ls_ack_t *out, const hal_can_frame_t *f)
{
    if (!plain(f, FW_LS_ID_ACK) || f->data[0] > FW_LS_QUIT)
        return -1;
    out->op = f->data[0];
    out->phase = f->data[1];
    out->flags = f->data[2];
    out->arg = f->data[3];
    out->gaze_seq = get16(&f->data[4]);
    out->faults = get16(&f->data[6]);
    return 0;
}

static int passes(const fw_ls_port_t *p, const hal_can_frame_t *f)
{
    if (p->n_filters == 0u)
        return 1;
    for (unsigned i = 0; i < p->n_filters; i++)
        if ((f->id & p->filters[i].mask) == (p->filters[i].id & p->filters[i].mask))
            return 1;
    return 0;
}

static int port_send(void *ctx, const hal_can_frame_t *f)
{
    fw_ls_port_t *p = ctx;
    if (p->fd < 0)
        return hal_can_send(p->lower, f);
    if (f->dlc > 8u || (!(f->flags & HAL_CAN_EFF) && f->id > 0x7FFu) || f->id > 0x1FFFFFFFu)
        return HAL_EINVAL;
    if (p->n_tx >= FW_LS_PORT_TX)
        (void)fw_ls_port_flush(p);
    p->tx[p->n_tx++] = *f;
    return HAL_OK;
}

static int port_recv(void *ctx, hal_can_frame_t *f)
{
    fw_ls_port_t *p = ctx;
    if (p->count == 0u)
        return 0;
    *f = p->q[p->head];
    p->head = (p->head + 1u) % FW_LS_PORT_Q;
    p->count--;
    return 1;
}

static int port_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned n)
{
    fw_ls_port_t *p = ctx;
    if (n > FW_LS_PORT_FILTERS || (n && !filters))
        return HAL_EINVAL;
    for (unsigned i = 0; i < n; i++)
        p->filters[i] = filters[i];
    p->n_filters = n;
    return HAL_OK;
}

static hal_can_state_t port_state(void *ctx, hal_can_stats_t *stats)
{
    fw_ls_port_t *p = ctx;
    return hal_can_state(p->lower, stats);
}

static void port_poll(void *ctx, dr_us_t now_us)
{
    fw_ls_port_t *p = ctx;
    hal_can_poll(p->lower, now_us);
}

static const hal_can_ops_t g_port_ops = {
    .send = port_send,
    .recv = port_recv,
    .set_filters = port_set_filters,
    .state = port_state,
    .poll = port_poll,
};

hal_can_t *fw_ls_port_init(fw_ls_port_t *p, hal_can_t *lower, uint32_t ctl_id)
{
    memset(p, 0, sizeof *p);
    p->lower = lower;
    p->ctl_id = ctl_id;
    p->fd = -1;
    p->can.ops = &g_port_ops;
    p->can.ctx = p;
    return &p->can;
}

hal_can_t *fw_ls_port_init_fd(fw_ls_port_t *p, hal_can_t *lower, int fd, uint32_t ctl_id)
{
    fw_ls_port_init(p, lower, ctl_id);
#ifdef __linux__
    p->fd = fd;
#else
    (void)fd;
#endif
    return &p->can;
}

/* One frame read: held back (a control frame) or queued through the filters. */
static void take(fw_ls_port_t *p, const hal_can_frame_t *f)
{
    if (f->id == p->ctl_id && !(f->flags & HAL_CAN_EFF)) {
        p->ctl_frames++;
        if (p->n_held < FW_LS_PORT_HELD)
            p->held[p->n_held++] = *f;
        else
            p->overrun++;
        return;
    }
    if (!passes(p, f)) {
        p->filtered++;
        return;
    }
    if (p->count >= FW_LS_PORT_Q) {
        p->overrun++;
        return;
    }
    p->q[(p->head + p->count) % FW_LS_PORT_Q] = *f;
    p->count++;
}

static int pop_held(fw_ls_port_t *p, hal_can_frame_t *ctl)
{
    if (p->n_held == 0u)
        return 0;
    *ctl = p->held[0];
    memmove(&p->held[0], &p->held[1], sizeof p->held[0] * (p->n_held - 1u));
    p->n_held--;
    return 1;
}

#ifdef __linux__
#define BATCH 32
/* Every frame on the socket now, in batches of BATCH. */
static void pump_fd(fw_ls_port_t *p)
{
    struct can_frame fr[BATCH];
    struct iovec iov[BATCH];
    struct mmsghdr mh[BATCH];
    for (;;) {
        memset(mh, 0, sizeof mh);
        for (int i = 0; i < BATCH; i++) {
            iov[i].iov_base = &fr[i];
            iov[i].iov_len = sizeof fr[i];
            mh[i].msg_hdr.msg_iov = &iov[i];
            mh[i].msg_hdr.msg_iovlen = 1;
        }
        int n = recvmmsg(p->fd, mh, BATCH, MSG_DONTWAIT, NULL);
        if (n <= 0)
            return;
        for (int i = 0; i < n; i++) {
            const struct can_frame *c = &fr[i];
            if (mh[i].msg_len < sizeof *c || (c->can_id & CAN_ERR_FLAG) || c->can_dlc > 8u)
                continue; /* error frames: the lower port's business */
            hal_can_frame_t f;
            memset(&f, 0, sizeof f);
            f.flags = (uint8_t)(((c->can_id & CAN_EFF_FLAG) ? HAL_CAN_EFF : 0u) |
                                ((c->can_id & CAN_RTR_FLAG) ? HAL_CAN_RTR : 0u));
            f.id = c->can_id & ((c->can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
            f.dlc = c->can_dlc;
            memcpy(f.data, c->data, f.dlc);
            take(p, &f);
        }
        if (n < BATCH)
            return;
    }
}
#endif

int fw_ls_port_pump(fw_ls_port_t *p, hal_can_frame_t *ctl)
{
    if (pop_held(p, ctl))
        return 1;
#ifdef __linux__
    if (p->fd >= 0) {
        pump_fd(p);
        return pop_held(p, ctl);
    }
#endif
    hal_can_frame_t f;
    while (p->n_held == 0u && hal_can_recv(p->lower, &f) == 1)
        take(p, &f);
    return pop_held(p, ctl);
}

int fw_ls_port_flush(fw_ls_port_t *p)
{
    if (p->n_tx == 0u)
        return HAL_OK;
    int rc = HAL_OK;
#ifdef __linux__
    struct can_frame fr[FW_LS_PORT_TX];
    struct iovec iov[FW_LS_PORT_TX];
    struct mmsghdr mh[FW_LS_PORT_TX];
    memset(fr, 0, sizeof fr);
    memset(mh, 0, sizeof mh);
    for (unsigned i = 0; i < p->n_tx; i++) {
        const hal_can_frame_t *f = &p->tx[i];
        fr[i].can_id = f->id | ((f->flags & HAL_CAN_EFF) ? CAN_EFF_FLAG : 0u) |
                       ((f->flags & HAL_CAN_RTR) ? CAN_RTR_FLAG : 0u);
        fr[i].can_dlc = f->dlc;
        memcpy(fr[i].data, f->data, f->dlc);
        iov[i].iov_base = &fr[i];
        iov[i].iov_len = sizeof fr[i];
        mh[i].msg_hdr.msg_iov = &iov[i];
        mh[i].msg_hdr.msg_iovlen = 1;
    }
    unsigned sent = 0;
    while (sent < p->n_tx) {
        int n = sendmmsg(p->fd, &mh[sent], p->n_tx - sent, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            p->tx_failed += p->n_tx - sent;
            rc = HAL_EIO;
            break;
        }
        sent += (unsigned)n;
    }
#else
    p->tx_failed += p->n_tx;
    rc = HAL_EIO;
#endif
    p->n_tx = 0;
    return rc;
}
