/* qemu_bxcan_main.c: the bxCAN driver (hal/cortexm/bxcan.c) on QEMU mps2-an386 against a model
 * of the bxCAN register block (RM0090 section 32.9) held in RAM: the driver takes its base
 * address from its configuration, so it runs unchanged on the model. Run by test_target_bxcan
 * (label target); prints one line per check and "ALL PASS" or "FAILED n".
 *
 * The model acknowledges init/normal mode (MCR.INRQ -> MSR.INAK, from the SysTick interrupt,
 * so the driver's wait loops see it change), takes frames out of TX mailboxes (or holds them:
 * a busy bus), applies the acceptance filters from the filter registers (its own decoding of
 * FA1R/FS1R/FM1R/FiRx, independent of bxcan_calc.c), keeps a 3-deep RX FIFO 0 with overrun,
 * raises the FIFO 0 interrupt by calling the driver's ISR, and plays error states (LEC, EWGF,
 * EPVF, BOFF; leaving init mode after a bus-off recovers). Bits the hardware keeps read-only
 * are restored after the driver's writes (RAM has no read-only bits). */
#include <string.h>

#include "hal/cortexm/board/mps2_an386/mps2.h"
#include "hal/cortexm/bxcan.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/semihost.h"
#include "tests/target/qemu_harness.h"

/* ---- the model ---- */
static volatile uint32_t regs[0x320 / 4] __attribute__((aligned(16)));
#define R(off) regs[(off) / 4u]
#define MCR 0x000u
#define MSR 0x004u
#define TSR 0x008u
#define RF0R 0x00Cu
#define IER 0x014u
#define ESR 0x018u
#define BTR 0x01Cu
#define TIR(m) (0x180u + 0x10u * (m))
#define TDTR(m) (0x184u + 0x10u * (m))
#define TDLR(m) (0x188u + 0x10u * (m))
#define TDHR(m) (0x18Cu + 0x10u * (m))
#define RIR0 0x1B0u
#define RDTR0 0x1B4u
#define RDLR0 0x1B8u
#define RDHR0 0x1BCu
#define FMR 0x200u
#define FM1R 0x204u
#define FS1R 0x20Cu
#define FFA1R 0x214u
#define FA1R 0x21Cu
#define FR1(k) (0x240u + 8u * (k))
#define FR2(k) (0x244u + 8u * (k))

typedef struct {
    uint32_t r[4]; /* RIR, RDTR, RDLR, RDHR images */
} mframe_t;

static struct {
    volatile int ack;        /* 1: acknowledge INRQ changes (0: a dead controller) */
    int hold_tx;             /* 1: the bus is busy, mailboxes are not sent */
    mframe_t fifo[3];
    unsigned fifo_n;
    int fovr;                /* FOVR0 flag */
    uint32_t err;            /* ESR error bits the model plays (EWGF EPVF BOFF, TEC, REC) */
    int bus_off;
    uint32_t recovered;      /* bus-off recoveries (init mode left after a bus-off) */
    hal_can_frame_t sent[64];
    unsigned n_sent;
    uint32_t aborted;
} M;

/* INRQ -> INAK (the driver's wait loops spin while the SysTick interrupt calls this). */
static void model_handshake(void)
{
    if (!M.ack)
        return;
    uint32_t msr = R(MSR);
    int inrq = (R(MCR) & 1u) != 0;
    if (inrq)
        msr |= 1u;
    else if (msr & 1u) {
        msr &= ~1u;
        if (M.bus_off) { /* leaving init after a bus-off: 128 x 11 recessive bits, recovered */
            M.bus_off = 0;
            M.err = 0u;
            M.recovered++;
        }
    }
    R(MSR) = msr & ~2u; /* never asleep */
}

void SysTick_Handler(void)
{
    model_handshake();
}

static int filter_accepts(uint32_t rir)
{
    if (R(FMR) & 1u)
        return 0; /* filters in init mode: no reception */
    uint32_t n_can1 = (R(FMR) >> 8) & 0x3Fu;
    for (uint32_t k = 0; k < n_can1; k++) {
        if (!(R(FA1R) & (1u << k)) || (R(FFA1R) & (1u << k)))
            continue;              /* inactive, or assigned to FIFO 1 */
        int list = (R(FM1R) >> k) & 1u;
        if (R(FS1R) & (1u << k)) { /* 32-bit */
            uint32_t id = R(FR1(k)), mask = R(FR2(k));
            if (list ? (rir & ~1u) == (id & ~1u) || (rir & ~1u) == (mask & ~1u)
                     : ((rir ^ id) & mask & ~1u) == 0u)
                return 1;
        } else {                   /* two 16-bit: STID[15:5] RTR[4] IDE[3] EXID[17:15][2:0] */
            uint32_t r16 = ((rir >> 16) & 0xFFE0u) | ((rir & 2u) << 3) | ((rir & 4u) << 1) |
                           ((rir >> 18) & 7u);
            uint32_t a = R(FR1(k)), b = R(FR2(k));
            if (list) {
                if (r16 == (a & 0xFFFFu) || r16 == (a >> 16) || r16 == (b & 0xFFFFu) ||
                    r16 == (b >> 16))
                    return 1;
            } else if (((r16 ^ a) & (a >> 16) & 0xFFFFu) == 0u ||
                       ((r16 ^ b) & (b >> 16) & 0xFFFFu) == 0u) {
                return 1;
            }
        }
    }
    return 0;
}

/* RF0R as the hardware shows it, with bit 31 (reserved, never written by the driver) as a
 * marker: a driver write clears it. */
static void present(void)
{
    uint32_t rf = (uint32_t)M.fifo_n | (M.fifo_n == 3u ? 0x8u : 0u) | (M.fovr ? 0x10u : 0u);
    R(RF0R) = rf | 0x80000000u;
    if (M.fifo_n) {
        R(RIR0) = M.fifo[0].r[0];
        R(RDTR0) = M.fifo[0].r[1];
        R(RDLR0) = M.fifo[0].r[2];
        R(RDHR0) = M.fifo[0].r[3];
    }
}

/* The FIFO 0 interrupt: the driver's ISR while a frame is pending or FOVR is not acknowledged
 * (each write of RFOM0 releases a frame, each write of FOVR0 acknowledges the overrun). */
static void model_irq(hal_bxcan_t *d)
{
    for (unsigned guard = 0; guard < 16u; guard++) {
        int want = (M.fifo_n && (R(IER) & 2u)) || (M.fovr && (R(IER) & 8u));
        if (!want)
            return;
        present();
        hal_bxcan_rx_isr(d);
        uint32_t w = R(RF0R);
        if (!(w & 0x80000000u)) {
            if ((w & 0x20u) && M.fifo_n) {
                memmove(&M.fifo[0], &M.fifo[1], sizeof M.fifo[0] * 2u);
                M.fifo_n--;
            }
            if (w & 0x10u)
                M.fovr = 0;
        }
    }
}

/* A frame from the bus: filters, then the FIFO (full: overrun, frame lost), then the IRQ. */
static void model_rx(hal_bxcan_t *d, const hal_can_frame_t *f, int irq)
{
    uint32_t im[4];
    (void)hal_bxcan_mailbox_image(im, f);
    if (!filter_accepts(im[0]))
        return;
    if (M.fifo_n == 3u) {
        M.fovr = 1;
    } else {
        M.fifo[M.fifo_n].r[0] = im[0];
        M.fifo[M.fifo_n].r[1] = im[1];
        M.fifo[M.fifo_n].r[2] = im[2];
        M.fifo[M.fifo_n].r[3] = im[3];
        M.fifo_n++;
    }
    if (irq)
        model_irq(d);
}

/* TX mailboxes and the registers the hardware owns, after each driver call. */
static void model_step(void)
{
    model_handshake();
    uint32_t tsr = R(TSR);
    for (unsigned m = 0; m < 3u; m++) {
        uint32_t tir = R(TIR(m));
        if ((tsr & (0x80u << (8u * m))) && (tir & 1u)) { /* ABRQm */
            R(TIR(m)) = tir & ~1u;
            M.aborted++;
            continue;
        }
        if ((tir & 1u) && !M.hold_tx && !M.bus_off && M.n_sent < 64u) {
            uint32_t r[4] = { tir & ~1u, R(TDTR(m)), R(TDLR(m)), R(TDHR(m)) };
            hal_bxcan_fifo_frame(&M.sent[M.n_sent++], r);
            R(TIR(m)) = tir & ~1u;
        }
    }
    uint32_t out = 0u, code = 3u;
    for (unsigned m = 0; m < 3u; m++)
        if (!(R(TIR(m)) & 1u)) {
            out |= 0x04000000u << m; /* TMEm */
            if (code == 3u)
                code = m;
        }
    R(TSR) = out | ((code & 3u) << 24);
    /* ESR: error state is the model's; LEC is what the driver last wrote unless replayed */
    R(ESR) = (R(ESR) & 0x70u) | M.err | (M.bus_off ? 0x4u : 0u);
}

/* ---- the tests ---- */
static hal_bxcan_t d;

static hal_can_frame_t frame(uint32_t id, uint8_t dlc, uint8_t seed)
{
    hal_can_frame_t f = { .id = id, .dlc = dlc, .flags = 0 };
    for (unsigned i = 0; i < 8u; i++)
        f.data[i] = (uint8_t)(seed + 17u * i);
    return f;
}

static int same(const hal_can_frame_t *a, const hal_can_frame_t *b)
{
    return a->id == b->id && a->dlc == b->dlc && a->flags == b->flags &&
           memcmp(a->data, b->data, a->dlc) == 0;
}

int main(void)
{
    /* SysTick at 100 kHz plays the hardware's init handshake while the driver waits */
    (*(volatile uint32_t *)0xE000E014u) = DR_MPS2_SYSCLK_HZ / 100000u - 1u;
    (*(volatile uint32_t *)0xE000E018u) = 0u;
    (*(volatile uint32_t *)0xE000E010u) = 7u;

    memset((void *)regs, 0, sizeof regs);
    R(MSR) = 0x2u;       /* reset state: sleep */
    R(MCR) = 0x00010002u; /* DBF | SLEEP */
    R(FMR) = 0x2A1Cu;    /* reset: CAN2SB 14, FINIT */
    hal_bxcan_cfg_t cfg = { .base = (uint32_t)(uintptr_t)regs, .f_apb1_hz = 42000000u,
                            .bitrate_bps = 1000000u, .sample_permille = 875u, .loopback = 0u };

    /* a dead controller (no INAK): a clear error, not a hang */
    M.ack = 0;
    dr_qh_check(hal_bxcan_init(&d, &cfg) == HAL_EIO, "init without the INAK handshake is HAL_EIO",
                0);
    /* no bit timing for the clock */
    M.ack = 1;
    hal_bxcan_cfg_t bad = cfg;
    bad.f_apb1_hz = 1000000u;
    dr_qh_check(hal_bxcan_init(&d, &bad) == HAL_EINVAL, "init with a clock too slow is HAL_EINVAL",
                0);

    dr_qh_check(hal_bxcan_init(&d, &cfg) == HAL_OK, "init at 42 MHz, 1 Mbit/s", 0);
    model_step();
    dr_qh_check(R(BTR) == 0x001A0002u, "BTR = SJW 1, TS2 2, TS1 11, BRP 3 (value)", R(BTR));
    dr_qh_check((R(MCR) & 0x7Fu) == 0x04u, "MCR: normal mode, TXFP, no ABOM/NART/RFLM/SLEEP",
                R(MCR) & 0x7Fu);
    dr_qh_check((R(MSR) & 1u) == 0u, "MSR: left init mode", R(MSR));
    dr_qh_check(R(IER) == 0x0Au, "IER: FIFO 0 message pending and overrun interrupts", R(IER));
    dr_qh_check((R(FMR) & 1u) == 0u && ((R(FMR) >> 8) & 0x3Fu) == 14u,
                "FMR: CAN2SB 14, FINIT clear", R(FMR));
    dr_qh_check(R(FA1R) == 1u && (R(FS1R) & 1u) && R(FR1(0)) == 0u && R(FR2(0)) == 0u,
                "one 32-bit accept-all bank", R(FA1R));
    hal_can_t can = hal_bxcan_port(&d);
    dr_qh_check(hal_can_state(&can, 0) == HAL_CAN_ACTIVE, "state active", 0);

    /* filters: the board's set, through the registers, against the contract for every std id */
    const hal_can_filter_t fl[] = { { 0x000u, 0x7E0u }, { 0x020u, 0x7E0u }, { 0x221u, 0x7FFu } };
    dr_qh_check(hal_can_set_filters(&can, fl, 3u) == HAL_OK, "set three filters", 0);
    dr_qh_check(R(FA1R) == 3u && (R(FS1R) & 3u) == 0u && (R(FM1R) & 3u) == 0u,
                "two 16-bit mask-mode banks active", R(FA1R));
    unsigned wrong = 0, got_n = 0;
    for (uint32_t id = 0; id < 0x800u; id++) {
        hal_can_frame_t f = frame(id, 2, (uint8_t)id), g;
        model_rx(&d, &f, 1);
        int want = (id & 0x7E0u) == 0u || (id & 0x7E0u) == 0x020u || id == 0x221u;
        int got = hal_can_recv(&can, &g) == 1;
        if (got)
            got_n++;
        if (got != want || (got && !same(&f, &g)))
            wrong++;
    }
    dr_qh_check(wrong == 0u && got_n == 65u, "acceptance of all 2048 std ids matches the contract",
                got_n);
    hal_can_frame_t ext = frame(0x00000021u, 1, 1), g;
    ext.flags = HAL_CAN_EFF;
    model_rx(&d, &ext, 1);
    dr_qh_check(hal_can_recv(&can, &g) == 0, "an extended frame does not pass std filters", 0);
    dr_qh_check(hal_can_set_filters(&can, 0, 0u) == HAL_OK && R(FA1R) == 1u, "back to accept-all",
                0);

    /* receive: the ISR ring (32) overflows and counts; order is kept */
    for (unsigned i = 0; i < 40u; i++) {
        hal_can_frame_t f = frame(0x100u + i, 8, (uint8_t)i);
        model_rx(&d, &f, 1);
    }
    hal_can_stats_t s;
    (void)hal_can_state(&can, &s);
    dr_qh_check(s.rx_overrun == 8u, "ring overflow counted (frames lost)", s.rx_overrun);
    int in_order = 1;
    unsigned n = 0;
    while (hal_can_recv(&can, &g) == 1) {
        if (g.id != 0x100u + n || g.dlc != 8u || g.data[1] != (uint8_t)(n + 17u))
            in_order = 0;
        n++;
    }
    dr_qh_check(n == 32u && in_order, "32 frames received in order", n);
    /* hardware FIFO overrun: 5 frames while the interrupt is masked, then the interrupt */
    for (unsigned i = 0; i < 5u; i++) {
        hal_can_frame_t f = frame(0x300u + i, 1, (uint8_t)i);
        model_rx(&d, &f, 0);
    }
    model_irq(&d);
    (void)hal_can_state(&can, &s);
    n = 0;
    while (hal_can_recv(&can, &g) == 1)
        n++;
    dr_qh_check(n == 3u && s.rx_overrun == 9u && !M.fovr,
                "FIFO overrun: 3 kept, FOVR acknowledged and counted (total lost)", s.rx_overrun);

    /* transmit: three mailboxes while the bus is busy, then the software queue, then EAGAIN */
    M.hold_tx = 1;
    unsigned ok_n = 0, again = 0;
    for (unsigned i = 0; i < 3u + HAL_BXCAN_TX_RING + 2u; i++) {
        hal_can_frame_t f = frame(0x400u + i, (uint8_t)(i % 9u), (uint8_t)(3u * i));
        int rc = hal_can_send(&can, &f);
        model_step();
        if (rc == HAL_OK)
            ok_n++;
        else if (rc == HAL_EAGAIN)
            again++;
    }
    dr_qh_check(ok_n == 3u + HAL_BXCAN_TX_RING && again == 2u,
                "3 mailboxes + 16 queued accepted, the rest HAL_EAGAIN (accepted)", ok_n);
    dr_qh_check(M.n_sent == 0u, "nothing on a busy bus", M.n_sent);
    M.hold_tx = 0;
    for (unsigned i = 0; i < 12u; i++) {
        model_step();
        hal_can_poll(&can, 1000u);
        model_step();
    }
    in_order = M.n_sent == ok_n;
    for (unsigned i = 0; i < M.n_sent; i++) {
        hal_can_frame_t f = frame(0x400u + i, (uint8_t)(i % 9u), (uint8_t)(3u * i));
        if (!same(&f, &M.sent[i]))
            in_order = 0;
    }
    dr_qh_check(in_order, "every accepted frame sent once, in request order (frames)", M.n_sent);
    (void)hal_can_state(&can, &s);
    dr_qh_check(s.tx == ok_n && s.tx_dropped == 2u, "tx and tx_dropped counters", s.tx);
    hal_can_frame_t big = frame(0x800u, 1, 0);
    dr_qh_check(hal_can_send(&can, &big) == HAL_EINVAL, "an 11-bit id above 0x7FF is HAL_EINVAL",
                0);
    hal_can_frame_t x = frame(0x1ABCDEF0u, 4, 9);
    x.flags = HAL_CAN_EFF | HAL_CAN_RTR;
    M.n_sent = 0;
    dr_qh_check(hal_can_send(&can, &x) == HAL_OK, "extended remote frame sent", 0);
    model_step();
    dr_qh_check(M.n_sent == 1u && same(&x, &M.sent[0]), "its identifier, IDE and RTR on the bus",
                M.sent[0].id);

    /* errors: LEC counts error frames, EWGF/EPVF give the state */
    R(ESR) = (R(ESR) & ~0x70u) | (3u << 4); /* form error */
    hal_can_poll(&can, 2000u);
    model_step();
    (void)hal_can_state(&can, &s);
    dr_qh_check(s.err_frames == 1u && (R(ESR) & 0x70u) == 0x70u,
                "an error code counted, LEC reset to 7", s.err_frames);
    hal_can_poll(&can, 2100u);
    (void)hal_can_state(&can, &s);
    dr_qh_check(s.err_frames == 1u, "the same error not counted twice", s.err_frames);
    M.err = 0x1u | (100u << 16);
    model_step();
    dr_qh_check(hal_can_state(&can, 0) == HAL_CAN_WARNING, "EWGF: warning", 0);
    M.err = 0x3u | (130u << 16);
    model_step();
    dr_qh_check(hal_can_state(&can, 0) == HAL_CAN_PASSIVE, "EPVF: error passive", 0);

    /* bus-off: pending mailboxes aborted, queue dropped, sends refused, restart with back-off */
    M.err = 0x7u | (255u << 16);
    M.bus_off = 1;
    M.hold_tx = 1;
    for (unsigned i = 0; i < 5u; i++) {
        hal_can_frame_t f = frame(0x500u + i, 1, 0);
        (void)hal_can_send(&can, &f);
        model_step();
    }
    model_step();
    uint32_t dropped0 = (hal_can_state(&can, &s), s.tx_dropped);
    hal_can_poll(&can, 10000u);
    model_step();
    (void)hal_can_state(&can, &s);
    dr_qh_check(M.aborted == 3u, "bus-off aborts the three pending mailboxes", M.aborted);
    dr_qh_check(s.tx_dropped == dropped0 + 2u, "and drops the queued frames",
                s.tx_dropped - dropped0);
    dr_qh_check(hal_can_state(&can, 0) == HAL_CAN_BUS_OFF, "state bus-off", 0);
    hal_can_frame_t f1 = frame(0x600u, 1, 0);
    dr_qh_check(hal_can_send(&can, &f1) == HAL_ENETDOWN, "send while bus-off is HAL_ENETDOWN", 0);
    hal_can_poll(&can, 15000u);
    model_step();
    dr_qh_check(M.recovered == 0u, "no restart before the 10 ms back-off", 0);
    hal_can_poll(&can, 20001u);
    model_step();
    (void)hal_can_state(&can, &s);
    dr_qh_check(M.recovered == 1u && s.restarts == 1u, "restart after 10 ms (restarts)",
                s.restarts);
    dr_qh_check(hal_can_state(&can, 0) == HAL_CAN_ACTIVE, "active again", 0);
    M.hold_tx = 0;
    M.n_sent = 0;
    dr_qh_check(hal_can_send(&can, &f1) == HAL_OK, "send works again", 0);
    model_step();
    dr_qh_check(M.n_sent == 1u, "and reaches the bus", M.n_sent);
    /* a second bus-off right away: the back-off has doubled */
    M.err = 0x7u | (255u << 16);
    M.bus_off = 1;
    model_step();
    hal_can_poll(&can, 30000u);
    hal_can_poll(&can, 41000u);
    model_step();
    dr_qh_check(M.recovered == 1u, "no second restart before 20 ms", M.recovered);
    hal_can_poll(&can, 50001u);
    model_step();
    dr_qh_check(M.recovered == 2u, "second restart after 20 ms", M.recovered);

    dr_qh_finish();
}
