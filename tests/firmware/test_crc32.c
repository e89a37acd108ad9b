/* test_crc32.c: firmware/crc32.c against the CRC-32 check value and a bitwise reference. */
#include <stdint.h>

#include "firmware/crc32.h"
#include "tests/testlib.h"

/* Reference: the textbook bit-at-a-time reflected CRC-32. */
static uint32_t ref_crc32(const uint8_t *p, uint32_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    for (uint32_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    }
    return ~c;
}

int main(void)
{
    const uint8_t check[] = "123456789";
    CHECK_EQ(dr_crc32(check, 9), 0xCBF43926u);
    CHECK_EQ(dr_crc32(check, 0), 0u);
    uint8_t buf[257];
    uint32_t x = 12345u;
    for (int i = 0; i < 257; i++) {
        x = x * 1103515245u + 12345u;
        buf[i] = (uint8_t)(x >> 16);
    }
    CHECK_EQ(dr_crc32(buf, 257), ref_crc32(buf, 257));
    /* incremental in uneven pieces = one shot */
    uint32_t c = DR_CRC32_INIT;
    c = dr_crc32_update(c, buf, 1);
    c = dr_crc32_update(c, buf + 1, 100);
    c = dr_crc32_update(c, buf + 101, 156);
    CHECK_EQ(dr_crc32_final(c), ref_crc32(buf, 257));
    /* a single flipped bit anywhere changes the CRC */
    int all_differ = 1;
    uint32_t base = dr_crc32(buf, 64);
    for (int i = 0; i < 64 * 8; i++) {
        buf[i / 8] ^= (uint8_t)(1u << (i % 8));
        if (dr_crc32(buf, 64) == base)
            all_differ = 0;
        buf[i / 8] ^= (uint8_t)(1u << (i % 8));
    }
    CHECK(all_differ);
    return dr_test_end();
}
