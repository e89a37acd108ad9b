/* test_target_vectors.c (label target): the firmware core under QEMU mps2-an386 computes, bit
 * for bit, what it computes on the host.
 *
 * Runs every vector group here (host build), then runs the Cortex-M4 image under
 *   qemu-system-arm -M mps2-an386 -semihosting-config enable=on,target=native ...
 * and compares the two texts byte for byte (tv.h describes the format): the group CRC lines
 * name what differs, the first differing line is printed. Usage:
 *   test_target_vectors --qemu PATH --image ELF [--dump FILE] [--host-only]
 * A missing QEMU or image is a failure under CI=true and a skip (exit 77) otherwise. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/target/tv.h"
#include "tests/testlib.h"

#define SKIP 77

typedef struct {
    char *p;
    size_t n, cap;
} buf_t;

static void buf_sink(void *ctx, const char *s, uint32_t n)
{
    buf_t *b = ctx;
    if (b->n + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 65536;
        while (cap < b->n + n + 1)
            cap *= 2;
        char *p = realloc(b->p, cap);
        if (!p) {
            fprintf(stderr, "out of memory\n");
            exit(2);
        }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = '\0';
}

static int exists_exec(const char *path)
{
    return path && access(path, X_OK) == 0;
}

static int exists_file(const char *path)
{
    struct stat st;
    return path && stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int missing(const char *what, const char *path)
{
    const char *ci = getenv("CI");
    int strict = ci && (strcmp(ci, "true") == 0 || strcmp(ci, "1") == 0);
    fprintf(stderr, "test_target_vectors: %s not found (%s)%s\n", what, path ? path : "unset",
            strict ? ": FAIL under CI=true" : ": skipped (set CI=true to fail)");
    return strict ? 1 : SKIP;
}

/* Run QEMU on image, its stdout into *out; returns its exit status (or -1). */
static int run_qemu(buf_t *out, const char *qemu, const char *image)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        dup2(fd[1], 1);
        close(fd[0]);
        close(fd[1]);
        execl(qemu, qemu, "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
              "-semihosting-config", "enable=on,target=native", "-kernel", image, (char *)0);
        fprintf(stderr, "exec %s: %s\n", qemu, strerror(errno));
        _exit(127);
    }
    close(fd[1]);
    char chunk[65536];
    ssize_t r;
    while ((r = read(fd[0], chunk, sizeof chunk)) > 0)
        buf_sink(out, chunk, (uint32_t)r);
    close(fd[0]);
    int st = 0;
    if (waitpid(pid, &st, 0) < 0)
        return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* Print the lines that start with '=' from both outputs (the per-group CRCs). */
static void print_crcs(const char *tag, const char *s)
{
    for (const char *l = s; l && *l;) {
        const char *e = strchr(l, '\n');
        size_t n = e ? (size_t)(e - l) : strlen(l);
        if (*l == '=')
            fprintf(stderr, "  %s %.*s\n", tag, (int)n, l);
        l = e ? e + 1 : NULL;
    }
}

static void first_diff(const char *a, const char *b)
{
    unsigned line = 1;
    const char *la = a, *lb = b;
    while (*a && *a == *b) {
        if (*a == '\n') {
            line++;
            la = a + 1;
            lb = b + 1;
        }
        a++;
        b++;
    }
    const char *ea = strchr(la, '\n'), *eb = strchr(lb, '\n');
    fprintf(stderr, "first difference at line %u:\n  host:   %.*s\n  target: %.*s\n", line,
            (int)(ea ? ea - la : (long)strlen(la)), la, (int)(eb ? eb - lb : (long)strlen(lb)),
            lb);
}

static unsigned count_groups(const char *s)
{
    unsigned n = 0;
    for (const char *l = s; l && *l;) {
        if (l[0] == '=' && l[1] == ' ')
            n++;
        const char *e = strchr(l, '\n');
        l = e ? e + 1 : NULL;
    }
    return n;
}

int main(int argc, char **argv)
{
    const char *qemu = NULL, *image = NULL, *dump = NULL;
    int host_only = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--qemu") && i + 1 < argc)
            qemu = argv[++i];
        else if (!strcmp(argv[i], "--image") && i + 1 < argc)
            image = argv[++i];
        else if (!strcmp(argv[i], "--dump") && i + 1 < argc)
            dump = argv[++i];
        else if (!strcmp(argv[i], "--host-only"))
            host_only = 1;
        else {
            fprintf(stderr, "usage: %s --qemu PATH --image ELF [--dump FILE] [--host-only]\n",
                    argv[0]);
            return 2;
        }
    }

    buf_t host = { 0 };
    dr_tv_t tv;
    dr_tv_init(&tv, buf_sink, &host);
    dr_tv_all(&tv);
    /* the host run itself: groups present, non-trivial, deterministic */
    CHECK(host.n > 0);
    CHECK(tv.total_words > 1000u);
    CHECK_EQ(count_groups(host.p), tv.n_groups);
    {
        buf_t again = { 0 };
        dr_tv_t tv2;
        dr_tv_init(&tv2, buf_sink, &again);
        dr_tv_all(&tv2);
        CHECK(again.n == host.n && memcmp(again.p, host.p, host.n) == 0);
        free(again.p);
    }
    if (dump) {
        FILE *f = fopen(dump, "w");
        if (f) {
            fwrite(host.p, 1, host.n, f);
            fclose(f);
        }
    }
    printf("host: %u groups, %u words, crc %08x\n", tv.n_groups, tv.total_words, tv.total_crc);
    if (host_only)
        return dr_test_end();

    if (!exists_exec(qemu))
        return dr_test_failures() ? 1 : missing("qemu-system-arm", qemu);
    if (!exists_file(image))
        return dr_test_failures() ? 1 : missing("the mps2-an386 vectors image", image);

    buf_t target = { 0 };
    int rc = run_qemu(&target, qemu, image);
    CHECK_EQ(rc, 0);
    if (dump && target.p) {
        char path[4096];
        snprintf(path, sizeof path, "%s.target", dump);
        FILE *f = fopen(path, "w");
        if (f) {
            fwrite(target.p, 1, target.n, f);
            fclose(f);
        }
    }
    int same = target.p && target.n == host.n && memcmp(target.p, host.p, host.n) == 0;
    CHECK(same);
    if (!same) {
        fprintf(stderr, "host and target outputs differ (%zu vs %zu bytes)\n", host.n, target.n);
        print_crcs("host  ", host.p);
        print_crcs("target", target.p ? target.p : "");
        first_diff(host.p, target.p ? target.p : "");
    } else {
        printf("target: identical, %zu bytes\n", target.n);
        print_crcs("", host.p);
    }
    free(host.p);
    free(target.p);
    return dr_test_end();
}
