/* test_rules.c: the firmware rules, checked on the sources (a second guard beside the
 * cortex-m4 symbol check): no float or double, no heap, no stdio/OS calls, and includes only
 * of common/ and firmware/ headers, hal/<contract>.h and freestanding C headers. Comments, string and
 * character literals are stripped first. Usage: test_rules <file>... */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/testlib.h"

static const char *const k_banned[] = {
    "float",  "double",   "malloc", "calloc", "realloc", "free",  "printf", "fprintf",
    "sprintf", "snprintf", "puts",  "fopen",  "exit",    "abort", "sleep",  "usleep",
    "nanosleep", "clock_gettime", "gettimeofday", "getenv", "pthread_create", "ioctl",
    "socket", "alloca", "fread", "fwrite"};
static const char *const k_std_headers[] = {"stdint.h", "stddef.h", "stdbool.h", "limits.h",
                                            "string.h", "stdalign.h", "stdnoreturn.h"};

/* Replace comments and literals by spaces (newlines kept). */
static void strip(char *s)
{
    enum { CODE, LINE, BLOCK, STR, CHR } st = CODE;
    for (char *p = s; *p; p++) {
        switch (st) {
        case CODE:
            if (p[0] == '/' && p[1] == '/') {
                st = LINE;
                *p = ' ';
            } else if (p[0] == '/' && p[1] == '*') {
                st = BLOCK;
                *p = ' ';
                *++p = ' ';
            } else if (*p == '"') {
                st = STR;
            } else if (*p == '\'') {
                st = CHR;
            }
            break;
        case LINE:
            if (*p == '\n')
                st = CODE;
            else
                *p = ' ';
            break;
        case BLOCK:
            if (p[0] == '*' && p[1] == '/') {
                *p = ' ';
                *++p = ' ';
                st = CODE;
            } else if (*p != '\n') {
                *p = ' ';
            }
            break;
        case STR:
        case CHR:
            if (*p == '\\' && p[1]) {
                *p = ' ';
                *++p = ' ';
            } else if ((st == STR && *p == '"') || (st == CHR && *p == '\'')) {
                st = CODE;
            } else if (*p != '\n') {
                *p = ' ';
            }
            break;
        }
    }
}

/* Count rule violations in stripped source text s (include names are kept in raw). */
static int violations(const char *name, char *s, const char *raw)
{
    int bad = 0;
    /* includes: look at the raw text of each #include line */
    for (const char *l = raw; l && *l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : 0) {
        const char *p = l;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p != '#')
            continue;
        p++;
        while (*p == ' ' || *p == '\t')
            p++;
        if (strncmp(p, "include", 7) != 0)
            continue;
        p += 7;
        while (*p == ' ' || *p == '\t')
            p++;
        char inc[128] = {0};
        char close = *p == '<' ? '>' : '"';
        size_t n = 0;
        for (p++; *p && *p != close && *p != '\n' && n < sizeof inc - 1; p++)
            inc[n++] = *p;
        int ok = 0;
        if (close == '>') {
            for (size_t k = 0; k < sizeof k_std_headers / sizeof k_std_headers[0]; k++)
                ok |= strcmp(inc, k_std_headers[k]) == 0;
        } else if (strncmp(inc, "firmware/", 9) == 0 ||
                   (strncmp(inc, "common/", 7) == 0 && strcmp(inc, "common/fixed_host.h") != 0)) {
            ok = 1; /* common/fixed_host.h is the host's double <-> Q16: never in firmware/ */
        } else if (strncmp(inc, "hal/", 4) == 0) {
            ok = strchr(inc + 4, '/') == 0; /* hal/<contract>.h, never a port */
        }
        if (!ok) {
            fprintf(stderr, "%s: forbidden include <%s>\n", name, inc);
            bad++;
        }
    }
    /* identifiers */
    for (char *p = s; *p;) {
        if (isalpha((unsigned char)*p) || *p == '_') {
            char *b = p;
            while (isalnum((unsigned char)*p) || *p == '_')
                p++;
            size_t len = (size_t)(p - b);
            for (size_t k = 0; k < sizeof k_banned / sizeof k_banned[0]; k++) {
                if (strlen(k_banned[k]) == len && strncmp(b, k_banned[k], len) == 0) {
                    /* a banned name as a struct member (x.read, x->write) is fine */
                    const char *q = b;
                    while (q > s && (q[-1] == ' ' || q[-1] == '\t'))
                        q--;
                    int member = (q > s && q[-1] == '.') || (q > s + 1 && q[-1] == '>' && q[-2] == '-');
                    if (!member) {
                        fprintf(stderr, "%s: forbidden identifier '%s'\n", name, k_banned[k]);
                        bad++;
                    }
                }
            }
        } else if (isdigit((unsigned char)*p)) {
            /* a floating literal: digits followed by '.' or an exponent */
            char *b = p;
            int hex = p[0] == '0' && (p[1] == 'x' || p[1] == 'X');
            while (isalnum((unsigned char)*p) || *p == '.' ||
                   ((*p == '+' || *p == '-') && !hex && (p[-1] == 'e' || p[-1] == 'E')))
                p++;
            if (!hex && (memchr(b, '.', (size_t)(p - b)) || memchr(b, 'e', (size_t)(p - b)) ||
                         memchr(b, 'E', (size_t)(p - b)))) {
                fprintf(stderr, "%s: floating literal '%.*s'\n", name, (int)(p - b), b);
                bad++;
            }
        } else {
            p++;
        }
    }
    return bad;
}

static int check_text(const char *name, const char *text)
{
    size_t n = strlen(text);
    char *s = malloc(n + 1);
    if (!s)
        return -1;
    memcpy(s, text, n + 1);
    strip(s);
    int v = violations(name, s, text);
    free(s);
    return v;
}

int main(int argc, char **argv)
{
    /* the checker itself: what it must flag and what it must let pass */
    CHECK_EQ(check_text("self1", "/* float in a comment */ int x; // double\n"), 0);
    CHECK_EQ(check_text("self2", "const char *s = \"float double\"; char c = '\\'';\n"), 0);
    CHECK_EQ(check_text("self3", "static float f;\n"), 1);
    CHECK_EQ(check_text("self4", "int y = (int)(2.5);\n"), 1);
    CHECK_EQ(check_text("self5", "int z = 1e3;\n"), 1);
    CHECK_EQ(check_text("self6", "int h = 0x1E3 + 0xe;\n"), 0);
    CHECK_EQ(check_text("self7", "#include <stdio.h>\n#include \"hal/linux/x.h\"\n"), 2);
    CHECK_EQ(check_text("self8", "#include <stdint.h>\n#include \"hal/can.h\"\n"), 0);
    CHECK_EQ(check_text("self8b", "#include \"common/fixed_host.h\"\n"), 1);
    CHECK_EQ(check_text("self9", "void *p = malloc(4); ops->fread(c); s.free = 0;\n"), 1);
    CHECK_EQ(check_text("self10", "int doubled, floaty, freeze;\n"), 0);

    int files = 0;
    for (int i = 1; i < argc; i++) {
        FILE *f = fopen(argv[i], "rb");
        if (!CHECK(f != 0)) {
            fprintf(stderr, "cannot open %s\n", argv[i]);
            continue;
        }
        fseek(f, 0, SEEK_END);
        long n = ftell(f);
        fseek(f, 0, SEEK_SET);
        char *text = malloc((size_t)n + 1);
        size_t got = text ? fread(text, 1, (size_t)n, f) : 0;
        fclose(f);
        if (!CHECK(text != 0 && got == (size_t)n)) {
            free(text);
            continue;
        }
        text[n] = 0;
        int v = check_text(argv[i], text);
        CHECK_EQ(v, 0);
        free(text);
        files++;
    }
    printf("rules: %d firmware files checked\n", files);
    CHECK(files >= 10);
    return dr_test_end();
}
