/* exp_cfg.c: the learner's --map-config parser, --change-body and integer lists. */
#include <ctype.h>
#include <errno.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "firmware/learn.h"
#include "firmware/map.h"
#include "tools/experiment/exp.h"

/* devreach's best learner, chosen from measurements (SCHEMA.md, "Choosing the learner"):
 * 32 x 32 cells, local-linear read-out of C/sum(C) on the cells' mean gaze, Eq. 16 with its
 * rate floored at 0.2 and each update's residual spread to visited neighbours (gain 0.2,
 * sigma 1.5 cells), exploration noise +-10 %. */
void exp_learner_default(exp_learner_t *l)
{
    memset(l, 0, sizeof *l);
    snprintf(l->name, sizeof l->name, "devreach");
    l->grid_pan = 32;
    l->grid_tilt = 32;
    l->readout = EXP_READOUT_LOCAL_LINEAR;
    l->lr_floor = 0.2;
    l->noise = 0.1;
    l->spread_gain = 0.2;
    l->spread_sigma = 1.5;
    l->adapt = 1;
    l->adapt_ratio = 1.25;
    l->adapt_thresh = 3.0;
    l->adapt_clip = 2.5;
    l->adapt_sigma = 2.0;
    l->adapt_boost = 0.3;
    l->adapt_warmup = 134;
    l->adapt_decay = 5;
    l->adapt_radius = 4;
    l->adapt_sub = 2;
    l->adapt_sub_dist = 0.01;
    l->adapt_sub_min = 0.25;
    l->adapt_sub_decay = 0;
}

/* The paper's learner: 16x16 table, nearest visited cell, Eq. 16, noise +-10 %. */
void exp_learner_paper(exp_learner_t *l)
{
    memset(l, 0, sizeof *l);
    snprintf(l->name, sizeof l->name, "paper");
    l->grid_pan = 16;
    l->grid_tilt = 16;
    l->readout = EXP_READOUT_NEAREST;
    l->lr_floor = 0.0;
    l->noise = 0.1;
    l->spread_gain = 0.0;
    l->spread_sigma = 1.5;
    l->adapt = 0;
    l->adapt_ratio = 1.25;
    l->adapt_thresh = 3.0;
    l->adapt_clip = 2.5;
    l->adapt_sigma = 3.0;
    l->adapt_boost = 0.9;
    l->adapt_warmup = 134;
    l->adapt_decay = 5;
    l->adapt_radius = 4;
    l->adapt_sub = 0;
    l->adapt_sub_dist = 0.02;
    l->adapt_sub_min = 0.25;
    l->adapt_sub_decay = 0;
}

const char *exp_readout_name(exp_readout_t r)
{
    switch (r) {
    case EXP_READOUT_NEAREST: return "nearest";
    case EXP_READOUT_BILINEAR: return "bilinear";
    case EXP_READOUT_LOCAL_LINEAR: return "local-linear";
    }
    return "?";
}

static char *trim(char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

/* Parse a finite double in [lo, hi]. 0 or -1. */
static int parse_double(const char *s, double lo, double hi, double *out)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (errno != 0 || end == s || *end != '\0' || !(v >= lo && v <= hi))
        return -1;
    *out = v;
    return 0;
}

/* Parse an int in [lo, hi]. 0 or -1. */
static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end = NULL;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

/* The numeric keys: a double field, or an int field (an integer-valued number), in
 * [lo, hi]; `want` names the value in the error ("a number", "cells", ...). */
typedef struct {
    const char *key;
    size_t off;
    int is_int;
    double lo, hi;
    const char *want;
} num_key_t;

#define NUM_D(k, lo, hi, want) {#k, offsetof(exp_learner_t, k), 0, lo, hi, want}
#define NUM_I(k, lo, hi) {#k, offsetof(exp_learner_t, k), 1, lo, hi, "an integer"}
static const num_key_t k_num_keys[] = {
    NUM_D(lr_floor, 0.0, 1.0, "a number"),
    NUM_D(noise, 0.0, 1.0, "a number"),
    NUM_D(spread_gain, 0.0, 0.99, "a number"),
    NUM_D(spread_sigma, 0.1, 10.0, "cells"),
    NUM_D(adapt_ratio, 1.01, 16.0, "a number"),
    NUM_D(adapt_thresh, 0.01, 1000.0, "a number"),
    NUM_D(adapt_sigma, 0.1, 16.0, "a number"),
    NUM_D(adapt_boost, 0.0, 1.0, "a number"),
    NUM_I(adapt_warmup, 0.0, 65535.0),
    NUM_I(adapt_decay, 1.0, 15.0),
    NUM_I(adapt_radius, 0.0, (double)DR_MAP_SPREAD_MAX_RADIUS),
    NUM_I(adapt_sub, 0.0, (double)DR_LEARN_SUB_MAX),
    NUM_D(adapt_sub_dist, 0.0001, 1.0, "rad"),
    NUM_D(adapt_sub_min, 0.0001, 1.0, "a number"),
};
#undef NUM_D
#undef NUM_I

/* A numeric key (k_num_keys) into l: 1 done, 0 not one of them, -1 a bad value (err). */
static int learner_num(exp_learner_t *l, const char *key, const char *val, char *err,
                       size_t errlen)
{
    for (size_t i = 0; i < sizeof k_num_keys / sizeof k_num_keys[0]; i++) {
        const num_key_t *k = &k_num_keys[i];
        if (strcmp(key, k->key) != 0)
            continue;
        double v;
        if (parse_double(val, k->lo, k->hi, &v) != 0 || (k->is_int && v != (double)(int)v)) {
            snprintf(err, errlen, "map-config: %s '%s' (want %s in [%g, %g])", key, val,
                     k->want, k->lo, k->hi);
            return -1;
        }
        char *field = (char *)l + k->off;
        if (k->is_int)
            *(int *)(void *)field = (int)v;
        else
            *(double *)(void *)field = v;
        return 1;
    }
    return 0;
}

/* One key=value pair. */
static int learner_kv(exp_learner_t *l, char *key, char *val, char *err, size_t errlen)
{
    key = trim(key);
    val = trim(val);
    int num = learner_num(l, key, val, err, errlen);
    if (num != 0)
        return num < 0 ? -1 : 0;
    if (strcmp(key, "grid") == 0) {
        char *x = strchr(val, 'x');
        if (!x)
            x = strchr(val, 'X');
        int a, b;
        if (x) {
            *x = '\0';
            if (parse_int(trim(val), 2, 64, &a) != 0 || parse_int(trim(x + 1), 2, 64, &b) != 0) {
                snprintf(err, errlen, "map-config: grid wants NxM with 2 <= N, M <= 64");
                return -1;
            }
        } else {
            if (parse_int(val, 2, 64, &a) != 0) {
                snprintf(err, errlen, "map-config: grid wants NxM with 2 <= N, M <= 64");
                return -1;
            }
            b = a;
        }
        l->grid_pan = a;
        l->grid_tilt = b;
    } else if (strcmp(key, "readout") == 0) {
        if (strcmp(val, "nearest") == 0)
            l->readout = EXP_READOUT_NEAREST;
        else if (strcmp(val, "bilinear") == 0)
            l->readout = EXP_READOUT_BILINEAR;
        else if (strcmp(val, "local-linear") == 0 || strcmp(val, "local_linear") == 0)
            l->readout = EXP_READOUT_LOCAL_LINEAR;
        else {
            snprintf(err, errlen,
                     "map-config: readout '%s' (want nearest, bilinear or local-linear)", val);
            return -1;
        }
    } else if (strcmp(key, "adapt") == 0) {
        if (strcmp(val, "on") == 0 || strcmp(val, "1") == 0)
            l->adapt = 1;
        else if (strcmp(val, "off") == 0 || strcmp(val, "0") == 0)
            l->adapt = 0;
        else {
            snprintf(err, errlen, "map-config: adapt '%s' (want on or off)", val);
            return -1;
        }
    } else if (strcmp(key, "adapt_clip") == 0) { /* 0, or at least adapt_ratio */
        if (parse_double(val, 0.0, 1000.0, &l->adapt_clip) != 0 ||
            (l->adapt_clip > 0 && l->adapt_clip < l->adapt_ratio)) {
            snprintf(err, errlen,
                     "map-config: adapt_clip '%s' (want 0 or a number in [adapt_ratio, 1000])",
                     val);
            return -1;
        }
    } else if (strcmp(key, "adapt_sub_decay") == 0) {
        if (strcmp(val, "0") != 0 && strcmp(val, "1") != 0) {
            snprintf(err, errlen, "map-config: adapt_sub_decay '%s' (want 0 or 1)", val);
            return -1;
        }
        l->adapt_sub_decay = val[0] - '0';
    } else if (strcmp(key, "learner") == 0 || strcmp(key, "preset") == 0) {
        if (strcmp(val, "paper") == 0)
            exp_learner_paper(l);
        else if (strcmp(val, "devreach") == 0 || strcmp(val, "best") == 0)
            exp_learner_default(l);
        else {
            snprintf(err, errlen, "map-config: %s '%s' (want paper or devreach)", key, val);
            return -1;
        }
        return 0;
    } else {
        snprintf(err, errlen,
                 "map-config: unknown key '%s' (keys: learner, grid, readout, lr_floor, noise, "
                 "spread_gain, spread_sigma, adapt, adapt_ + ratio, thresh, clip, sigma, boost, "
                 "warmup, decay, radius, sub, sub_dist, sub_min, sub_decay)",
                 key);
        return -1;
    }
    return 0;
}

/* Apply a list of key=value items separated by any of the `sep` characters; items are counted
 * from 1 (lines of a file, empty ones included). */
static int learner_list(exp_learner_t *l, char *text, const char *sep, const char *where,
                        char *err, size_t errlen)
{
    int line = 0;
    char *tok = text;
    while (tok) {
        char *next = strpbrk(tok, sep);
        if (next)
            *next++ = '\0';
        line++;
        char *hash = strchr(tok, '#');
        if (hash)
            *hash = '\0';
        char *t = trim(tok);
        tok = next;
        if (*t == '\0')
            continue;
        char *eq = strchr(t, '=');
        if (!eq) {
            snprintf(err, errlen, "map-config: %s %d: '%s' is not key=value", where, line, t);
            return -1;
        }
        *eq = '\0';
        char sub[256];
        if (learner_kv(l, t, eq + 1, sub, sizeof sub) != 0) {
            snprintf(err, errlen, "%s (%s %d)", sub, where, line);
            return -1;
        }
    }
    return 0;
}

int exp_learner_parse(exp_learner_t *l, const char *arg, char *err, size_t errlen)
{
    struct stat st;
    exp_learner_t tmp = *l;
    int rc;
    if (strchr(arg, '=') == NULL || (stat(arg, &st) == 0 && S_ISREG(st.st_mode))) {
        FILE *f = fopen(arg, "r");
        if (!f) {
            snprintf(err, errlen, "map-config: cannot open '%s': %s", arg, strerror(errno));
            return -1;
        }
        char buf[8192];
        size_t n = fread(buf, 1, sizeof buf - 1, f);
        int toolong = !feof(f);
        fclose(f);
        if (toolong) {
            snprintf(err, errlen, "map-config: '%s' is longer than %zu bytes", arg,
                     sizeof buf - 1);
            return -1;
        }
        buf[n] = '\0';
        if (memchr(buf, '\0', n) != NULL) {
            snprintf(err, errlen, "map-config: '%s' is not a text file", arg);
            return -1;
        }
        rc = learner_list(&tmp, buf, "\n", "line", err, errlen);
    } else {
        char buf[1024];
        if (strlen(arg) >= sizeof buf) {
            snprintf(err, errlen, "map-config: inline list too long");
            return -1;
        }
        snprintf(buf, sizeof buf, "%s", arg);
        rc = learner_list(&tmp, buf, ",;", "item", err, errlen);
    }
    if (rc != 0)
        return -1;
    if (strcmp(tmp.name, "devreach") == 0 || strcmp(tmp.name, "paper") == 0) {
        exp_learner_t ref;
        if (strcmp(tmp.name, "paper") == 0)
            exp_learner_paper(&ref);
        else
            exp_learner_default(&ref);
        if (memcmp(&ref, &tmp, sizeof ref) != 0)
            snprintf(tmp.name, sizeof tmp.name, "custom");
    }
    *l = tmp;
    return 0;
}

static const char *const k_change_names[EXP_N_CHANGES] = {"upperarm", "forearm", "hand_mass",
                                                           "friction", "head"};

const char *exp_change_name(int link)
{
    return link >= 0 && link < EXP_N_CHANGES ? k_change_names[link] : "?";
}

int exp_change_parse(exp_change_t *c, const char *arg, char *err, size_t errlen)
{
    char buf[128];
    if (strlen(arg) >= sizeof buf) {
        snprintf(err, errlen, "change-body: too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", arg);
    char *eq = strchr(buf, '=');
    char *at = strchr(buf, '@');
    if (!eq || !at || at < eq) {
        snprintf(err, errlen,
                 "change-body: '%s' (want WHAT=VALUE@TRIALS, e.g. forearm=1.1@134; WHAT is "
                 "upperarm, forearm, hand_mass, friction (factors) or head (mm along x))",
                 arg);
        return -1;
    }
    *eq = '\0';
    *at = '\0';
    const char *link = trim(buf);
    int kind = -1;
    for (int k = 0; k < EXP_N_CHANGES; k++)
        if (strcmp(link, k_change_names[k]) == 0)
            kind = k;
    if (strcmp(link, "link2") == 0)
        kind = EXP_CHANGE_FOREARM;
    else if (strcmp(link, "link1") == 0)
        kind = EXP_CHANGE_UPPERARM;
    if (kind < 0) {
        snprintf(err, errlen,
                 "change-body: '%s' (want upperarm, forearm, hand_mass, friction or head)", link);
        return -1;
    }
    c->link = kind;
    if (kind == EXP_CHANGE_HEAD) {
        if (parse_double(trim(eq + 1), -200.0, 200.0, &c->scale) != 0) {
            snprintf(err, errlen, "change-body: head '%s' (want mm in [-200, 200])", eq + 1);
            return -1;
        }
    } else if (parse_double(trim(eq + 1), kind <= EXP_CHANGE_FOREARM ? 0.5 : 0.25,
                            kind <= EXP_CHANGE_FOREARM ? 2.0 : 4.0, &c->scale) != 0) {
        snprintf(err, errlen, "change-body: %s '%s' (want a factor in [%s])", link, eq + 1,
                 kind <= EXP_CHANGE_FOREARM ? "0.5, 2" : "0.25, 4");
        return -1;
    }
    if (parse_int(trim(at + 1), 0, 100000, &c->at_trial) != 0) {
        snprintf(err, errlen, "change-body: trials '%s' (want an integer >= 0)", at + 1);
        return -1;
    }
    c->enabled = 1;
    return 0;
}

int exp_parse_int_list(int *out, int max, const char *arg, int lo, int hi, char *err,
                       size_t errlen)
{
    char buf[1024];
    if (strlen(arg) >= sizeof buf) {
        snprintf(err, errlen, "list too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", arg);
    int n = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char *t = trim(tok);
        char *dash = strchr(t + (t[0] == '-' ? 1 : 0), '-');
        int a, b;
        if (dash) {
            *dash = '\0';
            if (parse_int(trim(t), lo, hi, &a) != 0 || parse_int(trim(dash + 1), lo, hi, &b) != 0 ||
                b < a) {
                snprintf(err, errlen, "'%s' is not a range A-B of integers in [%d, %d]", arg, lo,
                         hi);
                return -1;
            }
        } else {
            if (parse_int(t, lo, hi, &a) != 0) {
                snprintf(err, errlen, "'%s' is not a list of integers in [%d, %d]", arg, lo, hi);
                return -1;
            }
            b = a;
        }
        for (int v = a; v <= b; v++) {
            if (n >= max) {
                snprintf(err, errlen, "'%s' has more than %d values", arg, max);
                return -1;
            }
            out[n++] = v;
        }
    }
    if (n == 0) {
        snprintf(err, errlen, "empty list");
        return -1;
    }
    return n;
}

int exp_learner_write(FILE *f, const exp_learner_t *l)
{
    /* %.17g: every double reads back bit for bit */
    int n = fprintf(f,
                    "# the learner of a devreach-experiment run (exp_learner_write), every key\n"
                    "learner = %s\n"
                    "grid = %dx%d\n"
                    "readout = %s\n"
                    "lr_floor = %.17g\n"
                    "noise = %.17g\n"
                    "spread_gain = %.17g\n"
                    "spread_sigma = %.17g\n"
                    "adapt = %s\n"
                    "adapt_ratio = %.17g\n"
                    "adapt_thresh = %.17g\n"
                    "adapt_clip = %.17g\n"
                    "adapt_sigma = %.17g\n"
                    "adapt_boost = %.17g\n"
                    "adapt_radius = %d\n"
                    "adapt_warmup = %d\n"
                    "adapt_decay = %d\n"
                    "adapt_sub = %d\n"
                    "adapt_sub_dist = %.17g\n"
                    "adapt_sub_min = %.17g\n"
                    "adapt_sub_decay = %d\n",
                    strcmp(l->name, "paper") == 0 ? "paper" : "devreach", l->grid_pan,
                    l->grid_tilt, exp_readout_name(l->readout), l->lr_floor, l->noise,
                    l->spread_gain, l->spread_sigma, l->adapt ? "on" : "off", l->adapt_ratio,
                    l->adapt_thresh, l->adapt_clip, l->adapt_sigma, l->adapt_boost,
                    l->adapt_radius, l->adapt_warmup, l->adapt_decay, l->adapt_sub,
                    l->adapt_sub_dist, l->adapt_sub_min, l->adapt_sub_decay);
    return n < 0 ? -1 : 0;
}
