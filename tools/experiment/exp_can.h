/* exp_can.h: --can (exp_can.c): the experiment's second backend, the firmware as its own
 * process (devreach-fw --exp-lockstep on SocketCAN + LCM) and the simulated body here, in
 * lockstep (tools/fw/fw_lockstep.h). */
#ifndef EXP_CAN_H
#define EXP_CAN_H

#include "firmware/core.h"
#include "sim/plant.h"
#include "tools/experiment/exp.h"
#include "tools/experiment/exp_backend.h"

/* The firmware's configuration of an experiment run, the same on both sides (exp_run.c's
 * in-process loop and devreach-fw --plant/--map-config/--seed): the defaults fitted to plant p
 * (exp_fit_cfg_to_plant), the learner l (exp_apply_learner), the noise seed (Eq. 15), the
 * target re-request period of the experiment's loop (2 s). Returns dr_core_cfg_check(cfg). */
int exp_can_core_cfg(dr_core_cfg_t *cfg, const sim_plant_t *p, const exp_learner_t *l,
                     uint32_t seed);

/* Create the --can backend for plant p, learner l and seed: the world here (head_model: the
 * world's head, SIM_HEAD_MODEL_*), its drivers on o->can_iface, its head on o->lcm_url, and
 * devreach-fw started with the same configuration (o->bin_dir/tools/fw/devreach-fw), its files
 * in o->out/can/seedN_LEARNER/. 0, or -1 with a message on stderr (nothing left running). */
int exp_can_create(exp_backend_t *be, const exp_opts_t *o, const sim_plant_t *p,
                   const exp_learner_t *l, uint32_t seed, int head_model);

#endif
