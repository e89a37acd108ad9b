/* test_exp_book.c: tools/experiment/exp_book.c, a backend's bookkeeping of one scenario: a
 * measured reach goes into the record of the trial that ends it (and only that one), trials
 * without a reach get target -1, updates are counted, a TARGET request the world cannot serve
 * ends an evaluation at once and a training run only after n updates, training asks for more
 * targets only while the firmware rests, records come out oldest first and an overflow is
 * counted. */
#include <string.h>

#include "firmware/core.h"
#include "hal/telemetry.h"
#include "tests/testlib.h"
#include "tools/experiment/exp_book.h"

static sim_reach_t reach(int target, double err)
{
    sim_reach_t r;
    memset(&r, 0, sizeof r);
    r.target_index = target;
    r.target_mm[0] = 300.0;
    r.target_mm[1] = 150.0 + target;
    r.hand_mm[0] = 300.0 + err;
    r.hand_mm[1] = 150.0 + target;
    r.error_mm = err;
    return r;
}

int main(void)
{
    static sim_world_t w; /* only its scenario's done flag is read */
    exp_book_t b;
    memset(&b, 0, sizeof b);
    exp_rec_t rec;

    /* evaluation: the reach's target index is kept */
    exp_book_start(&b, EXP_SC_EVAL, 3);
    sim_reach_t r = reach(2, 7.5);
    exp_book_reach(&b, &r);
    exp_book_trial(&b, 1, 0);
    exp_book_trial(&b, 0, 0); /* no reach measured in this one */
    CHECK_EQ(exp_book_poll(&b, &rec), 1);
    CHECK_EQ(rec.target, 2);
    CHECK_EQ(rec.measured, 1);
    CHECK_EQ(rec.settled, 1);
    CHECK(rec.error_mm == 7.5 && rec.hand_mm[0] == 307.5 && rec.target_mm[1] == 152.0);
    CHECK_EQ(exp_book_poll(&b, &rec), 1);
    CHECK_EQ(rec.measured, 0);
    CHECK_EQ(rec.target, -1);
    CHECK_EQ(rec.settled, 0);
    CHECK_EQ(exp_book_poll(&b, &rec), 0);
    /* a TARGET request the world served, a HAND one, then one it could not serve */
    w.scen.done = 1;
    exp_book_gaze(&b, &w, HAL_GAZE_TARGET, 1);
    CHECK_EQ(b.done, 0);
    exp_book_gaze(&b, &w, HAL_GAZE_HAND, 0);
    CHECK_EQ(b.done, 0);
    exp_book_gaze(&b, &w, HAL_GAZE_TARGET, 0);
    CHECK_EQ(b.done, 1);

    /* training: target -1, updates counted, done only after n updates */
    exp_book_start(&b, EXP_SC_TRAIN, 2);
    CHECK_EQ(b.done, 0);
    CHECK_EQ(b.n_recs, 0);
    r = reach(1, 3.0);
    exp_book_reach(&b, &r);
    exp_book_trial(&b, 1, 1);
    CHECK_EQ(b.n_updates, 1);
    CHECK_EQ(exp_book_poll(&b, &rec), 1);
    CHECK_EQ(rec.target, -1);
    CHECK_EQ(rec.updated, 1);
    w.scen.done = 1;
    CHECK_EQ(exp_book_train_more(&b, &w, DR_PHASE_REST), 1);
    CHECK_EQ(exp_book_train_more(&b, &w, DR_PHASE_REACH), 0); /* not while it reaches */
    w.scen.done = 0;
    CHECK_EQ(exp_book_train_more(&b, &w, DR_PHASE_REST), 0); /* targets left */
    w.scen.done = 1;
    exp_book_gaze(&b, &w, HAL_GAZE_TARGET, 0);
    CHECK_EQ(b.done, 0); /* one update short */
    exp_book_trial(&b, 1, 1);
    CHECK_EQ(exp_book_train_more(&b, &w, DR_PHASE_REST), 0);
    exp_book_gaze(&b, &w, HAL_GAZE_TARGET, 0);
    CHECK_EQ(b.done, 1);

    /* overflow: the oldest EXP_BOOK_MAX_RECS stay, the rest are counted */
    exp_book_start(&b, EXP_SC_EVAL, 30);
    uint32_t lost0 = b.lost_recs;
    for (int i = 0; i < EXP_BOOK_MAX_RECS + 3; i++) {
        r = reach(i % 3, (double)i);
        exp_book_reach(&b, &r);
        exp_book_trial(&b, 1, 0);
    }
    CHECK_EQ(b.lost_recs - lost0, 3u);
    for (int i = 0; i < EXP_BOOK_MAX_RECS; i++) {
        CHECK_EQ(exp_book_poll(&b, &rec), 1);
        CHECK(rec.error_mm == (double)i);
    }
    CHECK_EQ(exp_book_poll(&b, &rec), 0);
    return dr_test_end();
}
