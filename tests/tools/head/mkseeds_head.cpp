/* mkseeds_head.cpp: the seed corpus of tests/fuzz/fuzz_head_frame.c (tests/fuzz/corpus/head_frame):
 * valid DEVREACH_IMAGE messages (RGB24, YUYV, MJPEG) and raw frames in the harness's layout
 * (byte 0 format selector, 1..4 width, 5..8 height, 9..12 stride, 13 expect, 14..17 raw format,
 * then the pixels), plus a few known-bad ones.
 *   mkseeds_head DIR */
#include <cstdio>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "tools/head/head_frame.h"

static void put(const std::string &dir, const char *name, const std::vector<uint8_t> &b)
{
    FILE *f = std::fopen((dir + "/" + name).c_str(), "wb");
    if (!f)
        return;
    std::fwrite(b.data(), 1, b.size(), f);
    std::fclose(f);
}

static std::vector<uint8_t> msg(int32_t fmt, int w, int h, const std::vector<uint8_t> &px)
{
    devreach_image_t m;
    std::memset(&m, 0, sizeof m);
    m.width = w, m.height = h, m.pixel_format = fmt, m.seq = 1;
    m.size = (int32_t)px.size();
    m.data = const_cast<uint8_t *>(px.data());
    std::vector<uint8_t> b((size_t)devreach_image_t_encoded_size(&m));
    devreach_image_t_encode(b.data(), 0, (int)b.size(), &m);
    return b;
}

static std::vector<uint8_t> raw(uint8_t sel, int w, int h, int stride, int expect, uint32_t fmt,
                                const std::vector<uint8_t> &px)
{
    std::vector<uint8_t> b(18 + px.size(), 0);
    for (int i = 0; i < 4; i++) {
        b[1 + i] = (uint8_t)((uint32_t)w >> (8 * i));
        b[5 + i] = (uint8_t)((uint32_t)h >> (8 * i));
        b[9 + i] = (uint8_t)((uint32_t)stride >> (8 * i));
        b[14 + i] = (uint8_t)(fmt >> (8 * i));
    }
    b[0] = sel;
    b[13] = (uint8_t)expect;
    for (size_t i = 0; i < px.size(); i++)
        b[18 + i] = px[i];
    return b;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: mkseeds_head DIR\n");
        return 2;
    }
    std::string d = argv[1];
    cv::Mat img(16, 16, CV_8UC3, cv::Scalar(40, 200, 40));
    std::vector<uint8_t> rgb(img.data, img.data + img.total() * 3), jpg;
    cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_QUALITY, 50});
    std::vector<uint8_t> yuyv = dr_head_frame_encode_yuyv(img);
    put(d, "msg_rgb24", msg(DR_HEAD_FMT_RGB24, 16, 16, rgb));
    put(d, "msg_yuyv", msg(DR_HEAD_FMT_YUYV, 16, 16, yuyv));
    put(d, "msg_mjpeg", msg(DR_HEAD_FMT_MJPEG, 16, 16, jpg));
    put(d, "msg_unknown_format", msg(0x34325258, 16, 16, rgb));
    put(d, "raw_rgb24", raw(0, 16, 16, 0, 1, 0, rgb));
    put(d, "raw_bgr24_stride", raw(1, 8, 16, 48, 0, 0, rgb));
    put(d, "raw_grey",
        raw(2, 16, 16, 0, 0, 0, std::vector<uint8_t>(rgb.begin(), rgb.begin() + 256)));
    put(d, "raw_yuyv", raw(3, 16, 16, 0, 1, 0, yuyv));
    put(d, "raw_mjpeg", raw(4, 16, 16, 0, 0, 0, jpg));
    put(d, "raw_mjpeg_truncated", raw(4, 16, 16, 0, 0, 0,
                                      std::vector<uint8_t>(jpg.begin(), jpg.begin() + 60)));
    put(d, "raw_rawfmt_yuyv", raw(6, 16, 16, 0, 0, DR_HEAD_FMT_YUYV, yuyv));
    put(d, "raw_truncated",
        raw(0, 16, 16, 0, 0, 0, std::vector<uint8_t>(rgb.begin(), rgb.end() - 5)));
    return 0;
}
