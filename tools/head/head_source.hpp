/* head_source.hpp: where devreach-head's frames come from (prefix dr_head_source_): a V4L2
 * camera (cv::VideoCapture with CAP_V4L2: YUYV or MJPEG, converted to BGR by OpenCV), a video
 * file (cv::VideoCapture, FFmpeg) or a folder of images (cv::glob + cv::imread, sorted by name).
 * LCM image channels are read by devreach_head.cpp through head_frame.h.
 *
 * A camera that stops delivering (unplugged, driver error) is counted (lost), released and
 * reopened every reopen_s; an image that does not load is counted (bad_files) and skipped. */
#ifndef DR_HEAD_SOURCE_HPP
#define DR_HEAD_SOURCE_HPP

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

enum { DR_HEAD_SRC_CAMERA = 0, DR_HEAD_SRC_VIDEO = 1, DR_HEAD_SRC_IMAGES = 2 };

struct dr_head_source_t {
    int kind = 0;
    std::string path;
    cv::VideoCapture cap;
    std::vector<std::string> files;
    size_t next = 0;
    int loop = 0;              /* video / images: start again at the end */
    int fourcc = 0;            /* camera: requested pixel format (0: the driver's) */
    int width = 0, height = 0;     /* camera: requested size (0: the driver's) */
    double fps = 0;            /* camera: requested rate (0: the driver's) */
    double reopen_s = 1.0;       /* camera: retry period after a loss (default 1 s) */
    double t_lost_s = -1;       /* when it was lost (-1: not lost) */
    unsigned long frames = 0, lost = 0, reopened = 0, bad_files = 0;
};

/* Open a source: kind DR_HEAD_SRC_*, path a device (/dev/video0, or a number), a file or a
 * folder. Requested camera settings are taken from s->fourcc, width, height, fps (set them
 * before). 0, or -1 with err. */
int dr_head_source_open(dr_head_source_t *s, int kind, const std::string &path,
                        std::string *err);

/* Read the next frame at t_s (monotonic seconds, for the camera's reopen timer). Returns 1 with
 * bgr filled, 0 when no frame is available now (camera lost, waiting to reopen; a bad image
 * skipped), -1 at the end of a file or folder. */
int dr_head_source_read(dr_head_source_t *s, cv::Mat &bgr, double t_s);

/* "V4L2 FOURCC" of a four-letter string ("YUYV", "MJPG"); 0 if it is not four letters. */
int dr_head_fourcc(const char *s);

#endif
