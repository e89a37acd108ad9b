/* world.h: the whole simulated robot in one object (prefix sim_world_): the ODE arm, its two
 * virtual ODrive drivers on a CAN port, the head with its log-polar camera, the target, the
 * scenario and the ground-truth log. It is the library form of devreach-sim, and what the
 * single-process experiment drives in lockstep:
 *
 *   for (;;) {                           // one 1 ms tick
 *       run the firmware one tick (it reads the estimates, sends torque commands);
 *       hand the firmware's gaze requests to sim_world_gaze_request();
 *       sim_world_step(w, now_us);       // drivers take the commands, physics steps once
 *       now_us += sim_world_dt_us(w);    // encoder estimates for now_us are on the bus
 *       if (sim_world_done(w)) break;
 *   }
 *
 * The head is the antagonist head with its log-polar camera, or (cfg.head_model) an ideal head
 * that fixates the ground truth with noise (sim/head.h). Fixations go to cfg.on_fixation
 * (doubles; the caller converts them to hal_fixation_t with sim_fixation_to_hal or to LCM
 * devreach_fixation_t with sim/lcm_conv.h). Reaches (sim_reach_t) go to cfg.on_reach and to
 * cfg.reach_csv.
 * The world is deterministic for a seed: own PRNG, its own step counter for all internal
 * timing, no time of day. Storage: the caller's sim_world_t (no heap besides ODE's). */
#ifndef SIM_WORLD_H
#define SIM_WORLD_H

#include <stdint.h>
#include <stdio.h>

#include "hal/can.h"
#include "hal/fixation.h"
#include "common/fixed_host.h"
#include "sim/arm.h"
#include "sim/bus.h"
#include "sim/drivers.h"
#include "sim/head.h"
#include "sim/head_drv.h"
#include "sim/plant.h"
#include "sim/retina.h"
#include "sim/rng.h"
#include "sim/scenario.h"
#include "sim/truth.h"

/* What the head tells the firmware (hal/fixation.h in doubles). */
typedef struct {
    dr_us_t t_us;       /* when the image was taken (world time) */
    uint32_t seq;       /* +1 per fixation */
    int kind;           /* 0 TARGET, 1 HAND (hal_fix_kind_t) */
    double pan_rad, tilt_rad;
    double confidence;  /* [0, 1]: share of the blob's receptors seen (occlusion) */
} sim_fixation_t;

typedef void (*sim_fixation_fn)(void *ctx, const sim_fixation_t *f);
typedef void (*sim_reach_fn)(void *ctx, const sim_reach_t *r);

typedef struct {
    sim_plant_t plant;         /* copied into the world */
    sim_scenario_t scenario;
    uint64_t seed;
    hal_can_t *can;            /* the drivers' port; NULL: the world's own sim_bus, whose
                                  other node is sim_world_host_can() */
    sim_fixation_fn on_fixation;
    void *fix_ctx;
    sim_reach_fn on_reach;
    void *reach_ctx;
    FILE *truth_csv;           /* samples table (NULL: none) */
    FILE *reach_csv;           /* reaches table (NULL: none) */
    int no_camera;             /* 1: never render (the arm alone, for benchmarks) */
    int head_model;            /* sim_head_model_t (sim/head.h): SIM_HEAD_MODEL_RETINA (0, the
                                  camera and gaze loop) or SIM_HEAD_MODEL_IDEAL (ground-truth
                                  angles + fixation noise, no camera) or
                                  SIM_HEAD_MODEL_ODRIVE (the joints on two virtual ODrive axes,
                                  commanded from outside) */
    hal_can_t *head_can;       /* SIM_HEAD_MODEL_ODRIVE: the head axes' port (may be another
                                  socket on the arm's bus); NULL: the world's own sim_bus, whose
                                  node for the head's host is sim_world_head_host_can() */
    int head_drv_set;          /* 1: head_drv below is the axes' configuration; 0: defaults
                                  (sim_hdrv_cfg_default) */
    sim_hdrv_cfg_t head_drv[DR_N_HEAD_AXES];
} sim_world_cfg_t;

#define SIM_REACH_KEEP 256 /* last reaches kept in the world (all go to on_reach) */

typedef struct {
    sim_world_cfg_t cfg;
    sim_plant_t plant;
    sim_rng_t rng;
    sim_arm_t arm;
    sim_drv_bank_t drv;
    sim_bus_t bus;             /* used when cfg.can is NULL */
    sim_head_t head;
    sim_retina_t retina;
    sim_scene_t scene;
    dGeomID target_geom, torso_geom;
    sim_scen_t scen;
    uint64_t steps;            /* physics steps so far */
    uint32_t dt_us;
    uint32_t cam_every, truth_every; /* in steps (0: never) */
    uint32_t fix_seq;
    double tau_nm[DR_N_JOINTS];          /* torques applied at the last step */
    sim_reach_t reach[SIM_REACH_KEEP];
    int n_reach;               /* reaches recorded in this scenario */
    double err_sum_mm, err_sq_mm2;
    unsigned long frames;      /* camera frames rendered */
    int trial;                 /* trial of the current target */
    /* the ideal head (head_model SIM_HEAD_MODEL_IDEAL) */
    int ideal_pending;         /* a fixation waits for ideal_due_us */
    dr_us_t ideal_due_us;
    sim_fixation_t ideal_fix;  /* its kind and angles (t_us, seq set when published) */
    int ideal_tracking;        /* tracking: a fixation every ideal_track_us */
    dr_us_t ideal_next_track_us;
    uint32_t ideal_track_us;
    sim_hdrv_bank_t hdrv;      /* the head's axes (head_model SIM_HEAD_MODEL_ODRIVE) */
} sim_world_t;

/* Default configuration: default plant, train:134, seed 1, own bus, no sinks, the retina
 * head. */
void sim_world_cfg_default(sim_world_cfg_t *cfg);

/* Build the world. 0, or -1 with a message in err. */
int sim_world_init(sim_world_t *w, const sim_world_cfg_t *cfg, char *err, size_t errlen);

/* Free ODE objects. */
void sim_world_free(sim_world_t *w);

/* The firmware's side of the world's own bus (NULL when cfg.can was given). */
hal_can_t *sim_world_host_can(sim_world_t *w);

/* The head's host side of the world's own bus (head_model SIM_HEAD_MODEL_ODRIVE without
 * cfg.head_can; else NULL): where devreach-head's ODrive head (or a test) sends its commands. */
hal_can_t *sim_world_head_host_can(sim_world_t *w);

/* A gaze request from the firmware (0 TARGET, 1 HAND, hal_gaze_kind_t) at now_us. TARGET: the
 * scenario presents its next target and the head looks for it. HAND: the reach is recorded
 * (ground truth; a second HAND request for the same target, a corrective submovement, is not),
 * then the head looks for the red marker, also after the scenario's last reach (not when
 * tracking). Returns 1 if acted upon, 0 if the scenario is done (TARGET; HAND when tracking)
 * or kind is unknown. */
int sim_world_gaze_request(sim_world_t *w, int kind, dr_us_t now_us);

/* Exactly one physics step: the drivers take the commands waiting on their port (at now_us),
 * the arm steps with their torques, the head and camera run, the estimates for
 * now_us + dt go out. */
void sim_world_step(sim_world_t *w, dr_us_t now_us);

/* World time (us since start: steps x dt). */
dr_us_t sim_world_now_us(const sim_world_t *w);

/* The physics step (us). */
uint32_t sim_world_dt_us(const sim_world_t *w);

/* 1 when the scenario is over. */
int sim_world_done(const sim_world_t *w);

/* Switch to another scenario now (the arm stays where it is; reach records restart). */
void sim_world_set_scenario(sim_world_t *w, const sim_scenario_t *sc);

/* Change the body under the firmware (the learner findings' adaptation test: a link 10 %
 * longer): link 0 upper arm or 1 forearm gets length mm; the ODE arm is rebuilt at the same
 * joint angles and speeds, the camera sees the new links. 0, or -1 on a bad link or length
 * (10..2000 mm) or an ODE failure. */
int sim_world_set_link_mm(sim_world_t *w, int link, double mm);

/* The current ground truth. */
void sim_world_truth(const sim_world_t *w, sim_truth_t *out);

/* Number of reaches recorded in this scenario (all of them went to cfg.on_reach). */
int sim_world_n_reaches(const sim_world_t *w);

/* Reach i of this scenario (0-based); NULL unless it is among the last SIM_REACH_KEEP. */
const sim_reach_t *sim_world_reach(const sim_world_t *w, int i);

/* Convert a fixation to the HAL's fixed-point record (sim_q16: rad x 65536 rounded,
 * confidence clamped to [0, 1] x 65536), e.g. for hal/inproc/fixq.h: hal_fixq_push(&q, &h). */
void sim_fixation_to_hal(hal_fixation_t *out, const sim_fixation_t *f);

/* Mean and standard deviation of the reach errors of this scenario (mm). */
void sim_world_error_stats(const sim_world_t *w, double *mean_mm, double *sd_mm);

#endif
