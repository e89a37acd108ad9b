/* frames_dump.c: dr_frames_dump, the C half of test_dbc_cantools: encodes frames of every
 * message in frames.def with the firmware's encoders (typed where there is one, and the table
 * codec for every message and node), and prints each as a candump -L line followed by a
 * "# {json}" line with the physical values the DBC must decode it to. The expected values are
 * computed here in double from the firmware values, not from the codec.
 *   dr_frames_dump [0.5|0.6]   devreach's own frames and the ODrive messages of that version
 *                              (default 0.6: tools/devreach.dbc; 0.5: devreach-odrive05.dbc)
 *   dr_frames_dump --decode 0.5|0.6
 *       the other way (test_odrive_crossdecode): reads candump -L lines on stdin and decodes
 *       each with devreach's codec for that ODrive version; prints per line
 *       "OK MSG {json of physical values}" or "ERR rc" (rc: DR_CAN_E*, or 'unknown'). */
#include <string.h>
#include <math.h>
#include <stdio.h>

#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"

#define TWO_PI 6.28318530717958647692

static uint64_t g_rng = 0xC0FFEE1234567ull;
static uint32_t rnd32(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (uint32_t)(g_rng >> 16);
}

static double rnd_unit(void)
{
    return (double)(rnd32() % 1000001u) / 1000000.0;
}

static double t_s;

static void print_frame(const hal_can_frame_t *f)
{
    printf("(%.6f) vcan0 %03X#", t_s, (unsigned)f->id);
    for (unsigned i = 0; i < f->dlc; i++)
        printf("%02X", f->data[i]);
    printf("\n");
    t_s += 0.001;
}

/* Physical value a firmware value stands for (the unit of the DBC signal). */
static double phys_of(const dr_sig_desc_t *s, int64_t fw)
{
    if (s->kind == DR_SK_F)
        return s->f32_scale == DR_RAD_Q16_2PI ? (double)fw / 65536.0 / TWO_PI
                                              : (double)fw / 65536.0;
    return s->fw == DR_FW_Q16 ? (double)fw / 65536.0 : (double)fw;
}

/* Random firmware value inside the signal's range. */
static int64_t rnd_fw(const dr_sig_desc_t *s)
{
    if (s->kind == DR_SK_F) {
        double lo = (double)s->min, hi = (double)s->max;
        double phys = lo + (hi - lo) * rnd_unit();
        double scale = s->f32_scale == DR_RAD_Q16_2PI ? TWO_PI : 1.0;
        return (int64_t)llround(phys * scale * 65536.0);
    }
    uint64_t span = (uint64_t)(s->max - s->min) + 1u;
    int64_t raw = s->min + (int64_t)((((uint64_t)rnd32() << 32) | rnd32()) % span);
    if (s->fw == DR_FW_RAW)
        return raw;
    double phys = (double)raw * (double)s->fac_num / (double)s->fac_den;
    return (int64_t)llround(phys * 65536.0);
}

static void dump_generic(dr_msg_id_t m, uint8_t node)
{
    const dr_msg_desc_t *d = &dr_msg_desc[m];
    int64_t v[DR_MSG_MAX_SIGS];
    unsigned n = dr_msg_nsigs(m);
    for (unsigned i = 0; i < n; i++)
        v[i] = rnd_fw(&dr_sig_desc[d->first_sig + i]);
    hal_can_frame_t f;
    if (dr_msg_pack(&f, m, node, v) != 0)
        fprintf(stderr, "frames_dump: %s clamped\n", d->name);
    print_frame(&f);
    printf("# {");
    for (unsigned i = 0; i < n; i++) {
        const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
        printf("%s\"%s\": %.12g", i ? ", " : "", s->name, phys_of(s, v[i]));
    }
    printf("}\n");
}

/* hex digit value, or -1. */
static int hexv(char c)
{
    return c >= '0' && c <= '9' ? c - '0'
           : (c >= 'A' && c <= 'F' ? c - 'A' + 10 : (c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1));
}

/* --decode: candump -L lines -> devreach's verdict and values. */
static int decode_stdin(unsigned ver)
{
    char line[256];
    while (fgets(line, sizeof line, stdin)) {
        char *p = strchr(line, ')');
        if (!p)
            continue;
        p = strchr(p, ' ');
        p = p ? strchr(p + 1, ' ') : NULL;
        if (!p)
            continue;
        p++;
        hal_can_frame_t f = {0};
        unsigned id = 0;
        int n = 0;
        while (hexv(*p) >= 0) {
            id = id * 16u + (unsigned)hexv(*p++);
            n++;
        }
        if (*p++ != '#')
            continue;
        if (n > 3)
            f.flags |= HAL_CAN_EFF;
        f.id = id;
        if (*p == 'R') {
            f.flags |= HAL_CAN_RTR;
        } else {
            while (hexv(p[0]) >= 0 && hexv(p[1]) >= 0 && f.dlc < 8u) {
                f.data[f.dlc++] = (uint8_t)(hexv(p[0]) * 16 + hexv(p[1]));
                p += 2;
            }
        }
        uint8_t node;
        int m = dr_msg_find_v(f.id, ver, &node);
        if (m < 0 || (f.flags & HAL_CAN_EFF)) {
            printf("ERR unknown\n");
            continue;
        }
        int64_t v[DR_MSG_MAX_SIGS];
        int rc = dr_msg_unpack(v, (dr_msg_id_t)m, &f);
        if (rc != DR_CAN_OK) {
            printf("ERR %d %s\n", rc, dr_msg_desc[m].name);
            continue;
        }
        /* the driver profile takes what it reads (heartbeat, estimates, version) */
        dr_drv_event_t ev;
        int pr = dr_odrv_profile_of(ver)->decode(&ev, &f);
        if (pr < 0) {
            printf("ERR profile %d %s\n", pr, dr_msg_desc[m].name);
            continue;
        }
        const dr_msg_desc_t *d = &dr_msg_desc[m];
        printf("OK %s {", d->name);
        for (unsigned i = 0; i < dr_msg_nsigs((dr_msg_id_t)m); i++) {
            const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
            printf("%s\"%s\": %.12g", i ? ", " : "", s->name, phys_of(s, v[i]));
        }
        printf("}\n");
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--decode"))
        return decode_stdin(!strcmp(argv[2], "0.5") ? DR_ODRV_V05 : DR_ODRV_V06);
    unsigned ver = argc > 1 && !strcmp(argv[1], "0.5") ? DR_ODRV_V05 : DR_ODRV_V06;
    /* the table codec: every message, every node, several random values */
    for (unsigned m = 0; m < DR_MSG_COUNT; m++)
        for (int rep = 0; rep < 6 && dr_msg_in_version((dr_msg_id_t)m, ver); rep++)
            dump_generic((dr_msg_id_t)m, dr_msg_desc[m].per_node ? (uint8_t)(rep & 1) : 0);

    /* the typed encoders, with known values */
    hal_can_frame_t f;
    if (ver == DR_ODRV_V05) {
        dr_odrv05_heartbeat_t h5 = {DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED, 8, 1, 0, 0, 1};
        dr_odrv05_encode_heartbeat(&f, DR_NODE_ELBOW, &h5);
        print_frame(&f);
        printf("# {\"Axis_Error\": %u, \"Axis_State\": 8, \"Motor_Error_Flag\": 1, "
               "\"Encoder_Error_Flag\": 0, \"Controller_Error_Flag\": 0, "
               "\"Trajectory_Done_Flag\": 1}\n", (unsigned)DR_ODRV05_ERROR_WATCHDOG_TIMER_EXPIRED);
        dr_odrv05_encode_clear_errors(&f, DR_NODE_ELBOW);
        print_frame(&f);
        printf("# {}\n");
    } else {
        dr_odrv_heartbeat_t hb = {DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED, 8, 0, 1};
        dr_odrv_encode_heartbeat(&f, DR_NODE_ELBOW, &hb);
        print_frame(&f);
        printf("# {\"Axis_Error\": %u, \"Axis_State\": 8, \"Procedure_Result\": 0, "
               "\"Trajectory_Done_Flag\": 1}\n", (unsigned)DR_ODRV_ERROR_WATCHDOG_TIMER_EXPIRED);
        dr_odrv_encode_clear_errors(&f, DR_NODE_ELBOW);
        print_frame(&f);
        printf("# {\"Identify\": 0}\n");
        dr_odrv_version_t v = {2, 4, 4, 58, 0, 6, 11, 0};
        dr_odrv_encode_version(&f, DR_NODE_SHOULDER, &v);
        print_frame(&f);
        printf("# {\"Protocol_Version\": 2, \"Hw_Version_Major\": 4, \"Hw_Version_Minor\": 4, "
               "\"Hw_Version_Variant\": 58, \"Fw_Version_Major\": 0, \"Fw_Version_Minor\": 6, "
               "\"Fw_Version_Revision\": 11, \"Fw_Version_Unreleased\": 0}\n");
        dr_odrv_encode_set_absolute_position(&f, DR_NODE_ELBOW, -DR_RAD_Q16_2PI * 3);
        print_frame(&f);
        printf("# {\"Position\": -3}\n");
    }
    dr_odrv_estimates_t e = {(dr_rad_q16_t)llround(-1.231 * 65536),
                             (dr_radps_q16_t)llround(3.5 * 65536)};
    dr_odrv_encode_estimates(&f, DR_NODE_SHOULDER, &e);
    print_frame(&f);
    printf("# {\"Pos_Estimate\": %.12g, \"Vel_Estimate\": %.12g}\n", e.pos / 65536.0 / TWO_PI,
           e.vel / 65536.0 / TWO_PI);
    dr_odrv_encode_set_input_torque(&f, DR_NODE_ELBOW, -(dr_nm_q16_t)(2.25 * 65536));
    print_frame(&f);
    printf("# {\"Input_Torque\": -2.25}\n");
    dr_odrv_encode_set_axis_state(&f, DR_NODE_SHOULDER, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL);
    print_frame(&f);
    printf("# {\"Axis_Requested_State\": 8}\n");
    dr_odrv_encode_set_controller_mode(&f, DR_NODE_ELBOW, DR_ODRV_CONTROL_MODE_TORQUE,
                                       DR_ODRV_INPUT_MODE_PASSTHROUGH);
    print_frame(&f);
    printf("# {\"Control_Mode\": 1, \"Input_Mode\": 1}\n");
    dr_frm_operator_clear_encode(&f, 3);
    print_frame(&f);
    printf("# {\"Magic\": %u, \"Joints\": 3}\n", (unsigned)DR_FRM_OPERATOR_MAGIC);
    dr_odrv_encode_estop(&f, DR_NODE_SHOULDER);
    print_frame(&f);
    printf("# {}\n");
    dr_frm_ctrl_hb_t chb = {1, 2, 0x0012, 134};
    dr_frm_ctrl_hb_encode(&f, &chb);
    print_frame(&f);
    printf("# {\"Mode\": 1, \"Phase\": 2, \"Faults\": 18, \"Trials\": 134}\n");
    hal_arm_status_t s = {0};
    s.q[0] = (dr_rad_q16_t)llround(-1.2345 * 65536);
    s.q[1] = (dr_rad_q16_t)llround(2.5 * 65536);
    s.qd[0] = (dr_radps_q16_t)llround(12.34 * 65536);
    s.qd[1] = (dr_radps_q16_t)llround(-0.5 * 65536);
    for (int i = 0; i < 4; i++)
        s.c[i] = (dr_act_q16_t)(i * 65536 / 4);
    s.torque[0] = (dr_nm_q16_t)llround(1.5 * 65536);
    s.torque[1] = (dr_nm_q16_t)llround(-7.25 * 65536);
    s.can_rejected = 12;
    s.fix_rejected = 3;
    hal_can_frame_t fs[3];
    dr_frm_status_encode(fs, &s);
    print_frame(&fs[0]);
    printf("# {\"Q_Shoulder\": %.12g, \"Q_Elbow\": 2.5, \"Qd_Shoulder\": %.12g, "
           "\"Qd_Elbow\": -0.5}\n", s.q[0] / 65536.0, s.qd[0] / 65536.0);
    print_frame(&fs[1]);
    printf("# {\"C1\": 0, \"C2\": 0.25, \"C3\": 0.5, \"C4\": 0.75}\n");
    print_frame(&fs[2]);
    printf("# {\"Torque_Shoulder\": 1.5, \"Torque_Elbow\": -7.25, \"Can_Rejected\": 12, "
           "\"Fix_Rejected\": 3}\n");
    dr_frm_gaze_encode(&f, HAL_GAZE_HAND, 4000000000u);
    print_frame(&f);
    printf("# {\"Look_At\": 1, \"Seq\": 4000000000}\n");
    hal_fixation_t fx = {.seq = 258, .kind = HAL_FIX_TARGET,
                         .pan = (dr_rad_q16_t)llround(0.664 * 65536),
                         .tilt = (dr_rad_q16_t)llround(-0.854 * 65536), .confidence = 49152};
    dr_frm_fix_encode(&f, &fx);
    print_frame(&f);
    printf("# {\"Kind\": 0, \"Seq\": 2, \"Pan\": %.12g, \"Tilt\": %.12g, \"Confidence\": 0.75}\n",
           fx.pan / 65536.0, fx.tilt / 65536.0);
    return 0;
}
