/* tlmq.h: hal/inproc's telemetry sink: a hal_tlm_t that records what the firmware publishes.
 * Gaze requests, trials and map cells go into FIFOs (pop them; when a FIFO is full the oldest
 * entry is overwritten and counted in `overwritten`); the last status is kept with a count.
 * Optional callbacks are called at publish time (the simulated head reacts to gaze requests
 * there; the experiment logs trials). Any callback may be NULL. */
#ifndef HAL_INPROC_TLMQ_H
#define HAL_INPROC_TLMQ_H

#include <stdint.h>

#include "hal/telemetry.h"

#define HAL_TLMQ_GAZE_LEN 64u
#define HAL_TLMQ_TRIAL_LEN 256u
#define HAL_TLMQ_CELL_LEN 256u

typedef struct {
    uint8_t look_at; /* hal_gaze_kind_t */
    uint32_t seq;
} hal_tlmq_gaze_t;

typedef struct {
    void (*on_gaze)(void *user, uint8_t look_at, uint32_t seq);
    void (*on_status)(void *user, const hal_arm_status_t *s);
    void (*on_trial)(void *user, const hal_trial_t *t);
    void (*on_cell)(void *user, const hal_map_cell_t *c);
    void *user;
} hal_tlmq_callbacks_t;

typedef struct {
    hal_tlmq_gaze_t gaze[HAL_TLMQ_GAZE_LEN];
    unsigned gaze_head, gaze_count;
    hal_trial_t trials[HAL_TLMQ_TRIAL_LEN];
    unsigned trial_head, trial_count;
    hal_map_cell_t cells[HAL_TLMQ_CELL_LEN];
    unsigned cell_head, cell_count;
    hal_arm_status_t last_status;
    uint32_t n_gaze, n_status, n_trials, n_cells; /* published, total */
    uint32_t overwritten;
    hal_tlmq_callbacks_t cb;
    hal_tlm_t tlm; /* ops + ctx = this object */
} hal_tlmq_t;

/* Empty sink with optional callbacks (cb may be NULL); returns &q->tlm. */
hal_tlm_t *hal_tlmq_init(hal_tlmq_t *q, const hal_tlmq_callbacks_t *cb);
/* Pop the oldest gaze request: 1 got, 0 none. */
int hal_tlmq_pop_gaze(hal_tlmq_t *q, hal_tlmq_gaze_t *out);
/* Pop the oldest trial: 1 got, 0 none. */
int hal_tlmq_pop_trial(hal_tlmq_t *q, hal_trial_t *out);
/* Pop the oldest map cell: 1 got, 0 none. */
int hal_tlmq_pop_cell(hal_tlmq_t *q, hal_map_cell_t *out);

#endif
