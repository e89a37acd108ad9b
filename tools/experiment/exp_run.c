/* exp_run.c: the experiment's driver (sections 3.3, 3.4): for each learner and seed, a world
 * (exp_backend.h), evaluation of the reflex-only map, training to each checkpoint with an
 * evaluation there, the tracking runs (Fig. 13), the oracle floor, the adaptation after a body
 * change; CSVs for the plots. */
#include <errno.h>
#include <string.h>

#include "firmware/map.h"
#include "tools/experiment/exp_backend.h"
#include "tools/experiment/exp_can.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_csv.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_headnode.h"
#include "tools/experiment/exp_learner.h"
#include "tools/experiment/exp_lcm.h"
#include "tools/experiment/exp_oracle.h"
#include "tools/experiment/exp_stack.h"

#define SAMPLE_EVERY 10 /* steps between trajectory samples (10 ms) */

typedef struct {
    const exp_opts_t *o;
    exp_run_t *run;
    sim_plant_t plant;
    exp_progress_t prog;
    FILE *reaches;   /* csv/reaches.csv */
    FILE *traj;      /* csv/traj.csv */
    FILE *track;     /* csv/track.csv */
    int learner_ix;
    uint32_t seed;
    int first_seed;
    int trials_done;
    exp_lcm_t *lcm;  /* --lcm: NULL off */
    int head_node;   /* this run's fixations come from devreach-head (--head node) */
} ctx_t;

static int open_csv(FILE **f, const exp_opts_t *o, const char *name, const char *header)
{
    char path[EXP_PATH_MAX], sub[EXP_PATH_MAX];
    if (exp_path(sub, o->out, "csv") != 0 || exp_path(path, sub, name) != 0)
        return -1;
    *f = fopen(path, "w");
    if (!*f) {
        fprintf(stderr, "devreach-experiment: cannot write %s: %s\n", path, strerror(errno));
        return -1;
    }
    fprintf(*f, "%s\n", header);
    return 0;
}

static int csv_path(char *path, const exp_opts_t *o, const char *name)
{
    char sub[EXP_PATH_MAX];
    if (exp_path(sub, o->out, "csv") != 0)
        return -1;
    return exp_path(path, sub, name);
}

/* Run the current scenario to its end; every reach goes to the callback. The trajectory of the
 * first reach to each evaluation target is written with `traj_tag` (NULL: none). */
typedef void (*rec_fn)(ctx_t *c, const exp_rec_t *r, void *arg);

static int run_scenario(ctx_t *c, exp_backend_t *be, exp_sc_t sc, int n, rec_fn fn, void *arg,
                        const char *traj_tag, const char *track_tag, const char *label)
{
    if (be->start(be->ctx, sc, n) != 0)
        return -1;
    double max_sim_s = exp_sc_budget_s(sc, n);
    double t_end = be->sim_time(be->ctx) + max_sim_s;
    int traj_target = -2;     /* target whose first reach is being recorded */
    int traj_done[EXP_N_TARGETS] = {0, 0, 0};
    long steps = 0;
    exp_sample_t s;
    for (;;) {
        int r = be->step(be->ctx);
        if (r < 0)
            return -1;
        steps++;
        if ((traj_tag || track_tag) && steps % SAMPLE_EVERY == 0) {
            be->sample(be->ctx, &s);
            if (track_tag && c->track) {
                fprintf(c->track, "%s,%.3f,%.2f,%.2f,%.2f,%.2f\n", track_tag, s.t_s,
                        s.target_mm[0], s.target_mm[1], s.hand_mm[0], s.hand_mm[1]);
            }
            if (traj_tag && c->traj) {
                /* which evaluation target is being reached (phase REACH after a fixation) */
                if (s.phase == DR_PHASE_REACH && traj_target == -2) {
                    for (int k = 0; k < EXP_N_TARGETS; k++)
                        if (!traj_done[k] &&
                            fabs(s.target_mm[0] - c->plant.eval_mm[k][0]) < 1e-6 &&
                            fabs(s.target_mm[1] - c->plant.eval_mm[k][1]) < 1e-6)
                            traj_target = k;
                }
                if (traj_target >= 0) {
                    double xv[DR_N_PLANE];
                    sim_plant_fk(xv, NULL, &c->plant, s.qv_rad);
                    /* force at the hand: F = J^-T tau, J by differences of the kinematics */
                    double J[2][2], F[2] = {NAN, NAN};
                    for (int k = 0; k < 2; k++) {
                        double qa[2] = {s.q_rad[0], s.q_rad[1]}, qb[2] = {s.q_rad[0], s.q_rad[1]};
                        double xa[DR_N_PLANE], xb[DR_N_PLANE];
                        qa[k] += 1e-6;
                        qb[k] -= 1e-6;
                        sim_plant_fk(xa, NULL, &c->plant, qa);
                        sim_plant_fk(xb, NULL, &c->plant, qb);
                        J[0][k] = (xa[0] - xb[0]) / 2e-6 * 1e-3;
                        J[1][k] = (xa[1] - xb[1]) / 2e-6 * 1e-3;
                    }
                    double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
                    if (fabs(det) > 1e-6) {
                        F[0] = (J[1][1] * s.tau_nm[0] - J[1][0] * s.tau_nm[1]) / det;
                        F[1] = (-J[0][1] * s.tau_nm[0] + J[0][0] * s.tau_nm[1]) / det;
                    }
                    fprintf(c->traj,
                            "%s,%d,%.1f,%.5f,%.5f,%.5f,%.5f,%.2f,%.2f,%.2f,%.2f,%.4f,%.4f,%.3f,"
                            "%.3f,%.2f,%.2f\n",
                            traj_tag, traj_target + 1, s.t_s * 1000.0, s.q_rad[0], s.q_rad[1],
                            s.qv_rad[0], s.qv_rad[1], s.hand_mm[0], s.hand_mm[1], xv[0], xv[1],
                            s.tau_nm[0], s.tau_nm[1], F[0], F[1], s.target_mm[0], s.target_mm[1]);
                    if (s.phase == DR_PHASE_LOOK_HAND || s.phase == DR_PHASE_RETURN) {
                        traj_done[traj_target] = 1;
                        traj_target = -2;
                    }
                }
            }
        }
        exp_rec_t rec;
        while (be->poll(be->ctx, &rec) == 1) {
            fn(c, &rec, arg);
            exp_progress_step(&c->prog, label, 1);
        }
        if (r == 0)
            break;
        if (be->sim_time(be->ctx) > t_end) {
            fprintf(stderr, "\ndevreach-experiment: %s stalled: no progress in %.0f simulated s "
                            "(phase %d)\n",
                    label, max_sim_s, be->core(be->ctx)->learn.phase);
            return -1;
        }
    }
    return 0;
}

/* ---- evaluation ---- */

typedef struct {
    exp_eval_t *ev;
    exp_acc_t seed_acc;
    const char *phase;
} eval_arg_t;

static void on_eval(ctx_t *c, const exp_rec_t *r, void *argp)
{
    eval_arg_t *a = argp;
    if (r->target < 0)
        return;
    if (!r->measured) {
        a->ev->missing++;
        return;
    }
    exp_acc_add(&a->ev->all, r->error_mm);
    exp_acc_add(&a->ev->per_target[r->target], r->error_mm);
    exp_acc_add(&a->seed_acc, r->error_mm);
    if (!r->settled)
        a->ev->timeouts++;
    if (c->reaches)
        fprintf(c->reaches, "%d,%u,%s,%d,%d,%ld,%.2f,%.2f,%.2f,%.2f,%.3f,%d\n", c->learner_ix,
                c->seed, a->phase, c->trials_done, r->target + 1, a->seed_acc.n,
                r->target_mm[0], r->target_mm[1], r->hand_mm[0], r->hand_mm[1], r->error_mm,
                r->settled);
}

static void eval_init(exp_eval_t *ev, int trials)
{
    memset(ev, 0, sizeof *ev);
    ev->trials = trials;
    exp_acc_reset(&ev->all);
    for (int t = 0; t < EXP_N_TARGETS; t++)
        exp_acc_reset(&ev->per_target[t]);
}

static int evaluate(ctx_t *c, exp_backend_t *be, exp_eval_t *ev, const char *phase,
                    const char *traj_tag, double *seed_mean)
{
    eval_arg_t a = {ev, {0, 0, 0, 0, 0}, phase};
    exp_acc_reset(&a.seed_acc);
    char label[64];
    snprintf(label, sizeof label, "seed %u: %s %d", c->seed, phase, c->trials_done);
    if (run_scenario(c, be, EXP_SC_EVAL, c->o->reaches, on_eval, &a, traj_tag, NULL, label) != 0)
        return -1;
    if (ev->n_seed_means < EXP_MAX_SEEDS)
        ev->seed_mean_mm[ev->n_seed_means++] = exp_acc_mean(&a.seed_acc);
    if (seed_mean)
        *seed_mean = exp_acc_mean(&a.seed_acc);
    if (a.seed_acc.n == 0) {
        fprintf(stderr, "\ndevreach-experiment: seed %u: no evaluation reach was measured\n",
                c->seed);
        return -1;
    }
    return 0;
}

/* ---- training ---- */

static void on_train(ctx_t *c, const exp_rec_t *r, void *argp)
{
    exp_result_t *res = argp;
    if (r->updated)
        c->trials_done++;
    if (!r->measured)
        return;
    exp_acc_add(&res->train_miss, r->error_mm);
    if (c->reaches)
        fprintf(c->reaches, "%d,%u,train,%d,0,0,%.2f,%.2f,%.2f,%.2f,%.3f,%d\n", c->learner_ix,
                c->seed, c->trials_done, r->target_mm[0], r->target_mm[1], r->hand_mm[0],
                r->hand_mm[1], r->error_mm, r->settled);
}

static int train(ctx_t *c, exp_backend_t *be, exp_result_t *res, int n)
{
    if (n <= 0)
        return 0;
    char label[64];
    snprintf(label, sizeof label, "seed %u: training", c->seed);
    return run_scenario(c, be, EXP_SC_TRAIN, n, on_train, res, NULL, NULL, label);
}

static void on_none(ctx_t *c, const exp_rec_t *r, void *argp)
{
    (void)c;
    (void)r;
    (void)argp;
}

/* ---- configuration ---- */

static int make_cfg(dr_core_cfg_t *cfg, const ctx_t *c, const exp_learner_t *l, uint32_t seed)
{
    int rc = exp_can_core_cfg(cfg, &c->plant, l, seed); /* devreach-fw makes the same */
    if (rc != 0) {
        fprintf(stderr, "devreach-experiment: the firmware rejects this learner (%dx%d, %s): "
                        "configuration error %d (grid at most %d x %d)\n",
                l->grid_pan, l->grid_tilt, exp_readout_name(l->readout), rc, DR_MAP_MAX_DIM,
                DR_MAP_MAX_DIM);
        return -1;
    }
    return 0;
}

static int make_world(exp_backend_t *be, const ctx_t *c, const dr_core_cfg_t *cfg,
                      const exp_learner_t *l, const sim_plant_t *p, uint32_t seed)
{
    if (c->o->can_iface[0]) /* --can: the firmware in devreach-fw, the body here */
        return exp_can_create(be, c->o, p, l, seed,
                              c->o->direct ? SIM_HEAD_MODEL_IDEAL : SIM_HEAD_MODEL_RETINA);
    if (c->head_node) {
        exp_headnode_cfg_t hc;
        exp_headnode_cfg_default(&hc);
        snprintf(hc.url, sizeof hc.url, "%s", c->o->head_lcm);
        snprintf(hc.head_bin, sizeof hc.head_bin, "%s/tools/head/devreach-head", c->o->bin_dir);
        snprintf(hc.plant_file, sizeof hc.plant_file, "%s", c->o->plant);
        hc.width = c->o->head_width;
        hc.height = c->o->head_height;
        hc.hfov_deg = c->o->head_hfov_deg;
        hc.quiet = c->o->quiet;
        return exp_headnode_create(be, p, cfg, seed, c->lcm, &hc);
    }
    exp_stack_opts_t so;
    exp_stack_opts_default(&so);
    so.lcm = c->lcm;
    so.head_model = c->o->direct ? SIM_HEAD_MODEL_IDEAL : SIM_HEAD_MODEL_RETINA;
    return exp_stack_create_opts(be, p, cfg, seed, &so);
}

/* Stiffness sum sum(C) of the reflexes (the oracle's C scale). */
static double reflex_sum(const dr_core_cfg_t *cfg)
{
    double s = 0;
    int n = cfg->learn.n_reflex > 0 ? cfg->learn.n_reflex : 1;
    for (int k = 0; k < cfg->learn.n_reflex; k++)
        for (int j = 0; j < DR_N_PRIMS; j++)
            s += dr_q16_to_double(cfg->learn.reflex_c[k][j]);
    return s > 0 ? s / n : 1.0;
}

/* ---- one learner, one seed ---- */

static int run_seed(ctx_t *c, exp_result_t *res, const exp_learner_t *l, int si)
{
    const exp_opts_t *o = c->o;
    c->seed = o->seeds[si];
    c->first_seed = si == 0;
    c->trials_done = 0;
    int plots = c->first_seed && c->learner_ix == 0;
    dr_core_cfg_t cfg;
    if (make_cfg(&cfg, c, l, c->seed) != 0)
        return -1;
    exp_backend_t be;
    if (make_world(&be, c, &cfg, l, &c->plant, c->seed) != 0)
        return -1;
    char path[EXP_PATH_MAX];
    int rc = 0;
    if (plots) {
        if (csv_path(path, o, "map_before.csv") == 0)
            exp_write_map_csv(path, &be.core(be.ctx)->map, &be.cfg(be.ctx)->map);
        if (csv_path(path, o, "basis.csv") == 0)
            exp_write_basis_csv(path, be.cfg(be.ctx), &c->plant);
    }
    for (int k = 0; k < o->n_checkpoints && rc == 0; k++) {
        rc = train(c, &be, res, o->checkpoints[k] - c->trials_done);
        if (rc != 0)
            break;
        int last = k == o->n_checkpoints - 1;
        const char *tag = plots && (k == 0 || last) ? (k == 0 ? "before" : "after") : NULL;
        rc = evaluate(c, &be, &res->checkpoints[k], "eval", tag, NULL);
        if (rc != 0)
            break;
        if (plots && o->track && (k == 0 || last)) {
            rc = run_scenario(c, &be, EXP_SC_TRACK, 0, on_none, NULL, NULL,
                              k == 0 ? "before" : "after", "tracking");
            exp_progress_step(&c->prog, "tracking", 10);
        }
    }
    if (rc == 0 && c->trials_done < o->trials)
        rc = train(c, &be, res, o->trials - c->trials_done);
    if (rc == 0 && plots && csv_path(path, o, "map_after.csv") == 0)
        exp_write_map_csv(path, &be.core(be.ctx)->map, &be.cfg(be.ctx)->map);

    /* The oracle floor: the same evaluation with the ground-truth map in place of the learned
     * one (the learned map is kept aside and put back). */
    if (rc == 0 && o->oracle) {
        static dr_map_t saved;
        dr_core_t *st = be.core(be.ctx);
        saved = st->map;
        exp_oracle_fill(&st->map, be.cfg(be.ctx), &c->plant, reflex_sum(be.cfg(be.ctx)));
        if (plots && csv_path(path, o, "map_oracle.csv") == 0)
            exp_write_map_csv(path, &st->map, &be.cfg(be.ctx)->map);
        rc = evaluate(c, &be, &res->oracle, "oracle", NULL, NULL);
        res->has_oracle = rc == 0;
        be.core(be.ctx)->map = saved;
    }

    /* Adaptation (first seed): train to the change, change the body, train and evaluate. */
    if (rc == 0 && o->change.enabled && c->first_seed) {
        rc = train(c, &be, res, o->change.at_trial - c->trials_done);
        exp_eval_t ev;
        double pre = 0, m = 0;
        if (rc == 0) {
            eval_init(&ev, c->trials_done);
            rc = evaluate(c, &be, &ev, "adapt", NULL, &pre);
        }
        if (rc == 0 && be.change_body(be.ctx, &o->change) != 0) {
            fprintf(stderr, "devreach-experiment: the body change failed\n");
            rc = -1;
        }
        res->has_adapt = rc == 0;
        res->adapt_pre_mm = pre;
        res->adapt_recovered_after = -1;
        int base = c->trials_done;
        uint32_t updates0 = be.core(be.ctx)->cnt.map_updates;
        res->adapt_train_s = 0;
        for (int after = 0; rc == 0 && after <= o->change.extra_trials;
             after += o->change.every) {
            double t0 = be.sim_time(be.ctx);
            rc = train(c, &be, res, base + after - c->trials_done);
            res->adapt_train_s += be.sim_time(be.ctx) - t0;
            if (rc != 0)
                break;
            eval_init(&ev, c->trials_done);
            rc = evaluate(c, &be, &ev, "adapt", NULL, &m);
            if (rc != 0 || res->n_adapt >= EXP_MAX_ADAPT_POINTS)
                break;
            int k = res->n_adapt++;
            res->adapt_trials[k] = after;
            res->adapt_mean_mm[k] = exp_acc_mean(&ev.all);
            res->adapt_sd_mm[k] = exp_acc_sd(&ev.all);
            if (after == 0)
                res->adapt_post_mm = m;
            /* 0: the change did not even raise the error past the threshold */
            if (res->adapt_recovered_after < 0 && m <= o->change.recover_ratio * pre)
                res->adapt_recovered_after = after;
        }
        res->adapt_fired = be.core(be.ctx)->learn.adapt.fired;
        res->adapt_subs = be.core(be.ctx)->learn.adapt.subs;
        res->adapt_train_trials = c->trials_done - base;
        res->adapt_updates = be.core(be.ctx)->cnt.map_updates - updates0;
        /* the oracle floor of the changed body (the learned map set aside and put back) */
        if (rc == 0 && o->oracle) {
            static dr_map_t saved;
            sim_plant_t changed = c->plant;
            exp_change_apply(&changed, &o->change);
            dr_core_t *st = be.core(be.ctx);
            saved = st->map;
            exp_oracle_fill(&st->map, be.cfg(be.ctx), &changed, reflex_sum(be.cfg(be.ctx)));
            eval_init(&ev, c->trials_done);
            rc = evaluate(c, &be, &ev, "oracle-changed", NULL, &m);
            res->adapt_floor_mm = rc == 0 ? m : 0;
            be.core(be.ctx)->map = saved;
        }
    }
    be.destroy(be.ctx);
    return rc;
}

static long total_units(const exp_opts_t *o, int n_learners)
{
    long per_seed = o->trials + (long)o->n_checkpoints * EXP_N_TARGETS * o->reaches +
                    (o->oracle ? EXP_N_TARGETS * o->reaches : 0);
    long t = per_seed * o->n_seeds * n_learners + (o->track ? 20 : 0);
    if (o->change.enabled) {
        long evals = o->change.extra_trials / o->change.every + 2;
        t += (o->change.at_trial - o->trials) + o->change.extra_trials +
             (evals + (o->oracle ? 1 : 0)) * EXP_N_TARGETS * o->reaches;
    }
    return t;
}

static void fill_plant_info(exp_plant_info_t *pi, const exp_opts_t *o, const sim_plant_t *p)
{
    memset(pi, 0, sizeof *pi);
    snprintf(pi->file, sizeof pi->file, "%s", o->plant);
    for (int k = 0; k < 2; k++) {
        pi->link_mm[k] = p->link_mm[k];
        pi->pan_range_rad[k] = p->pan_range_rad[k];
        pi->tilt_range_rad[k] = p->tilt_range_rad[k];
    }
    for (int k = 0; k < 3; k++)
        pi->head_mm[k] = p->head_mm[k];
    pi->gaze_map = p->gaze_map;
    for (int k = 0; k < DR_N_HEAD_AXES; k++) {
        pi->servo_gain[k] = p->servo_gain[k];
        pi->axis_sign[k] = p->axis_sign[k];
    }
    pi->camera_roll_deg = p->roll_deg;
    double xy[DR_N_PLANE];
    sim_plant_fk(xy, NULL, p, p->q_rest_rad);
    pi->rest_mm.x_mm = xy[0];
    pi->rest_mm.y_mm = xy[1];
    for (int t = 0; t < EXP_N_TARGETS; t++) {
        pi->targets_mm[t].x_mm = p->eval_mm[t][0];
        pi->targets_mm[t].y_mm = p->eval_mm[t][1];
    }
}

int exp_run_inproc(const exp_opts_t *o, exp_run_t *r)
{
    static ctx_t c;
    memset(&c, 0, sizeof c);
    c.o = o;
    c.run = r;
    if (exp_load_plant(&c.plant, o) != 0)
        return -1;
    fill_plant_info(&r->plant, o, &c.plant);
    r->mode_can = 0;
    exp_learner_t learners[2];
    learners[0] = o->learner;
    int n_learners = 1;
    if (o->compare) {
        if (strcmp(o->learner.name, "paper") == 0)
            exp_learner_default(&learners[1]);
        else
            exp_learner_paper(&learners[1]);
        n_learners = 2;
    }
    /* the runs: each learner with each head (--head both: the retina, then the node) */
    int n_heads = o->head == EXP_HEAD_BOTH ? 2 : 1;
    int n_runs = n_learners * n_heads;
    if (open_csv(&c.reaches, o, "reaches.csv",
                 "learner,seed,phase,trials,target,reach,target_x_mm,target_y_mm,hand_x_mm,"
                 "hand_y_mm,error_mm,settled") != 0 ||
        open_csv(&c.traj, o, "traj.csv",
                 "tag,target,t_ms,q1_rad,q2_rad,qv1_rad,qv2_rad,x_mm,y_mm,xv_mm,yv_mm,tau1_nm,"
                 "tau2_nm,fx_n,fy_n,tx_mm,ty_mm") != 0 ||
        open_csv(&c.track, o, "track.csv",
                 "tag,t_s,target_x_mm,target_y_mm,hand_x_mm,hand_y_mm") != 0)
        return -1;
    static exp_lcm_t lcm;
    if (o->lcm_publish) {
        if (exp_lcm_open(&lcm, o->lcm_url) != 0) {
            fclose(c.reaches);
            fclose(c.traj);
            fclose(c.track);
            return -1;
        }
        c.lcm = &lcm;
    }
    exp_progress_start(&c.prog, o->progress, total_units(o, n_runs));
    int rc = 0;
    for (int li = 0; li < n_runs && rc == 0; li++) {
        exp_result_t *res = &r->results[li];
        memset(res, 0, sizeof *res);
        res->learner = learners[li / n_heads];
        res->head_node = o->head == EXP_HEAD_NODE || (o->head == EXP_HEAD_BOTH && li % 2 == 1);
        c.head_node = res->head_node;
        res->n_checkpoints = o->n_checkpoints;
        for (int k = 0; k < o->n_checkpoints; k++)
            eval_init(&res->checkpoints[k], o->checkpoints[k]);
        eval_init(&res->oracle, 0);
        exp_acc_reset(&res->train_miss);
        c.learner_ix = li;
        double t0 = exp_now_s();
        for (int si = 0; si < o->n_seeds && rc == 0; si++)
            rc = run_seed(&c, res, &res->learner, si);
        res->wall_s = exp_now_s() - t0;
        r->n_results = li + 1;
    }
    exp_progress_end(&c.prog);
    if (c.lcm) {
        if (!o->quiet)
            fprintf(stderr,
                    "devreach-experiment: published on %s: %u status, %u trials, %u map cells, "
                    "%u gaze requests, %u fixations, %u ground truth (%u failed)\n",
                    o->lcm_url, lcm.published[EXP_LCM_STATUS], lcm.published[EXP_LCM_TRIAL],
                    lcm.published[EXP_LCM_MAP_CELL], lcm.published[EXP_LCM_GAZE],
                    lcm.published[EXP_LCM_FIXATION], lcm.published[EXP_LCM_SIM_TRUTH],
                    lcm.failed);
        exp_lcm_close(&lcm);
    }
    fclose(c.reaches);
    fclose(c.traj);
    fclose(c.track);
    return rc;
}
