/* sim_lcm_probe.c: the LCM side of devreach-sim for tests/hil/cases/sim_vcan.sh.
 *
 *   sim_lcm_probe URL TIMEOUT_MS   publish a TARGET gaze request on DEVREACH_GAZE (again every
 *                                  500 ms until answered), wait for one DEVREACH_FIXATION and
 *                                  print it with the point it fixates on the table for the
 *                                  default plant, and the count of DEVREACH_SIM_TRUTH messages.
 * Exit: 0 a TARGET fixation within 15 mm of the first calibrated target came and truth flowed,
 * 1 otherwise, 2 bad arguments or no LCM. */
#define _POSIX_C_SOURCE 200809L
#include <lcm/lcm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_sim_truth_t.h"
#include "sim/plant.h"

static devreach_fixation_t g_fix;
static int g_nfix, g_ntruth;

static void on_fix(const lcm_recv_buf_t *rb, const char *ch, const devreach_fixation_t *m,
                   void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    if (g_nfix++ == 0)
        g_fix = *m;
}

static void on_truth(const lcm_recv_buf_t *rb, const char *ch, const devreach_sim_truth_t *m,
                     void *u)
{
    (void)rb;
    (void)ch;
    (void)m;
    (void)u;
    g_ntruth++;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int main(int argc, char **argv)
{
    if (argc != 3 || atoi(argv[2]) <= 0) {
        fprintf(stderr, "usage: sim_lcm_probe URL TIMEOUT_MS\n");
        return 2;
    }
    lcm_t *l = lcm_create(argv[1]);
    if (!l) {
        fprintf(stderr, "sim_lcm_probe: no LCM at %s\n", argv[1]);
        return 2;
    }
    devreach_fixation_t_subscribe(l, "DEVREACH_FIXATION", on_fix, NULL);
    devreach_sim_truth_t_subscribe(l, "DEVREACH_SIM_TRUTH", on_truth, NULL);
    double end = now_s() + atoi(argv[2]) * 1e-3, next = 0;
    devreach_gaze_request_t g;
    memset(&g, 0, sizeof g);
    g.seq = 1;
    g.look_at = DEVREACH_GAZE_REQUEST_T_TARGET;
    while (now_s() < end && (g_nfix == 0 || g_ntruth == 0)) {
        if (g_nfix == 0 && now_s() >= next) {
            devreach_gaze_request_t_publish(l, "DEVREACH_GAZE", &g); /* same seq: one request */
            next = now_s() + 0.5;
        }
        int fd = lcm_get_fileno(l);
        fd_set rs;
        FD_ZERO(&rs);
        FD_SET(fd, &rs);
        struct timeval tv = {0, 50000};
        if (select(fd + 1, &rs, NULL, NULL, &tv) > 0)
            lcm_handle(l);
    }
    int ok = 0;
    if (g_nfix > 0) {
        sim_plant_t p;
        sim_plant_default(&p);
        double xy[2] = {NAN, NAN};
        sim_head_point(xy, &p, g_fix.pan_rad, g_fix.tilt_rad, p.target_height_mm);
        double e = hypot(xy[0] - p.eval_mm[0][0], xy[1] - p.eval_mm[0][1]);
        printf("fixation kind %d seq %d pan %.4f tilt %.4f conf %.2f -> (%.1f, %.1f) mm, %.1f mm "
               "from target 1\n",
               g_fix.kind, g_fix.seq, g_fix.pan_rad, g_fix.tilt_rad, g_fix.confidence, xy[0],
               xy[1], e);
        ok = g_fix.kind == DEVREACH_FIXATION_T_TARGET && e < 15.0;
    } else {
        printf("no fixation\n");
    }
    printf("truth messages: %d\n", g_ntruth);
    lcm_destroy(l);
    return ok && g_ntruth > 0 ? 0 : 1;
}
