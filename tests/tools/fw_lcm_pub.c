/* fw_lcm_pub.c: publish devreach-fw's telemetry through the firmware's own LCM port.
 *
 * devreach-fw (tools/fw) publishes DEVREACH_GAZE, DEVREACH_STATUS, DEVREACH_TRIAL and
 * DEVREACH_MAP_CELL through hal/linux/lcm_port.c's hal_tlm_t. It needs SocketCAN to run; this
 * program drives the same port without a bus, so that tests/tools/test_fw_lcm.py can check that
 * what the firmware's port puts on LCM is recorded, decoded (lcm-spy's path) and plotted.
 * Values are integer functions of the round k, in the firmware's Q15.16 formats:
 *   status:   q = (655 k, 65536 + 300 k), qd = (-20 k, 10 k), c_i = 8192 (i + 1) + 64 k,
 *             torque = (100 k - 5000, 2500 - 50 k), trials = k / 10, visited = k + 3
 *   gaze:     seq = k, look_at = k % 2
 *   map cell: index = 37 k mod 1024, visits = 1 + k / 100, c as status
 *   trial:    every 10th round (k % 10 == 9): trial = k / 10, target (13107, -19661),
 *             hand = target + (30000 >> n, -(30000 >> n)) with n = k / 10,
 *             cell = 37 n mod 1024 (0xFFFF, "none", for n == 3), duration = 400000 + 1000 n us
 *
 *   fw_lcm_pub --url URL [--rounds N] [--period-ms MS]
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hal/linux/lcm_port.h"

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* One round k of telemetry; returns the number of publish errors. */
static int publish_round(hal_tlm_t *tlm, int32_t k)
{
    int errors = 0;
    hal_arm_status_t st;
    memset(&st, 0, sizeof st);
    st.t_us = (dr_us_t)(20000 * k);
    st.mode = 0;
    st.phase = (uint8_t)(k % 4);
    st.q[0] = 655 * k;
    st.q[1] = 65536 + 300 * k;
    st.qd[0] = -20 * k;
    st.qd[1] = 10 * k;
    for (int i = 0; i < HAL_N_PRIMS; i++)
        st.c[i] = 8192 * (i + 1) + 64 * k;
    st.torque[0] = 100 * k - 5000;
    st.torque[1] = 2500 - 50 * k;
    st.trials = (uint32_t)(k / 10);
    st.visited_cells = (uint32_t)(k + 3);
    errors += hal_tlm_arm_status(tlm, &st) != HAL_OK;

    errors += hal_tlm_gaze_request(tlm, (uint8_t)(k % 2), (uint32_t)k) != HAL_OK;

    hal_map_cell_t mc;
    memset(&mc, 0, sizeof mc);
    mc.index = (uint16_t)((37 * k) % 1024);
    mc.visits = (uint16_t)(1 + k / 100);
    memcpy(mc.c, st.c, sizeof mc.c);
    errors += hal_tlm_map_cell(tlm, &mc) != HAL_OK;

    if (k % 10 == 9) {
        int32_t n = k / 10;
        hal_trial_t tr;
        memset(&tr, 0, sizeof tr);
        tr.t_us = st.t_us;
        tr.trial = (uint32_t)n;
        tr.mode = 0;
        tr.settled = 1;
        tr.updated = (uint8_t)(n != 3);
        tr.target_pan = 13107;
        tr.target_tilt = -19661;
        tr.hand_pan = 13107 + (30000 >> (n < 15 ? n : 15));
        tr.hand_tilt = -19661 - (30000 >> (n < 15 ? n : 15));
        memcpy(tr.c_issued, st.c, sizeof tr.c_issued);
        tr.cell = (uint16_t)(n == 3 ? 0xFFFF : (37 * n) % 1024);
        tr.cell_visits = (uint16_t)(n == 3 ? 0 : 1);
        tr.duration_us = (uint32_t)(400000 + 1000 * n);
        errors += hal_tlm_trial(tlm, &tr) != HAL_OK;
    }
    return errors;
}

int main(int argc, char **argv)
{
    const char *url = NULL;
    long rounds = 100, period_ms = 2;
    for (int i = 1; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(argv[i], "--url") == 0 && v) {
            url = v;
            i++;
        } else if (strcmp(argv[i], "--rounds") == 0 && v &&
                   parse_long(v, 1, 100000, &rounds) == 0) {
            i++;
        } else if (strcmp(argv[i], "--period-ms") == 0 && v &&
                   parse_long(v, 0, 10000, &period_ms) == 0) {
            i++;
        } else {
            fprintf(stderr, "usage: fw_lcm_pub --url URL [--rounds N] [--period-ms MS]\n");
            return 2;
        }
    }
    static hal_lcm_t port;
    if (hal_lcm_open(&port, url) != HAL_OK) {
        fprintf(stderr, "fw_lcm_pub: hal_lcm_open(%s) failed\n", url ? url : "default");
        return 1;
    }
    int errors = 0;
    for (int32_t k = 0; k < (int32_t)rounds; k++) {
        errors += publish_round(&port.tlm, k);
        if (period_ms > 0) {
            struct timespec ts = {period_ms / 1000, (period_ms % 1000) * 1000000L};
            nanosleep(&ts, NULL);
        }
    }
    printf("fw_lcm_pub: published %u, failed %u\n", (unsigned)port.published,
           (unsigned)port.publish_failed);
    hal_lcm_close(&port);
    return errors ? 1 : 0;
}
