/* storage.h: the storage contract: two equal slots for the motor-motor map, written
 * alternately by firmware/persist.c so that a torn write never loses the last good map.
 * Ports: hal/linux/storage_file.c (two files, fsync + rename), hal/inproc/storage_mem.c (RAM,
 * with a "fail after k bytes" hook for power-loss tests), hal/cortexm (two flash sectors). */
#ifndef HAL_STORAGE_H
#define HAL_STORAGE_H

#include <stdint.h>

#include "hal/status.h"

#define HAL_STORAGE_SLOTS 2u

typedef struct hal_storage_ops {
    /* Size of one slot in bytes. */
    uint32_t (*slot_size)(void *ctx);
    /* Read len bytes at off of slot into buf. HAL_OK, HAL_EINVAL (out of range), HAL_EIO. */
    int (*read)(void *ctx, unsigned slot, uint32_t off, void *buf, uint32_t len);
    /* Erase a whole slot (flash: to 0xFF). Must come before writing it again. */
    int (*erase)(void *ctx, unsigned slot);
    /* Write len bytes at off of an erased slot. May fail part way (HAL_EIO): a torn write. */
    int (*write)(void *ctx, unsigned slot, uint32_t off, const void *buf, uint32_t len);
    /* Make what was written durable (fsync, flash: nothing). */
    int (*sync)(void *ctx, unsigned slot);
} hal_storage_ops_t;

typedef struct hal_storage {
    const hal_storage_ops_t *ops;
    void *ctx;
} hal_storage_t;

/* Slot size in bytes. */
static inline uint32_t hal_storage_slot_size(hal_storage_t *s)
{
    return s->ops->slot_size(s->ctx);
}
/* Read from a slot. */
static inline int hal_storage_read(hal_storage_t *s, unsigned slot, uint32_t off, void *buf,
                                   uint32_t len)
{
    return s->ops->read(s->ctx, slot, off, buf, len);
}
/* Erase a slot. */
static inline int hal_storage_erase(hal_storage_t *s, unsigned slot)
{
    return s->ops->erase(s->ctx, slot);
}
/* Write to an erased slot. */
static inline int hal_storage_write(hal_storage_t *s, unsigned slot, uint32_t off,
                                    const void *buf, uint32_t len)
{
    return s->ops->write(s->ctx, slot, off, buf, len);
}
/* Make a slot's writes durable. */
static inline int hal_storage_sync(hal_storage_t *s, unsigned slot)
{
    return s->ops->sync(s->ctx, slot);
}

#endif
