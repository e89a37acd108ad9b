/* exp_learner.h: a learner of the experiment (exp_learner_t: grid, read-out, rate floor, noise,
 * spreading; exp_cfg.c parses it) applied to the firmware's configuration. */
#ifndef EXP_LEARNER_H
#define EXP_LEARNER_H

#include "firmware/core.h"
#include "tools/experiment/exp.h"

/* Apply the learner's settings (grid, read-out, floor, noise, spreading) to cfg. */
void exp_apply_learner(dr_core_cfg_t *cfg, const exp_learner_t *l);

#endif
