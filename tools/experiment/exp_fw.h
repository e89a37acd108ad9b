/* exp_fw.h: the experiment's side of the firmware and simulator: Q15.16 conversions, the
 * oracle map and the diagnostic CSVs (host code; never part of firmware/). */
#ifndef EXP_FW_H
#define EXP_FW_H

#include <math.h>

#include "firmware/core.h"
#include "sim/plant.h"
#include "tools/experiment/exp.h"

/* x (in the type's unit) as Q15.16, rounded to nearest. */
static inline int32_t exp_q16(double x)
{
    double v = floor(x * 65536.0 + 0.5);
    if (v > 2147483647.0)
        v = 2147483647.0;
    if (v < -2147483648.0)
        v = -2147483648.0;
    return (int32_t)v;
}

/* Q15.16 as a double in its unit. */
static inline double exp_d(int32_t q)
{
    return (double)q / 65536.0;
}

/* Fill `map` from the simulator's ground truth (the oracle, a diagnostic): for every cell, the
 * point the head fixates at the cell centre's (pan, tilt) on the target plane
 * (sim_head_point) -> the arm posture there (sim_plant_ik) -> the direction d = C/sum(C) whose
 * equilibrium (Eq. 12) is that posture (dr_field_direction) -> C = stiffness_sum d. Cells whose
 * point is out of reach stay empty. Returns the number of filled cells. */
int exp_oracle_fill(dr_map_t *map, const dr_core_cfg_t *cfg, const sim_plant_t *plant,
                    double stiffness_sum);

/* Write every cell of the map as CSV (index, pan_i, tilt_i, pan_rad, tilt_rad, visits,
 * c1..c4). 0 or -1. */
int exp_write_map_csv(const char *path, const dr_map_t *map, const dr_map_cfg_t *mcfg);

/* Basis fields (Figs. 2, 3): primitive j with C_j = 1 on a grid of joint postures inside the
 * plant's limits: torques (Eq. 6), the hand's position and the force F = J^-T T (Eq. 7), and
 * the equilibrium (Eq. 12). 0 or -1. */
int exp_write_basis_csv(const char *path, const dr_core_cfg_t *cfg, const sim_plant_t *plant);

/* Make the firmware's configuration fit the plant the way the experimenter of the paper did
 * (section 3.1, Fig. 2: "resting position of each actuator q0 was preset by the experimenter"):
 * the map's ranges become the head's joint ranges; if the rest activation's equilibrium is not
 * the plant's rest posture or the actuators' span does not cover the plant's joint ranges, the
 * actuators' resting positions go to the plant's joint stops (and the safety limits with them)
 * and the rest activation is re-derived (dr_field_direction); the three ATNR reflexes are set
 * to span the training workspace uniformly (see exp_oracle.c). Returns a bit mask of what it
 * changed (1 field, 2 rest, 4 reflexes, 8 map ranges). */
int exp_fit_cfg_to_plant(dr_core_cfg_t *cfg, const sim_plant_t *plant);

/* Load --plant (or the default plant) and check it. 0 or -1 (message on stderr). */
int exp_load_plant(sim_plant_t *p, const exp_opts_t *o);

/* --can: add the evaluation reaches of a devreach-sim reaches CSV (sim/truth.h's table:
 * t_us,trial,target_index,target_x_mm,target_y_mm,hand_x_mm,hand_y_mm,error_mm,...) to *ev and
 * *seed_acc (ev NULL: only count rows). Returns the reaches read, -1 if the file is missing. */
long exp_can_read_reaches(exp_eval_t *ev, exp_acc_t *seed_acc, const char *csv);

/* --can: write devreach-fw's starting map into map.0 / map.1 (firmware/persist.h format): its
 * built-in configuration with the experiment's ATNR reflex cells. 0, 1 when the plant's head
 * ranges or actuators are not devreach-fw's (nothing written), -1 on an error. */
int exp_can_write_start_map(const char *map, const sim_plant_t *plant);

/* Apply the learner's settings (grid, read-out, floor, noise, spreading) to cfg. */
void exp_apply_learner(dr_core_cfg_t *cfg, const exp_learner_t *l);

#endif
