/* test_storage_file.c: hal/linux/storage_file.c: two files, erase/write/sync, reopen, no tmp
 * left behind, missing files read erased, a failing sync; and the core's two-slot map format
 * (firmware/persist.c) saved and loaded through it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "firmware/core.h"
#include "firmware/persist.h"
#include "hal/linux/storage_file.h"
#include "tests/testlib.h"

static int exists(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0;
}

int main(void)
{
    char dir[] = "/tmp/dr_storage_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char base[256], name[300];
    snprintf(base, sizeof base, "%s/map", dir);

    static hal_storage_file_t s;
    CHECK_EQ(hal_storage_file_open(&s, "", 1024), HAL_EINVAL);
    CHECK_EQ(hal_storage_file_open(&s, base, 0), HAL_EINVAL);
    CHECK_EQ(hal_storage_file_open(&s, base, 1024), HAL_OK);
    hal_storage_t *st = &s.storage;
    uint8_t b[8];
    CHECK_EQ(hal_storage_read(st, 0, 1016, b, 8), HAL_OK);
    CHECK_EQ(b[7], 0xFF);
    CHECK_EQ(hal_storage_read(st, 0, 1017, b, 8), HAL_EINVAL);
    CHECK_EQ(hal_storage_erase(st, 1), HAL_OK);
    CHECK_EQ(hal_storage_write(st, 1, 10, "devreach", 8), HAL_OK);
    CHECK_EQ(hal_storage_sync(st, 1), HAL_OK);
    hal_storage_file_name(name, sizeof name, &s, 1);
    CHECK(exists(name));
    char tmp[320];
    snprintf(tmp, sizeof tmp, "%s.tmp", name);
    CHECK(!exists(tmp));
    hal_storage_file_name(name, sizeof name, &s, 0);
    CHECK(!exists(name)); /* slot 0 never synced */
    hal_storage_file_close(&s);

    CHECK_EQ(hal_storage_file_open(&s, base, 1024), HAL_OK);
    CHECK_EQ(hal_storage_read(st, 1, 10, b, 8), HAL_OK);
    CHECK(memcmp(b, "devreach", 8) == 0);
    CHECK_EQ(hal_storage_read(st, 1, 0, b, 1), HAL_OK);
    CHECK_EQ(b[0], 0xFF);
    hal_storage_file_close(&s);

    /* sync into a directory that is gone fails with HAL_EIO */
    static hal_storage_file_t bad;
    char gone[300];
    snprintf(gone, sizeof gone, "%s/nodir/map", dir);
    CHECK_EQ(hal_storage_file_open(&bad, gone, 64), HAL_OK);
    CHECK_EQ(hal_storage_write(&bad.storage, 0, 0, "x", 1), HAL_OK);
    CHECK_EQ(hal_storage_sync(&bad.storage, 0), HAL_EIO);
    CHECK_EQ(bad.sync_failures, 1u);
    hal_storage_file_close(&bad);

    /* the core's map through the files */
    static dr_core_cfg_t cfg;
    static dr_core_t core;
    dr_core_cfg_default(&cfg);
    CHECK_EQ(dr_core_init(&core, &cfg), 0);
    uint32_t need = dr_persist_size(&cfg.map);
    snprintf(base, sizeof base, "%s/core", dir);
    CHECK_EQ(hal_storage_file_open(&s, base, need), HAL_OK);
    uint32_t gen = 0;
    CHECK_EQ(dr_persist_save(st, &cfg.map, &core.map, &gen), 0);
    CHECK_EQ(dr_persist_save(st, &cfg.map, &core.map, &gen), 0);
    CHECK_EQ(gen, 2u);
    hal_storage_file_close(&s);
    CHECK_EQ(hal_storage_file_open(&s, base, need), HAL_OK);
    static dr_map_t m2;
    uint32_t gen2 = 0;
    CHECK_EQ(dr_persist_load(&m2, &cfg.map, st, &gen2), 0);
    CHECK_EQ(gen2, 2u);
    CHECK_EQ(m2.n_visited, core.map.n_visited);
    hal_storage_file_close(&s);

    /* clean up */
    for (unsigned i = 0; i < 2; i++) {
        snprintf(name, sizeof name, "%s/map.%u", dir, i);
        unlink(name);
        snprintf(name, sizeof name, "%s/core.%u", dir, i);
        unlink(name);
    }
    CHECK_EQ(rmdir(dir), 0);
    return dr_test_end();
}
