/* exp_book.c: a backend's bookkeeping of one scenario (see exp_book.h). */
#include "tools/experiment/exp_book.h"

#include <string.h>

#include "firmware/core.h"
#include "hal/telemetry.h"

void exp_book_start(exp_book_t *b, exp_sc_t sc, int n)
{
    b->sc = sc;
    b->n_goal = n;
    b->n_updates = 0;
    b->done = 0;
    b->n_recs = 0;
    b->cur.measured = 0;
}

void exp_book_reach(exp_book_t *b, const sim_reach_t *r)
{
    memset(&b->cur, 0, sizeof b->cur);
    b->cur.target = b->sc == EXP_SC_EVAL ? r->target_index : -1;
    b->cur.target_mm[0] = r->target_mm[0];
    b->cur.target_mm[1] = r->target_mm[1];
    b->cur.hand_mm[0] = r->hand_mm[0];
    b->cur.hand_mm[1] = r->hand_mm[1];
    b->cur.error_mm = r->error_mm;
    b->cur.measured = 1;
}

void exp_book_trial(exp_book_t *b, int settled, int updated)
{
    exp_rec_t r = b->cur;
    if (!r.measured) {
        memset(&r, 0, sizeof r);
        r.target = -1;
    }
    r.settled = settled;
    r.updated = updated;
    if (b->n_recs < EXP_BOOK_MAX_RECS)
        b->recs[b->n_recs++] = r;
    else
        b->lost_recs++;
    if (updated)
        b->n_updates++;
    b->cur.measured = 0;
}

void exp_book_gaze(exp_book_t *b, const sim_world_t *w, uint8_t look_at, int acted)
{
    if (!acted && look_at == HAL_GAZE_TARGET && sim_world_done(w))
        b->done = b->sc != EXP_SC_TRAIN || b->n_updates >= b->n_goal;
}

int exp_book_train_more(const exp_book_t *b, const sim_world_t *w, uint8_t phase)
{
    if (b->sc == EXP_SC_TRAIN && sim_world_done(w) && b->n_updates < b->n_goal &&
        phase == DR_PHASE_REST)
        return b->n_goal - b->n_updates;
    return 0;
}

int exp_book_poll(exp_book_t *b, exp_rec_t *rec)
{
    if (b->n_recs == 0)
        return 0;
    *rec = b->recs[0];
    memmove(&b->recs[0], &b->recs[1], sizeof b->recs[0] * (size_t)(b->n_recs - 1));
    b->n_recs--;
    return 1;
}
