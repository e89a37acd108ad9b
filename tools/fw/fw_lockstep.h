/* fw_lockstep.h: the experiment's lockstep over a real CAN bus (prefix fw_ls_): the simulator side
 * (devreach-experiment --can, tools/experiment/exp_can.c) and devreach-fw --exp-lockstep take
 * turns, one physics step each, the way the in-process loop (exp_stack.c) calls them:
 *
 *   sim: STEP(now, fixations so far)  ->  fw: LCM fixations fenced in, dr_app_poll(now),
 *        dr_app_tick(now) when a full set of estimates is in, its CAN frames, then ACK(phase,
 *        trial, gaze seq)  ->  sim: the CAN frames before the ACK to its drivers, the LCM gaze
 *        requests fenced in, sim_world_step(now), now += dt, STEP ...
 *
 * Nothing waits on the wall clock: each side waits for the other's control frame, and a watchdog
 * only reports a peer that made no progress at all for a long time. The control frames are two
 * 11-bit CAN identifiers no ODrive node of the experiment uses (node 63's last commands); each
 * side's fence port (fw_ls_port_t) takes them out of its receive path, so neither the firmware
 * nor the virtual drivers ever see them. The ODrive frames themselves are those of the in-process
 * bus (float32 on the wire both ways), the fixations doubles on LCM (exact), so the two ways of
 * running compute the same numbers.
 *
 * Control frame (sim -> fw, FW_LS_ID_CTL, 8 bytes, little-endian):
 *   0 op (fw_ls_op_t)  1 arg (STEP: step counter mod 256; MODE: dr_mode_t)
 *   2..3 fixations published so far mod 2^16 (STEP)   4..7 now_us (STEP)
 * Answer (fw -> sim, FW_LS_ID_ACK, 8 bytes):
 *   0 op answered (HELLO: the firmware is up)  1 learn phase after the step (dr_phase_t)
 *   2 flags (FW_LS_F_*)  3 the STEP's arg echoed  4..5 gaze requests so far mod 2^16
 *   6..7 the core's fault bits (low 16) */
#ifndef FW_LOCKSTEP_H
#define FW_LOCKSTEP_H

#include <stdint.h>

#include "hal/can.h"

#define FW_LS_ID_CTL 0x7F0u /* simulator -> firmware */
#define FW_LS_ID_ACK 0x7F1u /* firmware -> simulator */

typedef enum {
    FW_LS_HELLO = 0,    /* ACK only: the firmware is up and listening */
    FW_LS_STEP = 1,     /* one lockstep step at now_us */
    FW_LS_MODE = 2,     /* dr_app_set_mode(arg) */
    FW_LS_SNAPSHOT = 3, /* write the core's state (dr_core_t) to DIR/core.bin */
    FW_LS_LOAD_MAP = 4, /* read a dr_map_t from DIR/map.bin into the core */
    FW_LS_QUIT = 5      /* answer, then shut down (drivers disarmed, --map saved) */
} fw_ls_op_t;

#define FW_LS_F_TICKED 0x01u  /* the firmware ticked in this step */
#define FW_LS_F_TRIAL 0x02u   /* a trial ended in this tick */
#define FW_LS_F_SETTLED 0x04u /* ... and its reach settled */
#define FW_LS_F_UPDATED 0x08u /* ... and the map was updated */
#define FW_LS_F_ERROR 0x80u   /* the op failed (SNAPSHOT / LOAD_MAP: file error; else bad op) */

typedef struct {
    uint8_t op;         /* fw_ls_op_t */
    uint8_t arg;        /* STEP: step counter mod 256; MODE: dr_mode_t */
    uint16_t fix_count; /* STEP: fixations the simulator published so far, mod 2^16 */
    uint32_t now_us;    /* STEP: the step's time (the firmware's clock) */
} fw_ls_ctl_t;

typedef struct {
    uint8_t op;         /* the op answered */
    uint8_t phase;      /* dr_phase_t after the step */
    uint8_t flags;      /* FW_LS_F_* */
    uint8_t arg;        /* the control frame's arg, echoed */
    uint16_t gaze_seq;  /* gaze requests the firmware made so far, mod 2^16 */
    uint16_t faults;    /* dr_core_t.faults, low 16 bits */
} fw_ls_ack_t;

/* Encode a control frame / an answer into f (id, dlc 8, data). */
void fw_ls_ctl_encode(hal_can_frame_t *f, const fw_ls_ctl_t *c);
void fw_ls_ack_encode(hal_can_frame_t *f, const fw_ls_ack_t *a);
/* Decode: 0, or -1 when f is not a control frame / answer (id, dlc 8, no EFF/RTR/ERR flag, op
 * known); *out untouched then. */
int fw_ls_ctl_decode(fw_ls_ctl_t *out, const hal_can_frame_t *f);
int fw_ls_ack_decode(fw_ls_ack_t *out, const hal_can_frame_t *f);

#define FW_LS_PORT_Q 512u /* frames queued between two control frames (the in-process bus's) */
#define FW_LS_PORT_FILTERS 16u
#define FW_LS_PORT_TX 64u   /* frames sent between two flushes (more: flushed early) */
#define FW_LS_PORT_HELD 8u

/* A hal_can_t in front of another (the SocketCAN port): frames read from it wait in a queue,
 * through software acceptance filters (those of hal/inproc's bus: set_filters is kept here, the
 * lower port stays open to every frame), until the consumer (dr_app or the virtual drivers)
 * takes them; frames with the control identifier are held back for fw_ls_port_pump. */
typedef struct {
    hal_can_t *lower;
    uint32_t ctl_id;          /* the identifier this side waits for (FW_LS_ID_CTL or _ACK) */
    hal_can_frame_t q[FW_LS_PORT_Q];
    unsigned head, count;
    hal_can_filter_t filters[FW_LS_PORT_FILTERS];
    unsigned n_filters;
    uint32_t overrun;         /* frames lost: the queue was full */
    uint32_t filtered;        /* frames the filters refused */
    uint32_t ctl_frames;      /* control frames taken */
    /* batch I/O (fw_ls_port_init_fd): straight on the SocketCAN descriptor, one recvmmsg per
     * pump and one sendmmsg per flush, so that a lockstep turn is two system calls and one
     * wake-up of the other side rather than one of each per frame */
    int fd;                   /* -1: through lower */
    hal_can_frame_t tx[FW_LS_PORT_TX];
    unsigned n_tx;
    hal_can_frame_t held[FW_LS_PORT_HELD]; /* control frames read, not yet taken */
    unsigned n_held;
    uint32_t tx_failed;       /* frames the kernel refused */
    hal_can_t can;            /* ops + ctx = this object */
} fw_ls_port_t;

/* Put p in front of lower; it holds frames with identifier ctl_id (standard) back. Returns
 * &p->can. */
hal_can_t *fw_ls_port_init(fw_ls_port_t *p, hal_can_t *lower, uint32_t ctl_id);
/* The same with batch I/O on fd, the raw CAN socket of lower (hal_socketcan_t.fd): frames sent
 * wait in the port until fw_ls_port_flush; pumps read every frame there in one call (error
 * frames are skipped; lower still serves state and poll). Linux only. */
hal_can_t *fw_ls_port_init_fd(fw_ls_port_t *p, hal_can_t *lower, int fd, uint32_t ctl_id);
/* Read (without waiting) until a control frame: 1 (*ctl filled), or 0 when none is there yet;
 * the other frames go to the queue. */
int fw_ls_port_pump(fw_ls_port_t *p, hal_can_frame_t *ctl);
/* Send the frames waiting in the port (batch I/O; without it nothing waits): HAL_OK, or HAL_EIO
 * when the kernel refused some (counted in tx_failed). */
int fw_ls_port_flush(fw_ls_port_t *p);

#endif
