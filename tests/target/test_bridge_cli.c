/* test_bridge_cli.c (label unit): devreach-bridge's command line: --help, bad flags (exit 2),
 * interfaces that cannot be opened (exit 1, a one-line error naming the interface). This
 * machine's kernel may have no SocketCAN at all; that is one of the exit-1 cases too.
 * Usage: test_bridge_cli PATH-TO-devreach-bridge */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/testlib.h"

/* Run prog with args; its status, and stdout+stderr into out. */
static int run(char *out, size_t cap, const char *prog, const char *a1, const char *a2)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fd[1], 1);
        dup2(fd[1], 2);
        close(fd[0]);
        close(fd[1]);
        execl(prog, prog, a1, a2, (char *)0);
        _exit(127);
    }
    close(fd[1]);
    size_t n = 0;
    ssize_t r;
    while (n + 1 < cap && (r = read(fd[0], out + n, cap - 1 - n)) > 0)
        n += (size_t)r;
    out[n] = '\0';
    close(fd[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static unsigned lines(const char *s)
{
    unsigned n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s PATH-TO-devreach-bridge\n", argv[0]);
        return 2;
    }
    const char *bridge = argv[1];
    static char out[8192];

    CHECK_EQ(run(out, sizeof out, bridge, "--help", NULL), 0);
    CHECK(strstr(out, "--can IFACE") != NULL);
    CHECK(strstr(out, "DEVREACH_FIXATION") != NULL);

    CHECK_EQ(run(out, sizeof out, bridge, "--bogus", NULL), 2);
    CHECK(strstr(out, "--bogus") != NULL);
    CHECK_EQ(lines(out), 1);

    CHECK_EQ(run(out, sizeof out, bridge, "--lcm", "memq://"), 2); /* no --can */
    CHECK(strstr(out, "--can") != NULL);
    CHECK_EQ(lines(out), 1);

    CHECK_EQ(run(out, sizeof out, bridge, "--can", NULL), 2); /* --can without its value */
    CHECK_EQ(lines(out), 1);

    CHECK_EQ(run(out, sizeof out, bridge, "--can", "nosuchcan7"), 1);
    CHECK(strstr(out, "nosuchcan7") != NULL);
    CHECK_EQ(lines(out), 1);

    CHECK_EQ(run(out, sizeof out, bridge, "--can", "lo"), 1); /* not a CAN interface */
    CHECK(strstr(out, "'lo'") != NULL);
    CHECK_EQ(lines(out), 1);
    return dr_test_end();
}
