/* test_frames.c: firmware/can/frames.c: the table's consistency, a round trip of every frame
 * in frames.def, every rejection path, and the typed own frames. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/can/frames.h"
#include "tests/testlib.h"

static uint64_t g_rng = 0x1234567887654321ull;
static uint32_t rnd32(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (uint32_t)(g_rng >> 16);
}

static float float_of(uint32_t b)
{
    float f;
    memcpy(&f, &b, 4);
    return f;
}

static uint32_t bits_of(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return b;
}

static void put_raw(hal_can_frame_t *f, const dr_sig_desc_t *s, uint64_t raw)
{
    uint64_t w = 0, mask = (1ull << s->len) - 1u;
    for (unsigned b = 0; b < 8; b++)
        w |= (uint64_t)f->data[b] << (8 * b);
    w = (w & ~(mask << s->start)) | ((raw & mask) << s->start);
    for (unsigned b = 0; b < 8; b++)
        f->data[b] = (uint8_t)(w >> (8 * b));
}

static uint64_t get_raw(const hal_can_frame_t *f, const dr_sig_desc_t *s)
{
    uint64_t w = 0;
    for (unsigned b = 0; b < 8; b++)
        w |= (uint64_t)f->data[b] << (8 * b);
    return (w >> s->start) & ((1ull << s->len) - 1u);
}

/* Fill a valid frame of message m for node with random in-range raw values. */
static void random_valid(hal_can_frame_t *f, dr_msg_id_t m, uint8_t node)
{
    const dr_msg_desc_t *d = &dr_msg_desc[m];
    memset(f, 0, sizeof *f);
    f->id = dr_msg_can_id(m, node);
    f->dlc = d->dlc;
    for (unsigned i = 0; i < dr_msg_nsigs(m); i++) {
        const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
        if (s->kind == DR_SK_F) {
            float lo = (float)s->min, hi = (float)s->max;
            float v = lo + (hi - lo) * (float)(rnd32() % 100001u) / 100000.0f;
            put_raw(f, s, bits_of(v));
        } else {
            uint64_t span = (uint64_t)(s->max - s->min) + 1u;
            int64_t v = s->min + (int64_t)(((uint64_t)rnd32() << 32 | rnd32()) % span);
            put_raw(f, s, (uint64_t)v);
        }
    }
}

int main(void)
{
    /* table: signals follow their message, fit the DLC, do not overlap */
    CHECK(DR_MSG_COUNT >= 13);
    unsigned total = 0;
    for (unsigned m = 0; m < DR_MSG_COUNT; m++) {
        const dr_msg_desc_t *d = &dr_msg_desc[m];
        unsigned n = dr_msg_nsigs((dr_msg_id_t)m);
        CHECK(n <= DR_MSG_MAX_SIGS);
        CHECK(d->dlc <= 8);
        uint64_t used = 0;
        for (unsigned i = 0; i < n; i++) {
            const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
            CHECK_EQ(s->msg, m);
            CHECK(s->len >= 1 && s->len <= 32);
            CHECK(s->start + s->len <= 8u * d->dlc);
            uint64_t mask = ((1ull << s->len) - 1u) << s->start;
            CHECK((used & mask) == 0);
            used |= mask;
            CHECK(s->min <= s->max);
            CHECK(s->fac_num > 0 && s->fac_den > 0);
            if (s->kind == DR_SK_F)
                CHECK(s->f32_scale > 0 && s->len == 32 && s->fw == DR_FW_Q16);
        }
        total += n;
        /* find() maps each id back to its message */
        uint8_t node = 0xFF;
        uint8_t want_node = d->per_node ? DR_NODE_ELBOW : 0xFF;
        unsigned ver = d->per_node == DR_PN_ODRV05 ? DR_ODRV_V05 : DR_ODRV_V06;
        int found = dr_msg_find_v(dr_msg_can_id((dr_msg_id_t)m, DR_NODE_ELBOW), ver, &node);
        CHECK_EQ(found, m);
        CHECK_EQ(node, want_node);
    }
    CHECK_EQ(total, DR_SIG_COUNT);
    CHECK_EQ(dr_msg_find(0x7FF, 0), DR_MSG_ODRV_ENTER_DFU_MODE); /* node 63, cmd 31 */
    CHECK_EQ(dr_msg_find(0x7E8, 0), DR_CAN_EID);
    CHECK_EQ(dr_msg_find(DR_ODRV_ID(DR_NODE_CONTROLLER, 0x1F), 0), DR_CAN_EID);
    CHECK_EQ(dr_msg_find(DR_ODRV_ID(0, 0x08), 0), DR_CAN_EID); /* no CANSimple 0.6 message */
    CHECK_EQ(dr_msg_find_v(DR_ODRV_ID(0, 0x1F), DR_ODRV_V05, 0), DR_CAN_EID); /* 0.6 only */
    CHECK_EQ(dr_msg_find_v(DR_ODRV_ID(0, 0x03), DR_ODRV_V05, 0), DR_MSG_ODRV05_GET_MOTOR_ERROR);
    CHECK_EQ(dr_msg_find_v(DR_ODRV_ID(0, 0x03), DR_ODRV_V06, 0), DR_MSG_ODRV_GET_ERROR);
    CHECK_EQ(dr_msg_find(0x12345, 0), DR_CAN_EID);
    CHECK_EQ(dr_msg_desc[DR_MSG_CTRL_HEARTBEAT].id, 0x201u);
    CHECK_EQ(dr_msg_can_id(DR_MSG_ODRV_ENCODER_ESTIMATES, 1), 0x29u);

    /* round trip of every frame: raw -> fw -> raw is exact for integer signals, within one
     * firmware LSB for float32 ones */
    for (unsigned m = 0; m < DR_MSG_COUNT; m++) {
        for (int rep = 0; rep < 200; rep++) {
            hal_can_frame_t f, g;
            int64_t v[DR_MSG_MAX_SIGS];
            uint8_t node = (uint8_t)(rep & 1);
            random_valid(&f, (dr_msg_id_t)m, node);
            CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &f), DR_CAN_OK);
            CHECK_EQ(dr_msg_pack(&g, (dr_msg_id_t)m, node, v), 0);
            CHECK_EQ(g.id, f.id);
            CHECK_EQ(g.dlc, f.dlc);
            for (unsigned i = 0; i < dr_msg_nsigs((dr_msg_id_t)m); i++) {
                const dr_sig_desc_t *s = &dr_sig_desc[dr_msg_desc[m].first_sig + i];
                if (s->kind == DR_SK_F) {
                    double a = (double)float_of((uint32_t)get_raw(&f, s));
                    double b = (double)float_of((uint32_t)get_raw(&g, s));
                    CHECK_NEAR(a, b, 1.01 * 65536.0 / s->f32_scale / 65536.0 + fabs(a) * 1e-7);
                } else {
                    CHECK_EQ(get_raw(&g, s), get_raw(&f, s));
                }
            }
        }
    }

    /* rejections: kind, id, DLC, range, NaN, Inf */
    for (unsigned m = 0; m < DR_MSG_COUNT; m++) {
        hal_can_frame_t f, g;
        int64_t v[DR_MSG_MAX_SIGS];
        random_valid(&f, (dr_msg_id_t)m, 0);
        g = f;
        g.flags = HAL_CAN_RTR;
        CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EKIND);
        g.flags = HAL_CAN_EFF;
        CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EKIND);
        g.flags = HAL_CAN_ERR;
        CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EKIND);
        g = f;
        g.id ^= 0x1u;
        CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EID);
        g = f;
        unsigned lo = dr_msg_min_dlc((dr_msg_id_t)m);
        if (!dr_msg_desc[m].per_node) { /* own frames: exactly their DLC */
            CHECK_EQ(lo, f.dlc);
            g.dlc = (uint8_t)(f.dlc == 8 ? 7 : f.dlc + 1);
            CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EDLC);
        } else { /* ODrive's: from the bytes the signals cover (or DR_MINDLC) to 8 */
            CHECK(lo <= f.dlc);
            for (unsigned k = lo; k <= 8u; k++) {
                g.dlc = (uint8_t)k;
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_OK);
            }
            g.dlc = 9;
            CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EDLC);
        }
        g.dlc = (uint8_t)(lo ? lo - 1u : 0u);
        if (lo != 0)
            CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EDLC);
        for (unsigned i = 0; i < dr_msg_nsigs((dr_msg_id_t)m); i++) {
            const dr_sig_desc_t *s = &dr_sig_desc[dr_msg_desc[m].first_sig + i];
            if (s->kind == DR_SK_F) {
                g = f;
                put_raw(&g, s, DR_F32_BITS_QNAN);
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ENAN);
                put_raw(&g, s, 0x7F800001u);
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ENAN);
                put_raw(&g, s, DR_F32_BITS_PINF);
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EINF);
                put_raw(&g, s, DR_F32_BITS_NINF);
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_EINF);
                put_raw(&g, s, bits_of((float)s->max * 1.001f));
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ERANGE);
                put_raw(&g, s, bits_of((float)s->min * 1.001f));
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ERANGE);
                put_raw(&g, s, bits_of(1e30f));
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ERANGE);
                put_raw(&g, s, bits_of((float)s->max));
                CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_OK);
            } else {
                int64_t full = s->kind == DR_SK_S ? (1ll << (s->len - 1)) - 1 : (1ll << s->len) - 1;
                if (s->max < full) {
                    g = f;
                    put_raw(&g, s, (uint64_t)(s->max + 1));
                    CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ERANGE);
                }
                int64_t lowest = s->kind == DR_SK_S ? -(1ll << (s->len - 1)) : 0;
                if (s->min > lowest) {
                    g = f;
                    put_raw(&g, s, (uint64_t)(s->min - 1));
                    CHECK_EQ(dr_msg_unpack(v, (dr_msg_id_t)m, &g), DR_CAN_ERANGE);
                }
            }
        }
    }
    CHECK_EQ(dr_msg_pack(0, DR_MSG_COUNT, 0, 0), DR_CAN_EARG);

    /* encoders clamp and say so */
    {
        hal_can_frame_t f;
        hal_fixation_t fx = {.t_us = 1, .seq = 300, .kind = HAL_FIX_HAND, .pan = 4 * 65536,
                             .tilt = -DR_RAD_Q16_PI / 2, .confidence = 2 * 65536};
        CHECK_EQ(dr_frm_fix_encode(&f, &fx), 2); /* pan beyond +pi, confidence beyond 1 */
        hal_fixation_t out;
        uint32_t seq_state = DR_FRM_SEQ_NONE;
        CHECK_EQ(dr_frm_fix_decode(&out, &f, 777u, &seq_state), DR_CAN_OK);
        CHECK_EQ(out.seq, 300u & 0xFFu);
        CHECK_EQ(out.kind, HAL_FIX_HAND);
        CHECK_EQ(out.t_us, 777u);
        CHECK_NEAR(out.pan / 65536.0, 3.1416, 1e-4);
        CHECK_NEAR(out.tilt / 65536.0, -3.14159265 / 2, 1e-4);
        CHECK_NEAR(out.confidence / 65536.0, 1.0, 1e-4);
    }

    /* typed own frames round trip */
    {
        hal_can_frame_t f;
        dr_frm_ctrl_hb_t hb = {2, 4, 0x0013, 123456789u}, hb2;
        CHECK_EQ(dr_frm_ctrl_hb_encode(&f, &hb), 0);
        CHECK_EQ(f.id, 0x201u);
        CHECK_EQ(dr_frm_ctrl_hb_decode(&hb2, &f), DR_CAN_OK);
        CHECK(memcmp(&hb, &hb2, sizeof hb) == 0);
        hb.mode = 9;
        CHECK_EQ(dr_frm_ctrl_hb_encode(&f, &hb), 1);

        uint8_t look = 9;
        uint32_t seq = 0;
        CHECK_EQ(dr_frm_gaze_encode(&f, HAL_GAZE_HAND, 0xFFFFFFF0u), 0);
        CHECK_EQ(dr_frm_gaze_decode(&look, &seq, &f), DR_CAN_OK);
        CHECK_EQ(look, HAL_GAZE_HAND);
        CHECK_EQ(seq, 0xFFFFFFF0u);

        hal_arm_status_t s = {0}, s2 = {0};
        s.q[0] = 65536; s.q[1] = -DR_RAD_Q16_PI;
        s.qd[0] = 5 * 65536; s.qd[1] = -65536 / 3;
        for (int i = 0; i < 4; i++)
            s.c[i] = 65536 * i / 3;
        s.torque[0] = 3 * 65536 / 2; s.torque[1] = -65536 * 7;
        s.can_rejected = 70000; s.fix_rejected = 12;
        hal_can_frame_t fs[3];
        CHECK_EQ(dr_frm_status_encode(fs, &s), 0);
        for (int i = 0; i < 3; i++)
            CHECK_EQ(dr_frm_status_decode(&s2, &fs[i]), DR_CAN_OK);
        for (int j = 0; j < 2; j++) {
            CHECK_NEAR(s2.q[j], s.q[j], 65536 * 0.5e-4 + 1);
            CHECK_NEAR(s2.qd[j], s.qd[j], 65536 * 0.5e-2 + 1);
            CHECK_NEAR(s2.torque[j], s.torque[j], 65536 * 0.5e-2 + 1);
        }
        for (int i = 0; i < 4; i++)
            CHECK_NEAR(s2.c[i], s.c[i], 65536 * 0.5e-4 + 1);
        CHECK_EQ(s2.can_rejected, 65535u);
        CHECK_EQ(s2.fix_rejected, 12u);
        CHECK_EQ(dr_frm_status_decode(&s2, &f), DR_CAN_EID); /* a gaze frame */
    }

    /* sequence extension */
    CHECK_EQ(dr_frm_seq_extend(DR_FRM_SEQ_NONE, 7), 7u);
    CHECK_EQ(dr_frm_seq_extend(255u, 0), 256u);
    CHECK_EQ(dr_frm_seq_extend(1000u, (uint8_t)1000u), 1000u);
    CHECK_EQ(dr_frm_seq_extend(1000u, (uint8_t)1005u), 1005u);
    CHECK_EQ(dr_frm_seq_extend(1000u, (uint8_t)990u), 990u);
    {
        hal_can_frame_t f;
        hal_fixation_t fx = {0}, out;
        uint32_t st = DR_FRM_SEQ_NONE;
        for (uint32_t k = 250; k < 262; k++) {
            fx.seq = k;
            dr_frm_fix_encode(&f, &fx);
            CHECK_EQ(dr_frm_fix_decode(&out, &f, 0, &st), DR_CAN_OK);
            CHECK_EQ(out.seq, k == 250 ? 250u : k);
        }
        fx.seq = 255; /* an old frame comes back as old, and does not move the state */
        dr_frm_fix_encode(&f, &fx);
        CHECK_EQ(dr_frm_fix_decode(&out, &f, 0, &st), DR_CAN_OK);
        CHECK_EQ(out.seq, 255u);
        CHECK_EQ(st, 261u);
    }
    return dr_test_end();
}
