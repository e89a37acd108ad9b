/* exp_headnode.c: the experiment with devreach-head in the loop (exp_headnode.h). */
#include <fcntl.h>
#include <lcm/lcm.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_head_state_t.h"
#include "devreach_image_t.h"
#include "sim/render.h"
#include "sim/rng.h"
#include "sim/world.h"
#include "tools/experiment/exp_headnode.h"
#include "tools/experiment/exp_lcm.h"
#include "tools/experiment/exp_stack.h"
#include "tools/head/head_lcm_c.h"

#define ACK_RESEND_MS 2000  /* udpm: an unanswered image is sent again after this */
#define ACK_GIVE_UP_MS 60000

typedef struct {
    exp_headnode_cfg_t cfg;
    exp_stack_t *s;
    exp_backend_t inner;          /* the stack's own backend */
    exp_lcm_t *mon;               /* --lcm monitor (NULL: none) */
    lcm_t *lcm;                   /* the node's LCM */
    dr_head_lcm_node_t *node;     /* in-process node (memq) */
    pid_t child;                  /* devreach-head (udpm), -1 none */
    sim_render_intr_t intr;
    sim_render_light_t light;
    sim_rng_t rng;
    uint8_t *rgb;                 /* RGB24, width x 3 per row */
    size_t stride;
    uint32_t period_us;
    dr_us_t next_frame_us;
    int32_t img_seq;
    /* the node's last head state */
    double pan, tilt;             /* rad */
    int mode;                     /* sim_head_mode_t */
    int64_t acked_utime;          /* utime of its last state, -1 none */
    int watching;                 /* after a TARGET fixation, until the next request */
    int fault;                    /* the node failed: the step returns -1 */
    int32_t gaze_seq;
    unsigned long frames, fixations, resends;
    int track;                     /* the current scenario tracks */
} hn_t;

static int drop_world_fixation(void *user, const hal_fixation_t *f)
{
    (void)user;
    (void)f;
    return 0; /* the world's own (ideal) head is not the one in the loop */
}

static void on_fix_msg(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    hn_t *h = (hn_t *)user;
    devreach_fixation_t m;
    if (devreach_fixation_t_decode(rbuf->data, 0, (int)rbuf->data_size, &m) < 0)
        return;
    sim_fixation_t f;
    f.t_us = m.utime > 0 ? (dr_us_t)m.utime : 0;
    f.seq = (uint32_t)m.seq;
    f.kind = m.kind;
    f.pan_rad = m.pan_rad;
    f.tilt_rad = m.tilt_rad;
    f.confidence = m.confidence;
    hal_fixation_t hf;
    sim_fixation_to_hal(&hf, &f);
    if (h->mon)
        exp_lcm_fixation(h->mon, &hf);
    hal_fixq_push(exp_stack_fixq(h->s), &hf);
    h->fixations++;
    h->watching = m.kind == 0;
}

static void on_state_msg(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    (void)channel;
    hn_t *h = (hn_t *)user;
    devreach_head_state_t m;
    if (devreach_head_state_t_decode(rbuf->data, 0, (int)rbuf->data_size, &m) < 0)
        return;
    if (isfinite(m.pan_rad) && isfinite(m.tilt_rad)) {
        h->pan = m.pan_rad;
        h->tilt = m.tilt_rad;
    }
    h->mode = m.mode;
    h->acked_utime = m.utime;
}

static double mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

/* Dispatch whatever is queued on the node's LCM (memq: the node's handlers run here). */
static void drain(hn_t *h)
{
    while (lcm_handle_timeout(h->lcm, 0) > 0) {
    }
}

/* Render the world's scene from the node's head pose at now_us, publish it, and wait for the
 * node's state of that frame. */
static void frame(hn_t *h, dr_us_t now_us)
{
    if (h->fault)
        return;
    sim_world_t *w = exp_stack_world(h->s);
    sim_truth_t t;
    sim_world_truth(w, &t);
    int has_target = isfinite(t.target_mm[0]) && isfinite(t.target_mm[1]);
    sim_render_scene_t sc;
    sim_render_scene_from_plant(&sc, &w->plant, t.q_rad, has_target ? t.target_mm : NULL);
    sim_render(h->rgb, h->stride, NULL, &h->intr, &h->light, &sc, w->plant.head_mm,
               h->pan, h->tilt, &h->rng);
    devreach_image_t m;
    memset(&m, 0, sizeof m);
    m.utime = (int64_t)now_us;
    m.seq = ++h->img_seq;
    m.width = h->intr.width;
    m.height = h->intr.height;
    m.stride = (int32_t)h->stride;
    m.pixel_format = DEVREACH_IMAGE_T_RGB24;
    m.fx = h->intr.fx, m.fy = h->intr.fy, m.cx = h->intr.cx, m.cy = h->intr.cy;
    m.pan_rad = h->pan, m.tilt_rad = h->tilt;
    m.size = (int32_t)(h->stride * (size_t)h->intr.height);
    m.data = h->rgb;
    devreach_image_t_publish(h->lcm, "DEVREACH_IMAGE", &m);
    h->frames++;
    if (h->node) { /* in-process: decode, run, dispatch the answers */
        drain(h);
        dr_head_lcm_node_run_pending(h->node);
        drain(h);
        if (h->acked_utime != m.utime) {
            char line[512];
            dr_head_lcm_node_stats(h->node, line, sizeof line);
            fprintf(stderr, "\ndevreach-experiment: --head node: the node did not answer "
                            "frame %d (its counters: %s)\n",
                    m.seq, line);
            h->fault = 1;
        }
        return;
    }
    double t0 = mono_ms(), t_sent = t0;
    while (h->acked_utime != m.utime) {
        lcm_handle_timeout(h->lcm, 200);
        double now = mono_ms();
        if (h->child > 0 && waitpid(h->child, NULL, WNOHANG) == h->child) {
            fprintf(stderr, "\ndevreach-experiment: --head node: devreach-head exited\n");
            h->child = -1;
            h->fault = 1;
            return;
        }
        if (now - t0 > ACK_GIVE_UP_MS) {
            fprintf(stderr,
                    "\ndevreach-experiment: --head node: no answer from devreach-head on %s in "
                    "%d s\n",
                    h->cfg.url, ACK_GIVE_UP_MS / 1000);
            h->fault = 1;
            return;
        }
        if (now - t_sent > ACK_RESEND_MS) {
            devreach_image_t_publish(h->lcm, "DEVREACH_IMAGE", &m);
            h->resends++;
            t_sent = now;
        }
    }
}

static void on_gaze_hook(void *user, uint8_t look_at)
{
    hn_t *h = (hn_t *)user;
    dr_us_t now = exp_stack_now_us(h->s);
    /* a frame first: the node takes a request at its last frame's time */
    if (h->acked_utime != (int64_t)now)
        frame(h, now);
    devreach_gaze_request_t g;
    g.utime = (int64_t)now;
    g.seq = ++h->gaze_seq;
    g.look_at = (int8_t)look_at;
    devreach_gaze_request_t_publish(h->lcm, "DEVREACH_GAZE", &g);
    if (h->node)
        drain(h);
    h->watching = 0;
    h->mode = 1; /* looking until the node's next state says otherwise */
    h->next_frame_us = now + h->period_us;
}

static void after_step_hook(void *user)
{
    hn_t *h = (hn_t *)user;
    dr_us_t now = exp_stack_now_us(h->s);
    if (now < h->next_frame_us)
        return;
    h->next_frame_us += h->period_us;
    if (h->next_frame_us <= now)
        h->next_frame_us = now + h->period_us;
    if (h->mode != 0 || h->watching || h->track)
        frame(h, now);
}

/* ---- the backend around the stack's ---- */

static int hn_start(void *ctx, exp_sc_t sc, int n)
{
    hn_t *h = (hn_t *)ctx;
    h->track = sc == EXP_SC_TRACK;
    if (h->node)
        dr_head_lcm_node_set_track(h->node, h->track);
    else if (h->track)
        fprintf(stderr,
                "devreach-experiment: --head node on %s: the child node does not track (run "
                "the tracking scenario in-process, memq://)\n",
                h->cfg.url);
    return h->inner.start(h->inner.ctx, sc, n);
}

static int hn_step(void *ctx)
{
    hn_t *h = (hn_t *)ctx;
    int r = h->inner.step(h->inner.ctx);
    return h->fault ? -1 : r;
}

static int hn_poll(void *ctx, exp_rec_t *r)
{
    hn_t *h = (hn_t *)ctx;
    return h->inner.poll(h->inner.ctx, r);
}

static dr_core_t *hn_core(void *ctx)
{
    hn_t *h = (hn_t *)ctx;
    return h->inner.core(h->inner.ctx);
}

static const dr_core_cfg_t *hn_cfg(void *ctx)
{
    hn_t *h = (hn_t *)ctx;
    return h->inner.cfg(h->inner.ctx);
}

static void hn_sample(void *ctx, exp_sample_t *s)
{
    hn_t *h = (hn_t *)ctx;
    h->inner.sample(h->inner.ctx, s);
}

static int hn_change_body(void *ctx, const exp_change_t *c)
{
    hn_t *h = (hn_t *)ctx;
    return h->inner.change_body(h->inner.ctx, c);
}

static double hn_time(void *ctx)
{
    hn_t *h = (hn_t *)ctx;
    return h->inner.sim_time(h->inner.ctx);
}

static void hn_free(hn_t *h)
{
    if (h->child > 0) {
        kill(h->child, SIGTERM);
        waitpid(h->child, NULL, 0);
    }
    if (h->lcm)
        lcm_destroy(h->lcm);
    dr_head_lcm_node_free(h->node);
    free(h->rgb);
    free(h);
}

static void hn_destroy(void *ctx)
{
    hn_t *h = (hn_t *)ctx;
    if (!h->cfg.quiet)
        fprintf(stderr,
                "\ndevreach-experiment: devreach-head in the loop (%s): %lu frames, %lu "
                "fixations, %lu images sent again\n",
                h->cfg.url, h->frames, h->fixations, h->resends);
    h->inner.destroy(h->inner.ctx);
    hn_free(h);
}

static int spawn_child(hn_t *h)
{
    const char *argv[10];
    int n = 0;
    argv[n++] = h->cfg.head_bin;
    argv[n++] = "--lcm-image";
    argv[n++] = "--lcm";
    argv[n++] = h->cfg.url;
    argv[n++] = "--quiet";
    argv[n++] = "--stats-every";
    argv[n++] = "0";
    if (h->cfg.plant_file[0]) {
        argv[n++] = "--plant";
        argv[n++] = h->cfg.plant_file;
    }
    argv[n] = NULL;
    if (access(h->cfg.head_bin, X_OK) != 0) {
        fprintf(stderr, "devreach-experiment: --head node: no devreach-head at %s\n",
                h->cfg.head_bin);
        return -1;
    }
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (h->cfg.quiet) {
            int fd = open("/dev/null", O_WRONLY);
            if (fd >= 0)
                dup2(fd, 2);
        }
        execv(h->cfg.head_bin, (char *const *)argv);
        _exit(127);
    }
    h->child = pid;
    return 0;
}

void exp_headnode_cfg_default(exp_headnode_cfg_t *c)
{
    memset(c, 0, sizeof *c);
    snprintf(c->url, sizeof c->url, "memq://");
    c->width = 320;
    c->height = 240;
    c->hfov_deg = 60;
    c->noise = 0.02;
}

int exp_headnode_available(void)
{
    return 1;
}

int exp_headnode_create(exp_backend_t *be, const sim_plant_t *p, const dr_core_cfg_t *cfg,
                        uint32_t seed, struct exp_lcm *lcm, const exp_headnode_cfg_t *hc)
{
    hn_t *h = calloc(1, sizeof *h);
    if (!h)
        return -1;
    h->child = -1;
    h->acked_utime = -1;
    h->cfg = *hc;
    h->mon = lcm;
    if (sim_render_intr_fov(&h->intr, hc->width, hc->height, hc->hfov_deg) != 0) {
        fprintf(stderr, "devreach-experiment: --head-size %dx%d, --head-hfov %g: out of range\n",
                hc->width, hc->height, hc->hfov_deg);
        free(h);
        return -1;
    }
    sim_render_light_default(&h->light);
    h->light.noise = hc->noise;
    sim_rng_seed(&h->rng, 0x68656164ull ^ seed); /* "head": the camera's own noise stream */
    h->stride = (size_t)hc->width * 3u;
    h->rgb = malloc(h->stride * (size_t)hc->height);
    if (!h->rgb) {
        free(h);
        return -1;
    }
    h->period_us = (uint32_t)lround(1e6 / p->camera_rate_hz);
    h->pan = p->head_rest_rad[0];
    h->tilt = p->head_rest_rad[1];
    int memq = strncmp(hc->url, "memq://", 7) == 0;
    h->lcm = lcm_create(hc->url);
    if (!h->lcm) {
        fprintf(stderr, "devreach-experiment: --head-lcm %s: cannot open LCM\n", hc->url);
        hn_free(h);
        return -1;
    }
    lcm_subscribe(h->lcm, "DEVREACH_FIXATION", on_fix_msg, h);
    lcm_subscribe(h->lcm, "DEVREACH_HEAD_STATE", on_state_msg, h);
    if (memq) {
        char err[256];
        h->node = dr_head_lcm_node_new(h->lcm, p, err, sizeof err);
        if (!h->node) {
            fprintf(stderr, "devreach-experiment: --head node: %s\n", err);
            hn_free(h);
            return -1;
        }
    } else if (spawn_child(h) != 0) {
        hn_free(h);
        return -1;
    }
    exp_stack_opts_t so;
    exp_stack_opts_default(&so);
    so.lcm = lcm;
    so.head_model = SIM_HEAD_MODEL_IDEAL;
    so.fixation_filter = drop_world_fixation;
    so.after_step = after_step_hook;
    so.on_gaze = on_gaze_hook;
    so.user = h;
    if (exp_stack_create_opts(&h->inner, p, cfg, seed, &so) != 0) {
        hn_free(h);
        return -1;
    }
    h->s = exp_stack_of(&h->inner);
    if (!memq) { /* the child is up when it answers a frame (at time 0, the head idle) */
        frame(h, 0);
        if (h->fault) {
            h->inner.destroy(h->inner.ctx);
            hn_free(h);
            return -1;
        }
    }
    memset(be, 0, sizeof *be);
    be->name = "headnode";
    be->ctx = h;
    be->start = hn_start;
    be->step = hn_step;
    be->poll = hn_poll;
    be->core = hn_core;
    be->cfg = hn_cfg;
    be->sample = hn_sample;
    be->change_body = hn_change_body;
    be->sim_time = hn_time;
    be->destroy = hn_destroy;
    return 0;
}
