/* head_frame.h: devreach-head's frame decoder (prefix dr_head_frame_): one camera frame from
 * raw bytes, or from a DEVREACH_IMAGE LCM message (tools/lcmtypes/image_t.lcm), to an 8-bit BGR
 * image. C-callable (the fuzz harness tests/fuzz/fuzz_head_frame.c is C); implemented in C++
 * with OpenCV (head_frame.cpp): cvtColor for RGB24, BGR24, GREY and YUYV, imdecode (libjpeg) for
 * MJPEG.
 *
 * Every rejection has its own code and counter; a rejected frame yields no image. */
#ifndef DR_HEAD_FRAME_H
#define DR_HEAD_FRAME_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DR_HEAD_FRAME_MAX_SIDE 4096 /* pixels, width and height */

/* Pixel formats: V4L2 fourccs (the constants of devreach_image_t). */
#define DR_HEAD_FMT_RGB24 0x33424752 /* 'RGB3' */
#define DR_HEAD_FMT_BGR24 0x33524742 /* 'BGR3' */
#define DR_HEAD_FMT_GREY 0x59455247  /* 'GREY' */
#define DR_HEAD_FMT_YUYV 0x56595559  /* 'YUYV' */
#define DR_HEAD_FMT_MJPEG 0x47504A4D /* 'MJPG' */

typedef enum {
    DR_HEAD_FRAME_OK = 0,
    DR_HEAD_FRAME_EMSG = 1,    /* LCM message does not decode (bad fingerprint, truncated) */
    DR_HEAD_FRAME_ESIZE = 2,   /* width / height out of 1..4096, odd YUYV width, or not the
                                  size the node expects */
    DR_HEAD_FRAME_ESTRIDE = 3, /* stride under a row's bytes, or negative */
    DR_HEAD_FRAME_ETRUNC = 4,  /* fewer bytes than height x stride */
    DR_HEAD_FRAME_EFORMAT = 5, /* unknown pixel format */
    DR_HEAD_FRAME_EDECODE = 6, /* MJPEG that does not decode, or decodes to another size */
    DR_HEAD_FRAME_N_CODES = 7
} dr_head_frame_code_t;

/* Counters per code (ok included). */
typedef struct {
    unsigned long n[DR_HEAD_FRAME_N_CODES];
} dr_head_frame_stats_t;

/* Short name of a code ("ok", "message", "size", "stride", "truncated", "format", "decode"). */
const char *dr_head_frame_strerror(int code);

/* Bytes of one packed row of a width-pixel row in fmt (0: unknown format or MJPEG). */
size_t dr_head_frame_row_bytes(int32_t fmt, int width);

/* Check and decode raw bytes without keeping the image (the C callers: fuzz harness, tests).
 * expect_w / expect_h > 0 demand that size. Returns a dr_head_frame_code_t; *out_w / *out_h
 * (may be NULL) get the decoded size on DR_HEAD_FRAME_OK. */
int dr_head_frame_check(int32_t fmt, int width, int height, int stride, const uint8_t *data,
                        size_t size, int expect_w, int expect_h, int *out_w, int *out_h);

/* The same for one encoded DEVREACH_IMAGE message. */
int dr_head_frame_check_msg(const uint8_t *buf, size_t len, int expect_w, int expect_h,
                            int *out_w, int *out_h);

#ifdef __cplusplus
}
#endif

#ifdef __cplusplus
#include <opencv2/core.hpp>
#include <vector>

#include "devreach_image_t.h"

/* Decode raw bytes into bgr (CV_8UC3, width x height). Returns a dr_head_frame_code_t and
 * counts it in st (may be NULL). bgr is left empty on a rejection. */
int dr_head_frame_decode(cv::Mat &bgr, int32_t fmt, int width, int height, int stride,
                         const uint8_t *data, size_t size, int expect_w, int expect_h,
                         dr_head_frame_stats_t *st);

/* Decode a devreach_image_t already unpacked by lcm-gen's decoder. */
int dr_head_frame_decode_image(cv::Mat &bgr, const devreach_image_t *m, int expect_w,
                               int expect_h, dr_head_frame_stats_t *st);

/* Encode bgr (CV_8UC3, even width) as packed YUYV (BT.601 limited range, the inverse of
 * OpenCV's COLOR_YUV2BGR_YUYV), for sim_camera and the tests. Empty on an odd width. */
std::vector<uint8_t> dr_head_frame_encode_yuyv(const cv::Mat &bgr);

/* Unpack one encoded DEVREACH_IMAGE message and decode its frame; *meta (may be NULL) gets the
 * header fields (its data pointer cleared). */
int dr_head_frame_decode_msg(cv::Mat &bgr, devreach_image_t *meta, const uint8_t *buf,
                             size_t len, int expect_w, int expect_h, dr_head_frame_stats_t *st);
#endif

#endif
