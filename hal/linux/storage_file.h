/* storage_file.h: hal/linux's storage: the two map slots as two files, <path>.0 and <path>.1.
 * A slot is kept in RAM between erase and sync; sync writes it to <path>.N.tmp, fsyncs it,
 * renames it over <path>.N and fsyncs the directory, so a crash leaves either the old file or
 * the new one, never a mix (and the firmware's two-slot scheme keeps the other slot anyway).
 * Only the bytes up to the highest one written are stored; the rest of a slot reads as 0xFF
 * (erased). A missing file is an erased slot. */
#ifndef HAL_LINUX_STORAGE_FILE_H
#define HAL_LINUX_STORAGE_FILE_H

#include <stdint.h>

#include "hal/storage.h"

typedef struct {
    char path[4096 - 8];     /* base path (the --map FILE) */
    uint32_t slot_size;
    uint8_t *buf[HAL_STORAGE_SLOTS];   /* slot images (malloc'd) */
    uint32_t used[HAL_STORAGE_SLOTS];  /* bytes up to the highest written */
    uint32_t syncs, sync_failures;
    hal_storage_t storage;   /* ops + ctx = this object */
} hal_storage_file_t;

/* Use files path.0 and path.1 with slots of slot_size bytes; existing files are loaded.
 * HAL_OK, HAL_EINVAL (path too long, slot_size 0), HAL_EIO (unreadable file, no memory). */
int hal_storage_file_open(hal_storage_file_t *s, const char *path, uint32_t slot_size);
/* Free the slot images (files are left as synced). */
void hal_storage_file_close(hal_storage_file_t *s);
/* The file name of a slot (for messages): "<path>.<slot>" into buf. */
void hal_storage_file_name(char *buf, unsigned size, const hal_storage_file_t *s, unsigned slot);

#endif
