/* flash_f4.c: the map's two slots in two STM32F4 flash sectors (see flash_f4.h). */
#include "hal/cortexm/flash_f4.h"

#include <string.h>

#include "hal/cortexm/stm32f4_regs.h"

#define BUSY_LOOPS 50000000u /* > 2 s at 168 MHz: a 128 KB sector erase takes up to 2 s */
#define FLAG_LOOPS 100000u

/* The interface's registers at base b (RM0090 section 3.9). */
#define F_ACR(b) REG32((b) + 0x00u)
#define F_KEYR(b) REG32((b) + 0x04u)
#define F_SR(b) REG32((b) + 0x0Cu)
#define F_CR(b) REG32((b) + 0x10u)
#define FLASH_CR_EOPIE 0x01000000u

void hal_flash_f4_cfg_default(hal_flash_f4_cfg_t *cfg)
{
    cfg->ctrl = FLASH_BASE_R;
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

/* Until the operation ended: EOP (success) or an error flag, and BSY clear. */
static int wait_done(uint32_t b)
{
    for (uint32_t i = 0; i < BUSY_LOOPS; i++) {
        uint32_t sr = F_SR(b);
        if ((sr & FLASH_SR_BSY) == 0u && (sr & (FLASH_SR_EOP | FLASH_SR_ERRORS)) != 0u)
            return (sr & FLASH_SR_ERRORS) ? HAL_EIO : HAL_OK;
    }
    return HAL_EIO;
}

/* EOP and the error flags are write-1-to-clear; wait until they read 0 and BSY is clear. */
static int clear_flags(uint32_t b)
{
    F_SR(b) = FLASH_SR_ERRORS | FLASH_SR_EOP;
    for (uint32_t i = 0; i < BUSY_LOOPS; i++)
        if ((F_SR(b) & (FLASH_SR_ERRORS | FLASH_SR_EOP | FLASH_SR_BSY)) == 0u)
            return HAL_OK;
    return HAL_EIO;
}

static int unlock(uint32_t b)
{
    if (F_CR(b) & FLASH_CR_LOCK) {
        F_KEYR(b) = FLASH_KEY1;
        F_KEYR(b) = FLASH_KEY2;
    }
    for (uint32_t i = 0; i < FLAG_LOOPS; i++)
        if ((F_CR(b) & FLASH_CR_LOCK) == 0u)
            return clear_flags(b);
    return HAL_EIO; /* a wrong key sequence locks the interface until reset */
}

static void lock(uint32_t b)
{
    F_CR(b) = FLASH_CR_LOCK;
}

/* Reset the ART accelerator's caches after an erase or a program, as ST's HAL does
 * (FLASH_FlushCaches): a cached line of the old contents must not be read back. */
static void flush_caches(uint32_t b)
{
    uint32_t acr = F_ACR(b);
    if (acr & FLASH_ACR_ICEN) {
        F_ACR(b) = acr & ~FLASH_ACR_ICEN;
        F_ACR(b) = (acr & ~FLASH_ACR_ICEN) | FLASH_ACR_ICRST;
        F_ACR(b) = acr & ~FLASH_ACR_ICEN;
    }
    if (acr & FLASH_ACR_DCEN) {
        uint32_t a = F_ACR(b);
        F_ACR(b) = a & ~FLASH_ACR_DCEN;
        F_ACR(b) = (a & ~FLASH_ACR_DCEN) | FLASH_ACR_DCRST;
        F_ACR(b) = a & ~FLASH_ACR_DCEN;
    }
    F_ACR(b) = acr;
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
    uint32_t b = fl->cfg.ctrl;
    int rc = unlock(b);
    if (rc == HAL_OK) {
        F_CR(b) = FLASH_CR_PSIZE_X32 | FLASH_CR_SER | FLASH_CR_EOPIE |
                  ((uint32_t)fl->cfg.sector[slot] << FLASH_CR_SNB_SHIFT);
        F_CR(b) |= FLASH_CR_STRT;
        rc = wait_done(b);
        F_CR(b) &= ~(FLASH_CR_SER | FLASH_CR_EOPIE);
        (void)clear_flags(b);
    }
    lock(b);
    flush_caches(b);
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

/* One program operation of n (1 or 4) bytes at addr, verified. */
static int program_one(uint32_t b, uint32_t addr, uint32_t value, unsigned n)
{
    int rc = clear_flags(b);
    if (rc != HAL_OK)
        return rc;
    if (n == 4u) {
        if (*(const volatile uint32_t *)(uintptr_t)addr != 0xFFFFFFFFu)
            return HAL_EIO;
        F_CR(b) = FLASH_CR_PSIZE_X32 | FLASH_CR_PG | FLASH_CR_EOPIE;
        *(volatile uint32_t *)(uintptr_t)addr = value;
        rc = wait_done(b);
        F_CR(b) &= ~(FLASH_CR_PG | FLASH_CR_EOPIE); /* per operation, as ST's HAL does */
        if (rc == HAL_OK && *(const volatile uint32_t *)(uintptr_t)addr != value)
            rc = HAL_EIO;
    } else {
        if (*(const volatile uint8_t *)(uintptr_t)addr != 0xFFu)
            return HAL_EIO;
        F_CR(b) = FLASH_CR_PSIZE_X8 | FLASH_CR_PG | FLASH_CR_EOPIE;
        *(volatile uint8_t *)(uintptr_t)addr = (uint8_t)value;
        rc = wait_done(b);
        F_CR(b) &= ~(FLASH_CR_PG | FLASH_CR_EOPIE);
        if (rc == HAL_OK && *(const volatile uint8_t *)(uintptr_t)addr != (uint8_t)value)
            rc = HAL_EIO;
    }
    return rc;
}

/* Words where aligned, bytes elsewhere. */
static int program(uint32_t b, uint32_t addr, const uint8_t *src, uint32_t n)
{
    uint32_t i = 0;
    while (i < n) {
        int rc;
        if ((addr + i) % 4u == 0u && n - i >= 4u) {
            uint32_t w = (uint32_t)src[i] | (uint32_t)src[i + 1u] << 8 |
                         (uint32_t)src[i + 2u] << 16 | (uint32_t)src[i + 3u] << 24;
            rc = program_one(b, addr + i, w, 4u);
            i += 4u;
        } else {
            rc = program_one(b, addr + i, src[i], 1u);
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
    uint32_t b = fl->cfg.ctrl;
    int rc = unlock(b);
    if (rc == HAL_OK)
        rc = program(b, fl->cfg.addr[slot] + off, buf, len);
    F_CR(b) &= ~(FLASH_CR_PG | FLASH_CR_EOPIE);
    (void)clear_flags(b);
    lock(b);
    flush_caches(b);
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
