/* truth.h: the simulator's ground truth, for evaluation only (prefix sim_truth_): the firmware
 * never sees it. Two CSV tables with fixed formats (byte-identical for the same seed):
 *
 *   samples (sim.truth_rate_hz rows/s):
 *     t_us,trial,q0_rad,q1_rad,qd0_radps,qd1_radps,hand_x_mm,hand_y_mm,target_x_mm,
 *     target_y_mm,pan_rad,tilt_rad,tau0_nm,tau1_nm,gaze
 *   reaches (one row per HAND gaze request):
 *     t_us,trial,target_index,target_x_mm,target_y_mm,hand_x_mm,hand_y_mm,error_mm,q0_rad,
 *     q1_rad,on_target */
#ifndef SIM_TRUTH_H
#define SIM_TRUTH_H

#include <stdio.h>

#include "common/fixed.h"
#include "sim/scenario.h"

/* One sample of the world's state. */
typedef struct {
    dr_us_t t_us;
    int trial;
    double q_rad[DR_N_JOINTS], qd_radps[DR_N_JOINTS];
    double hand_mm[DR_N_PLANE], target_mm[DR_N_PLANE];
    double pan_rad, tilt_rad;
    double tau_nm[DR_N_JOINTS];  /* torques the drivers applied */
    int gaze;          /* head mode: 0 idle, 1 seeking, 2 tracking */
} sim_truth_t;

/* Write the samples table's header line. */
void sim_truth_header(FILE *f);

/* Write one sample row. */
void sim_truth_row(FILE *f, const sim_truth_t *t);

/* Write the reaches table's header line. */
void sim_reach_header(FILE *f);

/* Write one reach row. */
void sim_reach_row(FILE *f, const sim_reach_t *r);

#endif
