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
 * with the lerp (a leaf function) as its only non-trivial callee.
 */
#include "cfql/cfql.h"

/* v shares its state byte with the spin flag (bit 7), so it is <= 127. */
#if CFQL_SPEED_LIMIT > 127
#define CFQL_CFQL_SPEED_MAX 127u
#else
#define CFQL_CFQL_SPEED_MAX CFQL_SPEED_LIMIT
#endif

#define CFQL_D CFQL_CFQL_DEGREE_BITS
#define CFQL_ONE CFQL_CFQL_DEGREE_ONE

/* The active cell of an input pair, normalised so that a degree is never
 * ONE: an input whose upper set has degree ONE is moved to the next
 * segment with degree 0. The cell's rules are then numbered j = 2a + b
 * from its first rule, a (b) = 1 for input 0's (1's) upper set, and rule j
 * fires unless a = 1 with t0 = 0 or b = 1 with t1 = 0: t0 = t1 = 0 is one
 * rule, one of them 0 two rules, none 0 four. */
typedef struct {
    uint8_t rule; /* Table 1 index of the cell's first rule, 3 seg0 + seg1. */
    uint8_t off;  /* Flat q offset of the cell's first rule, 3 rule. */
    uint8_t t0;   /* Degree of input 0's upper set, 0..ONE - 1. */
    uint8_t t1;   /* Degree of input 1's upper set, 0..ONE - 1. */
    uint8_t sh;   /* Slot of has_last (cfql/cfql.h) that holds rule j = 0. */
} cfql_cell_t;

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
    return p;
}

int cfql_cfql_init(cfql_cfql_t *s, const cfql_cfql_params_t *p)
{
    uint16_t *q;
    uint8_t i;
    if ((s == NULL) || (p == NULL)) {
        return CFQL_ERR_NULL;
    }
    if ((p->alpha_shift > 15u) || (p->gamma_shift > 15u) || (p->speed == 0u) ||
        (p->speed > CFQL_CFQL_SPEED_MAX) || (p->spin > (uint8_t)CFQL_CFQL_SPIN)) {
        return CFQL_ERR_PARAM;
    }
    q = &s->q[0][0];
    for (i = 0; i < (uint8_t)(CFQL_RULES * CFQL_ACTIONS); ++i) {
        q[i] = p->q_init;
    }
    s->rng = cfql_cfql_rng_seed(p->seed);
    s->last_q = 0u;
    s->epsilon = p->epsilon;
    /* spin is 0 when CFQL_CFQL_SPIN is 0 (checked above). */
    s->speed = (uint8_t)(p->speed | (uint8_t)(p->spin << 7));
    s->shifts = (uint8_t)(p->alpha_shift | (uint8_t)(p->gamma_shift << 4));
    s->last_pos[0] = 0;
    s->last_pos[1] = 0;
    s->has_last = 0;
    return CFQL_OK;
}

/* Fig. 7: the segment lengths are powers of two, so the degree is the
 * offset into the segment shifted right by a constant, exact at the chosen
 * resolution and without a division. */
uint8_t cfql_cfql_position(uint16_t ir)
{
    if (ir < CFQL_CFQL_MF_MEDIUM) {
        return (uint8_t)(ir >> (CFQL_CFQL_MF_MEDIUM_LOG2 - CFQL_D));
    }
    if (ir < CFQL_CFQL_MF_NEAR) {
        return (uint8_t)(CFQL_ONE +
                         ((uint16_t)(ir - CFQL_CFQL_MF_MEDIUM) >>
                          (CFQL_CFQL_MF_NEAR_SPAN_LOG2 - CFQL_D)));
    }
    return (uint8_t)(CFQL_ONE + CFQL_ONE);
}

void cfql_cfql_membership(uint16_t ir, uint8_t mu[3])
{
    uint8_t t = cfql_cfql_position(ir);
    uint8_t seg = 0u;
    if (t > CFQL_ONE) {
        seg = 1u;
        t = (uint8_t)(t - CFQL_ONE);
    }
    mu[0] = 0u;
    mu[1] = 0u;
    mu[2] = 0u;
    /* Strong partition: the two active degrees sum to ONE. */
    mu[seg] = (uint8_t)(CFQL_ONE - t);
    mu[seg + 1u] = t;
}

/* The normalised cell of two positions. has_last numbers the rules from
 * the cell whose lower sets are far/medium (seg = pos > ONE, the contract
 * in cfql/cfql.h); a normalised input sits one set higher, so its rules
 * are 2 (input 0) or 1 (input 1) slots further. The one function every
 * operation starts with, a leaf on the MCU (no register saves). */
CFQL_INLINE void cfql_cell(cfql_cell_t *c, uint8_t pos0, uint8_t pos1)
{
    uint8_t rule = 0u;
    uint8_t sh = 0u;
    uint8_t t0 = (uint8_t)(pos0 & (CFQL_ONE - 1u));
    uint8_t t1 = (uint8_t)(pos1 & (CFQL_ONE - 1u));
    /* Table 1's 3 seg0 + seg1 (seg = pos >> D is 0..2) by additions: a
     * product would be a multiplication on the MCU. */
    if (pos0 >= CFQL_ONE) {
        rule = (pos0 >= (uint8_t)(CFQL_ONE + CFQL_ONE)) ? 6u : 3u;
        if (t0 == 0u) {
            sh = 2u;
        }
    }
    if (pos1 >= CFQL_ONE) {
        rule = (uint8_t)(rule + ((pos1 >= (uint8_t)(CFQL_ONE + CFQL_ONE)) ? 2u : 1u));
        if (t1 == 0u) {
            sh = (uint8_t)(sh + 1u);
        }
    }
    c->rule = rule;
    c->off = (uint8_t)(rule + rule + rule);
    c->t0 = t0;
    c->t1 = t1;
    c->sh = sh;
}

/* One step of the shift-add below for a bit of t (bit != 0 when set):
 * floor((acc + bit d) / 2) = acc/2 + bit (d/2 + (acc and d both odd)). */
CFQL_INLINE uint16_t cfql_scale_bit(uint16_t acc, uint16_t half, uint8_t odd, uint8_t bit)
{
    uint8_t carry = (uint8_t)((uint8_t)acc & odd);
    acc = (uint16_t)(acc >> 1);
    if (bit != 0u) {
        acc = (uint16_t)(acc + half + carry);
    }
    return acc;
}

/* a + (b - a) t / ONE without a sign, for t in 0..ONE - 1: the lerp
 * between two rules. t = 0 (an input on a flat part of its sets, the
 * common case) costs no shift-add. The product floor(|b - a| t / ONE) is a
 * shift-add over the D bits of t, least significant first: acc =
 * floor((acc + bit d) / 2) at each step, which nests to the exact floor
 * without a 17-bit intermediate. One leaf function for every lerp of the
 * learner: on the MCU it needs no register saves, and one copy of the loop
 * keeps the flash small. */
static uint16_t cfql_lerp(uint16_t a, uint16_t b, uint8_t t)
{
    uint16_t d;
    uint16_t acc = 0u;
    uint16_t half;
    uint8_t odd;
    uint8_t up = (uint8_t)(b >= a);
    if (t == 0u) {
        return a;
    }
    d = up ? (uint16_t)(b - a) : (uint16_t)(a - b);
    half = (uint16_t)(d >> 1);
    odd = (uint8_t)(d & 1u);
    /* Unrolled (the count is the constant D, and avr-gcc 5 has no unroll
     * pragma): a loop counter and a run-time shift of t would cost as
     * much as the shift-add itself. */
    acc = cfql_scale_bit(acc, half, odd, (uint8_t)(t & 1u));
#if CFQL_D > 1
    acc = cfql_scale_bit(acc, half, odd, (uint8_t)(t & 2u));
#endif
#if CFQL_D > 2
    acc = cfql_scale_bit(acc, half, odd, (uint8_t)(t & 4u));
#endif
#if CFQL_D > 3
    acc = cfql_scale_bit(acc, half, odd, (uint8_t)(t & 8u));
#endif
#if CFQL_D > 4
    acc = cfql_scale_bit(acc, half, odd, (uint8_t)(t & 16u));
#endif
#if CFQL_D > 5
    acc = cfql_scale_bit(acc, half, odd, (uint8_t)(t & 32u));
#endif
    return up ? (uint16_t)(a + acc) : (uint16_t)(a - acc);
}

/* floor(x t / ONE) for an 8-bit x <= 127 and t in 0..ONE - 1: the
 * wheels' shares of v. Here acc + x never exceeds 8 bits, so each step of
 * the shift-add is simply acc = (acc + bit x) / 2, half the work of
 * cfql_lerp()'s 16-bit step, with the same (exact floor) result. */
static uint8_t cfql_scale8(uint8_t x, uint8_t t)
{
    uint8_t acc = 0u;
    if (t == 0u) {
        return 0u;
    }
    acc = (uint8_t)((uint8_t)(((t & 1u) != 0u) ? x : 0u) >> 1);
#if CFQL_D > 1
    acc = (uint8_t)((uint8_t)(acc + (((t & 2u) != 0u) ? x : 0u)) >> 1);
#endif
#if CFQL_D > 2
    acc = (uint8_t)((uint8_t)(acc + (((t & 4u) != 0u) ? x : 0u)) >> 1);
#endif
#if CFQL_D > 3
    acc = (uint8_t)((uint8_t)(acc + (((t & 8u) != 0u) ? x : 0u)) >> 1);
#endif
#if CFQL_D > 4
    acc = (uint8_t)((uint8_t)(acc + (((t & 16u) != 0u) ? x : 0u)) >> 1);
#endif
#if CFQL_D > 5
    acc = (uint8_t)((uint8_t)(acc + (((t & 32u) != 0u) ? x : 0u)) >> 1);
#endif
    return acc;
}

/* One pass over a row: its first maximal action, and in *ties the set of
 * actions (bit k for action k) that reach the maximum. */
CFQL_INLINE uint8_t cfql_best(const uint16_t *row, uint8_t *ties)
{
    uint8_t k = 0u;
    uint8_t set = 1u;
    if (row[1] > row[0]) {
        k = 1u;
        set = 2u;
    } else if (row[1] == row[0]) {
        set = 3u;
    }
    if (row[2] > row[k]) {
        k = 2u;
        set = 4u;
    } else if (row[2] == row[k]) {
        set = (uint8_t)(set | 4u);
    }
    *ties = set;
    return k;
}

uint16_t cfql_cfql_rng_seed(uint32_t seed)
{
    uint16_t x = (uint16_t)(seed ^ (seed >> 16));
    /* Zero is the one fixed point of xorshift. */
    return (x == 0u) ? (uint16_t)0xACE1u : x;
}

uint16_t cfql_cfql_rng_next(uint16_t *state)
{
    /* 16-bit xorshift with the full-period triple (7, 9, 8): on an 8-bit
     * MCU the 9 and 8 are byte moves plus one bit shift. */
    uint16_t x = *state;
    x ^= (uint16_t)(x << 7);
    x ^= (uint16_t)(x >> 9);
    x ^= (uint16_t)(x << 8);
    *state = x;
    return x;
}

uint8_t cfql_cfql_rng_pick(uint16_t *state, uint8_t set)
{
    /* Rejection sampling on the low two bits of fresh draws: every value
     * 0..3 is equally likely, so the accepted ones are uniform over set.
     * (Not the top bits: gcc extracts those on the ATmega328P with a
     * mul-by-4 trick, which the integer-only check rightly rejects.) */
    for (;;) {
        uint8_t k = (uint8_t)(cfql_cfql_rng_next(state) & 3u);
        if (((uint8_t)(set >> k) & 1u) != 0u) {
            return k;
        }
    }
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
 * Otherwise the greedy choice is the first maximal action, or with explore
 * (epsilon > 0) and CFQL_CFQL_RANDOM_TIES one drawn uniformly among tied
 * maxima; the rule explores (uniform over all 3) when its exploration byte
 * is below epsilon. Bytes come two per xorshift16 draw, in rule order
 * (*spare says whether *r holds an unused one). */
CFQL_INLINE uint8_t cfql_choose(cfql_cfql_t *s, const uint16_t *row, const uint8_t *choice,
                                uint8_t explore, uint16_t *r, uint8_t *spare)
{
    uint8_t ties;
    uint8_t k;
    if (choice != NULL) {
        return (*choice < 3u) ? *choice : 0u;
    }
    k = cfql_best(row, &ties);
    if (explore) {
        *r = (*spare == 0u) ? cfql_cfql_rng_next(&s->rng) : (uint16_t)(*r >> 8);
        *spare = (uint8_t)(*spare ^ 1u);
#if !CFQL_CFQL_RANDOM_TIES
        ties = 1u;
#endif
        if ((uint8_t)*r < s->epsilon) {
            ties = 7u;
        }
        /* More than one candidate: draw among them. */
        if ((ties & (uint8_t)(ties - 1u)) != 0u) {
            k = cfql_cfql_rng_pick(&s->rng, ties);
        }
    }
    return k;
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
 * callee: every call and register save costs cycles on the MCU. */
CFQL_INLINE cfql_wheels_t cfql_act_body(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1,
                                        const uint8_t *choice, uint8_t commit)
{
    const uint16_t *row;
    cfql_cell_t c;
    uint16_t r = 0u;
    uint16_t q_side0 = 0u;
    uint16_t q_a;
    uint8_t explore = (uint8_t)(commit && (choice == NULL) && (s->epsilon != 0u));
    uint8_t speed = (uint8_t)(s->speed & 0x7Fu);
    uint8_t share_upper;
    uint8_t share;
    uint8_t left = 0u;
    uint8_t right = 0u;
    uint8_t spare = 0u;
    /* Code k + 1 of rule j in bits 2j..2j+1; rules that do not fire keep
     * the code of k = 0. */
    uint8_t packed = 0x55u;
    uint8_t unit = 1u;
    uint8_t a = 0u;
    if (commit) {
        s->last_pos[0] = pos0;
        s->last_pos[1] = pos1;
    }
    cfql_cell(&c, pos0, pos1);
    row = &s->q[0][0] + c.off;
    /* choice walks the cell's rules in step with row. */
    if (choice != NULL) {
        choice += c.rule;
    }
    /* The parts are at most v <= 127, so the shares and sums stay 8-bit. */
    share_upper = cfql_scale8(speed, c.t0);
    share = (uint8_t)(speed - share_upper);
    for (;;) {
        uint8_t part1 = cfql_scale8(share, c.t1);
        uint8_t part = (uint8_t)(share - part1);
        uint16_t q_b0 = 0u;
        uint8_t b = 0u;
        for (;;) {
            uint8_t k = cfql_choose(s, row, choice, explore, &r, &spare);
            /* k << 2j without a variable shift: add the slot's unit k times. */
            if (k != 0u) {
                packed = (uint8_t)(packed + unit);
                if (k == 2u) {
                    packed = (uint8_t)(packed + unit);
                }
            }
            if (k != (uint8_t)CFQL_ACTION_LEFT) {
                left = (uint8_t)(left + part);
            }
            if (k != (uint8_t)CFQL_ACTION_RIGHT) {
                right = (uint8_t)(right + part);
            }
            q_a = row[k];
            if (b != 0u) {
                /* The side's Q: lerp along input 1. */
                q_a = cfql_lerp(q_b0, q_a, c.t1);
                row -= 3;
                if (choice != NULL) {
                    choice -= 1;
                }
                unit = (uint8_t)(unit >> 2);
                break;
            }
            if (c.t1 == 0u) {
                break;
            }
            q_b0 = q_a;
            part = part1;
            row += 3;
            if (choice != NULL) {
                choice += 1;
            }
            unit = (uint8_t)(unit << 2);
            b = 1u;
        }
        if (a != 0u) {
            /* Both sides: lerp along input 0. */
            q_a = cfql_lerp(q_side0, q_a, c.t0);
            break;
        }
        if (c.t0 == 0u) {
            break;
        }
        q_side0 = q_a;
        share = share_upper;
        row += 9;
        if (choice != NULL) {
            choice += 3;
        }
        unit = (uint8_t)(unit << 4);
        a = 1u;
    }
    if (commit) {
        uint8_t sh;
        /* has_last numbers slots from the far/medium cell: the rules below
         * the cell's first rule do not fire and get the code of k = 0. */
        for (sh = c.sh; sh != 0u; --sh) {
            packed = (uint8_t)((uint8_t)(packed << 2) | 1u);
        }
        s->has_last = packed;
        s->last_q = q_a;
    }
    return cfql_spin(s, left, right);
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
static cfql_wheels_t cfql_act_one(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1)
{
    const uint16_t *row;
    cfql_cell_t c;
    uint16_t r = 0u;
    uint8_t spare = 0u;
    uint8_t speed = (uint8_t)(s->speed & 0x7Fu);
    uint8_t k;
    uint8_t sh;
    uint8_t packed;
    s->last_pos[0] = pos0;
    s->last_pos[1] = pos1;
    cfql_cell(&c, pos0, pos1);
    row = &s->q[0][0] + c.off;
    k = cfql_choose(s, row, NULL, (uint8_t)(s->epsilon != 0u), &r, &spare);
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

/* act() at the positions of x. */
CFQL_INLINE cfql_wheels_t cfql_act_pos(cfql_cfql_t *s, uint8_t pos0, uint8_t pos1)
{
    if ((uint8_t)((pos0 | pos1) & (CFQL_ONE - 1u)) == 0u) {
        return cfql_act_one(s, pos0, pos1);
    }
    return cfql_act_at(s, pos0, pos1, 1u);
}

cfql_wheels_t cfql_cfql_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    return cfql_act_pos(s, cfql_cfql_position(ir0), cfql_cfql_position(ir1));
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
 * cfql_act_at(). */
static uint16_t cfql_value_at(const cfql_cfql_t *s, uint8_t pos0, uint8_t pos1)
{
    const uint16_t *row;
    cfql_cell_t c;
    uint16_t side0 = 0u;
    uint8_t ties;
    uint8_t a = 0u;
    cfql_cell(&c, pos0, pos1);
    row = &s->q[0][0] + c.off;
    for (;;) {
        uint16_t v = row[cfql_best(row, &ties)];
        if (c.t1 != 0u) {
            v = cfql_lerp(v, row[3u + cfql_best(row + 3, &ties)], c.t1);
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

/* Saturating q += d (increase) or q -= d: never wraps. */
static void cfql_saturate(uint16_t *q, uint16_t d, uint8_t increase)
{
    if (increase) {
        uint16_t room = (uint16_t)(UINT16_MAX - *q);
        *q = (d > room) ? (uint16_t)UINT16_MAX : (uint16_t)(*q + d);
    } else {
        *q = (*q < d) ? (uint16_t)0u : (uint16_t)(*q - d);
    }
}

/* x >> n for a run-time n, as a loop of one-bit shifts. */
static uint16_t cfql_shr(uint16_t x, uint8_t n)
{
    for (; n != 0u; --n) {
        x = (uint16_t)(x >> 1);
    }
    return x;
}

/* learn() at the positions of x'. */
static void cfql_learn_at(cfql_cfql_t *s, uint8_t reward, uint8_t pos0, uint8_t pos1)
{
    uint16_t *row;
    cfql_cell_t c;
    uint16_t target;
    uint16_t magnitude;
    uint16_t upper;
    uint16_t share;
    uint8_t increase;
    uint8_t packed = s->has_last;
    uint8_t a;
    s->has_last = 0u;
    /* Every 2-bit slot of a remembered act() is 1..3; anything else (e.g. a
     * caller wrote has_last = 1) is treated as nothing remembered. */
    if ((uint8_t)((packed | (packed >> 1)) & 0x55u) != 0x55u) {
        return;
    }
    /* gamma V(x') with gamma = 1 - 2^-gamma_shift is V - (V >> g). */
    target = cfql_value_at(s, pos0, pos1);
    target = (uint16_t)(target - cfql_shr(target, (uint8_t)(s->shifts >> 4)));
    /* + r in fixed point; the target saturates at UINT16_MAX like every
     * q-value, so all of the update is 16-bit (rewards of the contract are
     * 0..2; larger ones only saturate sooner). */
#if (65535 >> CFQL_Q_SHIFT) < 255
    if (reward > (65535u >> CFQL_Q_SHIFT)) {
        target = (uint16_t)UINT16_MAX;
    } else
#endif
    {
        cfql_saturate(&target, (uint16_t)((uint16_t)reward << CFQL_Q_SHIFT), 1u);
    }
    /* The TD error e = target - Q(x, A) as (magnitude, sign), then beta. */
    increase = (uint8_t)(target >= s->last_q);
    magnitude = increase ? (uint16_t)(target - s->last_q) : (uint16_t)(s->last_q - target);
    magnitude = cfql_shr(magnitude, (uint8_t)(s->shifts & 15u));
    /* q[i][k_i] += beta e phi_i(x) over the cell of the remembered x: beta
     * |e| split into the shares beta |e| phi_i side by side as in
     * cfql_act_at() (they sum to beta |e| exactly). A share of 0 changes
     * nothing and is skipped. */
    cfql_cell(&c, s->last_pos[0], s->last_pos[1]);
    /* has_last slots -> codes from the cell's rule j = 0. */
    for (a = c.sh; a != 0u; --a) {
        packed = (uint8_t)(packed >> 2);
    }
    row = &s->q[0][0] + c.off;
    upper = cfql_lerp(0u, magnitude, c.t0);
    share = (uint16_t)(magnitude - upper);
    for (a = 0u;;) {
        uint16_t part1 = cfql_lerp(0u, share, c.t1);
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
    cfql_learn_at(s, reward, cfql_cfql_position(ir0), cfql_cfql_position(ir1));
}

cfql_wheels_t cfql_cfql_step(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1)
{
    uint8_t pos0 = cfql_cfql_position(ir0);
    uint8_t pos1 = cfql_cfql_position(ir1);
    /* x' of the update is x of the next action: one fuzzification. */
    cfql_learn_at(s, reward, pos0, pos1);
    return cfql_act_pos(s, pos0, pos1);
}
