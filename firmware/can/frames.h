/* frames.h: the table-driven CAN codec of devreach, built from firmware/can/frames.def (the one
 * description of every frame, from which tools/devreach.dbc is generated), and the typed
 * encoders/decoders of devreach's own frames (controller heartbeat and status, gaze request,
 * head fixation). The ODrive frames' typed API is in firmware/can/odrive.h.
 *
 * Every decoder checks the frame kind (no RTR/EFF/ERR), the DLC, NaN and infinity in float32
 * fields and each signal's [min, max]; each failure has its own DR_CAN_E* code so the caller
 * can count it. Encoders clamp to [min, max] and report how many signals they clamped. */
#ifndef DR_FRAMES_H
#define DR_FRAMES_H

#include <stdint.h>

#include "firmware/can/f32.h"
#include "firmware/can/odrive_proto.h"
#include "common/fixed.h"
#include "hal/can.h"
#include "hal/fixation.h"
#include "hal/telemetry.h"

/* Codec return codes (the float ones equal DR_F32_*). */
#define DR_CAN_OK 0
#define DR_CAN_EDLC (-1)     /* wrong data length code */
#define DR_CAN_ENAN (-2)     /* a float32 field is NaN */
#define DR_CAN_EINF (-3)     /* a float32 field is infinite */
#define DR_CAN_ERANGE (-4)   /* a field is outside its [min, max] */
#define DR_CAN_EID (-5)      /* not the frame this decoder reads (or an unknown id) */
#define DR_CAN_EKIND (-6)    /* RTR, 29-bit or error frame where a data frame was expected */
#define DR_CAN_EARG (-7)     /* bad argument (message index, node) */

/* Signal kinds and firmware views (see frames.def). */
#define DR_SK_U 0
#define DR_SK_S 1
#define DR_SK_F 2
#define DR_FW_RAW 0
#define DR_FW_Q16 1

/* Kinds of message (frames.def's per_node). */
#define DR_PN_OWN 0u    /* devreach's own frame: the whole CAN id */
#define DR_PN_ODRV 1u   /* ODrive CANSimple, 0.5 and 0.6: per node */
#define DR_PN_ODRV06 2u /* ODrive CANSimple 0.6 only */
#define DR_PN_ODRV05 3u /* ODrive CANSimple 0.5 only */

/* Message indices: DR_MSG_<sym>. */
typedef enum {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment) DR_MSG_##sym,
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
    DR_MSG_COUNT
} dr_msg_id_t;

/* Signal indices: DR_SIG_<msg>_<name> (global), DR_SIG_FIRST_<msg> (the message's first). */
typedef enum {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment)                                \
    DR_SIG_FIRST_##sym, DR_SIG_BACK_##sym = DR_SIG_FIRST_##sym - 1,
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)                \
    DR_SIG_##msg##_##name,
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
    DR_SIG_COUNT
} dr_sig_id_t;

/* Index of a signal inside its message's value array. */
#define DR_SIGI(msg, name) ((unsigned)(DR_SIG_##msg##_##name - DR_SIG_FIRST_##msg))

/* Most signals a message has. */
#define DR_MSG_MAX_SIGS 8

typedef struct {
    const char *name;      /* the symbol in frames.def */
    uint32_t id;           /* CAN id, or cmd_id when per_node */
    uint8_t dlc;
    uint8_t per_node;      /* DR_PN_*: non-zero an ODrive command, id = node << 5 | cmd */
    uint8_t first_sig;     /* index into dr_sig_desc */
    const char *sender;
    const char *receivers;
    const char *comment;
} dr_msg_desc_t;

typedef struct {
    const char *name;
    uint8_t msg;           /* dr_msg_id_t */
    uint8_t start, len;    /* little-endian bit position, length (1..32) */
    uint8_t kind;          /* DR_SK_* */
    uint8_t fw;            /* DR_FW_* */
    int32_t fac_num, fac_den;
    int64_t min, max;      /* raw limits (integer kinds) or physical units (float kind) */
    dr_q16_t f32_scale;    /* float kind: firmware Q16 = physical * f32_scale / 65536 */
    const char *unit;
    const char *comment;
} dr_sig_desc_t;

extern const dr_msg_desc_t dr_msg_desc[DR_MSG_COUNT];
extern const dr_sig_desc_t dr_sig_desc[DR_SIG_COUNT];

/* Number of signals of message m. */
unsigned dr_msg_nsigs(dr_msg_id_t m);

/* CAN id of message m (node used by per-node ODrive messages only). */
uint32_t dr_msg_can_id(dr_msg_id_t m, uint8_t node);

/* Shortest DLC message m is accepted with on receive: own frames their dlc; ODrive messages
 * frames.def's DR_MINDLC, else the bytes their signals cover. */
unsigned dr_msg_min_dlc(dr_msg_id_t m);

/* 1 when message m belongs to ODrive protocol version ver (DR_ODRV_V05 / DR_ODRV_V06) or is
 * devreach's own. */
int dr_msg_in_version(dr_msg_id_t m, unsigned ver);

/* Which message a CAN id is for ODrive protocol version ver: its dr_msg_id_t (and *node for
 * ODrive ids, may be NULL), or DR_CAN_EID when devreach does not know it. */
int dr_msg_find_v(uint32_t can_id, unsigned ver, uint8_t *node);

/* dr_msg_find_v for ODrive 0.6. */
int dr_msg_find(uint32_t can_id, uint8_t *node);

/* Pack message m for node from its firmware values fw[0..nsigs) (Q16 or raw, see frames.def):
 * raw = round(fw * fac_den / (fac_num * 65536)) for DR_FW_Q16, float32 = fw / f32_scale.
 * Returns the number of signals clamped to [min, max] (>= 0), or DR_CAN_EARG. */
int dr_msg_pack(hal_can_frame_t *f, dr_msg_id_t m, uint8_t node, const int64_t *fw);

/* Unpack message m into firmware values fw[0..nsigs). Checks kind, id (node bits ignored for
 * ODrive messages), DLC (own frames: exactly dlc; ODrive messages: dr_msg_min_dlc..8, the
 * signals past the DLC read 0), NaN, Inf, ranges. Returns DR_CAN_OK or a DR_CAN_E* code (fw
 * is then unspecified). */
int dr_msg_unpack(int64_t *fw, dr_msg_id_t m, const hal_can_frame_t *f);

/* ---- devreach's own frames, typed ---- */

typedef struct {
    uint8_t mode;      /* dr_mode_t */
    uint8_t phase;     /* dr_phase_t */
    uint16_t faults;   /* DR_FAULT_* */
    uint32_t trials;
} dr_frm_ctrl_hb_t;

/* Controller heartbeat (id 0x201). Returns dr_msg_pack's result. */
int dr_frm_ctrl_hb_encode(hal_can_frame_t *f, const dr_frm_ctrl_hb_t *hb);
/* Decode a controller heartbeat: DR_CAN_OK or DR_CAN_E*. */
int dr_frm_ctrl_hb_decode(dr_frm_ctrl_hb_t *hb, const hal_can_frame_t *f);

/* Controller status as three frames (joints 0x202, activation 0x203, torque+counters 0x204)
 * from a status record (q 1e-4 rad, qd 0.01 rad/s, C 1e-4, torque 0.01 N m; counters
 * saturate at 65535). Returns the number of clamped signals. */
int dr_frm_status_encode(hal_can_frame_t f[3], const hal_arm_status_t *s);
/* Decode one of the three status frames into the matching fields of *s (others untouched). */
int dr_frm_status_decode(hal_arm_status_t *s, const hal_can_frame_t *f);

/* Gaze request (0x205): look_at is hal_gaze_kind_t. */
int dr_frm_gaze_encode(hal_can_frame_t *f, uint8_t look_at, uint32_t seq);
/* Decode a gaze request. */
int dr_frm_gaze_decode(uint8_t *look_at, uint32_t *seq, const hal_can_frame_t *f);

/* Operator clear (0x206): the faults that stay latched, for the joints in mask (bit j). */
#define DR_FRM_OPERATOR_MAGIC 0x4C435244u /* "DRCL" */
int dr_frm_operator_clear_encode(hal_can_frame_t *f, uint8_t joints);
/* Decode an operator clear: DR_CAN_OK (*joints: the mask, 0 taken as all), or DR_CAN_E*
 * (DR_CAN_ERANGE for a wrong magic). */
int dr_frm_operator_clear_decode(uint8_t *joints, const hal_can_frame_t *f);

/* Head fixation (0x221), for targets without LCM: kind, seq mod 256, pan, tilt (1e-4 rad,
 * within +-pi), confidence (1e-4, [0, 1]). */
int dr_frm_fix_encode(hal_can_frame_t *f, const hal_fixation_t *fx);
/* Decode a head fixation: t_us = now_us (arrival time), seq = the 8-bit seq extended
 * against *seq_state (the last full seq; start it at DR_FRM_SEQ_NONE), which moves forward
 * only. */
int dr_frm_fix_decode(hal_fixation_t *fx, const hal_can_frame_t *f, dr_us_t now_us,
                      uint32_t *seq_state);

#define DR_FRM_SEQ_NONE 0xFFFFFFFFu
/* The full sequence number nearest to `last` whose low 8 bits are seq8: d = (seq8 - last)
 * mod 256; last + d for d < 128 (0: a repeat), last - (256 - d) otherwise (an old frame, which
 * the core rejects as out of order); seq8 itself when last == DR_FRM_SEQ_NONE. */
uint32_t dr_frm_seq_extend(uint32_t last, uint8_t seq8);

#endif
