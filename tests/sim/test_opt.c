/* test_opt.c: sim/opt.c: "--flag value" and "--flag=value" give the same value; a flag without
 * its value, a value given to a flag that takes none, numbers out of range or with trailing
 * text, negative integers and unknown flags are refused with a message naming the flag. */
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "sim/opt.h"
#include "tests/testlib.h"

static char msg[512];

/* Scan argv (NULL-terminated) with the flags --seed (integer 0..100), --hz (number 0..10),
 * --name (string) and --quiet (no value); 0, or -1 with the message in msg. */
static int scan(const char *const *args, unsigned long long *seed, double *hz, const char **name,
                int *quiet)
{
    char *argv[16];
    int argc = 0;
    argv[argc++] = (char *)"prog";
    for (int k = 0; args[k] && argc < 16; k++)
        argv[argc++] = (char *)args[k];
    FILE *err = tmpfile();
    sim_opt_t o;
    sim_opt_init(&o, argc, argv, "prog", err);
    int rc = 0;
    while (rc == 0 && sim_opt_next(&o)) {
        if (sim_opt_is(&o, "--seed"))
            rc = sim_opt_u64(&o, seed, 0, 100);
        else if (sim_opt_is(&o, "--hz"))
            rc = sim_opt_double(&o, hz, 0, 10);
        else if (sim_opt_is(&o, "--name"))
            rc = sim_opt_value(&o, name);
        else if (sim_opt_is(&o, "--quiet")) {
            rc = sim_opt_no_value(&o);
            *quiet = 1;
        } else
            rc = sim_opt_unknown(&o);
    }
    msg[0] = 0;
    rewind(err);
    size_t n = fread(msg, 1, sizeof msg - 1, err);
    msg[n] = 0;
    fclose(err);
    return rc;
}

static void both_spellings(void)
{
    unsigned long long seed = 0;
    double hz = 0;
    const char *name = NULL;
    int quiet = 0;
    CHECK_EQ(scan((const char *const[]){"--seed", "42", "--hz=2.5", "--name", "a=b", "--quiet",
                                        NULL},
                  &seed, &hz, &name, &quiet),
             0);
    CHECK_EQ(seed, 42);
    CHECK(hz == 2.5);
    CHECK(name && strcmp(name, "a=b") == 0);
    CHECK_EQ(quiet, 1);
    CHECK_EQ(scan((const char *const[]){"--seed=7", "--name=x", NULL}, &seed, &hz, &name, &quiet),
             0);
    CHECK_EQ(seed, 7);
    CHECK(strcmp(name, "x") == 0);
    CHECK_EQ(scan((const char *const[]){"--name=", NULL}, &seed, &hz, &name, &quiet), 0);
    CHECK(strcmp(name, "") == 0);
}

static void refusals(void)
{
    unsigned long long seed = 5;
    double hz = 1;
    const char *name = NULL;
    int quiet = 0;
    struct {
        const char *args[3];
        const char *says;
    } bad[] = {
        {{"--seed", NULL}, "--seed needs a value"},
        {{"--seed", "101"}, "--seed wants an integer in [0, 100], not '101'"},
        {{"--seed", "-1"}, "--seed wants an integer"},
        {{"--seed", "1x"}, "--seed wants an integer"},
        {{"--seed", ""}, "--seed wants an integer"},
        {{"--hz", "nan"}, "--hz wants a number in [0, 10], not 'nan'"},
        {{"--hz", "11"}, "--hz wants a number"},
        {{"--hz=1e", NULL}, "--hz wants a number"},
        {{"--quiet=1", NULL}, "--quiet takes no value"},
        {{"--loud", NULL}, "unknown flag '--loud'"},
        {{"-x", NULL}, "unknown flag '-x'"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        CHECK_EQ(scan(bad[k].args, &seed, &hz, &name, &quiet), -1);
        CHECK(strncmp(msg, "prog: ", 6) == 0);
        if (!strstr(msg, bad[k].says))
            fprintf(stderr, "message '%s' lacks '%s'\n", msg, bad[k].says);
        CHECK(strstr(msg, bad[k].says) != NULL);
    }
    CHECK_EQ(seed, 5); /* nothing written on a refusal */
    CHECK(hz == 1);
}

int main(void)
{
    DR_RUN(both_spellings);
    DR_RUN(refusals);
    return dr_test_end();
}
