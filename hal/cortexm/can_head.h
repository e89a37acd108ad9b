/* can_head.h: fixations in and telemetry out as devreach's own CAN frames, for targets without
 * LCM (the STM32 board): the hal_fix_t and hal_tlm_t of hal/cortexm, over any hal_can_t.
 *
 * The head (or tools/bridge on a PC) sends HEAD_FIXATION frames (0x221, firmware/can/frames.h);
 * the controller answers with GAZE_REQUEST (0x205), its heartbeat (0x201) and its status
 * (0x202..0x204). One CAN controller serves the drivers and the head, so this port is a tap:
 * the application gets hal_cm_head_can(), whose recv() takes frames from the real port,
 * decodes head fixations into a queue of HAL_CM_HEAD_FIXQ (read by hal_cm_head_fix()'s poll)
 * and passes every other frame on. Malformed fixation frames (wrong DLC, out of range, RTR/EFF)
 * are counted as rejected, never queued. Trials and map cells have no CAN frame: they are
 * counted and dropped (the status carries the trial count). */
#ifndef HAL_CM_CAN_HEAD_H
#define HAL_CM_CAN_HEAD_H

#include <stdint.h>

#include "hal/can.h"
#include "hal/clock.h"
#include "hal/fixation.h"
#include "hal/telemetry.h"

#define HAL_CM_HEAD_FIXQ 8u

typedef struct {
    hal_can_t *lower;               /* the real CAN port */
    hal_clock_t *clock;             /* arrival time of fixations (may be NULL: t_us = 0) */
    hal_fixation_t q[HAL_CM_HEAD_FIXQ];
    uint32_t q_head, q_tail;
    uint32_t seq_state;             /* dr_frm_fix_decode's 8-bit seq extension */
    uint32_t fix_frames;            /* fixation frames decoded and queued */
    uint32_t fix_rejected;          /* malformed fixation frames, and queue overflows */
    uint32_t fix_reported;          /* rejections already reported through poll() */
    uint32_t tlm_sent, tlm_dropped; /* telemetry frames sent / refused by the port */
    uint32_t tlm_unsupported;       /* trials and map cells (no CAN frame) */
} hal_cm_head_t;

/* Bind the tap to the real port and a clock. */
void hal_cm_head_init(hal_cm_head_t *h, hal_can_t *lower, hal_clock_t *clock);

/* The CAN port the application uses (head fixation frames taken out). */
hal_can_t hal_cm_head_can(hal_cm_head_t *h);

/* The fixation input: queued head fixations, 1 per poll. */
hal_fix_t hal_cm_head_fix(hal_cm_head_t *h);

/* The telemetry output: gaze requests, heartbeat + status frames. */
hal_tlm_t hal_cm_head_tlm(hal_cm_head_t *h);

#endif
