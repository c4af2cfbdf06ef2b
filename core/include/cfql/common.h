/*
 * cfql/common.h - types shared by every module of the cfql core.
 *
 * The core is freestanding C99: it includes only <stdint.h> and <stddef.h>,
 * allocates nothing, and keeps no global or static mutable state. Every
 * object is a caller-owned struct set up by an *_init(&obj, &params) call.
 */
#ifndef CFQL_COMMON_H
#define CFQL_COMMON_H

#include <stddef.h>
#include <stdint.h>

/* The build's options, one file for C and C++ alike (it says why). */
#include "cfql/options.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Small helpers that must be inlined to keep a learning step fast on an
 * 8-bit MCU: at -Os gcc otherwise calls them, and a call with its register
 * saves costs more than the helper's body. Plain static inline elsewhere. */
#if defined(__GNUC__)
#define CFQL_INLINE static inline __attribute__((always_inline))
#else
#define CFQL_INLINE static inline
#endif

#ifndef CFQL_PROFILE_SIZE
/* Build profile of the CFQL learner, with the same outputs bit for bit:
 * 0 (default): fewest cycles (a one-rule fast path, helpers inlined at
 * every use); 1: fewest bytes (every act() through the general path, one
 * shift-add routine for the lerps and the shares, the cell as a call), for
 * parts with little flash. Figures of both in docs/firmware.md. */
#define CFQL_PROFILE_SIZE 0
#endif

/* A helper with several uses: forced inline in the default profile, one
 * called copy in the size profile (CFQL_PROFILE_SIZE). */
#if CFQL_PROFILE_SIZE && defined(__GNUC__)
#define CFQL_INLINE_FAST static __attribute__((noinline, unused))
#else
#define CFQL_INLINE_FAST CFQL_INLINE
#endif

/* A helper used by several source files: CFQL_SHARED_FAST forced inline,
 * CFQL_SHARED plain static inline, in the default profile; in the size
 * profile both are one external copy for the whole core, whose body
 * core/src/shared.c compiles (it defines CFQL_SHARED_DEFINE). A header
 * writes such a body under #if CFQL_SHARED_BODY and its prototype under
 * #else. */
#if !CFQL_PROFILE_SIZE || defined(CFQL_SHARED_DEFINE)
#define CFQL_SHARED_BODY 1
#else
#define CFQL_SHARED_BODY 0
#endif
#if !CFQL_PROFILE_SIZE
#define CFQL_SHARED_FAST CFQL_INLINE
#define CFQL_SHARED static inline
#elif defined(__GNUC__)
#define CFQL_SHARED_FAST __attribute__((noinline))
#define CFQL_SHARED __attribute__((noinline))
#else
#define CFQL_SHARED_FAST
#define CFQL_SHARED
#endif

/* Status codes: 0 is success, errors are negative. */
typedef enum {
    CFQL_OK = 0,
    CFQL_ERR_NULL = -1,  /* A required pointer argument was NULL. */
    CFQL_ERR_PARAM = -2, /* A parameter is outside its documented range. */
    CFQL_ERR_RANGE = -3  /* An index or size argument is out of range. */
} cfql_status_t;

/* Number of fuzzy rules (Table 1: 3 far/medium/near sets per input) and of
 * discrete states in the tabular learners (3 levels per input). */
#define CFQL_RULES 9u
#define CFQL_STATES 9u
/* Candidate actions per rule / state (paper Figs. 8 and 9). */
#define CFQL_ACTIONS 3u

/* Action indices, in the paper's order. */
typedef enum {
    CFQL_ACTION_LEFT = 0,    /* Turn left. */
    CFQL_ACTION_FORWARD = 1, /* Go forward. */
    CFQL_ACTION_RIGHT = 2    /* Turn right. */
} cfql_action_t;

/* Wheel-speed command in speed units (1 unit = 0.1 rad/s of wheel angular
 * speed), positive forward. The simulator clamps to +-CFQL_SPEED_LIMIT. */
typedef struct {
    int16_t left;
    int16_t right;
} cfql_wheels_t;

#ifndef CFQL_SPEED_LIMIT
/* Largest wheel-speed command magnitude, in speed units (10 rad/s). */
#define CFQL_SPEED_LIMIT 100
#endif

/* The four sensor readings the controller consumes, as ADC integers.
 * Index 0 is the left sensor, index 1 the right sensor. IR values rise as an
 * obstacle gets closer; light values rise towards the light. */
typedef struct {
    uint16_t ir[2];
    uint16_t light[2];
} cfql_sensors_t;

/* xorshift32 pseudo-random generator (Marsaglia 2003): shifts and xors only,
 * so it is legal inside the integer-only CFQL controller. The state is never
 * zero after cfql_rng_seed(). */
typedef struct {
    uint32_t state;
} cfql_rng_t;

static inline void cfql_rng_seed(cfql_rng_t *rng, uint32_t seed)
{
    /* Zero is the one fixed point of xorshift; map it to a fixed odd value. */
    rng->state = (seed == 0u) ? 0x9E3779B9u : seed;
}

#if CFQL_SHARED_BODY
CFQL_SHARED uint32_t cfql_rng_next(cfql_rng_t *rng)
{
    uint32_t x = rng->state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    rng->state = x;
    return x;
}
#else
uint32_t cfql_rng_next(cfql_rng_t *rng);
#endif

/* A uniform action index in 0..2 without '%' or '/': draw two bits and
 * reject the value 3 (expected 4/3 draws). */
static inline uint8_t cfql_rng_action(cfql_rng_t *rng)
{
    for (;;) {
        uint8_t v = (uint8_t)(cfql_rng_next(rng) >> 30);
        if (v < 3u) {
            return v;
        }
    }
}

#ifdef __cplusplus
}
#endif

#endif /* CFQL_COMMON_H */
