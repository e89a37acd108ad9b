/* scenario.c: target presentation for training, evaluation and tracking. */
#include "sim/scenario.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *sim_scenario_name(int kind)
{
    switch (kind) {
    case SIM_SCEN_TRAIN:
        return "train";
    case SIM_SCEN_EVALUATE:
        return "evaluate";
    case SIM_SCEN_TRACK:
        return "track";
    default:
        return "?";
    }
}

int sim_scenario_parse(sim_scenario_t *out, const char *s, char *err, size_t errlen)
{
    const char *colon = strchr(s, ':');
    size_t n = colon ? (size_t)(colon - s) : strlen(s);
    sim_scenario_t sc = {0, 0};
    if (n == 5 && strncmp(s, "train", 5) == 0) {
        sc.kind = SIM_SCEN_TRAIN;
        sc.count = 134;
    } else if (n == 8 && strncmp(s, "evaluate", 8) == 0) {
        sc.kind = SIM_SCEN_EVALUATE;
        sc.count = 10;
    } else if (n == 5 && strncmp(s, "track", 5) == 0) {
        sc.kind = SIM_SCEN_TRACK;
        sc.count = 1;
        if (colon) {
            snprintf(err, errlen, "scenario 'track' takes no count: '%s'", s);
            return -1;
        }
    } else {
        snprintf(err, errlen, "unknown scenario '%s' (expected train[:N], evaluate[:R] or track)",
                 s);
        return -1;
    }
    if (colon) {
        char *end = NULL;
        errno = 0;
        long v = strtol(colon + 1, &end, 10);
        if (end == colon + 1 || *end != '\0' || errno || v < 1 || v > 1000000) {
            snprintf(err, errlen, "scenario '%s': count must be an integer in 1..1000000", s);
            return -1;
        }
        sc.count = (int)v;
    }
    *out = sc;
    return 0;
}

void sim_scen_init(sim_scen_t *s, const sim_plant_t *p, const sim_scenario_t *sc)
{
    memset(s, 0, sizeof *s);
    s->sc = *sc;
    s->p = p;
    s->target_index = -1;
    if (sc->kind == SIM_SCEN_TRACK) {
        /* the target waits at the start of its path from the beginning */
        s->has_target = 1;
        s->target_mm[0] = p->track_from_mm[0];
        s->target_mm[1] = p->track_from_mm[1];
        double dx = p->track_to_mm[0] - p->track_from_mm[0];
        double dy = p->track_to_mm[1] - p->track_from_mm[1];
        s->path_s = sqrt(dx * dx + dy * dy) / p->track_speed_mmps;
    }
}

int sim_scen_draw_target(double xy_mm[DR_N_PLANE], const sim_plant_t *p, sim_rng_t *rng)
{
    for (int i = 0; i < 10000; i++) {
        double r2 = sim_rng_range(rng, p->train_r_mm[0] * p->train_r_mm[0],
                                  p->train_r_mm[1] * p->train_r_mm[1]);
        double a = sim_rng_range(rng, p->train_angle_rad[0], p->train_angle_rad[1]);
        double xy[2] = {sqrt(r2) * cos(a), sqrt(r2) * sin(a)};
        double q[DR_N_JOINTS];
        if (sim_plant_ik(q, p, xy, p->train_margin_rad) != 0)
            continue;
        double pan, tilt, xyz[3] = {xy[0], xy[1], 0};
        sim_head_angles(&pan, &tilt, p, xyz);
        if (pan < p->pan_range_rad[0] + 0.05 || pan > p->pan_range_rad[1] - 0.05 ||
            tilt < p->tilt_range_rad[0] + 0.05 || tilt > p->tilt_range_rad[1] - 0.05)
            continue;
        xy_mm[0] = xy[0];
        xy_mm[1] = xy[1];
        return 0;
    }
    return -1;
}

static int total(const sim_scen_t *s)
{
    if (s->sc.kind == SIM_SCEN_EVALUATE)
        return 3 * s->sc.count;
    return s->sc.count;
}

int sim_scen_on_target_request(sim_scen_t *s, sim_rng_t *rng, double t_s)
{
    if (s->done)
        return 0;
    if (s->sc.kind == SIM_SCEN_TRACK) {
        if (!s->moving) {
            s->moving = 1;
            s->t_move_s = t_s;
            s->presented = 1;
        }
        return 1;
    }
    if (s->presented >= total(s)) {
        s->done = 1; /* the firmware is ready for another: the last one is over */
        return 0;
    }
    if (s->sc.kind == SIM_SCEN_TRAIN) {
        if (sim_scen_draw_target(s->target_mm, s->p, rng) != 0) {
            s->target_mm[0] = s->p->eval_mm[1][0];
            s->target_mm[1] = s->p->eval_mm[1][1];
        }
        s->target_index = -1;
    } else {
        s->target_index = s->presented % 3;
        s->target_mm[0] = s->p->eval_mm[s->target_index][0];
        s->target_mm[1] = s->p->eval_mm[s->target_index][1];
    }
    s->has_target = 1;
    s->presented++;
    return 1;
}

int sim_scen_on_hand_request(sim_scen_t *s)
{
    if (s->presented == 0 || s->done)
        return 0;
    if (s->sc.kind != SIM_SCEN_TRACK && s->reaches >= s->presented)
        return 0; /* a second HAND request for the same target: not a new reach */
    s->reaches++;
    if (s->sc.kind != SIM_SCEN_TRACK && s->reaches >= total(s))
        s->done = 1;
    return s->sc.kind == SIM_SCEN_TRACK ? s->reaches : s->presented;
}

void sim_scen_update(sim_scen_t *s, double t_s)
{
    if (s->sc.kind != SIM_SCEN_TRACK || !s->moving)
        return;
    double u = (t_s - s->t_move_s) / s->path_s;
    if (u > 1)
        u = 1;
    const sim_plant_t *p = s->p;
    s->target_mm[0] = p->track_from_mm[0] + u * (p->track_to_mm[0] - p->track_from_mm[0]);
    s->target_mm[1] = p->track_from_mm[1] + u * (p->track_to_mm[1] - p->track_from_mm[1]);
    if (t_s - s->t_move_s > s->path_s + 1.0)
        s->done = 1;
}
