/* exp_learner.c: a learner's settings into the firmware's configuration (exp_learner.h). */
#include "common/fixed_host.h"
#include "tools/experiment/exp_learner.h"

void exp_apply_learner(dr_core_cfg_t *cfg, const exp_learner_t *l)
{
    cfg->map.n_pan = (uint16_t)l->grid_pan;
    cfg->map.n_tilt = (uint16_t)l->grid_tilt;
    cfg->map.readout = (uint8_t)(l->readout == EXP_READOUT_NEAREST    ? DR_READOUT_NEAREST
                                 : l->readout == EXP_READOUT_BILINEAR ? DR_READOUT_BILINEAR
                                                                      : DR_READOUT_LOCAL_LINEAR);
    cfg->map.lr_floor = dr_q16_of_double(l->lr_floor);
    cfg->map.spread_gain = dr_q16_of_double(l->spread_gain);
    cfg->map.spread_sigma = dr_q16_of_double(l->spread_sigma);
    cfg->learn.noise_amp = dr_q16_of_double(l->noise);
    dr_learn_adapt_cfg_on(&cfg->learn.adapt, &cfg->field); /* the fitted field */
    cfg->learn.adapt.ratio = l->adapt ? dr_q16_of_double(l->adapt_ratio) : 0;
    cfg->learn.adapt.thresh = dr_q16_of_double(l->adapt_thresh);
    cfg->learn.adapt.clip = dr_q16_of_double(l->adapt_clip);
    cfg->learn.adapt.boost_lr = dr_q16_of_double(l->adapt_boost);
    cfg->learn.adapt.boost_gain = dr_q16_of_double(l->adapt_boost);
    cfg->learn.adapt.boost_sigma = dr_q16_of_double(l->adapt_sigma);
    cfg->learn.adapt.warmup = (uint16_t)l->adapt_warmup;
    cfg->learn.adapt.decay_shift = (uint8_t)l->adapt_decay;
    cfg->learn.adapt.boost_radius = (uint8_t)l->adapt_radius;
    cfg->learn.adapt.sub_max = (uint8_t)l->adapt_sub;
    cfg->learn.adapt.sub_dist = dr_q16_of_double(l->adapt_sub_dist);
    cfg->learn.adapt.sub_min = dr_q16_of_double(l->adapt_sub_min);
    cfg->learn.adapt.sub_decay = (uint8_t)l->adapt_sub_decay;
}
