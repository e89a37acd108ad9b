/* lcm_conv.h: the simulator's records as devreach LCM messages (prefix sim_lcm_): the one
 * packer of DEVREACH_SIM_TRUTH (devreach-sim and the experiment's --lcm both publish with it)
 * and of the head's DEVREACH_FIXATION in doubles. Library dr_sim_lcm (dr_sim + dr_lcmtypes). */
#ifndef SIM_LCM_CONV_H
#define SIM_LCM_CONV_H

#include <stdint.h>

#include "devreach_fixation_t.h"
#include "devreach_sim_truth_t.h"
#include "sim/truth.h"
#include "sim/world.h"

/* The ground-truth sample t as a DEVREACH_SIM_TRUTH message stamped utime (us). */
void sim_lcm_truth(devreach_sim_truth_t *m, const sim_truth_t *t, int64_t utime);

/* The head's fixation f as a DEVREACH_FIXATION message stamped utime (us), angles and
 * confidence as doubles (no fixed-point rounding on the way). */
void sim_lcm_fixation(devreach_fixation_t *m, const sim_fixation_t *f, int64_t utime);

#endif
