/* persist.h: saving and loading the motor-motor map through the hal storage contract.
 *
 * Format (version 1, little-endian, byte-serialised, no struct layout dependence):
 *   off  size  field
 *   0    4     magic "DRMP" (0x504D5244)
 *   4    2     version (1)
 *   6    2     header size (40)
 *   8    2     n_pan        10  2  n_tilt      12  2  n_prims (4)      14  2  cell size (14)
 *   16   4     pan_min      20  4  pan_max     24  4  tilt_min         28  4  tilt_max (Q15.16)
 *   32   4     generation (+1 per save)        36  4  n_cells
 *   40   14 n  cells: c[4] uint16, visits uint16, gaze[2] int16
 *   ...  4     CRC-32 (crc32.h) of everything before it
 * Two slots are written alternately: a save erases and writes the slot that does NOT hold the
 * newest valid map, so a torn write (power loss at any byte) never loses the last good map; a
 * load takes the valid slot with the highest generation. */
#ifndef DR_PERSIST_H
#define DR_PERSIST_H

#include <stdint.h>

#include "firmware/map.h"
#include "hal/storage.h"

#define DR_PERSIST_MAGIC 0x504D5244u
#define DR_PERSIST_VERSION 1u
#define DR_PERSIST_HEADER_SIZE 40u
#define DR_PERSIST_CELL_SIZE 14u

/* Error codes (distinct, negative). */
#define DR_EPERSIST_IO (-50)      /* the storage failed (read, erase, write or sync) */
#define DR_EPERSIST_MAGIC (-51)   /* no devreach map in the slot (or a torn header) */
#define DR_EPERSIST_VERSION (-52) /* a map of another format version */
#define DR_EPERSIST_CRC (-53)     /* CRC-32 mismatch: torn or corrupted */
#define DR_EPERSIST_DIMS (-54)    /* grid size, ranges or prims differ from the configuration */
#define DR_EPERSIST_EMPTY (-55)   /* both slots erased: nothing saved yet */
#define DR_EPERSIST_SPACE (-56)   /* the map does not fit in a slot */

/* Bytes a map of cfg takes in a slot (header + cells + CRC). */
uint32_t dr_persist_size(const dr_map_cfg_t *cfg);

/* Check slot `slot`: 0 if it holds a valid map for cfg (its generation in *generation, may be
 * NULL), else a DR_EPERSIST_* code (MAGIC for an erased slot). Reads in small chunks. */
int dr_persist_check(hal_storage_t *s, const dr_map_cfg_t *cfg, unsigned slot,
                     uint32_t *generation);

/* Save map into the slot that does not hold the newest valid map, with generation = 1 + the
 * larger of *generation and the newest valid one; on success *generation is updated. Returns 0
 * or DR_EPERSIST_IO / DR_EPERSIST_SPACE; the other slot is never touched. */
int dr_persist_save(hal_storage_t *s, const dr_map_cfg_t *cfg, const dr_map_t *map,
                    uint32_t *generation);

/* Load the valid slot with the highest generation into map (nearest indices rebuilt) and its
 * generation into *generation (may be NULL). Returns 0, or when no slot is valid the most
 * telling code of the two slots: DIMS, VERSION, CRC, MAGIC (in that order), EMPTY when both
 * are erased, IO on a read failure; map is then left unchanged. */
int dr_persist_load(dr_map_t *map, const dr_map_cfg_t *cfg, hal_storage_t *s,
                    uint32_t *generation);

#endif
