/* lcm_conv.c: sim_truth_t and sim_fixation_t as LCM messages (lcm_conv.h). */
#include "sim/lcm_conv.h"

#include <string.h>

#include "common/dims.h"

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

/* The LCM type's arrays (tools/lcmtypes/sim_truth_t.lcm) have the sizes of common/dims.h. */
DR_STATIC_ASSERT(N_OF(((devreach_sim_truth_t *)0)->q_rad) == DR_N_JOINTS,
                 "sim_truth_t.q_rad is one angle per joint");
DR_STATIC_ASSERT(N_OF(((devreach_sim_truth_t *)0)->hand_mm) == DR_N_PLANE,
                 "sim_truth_t.hand_mm is a point of the plane");
DR_STATIC_ASSERT(N_OF(((devreach_sim_truth_t *)0)->target_mm) == DR_N_PLANE,
                 "sim_truth_t.target_mm is a point of the plane");
DR_STATIC_ASSERT(N_OF(((sim_truth_t *)0)->q_rad) == DR_N_JOINTS, "sim_truth_t.q_rad");
DR_STATIC_ASSERT(N_OF(((sim_truth_t *)0)->hand_mm) == DR_N_PLANE, "sim_truth_t.hand_mm");

void sim_lcm_truth(devreach_sim_truth_t *m, const sim_truth_t *t, int64_t utime)
{
    memset(m, 0, sizeof *m);
    m->utime = utime;
    for (int j = 0; j < DR_N_JOINTS; j++)
        m->q_rad[j] = t->q_rad[j];
    for (int k = 0; k < DR_N_PLANE; k++) {
        m->hand_mm[k] = t->hand_mm[k];
        m->target_mm[k] = t->target_mm[k];
    }
    m->head_pan_rad = t->pan_rad;
    m->head_tilt_rad = t->tilt_rad;
    m->trial = t->trial;
}

void sim_lcm_fixation(devreach_fixation_t *m, const sim_fixation_t *f, int64_t utime)
{
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->seq = (int32_t)f->seq;
    m->kind = (int8_t)f->kind;
    m->pan_rad = f->pan_rad;
    m->tilt_rad = f->tilt_rad;
    m->confidence = f->confidence;
}
