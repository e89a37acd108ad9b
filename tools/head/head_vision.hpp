/* head_vision.hpp: devreach-head's eye (paper section 3: colour segmentation, a log-polar
 * retina of about 2000 pixels, the centre of gravity of each blob), prefix dr_head_.
 *
 * Segmentation: OpenCV's cvtColor(BGR2HSV) and inRange with configurable thresholds (hue in
 * OpenCV's 0..179; h_lo > h_hi wraps through 0, as red needs), then a 3x3 morphological opening.
 *
 * Retina: rings x sectors receptors centred on the principal point; the first fovea_rings rings
 * are spaced linearly out to the fovea's radius, the others geometrically out to r_max (the
 * layout of sim/retina.c, in the image plane). The masks are sampled with cv::warpPolar: linear
 * for the fovea, WARP_POLAR_LOG for the periphery, m x m samples per receptor averaged by
 * cv::resize(INTER_AREA), so each receptor reports the share of its area that is in the mask
 * (its coverage c_i in [0, 1]); receptors past the image's edge are blind.
 *
 * Centre of gravity in the retina: x = sum(c_i w_i x_i) / sum(c_i w_i) with w_i the receptor's
 * area and (x_i, y_i) its area centroid, in image coordinates (the tangent plane: x right, y up,
 * x = (u + 0.5 - cx) / fx), the coordinates sim/head.c's gaze servo takes. A blob is seen when
 * its receptors add up to min_blob equivalent receptors (sum c_i >= min_blob). */
#ifndef DR_HEAD_VISION_HPP
#define DR_HEAD_VISION_HPP

#include <opencv2/core.hpp>
#include <string>
#include <vector>

/* HSV thresholds (OpenCV ranges: h 0..179, s and v 0..255), inclusive. */
struct dr_head_hsv_t {
    int h_lo, h_hi; /* h_lo > h_hi: the range wraps through 0 (red) */
    int s_lo, s_hi;
    int v_lo, v_hi;
};

/* The two colours the paper segments. */
enum { DR_HEAD_TARGET = 0, DR_HEAD_HAND = 1, DR_HEAD_N_COLOURS = 2 };

/* Defaults that fit the simulator's rendered colours and most printed green / red markers. */
dr_head_hsv_t dr_head_hsv_default(int colour);

/* Parse "h_lo,h_hi,s_lo,s_hi,v_lo,v_hi" (integers in range): 0, or -1 naming the problem. */
int dr_head_hsv_parse(dr_head_hsv_t *out, const char *text, std::string *err);

/* "h_lo,h_hi,s_lo,s_hi,v_lo,v_hi". */
std::string dr_head_hsv_format(const dr_head_hsv_t &t);

/* Binary mask (CV_8U, 0 / 255) of the pixels of bgr within t (then opened 3x3 if open != 0). */
void dr_head_segment(cv::Mat &mask, const cv::Mat &bgr, const dr_head_hsv_t &t, int open);

/* Calibration: thresholds from the pixels of bgr inside roi (the marked region): the hue
 * interval holding 96 % of them (circular, so red works) widened by 5, saturation and value
 * from 0.6 x and 0.5 x their 2nd percentile up to 255. 0, or -1 if roi is empty or off the
 * image, or its pixels are too grey (median saturation < 40) to define a colour. */
int dr_head_calibrate(dr_head_hsv_t *out, const cv::Mat &bgr, const cv::Rect &roi,
                      std::string *err);

/* Retina layout. */
struct dr_head_retina_cfg_t {
    int rings;         /* rings, fovea included (default 64) */
    int fovea_rings;   /* linearly spaced rings in the fovea (default 6) */
    int sectors;       /* receptors per ring (default 32): 64 x 32 = 2048 receptors */
    double fovea_deg;  /* fovea diameter (deg, default 2) */
    double rmax_px;    /* outer radius (pixels); <= 0: the half diagonal of the image */
    int samples;       /* warpPolar samples per receptor and axis (default 6) */
    double min_blob;   /* equivalent receptors a blob needs to be seen (default 3) */
};

void dr_head_retina_cfg_default(dr_head_retina_cfg_t *c);

/* One colour blob in the retina. */
struct dr_head_blob_t {
    double x, y;        /* centre of gravity, image coordinates (tan units, y up) */
    double count;       /* equivalent receptors: sum c_i */
    double area;        /* sum c_i w_i (tan units^2) */
    double solid_sr;    /* sum c_i (solid angle of receptor i) (sr): the blob's size on the
                           sphere, the same wherever it is in the image */
    int seen;           /* count >= min_blob */
};

struct dr_head_retina_t {
    dr_head_retina_cfg_t cfg;
    int width, height;       /* image size the layout is for */
    double fx, cx, cy;       /* intrinsics it was built with (square pixels) */
    double rf_px, rmax_px;   /* fovea and outer radius (pixels) */
    int log_w, log_c0;       /* warpPolar log width and first periphery column */
    std::vector<float> x, y, w;  /* per receptor (ring-major: i = ring * sectors + sector) */
    std::vector<float> sr;       /* per receptor: solid angle w / (1 + x^2 + y^2)^1.5 (sr) */
    cv::Mat cover;           /* last frame: CV_8UC3 sectors x rings (target, hand, in-image) */
};

/* Lay out the retina for a width x height image of focal length fx (pixels) and principal
 * point (cx, cy). 0, or -1 naming the problem (too many receptors, a fovea under 1.5 pixels,
 * r_max not beyond the fovea). */
int dr_head_retina_init(dr_head_retina_t *r, const dr_head_retina_cfg_t *cfg, int width,
                        int height, double fx, double cx, double cy, std::string *err);

/* Receptors (rings x sectors). */
int dr_head_retina_n(const dr_head_retina_t *r);

/* Sample the target and hand masks (CV_8U, the layout's size) into the receptors. */
void dr_head_retina_sample(dr_head_retina_t *r, const cv::Mat &target_mask,
                           const cv::Mat &hand_mask);

/* Blob of colour (DR_HEAD_TARGET or DR_HEAD_HAND) in the last sample. Returns out->seen. */
int dr_head_retina_blob(const dr_head_retina_t *r, int colour, dr_head_blob_t *out);

/* Full-resolution centre of gravity of a mask by cv::moments, in image coordinates (the
 * reference the retina's is compared with). Returns the mask's pixel count (0: no blob). */
double dr_head_mask_cog(double *x, double *y, const cv::Mat &mask, double fx, double fy,
                        double cx, double cy);

#endif
