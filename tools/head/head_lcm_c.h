/* head_lcm_c.h: devreach-head's node on LCM (head_lcm.hpp) for C callers: the experiment's
 * node in the loop (tools/experiment/exp_headnode.c) runs it on an in-process memq:// LCM. */
#ifndef DR_HEAD_LCM_C_H
#define DR_HEAD_LCM_C_H

#include <lcm/lcm.h>
#include <stddef.h>

#include "sim/plant.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dr_head_lcm_node dr_head_lcm_node_t;

/* A node with the defaults of devreach-head (2048-receptor retina, default thresholds, the
 * simulated head) and plant p's [head] servo, subscribed on lcm to DEVREACH_GAZE and
 * DEVREACH_IMAGE (its intrinsics from the first image). OpenCV on one thread. NULL with err. */
dr_head_lcm_node_t *dr_head_lcm_node_new(lcm_t *lcm, const sim_plant_t *p, char *err,
                                         size_t errlen);
/* Run the image its handler decoded (after lcm_handle): 1 if one ran (then it published its
 * DEVREACH_HEAD_STATE and any DEVREACH_FIXATION), 0 if none was pending. */
int dr_head_lcm_node_run_pending(dr_head_lcm_node_t *n);
/* TARGET requests track (the tracking scenario) when track != 0. */
void dr_head_lcm_node_set_track(dr_head_lcm_node_t *n, int track);
/* The node's counters as one line (dr_head_node_stats_line) into buf. */
void dr_head_lcm_node_stats(const dr_head_lcm_node_t *n, char *buf, size_t len);
/* Unsubscribe-free teardown (destroy the lcm_t after it). NULL is fine. */
void dr_head_lcm_node_free(dr_head_lcm_node_t *n);

#ifdef __cplusplus
}
#endif

#endif
