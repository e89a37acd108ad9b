/* fault_world.h: the closed loop of the single-process experiment, tools/experiment/exp_stack.c
 * itself (the firmware application dr_app on hal/inproc, the simulator's sim_world with its
 * virtual ODrive drivers, head and camera, on one in-process CAN bus, in lockstep), opened
 * through exp_stack.h: fault hooks on its bus, fixations lost on the way to the firmware, and a
 * tap node that sees every frame on the wire. Configuration: exp_fit_cfg_to_plant and the
 * default learner, as the experiment does.
 *
 *   bus node 0  the firmware (dr_app)
 *   bus node 1  the simulator's drivers (sim_world)
 *   bus node 2  the tap: receives everything nodes 0 and 1 send, after the faults; every
 *               Set_Input_Torque is decoded with the host's IEEE float (independently of the
 *               firmware's integer codec) and checked against the firmware's torque limits. */
#ifndef DR_FAULT_WORLD_H
#define DR_FAULT_WORLD_H

#include <stdint.h>

#include "firmware/app/fw_app.h"
#include "hal/inproc/inproc.h"
#include "sim/world.h"
#include "tools/experiment/exp_stack.h"

#define FAULT_NODE_FW 0u
#define FAULT_NODE_DRV 1u
#define FAULT_NODE_TAP 2u

typedef struct {
    uint32_t frames;            /* frames the tap received */
    uint32_t torque_frames;     /* Set_Input_Torque frames seen */
    uint32_t torque_bad;        /* of them: not finite or beyond the joint's torque_max */
    double torque_max_seen[2];  /* largest |torque| seen per joint (N m) */
    uint32_t from_fw, from_drv; /* frames seen by sender (by identifier) */
} fault_tap_t;

typedef struct {
    sim_plant_t plant;
    dr_core_cfg_t cfg;          /* the firmware's configuration given to the loop */
    exp_backend_t be;           /* the experiment's loop (exp_stack_create_opts) */
    exp_stack_t *stack;
    /* the loop's parts (owned by the stack) */
    hal_bus_t *bus;
    dr_app_t *app;
    sim_world_t *world;
    hal_fixq_t *fixq;
    /* results */
    double eval_sum_mm, eval_sum2_mm;
    int eval_n, eval_missing;
    uint32_t fix_dropped;       /* fixations the queue refused (full) */
    uint32_t fix_loss_q16;      /* share of the head's fixations lost before the firmware (the
                                   LCM link is UDP multicast), Q16; 0: none */
    uint32_t fix_made, fix_lost; /* fixations the head made / lost on the way */
    uint64_t fix_rng;
    uint32_t safe_entries;      /* times the firmware was found in SAFE */
    fault_tap_t tap;
} fault_world_t;

/* Build the world for seed with the given fault hooks (n may be 0) and the drivers' heartbeat
 * timeout (0: the firmware's default). 0 or -1 (message printed). */
int fault_world_init(fault_world_t *w, uint32_t seed, const hal_bus_hook_t *hooks, unsigned n,
                  uint32_t hb_timeout_us);

/* Free the loop. */
void fault_world_free(fault_world_t *w);

/* Train until n map updates (Eq. 16) happened. 0, or -1 when the loop stalls or the firmware
 * goes to SAFE (message printed). */
int fault_world_train(fault_world_t *w, int n);

/* Evaluate: the 3 calibrated targets x reaches, noise off, map frozen; the mean error (mm) in
 * *mean_mm. 0 or -1. */
int fault_world_evaluate(fault_world_t *w, int reaches, double *mean_mm);

/* Let the bus settle (no fault hooks, the world keeps running for ms milliseconds) and drain
 * every queue, so that the counters can be compared. */
void fault_world_settle(fault_world_t *w, unsigned ms);

#endif
