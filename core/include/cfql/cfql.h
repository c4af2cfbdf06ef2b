/*
 * cfql/cfql.h - Compact Fuzzy Q-learning: FQL with unsigned integers only,
 * no multiplication and no division at run time (add, subtract, compare,
 * shifts by constants), saturating arithmetic (no value ever wraps).
 *
 * Inputs, rules and actions as in cfql/fql.h, with integer membership
 * functions whose breakpoints make the degrees exact without fractions
 * (paper Fig. 7) and non-negative actions (Fig. 9): left = (0, v),
 * forward = (v, v), right = (v, 0). Rewards are non-negative (2 / 1 / 0,
 * cfql_reward_avoid_compact()). Learning rate and discount are shifts.
 * IMPLEMENTER: the struct layout below is yours (sizeof on AVR must stay
 * <= 64 bytes); keep the function signatures.
 */
#ifndef CFQL_CFQL_H
#define CFQL_CFQL_H

#include "cfql/common.h"

typedef struct {
    uint8_t alpha_shift;  /* Learning rate 2^-alpha_shift. */
    uint8_t gamma_shift;  /* Discount 1 - 2^-gamma_shift. */
    uint8_t epsilon;      /* Exploration probability epsilon / 256; 0 = greedy. */
    uint8_t speed;        /* v of the non-negative actions, speed units. */
    uint32_t seed;        /* PRNG seed for exploration. */
} cfql_cfql_params_t;

typedef struct {
    uint16_t q[CFQL_RULES][CFQL_ACTIONS]; /* Fixed-point q-values. */
    /* IMPLEMENTER: PRNG, parameters, memory of the last act(). */
    uint8_t has_last;
} cfql_cfql_t;

cfql_cfql_params_t cfql_cfql_default_params(void);
int cfql_cfql_init(cfql_cfql_t *s, const cfql_cfql_params_t *p);
/* Epsilon-greedy per-rule choice and the global (non-negative) action. */
cfql_wheels_t cfql_cfql_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
/* The greedy global action (no exploration, no memory change). */
cfql_wheels_t cfql_cfql_greedy(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
/* The update on the remembered act(), with reward r (0..2) seen in x'. */
void cfql_cfql_learn(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1);

#endif /* CFQL_CFQL_H */
