/* test_exp_json.c: the experiment's JSON writer (tools/experiment/exp_json.c): nesting, commas,
 * string escapes, integers, non-finite numbers written as null, misuse detected. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tests/testlib.h"
#include "tools/experiment/exp_json.h"

static char buf[4096];

static int render(void (*fill)(exp_json_t *), int *rc)
{
    FILE *f = tmpfile();
    if (!f)
        return -1;
    exp_json_t j;
    exp_json_init(&j, f);
    fill(&j);
    *rc = exp_json_finish(&j);
    rewind(f);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return 0;
}

/* remove whitespace outside strings, to compare with a compact form */
static void compact(char *s)
{
    char *o = s;
    int in_str = 0;
    for (char *p = s; *p; p++) {
        if (*p == '"' && (p == s || p[-1] != '\\'))
            in_str = !in_str;
        if (!in_str && (*p == ' ' || *p == '\n'))
            continue;
        *o++ = *p;
    }
    *o = '\0';
}

static void doc1(exp_json_t *j)
{
    exp_json_obj(j, NULL);
    exp_json_int(j, "n", 42);
    exp_json_num(j, "x", 1.5);
    exp_json_num(j, "bad", NAN);
    exp_json_num(j, "inf", INFINITY);
    exp_json_str(j, "s", "a\"b\\c\nd\x01");
    exp_json_bool(j, "t", 1);
    exp_json_null(j, "z");
    exp_json_arr(j, "a");
    exp_json_int(j, NULL, 1);
    exp_json_obj(j, NULL);
    exp_json_end(j, '}');
    exp_json_arr(j, NULL);
    exp_json_end(j, ']');
    exp_json_end(j, ']');
    exp_json_end(j, '}');
}

static void unbalanced(exp_json_t *j)
{
    exp_json_obj(j, NULL);
    exp_json_arr(j, "a");
    exp_json_end(j, ']');
}

static void too_many_ends(exp_json_t *j)
{
    exp_json_obj(j, NULL);
    exp_json_end(j, '}');
    exp_json_end(j, '}');
}

int main(void)
{
    int rc = -9;
    CHECK_EQ(render(doc1, &rc), 0);
    CHECK_EQ(rc, 0);
    compact(buf);
    CHECK(strcmp(buf, "{\"n\":42,\"x\":1.5,\"bad\":null,\"inf\":null,\"s\":\"a\\\"b\\\\c\\nd\\u0001\","
                      "\"t\":true,\"z\":null,\"a\":[1,{},[]]}") == 0);
    if (dr_test_failures())
        printf("got: %s\n", buf);
    CHECK_EQ(render(unbalanced, &rc), 0);
    CHECK_EQ(rc, -1);
    CHECK_EQ(render(too_many_ends, &rc), 0);
    CHECK_EQ(rc, -1);
    return dr_test_end();
}
