/* test_persist.c: firmware/persist.c through a RAM double of the hal storage contract (two
 * slots, erase to 0xFF, a "power fails after k bytes" hook and a read-failure hook, written
 * here): round trip, alternating slots, a torn write at every byte boundary, a flipped bit at
 * every byte (both on an 8x6 map; the flips also on the 32x32 image, its torn writes on a
 * stride), and the distinct error codes. */
#include <stdio.h>
#include <string.h>

#include "firmware/core.h"
#include "firmware/crc32.h"
#include "firmware/persist.h"
#include "tests/testlib.h"

#define SLOT_SIZE 16384u

typedef struct {
    uint8_t mem[2][SLOT_SIZE];
    uint32_t slot_size;
    long budget;     /* bytes that may still be written; < 0: unlimited */
    int dead;        /* power lost: every later write fails */
    int fail_read;   /* reads fail */
    int fail_erase;  /* erases fail */
    uint32_t erases[2];
} ram_t;

static uint32_t ram_size(void *ctx)
{
    return ((ram_t *)ctx)->slot_size;
}

static int ram_read(void *ctx, unsigned slot, uint32_t off, void *buf, uint32_t len)
{
    ram_t *r = ctx;
    if (r->fail_read)
        return HAL_EIO;
    if (slot > 1 || off > r->slot_size || len > r->slot_size - off)
        return HAL_EINVAL;
    memcpy(buf, r->mem[slot] + off, len);
    return HAL_OK;
}

static int ram_erase(void *ctx, unsigned slot)
{
    ram_t *r = ctx;
    if (slot > 1)
        return HAL_EINVAL;
    if (r->fail_erase || r->dead)
        return HAL_EIO;
    memset(r->mem[slot], 0xFF, r->slot_size);
    r->erases[slot]++;
    return HAL_OK;
}

static int ram_write(void *ctx, unsigned slot, uint32_t off, const void *buf, uint32_t len)
{
    ram_t *r = ctx;
    if (slot > 1 || off > r->slot_size || len > r->slot_size - off)
        return HAL_EINVAL;
    if (r->dead)
        return HAL_EIO;
    uint32_t n = len;
    if (r->budget >= 0 && (long)len > r->budget) {
        n = (uint32_t)r->budget;
        r->dead = 1;
    }
    memcpy(r->mem[slot] + off, buf, n); /* flash: programming only clears bits */
    if (r->budget >= 0)
        r->budget -= (long)n;
    return n == len ? HAL_OK : HAL_EIO;
}

static int ram_sync(void *ctx, unsigned slot)
{
    (void)slot;
    return ((ram_t *)ctx)->dead ? HAL_EIO : HAL_OK;
}

static const hal_storage_ops_t k_ram_ops = {ram_size, ram_read, ram_erase, ram_write, ram_sync};

static ram_t g_ram, g_saved;
static dr_map_t g_a, g_b, g_c;

static hal_storage_t ram_init(ram_t *r)
{
    memset(r->mem, 0xFF, sizeof r->mem);
    r->slot_size = SLOT_SIZE;
    r->budget = -1;
    r->dead = r->fail_read = r->fail_erase = 0;
    r->erases[0] = r->erases[1] = 0;
    hal_storage_t s = {&k_ram_ops, r};
    return s;
}

static uint32_t g_rng = 1234567u;
static uint32_t rnd(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return g_rng;
}

static void fill(dr_map_t *m, const dr_map_cfg_t *cfg, int n)
{
    dr_map_reset(m, cfg);
    for (int k = 0; k < n; k++) {
        dr_act_q16_t c[DR_N_PRIMS];
        for (int j = 0; j < DR_N_PRIMS; j++)
            c[j] = (dr_act_q16_t)(rnd() & 0xFFFFu);
        dr_rad_q16_t p = cfg->pan_min + (dr_rad_q16_t)(rnd() % (uint32_t)(cfg->pan_max - cfg->pan_min));
        dr_rad_q16_t t = cfg->tilt_min + (dr_rad_q16_t)(rnd() % (uint32_t)(cfg->tilt_max - cfg->tilt_min));
        dr_learn_rule_update(m, cfg, p, t, c);
    }
}

static int same_map(const dr_map_t *a, const dr_map_t *b, const dr_map_cfg_t *cfg)
{
    if (a->n_visited != b->n_visited)
        return 0;
    for (int k = 0; k < cfg->n_pan * cfg->n_tilt; k++) {
        const dr_map_cell_t *x = &a->cell[k], *y = &b->cell[k];
        if (x->visits != y->visits || x->gaze[0] != y->gaze[0] || x->gaze[1] != y->gaze[1])
            return 0;
        for (int j = 0; j < DR_N_PRIMS; j++)
            if (x->c[j] != y->c[j])
                return 0;
        /* nearest indices are rebuilt on load: the same (ties go to the lower index) */
        if (dr_map_nearest(a, cfg, (uint16_t)k) != dr_map_nearest(b, cfg, (uint16_t)k))
            return 0;
    }
    return 1;
}

static void test_round_trip(const dr_map_cfg_t *cfg)
{
    hal_storage_t s = ram_init(&g_ram);
    uint32_t gen = 0;
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &gen), DR_EPERSIST_EMPTY);
    CHECK_EQ(dr_persist_check(&s, cfg, 0, 0), DR_EPERSIST_MAGIC);
    fill(&g_a, cfg, 300);
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), 0);
    CHECK_EQ(gen, 1u);
    CHECK_EQ(g_ram.erases[0], 1u);
    CHECK_EQ(g_ram.erases[1], 0u);
    uint32_t g0 = 0;
    CHECK_EQ(dr_persist_check(&s, cfg, 0, &g0), 0);
    CHECK_EQ(g0, 1u);
    fill(&g_b, cfg, 5);
    uint32_t lg = 0;
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), 0);
    CHECK_EQ(lg, 1u);
    CHECK(same_map(&g_a, &g_b, cfg));
    /* the loaded map reads out like the saved one */
    int reads_same = 1;
    for (int n = 0; n < 200; n++) {
        dr_act_q16_t x[DR_N_PRIMS], y[DR_N_PRIMS];
        dr_rad_q16_t p = cfg->pan_min + (dr_rad_q16_t)(rnd() % (uint32_t)(cfg->pan_max - cfg->pan_min));
        dr_rad_q16_t t = cfg->tilt_min + (dr_rad_q16_t)(rnd() % (uint32_t)(cfg->tilt_max - cfg->tilt_min));
        for (uint8_t ro = 0; ro < 3; ro++) {
            dr_map_read_with(x, &g_a, cfg, p, t, ro);
            dr_map_read_with(y, &g_b, cfg, p, t, ro);
            reads_same &= memcmp(x, y, sizeof x) == 0;
        }
    }
    CHECK(reads_same);
    /* alternating slots, generation + 1 each, load takes the newest */
    fill(&g_c, cfg, 50);
    CHECK_EQ(dr_persist_save(&s, cfg, &g_c, &gen), 0);
    CHECK_EQ(gen, 2u);
    CHECK_EQ(g_ram.erases[1], 1u);
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), 0);
    CHECK_EQ(lg, 2u);
    CHECK(same_map(&g_c, &g_b, cfg));
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), 0);
    CHECK_EQ(gen, 3u);
    CHECK_EQ(g_ram.erases[0], 2u);
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), 0);
    CHECK_EQ(lg, 3u);
    CHECK(same_map(&g_a, &g_b, cfg));
    /* a caller that forgot the generation still goes forward */
    uint32_t zero = 0;
    CHECK_EQ(dr_persist_save(&s, cfg, &g_c, &zero), 0);
    CHECK_EQ(zero, 4u);
    CHECK_EQ(dr_persist_save(&s, cfg, &g_c, 0), 0);
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), 0);
    CHECK_EQ(lg, 5u);
}

/* torn write at byte k for every k (small grid) or every stride-th k (32x32) */
static void test_torn(const dr_map_cfg_t *cfg, uint32_t stride)
{
    hal_storage_t s = ram_init(&g_ram);
    uint32_t gen = 0, size = dr_persist_size(cfg);
    fill(&g_a, cfg, 20);
    fill(&g_c, cfg, 40);
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), 0); /* slot 0, gen 1 */
    CHECK_EQ(dr_persist_save(&s, cfg, &g_c, &gen), 0); /* slot 1, gen 2: the newest */
    g_saved = g_ram;
    fill(&g_a, cfg, 70); /* the map being saved when the power fails */
    int ok_old = 1, ok_other_slot = 1, ok_rc = 1, n = 0;
    for (uint32_t k = 0; k <= size; k += (k + stride > size && k < size) ? size - k : stride) {
        g_ram = g_saved;
        g_ram.budget = (long)k;
        uint32_t g = gen;
        int rc = dr_persist_save(&s, cfg, &g_a, &g);
        g_ram.budget = -1;
        g_ram.dead = 0;
        ok_other_slot &= memcmp(g_ram.mem[1], g_saved.mem[1], SLOT_SIZE) == 0;
        uint32_t lg = 0;
        int lr = dr_persist_load(&g_b, cfg, &s, &lg);
        if (k < size) {
            ok_rc &= rc == DR_EPERSIST_IO && g == gen;
            ok_old &= lr == 0 && lg == 2u && same_map(&g_b, &g_c, cfg);
        } else {
            ok_rc &= rc == 0 && g == 3u;
            ok_old &= lr == 0 && lg == 3u && same_map(&g_b, &g_a, cfg);
        }
        n++;
    }
    printf("persist: %d torn writes of a %u-byte image\n", n, size);
    CHECK(ok_rc);
    CHECK(ok_old);
    CHECK(ok_other_slot);
    CHECK(n >= 2);
    /* after a torn save the next save goes to the same (bad) slot again and succeeds */
    g_ram = g_saved;
    g_ram.budget = (long)size / 2;
    uint32_t g = gen;
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &g), DR_EPERSIST_IO);
    g_ram.budget = -1;
    g_ram.dead = 0;
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &g), 0);
    CHECK_EQ(g, 3u);
    CHECK(memcmp(g_ram.mem[1], g_saved.mem[1], SLOT_SIZE) == 0);
}

/* a flipped bit at every byte of the image: rejected with the code of the field it hit;
 * with an older valid map in the other slot, that one is loaded instead */
static void test_flips(const dr_map_cfg_t *cfg, uint32_t stride)
{
    hal_storage_t s = ram_init(&g_ram);
    uint32_t gen = 0, size = dr_persist_size(cfg);
    fill(&g_a, cfg, 30);
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), 0); /* slot 0 only */
    int ok = 1, ok_fallback = 1;
    for (uint32_t i = 0; i < size; i += (i < DR_PERSIST_HEADER_SIZE || i + stride >= size) ? 1u : stride) {
        uint8_t bit = (uint8_t)(1u << (i % 8u));
        g_ram.mem[0][i] ^= bit;
        uint32_t lg = 0;
        int rc = dr_persist_load(&g_b, cfg, &s, &lg);
        int want = DR_EPERSIST_CRC;
        if (i < 4)
            want = DR_EPERSIST_MAGIC;
        else if (i < 8 || (i >= 12 && i < 16))
            want = DR_EPERSIST_VERSION;
        if (rc != want) {
            fprintf(stderr, "flip at byte %u: %d, want %d\n", i, rc, want);
            ok = 0;
        }
        g_ram.mem[0][i] ^= bit;
    }
    CHECK(ok);
    uint32_t lg = 0;
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), 0);
    /* now with an older valid map in slot 1 (copy slot 0 with generation 0 and a new CRC) */
    memcpy(g_ram.mem[1], g_ram.mem[0], size);
    g_ram.mem[1][32] = 0;
    uint32_t crc = dr_crc32(g_ram.mem[1], size - 4u);
    for (int b = 0; b < 4; b++)
        g_ram.mem[1][size - 4u + (uint32_t)b] = (uint8_t)(crc >> (8 * b));
    CHECK_EQ(dr_persist_check(&s, cfg, 1, &lg), 0);
    CHECK_EQ(lg, 0u);
    for (uint32_t i = 0; i < size; i += 3u * stride + (size > 1000u ? 26u : 0u)) {
        uint8_t bit = (uint8_t)(0x80u >> (i % 8u));
        g_ram.mem[0][i] ^= bit;
        int rc = dr_persist_load(&g_b, cfg, &s, &lg);
        ok_fallback &= rc == 0 && lg == 0u && same_map(&g_a, &g_b, cfg);
        g_ram.mem[0][i] ^= bit;
    }
    CHECK(ok_fallback);
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), 0);
    CHECK_EQ(lg, 1u);
}

static void test_codes(const dr_map_cfg_t *cfg)
{
    hal_storage_t s = ram_init(&g_ram);
    uint32_t gen = 0, lg = 0;
    fill(&g_a, cfg, 10);
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), 0);
    /* DIMS: another grid size or other ranges */
    dr_map_cfg_t other = *cfg;
    other.n_pan = (uint16_t)(cfg->n_pan - 1);
    fill(&g_b, cfg, 3);
    g_c = g_b;
    CHECK_EQ(dr_persist_load(&g_b, &other, &s, &lg), DR_EPERSIST_DIMS);
    CHECK(same_map(&g_b, &g_c, cfg)); /* left unchanged */
    other = *cfg;
    other.tilt_max = cfg->tilt_max - 1;
    CHECK_EQ(dr_persist_load(&g_b, &other, &s, &lg), DR_EPERSIST_DIMS);
    /* VERSION: a well-formed image of version 2 */
    uint32_t size = dr_persist_size(cfg);
    g_ram.mem[0][4] = 2;
    uint32_t crc = dr_crc32(g_ram.mem[0], size - 4u);
    for (int b = 0; b < 4; b++)
        g_ram.mem[0][size - 4u + (uint32_t)b] = (uint8_t)(crc >> (8 * b));
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), DR_EPERSIST_VERSION);
    CHECK_EQ(dr_persist_check(&s, cfg, 0, 0), DR_EPERSIST_VERSION);
    /* MAGIC: garbage */
    memset(g_ram.mem[0], 0x5A, 64);
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), DR_EPERSIST_MAGIC);
    /* IO: reads fail, erases fail */
    g_ram.fail_read = 1;
    CHECK_EQ(dr_persist_load(&g_b, cfg, &s, &lg), DR_EPERSIST_IO);
    g_ram.fail_read = 0;
    g_ram.fail_erase = 1;
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), DR_EPERSIST_IO);
    g_ram.fail_erase = 0;
    /* SPACE: a slot too small for the map */
    g_ram.slot_size = size - 1u;
    CHECK_EQ(dr_persist_save(&s, cfg, &g_a, &gen), DR_EPERSIST_SPACE);
    g_ram.slot_size = SLOT_SIZE;
    CHECK_EQ(dr_persist_size(cfg), 40u + 14u * cfg->n_pan * cfg->n_tilt + 4u);
    /* all codes distinct */
    const int codes[] = {DR_EPERSIST_IO,   DR_EPERSIST_MAGIC, DR_EPERSIST_VERSION,
                         DR_EPERSIST_CRC,  DR_EPERSIST_DIMS,  DR_EPERSIST_EMPTY,
                         DR_EPERSIST_SPACE};
    int distinct = 1;
    for (int i = 0; i < 7; i++)
        for (int j = i + 1; j < 7; j++)
            distinct &= codes[i] != codes[j] && codes[i] < 0;
    CHECK(distinct);
}

int main(void)
{
    dr_map_cfg_t cfg;
    dr_map_cfg_default(&cfg);
    test_round_trip(&cfg);
    test_codes(&cfg);
    dr_map_cfg_t small = cfg;
    small.n_pan = 8;
    small.n_tilt = 6;
    test_torn(&small, 1);  /* every byte boundary of a 716-byte image */
    test_torn(&cfg, 17);   /* the 32x32 image: every 17th boundary and the last */
    test_flips(&small, 1); /* every byte */
    test_flips(&cfg, 1);  /* 32x32: every byte too */
    return dr_test_end();
}
