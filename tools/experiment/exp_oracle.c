/* exp_oracle.c: the oracle map from the simulator's ground-truth inverse kinematics
 * (exp_oracle.h). */
#include <math.h>
#include <errno.h>
#include <string.h>

#include "firmware/field.h"
#include "firmware/map.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_oracle.h"

/* C = s d(q*), d = dr_field_direction(IK(head_point(pan, tilt))) (inverse of Eq. 12). */
int exp_oracle_fill(dr_map_t *map, const dr_core_cfg_t *cfg, const sim_plant_t *plant,
                    double stiffness_sum)
{
    const dr_map_cfg_t *m = &cfg->map;
    dr_map_reset(map, m);
    int n = 0;
    int cells = (int)m->n_pan * (int)m->n_tilt;
    for (int idx = 0; idx < cells; idx++) {
        dr_rad_q16_t pq, tq;
        dr_map_cell_center(&pq, &tq, m, (uint16_t)idx);
        double xy[DR_N_PLANE], q[DR_N_JOINTS];
        if (sim_head_point(xy, plant, dr_q16_to_double(pq), dr_q16_to_double(tq),
                           plant->target_height_mm) != 0)
            continue;
        if (sim_plant_ik(q, plant, xy, 0.0) != 0)
            continue;
        dr_rad_q16_t qq[DR_N_JOINTS] = {dr_q16_of_double(q[0]), dr_q16_of_double(q[1])};
        dr_act_q16_t d[DR_N_PRIMS], c[DR_N_PRIMS];
        if (dr_field_direction(d, &cfg->field, qq) != 0)
            continue;
        for (int j = 0; j < DR_N_PRIMS; j++) {
            double v = dr_q16_to_double(d[j]) * stiffness_sum;
            if (v < 0.0)
                v = 0.0;
            if (v > 1.0)
                v = 1.0;
            c[j] = dr_q16_of_double(v);
        }
        if (dr_map_set(map, m, (uint16_t)idx, c, 1) == 0)
            n++;
    }
    dr_map_rebuild_nearest(map, m);
    return n;
}
