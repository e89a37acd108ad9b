/* head_frame.cpp: raw bytes and DEVREACH_IMAGE messages to BGR images, every rejection counted. */
#include "tools/head/head_frame.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

extern "C" const char *dr_head_frame_strerror(int code)
{
    static const char *const names[DR_HEAD_FRAME_N_CODES] = {
        "ok", "message", "size", "stride", "truncated", "format", "decode"};
    return code >= 0 && code < DR_HEAD_FRAME_N_CODES ? names[code] : "unknown";
}

extern "C" size_t dr_head_frame_row_bytes(int32_t fmt, int width)
{
    size_t w = width > 0 ? (size_t)width : 0u;
    switch (fmt) {
    case DR_HEAD_FMT_RGB24:
    case DR_HEAD_FMT_BGR24:
        return 3u * w;
    case DR_HEAD_FMT_GREY:
        return w;
    case DR_HEAD_FMT_YUYV:
        return 2u * w;
    default:
        return 0;
    }
}

/* Width and height from a JPEG's first SOF marker (baseline, extended, progressive, lossless),
 * so that a header claiming a huge image is refused before anything is allocated. 0 or -1. */
static int jpeg_size(const uint8_t *d, size_t n, int *w, int *h)
{
    if (n < 4 || d[0] != 0xFF || d[1] != 0xD8)
        return -1;
    size_t i = 2;
    while (i + 4 <= n) {
        if (d[i] != 0xFF)
            return -1;
        uint8_t m = d[i + 1];
        if (m == 0xFF) { /* fill byte */
            i++;
            continue;
        }
        if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) {
            i += 2;
            continue;
        }
        size_t len = ((size_t)d[i + 2] << 8) | d[i + 3];
        if (len < 2 || i + 2 + len > n)
            return -1;
        if ((m >= 0xC0 && m <= 0xC3) || (m >= 0xC5 && m <= 0xC7) || (m >= 0xC9 && m <= 0xCB) ||
            (m >= 0xCD && m <= 0xCF)) {
            if (len < 7)
                return -1;
            *h = (d[i + 5] << 8) | d[i + 6];
            *w = (d[i + 7] << 8) | d[i + 8];
            return 0;
        }
        if (m == 0xDA || m == 0xD9) /* scan or end before a frame header */
            return -1;
        i += 2 + len;
    }
    return -1;
}

static int count(dr_head_frame_stats_t *st, int code)
{
    if (st && code >= 0 && code < DR_HEAD_FRAME_N_CODES)
        st->n[code]++;
    return code;
}

int dr_head_frame_decode(cv::Mat &bgr, int32_t fmt, int width, int height, int stride,
                         const uint8_t *data, size_t size, int expect_w, int expect_h,
                         dr_head_frame_stats_t *st)
{
    bgr.release();
    if (width < 1 || height < 1 || width > DR_HEAD_FRAME_MAX_SIDE ||
        height > DR_HEAD_FRAME_MAX_SIDE || (expect_w > 0 && width != expect_w) ||
        (expect_h > 0 && height != expect_h))
        return count(st, DR_HEAD_FRAME_ESIZE);
    if (fmt == DR_HEAD_FMT_MJPEG) {
        int jw = 0, jh = 0;
        if (!data || jpeg_size(data, size, &jw, &jh) != 0 || jw != width || jh != height)
            return count(st, DR_HEAD_FRAME_EDECODE);
        cv::Mat buf(1, (int)size, CV_8U, const_cast<uint8_t *>(data));
        cv::Mat img;
        try {
            img = cv::imdecode(buf, cv::IMREAD_COLOR);
        } catch (const cv::Exception &) {
            img.release();
        }
        if (img.empty() || img.cols != width || img.rows != height || img.type() != CV_8UC3)
            return count(st, DR_HEAD_FRAME_EDECODE);
        bgr = img;
        return count(st, DR_HEAD_FRAME_OK);
    }
    size_t row = dr_head_frame_row_bytes(fmt, width);
    if (row == 0)
        return count(st, DR_HEAD_FRAME_EFORMAT);
    if (fmt == DR_HEAD_FMT_YUYV && (width & 1))
        return count(st, DR_HEAD_FRAME_ESIZE);
    if (stride < 0 || (stride > 0 && (size_t)stride < row))
        return count(st, DR_HEAD_FRAME_ESTRIDE);
    size_t step = stride > 0 ? (size_t)stride : row;
    /* the last row needs only its pixels, not the padding */
    if (!data || size < step * (size_t)(height - 1) + row)
        return count(st, DR_HEAD_FRAME_ETRUNC);
    uint8_t *p = const_cast<uint8_t *>(data);
    switch (fmt) {
    case DR_HEAD_FMT_RGB24:
        cv::cvtColor(cv::Mat(height, width, CV_8UC3, p, step), bgr, cv::COLOR_RGB2BGR);
        break;
    case DR_HEAD_FMT_BGR24:
        cv::Mat(height, width, CV_8UC3, p, step).copyTo(bgr);
        break;
    case DR_HEAD_FMT_GREY:
        cv::cvtColor(cv::Mat(height, width, CV_8U, p, step), bgr, cv::COLOR_GRAY2BGR);
        break;
    default: /* YUYV */
        cv::cvtColor(cv::Mat(height, width, CV_8UC2, p, step), bgr, cv::COLOR_YUV2BGR_YUYV);
        break;
    }
    return count(st, DR_HEAD_FRAME_OK);
}

int dr_head_frame_decode_image(cv::Mat &bgr, const devreach_image_t *m, int expect_w,
                               int expect_h, dr_head_frame_stats_t *st)
{
    return dr_head_frame_decode(bgr, m->pixel_format, m->width, m->height, m->stride, m->data,
                                m->size > 0 ? (size_t)m->size : 0u, expect_w, expect_h, st);
}

int dr_head_frame_decode_msg(cv::Mat &bgr, devreach_image_t *meta, const uint8_t *buf,
                             size_t len, int expect_w, int expect_h, dr_head_frame_stats_t *st)
{
    bgr.release();
    devreach_image_t m;
    std::memset(&m, 0, sizeof m);
    /* lcm-gen's C decoder trusts the array length: a negative size is handed to memcpy and a
     * truncated payload leaks the array, and a zero size calls memcpy(NULL, .., 0) (undefined;
     * an image of no bytes is no image anyway), so the length is checked here first
     * (fingerprint 8, utime 8, five int32 20, six doubles 48, then size at byte 84, data from
     * 88). */
    const size_t hdr = 88;
    if (!buf || len < hdr || len > 0x7fffffffu)
        return count(st, DR_HEAD_FRAME_EMSG);
    int64_t n = (int32_t)(((uint32_t)buf[84] << 24) | ((uint32_t)buf[85] << 16) |
                          ((uint32_t)buf[86] << 8) | (uint32_t)buf[87]);
    if (n <= 0 || (uint64_t)n > len - hdr || devreach_image_t_decode(buf, 0, (int)len, &m) < 0)
        return count(st, DR_HEAD_FRAME_EMSG);
    int rc = dr_head_frame_decode_image(bgr, &m, expect_w, expect_h, st);
    if (meta) {
        *meta = m;
        meta->data = nullptr;
    }
    devreach_image_t_decode_cleanup(&m);
    return rc;
}

extern "C" int dr_head_frame_check(int32_t fmt, int width, int height, int stride,
                                   const uint8_t *data, size_t size, int expect_w, int expect_h,
                                   int *out_w, int *out_h)
{
    cv::Mat bgr;
    int rc = dr_head_frame_decode(bgr, fmt, width, height, stride, data, size, expect_w,
                                  expect_h, nullptr);
    if (rc == DR_HEAD_FRAME_OK) {
        if (out_w)
            *out_w = bgr.cols;
        if (out_h)
            *out_h = bgr.rows;
    }
    return rc;
}

extern "C" int dr_head_frame_check_msg(const uint8_t *buf, size_t len, int expect_w, int expect_h,
                                       int *out_w, int *out_h)
{
    cv::Mat bgr;
    int rc = dr_head_frame_decode_msg(bgr, nullptr, buf, len, expect_w, expect_h, nullptr);
    if (rc == DR_HEAD_FRAME_OK) {
        if (out_w)
            *out_w = bgr.cols;
        if (out_h)
            *out_h = bgr.rows;
    }
    return rc;
}

std::vector<uint8_t> dr_head_frame_encode_yuyv(const cv::Mat &bgr)
{
    std::vector<uint8_t> out;
    if (bgr.empty() || bgr.type() != CV_8UC3 || (bgr.cols & 1))
        return out;
    out.resize((size_t)bgr.cols * (size_t)bgr.rows * 2u);
    auto clamp8 = [](double v) { return (uint8_t)(v < 0 ? 0 : (v > 255 ? 255 : std::lround(v))); };
    size_t k = 0;
    for (int y = 0; y < bgr.rows; y++) {
        const cv::Vec3b *p = bgr.ptr<cv::Vec3b>(y);
        for (int x = 0; x < bgr.cols; x += 2) {
            double yy[2], u = 0, v = 0;
            for (int j = 0; j < 2; j++) {
                double b = p[x + j][0], g = p[x + j][1], r = p[x + j][2];
                yy[j] = 16 + 0.257 * r + 0.504 * g + 0.098 * b;
                u += 128 - 0.148 * r - 0.291 * g + 0.439 * b;
                v += 128 + 0.439 * r - 0.368 * g - 0.071 * b;
            }
            out[k++] = clamp8(yy[0]);
            out[k++] = clamp8(u / 2);
            out[k++] = clamp8(yy[1]);
            out[k++] = clamp8(v / 2);
        }
    }
    return out;
}
