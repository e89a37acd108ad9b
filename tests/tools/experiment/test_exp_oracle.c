/* test_exp_oracle.c: tools/experiment/exp_oracle.c: the oracle fills the cells whose fixation
 * point is reachable, and the equilibrium (Eq. 12) of each filled cell's activation is the IK
 * posture of that point (clamped to the actuators' span), so it puts the hand on the point
 * where the actuators can hold it; a tiny arm reaching nothing fills nothing. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/field.h"
#include "firmware/map.h"
#include "common/fixed_host.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_oracle.h"

static dr_map_t g_map; /* large: static */

static void filled_cells_reach_their_point(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    exp_fit_cfg_to_plant(&cfg, &p);
    /* the experiment's scale: the reflexes' mean stiffness sum (exp_run.c) */
    double sum = 0;
    for (int k = 0; k < cfg.learn.n_reflex; k++)
        for (int j = 0; j < DR_N_PRIMS; j++)
            sum += dr_q16_to_double(cfg.learn.reflex_c[k][j]);
    sum /= cfg.learn.n_reflex > 0 ? cfg.learn.n_reflex : 1;
    int n = exp_oracle_fill(&g_map, &cfg, &p, sum);
    int cells = cfg.map.n_pan * cfg.map.n_tilt;
    CHECK(n > cells / 10);
    CHECK(n <= cells);
    int filled = 0, ok = 1;
    double worst = 0, worst_q = 0;
    for (int idx = 0; idx < cells; idx++) {
        const dr_map_cell_t *c = &g_map.cell[idx];
        dr_rad_q16_t pq, tq;
        dr_map_cell_center(&pq, &tq, &cfg.map, (uint16_t)idx);
        double xy[2], q[2];
        int reachable = sim_head_point(xy, &p, dr_q16_to_double(pq), dr_q16_to_double(tq),
                                       p.target_height_mm) == 0 &&
                        sim_plant_ik(q, &p, xy, 0.0) == 0;
        if (c->visits == 0)
            continue;
        filled++;
        ok &= reachable;
        dr_act_q16_t cc[DR_N_PRIMS];
        dr_map_cell_c(cc, c);
        dr_rad_q16_t eq[DR_N_JOINTS] = {dr_q16_of_double(q[0]), dr_q16_of_double(q[1])};
        dr_field_equilibrium(eq, &cfg.field, cc);
        double qe[2] = {dr_q16_to_double(eq[0]), dr_q16_to_double(eq[1])}, h[2];
        sim_plant_fk(h, NULL, &p, qe);
        double e = hypot(h[0] - xy[0], h[1] - xy[1]);
        /* the posture the actuators can hold: q within their resting positions' span */
        int holdable = 1;
        double qc[2] = {q[0], q[1]};
        for (int j = 0; j < DR_N_JOINTS; j++) {
            double lo = 1e9, hi = -1e9;
            for (int i = 0; i < DR_N_ACTS; i++)
                if (cfg.field.act_joint[i] == j) {
                    double q0 = dr_q16_to_double(cfg.field.q0[i]);
                    lo = q0 < lo ? q0 : lo;
                    hi = q0 > hi ? q0 : hi;
                }
            holdable &= q[j] >= lo && q[j] <= hi;
            qc[j] = q[j] < lo ? lo : (q[j] > hi ? hi : q[j]);
        }
        /* the equilibrium is the IK posture, clamped to the span (Eq. 12 is a weighted mean of
         * the resting positions) */
        for (int j = 0; j < DR_N_JOINTS; j++)
            worst_q = fmax(worst_q, fabs(qe[j] - qc[j]));
        if (holdable)
            worst = e > worst ? e : worst;
    }
    CHECK_EQ(filled, n);
    CHECK(ok); /* only reachable cells are filled */
    printf("oracle: %d of %d cells filled; worst equilibrium-to-point distance %.2f mm (postures "
           "the actuators can hold), worst joint error %.4f rad\n",
           n, cells, worst, worst_q);
    CHECK(worst_q < 0.005);
    CHECK(worst < 5.0); /* mm: the equilibrium is the cell's point */
}

static void nothing_reachable_nothing_filled(void)
{
    sim_plant_t p;
    sim_plant_default(&p);
    dr_core_cfg_t cfg;
    dr_core_cfg_default(&cfg);
    exp_fit_cfg_to_plant(&cfg, &p);
    p.link_mm[0] = p.link_mm[1] = 10; /* a tiny arm reaches none of the fixated points */
    CHECK_EQ(exp_oracle_fill(&g_map, &cfg, &p, 1.0), 0);
}

int main(void)
{
    DR_RUN(filled_cells_reach_their_point);
    DR_RUN(nothing_reachable_nothing_filled);
    return dr_test_end();
}
