/* crc32.c: CRC-32 (reflected 0xEDB88320), nibble table: 64 bytes of const data. */
#include "firmware/crc32.h"

static const uint32_t k_crc_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
    0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
    0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};

/* crc = (crc >> 4) ^ T[(crc ^ nibble) & 15], low nibble first, per byte. */
uint32_t dr_crc32_update(uint32_t crc, const void *buf, uint32_t len)
{
    const uint8_t *p = (const uint8_t *)buf;
    for (uint32_t i = 0; i < len; i++) {
        crc ^= p[i];
        crc = (crc >> 4) ^ k_crc_nibble[crc & 15u];
        crc = (crc >> 4) ^ k_crc_nibble[crc & 15u];
    }
    return crc;
}

/* final = crc ^ 0xFFFFFFFF. */
uint32_t dr_crc32_final(uint32_t crc)
{
    return crc ^ 0xFFFFFFFFu;
}

/* CRC-32 of one buffer. */
uint32_t dr_crc32(const void *buf, uint32_t len)
{
    return dr_crc32_final(dr_crc32_update(DR_CRC32_INIT, buf, len));
}
