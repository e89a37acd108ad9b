/* tv_core.c: vectors of the firmware core (field, ramp, PRNG, map, the core's learning loop),
 * compiled into both the host test and the QEMU image (see tv.h). Inputs are generated here
 * by integer code only (a small LCG, fixed grids, and an integer two-joint plant that closes
 * the loop), so both builds feed the core exactly the same sequence of events. */
#include "firmware/core.h"
#include "firmware/field.h"
#include "firmware/map.h"
#include "firmware/prng.h"
#include "firmware/ramp.h"
#include "tests/target/tv.h"

#ifdef DR_TV_TRACE /* host debugging only: gcc -DDR_TV_TRACE */
#include <stdio.h>
#endif

#define Q(num, den) DR_Q16_RATIO(num, den)

static uint32_t u(int32_t v)
{
    return (uint32_t)v;
}

/* The vectors' own input generator (not the firmware's PRNG): 32-bit LCG (Numerical Recipes). */
static uint32_t lcg_state;
static uint32_t lcg(void)
{
    lcg_state = lcg_state * 1664525u + 1013904223u;
    return lcg_state;
}
/* Uniform in [lo, hi] from the LCG's high bits. */
static int32_t lcg_range(int32_t lo, int32_t hi)
{
    uint64_t span = (uint64_t)((int64_t)hi - lo) + 1u;
    return (int32_t)(lo + (int64_t)(((uint64_t)(lcg() >> 8) * span) >> 24));
}

static const dr_act_q16_t c_set[][DR_N_PRIMS] = {
    { 0, 0, 0, 0 },
    { DR_Q16_ONE, 0, 0, 0 },
    { 0, DR_Q16_ONE, 0, 0 },
    { 0, 0, DR_Q16_ONE, 0 },
    { 0, 0, 0, DR_Q16_ONE },
    { Q(1, 4), Q(1, 4), Q(1, 4), Q(1, 4) },
    { Q(1, 10), Q(2, 10), Q(3, 10), Q(4, 10) },
    { Q(7, 10), Q(1, 20), Q(1, 5), Q(1, 20) },
    { DR_Q16_ONE, DR_Q16_ONE, DR_Q16_ONE, DR_Q16_ONE },
    { 1, 0, 0, 1 },
    { 65535, 3, 17, 40000 },
    { Q(1, 3), 0, Q(2, 3), 0 },
};
#define N_C (sizeof c_set / sizeof c_set[0])

static void tv_field(dr_tv_t *tv)
{
    dr_field_cfg_t fc;
    dr_field_cfg_default(&fc);
    dr_tv_begin(tv, "field_cfg");
    dr_tv_u32(tv, u(dr_field_cfg_check(&fc)));
    for (unsigned i = 0; i < DR_N_ACTS; i++) {
        dr_tv_u32(tv, fc.act_joint[i]);
        dr_tv_u32(tv, u(fc.kappa[i]));
        dr_tv_u32(tv, u(fc.q0[i]));
    }
    dr_tv_end(tv);

    dr_tv_begin(tv, "field_torque");
    static const dr_radps_q16_t qds[] = { 0, Q(3, 2), -Q(7, 3) };
    for (unsigned c = 0; c < N_C; c++) {
        dr_act_q16_t a[DR_N_ACTS];
        dr_field_act(a, &fc, c_set[c]);
        for (unsigned i = 0; i < DR_N_ACTS; i++)
            dr_tv_u32(tv, u(a[i]));
        for (int i = 0; i < 9; i++)
            for (int j = 0; j < 9; j++) {
                dr_rad_q16_t q[2] = { -DR_RAD_Q16_PI + i * (DR_RAD_Q16_2PI / 8),
                                      -Q(1, 2) + j * Q(4, 10) };
                for (unsigned k = 0; k < 3; k++) {
                    dr_radps_q16_t qd[2] = { qds[k], -qds[(k + 1) % 3] };
                    dr_nm_q16_t tau[2];
                    dr_field_torque(tau, &fc, c_set[c], q, k ? qd : 0);
                    dr_tv_u32(tv, u(tau[0]));
                    dr_tv_u32(tv, u(tau[1]));
                }
            }
    }
    dr_tv_end(tv);

    dr_tv_begin(tv, "field_equilibrium");
    for (unsigned c = 0; c < N_C; c++) {
        dr_rad_q16_t q[2] = { 12345, -54321 };
        dr_tv_u32(tv, u(dr_field_equilibrium(q, &fc, c_set[c])));
        dr_tv_u32(tv, u(q[0]));
        dr_tv_u32(tv, u(q[1]));
    }
    lcg_state = 7u;
    for (unsigned n = 0; n < 200u; n++) {
        dr_act_q16_t c[4];
        for (unsigned i = 0; i < 4; i++)
            c[i] = lcg_range(0, DR_Q16_ONE);
        dr_rad_q16_t q[2] = { 0, 0 };
        dr_tv_u32(tv, u(dr_field_equilibrium(q, &fc, c)));
        dr_tv_u32(tv, u(q[0]));
        dr_tv_u32(tv, u(q[1]));
    }
    dr_tv_end(tv);

    dr_tv_begin(tv, "field_direction");
    for (int i = 0; i < 15; i++)
        for (int j = 0; j < 15; j++) {
            dr_rad_q16_t q[2] = { -Q(2, 1) + i * Q(3, 10), Q(1, 2) + j * Q(2, 10) };
            dr_act_q16_t d[4];
            dr_tv_u32(tv, u(dr_field_direction(d, &fc, q)));
            for (unsigned k = 0; k < 4; k++)
                dr_tv_u32(tv, u(d[k]));
        }
    dr_tv_end(tv);
}

static void emit_ramp(dr_tv_t *tv, const dr_ramp_t *r, int rc)
{
    dr_tv_u32(tv, u(rc));
    dr_tv_u32(tv, r->step);
    for (unsigned i = 0; i < DR_N_PRIMS; i++)
        dr_tv_u32(tv, u(r->c[i]));
}

static void tv_ramp(dr_tv_t *tv)
{
    dr_tv_begin(tv, "ramp");
    dr_ramp_t r;
    dr_ramp_reset(&r, c_set[6]);
    emit_ramp(tv, &r, dr_ramp_done(&r));
    dr_ramp_start(&r, c_set[1], 7);
    for (int k = 0; k < 4; k++)
        emit_ramp(tv, &r, dr_ramp_step(&r));
    dr_ramp_start(&r, c_set[10], 13); /* mid-ramp: from the current C */
    for (int k = 0; k < 16; k++)
        emit_ramp(tv, &r, dr_ramp_step(&r));
    emit_ramp(tv, &r, dr_ramp_done(&r));
    dr_ramp_start(&r, c_set[0], 0);
    emit_ramp(tv, &r, dr_ramp_step(&r));
    dr_ramp_start(&r, c_set[8], 1);
    emit_ramp(tv, &r, dr_ramp_step(&r));
    dr_ramp_start(&r, c_set[7], 300);
    for (int k = 0; k < 302; k++)
        emit_ramp(tv, &r, dr_ramp_step(&r));
    dr_ramp_start(&r, c_set[9], 100000);
    for (int k = 0; k < 50; k++)
        emit_ramp(tv, &r, dr_ramp_step(&r));
    dr_tv_end(tv);
}

static void tv_prng(dr_tv_t *tv)
{
    static const uint32_t seeds[] = { 0u, 1u, 42u, 0xFFFFFFFFu, 0x9E3779B9u };
    dr_tv_begin(tv, "prng");
    for (unsigned s = 0; s < 5u; s++) {
        dr_prng_t p;
        dr_prng_seed(&p, seeds[s]);
        for (int k = 0; k < 32; k++)
            dr_tv_u32(tv, dr_prng_u32(&p));
        for (int k = 0; k < 32; k++)
            dr_tv_u32(tv, u(dr_prng_range(&p, -1000 * k, 77 * k * k)));
        dr_tv_u32(tv, u(dr_prng_range(&p, INT32_MIN, INT32_MAX)));
        dr_tv_u32(tv, u(dr_prng_range(&p, 5, 5)));
        static const dr_act_q16_t amps[] = { 0, Q(1, 10), DR_Q16_ONE, -5 };
        for (unsigned a = 0; a < 4u; a++)
            for (int k = 0; k < 8; k++) {
                dr_act_q16_t n[4];
                dr_prng_noise(n, &p, amps[a]);
                for (unsigned i = 0; i < 4u; i++)
                    dr_tv_u32(tv, u(n[i]));
            }
    }
    dr_tv_end(tv);
}

static void emit_cell(dr_tv_t *tv, const dr_map_t *m, int idx)
{
    dr_tv_u32(tv, u(idx));
    if (idx < 0 || idx >= DR_MAP_MAX_CELLS)
        return;
    const dr_map_cell_t *c = &m->cell[idx];
    dr_tv_u32(tv, (uint32_t)c->c[0] | (uint32_t)c->c[1] << 16);
    dr_tv_u32(tv, (uint32_t)c->c[2] | (uint32_t)c->c[3] << 16);
    dr_tv_u32(tv, (uint32_t)c->visits | (uint32_t)c->nearest << 16);
    dr_tv_u32(tv, (uint32_t)(uint16_t)c->gaze[0] | (uint32_t)(uint16_t)c->gaze[1] << 16);
}

/* Random updates in a sub-region (cells visited several times), then read-outs of every mode
 * over a grid that also crosses the map's borders. */
static void map_run(dr_tv_t *tv, const char *upd_name, const char *read_name,
                    const dr_map_cfg_t *mc, uint32_t seed, unsigned n_updates)
{
    static dr_map_t m;
    dr_map_reset(&m, mc);
    lcg_state = seed;
    dr_tv_begin(tv, upd_name);
    for (unsigned k = 0; k < 3u; k++) {
        int idx = dr_map_index(mc, Q(3, 10) + (int32_t)k * Q(35, 100), -Q(83, 100));
        dr_tv_u32(tv, u(dr_map_set(&m, mc, (uint16_t)(idx < 0 ? 0 : idx), c_set[5 + k], 1)));
        emit_cell(tv, &m, idx);
    }
    for (unsigned k = 0; k < n_updates; k++) {
        dr_rad_q16_t pan = lcg_range(-Q(2, 10), Q(11, 10));
        dr_rad_q16_t tilt = lcg_range(-Q(11, 10), -Q(5, 10));
        if (k % 37u == 36u)
            pan = Q(15, 10); /* out of range: rejected */
        dr_act_q16_t c[4];
        for (unsigned i = 0; i < 4; i++)
            c[i] = lcg_range(-Q(1, 10), Q(11, 10)); /* includes values to clamp */
        int idx = dr_learn_rule_update(&m, mc, pan, tilt, c);
        emit_cell(tv, &m, idx);
    }
    dr_tv_u32(tv, m.n_visited);
    dr_tv_end(tv);

    dr_tv_begin(tv, read_name);
    for (uint8_t mode = 0; mode < 3u; mode++)
        for (int i = 0; i < 27; i++)
            for (int j = 0; j < 15; j++) {
                dr_rad_q16_t pan = -Q(13, 10) + i * Q(1, 10);
                dr_rad_q16_t tilt = -Q(145, 100) + j * Q(8, 100);
                dr_act_q16_t c[4];
                dr_tv_u32(tv, u(dr_map_read_with(c, &m, mc, pan, tilt, mode)));
                for (unsigned k = 0; k < 4; k++)
                    dr_tv_u32(tv, u(c[k]));
            }
    dr_tv_end(tv);
}

static void tv_map(dr_tv_t *tv)
{
    dr_map_cfg_t mc;
    dr_map_cfg_default(&mc);
    dr_tv_begin(tv, "map_geometry");
    dr_tv_u32(tv, u(dr_map_cfg_check(&mc)));
    for (int i = 0; i < 30; i++)
        for (int j = 0; j < 14; j++)
            dr_tv_u32(tv, u(dr_map_index(&mc, -Q(13, 10) + i * Q(9, 100),
                                         -Q(15, 10) + j * Q(9, 100))));
    for (uint16_t idx = 0; idx < 1024u; idx += 31u) {
        dr_rad_q16_t p, t;
        dr_map_cell_center(&p, &t, &mc, idx);
        dr_tv_u32(tv, u(p));
        dr_tv_u32(tv, u(t));
    }
    dr_tv_end(tv);

    map_run(tv, "map_update", "map_read", &mc, 11u, 400u);

    dr_map_cfg_t mf = mc; /* the adaptation recipe: learning-rate floor and spreading */
    mf.lr_floor = Q(1, 10);
    mf.spread_gain = Q(2, 10);
    mf.spread_sigma = Q(3, 2);
    mf.spread_radius = 3;
    map_run(tv, "map_update_floor_spread", "map_read_floor_spread", &mf, 23u, 300u);

    dr_map_cfg_t ms = mc; /* a small, coarse map */
    ms.n_pan = 7;
    ms.n_tilt = 5;
    map_run(tv, "map_update_7x5", "map_read_7x5", &ms, 5u, 120u);
}

/* ---- the learning loop, closed through an integer plant ---- */

/* Head angles fixating the hand at arm posture q: a fixed linear map near the reflexes. */
static void hand_gaze(dr_rad_q16_t *pan, dr_rad_q16_t *tilt, const dr_rad_q16_t q[2])
{
    dr_rad_q16_t a = q[0] + Q(641, 1000), b = q[1] - Q(1838, 1000);
    *pan = dr_clamp32(Q(278, 1000) + a, -Q(12, 10), Q(12, 10));
    *tilt = dr_clamp32(-Q(833, 1000) + dr_q16_mul(Q(3, 10), b) - dr_q16_mul(Q(5, 100), a),
                       -Q(14, 10), -Q(3, 10));
}

static const dr_rad_q16_t targets[][2] = {
    { Q(30, 100), -Q(84, 100) }, { Q(50, 100), -Q(80, 100) }, { Q(70, 100), -Q(86, 100) },
    { Q(90, 100), -Q(82, 100) }, { Q(100, 100), -Q(78, 100) }, { Q(40, 100), -Q(90, 100) },
    { Q(60, 100), -Q(75, 100) }, { Q(80, 100), -Q(88, 100) }, { Q(55, 100), -Q(83, 100) },
};
#define N_TARGETS (sizeof targets / sizeof targets[0])

typedef struct {
    dr_rad_q16_t q[2];
    dr_radps_q16_t qd[2];
    dr_q16_t inv_inertia; /* 1/(kg m^2) */
    dr_nmsprad_q16_t friction; /* viscous joint friction (N m s/rad) */
    dr_q16_t dt;          /* s */
    dr_rad_q16_t stop_lo[2], stop_hi[2]; /* mechanical stops (rad): the joint halts there */
} plant_t;

/* Semi-implicit Euler: qd += (tau - b qd) / I dt, q += qd dt, stops (all Q15.16). */
static void plant_step(plant_t *p, const dr_nm_q16_t tau[2])
{
    for (unsigned j = 0; j < 2; j++) {
        dr_nm_q16_t t = dr_q16_sub(tau[j], dr_q16_mul(p->friction, p->qd[j]));
        p->qd[j] = dr_q16_add(p->qd[j], dr_q16_mul(dr_q16_mul(t, p->inv_inertia), p->dt));
        p->q[j] = dr_q16_add(p->q[j], dr_q16_mul(p->qd[j], p->dt));
        if (p->q[j] < p->stop_lo[j] || p->q[j] > p->stop_hi[j]) {
            p->q[j] = dr_clamp32(p->q[j], p->stop_lo[j], p->stop_hi[j]);
            p->qd[j] = 0;
        }
    }
}

static void emit_out(dr_tv_t *tv, const dr_core_out_t *o)
{
    dr_tv_u32(tv, u(o->torque[0]));
    dr_tv_u32(tv, u(o->torque[1]));
    dr_tv_u32(tv, (uint32_t)o->armed | (uint32_t)o->gaze_request << 8 |
                      (uint32_t)o->trial_done << 16 | (uint32_t)o->cell_updated << 24);
    if (o->trial_done) {
        const hal_trial_t *t = &o->trial;
        dr_tv_u32(tv, t->t_us);
        dr_tv_u32(tv, t->trial);
        dr_tv_u32(tv, (uint32_t)t->mode | (uint32_t)t->settled << 8 | (uint32_t)t->updated << 16);
        dr_tv_u32(tv, u(t->target_pan));
        dr_tv_u32(tv, u(t->target_tilt));
        dr_tv_u32(tv, u(t->hand_pan));
        dr_tv_u32(tv, u(t->hand_tilt));
        for (unsigned i = 0; i < 4; i++)
            dr_tv_u32(tv, u(t->c_issued[i]));
        dr_tv_u32(tv, (uint32_t)t->cell | (uint32_t)t->cell_visits << 16);
        dr_tv_u32(tv, t->duration_us);
    }
    if (o->cell_updated) {
        dr_tv_u32(tv, (uint32_t)o->cell.index | (uint32_t)o->cell.visits << 16);
        for (unsigned i = 0; i < 4; i++)
            dr_tv_u32(tv, u(o->cell.c[i]));
    }
}

static void emit_status(dr_tv_t *tv, const dr_core_t *st)
{
    hal_arm_status_t s;
    dr_core_status(&s, st);
    dr_tv_u32(tv, s.t_us);
    dr_tv_u32(tv, (uint32_t)s.mode | (uint32_t)s.phase << 8 | (uint32_t)s.faults << 16);
    for (unsigned i = 0; i < 2; i++) {
        dr_tv_u32(tv, u(s.q[i]));
        dr_tv_u32(tv, u(s.qd[i]));
        dr_tv_u32(tv, u(s.torque[i]));
    }
    for (unsigned i = 0; i < 4; i++)
        dr_tv_u32(tv, u(s.c[i]));
    dr_tv_u32(tv, s.trials);
    dr_tv_u32(tv, s.visited_cells);
    dr_tv_u32(tv, s.fix_accepted);
    dr_tv_u32(tv, s.fix_rejected);
    dr_tv_u32(tv, s.watchdog_trips);
    dr_tv_u32(tv, s.torque_clamps);
    for (unsigned i = 0; i < DR_MAP_MAX_CELLS; i++)
        if (st->map.cell[i].visits)
            emit_cell(tv, &st->map, (int)i);
}

/* The recorded session: targets on every TARGET request, the hand seen on every HAND request
 * (one trial left without it: the hand timeout), bad fixations (stale, repeated seq, out of
 * range, low confidence, bad kind), a feedback gap (watchdog -> SAFE -> cleared), mode changes
 * to evaluate and track. Every tick's outputs are emitted. */
/* Inputs of the session as they are handed to the core (for dr_tv_record). */
static dr_tv_rec_t *rec;

static int give_fix(dr_core_t *st, const dr_core_cfg_t *cfg, uint32_t k, const hal_fixation_t *f)
{
    if (rec && rec->n_ev < rec->cap_ev)
        rec->ev[rec->n_ev++] = (dr_tv_rec_event_t){ k, DR_TV_OP_FIXATION, *f };
    return dr_core_on_fixation(st, cfg, f);
}

static void give_op(dr_core_t *st, uint32_t k, uint8_t op, uint8_t mode)
{
    if (rec && rec->n_ev < rec->cap_ev) {
        dr_tv_rec_event_t e = { k, op, { 0 } };
        e.fix.kind = mode;
        rec->ev[rec->n_ev++] = e;
    }
    if (op == DR_TV_OP_SET_MODE)
        dr_core_set_mode(st, (dr_mode_t)mode);
    else
        dr_core_clear_faults(st);
}

static void core_session(dr_tv_t *tv, const char *name, const char *status_name, uint32_t rate_hz,
                         uint8_t readout, uint32_t n_ticks)
{
    static dr_core_cfg_t cfg;
    static dr_core_t st;
    dr_core_cfg_default(&cfg);
    if (rate_hz != cfg.control_hz)
        dr_core_cfg_set_rate(&cfg, rate_hz);
    cfg.map.readout = readout;
    dr_tv_begin(tv, name);
    dr_tv_u32(tv, u(dr_core_init(&st, &cfg)));
    uint32_t dt_us = 1000000u / rate_hz;
    plant_t p = { { -Q(1231, 1000), Q(2462, 1000) }, { 0, 0 }, Q(25, 2), Q(4, 10),
                  DR_Q16_RATIO(1, (int32_t)rate_hz), { 0, 0 }, { 0, 0 } };
    for (unsigned j = 0; j < 2; j++) {
        p.stop_lo[j] = cfg.safety.q_min[j] - Q(2, 100);
        p.stop_hi[j] = cfg.safety.q_max[j] + Q(2, 100);
    }
    uint32_t safe_ticks = 0;
    uint32_t seq = 0, n_target = 0, n_hand = 0;
    int64_t fix_at = -1; /* tick of the next scripted fixation */
    hal_fixation_t next = { 0 };
    uint32_t gap_from = n_ticks / 3u, gap_len = 80u * rate_hz / 1000u + 2u;
    for (uint32_t k = 0; k < n_ticks; k++) {
        dr_us_t now = 1000u + k * dt_us;
        if ((int64_t)k == fix_at) {
            next.t_us = now;
            next.seq = ++seq;
            dr_tv_u32(tv, 0xF1F1F1F1u);
            dr_tv_u32(tv, u(give_fix(&st, &cfg, k, &next)));
            fix_at = -1;
            if (next.kind == HAL_FIX_TARGET && n_target % 4u == 2u) {
                /* rejections: repeated seq, stale time, out of range, confidence, kind */
                hal_fixation_t bad = next;
                dr_tv_u32(tv, u(give_fix(&st, &cfg, k, &bad)));
                bad.seq = ++seq;
                bad.t_us = now - 5000u;
                dr_tv_u32(tv, u(give_fix(&st, &cfg, k, &bad)));
                bad = next;
                bad.seq = ++seq;
                bad.pan = Q(3, 1);
                dr_tv_u32(tv, u(give_fix(&st, &cfg, k, &bad)));
                bad.pan = next.pan;
                bad.seq = ++seq;
                bad.confidence = -1;
                dr_tv_u32(tv, u(give_fix(&st, &cfg, k, &bad)));
                bad.confidence = DR_Q16_ONE;
                bad.seq = ++seq;
                bad.kind = 7;
                dr_tv_u32(tv, u(give_fix(&st, &cfg, k, &bad)));
            }
        }
        if (k == n_ticks / 2u)
            give_op(&st, k, DR_TV_OP_SET_MODE, DR_MODE_EVALUATE);
        if (k == (3u * n_ticks) / 4u)
            give_op(&st, k, DR_TV_OP_SET_MODE, DR_MODE_TRACK);
        /* the operator clears faults 0.3 s into every SAFE */
        safe_ticks = st.learn.phase == DR_PHASE_SAFE ? safe_ticks + 1u : 0u;
        if (safe_ticks == 300u * rate_hz / 1000u)
            give_op(&st, k, DR_TV_OP_CLEAR_FAULTS, 0);
        dr_core_in_t in = { 0 };
        in.now_us = now;
        int gap = k >= gap_from && k < gap_from + gap_len;
        in.joints_fresh = gap ? 0u : 3u;
        in.q[0] = p.q[0];
        in.q[1] = p.q[1];
        in.qd[0] = p.qd[0];
        in.qd[1] = p.qd[1];
        dr_core_out_t out;
        if (rec && rec->n_ticks < rec->cap_ticks)
            rec->ticks[rec->n_ticks++] = (dr_tv_rec_tick_t){ { in.q[0], in.q[1] },
                                                             { in.qd[0], in.qd[1] },
                                                             in.joints_fresh };
        dr_core_step(&out, &cfg, &st, &in);
        emit_out(tv, &out);
#ifdef DR_TV_TRACE
        static uint8_t last_phase = 255;
        if (st.learn.phase != last_phase || out.trial_done || out.gaze_request)
            printf("%s k=%u phase %u->%u gaze %u trial %u cell %u q=%d,%d qd=%d,%d tau=%d,%d f=%x\n",
                   name, k, last_phase, st.learn.phase, out.gaze_request, out.trial_done,
                   out.cell_updated, p.q[0], p.q[1], p.qd[0], p.qd[1], out.torque[0],
                   out.torque[1], st.faults);
        last_phase = st.learn.phase;
#endif
        plant_step(&p, out.torque);
        if (out.gaze_request == 1u + HAL_GAZE_TARGET ||
            (st.learn.mode == DR_MODE_TRACK && k % (400u * rate_hz / 1000u + 1u) == 0u)) {
            next = (hal_fixation_t){ 0 };
            next.kind = HAL_FIX_TARGET;
            next.pan = targets[n_target % N_TARGETS][0];
            next.tilt = targets[n_target % N_TARGETS][1];
            next.confidence = Q(9, 10);
            n_target++;
            fix_at = (int64_t)k + 1 + (int64_t)(20u * rate_hz / 1000u);
        } else if (out.gaze_request == 1u + HAL_GAZE_HAND) {
            n_hand++;
            if (n_hand % 5u != 3u) { /* every fifth-ish hand is never seen: the timeout */
                next = (hal_fixation_t){ 0 };
                next.kind = HAL_FIX_HAND;
                hand_gaze(&next.pan, &next.tilt, p.q);
                next.confidence = Q(8, 10);
                fix_at = (int64_t)k + 1 + (int64_t)(30u * rate_hz / 1000u);
            }
        }
    }
    dr_tv_end(tv);
    dr_tv_begin(tv, status_name);
    emit_status(tv, &st);
    dr_tv_end(tv);
}

/* The recorded session replayed open loop: the same joint states and events, tick by tick,
 * whatever the core answers (tv_recorded.c; re-record with test_target_vectors --record). */
static void core_replay(dr_tv_t *tv, const char *name, uint8_t readout)
{
    static dr_core_cfg_t cfg;
    static dr_core_t st;
    dr_core_cfg_default(&cfg);
    if (dr_tv_recorded_rate_hz != cfg.control_hz)
        dr_core_cfg_set_rate(&cfg, dr_tv_recorded_rate_hz);
    cfg.map.readout = readout;
    dr_tv_begin(tv, name);
    dr_tv_u32(tv, dr_tv_recorded_n_ticks);
    dr_tv_u32(tv, dr_tv_recorded_n_events);
    dr_tv_u32(tv, u(dr_core_init(&st, &cfg)));
    uint32_t dt_us = 1000000u / dr_tv_recorded_rate_hz, e = 0;
    for (uint32_t k = 0; k < dr_tv_recorded_n_ticks; k++) {
        for (; e < dr_tv_recorded_n_events && dr_tv_recorded_events[e].tick == k; e++) {
            const dr_tv_rec_event_t *ev = &dr_tv_recorded_events[e];
            if (ev->op == DR_TV_OP_FIXATION)
                dr_tv_u32(tv, u(dr_core_on_fixation(&st, &cfg, &ev->fix)));
            else if (ev->op == DR_TV_OP_SET_MODE)
                dr_core_set_mode(&st, (dr_mode_t)ev->fix.kind);
            else
                dr_core_clear_faults(&st);
        }
        const dr_tv_rec_tick_t *t = &dr_tv_recorded_ticks[k];
        dr_core_in_t in = { 0 };
        in.now_us = 1000u + k * dt_us;
        in.joints_fresh = t->fresh;
        in.q[0] = t->q[0];
        in.q[1] = t->q[1];
        in.qd[0] = t->qd[0];
        in.qd[1] = t->qd[1];
        dr_core_out_t out;
        dr_core_step(&out, &cfg, &st, &in);
        emit_out(tv, &out);
    }
    dr_tv_end(tv);
}

static void null_sink(void *ctx, const char *s, uint32_t n)
{
    (void)ctx;
    (void)s;
    (void)n;
}

void dr_tv_record(dr_tv_rec_t *r)
{
    dr_tv_t tv;
    dr_tv_init(&tv, null_sink, 0);
    r->n_ticks = r->n_ev = 0;
    rec = r;
    core_session(&tv, "record", "record_status", r->rate_hz, DR_READOUT_NEAREST, r->cap_ticks);
    rec = 0;
}

void dr_tv_core(dr_tv_t *tv)
{
    tv_field(tv);
    tv_ramp(tv);
    tv_prng(tv);
    tv_map(tv);
    core_session(tv, "core_100hz_nearest", "core_100hz_nearest_status", 100u, DR_READOUT_NEAREST, 6000u);
    core_session(tv, "core_100hz_bilinear", "core_100hz_bilinear_status", 100u, DR_READOUT_BILINEAR, 3000u);
    core_replay(tv, "core_replay_nearest", DR_READOUT_NEAREST);
    core_replay(tv, "core_replay_local_linear", DR_READOUT_LOCAL_LINEAR);
    core_session(tv, "core_1khz_local_linear", "core_1khz_local_linear_status",
                 1000u, DR_READOUT_LOCAL_LINEAR, 12000u);
}
