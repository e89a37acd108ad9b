/* fuzz_map_load.c: the map file loader (firmware/persist.c, dr_persist_load) on arbitrary slot
 * contents, through the RAM storage of hal/inproc (storage_mem.c).
 *
 * Input: byte 0 flags, bytes 1..2 the grid (n_pan = 2 + b1 % 7, n_tilt = 2 + b2 % 7), byte 3
 * the read-out, bytes 4..7 the seed of the reference map; the rest is split in two halves, one
 * per slot. Flags:
 *   bit 0  structured: both slots first hold valid images (two saves of the reference map) and
 *          the halves are XORed over them (all-zero input: two good maps); otherwise the
 *          halves are the slots' bytes and the remainder is erased (0xFF);
 *   bit 1  fix slot 0's CRC after the bytes are placed (so header and cell fields are fuzzed
 *          behind a valid CRC), bit 2 the same for slot 1.
 * Properties:
 *   - the result is 0 or one of DR_EPERSIST_MAGIC, VERSION, CRC, DIMS, EMPTY (the RAM storage
 *     never fails, so never IO);
 *   - a failed load leaves the map bit-identical;
 *   - a good load comes from a slot that dr_persist_check accepts with the generation returned;
 *     n_visited is the number of visited cells, every nearest index points at a visited cell
 *     of the grid (NONE only in an empty map), cells beyond the grid are empty;
 *   - every read-out of the loaded map at every cell centre and at a few points from the input
 *     returns a cell of the grid or DR_EMAP_EMPTY, with activations in [0, 4];
 *   - saving the loaded map into fresh storage and loading it back gives the same cells.
 * Speed (a 10-million-execution soak, issue 20): the empty map, the reference maps and the
 * structured slots come from caches (checked against a recomputation now and then), and a
 * loaded map already checked at its cell centres and round-tripped is not checked again
 * (the read-outs at the input's own points still are); see map_empty, ref_map, seen_find. */
#include <string.h>

#include "firmware/crc32.h"
#include "firmware/map.h"
#include "firmware/persist.h"
#include "hal/inproc/storage_mem.h"
#include "tests/fuzz/fuzz.h"

#define HDR 8u
#define SLOT_EXTRA 16u
#define MAX_SLOT (DR_PERSIST_HEADER_SIZE + DR_PERSIST_CELL_SIZE * 64u + 4u + SLOT_EXTRA)

static uint32_t get32le(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Rewrite the CRC of the image in slot bytes s (size n) for the cell count its header says. */
static void fix_crc(uint8_t *s, uint32_t n)
{
    uint32_t cells = get32le(s + 36);
    if (cells > (n - DR_PERSIST_HEADER_SIZE - 4u) / DR_PERSIST_CELL_SIZE)
        return;
    uint32_t len = DR_PERSIST_HEADER_SIZE + cells * DR_PERSIST_CELL_SIZE;
    uint32_t crc = dr_crc32(s, len);
    for (unsigned i = 0; i < 4u; i++)
        s[len + i] = (uint8_t)(crc >> (8u * i));
}

/* What dr_map_reset makes (every cell empty; it reads nothing of cfg), made once and copied:
 * dr_map_reset walks all DR_MAP_MAX_CELLS cells, 1024 where the harness's grids have at most
 * 64, and was a quarter of the harness's time. Every 4096th use compares a fresh reset with it. */
static void map_empty(dr_map_t *m, const dr_map_cfg_t *cfg)
{
    static dr_map_t empty;
    static uint32_t uses;
    if (uses++ % 4096u == 0u) {
        dr_map_reset(m, cfg);
        if (uses == 1u)
            empty = *m;
        FUZZ_CHECK(memcmp(m, &empty, sizeof empty) == 0);
        return;
    }
    memcpy(m, &empty, sizeof empty);
}

static void ref_map_make(dr_map_t *m, const dr_map_cfg_t *cfg, uint32_t seed)
{
    map_empty(m, cfg);
    uint32_t x = seed | 1u;
    unsigned n = (unsigned)cfg->n_pan * cfg->n_tilt;
    for (unsigned i = 0; i < n; i++) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        if (x & 1u) {
            dr_act_q16_t c[DR_N_PRIMS];
            for (unsigned k = 0; k < DR_N_PRIMS; k++)
                c[k] = (dr_act_q16_t)((x >> (4u * k)) & 0xFFFFu);
            FUZZ_CHECK(dr_map_set(m, cfg, (uint16_t)i, c, (uint16_t)(1u + (x >> 24))) == 0);
        }
    }
}

/* The reference maps and the slots of the structured mode depend only on the grid and the seed
 * (bytes 1..2 and 4..7), which most mutations leave alone: both are kept in a direct-mapped
 * cache (512 entries, about one per corpus input), filled by ref_map_make and two
 * dr_persist_save calls on a miss (a map costs n dr_map_set calls and their nearest-index
 * sweeps, O(cells x visited)). Every 256th hit is recomputed and compared byte for byte, so the
 * cache returns what the computation would. */
#define CACHE_N 512u

typedef struct {
    uint8_t used;
    uint16_t n_pan, n_tilt;
    uint32_t seed;
} cache_key_t;

typedef struct {
    cache_key_t key;
    dr_map_t map;
} ref_entry_t;

static uint32_t cache_slot(const dr_map_cfg_t *cfg, uint32_t seed)
{
    uint32_t h = seed * 0x9E3779B1u ^ (uint32_t)cfg->n_pan * 0x85EBCA77u ^ cfg->n_tilt;
    return (h >> 16) % CACHE_N;
}

/* 1 when key holds (cfg, seed); otherwise 0, and key is set to it (the caller fills the entry). */
static int cache_hit(cache_key_t *key, const dr_map_cfg_t *cfg, uint32_t seed)
{
    if (key->used && key->seed == seed && key->n_pan == cfg->n_pan && key->n_tilt == cfg->n_tilt)
        return 1;
    key->used = 1;
    key->seed = seed;
    key->n_pan = cfg->n_pan;
    key->n_tilt = cfg->n_tilt;
    return 0;
}

static void ref_map(dr_map_t *m, const dr_map_cfg_t *cfg, uint32_t seed, ref_entry_t *cache)
{
    static uint32_t hits;
    ref_entry_t *e = &cache[cache_slot(cfg, seed)];
    if (cache_hit(&e->key, cfg, seed)) {
        if (hits++ % 256u == 0u) {
            ref_map_make(m, cfg, seed);
            FUZZ_CHECK(memcmp(m, &e->map, sizeof *m) == 0);
        } else {
            memcpy(m, &e->map, sizeof *m);
        }
        return;
    }
    ref_map_make(m, cfg, seed);
    e->map = *m;
}

static void check_map(const dr_map_t *m, const dr_map_cfg_t *cfg)
{
    unsigned n = (unsigned)cfg->n_pan * cfg->n_tilt, visited = 0;
    for (unsigned i = 0; i < n; i++)
        visited += m->cell[i].visits > 0;
    FUZZ_CHECK(m->n_visited == visited);
    for (unsigned i = 0; i < n; i++) {
        uint16_t nn = m->cell[i].nearest;
        if (visited == 0)
            FUZZ_CHECK(nn == DR_MAP_NONE);
        else
            FUZZ_CHECK(nn < n && m->cell[nn].visits > 0);
    }
    for (unsigned i = n; i < DR_MAP_MAX_CELLS; i++)
        FUZZ_CHECK(m->cell[i].visits == 0);
}

static void check_read(const dr_map_t *m, const dr_map_cfg_t *cfg, dr_rad_q16_t pan,
                       dr_rad_q16_t tilt)
{
    int n = (int)cfg->n_pan * cfg->n_tilt;
    for (uint8_t r = 0; r < 3u; r++) {
        dr_act_q16_t c[DR_N_PRIMS];
        int rc = dr_map_read_with(c, m, cfg, pan, tilt, r);
        int inside = pan >= cfg->pan_min && pan <= cfg->pan_max && tilt >= cfg->tilt_min &&
                     tilt <= cfg->tilt_max;
        if (!inside) {
            FUZZ_CHECK(rc == DR_EMAP_RANGE);
            continue;
        }
        if (m->n_visited == 0) {
            FUZZ_CHECK(rc == DR_EMAP_EMPTY);
            continue;
        }
        FUZZ_CHECK(rc >= 0 && rc < n);
        for (unsigned k = 0; k < DR_N_PRIMS; k++)
            FUZZ_CHECK(c[k] >= 0 && c[k] <= 4 * DR_ACT_Q16_ONE);
    }
}

/* Loaded maps whose read-outs at the cell centres and round trip were checked: those checks
 * are deterministic functions of (grid, read-out, generation, the map's bytes), and about half
 * the good loads of a fuzzing run give a map checked before (mutations in the other slot, in
 * the slack after the image, in flag bits that do not matter). Direct-mapped by a hash of the
 * grid's cells, confirmed by comparing the whole map: a hit is that same map, byte for byte. */
#define SEEN_N 64u

typedef struct {
    uint8_t used, readout;
    uint16_t n_pan, n_tilt;
    uint32_t gen;
    dr_map_t map;
} seen_entry_t;

static seen_entry_t seen_tab[SEEN_N];

/* NULL when (map, cfg, gen) was checked before; otherwise the entry to record it in. */
static seen_entry_t *seen_find(const dr_map_t *m, const dr_map_cfg_t *cfg, uint32_t gen)
{
    const uint8_t *p = (const uint8_t *)m->cell;
    size_t len = (size_t)cfg->n_pan * cfg->n_tilt * sizeof m->cell[0];
    uint64_t h = 1469598103934665603ull ^ gen ^ (uint64_t)cfg->readout << 32;
    for (size_t i = 0; i + 8u <= len; i += 8u) {
        uint64_t w;
        memcpy(&w, p + i, 8u);
        h = (h ^ w) * 1099511628211ull;
    }
    seen_entry_t *e = &seen_tab[(h ^ h >> 29) % SEEN_N];
    if (e->used && e->gen == gen && e->readout == cfg->readout && e->n_pan == cfg->n_pan &&
        e->n_tilt == cfg->n_tilt && memcmp(&e->map, m, sizeof *m) == 0)
        return NULL;
    return e;
}

static void seen_record(seen_entry_t *e, const dr_map_t *m, const dr_map_cfg_t *cfg,
                        uint32_t gen)
{
    e->used = 1;
    e->readout = cfg->readout;
    e->n_pan = cfg->n_pan;
    e->n_tilt = cfg->n_tilt;
    e->gen = gen;
    e->map = *m;
}

/* Both slots hold the reference map of (cfg, seed), saved twice (generations 1 and 2): the
 * bytes of the two saves, from a cache like ref_map's (checked the same way). */
static void structured_slots(hal_storage_t *st, uint8_t *buf, const dr_map_cfg_t *cfg,
                             uint32_t seed, uint32_t slot_size)
{
    static cache_key_t keys[CACHE_N];
    static uint8_t bytes[CACHE_N][2 * MAX_SLOT];
    static uint32_t hits;
    uint32_t k = cache_slot(cfg, seed);
    int hit = cache_hit(&keys[k], cfg, seed);
    if (hit && hits++ % 256u != 0u) {
        memcpy(buf, bytes[k], 2u * slot_size);
        return;
    }
    static dr_map_t ref;
    ref_map_make(&ref, cfg, seed);
    uint32_t g = 0;
    FUZZ_CHECK(dr_persist_save(st, cfg, &ref, &g) == 0);
    FUZZ_CHECK(dr_persist_save(st, cfg, &ref, &g) == 0 && g == 2u);
    if (hit) {
        FUZZ_CHECK(memcmp(buf, bytes[k], 2u * slot_size) == 0);
        return;
    }
    memcpy(bytes[k], buf, 2u * slot_size);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t flags = fuzz_u8(data, size, 0);
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    cfg.n_pan = (uint16_t)(2u + fuzz_u8(data, size, 1) % 7u);
    cfg.n_tilt = (uint16_t)(2u + fuzz_u8(data, size, 2) % 7u);
    cfg.readout = (uint8_t)(fuzz_u8(data, size, 3) % 3u);
    FUZZ_CHECK(dr_map_cfg_check(&cfg) == 0);
    uint32_t seed = fuzz_u32(data, size, 4);

    static uint8_t buf[2 * MAX_SLOT];
    uint32_t slot_size = dr_persist_size(&cfg) + SLOT_EXTRA;
    FUZZ_CHECK(slot_size <= MAX_SLOT);
    hal_storage_mem_t mem;
    hal_storage_t *st = hal_storage_mem_init(&mem, buf, slot_size);
    if (flags & 1u)
        structured_slots(st, buf, &cfg, seed, slot_size);
    const uint8_t *body = size > HDR ? data + HDR : data;
    size_t blen = size > HDR ? size - HDR : 0u, half = (blen + 1u) / 2u;
    for (unsigned k = 0; k < 2u; k++) {
        uint8_t *s = hal_storage_mem_slot(&mem, k);
        size_t from = k ? half : 0u, to = k ? blen : half;
        for (size_t i = from; i < to && i - from < slot_size; i++) {
            if (flags & 1u)
                s[i - from] ^= body[i];
            else
                s[i - from] = body[i];
        }
        if (flags & (2u << k))
            fix_crc(s, slot_size);
    }

    static dr_map_t map, before;
    static ref_entry_t before_cache[CACHE_N];
    ref_map(&map, &cfg, ~seed, before_cache);
    before = map;
    uint32_t gen = 0xDEADBEEFu;
    int rc = dr_persist_load(&map, &cfg, st, &gen);
    FUZZ_CHECK(rc == 0 || rc == DR_EPERSIST_MAGIC || rc == DR_EPERSIST_VERSION ||
               rc == DR_EPERSIST_CRC || rc == DR_EPERSIST_DIMS || rc == DR_EPERSIST_EMPTY);
    if (rc != 0) {
        FUZZ_CHECK(memcmp(&map, &before, sizeof map) == 0);
        FUZZ_CHECK(gen == 0xDEADBEEFu);
        return 0;
    }
    uint32_t g0 = 0, g1 = 0;
    int ok0 = dr_persist_check(st, &cfg, 0, &g0) == 0, ok1 = dr_persist_check(st, &cfg, 1, &g1) == 0;
    FUZZ_CHECK((ok0 && g0 == gen) || (ok1 && g1 == gen));
    if (ok0 && ok1)
        FUZZ_CHECK((int32_t)(gen - g0) >= 0 && (int32_t)(gen - g1) >= 0);
    check_map(&map, &cfg);

    unsigned n = (unsigned)cfg.n_pan * cfg.n_tilt;
    for (size_t off = HDR; off + 8u <= size && off < HDR + 64u; off += 8u)
        check_read(&map, &cfg, (dr_rad_q16_t)fuzz_u32(data, size, off) % (2 * DR_RAD_Q16_PI),
                   (dr_rad_q16_t)fuzz_u32(data, size, off + 4u) % (2 * DR_RAD_Q16_PI));
    seen_entry_t *seen = seen_find(&map, &cfg, gen);
    if (seen == NULL)
        return 0; /* this very map was loaded and checked before */
    for (unsigned i = 0; i < n; i++) {
        dr_rad_q16_t pan, tilt;
        dr_map_cell_center(&pan, &tilt, &cfg, (uint16_t)i);
        check_read(&map, &cfg, pan, tilt);
    }
    check_read(&map, &cfg, cfg.pan_min, cfg.tilt_min);
    check_read(&map, &cfg, cfg.pan_max, cfg.tilt_max);

    /* round trip through fresh storage */
    static uint8_t buf2[2 * MAX_SLOT];
    hal_storage_mem_t mem2;
    hal_storage_t *st2 = hal_storage_mem_init(&mem2, buf2, slot_size);
    uint32_t g2 = gen;
    FUZZ_CHECK(dr_persist_save(st2, &cfg, &map, &g2) == 0);
    static dr_map_t back;
    map_empty(&back, &cfg);
    FUZZ_CHECK(dr_persist_load(&back, &cfg, st2, NULL) == 0);
    for (unsigned i = 0; i < n; i++) {
        FUZZ_CHECK(memcmp(back.cell[i].c, map.cell[i].c, sizeof map.cell[i].c) == 0);
        FUZZ_CHECK(back.cell[i].visits == map.cell[i].visits);
        FUZZ_CHECK(back.cell[i].gaze[0] == map.cell[i].gaze[0]);
        FUZZ_CHECK(back.cell[i].gaze[1] == map.cell[i].gaze[1]);
    }
    seen_record(seen, &map, &cfg, gen);
    return 0;
}
