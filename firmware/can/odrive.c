/* odrive.c: the ODrive CANSimple profile (see odrive.h); layouts come from frames.def. */
#include "firmware/can/odrive.h"

/* Common shape of a typed decoder: unpack m and report the node. */
static int unpack(int64_t *v, uint8_t *node, dr_msg_id_t m, const hal_can_frame_t *f)
{
    int rc = dr_msg_unpack(v, m, f);
    if (rc == DR_CAN_OK && node)
        *node = DR_ODRV_NODE_OF(f->id);
    return rc;
}

/* heartbeat fields -> Heartbeat (0x01). */
int dr_odrv_encode_heartbeat(hal_can_frame_t *f, uint8_t node, const dr_odrv_heartbeat_t *hb)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV_HEARTBEAT, Axis_Error)] = hb->axis_error;
    v[DR_SIGI(ODRV_HEARTBEAT, Axis_State)] = hb->axis_state;
    v[DR_SIGI(ODRV_HEARTBEAT, Procedure_Result)] = hb->procedure_result;
    v[DR_SIGI(ODRV_HEARTBEAT, Trajectory_Done_Flag)] = hb->traj_done;
    return dr_msg_pack(f, DR_MSG_ODRV_HEARTBEAT, node, v);
}

/* Heartbeat (0x01) -> fields, checked. */
int dr_odrv_decode_heartbeat(dr_odrv_heartbeat_t *hb, uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_HEARTBEAT, f);
    if (rc != DR_CAN_OK)
        return rc;
    hb->axis_error = (uint32_t)v[DR_SIGI(ODRV_HEARTBEAT, Axis_Error)];
    hb->axis_state = (uint8_t)v[DR_SIGI(ODRV_HEARTBEAT, Axis_State)];
    hb->procedure_result = (uint8_t)v[DR_SIGI(ODRV_HEARTBEAT, Procedure_Result)];
    hb->traj_done = (uint8_t)v[DR_SIGI(ODRV_HEARTBEAT, Trajectory_Done_Flag)];
    return DR_CAN_OK;
}

/* turns = rad / 2 pi (float32, one rounding). */
int dr_odrv_encode_estimates(hal_can_frame_t *f, uint8_t node, const dr_odrv_estimates_t *e)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV_ENCODER_ESTIMATES, Pos_Estimate)] = e->pos;
    v[DR_SIGI(ODRV_ENCODER_ESTIMATES, Vel_Estimate)] = e->vel;
    return dr_msg_pack(f, DR_MSG_ODRV_ENCODER_ESTIMATES, node, v);
}

/* rad = turns * 2 pi (Q15.16, one rounding), checked. */
int dr_odrv_decode_estimates(dr_odrv_estimates_t *e, uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_ENCODER_ESTIMATES, f);
    if (rc != DR_CAN_OK)
        return rc;
    e->pos = (dr_rad_q16_t)v[DR_SIGI(ODRV_ENCODER_ESTIMATES, Pos_Estimate)];
    e->vel = (dr_radps_q16_t)v[DR_SIGI(ODRV_ENCODER_ESTIMATES, Vel_Estimate)];
    return DR_CAN_OK;
}

/* requested_state -> Set_Axis_State (0x07). */
int dr_odrv_encode_set_axis_state(hal_can_frame_t *f, uint8_t node, uint32_t state)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV_SET_AXIS_STATE, Axis_Requested_State)] = state;
    return dr_msg_pack(f, DR_MSG_ODRV_SET_AXIS_STATE, node, v);
}

/* Set_Axis_State (0x07) -> requested_state. */
int dr_odrv_decode_set_axis_state(uint32_t *state, uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_SET_AXIS_STATE, f);
    if (rc == DR_CAN_OK)
        *state = (uint32_t)v[DR_SIGI(ODRV_SET_AXIS_STATE, Axis_Requested_State)];
    return rc;
}

/* (control_mode, input_mode) -> Set_Controller_Mode (0x0B). */
int dr_odrv_encode_set_controller_mode(hal_can_frame_t *f, uint8_t node, uint32_t control_mode,
                                       uint32_t input_mode)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV_SET_CONTROLLER_MODE, Control_Mode)] = control_mode;
    v[DR_SIGI(ODRV_SET_CONTROLLER_MODE, Input_Mode)] = input_mode;
    return dr_msg_pack(f, DR_MSG_ODRV_SET_CONTROLLER_MODE, node, v);
}

/* Set_Controller_Mode (0x0B) -> (control_mode, input_mode). */
int dr_odrv_decode_set_controller_mode(uint32_t *control_mode, uint32_t *input_mode,
                                       uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_SET_CONTROLLER_MODE, f);
    if (rc == DR_CAN_OK) {
        *control_mode = (uint32_t)v[DR_SIGI(ODRV_SET_CONTROLLER_MODE, Control_Mode)];
        *input_mode = (uint32_t)v[DR_SIGI(ODRV_SET_CONTROLLER_MODE, Input_Mode)];
    }
    return rc;
}

/* N m (Q15.16) -> float32, clamped to +-50 N m. */
int dr_odrv_encode_set_input_torque(hal_can_frame_t *f, uint8_t node, dr_nm_q16_t torque)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV_SET_INPUT_TORQUE, Input_Torque)] = torque;
    return dr_msg_pack(f, DR_MSG_ODRV_SET_INPUT_TORQUE, node, v);
}

/* float32 N m -> Q15.16, checked. */
int dr_odrv_decode_set_input_torque(dr_nm_q16_t *torque, uint8_t *node,
                                    const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_SET_INPUT_TORQUE, f);
    if (rc == DR_CAN_OK)
        *torque = (dr_nm_q16_t)v[DR_SIGI(ODRV_SET_INPUT_TORQUE, Input_Torque)];
    return rc;
}

/* Clear_Errors (0x18), identify 0. */
int dr_odrv_encode_clear_errors(hal_can_frame_t *f, uint8_t node)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    return dr_msg_pack(f, DR_MSG_ODRV_CLEAR_ERRORS, node, v);
}

/* Clear_Errors with DLC 0 (old firmware) or 1. */
int dr_odrv_decode_clear_errors(uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    if (f->dlc == 0u && !(f->flags & (HAL_CAN_EFF | HAL_CAN_RTR | HAL_CAN_ERR)) &&
        DR_ODRV_CMD_OF(f->id) == DR_ODRV_CLEAR_ERRORS && f->id <= 0x7FFu) {
        if (node)
            *node = DR_ODRV_NODE_OF(f->id);
        return DR_CAN_OK;
    }
    return unpack(v, node, DR_MSG_ODRV_CLEAR_ERRORS, f);
}

/* Estop (0x02), no payload. */
int dr_odrv_encode_estop(hal_can_frame_t *f, uint8_t node)
{
    return dr_msg_pack(f, DR_MSG_ODRV_ESTOP, node, 0);
}

/* ---- the profile ---- */

static unsigned odrv_arm(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 3u)
        return 0u;
    (void)dr_odrv_encode_set_controller_mode(&out[0], node, DR_ODRV_CONTROL_MODE_TORQUE,
                                             DR_ODRV_INPUT_MODE_PASSTHROUGH);
    (void)dr_odrv_encode_set_input_torque(&out[1], node, 0);
    (void)dr_odrv_encode_set_axis_state(&out[2], node, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    return 3u;
}

/* torque 0, then IDLE. */
static unsigned odrv_disarm(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 2u)
        return 0u;
    (void)dr_odrv_encode_set_input_torque(&out[0], node, 0);
    (void)dr_odrv_encode_set_axis_state(&out[1], node, DR_ODRV_AXIS_STATE_IDLE);
    return 2u;
}

/* Re-assert torque control + passthrough: the heartbeat does not tell the control mode. */
static unsigned odrv_refresh(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 1u)
        return 0u;
    (void)dr_odrv_encode_set_controller_mode(&out[0], node, DR_ODRV_CONTROL_MODE_TORQUE,
                                             DR_ODRV_INPUT_MODE_PASSTHROUGH);
    return 1u;
}

/* Clear_Errors. */
static unsigned odrv_clear(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 1u)
        return 0u;
    (void)dr_odrv_encode_clear_errors(&out[0], node);
    return 1u;
}

/* Set_Input_Torque. */
static int odrv_torque(hal_can_frame_t *out, uint8_t node, dr_nm_q16_t torque)
{
    return dr_odrv_encode_set_input_torque(out, node, torque);
}

/* Heartbeat -> closed_loop/error event, estimates -> pos/vel event; other ids: 0. */
static int odrv_decode(dr_drv_event_t *ev, const hal_can_frame_t *f)
{
    if (f->flags & (HAL_CAN_EFF | HAL_CAN_ERR) || f->id > 0x7FFu)
        return 0;
    uint8_t node = DR_ODRV_NODE_OF(f->id);
    if (node == DR_NODE_CONTROLLER || node == DR_NODE_HEAD)
        return 0;
    int rc;
    *ev = (dr_drv_event_t){0};
    switch (DR_ODRV_CMD_OF(f->id)) {
    case DR_ODRV_HEARTBEAT: {
        dr_odrv_heartbeat_t hb;
        if ((rc = dr_odrv_decode_heartbeat(&hb, &ev->node, f)) != DR_CAN_OK)
            return rc;
        ev->kind = DR_DRV_EV_HEARTBEAT;
        ev->closed_loop = hb.axis_state == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL;
        ev->error = hb.axis_error;
        return 1;
    }
    case DR_ODRV_GET_ENCODER_ESTIMATES: {
        dr_odrv_estimates_t e;
        if (f->flags & HAL_CAN_RTR)
            return 0; /* a request, not an answer */
        if ((rc = dr_odrv_decode_estimates(&e, &ev->node, f)) != DR_CAN_OK)
            return rc;
        ev->kind = DR_DRV_EV_ESTIMATE;
        ev->pos = e.pos;
        ev->vel = e.vel;
        return 1;
    }
    default:
        return 0;
    }
}

const dr_drv_profile_t dr_odrv_profile = {
    .name = "odrive-cansimple",
    .arm = odrv_arm,
    .disarm = odrv_disarm,
    .clear_errors = odrv_clear,
    .torque = odrv_torque,
    .decode = odrv_decode,
    .refresh = odrv_refresh,
};
