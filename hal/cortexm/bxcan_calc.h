/* bxcan_calc.h: the pure parts of the STM32 bxCAN driver (no register access, host-testable).
 *
 * Bit timing: one bit = 1 (sync) + TS1 + TS2 time quanta, tq = BRP / f_APB1, so
 *   bitrate = f_APB1 / (BRP * (1 + TS1 + TS2)),  sample point = (1 + TS1) / (1 + TS1 + TS2).
 * bxCAN limits (RM0090 section 32.7.7, CAN_BTR): BRP 1..1024, TS1 1..16, TS2 1..8, SJW 1..4
 * (SJW <= TS2). hal_bxcan_timing() finds, among the exact solutions, the one whose sample
 * point is nearest the one asked for (87.5 % by CiA 301's recommendation; the most quanta per
 * bit on a tie). 42 MHz, 1 Mbit/s: BRP 3, 14 tq (TS1 11, TS2 2), sample point 85.7 %.
 *
 * Filters: the HAL contract's filter is "(frame.id & mask) == (id & mask)". bxCAN has filter
 * banks (28 shared by CAN1/CAN2; CAN1 owns [0, CAN2SB)), each either one 32-bit mask filter
 * (FR1 = identifier, FR2 = mask; STID[31:21] EXID[20:3] IDE[2] RTR[1]) or two 16-bit mask
 * filters (STID[15:5] RTR[4] IDE[3] EXID[17:15][2:0]; FRx = mask << 16 | id).
 * hal_bxcan_filter_layout() puts two standard-id filters in each 16-bit bank and one
 * extended-id filter in each 32-bit bank; IDE is always compared, RTR never.
 * A filter whose id and mask both fit in 11 bits is a standard-id filter; otherwise it is an
 * extended-id filter (29 bits). */
#ifndef HAL_BXCAN_CALC_H
#define HAL_BXCAN_CALC_H

#include <stdint.h>

#include "hal/can.h"

/* Maximum filter banks one bxCAN controller may own (CAN1 with CAN2SB = 28). */
#define HAL_BXCAN_MAX_BANKS 28u

/* Bit timing of one bxCAN controller. */
typedef struct {
    uint16_t brp;            /* prescaler, 1..1024 (tq = brp / f_apb1) */
    uint8_t ts1;             /* time segment 1 in tq, 1..16 (propagation + phase 1) */
    uint8_t ts2;             /* time segment 2 in tq, 1..8 (phase 2) */
    uint8_t sjw;             /* resynchronisation jump width in tq, 1..4, <= ts2 */
    uint8_t tq_per_bit;      /* 1 + ts1 + ts2 */
    uint16_t sample_permille;/* sample point achieved, 1/1000 of the bit */
    uint32_t btr;            /* CAN_BTR value (without LBKM/SILM) */
} hal_bxcan_timing_t;

/* One filter bank's register contents. */
typedef struct {
    uint32_t fr1;            /* CAN_FiR1 */
    uint32_t fr2;            /* CAN_FiR2 */
    uint8_t scale32;         /* 1: one 32-bit filter (FS bit set); 0: two 16-bit filters */
    uint8_t fifo;            /* FIFO assignment (0) */
} hal_bxcan_bank_t;

/* Bit timing for bitrate_bps from an APB1 clock of f_apb1_hz, sample point nearest
 * sample_permille (0 selects 875). bitrate = f_apb1 / (brp (1 + ts1 + ts2)) exactly.
 * Returns HAL_OK, or HAL_EINVAL when no exact solution exists or an argument is 0. */
int hal_bxcan_timing(hal_bxcan_timing_t *out, uint32_t f_apb1_hz, uint32_t bitrate_bps,
                     uint16_t sample_permille);

/* Bit rate (bit/s, rounded down) that a CAN_BTR value gives with an APB1 clock f_apb1_hz. */
uint32_t hal_bxcan_btr_bitrate(uint32_t btr, uint32_t f_apb1_hz);

/* Lay out n contract filters into banks[0..max_banks). n == 0: one bank accepting every
 * frame. Returns the number of banks used (>= 1), or HAL_EINVAL if they do not fit or
 * filters is NULL with n > 0. Unused 16-bit halves repeat the bank's first filter. */
int hal_bxcan_filter_layout(hal_bxcan_bank_t *banks, unsigned max_banks,
                            const hal_can_filter_t *filters, unsigned n);

/* What the bxCAN hardware does with the banks: 1 if a frame with identifier id (extended
 * when ext != 0, remote when rtr != 0) passes any of banks[0..n_banks), else 0. */
int hal_bxcan_filter_match(const hal_bxcan_bank_t *banks, unsigned n_banks, uint32_t id, int ext,
                           int rtr);

/* Mailbox image of frame f: r[0] = CAN_TIxR without TXRQ (STID[31:21] or EXID[31:3], IDE[2],
 * RTR[1]), r[1] = CAN_TDTxR (DLC[3:0]), r[2] = CAN_TDLxR (data 0..3, little-endian),
 * r[3] = CAN_TDHxR (data 4..7). HAL_OK, or HAL_EINVAL for a DLC > 8 or an id too wide. */
int hal_bxcan_mailbox_image(uint32_t r[4], const hal_can_frame_t *f);

/* The frame in a receive FIFO's registers r[0..3] = CAN_RIxR, CAN_RDTxR, CAN_RDLxR, CAN_RDHxR
 * (a DLC field above 8 is read as 8, as the bus transfers at most 8 bytes). */
void hal_bxcan_fifo_frame(hal_can_frame_t *f, const uint32_t r[4]);

/* Bus-off recovery back-off: the wait (us) before restart attempt number `attempt` (0 first):
 * base_us doubled per attempt, capped at max_us. */
uint32_t hal_bxcan_backoff_us(uint32_t attempt, uint32_t base_us, uint32_t max_us);

/* Controller state from the CAN_ESR value (BOFF, EPVF, EWGF bits). */
hal_can_state_t hal_bxcan_state_from_esr(uint32_t esr);

#endif
