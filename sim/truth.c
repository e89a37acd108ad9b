/* truth.c: fixed-format CSV rows of the ground truth. */
#include "sim/truth.h"

void sim_truth_header(FILE *f)
{
    fputs("t_us,trial,q0_rad,q1_rad,qd0_radps,qd1_radps,hand_x_mm,hand_y_mm,target_x_mm,"
          "target_y_mm,pan_rad,tilt_rad,tau0_nm,tau1_nm,gaze\n",
          f);
}

void sim_truth_row(FILE *f, const sim_truth_t *t)
{
    fprintf(f, "%lu,%d,%.6f,%.6f,%.5f,%.5f,%.3f,%.3f,%.3f,%.3f,%.6f,%.6f,%.5f,%.5f,%d\n",
            (unsigned long)t->t_us, t->trial, t->q_rad[0], t->q_rad[1], t->qd_radps[0],
            t->qd_radps[1], t->hand_mm[0], t->hand_mm[1], t->target_mm[0], t->target_mm[1],
            t->pan_rad, t->tilt_rad, t->tau_nm[0], t->tau_nm[1], t->gaze);
}

void sim_reach_header(FILE *f)
{
    fputs("t_us,trial,target_index,target_x_mm,target_y_mm,hand_x_mm,hand_y_mm,error_mm,"
          "q0_rad,q1_rad,on_target\n",
          f);
}

void sim_reach_row(FILE *f, const sim_reach_t *r)
{
    fprintf(f, "%lu,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.6f,%.6f,%d\n", (unsigned long)r->t_us,
            r->trial, r->target_index, r->target_mm[0], r->target_mm[1], r->hand_mm[0],
            r->hand_mm[1], r->error_mm, r->q_rad[0], r->q_rad[1], r->on_target);
}
