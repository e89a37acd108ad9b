/* telemetry.h: the telemetry output contract: what the firmware tells the world.
 * gaze requests go to the head (look at the hand after a reach, section 3.3 step 4); status,
 * trial records and map cell updates go to monitors (lcm-spy, logs, the experiment).
 * Ports: hal/linux/lcm_port.c (LCM), hal/inproc/tlmq.c (queues), hal/cortexm (CAN frames).
 * Every op returns HAL_OK or a negative code; a port may drop (and count) when busy. */
#ifndef HAL_TELEMETRY_H
#define HAL_TELEMETRY_H

#include <stdint.h>

#include "common/dims.h"
#include "common/fixed.h"
#include "hal/status.h"

#define HAL_N_JOINTS DR_N_JOINTS /* common/dims.h */
#define HAL_N_PRIMS DR_N_PRIMS

typedef enum { HAL_GAZE_TARGET = 0, HAL_GAZE_HAND = 1 } hal_gaze_kind_t;

/* Controller status, published at a fixed rate (default 50 Hz). */
typedef struct {
    dr_us_t t_us;
    uint8_t mode;                          /* dr_mode_t (firmware/core.h) */
    uint8_t phase;                         /* dr_phase_t */
    uint16_t faults;                       /* DR_FAULT_* bits, latched */
    dr_rad_q16_t q[HAL_N_JOINTS];          /* joint angles (rad) */
    dr_radps_q16_t qd[HAL_N_JOINTS];       /* joint speeds (rad/s) */
    dr_act_q16_t c[HAL_N_PRIMS];           /* ramped activation C_t (Eq. 11) */
    dr_nm_q16_t torque[HAL_N_JOINTS];      /* commanded torque (N m) */
    uint32_t trials;                       /* completed training trials */
    uint32_t visited_cells;                /* map cells with at least one visit */
    uint32_t can_rx, can_tx;               /* frames */
    uint32_t can_rejected;                 /* wrong DLC, NaN, Inf, out of range */
    uint32_t can_unknown;                  /* unknown identifiers */
    uint32_t fix_accepted, fix_rejected;   /* fixations */
    uint32_t watchdog_trips;               /* feedback or heartbeat watchdog */
    uint32_t torque_clamps;                /* ticks where a torque hit its limit */
    uint32_t drv_rec_attempts;             /* driver recovery tries (Clear_Errors + re-arm) */
    uint32_t drv_recovered;                /* tries that held (firmware/app recovery policy) */
    uint8_t drv_latched;                   /* 1: a fault waits for an operator clear */
    uint32_t drv_unknown_states;           /* driver heartbeats with an unknown axis state */
} hal_arm_status_t;

/* One reach, published when it ends (section 3.3 steps 2-5). */
typedef struct {
    dr_us_t t_us;
    uint32_t trial;                        /* trial number */
    uint8_t mode;                          /* dr_mode_t */
    uint8_t settled;                       /* 1: speeds fell under threshold, 0: timeout */
    uint8_t updated;                       /* 1 if the map was updated */
    dr_rad_q16_t target_pan, target_tilt;  /* head angles fixating the target */
    dr_rad_q16_t hand_pan, hand_tilt;      /* head angles fixating the hand (0 if none) */
    dr_act_q16_t c_issued[HAL_N_PRIMS];    /* C = f^(q) + n (Eq. 15) */
    uint16_t cell;                         /* updated cell index (row-major), 0xFFFF if none */
    uint16_t cell_visits;                  /* its visit count after the update */
    uint32_t duration_us;                  /* command to settle */
} hal_trial_t;

/* One map cell after an update (Eq. 16). */
typedef struct {
    uint16_t index;                        /* row-major: tilt_index * n_pan + pan_index */
    uint16_t visits;
    dr_act_q16_t c[HAL_N_PRIMS];
} hal_map_cell_t;

typedef struct hal_tlm_ops {
    /* Ask the head to look at the target or at the hand (hal_gaze_kind_t). */
    int (*gaze_request)(void *ctx, uint8_t look_at, uint32_t seq);
    /* Publish the controller status. */
    int (*arm_status)(void *ctx, const hal_arm_status_t *s);
    /* Publish a finished trial. */
    int (*trial)(void *ctx, const hal_trial_t *t);
    /* Publish an updated map cell. */
    int (*map_cell)(void *ctx, const hal_map_cell_t *c);
} hal_tlm_ops_t;

typedef struct hal_tlm {
    const hal_tlm_ops_t *ops;
    void *ctx;
} hal_tlm_t;

/* Request a gaze shift (see hal_tlm_ops_t). */
static inline int hal_tlm_gaze_request(hal_tlm_t *t, uint8_t look_at, uint32_t seq)
{
    return t->ops->gaze_request(t->ctx, look_at, seq);
}
/* Publish status. */
static inline int hal_tlm_arm_status(hal_tlm_t *t, const hal_arm_status_t *s)
{
    return t->ops->arm_status(t->ctx, s);
}
/* Publish a trial record. */
static inline int hal_tlm_trial(hal_tlm_t *t, const hal_trial_t *r)
{
    return t->ops->trial(t->ctx, r);
}
/* Publish a map cell. */
static inline int hal_tlm_map_cell(hal_tlm_t *t, const hal_map_cell_t *c)
{
    return t->ops->map_cell(t->ctx, c);
}

#endif
