/* fuzz_head_frame.c: devreach-head's frame decoders (tools/head/head_frame.h) on arbitrary
 * bytes: one encoded DEVREACH_IMAGE message (lcm-gen's decoder behind the length check), and a
 * raw frame whose header (format, width, height, stride, expected size) comes from the first
 * 18 bytes (tests/tools/head/mkseeds_head.cpp writes the seeds), so every format's size, stride
 * and truncation paths and libjpeg's MJPEG decoder see
 * the rest. Properties: the code is one of the documented ones; an OK decode has the declared
 * size (and the expected one when asked); a frame of a format it does not know is never OK. */
#include "tests/fuzz/fuzz.h"

#include "tools/head/head_frame.h"

static int documented(int rc)
{
    return rc >= DR_HEAD_FRAME_OK && rc < DR_HEAD_FRAME_N_CODES;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int w = -1, h = -1;
    int rc = dr_head_frame_check_msg(data, size, 0, 0, &w, &h);
    FUZZ_CHECK(documented(rc));
    FUZZ_CHECK(rc != DR_HEAD_FRAME_OK || (w >= 1 && h >= 1 && w <= DR_HEAD_FRAME_MAX_SIDE &&
                                          h <= DR_HEAD_FRAME_MAX_SIDE));

    /* raw frame: byte 0 picks the format (5 known, and the raw value), 1..8 the size (kept
     * small so the replay stays fast), 9..12 the stride, 13 whether a size is expected */
    static const int32_t fmts[6] = {DR_HEAD_FMT_RGB24, DR_HEAD_FMT_BGR24, DR_HEAD_FMT_GREY,
                                    DR_HEAD_FMT_YUYV, DR_HEAD_FMT_MJPEG, 0};
    uint8_t sel = fuzz_u8(data, size, 0);
    int32_t fmt = sel % 7u < 6u ? fmts[sel % 7u] : (int32_t)fuzz_u32(data, size, 14);
    int width = (int)(int16_t)(fuzz_u32(data, size, 1) & 0xFFFFu) % 300;
    int height = (int)(int16_t)(fuzz_u32(data, size, 5) & 0xFFFFu) % 300;
    int stride = (int)(int16_t)(fuzz_u32(data, size, 9) & 0xFFFFu) % 2000;
    int expect = fuzz_u8(data, size, 13) & 1u;
    const uint8_t *px = size > 18 ? data + 18 : NULL;
    size_t n = size > 18 ? size - 18 : 0;
    w = h = -1;
    rc = dr_head_frame_check(fmt, width, height, stride, px, n, expect ? width : 0,
                             expect ? height : 0, &w, &h);
    FUZZ_CHECK(documented(rc));
    if (rc == DR_HEAD_FRAME_OK) {
        FUZZ_CHECK(w == width && h == height);
        FUZZ_CHECK(fmt == DR_HEAD_FMT_RGB24 || fmt == DR_HEAD_FMT_BGR24 ||
                   fmt == DR_HEAD_FMT_GREY || fmt == DR_HEAD_FMT_YUYV || fmt == DR_HEAD_FMT_MJPEG);
        FUZZ_CHECK(fmt == DR_HEAD_FMT_MJPEG ||
                   n >= dr_head_frame_row_bytes(fmt, width) * (size_t)height);
    }
    return 0;
}
