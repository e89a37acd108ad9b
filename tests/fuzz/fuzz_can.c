/* fuzz_can.c: every CAN frame decoder of firmware/can/ on arbitrary frames.
 *
 * Input: a sequence of 14-byte records, each one frame: id (4 bytes, little-endian, any value),
 * dlc (1 byte, any value, also > 8), flags (1 byte, any HAL_CAN_* bits), data (8 bytes).
 * For each frame: dr_msg_find, dr_msg_unpack of the message it names and of one more (turning
 * with the frame's index), the typed decoders of frames.h and odrive.h, and both ODrive
 * profiles' decode (0.6 and 0.5). Properties:
 *   - every return code is one of the documented ones;
 *   - a frame that decodes has every signal inside its [min, max] (so a decoded torque set
 *     point never leaves +-50 N m, a fixation never leaves +-pi, a state never leaves 0..14);
 *   - re-encoding decoded values clamps nothing and decodes again to the same values (integer
 *     signals exactly, float32 signals within 2 LSB of Q15.16);
 *   - the fixation sequence state only moves forward. */
#include <string.h>

#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "tests/fuzz/fuzz.h"

#define REC 14u

static int known_rc(int rc)
{
    return rc == DR_CAN_OK || rc == DR_CAN_EDLC || rc == DR_CAN_ENAN || rc == DR_CAN_EINF ||
           rc == DR_CAN_ERANGE || rc == DR_CAN_EID || rc == DR_CAN_EKIND;
}

static int64_t lim_lo(const dr_sig_desc_t *s)
{
    if (s->kind == DR_SK_F)
        return s->min * s->f32_scale;
    if (s->fw == DR_FW_Q16) /* raw min in Q16, rounded like the codec */
        return s->min * s->fac_num * 65536 / s->fac_den - 1;
    return s->min;
}

static int64_t lim_hi(const dr_sig_desc_t *s)
{
    if (s->kind == DR_SK_F)
        return s->max * s->f32_scale;
    if (s->fw == DR_FW_Q16)
        return s->max * s->fac_num * 65536 / s->fac_den + 1;
    return s->max;
}

/* Generic table-driven unpack, with the value and round-trip properties: of the message
 * dr_msg_find names, and of one more message that turns with the frame's index in the input
 * (rot), so that a sequence of DR_MSG_COUNT frames tries the frame against every message
 * (unpacking each frame as every one of the ~40 messages made the harness 10x slower). */
static void check_generic(const hal_can_frame_t *f, unsigned rot)
{
    uint8_t node = 0xEE;
    int m = dr_msg_find(f->id, &node);
    FUZZ_CHECK(m == DR_CAN_EID || (m >= 0 && m < (int)DR_MSG_COUNT));
    if (m >= 0 && dr_msg_desc[m].per_node)
        FUZZ_CHECK(node == DR_ODRV_NODE_OF(f->id));
    unsigned pick[2] = {m >= 0 ? (unsigned)m : rot % DR_MSG_COUNT, rot % DR_MSG_COUNT};
    for (unsigned t = 0; t < 2u; t++) {
        unsigned k = pick[t];
        if (t == 1u && k == pick[0])
            break;
        int64_t fw[DR_MSG_MAX_SIGS];
        int rc = dr_msg_unpack(fw, (dr_msg_id_t)k, f);
        FUZZ_CHECK(known_rc(rc));
        if (rc != DR_CAN_OK)
            continue;
        /* only the message dr_msg_find names (or its per-node twin) can decode */
        FUZZ_CHECK(f->id <= 0x7FFu);
        if (dr_msg_desc[k].per_node)
            FUZZ_CHECK(f->dlc >= dr_msg_min_dlc((dr_msg_id_t)k) && f->dlc <= 8u);
        else
            FUZZ_CHECK(f->dlc == dr_msg_desc[k].dlc);
        unsigned n = dr_msg_nsigs((dr_msg_id_t)k);
        FUZZ_CHECK(n <= DR_MSG_MAX_SIGS);
        for (unsigned i = 0; i < n; i++) {
            const dr_sig_desc_t *s = &dr_sig_desc[dr_msg_desc[k].first_sig + i];
            FUZZ_CHECK(fw[i] >= lim_lo(s) && fw[i] <= lim_hi(s));
        }
        hal_can_frame_t g;
        uint8_t nd = dr_msg_desc[k].per_node ? DR_ODRV_NODE_OF(f->id) : 0u;
        int clamped = dr_msg_pack(&g, (dr_msg_id_t)k, nd, fw);
        FUZZ_CHECK(clamped == 0);
        FUZZ_CHECK(g.id == f->id && g.dlc == dr_msg_desc[k].dlc && g.flags == 0);
        int64_t fw2[DR_MSG_MAX_SIGS];
        FUZZ_CHECK(dr_msg_unpack(fw2, (dr_msg_id_t)k, &g) == DR_CAN_OK);
        for (unsigned i = 0; i < n; i++) {
            const dr_sig_desc_t *s = &dr_sig_desc[dr_msg_desc[k].first_sig + i];
            int64_t d = fw2[i] - fw[i];
            if (s->kind == DR_SK_F)
                FUZZ_CHECK(d >= -2 && d <= 2);
            else
                FUZZ_CHECK(d == 0);
        }
    }
}

static void check_typed(const hal_can_frame_t *f, uint32_t *seq_state)
{
    uint8_t node;
    int rc;

    dr_odrv_heartbeat_t hb;
    rc = dr_odrv_decode_heartbeat(&hb, &node, f);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK)
        FUZZ_CHECK(node == DR_ODRV_NODE_OF(f->id)); /* any axis state: unknown ones are counted */

    dr_odrv_estimates_t e;
    rc = dr_odrv_decode_estimates(&e, &node, f);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK) {
        /* motor side, +-5000 turns (the joint-side check is the app's) */
        FUZZ_CHECK(e.pos >= -5000 * DR_RAD_Q16_2PI && e.pos <= 5000 * DR_RAD_Q16_2PI);
        FUZZ_CHECK(e.vel >= -5000 * DR_RAD_Q16_2PI && e.vel <= 5000 * DR_RAD_Q16_2PI);
    }

    uint32_t st, cm, im;
    rc = dr_odrv_decode_set_axis_state(&st, &node, f);
    FUZZ_CHECK(known_rc(rc));
    (void)st; /* any u32: ODrive's enum grows */
    rc = dr_odrv_decode_set_controller_mode(&cm, &im, &node, f);
    FUZZ_CHECK(known_rc(rc));
    (void)cm; /* any u32, as ODrive's DBC */
    (void)im;

    dr_nm_q16_t tq;
    rc = dr_odrv_decode_set_input_torque(&tq, &node, f);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK)
        FUZZ_CHECK(tq >= -50 * DR_Q16_ONE && tq <= 50 * DR_Q16_ONE);

    rc = dr_odrv_decode_clear_errors(&node, f);
    FUZZ_CHECK(known_rc(rc));

    dr_frm_ctrl_hb_t ch;
    rc = dr_frm_ctrl_hb_decode(&ch, f);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK)
        FUZZ_CHECK(ch.mode <= 3u && ch.phase <= 4u);

    hal_arm_status_t as;
    memset(&as, 0, sizeof as);
    rc = dr_frm_status_decode(&as, f);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK)
        FUZZ_CHECK(as.can_rejected <= 65535u && as.fix_rejected <= 65535u);

    uint8_t look;
    uint32_t gseq;
    rc = dr_frm_gaze_decode(&look, &gseq, f);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK)
        FUZZ_CHECK(look <= 1u);

    hal_fixation_t fx;
    uint32_t before = *seq_state;
    rc = dr_frm_fix_decode(&fx, f, 1234u, seq_state);
    FUZZ_CHECK(known_rc(rc));
    if (rc == DR_CAN_OK) {
        FUZZ_CHECK(fx.kind <= 1u && fx.t_us == 1234u);
        FUZZ_CHECK(fx.pan >= -205888 && fx.pan <= 205888);
        FUZZ_CHECK(fx.tilt >= -205888 && fx.tilt <= 205888);
        FUZZ_CHECK(fx.confidence >= 0 && fx.confidence <= DR_Q16_ONE);
        FUZZ_CHECK((fx.seq & 0xFFu) == f->data[1]);
        FUZZ_CHECK(before == DR_FRM_SEQ_NONE || (int32_t)(*seq_state - before) >= 0);
    } else {
        FUZZ_CHECK(*seq_state == before);
    }

    /* both ODrive profiles' decoders: 0.6 (Pro, S1, Micro) and 0.5 (v3.x) */
    const dr_drv_profile_t *const profiles[2] = {&dr_odrv_profile, &dr_odrv05_profile};
    for (unsigned p = 0; p < 2u; p++) {
        dr_drv_event_t ev;
        rc = profiles[p]->decode(&ev, f);
        FUZZ_CHECK(rc == 0 || rc == 1 || known_rc(rc));
        if (rc == 1) {
            FUZZ_CHECK(ev.kind == DR_DRV_EV_HEARTBEAT || ev.kind == DR_DRV_EV_ESTIMATE ||
                       ev.kind == DR_DRV_EV_VERSION);
            FUZZ_CHECK(ev.node == DR_ODRV_NODE_OF(f->id));
            if (ev.kind == DR_DRV_EV_ESTIMATE)
                FUZZ_CHECK(ev.pos >= -5000 * DR_RAD_Q16_2PI && ev.pos <= 5000 * DR_RAD_Q16_2PI);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint32_t seq_state = DR_FRM_SEQ_NONE;
    for (size_t off = 0; off < size; off += REC) {
        hal_can_frame_t f;
        f.id = fuzz_u32(data, size, off);
        f.dlc = fuzz_u8(data, size, off + 4u);
        f.flags = fuzz_u8(data, size, off + 5u);
        for (unsigned b = 0; b < 8u; b++)
            f.data[b] = fuzz_u8(data, size, off + 6u + b);
        check_generic(&f, (unsigned)(off / REC));
        check_typed(&f, &seq_state);
    }
    return 0;
}
