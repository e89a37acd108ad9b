/* test_bxcan_calc.c (label unit): the pure parts of the bxCAN driver (hal/cortexm/bxcan_calc.c)
 * on the host: bit timing, filter layout (against the contract's (id & mask) == (f.id & mask)
 * rule, through a model of the hardware's matching), back-off and state decoding. */
#include <stdio.h>
#include <string.h>

#include "hal/cortexm/bxcan_calc.h"
#include "tests/testlib.h"

/* The contract's rule for a frame id against n filters (n == 0 accepts all); std frames only
 * pass std filters, extended frames only extended ones (bxcan_calc.h). */
static int contract_match(const hal_can_filter_t *f, unsigned n, uint32_t id, int ext)
{
    if (n == 0)
        return 1;
    for (unsigned i = 0; i < n; i++) {
        int std = f[i].id <= 0x7FFu && f[i].mask <= 0x7FFu;
        if (std == !ext && (id & f[i].mask) == (f[i].id & f[i].mask))
            return 1;
    }
    return 0;
}

static void test_timing(void)
{
    hal_bxcan_timing_t t;
    /* the reference board: APB1 42 MHz, 1 Mbit/s -> 3 x 14 tq, 85.7 % */
    CHECK_EQ(hal_bxcan_timing(&t, 42000000u, 1000000u, 875u), HAL_OK);
    CHECK_EQ(t.brp, 3);
    CHECK_EQ(t.tq_per_bit, 14);
    CHECK_EQ(t.ts1, 11);
    CHECK_EQ(t.ts2, 2);
    CHECK_EQ(t.sjw, 1);
    CHECK_EQ(t.sample_permille, 857);
    /* register encoding: SJW-1 [25:24], TS2-1 [22:20], TS1-1 [19:16], BRP-1 [9:0] */
    CHECK_EQ(t.btr, (0u << 24) | (1u << 20) | (10u << 16) | 2u);
    CHECK_EQ(hal_bxcan_btr_bitrate(t.btr, 42000000u), 1000000u);

    /* every solution: exact bit rate, legal fields, sample point within 1/tq of the target */
    static const uint32_t clocks[] = { 42000000u, 45000000u, 36000000u, 30000000u, 16000000u,
                                       8000000u,  24000000u, 48000000u, 50000000u };
    static const uint32_t rates[] = { 1000000u, 500000u, 250000u, 125000u, 100000u, 50000u,
                                      20000u,   10000u,  800000u };
    unsigned solved = 0;
    for (unsigned c = 0; c < sizeof clocks / sizeof clocks[0]; c++)
        for (unsigned r = 0; r < sizeof rates / sizeof rates[0]; r++) {
            if (hal_bxcan_timing(&t, clocks[c], rates[r], 0u) != HAL_OK)
                continue;
            solved++;
            CHECK(t.brp >= 1 && t.brp <= 1024);
            CHECK(t.ts1 >= 1 && t.ts1 <= 16);
            CHECK(t.ts2 >= 1 && t.ts2 <= 8);
            CHECK(t.sjw >= 1 && t.sjw <= t.ts2);
            CHECK_EQ(t.tq_per_bit, 1 + t.ts1 + t.ts2);
            CHECK_EQ((uint64_t)t.brp * t.tq_per_bit * rates[r], clocks[c]);
            CHECK_EQ(hal_bxcan_btr_bitrate(t.btr, clocks[c]), rates[r]);
            int err = (int)t.sample_permille - 875;
            CHECK(err <= 1000 / t.tq_per_bit && err >= -(1000 / t.tq_per_bit));
        }
    CHECK(solved >= 60u);
    /* 1 Mbit/s from 42 MHz at other sample points */
    CHECK_EQ(hal_bxcan_timing(&t, 42000000u, 1000000u, 750u), HAL_OK);
    CHECK_EQ(t.sample_permille, 762); /* 16/21 (2 x 21 tq) beats 11/14 = 786 */
    CHECK_EQ(t.tq_per_bit, 21);
    CHECK_EQ(t.brp, 2);
    /* impossible or bad requests */
    CHECK_EQ(hal_bxcan_timing(&t, 42000000u, 0u, 875u), HAL_EINVAL);
    CHECK_EQ(hal_bxcan_timing(&t, 0u, 1000000u, 875u), HAL_EINVAL);
    CHECK_EQ(hal_bxcan_timing(&t, 42000000u, 1000000u, 1000u), HAL_EINVAL);
    CHECK_EQ(hal_bxcan_timing(&t, 42000001u, 1000000u, 875u), HAL_EINVAL); /* prime-ish clock */
    CHECK_EQ(hal_bxcan_timing(&t, 3000000u, 1000000u, 875u), HAL_EINVAL);  /* 3 tq: too few */
    CHECK_EQ(hal_bxcan_timing(&t, 42000000u, 1000u, 875u), HAL_EINVAL);     /* BRP > 1024 */
    CHECK_EQ(hal_bxcan_timing(NULL, 42000000u, 1000000u, 875u), HAL_EINVAL);
}

static void check_layout(const hal_can_filter_t *f, unsigned n, unsigned want_banks)
{
    hal_bxcan_bank_t banks[HAL_BXCAN_MAX_BANKS];
    int nb = hal_bxcan_filter_layout(banks, 14u, f, n);
    CHECK_EQ(nb, (int)want_banks);
    if (nb <= 0)
        return;
    unsigned bad = 0;
    for (uint32_t id = 0; id <= 0x7FFu; id++)
        for (int rtr = 0; rtr < 2; rtr++)
            if (hal_bxcan_filter_match(banks, (unsigned)nb, id, 0, rtr) !=
                contract_match(f, n, id, 0))
                bad++;
    /* extended ids: a spread of 29-bit values */
    for (uint32_t k = 0; k < 20000u; k++) {
        uint32_t id = (k * 2654435761u) & 0x1FFFFFFFu;
        if (k < 64u)
            id = k | (k << 20);
        if (hal_bxcan_filter_match(banks, (unsigned)nb, id, 1, 0) != contract_match(f, n, id, 1))
            bad++;
    }
    CHECK_EQ(bad, 0);
}

static void test_filters(void)
{
    /* n == 0: accept everything, one 32-bit bank with mask 0 */
    check_layout(NULL, 0u, 1u);
    /* devreach's usual set: driver nodes 0 and 1 (id >> 5), the head node 0x11 (0x220..0x23F) */
    const hal_can_filter_t usual[] = {
        { 0x000u, 0x7E0u }, { 0x020u, 0x7E0u }, { 0x220u, 0x7E0u } };
    check_layout(usual, 3u, 2u);
    /* one exact id; an odd number; a mix with extended filters */
    const hal_can_filter_t one[] = { { 0x123u, 0x7FFu } };
    check_layout(one, 1u, 1u);
    const hal_can_filter_t mix[] = { { 0x1ABCDE0u, 0x1FFFFF0u }, { 0x100u, 0x700u },
                                     { 0x00000005u, 0x1FFFFFFFu | 0x800u }, { 0x7FFu, 0x7FFu },
                                     { 0x055u, 0x0F0u } };
    check_layout(mix, 5u, 4u);
    /* 28 std filters fit CAN1's 14 banks; 29 do not; 14 extended fit, 15 do not */
    hal_can_filter_t many[30];
    for (unsigned i = 0; i < 30u; i++)
        many[i] = (hal_can_filter_t){ (uint32_t)(i * 37u) & 0x7FFu, 0x7FFu };
    check_layout(many, 28u, 14u);
    hal_bxcan_bank_t banks[HAL_BXCAN_MAX_BANKS];
    CHECK_EQ(hal_bxcan_filter_layout(banks, 14u, many, 29u), HAL_EINVAL);
    for (unsigned i = 0; i < 30u; i++)
        many[i] = (hal_can_filter_t){ 0x10000u + i, 0x1FFFFFFFu };
    check_layout(many, 14u, 14u);
    CHECK_EQ(hal_bxcan_filter_layout(banks, 14u, many, 15u), HAL_EINVAL);
    /* bad arguments */
    const hal_can_filter_t wide[] = { { 0x20000000u, 0x1u } };
    CHECK_EQ(hal_bxcan_filter_layout(banks, 14u, wide, 1u), HAL_EINVAL);
    CHECK_EQ(hal_bxcan_filter_layout(banks, 14u, NULL, 2u), HAL_EINVAL);
    CHECK_EQ(hal_bxcan_filter_layout(banks, 0u, usual, 3u), HAL_EINVAL);
    CHECK_EQ(hal_bxcan_filter_layout(NULL, 14u, usual, 3u), HAL_EINVAL);
    /* register images of one std filter: 16-bit mask mode, mask<<16 | id, STID at [15:5] */
    CHECK_EQ(hal_bxcan_filter_layout(banks, 14u, one, 1u), 1);
    CHECK_EQ(banks[0].scale32, 0);
    CHECK_EQ(banks[0].fr1, ((0x7FFu << 5 | 0x8u) << 16) | (0x123u << 5));
}

static void test_backoff_state(void)
{
    CHECK_EQ(hal_bxcan_backoff_us(0, 10000u, 1000000u), 10000u);
    CHECK_EQ(hal_bxcan_backoff_us(1, 10000u, 1000000u), 20000u);
    CHECK_EQ(hal_bxcan_backoff_us(6, 10000u, 1000000u), 640000u);
    CHECK_EQ(hal_bxcan_backoff_us(7, 10000u, 1000000u), 1000000u);
    CHECK_EQ(hal_bxcan_backoff_us(4000000000u, 10000u, 1000000u), 1000000u);
    CHECK_EQ(hal_bxcan_state_from_esr(0u), HAL_CAN_ACTIVE);
    CHECK_EQ(hal_bxcan_state_from_esr(0x1u), HAL_CAN_WARNING);
    CHECK_EQ(hal_bxcan_state_from_esr(0x3u), HAL_CAN_PASSIVE);
    CHECK_EQ(hal_bxcan_state_from_esr(0x7u | (255u << 16)), HAL_CAN_BUS_OFF);
    CHECK_EQ(hal_bxcan_state_from_esr(0x70u | (96u << 16)), HAL_CAN_ACTIVE); /* LEC, TEC only */
}

static void test_mailbox(void)
{
    uint32_t r[4];
    hal_can_frame_t f = { .id = 0x221, .dlc = 8, .flags = 0,
                          .data = { 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88 } };
    CHECK_EQ(hal_bxcan_mailbox_image(r, &f), HAL_OK);
    CHECK_EQ(r[0], 0x221u << 21); /* STID[31:21], IDE 0, RTR 0, TXRQ left to the driver */
    CHECK_EQ(r[1], 8);
    CHECK_EQ(r[2], 0x44332211u);
    CHECK_EQ(r[3], 0x88776655u);
    f.id = 0x1ABCDEF1u;
    f.flags = HAL_CAN_EFF | HAL_CAN_RTR;
    f.dlc = 0;
    CHECK_EQ(hal_bxcan_mailbox_image(r, &f), HAL_OK);
    CHECK_EQ(r[0], (0x1ABCDEF1u << 3) | 0x4u | 0x2u);
    /* every kind of frame survives the mailbox -> FIFO register images */
    for (uint32_t k = 0; k < 4000u; k++) {
        hal_can_frame_t a = { 0 }, b;
        a.flags = (uint8_t)((k & 1u) ? HAL_CAN_EFF : 0u) | (uint8_t)((k & 2u) ? HAL_CAN_RTR : 0u);
        a.id = (k * 2654435761u) & ((a.flags & HAL_CAN_EFF) ? 0x1FFFFFFFu : 0x7FFu);
        a.dlc = (uint8_t)(k % 9u);
        for (unsigned i = 0; i < 8u; i++)
            a.data[i] = (uint8_t)(k * 31u + i * 7u);
        CHECK_EQ(hal_bxcan_mailbox_image(r, &a), HAL_OK);
        hal_bxcan_fifo_frame(&b, r);
        if (b.id != a.id || b.flags != a.flags || b.dlc != a.dlc ||
            memcmp(a.data, b.data, 8) != 0)
            CHECK(0);
    }
    /* refused: DLC 9, an 11-bit frame with a 12-bit id, a 30-bit extended id */
    f = (hal_can_frame_t){ .id = 1, .dlc = 9 };
    CHECK_EQ(hal_bxcan_mailbox_image(r, &f), HAL_EINVAL);
    f = (hal_can_frame_t){ .id = 0x800, .dlc = 1 };
    CHECK_EQ(hal_bxcan_mailbox_image(r, &f), HAL_EINVAL);
    f = (hal_can_frame_t){ .id = 0x20000000u, .dlc = 1, .flags = HAL_CAN_EFF };
    CHECK_EQ(hal_bxcan_mailbox_image(r, &f), HAL_EINVAL);
    /* a DLC field of 15 in the FIFO reads as 8 bytes */
    uint32_t rx[4] = { 0x123u << 21, 15u, 1u, 2u };
    hal_can_frame_t g;
    hal_bxcan_fifo_frame(&g, rx);
    CHECK_EQ(g.dlc, 8);
    CHECK_EQ(g.id, 0x123);
    CHECK_EQ(g.data[4], 2);
}

int main(void)
{
    test_mailbox();
    test_timing();
    test_filters();
    test_backoff_state();
    return dr_test_end();
}
