/* storage_mem.c: two RAM slots with flash semantics and a torn-write hook (storage_mem.h). */
#include "hal/inproc/storage_mem.h"

#include <string.h>

static int range_ok(const hal_storage_mem_t *m, unsigned slot, uint32_t off, uint32_t len)
{
    return slot < HAL_STORAGE_SLOTS && off <= m->slot_size && len <= m->slot_size - off;
}

static uint32_t mem_slot_size(void *ctx)
{
    return ((hal_storage_mem_t *)ctx)->slot_size;
}

static int mem_read(void *ctx, unsigned slot, uint32_t off, void *buf, uint32_t len)
{
    hal_storage_mem_t *m = ctx;
    if (!range_ok(m, slot, off, len) || (len && !buf))
        return HAL_EINVAL;
    if (len)
        memcpy(buf, m->buf + (size_t)slot * m->slot_size + off, len);
    return HAL_OK;
}

static int mem_erase(void *ctx, unsigned slot)
{
    hal_storage_mem_t *m = ctx;
    if (slot >= HAL_STORAGE_SLOTS)
        return HAL_EINVAL;
    memset(m->buf + (size_t)slot * m->slot_size, 0xFF, m->slot_size);
    m->erases++;
    return HAL_OK;
}

static int mem_write(void *ctx, unsigned slot, uint32_t off, const void *buf, uint32_t len)
{
    hal_storage_mem_t *m = ctx;
    if (!range_ok(m, slot, off, len) || (len && !buf))
        return HAL_EINVAL;
    uint32_t n = len;
    int rc = HAL_OK;
    if (m->fail_after != HAL_STORAGE_MEM_NO_FAIL && n > m->fail_after) {
        n = m->fail_after;
        rc = HAL_EIO;
        m->failures++;
    }
    uint8_t *dst = m->buf + (size_t)slot * m->slot_size + off;
    const uint8_t *src = buf;
    for (uint32_t i = 0; i < n; i++)
        dst[i] &= src[i];
    if (m->fail_after != HAL_STORAGE_MEM_NO_FAIL)
        m->fail_after -= n;
    m->writes++;
    m->bytes_written += n;
    return rc;
}

static int mem_sync(void *ctx, unsigned slot)
{
    hal_storage_mem_t *m = ctx;
    if (slot >= HAL_STORAGE_SLOTS)
        return HAL_EINVAL;
    m->syncs++;
    return HAL_OK;
}

static const hal_storage_ops_t g_mem_ops = {
    .slot_size = mem_slot_size,
    .read = mem_read,
    .erase = mem_erase,
    .write = mem_write,
    .sync = mem_sync,
};

hal_storage_t *hal_storage_mem_init(hal_storage_mem_t *m, uint8_t *buf, uint32_t slot_size)
{
    memset(m, 0, sizeof *m);
    m->buf = buf;
    m->slot_size = slot_size;
    m->fail_after = HAL_STORAGE_MEM_NO_FAIL;
    memset(buf, 0xFF, (size_t)slot_size * HAL_STORAGE_SLOTS);
    m->storage.ops = &g_mem_ops;
    m->storage.ctx = m;
    return &m->storage;
}

void hal_storage_mem_fail_after(hal_storage_mem_t *m, uint32_t k)
{
    m->fail_after = k;
}

uint8_t *hal_storage_mem_slot(hal_storage_mem_t *m, unsigned slot)
{
    return slot < HAL_STORAGE_SLOTS ? m->buf + (size_t)slot * m->slot_size : 0;
}
