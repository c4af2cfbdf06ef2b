/*
 * cfql/fql.h - Fuzzy Q-learning (Jouffe 1998; Glorennec), float.
 *
 * Zero-order TSK: inputs ir0 (left), ir1 (right), each with 3 triangular
 * membership functions far / medium / near; 9 rules (Table 1: rule index
 * 3 * mf(ir0) + mf(ir1)); 3 candidate actions per rule (turn left, forward,
 * turn right as wheel-speed pairs, Fig. 8, negative speeds allowed) with
 * q-values q[i][k]. With firing strengths alpha_i (product t-norm) and
 * normalised phi_i:
 *   per-rule epsilon-greedy choice k_i,
 *   global action   A(x)   = sum_i phi_i a[k_i],
 *   Q(x, A)                = sum_i phi_i q[i][k_i],
 *   V(x')                  = sum_i phi_i(x') max_k q[i][k],
 *   TD error        e      = r + gamma V(x') - Q(x, A),
 *   update          q[i][k_i] += beta * e * phi_i(x).
 *
 * Use: act(x) computes the global action and remembers phi(x), k_i and
 * Q(x, A); after the robot moved, learn(r, x') applies the update.
 * Evaluation: only the firing rules are evaluated. The membership functions
 * form a strong partition (the degrees of one input sum to 1 and at most two
 * are non-zero), so at most 4 rules - the cell of the two active segments -
 * have phi_i > 0; rules with phi_i = 0 contribute nothing to A, Q or V and
 * receive no update, so skipping them is exact, not an approximation.
 * Exploration draws: for each firing rule in increasing rule index, one
 * cfql_rng_next(); if it is < epsilon_u32 the rule explores with
 * cfql_rng_action(), otherwise it takes its greedy action with ties broken
 * uniformly at random (one more draw only when there is a tie: the top bit
 * of cfql_rng_next() between two maxima, cfql_rng_action() among three).
 * Non-firing rules record their greedy action (lowest index wins ties) and
 * draw nothing. cfql_fql_greedy() (frozen evaluation) breaks ties by lowest
 * index, deterministically.
 *
 * Defaults (cfql_fql_default_params()); the paper gives no values:
 *   beta = 1/8, gamma = 7/8: near the customary 0.1 / 0.9 and exactly the
 *     powers of two CFQL can use, so FQL and CFQL defaults differ only in
 *     arithmetic;
 *   epsilon = 0.05: small, because exploration is per rule and up to 4
 *     rules fire at once;
 *   mf_medium = 128, mf_near = 384: the breakpoints of CFQL's Fig. 7
 *     functions (CFQL_CFQL_MF_MEDIUM / CFQL_CFQL_MF_NEAR), so "far" fades out
 *     just above the reward threshold 100;
 *   actions: left = (-v, v), forward = (v, v), right = (v, -v) with
 *     v = CFQL_FQL_SPEED_DEFAULT = 50 speed units (5 rad/s, 4 cm/s on the
 *     Khepera-like wheel), Fig. 8.
 */
#ifndef CFQL_FQL_H
#define CFQL_FQL_H

#include "cfql/common.h"

#ifdef __cplusplus
extern "C" {
#endif

#ifndef CFQL_FQL_SPEED_DEFAULT
/* v of the default FQL actions, speed units. */
#define CFQL_FQL_SPEED_DEFAULT 50
#endif

typedef struct {
    float beta;              /* Learning rate, 0 < beta <= 1. */
    float gamma;             /* Discount factor, 0 <= gamma < 1. */
    float epsilon;           /* Per-rule exploration probability, 0..1. */
    uint16_t mf_medium;      /* IR value where "medium" peaks (far reaches 0); > 0. */
    uint16_t mf_near;        /* IR value from which "near" is 1; > mf_medium. */
    int16_t actions[CFQL_ACTIONS][2]; /* (left, right) wheel speeds of the
                                         3 candidate actions, speed units,
                                         |value| <= CFQL_SPEED_LIMIT. */
    uint32_t seed;           /* PRNG seed for exploration. */
    /* The decay schedule (an extension; CFQL's, cfql/cfql.h, in floats):
     * every decay_period-th update (the update itself and all after it),
     * epsilon halves, never below epsilon_min, and beta halves, never below
     * beta_min. */
    uint32_t decay_period;   /* Updates between two decay steps; 0 (default): none. */
    float epsilon_min;       /* Floor of the decaying epsilon, 0..1 (default 0). */
    float beta_min;          /* Floor of the decaying beta, 0..1 (default 0). */
} cfql_fql_params_t;

typedef struct {
    float q[CFQL_RULES][CFQL_ACTIONS];
    cfql_fql_params_t p;          /* With the current (decayed) beta and epsilon. */
    uint32_t epsilon_u32;
    cfql_rng_t rng;
    float last_phi[CFQL_RULES];   /* phi_i(x) of the last act(). */
    uint8_t last_choice[CFQL_RULES]; /* k_i of the last act(). */
    float last_q;                 /* Q(x, A) of the last act(). */
    uint8_t has_last;
    uint32_t decay_left;          /* Updates until the next decay step; 0: no decay. */
} cfql_fql_t;

cfql_fql_params_t cfql_fql_default_params(void);
int cfql_fql_init(cfql_fql_t *s, const cfql_fql_params_t *p);
/* Membership degrees (far, medium, near) of one IR value; they sum to 1. */
void cfql_fql_membership(const cfql_fql_t *s, uint16_t ir, float mu[3]);
/* Normalised firing strengths phi_i of the 9 rules. */
void cfql_fql_firing(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1,
                     float phi[CFQL_RULES]);
/* Per-rule epsilon-greedy choice and the global action A(x); remembers
 * phi, k_i and Q(x, A) for learn(). Returns wheels rounded to integers. */
cfql_wheels_t cfql_fql_act(cfql_fql_t *s, uint16_t ir0, uint16_t ir1);
/* act() with given per-rule choices (choice[i] in 0..2) instead of
 * epsilon-greedy ones; no PRNG draw. For replaying recorded experience. */
cfql_wheels_t cfql_fql_act_choice(cfql_fql_t *s, uint16_t ir0, uint16_t ir1,
                                  const uint8_t choice[CFQL_RULES]);
/* The greedy global action (no exploration, no memory change). */
cfql_wheels_t cfql_fql_greedy(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1);
/* V(x) = sum_i phi_i(x) max_k q[i][k]. */
float cfql_fql_value(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1);
/* The update on the remembered act(), with reward r observed in x', and one
 * update of the decay schedule. */
void cfql_fql_learn(cfql_fql_t *s, float reward, uint16_t ir0, uint16_t ir1);

#ifdef __cplusplus
}
#endif

#endif /* CFQL_FQL_H */
