/* exp_oracle.h: the oracle map (prefix exp_oracle_): the experiment's ground-truth floor, a
 * map filled from the simulator's inverse kinematics (host code; the firmware never sees it). */
#ifndef EXP_ORACLE_H
#define EXP_ORACLE_H

#include "firmware/core.h"
#include "sim/plant.h"

/* Fill `map` from the simulator's ground truth (the oracle, a diagnostic): for every cell, the
 * point the head fixates at the cell centre's (pan, tilt) on the target plane
 * (sim_head_point) -> the arm posture there (sim_plant_ik) -> the direction d = C/sum(C) whose
 * equilibrium (Eq. 12) is that posture (dr_field_direction) -> C = stiffness_sum d. Cells whose
 * point is out of reach stay empty. Returns the number of filled cells. */
int exp_oracle_fill(dr_map_t *map, const dr_core_cfg_t *cfg, const sim_plant_t *plant,
                    double stiffness_sum);

#endif
