/* exp_stack.c: the full-stack backend (dr_app on hal/inproc + dr_sim's world). */
#include "tools/experiment/exp_backend.h"

int exp_stack_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                     uint32_t seed)
{
    (void)be;
    (void)p;
    (void)cfg;
    (void)seed;
    fprintf(stderr, "devreach-experiment: the full-stack world (dr_app + dr_sim) is not built "
                    "yet; use --direct\n");
    return -1;
}
