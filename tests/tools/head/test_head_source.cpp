/* test_head_source.cpp: tools/head/head_source.cpp: an image folder in name order with a bad
 * file counted and skipped, the end of the folder, --loop, a video file written and read back,
 * and sources that do not open (a missing camera, file or folder) refused with a message. */
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <unistd.h>

#include "tools/head/head_source.hpp"

extern "C" {
#include "tests/testlib.h"
}

int main(void)
{
    char tmpl[] = "/tmp/dr_head_src_XXXXXX";
    const char *dir = mkdtemp(tmpl);
    if (!CHECK(dir != nullptr))
        return dr_test_end();
    std::string d = dir;
    for (int i = 0; i < 3; i++) {
        cv::Mat img(48, 64, CV_8UC3, cv::Scalar(i * 50, 100, 200));
        CHECK(cv::imwrite(d + "/f" + std::to_string(i) + ".png", img));
    }
    FILE *bad = std::fopen((d + "/f1b.png").c_str(), "w"); /* sorts between f1 and f2 */
    std::fputs("not a png", bad);
    std::fclose(bad);
    FILE *txt = std::fopen((d + "/notes.txt").c_str(), "w"); /* not an image: not listed */
    std::fputs("x", txt);
    std::fclose(txt);
    dr_head_source_t s;
    std::string err;
    CHECK(dr_head_source_open(&s, DR_HEAD_SRC_IMAGES, d, &err) == 0);
    CHECK_EQ(s.files.size(), 4u);
    cv::Mat f;
    int seq[6];
    for (int i = 0; i < 6; i++)
        seq[i] = dr_head_source_read(&s, f, 0);
    CHECK(seq[0] == 1 && seq[1] == 1 && seq[2] == 0 && seq[3] == 1 && seq[4] == -1 && seq[5] == -1);
    CHECK_EQ(s.bad_files, 1);
    CHECK_EQ(s.frames, 3);
    s.loop = 1;
    CHECK_EQ(dr_head_source_read(&s, f, 0), 1); /* back at f0 */
    CHECK_EQ(f.at<cv::Vec3b>(0, 0)[0], 0);
    /* a video file */
    std::string vid = d + "/v.avi";
    cv::VideoWriter w(vid, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                      cv::Size(64, 48));
    if (w.isOpened()) {
        for (int i = 0; i < 5; i++)
            w.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 200, 0)));
        w.release();
        dr_head_source_t v;
        CHECK(dr_head_source_open(&v, DR_HEAD_SRC_VIDEO, vid, &err) == 0);
        int n = 0, r;
        while ((r = dr_head_source_read(&v, f, 0)) == 1)
            n++;
        CHECK_EQ(n, 5);
        CHECK_EQ(r, -1);
    } else {
        std::printf("no video writer in this OpenCV: video file case skipped\n");
    }
    /* sources that do not open */
    dr_head_source_t m;
    CHECK(dr_head_source_open(&m, DR_HEAD_SRC_IMAGES, d + "/nothing", &err) == -1);
    CHECK(!err.empty());
    CHECK(dr_head_source_open(&m, DR_HEAD_SRC_VIDEO, d + "/missing.avi", &err) == -1);
    CHECK(dr_head_source_open(&m, DR_HEAD_SRC_CAMERA, "/dev/video_does_not_exist", &err) == -1);
    CHECK(err.find("V4L2") != std::string::npos);
    CHECK(dr_head_source_open(&m, 7, d, &err) == -1);
    /* a camera that disappears: counted once, no frame, reopen tried every reopen_s */
    dr_head_source_t gone;
    gone.kind = DR_HEAD_SRC_CAMERA;
    gone.path = "/dev/video_unplugged";
    CHECK_EQ(dr_head_source_read(&gone, f, 10.0), 0);
    CHECK(f.empty());
    CHECK_EQ(gone.lost, 1);
    CHECK_EQ(dr_head_source_read(&gone, f, 10.5), 0); /* waiting */
    CHECK_EQ(dr_head_source_read(&gone, f, 11.2), 0); /* reopen fails */
    CHECK_EQ(gone.lost, 1);
    CHECK_EQ(gone.reopened, 0);
    CHECK(gone.t_lost_s == 11.2);
    CHECK(dr_head_fourcc("YUYV") == 0x56595559);
    CHECK(dr_head_fourcc("YUV") == 0);
    CHECK(std::system(("rm -rf " + d).c_str()) == 0);
    return dr_test_end();
}
