/* fuzz_socketcan.c: the pure parts of hal/linux's SocketCAN port on arbitrary input: the
 * error-frame classification (hal_socketcan_classify) and the filter translation
 * (hal_socketcan_filters_to_kernel).
 *
 * Input: 13-byte records: error can_id (4 bytes), data (8 bytes), current state (1 byte, % 5);
 * then the whole input read as up to 40 filters of 8 bytes (id, mask). Properties:
 *   - the state after an error frame is a hal_can_state_t; CAN_ERR_BUSOFF (0x40) always gives
 *     bus-off; a frame with no class bits leaves the state as it was; the overrun counter grows
 *     by at most one per frame;
 *   - filters: n > 32 is refused, n == 0 gives one accept-all entry, otherwise each kernel
 *     entry keeps only identifier bits (29) and its id has no bit outside its mask. */
#include <string.h>

#include "hal/linux/can_socketcan.h"
#include "tests/fuzz/fuzz.h"

#define ERR_BUSOFF 0x00000040u   /* linux/can/error.h CAN_ERR_BUSOFF */
#define ERR_CLASS_MASK 0x1FFFFFFFu /* CAN_ERR_MASK */
#define EFF_MASK 0x1FFFFFFFu

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hal_can_state_t st = HAL_CAN_ACTIVE;
    for (size_t off = 0; off + 13u <= size; off += 13u) {
        uint32_t id = fuzz_u32(data, size, off);
        uint8_t d[8];
        memcpy(d, data + off + 4u, 8);
        hal_can_state_t cur = (hal_can_state_t)(data[off + 12u] % 5u);
        uint32_t ov = 7u;
        hal_can_state_t r = hal_socketcan_classify(id, d, cur, &ov);
        FUZZ_CHECK((unsigned)r <= (unsigned)HAL_CAN_DOWN);
        FUZZ_CHECK(ov == 7u || ov == 8u);
        if (id & ERR_BUSOFF)
            FUZZ_CHECK(r == HAL_CAN_BUS_OFF);
        if ((id & ERR_CLASS_MASK) == 0u)
            FUZZ_CHECK(r == cur);
        FUZZ_CHECK(hal_socketcan_classify(id, d, cur, NULL) == r);
        st = hal_socketcan_classify(id, d, st, NULL);
        FUZZ_CHECK((unsigned)st <= (unsigned)HAL_CAN_DOWN);
    }
    hal_can_filter_t in[40];
    unsigned n = (unsigned)(size / 8u);
    if (n > 40u)
        n = 40u;
    for (unsigned i = 0; i < n; i++) {
        in[i].id = fuzz_u32(data, size, 8u * i);
        in[i].mask = fuzz_u32(data, size, 8u * i + 4u);
    }
    uint32_t out[40][2];
    int k = hal_socketcan_filters_to_kernel(out, in, n);
    if (n > HAL_SOCKETCAN_MAX_FILTERS) {
        FUZZ_CHECK(k == HAL_EINVAL);
    } else if (n == 0u) {
        FUZZ_CHECK(k == 1 && out[0][0] == 0u && out[0][1] == 0u);
    } else {
        FUZZ_CHECK(k == (int)n);
        for (unsigned i = 0; i < n; i++) {
            FUZZ_CHECK((out[i][1] & ~EFF_MASK) == 0u);
            FUZZ_CHECK((out[i][0] & ~out[i][1]) == 0u);
            FUZZ_CHECK(out[i][1] == (in[i].mask & EFF_MASK));
        }
    }
    return 0;
}
