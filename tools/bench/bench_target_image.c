/* bench_target_image.c: the benchmark image for QEMU mps2-an386 (run by bench_target under
 * qemu -icount shift=0; not a test). Prints, through semihosting, instructions per control
 * tick of the firmware core (dr_core_on_fixation for the fixations of that tick, the map
 * read-out of a TARGET fixation and the Eq. 16 update of a HAND fixation included, plus
 * dr_core_step) over a closed-loop session at 1 kHz with a full 32x32 map, for each read-out.
 *
 * Clock: CMSDK timer 0 on the 25 MHz SYSCLK. Under -icount shift=0 one instruction is 1 ns of
 * virtual time, so one timer tick is 40 instructions (checked by a calibration loop of known
 * length, printed). Pass 1 times every tick (resolution 1 timer tick) and keeps the slowest
 * ticks; pass 2 replays the same session and re-runs each of those ticks R times from a copy
 * of the state, minus R copies alone: that tick's exact instruction count. */
#include <string.h>

#include "firmware/core.h"
#include "firmware/field.h"
#include "firmware/ramp.h"
#include "hal/cortexm/board/mps2_an386/mps2.h"
#include "hal/cortexm/crt.h"
#include "hal/cortexm/semihost.h"
#include "tests/target/qemu_harness.h"

#define Q(num, den) DR_Q16_RATIO(num, den)
#ifndef N_TICKS
#define N_TICKS 9000u
#endif
#define N_CAND 6u
#define REPS 64u

/* ---- output ---- */
static void put_kv(const char *k, uint32_t v)
{
    hal_sh_puts(" ");
    hal_sh_puts(k);
    hal_sh_puts("=");
    dr_qh_put_u(v);
}

/* ---- timing ---- */
static uint32_t t_now(void)
{
    return dr_mps2_timer_ticks();
}

static uint32_t timer_overhead; /* ticks of an empty t_now() pair (usually 0) */

/* 2 instructions per iteration (subs, bne). */
static void spin(uint32_t n)
{
    __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

/* ---- the session: integer plant + fixation script (as in tests/target/tv_core.c) ---- */
typedef struct {
    dr_rad_q16_t q[2];
    dr_radps_q16_t qd[2];
} plant_t;

static void plant_step(plant_t *p, const dr_nm_q16_t tau[2], dr_q16_t dt)
{
    for (unsigned j = 0; j < 2; j++) {
        dr_nm_q16_t t = dr_q16_sub(tau[j], dr_q16_mul(Q(4, 10), p->qd[j]));
        p->qd[j] = dr_q16_add(p->qd[j], dr_q16_mul(dr_q16_mul(t, Q(25, 2)), dt));
        p->q[j] = dr_q16_add(p->q[j], dr_q16_mul(p->qd[j], dt));
    }
}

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
};

static dr_core_cfg_t cfg;
static dr_core_t st, backup;

typedef struct {
    uint32_t tick;
    uint32_t ticks; /* pass-1 timer ticks */
} cand_t;

typedef struct {
    uint32_t sum, worst_coarse, worst_exact, worst_tick, n_fix_ticks, trials;
    uint32_t worst_fix_insns;      /* of the worst tick: the fixation handling part */
    uint32_t worst_kind;           /* of the worst tick: 0 no fixation, 1 TARGET, 2 HAND */
    uint32_t worst_plain_coarse;   /* worst tick without a fixation (timer ticks) */
    uint32_t worst_exact_later;    /* worst exact count over the ticks after the first */
    uint32_t worst_later_tick;
    cand_t cand[N_CAND];
} result_t;

/* Fill every cell (a map well into training: the read-outs' windows are full). */
static void fill_map(void)
{
#ifdef DR_BENCH_PROFILE_READOUT
    /* the profile image: the same cells written directly, the nearest index rebuilt once
     * (fill_map's 1,024 first visits sweep ~50 M instructions, too long to trace) */
    for (uint16_t idx = 0; idx < cfg.map.n_pan * cfg.map.n_tilt; idx++) {
        dr_act_q16_t c[4] = { Q(1, 4) + (idx % 7) * 500, Q(1, 4) - (idx % 5) * 400,
                              Q(1, 4) + (idx % 3) * 300, Q(1, 4) };
        dr_map_cell_t *m = &st.map.cell[idx];
        for (unsigned i = 0; i < 4u; i++)
            m->c[i] = (uint16_t)c[i];
        m->visits = 1u;
        m->gaze[0] = (int16_t)((idx % 3) * 2000);
        m->gaze[1] = (int16_t)(-(int)(idx % 4) * 2000);
    }
    dr_map_rebuild_nearest(&st.map, &cfg.map);
    return;
#endif
    for (uint16_t idx = 0; idx < cfg.map.n_pan * cfg.map.n_tilt; idx++) {
        dr_rad_q16_t pan, tilt;
        dr_map_cell_center(&pan, &tilt, &cfg.map, idx);
        dr_act_q16_t c[4] = { Q(1, 4) + (idx % 7) * 500, Q(1, 4) - (idx % 5) * 400,
                              Q(1, 4) + (idx % 3) * 300, Q(1, 4) };
        (void)dr_learn_rule_update(&st.map, &cfg.map, pan + (idx % 3) * 600,
                                   tilt - (idx % 4) * 500, c);
    }
}

/* One control tick: the fixation of this tick (if any), then the step (not inlined: the
 * profile image, m4_profile.py --root bench_tick, sees each tick as one call). */
__attribute__((noinline)) static void bench_tick(dr_core_out_t *out, const hal_fixation_t *fix,
                                                 const dr_core_in_t *in)
{
    if (fix)
        (void)dr_core_on_fixation(&st, &cfg, fix);
    dr_core_step(out, &cfg, &st, in);
}

/* 1: the session starts as just after a detected body change (the detector on, its level
 * s = 1): the boosted updates, their kernel and the corrective submovements run (learn.h) */
static int g_fired;

/* One session; pass 2 (exact != 0) re-times the candidate ticks exactly. */
static void session(result_t *r, int exact)
{
    (void)dr_core_init(&st, &cfg);
    fill_map();
    if (g_fired)
        st.learn.adapt.boost = DR_Q16_ONE;
    plant_t p = { { -Q(1231, 1000), Q(2462, 1000) }, { 0, 0 } };
    dr_q16_t dt = DR_Q16_RATIO(1, (int32_t)cfg.control_hz);
    uint32_t seq = 0, n_target = 0;
    int64_t fix_at = -1;
    hal_fixation_t next = { 0 };
    if (!exact) {
        r->sum = r->worst_coarse = r->n_fix_ticks = r->worst_plain_coarse = 0;
        for (unsigned i = 0; i < N_CAND; i++)
            r->cand[i] = (cand_t){ 0xFFFFFFFFu, 0 };
    }
    r->worst_exact = 0;
    r->worst_exact_later = 0;
    r->worst_later_tick = 0;
    for (uint32_t k = 0; k < N_TICKS; k++) {
        dr_us_t now = 1000u + k * (1000000u / cfg.control_hz);
        int have_fix = (int64_t)k == fix_at;
        if (have_fix) {
            next.t_us = now;
            next.seq = ++seq;
            fix_at = -1;
        }
        dr_core_in_t in = { 0 };
        in.now_us = now;
        in.joints_fresh = 3u;
        in.q[0] = p.q[0];
        in.q[1] = p.q[1];
        in.qd[0] = p.qd[0];
        in.qd[1] = p.qd[1];
        dr_core_out_t out;
        int candidate = 0;
        if (exact)
            for (unsigned i = 0; i < N_CAND; i++)
                candidate |= r->cand[i].tick == k;
        if (candidate) {
            memcpy(&backup, &st, sizeof st);
            uint32_t t0 = t_now();
            for (unsigned i = 0; i < REPS; i++) {
                memcpy(&st, &backup, sizeof st);
                if (have_fix)
                    (void)dr_core_on_fixation(&st, &cfg, &next);
                dr_core_step(&out, &cfg, &st, &in);
            }
            uint32_t t1 = t_now();
            for (unsigned i = 0; i < REPS; i++) {
                memcpy(&st, &backup, sizeof st);
                __asm__ volatile("" ::: "memory");
            }
            uint32_t t2 = t_now();
            for (unsigned i = 0; i < REPS && have_fix; i++) {
                memcpy(&st, &backup, sizeof st);
                (void)dr_core_on_fixation(&st, &cfg, &next);
            }
            uint32_t t3 = t_now();
            /* the last repetition left st as one tick from backup: continue from there */
            memcpy(&st, &backup, sizeof st);
            if (have_fix)
                (void)dr_core_on_fixation(&st, &cfg, &next);
            dr_core_step(&out, &cfg, &st, &in);
            uint32_t insns = (uint32_t)(((uint64_t)((t1 - t0) - (t2 - t1)) * 40u + REPS / 2u) /
                                        REPS);
            if (k > 0u && insns > r->worst_exact_later) {
                r->worst_exact_later = insns;
                r->worst_later_tick = k;
            }
            if (insns > r->worst_exact) {
                r->worst_exact = insns;
                r->worst_tick = k;
                r->worst_kind = have_fix ? 1u + next.kind : 0u;
                r->worst_fix_insns =
                    have_fix ? (uint32_t)(((uint64_t)((t3 - t2) - (t2 - t1)) * 40u + REPS / 2u) /
                                          REPS)
                             : 0u;
            }
        } else {
            uint32_t t0 = t_now();
            bench_tick(&out, have_fix ? &next : 0, &in);
            uint32_t dt_ticks = t_now() - t0 - timer_overhead;
            if (!exact) {
                r->sum += dt_ticks;
                r->n_fix_ticks += (uint32_t)have_fix;
                if (dt_ticks > r->worst_coarse)
                    r->worst_coarse = dt_ticks;
                if (!have_fix && dt_ticks > r->worst_plain_coarse)
                    r->worst_plain_coarse = dt_ticks;
                if (k == 0u) {
                    /* the first tick always gets an exact count (slot 0) */
                    r->cand[0] = (cand_t){ 0u, 0xFFFFFFFFu };
                } else {
                    unsigned lo = 1;
                    for (unsigned i = 2; i < N_CAND; i++)
                        if (r->cand[i].ticks < r->cand[lo].ticks)
                            lo = i;
                    if (dt_ticks > r->cand[lo].ticks || r->cand[lo].tick == 0xFFFFFFFFu)
                        r->cand[lo] = (cand_t){ k, dt_ticks };
                }
            }
        }
        plant_step(&p, out.torque, dt);
        if (out.gaze_request == 1u + HAL_GAZE_TARGET) {
            next = (hal_fixation_t){ 0 };
            next.kind = HAL_FIX_TARGET;
            next.pan = targets[n_target % 6u][0];
            next.tilt = targets[n_target % 6u][1];
            next.confidence = Q(9, 10);
            n_target++;
            fix_at = (int64_t)k + 20;
        } else if (out.gaze_request == 1u + HAL_GAZE_HAND) {
            next = (hal_fixation_t){ 0 };
            next.kind = HAL_FIX_HAND;
            hand_gaze(&next.pan, &next.tilt, p.q);
            next.confidence = Q(8, 10);
            fix_at = (int64_t)k + 30;
        }
    }
    r->trials = st.learn.trials;
}

#define AS_DEFAULT 0xFFu

/* spread: 1 the map's spreading and rate floor; 2 those, and the body-change detector on
 * (dr_learn_adapt_cfg_on: boosted rates, kernel sigma 2 reach 4, 2 corrective submovements)
 * with its level at 1 from the start (g_fired), as just after a change; 3 the detector on
 * with no spreading at all (the map's none, no boosted gain): each update ends in its Eq. 16
 * step and feeds the detector a tick later (learn.h, DR_LEARN_JOB_FEED) */
static void bench_readout(const char *name, uint8_t readout, int spread)
{
    static result_t r;
    dr_core_cfg_default(&cfg);
    if (readout != AS_DEFAULT)
        cfg.map.readout = readout;
    if (spread) {
        cfg.map.spread_gain = Q(2, 10);
        cfg.map.spread_sigma = Q(3, 2);
        cfg.map.spread_radius = 3;
        cfg.map.lr_floor = Q(1, 20);
    }
    if (spread == 3) {
        cfg.map.spread_gain = 0;
        cfg.map.lr_floor = Q(1, 20);
    }
    g_fired = spread == 2;
    if (spread >= 2)
        dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
    if (spread == 3)
        cfg.learn.adapt.boost_gain = 0;
    session(&r, 0);
    session(&r, 1);
    hal_sh_puts("tick");
    hal_sh_puts(" readout=");
    hal_sh_puts(name);
    put_kv("readout_id", cfg.map.readout);
    put_kv("ticks", N_TICKS);
    put_kv("fixation_ticks", r.n_fix_ticks);
    put_kv("trials", r.trials);
    put_kv("mean_insns", (uint32_t)(((uint64_t)r.sum * 40u) / N_TICKS));
    put_kv("worst_insns_coarse", r.worst_coarse * 40u);
    put_kv("worst_insns", r.worst_exact);
    put_kv("worst_tick", r.worst_tick);
    put_kv("worst_fixation_kind", r.worst_kind);
    put_kv("worst_fixation_part_insns", r.worst_fix_insns);
    put_kv("worst_without_fixation_insns_coarse", r.worst_plain_coarse * 40u);
    put_kv("worst_after_first_tick_insns", r.worst_exact_later);
    put_kv("worst_after_first_tick", r.worst_later_tick);
    put_kv("submovement_updates", st.learn.adapt.subs);
    hal_sh_puts("\n");
}

/* Read-out alone, worst over a grid of queries, for each mode (map full). */
static void bench_map_read(void)
{
    static const char *const names[] = { "nearest", "bilinear", "local_linear" };
    dr_core_cfg_default(&cfg);
    (void)dr_core_init(&st, &cfg);
    fill_map();
    for (uint8_t mode = 0; mode < 3u; mode++) {
        uint32_t worst = 0, sum = 0, n = 0;
        for (int i = 0; i < 24; i++)
            for (int j = 0; j < 12; j++) {
                dr_act_q16_t c[4];
                dr_rad_q16_t pan = -Q(119, 100) + i * Q(10, 100);
                dr_rad_q16_t tilt = -Q(139, 100) + j * Q(9, 100);
                uint32_t t0 = t_now();
                for (unsigned k = 0; k < 8u; k++)
                    (void)dr_map_read_with(c, &st.map, &cfg.map, pan, tilt, mode);
                uint32_t d = t_now() - t0;
                sum += d;
                n++;
                if (d > worst)
                    worst = d;
            }
        hal_sh_puts("map_read readout=");
        hal_sh_puts(names[mode]);
        put_kv("mean_insns", (uint32_t)(((uint64_t)sum * 40u) / (8u * n)));
        put_kv("worst_insns", worst * 40u / 8u);
        hal_sh_puts("\n");
    }
}

/* The jobs' steps (the local-linear read-out job of firmware/map.h, the spreading update job of
 * firmware/learn_rule.h, spread over control ticks): worst instructions of one step per stage
 * (timer resolution, 40 instructions), map full, over a grid of queries. An update job's read
 * stage is reported per read-out stage. */
static void bench_map_job(void)
{
    static const char *const stage[DR_MAP_JOB_STAGES + DR_LEARN_RULE_STAGES] = {
        "idle", "cell", "sum", "centre", "solve", "corr", "out", "done",
        "idle", "read", "update", "kern", "spread", "done"};
    static dr_map_job_t job;
    static dr_learn_rule_job_t ujob;
    enum { N_SG = DR_MAP_JOB_STAGES + DR_LEARN_RULE_STAGES };
    uint32_t worst[2][N_SG] = { { 0 } }, steps[2] = { 0, 0 };
    dr_core_cfg_default(&cfg);
    cfg.map.readout = DR_READOUT_LOCAL_LINEAR;
    cfg.map.spread_gain = Q(2, 10);
    cfg.map.lr_floor = Q(1, 20);
    (void)dr_core_init(&st, &cfg);
    fill_map();
    for (unsigned kind = 0; kind < 2u; kind++)
        for (int i = 0; i < 12; i++)
            for (int j = 0; j < 6; j++) {
                dr_rad_q16_t pan = -Q(119, 100) + i * Q(20, 100);
                dr_rad_q16_t tilt = -Q(139, 100) + j * Q(18, 100);
                dr_act_q16_t c[4] = { Q(3, 10), Q(2, 10), Q(3, 10), Q(2, 10) };
                if (kind)
                    dr_learn_rule_job_start(&ujob, &st.map, &cfg.map, pan, tilt, c);
                else
                    dr_map_job_start(&job, &cfg.map, pan, tilt, cfg.map.readout);
                uint32_t n = 0;
                for (int done = 0; !done && n < 200u; n++) {
                    /* the stage index: read-out stages, then the update job's own */
                    unsigned sg = kind ? (ujob.stage == DR_LEARN_RULE_READ &&
                                                  ujob.read.stage != DR_MAP_JOB_DONE
                                              ? ujob.read.stage
                                              : DR_MAP_JOB_STAGES + ujob.stage)
                                       : job.stage;
                    uint32_t t0 = t_now();
                    done = kind ? dr_learn_rule_job_step(&ujob, &st.map, &cfg.map)
                                : dr_map_job_step(&job, &st.map, &cfg.map);
                    uint32_t d = (t_now() - t0 - timer_overhead) * 40u;
                    if (sg < N_SG && d > worst[kind][sg])
                        worst[kind][sg] = d;
                }
                steps[kind] = n > steps[kind] ? n : steps[kind];
            }
    for (unsigned kind = 0; kind < 2u; kind++) {
        hal_sh_puts(kind ? "map_job job=update_spread" : "map_job job=read_local_linear");
        put_kv("max_steps", steps[kind]);
        for (unsigned sg = 1; sg < N_SG; sg++)
            if (worst[kind][sg] && sg != DR_MAP_JOB_STAGES - 1u && sg != N_SG - 1u) {
                hal_sh_puts(" ");
                hal_sh_puts(stage[sg]);
                hal_sh_puts("_worst_insns=");
                dr_qh_put_u(worst[kind][sg]);
            }
        hal_sh_puts("\n");
    }
}

/* Parts of a tick, each the mean of 64 calls: the ramp (Eq. 11) and the field (Eq. 6). */
static void bench_parts(void)
{
    dr_core_cfg_default(&cfg);
    dr_ramp_t r;
    dr_act_q16_t c0[4] = { Q(1, 4), Q(1, 4), Q(1, 4), Q(1, 4) };
    dr_act_q16_t c1[4] = { Q(7, 10), Q(1, 10), Q(15, 100), Q(5, 100) };
    dr_ramp_reset(&r, c0);
    dr_ramp_start(&r, c1, cfg.learn.reach_ramp_steps);
    uint32_t t0 = t_now();
    for (unsigned i = 0; i < 64u; i++)
        (void)dr_ramp_step(&r);
    uint32_t t1 = t_now();
    dr_rad_q16_t q[2] = { -Q(6, 10), Q(18, 10) };
    dr_radps_q16_t qd[2] = { Q(1, 10), -Q(2, 10) };
    dr_nm_q16_t tau[2];
    for (unsigned i = 0; i < 64u; i++)
        dr_field_torque(tau, &cfg.field, r.c, q, qd);
    uint32_t t2 = t_now();
    hal_sh_puts("parts");
    put_kv("ramp_step_insns", (t1 - t0) * 40u / 64u);
    put_kv("field_torque_insns", (t2 - t1) * 40u / 64u);
    hal_sh_puts("\n");
}

int main(void)
{
    dr_qh_stack_paint(); /* the high-water mark over the whole benchmark (every read-out) */
    dr_mps2_timer_start();
    uint32_t a = t_now(), b = t_now();
    timer_overhead = b - a;
    uint32_t t0 = t_now();
    spin(100000u);
    uint32_t t1 = t_now();
    hal_sh_puts("calibration");
    put_kv("loop_insns", 200000u);
    put_kv("timer_ticks", t1 - t0);
    put_kv("insns_per_tick_x100", (uint32_t)((200000ull * 100u) / (t1 - t0 ? t1 - t0 : 1u)));
    put_kv("timer_overhead", timer_overhead);
    hal_sh_puts("\n");
    put_kv("state_bytes", (uint32_t)sizeof(dr_core_t));
    put_kv("cfg_bytes", (uint32_t)sizeof(dr_core_cfg_t));
    hal_sh_puts("\n");
#ifdef DR_BENCH_PROFILE_READOUT
    /* the profile image (target.cmake): one session of one read-out, pass 1 only, traced by
     * tools/bench/m4_profile.py */
    {
        static result_t r;
        dr_core_cfg_default(&cfg);
        cfg.map.readout = DR_BENCH_PROFILE_READOUT;
#ifdef DR_BENCH_PROFILE_SPREAD
        cfg.map.spread_gain = Q(2, 10);
        cfg.map.spread_sigma = Q(3, 2);
        cfg.map.spread_radius = 3;
        cfg.map.lr_floor = Q(1, 20);
#endif
#ifdef DR_BENCH_PROFILE_FIRED
        dr_learn_adapt_cfg_on(&cfg.learn.adapt, &cfg.field);
        g_fired = 1;
#endif
        session(&r, 0);
        hal_sh_puts("done\n");
        hal_sh_exit(0);
    }
#endif
    bench_parts();
    bench_map_read();
    bench_map_job();
    bench_readout("default", AS_DEFAULT, 0); /* dr_core_cfg_default as it is: the verdict */
    bench_readout("nearest", DR_READOUT_NEAREST, 0);
    bench_readout("bilinear", DR_READOUT_BILINEAR, 0);
    bench_readout("local_linear", DR_READOUT_LOCAL_LINEAR, 0);
    bench_readout("local_linear+spread", DR_READOUT_LOCAL_LINEAR, 1);
    bench_readout("local_linear+spread+fired", DR_READOUT_LOCAL_LINEAR, 2);
    bench_readout("nearest+detector", DR_READOUT_NEAREST, 3);
    bench_readout("bilinear+detector", DR_READOUT_BILINEAR, 3);
    bench_readout("local_linear+detector", DR_READOUT_LOCAL_LINEAR, 3);
    hal_sh_puts("stack");
    put_kv("used_bytes", dr_qh_stack_used());
    hal_sh_puts("\n");
    hal_sh_puts("done\n");
    hal_sh_exit(0);
}
