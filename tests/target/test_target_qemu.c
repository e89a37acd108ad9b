/* test_target_qemu.c (label target): run one QEMU mps2-an386 image that checks itself (prints
 * "ALL PASS" and exits 0 through semihosting), e.g. qemu_port_main.c. Usage:
 *   test_target_qemu --qemu PATH --image ELF [--expect LINE]...
 * Each --expect LINE must appear as a whole line of the output. A missing QEMU or image fails
 * under CI=true and skips (77) otherwise. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/testlib.h"

static int missing(const char *what, const char *path)
{
    const char *ci = getenv("CI");
    int strict = ci && (!strcmp(ci, "true") || !strcmp(ci, "1"));
    fprintf(stderr, "test_target_qemu: %s not found (%s)%s\n", what, path ? path : "unset",
            strict ? ": FAIL under CI=true" : ": skipped (set CI=true to fail)");
    return strict ? 1 : 77;
}

static int has_line(const char *text, const char *line)
{
    size_t n = strlen(line);
    for (const char *p = text; (p = strstr(p, line)) != NULL; p++)
        if ((p == text || p[-1] == '\n') && (p[n] == '\n' || p[n] == '\0'))
            return 1;
    return 0;
}

int main(int argc, char **argv)
{
    const char *qemu = NULL, *image = NULL;
    const char *expect[16];
    unsigned n_expect = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--qemu") && i + 1 < argc)
            qemu = argv[++i];
        else if (!strcmp(argv[i], "--image") && i + 1 < argc)
            image = argv[++i];
        else if (!strcmp(argv[i], "--expect") && i + 1 < argc && n_expect < 16u)
            expect[n_expect++] = argv[++i];
        else {
            fprintf(stderr, "usage: %s --qemu PATH --image ELF [--expect LINE]...\n", argv[0]);
            return 2;
        }
    }
    if (!qemu || access(qemu, X_OK) != 0)
        return missing("qemu-system-arm", qemu);
    if (!image || access(image, R_OK) != 0)
        return missing("the image", image);

    int fd[2];
    if (pipe(fd) != 0)
        return 1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 1);
        close(fd[0]);
        close(fd[1]);
        execl(qemu, qemu, "-M", "mps2-an386", "-icount", "shift=0,sleep=off", "-nographic", "-monitor",
              "none", "-serial", "none", "-semihosting-config", "enable=on,target=native",
              "-kernel", image, (char *)0);
        fprintf(stderr, "exec %s: %s\n", qemu, strerror(errno));
        _exit(127);
    }
    close(fd[1]);
    static char out[1 << 20];
    size_t n = 0;
    ssize_t r;
    while (n + 1 < sizeof out && (r = read(fd[0], out + n, sizeof out - 1 - n)) > 0)
        n += (size_t)r;
    out[n] = '\0';
    close(fd[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    fputs(out, stdout);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    CHECK(has_line(out, "ALL PASS"));
    for (unsigned i = 0; i < n_expect; i++)
        if (!CHECK(has_line(out, expect[i])))
            fprintf(stderr, "missing line: %s\n", expect[i]);
    return dr_test_end();
}
