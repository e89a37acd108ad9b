/* bridge_conv.c: devreach-bridge's conversions (see bridge_conv.h). */
#include "tools/bridge/bridge_conv.h"

#include <string.h>

#include "firmware/can/frames.h"
#include "hal/linux/lcm_port.h"

#define PI_LIMIT 3.1416 /* the frame's range: +-31416 x 1e-4 rad */

/* The bridge's codes are hal/linux's conversion codes, so its conversions are hal/linux's. */
_Static_assert(DR_BRIDGE_OK == HAL_LCM_OK && DR_BRIDGE_ENAN == HAL_LCM_ENONFINITE &&
                   DR_BRIDGE_ERANGE == HAL_LCM_ERANGE && DR_BRIDGE_EKIND == HAL_LCM_EKIND,
               "bridge and hal/linux conversion codes differ");

int32_t dr_bridge_q16(double x)
{
    return hal_lcm_q16(x);
}

int dr_bridge_fix_from_lcm(hal_fixation_t *out, const devreach_fixation_t *m)
{
    return hal_lcm_fixation_from_msg_within(out, m, PI_LIMIT);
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

int dr_bridge_clear_to_frame(hal_can_frame_t *f, const devreach_operator_clear_t *m)
{
    uint8_t joints;
    if (hal_lcm_operator_clear_from_msg(&joints, m) != HAL_LCM_OK)
        return DR_BRIDGE_ERANGE;
    return dr_frm_operator_clear_encode(f, joints) < 0 ? DR_BRIDGE_EFRAME : DR_BRIDGE_OK;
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
    hal_lcm_status_to_msg(m, &st->s, utime);
}
