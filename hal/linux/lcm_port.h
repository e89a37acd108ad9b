/* lcm_port.h: hal/linux's LCM port: a hal_fix_t subscribed to DEVREACH_FIXATION and a hal_tlm_t
 * publishing DEVREACH_GAZE, DEVREACH_STATUS, DEVREACH_TRIAL and DEVREACH_MAP_CELL (types in
 * tools/lcmtypes). Doubles become Q15.16 here: a fixation with a non-finite field, an unknown
 * kind, |pan| or |tilt| > pi or a confidence outside [0, 1] is rejected and counted (staleness
 * and order are the core's checks). Outgoing utime is CLOCK_MONOTONIC in us
 * (hal_clock_posix_now_us64); incoming fixation utime is expected on the same clock and is
 * truncated to the firmware's 32-bit microseconds.
 *
 *   hal_lcm_t p;  hal_lcm_open(&p, "udpm://239.255.76.67:7667?ttl=0");
 *   hal.fix = &p.fix;  hal.tlm = &p.tlm;        // poll pumps LCM without blocking
 *
 * The conversion helpers are public so that the simulator side (the head, tests) converts the
 * same way. */
#ifndef HAL_LINUX_LCM_PORT_H
#define HAL_LINUX_LCM_PORT_H

#include <lcm/lcm.h>
#include <stdint.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_trial_t.h"
#include "hal/fixation.h"
#include "hal/telemetry.h"

#define HAL_LCM_CH_FIXATION "DEVREACH_FIXATION"
#define HAL_LCM_CH_GAZE "DEVREACH_GAZE"
#define HAL_LCM_CH_STATUS "DEVREACH_STATUS"
#define HAL_LCM_CH_TRIAL "DEVREACH_TRIAL"
#define HAL_LCM_CH_MAP_CELL "DEVREACH_MAP_CELL"

#define HAL_LCM_FIXQ_LEN 32u    /* converted fixations waiting for the firmware */
#define HAL_LCM_SUB_QUEUE 256   /* LCM's own queue of unhandled DEVREACH_FIXATION messages */

/* Conversion codes. */
#define HAL_LCM_OK 0
#define HAL_LCM_ENONFINITE (-1) /* NaN or infinity */
#define HAL_LCM_ERANGE (-2)     /* angle beyond +-pi, confidence outside [0, 1] */
#define HAL_LCM_EKIND (-3)      /* kind not TARGET or HAND */

typedef struct {
    lcm_t *lcm;
    devreach_fixation_t_subscription_t *sub;
    hal_fixation_t q[HAL_LCM_FIXQ_LEN];
    unsigned head, count;
    uint32_t received;         /* fixation messages received */
    uint32_t rej_nonfinite, rej_range, rej_kind, rej_overflow;
    uint32_t rejected_unreported; /* rejections not yet handed to a poll's *rejected */
    uint32_t published, publish_failed;
    hal_fix_t fix;             /* ops + ctx = this object */
    hal_tlm_t tlm;             /* ops + ctx = this object */
} hal_lcm_t;

/* Open LCM at url (NULL: LCM's default, $LCM_DEFAULT_URL) and subscribe to DEVREACH_FIXATION.
 * HAL_OK or HAL_EIO (bad URL, no multicast route: see lcm's message on stderr). */
int hal_lcm_open(hal_lcm_t *p, const char *url);
/* Unsubscribe and destroy. */
void hal_lcm_close(hal_lcm_t *p);
/* Handle waiting LCM messages, waiting up to timeout_ms (0: don't wait). Returns the number of
 * messages handled (>= 0) or HAL_EIO. */
int hal_lcm_pump(hal_lcm_t *p, int timeout_ms);
/* The LCM file descriptor (for select/poll). */
int hal_lcm_fileno(const hal_lcm_t *p);

/* x (a double, radians or a fraction) to Q15.16: round(x * 2^16) to nearest, ties to even,
 * saturated to [INT32_MIN, INT32_MAX]. */
int32_t hal_lcm_q16(double x);
/* LCM fixation -> hal fixation: HAL_LCM_OK or a HAL_LCM_E* code (out untouched then). Accepts
 * |pan|, |tilt| <= pi rad and a confidence in [0, 1]. */
int hal_lcm_fixation_from_msg(hal_fixation_t *out, const devreach_fixation_t *m);
/* The same with |pan|, |tilt| <= angle_limit_rad (devreach-bridge: the HEAD_FIXATION frame's
 * range, 3.1416 rad). */
int hal_lcm_fixation_from_msg_within(hal_fixation_t *out, const devreach_fixation_t *m,
                                     double angle_limit_rad);
/* hal fixation -> LCM fixation (utime = t_us). */
void hal_lcm_fixation_to_msg(devreach_fixation_t *m, const hal_fixation_t *f);
/* Firmware status -> LCM message (utime given). */
void hal_lcm_status_to_msg(devreach_arm_status_t *m, const hal_arm_status_t *s, int64_t utime);
/* Trial record -> LCM message (cell -1 when none). */
void hal_lcm_trial_to_msg(devreach_trial_t *m, const hal_trial_t *t, int64_t utime);
/* Map cell -> LCM message. */
void hal_lcm_cell_to_msg(devreach_map_cell_t *m, const hal_map_cell_t *c, int64_t utime);

#endif
