/* dbcgen.c: dr_dbcgen, the generator of tools/devreach.dbc from firmware/can/frames.def (through
 * the codec's own tables, dr_msg_desc / dr_sig_desc, so the DBC describes exactly what the
 * firmware encodes). Host tool: may use double to print factors.
 *
 *   dr_dbcgen [OPTIONS]                write the DBC to stdout
 *   dr_dbcgen [OPTIONS] FILE           write it to FILE
 *   dr_dbcgen [OPTIONS] --check FILE   exit 0 if FILE equals the generated DBC, else 1 with the
 *                                      first differing line (the unit test test_dbc_committed)
 *   --odrive 0.5|0.6    the ODrive protocol version (default 0.6): tools/devreach.dbc is 0.6,
 *                       tools/devreach-odrive05.dbc is 0.5
 *   --nodes S,E         the shoulder and elbow drivers' node ids (default 0,1; 0..63, not the
 *                       reserved 16 and 17)
 *
 * ODrive messages appear once per driver node (Shoulder_*, Elbow_*) with ODrive's CANSimple
 * ids and DLCs; devreach's own frames once. Float32 signals carry SIG_VALTYPE_ 1; enums and
 * error bits their VAL_ tables (frames.def DR_VAL, the lists of odrive_proto.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/can/frames.h"

typedef struct {
    char *p;
    size_t n, cap;
} buf_t;

static void bput(buf_t *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#include <stdarg.h>
static void bput(buf_t *b, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        va_start(ap, fmt);
        int k = vsnprintf(b->p + b->n, b->cap - b->n, fmt, ap);
        va_end(ap);
        if (k < 0)
            exit(3);
        if ((size_t)k < b->cap - b->n) {
            b->n += (size_t)k;
            return;
        }
        b->cap = b->cap * 2 + (size_t)k + 64;
        b->p = realloc(b->p, b->cap);
        if (!b->p)
            exit(3);
    }
}

static struct {
    const char *name;
    uint8_t node;
} g_axes[] = {{"Shoulder", DR_NODE_SHOULDER}, {"Elbow", DR_NODE_ELBOW}};
static unsigned g_ver = DR_ODRV_V06;

/* Value tables: the X-macro lists of odrive_proto.h. */
typedef struct {
    uint32_t v;
    const char *n;
} vt_t;
#define VT(v, n) {(uint32_t)(v##u), #n},
static const vt_t DR_ODRV_AXIS_STATES_VT[] = {DR_ODRV_AXIS_STATES(VT)};
static const vt_t DR_ODRV_CONTROL_MODES_VT[] = {DR_ODRV_CONTROL_MODES(VT)};
static const vt_t DR_ODRV_INPUT_MODES_VT[] = {DR_ODRV_INPUT_MODES(VT)};
static const vt_t DR_ODRV_PROCEDURE_RESULTS_VT[] = {DR_ODRV_PROCEDURE_RESULTS(VT)};
static const vt_t DR_ODRV_ERRORS_VT[] = {DR_ODRV_ERRORS(VT)};
static const vt_t DR_ODRV05_AXIS_ERRORS_VT[] = {DR_ODRV05_AXIS_ERRORS(VT)};
static const vt_t DR_ODRV_REBOOT_ACTIONS_VT[] = {DR_ODRV_REBOOT_ACTIONS(VT)};
static const vt_t DR_ODRV_SDO_OPCODES_VT[] = {DR_ODRV_SDO_OPCODES(VT)};

static const struct {
    unsigned msg;
    const char *sig;
    const vt_t *t;
    unsigned n;
} g_vals[] = {
#define DR_MSG(sym, id, dlc, per_node, sender, receivers, comment)
#define DR_SIG(msg, name, start, len, kind, fn, fd, mn, mx, fw, fs, unit, comment)
#define DR_VAL(msg, name, list)                                                                    \
    {DR_MSG_##msg, #name, list##_VT, (unsigned)(sizeof list##_VT / sizeof list##_VT[0])},
#include "firmware/can/frames.def"
#undef DR_MSG
#undef DR_SIG
#undef DR_VAL
};

/* CTRL_HEARTBEAT -> Ctrl_Heartbeat; ODRV_SET_AXIS_STATE -> Set_Axis_State. */
static void msg_name(char *out, size_t size, const dr_msg_desc_t *d, int axis)
{
    const char *s = d->name;
    size_t o = 0;
    if (d->per_node) {
        s += strncmp(s, "ODRV05_", 7) ? strlen("ODRV_") : strlen("ODRV05_");
        o = (size_t)snprintf(out, size, "%s_", g_axes[axis].name);
    }
    int start = 1;
    for (; *s && o + 1 < size; s++) {
        char c = *s;
        if (c == '_') {
            out[o++] = '_';
            start = 1;
            continue;
        }
        out[o++] = start ? c : (char)(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
        start = 0;
    }
    out[o] = 0;
}

/* "ODrive" -> "ODrive_Shoulder" for per-node messages; lists are space separated. */
static void node_list(char *out, size_t size, const char *list, int axis, char sep)
{
    size_t o = 0;
    const char *s = list;
    out[0] = 0;
    while (*s) {
        const char *e = strchr(s, ' ');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        if (o)
            o += (size_t)snprintf(out + o, size - o, "%c", sep);
        if (len == 6 && !strncmp(s, "ODrive", 6))
            o += (size_t)snprintf(out + o, size - o, "ODrive_%s", g_axes[axis].name);
        else
            o += (size_t)snprintf(out + o, size - o, "%.*s", (int)len, s);
        s += len;
        while (*s == ' ')
            s++;
    }
}

/* Messages of this DBC: devreach's own and the ODrive version's. */
static int wanted(unsigned m)
{
    return dr_msg_in_version((dr_msg_id_t)m, g_ver);
}

static void gen(buf_t *b)
{
    bput(b, "VERSION \"devreach-2 odrive-%s\"\n\n\n", g_ver == DR_ODRV_V05 ? "0.5" : "0.6");
    bput(b, "NS_ :\n\tNS_DESC_\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tSIG_VALTYPE_\n\n");
    bput(b, "BS_:\n\n");
    bput(b, "BU_: DR_Controller DR_Head DR_Operator ODrive_Shoulder ODrive_Elbow\n\n\n");
    for (unsigned m = 0; m < DR_MSG_COUNT; m++) {
        const dr_msg_desc_t *d = &dr_msg_desc[m];
        if (!wanted(m))
            continue;
        int n_axes = d->per_node ? 2 : 1;
        for (int a = 0; a < n_axes; a++) {
            char name[64], sender[64], recv[128];
            msg_name(name, sizeof name, d, a);
            node_list(sender, sizeof sender, d->sender, a, ' ');
            node_list(recv, sizeof recv, d->receivers, a, ',');
            uint32_t id = dr_msg_can_id((dr_msg_id_t)m, g_axes[a].node);
            bput(b, "BO_ %u %s: %u %s\n", (unsigned)id, name, (unsigned)d->dlc, sender);
            for (unsigned i = 0; i < dr_msg_nsigs((dr_msg_id_t)m); i++) {
                const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
                double fac = (double)s->fac_num / (double)s->fac_den;
                double mn = s->kind == DR_SK_F ? (double)s->min : (double)s->min * fac;
                double mx = s->kind == DR_SK_F ? (double)s->max : (double)s->max * fac;
                bput(b, " SG_ %s : %u|%u@1%c (%.10g,0) [%.10g|%.10g] \"%s\" %s\n", s->name,
                     (unsigned)s->start, (unsigned)s->len, s->kind == DR_SK_U ? '+' : '-', fac,
                     mn, mx, s->unit, recv);
            }
            bput(b, "\n");
        }
    }
    bput(b, "\nCM_ \"devreach CAN frames: ODrive CANSimple %s (one copy per driver node, nodes "
            "%u and %u) and devreach's own (ids 0x200-0x23F: ODrive node ids 16 and 17 are "
            "reserved for devreach). Generated from firmware/can/frames.def by "
            "tools/dbc/dbcgen.c; do not edit.\";\n",
         g_ver == DR_ODRV_V05 ? "0.5" : "0.6", (unsigned)g_axes[0].node,
         (unsigned)g_axes[1].node);
    for (unsigned m = 0; m < DR_MSG_COUNT; m++) {
        const dr_msg_desc_t *d = &dr_msg_desc[m];
        if (!wanted(m))
            continue;
        int n_axes = d->per_node ? 2 : 1;
        for (int a = 0; a < n_axes; a++) {
            uint32_t id = dr_msg_can_id((dr_msg_id_t)m, g_axes[a].node);
            bput(b, "CM_ BO_ %u \"%s\";\n", (unsigned)id, d->comment);
            for (unsigned i = 0; i < dr_msg_nsigs((dr_msg_id_t)m); i++) {
                const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
                bput(b, "CM_ SG_ %u %s \"%s\";\n", (unsigned)id, s->name, s->comment);
            }
        }
    }
    for (unsigned m = 0; m < DR_MSG_COUNT; m++) {
        const dr_msg_desc_t *d = &dr_msg_desc[m];
        int n_axes = d->per_node ? 2 : 1;
        if (!wanted(m))
            continue;
        for (int a = 0; a < n_axes; a++)
            for (unsigned i = 0; i < dr_msg_nsigs((dr_msg_id_t)m); i++) {
                const dr_sig_desc_t *s = &dr_sig_desc[d->first_sig + i];
                if (s->kind == DR_SK_F)
                    bput(b, "SIG_VALTYPE_ %u %s : 1;\n",
                         (unsigned)dr_msg_can_id((dr_msg_id_t)m, g_axes[a].node), s->name);
            }
    }
    for (unsigned k = 0; k < sizeof g_vals / sizeof g_vals[0]; k++) {
        unsigned m = g_vals[k].msg;
        if (!wanted(m))
            continue;
        int n_axes = dr_msg_desc[m].per_node ? 2 : 1;
        for (int a = 0; a < n_axes; a++) {
            bput(b, "VAL_ %u %s", (unsigned)dr_msg_can_id((dr_msg_id_t)m, g_axes[a].node),
                 g_vals[k].sig);
            for (unsigned i = 0; i < g_vals[k].n; i++)
                bput(b, " %u \"%s\"", (unsigned)g_vals[k].t[i].v, g_vals[k].t[i].n);
            bput(b, " ;\n");
        }
    }
}

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *p = malloc(cap);
    for (;;) {
        if (!p)
            break;
        size_t k = fread(p + n, 1, cap - n, f);
        n += k;
        if (n < cap)
            break;
        cap *= 2;
        p = realloc(p, cap);
    }
    fclose(f);
    *len = n;
    return p;
}

/* "S,E" -> the two node ids (0..63, not 16 or 17, distinct). */
static int parse_nodes(const char *v)
{
    unsigned a, c;
    char tail;
    if (sscanf(v, "%u,%u%c", &a, &c, &tail) != 2 || a > 63u || c > 63u || a == c)
        return -1;
    if (a == DR_NODE_CONTROLLER || a == DR_NODE_HEAD || c == DR_NODE_CONTROLLER ||
        c == DR_NODE_HEAD)
        return -1;
    g_axes[0].node = (uint8_t)a;
    g_axes[1].node = (uint8_t)c;
    return 0;
}

int main(int argc, char **argv)
{
    while (argc >= 3 && (!strcmp(argv[1], "--odrive") || !strcmp(argv[1], "--nodes"))) {
        if (!strcmp(argv[1], "--odrive")) {
            if (!strcmp(argv[2], "0.5"))
                g_ver = DR_ODRV_V05;
            else if (!strcmp(argv[2], "0.6"))
                g_ver = DR_ODRV_V06;
            else {
                fprintf(stderr, "dr_dbcgen: --odrive '%s': 0.5 or 0.6\n", argv[2]);
                return 2;
            }
        } else if (parse_nodes(argv[2]) != 0) {
            fprintf(stderr, "dr_dbcgen: --nodes '%s': two distinct ids 0..63, not 16 or 17 "
                            "(devreach's)\n", argv[2]);
            return 2;
        }
        argv += 2;
        argc -= 2;
    }
    buf_t b = {malloc(1 << 16), 0, 1 << 16};
    if (!b.p)
        return 3;
    gen(&b);
    if (argc == 3 && !strcmp(argv[1], "--check")) {
        size_t n = 0;
        char *f = read_file(argv[2], &n);
        if (!f) {
            fprintf(stderr, "dr_dbcgen: cannot read %s\n", argv[2]);
            return 1;
        }
        if (n == b.n && !memcmp(f, b.p, n)) {
            printf("%s equals the DBC generated from frames.def\n", argv[2]);
            free(f);
            free(b.p);
            return 0;
        }
        size_t i = 0, line = 1;
        while (i < n && i < b.n && f[i] == b.p[i])
            line += f[i++] == '\n';
        free(f);
        free(b.p);
        fprintf(stderr, "dr_dbcgen: %s differs from frames.def at line %zu: regenerate it with "
                        "`cmake --build <build> --target dr_dbc_update`\n", argv[2], line);
        return 1;
    }
    if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
        fprintf(stderr,
                "usage: dr_dbcgen [--odrive 0.5|0.6] [--nodes S,E] [FILE | --check FILE]\n");
        return 2;
    }
    FILE *out = argc == 2 ? fopen(argv[1], "wb") : stdout;
    if (!out) {
        fprintf(stderr, "dr_dbcgen: cannot write %s\n", argv[1]);
        return 1;
    }
    fwrite(b.p, 1, b.n, out);
    if (out != stdout)
        fclose(out);
    free(b.p);
    return 0;
}
