/* test_truth.c: sim/truth.c: the samples and reaches tables have a header with one name per
 * column, every row has as many fields as its header, the fields read back to the values
 * written (to the printed precision), and a target not presented yet is written as nan. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/truth.h"
#include "tests/testlib.h"

static int fields(const char *line)
{
    int n = 1;
    for (const char *c = line; *c && *c != '\n'; c++)
        n += *c == ',';
    return n;
}

/* Write with fn into a temporary file, return its text (static buffer). */
static const char *text_of(void (*fn)(FILE *, const void *), const void *arg, int header_only)
{
    static char buf[4096];
    FILE *f = tmpfile();
    CHECK(f != NULL);
    if (!f)
        return "";
    fn(f, header_only ? NULL : arg);
    rewind(f);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

static void w_truth(FILE *f, const void *a)
{
    if (a)
        sim_truth_row(f, a);
    else
        sim_truth_header(f);
}

static void w_reach(FILE *f, const void *a)
{
    if (a)
        sim_reach_row(f, a);
    else
        sim_reach_header(f);
}

static void samples_table(void)
{
    sim_truth_t t;
    memset(&t, 0, sizeof t);
    t.t_us = 123456;
    t.trial = 7;
    t.q_rad[0] = 0.5;
    t.q_rad[1] = -1.25;
    t.qd_radps[0] = 0.125;
    t.hand_mm[0] = 301.5;
    t.hand_mm[1] = 99.25;
    t.target_mm[0] = NAN;
    t.target_mm[1] = NAN;
    t.pan_rad = 0.75;
    t.tilt_rad = -0.5;
    t.tau_nm[1] = 1.5;
    t.gaze = 2;
    char head[512];
    snprintf(head, sizeof head, "%s", text_of(w_truth, NULL, 1));
    CHECK(strncmp(head, "t_us,trial,", 11) == 0);
    const char *row = text_of(w_truth, &t, 0);
    CHECK_EQ(fields(row), fields(head));
    CHECK_EQ(fields(head), 15);
    char *end;
    CHECK_EQ(strtoul(row, &end, 10), 123456);
    CHECK_EQ(strtol(end + 1, &end, 10), 7);
    CHECK_NEAR(strtod(end + 1, &end), 0.5, 1e-6);
    CHECK_NEAR(strtod(end + 1, &end), -1.25, 1e-6);
    CHECK_NEAR(strtod(end + 1, &end), 0.125, 1e-5);
    CHECK_NEAR(strtod(end + 1, &end), 0.0, 1e-5);
    CHECK_NEAR(strtod(end + 1, &end), 301.5, 1e-3);
    CHECK_NEAR(strtod(end + 1, &end), 99.25, 1e-3);
    CHECK(isnan(strtod(end + 1, &end))); /* no target yet */
    CHECK(isnan(strtod(end + 1, &end)));
    CHECK_NEAR(strtod(end + 1, &end), 0.75, 1e-6);
    CHECK_NEAR(strtod(end + 1, &end), -0.5, 1e-6);
    CHECK_NEAR(strtod(end + 1, &end), 0.0, 1e-5);
    CHECK_NEAR(strtod(end + 1, &end), 1.5, 1e-5);
    CHECK_EQ(strtol(end + 1, &end, 10), 2);
    CHECK(*end == '\n');
}

static void reaches_table(void)
{
    sim_reach_t r;
    memset(&r, 0, sizeof r);
    r.t_us = 42;
    r.trial = 3;
    r.target_index = -1;
    r.target_mm[0] = 250;
    r.target_mm[1] = 120;
    r.hand_mm[0] = 253;
    r.hand_mm[1] = 124;
    r.error_mm = 5;
    r.q_rad[0] = 0.25;
    r.q_rad[1] = 1.5;
    r.on_target = 1;
    char head[512];
    snprintf(head, sizeof head, "%s", text_of(w_reach, NULL, 1));
    CHECK(strstr(head, "error_mm") != NULL);
    const char *row = text_of(w_reach, &r, 0);
    CHECK_EQ(fields(row), fields(head));
    CHECK_EQ(fields(head), 11);
    char *end;
    CHECK_EQ(strtoul(row, &end, 10), 42);
    CHECK_EQ(strtol(end + 1, &end, 10), 3);
    CHECK_EQ(strtol(end + 1, &end, 10), -1);
    CHECK_NEAR(strtod(end + 1, &end), 250, 1e-3);
    CHECK_NEAR(strtod(end + 1, &end), 120, 1e-3);
    CHECK_NEAR(strtod(end + 1, &end), 253, 1e-3);
    CHECK_NEAR(strtod(end + 1, &end), 124, 1e-3);
    CHECK_NEAR(strtod(end + 1, &end), 5, 1e-3);
    CHECK_NEAR(strtod(end + 1, &end), 0.25, 1e-6);
    CHECK_NEAR(strtod(end + 1, &end), 1.5, 1e-6);
    CHECK_EQ(strtol(end + 1, &end, 10), 1);
}

int main(void)
{
    DR_RUN(samples_table);
    DR_RUN(reaches_table);
    return dr_test_end();
}
