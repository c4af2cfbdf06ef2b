/*
 * bench/mcu/fw_common.h - helpers shared by the fw_NAME.c step files.
 */
#ifndef BENCH_FW_COMMON_H
#define BENCH_FW_COMMON_H

#include "bench_proto.h"

#ifndef BENCH_IR_LOW
/* Tabular learners' IR discretisation: <= 100 is "far", the paper's reward
 * threshold (Section 4.2). */
#define BENCH_IR_LOW CFQL_IR_FAR_THRESHOLD
#endif

#ifndef BENCH_IR_HIGH
/* Tabular learners' "near" level starts above this IR value. */
#define BENCH_IR_HIGH 500u
#endif

/* Writes a wheel pair as four little-endian bytes; returns 4. */
static inline uint8_t bench_put_wheels(uint8_t *out, cfql_wheels_t w)
{
    uint16_t l = (uint16_t)w.left;
    uint16_t r = (uint16_t)w.right;
    out[0] = (uint8_t)(l & 0xFFu);
    out[1] = (uint8_t)(l >> 8);
    out[2] = (uint8_t)(r & 0xFFu);
    out[3] = (uint8_t)(r >> 8);
    return 4u;
}

#ifdef CFQL_CFQL_H
/* Run-time parameters of a CFQL learner for one point of a parameter sweep
 * (cfql tradeoff): each BENCH_CFQL_* macro given with -D replaces that field of
 * the defaults; a new discount also moves q_init to its default for it. */
static inline void bench_cfql_params(cfql_cfql_params_t *p)
{
#ifdef BENCH_CFQL_ALPHA_SHIFT
    p->alpha_shift = BENCH_CFQL_ALPHA_SHIFT;
#endif
#ifdef BENCH_CFQL_GAMMA_SHIFT
    p->gamma_shift = BENCH_CFQL_GAMMA_SHIFT;
    p->q_init = (uint16_t)((1u << CFQL_Q_SHIFT) << BENCH_CFQL_GAMMA_SHIFT);
#endif
#ifdef BENCH_CFQL_EPSILON
    p->epsilon = BENCH_CFQL_EPSILON;
#endif
#ifdef BENCH_CFQL_SPIN
    p->spin = BENCH_CFQL_SPIN;
#endif
#ifdef BENCH_CFQL_DECAY_PERIOD
    p->decay_period = BENCH_CFQL_DECAY_PERIOD;
#endif
#ifdef BENCH_CFQL_EPSILON_MIN
    p->epsilon_min = BENCH_CFQL_EPSILON_MIN;
#endif
#ifdef BENCH_CFQL_ALPHA_SHIFT_MAX
    p->alpha_shift_max = BENCH_CFQL_ALPHA_SHIFT_MAX;
#endif
    (void)p;
}
#endif

#endif /* BENCH_FW_COMMON_H */
