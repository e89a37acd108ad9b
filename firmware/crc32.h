/* crc32.h: CRC-32 (IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, init and final XOR
 * 0xFFFFFFFF; check value of "123456789" is 0xCBF43926). Incremental. */
#ifndef DR_CRC32_H
#define DR_CRC32_H

#include <stdint.h>

#define DR_CRC32_INIT 0xFFFFFFFFu

/* Feed len bytes of buf into a running CRC (start from DR_CRC32_INIT). */
uint32_t dr_crc32_update(uint32_t crc, const void *buf, uint32_t len);

/* Final value of a running CRC (crc ^ 0xFFFFFFFF). */
uint32_t dr_crc32_final(uint32_t crc);

/* CRC-32 of one buffer. */
uint32_t dr_crc32(const void *buf, uint32_t len);

#endif
