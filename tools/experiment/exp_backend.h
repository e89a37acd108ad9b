/* exp_backend.h: what the experiment's driver (exp_run.c) needs from a world: the firmware and
 * the simulated body, stepped in lockstep, with scenarios and ground-truth reach records.
 *
 * Two backends. exp_can.c (--can): the firmware as its own process (devreach-fw over SocketCAN +
 * LCM, in lockstep), the simulator here; the same results. exp_stack.c: the firmware application (dr_app: core + ODrive codec) on the
 * hal/inproc port, and the simulator (dr_sim's sim_world: ODE arm, virtual ODrive drivers on the
 * in-process CAN bus, the head, scenarios) as a library. The world's head is its log-polar
 * camera with the gaze loop (the default) or, for --direct, the ideal head of sim/head.h
 * (ground-truth head angles + fixation noise, no camera): a fast diagnostic of the learner. Every
 * run draws its training targets from the world's scenario (sim/scenario.c). */
#ifndef EXP_BACKEND_H
#define EXP_BACKEND_H

#include "firmware/core.h"
#include "sim/plant.h"
#include "tools/experiment/exp.h"

typedef enum {
    EXP_SC_TRAIN = 0, /* random targets; n = training trials (map updates) to run */
    EXP_SC_EVAL = 1,  /* the 3 calibrated targets, n reaches each (blocks), evaluate mode */
    EXP_SC_TRACK = 2  /* the moving target of Fig. 13, track mode */
} exp_sc_t;

/* One finished reach, ground truth measured when the firmware asked for the HAND gaze. */
typedef struct {
    int target;           /* 0..2 evaluation target, -1 a training target */
    double target_mm[DR_N_PLANE];
    double hand_mm[DR_N_PLANE];
    double error_mm;      /* |hand - target| */
    int settled;          /* the reach settled (0: the settle timeout ended it) */
    int updated;          /* the map was updated (training) */
    int measured;         /* 1 if the ground truth was recorded (HAND gaze requested) */
} exp_rec_t;

/* One sample of the ground truth and of the firmware's command, for the trajectory plots. */
typedef struct {
    double t_s;
    double q_rad[DR_N_JOINTS];      /* joint angles (truth) */
    double qv_rad[DR_N_JOINTS];     /* virtual trajectory: the equilibrium of C_t (Eq. 12) */
    double hand_mm[DR_N_PLANE];
    double tau_nm[DR_N_JOINTS];     /* commanded torques */
    double target_mm[DR_N_PLANE];  /* the current target's centre */
    int phase;            /* dr_phase_t */
} exp_sample_t;

typedef struct {
    const char *name;
    void *ctx;
    /* Start a scenario (the core's mode is set to match). 0 or -1. */
    int (*start)(void *ctx, exp_sc_t sc, int n);
    /* One lockstep step (1 physics step, the firmware ticks when its encoder estimates are in).
     * 1 while the scenario runs, 0 when it is done, -1 on a fault (message on stderr). */
    int (*step)(void *ctx);
    /* Take one finished reach: 1 filled, 0 none. */
    int (*poll)(void *ctx, exp_rec_t *rec);
    /* The firmware core's state and configuration (the map lives there). */
    dr_core_t *(*core)(void *ctx);
    const dr_core_cfg_t *(*cfg)(void *ctx);
    /* The current sample. */
    void (*sample)(void *ctx, exp_sample_t *s);
    /* Make the body change (exp.h's exp_change_t: a link, the hand's mass, the friction, the
     * head; the firmware is not told). 0 or -1. */
    int (*change_body)(void *ctx, const exp_change_t *change);
    /* Simulated seconds so far. */
    double (*sim_time)(void *ctx);
    void (*destroy)(void *ctx);
} exp_backend_t;

/* The simulated time (s) scenario sc with n trials (train) or reaches per target (eval) may
 * take before the driver calls it stalled: 40 s a training trial + 60 s, 30 s an evaluation
 * reach, 60 s the tracking run. The one budget of the experiment's loop (exp_run.c) and of the
 * fault tests (tests/faults/fault_world.c). */
static inline double exp_sc_budget_s(exp_sc_t sc, int n)
{
    if (sc == EXP_SC_TRAIN)
        return 40.0 * n + 60.0;
    if (sc == EXP_SC_EVAL)
        return 30.0 * EXP_N_TARGETS * n;
    return 60.0;
}

struct exp_lcm; /* tools/experiment/exp_lcm.h */
/* Create the full-stack backend (dr_app on hal/inproc + dr_sim). lcm: NULL, or where to publish
 * every devreach channel while it runs (--lcm, exp_lcm.h). 0 or -1. exp_stack.h opens the same
 * loop further (bus hooks, extra bus nodes, the bus, the app: the fault tests). */
int exp_stack_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                     uint32_t seed, struct exp_lcm *lcm);

#endif
