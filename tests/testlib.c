#include "tests/testlib.h"

#include <math.h>
#include <stdio.h>

static int g_pass;
static int g_fail;

int dr_test_check(int ok, const char *file, int line, const char *expr)
{
    if (ok) {
        g_pass++;
    } else {
        g_fail++;
        fprintf(stderr, "%s:%d: CHECK failed: %s\n", file, line, expr);
    }
    return ok;
}

int dr_test_check_eq(long long a, long long b, const char *file, int line, const char *ea,
                     const char *eb)
{
    int ok = (a == b);
    if (!ok)
        fprintf(stderr, "%s:%d: CHECK_EQ failed: %s == %lld, %s == %lld\n", file, line, ea, a, eb,
                b);
    return dr_test_check(ok, file, line, "CHECK_EQ");
}

int dr_test_check_near(double a, double b, double tol, const char *file, int line,
                       const char *ea, const char *eb)
{
    int ok = (fabs(a - b) <= tol) && !isnan(a) && !isnan(b);
    if (!ok)
        fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s == %.9g, %s == %.9g, tol %.3g\n", file,
                line, ea, a, eb, b, tol);
    return dr_test_check(ok, file, line, "CHECK_NEAR");
}

int dr_test_failures(void)
{
    return g_fail;
}

int dr_test_end(void)
{
    printf("%d passed, %d failed\n", g_pass, g_fail);
    if (g_pass == 0 && g_fail == 0) {
        fprintf(stderr, "no checks ran: a test must assert something\n");
        return 1;
    }
    return g_fail ? 1 : 0;
}
