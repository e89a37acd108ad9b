/* lcm_port.h: hal/linux's LCM port: a hal_fix_t subscribed to DEVREACH_FIXATION and a hal_tlm_t
 * publishing DEVREACH_GAZE, DEVREACH_STATUS, DEVREACH_TRIAL and DEVREACH_MAP_CELL (types in
 * tools/lcmtypes). Doubles become Q15.16 here. Outgoing utime is CLOCK_MONOTONIC in us
 * (hal_clock_posix_now_us64); incoming fixation utime is truncated to the firmware's 32-bit
 * microseconds (staleness against the previous fixation and order are the core's checks).
 *
 *   hal_lcm_t p;  hal_lcm_open(&p, "udpm://239.255.76.67:7667?ttl=0");
 *   hal.fix = &p.fix;  hal.tlm = &p.tlm;        // poll pumps LCM without blocking
 *
 * What the port refuses (each counted in its rej_* counter, handed to the next poll's
 * *rejected, and logged at most once per second per reason with the count since the last
 * line; nothing is printed per message):
 *   decode    not a devreach_fixation_t: wrong fingerprint, short, or trailing bytes (the port
 *             subscribes raw and decodes itself: LCM's generated handler would print a line
 *             per malformed message, so a flooder would flood the log);
 *   nonfinite a NaN or infinite field;  kind  not TARGET or HAND;
 *   range     |pan| or |tilt| > pi, confidence outside [0, 1];
 *   stale     with an age limit set (cfg.max_age_us > 0): utime, on CLOCK_MONOTONIC, older than
 *             the limit or newer than now + the limit (replays of old fixations);
 *   order     seq not after the last fixation the port passed (a replay, a duplicate, a late
 *             datagram: the core would refuse it as out of order too; refused here it takes
 *             no place in the queue, so a flood of replays cannot push the head's out);
 *   seq       seq ahead of the last fixation the port passed by more than the sender can have
 *             counted since (cfg.max_seq_rate per second of receive time + cfg.seq_slack):
 *             a forged jump that would make the core refuse the real head's fixations as out
 *             of order for a long time;
 *   overflow  the port's queue (HAL_LCM_FIXQ_LEN) is full: the firmware polls too slowly or a
 *             flooder sends too fast.
 * Nothing the port receives stops it: an interrupted wait (a signal: EINTR) is retried, a
 * failed lcm_handle is counted (pump_errors) and the next poll pumps again.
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
#include "devreach_operator_clear_t.h"
#include "devreach_trial_t.h"
#include "hal/fixation.h"
#include "hal/linux/log_stderr.h"
#include "hal/telemetry.h"

#define HAL_LCM_CH_FIXATION "DEVREACH_FIXATION"
#define HAL_LCM_CH_GAZE "DEVREACH_GAZE"
#define HAL_LCM_CH_STATUS "DEVREACH_STATUS"
#define HAL_LCM_CH_TRIAL "DEVREACH_TRIAL"
#define HAL_LCM_CH_MAP_CELL "DEVREACH_MAP_CELL"
#define HAL_LCM_CH_OPERATOR_CLEAR "DEVREACH_OPERATOR_CLEAR"

#define HAL_LCM_FIXQ_LEN 32u    /* converted fixations waiting for the firmware */
#define HAL_LCM_SUB_QUEUE 256   /* LCM's own queue of unhandled DEVREACH_FIXATION messages */
#define HAL_LCM_PUMP_MAX 256    /* messages handled per hal_lcm_pump at most */
#define HAL_LCM_EINTR_MAX 64    /* interrupted waits retried per hal_lcm_pump at most */

/* Conversion codes. */
#define HAL_LCM_OK 0
#define HAL_LCM_ENONFINITE (-1) /* NaN or infinity */
#define HAL_LCM_ERANGE (-2)     /* angle beyond +-pi, confidence outside [0, 1] */
#define HAL_LCM_EKIND (-3)      /* kind not TARGET or HAND */

/* Reasons of a rejection (index of hal_lcm_t.rl). */
typedef enum {
    HAL_LCM_REJ_DECODE = 0,
    HAL_LCM_REJ_NONFINITE = 1,
    HAL_LCM_REJ_KIND = 2,
    HAL_LCM_REJ_RANGE = 3,
    HAL_LCM_REJ_STALE = 4,
    HAL_LCM_REJ_ORDER = 5,
    HAL_LCM_REJ_SEQ = 6,
    HAL_LCM_REJ_OVERFLOW = 7,
    HAL_LCM_REJ_PUMP = 8 /* not a rejection: a failed wait or lcm_handle (pump_errors) */
} hal_lcm_rej_t;
#define HAL_LCM_N_REJ 9u

/* The fixation intake's checks (hal_lcm_cfg_default; change with hal_lcm_set_cfg). */
typedef struct {
    uint32_t max_age_us;      /* 0: no age check (default: the simulator stamps fixations with
                                 its simulated time); else utime must be CLOCK_MONOTONIC us
                                 within +-max_age_us of the port's clock */
    uint32_t max_seq_rate;    /* fixations per second a sender can count at most (10000;
                                 0: no seq checks, neither order nor jump) */
    uint32_t seq_slack;       /* seq steps allowed on top of that (1000) */
    uint32_t log_interval_us; /* one log line per reason per interval at most (1 s) */
} hal_lcm_cfg_t;

typedef struct {
    lcm_t *lcm;
    lcm_subscription_t *sub;   /* raw subscription to DEVREACH_FIXATION */
    hal_lcm_cfg_t cfg;
    hal_fixation_t q[HAL_LCM_FIXQ_LEN];
    unsigned head, count;
    uint32_t received;         /* fixation messages received */
    uint32_t rej_decode, rej_nonfinite, rej_range, rej_kind, rej_stale, rej_order, rej_seq;
    uint32_t rej_overflow;
    uint32_t rejected_unreported; /* rejections not yet handed to a poll's *rejected */
    uint32_t pump_interrupted; /* waits interrupted by a signal (EINTR), retried */
    uint32_t pump_errors;      /* failed polls of the LCM descriptor or lcm_handle calls */
    uint32_t published, publish_failed;
    uint8_t have_last;         /* a fixation was passed to the queue */
    uint32_t last_seq;         /* the furthest-ahead seq passed */
    int64_t last_rx_us;        /* when it was received (CLOCK_MONOTONIC us) */
    hal_log_rl_t rl[HAL_LCM_N_REJ]; /* rate limit of the log lines per reason */
    lcm_subscription_t *sub_clear; /* raw subscription to DEVREACH_OPERATOR_CLEAR (NULL: off) */
    uint32_t clear_received;   /* operator clear messages received */
    uint32_t clear_rejected;   /* of those refused: not a devreach_operator_clear_t, a joint
                                  bit beyond the arm's, or (with an age limit) stale */
    uint8_t clear_pending;     /* a clear waits for hal_lcm_take_operator_clear */
    uint8_t clear_joints;      /* the waiting clears' joint masks, or-ed */
    hal_log_rl_t clear_rl;     /* rate limit of the rejected-clear log line */
    hal_log_t *log;            /* where those lines go (NULL: nowhere) */
    hal_log_stderr_t log_stderr; /* the default: stderr, prefixed with the program's name */
    hal_fix_t fix;             /* ops + ctx = this object */
    hal_tlm_t tlm;             /* ops + ctx = this object */
} hal_lcm_t;

/* Defaults: no age check, seq after the last and at most 10000/s + 1000 ahead, one log line
 * per second. */
void hal_lcm_cfg_default(hal_lcm_cfg_t *cfg);
/* Replace the intake's checks (after hal_lcm_open). */
void hal_lcm_set_cfg(hal_lcm_t *p, const hal_lcm_cfg_t *cfg);
/* Send the rate-limited rejection lines to log (NULL: drop them; default: stderr). */
void hal_lcm_set_log(hal_lcm_t *p, hal_log_t *log);
/* Forget the queued fixations, every counter, the seq state and the log limiters (the LCM
 * connection, subscription, cfg and log stay): the intake as hal_lcm_open left it. */
void hal_lcm_reset_intake(hal_lcm_t *p);
/* Rejections counted so far, every reason. */
uint32_t hal_lcm_rejected_total(const hal_lcm_t *p);

/* Open LCM at url (NULL: LCM's default, $LCM_DEFAULT_URL) and subscribe to DEVREACH_FIXATION,
 * with hal_lcm_cfg_default's checks and the stderr log.
 * HAL_OK or HAL_EIO (bad URL, no multicast route: see lcm's message on stderr). */
int hal_lcm_open(hal_lcm_t *p, const char *url);
/* Also take operator clears (DEVREACH_OPERATOR_CLEAR, devreach.operator_clear_t: the faults
 * that stay latched for a person, docs/odrive.md) from this LCM: each accepted message is
 * logged and waits, or-ed with others, for hal_lcm_take_operator_clear; a refused one is
 * counted (clear_rejected) and logged at most once per log interval. Anything on the group can
 * send it (no authentication: README, "LCM on a network"). HAL_OK or HAL_EIO. */
int hal_lcm_enable_operator_clear(hal_lcm_t *p);
/* 1 and *joints (bit j: joint j's driver; 0xFF every driver) when operator clears arrived
 * since the last call (pumped by the fixation poll or hal_lcm_pump), else 0. */
int hal_lcm_take_operator_clear(hal_lcm_t *p, uint8_t *joints);
/* LCM operator clear -> joint mask (0 and ALL: 0xFF): HAL_LCM_OK, or HAL_LCM_ERANGE for a bit
 * beyond the arm's DR_N_JOINTS (*joints untouched then). */
int hal_lcm_operator_clear_from_msg(uint8_t *joints, const devreach_operator_clear_t *m);
/* Unsubscribe and destroy. */
void hal_lcm_close(hal_lcm_t *p);
/* Handle waiting LCM messages (at most HAL_LCM_PUMP_MAX), waiting up to timeout_ms for the first
 * (0: don't wait). A wait interrupted by a signal is resumed for the time left. Returns the
 * number of messages handled (>= 0), or HAL_EIO when the descriptor or lcm_handle failed before
 * any message was handled (counted in pump_errors; the port stays usable). */
int hal_lcm_pump(hal_lcm_t *p, int timeout_ms);
/* The LCM file descriptor (for select/poll). */
int hal_lcm_fileno(const hal_lcm_t *p);

/* x (a double, radians or a fraction) to Q15.16: common/fixed_host.h's dr_q16_of_double
 * (round to nearest, halves towards +inf, saturated; NaN: 0). */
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
