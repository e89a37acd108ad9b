/* hil_lcm.c: a small LCM probe for the hil cases (runs in the VM or on a host with vcan).
 *
 *   hil_lcm pub URL CHANNEL COUNT PERIOD_MS    publish COUNT messages "hil <i>" on CHANNEL
 *   hil_lcm sub URL CHANNEL COUNT TIMEOUT_MS   wait for COUNT messages on CHANNEL; exit 0 when
 *                                              they came, 1 at the timeout
 *   hil_lcm dump URL SECONDS                   print every devreach message for SECONDS, one line
 *                                              each, decoded: "<rx_us> <CHANNEL> key=value ..."
 *                                              (rx_us: CLOCK_REALTIME at receipt, microseconds)
 *
 * Exit codes: 0 ok, 1 timeout (sub), 2 bad arguments or LCM could not start. */
#include <errno.h>
#include <inttypes.h>
#include <lcm/lcm.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>

#include "devreach_arm_status_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_trial_t.h"

static volatile sig_atomic_t g_stop;

/* Signal handler: stop the receive loop. */
static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* Wall clock in microseconds (CLOCK_REALTIME, the clock lcm-logger and date use). */
static int64_t now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* Parse a non-negative decimal integer in [0, max]; -1 if it is not one. */
static long parse_count(const char *s, long max)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < 0 || v > max) {
        return -1;
    }
    return v;
}

static int usage(void)
{
    fprintf(stderr, "usage: hil_lcm pub URL CHANNEL COUNT PERIOD_MS\n"
                    "       hil_lcm sub URL CHANNEL COUNT TIMEOUT_MS\n"
                    "       hil_lcm dump URL SECONDS\n");
    return 2;
}

/* Handle one LCM event for at most timeout_ms; returns lcm_handle's result or 0 on timeout. */
static int handle_for(lcm_t *lcm, int64_t timeout_ms)
{
    int fd = lcm_get_fileno(lcm);
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(fd, &fds);
    struct timeval tv;
    tv.tv_sec = (time_t)(timeout_ms / 1000);
    tv.tv_usec = (suseconds_t)((timeout_ms % 1000) * 1000);
    int r = select(fd + 1, &fds, NULL, NULL, &tv);
    if (r > 0) {
        return lcm_handle(lcm) == 0 ? 1 : -1;
    }
    return r;
}

typedef struct {
    long got;
} sub_state_t;

static void on_raw(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    sub_state_t *st = (sub_state_t *)user;
    st->got++;
    int n = rbuf->data_size > 64 ? 64 : (int)rbuf->data_size;
    printf("%" PRId64 " %s %.*s\n", now_us(), channel, n, (const char *)rbuf->data);
    fflush(stdout);
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel,
                      const devreach_arm_status_t *m, void *user)
{
    (void)rbuf;
    (void)user;
    printf("%" PRId64 " %s utime=%" PRId64 " mode=%d phase=%d faults=0x%04x q0=%.4f q1=%.4f"
           " tau0=%.4f tau1=%.4f trials=%d visited=%d can_rx=%d can_tx=%d can_rejected=%d"
           " can_unknown=%d fix_accepted=%d fix_rejected=%d watchdog_trips=%d torque_clamps=%d"
           " drv_rec_attempts=%d drv_recovered=%d drv_latched=%d drv_unknown_states=%d\n",
           now_us(), channel, m->utime, m->mode, m->phase, (unsigned)(uint16_t)m->faults,
           m->q_rad[0], m->q_rad[1], m->torque_nm[0], m->torque_nm[1], m->trials,
           m->visited_cells, m->can_rx, m->can_tx, m->can_rejected, m->can_unknown,
           m->fix_accepted, m->fix_rejected, m->watchdog_trips, m->torque_clamps,
           m->drv_rec_attempts, m->drv_recovered, m->drv_latched, m->drv_unknown_states);
    fflush(stdout);
}

static void on_trial(const lcm_recv_buf_t *rbuf, const char *channel, const devreach_trial_t *m,
                     void *user)
{
    (void)rbuf;
    (void)user;
    printf("%" PRId64 " %s utime=%" PRId64 " trial=%d mode=%d settled=%d updated=%d"
           " target_pan=%.6f target_tilt=%.6f hand_pan=%.6f hand_tilt=%.6f cell=%d visits=%d"
           " duration_us=%d\n",
           now_us(), channel, m->utime, m->trial, m->mode, m->settled, m->updated,
           m->target_pan_rad, m->target_tilt_rad, m->hand_pan_rad, m->hand_tilt_rad, m->cell,
           m->cell_visits, m->duration_us);
    fflush(stdout);
}

static void on_cell(const lcm_recv_buf_t *rbuf, const char *channel, const devreach_map_cell_t *m,
                    void *user)
{
    (void)rbuf;
    (void)user;
    printf("%" PRId64 " %s utime=%" PRId64 " index=%d visits=%d\n", now_us(), channel, m->utime,
           m->index, m->visits);
    fflush(stdout);
}

static int cmd_pub(lcm_t *lcm, const char *channel, long count, long period_ms)
{
    for (long i = 0; i < count && !g_stop; i++) {
        char msg[32];
        int n = snprintf(msg, sizeof msg, "hil %ld", i);
        if (lcm_publish(lcm, channel, msg, (unsigned)n) != 0) {
            fprintf(stderr, "hil_lcm: publish on %s failed\n", channel);
            return 2;
        }
        struct timespec ts = {(time_t)(period_ms / 1000), (long)(period_ms % 1000) * 1000000L};
        nanosleep(&ts, NULL);
    }
    return 0;
}

static int cmd_sub(lcm_t *lcm, const char *channel, long count, long timeout_ms)
{
    sub_state_t st = {0};
    lcm_subscribe(lcm, channel, on_raw, &st);
    int64_t end = now_us() + (int64_t)timeout_ms * 1000;
    while (st.got < count && !g_stop) {
        int64_t left_ms = (end - now_us()) / 1000;
        if (left_ms <= 0) {
            break;
        }
        if (handle_for(lcm, left_ms) < 0) {
            fprintf(stderr, "hil_lcm: lcm_handle failed\n");
            return 2;
        }
    }
    if (st.got < count) {
        fprintf(stderr, "hil_lcm: %ld of %ld messages on %s in %ld ms\n", st.got, count, channel,
                timeout_ms);
        return 1;
    }
    return 0;
}

static int cmd_dump(lcm_t *lcm, long seconds)
{
    devreach_arm_status_t_subscribe(lcm, "DEVREACH_STATUS", on_status, NULL);
    devreach_trial_t_subscribe(lcm, "DEVREACH_TRIAL", on_trial, NULL);
    devreach_map_cell_t_subscribe(lcm, "DEVREACH_MAP_CELL", on_cell, NULL);
    int64_t end = now_us() + (int64_t)seconds * 1000000;
    while (!g_stop) {
        int64_t left_ms = (end - now_us()) / 1000;
        if (left_ms <= 0) {
            break;
        }
        if (handle_for(lcm, left_ms > 200 ? 200 : left_ms) < 0) {
            fprintf(stderr, "hil_lcm: lcm_handle failed\n");
            return 2;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        return usage();
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    const char *cmd = argv[1];
    long a = -1;
    long b = -1;
    if ((strcmp(cmd, "pub") == 0 || strcmp(cmd, "sub") == 0) && argc == 6) {
        a = parse_count(argv[4], 1000000);
        b = parse_count(argv[5], 3600000);
    } else if (strcmp(cmd, "dump") == 0 && argc == 4) {
        a = parse_count(argv[3], 86400);
        b = 0;
    } else {
        return usage();
    }
    if (a < 0 || b < 0) {
        fprintf(stderr, "hil_lcm: counts and times must be non-negative integers\n");
        return usage();
    }
    lcm_t *lcm = lcm_create(argv[2]);
    if (lcm == NULL) {
        fprintf(stderr, "hil_lcm: cannot start LCM on '%s' (multicast route? 'ip route add "
                        "224.0.0.0/4 dev lo')\n",
                argv[2]);
        return 2;
    }
    int rc;
    if (strcmp(cmd, "pub") == 0) {
        rc = cmd_pub(lcm, argv[3], a, b);
    } else if (strcmp(cmd, "sub") == 0) {
        rc = cmd_sub(lcm, argv[3], a, b);
    } else {
        rc = cmd_dump(lcm, a);
    }
    lcm_destroy(lcm);
    return rc;
}
