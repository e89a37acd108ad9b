/* opt.c: the host programs' command-line scanner (opt.h). */
#include "sim/opt.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void sim_opt_init(sim_opt_t *o, int argc, char **argv, const char *prog, FILE *err)
{
    memset(o, 0, sizeof *o);
    o->argc = argc;
    o->argv = argv;
    o->i = 0;
    o->prog = prog;
    o->err = err;
}

int sim_opt_next(sim_opt_t *o)
{
    if (++o->i >= o->argc)
        return 0;
    const char *a = o->argv[o->i];
    const char *eq = strncmp(a, "--", 2) == 0 ? strchr(a, '=') : NULL;
    o->value = NULL;
    if (eq) {
        size_t n = (size_t)(eq - a);
        if (n >= sizeof o->flag)
            n = sizeof o->flag - 1;
        memcpy(o->flag, a, n);
        o->flag[n] = '\0';
        o->value = eq + 1;
    } else {
        snprintf(o->flag, sizeof o->flag, "%s", a);
    }
    return 1;
}

int sim_opt_is(const sim_opt_t *o, const char *name)
{
    return strcmp(o->flag, name) == 0;
}

int sim_opt_value(sim_opt_t *o, const char **v)
{
    if (!o->value) {
        if (o->i + 1 >= o->argc) {
            fprintf(o->err, "%s: %s needs a value (try --help)\n", o->prog, o->flag);
            return -1;
        }
        o->value = o->argv[++o->i];
    }
    *v = o->value;
    return 0;
}

int sim_opt_no_value(const sim_opt_t *o)
{
    if (o->value) {
        fprintf(o->err, "%s: %s takes no value\n", o->prog, o->flag);
        return -1;
    }
    return 0;
}

int sim_opt_double(sim_opt_t *o, double *out, double lo, double hi)
{
    const char *s;
    if (sim_opt_value(o, &s) != 0)
        return -1;
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v) || v < lo || v > hi) {
        fprintf(o->err, "%s: %s wants a number in [%g, %g], not '%s'\n", o->prog, o->flag, lo, hi,
                s);
        return -1;
    }
    *out = v;
    return 0;
}

int sim_opt_u64(sim_opt_t *o, unsigned long long *out, unsigned long long lo,
                unsigned long long hi)
{
    const char *s;
    if (sim_opt_value(o, &s) != 0)
        return -1;
    char *end = NULL;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (end == s || *end || errno || s[0] < '0' || s[0] > '9' || v < lo || v > hi) {
        fprintf(o->err, "%s: %s wants an integer in [%llu, %llu], not '%s'\n", o->prog, o->flag,
                lo, hi, s);
        return -1;
    }
    *out = v;
    return 0;
}

int sim_opt_unknown(const sim_opt_t *o)
{
    fprintf(o->err, "%s: unknown flag '%s' (try --help)\n", o->prog, o->flag);
    return -1;
}
