/* world.c: arm + drivers + head + camera + scenario + ground truth, stepped in lockstep. */
#include "sim/world.h"

#include <math.h>
#include <string.h>

#define MM 0.001

void sim_world_cfg_default(sim_world_cfg_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    sim_plant_default(&cfg->plant);
    cfg->scenario.kind = SIM_SCEN_TRAIN;
    cfg->scenario.count = 134;
    cfg->seed = 1;
}

static double t_s(const sim_world_t *w)
{
    return (double)w->steps * w->plant.dt_s;
}

static void place_target(sim_world_t *w)
{
    const sim_plant_t *p = &w->plant;
    if (w->scen.has_target)
        dGeomSetPosition(w->target_geom, w->scen.target_mm[0] * MM, w->scen.target_mm[1] * MM,
                         0.5 * p->target_height_mm * MM);
    else /* not presented yet: far off the table */
        dGeomSetPosition(w->target_geom, 100.0, 100.0, -10.0);
}

int sim_world_init(sim_world_t *w, const sim_world_cfg_t *cfg, char *err, size_t errlen)
{
    memset(w, 0, sizeof *w);
    w->cfg = *cfg;
    w->plant = cfg->plant;
    const sim_plant_t *p = &w->plant;
    char cerr[256];
    if (sim_plant_check(p, cerr, sizeof cerr) != 0) {
        sim_errf(err, errlen, "plant: %s", cerr);
        return -1;
    }
    if (cfg->head_model != SIM_HEAD_MODEL_RETINA && cfg->head_model != SIM_HEAD_MODEL_IDEAL &&
        cfg->head_model != SIM_HEAD_MODEL_ODRIVE) {
        sim_errf(err, errlen, "head: unknown model %d", cfg->head_model);
        return -1;
    }
    if (cfg->scenario.kind < SIM_SCEN_TRAIN || cfg->scenario.kind > SIM_SCEN_TRACK ||
        cfg->scenario.count < 1) {
        sim_errf(err, errlen, "scenario: bad kind %d or count %d", cfg->scenario.kind,
             cfg->scenario.count);
        return -1;
    }
    sim_rng_seed(&w->rng, cfg->seed);
    if (sim_arm_init(&w->arm, p) != 0) {
        sim_errf(err, errlen, "ODE could not be initialised");
        return -1;
    }
    int odrive_head = cfg->head_model == SIM_HEAD_MODEL_ODRIVE;
    sim_hdrv_cfg_t hc[DR_N_HEAD_AXES];
    for (int ax = 0; ax < DR_N_HEAD_AXES && odrive_head; ax++) {
        if (cfg->head_drv_set)
            hc[ax] = cfg->head_drv[ax];
        else
            sim_hdrv_cfg_default(&hc[ax], p, ax);
        if (sim_hdrv_cfg_check(&hc[ax], cerr, sizeof cerr) != 0) {
            sim_errf(err, errlen, "%s", cerr);
            sim_arm_free(&w->arm);
            return -1;
        }
    }
    hal_can_t *can = cfg->can, *head_can = cfg->head_can;
    if (!can || (odrive_head && !head_can)) {
        /* 0 the firmware, 1 the arm's drivers; with the ODrive head 2 its axes, 3 its host */
        sim_bus_init(&w->bus, odrive_head ? 4 : 2);
        if (!can)
            can = sim_bus_port(&w->bus, 1);
        if (odrive_head && !head_can)
            head_can = sim_bus_port(&w->bus, 2);
    }
    w->dt_us = (uint32_t)lround(p->dt_s * 1e6);
    sim_drv_bank_init(&w->drv, p, can, 0);
    sim_head_init(&w->head, p);
    if (odrive_head)
        sim_hdrv_bank_init(&w->hdrv, hc, p->head_rest_rad, head_can, 0);
    if (sim_retina_init(&w->retina, p) != 0) {
        sim_errf(err, errlen, "camera: too many receptors");
        sim_arm_free(&w->arm);
        return -1;
    }
    w->target_geom = dCreateBox(0, p->target_mm * MM, p->target_mm * MM,
                                p->target_height_mm * MM);
    w->torso_geom = dCreateBox(0, (p->body_max_mm[0] - p->body_min_mm[0]) * MM,
                               (p->body_max_mm[1] - p->body_min_mm[1]) * MM,
                               p->body_height_mm * MM);
    dGeomSetPosition(w->torso_geom, 0.5 * (p->body_min_mm[0] + p->body_max_mm[0]) * MM,
                     0.5 * (p->body_min_mm[1] + p->body_max_mm[1]) * MM,
                     0.5 * p->body_height_mm * MM);
    sim_scene_t *s = &w->scene;
    s->obj[s->n++] = (sim_scene_obj_t){w->arm.link_geom[0], SIM_CLS_GREY};
    s->obj[s->n++] = (sim_scene_obj_t){w->arm.link_geom[1], SIM_CLS_GREY};
    s->obj[s->n++] = (sim_scene_obj_t){w->arm.marker_geom, SIM_CLS_RED};
    s->obj[s->n++] = (sim_scene_obj_t){w->torso_geom, SIM_CLS_GREY};
    s->obj[s->n++] = (sim_scene_obj_t){w->target_geom, SIM_CLS_GREEN};
    double steps_per_s = 1.0 / p->dt_s;
    w->cam_every = (uint32_t)lround(steps_per_s / p->camera_rate_hz);
    if (w->cam_every == 0)
        w->cam_every = 1;
    w->truth_every = p->truth_rate_hz > 0 ? (uint32_t)lround(steps_per_s / p->truth_rate_hz) : 0;
    if (p->truth_rate_hz > 0 && w->truth_every == 0)
        w->truth_every = 1;
    sim_scen_init(&w->scen, p, &cfg->scenario);
    place_target(w);
    if (cfg->truth_csv)
        sim_truth_header(cfg->truth_csv);
    if (cfg->reach_csv)
        sim_reach_header(cfg->reach_csv);
    /* the first estimates are on the bus before the firmware's first tick */
    double q[DR_N_JOINTS], qd[DR_N_JOINTS];
    sim_arm_q(&w->arm, q);
    sim_arm_qd(&w->arm, qd);
    sim_drv_bank_publish(&w->drv, 0, q, qd);
    if (odrive_head)
        sim_hdrv_bank_publish(&w->hdrv, 0);
    return 0;
}

void sim_world_free(sim_world_t *w)
{
    if (w->target_geom)
        dGeomDestroy(w->target_geom);
    if (w->torso_geom)
        dGeomDestroy(w->torso_geom);
    w->target_geom = w->torso_geom = 0;
    sim_retina_free(&w->retina);
    sim_arm_free(&w->arm);
}

hal_can_t *sim_world_host_can(sim_world_t *w)
{
    return w->cfg.can ? NULL : sim_bus_port(&w->bus, 0);
}

hal_can_t *sim_world_head_host_can(sim_world_t *w)
{
    if (w->cfg.head_model != SIM_HEAD_MODEL_ODRIVE || w->cfg.head_can)
        return NULL;
    return sim_bus_port(&w->bus, 3);
}

dr_us_t sim_world_now_us(const sim_world_t *w)
{
    return (dr_us_t)(w->steps * w->dt_us);
}

uint32_t sim_world_dt_us(const sim_world_t *w)
{
    return w->dt_us;
}

int sim_world_done(const sim_world_t *w)
{
    return w->scen.done;
}

void sim_world_set_scenario(sim_world_t *w, const sim_scenario_t *sc)
{
    sim_scen_init(&w->scen, &w->plant, sc);
    w->n_reach = 0;
    w->err_sum_mm = w->err_sq_mm2 = 0;
    w->trial = 0;
    sim_head_stop(&w->head);
    w->ideal_pending = 0;
    w->ideal_tracking = 0;
    place_target(w);
}

int sim_world_set_link_mm(sim_world_t *w, int link, double mm)
{
    if (link < 0 || link > 1 || !(mm >= 10 && mm <= 2000))
        return -1;
    double q[DR_N_JOINTS], qd[DR_N_JOINTS];
    sim_arm_q(&w->arm, q);
    sim_arm_qd(&w->arm, qd);
    dGeomID old[3] = {w->arm.link_geom[0], w->arm.link_geom[1], w->arm.marker_geom};
    sim_arm_free(&w->arm);
    w->plant.link_mm[link] = mm;
    if (sim_arm_init(&w->arm, &w->plant) != 0)
        return -1;
    sim_arm_set_state(&w->arm, q, qd);
    dGeomID neu[3] = {w->arm.link_geom[0], w->arm.link_geom[1], w->arm.marker_geom};
    for (int k = 0; k < w->scene.n; k++)
        for (int i = 0; i < 3; i++)
            if (w->scene.obj[k].geom == old[i]) {
                w->scene.obj[k].geom = neu[i];
                break;
            }
    return 0;
}

void sim_world_truth(const sim_world_t *w, sim_truth_t *o)
{
    memset(o, 0, sizeof *o);
    o->t_us = sim_world_now_us(w);
    o->trial = w->trial;
    sim_arm_q(&w->arm, o->q_rad);
    sim_arm_qd(&w->arm, o->qd_radps);
    sim_arm_hand_mm(&w->arm, o->hand_mm);
    o->target_mm[0] = w->scen.has_target ? w->scen.target_mm[0] : NAN;
    o->target_mm[1] = w->scen.has_target ? w->scen.target_mm[1] : NAN;
    o->pan_rad = w->head.q[0];
    o->tilt_rad = w->head.q[1];
    o->tau_nm[0] = w->tau_nm[0];
    o->tau_nm[1] = w->tau_nm[1];
    o->gaze = w->head.mode;
}

static void record_reach(sim_world_t *w, int trial)
{
    sim_reach_t r;
    memset(&r, 0, sizeof r);
    r.t_us = sim_world_now_us(w);
    r.trial = trial;
    r.target_index = w->scen.target_index;
    r.target_mm[0] = w->scen.target_mm[0];
    r.target_mm[1] = w->scen.target_mm[1];
    sim_arm_hand_mm(&w->arm, r.hand_mm);
    sim_arm_q(&w->arm, r.q_rad);
    double dx = r.hand_mm[0] - r.target_mm[0], dy = r.hand_mm[1] - r.target_mm[1];
    r.error_mm = sqrt(dx * dx + dy * dy);
    r.on_target = sim_arm_hand_on_target(&w->arm, r.target_mm, w->plant.target_mm);
    w->reach[w->n_reach % SIM_REACH_KEEP] = r;
    w->n_reach++;
    w->err_sum_mm += r.error_mm;
    w->err_sq_mm2 += r.error_mm * r.error_mm;
    if (w->cfg.reach_csv)
        sim_reach_row(w->cfg.reach_csv, &r);
    if (w->cfg.on_reach)
        w->cfg.on_reach(w->cfg.reach_ctx, &r);
}

static int ideal(const sim_world_t *w)
{
    return w->cfg.head_model == SIM_HEAD_MODEL_IDEAL;
}

/* The ideal head: a fixation of kind at the top of the target (0) or of the hand marker (1),
 * angles taken now, published delay_us later (sim/head.h). */
static void ideal_schedule(sim_world_t *w, int kind, uint32_t delay_us)
{
    const sim_plant_t *p = &w->plant;
    double xyz[3];
    if (kind == 0) {
        xyz[0] = w->scen.target_mm[0];
        xyz[1] = w->scen.target_mm[1];
        xyz[2] = p->target_height_mm;
    } else {
        sim_arm_hand_mm(&w->arm, xyz);
        xyz[2] = p->marker_height_mm;
    }
    sim_fixation_t *f = &w->ideal_fix;
    memset(f, 0, sizeof *f);
    f->kind = kind;
    sim_head_ideal_angles(&f->pan_rad, &f->tilt_rad, p, xyz, &w->rng);
    f->confidence = 1.0;
    w->ideal_pending = 1;
    w->ideal_due_us = sim_world_now_us(w) + delay_us;
}

/* One step of the ideal head: start a tracking fixation when due, publish a due one. */
static void ideal_step(sim_world_t *w)
{
    dr_us_t now = sim_world_now_us(w);
    if (w->ideal_tracking && (int32_t)(now - w->ideal_next_track_us) >= 0) {
        ideal_schedule(w, 0, SIM_HEAD_IDEAL_TRACK_DELAY_US);
        w->ideal_next_track_us += w->ideal_track_us;
    }
    if (!w->ideal_pending || (int32_t)(now - w->ideal_due_us) < 0)
        return;
    w->ideal_pending = 0;
    sim_fixation_t f = w->ideal_fix;
    f.t_us = now;
    f.seq = ++w->fix_seq;
    w->head.q[0] = f.pan_rad; /* the head is where it looked (ground truth) */
    w->head.q[1] = f.tilt_rad;
    w->head.mode = w->ideal_tracking ? SIM_HEAD_TRACK : SIM_HEAD_IDLE;
    if (w->cfg.on_fixation)
        w->cfg.on_fixation(w->cfg.fix_ctx, &f);
}

/* A gaze request to the ideal head (the scenario's side done by the caller). */
static void ideal_look(sim_world_t *w, int kind, int track)
{
    if (track && kind == 0) {
        if (!w->ideal_tracking) {
            double rate = w->plant.track_rate_hz > 0 ? w->plant.track_rate_hz : 1.0;
            w->ideal_tracking = 1;
            w->ideal_track_us = (uint32_t)(1e6 / rate);
            w->ideal_next_track_us = sim_world_now_us(w);
        }
        return;
    }
    w->head.mode = SIM_HEAD_SEEK;
    ideal_schedule(w, kind, SIM_HEAD_IDEAL_SACCADE_US);
}

int sim_world_gaze_request(sim_world_t *w, int kind, dr_us_t now_us)
{
    (void)now_us;
    if (w->cfg.no_camera)
        return 0;
    int track = w->scen.sc.kind == SIM_SCEN_TRACK;
    if (kind == 0) {
        if (!sim_scen_on_target_request(&w->scen, &w->rng, t_s(w)))
            return 0;
        if (!track)
            w->trial = w->scen.presented;
        else
            w->trial = 1;
        place_target(w);
        if (ideal(w))
            ideal_look(w, 0, track);
        else if (w->cfg.head_model == SIM_HEAD_MODEL_ODRIVE)
            ; /* the node outside looks for it */
        else if (!(track && w->head.mode == SIM_HEAD_TRACK))
            sim_head_look(&w->head, SIM_CLS_GREEN, 0, track, t_s(w));
        return 1;
    }
    if (kind == 1) {
        /* after the scenario's last reach only a corrective submovement of its trial asks for
         * the hand again (firmware/learn.h): looked at, not recorded */
        if (w->scen.done && track)
            return 0;
        int trial = w->scen.done ? 0 : sim_scen_on_hand_request(&w->scen);
        if (trial > 0)
            record_reach(w, trial);
        if (!track && ideal(w))
            ideal_look(w, 1, 0);
        else if (!track && w->cfg.head_model != SIM_HEAD_MODEL_ODRIVE)
            sim_head_look(&w->head, SIM_CLS_RED, 1, 0, t_s(w));
        return 1;
    }
    return 0;
}

static void camera_frame(sim_world_t *w)
{
    sim_head_t *h = &w->head;
    /* the head asks for one colour's blob: the renderer may skip the receptors far from it */
    sim_retina_render(&w->retina, &w->scene, w->plant.head_mm, h->q[0], h->q[1], &w->rng,
                      h->cls >= 0 && h->cls <= 4 ? 1u << h->cls : SIM_RETINA_ALL);
    w->frames++;
    sim_blob_t b;
    int seen = sim_retina_blob(&w->retina, h->cls, &b) > 0;
    int kind = h->kind;
    if (sim_head_frame(h, seen ? &b : NULL, t_s(w))) {
        sim_fixation_t f;
        f.t_us = sim_world_now_us(w);
        f.seq = ++w->fix_seq;
        f.kind = kind;
        sim_head_angles_out(h, &w->rng, &f.pan_rad, &f.tilt_rad);
        f.confidence = b.confidence;
        if (w->cfg.on_fixation)
            w->cfg.on_fixation(w->cfg.fix_ctx, &f);
    }
}

void sim_world_step(sim_world_t *w, dr_us_t now_us)
{
    const sim_plant_t *p = &w->plant;
    sim_drv_bank_poll(&w->drv, now_us);
    double tau[DR_N_JOINTS];
    sim_drv_bank_torque(&w->drv, tau);
    if (p->torque_noise_nm > 0)
        for (int j = 0; j < DR_N_JOINTS; j++)
            if (tau[j] != 0)
                tau[j] += p->torque_noise_nm * sim_rng_normal(&w->rng);
    w->tau_nm[0] = tau[0];
    w->tau_nm[1] = tau[1];
    sim_arm_step(&w->arm, tau);
    w->steps++;
    if (w->cfg.head_model == SIM_HEAD_MODEL_ODRIVE) { /* the head's axes, commanded outside */
        sim_hdrv_bank_poll(&w->hdrv, now_us);
        sim_hdrv_bank_step(&w->hdrv, p->dt_s, w->head.q, w->head.qd);
        sim_hdrv_bank_publish(&w->hdrv, now_us + w->dt_us);
    }
    if (!w->cfg.no_camera) {
        if (!ideal(w) && w->cfg.head_model != SIM_HEAD_MODEL_ODRIVE)
            sim_head_step(&w->head, p->dt_s);
        sim_scen_update(&w->scen, t_s(w));
        if (w->scen.sc.kind == SIM_SCEN_TRACK)
            place_target(w);
        if (ideal(w))
            ideal_step(w);
        else if (w->head.mode != SIM_HEAD_IDLE && w->steps % w->cam_every == 0)
            camera_frame(w);
    }
    if (w->cfg.truth_csv && w->truth_every && w->steps % w->truth_every == 0) {
        sim_truth_t t;
        sim_world_truth(w, &t);
        sim_truth_row(w->cfg.truth_csv, &t);
    }
    double q[DR_N_JOINTS], qd[DR_N_JOINTS];
    sim_arm_q(&w->arm, q);
    sim_arm_qd(&w->arm, qd);
    sim_drv_bank_publish(&w->drv, now_us + w->dt_us, q, qd);
}

int sim_world_n_reaches(const sim_world_t *w)
{
    return w->n_reach;
}

const sim_reach_t *sim_world_reach(const sim_world_t *w, int i)
{
    if (i < 0 || i >= w->n_reach || i < w->n_reach - SIM_REACH_KEEP)
        return NULL;
    return &w->reach[i % SIM_REACH_KEEP];
}

void sim_world_error_stats(const sim_world_t *w, double *mean_mm, double *sd_mm)
{
    int n = w->n_reach;
    double m = n > 0 ? w->err_sum_mm / n : 0;
    double v = n > 1 ? (w->err_sq_mm2 - n * m * m) / (n - 1) : 0;
    if (mean_mm)
        *mean_mm = m;
    if (sd_mm)
        *sd_mm = v > 0 ? sqrt(v) : 0;
}

void sim_fixation_to_hal(hal_fixation_t *out, const sim_fixation_t *f)
{
    memset(out, 0, sizeof *out);
    out->t_us = f->t_us;
    out->seq = f->seq;
    out->kind = (uint8_t)f->kind;
    out->pan = dr_q16_of_double(f->pan_rad);
    out->tilt = dr_q16_of_double(f->tilt_rad);
    double c = f->confidence < 0 ? 0 : (f->confidence > 1 ? 1 : f->confidence);
    out->confidence = dr_q16_of_double(c);
}
