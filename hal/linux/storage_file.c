/* storage_file.c: two files, written with tmp + fsync + rename (see storage_file.h). */
#include "hal/linux/storage_file.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void hal_storage_file_name(char *buf, unsigned size, const hal_storage_file_t *s, unsigned slot)
{
    snprintf(buf, size, "%s.%u", s->path, slot);
}

static int load_slot(hal_storage_file_t *s, unsigned slot)
{
    char name[sizeof s->path + 8];
    hal_storage_file_name(name, sizeof name, s, slot);
    memset(s->buf[slot], 0xFF, s->slot_size);
    s->used[slot] = 0;
    int fd = open(name, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return errno == ENOENT ? HAL_OK : HAL_EIO;
    uint32_t got = 0;
    while (got < s->slot_size) {
        ssize_t n = read(fd, s->buf[slot] + got, s->slot_size - got);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            close(fd);
            return HAL_EIO;
        }
        if (n == 0)
            break;
        got += (uint32_t)n;
    }
    close(fd);
    s->used[slot] = got;
    return HAL_OK;
}

static int range_ok(const hal_storage_file_t *s, unsigned slot, uint32_t off, uint32_t len)
{
    return slot < HAL_STORAGE_SLOTS && off <= s->slot_size && len <= s->slot_size - off;
}

static uint32_t file_slot_size(void *ctx)
{
    return ((hal_storage_file_t *)ctx)->slot_size;
}

static int file_read(void *ctx, unsigned slot, uint32_t off, void *buf, uint32_t len)
{
    hal_storage_file_t *s = ctx;
    if (!range_ok(s, slot, off, len) || (len && !buf))
        return HAL_EINVAL;
    memcpy(buf, s->buf[slot] + off, len);
    return HAL_OK;
}

static int file_erase(void *ctx, unsigned slot)
{
    hal_storage_file_t *s = ctx;
    if (slot >= HAL_STORAGE_SLOTS)
        return HAL_EINVAL;
    memset(s->buf[slot], 0xFF, s->slot_size);
    s->used[slot] = 0;
    return HAL_OK;
}

static int file_write(void *ctx, unsigned slot, uint32_t off, const void *buf, uint32_t len)
{
    hal_storage_file_t *s = ctx;
    if (!range_ok(s, slot, off, len) || (len && !buf))
        return HAL_EINVAL;
    memcpy(s->buf[slot] + off, buf, len);
    if (off + len > s->used[slot])
        s->used[slot] = off + len;
    return HAL_OK;
}

static int write_all(int fd, const uint8_t *p, uint32_t len)
{
    while (len) {
        ssize_t n = write(fd, p, len);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return -1;
        p += n;
        len -= (uint32_t)n;
    }
    return 0;
}

/* tmp file, fsync, rename, fsync the directory. */
static int file_sync(void *ctx, unsigned slot)
{
    hal_storage_file_t *s = ctx;
    if (slot >= HAL_STORAGE_SLOTS)
        return HAL_EINVAL;
    char name[sizeof s->path + 8], tmp[sizeof s->path + 16], dir[sizeof s->path + 8];
    hal_storage_file_name(name, sizeof name, s, slot);
    snprintf(tmp, sizeof tmp, "%s.tmp", name);
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        goto fail;
    if (write_all(fd, s->buf[slot], s->used[slot]) || fsync(fd)) {
        close(fd);
        unlink(tmp);
        goto fail;
    }
    if (close(fd) || rename(tmp, name)) {
        unlink(tmp);
        goto fail;
    }
    snprintf(dir, sizeof dir, "%s", name);
    int dfd = open(dirname(dir), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)fsync(dfd);
        close(dfd);
    }
    s->syncs++;
    return HAL_OK;
fail:
    s->sync_failures++;
    return HAL_EIO;
}

static const hal_storage_ops_t g_file_ops = {
    .slot_size = file_slot_size,
    .read = file_read,
    .erase = file_erase,
    .write = file_write,
    .sync = file_sync,
};

int hal_storage_file_open(hal_storage_file_t *s, const char *path, uint32_t slot_size)
{
    memset(s, 0, sizeof *s);
    s->storage.ops = &g_file_ops;
    s->storage.ctx = s;
    if (!path || !path[0] || strlen(path) >= sizeof s->path || slot_size == 0u)
        return HAL_EINVAL;
    strcpy(s->path, path);
    s->slot_size = slot_size;
    for (unsigned i = 0; i < HAL_STORAGE_SLOTS; i++) {
        s->buf[i] = malloc(slot_size);
        if (!s->buf[i]) {
            hal_storage_file_close(s);
            return HAL_EIO;
        }
        if (load_slot(s, i) != HAL_OK) {
            hal_storage_file_close(s);
            return HAL_EIO;
        }
    }
    return HAL_OK;
}

void hal_storage_file_close(hal_storage_file_t *s)
{
    for (unsigned i = 0; i < HAL_STORAGE_SLOTS; i++) {
        free(s->buf[i]);
        s->buf[i] = NULL;
    }
}
