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

/* The active cell of an input pair. */
typedef struct {
    uint8_t off; /* Flat q offset of the cell's rule (seg0, seg1). */
    uint8_t t0;  /* Degree of input 0's upper set, 0..ONE. */
    uint8_t t1;  /* Degree of input 1's upper set, 0..ONE. */
} cfql_cell_t;

cfql_cfql_params_t cfql_cfql_default_params(void)
{
    cfql_cfql_params_t p;
    uint32_t q_init;
    p.alpha_shift = 3u;
    p.gamma_shift = 3u;
    p.epsilon = 13u;
    p.speed = 50u;
    p.seed = 1u;
    p.spin = 0u;
    /* 1 / (1 - gamma) reward units: the value of a policy that always earns
     * the shifted reward 1, i.e. FQL's q = 0 after the +1 shift. */
    q_init = (uint32_t)1u << (CFQL_Q_SHIFT + p.gamma_shift);
    p.q_init = (uint16_t)((q_init > UINT16_MAX) ? UINT16_MAX : q_init);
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
#if CFQL_CFQL_SPIN
    s->speed = (uint8_t)(p->speed | (uint8_t)(p->spin << 7));
#else
    s->speed = p->speed;
#endif
    s->shifts = (uint8_t)(p->alpha_shift | (uint8_t)(p->gamma_shift << 4));
    s->last_pos[0] = 0;
    s->last_pos[1] = 0;
    s->has_last = 0;
    return CFQL_OK;
}

uint8_t cfql_cfql_position(uint16_t ir)
{
    /* Fig. 7: the segment lengths are powers of two, so the degree is the
     * offset into the segment shifted right by a constant, exact at the
     * chosen resolution and without a division. */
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

/* Segment (0 or 1) and upper-set degree of a position. */
CFQL_INLINE uint8_t cfql_split(uint8_t pos, uint8_t *t)
{
    if (pos <= CFQL_ONE) {
        *t = pos;
        return 0u;
    }
    *t = (uint8_t)(pos - CFQL_ONE);
    return 1u;
}

void cfql_cfql_membership(uint16_t ir, uint8_t mu[3])
{
    uint8_t t;
    uint8_t seg = cfql_split(cfql_cfql_position(ir), &t);
    mu[0] = 0u;
    mu[1] = 0u;
    mu[2] = 0u;
    /* Strong partition: the two active degrees sum to ONE. */
    mu[seg] = (uint8_t)(CFQL_ONE - t);
    mu[seg + 1u] = t;
}

static cfql_cell_t cfql_cell(uint8_t pos0, uint8_t pos1)
{
    cfql_cell_t c;
    c.off = 0u;
    /* Row (3 seg0 + seg1) starts at flat offset 9 seg0 + 3 seg1. */
    if (cfql_split(pos0, &c.t0) != 0u) {
        c.off = (uint8_t)(c.off + 9u);
    }
    if (cfql_split(pos1, &c.t1) != 0u) {
        c.off = (uint8_t)(c.off + 3u);
    }
    return c;
}

/* Step from firing rule j's row to rule j + 1's: +3 (input 1's upper set)
 * after j = 0 and 2, +6 (back to input 1's lower set, one set of input 0
 * further) after j = 1: rows off, off + 3, off + 9, off + 12. */
CFQL_INLINE uint8_t cfql_next_rule(uint8_t j)
{
    return ((j & 1u) != 0u) ? 6u : 3u;
}

/* floor(d * t / ONE) for t in 0..ONE by shift-add over the D bits of t,
 * least significant first: acc = floor((acc + bit d) / 2) at each step,
 * which nests to the exact floor without needing a 17-bit intermediate.
 * The ends t = 0 and t = ONE (an input in a flat part of its sets) are
 * the common case and cost nothing. */
static uint16_t cfql_scale(uint16_t d, uint8_t t)
{
    uint16_t acc = 0u;
    uint8_t i;
    if (t == 0u) {
        return 0u;
    }
    if (t >= CFQL_ONE) {
        return d;
    }
    for (i = 0; i < CFQL_D; ++i) {
        if ((t & 1u) != 0u) {
            acc = (uint16_t)((acc >> 1) + (d >> 1) + (acc & d & 1u));
        } else {
            acc = (uint16_t)(acc >> 1);
        }
        t = (uint8_t)(t >> 1);
    }
    return acc;
}

/* a + (b - a) t / ONE without a sign: the lerp between two rules. */
static uint16_t cfql_lerp(uint16_t a, uint16_t b, uint8_t t)
{
    if (b >= a) {
        return (uint16_t)(a + cfql_scale((uint16_t)(b - a), t));
    }
    return (uint16_t)(a - cfql_scale((uint16_t)(a - b), t));
}

/* sum_j phi_j v_j for a cell: the bilinear interpolation equal to FQL's
 * weighted sum with product t-norm (lerp along input 1, then input 0). */
static uint16_t cfql_bilinear(uint16_t v0, uint16_t v1, uint16_t v2, uint16_t v3,
                              const cfql_cell_t *c)
{
    uint16_t lower;
    uint16_t upper;
    /* An input in a flat part of its sets (t = 0 or ONE) needs no lerp. */
    if (c->t1 == 0u) {
        lower = v0;
        upper = v2;
    } else if (c->t1 >= CFQL_ONE) {
        lower = v1;
        upper = v3;
    } else {
        lower = cfql_lerp(v0, v1, c->t1);
        upper = cfql_lerp(v2, v3, c->t1);
    }
    return cfql_lerp(lower, upper, c->t0);
}

/* Splits x into the 4 products x phi_j of a cell; the parts sum to x. */
static void cfql_split4(uint16_t x, const cfql_cell_t *c, uint16_t part[4])
{
    uint16_t upper = cfql_scale(x, c->t0);
    uint16_t lower = (uint16_t)(x - upper);
    part[1] = cfql_scale(lower, c->t1);
    part[0] = (uint16_t)(lower - part[1]);
    part[3] = cfql_scale(upper, c->t1);
    part[2] = (uint16_t)(upper - part[3]);
}

CFQL_INLINE uint8_t cfql_argmax(const uint16_t *row)
{
    uint8_t best = (row[1] > row[0]) ? 1u : 0u;
    return (row[2] > row[best]) ? 2u : best;
}

/* q-value of a row for a choice code (k + 1), or the row's largest for 0. */
CFQL_INLINE uint16_t cfql_pick(const uint16_t *row, uint8_t code)
{
    if (code == 0u) {
        return row[cfql_argmax(row)];
    }
    return row[code - 1u];
}

/* The global action of a cell for packed choices: rule j contributes
 * v phi_j to the left wheel unless it turns left (0, v) and to the right
 * wheel unless it turns right (v, 0) (Fig. 9). */
static cfql_wheels_t cfql_wheels(const cfql_cfql_t *s, const cfql_cell_t *c, uint8_t packed)
{
    uint16_t part[4];
    cfql_wheels_t w;
#if CFQL_CFQL_SPIN
    uint8_t spin = (uint8_t)(s->speed & 0x80u);
#else
    const uint8_t spin = 0u;
#endif
    uint8_t j;
    cfql_split4((uint8_t)(s->speed & 0x7Fu), c, part);
    w.left = 0;
    w.right = 0;
    for (j = 0; j < 4u; ++j) {
        int16_t on = (int16_t)part[j];
        /* A wheel a rule stops gets 0 (Fig. 9) or, with spin, -v phi_j
         * (Fig. 8): the blend is then 2 w - v, FQL's global action. */
        int16_t off = spin ? (int16_t)-on : (int16_t)0;
        uint8_t code = (uint8_t)(packed & 3u);
        w.left = (int16_t)(w.left + ((code != (uint8_t)(CFQL_ACTION_LEFT + 1)) ? on : off));
        w.right = (int16_t)(w.right + ((code != (uint8_t)(CFQL_ACTION_RIGHT + 1)) ? on : off));
        packed = (uint8_t)(packed >> 2);
    }
    return w;
}

/* sum_j phi_j q_j over a cell, where q_j is the q-value of rule j's
 * remembered choice (packed as in has_last) or, for packed = 0, its largest
 * q-value. One helper for V(x) and Q(x, A) keeps the flash small. */
static uint16_t cfql_cell_sum(const cfql_cfql_t *s, const cfql_cell_t *c, uint8_t packed)
{
    const uint16_t *row = &s->q[0][0] + c->off;
    uint16_t v[4];
    uint8_t j;
    for (j = 0; j < 4u; ++j) {
        v[j] = cfql_pick(row, (uint8_t)(packed & 3u));
        packed = (uint8_t)(packed >> 2);
        row += cfql_next_rule(j);
    }
    return cfql_bilinear(v[0], v[1], v[2], v[3], c);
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

/* A uniform random action 0..2: the low two bits of a fresh draw, 3
 * rejected. (Not the top bits: gcc extracts those on the ATmega328P with
 * a mul-by-4 trick, which the integer-only check rightly rejects.) */
static uint8_t cfql_random_action(uint16_t *rng)
{
    for (;;) {
        uint8_t v = (uint8_t)(cfql_cfql_rng_next(rng) & 3u);
        if (v < 3u) {
            return v;
        }
    }
}

/* Chooses the 4 rules' actions (greedy unless explore) and returns them
 * packed as k + 1, rule j in bits 2j..2j+1. */
static uint8_t cfql_choose(cfql_cfql_t *s, const cfql_cell_t *c, uint8_t explore)
{
    const uint16_t *row = &s->q[0][0] + c->off;
    uint16_t r = 0u;
    uint8_t packed = 0u;
    uint8_t j;
    for (j = 0; j < 4u; ++j) {
        uint8_t k = cfql_argmax(row);
        /* Two exploration bytes per draw (epsilon is in 1/256). */
        if (explore) {
            if ((j & 1u) == 0u) {
                r = cfql_cfql_rng_next(&s->rng);
            }
            /* A rule with phi_j = 0 may explore too: its choice has no
             * weight in A, Q(x, A) or the update, so this is FQL's
             * firing-rule exploration, without a test. */
            if ((uint8_t)r < s->epsilon) {
                k = cfql_random_action(&s->rng);
            }
            r = (uint16_t)(r >> 8);
        }
        /* Rule j's code lands in bits 2j..2j+1 after the 4 shifts. */
        packed = (uint8_t)((packed >> 2) | (uint8_t)((uint8_t)(k + 1u) << 6));
        row += cfql_next_rule(j);
    }
    return packed;
}

/* Remembers x, the choices and Q(x, A) for learn(); returns A(x). */
static cfql_wheels_t cfql_commit(cfql_cfql_t *s, const cfql_cell_t *c, uint8_t pos0,
                                 uint8_t pos1, uint8_t packed)
{
    s->last_pos[0] = pos0;
    s->last_pos[1] = pos1;
    s->has_last = packed;
    /* Q(x, A) = sum_i phi_i q[i][k_i], kept for learn() as in FQL. */
    s->last_q = cfql_cell_sum(s, c, packed);
    return cfql_wheels(s, c, packed);
}

cfql_wheels_t cfql_cfql_act(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    uint8_t pos0 = cfql_cfql_position(ir0);
    uint8_t pos1 = cfql_cfql_position(ir1);
    cfql_cell_t c = cfql_cell(pos0, pos1);
    return cfql_commit(s, &c, pos0, pos1, cfql_choose(s, &c, (uint8_t)(s->epsilon != 0u)));
}

cfql_wheels_t cfql_cfql_act_choice(cfql_cfql_t *s, uint16_t ir0, uint16_t ir1,
                                   const uint8_t choice[CFQL_RULES])
{
    uint8_t pos0 = cfql_cfql_position(ir0);
    uint8_t pos1 = cfql_cfql_position(ir1);
    cfql_cell_t c = cfql_cell(pos0, pos1);
    /* Rule index of the cell's first rule: its flat offset is 3 times it. */
    const uint8_t *k = choice + (c.off == 0u ? 0u : (c.off == 3u ? 1u : (c.off == 9u ? 3u : 4u)));
    uint8_t packed = 0u;
    uint8_t j;
    for (j = 0; j < 4u; ++j) {
        uint8_t code = (uint8_t)((k[0] < 3u ? k[0] : 0u) + 1u);
        packed = (uint8_t)((packed >> 2) | (uint8_t)(code << 6));
        k += ((j & 1u) != 0u) ? 2u : 1u;
    }
    return cfql_commit(s, &c, pos0, pos1, packed);
}

cfql_wheels_t cfql_cfql_greedy(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    cfql_cell_t c = cfql_cell(cfql_cfql_position(ir0), cfql_cfql_position(ir1));
    /* A greedy choice never touches the PRNG, so the cast is safe. */
    return cfql_wheels(s, &c, cfql_choose((cfql_cfql_t *)s, &c, 0u));
}

uint16_t cfql_cfql_value(const cfql_cfql_t *s, uint16_t ir0, uint16_t ir1)
{
    cfql_cell_t c = cfql_cell(cfql_cfql_position(ir0), cfql_cfql_position(ir1));
    /* V(x) = sum_i phi_i max_k q[i][k]. */
    return cfql_cell_sum(s, &c, 0u);
}

uint16_t cfql_cfql_last_q(const cfql_cfql_t *s)
{
    return (s->has_last == 0u) ? (uint16_t)0u : s->last_q;
}

/* Saturating q += d (increase) or q -= d: never wraps. */
CFQL_INLINE void cfql_saturate(uint16_t *q, uint16_t d, uint8_t increase)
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

void cfql_cfql_learn(cfql_cfql_t *s, uint8_t reward, uint16_t ir0, uint16_t ir1)
{
    uint16_t *row = &s->q[0][0];
    cfql_cell_t c;
    uint16_t part[4];
    uint16_t target;
    uint16_t magnitude;
    uint8_t increase;
    uint8_t packed = s->has_last;
    uint8_t n;
    /* Every 2-bit slot of a remembered act() is 1..3; anything else (e.g. a
     * caller wrote has_last = 1) is treated as nothing remembered. */
    if ((uint8_t)((packed | (packed >> 1)) & 0x55u) != 0x55u) {
        s->has_last = 0u;
        return;
    }
    /* gamma V(x') with gamma = 1 - 2^-gamma_shift is V - (V >> g). */
    target = cfql_cfql_value(s, ir0, ir1);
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
        cfql_saturate(&target, (uint16_t)((unsigned)reward << CFQL_Q_SHIFT), 1u);
    }
    /* The TD error e = target - Q(x, A) as (magnitude, sign), then beta. */
    increase = (uint8_t)(target >= s->last_q);
    magnitude = increase ? (uint16_t)(target - s->last_q) : (uint16_t)(s->last_q - target);
    magnitude = cfql_shr(magnitude, (uint8_t)(s->shifts & 15u));
    /* q[i][k_i] += beta e phi_i(x): the 4 shares of beta |e|. */
    c = cfql_cell(s->last_pos[0], s->last_pos[1]);
    cfql_split4(magnitude, &c, part);
    row += c.off;
    for (n = 0; n < 4u; ++n) {
        cfql_saturate(row + ((packed & 3u) - 1u), part[n], increase);
        packed = (uint8_t)(packed >> 2);
        row += cfql_next_rule(n);
    }
    s->has_last = 0u;
}
