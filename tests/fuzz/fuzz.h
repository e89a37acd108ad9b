/* fuzz.h: the contract of devreach's fuzz harnesses (tests/fuzz/fuzz_*.c).
 *
 * Every harness is one libFuzzer entry point, LLVMFuzzerTestOneInput, written once and built
 * two ways (tests/fuzz/CMakeLists.txt):
 *   - clang, -fsanitize=fuzzer,address,undefined, in build/fuzz (-DDR_FUZZ=ON): the fuzzer
 *     that tools/fuzz-soak runs for a bounded time;
 *   - gcc, the normal host build: a ctest (label unit) whose main (replay_main.c) feeds the
 *     seed corpus (tests/fuzz/corpus/<name>/), every found crash (tests/fuzz/regress/<name>/)
 *     and a bounded deterministic set of mutations of the seeds through the same function.
 *
 * A harness checks properties of what the decoder under test returns (codes in the documented
 * set, decoded values inside their limits, round trips); a broken property calls FUZZ_FAIL,
 * which prints the reason and aborts, so both builds report it as a crash. */
#ifndef DR_FUZZ_H
#define DR_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

/* The harness: decode `data[0..size)` every way the project reads such input. Returns 0. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Abort with file:line and a message when cond is false (a property of the decoder broke). */
#define FUZZ_CHECK(cond)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, __LINE__, #cond);       \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

/* Little-endian readers over the input (missing bytes read as 0). */
static inline uint32_t fuzz_u32(const uint8_t *d, size_t n, size_t off)
{
    uint32_t v = 0;
    for (size_t i = 0; i < 4u; i++)
        if (off + i < n)
            v |= (uint32_t)d[off + i] << (8u * i);
    return v;
}

static inline uint8_t fuzz_u8(const uint8_t *d, size_t n, size_t off)
{
    return off < n ? d[off] : 0u;
}

#endif
