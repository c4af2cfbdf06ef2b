/*
 * float_ops.h - private helpers of the float learners (QL, FQL): the
 * exploration probability in the PRNG's range and the decay schedule's
 * halving step. The integer learners have theirs in fixed_ops.h.
 */
#ifndef CFQL_FLOAT_OPS_H
#define CFQL_FLOAT_OPS_H

#include "cfql/common.h"

/* Scales a probability 0..1 to the PRNG's range: a draw below the result has
 * that probability (1 maps to UINT32_MAX, i.e. 1 - 2^-32). */
static inline uint32_t cfql_probability_u32(float p)
{
    if (p >= 1.0f) {
        return UINT32_MAX;
    }
    return (uint32_t)(p * 4294967296.0f);
}

/* x / 2, not below lowest; x itself when it is already at or below it. */
static inline float cfql_halve_floor(float x, float lowest)
{
    if (x <= lowest) {
        return x;
    }
    return (0.5f * x < lowest) ? lowest : 0.5f * x;
}

#endif /* CFQL_FLOAT_OPS_H */
