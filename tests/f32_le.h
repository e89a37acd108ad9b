/* f32_le.h: a CAN payload's little-endian IEEE-754 float32 as a C float, and back, for the tests
 * and fuzz harnesses that read or rewrite frames on the bus (the firmware's own integer-only
 * codec is firmware/can/f32.h; this is the independent host-side reading of the same bytes). */
#ifndef DR_TESTS_F32_LE_H
#define DR_TESTS_F32_LE_H

#include <stdint.h>
#include <string.h>

/* The float32 at d[0..3], little-endian. */
static inline float dr_test_f32_get(const uint8_t *d)
{
    uint32_t b = (uint32_t)d[0] | (uint32_t)d[1] << 8 | (uint32_t)d[2] << 16 |
                 (uint32_t)d[3] << 24;
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* f as little-endian float32 into d[0..3]. */
static inline void dr_test_f32_put(uint8_t *d, float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    for (unsigned i = 0; i < 4u; i++)
        d[i] = (uint8_t)(b >> (8u * i));
}

#endif
