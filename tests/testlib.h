/* testlib.h: the whole test framework of devreach (plain C, no Unity, no cmocka).
 *
 * A test program calls the CHECK macros, then returns dr_test_end(): 0 if every check passed,
 * 1 otherwise. Every failed check prints file:line and the values it compared. */
#ifndef DR_TESTLIB_H
#define DR_TESTLIB_H

#include <stdint.h>
#include <stdio.h>

/* Record one check; prints a diagnostic when ok == 0. Returns ok. */
int dr_test_check(int ok, const char *file, int line, const char *expr);
/* Integer equality check with both values printed. */
int dr_test_check_eq(long long a, long long b, const char *file, int line, const char *ea,
                     const char *eb);
/* |a - b| <= tol, with the values printed. */
int dr_test_check_near(double a, double b, double tol, const char *file, int line,
                       const char *ea, const char *eb);
/* Prints "<prog>: N passed, N failed" and returns the exit status for main(). */
int dr_test_end(void);
/* Number of checks that failed so far. */
int dr_test_failures(void);

#define CHECK(cond) dr_test_check(!!(cond), __FILE__, __LINE__, #cond)
#define CHECK_EQ(a, b) dr_test_check_eq((long long)(a), (long long)(b), __FILE__, __LINE__, #a, #b)
#define CHECK_NEAR(a, b, tol)                                                                      \
    dr_test_check_near((double)(a), (double)(b), (double)(tol), __FILE__, __LINE__, #a, #b)

/* Run the named test case fn (a void function of CHECKs) and print its name if any of its
 * checks failed: main() becomes a list of DR_RUN(case) lines. */
#define DR_RUN(fn)                                                                                 \
    do {                                                                                           \
        int dr_run_failed0_ = dr_test_failures();                                                  \
        fn();                                                                                      \
        if (dr_test_failures() != dr_run_failed0_)                                                 \
            fprintf(stderr, "FAILED case %s\n", #fn);                                              \
    } while (0)

#endif
