/* exp_csv.h: the experiment's diagnostic CSVs of the firmware's state (prefix exp_write_): the
 * map's cells and the basis fields, for tools/experiment/report.py. */
#ifndef EXP_CSV_H
#define EXP_CSV_H

#include "firmware/core.h"
#include "sim/plant.h"

/* Write every cell of the map as CSV (index, pan_i, tilt_i, pan_rad, tilt_rad, visits,
 * c1..c4). 0 or -1. */
int exp_write_map_csv(const char *path, const dr_map_t *map, const dr_map_cfg_t *mcfg);

/* Basis fields (Figs. 2, 3): primitive j with C_j = 1 on a grid of joint postures inside the
 * plant's limits: torques (Eq. 6), the hand's position and the force F = J^-T T (Eq. 7), and
 * the equilibrium (Eq. 12). 0 or -1. */
int exp_write_basis_csv(const char *path, const dr_core_cfg_t *cfg, const sim_plant_t *plant);

#endif
