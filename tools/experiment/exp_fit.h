/* exp_fit.h: the plant the experiment runs on and the firmware's configuration fitted to it
 * (prefix exp_): what the experimenter of the paper preset before the first trial. */
#ifndef EXP_FIT_H
#define EXP_FIT_H

#include "firmware/core.h"
#include "sim/plant.h"
#include "sim/world.h"
#include "tools/experiment/exp.h"

/* Make the firmware's configuration fit the plant the way the experimenter of the paper did
 * (section 3.1, Fig. 2: "resting position of each actuator q0 was preset by the experimenter"):
 * the map's ranges become the head's joint ranges; if the rest activation's equilibrium is not
 * the plant's rest posture or the actuators' span does not cover the plant's joint ranges, the
 * actuators' resting positions go to the plant's joint stops (and the safety limits with them)
 * and the rest activation is re-derived (dr_field_direction); the three ATNR reflexes are set
 * to span the training workspace uniformly (see exp_fit.c). Returns a bit mask of what it
 * changed (1 field, 2 rest, 4 reflexes, 8 map ranges). */
int exp_fit_cfg_to_plant(dr_core_cfg_t *cfg, const sim_plant_t *plant);

/* Make the body change c on plant p (exp.h's EXP_CHANGE_*: what the world's body becomes, and
 * the changed body's oracle plant). */
void exp_change_apply(sim_plant_t *p, const exp_change_t *c);

/* Make the body change c in the running world w, under the firmware (both backends, in process
 * and --can): a link at the same posture, or the hand's mass (sim_world_set_link_mm rebuilds
 * the arm and the camera's view of it); the friction and the head's position, which the arm
 * and the camera read from the plant at every step. 0, or -1 (unknown change, bad length). */
int exp_change_world(sim_world_t *w, const exp_change_t *c);

/* Load --plant (or the default plant) and check it. 0 or -1 (message on stderr). */
int exp_load_plant(sim_plant_t *p, const exp_opts_t *o);

#endif
