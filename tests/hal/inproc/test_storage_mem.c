/* test_storage_mem.c: hal/inproc/storage_mem.c: two slots, flash semantics, bounds, and the
 * torn-write hook. */
#include <string.h>

#include "hal/inproc/storage_mem.h"
#include "tests/testlib.h"

int main(void)
{
    static uint8_t buf[2 * 256];
    hal_storage_mem_t m;
    hal_storage_t *s = hal_storage_mem_init(&m, buf, 256);
    CHECK_EQ(hal_storage_slot_size(s), 256u);
    uint8_t r[16], w[16];
    CHECK_EQ(hal_storage_read(s, 0, 0, r, 16), HAL_OK);
    CHECK_EQ(r[0], 0xFF);
    for (int i = 0; i < 16; i++)
        w[i] = (uint8_t)(i * 17);
    CHECK_EQ(hal_storage_write(s, 1, 240, w, 16), HAL_OK);
    CHECK_EQ(hal_storage_read(s, 1, 240, r, 16), HAL_OK);
    CHECK(memcmp(r, w, 16) == 0);
    CHECK_EQ(hal_storage_read(s, 0, 240, r, 16), HAL_OK); /* the other slot is untouched */
    CHECK_EQ(r[1], 0xFF);
    /* bounds */
    CHECK_EQ(hal_storage_write(s, 1, 241, w, 16), HAL_EINVAL);
    CHECK_EQ(hal_storage_read(s, 2, 0, r, 1), HAL_EINVAL);
    CHECK_EQ(hal_storage_read(s, 0, 0xFFFFFFF0u, r, 16), HAL_EINVAL);
    CHECK_EQ(hal_storage_erase(s, 2), HAL_EINVAL);
    /* flash: writing without erase can only clear bits */
    uint8_t ones = 0xF0;
    CHECK_EQ(hal_storage_write(s, 1, 241, &ones, 1), HAL_OK);
    CHECK_EQ(hal_storage_read(s, 1, 241, r, 1), HAL_OK);
    CHECK_EQ(r[0], 17 & 0xF0);
    CHECK_EQ(hal_storage_erase(s, 1), HAL_OK);
    CHECK_EQ(hal_storage_read(s, 1, 241, r, 1), HAL_OK);
    CHECK_EQ(r[0], 0xFF);
    /* torn write after 5 bytes */
    hal_storage_mem_fail_after(&m, 5);
    CHECK_EQ(hal_storage_write(s, 0, 0, w, 3), HAL_OK);
    CHECK_EQ(hal_storage_write(s, 0, 3, w + 3, 4), HAL_EIO);
    CHECK_EQ(hal_storage_read(s, 0, 0, r, 8), HAL_OK);
    CHECK(memcmp(r, w, 5) == 0);
    CHECK_EQ(r[5], 0xFF);
    CHECK_EQ(hal_storage_write(s, 0, 8, w, 1), HAL_EIO);
    CHECK_EQ(m.failures, 2u);
    hal_storage_mem_fail_after(&m, HAL_STORAGE_MEM_NO_FAIL);
    CHECK_EQ(hal_storage_write(s, 0, 8, w, 1), HAL_OK);
    CHECK_EQ(hal_storage_sync(s, 0), HAL_OK);
    CHECK_EQ(m.syncs, 1u);
    CHECK(hal_storage_mem_slot(&m, 1) == buf + 256);
    CHECK(hal_storage_mem_slot(&m, 2) == NULL);
    return dr_test_end();
}
