/* bridge.h: devreach-bridge's forwarding loop, over any hal_can_t and an lcm_t (the executable
 * passes hal/linux's SocketCAN port; the tests an in-process bus and memq://). The directions
 * and conversions are those of bridge_conv.h. */
#ifndef DR_BRIDGE_H
#define DR_BRIDGE_H

#include <lcm/lcm.h>
#include <stdint.h>

#include "hal/can.h"
#include "tools/bridge/bridge_conv.h"

#define DR_BRIDGE_CH_FIXATION "DEVREACH_FIXATION"
#define DR_BRIDGE_CH_GAZE "DEVREACH_GAZE"
#define DR_BRIDGE_CH_STATUS "DEVREACH_STATUS"
#define DR_BRIDGE_CH_OPERATOR_CLEAR "DEVREACH_OPERATOR_CLEAR"

typedef struct {
    uint32_t fix_fwd, fix_rej;          /* LCM fixations forwarded / rejected */
    uint32_t gaze_to_lcm, gaze_to_can, gaze_rej;
    uint32_t status_pub;                /* DEVREACH_STATUS published */
    uint32_t frame_rej;                 /* malformed devreach frames */
    uint32_t other_frames;              /* frames that are not the bridge's (driver traffic) */
    uint32_t clear_fwd, clear_rej;      /* LCM operator clears forwarded / rejected */
    uint32_t decode_rej;                /* LCM messages that are not their channel's type
                                           (wrong fingerprint, short, bytes left over) */
    uint32_t can_tx_fail, publish_fail;
} dr_bridge_counters_t;

typedef struct {
    hal_can_t *can;
    lcm_t *lcm;
    int gaze_from_lcm;                  /* 1: LCM gaze -> CAN (and CAN gaze not published) */
    dr_bridge_status_t status;
    dr_bridge_counters_t cnt;
    /* raw subscriptions: the bridge decodes itself, so a malformed message is counted
     * (decode_rej), never printed by LCM's generated handler */
    lcm_subscription_t *sub_fix, *sub_gaze, *sub_clear;
} dr_bridge_t;

/* Subscribe on lcm (DEVREACH_FIXATION, DEVREACH_OPERATOR_CLEAR, and DEVREACH_GAZE with
 * gaze_from_lcm) and start forwarding between can and lcm. 0, or -1 when a subscription
 * failed. */
int dr_bridge_open(dr_bridge_t *b, hal_can_t *can, lcm_t *lcm, int gaze_from_lcm);

/* One CAN frame from the bus (what dr_bridge_pump does with each received frame). */
void dr_bridge_on_frame(dr_bridge_t *b, const hal_can_frame_t *f, int64_t utime);

/* Handle the LCM messages waiting (up to timeout_ms, 0: none), then drain up to 256 CAN frames
 * (hal_can_poll at now_us first). Returns the LCM messages handled, or -1 on an LCM error. */
int dr_bridge_pump(dr_bridge_t *b, int timeout_ms, dr_us_t now_us, int64_t utime);

/* Unsubscribe (the caller owns can and lcm). */
void dr_bridge_close(dr_bridge_t *b);

#endif
