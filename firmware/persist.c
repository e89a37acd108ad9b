/* persist.c: versioned, CRC-protected map images in two alternating storage slots. */
#include "firmware/persist.h"

#include "firmware/core.h"
#include "firmware/crc32.h"

#define PERSIST_CHUNK_CELLS 4u
#define PERSIST_ERASED (-99) /* internal: slot erased (reported as MAGIC or EMPTY) */

static void put16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
}

/* Little-endian 32-bit store. */
static void put32(uint8_t *p, uint32_t v)
{
    put16(p, v & 0xFFFFu);
    put16(p + 2, v >> 16);
}

/* Little-endian 16-bit load. */
static uint32_t get16(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8);
}

/* Little-endian 32-bit load. */
static uint32_t get32(const uint8_t *p)
{
    return get16(p) | (get16(p + 2) << 16);
}

/* header + 14 n_pan n_tilt + CRC bytes. */
uint32_t dr_persist_size(const dr_map_cfg_t *cfg)
{
    return DR_PERSIST_HEADER_SIZE + DR_PERSIST_CELL_SIZE * (uint32_t)cfg->n_pan * cfg->n_tilt +
           4u;
}

/* The 40-byte header of persist.h's format. */
static void persist_header(uint8_t h[DR_PERSIST_HEADER_SIZE], const dr_map_cfg_t *cfg,
                           uint32_t generation)
{
    put32(h + 0, DR_PERSIST_MAGIC);
    put16(h + 4, DR_PERSIST_VERSION);
    put16(h + 6, DR_PERSIST_HEADER_SIZE);
    put16(h + 8, cfg->n_pan);
    put16(h + 10, cfg->n_tilt);
    put16(h + 12, DR_N_PRIMS);
    put16(h + 14, DR_PERSIST_CELL_SIZE);
    put32(h + 16, (uint32_t)cfg->pan_min);
    put32(h + 20, (uint32_t)cfg->pan_max);
    put32(h + 24, (uint32_t)cfg->tilt_min);
    put32(h + 28, (uint32_t)cfg->tilt_max);
    put32(h + 32, generation);
    put32(h + 36, (uint32_t)cfg->n_pan * cfg->n_tilt);
}

/* A persisted cell: C (2 bytes per primitive), visits (2), mean gaze (2 per head axis). */
#define PERSIST_OFF_VISITS (2 * DR_N_PRIMS)
#define PERSIST_OFF_GAZE (PERSIST_OFF_VISITS + 2)
DR_STATIC_ASSERT(PERSIST_OFF_GAZE + 2 * DR_N_HEAD_AXES == DR_PERSIST_CELL_SIZE,
                 "DR_PERSIST_CELL_SIZE does not match common/dims.h (a new map format version)");

/* One cell as DR_PERSIST_CELL_SIZE little-endian bytes. */
static void persist_cell_put(uint8_t *p, const dr_map_cell_t *c)
{
    for (int m = 0; m < DR_N_PRIMS; m++)
        put16(p + 2 * m, c->c[m]);
    put16(p + PERSIST_OFF_VISITS, c->visits);
    for (int a = 0; a < DR_N_HEAD_AXES; a++)
        put16(p + PERSIST_OFF_GAZE + 2 * a, (uint16_t)c->gaze[a]);
}

/* One cell from DR_PERSIST_CELL_SIZE little-endian bytes (mean gaze clamped to +-1 cell). */
static void persist_cell_get(dr_map_cell_t *c, const uint8_t *p)
{
    for (int m = 0; m < DR_N_PRIMS; m++)
        c->c[m] = (uint16_t)get16(p + 2 * m);
    c->visits = (uint16_t)get16(p + PERSIST_OFF_VISITS);
    for (int a = 0; a < DR_N_HEAD_AXES; a++) {
        int32_t g = (int32_t)get16(p + PERSIST_OFF_GAZE + 2 * a);
        g = g >= 32768 ? g - 65536 : g;
        c->gaze[a] = (int16_t)dr_clamp32(g, -16384, 16384); /* the map keeps +-1 cell (Q14) */
    }
}

/* Validate a slot: magic, version, CRC, then dims against cfg. If map is not NULL, the cells
 * are copied into it on the way (the caller resets it if this fails). */
static int persist_scan(hal_storage_t *s, const dr_map_cfg_t *cfg, unsigned slot,
                        uint32_t *generation, dr_map_t *map)
{
    uint8_t h[DR_PERSIST_HEADER_SIZE];
    uint8_t buf[PERSIST_CHUNK_CELLS * DR_PERSIST_CELL_SIZE];
    uint32_t slot_size = hal_storage_slot_size(s);
    if (slot_size < DR_PERSIST_HEADER_SIZE + 4u)
        return DR_EPERSIST_SPACE;
    if (hal_storage_read(s, slot, 0, h, sizeof h) != HAL_OK)
        return DR_EPERSIST_IO;
    uint32_t magic = get32(h);
    if (magic == 0xFFFFFFFFu)
        return PERSIST_ERASED;
    if (magic != DR_PERSIST_MAGIC)
        return DR_EPERSIST_MAGIC;
    if (get16(h + 4) != DR_PERSIST_VERSION || get16(h + 6) != DR_PERSIST_HEADER_SIZE ||
        get16(h + 12) != DR_N_PRIMS || get16(h + 14) != DR_PERSIST_CELL_SIZE)
        return DR_EPERSIST_VERSION;
    uint32_t n_pan = get16(h + 8), n_tilt = get16(h + 10), n_cells = get32(h + 36);
    /* a size that cannot be read back is a corrupted header: report it as a CRC failure */
    if (n_cells != n_pan * n_tilt || n_cells > (slot_size - DR_PERSIST_HEADER_SIZE - 4u) /
                                                   DR_PERSIST_CELL_SIZE)
        return DR_EPERSIST_CRC;
    int copy = map && n_pan == cfg->n_pan && n_tilt == cfg->n_tilt;
    uint32_t crc = dr_crc32_update(DR_CRC32_INIT, h, sizeof h);
    uint32_t off = DR_PERSIST_HEADER_SIZE;
    for (uint32_t k = 0; k < n_cells; k += PERSIST_CHUNK_CELLS) {
        uint32_t nc = n_cells - k < PERSIST_CHUNK_CELLS ? n_cells - k : PERSIST_CHUNK_CELLS;
        uint32_t len = nc * DR_PERSIST_CELL_SIZE;
        if (hal_storage_read(s, slot, off, buf, len) != HAL_OK)
            return DR_EPERSIST_IO;
        crc = dr_crc32_update(crc, buf, len);
        if (copy)
            for (uint32_t i = 0; i < nc; i++)
                persist_cell_get(&map->cell[k + i], buf + i * DR_PERSIST_CELL_SIZE);
        off += len;
    }
    uint8_t t[4];
    if (hal_storage_read(s, slot, off, t, 4) != HAL_OK)
        return DR_EPERSIST_IO;
    if (dr_crc32_final(crc) != get32(t))
        return DR_EPERSIST_CRC;
    if (n_pan != cfg->n_pan || n_tilt != cfg->n_tilt ||
        (int32_t)get32(h + 16) != cfg->pan_min || (int32_t)get32(h + 20) != cfg->pan_max ||
        (int32_t)get32(h + 24) != cfg->tilt_min || (int32_t)get32(h + 28) != cfg->tilt_max)
        return DR_EPERSIST_DIMS;
    if (generation)
        *generation = get32(h + 32);
    return 0;
}

/* persist_scan of one slot, an erased slot reported as MAGIC. */
int dr_persist_check(hal_storage_t *s, const dr_map_cfg_t *cfg, unsigned slot,
                     uint32_t *generation)
{
    if (slot >= HAL_STORAGE_SLOTS)
        return DR_EPERSIST_IO;
    int rc = persist_scan(s, cfg, slot, generation, 0);
    return rc == PERSIST_ERASED ? DR_EPERSIST_MAGIC : rc;
}

/* a newer than b, across a wrap of the generation counter. */
static int persist_newer(uint32_t a, uint32_t b)
{
    return (int32_t)(a - b) > 0;
}

/* Write the slot not holding the newest valid map: erase, header, cells, CRC-32, sync. */
int dr_persist_save(hal_storage_t *s, const dr_map_cfg_t *cfg, const dr_map_t *map,
                    uint32_t *generation)
{
    uint32_t size = dr_persist_size(cfg);
    if (size > hal_storage_slot_size(s))
        return DR_EPERSIST_SPACE;
    uint32_t g[HAL_STORAGE_SLOTS] = {0, 0};
    int ok[HAL_STORAGE_SLOTS];
    for (unsigned k = 0; k < HAL_STORAGE_SLOTS; k++)
        ok[k] = persist_scan(s, cfg, k, &g[k], 0) == 0;
    /* the slot to write: never the one holding the newest valid map */
    unsigned target = 0;
    if (ok[0] && (!ok[1] || persist_newer(g[0], g[1])))
        target = 1;
    uint32_t gen = generation ? *generation : 0u;
    for (unsigned k = 0; k < HAL_STORAGE_SLOTS; k++)
        if (ok[k] && persist_newer(g[k], gen))
            gen = g[k];
    gen++;

    uint8_t h[DR_PERSIST_HEADER_SIZE];
    uint8_t buf[PERSIST_CHUNK_CELLS * DR_PERSIST_CELL_SIZE];
    persist_header(h, cfg, gen);
    if (hal_storage_erase(s, target) != HAL_OK)
        return DR_EPERSIST_IO;
    if (hal_storage_write(s, target, 0, h, sizeof h) != HAL_OK)
        return DR_EPERSIST_IO;
    uint32_t crc = dr_crc32_update(DR_CRC32_INIT, h, sizeof h);
    uint32_t n_cells = (uint32_t)cfg->n_pan * cfg->n_tilt, off = DR_PERSIST_HEADER_SIZE;
    for (uint32_t k = 0; k < n_cells; k += PERSIST_CHUNK_CELLS) {
        uint32_t nc = n_cells - k < PERSIST_CHUNK_CELLS ? n_cells - k : PERSIST_CHUNK_CELLS;
        for (uint32_t i = 0; i < nc; i++)
            persist_cell_put(buf + i * DR_PERSIST_CELL_SIZE, &map->cell[k + i]);
        uint32_t len = nc * DR_PERSIST_CELL_SIZE;
        crc = dr_crc32_update(crc, buf, len);
        if (hal_storage_write(s, target, off, buf, len) != HAL_OK)
            return DR_EPERSIST_IO;
        off += len;
    }
    uint8_t t[4];
    put32(t, dr_crc32_final(crc));
    if (hal_storage_write(s, target, off, t, 4) != HAL_OK)
        return DR_EPERSIST_IO;
    if (hal_storage_sync(s, target) != HAL_OK)
        return DR_EPERSIST_IO;
    if (generation)
        *generation = gen;
    return 0;
}

/* Rank of a failure for reporting: higher is more telling. */
static int persist_rank(int rc)
{
    switch (rc) {
    case DR_EPERSIST_IO: return 6;
    case DR_EPERSIST_DIMS: return 5;
    case DR_EPERSIST_VERSION: return 4;
    case DR_EPERSIST_CRC: return 3;
    case DR_EPERSIST_SPACE: return 2;
    case DR_EPERSIST_MAGIC: return 1;
    default: return 0; /* erased */
    }
}

/* The valid slot of highest generation, copied, nearest indices rebuilt. */
int dr_persist_load(dr_map_t *map, const dr_map_cfg_t *cfg, hal_storage_t *s,
                    uint32_t *generation)
{
    uint32_t g[HAL_STORAGE_SLOTS] = {0, 0};
    int rc[HAL_STORAGE_SLOTS];
    for (unsigned k = 0; k < HAL_STORAGE_SLOTS; k++)
        rc[k] = persist_scan(s, cfg, k, &g[k], 0);
    int best = -1;
    for (int k = 0; k < (int)HAL_STORAGE_SLOTS; k++)
        if (rc[k] == 0 && (best < 0 || persist_newer(g[k], g[best])))
            best = k;
    if (best < 0) {
        if (rc[0] == PERSIST_ERASED && rc[1] == PERSIST_ERASED)
            return DR_EPERSIST_EMPTY;
        int r = persist_rank(rc[0]) >= persist_rank(rc[1]) ? rc[0] : rc[1];
        return r == PERSIST_ERASED ? DR_EPERSIST_MAGIC : r;
    }
    uint32_t gen = 0;
    int r = persist_scan(s, cfg, (unsigned)best, &gen, map);
    if (r != 0 || gen != g[best]) {
        dr_map_reset(map, cfg);
        return r != 0 ? (r == PERSIST_ERASED ? DR_EPERSIST_MAGIC : r) : DR_EPERSIST_CRC;
    }
    for (uint32_t k = (uint32_t)cfg->n_pan * cfg->n_tilt; k < DR_MAP_MAX_CELLS; k++) {
        map->cell[k].visits = 0;
        for (int m = 0; m < DR_N_PRIMS; m++)
            map->cell[k].c[m] = 0;
        for (int a = 0; a < DR_N_HEAD_AXES; a++)
            map->cell[k].gaze[a] = 0;
    }
    dr_map_rebuild_nearest(map, cfg);
    if (generation)
        *generation = gen;
    return 0;
}
