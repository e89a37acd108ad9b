/* exp_stack.h: the experiment's closed loop (exp_stack.c) for code that needs more than the
 * exp_backend_t interface: the fault-injection tests (tests/faults/fault_world.c) put hooks on
 * its in-process CAN bus, listen on an extra bus node, lose fixations on the way and read the
 * firmware's counters. One loop, so the fault tests test the experiment's loop.
 *
 * The loop (see exp_stack.c): bus node 0 the firmware (dr_app on hal/inproc), node 1 the
 * simulator's virtual ODrive drivers (sim_world), nodes 2.. extra (they hear every frame);
 * each lockstep step: dr_app_poll -> dr_app_tick when the estimates are in -> sim_world_step ->
 * after_step hook -> time += dt.
 *
 *   exp_stack_opts_t so;  exp_stack_opts_default(&so);
 *   so.extra_nodes = 1;  so.hooks = h;  so.n_hooks = n;  so.after_step = drain;  so.user = me;
 *   exp_backend_t be;  exp_stack_create_opts(&be, &plant, &cfg, seed, &so);
 *   exp_stack_t *s = exp_stack_of(&be);
 *   be.start(be.ctx, EXP_SC_TRAIN, 134);  while (be.step(be.ctx) > 0) ...;  be.destroy(be.ctx);
 */
#ifndef EXP_STACK_H
#define EXP_STACK_H

#include <stdint.h>

#include "firmware/app/fw_app.h"
#include "hal/inproc/inproc.h"
#include "sim/world.h"
#include "tools/experiment/exp_backend.h"

typedef struct exp_stack exp_stack_t;

typedef struct {
    unsigned extra_nodes;          /* bus nodes after the firmware's (0) and the drivers' (1),
                                      numbered 2..; each receives every frame on the wire */
    const hal_bus_hook_t *hooks;   /* fault hooks added to the bus before anything runs */
    unsigned n_hooks;
    uint32_t hb_timeout_us;        /* the firmware's driver heartbeat timeout; 0: its default */
    /* Each fixation the head makes, before it is queued for the firmware: return 0 to lose it
     * (a lost LCM datagram). NULL: every fixation goes through. */
    int (*fixation_filter)(void *user, const hal_fixation_t *f);
    /* After every lockstep step (after sim_world_step, before time advances): e.g. drain an
     * extra node. NULL: none. */
    void (*after_step)(void *user);
    /* Each gaze request of the firmware, after the world has acted on it (a head outside the
     * world: --head node, exp_headnode.h). NULL: none. */
    void (*on_gaze)(void *user, uint8_t look_at);
    void *user;                    /* for the three hooks */
    struct exp_lcm *lcm;           /* --lcm (exp_lcm.h): NULL, publish nothing */
    int head_model;                /* the world's head (sim/head.h sim_head_model_t):
                                      SIM_HEAD_MODEL_RETINA (0, the camera), or
                                      SIM_HEAD_MODEL_IDEAL (--direct: ground truth + noise) */
} exp_stack_opts_t;

/* Defaults: no extra node, no bus hooks, the firmware's heartbeat timeout, no fixation filter
 * and no after-step hook, no LCM, the retina head: the experiment's loop. */
void exp_stack_opts_default(exp_stack_opts_t *o);
/* Create the full-stack backend for plant p, firmware cfg (copied; its target re-request
 * period is set to 2 s), seed (bus, simulator), with the options o (NULL: the defaults).
 * 0 or -1 (message on stderr). */
int exp_stack_create_opts(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                          uint32_t seed, const exp_stack_opts_t *o);
/* The stack behind a backend made by exp_stack_create(_opts); NULL for any other backend. */
exp_stack_t *exp_stack_of(const exp_backend_t *be);
/* The in-process CAN bus (hooks, counters, nodes). */
hal_bus_t *exp_stack_bus(exp_stack_t *s);
/* The firmware application (its core, axes and counters; status via dr_app_status). */
dr_app_t *exp_stack_app(exp_stack_t *s);
/* The simulated world (arm, drivers, head). */
sim_world_t *exp_stack_world(exp_stack_t *s);
/* The fixation queue between the head and the firmware (pushed, dropped, polled). */
hal_fixq_t *exp_stack_fixq(exp_stack_t *s);
/* Fixations the queue refused because it was full (not the filter's losses). */
uint32_t exp_stack_fix_dropped(const exp_stack_t *s);
/* Simulated time (us). */
dr_us_t exp_stack_now_us(const exp_stack_t *s);
/* steps lockstep steps with no scenario bookkeeping (the world keeps running; after_step is
 * called): e.g. to let the bus settle before reading the counters. */
void exp_stack_idle(exp_stack_t *s, unsigned steps);

#endif
