/* bxcan.c: STM32F4 bxCAN driver (register level), see bxcan.h. */
#include "hal/cortexm/bxcan.h"

#include "hal/cortexm/stm32f4_regs.h"

#define WAIT_LOOPS 200000u
#define BTR_LBKM 0x40000000u
#define BTR_SILM 0x80000000u
#define BACKOFF_BASE_US 10000u
#define BACKOFF_MAX_US 1000000u

static int wait_msr(uint32_t base, uint32_t bit, uint32_t want)
{
    for (uint32_t i = 0; i < WAIT_LOOPS; i++)
        if ((CAN_MSR(base) & bit) == want)
            return HAL_OK;
    return HAL_EIO;
}

static int enter_init(uint32_t base)
{
    CAN_MCR(base) = (CAN_MCR(base) & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    return wait_msr(base, CAN_MSR_INAK, CAN_MSR_INAK);
}

static int leave_init(uint32_t base)
{
    CAN_MCR(base) &= ~CAN_MCR_INRQ;
    return wait_msr(base, CAN_MSR_INAK, 0u);
}

static void write_banks(uint32_t base, const hal_bxcan_bank_t *banks, unsigned n)
{
    CAN_FMR(base) |= CAN_FMR_FINIT;
    CAN_FMR(base) = (CAN_FMR(base) & ~(0x3Fu << 8)) | (HAL_BXCAN_CAN1_BANKS << 8) | CAN_FMR_FINIT;
    CAN_FA1R(base) &= ~((1u << HAL_BXCAN_CAN1_BANKS) - 1u);
    for (unsigned k = 0; k < n; k++) {
        uint32_t bit = 1u << k;
        CAN_FM1R(base) &= ~bit; /* mask mode */
        if (banks[k].scale32)
            CAN_FS1R(base) |= bit;
        else
            CAN_FS1R(base) &= ~bit;
        CAN_FFA1R(base) &= ~bit; /* FIFO 0 */
        CAN_FR1(base, k) = banks[k].fr1;
        CAN_FR2(base, k) = banks[k].fr2;
        CAN_FA1R(base) |= bit;
    }
    CAN_FMR(base) &= ~CAN_FMR_FINIT;
}

/* Bit timing (Eq.: bitrate = f_apb1 / (brp (1 + ts1 + ts2))), init mode, filters, normal mode. */
int hal_bxcan_init(hal_bxcan_t *d, const hal_bxcan_cfg_t *cfg)
{
    *d = (hal_bxcan_t){ 0 };
    d->cfg = *cfg;
    if (d->cfg.bitrate_bps == 0u)
        d->cfg.bitrate_bps = 1000000u;
    int rc = hal_bxcan_timing(&d->timing, cfg->f_apb1_hz, d->cfg.bitrate_bps, cfg->sample_permille);
    if (rc != HAL_OK)
        return rc;
    uint32_t base = cfg->base;
    if (enter_init(base) != HAL_OK)
        return HAL_EIO;
    /* no automatic bus-off recovery (poll() does it with back-off), FIFO-ordered TX,
     * automatic retransmission on (NART = 0), FIFO 0 not locked (newest overwrites: counted). */
    CAN_MCR(base) = (CAN_MCR(base) & ~(CAN_MCR_ABOM | 0x3Cu)) | CAN_MCR_TXFP | CAN_MCR_INRQ;
    CAN_BTR(base) = d->timing.btr | (cfg->loopback ? (BTR_LBKM | BTR_SILM) : 0u);
    hal_bxcan_bank_t bank;
    (void)hal_bxcan_filter_layout(&bank, 1u, 0, 0u);
    write_banks(base, &bank, 1u);
    CAN_IER(base) = CAN_IER_FMPIE0 | CAN_IER_FOVIE0;
    if (leave_init(base) != HAL_OK)
        return HAL_EIO;
    d->up = 1u;
    return HAL_OK;
}

static int mailbox_write(uint32_t base, const hal_can_frame_t *f)
{
    /* an empty mailbox: TMEm set and TXRQ clear (TXRQ reads 1 until the request is done, so a
     * mailbox just written is never taken again, whatever order TSR is read in). With TXFP
     * the controller sends in request order whichever mailboxes are used. */
    uint32_t tsr = CAN_TSR(base), m = 3u;
    for (uint32_t i = 0; i < 3u && m == 3u; i++)
        if ((tsr & (CAN_TSR_TME0 << i)) && !(CAN_TIR(base, i) & CAN_TIR_TXRQ))
            m = i;
    if (m == 3u)
        return HAL_EAGAIN;
    uint32_t r[4];
    if (hal_bxcan_mailbox_image(r, f) != HAL_OK)
        return HAL_EINVAL;
    CAN_TDTR(base, m) = r[1];
    CAN_TDLR(base, m) = r[2];
    CAN_TDHR(base, m) = r[3];
    CAN_TIR(base, m) = r[0] | CAN_TIR_TXRQ;
    return HAL_OK;
}

static int bx_send(void *ctx, const hal_can_frame_t *f)
{
    hal_bxcan_t *d = ctx;
    if (!f || f->dlc > 8u || ((f->flags & HAL_CAN_EFF) ? f->id > 0x1FFFFFFFu : f->id > 0x7FFu))
        return HAL_EINVAL;
    if (!d->up || d->bus_off) {
        d->stats.tx_dropped++;
        return HAL_ENETDOWN;
    }
    /* keep request order: the mailboxes only when nothing is queued in software */
    if (d->tx_head == d->tx_tail && mailbox_write(d->cfg.base, f) == HAL_OK) {
        d->stats.tx++;
        return HAL_OK;
    }
    if (d->tx_head - d->tx_tail >= HAL_BXCAN_TX_RING) {
        d->stats.tx_dropped++;
        return HAL_EAGAIN;
    }
    d->tx[d->tx_head % HAL_BXCAN_TX_RING] = *f;
    d->tx_head++;
    return HAL_OK;
}

static int bx_recv(void *ctx, hal_can_frame_t *f)
{
    hal_bxcan_t *d = ctx;
    if (!d->up)
        return HAL_ENETDOWN;
    uint32_t tail = d->rx_tail;
    if (tail == d->rx_head)
        return 0;
    *f = d->rx[tail % HAL_BXCAN_RX_RING];
    d->rx_tail = tail + 1u;
    d->stats.rx++;
    return 1;
}

/* ISR: drain the hardware FIFO into the ring (full ring: frame dropped and counted). */
void hal_bxcan_rx_isr(hal_bxcan_t *d)
{
    uint32_t base = d->cfg.base;
    if (CAN_RF0R(base) & CAN_RF0R_FOVR) {
        d->rx_overrun_isr++;
        CAN_RF0R(base) = CAN_RF0R_FOVR;
    }
    while (CAN_RF0R(base) & CAN_RF0R_FMP_MASK) {
        uint32_t r[4] = { CAN_RIR(base, 0), CAN_RDTR(base, 0), CAN_RDLR(base, 0),
                          CAN_RDHR(base, 0) };
        CAN_RF0R(base) = CAN_RF0R_RFOM;
        uint32_t head = d->rx_head;
        if (head - d->rx_tail >= HAL_BXCAN_RX_RING) {
            d->rx_overrun_isr++;
            continue;
        }
        hal_bxcan_fifo_frame(&d->rx[head % HAL_BXCAN_RX_RING], r);
        d->rx_head = head + 1u;
    }
}

static int bx_set_filters(void *ctx, const hal_can_filter_t *filters, unsigned n)
{
    hal_bxcan_t *d = ctx;
    hal_bxcan_bank_t banks[HAL_BXCAN_CAN1_BANKS];
    int nb = hal_bxcan_filter_layout(banks, HAL_BXCAN_CAN1_BANKS, filters, n);
    if (nb < 0)
        return nb;
    write_banks(d->cfg.base, banks, (unsigned)nb);
    return HAL_OK;
}

static hal_can_state_t bx_state(void *ctx, hal_can_stats_t *stats)
{
    hal_bxcan_t *d = ctx;
    if (stats) {
        *stats = d->stats;
        stats->rx_overrun += d->rx_overrun_isr;
    }
    if (!d->up)
        return HAL_CAN_DOWN;
    return hal_bxcan_state_from_esr(CAN_ESR(d->cfg.base));
}

/* Bus-off recovery with back-off; drain the software TX ring into free mailboxes. */
static void bx_poll(void *ctx, dr_us_t now_us)
{
    hal_bxcan_t *d = ctx;
    if (!d->up)
        return;
    uint32_t base = d->cfg.base;
    uint32_t esr = CAN_ESR(base);
    uint32_t lec = esr & CAN_ESR_LEC_MASK;
    if (lec != 0u && lec != CAN_ESR_LEC_MASK) {
        /* a new error since the last poll; 0b111 is "set by software", never by hardware */
        d->stats.err_frames++;
        CAN_ESR(base) = CAN_ESR_LEC_MASK;
    }
    if (hal_bxcan_state_from_esr(esr) == HAL_CAN_BUS_OFF && !d->bus_off) {
        d->bus_off = 1u;
        d->bus_off_since = now_us;
        CAN_TSR(base) = CAN_TSR_ABRQ(0) | CAN_TSR_ABRQ(1) | CAN_TSR_ABRQ(2);
        d->stats.tx_dropped += d->tx_head - d->tx_tail;
        d->tx_tail = d->tx_head;
    }
    if (d->bus_off) {
        uint32_t wait = hal_bxcan_backoff_us(d->restart_attempt, BACKOFF_BASE_US, BACKOFF_MAX_US);
        if (dr_us_elapsed(now_us, d->bus_off_since) < wait)
            return;
        /* INRQ then back to normal: the controller rejoins after 128 x 11 recessive bits */
        if (enter_init(base) == HAL_OK && leave_init(base) == HAL_OK) {
            d->stats.restarts++;
            d->bus_off = 0u;
            if (d->restart_attempt < 16u)
                d->restart_attempt++;
        } else {
            d->bus_off_since = now_us;
        }
        return;
    }
    if (hal_bxcan_state_from_esr(esr) == HAL_CAN_ACTIVE)
        d->restart_attempt = 0u;
    while (d->tx_head != d->tx_tail &&
           mailbox_write(base, &d->tx[d->tx_tail % HAL_BXCAN_TX_RING]) == HAL_OK) {
        d->tx_tail++;
        d->stats.tx++;
    }
}

const hal_can_ops_t hal_bxcan_ops = {
    .send = bx_send,
    .recv = bx_recv,
    .set_filters = bx_set_filters,
    .state = bx_state,
    .poll = bx_poll,
};

hal_can_t hal_bxcan_port(hal_bxcan_t *d)
{
    return (hal_can_t){ .ops = &hal_bxcan_ops, .ctx = d };
}
