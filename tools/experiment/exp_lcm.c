/* exp_lcm.c: the in-process experiment on LCM (exp_lcm.h). */
#include "tools/experiment/exp_lcm.h"

#include <stdio.h>
#include <string.h>

#include "devreach_sim_truth_t.h"
#include "hal/linux/lcm_port.h"
#include "sim/lcm_conv.h"

#define WORLD_GAP_US 1000000 /* between one world's last utime and the next world's 0 s */

static void count(exp_lcm_t *p, exp_lcm_ch_t ch, int rc, int64_t utime)
{
    if (rc == 0)
        p->published[ch]++;
    else
        p->failed++;
    if (utime > p->last_us)
        p->last_us = utime;
}

static int64_t now_utime(const exp_lcm_t *p)
{
    return p->base_us + p->sim_us;
}

int exp_lcm_open(exp_lcm_t *p, const char *url)
{
    memset(p, 0, sizeof *p);
    p->truth_period_us = EXP_LCM_TRUTH_PERIOD_US;
    p->lcm = lcm_create(url);
    if (!p->lcm) {
        fprintf(stderr, "devreach-experiment: --lcm: cannot open LCM at '%s' (see LCM's "
                        "message above; udpm needs a multicast route, e.g. on lo)\n",
                url);
        return -1;
    }
    p->last_us = -WORLD_GAP_US;
    exp_lcm_world_start(p);
    return 0;
}

void exp_lcm_close(exp_lcm_t *p)
{
    if (p->lcm)
        lcm_destroy(p->lcm);
    p->lcm = NULL;
}

void exp_lcm_world_start(exp_lcm_t *p)
{
    p->base_us = p->last_us + WORLD_GAP_US;
    p->sim_us = 0;
    p->sim_raw = 0;
    p->next_truth_us = 0;
}

void exp_lcm_set_time(exp_lcm_t *p, dr_us_t sim_us)
{
    /* dr_us_t wraps after 71.6 min: count the step forward modulo 2^32 */
    p->sim_us += (int64_t)(uint32_t)(sim_us - p->sim_raw);
    p->sim_raw = sim_us;
}

/* A simulated time t (dr_us_t, near the current step's: before or after) as a utime. */
static int64_t utime_of(const exp_lcm_t *p, dr_us_t t)
{
    return now_utime(p) + (int64_t)(int32_t)(t - p->sim_raw);
}

static int tee_gaze(void *ctx, uint8_t look_at, uint32_t seq)
{
    exp_lcm_tee_t *t = ctx;
    int64_t ut = now_utime(t->pub);
    devreach_gaze_request_t m = {ut, (int32_t)seq, (int8_t)look_at};
    count(t->pub, EXP_LCM_GAZE, devreach_gaze_request_t_publish(t->pub->lcm, HAL_LCM_CH_GAZE, &m),
          ut);
    return hal_tlm_gaze_request(t->inner, look_at, seq);
}

static int tee_status(void *ctx, const hal_arm_status_t *s)
{
    exp_lcm_tee_t *t = ctx;
    int64_t ut = utime_of(t->pub, s->t_us);
    devreach_arm_status_t m;
    hal_lcm_status_to_msg(&m, s, ut);
    count(t->pub, EXP_LCM_STATUS, devreach_arm_status_t_publish(t->pub->lcm, HAL_LCM_CH_STATUS, &m),
          ut);
    return hal_tlm_arm_status(t->inner, s);
}

static int tee_trial(void *ctx, const hal_trial_t *r)
{
    exp_lcm_tee_t *t = ctx;
    int64_t ut = utime_of(t->pub, r->t_us);
    devreach_trial_t m;
    hal_lcm_trial_to_msg(&m, r, ut);
    count(t->pub, EXP_LCM_TRIAL, devreach_trial_t_publish(t->pub->lcm, HAL_LCM_CH_TRIAL, &m), ut);
    return hal_tlm_trial(t->inner, r);
}

static int tee_cell(void *ctx, const hal_map_cell_t *c)
{
    exp_lcm_tee_t *t = ctx;
    int64_t ut = now_utime(t->pub);
    devreach_map_cell_t m;
    hal_lcm_cell_to_msg(&m, c, ut);
    count(t->pub, EXP_LCM_MAP_CELL,
          devreach_map_cell_t_publish(t->pub->lcm, HAL_LCM_CH_MAP_CELL, &m), ut);
    return hal_tlm_map_cell(t->inner, c);
}

static const hal_tlm_ops_t g_tee_ops = {
    .gaze_request = tee_gaze,
    .arm_status = tee_status,
    .trial = tee_trial,
    .map_cell = tee_cell,
};

hal_tlm_t *exp_lcm_tee_init(exp_lcm_tee_t *t, hal_tlm_t *inner, exp_lcm_t *p)
{
    t->tlm.ops = &g_tee_ops;
    t->tlm.ctx = t;
    t->inner = inner;
    t->pub = p;
    return &t->tlm;
}

void exp_lcm_fixation(exp_lcm_t *p, const hal_fixation_t *f)
{
    devreach_fixation_t m;
    hal_lcm_fixation_to_msg(&m, f);
    m.utime = utime_of(p, f->t_us);
    count(p, EXP_LCM_FIXATION, devreach_fixation_t_publish(p->lcm, HAL_LCM_CH_FIXATION, &m),
          m.utime);
}

int exp_lcm_truth_due(const exp_lcm_t *p)
{
    return p->sim_us >= p->next_truth_us;
}

void exp_lcm_truth(exp_lcm_t *p, const sim_truth_t *t)
{
    devreach_sim_truth_t m;
    sim_lcm_truth(&m, t, utime_of(p, t->t_us));
    count(p, EXP_LCM_SIM_TRUTH, devreach_sim_truth_t_publish(p->lcm, "DEVREACH_SIM_TRUTH", &m),
          m.utime);
    p->next_truth_us = p->sim_us + p->truth_period_us;
}

uint32_t exp_lcm_total(const exp_lcm_t *p)
{
    uint32_t n = 0;
    for (int k = 0; k < EXP_LCM_N_CHANNELS; k++)
        n += p->published[k];
    return n;
}
