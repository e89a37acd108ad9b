/* port_template.h: the documented porting template of devreach's HAL.
 *
 * HOW TO WRITE A PORT
 * A port implements some or all of the six services of hal/hal.h, each as one ops table plus a
 * context object (TinyUSB style: the firmware never includes a port; only an executable picks
 * ports and hands the firmware one hal_t):
 *
 *   service  contract          ops table            what it must guarantee
 *   can      hal/can.h         hal_can_ops_t        non-blocking send/recv; filters (n == 0:
 *                                                   accept all); state incl. PASSIVE and
 *                                                   BUS_OFF; counters; poll() for housekeeping
 *   clock    hal/clock.h       hal_clock_ops_t      monotonic us, wrapping at 2^32; wait_until
 *                                                   (or HAL_ENOSYS where nothing may block)
 *   storage  hal/storage.h     hal_storage_ops_t    two equal slots; erase; write may tear
 *                                                   (HAL_EIO) but never touches the other slot
 *   fix      hal/fixation.h    hal_fix_ops_t        non-blocking poll; malformed input dropped
 *                                                   and counted in *rejected
 *   tlm      hal/telemetry.h   hal_tlm_ops_t        gaze/status/trial/cell out; may drop when
 *                                                   busy (return a code), never block
 *   log      hal/log.h         hal_log_ops_t        constant message + one integer
 *
 * Rules: every call returns quickly (the control tick runs at 1 kHz); return HAL_* codes from
 * hal/status.h; bad arguments give HAL_EINVAL, never a crash; the port owns its memory (static
 * or the caller's object, no heap on a microcontroller).
 *
 * Steps: copy hal/template/ to hal/<yourport>/, rename tpl_ / hal_tpl_ to your prefix, replace
 * each function's body by your hardware's (the comments say what), add the folder to
 * hal/CMakeLists.txt's port list, and adapt tests/hal/template/test_port_template.c (the contract
 * checks) to it.
 *
 * This template is itself a complete, working port: a CAN loopback (frames sent are received
 * by the same port, as a controller in loopback mode would), a clock advanced by wait_until,
 * RAM storage, no fixations, telemetry counted and dropped, log dropped. It is compiled as
 * library dr_hal_template and tested, so it stays valid as the contract evolves. */
#ifndef HAL_TEMPLATE_PORT_TEMPLATE_H
#define HAL_TEMPLATE_PORT_TEMPLATE_H

#include <stdint.h>

#include "hal/hal.h"

#define HAL_TPL_RXQ 8u           /* receive ring (a real controller: its RX FIFO + a ring) */
#define HAL_TPL_SLOT_SIZE 1024u  /* bytes per storage slot (a real port: its flash sector) */

/* Everything the template port owns, in one caller-owned object. */
typedef struct {
    /* can */
    hal_can_frame_t rx[HAL_TPL_RXQ];
    unsigned rx_head, rx_count;
    hal_can_filter_t filter;     /* one filter: a port exposes what its hardware has */
    unsigned n_filters;
    hal_can_stats_t stats;
    hal_can_state_t state;
    /* clock */
    dr_us_t now_us;
    /* storage */
    uint8_t slots[HAL_STORAGE_SLOTS][HAL_TPL_SLOT_SIZE];
    /* telemetry */
    uint32_t tlm_count;
    /* the services, bundled */
    hal_can_t can;
    hal_clock_t clock;
    hal_storage_t storage;
    hal_fix_t fix;
    hal_tlm_t tlm;
    hal_log_t log;
    hal_t hal;
} hal_tpl_t;

/* Initialise every service of the template port and return the bundle (p->hal). */
hal_t *hal_tpl_init(hal_tpl_t *p);

#endif
