/* head_lcm.hpp: devreach-head on LCM (prefix dr_head_lcm_): the node (head_node.hpp) behind its
 * LCM channels, shared by the program (devreach_head.cpp) and by the experiment's node in the
 * loop (tools/experiment/exp_headnode.cpp, `devreach experiment --head node`, which runs it on
 * an in-process memq:// LCM).
 *
 *   in:  DEVREACH_GAZE (devreach_gaze_request_t: look_at), the image channel (devreach_image_t)
 *   out: DEVREACH_FIXATION (devreach_fixation_t) on each fixation, DEVREACH_HEAD_STATE
 *        (devreach_head_state_t, utime = the frame's) after each frame: a renderer looks from
 *        its pan and tilt, and a lockstep driver waits for the frame's utime in it.
 *
 * An LCM image's utime is the node's clock (seconds = utime x 1e-6): a sender in simulated time
 * gets a node in simulated time, deterministic whatever the wall clock does. */
#ifndef DR_HEAD_LCM_HPP
#define DR_HEAD_LCM_HPP

#include <lcm/lcm.h>

#include <cmath>
#include <string>

#include "tools/head/head_node.hpp"
#include "tools/head/head_odrive.h"

struct dr_head_lcm_t {
    dr_head_node_t node;
    lcm_t *lcm = nullptr;
    std::string image_channel = "DEVREACH_IMAGE";
    int quiet = 1;               /* 0: print each fixation on stdout */
    /* the latest LCM image, decoded, not yet run */
    cv::Mat pending;
    int have_pending = 0;
    double pending_t = 0;
    int64_t pending_utime = 0;
    double pending_pose[2] = {NAN, NAN};
    int sim_head = 1;            /* 0: the ODrive head in odrv */
    int gaze_pending = -1;       /* --gaze: a request on the first frame's clock */
    double t_prev = -1;          /* last frame's time (s) */
    dr_head_odrv_t *odrv = nullptr; /* the ODrive head (sim_head 0) */
    unsigned long published_fix = 0, published_state = 0;
};

/* Subscribe a's handlers on lcm (a->lcm = lcm): DEVREACH_GAZE, and the image channel when
 * images != 0. The node must be initialised (dr_head_node_init on a->node). */
void dr_head_lcm_attach(dr_head_lcm_t *a, lcm_t *lcm, int images);

/* Run the pending LCM image (decoded by the image handler) through the node: 1 if one ran. */
int dr_head_lcm_run_pending(dr_head_lcm_t *a);

/* One frame through the node at t_s (utime for the messages), taken at pose (pan, tilt in rad;
 * NULL: the head's current one), with the head's motors around it: the simulated head steps by
 * the time since the last frame, or the ODrive head's estimates are read and its command sent.
 * Publishes the fixation (if any) and the head state. */
void dr_head_lcm_run_frame(dr_head_lcm_t *a, const cv::Mat &bgr, double t_s, int64_t utime,
                           const double *pose);

#endif
