/* fuzz_lcm.c: every LCM message decoder of devreach (the lcm-gen C decoders of
 * the .lcm files of tools/lcmtypes, library dr_lcmtypes) on arbitrary bytes.
 *
 * Input: one LCM payload (fingerprint + fields), tried as each of the six types. Properties:
 *   - decode returns < 0 or the number of bytes it read, never more than it was given;
 *   - a payload that decodes encodes back to exactly the bytes it was read from (encoded size
 *     equal, bytes equal), and the re-encoded payload decodes to the same size again;
 *   - decode_cleanup after every successful decode (ASan: no leak, no double free). */
#include <string.h>

#include "devreach_arm_status_t.h"
#include "devreach_fixation_t.h"
#include "devreach_gaze_request_t.h"
#include "devreach_map_cell_t.h"
#include "devreach_sim_truth_t.h"
#include "devreach_trial_t.h"
#include "tests/fuzz/fuzz.h"

#define MAX_MSG 4096

/* decode, encode back, compare, decode again, cleanup: one macro per lcm-gen type. */
#define FUZZ_LCM_TYPE(T)                                                                           \
    static void check_##T(const uint8_t *data, int size)                                           \
    {                                                                                              \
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

FUZZ_LCM_TYPE(devreach_arm_status_t)
FUZZ_LCM_TYPE(devreach_fixation_t)
FUZZ_LCM_TYPE(devreach_gaze_request_t)
FUZZ_LCM_TYPE(devreach_map_cell_t)
FUZZ_LCM_TYPE(devreach_sim_truth_t)
FUZZ_LCM_TYPE(devreach_trial_t)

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
    return 0;
}
