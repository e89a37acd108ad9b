/* tv.h: the target test vectors (ctest label target).
 *
 * ONE set of vectors (tv_fixed.c, tv_core.c) is compiled twice: into the host test program
 * (test_target_vectors.c) and into the QEMU mps2-an386 image (qemu_vectors_main.c, semihosting).
 * Both print the same text: every output word in hex, grouped, with a CRC-32 per group and one
 * over everything:
 *     <group>: xxxxxxxx xxxxxxxx ... (8 words a line)
 *     = <group> words=<n> crc=<crc32 of the group's words, little-endian bytes>
 *     == groups=<n> words=<n> crc=<crc32 of every word>
 * The host test runs QEMU and compares the two texts byte for byte. Nothing here uses float,
 * printf or the heap, so the same code runs bare metal. */
#ifndef DR_TV_H
#define DR_TV_H

#include <stdint.h>

/* Where the text goes (host: a buffer; target: semihosting). */
typedef void (*dr_tv_sink_t)(void *ctx, const char *s, uint32_t n);

typedef struct {
    dr_tv_sink_t sink;
    void *ctx;
    char line[128];
    uint32_t len;
    const char *group;
    uint32_t col;           /* words on the current line */
    uint32_t group_words, group_crc;
    uint32_t total_words, total_crc, n_groups;
} dr_tv_t;

/* Start an output stream. */
void dr_tv_init(dr_tv_t *tv, dr_tv_sink_t sink, void *ctx);
/* Begin a group of words named name (a C identifier). */
void dr_tv_begin(dr_tv_t *tv, const char *name);
/* One output word (signed values are emitted as their two's-complement bits). */
void dr_tv_u32(dr_tv_t *tv, uint32_t v);
/* End the current group: its word count and CRC-32 line. */
void dr_tv_end(dr_tv_t *tv);
/* The totals line. */
void dr_tv_finish(dr_tv_t *tv);

/* CRC-32 (IEEE 802.3, reflected 0xEDB88320) continued from crc over n bytes. */
uint32_t dr_tv_crc32(uint32_t crc, const uint8_t *p, uint32_t n);

/* Groups of fixed.h arithmetic (tv_fixed.c). */
void dr_tv_fixed(dr_tv_t *tv);
/* Groups of the firmware core (tv_core.c): field, ramp, prng, map, core learning loop. */
void dr_tv_core(dr_tv_t *tv);

/* ---- the recorded session (tv_recorded.c) ---- */
#ifdef DR_TV_WITH_CORE
#include "hal/fixation.h"

#define DR_TV_OP_FIXATION 0u    /* hand .fix to dr_core_on_fixation */
#define DR_TV_OP_SET_MODE 1u    /* dr_core_set_mode(.fix.kind) */
#define DR_TV_OP_CLEAR_FAULTS 2u

/* The core's inputs at one tick (rad, rad/s in Q15.16; bit j of fresh: joint j estimated). */
typedef struct {
    int32_t q[2];
    int32_t qd[2];
    uint8_t fresh;
} dr_tv_rec_tick_t;

/* An event handed to the core before the step of tick `tick`. */
typedef struct {
    uint32_t tick;
    uint8_t op;             /* DR_TV_OP_* */
    hal_fixation_t fix;
} dr_tv_rec_event_t;

/* A recording in progress (host only: test_target_vectors --record). */
typedef struct {
    uint32_t rate_hz;
    dr_tv_rec_tick_t *ticks;
    uint32_t n_ticks, cap_ticks; /* cap_ticks: the session's length */
    dr_tv_rec_event_t *ev;
    uint32_t n_ev, cap_ev;
} dr_tv_rec_t;

/* Run the closed-loop session at r->rate_hz for r->cap_ticks ticks, recording its inputs. */
void dr_tv_record(dr_tv_rec_t *r);

/* The committed recording (tests/target/tv_recorded.c). */
extern const uint32_t dr_tv_recorded_rate_hz, dr_tv_recorded_n_ticks, dr_tv_recorded_n_events;
extern const dr_tv_rec_tick_t dr_tv_recorded_ticks[];
extern const dr_tv_rec_event_t dr_tv_recorded_events[];
#endif

/* Every group, in order: what both builds run. */
void dr_tv_all(dr_tv_t *tv);

#endif
