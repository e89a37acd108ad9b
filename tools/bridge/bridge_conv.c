/* bridge_conv.c: devreach-bridge's conversions (see bridge_conv.h). */
#include "tools/bridge/bridge_conv.h"

#include <math.h>
#include <string.h>

#include "firmware/can/frames.h"

#define PI_LIMIT 3.1416 /* the frame's range: +-31416 x 1e-4 rad */

int32_t dr_bridge_q16(double x)
{
    double v = nearbyint(x * 65536.0);
    if (v >= 2147483647.0)
        return INT32_MAX;
    if (v <= -2147483648.0)
        return INT32_MIN;
    return (int32_t)v;
}

static double q16d(int32_t v)
{
    return (double)v / 65536.0;
}

int dr_bridge_fix_from_lcm(hal_fixation_t *out, const devreach_fixation_t *m)
{
    if (!isfinite(m->pan_rad) || !isfinite(m->tilt_rad) || !isfinite(m->confidence))
        return DR_BRIDGE_ENAN;
    if (m->kind != DEVREACH_FIXATION_T_TARGET && m->kind != DEVREACH_FIXATION_T_HAND)
        return DR_BRIDGE_EKIND;
    if (fabs(m->pan_rad) > PI_LIMIT || fabs(m->tilt_rad) > PI_LIMIT || m->confidence < 0.0 ||
        m->confidence > 1.0)
        return DR_BRIDGE_ERANGE;
    out->t_us = (dr_us_t)(uint64_t)m->utime;
    out->seq = (uint32_t)m->seq;
    out->kind = (uint8_t)m->kind;
    out->pan = dr_bridge_q16(m->pan_rad);
    out->tilt = dr_bridge_q16(m->tilt_rad);
    out->confidence = dr_bridge_q16(m->confidence);
    return DR_BRIDGE_OK;
}

int dr_bridge_fix_to_frame(hal_can_frame_t *f, const devreach_fixation_t *m)
{
    hal_fixation_t fx;
    int rc = dr_bridge_fix_from_lcm(&fx, m);
    if (rc != DR_BRIDGE_OK)
        return rc;
    return dr_frm_fix_encode(f, &fx) < 0 ? DR_BRIDGE_EFRAME : DR_BRIDGE_OK;
}

int dr_bridge_gaze_to_frame(hal_can_frame_t *f, const devreach_gaze_request_t *m)
{
    if (m->look_at != DEVREACH_GAZE_REQUEST_T_TARGET && m->look_at != DEVREACH_GAZE_REQUEST_T_HAND)
        return DR_BRIDGE_EKIND;
    return dr_frm_gaze_encode(f, (uint8_t)m->look_at, (uint32_t)m->seq) < 0 ? DR_BRIDGE_EFRAME
                                                                            : DR_BRIDGE_OK;
}

int dr_bridge_gaze_from_frame(devreach_gaze_request_t *m, const hal_can_frame_t *f,
                              int64_t utime)
{
    if (f->id != dr_msg_can_id(DR_MSG_GAZE_REQUEST, 0) || (f->flags & HAL_CAN_EFF))
        return DR_BRIDGE_EID;
    uint8_t look;
    uint32_t seq;
    if (dr_frm_gaze_decode(&look, &seq, f) != DR_CAN_OK)
        return DR_BRIDGE_EFRAME;
    m->utime = utime;
    m->seq = (int32_t)seq;
    m->look_at = (int8_t)look;
    return DR_BRIDGE_OK;
}

void dr_bridge_status_init(dr_bridge_status_t *st)
{
    memset(st, 0, sizeof *st);
}

int dr_bridge_status_take(dr_bridge_status_t *st, const hal_can_frame_t *f)
{
    if (f->flags & (HAL_CAN_EFF | HAL_CAN_ERR))
        return DR_BRIDGE_EID;
    int m = dr_msg_find(f->id, 0);
    if (m == DR_MSG_CTRL_HEARTBEAT) {
        dr_frm_ctrl_hb_t hb;
        if (dr_frm_ctrl_hb_decode(&hb, f) != DR_CAN_OK)
            return DR_BRIDGE_EFRAME;
        st->s.mode = hb.mode;
        st->s.phase = hb.phase;
        st->s.faults = hb.faults;
        st->s.trials = hb.trials;
        st->have |= 1u;
        st->frames++;
        return 1;
    }
    if (m == DR_MSG_CTRL_STATUS_JOINTS || m == DR_MSG_CTRL_STATUS_ACT ||
        m == DR_MSG_CTRL_STATUS_TORQUE) {
        if (dr_frm_status_decode(&st->s, f) != DR_CAN_OK)
            return DR_BRIDGE_EFRAME;
        st->frames++;
        st->have |= (uint8_t)(m == DR_MSG_CTRL_STATUS_JOINTS ? 2u
                              : m == DR_MSG_CTRL_STATUS_ACT  ? 4u
                                                             : 8u);
        return m == DR_MSG_CTRL_STATUS_TORQUE ? 1 : 0;
    }
    return DR_BRIDGE_EID;
}

void dr_bridge_status_to_lcm(devreach_arm_status_t *m, const dr_bridge_status_t *st,
                             int64_t utime)
{
    const hal_arm_status_t *s = &st->s;
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->mode = (int8_t)s->mode;
    m->phase = (int8_t)s->phase;
    m->faults = (int16_t)s->faults;
    for (int j = 0; j < 2; j++) {
        m->q_rad[j] = q16d(s->q[j]);
        m->qd_radps[j] = q16d(s->qd[j]);
        m->torque_nm[j] = q16d(s->torque[j]);
    }
    for (int i = 0; i < 4; i++)
        m->c[i] = q16d(s->c[i]);
    m->trials = (int32_t)s->trials;
    m->visited_cells = (int32_t)s->visited_cells;
    m->can_rx = (int32_t)s->can_rx;
    m->can_tx = (int32_t)s->can_tx;
    m->can_rejected = (int32_t)s->can_rejected;
    m->can_unknown = (int32_t)s->can_unknown;
    m->fix_accepted = (int32_t)s->fix_accepted;
    m->fix_rejected = (int32_t)s->fix_rejected;
    m->watchdog_trips = (int32_t)s->watchdog_trips;
    m->torque_clamps = (int32_t)s->torque_clamps;
}
