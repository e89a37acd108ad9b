/* test_fault_inject.c: the closed loop (firmware + simulator, tests/faults/fault_world.h) with
 * CAN faults injected by hal/inproc's bus hooks. One fault configuration per run:
 *
 *   test_fault_inject FAULT BASELINE_FILE [TRIALS [REACHES [SEEDS]]]
 *   FAULT: none      no fault; writes the fault-free error to BASELINE_FILE
 *          drop1     1 % of the frames of each sender lost
 *          drop10    10 % lost
 *          delay5ms  every frame delivered 5 ms late
 *          dup       10 % of the frames delivered twice
 *          corrupt   payload bits flipped where the codec's checks must catch them (below)
 *          fixloss10 10 % of the head's fixations lost before the firmware (LCM is UDP)
 *
 * For each of SEEDS seeds (1..SEEDS, default 6): train 134 trials (map updates), then evaluate
 * (3 calibrated targets x REACHES, default 10 as in section 3.4, noise off), with the faults on
 * throughout, the same seeds as the fault-free run. Asserts:
 *   - learning still converges: the error after training, averaged over the seeds, is at most
 *     1.5 x the fault-free one (read from BASELINE_FILE; run without it, the fault-free runs are
 *     done here first). One seed is not enough: a fault changes the trial sequence, and one
 *     map's error after 134 trials scatters by about its own size from seed to seed (3-6 mm
 *     here, at the fixation-noise floor), so a single-seed ratio measures the scatter, not the
 *     fault;
 *   - no commanded torque leaves its limits: every Set_Input_Torque on the wire, decoded by
 *     the tap node with the host's float, is finite and within the firmware's torque_max;
 *   - the firmware never went to SAFE (a lost heartbeat, a joint limit, bus-off);
 *   - the counters equal the faults injected, exactly: frames the tap received = frames sent -
 *     frames dropped + frames duplicated - frames still in the delay queue; frames the firmware
 *     took = frames delivered to it; frames the firmware rejected = frames corrupted (and 0
 *     without corruption); the bus's per-kind counters = the sum of its hooks' hits, and each
 *     hook's hit rate is its probability within 5 standard deviations.
 *
 * Found by drop10 (fixed in firmware/can/drv.c, d0b0284): a lost Set_Controller_Mode in the
 * arm sequence left the ODrive in closed loop in its previous control mode, ignoring torque
 * commands, while the heartbeat said closed loop and the firmware called the axis ARMED: the
 * shoulder never moved (310 mm after 134 trials). The firmware now re-asserts the control mode
 * of armed axes every 200 ms. With the old 300 ms heartbeat timeout, two lost heartbeats in a
 * row (the third arrives 1 ms after the deadline in lockstep) latched SAFE within a second at
 * 10 % loss; the default is now 500 ms.
 *
 * "Corrupt", the modelling choice: a real CAN controller checks a 15-bit CRC and never hands
 * up a frame with a flipped bit, so bit flips that reach the codec model the one case where
 * the decoder itself is the last line: a payload that is well-formed on the wire but wrong.
 * Such a flip is only countable when it is detectable, so the hooks flip bits the codec's
 * checks must catch whatever the frame held: bit 39 of a driver heartbeat (the MSB of
 * Axis_State: a state >= 128, beyond ODrive's 16: counted as an unknown state and tolerated,
 * as ODrive may add states) and bit 30 of the elbow's encoder estimate (the MSB of
 * Pos_Estimate's exponent: the elbow never comes near 0 rad, its range is [0.1, 2.6] rad,
 * so the flipped float is beyond 2^100 turns, outside the codec's +-5000 turns). Then
 * "rejected by the codec" plus "unknown axis states" equals "corrupted" exactly. Flips a
 * range check cannot see (a mantissa bit) are what the CRC is for; tests/fuzz covers what the
 * decoders do with any payload. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/can/odrive_proto.h"
#include "tests/faults/fault_world.h"
#include "tests/testlib.h"

/* The drivers' heartbeat timeout: the firmware's default (dr_axis_cfg_default, 500 ms: four
 * heartbeats lost in a row are tolerated, five latch DR_FAULT_DRIVER_HEARTBEAT), except on the
 * bus that loses one frame in ten, where the deployment sets it as for that bus: there, five
 * heartbeats of a driver lost in a row (p = 1e-5 per heartbeat) happen about once in 50 runs of
 * 134 trials (seen: seed 5 went SAFE at t = 94 s with the default), so drop10 uses 1 s (ten in a
 * row, p = 1e-10). A driver that really stops still trips the feedback watchdog within 50 ms. */
#define HB_TIMEOUT_US 0u
#define HB_TIMEOUT_LOSSY_US 1000000u
#define P1 655u   /* 1 % in Q16 */
#define P10 6554u /* 10 % */

static fault_world_t world; /* large: static */

typedef struct {
    const char *name;
    hal_bus_hook_t hooks[4];
    unsigned n;
    uint32_t fix_loss_q16; /* fixations lost, Q16 */
    uint32_t hb_timeout_us; /* the drivers' heartbeat timeout (0: the firmware's default) */
} fault_t;

static hal_bus_hook_t hook(uint8_t kind, uint32_t id, uint32_t mask, int8_t from, uint32_t p)
{
    hal_bus_hook_t h;
    memset(&h, 0, sizeof h);
    h.kind = kind;
    h.id = id;
    h.mask = mask;
    h.from_node = from;
    h.prob_q16 = p;
    h.bit = HAL_BUS_BIT_RANDOM;
    return h;
}

static int make_fault(fault_t *f, const char *name, uint8_t elbow_node)
{
    memset(f, 0, sizeof *f);
    f->name = name;
    if (strcmp(name, "none") == 0)
        return 0;
    if (strcmp(name, "drop1") == 0 || strcmp(name, "drop10") == 0) {
        uint32_t p = strcmp(name, "drop1") == 0 ? P1 : P10;
        f->hooks[f->n++] = hook(HAL_BUS_DROP, 0, 0, FAULT_NODE_FW, p);
        f->hooks[f->n++] = hook(HAL_BUS_DROP, 0, 0, FAULT_NODE_DRV, p);
        f->hb_timeout_us = p == P10 ? HB_TIMEOUT_LOSSY_US : HB_TIMEOUT_US;
        return 0;
    }
    if (strcmp(name, "delay5ms") == 0) {
        for (int8_t n = 0; n < 2; n++) {
            hal_bus_hook_t h = hook(HAL_BUS_DELAY, 0, 0, n, 65536u);
            h.delay_us = 5000u;
            f->hooks[f->n++] = h;
        }
        return 0;
    }
    if (strcmp(name, "dup") == 0) {
        f->hooks[f->n++] = hook(HAL_BUS_DUP, 0, 0, FAULT_NODE_FW, P10);
        f->hooks[f->n++] = hook(HAL_BUS_DUP, 0, 0, FAULT_NODE_DRV, P10);
        return 0;
    }
    if (strcmp(name, "fixloss10") == 0) {
        f->fix_loss_q16 = P10;
        return 0;
    }
    if (strcmp(name, "corrupt") == 0) {
        hal_bus_hook_t hb = hook(HAL_BUS_CORRUPT, DR_ODRV_HEARTBEAT, 0x01Fu, FAULT_NODE_DRV, P10);
        hb.bit = 39;
        f->hooks[f->n++] = hb;
        hal_bus_hook_t est = hook(HAL_BUS_CORRUPT, DR_ODRV_ID(elbow_node, DR_ODRV_GET_ENCODER_ESTIMATES),
                                  0x7FFu, FAULT_NODE_DRV, 3277u /* 5 % */);
        est.bit = 30;
        f->hooks[f->n++] = est;
        return 0;
    }
    return -1;
}

/* Train, evaluate one seed; the error in *err. 0 or -1. */
static int run(const fault_t *f, uint32_t seed, int trials, int reaches, double *err)
{
    if (fault_world_init(&world, seed, f->hooks, f->n, f->hb_timeout_us) != 0)
        return -1;
    world.fix_loss_q16 = f->fix_loss_q16;
    if (fault_world_train(&world, trials) != 0 || fault_world_evaluate(&world, reaches, err) != 0)
        return -1;
    return 0;
}

/* Every counter against the faults injected (after fault_world_settle). */
static void check_counters(const fault_t *f)
{
    hal_bus_t *b = world.bus;
    uint32_t tx[2], hits_drop[2] = {0, 0}, hits_dup[2] = {0, 0}, pending[2] = {0, 0};
    hal_can_stats_t st[3];
    for (unsigned i = 0; i < 3u; i++)
        (void)hal_can_state(hal_bus_node(b, i), &st[i]);
    tx[0] = st[FAULT_NODE_FW].tx;
    tx[1] = st[FAULT_NODE_DRV].tx;
    CHECK_EQ(st[FAULT_NODE_TAP].tx, 0);
    uint32_t per_kind[HAL_BUS_N_FAULTS] = {0, 0, 0, 0};
    for (unsigned h = 0; h < f->n; h++) { /* the hooks were cleared by the settle: f's list */
        const hal_bus_hook_t *k = &f->hooks[h];
        per_kind[k->kind] += b->hook_hits[h];
        unsigned from = (unsigned)k->from_node;
        if (k->kind == HAL_BUS_DROP)
            hits_drop[from] += b->hook_hits[h];
        if (k->kind == HAL_BUS_DUP)
            hits_dup[from] += b->hook_hits[h];
        CHECK(b->hook_hits[h] > 0); /* the fault was exercised */
        /* hit rate against the probability: matching frames are not counted by the bus, so use
         * the sender's frames for all-frame hooks (mask 0) */
        if (k->mask == 0u && k->prob_q16 < 65536u) {
            double p = k->prob_q16 / 65536.0, n = tx[from];
            double sd = sqrt(n * p * (1 - p));
            CHECK(fabs(b->hook_hits[h] - n * p) <= 5 * sd + 1);
        }
    }
    for (unsigned k = 0; k < HAL_BUS_N_FAULTS; k++)
        CHECK_EQ(b->injected[k], per_kind[k]);
    CHECK_EQ(b->delay_overflow, 0);
    for (unsigned i = 0; i < b->n_delayed; i++)
        pending[b->delayed[i].from < 2u ? b->delayed[i].from : 0]++;
    /* the tap hears every frame of nodes 0 and 1 that the wire delivered */
    uint32_t delivered_all = tx[0] + tx[1] - hits_drop[0] - hits_drop[1] + hits_dup[0] +
                             hits_dup[1] - pending[0] - pending[1];
    CHECK_EQ(st[FAULT_NODE_TAP].rx + st[FAULT_NODE_TAP].rx_overrun, delivered_all);
    CHECK_EQ(world.tap.frames, st[FAULT_NODE_TAP].rx);
    CHECK_EQ(st[FAULT_NODE_TAP].rx_overrun, 0);
    /* the firmware's node hears the drivers' frames */
    uint32_t delivered_fw = tx[1] - hits_drop[1] + hits_dup[1] - pending[1];
    CHECK_EQ(st[FAULT_NODE_FW].rx + st[FAULT_NODE_FW].rx_overrun, delivered_fw);
    CHECK_EQ(st[FAULT_NODE_FW].rx_overrun, 0);
    const dr_app_counters_t *c = &world.app->cnt;
    CHECK_EQ(c->can_rx + hal_bus_pending(b, FAULT_NODE_FW), st[FAULT_NODE_FW].rx);
    uint32_t rejected = c->rej_dlc + c->rej_nan + c->rej_inf + c->rej_range + c->rej_kind +
                        c->rej_other;
    CHECK_EQ(rejected + c->drv_unknown_states, b->injected[HAL_BUS_CORRUPT]);
    CHECK_EQ(c->rej_range + c->drv_unknown_states, b->injected[HAL_BUS_CORRUPT]);
    CHECK_EQ(c->can_err_frames, 0);
    CHECK_EQ(c->can_tx_fail, 0);
    CHECK_EQ(c->can_tx, st[FAULT_NODE_FW].tx);
    /* fixations: made = lost + refused by the full queue + polled by the firmware (+ queued) */
    CHECK_EQ(world.fix_made, world.fix_lost + world.fix_dropped + world.fixq->polled +
                                 hal_fixq_pending(world.fixq));
    CHECK_EQ(world.fix_dropped, 0);
    CHECK_EQ(c->fix_accepted + c->fix_ignored + c->fix_rejected, world.fixq->polled);
    if (f->fix_loss_q16) {
        double p = f->fix_loss_q16 / 65536.0, n = world.fix_made;
        CHECK(world.fix_lost > 0 && fabs(world.fix_lost - n * p) <= 5 * sqrt(n * p * (1 - p)) + 1);
    } else {
        CHECK_EQ(world.fix_lost, 0);
    }
    printf("%s: fixations made %u, lost %u, taken by the firmware %u (accepted %u, ignored %u, "
           "rejected %u)\n",
           f->name, world.fix_made, world.fix_lost, world.fixq->polled, c->fix_accepted,
           c->fix_ignored, c->fix_rejected);
    printf("%s: sent %u + %u frames; dropped %u, delayed %u, duplicated %u, corrupted %u; "
           "tap heard %u; firmware took %u, rejected %u (range %u)\n",
           f->name, tx[0], tx[1], b->injected[HAL_BUS_DROP], b->injected[HAL_BUS_DELAY],
           b->injected[HAL_BUS_DUP], b->injected[HAL_BUS_CORRUPT], world.tap.frames, c->can_rx,
           rejected, c->rej_range);
}

static void check_torques(const char *name)
{
    const fault_tap_t *t = &world.tap;
    printf("%s: %u torque commands on the wire, %u outside the limits; largest |torque| %.3f, "
           "%.3f N m (limits %.3f, %.3f)\n",
           name, t->torque_frames, t->torque_bad, t->torque_max_seen[0], t->torque_max_seen[1],
           world.cfg.safety.torque_max[0] / 65536.0, world.cfg.safety.torque_max[1] / 65536.0);
    for (int j = 0; j < DR_N_JOINTS; j++) {
        const sim_drv_t *d = &world.world->drv.drv[j];
        printf("%s: driver %u: state %u, control mode %u, error 0x%x, torque commands %u, "
               "rejected %u, watchdog trips %u; firmware axis: state %u, heartbeats %u\n",
               name, (unsigned)d->cfg.node, (unsigned)d->axis_state, (unsigned)d->control_mode,
               (unsigned)d->axis_error, d->stats.torque_cmds, d->stats.rejected,
               d->stats.watchdog_trips, (unsigned)world.app->axis[j].state,
               world.app->axis[j].heartbeats);
    }
    CHECK(t->torque_frames > 1000u);
    CHECK_EQ(t->torque_bad, 0);
    CHECK_EQ(world.safe_entries, 0);
    CHECK_EQ(world.app->core.faults, 0);
    for (int j = 0; j < DR_N_JOINTS; j++) {
        CHECK_EQ(world.app->axis[j].hb_lost, 0);
        CHECK_EQ(world.app->axis[j].error_faults, 0);
    }
}

/* mean over seeds 1..n_seeds of the error after training; every run's torques and counters
 * checked. 0 or -1. */
static int run_seeds(const fault_t *f, int n_seeds, int trials, int reaches, double *mean)
{
    double sum = 0.0;
    for (int k = 1; k <= n_seeds; k++) {
        double err = NAN;
        int rc = run(f, (uint32_t)k, trials, reaches, &err);
        CHECK_EQ(rc, 0);
        fault_world_settle(&world, 20);
        check_torques(f->name);
        check_counters(f);
        fault_world_free(&world);
        if (rc != 0)
            return -1;
        printf("%s: seed %d: after %d trials the error is %.2f mm (%d reaches)\n", f->name, k,
               trials, err, 3 * reaches);
        sum += err;
    }
    *mean = sum / n_seeds;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s none|drop1|drop10|delay5ms|dup|corrupt|fixloss10 BASELINE_FILE "
                        "[TRIALS [REACHES [SEEDS]]]\n", argv[0]);
        return 2;
    }
    int trials = argc > 3 ? atoi(argv[3]) : 134;
    int reaches = argc > 4 ? atoi(argv[4]) : 10;
    int n_seeds = argc > 5 ? atoi(argv[5]) : 6;
    if (trials < 1 || reaches < 1 || n_seeds < 1) {
        fprintf(stderr, "%s: TRIALS, REACHES and SEEDS must be positive\n", argv[0]);
        return 2;
    }
    fault_t f, none;
    sim_plant_t p;
    sim_plant_default(&p);
    if (make_fault(&f, argv[1], (uint8_t)p.node_id[1]) != 0) {
        fprintf(stderr, "%s: unknown fault '%s'\n", argv[0], argv[1]);
        return 2;
    }
    make_fault(&none, "none", 0);

    double base = NAN;
    if (strcmp(f.name, "none") != 0) {
        FILE *bf = fopen(argv[2], "r");
        int bt = 0, br = 0, bs = 0;
        if (bf && fscanf(bf, "%d %d %d %lf", &bt, &br, &bs, &base) == 4 && bt == trials &&
            br == reaches && bs == n_seeds)
            printf("%s: fault-free error %.2f mm (from %s)\n", f.name, base, argv[2]);
        else
            base = NAN;
        if (bf)
            fclose(bf);
    }
    if (isnan(base)) {
        CHECK_EQ(run_seeds(&none, n_seeds, trials, reaches, &base), 0);
        printf("none: after %d trials the error is %.2f mm (mean of %d seeds)\n", trials, base,
               n_seeds);
        if (strcmp(f.name, "none") == 0) {
            FILE *bf = fopen(argv[2], "w");
            CHECK(bf != NULL);
            if (bf) {
                fprintf(bf, "%d %d %d %.6f\n", trials, reaches, n_seeds, base);
                fclose(bf);
            }
            return dr_test_end();
        }
    }
    double err = NAN;
    int rc = run_seeds(&f, n_seeds, trials, reaches, &err);
    CHECK_EQ(rc, 0);
    printf("%s: after %d trials the error is %.2f mm, fault-free %.2f mm (means of %d seeds; "
           "ratio %.2f, limit 1.5)\n",
           f.name, trials, err, base, n_seeds, err / base);
    CHECK(rc == 0 && err <= 1.5 * base);
    return dr_test_end();
}
