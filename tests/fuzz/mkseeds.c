/* mkseeds.c: writes the seed corpora of tests/fuzz/corpus/ from the project's own encoders, so
 * the seeds are valid inputs the fuzzer then mutates (plus a few known-bad ones).
 *
 *   build/<dir>/tests/fuzz/fuzz_mkseeds tests/fuzz/corpus
 *
 * Not a test: run it when a frame, an LCM type, the map format or the plant keys change, and
 * commit the result. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_head_state_t.h"
#include "devreach_image_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_operator_clear_t.h"
#include "devreach_sim_truth_t.h"
#include "devreach_trial_t.h"
#include "firmware/can/frames.h"
#include "firmware/can/odrive.h"
#include "firmware/persist.h"
#include "hal/inproc/storage_mem.h"
#include "sim/plant.h"

static const char *root;

static void put(const char *sub, const char *name, const void *data, size_t n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", root, sub);
    if (mkdir(path, 0755) != 0 && errno != EEXIST) {
        perror(path);
        exit(1);
    }
    snprintf(path, sizeof path, "%s/%s/%s", root, sub, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, n, f) != n || fclose(f) != 0) {
        perror(path);
        exit(1);
    }
}

/* One 14-byte frame record of fuzz_can.c. */
static size_t rec(uint8_t *o, const hal_can_frame_t *f)
{
    for (unsigned i = 0; i < 4u; i++)
        o[i] = (uint8_t)(f->id >> (8u * i));
    o[4] = f->dlc;
    o[5] = f->flags;
    memcpy(o + 6, f->data, 8);
    return 14u;
}

static void can_seeds(void)
{
    static uint8_t all[64 * 14];
    size_t na = 0;
    hal_can_frame_t f;
    uint8_t r[14];
    char name[64];
    int k = 0;
#define SEED(expr)                                                                                 \
    do {                                                                                           \
        (void)(expr);                                                                              \
        snprintf(name, sizeof name, "frame_%02d", k++);                                            \
        put("can", name, r, rec(r, &f));                                                          \
        na += rec(all + na, &f);                                                                   \
    } while (0)
    dr_odrv_heartbeat_t hb = {0, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL, 0, 1};
    SEED(dr_odrv_encode_heartbeat(&f, DR_NODE_SHOULDER, &hb));
    dr_odrv_estimates_t e = {DR_RAD_Q16_PI / 3, -DR_Q16_ONE / 2};
    SEED(dr_odrv_encode_estimates(&f, DR_NODE_ELBOW, &e));
    SEED(dr_odrv_encode_set_axis_state(&f, DR_NODE_SHOULDER, 8u));
    SEED(dr_odrv_encode_set_controller_mode(&f, DR_NODE_ELBOW, 1u, 1u));
    SEED(dr_odrv_encode_set_input_torque(&f, DR_NODE_SHOULDER, 3 * DR_Q16_ONE / 2));
    SEED(dr_odrv_encode_set_input_torque(&f, DR_NODE_ELBOW, -50 * DR_Q16_ONE));
    SEED(dr_odrv_encode_clear_errors(&f, DR_NODE_ELBOW));
    SEED(dr_odrv_encode_estop(&f, DR_NODE_SHOULDER));
    dr_frm_ctrl_hb_t ch = {0, 1, 0, 42};
    SEED(dr_frm_ctrl_hb_encode(&f, &ch));
    hal_arm_status_t st;
    memset(&st, 0, sizeof st);
    st.q[0] = DR_Q16_ONE / 3;
    st.qd[1] = -DR_Q16_ONE;
    st.c[2] = DR_Q16_ONE / 4;
    st.torque[0] = 2 * DR_Q16_ONE;
    st.can_rejected = 7;
    hal_can_frame_t s3[3];
    (void)dr_frm_status_encode(s3, &st);
    for (unsigned i = 0; i < 3u; i++)
        SEED(f = s3[i]);
    SEED(dr_frm_gaze_encode(&f, 1u, 1234u));
    hal_fixation_t fx = {0};
    fx.kind = 1;
    fx.seq = 300;
    fx.pan = DR_Q16_ONE / 5;
    fx.tilt = -DR_Q16_ONE;
    fx.confidence = DR_Q16_ONE;
    SEED(dr_frm_fix_encode(&f, &fx));
    /* known-bad: NaN torque, infinite estimate, RTR, 29-bit, wrong DLC, error frame */
    (void)dr_odrv_encode_set_input_torque(&f, DR_NODE_SHOULDER, 0);
    SEED((f.data[0] = 0x00, f.data[1] = 0x00, f.data[2] = 0xC0, f.data[3] = 0x7F));
    (void)dr_odrv_encode_estimates(&f, DR_NODE_ELBOW, &e);
    SEED((f.data[4] = 0x00, f.data[5] = 0x00, f.data[6] = 0x80, f.data[7] = 0xFF));
    (void)dr_odrv_encode_estimates(&f, DR_NODE_ELBOW, &e);
    SEED(f.flags = HAL_CAN_RTR);
    SEED(f.flags = HAL_CAN_EFF);
    SEED(f.dlc = 7);
    SEED((f.flags = HAL_CAN_ERR, f.dlc = 8));
    put("can", "all_frames", all, na);
#undef SEED
}

static size_t f32rec(uint8_t *o, uint32_t a, uint32_t s, uint32_t v)
{
    uint32_t w[3] = {a, s, v};
    for (unsigned j = 0; j < 3u; j++)
        for (unsigned i = 0; i < 4u; i++)
            o[4u * j + i] = (uint8_t)(w[j] >> (8u * i));
    return 12u;
}

static void f32_seeds(void)
{
    static const uint32_t v[][3] = {
        {0x3F800000u, 65536u, 1u},           /* 1.0 */
        {0xBF800000u, 411775u, (uint32_t)-1}, /* -1.0, 2 pi */
        {0x7FC00000u, 65536u, 0u},           /* NaN */
        {0x7F800000u, 65536u, 0x7FFFFFFFu},  /* +inf */
        {0xFF800000u, 0x80000000u, 0x80000000u}, /* -inf, INT32_MIN */
        {0x00000001u, 65536u, 3u},           /* smallest subnormal */
        {0x7F7FFFFFu, 1u, 16777217u},        /* largest float */
        {0x46FFFE00u, 65536u, 33554435u},    /* 32767.0 */
        {0x47000000u, 65536u, 5u},           /* 32768.0: saturates */
        {0x37000000u, 65536u, 7u},           /* 2^-17: a tie at Q16 */
        {0x00010000u, 0u, 9u},               /* scale / divisor 0 */
    };
    static uint8_t all[sizeof v / sizeof v[0] * 12u];
    size_t na = 0;
    for (unsigned i = 0; i < sizeof v / sizeof v[0]; i++) {
        uint8_t r[12];
        char name[32];
        snprintf(name, sizeof name, "value_%02u", i);
        put("f32", name, r, f32rec(r, v[i][0], v[i][1], v[i][2]));
        na += f32rec(all + na, v[i][0], v[i][1], v[i][2]);
    }
    put("f32", "all_values", all, na);
}

static void lcm_seeds(void)
{
    static uint8_t b[4096];
    int n;
    devreach_fixation_t fx = {123456789, 7, 1, 0.25, -0.8, 0.9};
    n = devreach_fixation_t_encode(b, 0, sizeof b, &fx);
    put("lcm", "fixation", b, (size_t)n);
    fx.pan_rad = NAN; /* the port must reject it */
    n = devreach_fixation_t_encode(b, 0, sizeof b, &fx);
    put("lcm", "fixation_nan", b, (size_t)n);
    devreach_gaze_request_t g = {5, 9, 1};
    n = devreach_gaze_request_t_encode(b, 0, sizeof b, &g);
    put("lcm", "gaze_request", b, (size_t)n);
    devreach_map_cell_t c = {1, 37, 3, {0.1, 0.2, 0.3, 0.4}};
    n = devreach_map_cell_t_encode(b, 0, sizeof b, &c);
    put("lcm", "map_cell", b, (size_t)n);
    devreach_trial_t t;
    memset(&t, 0, sizeof t);
    t.trial = 51;
    t.settled = 1;
    t.updated = 1;
    t.c_issued[0] = 0.5;
    t.cell = 100;
    n = devreach_trial_t_encode(b, 0, sizeof b, &t);
    put("lcm", "trial", b, (size_t)n);
    devreach_arm_status_t a;
    memset(&a, 0, sizeof a);
    a.mode = 1;
    a.q_rad[0] = 0.3;
    a.can_rx = 1000;
    n = devreach_arm_status_t_encode(b, 0, sizeof b, &a);
    put("lcm", "arm_status", b, (size_t)n);
    devreach_sim_truth_t s;
    memset(&s, 0, sizeof s);
    s.hand_mm[0] = 200;
    s.trial = 3;
    n = devreach_sim_truth_t_encode(b, 0, sizeof b, &s);
    put("lcm", "sim_truth", b, (size_t)n);
    devreach_operator_clear_t oc = {77, DEVREACH_OPERATOR_CLEAR_T_ALL};
    n = devreach_operator_clear_t_encode(b, 0, sizeof b, &oc);
    put("lcm", "operator_clear", b, (size_t)n);
    oc.joints = 2;
    n = devreach_operator_clear_t_encode(b, 0, sizeof b, &oc);
    put("lcm", "operator_clear_elbow", b, (size_t)n);
    devreach_head_state_t hs = {5, 0.1, -0.7, 0.12, -0.69, 1, 0, 0.4};
    n = devreach_head_state_t_encode(b, 0, sizeof b, &hs);
    put("lcm", "head_state", b, (size_t)n);
    uint8_t px[4 * 3 * 2];
    for (unsigned i = 0; i < sizeof px; i++)
        px[i] = (uint8_t)(i * 37u);
    devreach_image_t im;
    memset(&im, 0, sizeof im);
    im.utime = 9;
    im.seq = 1;
    im.width = 4;
    im.height = 2;
    im.pixel_format = DEVREACH_IMAGE_T_RGB24;
    im.fx = im.fy = 100.0;
    im.cx = 2.0;
    im.cy = 1.0;
    im.size = (int32_t)sizeof px;
    im.data = px;
    n = devreach_image_t_encode(b, 0, sizeof b, &im);
    put("lcm", "image_rgb24", b, (size_t)n);
}

static void map_seeds(void)
{
    /* structured, all-zero body: two valid maps (header 8 bytes: flags, grid, read-out, seed) */
    uint8_t h[8] = {1, 2, 1, 0, 0x11, 0x22, 0x33, 0x44};
    put("map_load", "two_good_slots", h, sizeof h);
    static uint8_t b[8 + 2 * 1024];
    memcpy(b, h, sizeof h);
    memset(b + 8, 0, 2 * 1024);
    b[8 + 100] = 0x01; /* slot 0 torn at a cell: slot 1 must be used */
    put("map_load", "slot0_bitflip", b, 8 + 2 * 800);
    b[0] = 3; /* the same flip behind a fixed CRC: a valid but changed map */
    put("map_load", "slot0_bitflip_crcfixed", b, 8 + 2 * 800);
    /* unstructured: a real image (grid 4x3) as slot 0's bytes, slot 1 erased-ish */
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    cfg.n_pan = 4;
    cfg.n_tilt = 3;
    static dr_map_t m;
    dr_map_reset(&m, &cfg);
    dr_act_q16_t c[DR_N_PRIMS] = {DR_Q16_ONE / 2, DR_Q16_ONE / 4, 0, DR_Q16_ONE / 8};
    (void)dr_map_set(&m, &cfg, 5, c, 3);
    static uint8_t sb[2 * 512];
    hal_storage_mem_t mem;
    hal_storage_t *st = hal_storage_mem_init(&mem, sb, 512);
    uint32_t g = 0;
    if (dr_persist_save(st, &cfg, &m, &g) != 0) {
        fprintf(stderr, "mkseeds: save failed\n");
        exit(1);
    }
    uint32_t size = dr_persist_size(&cfg);
    uint8_t h2[8] = {0, 2, 1, 2, 0, 0, 0, 0};
    memcpy(b, h2, sizeof h2);
    memcpy(b + 8, hal_storage_mem_slot(&mem, 0), size);
    memset(b + 8 + size, 0xFF, size);
    put("map_load", "raw_image_4x3", b, 8 + 2 * (size_t)size);
    b[0] = 6; /* both CRCs fixed: slot 1 (0xFF) stays erased */
    b[8 + 8] = 5; /* n_pan 5 in the header behind a fixed CRC: DIMS */
    put("map_load", "raw_image_dims", b, 8 + 2 * (size_t)size);
    uint8_t e[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    put("map_load", "empty", e, sizeof e);
}

static void plant_seeds(void)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        exit(1);
    sim_plant_write_ini(f);
    fclose(f);
    /* fuzz_plant.c: an even length parses with keys optional, an odd one requires them all */
    char *b2 = malloc(len + 2u);
    if (!b2)
        exit(1);
    memcpy(b2, buf, len);
    b2[len] = '\n';
    b2[len + 1u] = '\n';
    size_t even = len % 2u ? len + 1u : len;
    put("plant", "default_ini", b2, even);
    put("plant", "default_ini_all", b2, even + 1u);
    free(b2);
    free(buf);
    static const char *small[] = {
        "[arm]\nlink_mm = 300, 300\nmass_kg = 1.0, 0.8\n",
        "[drivers]\ntorque_limit_nm = 5, 5\nnode_id = 1, 2\n",
        "[sim]\ndt_s = 0.001 ; 1 kHz\n# a comment\n",
        "[arm]\nlink_mm = 1e999, 300\n",
        "[arm]\nq_min_rad = 1, 1\nq_max_rad = 0, 0\n",
        "[camera]\nrings = 2.5\n",
        "[head\nposition_mm = 0, 0, 0\n",
        "arm.link_mm = nan, 300\n",
    };
    for (unsigned i = 0; i < sizeof small / sizeof small[0]; i++) {
        char name[32];
        snprintf(name, sizeof name, "small_%02u.ini", i);
        put("plant", name, small[i], strlen(small[i]));
    }
}

/* fuzz_app.c: operation lists (see its header). */
static size_t op_frame(uint8_t *o, const hal_can_frame_t *f)
{
    o[0] = 0;
    return 1u + rec(o + 1, f);
}

static size_t op_u32(uint8_t *o, uint32_t v)
{
    for (unsigned i = 0; i < 4u; i++)
        o[i] = (uint8_t)(v >> (8u * i));
    return 4u;
}

static size_t op_fix(uint8_t *o, uint32_t t_us, uint32_t seq, uint8_t kind, int32_t pan,
                     int32_t tilt, int32_t conf)
{
    size_t n = 0;
    o[n++] = 1;
    n += op_u32(o + n, t_us);
    n += op_u32(o + n, seq);
    o[n++] = kind;
    n += op_u32(o + n, (uint32_t)pan);
    n += op_u32(o + n, (uint32_t)tilt);
    n += op_u32(o + n, (uint32_t)conf);
    return n;
}

static size_t op_ticks(uint8_t *o, uint8_t n)
{
    o[0] = 2;
    o[1] = n;
    o[2] = 0; /* the middle of the joint ranges */
    o[3] = 0;
    return 4u;
}

static void app_seeds(void)
{
    static uint8_t b[2048];
    size_t n = 0;
    b[n++] = 0;
    for (int i = 0; i < 8; i++)
        n += op_ticks(b + n, 15);
    put("app", "ticks", b, n);

    /* a target fixation after start-up (t = 21 ms), then time to reach */
    n = 0;
    b[n++] = 0;
    n += op_fix(b + n, 21000u, 1u, 0u, DR_Q16_ONE / 5, -DR_Q16_ONE * 4 / 5, DR_Q16_ONE);
    for (int i = 0; i < 30; i++)
        n += op_ticks(b + n, 15);
    n += op_fix(b + n, 500000u, 2u, 1u, DR_Q16_ONE / 4, -DR_Q16_ONE * 3 / 4, DR_Q16_ONE);
    for (int i = 0; i < 10; i++)
        n += op_ticks(b + n, 15);
    put("app", "target_then_hand", b, n);

    /* bad frames: NaN estimate, heartbeat with an axis error, unknown id, bus-off, clear */
    n = 0;
    b[n++] = 0;
    hal_can_frame_t f;
    dr_odrv_estimates_t e = {DR_Q16_ONE / 2, 0};
    (void)dr_odrv_encode_estimates(&f, DR_NODE_SHOULDER, &e);
    f.data[3] = 0x7F;
    f.data[2] = 0xC0;
    n += op_frame(b + n, &f);
    n += op_ticks(b + n, 3);
    dr_odrv_heartbeat_t hb = {0x100u, DR_ODRV_AXIS_STATE_CLOSED_LOOP_CONTROL, 0, 0};
    (void)dr_odrv_encode_heartbeat(&f, DR_NODE_ELBOW, &hb);
    n += op_frame(b + n, &f);
    n += op_ticks(b + n, 3);
    f.id = 0x7FF;
    n += op_frame(b + n, &f);
    b[n++] = 3;
    b[n++] = 3; /* bus-off */
    n += op_ticks(b + n, 10);
    b[n++] = 5; /* clear faults */
    n += op_ticks(b + n, 15);
    b[n++] = 6;
    b[n++] = 200; /* 200 ms without estimates */
    n += op_ticks(b + n, 5);
    put("app", "bad_frames", b, n);

    /* CAN fixations on (targets without LCM) */
    n = 0;
    b[n++] = 1;
    hal_fixation_t fx = {0};
    fx.seq = 1;
    fx.pan = DR_Q16_ONE / 5;
    fx.tilt = -DR_Q16_ONE * 4 / 5;
    fx.confidence = DR_Q16_ONE;
    (void)dr_frm_fix_encode(&f, &fx);
    n += op_frame(b + n, &f);
    for (int i = 0; i < 20; i++)
        n += op_ticks(b + n, 15);
    b[n++] = 4;
    b[n++] = 1; /* evaluate */
    n += op_ticks(b + n, 15);
    put("app", "can_fixation", b, n);
}

/* fuzz_sim_drv.c: 15-byte records (time step, frame). */
static void sim_drv_seeds(void)
{
    static uint8_t b[16 * 15];
    size_t n = 0;
    hal_can_frame_t f[8];
    unsigned k = 0;
    (void)dr_odrv_encode_set_controller_mode(&f[k++], DR_NODE_SHOULDER, 1u, 1u);
    (void)dr_odrv_encode_set_axis_state(&f[k++], DR_NODE_SHOULDER, 8u);
    (void)dr_odrv_encode_set_input_torque(&f[k++], DR_NODE_SHOULDER, 2 * DR_Q16_ONE);
    (void)dr_odrv_encode_set_input_torque(&f[k++], DR_NODE_SHOULDER, -50 * DR_Q16_ONE);
    (void)dr_odrv_encode_set_input_torque(&f[k], DR_NODE_SHOULDER, 0);
    f[k].data[2] = 0xC0; /* NaN */
    f[k++].data[3] = 0x7F;
    (void)dr_odrv_encode_clear_errors(&f[k++], DR_NODE_SHOULDER);
    (void)dr_odrv_encode_estop(&f[k++], DR_NODE_SHOULDER);
    (void)dr_odrv_encode_set_axis_state(&f[k++], DR_NODE_SHOULDER, 1u);
    b[n++] = 0; /* driver of joint 0 */
    for (unsigned i = 0; i < k; i++) {
        b[n++] = 2; /* 1 ms later */
        n += rec(b + n, &f[i]);
    }
    put("sim_drv", "arm_torque_stop", b, n);
    b[1 + 2 * 15] = 250; /* 125 ms without a command before the first torque: the watchdog */
    put("sim_drv", "watchdog", b, n);
}

/* fuzz_socketcan.c: 13-byte error-frame records (can_id, data[8], state). */
static void socketcan_seeds(void)
{
    static const uint8_t recs[][13] = {
        {0x40, 0, 0, 0x20, 0, 0, 0, 0, 0, 0, 0, 0, 0},       /* bus-off */
        {0x04, 0, 0, 0x20, 0, 0x04, 0, 0, 0, 0, 0, 0, 0},    /* controller: rx warning */
        {0x04, 0, 0, 0x20, 0, 0x20, 0, 0, 0, 0, 0, 0, 1},    /* controller: tx passive */
        {0x04, 0, 0, 0x20, 0, 0x01, 0, 0, 0, 0, 0, 0, 0},    /* controller: rx overflow */
        {0x00, 0x01, 0, 0x20, 0, 0, 0, 0, 0, 0, 0, 0, 3},    /* restarted */
        {0x00, 0x02, 0, 0x20, 0, 0, 0, 0, 0, 0, 130, 12, 0}, /* error counters: passive */
        {0x20, 0, 0, 0x20, 0, 0, 0, 0, 0, 0, 0, 0, 0},       /* no ACK */
    };
    uint8_t all[sizeof recs];
    for (unsigned i = 0; i < sizeof recs / sizeof recs[0]; i++) {
        char name[32];
        snprintf(name, sizeof name, "errframe_%02u", i);
        put("socketcan", name, recs[i], sizeof recs[i]);
        memcpy(all + 13u * i, recs[i], 13);
    }
    put("socketcan", "all_errframes", all, sizeof all);
}

/* fuzz_gaze.c: an LCM gaze request per kind (and a bad kind), and the same request as frame
 * records (DLC byte + 8 data bytes) after the LCM bytes. */
static void gaze_seeds(void)
{
    static const int8_t kinds[] = {DEVREACH_GAZE_REQUEST_T_TARGET, DEVREACH_GAZE_REQUEST_T_HAND,
                                   7};
    static const char *const names[] = {"target", "hand", "bad_kind"};
    for (unsigned k = 0; k < 3u; k++) {
        uint8_t b[64];
        devreach_gaze_request_t g = {1000 + (int64_t)k, 40 + (int32_t)k, kinds[k]};
        int n = devreach_gaze_request_t_encode(b, 0, sizeof b, &g);
        put("gaze", names[k], b, (size_t)n);
    }
    uint8_t r[4 * 9];
    hal_can_frame_t f;
    for (unsigned k = 0; k < 4u; k++) {
        memset(&f, 0, sizeof f);
        (void)dr_frm_gaze_encode(&f, (uint8_t)(k % 2u), 1234u + k);
        r[9u * k] = k == 3u ? 5u : 8u; /* the last with a short DLC */
        memcpy(r + 9u * k + 1u, f.data, 8);
    }
    r[9u * 2u + 1u] = 2u; /* look_at 2: outside the frame's [0, 1] */
    put("gaze", "frames", r, sizeof r);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s CORPUS_DIR (tests/fuzz/corpus)\n", argv[0]);
        return 2;
    }
    root = argv[1];
    if (mkdir(root, 0755) != 0 && errno != EEXIST) {
        perror(root);
        return 1;
    }
    can_seeds();
    f32_seeds();
    lcm_seeds();
    map_seeds();
    plant_seeds();
    socketcan_seeds();
    app_seeds();
    sim_drv_seeds();
    gaze_seeds();
    printf("seeds written under %s\n", root);
    return 0;
}
