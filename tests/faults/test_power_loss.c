/* test_power_loss.c: power loss during a map save, at every byte, never loses the last good map
 * (firmware/persist.c over hal/inproc/storage_mem.c and over hal/linux/storage_file.c).
 *
 * 1. RAM storage with flash semantics (storage_mem's "fail after k bytes" hook): for every k in
 *    [0, size) of a full save, in each of the three situations a save can meet (both slots
 *    erased; one good map; two good maps, the older overwritten), the save reports
 *    DR_EPERSIST_IO, the other slot's bytes are untouched, and a load then returns the last
 *    good map bit for bit (C, visits, mean gaze of every cell; visited count) with its
 *    generation, or, with no map saved before, an error and the map left as it was. At k =
 *    size the save succeeds and the new map loads. An erase cut short (the first j bytes of the
 *    target slot erased, the rest old) changes nothing either.
 *    A long life (400 small learning steps, each followed by a save, half of them cut at a
 *    random byte, the generation counter wrapping past 0xFFFFFFFF): after every save, a restart
 *    loads exactly the last map whose save completed.
 * 2. The file port (two files, tmp + fsync + rename): for every k, the new slot's file cut at k
 *    bytes (a file system that lost the tail of the file), and the tmp file cut at k bytes with
 *    the rename never done; reopened, the load returns the last good map bit for bit. The
 *    image is written once and truncated shorter and shorter, one reload per cut.
 * With --full (test_power_loss_full, label sim, built in the release preset too): the default
 * 32 x 32 map at every byte boundary of its save, RAM and files (by default that map is cut at
 * its first and last 64 bytes and every 61st). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "firmware/learn_rule.h"
#include "firmware/map.h"
#include "firmware/persist.h"
#include "hal/inproc/storage_mem.h"
#include "hal/linux/storage_file.h"
#include "tests/testlib.h"

#define SLOT 16384u

static dr_map_cfg_t cfg;
static dr_map_t map_a, map_b, map_c, loaded;

/* A learned-looking map: n samples of Eq. 16 at pseudo-random gazes with pseudo-random C. */
static void make_map(dr_map_t *m, uint32_t seed, unsigned n)
{
    dr_map_reset(m, &cfg);
    uint32_t x = seed;
    for (unsigned i = 0; i < n; i++) {
        x = x * 1664525u + 1013904223u;
        dr_rad_q16_t pan = cfg.pan_min + (dr_rad_q16_t)((x >> 8) % (uint32_t)(cfg.pan_max - cfg.pan_min));
        x = x * 1664525u + 1013904223u;
        dr_rad_q16_t tilt =
            cfg.tilt_min + (dr_rad_q16_t)((x >> 8) % (uint32_t)(cfg.tilt_max - cfg.tilt_min));
        dr_act_q16_t c[DR_N_PRIMS];
        for (unsigned k = 0; k < DR_N_PRIMS; k++) {
            x = x * 1664525u + 1013904223u;
            c[k] = (dr_act_q16_t)((x >> 12) % (uint32_t)DR_ACT_Q16_ONE);
        }
        (void)dr_learn_rule_update(m, &cfg, pan, tilt, c);
    }
}

/* Same C, visits and mean gaze in every cell, and the same visited count. */
static int same_cells(const dr_map_t *a, const dr_map_t *b)
{
    unsigned n = (unsigned)cfg.n_pan * cfg.n_tilt;
    if (a->n_visited != b->n_visited)
        return 0;
    for (unsigned i = 0; i < n; i++) {
        const dr_map_cell_t *p = &a->cell[i], *q = &b->cell[i];
        if (memcmp(p->c, q->c, sizeof p->c) || p->visits != q->visits ||
            p->gaze[0] != q->gaze[0] || p->gaze[1] != q->gaze[1])
            return 0;
    }
    return 1;
}

/* ---- 1. RAM storage ---- */

static uint8_t ram[2 * SLOT], snap[2 * SLOT];

/* prior: 0 maps saved before, 1 (A), 2 (A then B). The save of `next` is cut after k bytes. */
static int ram_case(unsigned prior, uint32_t k, const dr_map_t *next, const dr_map_t *last_good,
                    uint32_t good_gen)
{
    hal_storage_mem_t mem;
    hal_storage_t *st = hal_storage_mem_init(&mem, ram, SLOT);
    memcpy(ram, snap, sizeof ram);
    (void)st;
    /* the target slot is the one without the newest map; find it by comparing afterwards */
    uint32_t gen = 0;
    hal_storage_mem_fail_after(&mem, k);
    int rc = dr_persist_save(st, &cfg, next, &gen);
    hal_storage_mem_fail_after(&mem, HAL_STORAGE_MEM_NO_FAIL);
    uint32_t size = dr_persist_size(&cfg);
    int ok = 1;
    if (k < size) {
        ok &= rc == DR_EPERSIST_IO;
        /* exactly one slot differs from before the save, the other is untouched */
        int d0 = memcmp(ram, snap, SLOT) != 0, d1 = memcmp(ram + SLOT, snap + SLOT, SLOT) != 0;
        ok &= !(d0 && d1);
    } else {
        ok &= rc == 0 && gen == good_gen + 1u;
    }
    memcpy(&loaded, &map_c, sizeof loaded); /* a sentinel: must stay when nothing is loadable */
    uint32_t lg = 0;
    int lr = dr_persist_load(&loaded, &cfg, st, &lg);
    if (k >= size)
        ok &= lr == 0 && lg == good_gen + 1u && same_cells(&loaded, next);
    else if (prior == 0)
        ok &= lr != 0 && memcmp(&loaded, &map_c, sizeof loaded) == 0;
    else
        ok &= lr == 0 && lg == good_gen && same_cells(&loaded, last_good);
    (void)prior;
    return ok;
}

/* Every cut point k in [0, size] when stride is 1; else every stride-th one and the last 64. */
static uint32_t next_k(uint32_t k, uint32_t size, uint32_t stride)
{
    return (stride == 1u || k + 64u >= size || k < 64u) ? k + 1u : k + stride;
}

static void test_ram(uint32_t stride)
{
    uint32_t size = dr_persist_size(&cfg);
    CHECK(size <= SLOT);
    for (unsigned prior = 0; prior <= 2u; prior++) {
        /* the storage before the cut save */
        hal_storage_mem_t mem;
        hal_storage_t *st = hal_storage_mem_init(&mem, ram, SLOT);
        uint32_t g = 0;
        if (prior >= 1u)
            CHECK_EQ(dr_persist_save(st, &cfg, &map_a, &g), 0);
        if (prior >= 2u)
            CHECK_EQ(dr_persist_save(st, &cfg, &map_b, &g), 0);
        CHECK_EQ(g, prior);
        memcpy(snap, ram, sizeof ram);
        const dr_map_t *good = prior == 2u ? &map_b : &map_a;
        const dr_map_t *next = prior == 2u ? &map_a : &map_b; /* A again: other content */
        if (prior == 2u) {
            /* a third, different map overwriting the older slot (A's) */
            next = &map_c;
        }
        unsigned bad = 0;
        uint32_t first_bad = 0;
        unsigned tried = 0;
        for (uint32_t k = 0; k <= size; k = next_k(k, size, stride)) {
            tried++;
            if (!ram_case(prior, k, next, good, g)) {
                if (!bad++)
                    first_bad = k;
            }
        }
        if (bad)
            fprintf(stderr, "power loss (RAM, %u maps before): %u of %u cut points lose the "
                            "last good map, first at k = %u\n",
                    prior, bad, tried, first_bad);
        printf("RAM, %ux%u map of %u bytes, %u map(s) saved before: %u cut points, %u lose it\n",
               cfg.n_pan, cfg.n_tilt, size, prior, tried, bad);
        CHECK_EQ(bad, 0);
    }

    /* an erase cut short: the first j bytes of the older slot erased, the rest old */
    hal_storage_mem_t mem;
    hal_storage_t *st = hal_storage_mem_init(&mem, ram, SLOT);
    uint32_t g = 0;
    CHECK_EQ(dr_persist_save(st, &cfg, &map_a, &g), 0);
    CHECK_EQ(dr_persist_save(st, &cfg, &map_b, &g), 0);
    memcpy(snap, ram, sizeof ram);
    unsigned bad = 0;
    for (uint32_t j = 0; j <= size; j += (j < 64u ? 1u : 97u)) {
        memcpy(ram, snap, sizeof ram);
        memset(hal_storage_mem_slot(&mem, 0), 0xFF, j); /* slot 0 holds A (generation 1) */
        uint32_t lg = 0;
        bad += !(dr_persist_load(&loaded, &cfg, st, &lg) == 0 && lg == 2u &&
                 same_cells(&loaded, &map_b));
    }
    CHECK_EQ(bad, 0);
}

/* ---- 1b. a long life: learning, saves cut at random bytes, across the generation wrap ---- */

static dr_map_t live, life_good;

static void test_random_life(void)
{
    hal_storage_mem_t mem;
    hal_storage_t *st = hal_storage_mem_init(&mem, ram, SLOT);
    uint32_t size = dr_persist_size(&cfg), x = 12345u;
    uint32_t gen = 0xFFFFFFF0u; /* the generation counter wraps during this life */
    uint32_t good_gen = 0;
    int have_good = 0;
    unsigned saves = 0, cut = 0, bad = 0;
    dr_map_reset(&live, &cfg);
    for (unsigned i = 0; i < 400u; i++) {
        /* learn a little (Eq. 16 at a pseudo-random gaze) */
        x = x * 1664525u + 1013904223u;
        dr_rad_q16_t pan = cfg.pan_min + (dr_rad_q16_t)((x >> 8) % (uint32_t)(cfg.pan_max - cfg.pan_min));
        x = x * 1664525u + 1013904223u;
        dr_rad_q16_t tilt =
            cfg.tilt_min + (dr_rad_q16_t)((x >> 8) % (uint32_t)(cfg.tilt_max - cfg.tilt_min));
        dr_act_q16_t c[DR_N_PRIMS] = {(dr_act_q16_t)(x & 0xFFFFu), (dr_act_q16_t)(x >> 16), 1000,
                                      20000};
        (void)dr_learn_rule_update(&live, &cfg, pan, tilt, c);
        /* save; half of the saves lose power at a random byte */
        x = x * 1664525u + 1013904223u;
        int power_cut = (x >> 31) != 0;
        hal_storage_mem_fail_after(&mem, power_cut ? (x >> 8) % size : HAL_STORAGE_MEM_NO_FAIL);
        int rc = dr_persist_save(st, &cfg, &live, &gen);
        hal_storage_mem_fail_after(&mem, HAL_STORAGE_MEM_NO_FAIL);
        saves++;
        if (power_cut) {
            cut++;
            bad += rc != DR_EPERSIST_IO;
        } else {
            bad += rc != 0;
            life_good = live;
            good_gen = gen;
            have_good = 1;
        }
        /* the restart after every save: the last good map, its generation */
        uint32_t lg = 0;
        static dr_map_t back;
        dr_map_reset(&back, &cfg);
        int lr = dr_persist_load(&back, &cfg, st, &lg);
        if (have_good)
            bad += !(lr == 0 && lg == good_gen && same_cells(&back, &life_good));
        else
            bad += lr == 0;
    }
    printf("a life of %u saves (%u cut at a random byte), generation %08x -> %08x: %u wrong "
           "loads\n",
           saves, cut, 0xFFFFFFF0u, good_gen, bad);
    CHECK(cut > 100u && saves - cut > 100u);
    CHECK(good_gen < 0xFFFFFFF0u); /* wrapped */
    CHECK_EQ(bad, 0);
}

/* ---- 2. the file port ---- */

static char dir[64], base[128], name0[160], tmp0[176];
static uint8_t img_c[SLOT];

static int write_prefix(const char *path, const uint8_t *p, uint32_t k)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
        return -1;
    uint32_t done = 0;
    while (done < k) {
        ssize_t n = write(fd, p + done, k - done);
        if (n <= 0) {
            close(fd);
            return -1;
        }
        done += (uint32_t)n;
    }
    return close(fd);
}

static uint8_t *read_whole(const char *path, uint32_t *len)
{
    static uint8_t buf[SLOT];
    int fd = open(path, O_RDONLY);
    if (fd < 0)
        return NULL;
    ssize_t n = read(fd, buf, sizeof buf);
    close(fd);
    if (n < 0)
        return NULL;
    *len = (uint32_t)n;
    return buf;
}

/* Open the files, load, and check the map is last_good with generation gen. */
static int file_loads(const dr_map_t *last_good, uint32_t gen)
{
    hal_storage_file_t fs;
    if (hal_storage_file_open(&fs, base, SLOT) != HAL_OK)
        return 0;
    uint32_t lg = 0;
    int ok = dr_persist_load(&loaded, &cfg, &fs.storage, &lg) == 0 && lg == gen &&
             same_cells(&loaded, last_good);
    hal_storage_file_close(&fs);
    return ok;
}

static void test_file(uint32_t stride)
{
    snprintf(dir, sizeof dir, "/tmp/dr_power_loss.XXXXXX");
    if (!CHECK(mkdtemp(dir) != NULL))
        return;
    snprintf(base, sizeof base, "%s/map.bin", dir);
    snprintf(name0, sizeof name0, "%s.0", base);
    snprintf(tmp0, sizeof tmp0, "%s.0.tmp", base);

    /* A (slot 0, generation 1), B (slot 1, 2), then C overwrites slot 0 (3): keep C's file */
    hal_storage_file_t fs;
    CHECK_EQ(hal_storage_file_open(&fs, base, SLOT), HAL_OK);
    uint32_t g = 0;
    CHECK_EQ(dr_persist_save(&fs.storage, &cfg, &map_a, &g), 0);
    CHECK_EQ(dr_persist_save(&fs.storage, &cfg, &map_b, &g), 0);
    hal_storage_file_close(&fs);
    uint32_t len_a = 0;
    uint8_t *p = read_whole(name0, &len_a);
    static uint8_t img_a[SLOT];
    CHECK(p != NULL);
    if (p)
        memcpy(img_a, p, len_a);
    CHECK_EQ(hal_storage_file_open(&fs, base, SLOT), HAL_OK);
    CHECK_EQ(dr_persist_save(&fs.storage, &cfg, &map_c, &g), 0);
    CHECK_EQ(g, 3);
    hal_storage_file_close(&fs);
    CHECK(file_loads(&map_c, 3u));
    uint32_t len_c = 0;
    p = read_whole(name0, &len_c);
    CHECK(p != NULL && len_c == dr_persist_size(&cfg));
    if (!p)
        return;
    memcpy(img_c, p, len_c);

    /* the cut points, then each checked by reloading: the image is written once and cut
     * shorter and shorter (truncate), so a cut costs one truncate and one load */
    static uint32_t cuts[SLOT];
    unsigned n_cuts = 0, bad_file = 0, bad_tmp = 0, tried = 0;
    for (uint32_t k = 0; k < len_c && n_cuts < SLOT; k = next_k(k, len_c, stride))
        cuts[n_cuts++] = k;
    /* slot 0's file holds only the first k bytes of C's image */
    CHECK_EQ(write_prefix(name0, img_c, len_c), 0);
    for (unsigned i = n_cuts; i-- > 0;) {
        tried++;
        if (truncate(name0, (off_t)cuts[i]) != 0 || !file_loads(&map_b, 2u))
            bad_file++;
    }
    /* the tmp file was cut at k and never renamed: slot 0 still holds A */
    CHECK_EQ(write_prefix(name0, img_a, len_a), 0);
    CHECK_EQ(write_prefix(tmp0, img_c, len_c), 0);
    for (unsigned i = n_cuts; i-- > 0;)
        if (truncate(tmp0, (off_t)cuts[i]) != 0 || !file_loads(&map_b, 2u))
            bad_tmp++;
    unlink(tmp0);
    if (bad_file || bad_tmp)
        fprintf(stderr, "power loss (file): %u cut files, %u cut tmp files lose the map\n",
                bad_file, bad_tmp);
    printf("file, %ux%u map of %u bytes: %u cut points x (cut file, cut tmp): %u, %u lose it\n",
           cfg.n_pan, cfg.n_tilt, len_c, tried, bad_file, bad_tmp);
    CHECK_EQ(bad_file, 0);
    CHECK_EQ(bad_tmp, 0);
    /* the whole file back: C again */
    CHECK(write_prefix(name0, img_c, len_c) == 0 && file_loads(&map_c, 3u));

    char n1[176];
    snprintf(n1, sizeof n1, "%s.1", base);
    unlink(name0);
    unlink(n1);
    unlink(tmp0);
    rmdir(dir);
}

/* The three maps for the current cfg, then the RAM and file cases. */
static void run(uint32_t stride)
{
    CHECK_EQ(dr_map_cfg_check(&cfg), 0);
    unsigned n = (unsigned)cfg.n_pan * cfg.n_tilt;
    make_map(&map_a, 1u, n / 3u);
    make_map(&map_b, 2u, n);
    make_map(&map_c, 3u, 2u * n);
    CHECK(!same_cells(&map_a, &map_b) && !same_cells(&map_b, &map_c));
    CHECK(map_a.n_visited > n / 5u);
    test_ram(stride);
    if (stride == 1u)
        test_random_life();
    test_file(stride);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--full") == 0) {
        /* test_power_loss_full (label sim, the release build): the default 32 x 32 map, every
         * byte boundary of its save (RAM: 3 x 14 381 cuts; files: 2 x 14 380) */
        dr_map_cfg_default(&cfg);
        run(1u);
        return dr_test_end();
    }
    /* every byte of a full save of an 8 x 6 map (720 bytes) */
    dr_map_cfg_default(&cfg);
    cfg.n_pan = 8;
    cfg.n_tilt = 6;
    run(1u);
    /* the default 32 x 32 map (14 380 bytes): the first and last 64 cut points and every 61st
     * (every one: test_power_loss_full) */
    dr_map_cfg_default(&cfg);
    run(61u);
    return dr_test_end();
}
