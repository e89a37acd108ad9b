/* storage_mem.h: hal/inproc's RAM storage: two slots in a caller-owned buffer of 2 * slot_size
 * bytes, with flash semantics (erase sets 0xFF; a write can only clear bits: new = old & data)
 * and a power-loss hook: after fail_after more bytes, a write stores only the bytes up to the
 * limit and returns HAL_EIO (a torn write), as do all later writes until the hook is cleared. */
#ifndef HAL_INPROC_STORAGE_MEM_H
#define HAL_INPROC_STORAGE_MEM_H

#include <stdint.h>

#include "hal/storage.h"

#define HAL_STORAGE_MEM_NO_FAIL 0xFFFFFFFFu

typedef struct {
    uint8_t *buf;            /* 2 * slot_size bytes */
    uint32_t slot_size;
    uint32_t fail_after;     /* bytes still writable; HAL_STORAGE_MEM_NO_FAIL: unlimited */
    uint32_t writes, erases, syncs, bytes_written, failures;
    hal_storage_t storage;   /* ops + ctx = this object */
} hal_storage_mem_t;

/* Use buf (2 * slot_size bytes, erased to 0xFF here); returns &m->storage. */
hal_storage_t *hal_storage_mem_init(hal_storage_mem_t *m, uint8_t *buf, uint32_t slot_size);
/* Fail after k more bytes are written (HAL_STORAGE_MEM_NO_FAIL clears the hook). */
void hal_storage_mem_fail_after(hal_storage_mem_t *m, uint32_t k);
/* Direct access to a slot's bytes (tests: corrupt a byte, inspect). NULL for a bad slot. */
uint8_t *hal_storage_mem_slot(hal_storage_mem_t *m, unsigned slot);

#endif
