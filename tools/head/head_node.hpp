/* head_node.hpp: devreach-head's node (prefix dr_head_node_): frames in, fixations out.
 *
 * Gaze control is the simulator's own (sim/head.c, paper section 3.2, Fig. 8), not a copy: the
 * node holds a sim_head_t configured from a plant file's [head] section (fix_error_deg,
 * fix_speed_degps, gaze_gain, search grid, seek_timeout_s, track_rate_hz) and feeds it the
 * retina's blob each frame. DEVREACH_GAZE is obeyed as sim/world.c obeys it: TARGET starts a
 * seek for the green blob (or, with track, keeps tracking it at head.track_rate_hz), HAND a seek
 * for the red one (ignored while tracking). A fixation is published when the head fixates:
 * image error under head.fix_error_deg and head speed under head.fix_speed_degps.
 *
 * Re-fixation (section 3.4, Fig. 12 target 2): after a TARGET fixation the node keeps watching
 * the target until the next gaze request; when the centre of gravity of its visible part moves
 * more than refix_deg off the fovea (the hand covers part of it), the head servos onto the
 * remaining part and publishes a new TARGET fixation, its confidence the visible share (the
 * blob's solid angle over the largest seen since the request).
 *
 * The head's joints: the node reads their angles and speeds (set_joints: encoders of a real
 * head) or simulates them (step: sim_head_step, the antagonist first-order head of sim/head.h,
 * "the simulated head"); the commanded position is the equilibrium point sim_head_ep.
 *
 * Bad input never fixates: a frame that failed to decode is counted and skipped; a frozen stream
 * (the same image for frozen_frames frames while the head moved more than frozen_deg) and a
 * stale one (no frame for stale_s while looking) are counted, and their frames treated as
 * unseen until the images change again. */
#ifndef DR_HEAD_NODE_HPP
#define DR_HEAD_NODE_HPP

#include <cstdint>
#include <string>

#include "tools/head/head_frame.h"
#include "tools/head/head_vision.hpp"

#include <ode/ode.h> /* C++-aware itself: included before the sim headers' extern "C" */
extern "C" {
#include "sim/head.h"
#include "sim/plant.h"
}

struct dr_head_node_cfg_t {
    sim_plant_t plant;            /* [head] keys for the servo; camera.min_blob unused here */
    dr_head_retina_cfg_t retina;
    dr_head_hsv_t hsv[DR_HEAD_N_COLOURS];
    int open;                     /* morphological opening of the masks */
    int track;                    /* TARGET requests track (the tracking scenario, Fig. 13) */
    int refixate;                 /* re-fixation on partial occlusion (default on) */
    double refix_deg;             /* centroid shift that triggers it (default 2 x fix_error) */
    int frozen_frames;            /* identical frames that make a frozen stream (default 10) */
    double frozen_deg;            /* ... while the head moved this much (default 1 degree) */
    double stale_s;               /* no frame this long while looking: stale (default 0.5) */
    double fx, fy, cx, cy;        /* intrinsics (pixels); fx <= 0: from hfov_deg and the size */
    double hfov_deg;              /* horizontal field of view when fx is unknown (default 60) */
};

/* Defaults: the default plant's [head], a 2048-receptor retina, default thresholds. */
void dr_head_node_cfg_default(dr_head_node_cfg_t *c);

struct dr_head_node_stats_t {
    dr_head_frame_stats_t frame;  /* decoder outcomes */
    unsigned long frames;         /* frames the vision ran on */
    unsigned long resized;        /* frames of another size than the layout's (rejected) */
    unsigned long frozen;         /* frames inside a frozen stretch */
    unsigned long stale;          /* stale episodes */
    unsigned long unseen;         /* looking, blob not seen */
    unsigned long fixations;      /* published */
    unsigned long refixations;    /* of them: re-fixations after partial occlusion */
    unsigned long gaze_requests;
    unsigned long gaze_rejected;  /* look_at not TARGET or HAND */
};

/* One fixation to publish (devreach_fixation_t's fields). */
struct dr_head_fix_t {
    int64_t utime;
    int32_t seq;
    int kind;              /* 0 TARGET, 1 HAND */
    double pan_rad, tilt_rad;
    double confidence;
    int refixation;        /* 1: after partial occlusion */
    double err_deg;        /* image error at the fixation */
};

struct dr_head_node_t {
    dr_head_node_cfg_t cfg;
    sim_head_t head;
    dr_head_retina_t retina;
    int have_layout;
    std::string layout_err;
    dr_head_node_stats_t st;
    int32_t seq;
    /* re-fixation watch */
    int watching;
    int pending_refix;           /* the next fixation is a re-fixation */
    double max_area;             /* largest blob solid angle since the request (sr) */
    /* stream health */
    uint64_t last_hash;
    int same_count;
    double same_q[2];            /* head angles when the identical run began */
    int frozen;
    double t_last_frame_s;
    double t_request_s;          /* last gaze request */
    int stale;
    dr_head_blob_t last_blob[DR_HEAD_N_COLOURS];
};

/* Initialise (the head at head.rest_rad, idle). 0, or -1 with err (bad plant or config). */
int dr_head_node_init(dr_head_node_t *n, const dr_head_node_cfg_t *cfg, std::string *err);

/* A gaze request (DEVREACH_GAZE look_at) at t_s: 0 TARGET, 1 HAND; others are counted and
 * ignored (returns -1). */
int dr_head_node_gaze(dr_head_node_t *n, int look_at, double t_s);

/* Joint angles (rad) and speeds (rad/s) measured on a real head. */
void dr_head_node_set_joints(dr_head_node_t *n, const double q_rad[2], const double qd_radps[2]);

/* Simulated head: advance its actuators by dt_s (1 ms sub-steps, as the simulator steps). */
void dr_head_node_step(dr_head_node_t *n, double dt_s);

/* Commanded position: the equilibrium point (pan, tilt) in rad. */
void dr_head_node_command(const dr_head_node_t *n, double ep_rad[2]);

/* One decoded frame (BGR) taken at t_s (utime for the message). Returns 1 with *fix filled when
 * a fixation is to be published, 0 otherwise. */
int dr_head_node_frame(dr_head_node_t *n, const cv::Mat &bgr, double t_s, int64_t utime,
                       dr_head_fix_t *fix);

/* The same for a frame taken at a known head pose (pan, tilt in rad: an LCM image's pan_rad,
 * tilt_rad), older than the head's current one: the blob is carried from the camera at that
 * pose to the camera at the current pose before the servo sees it (latency compensation: the
 * world direction fwd + x right + y up of the capture basis, re-projected). Non-finite angles:
 * as dr_head_node_frame. */
int dr_head_node_frame_at(dr_head_node_t *n, const cv::Mat &bgr, double t_s, int64_t utime,
                          double pan_rad, double tilt_rad, dr_head_fix_t *fix);

/* A frame that failed to decode (code: dr_head_frame_code_t) is only counted. */
void dr_head_node_bad_frame(dr_head_node_t *n, int code);

/* No frame arrived by t_s: marks the stream stale after cfg.stale_s while looking. */
void dr_head_node_tick(dr_head_node_t *n, double t_s);

/* One line of counters ("frames=.. ok=.. size=.. ..."). */
std::string dr_head_node_stats_line(const dr_head_node_t *n);

#endif
