/*
 * cfql/cql.h - compact integer Q-learning (after Asadpour & Siegwart's
 * Compact Q-learning): the tabular learner of cfql/ql.h with unsigned
 * integers only, no multiplication or division at run time, learning rate
 * and discount as shifts, saturating arithmetic. Used by the CFQL robot's
 * search-target behaviour so that robot contains no float code.
 * IMPLEMENTER: the struct layout is yours; keep the function signatures.
 */
#ifndef CFQL_CQL_H
#define CFQL_CQL_H

#include "cfql/common.h"

typedef struct {
    uint8_t alpha_shift;  /* Learning rate 2^-alpha_shift. */
    uint8_t gamma_shift;  /* Discount 1 - 2^-gamma_shift. */
    uint8_t epsilon;      /* Exploration probability epsilon / 256. */
    uint16_t low;         /* Inputs <= low are level 0. */
    uint16_t high;        /* Inputs > high are level 2; low <= high. */
    uint32_t seed;
} cfql_cql_params_t;

typedef struct {
    uint16_t q[CFQL_STATES][CFQL_ACTIONS]; /* Fixed-point q-values. */
    /* IMPLEMENTER: PRNG, parameters, memory of the last act(). */
    uint8_t has_last;
} cfql_cql_t;

cfql_cql_params_t cfql_cql_default_params(uint16_t low, uint16_t high);
int cfql_cql_init(cfql_cql_t *s, const cfql_cql_params_t *p);
uint8_t cfql_cql_state(const cfql_cql_t *s, uint16_t in0, uint16_t in1);
uint8_t cfql_cql_greedy(const cfql_cql_t *s, uint8_t state);
/* Epsilon-greedy action of the state of (in0, in1); remembers (s, a). */
uint8_t cfql_cql_act(cfql_cql_t *s, uint16_t in0, uint16_t in1);
/* Integer eq. (1) on the remembered (s, a); reward is non-negative. */
void cfql_cql_learn(cfql_cql_t *s, uint8_t reward, uint16_t in0, uint16_t in1);

#endif /* CFQL_CQL_H */
