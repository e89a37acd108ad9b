/* replay_main.c: the gcc-side driver of a fuzz harness (see fuzz.h), a ctest of label unit.
 *
 *   fuzz_<name>_replay [--mutations N] [--seed S] [--max-len L] SEED_DIR [REGRESS_DIR...]
 *
 * Feeds every file of SEED_DIR (at least one is required: an empty corpus tests nothing) and of
 * each REGRESS_DIR (found crashes; the folder may be missing or empty) through
 * LLVMFuzzerTestOneInput, then N inputs (default 3000; the ctest gives 10000) made from the seeds by a deterministic
 * mutator (xorshift64*, seed S): bit flips, interesting bytes, random bytes, inserted, erased
 * and copied runs, splices of two seeds. A broken property aborts (FUZZ_CHECK), which fails the
 * test; ASan/UBSan in the host-sanitize preset catch memory errors on the same inputs. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/fuzz/fuzz.h"

#define MAX_SEEDS 256
#define DEFAULT_MAX_LEN 4096u

typedef struct {
    uint8_t *data;
    size_t size;
} input_t;

static input_t seeds[MAX_SEEDS];
static unsigned n_seeds;
static uint64_t rng_state;

/* xorshift64*: the mutator's only source of randomness (no time, no /dev/urandom). */
static uint64_t rng_next(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 0x2545F4914F6CDD1Dull;
}

static size_t rng_below(size_t n)
{
    return n ? (size_t)(rng_next() % n) : 0u;
}

/* Read a whole file; NULL on error (message printed). */
static uint8_t *read_file(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
        return NULL;
    }
    size_t cap = 256, n = 0;
    uint8_t *buf = malloc(cap);
    for (;;) {
        if (!buf)
            break;
        if (n == cap) {
            uint8_t *nb = realloc(buf, cap * 2u);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2u;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    fclose(f);
    *size = n;
    return buf;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* Run every regular file of dir (sorted by name); keep the first MAX_SEEDS as seeds when
 * keep != 0. Returns the number of files run, -1 if dir is missing and required. */
static int run_dir(const char *dir, int keep, int required)
{
    DIR *d = opendir(dir);
    if (!d) {
        if (required)
            fprintf(stderr, "replay: %s: %s\n", dir, strerror(errno));
        return required ? -1 : 0;
    }
    char *names[4096];
    unsigned n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL && n < 4096u) {
        if (e->d_name[0] == '.')
            continue;
        names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, n, sizeof names[0], cmp_str);
    int ran = 0;
    for (unsigned i = 0; i < n; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        size_t size = 0;
        uint8_t *buf = read_file(path, &size);
        free(names[i]);
        if (!buf)
            return -1;
        LLVMFuzzerTestOneInput(buf, size);
        ran++;
        if (keep && n_seeds < MAX_SEEDS)
            seeds[n_seeds++] = (input_t){buf, size};
        else
            free(buf);
    }
    return ran;
}

static const uint8_t interesting[] = {0x00, 0x01, 0x7F, 0x80, 0xFF, 0xFE, 0x20, 0x0A,
                                      0x3D, 0x2C, 0x2D, 0x2E, 0x30, 0x39, 0x5B, 0x65};

/* One mutated input into out (capacity cap); returns its size. */
static size_t mutate(uint8_t *out, size_t cap)
{
    const input_t *s = &seeds[rng_below(n_seeds)];
    size_t n = s->size < cap ? s->size : cap;
    memcpy(out, s->data, n);
    unsigned rounds = 1u + (unsigned)rng_below(8);
    for (unsigned r = 0; r < rounds; r++) {
        switch (rng_below(8)) {
        case 0: /* flip one bit */
            if (n)
                out[rng_below(n)] ^= (uint8_t)(1u << rng_below(8));
            break;
        case 1: /* an interesting byte */
            if (n)
                out[rng_below(n)] = interesting[rng_below(sizeof interesting)];
            break;
        case 2: /* a random byte */
            if (n)
                out[rng_below(n)] = (uint8_t)rng_next();
            break;
        case 3: { /* insert a random run */
            size_t at = rng_below(n + 1u), len = 1u + rng_below(8);
            if (n + len > cap)
                break;
            memmove(out + at + len, out + at, n - at);
            for (size_t i = 0; i < len; i++)
                out[at + i] = (uint8_t)rng_next();
            n += len;
            break;
        }
        case 4: { /* erase a run */
            if (!n)
                break;
            size_t at = rng_below(n), len = 1u + rng_below(n - at < 16u ? n - at : 16u);
            memmove(out + at, out + at + len, n - at - len);
            n -= len;
            break;
        }
        case 5: { /* copy a run inside the input */
            if (n < 2u)
                break;
            size_t from = rng_below(n), to = rng_below(n), len = 1u + rng_below(16);
            if (from + len > n)
                len = n - from;
            if (to + len > n)
                len = n - to;
            memmove(out + to, out + from, len);
            break;
        }
        case 6: { /* splice: the tail of another seed */
            const input_t *o = &seeds[rng_below(n_seeds)];
            size_t at = rng_below(n + 1u), from = rng_below(o->size + 1u);
            size_t len = o->size - from;
            if (at + len > cap)
                len = cap - at;
            memcpy(out + at, o->data + from, len);
            n = at + len;
            break;
        }
        default: /* truncate */
            n = rng_below(n + 1u);
            break;
        }
    }
    return n;
}

int main(int argc, char **argv)
{
    long mutations = 3000;
    uint64_t seed = 0x9E3779B97F4A7C15ull;
    size_t max_len = DEFAULT_MAX_LEN;
    int i = 1;
    for (; i < argc && strncmp(argv[i], "--", 2) == 0; i += 2) {
        if (i + 1 >= argc) {
            fprintf(stderr, "replay: %s needs a value\n", argv[i]);
            return 2;
        }
        char *end;
        unsigned long long v = strtoull(argv[i + 1], &end, 0);
        if (*end) {
            fprintf(stderr, "replay: %s: not a number: %s\n", argv[i], argv[i + 1]);
            return 2;
        }
        if (strcmp(argv[i], "--mutations") == 0)
            mutations = (long)v;
        else if (strcmp(argv[i], "--seed") == 0)
            seed = v ? v : 1u;
        else if (strcmp(argv[i], "--max-len") == 0)
            max_len = (size_t)v;
        else {
            fprintf(stderr, "replay: unknown flag %s\n", argv[i]);
            return 2;
        }
    }
    if (i >= argc) {
        fprintf(stderr, "usage: %s [--mutations N] [--seed S] [--max-len L] SEED_DIR "
                        "[REGRESS_DIR...]\n", argv[0]);
        return 2;
    }
    int ns = run_dir(argv[i], 1, 1);
    if (ns <= 0) {
        fprintf(stderr, "replay: no seed inputs in %s\n", argv[i]);
        return 1;
    }
    int nr = 0;
    for (int k = i + 1; k < argc; k++) {
        int r = run_dir(argv[k], 0, 0);
        if (r < 0)
            return 1;
        nr += r;
    }
    rng_state = seed;
    uint8_t *buf = malloc(max_len ? max_len : 1u);
    if (!buf)
        return 1;
    for (long m = 0; m < mutations; m++) {
        size_t n = mutate(buf, max_len);
        /* A copy of exactly n bytes, so ASan sees a read past the input's end. */
        uint8_t *in = malloc(n ? n : 1u);
        if (!in)
            return 1;
        memcpy(in, buf, n);
        LLVMFuzzerTestOneInput(in, n);
        free(in);
    }
    free(buf);
    for (unsigned k = 0; k < n_seeds; k++)
        free(seeds[k].data);
    printf("%s: %d seed inputs, %d regression inputs, %ld mutations: no property broken\n",
           argv[0], ns, nr, mutations);
    return 0;
}
