/* scripted_fw.c: scripted firmware stand-in (see scripted_fw.h). */
#include "scripted_fw.h"

#include <math.h>
#include <string.h>

static void put_u32(uint8_t *d, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        d[i] = (uint8_t)(v >> (8 * i));
}

static void send_u32(scripted_fw_t *o, int node, uint32_t cmd, uint32_t a, uint32_t b, uint8_t dlc)
{
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = DR_ODRV_ID(node, cmd);
    f.dlc = dlc;
    put_u32(f.data, a);
    put_u32(f.data + 4, b);
    hal_can_send(o->can, &f);
}

static void send_torque(scripted_fw_t *o, int node, double nm)
{
    float t = (float)nm;
    uint32_t u;
    memcpy(&u, &t, sizeof u);
    send_u32(o, node, DR_ODRV_SET_INPUT_TORQUE, u, 0, 4);
}

void scripted_fw_init(scripted_fw_t *o, sim_world_t *w, hal_can_t *can)
{
    memset(o, 0, sizeof *o);
    o->w = w;
    o->can = can;
    o->goal[0] = w->plant.q_rest_rad[0];
    o->goal[1] = w->plant.q_rest_rad[1];
    o->q[0] = o->goal[0];
    o->q[1] = o->goal[1];
}

void scripted_fw_on_fixation(void *ctx, const sim_fixation_t *f)
{
    scripted_fw_t *o = ctx;
    o->got_fix = 1;
    o->fix_kind = f->kind;
    o->fix_pan = f->pan_rad;
    o->fix_tilt = f->tilt_rad;
    o->fixations++;
}

static void to_phase(scripted_fw_t *o, int ph, double t)
{
    o->phase = ph;
    o->t_phase_s = t;
    o->t_still_s = t;
}

void scripted_fw_tick(scripted_fw_t *o, dr_us_t now_us)
{
    const sim_plant_t *p = &o->w->plant;
    double t = now_us * 1e-6;
    hal_can_frame_t f;
    while (hal_can_recv(o->can, &f) == 1) {
        if (DR_ODRV_CMD_OF(f.id) != DR_ODRV_GET_ENCODER_ESTIMATES || f.dlc != 8)
            continue;
        int j = DR_ODRV_NODE_OF(f.id) == (unsigned)p->node_id[0] ? 0 : 1;
        float pos, vel;
        memcpy(&pos, f.data, 4);
        memcpy(&vel, f.data + 4, 4);
        o->q[j] = pos * 6.28318530717958648;
        o->qd[j] = vel * 6.28318530717958648;
        o->estimates++;
    }
    int still = fabs(o->qd[0]) < 0.05 && fabs(o->qd[1]) < 0.05;
    if (!still)
        o->t_still_s = t;
    int settled = t - o->t_still_s > 0.15 || t - o->t_phase_s > 3.0;
    switch (o->phase) {
    case 0:
        for (int j = 0; j < 2; j++) {
            send_u32(o, p->node_id[j], DR_ODRV_SET_CONTROLLER_MODE, DR_ODRV_CONTROL_MODE_TORQUE,
                     DR_ODRV_INPUT_MODE_PASSTHROUGH, 8);
            send_u32(o, p->node_id[j], DR_ODRV_SET_AXIS_STATE,
                     DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL, 0, 4);
        }
        o->got_fix = 0;
        sim_world_gaze_request(o->w, 0, now_us);
        to_phase(o, 1, t);
        break;
    case 1:
        if (o->got_fix && o->fix_kind == 0) {
            o->got_fix = 0;
            double xy[2], q[2];
            if (sim_head_point(xy, p, o->fix_pan, o->fix_tilt, p->target_height_mm) == 0 &&
                sim_plant_ik(q, p, xy, 0.0) == 0) {
                o->goal[0] = q[0];
                o->goal[1] = q[1];
            }
            to_phase(o, 2, t);
        } else if (t - o->t_phase_s > 3.0) {
            o->got_fix = 0;
            if (!sim_world_gaze_request(o->w, 0, now_us))
                to_phase(o, 5, t);
            else
                to_phase(o, 1, t);
        }
        break;
    case 2:
        if (settled && t - o->t_phase_s > 0.2) {
            o->got_fix = 0;
            sim_world_gaze_request(o->w, 1, now_us);
            to_phase(o, 3, t);
        }
        break;
    case 3:
        if ((o->got_fix && o->fix_kind == 1) || t - o->t_phase_s > 2.0) {
            o->got_fix = 0;
            o->goal[0] = p->q_rest_rad[0];
            o->goal[1] = p->q_rest_rad[1];
            to_phase(o, 4, t);
        }
        break;
    case 4:
        if (settled && t - o->t_phase_s > 0.2) {
            o->got_fix = 0;
            if (sim_world_gaze_request(o->w, 0, now_us))
                to_phase(o, 1, t);
            else
                to_phase(o, 5, t);
        }
        break;
    default:
        break;
    }
    for (int j = 0; j < 2; j++) {
        double tau = 12.0 * (o->goal[j] - o->q[j]) - 1.5 * o->qd[j];
        send_torque(o, p->node_id[j], tau);
    }
}
