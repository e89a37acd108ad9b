/* exp_book.h: a backend's bookkeeping of one scenario (prefix exp_book_), the same for the
 * in-process loop (exp_stack.c) and the two processes (exp_can.c): the world's measured reach
 * is kept until the firmware's trial that ends it, each trial becomes a record for the
 * protocol driver (exp_backend_t.poll), and the scenario is done when the world has nothing
 * left to show (training: when the map was updated n times). */
#ifndef EXP_BOOK_H
#define EXP_BOOK_H

#include <stdint.h>

#include "sim/world.h"
#include "tools/experiment/exp_backend.h"

#define EXP_BOOK_MAX_RECS 16 /* trial records waiting for the driver's poll */

typedef struct {
    exp_sc_t sc;
    int n_goal;       /* trials (training: map updates) the scenario wants */
    int n_updates;    /* trials that updated the map so far */
    int done;
    exp_rec_t cur;    /* the reach measured in the trial under way (cur.measured) */
    exp_rec_t recs[EXP_BOOK_MAX_RECS];
    int n_recs;
    uint32_t lost_recs; /* records dropped: the driver polled too seldom */
} exp_book_t;

/* A new scenario sc of n trials: nothing recorded, not done. */
void exp_book_start(exp_book_t *b, exp_sc_t sc, int n);
/* The world measured a reach (evaluation: which target; otherwise target -1). */
void exp_book_reach(exp_book_t *b, const sim_reach_t *r);
/* The firmware ended a trial: its record (the reach measured in it, or none), and the update
 * count. */
void exp_book_trial(exp_book_t *b, int settled, int updated);
/* The world acted (acted 1) or not on the firmware's gaze request look_at: a TARGET request
 * the world has no target for ends the scenario (training: once n updates are made). */
void exp_book_gaze(exp_book_t *b, const sim_world_t *w, uint8_t look_at, int acted);
/* Training: the world's targets ran out before n updates (some trials saw no hand) while the
 * firmware rests: how many more targets to present, else 0. */
int exp_book_train_more(const exp_book_t *b, const sim_world_t *w, uint8_t phase);
/* The oldest record into *rec: 1, or 0 when there is none. */
int exp_book_poll(exp_book_t *b, exp_rec_t *rec);

#endif
