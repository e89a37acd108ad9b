/* exp_oracle.c: the oracle map (ground-truth IK), the configuration fit to the plant, and the
 * diagnostic CSVs of the map and of the basis fields. Host code on the simulator's side. */
#include <errno.h>
#include <string.h>

#include "firmware/field.h"
#include "firmware/map.h"
#include "tools/experiment/exp_fw.h"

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
        double xy[2], q[2];
        if (sim_head_point(xy, plant, exp_d(pq), exp_d(tq), plant->target_height_mm) != 0)
            continue;
        if (sim_plant_ik(q, plant, xy, 0.0) != 0)
            continue;
        dr_rad_q16_t qq[DR_N_JOINTS] = {exp_q16(q[0]), exp_q16(q[1])};
        dr_act_q16_t d[DR_N_PRIMS], c[DR_N_PRIMS];
        if (dr_field_direction(d, &cfg->field, qq) != 0)
            continue;
        for (int j = 0; j < DR_N_PRIMS; j++) {
            double v = exp_d(d[j]) * stiffness_sum;
            if (v < 0.0)
                v = 0.0;
            if (v > 1.0)
                v = 1.0;
            c[j] = exp_q16(v);
        }
        if (dr_map_set(map, m, (uint16_t)idx, c, 1) == 0)
            n++;
    }
    dr_map_rebuild_nearest(map, m);
    return n;
}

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
        fprintf(f, "%d,%d,%d,%.5f,%.5f,%u", idx, idx % m->n_pan, idx / m->n_pan, exp_d(pq),
                exp_d(tq), (unsigned)cell->visits);
        if (cell->visits > 0) {
            dr_act_q16_t c[DR_N_PRIMS];
            dr_map_cell_c(c, cell);
            for (int j = 0; j < DR_N_PRIMS; j++)
                fprintf(f, ",%.5f", exp_d(c[j]));
            fprintf(f, "\n");
        } else {
            fprintf(f, ",,,,\n");
        }
    }
    return fclose(f) == 0 ? 0 : -1;
}

/* F = J^-T tau with J the hand Jacobian (m/rad) by central differences of sim_plant_fk. */
static int force_from_torque(double F[2], const sim_plant_t *p, const double q[2],
                             const double tau[2])
{
    double J[2][2];
    const double h = 1e-6;
    for (int k = 0; k < 2; k++) {
        double qa[2] = {q[0], q[1]}, qb[2] = {q[0], q[1]}, xa[2], xb[2];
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
        double eqd[2] = {exp_d(eq[0]), exp_d(eq[1])}, eqx[2];
        sim_plant_fk(eqx, NULL, p, eqd);
        for (int a = 0; a < n; a++) {
            for (int b = 0; b < n; b++) {
                double q[2] = {p->q_min_rad[0] + (p->q_max_rad[0] - p->q_min_rad[0]) * a / (n - 1),
                               p->q_min_rad[1] + (p->q_max_rad[1] - p->q_min_rad[1]) * b / (n - 1)};
                dr_rad_q16_t qq[DR_N_JOINTS] = {exp_q16(q[0]), exp_q16(q[1])};
                dr_nm_q16_t tq[DR_N_JOINTS];
                dr_field_torque(tq, &cfg->field, c, qq, NULL);
                double tau[2] = {exp_d(tq[0]), exp_d(tq[1])}, x[2], F[2];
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

/* Direction d(q) scaled by s, clamped to [0, 1]. */
static void c_at(dr_act_q16_t c[DR_N_PRIMS], const dr_field_cfg_t *fc, const double q[2],
                 double s)
{
    dr_rad_q16_t qq[DR_N_JOINTS] = {exp_q16(q[0]), exp_q16(q[1])};
    dr_act_q16_t d[DR_N_PRIMS];
    dr_field_direction(d, fc, qq);
    for (int j = 0; j < DR_N_PRIMS; j++) {
        double v = exp_d(d[j]) * s;
        c[j] = exp_q16(v < 0 ? 0 : (v > 1 ? 1 : v));
    }
}

static double c_sum(const dr_act_q16_t c[DR_N_PRIMS])
{
    double s = 0;
    for (int j = 0; j < DR_N_PRIMS; j++)
        s += exp_d(c[j]);
    return s;
}

int exp_fit_cfg_to_plant(dr_core_cfg_t *cfg, const sim_plant_t *p)
{
    int changed = 0;
    dr_field_cfg_t *fc = &cfg->field;
    dr_learn_cfg_t *lc = &cfg->learn;

    /* Map ranges: the head's joint ranges (its motor limits, not the arm's geometry). */
    dr_rad_q16_t pmin = exp_q16(p->pan_range_rad[0]), pmax = exp_q16(p->pan_range_rad[1]);
    dr_rad_q16_t tmin = exp_q16(p->tilt_range_rad[0]), tmax = exp_q16(p->tilt_range_rad[1]);
    if (cfg->map.pan_min != pmin || cfg->map.pan_max != pmax || cfg->map.tilt_min != tmin ||
        cfg->map.tilt_max != tmax) {
        cfg->map.pan_min = pmin;
        cfg->map.pan_max = pmax;
        cfg->map.tilt_min = tmin;
        cfg->map.tilt_max = tmax;
        changed |= 8;
    }

    /* Does the rest activation's equilibrium (Eq. 12) sit at the plant's rest posture? */
    dr_rad_q16_t eq[DR_N_JOINTS] = {0, 0};
    dr_field_equilibrium(eq, fc, lc->c_rest);
    int fits = fabs(exp_d(eq[0]) - p->q_rest_rad[0]) < 0.05 &&
               fabs(exp_d(eq[1]) - p->q_rest_rad[1]) < 0.05;
    /* And does the actuators' span cover the plant's joint range? */
    for (int j = 0; j < DR_N_JOINTS && fits; j++) {
        double lo = 1e9, hi = -1e9;
        for (int i = 0; i < DR_N_ACTS; i++)
            if (fc->act_joint[i] == j) {
                double v = exp_d(fc->q0[i]);
                lo = v < lo ? v : lo;
                hi = v > hi ? v : hi;
            }
        if (lo > p->q_min_rad[j] + 0.2 || hi < p->q_max_rad[j] - 0.2)
            fits = 0;
    }
    if (!fits) {
        /* Refit: each actuator's resting position at the end of its joint's range it sat at. */
        for (int i = 0; i < DR_N_ACTS; i++) {
            int j = fc->act_joint[i];
            int is_hi = 1;
            for (int k = 0; k < DR_N_ACTS; k++)
                if (k != i && fc->act_joint[k] == j && fc->q0[k] > fc->q0[i])
                    is_hi = 0;
            fc->q0[i] = exp_q16(is_hi ? p->q_max_rad[j] : p->q_min_rad[j]);
        }
        changed |= 1;
        for (int j = 0; j < DR_N_JOINTS; j++) {
            cfg->safety.q_min[j] = exp_q16(p->q_min_rad[j]);
            cfg->safety.q_max[j] = exp_q16(p->q_max_rad[j]);
        }
        double s_rest = c_sum(lc->c_rest);
        c_at(lc->c_rest, fc, p->q_rest_rad, s_rest > 0 ? s_rest : 1.0);
        changed |= 2;
    }
    /* The ATNR reflexes (section 3.1, Figs. 6, 7): "the three activation vectors span
     * uniformly the arm workspace" and "were computed so that whenever they are used the arm
     * end-point would move into the camera field of view". Reflex k: the arm at the middle
     * distance of the training workspace, in the direction at (2k + 1)/6 of its angular range;
     * its head posture the one that looks at that point (set by the experimenter, as in the
     * paper; the firmware is only given the three cells). The evaluation targets lie between
     * and beside them, so the reflex-only map misses them by several centimetres. */
    int nr = lc->n_reflex < 3 ? lc->n_reflex : 3;
    double r = 0.5 * (p->train_r_mm[0] + p->train_r_mm[1]);
    for (int k = 0; k < nr; k++) {
        double th = p->train_angle_rad[0] +
                    (p->train_angle_rad[1] - p->train_angle_rad[0]) * (2 * k + 1) / 6.0;
        double xy[2] = {r * cos(th), r * sin(th)}, q[2];
        if (sim_plant_ik(q, p, xy, 0.05) != 0 && sim_plant_ik(q, p, xy, 0.0) != 0)
            continue;
        double xyz[3] = {xy[0], xy[1], p->target_height_mm}, pan, tilt;
        sim_head_angles(&pan, &tilt, p, xyz);
        if (pan < p->pan_range_rad[0] || pan > p->pan_range_rad[1] ||
            tilt < p->tilt_range_rad[0] || tilt > p->tilt_range_rad[1])
            continue;
        double s = c_sum(lc->reflex_c[k]);
        c_at(lc->reflex_c[k], fc, q, s > 0 ? s : 1.0);
        lc->reflex_pan[k] = exp_q16(pan);
        lc->reflex_tilt[k] = exp_q16(tilt);
        changed |= 4;
    }
    return changed;
}

void exp_apply_learner(dr_core_cfg_t *cfg, const exp_learner_t *l)
{
    cfg->map.n_pan = (uint16_t)l->grid_pan;
    cfg->map.n_tilt = (uint16_t)l->grid_tilt;
    cfg->map.readout = (uint8_t)(l->readout == EXP_READOUT_NEAREST    ? DR_READOUT_NEAREST
                                 : l->readout == EXP_READOUT_BILINEAR ? DR_READOUT_BILINEAR
                                                                      : DR_READOUT_LOCAL_LINEAR);
    cfg->map.lr_floor = exp_q16(l->lr_floor);
    cfg->map.spread_gain = exp_q16(l->spread_gain);
    cfg->map.spread_sigma = exp_q16(l->spread_sigma);
    cfg->learn.noise_amp = exp_q16(l->noise);
}
