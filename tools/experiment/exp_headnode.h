/* exp_headnode.h: `devreach experiment --head node`, the experiment with devreach-head in the
 * loop instead of the world's built-in retina (issue 15, docs/head.md).
 *
 * The loop is exp_stack.c's, with three of its hooks: the world's own head is the ideal one and
 * its fixations are all dropped (fixation_filter); each firmware gaze request goes to the node
 * as DEVREACH_GAZE (on_gaze); after each lockstep step at the camera's rate (camera.rate_hz),
 * sim/render.c renders the world's scene (table, target, arm, marker, torso) from the node's
 * head pose and publishes it as an RGB24 DEVREACH_IMAGE whose utime is the simulated time. The
 * driver then waits for the node's DEVREACH_HEAD_STATE of that frame (lockstep); every
 * DEVREACH_FIXATION it published on the way goes into the firmware's fixation queue. The node's
 * clock is the images' utime, so a run is deterministic and does not depend on the wall clock.
 *
 * Where the node runs (exp_headnode_cfg_t.url):
 *   memq://  (the default) in this process: tools/head's node behind its LCM channels
 *            (head_lcm.hpp, the code devreach-head runs), on LCM's in-process provider;
 *   udpm://  the devreach-head program as a child process (devreach-head --lcm-image --lcm URL
 *            --plant P); an image not answered within 2 s is sent again.
 *
 * Frames are rendered while the node has something to look at: from each gaze request (a frame
 * goes out just before the request, so the node's clock is the request's time) while its head
 * seeks or tracks, and after a TARGET fixation until the next request (the re-fixation watch);
 * between a HAND fixation and the next request the camera idles (nothing could change what the
 * node publishes). */
#ifndef EXP_HEADNODE_H
#define EXP_HEADNODE_H

#include <stdint.h>

#include "firmware/core.h"
#include "sim/plant.h"
#include "tools/experiment/exp_backend.h"

struct exp_lcm;

typedef struct {
    char url[256];          /* the node's LCM: "memq://" in-process, "udpm://..." a child */
    char head_bin[EXP_PATH_MAX + 32]; /* the devreach-head program (udpm) */
    char plant_file[EXP_PATH_MAX]; /* its --plant ("" the default plant) */
    int width, height;      /* rendered image size (pixels) */
    double hfov_deg;        /* horizontal field of view (degrees) */
    double noise;           /* pixel noise s.d. (colours in [0, 1]) */
    int quiet;
} exp_headnode_cfg_t;

/* Defaults: memq://, 320 x 240 at 60 degrees, pixel noise 0.02. */
void exp_headnode_cfg_default(exp_headnode_cfg_t *c);

/* Create the experiment's backend with the node in the loop (plant p, firmware cfg, seed; lcm
 * the monitor's --lcm or NULL). 0, or -1 with a message on stderr (also when devreach was built
 * without OpenCV: no devreach-head). */
int exp_headnode_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                        uint32_t seed, struct exp_lcm *lcm, const exp_headnode_cfg_t *hc);

/* 1 if this build has the node (OpenCV found), 0 if exp_headnode_create can only fail. */
int exp_headnode_available(void);

#endif
