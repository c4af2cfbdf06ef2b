/*
 * cfql/ql.h - tabular Q-learning (paper eq. 1), float, epsilon-greedy.
 *
 * Each of the two inputs is discretised into 3 levels: level 0 (far / dark)
 * when value <= low, level 2 (near / bright) when value > high, level 1
 * otherwise; the state is 3 * level(in0) + level(in1) (Table 1 order).
 *
 * Use: act(x) picks an action and remembers (s, a); after the robot moved,
 * learn(r, x') applies eq. (1) to the remembered pair:
 *   Q(s,a) += alpha * (r + gamma * max_a' Q(s',a') - Q(s,a)).
 */
#ifndef CFQL_QL_H
#define CFQL_QL_H

#include "cfql/common.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float alpha;    /* Learning rate, 0 < alpha <= 1. */
    float gamma;    /* Discount factor, 0 <= gamma < 1. */
    float epsilon;  /* Exploration probability, 0 <= epsilon <= 1. */
    uint16_t low;   /* Inputs <= low are level 0. */
    uint16_t high;  /* Inputs > high are level 2; low <= high. */
    uint32_t seed;  /* PRNG seed for exploration. */
    /* The decay schedule (an extension; CFQL's, cfql/cfql.h, in floats):
     * every decay_period-th update (the update itself and all after it),
     * epsilon halves, never below epsilon_min, and alpha halves, never below
     * alpha_min. */
    uint32_t decay_period; /* Updates between two decay steps; 0 (default): none. */
    float epsilon_min;     /* Floor of the decaying epsilon, 0..1 (default 0). */
    float alpha_min;       /* Floor of the decaying alpha, 0..1 (default 0). */
} cfql_ql_params_t;

typedef struct {
    float q[CFQL_STATES][CFQL_ACTIONS];
    cfql_ql_params_t p;   /* With the current (decayed) alpha and epsilon. */
    uint32_t epsilon_u32; /* epsilon scaled to the PRNG's 32-bit range. */
    cfql_rng_t rng;
    uint8_t last_state;
    uint8_t last_action;
    uint8_t has_last; /* 1 after act(), 0 after init()/learn(). */
    uint32_t decay_left; /* Updates until the next decay step; 0: no decay. */
} cfql_ql_t;

/* Defaults for the given discretisation thresholds (the paper gives no
 * values): alpha = 1/4 (9 states, few visits each in 1000 steps, so a faster
 * rate than FQL's), gamma = 7/8 and epsilon = 0.05 as FQL. Exploration: one
 * cfql_rng_next() per act(); below epsilon_u32 it explores with
 * cfql_rng_action(), otherwise it takes the greedy action, ties broken
 * uniformly at random (one more draw only when there is a tie: the top bit
 * between two maxima, cfql_rng_action() among three). */
cfql_ql_params_t cfql_ql_default_params(uint16_t low, uint16_t high);
/* Zeroes the table; CFQL_ERR_NULL / CFQL_ERR_PARAM on bad arguments. */
int cfql_ql_init(cfql_ql_t *s, const cfql_ql_params_t *p);
/* Discrete state 0..8 of two input values. */
uint8_t cfql_ql_state(const cfql_ql_t *s, uint16_t in0, uint16_t in1);
/* Greedy action of a state (lowest index wins ties: deterministic, for
 * frozen evaluation; act() breaks ties at random). */
uint8_t cfql_ql_greedy(const cfql_ql_t *s, uint8_t state);
/* Epsilon-greedy action of the state of (in0, in1), greedy ties broken at
 * random; remembers (s, a). */
uint8_t cfql_ql_act(cfql_ql_t *s, uint16_t in0, uint16_t in1);
/* Eq. (1) on the remembered (s, a), next state from (in0, in1), and one
 * update of the decay schedule. No-op when nothing is remembered. */
void cfql_ql_learn(cfql_ql_t *s, float reward, uint16_t in0, uint16_t in1);
/* Eq. (1) on an explicit transition (no schedule update). */
void cfql_ql_update(cfql_ql_t *s, uint8_t state, uint8_t action, float reward,
                    uint8_t next_state);

#ifdef __cplusplus
}
#endif

#endif /* CFQL_QL_H */
