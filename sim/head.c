/* head.c: antagonist head actuators, the image-error gaze loop (Fig. 8) and the learned gaze
 * map's saccades (sim/gaze_map.h). */
#include "sim/head.h"

#include <math.h>
#include <string.h>

#define DEG 0.017453292519943295

static double range_of(const sim_plant_t *p, int ax, double *lo)
{
    const double *r = ax == 0 ? p->pan_range_rad : p->tilt_range_rad;
    *lo = r[0];
    return r[1] - r[0];
}

static double clamp01(double x)
{
    return x < 0 ? 0 : (x > 1 ? 1 : x);
}

void sim_head_init(sim_head_t *h, const sim_plant_t *p)
{
    memset(h, 0, sizeof *h);
    h->p = p;
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        double lo, span = range_of(p, ax, &lo);
        h->q[ax] = p->head_rest_rad[ax];
        h->a[ax] = clamp01((p->head_rest_rad[ax] - lo) / span);
    }
    h->err_deg = -1;
    h->search_pos = -1;
    sim_gaze_cfg_default(&h->map_cfg, p->tilt_range_rad[0], p->tilt_range_rad[1]);
    sim_gaze_map_init(&h->map, &h->map_cfg);
    h->learn = 1;
    h->land_err_deg = -1;
    /* search grid over the head's ranges (a margin of half a step inside) */
    double step = p->search_step_deg * DEG;
    int np = (int)floor((p->pan_range_rad[1] - p->pan_range_rad[0]) / step);
    int nt = (int)floor((p->tilt_range_rad[1] - p->tilt_range_rad[0]) / step);
    if (np < 1)
        np = 1;
    if (nt < 1)
        nt = 1;
    for (int i = 0; i < np; i++)
        for (int j = 0; j < nt && h->n_search < SIM_HEAD_SEARCH_MAX; j++) {
            double pan0 = 0.5 * (p->pan_range_rad[0] + p->pan_range_rad[1]) - 0.5 * (np - 1) * step;
            double tilt0 =
                0.5 * (p->tilt_range_rad[0] + p->tilt_range_rad[1]) - 0.5 * (nt - 1) * step;
            h->search[h->n_search][0] = pan0 + i * step;
            h->search[h->n_search][1] = tilt0 + j * step;
            h->n_search++;
        }
}

static void set_ep(sim_head_t *h, const double ep[DR_N_HEAD_AXES])
{
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        double lo, span = range_of(h->p, ax, &lo);
        h->a[ax] = clamp01((ep[ax] - lo) / span);
    }
}

/* Visiting order: nearest posture to the current gaze first (angular distance on the sphere
 * approximated by cos(tilt)-weighted pan and tilt differences); insertion sort, deterministic. */
static void start_search(sim_head_t *h)
{
    double d[SIM_HEAD_SEARCH_MAX];
    for (int i = 0; i < h->n_search; i++) {
        double dp = (h->search[i][0] - h->q[0]) * cos(h->q[1]);
        double dt = h->search[i][1] - h->q[1];
        d[i] = dp * dp + dt * dt;
        int k = i;
        while (k > 0 && d[h->search_order[k - 1]] > d[i]) {
            h->search_order[k] = h->search_order[k - 1];
            k--;
        }
        h->search_order[k] = i;
    }
    h->search_pos = 0;
    h->search_frames = 0;
    if (h->n_search > 0)
        set_ep(h, h->search[h->search_order[0]]);
}

void sim_head_ep(const sim_head_t *h, double ep_rad[DR_N_HEAD_AXES])
{
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        double lo, span = range_of(h->p, ax, &lo);
        ep_rad[ax] = lo + h->a[ax] * span;
    }
}

/* An uncalibrated servo: EP' = c + s g (EP - c), c the range's middle, clamped to the range. */
static void servo_ep(const sim_plant_t *p, double ep[DR_N_HEAD_AXES])
{
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        if (p->servo_gain[ax] == 1.0 && p->axis_sign[ax] == 1)
            continue;
        double lo, span = range_of(p, ax, &lo), c = lo + 0.5 * span;
        double e = c + p->axis_sign[ax] * p->servo_gain[ax] * (ep[ax] - c);
        ep[ax] = e < lo ? lo : (e > lo + span ? lo + span : e);
    }
}

void sim_head_step(sim_head_t *h, double dt_s)
{
    double ep[DR_N_HEAD_AXES];
    sim_head_ep(h, ep);
    servo_ep(h->p, ep);
    double k = 1.0 - exp(-dt_s / h->p->head_tau_s);
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        double dq = (ep[ax] - h->q[ax]) * k;
        h->q[ax] += dq;
        h->qd[ax] = dq / dt_s;
    }
}

void sim_head_look(sim_head_t *h, int cls, int kind, int track, double t_s)
{
    h->mode = track ? SIM_HEAD_TRACK : SIM_HEAD_SEEK;
    h->cls = cls;
    h->kind = kind;
    h->t_start_s = t_s;
    h->t_pub_s = -1e9;
    h->err_deg = -1;
    h->search_pos = -1;
    h->sac = SIM_SAC_READY; /* a saccade in flight is dropped unlearned */
    h->req_saccades = 0;
    h->seen_ok = 0;
}

void sim_head_stop(sim_head_t *h)
{
    h->mode = SIM_HEAD_IDLE;
}

/* The blob not in view: search the grid of postures; a seek gives up after its timeout. */
static void unseen(sim_head_t *h, double t_s)
{
    const sim_plant_t *p = h->p;
    h->err_deg = -1;
    h->frames_unseen++;
    if (h->search_pos < 0) {
        start_search(h);
    } else if (++h->search_frames >= p->search_dwell) {
        h->search_pos = (h->search_pos + 1) % (h->n_search > 0 ? h->n_search : 1);
        h->search_frames = 0;
        if (h->n_search > 0)
            set_ep(h, h->search[h->search_order[h->search_pos]]);
    }
    if (h->mode == SIM_HEAD_SEEK && t_s - h->t_start_s > p->seek_timeout_s) {
        h->timeouts++;
        h->mode = SIM_HEAD_IDLE;
    }
}

/* A seek that has not fixated by head.seek_timeout_s is dropped. Returns 0. */
static int seek_timeout(sim_head_t *h, double t_s)
{
    if (h->mode == SIM_HEAD_SEEK && t_s - h->t_start_s > h->p->seek_timeout_s) {
        h->timeouts++;
        h->mode = SIM_HEAD_IDLE;
    }
    return 0;
}

/* Tracking: 1 when a fixation is due at head.track_rate_hz. */
static int track_due(sim_head_t *h, double t_s)
{
    if (t_s - h->t_pub_s >= 1.0 / h->p->track_rate_hz - 1e-9) {
        h->t_pub_s = t_s;
        h->fixations++;
        return 1;
    }
    return 0;
}

/* 1 if the blob at (x, y) is where it was one frame before, (x0, y0): within
 * SIM_HEAD_STILL_DEG + SIM_HEAD_STILL_K of its eccentricity. */
static int held_still(double x, double y, double x0, double y0)
{
    double dx = x - x0, dy = y - y0, ecc = atan(sqrt(x0 * x0 + y0 * y0));
    return atan(sqrt(dx * dx + dy * dy)) / DEG <=
           SIM_HEAD_STILL_DEG + SIM_HEAD_STILL_K * ecc / DEG;
}

/* The learned gaze map's frame (head.h): judge a landed saccade (learn from its residual),
 * fixate, or start the next saccade du = map(blob, tilt) within the trust region. */
static int learned_frame(sim_head_t *h, const sim_blob_t *blob, double t_s)
{
    const sim_plant_t *p = h->p;
    double speed = sqrt(h->qd[0] * h->qd[0] + h->qd[1] * h->qd[1]) / DEG;
    if (blob)
        h->err_deg = atan(sqrt(blob->x * blob->x + blob->y * blob->y)) / DEG;
    if (h->sac == SIM_SAC_CHECK) { /* one frame after the landing: did the blob hold still? */
        h->sac = SIM_SAC_READY;
        if (blob) {
            if (held_still(blob->x, blob->y, h->sac_r1[0], h->sac_r1[1]) &&
                speed < SIM_HEAD_SETTLE_SPEED * p->fix_speed_degps) {
                if (h->learn)
                    sim_gaze_map_learn(&h->map, &h->map_cfg, h->sac_r0[0], h->sac_r0[1],
                                       h->sac_r1[0], h->sac_r1[1], h->sac_tilt, h->sac_du);
            } else {
                h->moved++; /* the blob moved by itself: no lesson in this saccade */
            }
        }
    }
    if (h->sac != SIM_SAC_READY) {
        if (++h->sac_frames < SIM_HEAD_SETTLE_FRAMES ||
            speed >= SIM_HEAD_SETTLE_SPEED * p->fix_speed_degps) {
            if (!blob)
                h->err_deg = -1;
            h->seen_ok = 0;
            return seek_timeout(h, t_s); /* in flight: the image is not used */
        }
        if (h->sac == SIM_SAC_FLYING && blob) { /* landed: the residual is the lesson */
            double r0 = sqrt(h->sac_r0[0] * h->sac_r0[0] + h->sac_r0[1] * h->sac_r0[1]);
            double r1 = sqrt(blob->x * blob->x + blob->y * blob->y);
            sim_gaze_map_outcome(&h->map, &h->map_cfg, r1 < r0, 0);
            h->landings++;
            /* a clipped saccade that brought the blob no closer from afar: the map pushes an
             * axis against its range end, and the clipped axis (du 0) cannot teach it the way
             * back; explore (turn the next saccade) as after a loss */
            if (r1 < r0 || !h->sac_clipped || atan(r0) < SIM_HEAD_EXPLORE_DEG * DEG)
                h->lost_streak = 0;
            else
                h->lost_streak++;
            h->land_err_deg = h->err_deg;
            h->sac_r1[0] = blob->x;
            h->sac_r1[1] = blob->y;
            h->seen_r[0] = blob->x;
            h->seen_r[1] = blob->y;
            h->seen_ok = 1;
            h->sac = SIM_SAC_CHECK; /* learned from on the next frame if the blob held still */
            return seek_timeout(h, t_s);
        } else if (h->sac == SIM_SAC_FLYING) { /* lost it: go back to where it was seen */
            sim_gaze_map_outcome(&h->map, &h->map_cfg, 0, 1);
            h->lost++;
            h->lost_streak++;
            set_ep(h, h->sac_ep0);
            h->sac = SIM_SAC_RETURNING;
            h->sac_frames = 0;
            h->err_deg = -1;
            h->seen_ok = 0;
            return seek_timeout(h, t_s);
        }
        h->sac = SIM_SAC_READY;
    }
    if (!blob) {
        h->seen_ok = 0;
        unseen(h, t_s);
        return 0;
    }
    if (speed >= p->fix_speed_degps) { /* still moving (to a search posture): wait, the */
        h->seen_ok = 0;                /* search kept */
        return h->mode == SIM_HEAD_TRACK ? track_due(h, t_s) : seek_timeout(h, t_s);
    }
    h->search_pos = -1;
    /* a saccade starts only from a blob seen at the same place on two still frames in a row:
     * a centroid that jumps for one frame (the world's retina, the hand at rest: up to 14 deg)
     * neither starts a saccade nor becomes a saccade's start in the map */
    int confirmed = h->seen_ok && held_still(blob->x, blob->y, h->seen_r[0], h->seen_r[1]);
    if (h->seen_ok && !confirmed)
        h->jumps++;
    h->seen_r[0] = blob->x;
    h->seen_r[1] = blob->y;
    h->seen_ok = 1;
    int fixated = h->err_deg < p->fix_error_deg;
    if (h->mode == SIM_HEAD_SEEK && fixated) {
        h->fixations++;
        h->fix_saccades += h->req_saccades;
        h->mode = SIM_HEAD_IDLE;
        return 1;
    }
    if (!fixated && confirmed) { /* a saccade */
        double du[DR_N_HEAD_AXES], ep[DR_N_HEAD_AXES], ep1[DR_N_HEAD_AXES];
        sim_gaze_map_command(du, &h->map, &h->map_cfg, blob->x, blob->y, h->q[1]);
        sim_gaze_map_trust(du, &h->map);
        if (h->lost_streak % 4) { /* it lost the blob last time: explore another direction */
            double ang = 1.5707963267948966 * (h->lost_streak % 4);
            double c = cos(ang), sn = sin(ang), d0 = du[0];
            du[0] = c * d0 - sn * du[1];
            du[1] = sn * d0 + c * du[1];
        }
        sim_head_ep(h, ep);
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
            h->sac_ep0[ax] = ep[ax];
            ep1[ax] = ep[ax] + du[ax];
        }
        set_ep(h, ep1);
        sim_head_ep(h, ep1);
        h->sac_clipped = 0;
        for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
            h->sac_du[ax] = ep1[ax] - ep[ax]; /* what was commanded, within the range */
            if (fabs(h->sac_du[ax] - du[ax]) > 1e-9)
                h->sac_clipped = 1;
        }
        h->sac_r0[0] = blob->x;
        h->sac_r0[1] = blob->y;
        h->sac_tilt = h->q[1];
        h->sac = SIM_SAC_FLYING;
        h->sac_frames = 0;
        h->saccades++;
        h->req_saccades++;
    }
    return h->mode == SIM_HEAD_TRACK ? track_due(h, t_s) : seek_timeout(h, t_s);
}

int sim_head_frame(sim_head_t *h, const sim_blob_t *blob, double t_s)
{
    const sim_plant_t *p = h->p;
    sim_blob_t rolled;
    if (h->mode == SIM_HEAD_IDLE)
        return 0;
    if (blob && p->roll_deg != 0) { /* a rolled camera: the blob at R(-roll) (x, y) */
        double c = cos(p->roll_deg * DEG), sn = sin(p->roll_deg * DEG);
        rolled = *blob;
        rolled.x = c * blob->x + sn * blob->y;
        rolled.y = -sn * blob->x + c * blob->y;
        blob = &rolled;
    }
    if (p->gaze_map == 1)
        return learned_frame(h, blob, t_s);
    if (!blob) {
        unseen(h, t_s);
        return 0;
    }
    h->search_pos = -1;
    double e[DR_N_HEAD_AXES]; /* the tuned map: the image error in joint angles */
    sim_gaze_tuned(e, blob->x, blob->y, h->q[1]);
    h->err_deg = atan(sqrt(blob->x * blob->x + blob->y * blob->y)) / DEG;
    double speed = sqrt(h->qd[0] * h->qd[0] + h->qd[1] * h->qd[1]) / DEG;
    int fixated = h->err_deg < p->fix_error_deg && speed < p->fix_speed_degps;
    /* agonist up, antagonist down by the same amount, proportional to the error */
    for (int ax = 0; ax < DR_N_HEAD_AXES; ax++) {
        double lo, span = range_of(p, ax, &lo);
        h->a[ax] = clamp01(h->a[ax] + p->gaze_gain * e[ax] / span);
    }
    if (h->mode == SIM_HEAD_TRACK)
        return track_due(h, t_s);
    if (fixated) {
        h->fixations++;
        h->mode = SIM_HEAD_IDLE;
        return 1;
    }
    if (t_s - h->t_start_s > p->seek_timeout_s) {
        h->timeouts++;
        h->mode = SIM_HEAD_IDLE;
    }
    return 0;
}

void sim_head_angles_out(const sim_head_t *h, sim_rng_t *rng, double *pan_rad, double *tilt_rad)
{
    double n0 = 0, n1 = 0;
    if (rng && h->p->angle_noise_deg > 0) {
        n0 = h->p->angle_noise_deg * DEG * sim_rng_normal(rng);
        n1 = h->p->angle_noise_deg * DEG * sim_rng_normal(rng);
    }
    *pan_rad = h->q[0] + n0;
    *tilt_rad = h->q[1] + n1;
}

void sim_head_ideal_angles(double *pan_rad, double *tilt_rad, const sim_plant_t *p,
                           const double xyz_mm[3], sim_rng_t *rng)
{
    double pan, tilt, a = p->fix_error_deg * DEG;
    sim_head_angles(&pan, &tilt, p, xyz_mm);
    pan += sim_rng_range(rng, -a, a);
    tilt += sim_rng_range(rng, -a, a);
    *pan_rad = pan;
    *tilt_rad = tilt;
}
