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
#include "tools/bridge/bridge_conv.h"

#define CH_FIXATION "DEVREACH_FIXATION"
#define CH_GAZE "DEVREACH_GAZE"
#define CH_STATUS "DEVREACH_STATUS"

static volatile sig_atomic_t stop;

typedef struct {
    hal_socketcan_t can;
    lcm_t *lcm;
    int gaze_from_lcm;
    dr_bridge_status_t status;
    uint32_t fix_fwd, fix_rej, gaze_to_can, gaze_to_lcm, gaze_rej, status_pub, frame_rej;
    uint32_t can_tx_fail, other_frames, publish_fail;
} bridge_t;

static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

static void send_frame(bridge_t *b, const hal_can_frame_t *f)
{
    if (hal_can_send(&b->can.can, f) != HAL_OK)
        b->can_tx_fail++;
}

static void on_fixation(const lcm_recv_buf_t *rbuf, const char *ch, const devreach_fixation_t *m,
                        void *user)
{
    bridge_t *b = user;
    hal_can_frame_t f;
    (void)rbuf;
    (void)ch;
    if (dr_bridge_fix_to_frame(&f, m) != DR_BRIDGE_OK) {
        b->fix_rej++;
        return;
    }
    send_frame(b, &f);
    b->fix_fwd++;
}

static void on_gaze(const lcm_recv_buf_t *rbuf, const char *ch, const devreach_gaze_request_t *m,
                    void *user)
{
    bridge_t *b = user;
    hal_can_frame_t f;
    (void)rbuf;
    (void)ch;
    if (dr_bridge_gaze_to_frame(&f, m) != DR_BRIDGE_OK) {
        b->gaze_rej++;
        return;
    }
    send_frame(b, &f);
    b->gaze_to_can++;
}

static void on_frame(bridge_t *b, const hal_can_frame_t *f)
{
    int64_t now = hal_clock_posix_now_us64();
    devreach_gaze_request_t g;
    int rc = dr_bridge_gaze_from_frame(&g, f, now);
    if (rc == DR_BRIDGE_OK) {
        if (!b->gaze_from_lcm) {
            if (devreach_gaze_request_t_publish(b->lcm, CH_GAZE, &g) == 0)
                b->gaze_to_lcm++;
            else
                b->publish_fail++;
        }
        return;
    }
    if (rc == DR_BRIDGE_EFRAME) {
        b->frame_rej++;
        return;
    }
    rc = dr_bridge_status_take(&b->status, f);
    if (rc == 1) {
        devreach_arm_status_t m;
        dr_bridge_status_to_lcm(&m, &b->status, now);
        if (devreach_arm_status_t_publish(b->lcm, CH_STATUS, &m) == 0)
            b->status_pub++;
        else
            b->publish_fail++;
    } else if (rc == DR_BRIDGE_EFRAME) {
        b->frame_rej++;
    } else if (rc == DR_BRIDGE_EID) {
        b->other_frames++; /* driver traffic and the like: not the bridge's business */
    }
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
    int quiet = 0;
    static bridge_t b;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--can") && i + 1 < argc) {
            iface = argv[++i];
        } else if (!strcmp(argv[i], "--lcm") && i + 1 < argc) {
            url = argv[++i];
        } else if (!strcmp(argv[i], "--gaze-from-lcm")) {
            b.gaze_from_lcm = 1;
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
    int rc = hal_socketcan_open(&b.can, iface);
    if (rc != HAL_OK) {
        fprintf(stderr, "devreach-bridge: cannot open CAN interface '%s': %s\n", iface,
                hal_socketcan_strerror(rc));
        return 1;
    }
    b.lcm = lcm_create(url);
    if (!b.lcm) {
        fprintf(stderr, "devreach-bridge: cannot open LCM '%s'\n", url ? url : "(default)");
        hal_socketcan_close(&b.can);
        return 1;
    }
    dr_bridge_status_init(&b.status);
    devreach_fixation_t_subscribe(b.lcm, CH_FIXATION, on_fixation, &b);
    if (b.gaze_from_lcm)
        devreach_gaze_request_t_subscribe(b.lcm, CH_GAZE, on_gaze, &b);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    int64_t last_report = hal_clock_posix_now_us64();
    while (!stop) {
        struct pollfd pf[2] = { { .fd = lcm_get_fileno(b.lcm), .events = POLLIN },
                                { .fd = b.can.fd, .events = POLLIN } };
        int n = poll(pf, b.can.fd >= 0 ? 2u : 1u, 5);
        if (n < 0 && errno != EINTR) {
            fprintf(stderr, "devreach-bridge: poll: %s\n", strerror(errno));
            break;
        }
        if (n > 0 && (pf[0].revents & POLLIN))
            lcm_handle_timeout(b.lcm, 0);
        hal_can_poll(&b.can.can, hal_clock_posix_now_us());
        hal_can_frame_t f;
        for (unsigned k = 0; k < 256u && hal_can_recv(&b.can.can, &f) == 1; k++)
            on_frame(&b, &f);
        int64_t now = hal_clock_posix_now_us64();
        if (!quiet && now - last_report >= 5000000) {
            last_report = now;
            fprintf(stderr,
                    "devreach-bridge: fix %u fwd %u rej | gaze %u->lcm %u->can %u rej | status %u"
                    " | frames rej %u other %u | can tx fail %u | lcm pub fail %u\n",
                    b.fix_fwd, b.fix_rej, b.gaze_to_lcm, b.gaze_to_can, b.gaze_rej, b.status_pub,
                    b.frame_rej, b.other_frames, b.can_tx_fail, b.publish_fail);
        }
    }
    lcm_destroy(b.lcm);
    hal_socketcan_close(&b.can);
    return 0;
}
