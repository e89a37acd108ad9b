/* bxcan.h: the STM32F4 bxCAN port of hal/can.h (register level, CAN1, RX FIFO 0).
 *
 * Receive: the FIFO 0 interrupt (CAN1_RX0) copies frames from the 3-deep hardware FIFO into a
 * software ring of HAL_BXCAN_RX_RING frames; recv() takes from the ring. Both overruns (FIFO
 * and ring) are counted in rx_overrun.
 * Transmit: send() writes an empty TX mailbox (3, sent in request order: TXFP), otherwise it
 * queues the frame in a ring of HAL_BXCAN_TX_RING frames that poll() drains; when that ring is
 * full it returns HAL_EAGAIN and counts tx_dropped.
 * Bus-off: automatic recovery (ABOM) is off; poll() sees BOFF, aborts pending mailboxes and
 * re-enters normal mode after a back-off (hal_bxcan_backoff_us: 10 ms doubling to 1 s), which
 * makes the controller wait 128 x 11 recessive bits before joining the bus again; restarts are
 * counted. send() while bus-off returns HAL_ENETDOWN.
 * Bit timing and filters come from bxcan_calc.h (host-tested). */
#ifndef HAL_BXCAN_H
#define HAL_BXCAN_H

#include <stdint.h>

#include "hal/can.h"
#include "hal/cortexm/bxcan_calc.h"

#define HAL_BXCAN_RX_RING 32u
#define HAL_BXCAN_TX_RING 16u
#define HAL_BXCAN_CAN1_BANKS 14u /* CAN2SB = 14: CAN1 owns filter banks 0..13 */

typedef struct {
    uint32_t base;          /* controller base address (CAN1_BASE) */
    uint32_t f_apb1_hz;     /* APB1 clock */
    uint32_t bitrate_bps;   /* 1000000 by default */
    uint16_t sample_permille; /* 0: 875 */
    uint8_t loopback;       /* 1: LBKM + SILM (self test, no transceiver needed) */
} hal_bxcan_cfg_t;

typedef struct {
    hal_bxcan_cfg_t cfg;
    hal_bxcan_timing_t timing;
    hal_can_frame_t rx[HAL_BXCAN_RX_RING];
    volatile uint32_t rx_head, rx_tail; /* head written by the ISR, tail by recv() */
    hal_can_frame_t tx[HAL_BXCAN_TX_RING];
    uint32_t tx_head, tx_tail;
    hal_can_stats_t stats;
    volatile uint32_t rx_overrun_isr;
    uint8_t up;             /* 1 once init succeeded */
    uint8_t bus_off;        /* 1 while recovering */
    uint32_t restart_attempt;
    dr_us_t bus_off_since;
} hal_bxcan_t;

/* Start the controller: clocks and pins are the board's job (hal/cortexm/board/). Computes
 * the bit timing, leaves init mode, accepts every frame. HAL_OK, HAL_EINVAL (no timing for that
 * clock), HAL_EIO (the controller did not acknowledge init or normal mode). */
int hal_bxcan_init(hal_bxcan_t *d, const hal_bxcan_cfg_t *cfg);

/* A hal_can_t over d (ops table hal_bxcan_ops). */
hal_can_t hal_bxcan_port(hal_bxcan_t *d);

/* CAN1 RX FIFO 0 interrupt body (called by CAN1_RX0_IRQHandler). */
void hal_bxcan_rx_isr(hal_bxcan_t *d);

extern const hal_can_ops_t hal_bxcan_ops;

#endif
