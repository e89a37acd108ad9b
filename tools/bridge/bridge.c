/* bridge.c: devreach-bridge's forwarding loop (see bridge.h). */
#include "tools/bridge/bridge.h"

#include <string.h>

static void send_frame(dr_bridge_t *b, const hal_can_frame_t *f)
{
    if (hal_can_send(b->can, f) != HAL_OK)
        b->cnt.can_tx_fail++;
}

static void on_fixation(const lcm_recv_buf_t *rbuf, const char *ch, const devreach_fixation_t *m,
                        void *user)
{
    dr_bridge_t *b = user;
    hal_can_frame_t f;
    (void)rbuf;
    (void)ch;
    if (dr_bridge_fix_to_frame(&f, m) != DR_BRIDGE_OK) {
        b->cnt.fix_rej++;
        return;
    }
    send_frame(b, &f);
    b->cnt.fix_fwd++;
}

static void on_gaze(const lcm_recv_buf_t *rbuf, const char *ch, const devreach_gaze_request_t *m,
                    void *user)
{
    dr_bridge_t *b = user;
    hal_can_frame_t f;
    (void)rbuf;
    (void)ch;
    if (dr_bridge_gaze_to_frame(&f, m) != DR_BRIDGE_OK) {
        b->cnt.gaze_rej++;
        return;
    }
    send_frame(b, &f);
    b->cnt.gaze_to_can++;
}

int dr_bridge_open(dr_bridge_t *b, hal_can_t *can, lcm_t *lcm, int gaze_from_lcm)
{
    memset(b, 0, sizeof *b);
    b->can = can;
    b->lcm = lcm;
    b->gaze_from_lcm = gaze_from_lcm;
    dr_bridge_status_init(&b->status);
    b->sub_fix = devreach_fixation_t_subscribe(lcm, DR_BRIDGE_CH_FIXATION, on_fixation, b);
    if (!b->sub_fix)
        return -1;
    if (gaze_from_lcm) {
        b->sub_gaze = devreach_gaze_request_t_subscribe(lcm, DR_BRIDGE_CH_GAZE, on_gaze, b);
        if (!b->sub_gaze)
            return -1;
    }
    return 0;
}

void dr_bridge_on_frame(dr_bridge_t *b, const hal_can_frame_t *f, int64_t utime)
{
    devreach_gaze_request_t g;
    int rc = dr_bridge_gaze_from_frame(&g, f, utime);
    if (rc == DR_BRIDGE_OK) {
        if (!b->gaze_from_lcm) {
            if (devreach_gaze_request_t_publish(b->lcm, DR_BRIDGE_CH_GAZE, &g) == 0)
                b->cnt.gaze_to_lcm++;
            else
                b->cnt.publish_fail++;
        }
        return;
    }
    if (rc == DR_BRIDGE_EFRAME) {
        b->cnt.frame_rej++;
        return;
    }
    rc = dr_bridge_status_take(&b->status, f);
    if (rc == 1) {
        devreach_arm_status_t m;
        dr_bridge_status_to_lcm(&m, &b->status, utime);
        if (devreach_arm_status_t_publish(b->lcm, DR_BRIDGE_CH_STATUS, &m) == 0)
            b->cnt.status_pub++;
        else
            b->cnt.publish_fail++;
    } else if (rc == DR_BRIDGE_EFRAME) {
        b->cnt.frame_rej++;
    } else if (rc == DR_BRIDGE_EID) {
        b->cnt.other_frames++;
    }
}

int dr_bridge_pump(dr_bridge_t *b, int timeout_ms, dr_us_t now_us, int64_t utime)
{
    int handled = 0;
    for (;;) {
        int r = lcm_handle_timeout(b->lcm, handled ? 0 : timeout_ms);
        if (r < 0)
            return -1;
        if (r == 0)
            break;
        handled++;
    }
    hal_can_poll(b->can, now_us);
    hal_can_frame_t f;
    for (unsigned k = 0; k < 256u && hal_can_recv(b->can, &f) == 1; k++)
        dr_bridge_on_frame(b, &f, utime);
    return handled;
}

void dr_bridge_close(dr_bridge_t *b)
{
    if (b->sub_fix)
        devreach_fixation_t_unsubscribe(b->lcm, b->sub_fix);
    if (b->sub_gaze)
        devreach_gaze_request_t_unsubscribe(b->lcm, b->sub_gaze);
    b->sub_fix = NULL;
    b->sub_gaze = NULL;
}
