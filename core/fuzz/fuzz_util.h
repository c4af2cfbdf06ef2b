/*
 * fuzz_util.h - helpers shared by the libFuzzer harnesses of the cfql core.
 *
 * A harness reads its parameters and its sensor/reward stream from the
 * fuzzer's bytes with the cfql_fz_* readers below. Running out of bytes is
 * not an error: every reader then returns zero, so each input is a complete,
 * deterministic scenario and a crash input replays exactly.
 *
 * An invariant violation calls cfql_fz_fail(), which prints what was violated
 * and aborts, so libFuzzer (or the replay runner) records the input.
 */
#ifndef CFQL_FUZZ_UTIL_H
#define CFQL_FUZZ_UTIL_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const uint8_t *data;
    size_t size;
    size_t pos;
} cfql_fz_t;

static inline void cfql_fz_start(cfql_fz_t *f, const uint8_t *data, size_t size)
{
    f->data = data;
    f->size = size;
    f->pos = 0;
}

static inline size_t cfql_fz_left(const cfql_fz_t *f)
{
    return f->size - f->pos;
}

static inline uint8_t cfql_fz_u8(cfql_fz_t *f)
{
    return (f->pos < f->size) ? f->data[f->pos++] : 0u;
}

static inline uint16_t cfql_fz_u16(cfql_fz_t *f)
{
    uint16_t lo = cfql_fz_u8(f);
    uint16_t hi = cfql_fz_u8(f);
    return (uint16_t)(lo | (uint16_t)(hi << 8));
}

static inline uint32_t cfql_fz_u32(cfql_fz_t *f)
{
    uint32_t lo = cfql_fz_u16(f);
    uint32_t hi = cfql_fz_u16(f);
    return lo | (hi << 16);
}

/* Raw float bits, so NaN, infinities, denormals and negative zero all reach
 * the init() checks. */
static inline float cfql_fz_float_bits(cfql_fz_t *f)
{
    uint32_t bits = cfql_fz_u32(f);
    float v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

/* A sensor value: mostly raw 16-bit, but with the extremes and the reward
 * thresholds (100 and 300, both sides) made easy to hit, because the
 * branches that matter sit there. */
static inline uint16_t cfql_fz_sensor(cfql_fz_t *f)
{
    static const uint16_t special[8] = {0u, 100u, 101u, 300u, 301u, 1023u, 1024u, 65535u};
    uint8_t tag = cfql_fz_u8(f);
    if ((tag & 0xC0u) == 0xC0u) {
        return special[tag & 7u];
    }
    return cfql_fz_u16(f);
}

#define cfql_fz_fail(...)                                              \
    do {                                                               \
        fprintf(stderr, "cfql fuzz invariant violated at %s:%d: ",     \
                __FILE__, __LINE__);                                   \
        fprintf(stderr, __VA_ARGS__);                                  \
        fputc('\n', stderr);                                           \
        abort();                                                       \
    } while (0)

#define CFQL_FZ_CHECK(cond, ...)                                       \
    do {                                                               \
        if (!(cond)) {                                                 \
            cfql_fz_fail(__VA_ARGS__);                                 \
        }                                                              \
    } while (0)

/* The status contract of every *_init(): 0 or a negative cfql_status_t. */
#define CFQL_FZ_CHECK_STATUS(rc)                                       \
    CFQL_FZ_CHECK((rc) == 0 || (rc) == -1 || (rc) == -2 || (rc) == -3, \
                  "init returned %d, not 0 or a negative cfql_status_t", (int)(rc))

/* Upper bound on the control steps one input drives, so one input stays
 * fast (libFuzzer wants thousands of executions per second). */
#ifndef CFQL_FZ_MAX_STEPS
#define CFQL_FZ_MAX_STEPS 2048u
#endif

#endif /* CFQL_FUZZ_UTIL_H */
