/* bridge_conv.h: the conversions of devreach-bridge (tools/bridge/devreach_bridge.c), the host
 * process that puts a flash target (STM32, firmware on CAN only) behind the same LCM channels as
 * devreach-fw, so the camera side does not change:
 *
 *   LCM DEVREACH_FIXATION (devreach_fixation_t)  --> CAN HEAD_FIXATION (0x221)
 *   CAN GAZE_REQUEST (0x205)                     --> LCM DEVREACH_GAZE (devreach_gaze_request_t)
 *   LCM DEVREACH_GAZE (only with --gaze-from-lcm: a head node on CAN) --> CAN GAZE_REQUEST
 *   CAN CTRL_HEARTBEAT (0x201) + CTRL_STATUS_* (0x202..0x204) --> LCM DEVREACH_STATUS
 *   LCM DEVREACH_OPERATOR_CLEAR (devreach_operator_clear_t) --> CAN OPERATOR_CLEAR (0x206)
 *
 * Frames are encoded and decoded by firmware/can/frames.h, so the bridge and the firmware share
 * one description. Bad input is rejected with a distinct code and counted by the caller:
 * non-finite or out-of-range LCM values, an unknown kind, malformed frames. */
#ifndef DR_BRIDGE_CONV_H
#define DR_BRIDGE_CONV_H

#include <stdint.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_operator_clear_t.h"
#include "hal/can.h"
#include "hal/fixation.h"
#include "hal/telemetry.h"

#define DR_BRIDGE_OK 0
#define DR_BRIDGE_ENAN (-1)   /* a double is NaN or infinite */
#define DR_BRIDGE_ERANGE (-2) /* pan/tilt outside [-pi, pi], confidence outside [0, 1] */
#define DR_BRIDGE_EKIND (-3)  /* kind / look_at is neither TARGET nor HAND */
#define DR_BRIDGE_EFRAME (-4) /* a CAN frame the codec rejected (DLC, range, kind) */
#define DR_BRIDGE_EID (-5)    /* a frame the bridge does not forward */

/* x (a finite double in [-32768, 32768)) to Q15.16, rounded to nearest. */
int32_t dr_bridge_q16(double x);

/* An LCM fixation as the firmware's hal_fixation_t (t_us = utime mod 2^32). Checks finite,
 * kind, pan and tilt in [-pi, pi] (the frame's range), confidence in [0, 1]. */
int dr_bridge_fix_from_lcm(hal_fixation_t *out, const devreach_fixation_t *m);

/* An LCM fixation as a HEAD_FIXATION frame (dr_bridge_fix_from_lcm + dr_frm_fix_encode). */
int dr_bridge_fix_to_frame(hal_can_frame_t *f, const devreach_fixation_t *m);

/* An LCM gaze request as a GAZE_REQUEST frame. */
int dr_bridge_gaze_to_frame(hal_can_frame_t *f, const devreach_gaze_request_t *m);

/* An LCM operator clear as an OPERATOR_CLEAR frame (joint mask as hal/linux/lcm_port.h's
 * hal_lcm_operator_clear_from_msg: 0 and ALL are every joint; DR_BRIDGE_ERANGE for a bit
 * beyond the arm's). */
int dr_bridge_clear_to_frame(hal_can_frame_t *f, const devreach_operator_clear_t *m);

/* A GAZE_REQUEST frame as an LCM gaze request stamped utime. */
int dr_bridge_gaze_from_frame(devreach_gaze_request_t *m, const hal_can_frame_t *f,
                              int64_t utime);

/* Assembles the controller's status from its CAN frames. */
typedef struct {
    hal_arm_status_t s;
    uint8_t have;        /* bit 0 heartbeat, 1 joints, 2 activation, 3 torque frame seen */
    uint32_t frames;     /* status frames taken */
} dr_bridge_status_t;

/* Start with nothing seen. */
void dr_bridge_status_init(dr_bridge_status_t *st);

/* Take one CAN frame: returns 1 when it completed a status worth publishing (a heartbeat, or
 * the torque frame that ends a joints/activation/torque set), 0 when it was a status frame that
 * completes nothing yet, DR_BRIDGE_EID for other frames, DR_BRIDGE_EFRAME when malformed. */
int dr_bridge_status_take(dr_bridge_status_t *st, const hal_can_frame_t *f);

/* The assembled status as an LCM devreach_arm_status_t stamped utime. */
void dr_bridge_status_to_lcm(devreach_arm_status_t *m, const dr_bridge_status_t *st,
                             int64_t utime);

#endif
