/* fuzz_lcm.c: every LCM message decoder of devreach (the lcm-gen C decoders of
 * the .lcm files of tools/lcmtypes, library dr_lcmtypes) on arbitrary bytes.
 *
 * Input: one LCM payload (fingerprint + fields), tried as each of the nine types. Properties:
 *   - decode returns < 0 or the number of bytes it read, never more than it was given;
 *   - a payload that decodes encodes back to exactly the bytes it was read from (encoded size
 *     equal, bytes equal), and the re-encoded payload decodes to the same size again;
 *   - decode_cleanup after every successful decode (ASan: no leak, no double free).
 * With hal/linux (DR_FUZZ_HAVE_HAL_LINUX), also the firmware's LCM intake, hal/linux/lcm_port.c:
 *   - hal_lcm_fixation_from_msg on every decoded fixation: HAL_LCM_OK with kind 0/1, |pan|,
 *     |tilt| <= pi and confidence in [0, 1] in Q15.16, or a HAL_LCM_E* code with the output
 *     untouched, and the code agrees with the message (non-finite, kind, range);
 *   - the whole receive path, the port's intake reset per input: the bytes published on
 *     DEVREACH_FIXATION of an in-process LCM ("memq://"), hal_lcm_pump (handles exactly that
 *     message, no error), hal_fix_poll: the message is either queued or counted as rejected
 *     by one reason, it is queued exactly when it decodes to its whole length and converts,
 *     and what is polled is in range;
 *   - the operator clear (DEVREACH_OPERATOR_CLEAR): hal_lcm_operator_clear_from_msg gives a
 *     mask of the arm's joints or 0xFF, or HAL_LCM_ERANGE with the output untouched; the same
 *     bytes published on that channel are taken exactly when they decode to their whole
 *     length with a valid mask, else counted in clear_rejected, never in the fixations'. */
#include <math.h>
#include <string.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_head_state_t.h"
#include "devreach_image_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_operator_clear_t.h"
#include "devreach_sim_truth_t.h"
#include "devreach_trial_t.h"
#include "tests/fuzz/fuzz.h"
#ifdef DR_FUZZ_HAVE_HAL_LINUX
#include "hal/linux/lcm_port.h"
#endif

#define MAX_MSG 4096

/* lcm-gen's decoder of a variable-length array trusts the length field: a negative one goes to
 * malloc (a huge size) and then memcpy, a zero one calls memcpy(NULL, .., 0) (undefined
 * behaviour, UBSan stops there). devreach_image_t is the one type with such an array,
 * and its one receiver, tools/head/head_frame.cpp (dr_head_frame_decode_msg, fuzzed by
 * fuzz_head_frame), checks the length before decoding, as this guard does: size at byte 84
 * (fingerprint 8, utime 8, five int32 20, six doubles 48), data from byte 88. */
static int image_len_ok(const uint8_t *data, int size)
{
    if (size < 88)
        return 1; /* too short: the decoder refuses it before the array */
    int32_t n = (int32_t)((uint32_t)data[84] << 24 | (uint32_t)data[85] << 16 |
                          (uint32_t)data[86] << 8 | (uint32_t)data[87]);
    return n > 0 && n <= size - 88;
}

static int no_guard(const uint8_t *data, int size)
{
    (void)data;
    (void)size;
    return 1;
}

/* decode, encode back, compare, decode again, cleanup: one macro per lcm-gen type (GUARD: the
 * check a receiver must make before lcm-gen's decoder, no_guard for fixed-size types). */
#define FUZZ_LCM_TYPE(T, GUARD)                                                                    \
    static void check_##T(const uint8_t *data, int size)                                           \
    {                                                                                              \
        if (!GUARD(data, size))                                                                    \
            return;                                                                                \
        T m;                                                                                       \
        memset(&m, 0, sizeof m);                                                                   \
        int n = T##_decode(data, 0, size, &m);                                                     \
        if (n < 0)                                                                                 \
            return;                                                                                \
        FUZZ_CHECK(n <= size);                                                                     \
        int es = T##_encoded_size(&m);                                                             \
        FUZZ_CHECK(es == n);                                                                       \
        static uint8_t out[MAX_MSG];                                                               \
        FUZZ_CHECK(es <= MAX_MSG);                                                                 \
        int w = T##_encode(out, 0, MAX_MSG, &m);                                                   \
        FUZZ_CHECK(w == n);                                                                        \
        FUZZ_CHECK(memcmp(out, data, (size_t)n) == 0);                                             \
        T m2;                                                                                      \
        memset(&m2, 0, sizeof m2);                                                                 \
        FUZZ_CHECK(T##_decode(out, 0, w, &m2) == n);                                               \
        FUZZ_CHECK(T##_encode(out, 0, n - 1, &m2) < 0); /* short buffer refused */                 \
        T##_decode_cleanup(&m2);                                                                   \
        T##_decode_cleanup(&m);                                                                    \
    }

FUZZ_LCM_TYPE(devreach_arm_status_t, no_guard)
FUZZ_LCM_TYPE(devreach_fixation_t, no_guard)
FUZZ_LCM_TYPE(devreach_gaze_request_t, no_guard)
FUZZ_LCM_TYPE(devreach_map_cell_t, no_guard)
FUZZ_LCM_TYPE(devreach_sim_truth_t, no_guard)
FUZZ_LCM_TYPE(devreach_trial_t, no_guard)
FUZZ_LCM_TYPE(devreach_head_state_t, no_guard)
FUZZ_LCM_TYPE(devreach_image_t, image_len_ok)
FUZZ_LCM_TYPE(devreach_operator_clear_t, no_guard)

#ifdef DR_FUZZ_HAVE_HAL_LINUX
#define PI_Q16 205888 /* round(pi * 65536) + 1: the largest |angle| after rounding */

static void check_fix_values(const hal_fixation_t *f)
{
    FUZZ_CHECK(f->kind <= 1u);
    FUZZ_CHECK(f->pan >= -PI_Q16 && f->pan <= PI_Q16);
    FUZZ_CHECK(f->tilt >= -PI_Q16 && f->tilt <= PI_Q16);
    FUZZ_CHECK(f->confidence >= 0 && f->confidence <= DR_Q16_ONE);
}

static void check_port_convert(const uint8_t *data, int size)
{
    devreach_fixation_t m;
    if (devreach_fixation_t_decode(data, 0, size, &m) < 0)
        return;
    hal_fixation_t f, before;
    memset(&f, 0x5A, sizeof f);
    before = f;
    int rc = hal_lcm_fixation_from_msg(&f, &m);
    int finite = isfinite(m.pan_rad) && isfinite(m.tilt_rad) && isfinite(m.confidence);
    int kind_ok = m.kind == 0 || m.kind == 1;
    if (!finite)
        FUZZ_CHECK(rc == HAL_LCM_ENONFINITE);
    else if (!kind_ok)
        FUZZ_CHECK(rc == HAL_LCM_EKIND);
    else
        FUZZ_CHECK(rc == HAL_LCM_OK || rc == HAL_LCM_ERANGE);
    if (rc == HAL_LCM_OK) {
        check_fix_values(&f);
        FUZZ_CHECK(f.seq == (uint32_t)m.seq);
    } else {
        FUZZ_CHECK(memcmp(&f, &before, sizeof f) == 0);
    }
    devreach_fixation_t_decode_cleanup(&m);
}

/* The receive path over LCM's in-process provider, opened once, the intake reset per input
 * (the verdict on an input never depends on the inputs before it: a failure replays from its
 * input alone; LCM's own queue is drained by every input). */
static void check_port_path(const uint8_t *data, int size)
{
    static hal_lcm_t port;
    static int state; /* 0 not opened, 1 open, -1 unavailable */
    if (state == 0) {
        state = hal_lcm_open(&port, "memq://") == HAL_OK ? 1 : -1;
        hal_lcm_set_log(&port, NULL);
    }
    if (state < 0)
        return;
    hal_lcm_reset_intake(&port);
    /* inputs of odd length also through the age limit (utime against CLOCK_MONOTONIC: any
     * int64 the sender puts there) */
    hal_lcm_cfg_t cfg;
    hal_lcm_cfg_default(&cfg);
    cfg.max_age_us = (size & 1) ? 1000000u : 0u;
    hal_lcm_set_cfg(&port, &cfg);
    FUZZ_CHECK(lcm_publish(port.lcm, HAL_LCM_CH_FIXATION, data, (unsigned)size) == 0);
    FUZZ_CHECK(hal_lcm_pump(&port, 0) == 1); /* the one message, whatever it holds */
    FUZZ_CHECK(port.pump_errors == 0u);
    uint32_t polled = 0, rejected = 0;
    for (;;) {
        hal_fixation_t f;
        uint32_t rej = 0;
        int rc = hal_fix_poll(&port.fix, &f, &rej);
        FUZZ_CHECK(rc == 0 || rc == 1);
        rejected += rej;
        if (rc == 0)
            break;
        polled++;
        check_fix_values(&f);
    }
    FUZZ_CHECK(port.received == 1u);
    FUZZ_CHECK(polled + rejected == 1u);
    FUZZ_CHECK(hal_lcm_rejected_total(&port) == rejected);
    /* decoded exactly (no byte left over) and converted <=> queued */
    devreach_fixation_t m;
    int n = devreach_fixation_t_decode(data, 0, size, &m);
    hal_fixation_t f2;
    int ok = n == size && hal_lcm_fixation_from_msg(&f2, &m) == HAL_LCM_OK;
    if (n >= 0)
        devreach_fixation_t_decode_cleanup(&m);
    FUZZ_CHECK(polled <= (ok ? 1u : 0u)); /* the age limit may refuse a good one */
    FUZZ_CHECK(polled + port.rej_stale == (ok ? 1u : 0u));
    FUZZ_CHECK(port.rej_decode == (n == size ? 0u : 1u));
    FUZZ_CHECK(hal_lcm_pump(&port, 0) == 0); /* nothing left in LCM's queue */

    /* the operator clear: conversion, then the same bytes on its channel */
    devreach_operator_clear_t oc;
    int nc = devreach_operator_clear_t_decode(data, 0, size, &oc);
    int clear_ok = 0;
    if (nc >= 0) {
        uint8_t j = 0xA5;
        int rcc = hal_lcm_operator_clear_from_msg(&j, &oc);
        FUZZ_CHECK(rcc == HAL_LCM_OK || rcc == HAL_LCM_ERANGE);
        if (rcc == HAL_LCM_OK)
            FUZZ_CHECK(j == 0xFFu || (j != 0u && j < (1u << DR_N_JOINTS)));
        else
            FUZZ_CHECK(j == 0xA5u);
        clear_ok = nc == size && rcc == HAL_LCM_OK;
        devreach_operator_clear_t_decode_cleanup(&oc);
    }
    static int clear_on;
    if (!clear_on)
        clear_on = hal_lcm_enable_operator_clear(&port) == HAL_OK ? 1 : -1;
    if (clear_on < 0)
        return;
    uint8_t taken;
    (void)hal_lcm_take_operator_clear(&port, &taken); /* nothing from before this input */
    cfg.max_age_us = 0u;
    hal_lcm_set_cfg(&port, &cfg);
    uint32_t r0 = port.clear_received, j0 = port.clear_rejected, f0 = hal_lcm_rejected_total(&port);
    FUZZ_CHECK(lcm_publish(port.lcm, HAL_LCM_CH_OPERATOR_CLEAR, data, (unsigned)size) == 0);
    FUZZ_CHECK(hal_lcm_pump(&port, 0) == 1);
    FUZZ_CHECK(port.clear_received == r0 + 1u);
    int took = hal_lcm_take_operator_clear(&port, &taken);
    FUZZ_CHECK(took == clear_ok);
    FUZZ_CHECK(port.clear_rejected == j0 + (clear_ok ? 0u : 1u));
    FUZZ_CHECK(hal_lcm_rejected_total(&port) == f0);
    if (took)
        FUZZ_CHECK(taken == 0xFFu || (taken != 0u && taken < (1u << DR_N_JOINTS)));
}
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > MAX_MSG)
        return 0;
    int n = (int)size;
    check_devreach_arm_status_t(data, n);
    check_devreach_fixation_t(data, n);
    check_devreach_gaze_request_t(data, n);
    check_devreach_map_cell_t(data, n);
    check_devreach_sim_truth_t(data, n);
    check_devreach_trial_t(data, n);
    check_devreach_head_state_t(data, n);
    check_devreach_image_t(data, n);
    check_devreach_operator_clear_t(data, n);
#ifdef DR_FUZZ_HAVE_HAL_LINUX
    check_port_convert(data, n);
    check_port_path(data, n);
#endif
    return 0;
}
