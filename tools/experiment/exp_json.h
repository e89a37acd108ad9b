/* exp_json.h: a small streaming JSON writer (indent 2, no heap). Non-finite numbers are written
 * as null, so the output is always valid JSON. */
#ifndef EXP_JSON_H
#define EXP_JSON_H

#include <stdio.h>

#define EXP_JSON_DEPTH 16

typedef struct {
    FILE *f;
    int depth;
    int first[EXP_JSON_DEPTH]; /* 1 until the first member at that depth */
    int error;                 /* 1 after a misuse (too deep, unbalanced) */
} exp_json_t;

/* Start writing to f. */
void exp_json_init(exp_json_t *j, FILE *f);
/* Open an object / array; key is NULL inside arrays or at the top. */
void exp_json_obj(exp_json_t *j, const char *key);
void exp_json_arr(exp_json_t *j, const char *key);
/* Close the innermost object or array. */
void exp_json_end(exp_json_t *j, char close);
/* Members (key NULL in arrays). */
void exp_json_num(exp_json_t *j, const char *key, double v);
void exp_json_int(exp_json_t *j, const char *key, long long v);
void exp_json_str(exp_json_t *j, const char *key, const char *s);
void exp_json_bool(exp_json_t *j, const char *key, int v);
void exp_json_null(exp_json_t *j, const char *key);
/* Finish: newline; returns 0 if balanced and no write error, else -1. */
int exp_json_finish(exp_json_t *j);

#endif
