/* devreach_bridge.c: devreach-bridge, the LCM <-> CAN bridge for the flash target.
 *
 * With the firmware on the STM32 board (hal/cortexm), the camera side keeps talking LCM as it
 * does to devreach-fw: this process forwards
 *   LCM DEVREACH_FIXATION            --> CAN HEAD_FIXATION (0x221)
 *   CAN GAZE_REQUEST (0x205)         --> LCM DEVREACH_GAZE
 *   CAN CTRL_HEARTBEAT / CTRL_STATUS_* (0x201..0x204) --> LCM DEVREACH_STATUS
 * and with --gaze-from-lcm also LCM DEVREACH_GAZE --> CAN GAZE_REQUEST (for a head node on the
 * bus; CAN gaze requests are then not published back, so nothing loops).
 * Conversions: tools/bridge/bridge_conv.c (unit-tested); CAN: hal/linux SocketCAN.
 *
 *   devreach-bridge --can can0 [--lcm URL] [--gaze-from-lcm] [--quiet]
 *
 * A bad flag is a one-line error and exit 2; an interface that cannot be opened (missing, down,
 * no SocketCAN in the kernel) or an LCM URL that does not work is a one-line error and exit 1.
 * SIGINT/SIGTERM end it. Every 5 s (unless --quiet) a counters line goes to stderr. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <lcm/lcm.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hal/linux/can_socketcan.h"
#include "hal/linux/clock_posix.h"
#include "tools/bridge/bridge.h"

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

static void usage(FILE *to, const char *prog)
{
    fprintf(to,
            "usage: %s --can IFACE [--lcm URL] [--gaze-from-lcm] [--quiet]\n"
            "  --can IFACE       SocketCAN interface of the flash target's bus (can0, vcan0)\n"
            "  --lcm URL         LCM provider (default: $LCM_DEFAULT_URL or LCM's default)\n"
            "  --gaze-from-lcm   forward LCM DEVREACH_GAZE to CAN (a head node on CAN) instead\n"
            "                    of publishing the controller's CAN gaze requests on LCM\n"
            "  --quiet           no counters line every 5 s\n"
            "Forwards LCM DEVREACH_FIXATION -> CAN HEAD_FIXATION, CAN GAZE_REQUEST -> LCM\n"
            "DEVREACH_GAZE, CAN controller heartbeat/status -> LCM DEVREACH_STATUS.\n",
            prog);
}

int main(int argc, char **argv)
{
    const char *iface = NULL, *url = NULL;
    int quiet = 0, gaze_from_lcm = 0;
    static hal_socketcan_t sc;
    static dr_bridge_t b;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--can") && i + 1 < argc) {
            iface = argv[++i];
        } else if (!strcmp(argv[i], "--lcm") && i + 1 < argc) {
            url = argv[++i];
        } else if (!strcmp(argv[i], "--gaze-from-lcm")) {
            gaze_from_lcm = 1;
        } else if (!strcmp(argv[i], "--quiet")) {
            quiet = 1;
        } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout, argv[0]);
            return 0;
        } else {
            fprintf(stderr, "devreach-bridge: bad argument '%s' (try --help)\n", argv[i]);
            return 2;
        }
    }
    if (!iface) {
        fprintf(stderr, "devreach-bridge: --can IFACE is required (try --help)\n");
        return 2;
    }
    int rc = hal_socketcan_open(&sc, iface);
    if (rc != HAL_OK) {
        fprintf(stderr, "devreach-bridge: cannot open CAN interface '%s': %s\n", iface,
                hal_socketcan_strerror(rc));
        return 1;
    }
    lcm_t *lcm = lcm_create(url);
    if (!lcm || dr_bridge_open(&b, &sc.can, lcm, gaze_from_lcm) != 0) {
        fprintf(stderr, "devreach-bridge: cannot open LCM '%s'\n", url ? url : "(default)");
        if (lcm)
            lcm_destroy(lcm);
        hal_socketcan_close(&sc);
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    int64_t last_report = hal_clock_posix_now_us64();
    while (!stop) {
        struct pollfd pf[2] = { { .fd = lcm_get_fileno(lcm), .events = POLLIN },
                                { .fd = sc.fd, .events = POLLIN } };
        int n = poll(pf, sc.fd >= 0 ? 2u : 1u, 5);
        if (n < 0 && errno != EINTR) {
            fprintf(stderr, "devreach-bridge: poll: %s\n", strerror(errno));
            break;
        }
        if (dr_bridge_pump(&b, 0, hal_clock_posix_now_us(), hal_clock_posix_now_us64()) < 0) {
            fprintf(stderr, "devreach-bridge: LCM failed\n");
            break;
        }
        int64_t now = hal_clock_posix_now_us64();
        if (!quiet && now - last_report >= 5000000) {
            const dr_bridge_counters_t *c = &b.cnt;
            last_report = now;
            fprintf(stderr,
                    "devreach-bridge: fix %u fwd %u rej | gaze %u->lcm %u->can %u rej | status %u"
                    " | operator clear %u fwd %u rej | lcm undecodable %u | frames rej %u"
                    " other %u | can tx fail %u | lcm pub fail %u\n",
                    c->fix_fwd, c->fix_rej, c->gaze_to_lcm, c->gaze_to_can, c->gaze_rej,
                    c->status_pub, c->clear_fwd, c->clear_rej, c->decode_rej, c->frame_rej,
                    c->other_frames, c->can_tx_fail, c->publish_fail);
        }
    }
    dr_bridge_close(&b);
    lcm_destroy(lcm);
    hal_socketcan_close(&sc);
    return 0;
}
