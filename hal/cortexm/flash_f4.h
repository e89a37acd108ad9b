/* flash_f4.h: hal/storage.h over two STM32F405/407 flash sectors (the map's two slots).
 *
 * Default slots: sectors 10 and 11 of a 1 MB part (0x080C0000 and 0x080E0000, 128 KB each),
 * outside the image (the linker script ends the FLASH region at 0x080C0000). Erasing a 128 KB
 * sector takes 1-2 s (RM0090 / datasheet t_ERASE128KB) and stalls every fetch from flash, the
 * SysTick interrupt included: the firmware saves the map only with the drivers disarmed
 * (shutdown, or an explicit save in IDLE). Writes are byte or word programs (PSIZE x8 / x32,
 * VDD 2.7-3.6 V), each verified by reading back; programming a byte that is not erased (0xFF)
 * is refused with HAL_EIO, like a torn write.
 *
 * Each operation: unlock (KEY1, KEY2, until CR.LOCK reads 0), clear EOP and the error flags
 * (until they read 0), start it with EOPIE set (EOP then marks its successful end; the FLASH
 * interrupt stays disabled in the NVIC), wait until EOP or an error flag is set and BSY is clear,
 * lock, reset the ART caches. The controller's base address is in the configuration (the
 * target tests run the driver unchanged against a model of the controller). */
#ifndef HAL_FLASH_F4_H
#define HAL_FLASH_F4_H

#include <stdint.h>

#include "hal/storage.h"

typedef struct {
    uint32_t ctrl;                      /* FLASH interface registers (0x40023C00) */
    uint32_t addr[HAL_STORAGE_SLOTS];   /* slot start addresses (sector starts) */
    uint8_t sector[HAL_STORAGE_SLOTS];  /* their sector numbers (FLASH_CR.SNB) */
    uint32_t slot_size;                 /* bytes per slot (<= sector size) */
} hal_flash_f4_cfg_t;

typedef struct {
    hal_flash_f4_cfg_t cfg;
    uint32_t erases, writes, errors;    /* counters */
} hal_flash_f4_t;

/* Defaults: sectors 10 and 11 of a 1 MB STM32F405/407, 128 KB slots. */
void hal_flash_f4_cfg_default(hal_flash_f4_cfg_t *cfg);

/* Bind *fl to cfg (no flash access). */
void hal_flash_f4_init(hal_flash_f4_t *fl, const hal_flash_f4_cfg_t *cfg);

/* A hal_storage_t over fl. */
hal_storage_t hal_flash_f4_port(hal_flash_f4_t *fl);

#endif
