/* tv.c: the test-vector output stream (see tv.h). */
#include "tests/target/tv.h"

static const char hexd[] = "0123456789abcdef";

uint32_t dr_tv_crc32(uint32_t crc, const uint8_t *p, uint32_t n)
{
    crc = ~crc;
    for (uint32_t i = 0; i < n; i++) {
        crc ^= p[i];
        for (unsigned k = 0; k < 8u; k++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

static void flush(dr_tv_t *tv)
{
    if (tv->len) {
        tv->sink(tv->ctx, tv->line, tv->len);
        tv->len = 0;
    }
}

static void put(dr_tv_t *tv, const char *s)
{
    while (*s) {
        if (tv->len >= sizeof tv->line)
            flush(tv);
        tv->line[tv->len++] = *s++;
    }
}

static void put_hex(dr_tv_t *tv, uint32_t v)
{
    char h[9];
    for (unsigned i = 0; i < 8u; i++)
        h[i] = hexd[(v >> (28u - 4u * i)) & 0xFu];
    h[8] = '\0';
    put(tv, h);
}

static void put_dec(dr_tv_t *tv, uint32_t v)
{
    char d[11];
    unsigned i = 10;
    d[10] = '\0';
    do {
        d[--i] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v && i);
    put(tv, &d[i]);
}

void dr_tv_init(dr_tv_t *tv, dr_tv_sink_t sink, void *ctx)
{
    tv->sink = sink;
    tv->ctx = ctx;
    tv->len = 0;
    tv->group = 0;
    tv->col = 0;
    tv->group_words = tv->group_crc = 0;
    tv->total_words = tv->total_crc = tv->n_groups = 0;
}

void dr_tv_begin(dr_tv_t *tv, const char *name)
{
    tv->group = name;
    tv->col = 0;
    tv->group_words = 0;
    tv->group_crc = 0;
}

void dr_tv_u32(dr_tv_t *tv, uint32_t v)
{
    uint8_t b[4] = { (uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24) };
    tv->group_crc = dr_tv_crc32(tv->group_crc, b, 4);
    tv->total_crc = dr_tv_crc32(tv->total_crc, b, 4);
    tv->group_words++;
    tv->total_words++;
    if (tv->col == 0) {
        put(tv, tv->group);
        put(tv, ":");
    }
    put(tv, " ");
    put_hex(tv, v);
    if (++tv->col == 8u) {
        put(tv, "\n");
        tv->col = 0;
        flush(tv);
    }
}

void dr_tv_end(dr_tv_t *tv)
{
    if (tv->col) {
        put(tv, "\n");
        tv->col = 0;
    }
    put(tv, "= ");
    put(tv, tv->group);
    put(tv, " words=");
    put_dec(tv, tv->group_words);
    put(tv, " crc=");
    put_hex(tv, tv->group_crc);
    put(tv, "\n");
    flush(tv);
    tv->n_groups++;
}

void dr_tv_finish(dr_tv_t *tv)
{
    put(tv, "== groups=");
    put_dec(tv, tv->n_groups);
    put(tv, " words=");
    put_dec(tv, tv->total_words);
    put(tv, " crc=");
    put_hex(tv, tv->total_crc);
    put(tv, "\n");
    flush(tv);
}

void dr_tv_all(dr_tv_t *tv)
{
    dr_tv_fixed(tv);
#ifdef DR_TV_WITH_CORE
    dr_tv_core(tv);
#endif
    dr_tv_finish(tv);
}
