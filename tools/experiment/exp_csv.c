/* exp_csv.c: the map and basis-field CSVs (exp_csv.h). */
#include <math.h>
#include <errno.h>
#include <string.h>

#include "firmware/field.h"
#include "firmware/map.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_csv.h"

int exp_write_map_csv(const char *path, const dr_map_t *map, const dr_map_cfg_t *m)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "devreach-experiment: cannot write %s: %s\n", path, strerror(errno));
        return -1;
    }
    fprintf(f, "index,pan_i,tilt_i,pan_rad,tilt_rad,visits,c1,c2,c3,c4\n");
    int cells = (int)m->n_pan * (int)m->n_tilt;
    for (int idx = 0; idx < cells; idx++) {
        dr_rad_q16_t pq, tq;
        dr_map_cell_center(&pq, &tq, m, (uint16_t)idx);
        const dr_map_cell_t *cell = &map->cell[idx];
        fprintf(f, "%d,%d,%d,%.5f,%.5f,%u", idx, idx % m->n_pan, idx / m->n_pan, dr_q16_to_double(pq),
                dr_q16_to_double(tq), (unsigned)cell->visits);
        if (cell->visits > 0) {
            dr_act_q16_t c[DR_N_PRIMS];
            dr_map_cell_c(c, cell);
            for (int j = 0; j < DR_N_PRIMS; j++)
                fprintf(f, ",%.5f", dr_q16_to_double(c[j]));
            fprintf(f, "\n");
        } else {
            fprintf(f, ",,,,\n");
        }
    }
    return fclose(f) == 0 ? 0 : -1;
}

/* F = J^-T tau with J the hand Jacobian (m/rad) by central differences of sim_plant_fk. */
static int force_from_torque(double F[2], const sim_plant_t *p, const double q[DR_N_JOINTS],
                             const double tau[DR_N_JOINTS])
{
    double J[2][2];
    const double h = 1e-6;
    for (int k = 0; k < 2; k++) {
        double qa[2] = {q[0], q[1]}, qb[2] = {q[0], q[1]}, xa[DR_N_PLANE], xb[DR_N_PLANE];
        qa[k] += h;
        qb[k] -= h;
        sim_plant_fk(xa, NULL, p, qa);
        sim_plant_fk(xb, NULL, p, qb);
        J[0][k] = (xa[0] - xb[0]) / (2 * h) * 1e-3;
        J[1][k] = (xa[1] - xb[1]) / (2 * h) * 1e-3;
    }
    double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (fabs(det) < 1e-6)
        return -1;
    /* J^T F = tau: [J00 J10; J01 J11] F = tau */
    F[0] = (J[1][1] * tau[0] - J[1][0] * tau[1]) / det;
    F[1] = (-J[0][1] * tau[0] + J[0][0] * tau[1]) / det;
    return 0;
}

int exp_write_basis_csv(const char *path, const dr_core_cfg_t *cfg, const sim_plant_t *p)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "devreach-experiment: cannot write %s: %s\n", path, strerror(errno));
        return -1;
    }
    fprintf(f, "prim,q1_rad,q2_rad,tau1_nm,tau2_nm,x_mm,y_mm,fx_n,fy_n,eq1_rad,eq2_rad,eqx_mm,"
               "eqy_mm\n");
    const int n = 15;
    for (int j = 0; j < DR_N_PRIMS; j++) {
        dr_act_q16_t c[DR_N_PRIMS] = {0, 0, 0, 0};
        c[j] = DR_ACT_Q16_ONE;
        dr_rad_q16_t eq[DR_N_JOINTS] = {0, 0};
        dr_field_equilibrium(eq, &cfg->field, c);
        double eqd[2] = {dr_q16_to_double(eq[0]), dr_q16_to_double(eq[1])}, eqx[DR_N_PLANE];
        sim_plant_fk(eqx, NULL, p, eqd);
        for (int a = 0; a < n; a++) {
            for (int b = 0; b < n; b++) {
                double q[2] = {p->q_min_rad[0] + (p->q_max_rad[0] - p->q_min_rad[0]) * a / (n - 1),
                               p->q_min_rad[1] + (p->q_max_rad[1] - p->q_min_rad[1]) * b / (n - 1)};
                dr_rad_q16_t qq[DR_N_JOINTS] = {dr_q16_of_double(q[0]), dr_q16_of_double(q[1])};
                dr_nm_q16_t tq[DR_N_JOINTS];
                dr_field_torque(tq, &cfg->field, c, qq, NULL);
                double tau[2] = {dr_q16_to_double(tq[0]), dr_q16_to_double(tq[1])}, x[DR_N_PLANE], F[2];
                sim_plant_fk(x, NULL, p, q);
                fprintf(f, "%d,%.5f,%.5f,%.5f,%.5f,%.2f,%.2f", j + 1, q[0], q[1], tau[0], tau[1],
                        x[0], x[1]);
                if (force_from_torque(F, p, q, tau) == 0)
                    fprintf(f, ",%.4f,%.4f", F[0], F[1]);
                else
                    fprintf(f, ",,");
                fprintf(f, ",%.5f,%.5f,%.2f,%.2f\n", eqd[0], eqd[1], eqx[0], eqx[1]);
            }
        }
    }
    return fclose(f) == 0 ? 0 : -1;
}
