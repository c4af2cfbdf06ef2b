/*
 * cfql.c - Compact Fuzzy Q-learning: FQL with unsigned integers only, no
 * multiplication and no division (add, subtract, compare, shifts by
 * constants), saturating arithmetic. See cfql/cfql.h and docs/algorithms.md.
 *
 * Notation: for one input, the position p (cfql_cfql_position()) selects a
 * segment seg (0 = far/medium, 1 = medium/near) and the degree t of the
 * upper set of that segment, 0..ONE; the lower set has degree ONE - t
 * (ONE = 2^CFQL_CFQL_DEGREE_BITS). The 4 rules of the active cell are
 * numbered j = 2a + b, a/b = 0 for the lower and 1 for the upper set of
 * input 0 / input 1; their rule indices are base, base + 1, base + 3,
 * base + 4 (Table 1), their flat q offsets off, off + 3, off + 9, off + 12.
 * The q table is addressed through a flat pointer with offsets built by
 * additions, because indexing q[rule][k] with a run-time rule makes gcc
 * synthesise a multiplication by the row stride 3.
 *
 * Speed on an 8-bit MCU comes from doing only the work of the rules that
 * fire: a degree of 0 or ONE (an input on a flat part of its sets, most of
 * the time) removes two of the four rules and one lerp, so one rule costs
 * one row maximum and no shift-add at all. Each q row is scanned once per
 * use, giving its maximum, the first maximal action and the set of tied
 * actions together. On the AVR a call with its register saves costs about
 * as much as a lerp, so each operation is one pass over the firing rules
 * with the lerp (a leaf function) as its only non-trivial callee. The size
 * profile (CFQL_PROFILE_SIZE, cfql/common.h) gives some of this up for
 * bytes: no one-rule path, the shares as lerps from 0, the cell as a call.
 */
#include "cfql/cfql.h"
#include "cfql_fuzzify.h"
#include "fixed_ops.h"

/* v shares its state byte with the spin flag (bit 7), so it is <= 127. */
#if CFQL_SPEED_LIMIT > 127
#define CFQL_CFQL_SPEED_MAX 127u
#else
#define CFQL_CFQL_SPEED_MAX CFQL_SPEED_LIMIT
#endif

cfql_cfql_params_t cfql_cfql_default_params(void)
{
    cfql_cfql_params_t p;
    p.alpha_shift = 3u;
    p.gamma_shift = 3u;
    p.epsilon = 13u;
    p.speed = 50u;
    p.seed = 1u;
    p.spin = 0u;
    /* 1 / (1 - gamma) reward units: the value of a policy that always earns
     * the shifted reward 1, i.e. FQL's q = 0 after the +1 shift. With the
     * default gamma_shift 3 this is 2^(CFQL_Q_SHIFT + 3) <= 2^15. */
    p.q_init = (uint16_t)(1u << (CFQL_Q_SHIFT + 3));
    p.decay_period = 0u;
    p.epsilon_min = 0u;
    p.alpha_shift_max = 0u;
    return p;
}

int cfql_cfql_init(cfql_cfql_t *s, const cfql_cfql_params_t *p)
{
    cfql_cfql_q_t *q;
    uint8_t i;
    if ((s == NULL) || (p == NULL)) {
        return CFQL_ERR_NULL;
    }
    if ((p->alpha_shift > 15u) || (p->gamma_shift > 15u) || (p->speed == 0u) ||
        (p->speed > CFQL_CFQL_SPEED_MAX) || (p->spin > (uint8_t)CFQL_CFQL_SPIN) ||
        ((uint8_t)(p->epsilon_min | p->alpha_shift_max) > 15u)) {
        return CFQL_ERR_PARAM;
    }
#if !CFQL_CFQL_SCHEDULE
    if (p->decay_period != 0u) {
        return CFQL_ERR_PARAM;
    }
#endif
#if CFQL_CFQL_Q_BITS < 16
    if (p->q_init > CFQL_CFQL_Q_MAX) {
        return CFQL_ERR_PARAM;
    }
#endif
    q = &s->q[0][0];
    for (i = 0; i < (uint8_t)(CFQL_RULES * CFQL_ACTIONS); ++i) {
        q[i] = (cfql_cfql_q_t)p->q_init;
    }
    s->rng = cfql_xorshift16_seed(p->seed);
    s->last_q = 0u;
    s->epsilon = p->epsilon;
    /* spin is 0 when CFQL_CFQL_SPIN is 0 (checked above). */
    s->speed = (uint8_t)(p->speed | (uint8_t)(p->spin << 7));
    s->shifts = (uint8_t)(p->alpha_shift | (uint8_t)(p->gamma_shift << 4));
    s->last_pos[0] = 0;
    s->last_pos[1] = 0;
    s->has_last = 0;
#if CFQL_CFQL_SCHEDULE
    s->decay_left = p->decay_period;
    s->decay_period = p->decay_period;
    s->decay_limits = (uint8_t)(p->epsilon_min | (uint8_t)(p->alpha_shift_max << 4));
#endif
    return CFQL_OK;
}

/* Fuzzification (Fig. 7) is in cfql_fuzzify.h, with its closed forms. */
uint8_t cfql_cfql_position(uint16_t ir)
{
    return cfql_fuzzify_position(ir);
}

void cfql_cfql_membership(uint16_t ir, uint8_t mu[3])
{
    cfql_fuzzify_membership(ir, mu);
}

/* a + (b - a) t / ONE without a sign (cfql_lerp_u16()): the lerp between
 * two rules. One leaf function for every lerp of the learner: on the MCU it
 * needs no register saves, and one copy of the shift-add keeps the flash
 * small. */
static uint16_t cfql_lerp(uint16_t a, uint16_t b, uint8_t t)
{
    return cfql_lerp_u16(a, b, t, CFQL_D);
}

/* floor(x t / ONE) (cfql_scale_u16()): the update's shares of beta |e|. */
static uint16_t cfql_scale16(uint16_t x, uint8_t t)
{
#if CFQL_PROFILE_SIZE
    /* The lerp from 0: the same floor, one shift-add in the image (96 B
     * less, 39 cycles more per 4-rule step). */
    return cfql_lerp(0u, x, t);
#else
    return cfql_scale_u16(x, t, CFQL_D);
#endif
}

/* floor(x t / ONE) for x <= 127 (cfql_scale_u8()): the wheels' shares of v. */
CFQL_INLINE uint8_t cfql_scale8(uint8_t x, uint8_t t)
{
#if CFQL_PROFILE_SIZE
    /* x <= 127: the lerp from 0 gives the same floor in 16 bits. */
    return (uint8_t)cfql_lerp(0u, x, t);
#else
    return cfql_scale_u8(x, t, CFQL_D);
#endif
}

/* The wheel pair of the blended non-negative action (Fig. 9), or with spin
 * Fig. 8's: a wheel a rule stops gets -v phi_j instead of 0, so the blend
 * is sum(on) - sum(off) = 2 w - v per wheel, FQL's global action. */
static cfql_wheels_t cfql_spin(const cfql_cfql_t *s, uint8_t left, uint8_t right)
{
    cfql_wheels_t w;
    w.left = (int16_t)left;
    w.right = (int16_t)right;
#if CFQL_CFQL_SPIN
    if ((s->speed & 0x80u) != 0u) {
        int16_t speed = (int16_t)(s->speed & 0x7Fu);
        w.left = (int16_t)(w.left + w.left - speed);
        w.right = (int16_t)(w.right + w.right - speed);
    }
#else
    (void)s;
#endif
    return w;
}

/* The choice of one firing rule (row: its q-values). With choice (the
 * rule's entry of act_choice()'s array), *choice (0..2, anything else 0)
 * and no draw.
 * Otherwise the greedy choice is the first maximal action, or with
 * exploration (epsilon > 0) and CFQL_CFQL_RANDOM_TIES one drawn uniformly
 * among tied maxima; the rule explores (uniform over all 3) when its
 * exploration byte is below epsilon. Bytes come two per xorshift16 draw, in
 * rule order: *spare holds the unused second byte of the last draw with
 * bit 8 set, or 0 when there is none (one variable, not a byte and a flag:
 * fewer live registers in the rule loops on the MCU). */
CFQL_INLINE uint8_t cfql_choose(cfql_cfql_t *s, const cfql_cfql_q_t *row, const uint8_t *choice,
                                uint8_t epsilon, uint16_t *spare)
{
    uint8_t ties;
    uint8_t k;
    if (choice != NULL) {
        return (*choice < 3u) ? *choice : 0u;
    }
    k = cfql_max3_u16(row[0], row[1], row[2], &ties);
    if (epsilon != 0u) {
        uint8_t byte;
        if (*spare != 0u) {
            byte = (uint8_t)*spare;
            *spare = 0u;
        } else {
            uint16_t x = cfql_xorshift16_next(&s->rng);
            byte = (uint8_t)x;
            *spare = (uint16_t)((x >> 8) | 0x100u);
        }
#if !CFQL_CFQL_RANDOM_TIES
        ties = 1u;
#endif
        if (byte < epsilon) {
            ties = 7u;
        }
        /* More than one candidate: draw among them. */
        if ((ties & (uint8_t)(ties - 1u)) != 0u) {
            k = cfql_xorshift16_pick(&s->rng, ties);
        }
    }
    return k;
}

/* The walk's move by `rows` q rows (3 columns each: +3 to the next rule
 * along input 1, -3 back, +9 to the next side along input 0), with the
 * choice array, when given, in step (one entry a rule, a third as many);
 * returns the has_last slot unit 4^j of the rule it moves to (one slot a
 * rule: a shift by 2 a rule). */
CFQL_INLINE uint8_t cfql_walk(const cfql_cfql_q_t **row, const uint8_t **choice, uint8_t unit,
                              int8_t rows)
{
    *row += rows;
    if (*choice != NULL) {
        *choice += rows / 3;
    }
    if (rows < 0) {
        return (uint8_t)(unit >> 2);
    }
    return (uint8_t)(unit << ((rows == 3) ? 2 : 4));
}

/* packed + (k << 2j) for unit = 4^j, k in 0..2, without a variable shift:
 * the slot's unit added k times. */
CFQL_INLINE uint8_t cfql_pack(uint8_t packed, uint8_t unit, uint8_t k)
{
    if (k != 0u) {
        packed = (uint8_t)(packed + unit);
        if (k == 2u) {
            packed = (uint8_t)(packed + unit);
        }
    }
    return packed;
}

/* A wheel's sum plus the share part of a rule with choice k, unless k is
 * the turn that stops this wheel (`stop`: left for the left wheel, right for
 * the right one; Fig. 9). */
CFQL_INLINE uint8_t cfql_drive(uint8_t wheel, uint8_t part, uint8_t k, uint8_t stop)
{
    return (k != stop) ? (uint8_t)(wheel + part) : wheel;
}

/* The start of the walk: the cell of x and its first rule's q row
 * (returned), and with commit x remembered for learn(). */
CFQL_INLINE const cfql_cfql_q_t *cfql_act_start(cfql_cfql_t *s, cfql_cell_t *c, uint8_t pos0,
                                                uint8_t pos1, uint8_t commit)
{
    if (commit) {
        s->last_pos[0] = pos0;
        s->last_pos[1] = pos1;
    }
    cfql_fuzzify_cell(c, pos0, pos1);
    return &s->q[0][0] + c->off;
}

/* The end of the walk: with commit, the choices (has_last, cfql/cfql.h)
 * and Q(x, A) remembered for learn(), then the wheel pair (cfql_spin()).
 * has_last numbers slots from the far/medium cell: the rules below the
 * cell's first rule do not fire and get the code of k = 0. */
CFQL_INLINE cfql_wheels_t cfql_act_end(cfql_cfql_t *s, uint8_t commit, uint8_t packed,
                                       uint8_t sh, uint16_t q_a, uint8_t left, uint8_t right)
{
    if (commit) {
        for (; sh != 0u; --sh) {
            packed = (uint8_t)((uint8_t)(packed << 2) | 1u);
        }
        s->has_last = packed;
        s->last_q = q_a;
    }
    return cfql_spin(s, left, right);
}

/* act() (choice NULL), act_choice() (choice) or, with commit 0, greedy()
 * at the positions of x, in one pass over the cell's firing rules: side a
 * (input 0's lower, then upper set) and within it b (input 1's lower, then
 * upper set), rule j = 2a + b. Along the way it forms
 * - Q(x, A) = sum_j phi_j q_j[k_j] as the bilinear interpolation of the
 *   chosen q-values (a lerp along input 1 per side, then one along input
 *   0), which equals FQL's weighted sum with the product t-norm;
 * - A(x): v is split into the shares v phi_j (v t0 to side 1, the rest to
 *   side 0, each side's share split by t1 the same way; the shares sum to
 *   v), and rule j's share goes to the left wheel unless it turns left
 *   (0, v) and to the right wheel unless it turns right (v, 0) (Fig. 9).
 * With commit, remembers x, the choices (has_last, cfql/cfql.h) and
 * Q(x, A) for learn(). One function with the lerp as its only non-trivial
 * callee: every call and register save costs cycles on the MCU.
 *
 * Loop invariant, at the top of the inner loop for rule j = 2a + b:
 * - row points at rule j's q row, the flat offset c.off + 9a + 3b (so the
 *   walk is +3 to b = 1, -3 back after it, +9 to a = 1), and choice, when
 *   given, at rule j's entry c.rule + 3a + b in step with it;
 * - unit = 4^j, the has_last slot of rule j, and packed holds k + 1 for
 *   every rule before j and 1 (k = 0) for the others;
 * - part = floor(v phi_j) as the shift-add splits give it (side a's share
 *   split by t1), and left / right hold the shares of the rules before j;
 * - q_b0 (b = 1) is rule 2a's chosen q-value, q_side0 (a = 1) side 0's
 *   lerped Q.
 * Rule 2a + 1 is skipped when t1 = 0, and side a = 1 when t0 = 0: their
 * phi is 0. */
CFQL_INLINE cfql_wheels_t cfql_act_body(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1,
                                        const uint8_t *choice, uint8_t commit)
{
    const cfql_cfql_q_t *row;
    cfql_cell_t c;
    uint16_t spare = 0u;
    uint16_t q_side0 = 0u;
    uint16_t q_a;
    uint8_t epsilon = (uint8_t)((commit && (choice == NULL)) ? s->epsilon : 0u); /* act() */
    uint8_t share = (uint8_t)(s->speed & 0x7Fu); /* v, then side 0's share of it */
    uint8_t share_upper;
    uint8_t left = 0u;
    uint8_t right = 0u;
    uint8_t packed = 0x55u; /* every rule's code: k = 0 */
    uint8_t unit = 1u;
    uint8_t a = 0u;
    row = cfql_act_start(s, &c, pos0, pos1, commit);
    if (choice != NULL) {
        choice += c.rule; /* in step with row */
    }
    share_upper = cfql_scale8(share, c.t0); /* v <= 127: the shares stay 8-bit */
    share = (uint8_t)(share - share_upper);
    for (;;) {
        uint8_t part1 = cfql_scale8(share, c.t1);
        uint8_t part = (uint8_t)(share - part1);
        uint16_t q_b0 = 0u;
        uint8_t b = 0u;
        for (;;) {
            uint8_t k = cfql_choose(s, row, choice, epsilon, &spare);
            packed = cfql_pack(packed, unit, k);
            left = cfql_drive(left, part, k, (uint8_t)CFQL_ACTION_LEFT);
            right = cfql_drive(right, part, k, (uint8_t)CFQL_ACTION_RIGHT);
            q_a = row[k];
            if (b != 0u) {
                q_a = cfql_lerp(q_b0, q_a, c.t1); /* the side's Q: along input 1 */
                unit = cfql_walk(&row, &choice, unit, -3);
                break;
            }
            if (c.t1 == 0u) {
                break;
            }
            q_b0 = q_a;
            part = part1;
            unit = cfql_walk(&row, &choice, unit, 3);
            b = 1u;
        }
        if (a != 0u) {
            q_a = cfql_lerp(q_side0, q_a, c.t0); /* both sides: along input 0 */
            break;
        }
        if (c.t0 == 0u) {
            break;
        }
        q_side0 = q_a;
        share = share_upper;
        unit = cfql_walk(&row, &choice, unit, 9);
        a = 1u;
    }
    return cfql_act_end(s, commit, packed, c.sh, q_a, left, right);
}

/* act() and greedy(): cfql_act_body() with no choice array, so the
 * compiler drops the array's pointer walk from the controller's image
 * (which never links act_choice()). The same source as act_choice()'s
 * instance below, so both paths give the same result by construction. */
static cfql_wheels_t cfql_act_at(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1, uint8_t commit)
{
    return cfql_act_body(s, pos0, pos1, NULL, commit);
}

/* act_choice(): cfql_act_body() with the caller's choices, committed. */
static cfql_wheels_t cfql_act_choice_at(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1,
                                        const uint8_t *choice)
{
    return cfql_act_body(s, pos0, pos1, choice, 1u);
}

/* act() when one rule fires with phi = 1 (both inputs on flat parts of
 * their sets, most steps): that rule's action is A and its q-value Q(x, A),
 * with no lerp. The same draws (cfql_choose()) and result as
 * cfql_act_at() for one firing rule (test_cfql.c's act_choice test
 * compares the two paths), in a small function: the general one's
 * register saves cost more than this whole path on the MCU. */
#if !CFQL_PROFILE_SIZE
static cfql_wheels_t cfql_act_one(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1)
{
    const cfql_cfql_q_t *row;
    cfql_cell_t c;
    uint16_t spare = 0u;
    uint8_t speed = (uint8_t)(s->speed & 0x7Fu);
    uint8_t k;
    uint8_t sh;
    uint8_t packed;
    s->last_pos[0] = pos0;
    s->last_pos[1] = pos1;
    cfql_fuzzify_cell(&c, pos0, pos1);
    row = &s->q[0][0] + c.off;
    k = cfql_choose(s, row, NULL, s->epsilon, &spare);
    s->last_q = row[k];
    /* Every slot holds k + 1 = 1 (k = 0) but the rule's, k + 1. */
    packed = k;
    for (sh = c.sh; sh != 0u; --sh) {
        packed = (uint8_t)(packed << 2);
    }
    s->has_last = (uint8_t)(0x55u + packed);
    return cfql_spin(s, (k != (uint8_t)CFQL_ACTION_LEFT) ? speed : 0u,
                     (k != (uint8_t)CFQL_ACTION_RIGHT) ? speed : 0u);
}
#endif

/* act() at the positions of x: one firing rule through cfql_act_one(),
 * except in the size profile. */
CFQL_INLINE cfql_wheels_t cfql_act_pos(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1)
{
#if !CFQL_PROFILE_SIZE
    if ((uint8_t)((pos0 | pos1) & (CFQL_ONE - 1u)) == 0u) {
        return cfql_act_one(s, pos0, pos1);
    }
#endif
    return cfql_act_at(s, pos0, pos1, 1u);
}

cfql_wheels_t cfql_cfql_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    return cfql_act_pos(s, cfql_fuzzify_position(ir0), cfql_fuzzify_position(ir1));
}

cfql_wheels_t cfql_cfql_act_choice(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1,
                                   const uint8_t choice[CFQL_RULES])
{
    return cfql_act_choice_at(s, cfql_cfql_position(ir0), cfql_cfql_position(ir1), choice);
}

cfql_wheels_t cfql_cfql_greedy(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    /* Without commit nothing is written and nothing is drawn (ties go to
     * the lowest index), so the cast is safe. */
    return cfql_act_at((cfql_cfql_t *)s, cfql_cfql_position(ir0), cfql_cfql_position(ir1), 0u);
}

/* V(x) = sum_i phi_i max_k q[i][k] at the positions of x: the bilinear
 * interpolation of the firing rules' row maxima, side by side as in
 * cfql_act_at(). Inlined into learn(), the step's caller: its call and
 * register saves cost about 25 cycles of the 4-rule step. */
CFQL_INLINE uint16_t cfql_value_at(const cfql_cfql_t *s, uint8_t pos0, uint8_t pos1)
{
    const cfql_cfql_q_t *row;
    cfql_cell_t c;
    uint16_t side0 = 0u;
    uint8_t a = 0u;
    cfql_fuzzify_cell(&c, pos0, pos1);
    row = &s->q[0][0] + c.off;
    for (;;) {
        uint16_t v = cfql_max3_value_u16(row[0], row[1], row[2]);
        if (c.t1 != 0u) {
            v = cfql_lerp(v, cfql_max3_value_u16(row[3], row[4], row[5]), c.t1);
        }
        if (a != 0u) {
            return cfql_lerp(side0, v, c.t0);
        }
        if (c.t0 == 0u) {
            return v;
        }
        side0 = v;
        row += 9;
        a = 1u;
    }
}

uint16_t cfql_cfql_value(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    return cfql_value_at(s, cfql_cfql_position(ir0), cfql_cfql_position(ir1));
}

uint16_t cfql_cfql_last_q(const cfql_cfql_t *s)
{
    return (s->has_last == 0u) ? (uint16_t)0u : s->last_q;
}

/* Saturating q += d (increase) or q -= d in 0..CFQL_CFQL_Q_MAX: never
 * wraps. */
static void cfql_saturate(cfql_cfql_q_t *q, uint16_t d, uint8_t increase)
{
    uint16_t v = increase ? cfql_sat_add_u16(*q, d) : cfql_sat_sub_u16(*q, d);
#if CFQL_CFQL_Q_BITS < 16
    if (v > CFQL_CFQL_Q_MAX) {
        v = CFQL_CFQL_Q_MAX;
    }
#endif
    *q = (cfql_cfql_q_t)v;
}

/* reward << CFQL_Q_SHIFT in 16 bits, the reward in fixed point. For shifts
 * below 8 it is assembled from its two bytes: avr-gcc turns a shifted
 * zero-extended byte into a mul on the MCUs that have one. */
CFQL_INLINE uint16_t cfql_reward_fixed(uint8_t reward)
{
#if CFQL_Q_SHIFT < 8
    return (uint16_t)((uint16_t)(uint8_t)(reward << CFQL_Q_SHIFT) |
                      (uint16_t)((uint16_t)(reward >> (8 - CFQL_Q_SHIFT)) << 8));
#else
    return (uint16_t)((uint16_t)reward << CFQL_Q_SHIFT);
#endif
}

/* learn() at the positions of x', in four steps:
 * 1. has_last is taken and cleared; every 2-bit slot of a remembered act()
 *    is 1..3, anything else (e.g. a caller wrote has_last = 1) is treated
 *    as nothing remembered; a remembered act() counts as an update of the
 *    decay schedule (cfql_decay());
 * 2. the target r + gamma V(x'), gamma V with gamma = 1 - 2^-gamma_shift as
 *    V - (V >> g), r in fixed point; the target saturates at
 *    CFQL_CFQL_Q_MAX like every q-value, so all of the update is 16-bit
 *    (rewards of the contract are 0..2; larger ones only saturate sooner);
 * 3. the TD error e = target - Q(x, A) as (magnitude, sign), then beta;
 * 4. q[i][k_i] += beta e phi_i(x) over the cell of the remembered x (the
 *    has_last slots shifted to codes from the cell's rule j = 0): beta |e|
 *    split into the shares beta |e| phi_i side by side as in
 *    cfql_act_body() (they sum to beta |e| exactly). A share of 0 changes
 *    nothing and is skipped.
 * One function, not four force-inlined steps: with the update as a step of
 * its own, the LTO image of the fixed profile's controller grows by an
 * instruction. */
/* One decay step of the schedule (cfql_cfql_params_t): epsilon halves down
 * to its floor, alpha_shift grows up to its ceiling, the countdown restarts.
 * Only every decay_period-th update comes here; the others pay one 16-bit
 * decrement and test. */
#if CFQL_CFQL_SCHEDULE
static void cfql_decay(cfql_cfql_t *s)
{
    uint8_t lowest = (uint8_t)(s->decay_limits & 15u);
    uint8_t half = (uint8_t)(s->epsilon >> 1);
    s->decay_left = s->decay_period;
    if (s->epsilon > lowest) {
        s->epsilon = (half < lowest) ? lowest : half;
    }
    if ((uint8_t)(s->shifts & 15u) < (uint8_t)(s->decay_limits >> 4)) {
        s->shifts = (uint8_t)(s->shifts + 1u);
    }
}
#endif

/* The schedule's count of updates: every decay_period-th one decays first. */
CFQL_INLINE void cfql_decay_tick(cfql_cfql_t *s)
{
#if CFQL_CFQL_SCHEDULE
    if ((s->decay_left != 0u) && (--s->decay_left == 0u)) {
        cfql_decay(s);
    }
#else
    (void)s;
#endif
}

static void cfql_learn_at(cfql_cfql_t *s, uint8_t reward, uint8_t pos0, uint8_t pos1)
{
    cfql_cfql_q_t *row;
    cfql_cell_t c;
    uint16_t target;
    uint16_t magnitude;
    uint16_t upper;
    uint16_t share;
    uint8_t increase;
    uint8_t packed = s->has_last;
    uint8_t a;
    s->has_last = 0u; /* 1. */
    if ((uint8_t)((packed | (packed >> 1)) & 0x55u) != 0x55u) {
        return;
    }
    cfql_decay_tick(s);
    target = cfql_value_at(s, pos0, pos1); /* 2. */
    target = (uint16_t)(target - cfql_shr_u16(target, (uint8_t)(s->shifts >> 4)));
#if (65535 >> CFQL_Q_SHIFT) < 255
    if (reward > (65535u >> CFQL_Q_SHIFT)) {
        target = (uint16_t)UINT16_MAX;
    } else
#endif
    {
        target = cfql_sat_add_u16(target, cfql_reward_fixed(reward));
    }
#if CFQL_CFQL_Q_BITS < 16
    if (target > CFQL_CFQL_Q_MAX) {
        target = CFQL_CFQL_Q_MAX;
    }
#endif
    increase = (uint8_t)(target >= s->last_q); /* 3. */
    magnitude = increase ? (uint16_t)(target - s->last_q) : (uint16_t)(s->last_q - target);
    magnitude = cfql_shr_u16(magnitude, (uint8_t)(s->shifts & 15u));
    cfql_fuzzify_cell(&c, s->last_pos[0], s->last_pos[1]); /* 4. */
    for (a = c.sh; a != 0u; --a) {
        packed = (uint8_t)(packed >> 2);
    }
    row = &s->q[0][0] + c.off;
    upper = cfql_scale16(magnitude, c.t0);
    share = (uint16_t)(magnitude - upper);
    for (a = 0u;;) {
        uint16_t part1 = cfql_scale16(share, c.t1);
        uint16_t part = (uint16_t)(share - part1);
        if (part != 0u) {
            cfql_saturate(row + (uint8_t)((packed & 3u) - 1u), part, increase);
        }
        if (part1 != 0u) {
            cfql_saturate(row + (uint8_t)(3u + (uint8_t)(((packed >> 2) & 3u) - 1u)), part1,
                          increase);
        }
        if ((a != 0u) || (c.t0 == 0u)) {
            return;
        }
        share = upper;
        packed = (uint8_t)(packed >> 4);
        row += 9;
        a = 1u;
    }
}

void cfql_cfql_learn(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1)
{
    cfql_learn_at(s, reward, cfql_fuzzify_position(ir0), cfql_fuzzify_position(ir1));
}

cfql_wheels_t cfql_cfql_step(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1)
{
    uint8_t pos0 = cfql_cfql_position(ir0);
    uint8_t pos1 = cfql_cfql_position(ir1);
    /* x' of the update is x of the next action: one fuzzification. */
    cfql_learn_at(s, reward, pos0, pos1);
    return cfql_act_pos(s, pos0, pos1);
}
