/* fuzz_gaze.c: the gaze request decoders on arbitrary bytes: the LCM devreach_gaze_request_t
 * (DEVREACH_GAZE: what devreach-sim's head and devreach-bridge read) and the CAN Gaze_Request
 * frame 0x205 (firmware/can/frames.c, what devreach-bridge and a CAN head node read).
 *
 * Input: one LCM payload, and the same bytes as CAN frames (records of 1 byte DLC % 9 + 8 data
 * bytes, id 0x205, the first record also with the extended flag). Properties:
 *   - LCM: decode returns < 0 or exactly the bytes of one message (the round trip holds); a
 *     decoded request converts to a frame (dr_bridge_gaze_to_frame) exactly when look_at is
 *     TARGET or HAND, and that frame decodes back to the same look_at and seq;
 *   - CAN: dr_frm_gaze_decode is DR_CAN_OK or a documented DR_CAN_E* code; OK only for DLC 8
 *     and look_at within the frame's [0, 1], and the decoded values encode back to the same
 *     payload; dr_bridge_gaze_from_frame agrees (and refuses the extended id). */
#include <string.h>

#include "devreach_gaze_request_t.h"
#include "firmware/can/frames.h"
#include "tests/fuzz/fuzz.h"
#include "tools/bridge/bridge_conv.h"

#define MAX_MSG 4096

static void check_lcm(const uint8_t *data, int size)
{
    devreach_gaze_request_t m;
    memset(&m, 0, sizeof m);
    int n = devreach_gaze_request_t_decode(data, 0, size, &m);
    if (n < 0)
        return;
    FUZZ_CHECK(n <= size);
    FUZZ_CHECK(devreach_gaze_request_t_encoded_size(&m) == n);
    uint8_t out[64];
    FUZZ_CHECK(n <= (int)sizeof out);
    FUZZ_CHECK(devreach_gaze_request_t_encode(out, 0, (int)sizeof out, &m) == n);
    FUZZ_CHECK(memcmp(out, data, (size_t)n) == 0);
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    int rc = dr_bridge_gaze_to_frame(&f, &m);
    int kind_ok = m.look_at == DEVREACH_GAZE_REQUEST_T_TARGET ||
                  m.look_at == DEVREACH_GAZE_REQUEST_T_HAND;
    FUZZ_CHECK(rc == (kind_ok ? DR_BRIDGE_OK : DR_BRIDGE_EKIND));
    if (rc == DR_BRIDGE_OK) {
        uint8_t look = 0xEE;
        uint32_t seq = 0;
        FUZZ_CHECK(dr_frm_gaze_decode(&look, &seq, &f) == DR_CAN_OK);
        FUZZ_CHECK(look == (uint8_t)m.look_at);
        FUZZ_CHECK(seq == (uint32_t)m.seq);
    }
    devreach_gaze_request_t_decode_cleanup(&m);
}

static void check_frame(const hal_can_frame_t *f)
{
    uint8_t look = 0xEE;
    uint32_t seq = 0xDEADBEEFu;
    int rc = dr_frm_gaze_decode(&look, &seq, f);
    FUZZ_CHECK(rc == DR_CAN_OK || (rc < 0 && rc >= -16));
    devreach_gaze_request_t m;
    memset(&m, 0, sizeof m);
    int brc = dr_bridge_gaze_from_frame(&m, f, 7);
    if (f->flags & HAL_CAN_EFF) {
        FUZZ_CHECK(brc == DR_BRIDGE_EID);
        return;
    }
    if (rc != DR_CAN_OK) {
        FUZZ_CHECK(look == 0xEE && seq == 0xDEADBEEFu); /* outputs untouched */
        FUZZ_CHECK(brc == DR_BRIDGE_EFRAME);
        return;
    }
    FUZZ_CHECK(f->dlc == 8u);
    FUZZ_CHECK(look <= 1u);
    FUZZ_CHECK(brc == DR_BRIDGE_OK && m.look_at == (int8_t)look && m.seq == (int32_t)seq &&
               m.utime == 7);
    hal_can_frame_t g;
    memset(&g, 0, sizeof g);
    FUZZ_CHECK(dr_frm_gaze_encode(&g, look, seq) == DR_CAN_OK);
    FUZZ_CHECK(g.id == f->id && g.dlc == 8u);
    uint8_t l2;
    uint32_t s2;
    FUZZ_CHECK(dr_frm_gaze_decode(&l2, &s2, &g) == DR_CAN_OK && l2 == look && s2 == seq);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > MAX_MSG)
        return 0;
    check_lcm(data, (int)size);
    for (size_t off = 0; off + 9u <= size; off += 9u) {
        hal_can_frame_t f;
        memset(&f, 0, sizeof f);
        f.id = dr_msg_can_id(DR_MSG_GAZE_REQUEST, 0);
        f.dlc = (uint8_t)(data[off] % 9u);
        memcpy(f.data, data + off + 1u, 8);
        check_frame(&f);
        if (off == 0) {
            f.flags = HAL_CAN_EFF;
            check_frame(&f);
        }
    }
    return 0;
}
