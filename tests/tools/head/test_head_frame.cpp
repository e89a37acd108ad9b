/* test_head_frame.cpp: tools/head/head_frame.cpp: every pixel format decodes to the image it
 * encodes, and every bad-frame path (size, stride, truncation, format, MJPEG, LCM message) has
 * its code and counter and yields no image. */
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tools/head/head_frame.h"

extern "C" {
#include "tests/testlib.h"
}

static cv::Mat test_image(int w, int h)
{
    cv::Mat bgr(h, w, CV_8UC3);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            bgr.at<cv::Vec3b>(y, x) =
                cv::Vec3b((uint8_t)(x * 3), (uint8_t)(y * 5), (uint8_t)(x + y));
    cv::rectangle(bgr, cv::Rect(w / 4, h / 4, w / 4, h / 4), cv::Scalar(40, 200, 40), cv::FILLED);
    return bgr;
}

static double max_diff(const cv::Mat &a, const cv::Mat &b)
{
    cv::Mat d;
    cv::absdiff(a, b, d);
    double mx;
    cv::minMaxLoc(d.reshape(1), nullptr, &mx);
    return mx;
}

static std::vector<uint8_t> encode_msg(int32_t fmt, int w, int h, int stride,
                                       const std::vector<uint8_t> &px)
{
    devreach_image_t m;
    std::memset(&m, 0, sizeof m);
    m.utime = 123;
    m.seq = 4;
    m.width = w;
    m.height = h;
    m.stride = stride;
    m.pixel_format = fmt;
    m.fx = 500;
    m.size = (int32_t)px.size();
    m.data = const_cast<uint8_t *>(px.data());
    std::vector<uint8_t> buf((size_t)devreach_image_t_encoded_size(&m));
    devreach_image_t_encode(buf.data(), 0, (int)buf.size(), &m);
    return buf;
}

static void test_formats(void)
{
    const int W = 64, H = 48;
    cv::Mat ref = test_image(W, H), out, rgb, grey;
    dr_head_frame_stats_t st;
    std::memset(&st, 0, sizeof st);
    cv::cvtColor(ref, rgb, cv::COLOR_BGR2RGB);
    /* RGB24, packed and with a padded stride */
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_RGB24, W, H, 0, rgb.data, rgb.total() * 3, 0, 0,
                                  &st), DR_HEAD_FRAME_OK);
    CHECK(max_diff(out, ref) == 0);
    std::vector<uint8_t> pad((size_t)(W * 3 + 16) * H, 0xEE);
    for (int y = 0; y < H; y++)
        std::memcpy(&pad[(size_t)y * (W * 3 + 16)], rgb.ptr(y), (size_t)W * 3);
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_RGB24, W, H, W * 3 + 16, pad.data(), pad.size(),
                                  W, H, &st), DR_HEAD_FRAME_OK);
    CHECK(max_diff(out, ref) == 0);
    /* the last row needs no padding */
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_RGB24, W, H, W * 3 + 16, pad.data(),
                                  pad.size() - 16, W, H, &st), DR_HEAD_FRAME_OK);
    /* BGR24 */
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_BGR24, W, H, 0, ref.data, ref.total() * 3, 0,
                                  0, &st), DR_HEAD_FRAME_OK);
    CHECK(max_diff(out, ref) == 0);
    /* GREY */
    cv::cvtColor(ref, grey, cv::COLOR_BGR2GRAY);
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_GREY, W, H, 0, grey.data, grey.total(), 0, 0,
                                  &st), DR_HEAD_FRAME_OK);
    CHECK_EQ(out.type(), CV_8UC3);
    CHECK_EQ(out.at<cv::Vec3b>(10, 10)[0], grey.at<uint8_t>(10, 10));
    /* YUYV: chroma is shared by pixel pairs, so compare a flat region */
    std::vector<uint8_t> yuyv = dr_head_frame_encode_yuyv(ref);
    CHECK_EQ(yuyv.size(), (size_t)W * H * 2);
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_YUYV, W, H, 0, yuyv.data(), yuyv.size(), 0, 0,
                                  &st), DR_HEAD_FRAME_OK);
    cv::Vec3b g = out.at<cv::Vec3b>(H / 4 + 3, W / 4 + 4);
    CHECK(std::abs(g[0] - 40) <= 4 && std::abs(g[1] - 200) <= 4 && std::abs(g[2] - 40) <= 4);
    CHECK(dr_head_frame_encode_yuyv(cv::Mat(4, 5, CV_8UC3)).empty()); /* odd width */
    /* MJPEG */
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", ref, jpg, {cv::IMWRITE_JPEG_QUALITY, 95});
    CHECK_EQ(dr_head_frame_decode(out, DR_HEAD_FMT_MJPEG, W, H, 0, jpg.data(), jpg.size(), 0, 0,
                                  &st), DR_HEAD_FRAME_OK);
    CHECK(out.cols == W && out.rows == H);
    cv::Vec3b gj = out.at<cv::Vec3b>(H / 4 + 5, W / 4 + 6);
    CHECK(std::abs(gj[1] - 200) <= 12);
    CHECK_EQ(st.n[DR_HEAD_FRAME_OK], 7);
}

static void test_rejections(void)
{
    const int W = 64, H = 48;
    cv::Mat ref = test_image(W, H), out;
    std::vector<uint8_t> px(ref.data, ref.data + ref.total() * 3);
    dr_head_frame_stats_t st;
    std::memset(&st, 0, sizeof st);
    auto dec = [&](int32_t fmt, int w, int h, int stride, const uint8_t *d, size_t n, int ew,
                   int eh) {
        out = cv::Mat(2, 2, CV_8UC3); /* must come back empty */
        int rc = dr_head_frame_decode(out, fmt, w, h, stride, d, n, ew, eh, &st);
        CHECK(rc == DR_HEAD_FRAME_OK || out.empty());
        return rc;
    };
    /* size */
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, 0, H, 0, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_ESIZE);
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, -1, 0, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_ESIZE);
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, 5000, 1, 0, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_ESIZE);
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, H, 0, px.data(), px.size(), 640, 480), DR_HEAD_FRAME_ESIZE);
    CHECK_EQ(dec(DR_HEAD_FMT_YUYV, 63, H, 0, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_ESIZE);
    /* stride */
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, H, W * 3 - 1, px.data(), px.size(), 0, 0),
             DR_HEAD_FRAME_ESTRIDE);
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, H, -3, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_ESTRIDE);
    /* truncated */
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, H, 0, px.data(), px.size() - 1, 0, 0), DR_HEAD_FRAME_ETRUNC);
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, H, 0, nullptr, 0, 0, 0), DR_HEAD_FRAME_ETRUNC);
    CHECK_EQ(dec(DR_HEAD_FMT_BGR24, W, H, W * 3 + 1, px.data(), px.size(), 0, 0),
             DR_HEAD_FRAME_ETRUNC);
    /* unknown format */
    CHECK_EQ(dec(0x34325258 /* 'XR24' */, W, H, 0, px.data(), px.size(), 0, 0),
             DR_HEAD_FRAME_EFORMAT);
    CHECK_EQ(dec(0, W, H, 0, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_EFORMAT);
    /* MJPEG: garbage, a truncated JPEG, one of another size, a header claiming 65535 x 65535 */
    CHECK_EQ(dec(DR_HEAD_FMT_MJPEG, W, H, 0, px.data(), px.size(), 0, 0), DR_HEAD_FRAME_EDECODE);
    std::vector<uint8_t> jpg;
    cv::imencode(".jpg", ref, jpg);
    CHECK_EQ(dec(DR_HEAD_FMT_MJPEG, W, H, 0, jpg.data(), 100, 0, 0), DR_HEAD_FRAME_EDECODE);
    CHECK_EQ(dec(DR_HEAD_FMT_MJPEG, W * 2, H, 0, jpg.data(), jpg.size(), 0, 0),
             DR_HEAD_FRAME_EDECODE);
    std::vector<uint8_t> bomb = jpg;
    for (size_t i = 2; i + 9 < bomb.size(); i++)
        if (bomb[i] == 0xFF && bomb[i + 1] == 0xC0) {
            bomb[i + 5] = bomb[i + 6] = bomb[i + 7] = bomb[i + 8] = 0xFF;
            break;
        }
    CHECK_EQ(dec(DR_HEAD_FMT_MJPEG, W, H, 0, bomb.data(), bomb.size(), 0, 0),
             DR_HEAD_FRAME_EDECODE);
    CHECK_EQ(dec(DR_HEAD_FMT_MJPEG, W, H, 0, nullptr, 0, 0, 0), DR_HEAD_FRAME_EDECODE);
    CHECK_EQ(st.n[DR_HEAD_FRAME_ESIZE], 5);
    CHECK_EQ(st.n[DR_HEAD_FRAME_ESTRIDE], 2);
    CHECK_EQ(st.n[DR_HEAD_FRAME_ETRUNC], 3);
    CHECK_EQ(st.n[DR_HEAD_FRAME_EFORMAT], 2);
    CHECK_EQ(st.n[DR_HEAD_FRAME_EDECODE], 5);
    CHECK_EQ(st.n[DR_HEAD_FRAME_OK], 0);
    CHECK(std::strcmp(dr_head_frame_strerror(DR_HEAD_FRAME_ETRUNC), "truncated") == 0);
    CHECK(std::strcmp(dr_head_frame_strerror(42), "unknown") == 0);
    CHECK_EQ(dr_head_frame_row_bytes(DR_HEAD_FMT_YUYV, 10), 20);
    CHECK_EQ(dr_head_frame_row_bytes(DR_HEAD_FMT_MJPEG, 10), 0);
}

static void test_messages(void)
{
    const int W = 32, H = 24;
    cv::Mat ref = test_image(W, H), rgb, out;
    cv::cvtColor(ref, rgb, cv::COLOR_BGR2RGB);
    std::vector<uint8_t> px(rgb.data, rgb.data + rgb.total() * 3);
    std::vector<uint8_t> msg = encode_msg(DR_HEAD_FMT_RGB24, W, H, 0, px);
    dr_head_frame_stats_t st;
    std::memset(&st, 0, sizeof st);
    devreach_image_t meta;
    CHECK_EQ(dr_head_frame_decode_msg(out, &meta, msg.data(), msg.size(), 0, 0, &st),
             DR_HEAD_FRAME_OK);
    CHECK(max_diff(out, ref) == 0);
    CHECK_EQ(meta.seq, 4);
    CHECK_EQ(meta.utime, 123);
    CHECK(meta.data == nullptr);
    CHECK(meta.fx == 500);
    int w = 0, h = 0;
    CHECK_EQ(dr_head_frame_check_msg(msg.data(), msg.size(), W, H, &w, &h), DR_HEAD_FRAME_OK);
    CHECK(w == W && h == H);
    /* every prefix of the message is refused as a message, never read past */
    int bad = 0;
    for (size_t n = 0; n < msg.size(); n += 7)
        bad += dr_head_frame_decode_msg(out, nullptr, msg.data(), n, 0, 0, &st) ==
               DR_HEAD_FRAME_EMSG;
    CHECK_EQ(bad, (int)((msg.size() + 6) / 7));
    /* a negative or oversized array length (lcm-gen's decoder would memcpy it) */
    std::vector<uint8_t> neg = msg;
    neg[84] = 0xFF, neg[85] = 0xFF, neg[86] = 0xFF, neg[87] = 0xF0;
    CHECK_EQ(dr_head_frame_decode_msg(out, nullptr, neg.data(), neg.size(), 0, 0, &st),
             DR_HEAD_FRAME_EMSG);
    neg[84] = 0x10, neg[87] = 0;
    CHECK_EQ(dr_head_frame_decode_msg(out, nullptr, neg.data(), neg.size(), 0, 0, &st),
             DR_HEAD_FRAME_EMSG);
    /* a zero array length (lcm-gen's decoder would memcpy to NULL: found by fuzz_lcm) */
    neg[84] = neg[85] = neg[86] = neg[87] = 0;
    CHECK_EQ(dr_head_frame_decode_msg(out, nullptr, neg.data(), neg.size(), 0, 0, &st),
             DR_HEAD_FRAME_EMSG);
    /* another type's fingerprint */
    std::vector<uint8_t> fp = msg;
    fp[0] ^= 0x55;
    CHECK_EQ(dr_head_frame_decode_msg(out, nullptr, fp.data(), fp.size(), 0, 0, &st),
             DR_HEAD_FRAME_EMSG);
    /* a well-formed message of a frame that is bad: the frame's own code */
    std::vector<uint8_t> shortpx(px.begin(), px.end() - 10);
    std::vector<uint8_t> m2 = encode_msg(DR_HEAD_FMT_RGB24, W, H, 0, shortpx);
    CHECK_EQ(dr_head_frame_decode_msg(out, nullptr, m2.data(), m2.size(), 0, 0, &st),
             DR_HEAD_FRAME_ETRUNC);
    std::vector<uint8_t> m3 = encode_msg(0x12345678, W, H, 0, px);
    CHECK_EQ(dr_head_frame_check_msg(m3.data(), m3.size(), 0, 0, nullptr, nullptr),
             DR_HEAD_FRAME_EFORMAT);
    CHECK_EQ(dr_head_frame_check_msg(msg.data(), msg.size(), 640, 480, nullptr, nullptr),
             DR_HEAD_FRAME_ESIZE);
    CHECK(out.empty());
}

int main(void)
{
    test_formats();
    test_rejections();
    test_messages();
    return dr_test_end();
}
