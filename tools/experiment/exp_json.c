/* exp_json.c: the streaming JSON writer. */
#include <math.h>
#include <string.h>

#include "tools/experiment/exp_json.h"

void exp_json_init(exp_json_t *j, FILE *f)
{
    memset(j, 0, sizeof *j);
    j->f = f;
    j->first[0] = 1;
}

static void indent(exp_json_t *j)
{
    fputc('\n', j->f);
    for (int i = 0; i < j->depth; i++)
        fputs("  ", j->f);
}

static void put_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", f);
        else if (*p == '\t')
            fputs("\\t", f);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

/* Separator, indentation and "key": before a value. */
static void member(exp_json_t *j, const char *key)
{
    if (j->depth > 0) {
        if (!j->first[j->depth])
            fputc(',', j->f);
        indent(j);
    }
    j->first[j->depth] = 0;
    if (key) {
        put_string(j->f, key);
        fputs(": ", j->f);
    }
}

static void open(exp_json_t *j, const char *key, char c)
{
    member(j, key);
    fputc(c, j->f);
    if (j->depth + 1 >= EXP_JSON_DEPTH) {
        j->error = 1;
        return;
    }
    j->depth++;
    j->first[j->depth] = 1;
}

void exp_json_obj(exp_json_t *j, const char *key)
{
    open(j, key, '{');
}

void exp_json_arr(exp_json_t *j, const char *key)
{
    open(j, key, '[');
}

void exp_json_end(exp_json_t *j, char close)
{
    if (j->depth <= 0) {
        j->error = 1;
        return;
    }
    int empty = j->first[j->depth];
    j->depth--;
    if (!empty)
        indent(j);
    fputc(close, j->f);
}

void exp_json_num(exp_json_t *j, const char *key, double v)
{
    member(j, key);
    if (isfinite(v))
        fprintf(j->f, "%.6g", v);
    else
        fputs("null", j->f);
}

void exp_json_int(exp_json_t *j, const char *key, long long v)
{
    member(j, key);
    fprintf(j->f, "%lld", v);
}

void exp_json_str(exp_json_t *j, const char *key, const char *s)
{
    member(j, key);
    put_string(j->f, s ? s : "");
}

void exp_json_bool(exp_json_t *j, const char *key, int v)
{
    member(j, key);
    fputs(v ? "true" : "false", j->f);
}

void exp_json_null(exp_json_t *j, const char *key)
{
    member(j, key);
    fputs("null", j->f);
}

int exp_json_finish(exp_json_t *j)
{
    fputc('\n', j->f);
    return (j->depth == 0 && !j->error && !ferror(j->f)) ? 0 : -1;
}
