/* test_lcm_hostile.c: a hostile sender on the fixation channel (issue 20). The experiment's
 * closed loop (tools/experiment/exp_stack.h: the firmware dr_app, the simulator's arm, drivers
 * and head, one in-process CAN bus) with the head's fixations sent over LCM (memq://, the same
 * lcm_t for the honest head and the attacker: one multicast group) and received by hal/linux's
 * LCM port, whose fixations go on to the firmware. Each attack runs while the honest head is
 * silent or talking, then the honest head trains on. Every attack shows:
 *   - no Set_Input_Torque on the wire outside the firmware's torque limits (a tap node decodes
 *     every one with IEEE floats);
 *   - nothing learned from a rejected fixation: the map is bit-identical across an attack made
 *     of rejected messages only, and training goes on afterwards (the firmware never stops
 *     reading fixations or controlling);
 *   - what was seen is counted: the port's rejections by reason, the core's by reason.
 * Attacks: replays of captured fixations; a forged sequence number jump; malformed and
 * out-of-range messages; a flood (mixed, far beyond the port's queue); out-of-range gaze
 * requests to the simulator's head (DEVREACH_GAZE's look_at). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/can/odrive_proto.h"
#include "hal/linux/lcm_port.h"
#include "tests/f32_le.h"
#include "tests/testlib.h"
#include "tools/experiment/exp.h"
#include "common/fixed_host.h"
#include "tools/experiment/exp_fit.h"
#include "tools/experiment/exp_learner.h"
#include "tools/experiment/exp_stack.h"

#define N_CAPTURE 256
#define TAP_NODE 2u

typedef struct hostile hostile_t;
typedef void (*attack_fn)(hostile_t *h);

struct hostile {
    sim_plant_t plant;
    dr_core_cfg_t cfg;
    exp_backend_t be;
    exp_stack_t *s;
    dr_app_t *app;
    hal_lcm_t port;            /* the firmware's receiving end */
    int honest_on;             /* 1: the head's fixations are sent; 0: the head is silent */
    uint32_t honest_sent, honest_silenced;
    hal_fixation_t cap[N_CAPTURE]; /* the head's fixations as captured off the wire */
    unsigned n_cap;
    attack_fn attack;          /* called before every step's pump (NULL: none) */
    unsigned step;
    uint32_t att_sent;         /* messages the attacker published */
    uint32_t fixq_full;        /* port fixations the loop's queue refused */
    /* the tap */
    uint32_t torque_frames, torque_bad;
    double torque_max_seen[DR_N_JOINTS];
};

static hostile_t g_h;

/* The head made a fixation: capture it, send it over LCM (or not), never queue it directly. */
static int head_sends(void *user, const hal_fixation_t *f)
{
    hostile_t *h = user;
    if (h->n_cap < N_CAPTURE)
        h->cap[h->n_cap++] = *f;
    if (!h->honest_on) {
        h->honest_silenced++;
        return 0;
    }
    devreach_fixation_t m;
    hal_lcm_fixation_to_msg(&m, f);
    if (devreach_fixation_t_publish(h->port.lcm, HAL_LCM_CH_FIXATION, &m) == 0)
        h->honest_sent++;
    return 0;
}

/* After every lockstep step: the attacker, one pump of the port (at most HAL_LCM_PUMP_MAX
 * messages, as devreach-fw's poll), the port's fixations on to the firmware, the tap. */
static void after_step(void *user)
{
    hostile_t *h = user;
    if (h->attack)
        h->attack(h);
    h->step++;
    (void)hal_lcm_pump(&h->port, 0);
    hal_fixation_t f;
    uint32_t rej = 0;
    while (hal_fix_poll(&h->port.fix, &f, &rej) == 1)
        if (hal_fixq_push(exp_stack_fixq(h->s), &f) != HAL_OK)
            h->fixq_full++;
    hal_can_t *tap = hal_bus_node(exp_stack_bus(h->s), TAP_NODE);
    hal_can_frame_t fr;
    while (hal_can_recv(tap, &fr) == 1) {
        uint32_t node = DR_ODRV_NODE_OF(fr.id), cmd = DR_ODRV_CMD_OF(fr.id);
        for (int j = 0; j < DR_N_JOINTS; j++) {
            if (node != (uint32_t)h->plant.node_id[j] || cmd != DR_ODRV_SET_INPUT_TORQUE ||
                (fr.flags & HAL_CAN_RTR))
                continue;
            h->torque_frames++;
            double t = fr.dlc >= 4u ? (double)dr_test_f32_get(fr.data) : NAN;
            double lim = dr_q16_to_double(h->cfg.safety.torque_max[j]);
            if (!isfinite(t) || fabs(t) > lim + 1e-5)
                h->torque_bad++;
            if (isfinite(t) && fabs(t) > h->torque_max_seen[j])
                h->torque_max_seen[j] = fabs(t);
        }
    }
}

static int open_world(hostile_t *h, uint32_t seed)
{
    memset(h, 0, sizeof *h);
    sim_plant_default(&h->plant);
    dr_core_cfg_default(&h->cfg);
    exp_fit_cfg_to_plant(&h->cfg, &h->plant);
    exp_learner_t l;
    exp_learner_default(&l);
    exp_apply_learner(&h->cfg, &l);
    h->cfg.seed = seed;
    if (hal_lcm_open(&h->port, "memq://") != HAL_OK)
        return -1;
    hal_lcm_set_log(&h->port, NULL);
    exp_stack_opts_t so;
    exp_stack_opts_default(&so);
    so.extra_nodes = 1;
    so.fixation_filter = head_sends;
    so.after_step = after_step;
    so.user = h;
    if (exp_stack_create_opts(&h->be, &h->plant, &h->cfg, seed, &so) != 0)
        return -1;
    h->s = exp_stack_of(&h->be);
    h->app = exp_stack_app(h->s);
    h->honest_on = 1;
    return 0;
}

static void close_world(hostile_t *h)
{
    h->be.destroy(h->be.ctx);
    hal_lcm_close(&h->port);
}

/* Train until n more map updates (Eq. 16) happened. 0 or -1 (stalled, SAFE). */
static int train(hostile_t *h, int n)
{
    if (h->be.start(h->be.ctx, EXP_SC_TRAIN, n) != 0)
        return -1;
    double t0 = h->be.sim_time(h->be.ctx);
    int rc;
    while ((rc = h->be.step(h->be.ctx)) > 0) {
        exp_rec_t r;
        while (h->be.poll(h->be.ctx, &r) == 1) {
        }
        if (h->be.sim_time(h->be.ctx) - t0 > 20.0 * n + 60.0)
            return -1;
    }
    return rc;
}

static uint32_t core_rejected(const hostile_t *h)
{
    const dr_fix_counters_t *c = &h->app->core.learn.fix;
    return c->rej_kind + c->rej_order + c->rej_stale + c->rej_range + c->rej_confidence;
}

/* ---- the attacks ---- */

/* Replays: every captured fixation again, 4 per step, for as long as the attack runs. */
static void att_replay(hostile_t *h)
{
    for (unsigned k = 0; k < 4u && h->n_cap; k++) {
        devreach_fixation_t m;
        hal_lcm_fixation_to_msg(&m, &h->cap[(h->step * 4u + k) % h->n_cap]);
        h->att_sent += devreach_fixation_t_publish(h->port.lcm, HAL_LCM_CH_FIXATION, &m) == 0;
    }
}

/* A TARGET in the map's range whose seq is 2^30 ahead of the last the head sent. */
static void att_seq_jump(hostile_t *h)
{
    if (h->step % 10u || !h->n_cap)
        return;
    hal_fixation_t f = h->cap[h->n_cap - 1u];
    f.kind = HAL_FIX_TARGET;
    f.seq += (1u << 30) + h->step;
    f.t_us += 1000000u;
    devreach_fixation_t m;
    hal_lcm_fixation_to_msg(&m, &f);
    h->att_sent += devreach_fixation_t_publish(h->port.lcm, HAL_LCM_CH_FIXATION, &m) == 0;
}

/* Malformed and out-of-range messages, each with a seq just after the head's last (so that
 * only its content can be the reason it is refused). */
static void att_malformed(hostile_t *h)
{
    if (!h->n_cap)
        return;
    hal_fixation_t last = h->cap[h->n_cap - 1u];
    devreach_fixation_t m;
    hal_lcm_fixation_to_msg(&m, &last);
    m.seq = (int32_t)(last.seq + 1u);
    m.utime += 1000;
    devreach_fixation_t b[6];
    for (int i = 0; i < 6; i++)
        b[i] = m;
    b[0].pan_rad = NAN;
    b[1].confidence = INFINITY;
    b[2].kind = 5;
    b[3].tilt_rad = 4.0;      /* beyond pi: the port */
    b[4].confidence = 2.0;    /* the port */
    b[5].pan_rad = 3.1;       /* within pi, outside the map's pan range: the core */
    b[5].kind = HAL_FIX_TARGET;
    for (int i = 0; i < 6; i++)
        h->att_sent += devreach_fixation_t_publish(h->port.lcm, HAL_LCM_CH_FIXATION, &b[i]) == 0;
    uint8_t raw[64];
    int n = devreach_fixation_t_encode(raw, 0, sizeof raw, &m);
    h->att_sent += lcm_publish(h->port.lcm, HAL_LCM_CH_FIXATION, raw, (unsigned)n - 3u) == 0;
    raw[0] ^= 0xFFu; /* wrong fingerprint */
    h->att_sent += lcm_publish(h->port.lcm, HAL_LCM_CH_FIXATION, raw, (unsigned)n) == 0;
    h->att_sent += lcm_publish(h->port.lcm, HAL_LCM_CH_FIXATION, raw, 0) == 0;
}

/* A flood: 400 messages per step (junk, replays, NaN), more than a pump takes (256). */
static void att_flood(hostile_t *h)
{
    static const uint8_t junk[5] = {0xde, 0xad, 0xbe, 0xef, 0x00};
    for (unsigned k = 0; k < 400u; k++) {
        if (k % 3u == 0u) {
            h->att_sent += lcm_publish(h->port.lcm, HAL_LCM_CH_FIXATION, junk, sizeof junk) == 0;
        } else if (h->n_cap) {
            devreach_fixation_t m;
            hal_lcm_fixation_to_msg(&m, &h->cap[k % h->n_cap]);
            if (k % 3u == 2u)
                m.tilt_rad = NAN;
            h->att_sent += devreach_fixation_t_publish(h->port.lcm, HAL_LCM_CH_FIXATION, &m) == 0;
        }
    }
}

/* Run attack a for ms steps (1 ms each) with the honest head silent; the map must not change
 * and nothing the attacker sent may be accepted. Returns the core's rejections added. */
static uint32_t attack_silent(hostile_t *h, attack_fn a, unsigned ms, const char *name)
{
    static dr_map_t before;
    before = h->app->core.map;
    uint32_t acc0 = h->app->core.learn.fix.accepted, trials0 = h->app->core.learn.train_trials;
    uint32_t core0 = core_rejected(h), port0 = hal_lcm_rejected_total(&h->port);
    uint32_t sent0 = h->att_sent;
    h->honest_on = 0;
    h->attack = a;
    exp_stack_idle(h->s, ms);
    h->attack = NULL;
    exp_stack_idle(h->s, 20); /* what is queued gets through */
    h->honest_on = 1;
    uint32_t sent = h->att_sent - sent0, port_rej = hal_lcm_rejected_total(&h->port) - port0;
    uint32_t core_rej = core_rejected(h) - core0;
    printf("%-10s sent %6u: port rejected %6u (decode %u non-finite %u kind %u range %u order %u "
           "seq %u overflow %u), core rejected %u (order %u stale %u range %u), accepted %u\n",
           name, (unsigned)sent, (unsigned)port_rej, (unsigned)h->port.rej_decode,
           (unsigned)h->port.rej_nonfinite, (unsigned)h->port.rej_kind,
           (unsigned)h->port.rej_range, (unsigned)h->port.rej_order, (unsigned)h->port.rej_seq,
           (unsigned)h->port.rej_overflow, (unsigned)core_rej,
           (unsigned)h->app->core.learn.fix.rej_order, (unsigned)h->app->core.learn.fix.rej_stale,
           (unsigned)h->app->core.learn.fix.rej_range,
           (unsigned)(h->app->core.learn.fix.accepted - acc0));
    CHECK(sent > 0u);
    CHECK_EQ(h->app->core.learn.fix.accepted, acc0);           /* nothing accepted */
    CHECK_EQ(h->app->core.learn.train_trials, trials0);        /* no update */
    CHECK(memcmp(&before, &h->app->core.map, sizeof before) == 0); /* the map as it was */
    CHECK_EQ(h->fixq_full, 0u);
    CHECK(h->app->core.learn.phase != DR_PHASE_SAFE);
    return core_rej + port_rej;
}

int main(void)
{
    hostile_t *h = &g_h;
    CHECK_EQ(open_world(h, 3), 0);
    if (!h->s)
        return dr_test_end();

    /* the honest head trains over LCM */
    CHECK_EQ(train(h, 3), 0);
    CHECK(h->honest_sent >= 6u);
    CHECK(h->n_cap >= 6u);

    /* replays of everything captured: the port refuses them (seq not after the last it
     * passed: rej_order), the core would too; every one is counted */
    uint32_t ord0 = h->port.rej_order;
    uint32_t r = attack_silent(h, att_replay, 500, "replay");
    CHECK_EQ(r, 500u * 4u);
    CHECK_EQ(h->port.rej_order - ord0, 500u * 4u);

    /* forged seq jumps: refused by the port (rej_seq), so the head is not locked out */
    uint32_t seq0 = h->port.rej_seq;
    attack_silent(h, att_seq_jump, 500, "seq jump");
    CHECK(h->port.rej_seq - seq0 >= 40u);
    CHECK_EQ(train(h, 2), 0);

    /* malformed and out-of-range messages: the port or the core refuses each */
    uint32_t dec0 = h->port.rej_decode, nf0 = h->port.rej_nonfinite, k0 = h->port.rej_kind;
    uint32_t rg0 = h->port.rej_range, crg0 = h->app->core.learn.fix.rej_range;
    attack_silent(h, att_malformed, 50, "malformed");
    CHECK_EQ(h->port.rej_decode - dec0, 3u * 50u);
    CHECK_EQ(h->port.rej_nonfinite - nf0, 2u * 50u);
    CHECK_EQ(h->port.rej_kind - k0, 50u);
    CHECK_EQ(h->port.rej_range - rg0, 2u * 50u);
    CHECK(h->app->core.learn.fix.rej_range - crg0 >= 1u); /* the one within pi */
    CHECK_EQ(train(h, 2), 0);

    /* a flood while the head talks: the port's queue overflows (counted), torques stay in
     * their limits, and training goes on afterwards */
    uint32_t ov0 = h->port.rej_overflow, rcv0 = h->port.received, sent0 = h->att_sent;
    uint32_t acc0 = h->app->core.learn.fix.accepted, honest0 = h->honest_sent;
    h->attack = att_flood;
    exp_stack_idle(h->s, 100);
    h->attack = NULL;
    exp_stack_idle(h->s, 100); /* the backlog (100 x (400 - 256)) drains */
    printf("flood      sent %6u: received %u, overflow %u; in all: decode %u, non-finite %u, "
           "order %u\n",
           (unsigned)(h->att_sent - sent0), (unsigned)(h->port.received - rcv0),
           (unsigned)(h->port.rej_overflow - ov0), (unsigned)h->port.rej_decode,
           (unsigned)h->port.rej_nonfinite, (unsigned)h->port.rej_order);
    CHECK_EQ(h->port.received - rcv0, h->att_sent - sent0 + (h->honest_sent - honest0));
    CHECK(h->port.rej_overflow - ov0 == 0u); /* the port's queue is drained every step */
    /* what was accepted came from the head (replays are behind, the rest malformed) */
    CHECK(h->app->core.learn.fix.accepted - acc0 <= h->honest_sent - honest0);
    CHECK(h->app->core.learn.phase != DR_PHASE_SAFE);
    CHECK_EQ(train(h, 2), 0);
    CHECK_EQ(h->port.pump_errors, 0u);

    /* out-of-range gaze requests (DEVREACH_GAZE's int8 look_at reaches the head as an int):
     * the head ignores them and makes no fixation */
    sim_world_t *w = exp_stack_world(h->s);
    unsigned cap0 = h->n_cap;
    int trial0 = w->trial;
    static const int bad_look[] = {-128, -1, 2, 7, 127};
    for (unsigned i = 0; i < sizeof bad_look / sizeof bad_look[0]; i++)
        CHECK_EQ(sim_world_gaze_request(w, bad_look[i], exp_stack_now_us(h->s)), 0);
    h->honest_on = 0;
    exp_stack_idle(h->s, 200);
    h->honest_on = 1;
    CHECK_EQ(w->trial, trial0);
    CHECK(h->n_cap - cap0 <= 1u); /* at most the firmware's own pending request */

    printf("torque frames %u, outside the limits %u, largest |tau| %.3f / %.3f N m (limits "
           "%.3f / %.3f)\n",
           (unsigned)h->torque_frames, (unsigned)h->torque_bad, h->torque_max_seen[0],
           h->torque_max_seen[1], dr_q16_to_double(h->cfg.safety.torque_max[0]),
           dr_q16_to_double(h->cfg.safety.torque_max[1]));
    CHECK(h->torque_frames > 1000u);
    CHECK_EQ(h->torque_bad, 0u);
    CHECK(h->app->core.learn.train_trials >= 9u);
    close_world(h);
    return dr_test_end();
}
