/* bridge.c: devreach-bridge's forwarding loop (see bridge.h). */
#include "tools/bridge/bridge.h"

#include <string.h>

static void send_frame(dr_bridge_t *b, const hal_can_frame_t *f)
{
    if (hal_can_send(b->can, f) != HAL_OK)
        b->cnt.can_tx_fail++;
}

/* Decode a raw message of one type with its generated decoder (no print: LCM's typed handler
 * prints a line per malformed message, so a flooder would flood the log). 1 decoded (the
 * caller runs cleanup), 0 malformed (counted). */
#define BRIDGE_DECODE(type, b, rbuf, m)                                                          \
    bridge_decoded((b), (rbuf)->data_size > (uint32_t)INT32_MAX                                  \
                            ? -1                                                                 \
                            : type##_decode((rbuf)->data, 0, (int)(rbuf)->data_size, (m)),       \
                   (rbuf)->data_size)

static int bridge_decoded(dr_bridge_t *b, int n, uint32_t size)
{
    if (n >= 0 && (uint32_t)n == size)
        return 1;
    b->cnt.decode_rej++;
    return 0;
}

static void on_fixation(const lcm_recv_buf_t *rbuf, const char *ch, void *user)
{
    dr_bridge_t *b = user;
    devreach_fixation_t m;
    hal_can_frame_t f;
    (void)ch;
    memset(&m, 0, sizeof m);
    if (!BRIDGE_DECODE(devreach_fixation_t, b, rbuf, &m))
        return;
    int rc = dr_bridge_fix_to_frame(&f, &m);
    devreach_fixation_t_decode_cleanup(&m);
    if (rc != DR_BRIDGE_OK) {
        b->cnt.fix_rej++;
        return;
    }
    send_frame(b, &f);
    b->cnt.fix_fwd++;
}

static void on_gaze(const lcm_recv_buf_t *rbuf, const char *ch, void *user)
{
    dr_bridge_t *b = user;
    devreach_gaze_request_t m;
    hal_can_frame_t f;
    (void)ch;
    memset(&m, 0, sizeof m);
    if (!BRIDGE_DECODE(devreach_gaze_request_t, b, rbuf, &m))
        return;
    int rc = dr_bridge_gaze_to_frame(&f, &m);
    devreach_gaze_request_t_decode_cleanup(&m);
    if (rc != DR_BRIDGE_OK) {
        b->cnt.gaze_rej++;
        return;
    }
    send_frame(b, &f);
    b->cnt.gaze_to_can++;
}

static void on_clear(const lcm_recv_buf_t *rbuf, const char *ch, void *user)
{
    dr_bridge_t *b = user;
    devreach_operator_clear_t m;
    hal_can_frame_t f;
    (void)ch;
    memset(&m, 0, sizeof m);
    if (!BRIDGE_DECODE(devreach_operator_clear_t, b, rbuf, &m))
        return;
    int rc = dr_bridge_clear_to_frame(&f, &m);
    devreach_operator_clear_t_decode_cleanup(&m);
    if (rc != DR_BRIDGE_OK) {
        b->cnt.clear_rej++;
        return;
    }
    send_frame(b, &f);
    b->cnt.clear_fwd++;
}

int dr_bridge_open(dr_bridge_t *b, hal_can_t *can, lcm_t *lcm, int gaze_from_lcm)
{
    memset(b, 0, sizeof *b);
    b->can = can;
    b->lcm = lcm;
    b->gaze_from_lcm = gaze_from_lcm;
    dr_bridge_status_init(&b->status);
    b->sub_fix = lcm_subscribe(lcm, DR_BRIDGE_CH_FIXATION, on_fixation, b);
    b->sub_clear = lcm_subscribe(lcm, DR_BRIDGE_CH_OPERATOR_CLEAR, on_clear, b);
    if (!b->sub_fix || !b->sub_clear)
        return -1;
    if (gaze_from_lcm) {
        b->sub_gaze = lcm_subscribe(lcm, DR_BRIDGE_CH_GAZE, on_gaze, b);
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
        lcm_unsubscribe(b->lcm, b->sub_fix);
    if (b->sub_gaze)
        lcm_unsubscribe(b->lcm, b->sub_gaze);
    if (b->sub_clear)
        lcm_unsubscribe(b->lcm, b->sub_clear);
    b->sub_fix = b->sub_gaze = b->sub_clear = NULL;
}
