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
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
    v[DR_SIGI(ODRV_HEARTBEAT, Axis_Error)] = hb->axis_error;
    v[DR_SIGI(ODRV_HEARTBEAT, Axis_State)] = hb->axis_state;
    v[DR_SIGI(ODRV_HEARTBEAT, Procedure_Result)] = hb->procedure_result;
    v[DR_SIGI(ODRV_HEARTBEAT, Trajectory_Done_Flag)] = hb->traj_done != 0;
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

/* 0.5 heartbeat fields -> Heartbeat (0x01, 0.5 layout). */
int dr_odrv05_encode_heartbeat(hal_can_frame_t *f, uint8_t node, const dr_odrv05_heartbeat_t *hb)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV05_HEARTBEAT, Axis_Error)] = hb->axis_error;
    v[DR_SIGI(ODRV05_HEARTBEAT, Axis_State)] = hb->axis_state;
    v[DR_SIGI(ODRV05_HEARTBEAT, Motor_Error_Flag)] = hb->motor_error != 0;
    v[DR_SIGI(ODRV05_HEARTBEAT, Encoder_Error_Flag)] = hb->encoder_error != 0;
    v[DR_SIGI(ODRV05_HEARTBEAT, Controller_Error_Flag)] = hb->controller_error != 0;
    v[DR_SIGI(ODRV05_HEARTBEAT, Trajectory_Done_Flag)] = hb->traj_done != 0;
    return dr_msg_pack(f, DR_MSG_ODRV05_HEARTBEAT, node, v);
}

/* Heartbeat (0x01, 0.5 layout) -> fields, checked. */
int dr_odrv05_decode_heartbeat(dr_odrv05_heartbeat_t *hb, uint8_t *node,
                               const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV05_HEARTBEAT, f);
    if (rc != DR_CAN_OK)
        return rc;
    hb->axis_error = (uint32_t)v[DR_SIGI(ODRV05_HEARTBEAT, Axis_Error)];
    hb->axis_state = (uint8_t)v[DR_SIGI(ODRV05_HEARTBEAT, Axis_State)];
    hb->motor_error = (uint8_t)v[DR_SIGI(ODRV05_HEARTBEAT, Motor_Error_Flag)];
    hb->encoder_error = (uint8_t)v[DR_SIGI(ODRV05_HEARTBEAT, Encoder_Error_Flag)];
    hb->controller_error = (uint8_t)v[DR_SIGI(ODRV05_HEARTBEAT, Controller_Error_Flag)];
    hb->traj_done = (uint8_t)v[DR_SIGI(ODRV05_HEARTBEAT, Trajectory_Done_Flag)];
    return DR_CAN_OK;
}

/* turns = rad / 2 pi (float32, one rounding). */
int dr_odrv_encode_estimates(hal_can_frame_t *f, uint8_t node, const dr_odrv_estimates_t *e)
{
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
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
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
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
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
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
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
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

/* Clear_Errors of 0.5: no payload. */
int dr_odrv05_encode_clear_errors(hal_can_frame_t *f, uint8_t node)
{
    return dr_msg_pack(f, DR_MSG_ODRV05_CLEAR_ERRORS, node, 0);
}

/* Clear_Errors with DLC 0 (0.5, 0.5 tools) to 8 (frames.def: DR_MINDLC 0); identify ignored. */
int dr_odrv_decode_clear_errors(uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    return unpack(v, node, DR_MSG_ODRV_CLEAR_ERRORS, f);
}

/* Estop (0x02), no payload. */
int dr_odrv_encode_estop(hal_can_frame_t *f, uint8_t node)
{
    return dr_msg_pack(f, DR_MSG_ODRV_ESTOP, node, 0);
}

/* RTR Get_Version, DLC 8 (the answer's length). */
int dr_odrv_encode_get_version_request(hal_can_frame_t *f, uint8_t node)
{
    *f = (hal_can_frame_t){0};
    f->id = DR_ODRV_ID(node & 0x3Fu, DR_ODRV_GET_VERSION);
    f->dlc = 8;
    f->flags = HAL_CAN_RTR;
    return 0;
}

/* version fields -> Get_Version (0x00). */
int dr_odrv_encode_version(hal_can_frame_t *f, uint8_t node, const dr_odrv_version_t *ver)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    const uint8_t b[8] = {ver->protocol, ver->hw_major, ver->hw_minor, ver->hw_variant,
                          ver->fw_major, ver->fw_minor, ver->fw_revision, ver->fw_unreleased};
    for (unsigned i = 0; i < 8u; i++)
        v[DR_SIGI(ODRV_GET_VERSION, Protocol_Version) + i] = b[i];
    return dr_msg_pack(f, DR_MSG_ODRV_GET_VERSION, node, v);
}

/* Get_Version (0x00) -> version fields. */
int dr_odrv_decode_version(dr_odrv_version_t *ver, uint8_t *node, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_GET_VERSION, f);
    if (rc != DR_CAN_OK)
        return rc;
    unsigned i0 = DR_SIGI(ODRV_GET_VERSION, Protocol_Version);
    ver->protocol = (uint8_t)v[i0];
    ver->hw_major = (uint8_t)v[i0 + 1];
    ver->hw_minor = (uint8_t)v[i0 + 2];
    ver->hw_variant = (uint8_t)v[i0 + 3];
    ver->fw_major = (uint8_t)v[i0 + 4];
    ver->fw_minor = (uint8_t)v[i0 + 5];
    ver->fw_revision = (uint8_t)v[i0 + 6];
    ver->fw_unreleased = (uint8_t)v[i0 + 7];
    return DR_CAN_OK;
}

/* turns = rad / 2 pi -> Set_Absolute_Position (0x19). */
int dr_odrv_encode_set_absolute_position(hal_can_frame_t *f, uint8_t node, dr_rad_q16_t pos)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(ODRV_SET_ABSOLUTE_POSITION, Position)] = pos;
    return dr_msg_pack(f, DR_MSG_ODRV_SET_ABSOLUTE_POSITION, node, v);
}

/* Set_Absolute_Position (0x19) -> rad. */
int dr_odrv_decode_set_absolute_position(dr_rad_q16_t *pos, uint8_t *node,
                                         const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = unpack(v, node, DR_MSG_ODRV_SET_ABSOLUTE_POSITION, f);
    if (rc == DR_CAN_OK)
        *pos = (dr_rad_q16_t)v[DR_SIGI(ODRV_SET_ABSOLUTE_POSITION, Position)];
    return rc;
}

/* ---- the profiles ---- */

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

/* Clear_Errors (0.6: DLC 1). */
static unsigned odrv_clear(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 1u)
        return 0u;
    (void)dr_odrv_encode_clear_errors(&out[0], node);
    return 1u;
}

/* Clear_Errors (0.5: DLC 0). */
static unsigned odrv05_clear(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 1u)
        return 0u;
    (void)dr_odrv05_encode_clear_errors(&out[0], node);
    return 1u;
}

/* RTR Get_Version. */
static unsigned odrv_query_version(hal_can_frame_t *out, unsigned max, uint8_t node)
{
    if (max < 1u)
        return 0u;
    (void)dr_odrv_encode_get_version_request(&out[0], node);
    return 1u;
}

/* Set_Absolute_Position. */
static unsigned odrv_set_position(hal_can_frame_t *out, unsigned max, uint8_t node,
                                  dr_rad_q16_t pos)
{
    if (max < 1u)
        return 0u;
    (void)dr_odrv_encode_set_absolute_position(&out[0], node, pos);
    return 1u;
}

/* Set_Input_Torque. */
static int odrv_torque(hal_can_frame_t *out, uint8_t node, dr_nm_q16_t torque)
{
    return dr_odrv_encode_set_input_torque(out, node, torque);
}

/* Heartbeat (of version ver) -> closed_loop/error event, estimates -> pos/vel event, (0.6)
 * Get_Version -> version event; other ids: 0. */
static int decode_v(dr_drv_event_t *ev, const hal_can_frame_t *f, unsigned ver)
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
        uint32_t err;
        uint8_t st;
        if (f->flags & HAL_CAN_RTR)
            return 0;
        if (ver == DR_ODRV_V05) {
            dr_odrv05_heartbeat_t hb;
            rc = dr_odrv05_decode_heartbeat(&hb, &ev->node, f);
            err = hb.axis_error;
            st = hb.axis_state;
        } else {
            dr_odrv_heartbeat_t hb;
            rc = dr_odrv_decode_heartbeat(&hb, &ev->node, f);
            err = hb.axis_error;
            st = hb.axis_state;
        }
        if (rc != DR_CAN_OK)
            return rc;
        ev->kind = DR_DRV_EV_HEARTBEAT;
        ev->state = st;
        ev->closed_loop = st == DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL;
        ev->unknown_state = st > DR_ODRV_AXIS_STATE_KNOWN_MAX;
        ev->error = err;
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
    case DR_ODRV_GET_VERSION: {
        dr_odrv_version_t v;
        if (f->flags & HAL_CAN_RTR)
            return 0;
        if (ver == DR_ODRV_V05) {
            /* 0.5 has no Get_Version (cmd 0 is CANopen NMT there): an answer means a 0.6
             * board on a bus configured for 0.5; report it as such */
            if (f->dlc != 8u)
                return 0;
        }
        if ((rc = dr_odrv_decode_version(&v, &ev->node, f)) != DR_CAN_OK)
            return rc;
        ev->kind = DR_DRV_EV_VERSION;
        ev->ver_major = v.fw_major;
        ev->ver_minor = v.fw_minor;
        ev->ver_rev = v.fw_revision;
        return 1;
    }
    default:
        return 0;
    }
}

/* decode_v(0.6). */
static int odrv_decode(dr_drv_event_t *ev, const hal_can_frame_t *f)
{
    return decode_v(ev, f, DR_ODRV_V06);
}

/* decode_v(0.5). */
static int odrv05_decode(dr_drv_event_t *ev, const hal_can_frame_t *f)
{
    return decode_v(ev, f, DR_ODRV_V05);
}

const dr_drv_profile_t dr_odrv_profile = {
    .name = "odrive-cansimple-0.6",
    .arm = odrv_arm,
    .disarm = odrv_disarm,
    .clear_errors = odrv_clear,
    .torque = odrv_torque,
    .decode = odrv_decode,
    .refresh = odrv_refresh,
    .query_version = odrv_query_version,
    .set_position = odrv_set_position,
    .recoverable_errors = DR_ODRV_RECOVERABLE_ERRORS,
    .version = DR_ODRV_V06,
    .fw_major = 0,
    .fw_minor = 6,
};

const dr_drv_profile_t dr_odrv05_profile = {
    .name = "odrive-cansimple-0.5",
    .arm = odrv_arm,
    .disarm = odrv_disarm,
    .clear_errors = odrv05_clear,
    .torque = odrv_torque,
    .decode = odrv05_decode,
    .refresh = odrv_refresh,
    .query_version = 0,
    .set_position = 0,
    .recoverable_errors = DR_ODRV05_RECOVERABLE_ERRORS,
    .version = DR_ODRV_V05,
    .fw_major = 0,
    .fw_minor = 5,
};

/* 0.5 or 0.6. */
const dr_drv_profile_t *dr_odrv_profile_of(unsigned ver)
{
    return ver == DR_ODRV_V05 ? &dr_odrv05_profile : (ver == DR_ODRV_V06 ? &dr_odrv_profile : 0);
}
