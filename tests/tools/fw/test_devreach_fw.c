/* test_devreach_fw.c: tools/fw/devreach_fw.c's command line, run as a process (argv[1] is the
 * devreach-fw executable): --help documents every flag and exits 0; bad flags give one line on
 * stderr and exit 2; an interface that does not exist (or a kernel without SocketCAN) gives
 * one line and exit 1; --lockstep-strict excludes the other lockstep modes and a wall-clock
 * fixation age. The control loop itself runs on vcan in tests/hil. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/testlib.h"

static char g_out[16384], g_err[16384];

static int slurp(int fd, char *buf, size_t size)
{
    size_t n = 0;
    ssize_t k;
    while (n + 1 < size && (k = read(fd, buf + n, size - 1 - n)) > 0)
        n += (size_t)k;
    buf[n] = 0;
    return (int)n;
}

/* Run exe with args (NULL-terminated); capture stdout and stderr; return the exit status. */
static int run(const char *exe, const char *const *args)
{
    int po[2], pe[2];
    if (pipe(po) || pipe(pe))
        return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(po[1], 1);
        dup2(pe[1], 2);
        close(po[0]);
        close(pe[0]);
        char *argv[16];
        int n = 0;
        argv[n++] = (char *)exe;
        for (; args[n - 1] && n < 15; n++)
            argv[n] = (char *)args[n - 1];
        argv[n] = NULL;
        execv(exe, argv);
        _exit(127);
    }
    close(po[1]);
    close(pe[1]);
    slurp(po[0], g_out, sizeof g_out);
    slurp(pe[0], g_err, sizeof g_err);
    close(po[0]);
    close(pe[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int lines(const char *s)
{
    int n = 0;
    for (; *s; s++)
        n += *s == '\n';
    return n;
}

static void bad(const char *exe, int want, const char *const *args, const char *needle)
{
    int rc = run(exe, args);
    CHECK_EQ(rc, want);
    CHECK_EQ(lines(g_err), 1);
    CHECK(strncmp(g_err, "devreach-fw: ", 13) == 0);
    CHECK(strstr(g_err, needle) != NULL);
    if (!strstr(g_err, needle))
        fprintf(stderr, "stderr was: %s", g_err);
    CHECK_EQ(g_out[0], 0);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_devreach_fw DEVREACH_FW\n");
        return 2;
    }
    const char *exe = argv[1];
    CHECK_EQ(run(exe, (const char *const[]){"--help", NULL}), 0);
    const char *flags[] = {"--can IFACE", "--lcm URL", "--map FILE", "--mode MODE", "--rate HZ",
                           "--lockstep", "--help", "--gear", "--q-offset", "train", "evaluate", "track", "candump",
                           "lcm-spy", "SIGINT", "--no-lcm-clear", "devreach-operator-clear",
                           "--lockstep-strict", "--progress-watchdog"};
    for (unsigned i = 0; i < sizeof flags / sizeof flags[0]; i++)
        CHECK(strstr(g_out, flags[i]) != NULL);

    bad(exe, 2, (const char *const[]){NULL}, "--can IFACE is required");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--frobnicate", NULL}, "'--frobnicate'");
    bad(exe, 2, (const char *const[]){"--can", NULL}, "--can needs a value");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--mode", "sleep", NULL}, "--mode");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--rate", "9", NULL}, "--rate");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--rate", "1e3", NULL}, "--rate");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--rate", "-5", NULL}, "--rate");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--duration", "x", NULL}, "--duration");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--gear", "2", NULL}, "--gear");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--gear", "2,0", NULL}, "--gear");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--gear", "2,3x", NULL}, "--gear");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--q-offset", "0,4", NULL}, "--q-offset");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--fix-max-age-ms", "0", NULL},
        "--fix-max-age-ms");
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--fix-max-age-ms", "60001", NULL},
        "--fix-max-age-ms");
    /* the strict lockstep: one lockstep at a time; its clock is the simulator's */
    bad(exe, 2, (const char *const[]){"--can", "vcan0", "--lockstep-strict", "--lockstep", NULL},
        "--lockstep-strict");
    bad(exe, 2,
        (const char *const[]){"--can", "vcan0", "--lockstep-strict", "--exp-lockstep", "/tmp",
                              NULL},
        "--lockstep-strict");
    bad(exe, 2,
        (const char *const[]){"--can", "vcan0", "--lockstep-strict", "--fix-max-age-ms", "200",
                              NULL},
        "--fix-max-age-ms");
    bad(exe, 1, (const char *const[]){"--can", "nosuchcan9", "--lockstep-strict",
                                      "--progress-watchdog", "5", NULL}, "nosuchcan9");
    /* good values pass the parser: the failure is then the missing interface */
    bad(exe, 1, (const char *const[]){"--can", "nosuchcan9", "--gear", "-9.5,100", "--q-offset",
                                      "0.5,-1", "--fix-max-age-ms", "200", NULL}, "nosuchcan9");
    /* no such interface: exit 1 (on a kernel without SocketCAN the interface check comes
     * first, so this holds on every machine) */
    bad(exe, 1, (const char *const[]){"--can", "nosuchcan9", NULL}, "nosuchcan9");
    /* an interface that is not CAN */
    int rc = run(exe, (const char *const[]){"--can", "lo", NULL});
    CHECK_EQ(rc, 1);
    CHECK_EQ(lines(g_err), 1);
    return dr_test_end();
}
