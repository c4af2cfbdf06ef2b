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
 *
 * Design (docs/algorithms.md has the equations side by side with FQL's):
 * - Membership: per input, the far/medium/near triangles of Fig. 7 with
 *   breakpoints 0, M = 2^CFQL_CFQL_MF_MEDIUM_LOG2 and
 *   N = M + 2^CFQL_CFQL_MF_NEAR_SPAN_LOG2. Degrees are integers in
 *   0..2^CFQL_CFQL_DEGREE_BITS obtained with one constant right shift, and
 *   the three degrees always sum to exactly 2^CFQL_CFQL_DEGREE_BITS (strong
 *   partition), so normalising firing strengths is free.
 * - Only the (at most) 4 firing rules of the active cell are evaluated.
 *   Q(x, A) and V(x) are bilinear interpolations (a lerp of two lerps) of
 *   the 4 rules' q-values, which equals sum_i phi_i q_i of FQL; each lerp
 *   multiplies by a degree with a shift-add over its CFQL_CFQL_DEGREE_BITS
 *   bits, unrolled at compile time.
 * - The TD error is kept as (magnitude, sign); the update splits
 *   |e| >> alpha_shift into the 4 products |e| phi_i with the same
 *   shift-add, and every q-value saturates at 0 and CFQL_CFQL_Q_MAX
 *   (65535, or 255 with 8-bit q-values, CFQL_CFQL_Q_BITS).
 * - Exploration: a 16-bit xorshift (cfql/fixed.h), two
 *   bytes per draw; byte j below epsilon makes rule j of the cell explore
 *   (a rule with phi_j = 0 may too: its choice has no weight). It
 *   is cheaper on an 8-bit MCU than xorshift32 and saves 2 bytes of state,
 *   which hold Q(x, A) so learn() need not recompute it.
 * - q-values are fixed point with 1 reward unit = 2^CFQL_Q_SHIFT and start
 *   at q_init; the default q_init = 2^CFQL_Q_SHIFT / (1 - gamma) makes CFQL
 *   with the +1-shifted rewards the exact affine image of FQL started at 0.
 */
#ifndef CFQL_CFQL_H
#define CFQL_CFQL_H

#include "cfql/common.h"
#include "cfql/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

#ifndef CFQL_CFQL_DEGREE_BITS
/* Membership degrees are integers 0..2^CFQL_CFQL_DEGREE_BITS (1..6). 4 gives
 * steps of 1/16, finer than the IR noise over a 128-unit segment, and keeps
 * every lerp at 4 shift-add steps. */
#define CFQL_CFQL_DEGREE_BITS 4
#endif

#ifndef CFQL_CFQL_MF_MEDIUM_LOG2
/* "medium" peaks (and "far" reaches 0) at IR value 2^this (default 128,
 * just above the reward threshold 100, so "far" covers the rewarded zone). */
#define CFQL_CFQL_MF_MEDIUM_LOG2 7
#endif

#ifndef CFQL_CFQL_MF_NEAR_SPAN_LOG2
/* "near" is 1 from IR value 2^MEDIUM_LOG2 + 2^this on (default 128 + 256 =
 * 384, about 3.1 cm with the Khepera-like IR table). */
#define CFQL_CFQL_MF_NEAR_SPAN_LOG2 8
#endif

#ifndef CFQL_CFQL_SPIN
/* 1: the run-time "spin" parameter is available (see cfql_cfql_params_t);
 * 0: compiled out (less flash; measured in docs/algorithms.md) and init()
 * rejects spin = 1. */
#define CFQL_CFQL_SPIN 1
#endif

#ifndef CFQL_CFQL_SCHEDULE
/* 0: the paper's constant rates and the 64-byte state; init() rejects a
 * decay_period other than 0. 1: the decay schedule of epsilon and alpha
 * (decay_period in cfql_cfql_params_t) is compiled in: 5 bytes of state,
 * about 150 B of flash on the AVR and one 16-bit countdown per update. The
 * Python bindings are built with 1 (the benchmark trains with a schedule);
 * a schedule's outputs are the same in both builds when decay_period is 0. */
#define CFQL_CFQL_SCHEDULE 0
#endif

#ifndef CFQL_CFQL_RANDOM_TIES
/* 1: with epsilon > 0, act() draws a greedy choice uniformly among tied
 * maximal q-values (cfql_xorshift16_pick()); 0: the lowest index wins ties,
 * as in greedy(). Default 0: measured in tests/core/agreement.py (20 seeds
 * online, spin = 1), random ties cut CFQL's accumulated reward from 2884 to
 * 2315 (FQL: 2870), see docs/algorithms.md. */
#define CFQL_CFQL_RANDOM_TIES 0
#endif

#ifndef CFQL_CFQL_Q_BITS
/* Width of a q-value, 16 (default) or 8: 8 halves the q table (27 bytes,
 * a 37-byte learner state) for parts with little SRAM, at a coarser fixed
 * point (CFQL_Q_SHIFT <= 4, so that the default q_init fits). Every
 * q-value and the TD target saturate at CFQL_CFQL_Q_MAX. */
#define CFQL_CFQL_Q_BITS 16
#endif

#if CFQL_CFQL_Q_BITS == 16
typedef uint16_t cfql_cfql_q_t;
#define CFQL_CFQL_Q_MAX 65535u
#elif CFQL_CFQL_Q_BITS == 8
typedef uint8_t cfql_cfql_q_t;
#define CFQL_CFQL_Q_MAX 255u
#if CFQL_Q_SHIFT > 4
#error "CFQL_CFQL_Q_BITS 8 needs CFQL_Q_SHIFT <= 4 (the default q_init is 2^(CFQL_Q_SHIFT + 3))"
#endif
#else
#error "CFQL_CFQL_Q_BITS must be 8 or 16"
#endif

#if (CFQL_CFQL_DEGREE_BITS < 1) || (CFQL_CFQL_DEGREE_BITS > 6)
#error "CFQL_CFQL_DEGREE_BITS must be in 1..6"
#endif
#if (CFQL_CFQL_MF_MEDIUM_LOG2 < CFQL_CFQL_DEGREE_BITS) || \
    (CFQL_CFQL_MF_NEAR_SPAN_LOG2 < CFQL_CFQL_DEGREE_BITS) || \
    (CFQL_CFQL_MF_MEDIUM_LOG2 > 14) || (CFQL_CFQL_MF_NEAR_SPAN_LOG2 > 14)
#error "CFQL_CFQL_MF_*_LOG2 must be in CFQL_CFQL_DEGREE_BITS..14"
#endif

/* Full membership degree (1.0). */
#define CFQL_CFQL_DEGREE_ONE (1u << CFQL_CFQL_DEGREE_BITS)
/* IR value where "medium" peaks and where "near" becomes 1. */
#define CFQL_CFQL_MF_MEDIUM (1u << CFQL_CFQL_MF_MEDIUM_LOG2)
#define CFQL_CFQL_MF_NEAR (CFQL_CFQL_MF_MEDIUM + (1u << CFQL_CFQL_MF_NEAR_SPAN_LOG2))

typedef struct {
    uint8_t alpha_shift;  /* Learning rate 2^-alpha_shift, 0..15 (default 3:
                             1/8, the power of two nearest FQL's customary 0.1). */
    uint8_t gamma_shift;  /* Discount 1 - 2^-gamma_shift, 0..15 (default 3:
                             7/8, nearest to the customary 0.9). */
    uint8_t epsilon;      /* Exploration probability epsilon / 256; 0 = greedy
                             (default 13, i.e. 0.051, FQL's 0.05). */
    uint8_t speed;        /* v of the non-negative actions, speed units,
                             1..CFQL_SPEED_LIMIT and <= 127 (default 50). */
    uint32_t seed;        /* PRNG seed for exploration. */
    uint16_t q_init;      /* Initial q-value of every rule and action, at most
                             CFQL_CFQL_Q_MAX (default 2^CFQL_Q_SHIFT << gamma_shift,
                             see above). */
    uint8_t spin;         /* 0 (default): the paper's Fig. 9 actions (0, v),
                             (v, v), (v, 0). 1: the same learner with its output
                             mapped to Fig. 8's (-v, v), (v, v), (v, -v) by
                             w' = 2 w - v per wheel, which equals FQL's blend
                             of those actions; only this last step is signed,
                             the learning stays unsigned. An extension, not in
                             the paper: it lets CFQL turn on the spot. */
    /* The decay schedule (an extension: the paper keeps epsilon and alpha
     * constant). Every decay_period-th update (the update itself and all
     * after it), epsilon halves, never below epsilon_min, and alpha_shift
     * grows by 1, never above alpha_shift_max: exploration fades towards
     * greedy and the learning rate halves. One countdown, a shift and two
     * compares; no multiplication or division. */
    uint16_t decay_period;   /* Updates between two decay steps; 0 (default):
                                no decay, epsilon and alpha stay constant. */
    uint8_t epsilon_min;     /* Floor of the decaying epsilon, 0..15 (/256). */
    uint8_t alpha_shift_max; /* Ceiling of the growing alpha_shift, 0..15; at
                                or below alpha_shift the rate stays constant. */
} cfql_cfql_params_t;

/* 64 bytes on AVR (no padding there): 54 of q-values, 2 of PRNG, 3 of
 * parameters, 5 of memory; 37 with CFQL_CFQL_Q_BITS 8 (27 of q-values);
 * 5 bytes more of the schedule with CFQL_CFQL_SCHEDULE 1. */
typedef struct {
    cfql_cfql_q_t q[CFQL_RULES][CFQL_ACTIONS]; /* Fixed-point q-values. */
    uint16_t rng;         /* xorshift16 state (7, 9, 8), never 0: exploration. */
    uint16_t last_q;      /* Q(x, A) of the last act(), fixed point. */
    uint8_t epsilon;      /* From the parameters. */
    uint8_t speed;        /* v (bits 0..6) | spin << 7. */
    uint8_t shifts;       /* alpha_shift | gamma_shift << 4. */
    uint8_t last_pos[2];  /* Quantised inputs of the last act(), see
                             cfql_cfql_position(). */
    /* 0 when nothing is remembered (after init() and learn()); otherwise the
     * 4 per-rule choices k of the last act(), 2 bits each (firing rule j in
     * bits 2j..2j+1), stored as k + 1 so the byte is never 0. Setting it to
     * 0 forgets the last act(). */
    uint8_t has_last;
#if CFQL_CFQL_SCHEDULE
    uint16_t decay_left;   /* Updates until the next decay step; 0: no decay. */
    uint16_t decay_period; /* From the parameters. */
    uint8_t decay_limits;  /* epsilon_min | alpha_shift_max << 4. */
#endif
} cfql_cfql_t;

cfql_cfql_params_t cfql_cfql_default_params(void);
int cfql_cfql_init(cfql_cfql_t *s, const cfql_cfql_params_t *p);
/* Epsilon-greedy per-rule choice and the global (non-negative) action. */
cfql_wheels_t cfql_cfql_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
/* act() with given per-rule choices instead of epsilon-greedy ones:
 * choice[i] in 0..2 for rule i (only the firing rules' matter). For
 * replaying recorded experience (off-policy training, tests); no PRNG draw. */
cfql_wheels_t cfql_cfql_act_choice(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1,
                                   const uint8_t choice[CFQL_RULES]);
/* The greedy global action (no exploration, no memory change). */
cfql_wheels_t cfql_cfql_greedy(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
/* The update on the remembered act(), with reward r (0..2) seen in x'. */
void cfql_cfql_learn(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1);
/* One control step: learn(s, reward, ir0, ir1) then act(s, ir0, ir1), with
 * the same result, but the inputs are fuzzified once (x' of the update is x
 * of the next action). The robot's step when its learner acts every step. */
cfql_wheels_t cfql_cfql_step(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1);

/* Fuzzification (its closed forms are in core/src/cfql_fuzzify.h).
 * Quantised position of one IR value on the membership axis, 0..2 *
 * CFQL_CFQL_DEGREE_ONE: p <= DEGREE_ONE lies between far and medium with
 * degree(medium) = p; above it lies between medium and near with
 * degree(near) = p - DEGREE_ONE. */
uint8_t cfql_cfql_position(uint16_t ir);
/* Integer degrees (far, medium, near) of one IR value (Fig. 7); they sum to
 * CFQL_CFQL_DEGREE_ONE. */
void cfql_cfql_membership(uint16_t ir, uint8_t mu[3]);
/* V(x) = sum_i phi_i max_k q[i][k], fixed point. */
uint16_t cfql_cfql_value(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1);
/* Q(x, A) of the remembered act() (0 if nothing is remembered). */
uint16_t cfql_cfql_last_q(const cfql_cfql_t *s);

#ifdef __cplusplus
}
#endif

#endif /* CFQL_CFQL_H */
