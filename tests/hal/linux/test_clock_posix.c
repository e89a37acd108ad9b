/* test_clock_posix.c: hal/linux/clock_posix.c and log_stderr.c: monotonic microseconds (the
 * 32-bit value is the low half of the 64-bit one), wait_until reaches its time, returns at once
 * for a past time, and a signal ends it early with HAL_EAGAIN (so devreach-fw sees SIGINT);
 * the stderr log's format and level filter. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/time.h>
#include <unistd.h>

#include "hal/linux/clock_posix.h"
#include "hal/linux/log_stderr.h"
#include "tests/testlib.h"

static volatile sig_atomic_t g_alarm;
static void on_alarm(int sig)
{
    (void)sig;
    g_alarm = 1;
}

int main(void)
{
    hal_clock_t *c = hal_clock_posix();
    int64_t prev = hal_clock_posix_now_us64();
    int ok = 1;
    for (int i = 0; i < 10000; i++) {
        int64_t a = hal_clock_posix_now_us64();
        dr_us_t b = hal_clock_now_us(c);
        int64_t d = hal_clock_posix_now_us64();
        ok &= a >= prev && d >= a;
        ok &= dr_us_elapsed(b, (dr_us_t)(uint64_t)a) <= (uint32_t)(d - a);
        prev = d;
    }
    CHECK(ok);

    dr_us_t t = hal_clock_now_us(c) + 2000u;
    CHECK_EQ(hal_clock_wait_until(c, t), HAL_OK);
    CHECK((int32_t)(hal_clock_now_us(c) - t) >= 0);
    CHECK_EQ(hal_clock_wait_until(c, hal_clock_now_us(c) - 1000u), HAL_OK); /* past: at once */

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm; /* no SA_RESTART */
    sigaction(SIGALRM, &sa, NULL);
    struct itimerval it = {{0, 0}, {0, 5000}};
    setitimer(ITIMER_REAL, &it, NULL);
    t = hal_clock_now_us(c) + 2000000u;
    CHECK_EQ(hal_clock_wait_until(c, t), HAL_EAGAIN);
    CHECK(g_alarm);
    CHECK((int32_t)(hal_clock_now_us(c) - t) < 0);

    /* log: format, level filter */
    char path[] = "/tmp/dr_log_XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    fflush(stderr);
    int saved = dup(2);
    dup2(fd, 2);
    hal_log_stderr_t ls;
    hal_log_t *log = hal_log_stderr_init(&ls, "devreach-fw", HAL_LOG_WARN);
    hal_log(log, HAL_LOG_INFO, "not shown", 1);
    hal_log(log, HAL_LOG_ERROR, "can: bus-off", 3);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    char buf[256] = {0};
    CHECK(pread(fd, buf, sizeof buf - 1, 0) > 0);
    close(fd);
    unlink(path);
    CHECK(strcmp(buf, "devreach-fw: [error] can: bus-off 3\n") == 0);
    return dr_test_end();
}
