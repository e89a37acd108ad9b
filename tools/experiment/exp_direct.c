/* exp_direct.c: the --direct backend: the firmware core (dr_core_step) on the ODE arm
 * (sim_arm), with an ideal head: a fixation is the ground-truth head angles towards the target's
 * or the hand marker's centre plus uniform noise of +-head.fix_error_deg, delivered after a
 * saccade time. No CAN, no camera. Encoder estimates are quantised like the virtual drivers'
 * (drivers.encoder_cpr). A diagnostic of the learner alone (and a fallback). */
#include <stdlib.h>
#include <string.h>

#include "sim/arm.h"
#include "tools/experiment/exp_backend.h"
#include "tools/experiment/exp_fw.h"

#define SACCADE_US 150000u
#define MAX_RECS 8
#define PI_D 3.14159265358979323846

typedef struct {
    sim_plant_t plant;
    sim_arm_t arm;
    dr_core_cfg_t cfg;
    dr_core_t core;
    dr_core_out_t out;
    uint64_t rng;
    dr_us_t now_us;
    uint32_t fix_seq;
    /* scenario */
    exp_sc_t sc;
    int n_goal;          /* trials (train) or reaches per target (eval) */
    int n_done;          /* trials updated / reaches presented */
    int done;
    int waiting_target;  /* a TARGET gaze was requested and not answered */
    double target_mm[2];
    int target_idx;
    /* tracking */
    double track_t0_s, track_len_s;
    dr_us_t next_track_us;
    /* pending fixation */
    int fix_pending;
    dr_us_t fix_due_us;
    hal_fixation_t fix;
    /* the reach being measured */
    exp_rec_t cur;
    int cur_measured;
    uint32_t rejected;   /* TARGET fixations the firmware refused */
    exp_rec_t recs[MAX_RECS];
    int n_recs;
} direct_t;

/* xorshift64*: uniform in [0, 1). */
static double urand(direct_t *d)
{
    d->rng ^= d->rng >> 12;
    d->rng ^= d->rng << 25;
    d->rng ^= d->rng >> 27;
    return (double)((d->rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

static void schedule_fix(direct_t *d, uint8_t kind, const double xyz[3], dr_us_t delay)
{
    double pan, tilt;
    sim_head_angles(&pan, &tilt, &d->plant, xyz);
    double a = d->plant.fix_error_deg * PI_D / 180.0;
    pan += (2 * urand(d) - 1) * a;
    tilt += (2 * urand(d) - 1) * a;
    d->fix.kind = kind;
    d->fix.pan = exp_q16(pan);
    d->fix.tilt = exp_q16(tilt);
    d->fix.confidence = DR_Q16_ONE;
    d->fix_pending = 1;
    d->fix_due_us = d->now_us + delay;
}

/* The scenario's next target on a TARGET request; 0 if there is none (scenario done). */
static int next_target(direct_t *d)
{
    if (d->sc == EXP_SC_TRAIN) {
        if (d->n_done >= d->n_goal)
            return 0;
        const sim_plant_t *p = &d->plant;
        for (int tries = 0; tries < 1000; tries++) {
            double r = p->train_r_mm[0] + (p->train_r_mm[1] - p->train_r_mm[0]) * urand(d);
            double th = p->train_angle_rad[0] +
                        (p->train_angle_rad[1] - p->train_angle_rad[0]) * urand(d);
            double xy[2] = {r * cos(th), r * sin(th)}, q[2];
            if (sim_plant_ik(q, p, xy, p->train_margin_rad) == 0) {
                d->target_mm[0] = xy[0];
                d->target_mm[1] = xy[1];
                d->target_idx = -1;
                return 1;
            }
        }
        return 0;
    }
    if (d->sc == EXP_SC_EVAL) {
        if (d->n_done >= d->n_goal * EXP_N_TARGETS)
            return 0;
        int k = d->n_done / d->n_goal;
        d->target_mm[0] = d->plant.eval_mm[k][0];
        d->target_mm[1] = d->plant.eval_mm[k][1];
        d->target_idx = k;
        d->n_done++;
        return 1;
    }
    return 0;
}

static int d_start(void *ctx, exp_sc_t sc, int n)
{
    direct_t *d = ctx;
    d->sc = sc;
    d->n_goal = n;
    d->n_done = 0;
    d->done = 0;
    d->n_recs = 0;
    dr_core_set_mode(&d->core, sc == EXP_SC_TRAIN  ? DR_MODE_TRAIN
                               : sc == EXP_SC_EVAL ? DR_MODE_EVALUATE
                                                   : DR_MODE_TRACK);
    if (sc == EXP_SC_TRACK) {
        double dx = d->plant.track_to_mm[0] - d->plant.track_from_mm[0];
        double dy = d->plant.track_to_mm[1] - d->plant.track_from_mm[1];
        d->track_t0_s = -1.0;
        d->track_len_s = sqrt(dx * dx + dy * dy) / d->plant.track_speed_mmps;
    }
    return 0;
}

static double now_s(const direct_t *d)
{
    return (double)d->now_us * 1e-6;
}

static void track_target(direct_t *d, double t)
{
    double u = t / d->track_len_s;
    if (u < 0)
        u = 0;
    if (u > 1)
        u = 1;
    for (int k = 0; k < 2; k++)
        d->target_mm[k] = d->plant.track_from_mm[k] +
                          (d->plant.track_to_mm[k] - d->plant.track_from_mm[k]) * u;
}

static int d_step(void *ctx)
{
    direct_t *d = ctx;
    if (d->done)
        return 0;
    double q[2], qd[2];
    sim_arm_q(&d->arm, q);
    sim_arm_qd(&d->arm, qd);
    double step = d->plant.encoder_cpr > 0 ? 2 * PI_D / d->plant.encoder_cpr : 0;
    dr_core_in_t in;
    memset(&in, 0, sizeof in);
    d->now_us += (dr_us_t)(d->plant.dt_s * 1e6 + 0.5);
    in.now_us = d->now_us;
    in.joints_fresh = 3;
    for (int j = 0; j < 2; j++) {
        double qj = step > 0 ? floor(q[j] / step + 0.5) * step : q[j];
        in.q[j] = exp_q16(qj);
        in.qd[j] = exp_q16(qd[j]);
    }
    /* deliver a due fixation first (the app polls fixations before the tick) */
    if (d->fix_pending && (int32_t)(d->now_us - d->fix_due_us) >= 0) {
        d->fix_pending = 0;
        d->fix.t_us = d->now_us;
        d->fix.seq = ++d->fix_seq;
        int fr = dr_core_on_fixation(&d->core, &d->cfg, &d->fix);
        if (fr != 1 && d->fix.kind == HAL_FIX_TARGET && d->sc != EXP_SC_TRACK) {
            /* the firmware did not take this target (out of the head's range, or not at
             * rest): the scenario presents another one, as a person would */
            d->rejected++;
            if (getenv("DR_EXP_DEBUG"))
                fprintf(stderr, "direct: TARGET fixation refused (%d) phase %d\n", fr,
                        d->core.learn.phase);
            if (d->sc == EXP_SC_EVAL && d->n_done > 0)
                d->n_done--; /* present that evaluation target again */
            d->waiting_target = 1;
        }
    }
    dr_core_step(&d->out, &d->cfg, &d->core, &in);
    double tau[2] = {0, 0};
    if (d->out.armed)
        for (int j = 0; j < 2; j++) {
            tau[j] = exp_d(d->out.torque[j]);
            double lim = d->plant.torque_limit_nm[j];
            tau[j] = tau[j] > lim ? lim : (tau[j] < -lim ? -lim : tau[j]);
        }
    sim_arm_step(&d->arm, tau);

    if (d->sc == EXP_SC_TRACK) {
        double t = now_s(d);
        if (d->track_t0_s < 0) {
            d->track_t0_s = t;
            d->next_track_us = d->now_us;
        }
        track_target(d, t - d->track_t0_s);
        if ((int32_t)(d->now_us - d->next_track_us) >= 0) {
            double xyz[3] = {d->target_mm[0], d->target_mm[1], d->plant.target_height_mm};
            schedule_fix(d, HAL_FIX_TARGET, xyz, 20000);
            d->next_track_us += (dr_us_t)(1e6 / d->plant.track_rate_hz);
        }
        if (t - d->track_t0_s > d->track_len_s + 1.5) {
            d->done = 1;
            dr_core_set_mode(&d->core, DR_MODE_TRAIN);
        }
        return d->done ? 0 : 1;
    }

    int want_target = d->out.gaze_request == 1 + HAL_GAZE_TARGET;
    if (d->waiting_target && d->core.learn.phase == DR_PHASE_REST && !d->fix_pending)
        want_target = 1; /* the request came while no scenario ran */
    if (want_target) {
        d->waiting_target = 0;
        if (next_target(d)) {
            double xyz[3] = {d->target_mm[0], d->target_mm[1], d->plant.target_height_mm};
            schedule_fix(d, HAL_FIX_TARGET, xyz, SACCADE_US);
            memset(&d->cur, 0, sizeof d->cur);
            d->cur.target = d->target_idx;
            d->cur.target_mm[0] = d->target_mm[0];
            d->cur.target_mm[1] = d->target_mm[1];
        } else {
            d->waiting_target = 1;
            d->done = 1;
        }
    } else if (d->out.gaze_request == 1 + HAL_GAZE_HAND) {
        double h[2];
        sim_arm_hand_mm(&d->arm, h);
        d->cur.hand_mm[0] = h[0];
        d->cur.hand_mm[1] = h[1];
        d->cur.error_mm = hypot(h[0] - d->cur.target_mm[0], h[1] - d->cur.target_mm[1]);
        d->cur.measured = 1;
        double xyz[3] = {h[0], h[1], d->plant.marker_height_mm};
        schedule_fix(d, HAL_FIX_HAND, xyz, SACCADE_US);
    }
    if (d->out.trial_done) {
        d->cur.settled = d->out.trial.settled;
        d->cur.updated = d->out.trial.updated;
        if (d->n_recs < MAX_RECS)
            d->recs[d->n_recs++] = d->cur;
        if (d->sc == EXP_SC_TRAIN && d->out.trial.updated)
            d->n_done++;
        d->cur.measured = 0;
    }
    if (d->core.learn.phase == DR_PHASE_SAFE) {
        fprintf(stderr, "devreach-experiment: the firmware went to its safe state (faults 0x%04x)\n",
                (unsigned)d->core.faults);
        return -1;
    }
    return d->done ? 0 : 1;
}

static int d_poll(void *ctx, exp_rec_t *rec)
{
    direct_t *d = ctx;
    if (d->n_recs == 0)
        return 0;
    *rec = d->recs[0];
    memmove(&d->recs[0], &d->recs[1], sizeof d->recs[0] * (size_t)(d->n_recs - 1));
    d->n_recs--;
    return 1;
}

static dr_core_t *d_core(void *ctx)
{
    return &((direct_t *)ctx)->core;
}

static const dr_core_cfg_t *d_cfg(void *ctx)
{
    return &((direct_t *)ctx)->cfg;
}

static void d_sample(void *ctx, exp_sample_t *s)
{
    direct_t *d = ctx;
    memset(s, 0, sizeof *s);
    s->t_s = now_s(d);
    sim_arm_q(&d->arm, s->q_rad);
    sim_arm_hand_mm(&d->arm, s->hand_mm);
    dr_rad_q16_t eq[DR_N_JOINTS] = {exp_q16(s->q_rad[0]), exp_q16(s->q_rad[1])};
    dr_field_equilibrium(eq, &d->cfg.field, d->core.ramp.c);
    s->qv_rad[0] = exp_d(eq[0]);
    s->qv_rad[1] = exp_d(eq[1]);
    s->tau_nm[0] = exp_d(d->out.torque[0]);
    s->tau_nm[1] = exp_d(d->out.torque[1]);
    s->target_mm[0] = d->target_mm[0];
    s->target_mm[1] = d->target_mm[1];
    s->phase = d->core.learn.phase;
}

static int d_change_body(void *ctx, int link, double scale)
{
    direct_t *d = ctx;
    double q[2], qd[2];
    sim_arm_q(&d->arm, q);
    sim_arm_qd(&d->arm, qd);
    sim_arm_free(&d->arm);
    d->plant.link_mm[link] *= scale;
    if (sim_arm_init(&d->arm, &d->plant) != 0)
        return -1;
    sim_arm_set_state(&d->arm, q, qd);
    return 0;
}

static double d_time(void *ctx)
{
    return now_s((direct_t *)ctx);
}

static void d_destroy(void *ctx)
{
    direct_t *d = ctx;
    sim_arm_free(&d->arm);
    free(d);
}

int exp_direct_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                      uint32_t seed)
{
    direct_t *d = calloc(1, sizeof *d);
    if (!d)
        return -1;
    d->plant = *p;
    d->cfg = *cfg;
    d->rng = 0x9E3779B97F4A7C15ull ^ ((uint64_t)seed * 0xD1B54A32D192ED03ull);
    if (d->rng == 0)
        d->rng = 1;
    int rc = dr_core_init(&d->core, &d->cfg);
    if (rc != 0) {
        fprintf(stderr, "devreach-experiment: the firmware rejected its configuration (%d)\n", rc);
        free(d);
        return -1;
    }
    if (sim_arm_init(&d->arm, &d->plant) != 0) {
        fprintf(stderr, "devreach-experiment: ODE could not be initialised\n");
        free(d);
        return -1;
    }
    memset(be, 0, sizeof *be);
    be->name = "direct";
    be->ctx = d;
    be->start = d_start;
    be->step = d_step;
    be->poll = d_poll;
    be->core = d_core;
    be->cfg = d_cfg;
    be->sample = d_sample;
    be->change_body = d_change_body;
    be->sim_time = d_time;
    be->destroy = d_destroy;
    return 0;
}
