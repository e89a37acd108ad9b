/* bxcan_calc.c: bxCAN bit timing, filter layout and state decoding (pure, see bxcan_calc.h). */
#include "hal/cortexm/bxcan_calc.h"

#include <stddef.h>

#define BTR_SJW_SHIFT 24u
#define BTR_TS2_SHIFT 20u
#define BTR_TS1_SHIFT 16u
#define BTR_BRP_MASK 0x3FFu

#define F32_IDE 0x4u
#define F32_RTR 0x2u
#define F16_IDE 0x8u
#define F16_RTR 0x10u

#define ESR_EWGF 0x1u
#define ESR_EPVF 0x2u
#define ESR_BOFF 0x4u

/* bitrate = f / (brp (1 + ts1 + ts2)): over every exact (brp, tq) pick the sample point nearest
 * the target; on a tie, the most quanta per bit (finer resynchronisation). */
int hal_bxcan_timing(hal_bxcan_timing_t *out, uint32_t f_apb1_hz, uint32_t bitrate_bps,
                     uint16_t sample_permille)
{
    if (!out || f_apb1_hz == 0u || bitrate_bps == 0u)
        return HAL_EINVAL;
    if (sample_permille == 0u)
        sample_permille = 875u;
    if (sample_permille >= 1000u)
        return HAL_EINVAL;
    uint32_t best_err = UINT32_MAX, best_tq = 0u, best_ts1 = 0u, best_brp = 0u;
    for (uint32_t tq = 25u; tq >= 4u; tq--) {
        uint64_t per_bit = (uint64_t)bitrate_bps * tq;
        if (f_apb1_hz % per_bit != 0u)
            continue;
        uint64_t brp = f_apb1_hz / per_bit;
        if (brp < 1u || brp > 1024u)
            continue;
        for (uint32_t ts1 = 1u; ts1 <= 16u; ts1++) {
            if (ts1 + 2u > tq)
                break;
            uint32_t ts2 = tq - 1u - ts1;
            if (ts2 > 8u)
                continue;
            uint32_t sp = (1000u * (1u + ts1) + tq / 2u) / tq;
            uint32_t err = sp > sample_permille ? sp - sample_permille : sample_permille - sp;
            if (err < best_err) { /* strict: the larger tq seen first wins ties */
                best_err = err;
                best_tq = tq;
                best_ts1 = ts1;
                best_brp = (uint32_t)brp;
            }
        }
    }
    if (best_tq == 0u)
        return HAL_EINVAL;
    uint32_t ts2 = best_tq - 1u - best_ts1;
    uint32_t sjw = 1u; /* 1 tq: ST's and CANopen's usual choice at 1 Mbit/s */
    out->brp = (uint16_t)best_brp;
    out->ts1 = (uint8_t)best_ts1;
    out->ts2 = (uint8_t)ts2;
    out->sjw = (uint8_t)sjw;
    out->tq_per_bit = (uint8_t)best_tq;
    out->sample_permille = (uint16_t)((1000u * (1u + best_ts1) + best_tq / 2u) / best_tq);
    out->btr = ((sjw - 1u) << BTR_SJW_SHIFT) | ((ts2 - 1u) << BTR_TS2_SHIFT) |
               ((best_ts1 - 1u) << BTR_TS1_SHIFT) | ((best_brp - 1u) & BTR_BRP_MASK);
    return HAL_OK;
}

/* bitrate = f / ((BRP + 1) (3 + TS1 + TS2)) with the register's minus-one fields. */
uint32_t hal_bxcan_btr_bitrate(uint32_t btr, uint32_t f_apb1_hz)
{
    uint32_t brp = (btr & BTR_BRP_MASK) + 1u;
    uint32_t ts1 = ((btr >> BTR_TS1_SHIFT) & 0xFu) + 1u;
    uint32_t ts2 = ((btr >> BTR_TS2_SHIFT) & 0x7u) + 1u;
    return f_apb1_hz / (brp * (1u + ts1 + ts2));
}

static int is_std(const hal_can_filter_t *f)
{
    return f->id <= 0x7FFu && f->mask <= 0x7FFu;
}

/* 16-bit mask filter half: mask << 16 | id, STID at [15:5], IDE compared (must be 0). */
static uint32_t half16(const hal_can_filter_t *f)
{
    uint32_t id = (f->id & 0x7FFu) << 5;
    uint32_t mask = ((f->mask & 0x7FFu) << 5) | F16_IDE;
    return (mask << 16) | (id & ~(uint32_t)F16_IDE);
}

/* Std filters two per 16-bit bank, extended ones one per 32-bit bank (see header). */
int hal_bxcan_filter_layout(hal_bxcan_bank_t *banks, unsigned max_banks,
                            const hal_can_filter_t *filters, unsigned n)
{
    if (!banks || max_banks == 0u || max_banks > HAL_BXCAN_MAX_BANKS)
        return HAL_EINVAL;
    if (n == 0u) {
        banks[0].fr1 = 0u;
        banks[0].fr2 = 0u;
        banks[0].scale32 = 1u;
        banks[0].fifo = 0u;
        return 1;
    }
    if (!filters)
        return HAL_EINVAL;
    unsigned n_std = 0u, n_ext = 0u;
    for (unsigned i = 0; i < n; i++) {
        if (is_std(&filters[i]))
            n_std++;
        else if (filters[i].id > 0x1FFFFFFFu || filters[i].mask > 0x1FFFFFFFu)
            return HAL_EINVAL;
        else
            n_ext++;
    }
    unsigned need = (n_std + 1u) / 2u + n_ext;
    if (need > max_banks)
        return HAL_EINVAL;
    unsigned b = 0u;
    int open16 = -1; /* index of a 16-bit bank with its second half still free */
    for (unsigned i = 0; i < n; i++) {
        const hal_can_filter_t *f = &filters[i];
        if (is_std(f)) {
            if (open16 >= 0) {
                banks[open16].fr2 = half16(f);
                open16 = -1;
            } else {
                banks[b].fr1 = half16(f);
                banks[b].fr2 = banks[b].fr1;
                banks[b].scale32 = 0u;
                banks[b].fifo = 0u;
                open16 = (int)b;
                b++;
            }
        } else {
            banks[b].fr1 = (f->id << 3) | F32_IDE;
            banks[b].fr2 = (f->mask << 3) | F32_IDE;
            banks[b].scale32 = 1u;
            banks[b].fifo = 0u;
            b++;
        }
    }
    return (int)b;
}

/* Hardware's mask-mode test: (frame ^ id) & mask == 0 on the register images. */
int hal_bxcan_filter_match(const hal_bxcan_bank_t *banks, unsigned n_banks, uint32_t id, int ext,
                           int rtr)
{
    uint32_t r32 = ext ? ((id & 0x1FFFFFFFu) << 3) | F32_IDE : (id & 0x7FFu) << 21;
    if (rtr)
        r32 |= F32_RTR;
    /* 16-bit image: STID[10:0] RTR IDE EXID[17:15] */
    uint32_t r16 = ((r32 >> 16) & 0xFFE0u) | (rtr ? F16_RTR : 0u) | (ext ? F16_IDE : 0u) |
                   ((r32 >> 18) & 0x7u);
    for (unsigned b = 0; b < n_banks; b++) {
        const hal_bxcan_bank_t *k = &banks[b];
        if (k->scale32) {
            if (((r32 ^ k->fr1) & k->fr2) == 0u)
                return 1;
        } else {
            uint32_t halves[2] = { k->fr1, k->fr2 };
            for (unsigned h = 0; h < 2u; h++) {
                uint32_t fid = halves[h] & 0xFFFFu, fmask = halves[h] >> 16;
                if (((r16 ^ fid) & fmask) == 0u)
                    return 1;
            }
        }
    }
    return 0;
}

/* STID << 21 or EXID << 3 | IDE, RTR; DLC; data little-endian in two words. */
int hal_bxcan_mailbox_image(uint32_t r[4], const hal_can_frame_t *f)
{
    int ext = (f->flags & HAL_CAN_EFF) != 0u;
    if (f->dlc > 8u || f->id > (ext ? 0x1FFFFFFFu : 0x7FFu))
        return HAL_EINVAL;
    r[0] = ext ? (f->id << 3) | F32_IDE : f->id << 21;
    if (f->flags & HAL_CAN_RTR)
        r[0] |= F32_RTR;
    r[1] = f->dlc;
    r[2] = (uint32_t)f->data[0] | (uint32_t)f->data[1] << 8 | (uint32_t)f->data[2] << 16 |
           (uint32_t)f->data[3] << 24;
    r[3] = (uint32_t)f->data[4] | (uint32_t)f->data[5] << 8 | (uint32_t)f->data[6] << 16 |
           (uint32_t)f->data[7] << 24;
    return HAL_OK;
}

void hal_bxcan_fifo_frame(hal_can_frame_t *f, const uint32_t r[4])
{
    f->flags = 0u;
    if (r[0] & F32_IDE) {
        f->id = r[0] >> 3;
        f->flags |= HAL_CAN_EFF;
    } else {
        f->id = r[0] >> 21;
    }
    if (r[0] & F32_RTR)
        f->flags |= HAL_CAN_RTR;
    uint32_t dlc = r[1] & 0xFu;
    f->dlc = (uint8_t)(dlc > 8u ? 8u : dlc);
    for (unsigned i = 0; i < 4u; i++) {
        f->data[i] = (uint8_t)(r[2] >> (8u * i));
        f->data[4u + i] = (uint8_t)(r[3] >> (8u * i));
    }
}

/* wait = min(base * 2^attempt, max). */
uint32_t hal_bxcan_backoff_us(uint32_t attempt, uint32_t base_us, uint32_t max_us)
{
    uint64_t w = base_us;
    for (uint32_t i = 0; i < attempt && w < max_us; i++)
        w *= 2u;
    return w > max_us ? max_us : (uint32_t)w;
}

/* BOFF > EPVF > EWGF > active. */
hal_can_state_t hal_bxcan_state_from_esr(uint32_t esr)
{
    if (esr & ESR_BOFF)
        return HAL_CAN_BUS_OFF;
    if (esr & ESR_EPVF)
        return HAL_CAN_PASSIVE;
    if (esr & ESR_EWGF)
        return HAL_CAN_WARNING;
    return HAL_CAN_ACTIVE;
}
