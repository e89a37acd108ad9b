/* frames.c: the codec tables built from frames.def, the generic pack/unpack, and devreach's
 * own typed frames (see frames.h). */
#include "firmware/can/frames.h"

/* DR_MINDLC of each message, + 1 (0: none given). */
static const uint8_t g_mindlc1[DR_MSG_COUNT] = {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment)
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)
#define DR_MINDLC(msg, n) [DR_MSG_##msg] = (uint8_t)((n) + 1),
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
#undef DR_MINDLC
};

/* Bytes the signals of each message cover: max over its signals of ceil((start + len) / 8). */
#define DR_COVER(start, len) ((uint8_t)(((start) + (len) + 7) / 8))
static const uint8_t g_cover[DR_SIG_COUNT] = {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment)
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)                \
    DR_COVER(start, len),
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
};

/* The description's text (names, units, comments, senders) serves the DBC generator and the
 * host tools; a build with DR_CAN_NO_TEXT (the Cortex-M images: 6 KB of flash) keeps every
 * number of the tables and leaves the text empty. */
#ifdef DR_CAN_NO_TEXT
#define DR_CAN_TEXT(s) ""
#else
#define DR_CAN_TEXT(s) s
#endif

const dr_msg_desc_t dr_msg_desc[DR_MSG_COUNT] = {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment)                                \
    {DR_CAN_TEXT(#sym), (id), (dlc), (per_node), (uint8_t)DR_SIG_FIRST_##sym,                     \
     DR_CAN_TEXT(sender), DR_CAN_TEXT(receivers), DR_CAN_TEXT(comment)},
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
};

const dr_sig_desc_t dr_sig_desc[DR_SIG_COUNT] = {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment)
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)                \
    {DR_CAN_TEXT(#name), (uint8_t)DR_MSG_##msg, (start), (len), (kind), (fw), (fn), (fd), (mn),  \
     (mx), (fs), DR_CAN_TEXT(unit), DR_CAN_TEXT(comment)},
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
};

/* n = first(m + 1) - first(m). */
unsigned dr_msg_nsigs(dr_msg_id_t m)
{
    if ((unsigned)m >= DR_MSG_COUNT)
        return 0u;
    unsigned next = (unsigned)m + 1u < DR_MSG_COUNT ? dr_msg_desc[m + 1].first_sig
                                                    : (unsigned)DR_SIG_COUNT;
    return next - dr_msg_desc[m].first_sig;
}

/* id = per_node ? node << 5 | cmd : id. */
uint32_t dr_msg_can_id(dr_msg_id_t m, uint8_t node)
{
    const dr_msg_desc_t *d = &dr_msg_desc[m];
    return d->per_node ? DR_ODRV_ID(node & 0x3Fu, d->id) : d->id;
}

/* own frames dlc; ODrive messages DR_MINDLC, else max ceil((start + len) / 8). */
unsigned dr_msg_min_dlc(dr_msg_id_t m)
{
    if ((unsigned)m >= DR_MSG_COUNT)
        return 8u;
    const dr_msg_desc_t *d = &dr_msg_desc[m];
    if (!d->per_node)
        return d->dlc;
    if (g_mindlc1[m])
        return (uint8_t)(g_mindlc1[m] - 1u);
    unsigned c = 0;
    unsigned n = dr_msg_nsigs(m);
    for (unsigned i = 0; i < n; i++)
        if (g_cover[d->first_sig + i] > c)
            c = g_cover[d->first_sig + i];
    return c;
}

/* own frames: always; DR_PN_ODRV: both; DR_PN_ODRV06 / 05: that version only. */
int dr_msg_in_version(dr_msg_id_t m, unsigned ver)
{
    if ((unsigned)m >= DR_MSG_COUNT)
        return 0;
    switch (dr_msg_desc[m].per_node) {
    case DR_PN_OWN:
    case DR_PN_ODRV:
        return 1;
    case DR_PN_ODRV06:
        return ver == DR_ODRV_V06;
    case DR_PN_ODRV05:
        return ver == DR_ODRV_V05;
    default:
        return 0;
    }
}

/* Linear search: own ids first (exact), then ODrive cmd ids of version ver on driver nodes. */
int dr_msg_find_v(uint32_t can_id, unsigned ver, uint8_t *node)
{
    if (can_id > 0x7FFu)
        return DR_CAN_EID;
    for (unsigned m = 0; m < DR_MSG_COUNT; m++)
        if (!dr_msg_desc[m].per_node && dr_msg_desc[m].id == can_id)
            return (int)m;
    uint8_t n = DR_ODRV_NODE_OF(can_id);
    if (n == DR_NODE_CONTROLLER || n == DR_NODE_HEAD)
        return DR_CAN_EID;
    for (unsigned m = 0; m < DR_MSG_COUNT; m++)
        if (dr_msg_desc[m].per_node && dr_msg_desc[m].id == DR_ODRV_CMD_OF(can_id) &&
            dr_msg_in_version((dr_msg_id_t)m, ver)) {
            if (node)
                *node = n;
            return (int)m;
        }
    return DR_CAN_EID;
}

/* dr_msg_find_v(can_id, 0.6). */
int dr_msg_find(uint32_t can_id, uint8_t *node)
{
    return dr_msg_find_v(can_id, DR_ODRV_V06, node);
}

/* round(n / d) for d > 0, ties away from zero; 32-bit division when |n| + d / 2 and d fit
 * (the M4 has no 64-bit divide), 2^k denominators by a shift: the same quotient. */
static int64_t div_round(int64_t n, int64_t d)
{
    uint64_t a = n >= 0 ? (uint64_t)n : (uint64_t)0 - (uint64_t)n;
    uint64_t ah = a + (uint64_t)(d / 2), q;
    if (d == 65536)
        q = ah >> 16;
    else if ((ah >> 32) == 0u && ((uint64_t)d >> 32) == 0u)
        q = (uint32_t)ah / (uint32_t)d;
    else
        q = ah / (uint64_t)d;
    return n >= 0 ? (int64_t)q : -(int64_t)q;
}

/* clamp(x, lo, hi). */
static int64_t clamp64(int64_t x, int64_t lo, int64_t hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* raw = fw (RAW) or round(fw * fac_den / (fac_num * 2^16)) (Q16), clamped to [min, max];
 * float kind: the bits of float32(fw / f32_scale) with fw clamped to [min, max] * f32_scale. */
static uint32_t sig_to_raw(const dr_sig_desc_t *s, int64_t fw, int *clamped)
{
    if (s->kind == DR_SK_F) {
        int64_t lo = s->min * s->f32_scale, hi = s->max * s->f32_scale;
        int64_t v = clamp64(fw, lo, hi);
        v = clamp64(v, INT32_MIN, INT32_MAX);
        *clamped += v != fw;
        uint32_t bits;
        if (s->f32_scale == DR_Q16_ONE)
            (void)dr_q16_to_f32(&bits, (dr_q16_t)v);
        else
            (void)dr_q16_to_f32_div(&bits, (dr_q16_t)v, s->f32_scale);
        return bits;
    }
    int64_t raw = fw;
    if (s->fw == DR_FW_Q16)
        raw = div_round(fw * s->fac_den, (int64_t)s->fac_num * 65536);
    int64_t r = clamp64(raw, s->min, s->max);
    *clamped += r != raw;
    return (uint32_t)(uint64_t)r;
}

/* Inverse of sig_to_raw with checks: DR_CAN_OK, ENAN, EINF, ERANGE. */
static int sig_from_raw(const dr_sig_desc_t *s, uint32_t raw, int64_t *fw)
{
    if (s->kind == DR_SK_F) {
        dr_q16_t q;
        int rc = dr_f32_to_q16_scaled(&q, raw, s->f32_scale);
        if (rc == DR_F32_ENAN)
            return DR_CAN_ENAN;
        if (rc == DR_F32_EINF)
            return DR_CAN_EINF;
        if (rc != DR_F32_OK || q < s->min * s->f32_scale || q > s->max * s->f32_scale)
            return DR_CAN_ERANGE;
        *fw = q;
        return DR_CAN_OK;
    }
    int64_t v;
    if (s->kind == DR_SK_S && s->len < 64u && (raw >> (s->len - 1u)) & 1u)
        v = (int64_t)raw - ((int64_t)1 << s->len); /* sign-extend */
    else
        v = (int64_t)raw;
    if (v < s->min || v > s->max)
        return DR_CAN_ERANGE;
    if (s->fw == DR_FW_Q16)
        v = dr_sat32(div_round(v * s->fac_num * 65536, s->fac_den));
    *fw = v;
    return DR_CAN_OK;
}

/* Index of the first signal after message m's. */
static unsigned sig_end(unsigned m)
{
    return m + 1u < DR_MSG_COUNT ? dr_msg_desc[m + 1u].first_sig : (unsigned)DR_SIG_COUNT;
}

/* Payload as a little-endian 64-bit word, kept as two 32-bit halves (lo = bytes 0-3, hi =
 * bytes 4-7); signal = bits [start, start + len), len <= 32. */
int dr_msg_pack(hal_can_frame_t *f, dr_msg_id_t m, uint8_t node, const int64_t *fw)
{
    if ((unsigned)m >= DR_MSG_COUNT)
        return DR_CAN_EARG;
    const dr_msg_desc_t *d = &dr_msg_desc[m];
    uint32_t lo = 0u, hi = 0u;
    int clamped = 0;
    unsigned first = d->first_sig, end = sig_end((unsigned)m);
    for (unsigned i = first; i < end; i++) {
        const dr_sig_desc_t *s = &dr_sig_desc[i];
        uint32_t raw = sig_to_raw(s, fw[i - first], &clamped);
        unsigned st = s->start;
        if (s->len < 32u)
            raw &= (1u << s->len) - 1u;
        if (st >= 32u) {
            hi |= raw << (st - 32u);
        } else {
            lo |= raw << st;
            if (st)
                hi |= raw >> (32u - st);
        }
    }
    f->id = d->per_node ? DR_ODRV_ID(node & 0x3Fu, d->id) : d->id;
    f->dlc = d->dlc;
    f->flags = 0;
    if (d->dlc < 8u) { /* the bytes past the DLC are zero */
        uint32_t keep = d->dlc >= 4u ? 32u : 8u * d->dlc;
        lo = keep >= 32u ? lo : lo & ((1u << keep) - 1u);
        keep = d->dlc > 4u ? 8u * (d->dlc - 4u) : 0u;
        hi = hi & ((1u << keep) - 1u); /* keep < 32 */
    }
    f->data[0] = (uint8_t)lo;
    f->data[1] = (uint8_t)(lo >> 8);
    f->data[2] = (uint8_t)(lo >> 16);
    f->data[3] = (uint8_t)(lo >> 24);
    f->data[4] = (uint8_t)hi;
    f->data[5] = (uint8_t)(hi >> 8);
    f->data[6] = (uint8_t)(hi >> 16);
    f->data[7] = (uint8_t)(hi >> 24);
    return clamped;
}

/* kind, id, DLC, then each signal: raw -> firmware value with its checks. */
int dr_msg_unpack(int64_t *fw, dr_msg_id_t m, const hal_can_frame_t *f)
{
    if ((unsigned)m >= DR_MSG_COUNT)
        return DR_CAN_EARG;
    const dr_msg_desc_t *d = &dr_msg_desc[m];
    if (f->flags & (HAL_CAN_EFF | HAL_CAN_RTR | HAL_CAN_ERR))
        return DR_CAN_EKIND;
    uint32_t want = d->per_node ? DR_ODRV_ID(DR_ODRV_NODE_OF(f->id), d->id) : d->id;
    if (f->id != want)
        return DR_CAN_EID;
    /* (the minimum DLC is at most 8: a full frame needs no look-up) */
    if (d->per_node ? (f->dlc > 8u || (f->dlc < 8u && f->dlc < dr_msg_min_dlc(m)))
                    : f->dlc != d->dlc)
        return DR_CAN_EDLC;
    uint32_t lo = 0u, hi = 0u;
    if (f->dlc >= 8u) {
        lo = (uint32_t)f->data[0] | (uint32_t)f->data[1] << 8 | (uint32_t)f->data[2] << 16 |
             (uint32_t)f->data[3] << 24;
        hi = (uint32_t)f->data[4] | (uint32_t)f->data[5] << 8 | (uint32_t)f->data[6] << 16 |
             (uint32_t)f->data[7] << 24;
    } else {
        for (unsigned b = 0; b < f->dlc; b++) {
            if (b < 4u)
                lo |= (uint32_t)f->data[b] << (8u * b);
            else
                hi |= (uint32_t)f->data[b] << (8u * (b - 4u));
        }
    }
    unsigned first = d->first_sig, end = sig_end((unsigned)m);
    for (unsigned i = first; i < end; i++) {
        const dr_sig_desc_t *s = &dr_sig_desc[i];
        unsigned st = s->start;
        uint32_t raw = st >= 32u ? hi >> (st - 32u)
                                 : (st ? (lo >> st) | (hi << (32u - st)) : lo);
        if (s->len < 32u)
            raw &= (1u << s->len) - 1u;
        int rc = sig_from_raw(s, raw, &fw[i - first]);
        if (rc != DR_CAN_OK)
            return rc;
    }
    return DR_CAN_OK;
}

/* ---- own frames ---- */

int dr_frm_ctrl_hb_encode(hal_can_frame_t *f, const dr_frm_ctrl_hb_t *hb)
{
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
    v[DR_SIGI(CTRL_HEARTBEAT, Mode)] = hb->mode;
    v[DR_SIGI(CTRL_HEARTBEAT, Phase)] = hb->phase;
    v[DR_SIGI(CTRL_HEARTBEAT, Faults)] = hb->faults;
    v[DR_SIGI(CTRL_HEARTBEAT, Trials)] = hb->trials;
    return dr_msg_pack(f, DR_MSG_CTRL_HEARTBEAT, 0, v);
}

/* Ctrl_Heartbeat -> dr_frm_ctrl_hb_t. */
int dr_frm_ctrl_hb_decode(dr_frm_ctrl_hb_t *hb, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = dr_msg_unpack(v, DR_MSG_CTRL_HEARTBEAT, f);
    if (rc != DR_CAN_OK)
        return rc;
    hb->mode = (uint8_t)v[DR_SIGI(CTRL_HEARTBEAT, Mode)];
    hb->phase = (uint8_t)v[DR_SIGI(CTRL_HEARTBEAT, Phase)];
    hb->faults = (uint16_t)v[DR_SIGI(CTRL_HEARTBEAT, Faults)];
    hb->trials = (uint32_t)v[DR_SIGI(CTRL_HEARTBEAT, Trials)];
    return DR_CAN_OK;
}

/* status -> Ctrl_Status_Joints, Ctrl_Status_Act, Ctrl_Status_Torque. */
int dr_frm_status_encode(hal_can_frame_t f[3], const hal_arm_status_t *s)
{
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
    int c = 0;
    v[DR_SIGI(CTRL_STATUS_JOINTS, Q_Shoulder)] = s->q[0];
    v[DR_SIGI(CTRL_STATUS_JOINTS, Q_Elbow)] = s->q[1];
    v[DR_SIGI(CTRL_STATUS_JOINTS, Qd_Shoulder)] = s->qd[0];
    v[DR_SIGI(CTRL_STATUS_JOINTS, Qd_Elbow)] = s->qd[1];
    c += dr_msg_pack(&f[0], DR_MSG_CTRL_STATUS_JOINTS, 0, v);
    for (unsigned i = 0; i < 4u; i++)
        v[DR_SIGI(CTRL_STATUS_ACT, C1) + i] = s->c[i];
    c += dr_msg_pack(&f[1], DR_MSG_CTRL_STATUS_ACT, 0, v);
    v[DR_SIGI(CTRL_STATUS_TORQUE, Torque_Shoulder)] = s->torque[0];
    v[DR_SIGI(CTRL_STATUS_TORQUE, Torque_Elbow)] = s->torque[1];
    v[DR_SIGI(CTRL_STATUS_TORQUE, Can_Rejected)] =
        s->can_rejected > 65535u ? 65535 : s->can_rejected;
    v[DR_SIGI(CTRL_STATUS_TORQUE, Fix_Rejected)] =
        s->fix_rejected > 65535u ? 65535 : s->fix_rejected;
    c += dr_msg_pack(&f[2], DR_MSG_CTRL_STATUS_TORQUE, 0, v);
    return c;
}

/* one Ctrl_Status_* frame -> its fields of the status. */
int dr_frm_status_decode(hal_arm_status_t *s, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int m = dr_msg_find(f->id, 0);
    int rc;
    switch (m) {
    case DR_MSG_CTRL_STATUS_JOINTS:
        if ((rc = dr_msg_unpack(v, DR_MSG_CTRL_STATUS_JOINTS, f)) != DR_CAN_OK)
            return rc;
        s->q[0] = (dr_rad_q16_t)v[DR_SIGI(CTRL_STATUS_JOINTS, Q_Shoulder)];
        s->q[1] = (dr_rad_q16_t)v[DR_SIGI(CTRL_STATUS_JOINTS, Q_Elbow)];
        s->qd[0] = (dr_radps_q16_t)v[DR_SIGI(CTRL_STATUS_JOINTS, Qd_Shoulder)];
        s->qd[1] = (dr_radps_q16_t)v[DR_SIGI(CTRL_STATUS_JOINTS, Qd_Elbow)];
        return DR_CAN_OK;
    case DR_MSG_CTRL_STATUS_ACT:
        if ((rc = dr_msg_unpack(v, DR_MSG_CTRL_STATUS_ACT, f)) != DR_CAN_OK)
            return rc;
        for (unsigned i = 0; i < 4u; i++)
            s->c[i] = (dr_act_q16_t)v[DR_SIGI(CTRL_STATUS_ACT, C1) + i];
        return DR_CAN_OK;
    case DR_MSG_CTRL_STATUS_TORQUE:
        if ((rc = dr_msg_unpack(v, DR_MSG_CTRL_STATUS_TORQUE, f)) != DR_CAN_OK)
            return rc;
        s->torque[0] = (dr_nm_q16_t)v[DR_SIGI(CTRL_STATUS_TORQUE, Torque_Shoulder)];
        s->torque[1] = (dr_nm_q16_t)v[DR_SIGI(CTRL_STATUS_TORQUE, Torque_Elbow)];
        s->can_rejected = (uint32_t)v[DR_SIGI(CTRL_STATUS_TORQUE, Can_Rejected)];
        s->fix_rejected = (uint32_t)v[DR_SIGI(CTRL_STATUS_TORQUE, Fix_Rejected)];
        return DR_CAN_OK;
    default:
        return DR_CAN_EID;
    }
}

/* (look_at, seq) -> Gaze_Request. */
int dr_frm_gaze_encode(hal_can_frame_t *f, uint8_t look_at, uint32_t seq)
{
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
    v[DR_SIGI(GAZE_REQUEST, Look_At)] = look_at;
    v[DR_SIGI(GAZE_REQUEST, Seq)] = seq;
    return dr_msg_pack(f, DR_MSG_GAZE_REQUEST, 0, v);
}

/* Gaze_Request -> (look_at, seq). */
int dr_frm_gaze_decode(uint8_t *look_at, uint32_t *seq, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = dr_msg_unpack(v, DR_MSG_GAZE_REQUEST, f);
    if (rc != DR_CAN_OK)
        return rc;
    *look_at = (uint8_t)v[DR_SIGI(GAZE_REQUEST, Look_At)];
    *seq = (uint32_t)v[DR_SIGI(GAZE_REQUEST, Seq)];
    return DR_CAN_OK;
}

/* fixation -> Head_Fixation (seq mod 256). */
int dr_frm_fix_encode(hal_can_frame_t *f, const hal_fixation_t *fx)
{
    int64_t v[DR_MSG_MAX_SIGS]; /* every signal set below */
    v[DR_SIGI(HEAD_FIXATION, Kind)] = fx->kind;
    v[DR_SIGI(HEAD_FIXATION, Seq)] = fx->seq & 0xFFu;
    v[DR_SIGI(HEAD_FIXATION, Pan)] = fx->pan;
    v[DR_SIGI(HEAD_FIXATION, Tilt)] = fx->tilt;
    v[DR_SIGI(HEAD_FIXATION, Confidence)] = fx->confidence;
    return dr_msg_pack(f, DR_MSG_HEAD_FIXATION, 0, v);
}

/* (magic, joints) -> Operator_Clear. */
int dr_frm_operator_clear_encode(hal_can_frame_t *f, uint8_t joints)
{
    int64_t v[DR_MSG_MAX_SIGS] = {0};
    v[DR_SIGI(OPERATOR_CLEAR, Magic)] = DR_FRM_OPERATOR_MAGIC;
    v[DR_SIGI(OPERATOR_CLEAR, Joints)] = joints;
    return dr_msg_pack(f, DR_MSG_OPERATOR_CLEAR, 0, v);
}

/* Operator_Clear -> joints (magic checked). */
int dr_frm_operator_clear_decode(uint8_t *joints, const hal_can_frame_t *f)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = dr_msg_unpack(v, DR_MSG_OPERATOR_CLEAR, f);
    if (rc != DR_CAN_OK)
        return rc;
    if ((uint32_t)v[DR_SIGI(OPERATOR_CLEAR, Magic)] != DR_FRM_OPERATOR_MAGIC)
        return DR_CAN_ERANGE;
    *joints = (uint8_t)v[DR_SIGI(OPERATOR_CLEAR, Joints)];
    return DR_CAN_OK;
}

/* d = (seq8 - last) mod 256; last + d (d < 128) or last - (256 - d). */
uint32_t dr_frm_seq_extend(uint32_t last, uint8_t seq8)
{
    if (last == DR_FRM_SEQ_NONE)
        return seq8;
    uint32_t d = (uint32_t)(seq8 - (uint8_t)last) & 0xFFu;
    return d < 128u ? last + d : last - (256u - d);
}

/* Head_Fixation -> fixation (t_us = arrival, seq extended, state forward only). */
int dr_frm_fix_decode(hal_fixation_t *fx, const hal_can_frame_t *f, dr_us_t now_us,
                      uint32_t *seq_state)
{
    int64_t v[DR_MSG_MAX_SIGS];
    int rc = dr_msg_unpack(v, DR_MSG_HEAD_FIXATION, f);
    if (rc != DR_CAN_OK)
        return rc;
    uint32_t seq = dr_frm_seq_extend(*seq_state, (uint8_t)v[DR_SIGI(HEAD_FIXATION, Seq)]);
    if (*seq_state == DR_FRM_SEQ_NONE || (int32_t)(seq - *seq_state) > 0)
        *seq_state = seq;
    fx->t_us = now_us;
    fx->seq = seq;
    fx->kind = (uint8_t)v[DR_SIGI(HEAD_FIXATION, Kind)];
    fx->pan = (dr_rad_q16_t)v[DR_SIGI(HEAD_FIXATION, Pan)];
    fx->tilt = (dr_rad_q16_t)v[DR_SIGI(HEAD_FIXATION, Tilt)];
    fx->confidence = (dr_q16_t)v[DR_SIGI(HEAD_FIXATION, Confidence)];
    return DR_CAN_OK;
}
