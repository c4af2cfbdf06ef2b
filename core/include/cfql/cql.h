/*
 * cfql/cql.h - compact integer Q-learning (after Asadpour & Siegwart's
 * Compact Q-learning): the tabular learner of cfql/ql.h with unsigned
 * integers only, no multiplication or division at run time, learning rate
 * and discount as shifts, saturating arithmetic. Used by the CFQL robot's
 * search-target behaviour so that robot contains no float code.
 *
 * Discretisation as cfql/ql.h. q-values are fixed point (reward 1 =
 * 2^CFQL_Q_SHIFT, cfql/fixed.h) and start at q_init; with rewards
 * shifted by +2 (0/1/4), q_init = 2 * 2^CFQL_Q_SHIFT / (1 - gamma) makes this
 * learner the affine image of float QL started at 0. The update is eq. (1)
 * with the TD error as (magnitude, sign): q += sign * (|e| >> alpha_shift),
 * saturating at 0 and UINT16_MAX.
 */
#ifndef CFQL_CQL_H
#define CFQL_CQL_H

#include "cfql/common.h"
#include "cfql/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint8_t alpha_shift;  /* Learning rate 2^-alpha_shift, 0..15 (default 2:
                             1/4, as float QL's default). */
    uint8_t gamma_shift;  /* Discount 1 - 2^-gamma_shift, 0..15 (default 3: 7/8). */
    uint8_t epsilon;      /* Exploration probability epsilon / 256 (default 13). */
    uint16_t low;         /* Inputs <= low are level 0. */
    uint16_t high;        /* Inputs > high are level 2; low <= high. */
    uint32_t seed;        /* PRNG seed for exploration. */
    uint16_t q_init;      /* Initial q-value (default 2 * 2^CFQL_Q_SHIFT << gamma_shift). */
} cfql_cql_params_t;

typedef struct {
    uint16_t rng;                          /* Exploration PRNG: xorshift16 of
                                              cfql/fixed.h, never 0. */
    uint16_t q[CFQL_STATES][CFQL_ACTIONS]; /* Fixed-point q-values. */
    uint16_t low;
    uint16_t high;
    uint8_t epsilon;
    uint8_t shifts;       /* alpha_shift | gamma_shift << 4. */
    uint8_t last_state;
    uint8_t last_action;
    uint8_t has_last;     /* 1 after act(), 0 after init()/learn(). */
} cfql_cql_t;

cfql_cql_params_t cfql_cql_default_params(uint16_t low, uint16_t high);
int cfql_cql_init(cfql_cql_t *s, const cfql_cql_params_t *p);
uint8_t cfql_cql_state(const cfql_cql_t *s, uint16_t in0, uint16_t in1);
uint8_t cfql_cql_greedy(const cfql_cql_t *s, uint8_t state);
/* Epsilon-greedy action of the state of (in0, in1); remembers (s, a).
 * With epsilon > 0, ties between maximal q-values are broken uniformly at
 * random (cfql_xorshift16_pick()); with epsilon = 0 it equals greedy(), whose
 * ties go to the lowest index. */
uint8_t cfql_cql_act(cfql_cql_t *s, uint16_t in0, uint16_t in1);
/* Integer eq. (1) on the remembered (s, a); reward is non-negative. */
void cfql_cql_learn(cfql_cql_t *s, uint8_t reward, uint16_t in0, uint16_t in1);
/* The integer eq. (1) on an explicit transition. */
void cfql_cql_update(cfql_cql_t *s, uint8_t state, uint8_t action, uint8_t reward,
                     uint8_t next_state);

#ifdef __cplusplus
}
#endif

#endif /* CFQL_CQL_H */
