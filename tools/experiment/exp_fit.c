/* exp_fit.c: the plant and the firmware's configuration fitted to it (exp_fit.h). */
#include <math.h>
#include <stdio.h>

#include "firmware/field.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_fit.h"

/* Direction d(q) scaled by s, clamped to [0, 1]. */
static void c_at(dr_act_q16_t c[DR_N_PRIMS], const dr_field_cfg_t *fc, const double q[DR_N_JOINTS],
                 double s)
{
    dr_rad_q16_t qq[DR_N_JOINTS] = {dr_q16_of_double(q[0]), dr_q16_of_double(q[1])};
    dr_act_q16_t d[DR_N_PRIMS];
    dr_field_direction(d, fc, qq);
    for (int j = 0; j < DR_N_PRIMS; j++) {
        double v = dr_q16_to_double(d[j]) * s;
        c[j] = dr_q16_of_double(v < 0 ? 0 : (v > 1 ? 1 : v));
    }
}

static double c_sum(const dr_act_q16_t c[DR_N_PRIMS])
{
    double s = 0;
    for (int j = 0; j < DR_N_PRIMS; j++)
        s += dr_q16_to_double(c[j]);
    return s;
}

int exp_fit_cfg_to_plant(dr_core_cfg_t *cfg, const sim_plant_t *p)
{
    int changed = 0;
    dr_field_cfg_t *fc = &cfg->field;
    dr_learn_cfg_t *lc = &cfg->learn;

    /* Map ranges: the head's joint ranges (its motor limits, not the arm's geometry). */
    dr_rad_q16_t pmin = dr_q16_of_double(p->pan_range_rad[0]), pmax = dr_q16_of_double(p->pan_range_rad[1]);
    dr_rad_q16_t tmin = dr_q16_of_double(p->tilt_range_rad[0]), tmax = dr_q16_of_double(p->tilt_range_rad[1]);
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
    int fits = fabs(dr_q16_to_double(eq[0]) - p->q_rest_rad[0]) < 0.05 &&
               fabs(dr_q16_to_double(eq[1]) - p->q_rest_rad[1]) < 0.05;
    /* And does the actuators' span cover the plant's joint range? */
    for (int j = 0; j < DR_N_JOINTS && fits; j++) {
        double lo = 1e9, hi = -1e9;
        for (int i = 0; i < DR_N_ACTS; i++)
            if (fc->act_joint[i] == j) {
                double v = dr_q16_to_double(fc->q0[i]);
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
            fc->q0[i] = dr_q16_of_double(is_hi ? p->q_max_rad[j] : p->q_min_rad[j]);
        }
        changed |= 1;
        for (int j = 0; j < DR_N_JOINTS; j++) {
            cfg->safety.q_min[j] = dr_q16_of_double(p->q_min_rad[j]);
            cfg->safety.q_max[j] = dr_q16_of_double(p->q_max_rad[j]);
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
        double xy[2] = {r * cos(th), r * sin(th)}, q[DR_N_JOINTS];
        if (sim_plant_ik(q, p, xy, 0.05) != 0 && sim_plant_ik(q, p, xy, 0.0) != 0)
            continue;
        double xyz[3] = {xy[0], xy[1], p->target_height_mm}, pan, tilt;
        sim_head_angles(&pan, &tilt, p, xyz);
        if (pan < p->pan_range_rad[0] || pan > p->pan_range_rad[1] ||
            tilt < p->tilt_range_rad[0] || tilt > p->tilt_range_rad[1])
            continue;
        double s = c_sum(lc->reflex_c[k]);
        c_at(lc->reflex_c[k], fc, q, s > 0 ? s : 1.0);
        lc->reflex_pan[k] = dr_q16_of_double(pan);
        lc->reflex_tilt[k] = dr_q16_of_double(tilt);
        changed |= 4;
    }
    return changed;
}

int exp_load_plant(sim_plant_t *p, const exp_opts_t *o)
{
    char err[512];
    sim_plant_default(p);
    if (o->plant[0] && sim_plant_load(o->plant, p, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-experiment: --plant: %s\n", err);
        return -1;
    }
    if (o->gaze_map >= 0)
        p->gaze_map = o->gaze_map; /* --gaze-map over the plant's head.gaze_map */
    if (sim_plant_check(p, err, sizeof err) != 0) {
        fprintf(stderr, "devreach-experiment: --plant: %s\n", err);
        return -1;
    }
    return 0;
}

int exp_change_world(sim_world_t *w, const exp_change_t *c)
{
    sim_plant_t np = w->plant;
    exp_change_apply(&np, c);
    switch (c->link) {
    case EXP_CHANGE_UPPERARM:
    case EXP_CHANGE_FOREARM: return sim_world_set_link_mm(w, c->link, np.link_mm[c->link]);
    case EXP_CHANGE_HAND:
        w->plant.hand_kg = np.hand_kg;
        return sim_world_set_link_mm(w, 0, np.link_mm[0]);
    case EXP_CHANGE_FRICTION:
    case EXP_CHANGE_HEAD: w->plant = np; return 0;
    default: return -1;
    }
}

void exp_change_apply(sim_plant_t *p, const exp_change_t *c)
{
    switch (c->link) {
    case EXP_CHANGE_UPPERARM:
    case EXP_CHANGE_FOREARM: p->link_mm[c->link] *= c->scale; break;
    case EXP_CHANGE_HAND: p->hand_kg *= c->scale; break;
    case EXP_CHANGE_FRICTION:
        for (int j = 0; j < DR_N_JOINTS; j++) {
            p->viscous_nmsprad[j] *= c->scale;
            p->coulomb_nm[j] *= c->scale;
        }
        break;
    case EXP_CHANGE_HEAD: p->head_mm[0] += c->scale; break;
    default: break;
    }
}
