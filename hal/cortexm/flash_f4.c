/* flash_f4.c: the map's two slots in two STM32F4 flash sectors (see flash_f4.h). */
#include "hal/cortexm/flash_f4.h"

#include <string.h>

#include "hal/cortexm/stm32f4_regs.h"

#define BUSY_LOOPS 50000000u /* > 2 s at 168 MHz: a 128 KB sector erase takes up to 2 s */

void hal_flash_f4_cfg_default(hal_flash_f4_cfg_t *cfg)
{
    cfg->addr[0] = 0x080C0000u;
    cfg->addr[1] = 0x080E0000u;
    cfg->sector[0] = 10u;
    cfg->sector[1] = 11u;
    cfg->slot_size = 128u * 1024u;
}

void hal_flash_f4_init(hal_flash_f4_t *fl, const hal_flash_f4_cfg_t *cfg)
{
    fl->cfg = *cfg;
    fl->erases = fl->writes = fl->errors = 0u;
}

static int wait_idle(void)
{
    for (uint32_t i = 0; i < BUSY_LOOPS; i++)
        if ((FLASH_SR & FLASH_SR_BSY) == 0u)
            return (FLASH_SR & FLASH_SR_ERRORS) ? HAL_EIO : HAL_OK;
    return HAL_EIO;
}

static int unlock(void)
{
    if (FLASH_CR & FLASH_CR_LOCK) {
        FLASH_KEYR = FLASH_KEY1;
        FLASH_KEYR = FLASH_KEY2;
    }
    FLASH_SR = FLASH_SR_ERRORS | FLASH_SR_EOP; /* clear stale flags (write 1 to clear) */
    return (FLASH_CR & FLASH_CR_LOCK) ? HAL_EIO : HAL_OK;
}

static void lock(void)
{
    FLASH_CR = FLASH_CR_LOCK;
}

/* Reset the ART accelerator's caches after an erase or a program, as ST's HAL does
 * (FLASH_FlushCaches): a cached line of the old contents must not be read back. */
static void flush_caches(void)
{
    uint32_t acr = FLASH_ACR;
    if (acr & FLASH_ACR_ICEN) {
        FLASH_ACR = acr & ~FLASH_ACR_ICEN;
        FLASH_ACR = (acr & ~FLASH_ACR_ICEN) | FLASH_ACR_ICRST;
        FLASH_ACR = acr & ~FLASH_ACR_ICEN;
    }
    if (acr & FLASH_ACR_DCEN) {
        uint32_t a = FLASH_ACR;
        FLASH_ACR = a & ~FLASH_ACR_DCEN;
        FLASH_ACR = (a & ~FLASH_ACR_DCEN) | FLASH_ACR_DCRST;
        FLASH_ACR = a & ~FLASH_ACR_DCEN;
    }
    FLASH_ACR = acr;
}

static int range_ok(const hal_flash_f4_t *fl, unsigned slot, uint32_t off, uint32_t len)
{
    return slot < HAL_STORAGE_SLOTS && off <= fl->cfg.slot_size && len <= fl->cfg.slot_size - off;
}

static uint32_t fl_slot_size(void *ctx)
{
    return ((hal_flash_f4_t *)ctx)->cfg.slot_size;
}

static int fl_read(void *ctx, unsigned slot, uint32_t off, void *buf, uint32_t len)
{
    hal_flash_f4_t *fl = ctx;
    if (!range_ok(fl, slot, off, len) || (!buf && len))
        return HAL_EINVAL;
    memcpy(buf, (const void *)(uintptr_t)(fl->cfg.addr[slot] + off), len);
    return HAL_OK;
}

static int fl_erase(void *ctx, unsigned slot)
{
    hal_flash_f4_t *fl = ctx;
    if (slot >= HAL_STORAGE_SLOTS)
        return HAL_EINVAL;
    int rc = unlock();
    if (rc == HAL_OK)
        rc = wait_idle();
    if (rc == HAL_OK) {
        FLASH_CR = FLASH_CR_PSIZE_X32 | FLASH_CR_SER |
                   ((uint32_t)fl->cfg.sector[slot] << FLASH_CR_SNB_SHIFT);
        FLASH_CR |= FLASH_CR_STRT;
        rc = wait_idle();
        FLASH_CR &= ~FLASH_CR_SER;
    }
    lock();
    flush_caches();
    fl->erases++;
    if (rc == HAL_OK) {
        const uint8_t *p = (const uint8_t *)(uintptr_t)fl->cfg.addr[slot];
        for (uint32_t i = 0; i < fl->cfg.slot_size; i += 4u)
            if (*(const volatile uint32_t *)(uintptr_t)(p + i) != 0xFFFFFFFFu) {
                rc = HAL_EIO;
                break;
            }
    }
    if (rc != HAL_OK)
        fl->errors++;
    return rc;
}

static int program(uint32_t addr, const uint8_t *src, uint32_t n)
{
    uint32_t i = 0;
    while (i < n) {
        int rc;
        if ((addr + i) % 4u == 0u && n - i >= 4u) {
            uint32_t w = (uint32_t)src[i] | (uint32_t)src[i + 1u] << 8 |
                         (uint32_t)src[i + 2u] << 16 | (uint32_t)src[i + 3u] << 24;
            if (*(const volatile uint32_t *)(uintptr_t)(addr + i) != 0xFFFFFFFFu)
                return HAL_EIO;
            FLASH_CR = FLASH_CR_PSIZE_X32 | FLASH_CR_PG;
            *(volatile uint32_t *)(uintptr_t)(addr + i) = w;
            rc = wait_idle();
            if (rc == HAL_OK && *(const volatile uint32_t *)(uintptr_t)(addr + i) != w)
                rc = HAL_EIO;
            i += 4u;
        } else {
            if (*(const volatile uint8_t *)(uintptr_t)(addr + i) != 0xFFu)
                return HAL_EIO;
            FLASH_CR = FLASH_CR_PSIZE_X8 | FLASH_CR_PG;
            *(volatile uint8_t *)(uintptr_t)(addr + i) = src[i];
            rc = wait_idle();
            if (rc == HAL_OK && *(const volatile uint8_t *)(uintptr_t)(addr + i) != src[i])
                rc = HAL_EIO;
            i += 1u;
        }
        if (rc != HAL_OK)
            return rc;
    }
    return HAL_OK;
}

static int fl_write(void *ctx, unsigned slot, uint32_t off, const void *buf, uint32_t len)
{
    hal_flash_f4_t *fl = ctx;
    if (!range_ok(fl, slot, off, len) || (!buf && len))
        return HAL_EINVAL;
    int rc = unlock();
    if (rc == HAL_OK)
        rc = wait_idle();
    if (rc == HAL_OK)
        rc = program(fl->cfg.addr[slot] + off, buf, len);
    FLASH_CR &= ~FLASH_CR_PG;
    lock();
    flush_caches();
    fl->writes++;
    if (rc != HAL_OK)
        fl->errors++;
    return rc;
}

static int fl_sync(void *ctx, unsigned slot)
{
    (void)ctx;
    return slot < HAL_STORAGE_SLOTS ? HAL_OK : HAL_EINVAL;
}

static const hal_storage_ops_t flash_ops = {
    .slot_size = fl_slot_size,
    .read = fl_read,
    .erase = fl_erase,
    .write = fl_write,
    .sync = fl_sync,
};

hal_storage_t hal_flash_f4_port(hal_flash_f4_t *fl)
{
    return (hal_storage_t){ .ops = &flash_ops, .ctx = fl };
}
