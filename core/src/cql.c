/*
 * cql.c - compact integer Q-learning (after Asadpour & Siegwart): eq. (1)
 * with unsigned fixed-point q-values, shifts for alpha and gamma, the TD
 * error as (magnitude, sign) and saturation at 0 and UINT16_MAX. The q table
 * is addressed through a flat pointer with offsets built by additions,
 * because q[state][a] with a run-time state makes gcc multiply by 3.
 */
#include "cfql/cql.h"

cfql_cql_params_t cfql_cql_default_params(uint16_t low, uint16_t high)
{
    cfql_cql_params_t p;
    uint32_t q_init;
    p.alpha_shift = 2u;
    p.gamma_shift = 3u;
    p.epsilon = 13u;
    p.low = low;
    p.high = high;
    p.seed = 1u;
    /* Rewards are shifted by +2, so float QL's q = 0 maps to 2 / (1 - gamma). */
    q_init = (uint32_t)2u << (CFQL_Q_SHIFT + p.gamma_shift);
    p.q_init = (uint16_t)((q_init > UINT16_MAX) ? UINT16_MAX : q_init);
    return p;
}

int cfql_cql_init(cfql_cql_t *s, const cfql_cql_params_t *p)
{
    uint16_t *q;
    uint8_t i;
    if ((s == NULL) || (p == NULL)) {
        return CFQL_ERR_NULL;
    }
    if ((p->alpha_shift > 15u) || (p->gamma_shift > 15u) || (p->low > p->high)) {
        return CFQL_ERR_PARAM;
    }
    q = &s->q[0][0];
    for (i = 0; i < (uint8_t)(CFQL_STATES * CFQL_ACTIONS); ++i) {
        q[i] = p->q_init;
    }
    s->rng = cfql_cfql_rng_seed(p->seed);
    s->low = p->low;
    s->high = p->high;
    s->epsilon = p->epsilon;
    s->shifts = (uint8_t)(p->alpha_shift | (uint8_t)(p->gamma_shift << 4));
    s->last_state = 0u;
    s->last_action = 0u;
    s->has_last = 0u;
    return CFQL_OK;
}

static uint8_t cfql_cql_level(uint16_t v, uint16_t low, uint16_t high)
{
    if (v <= low) {
        return 0u;
    }
    return (v > high) ? 2u : 1u;
}

uint8_t cfql_cql_state(const cfql_cql_t *s, uint16_t in0, uint16_t in1)
{
    uint8_t l0 = cfql_cql_level(in0, s->low, s->high);
    /* Table 1 order: 3 level(in0) + level(in1), by additions. */
    return (uint8_t)((uint8_t)(l0 + l0 + l0) + cfql_cql_level(in1, s->low, s->high));
}

/* Byte offset of a state's row (3 state uint16 values), by conditional
 * additions of 6, 12, 24 and 48 for the bits of state: written as a
 * product (or as an element offset the compiler scales to bytes), gcc emits
 * a __mulhi3 call on the ATtiny85 and a mul instruction on the ATmega328P. */
static uint8_t cfql_cql_offset(uint8_t state)
{
    uint8_t off = 0u;
    if ((state & 1u) != 0u) {
        off = (uint8_t)(off + 6u);
    }
    if ((state & 2u) != 0u) {
        off = (uint8_t)(off + 12u);
    }
    if ((state & 4u) != 0u) {
        off = (uint8_t)(off + 24u);
    }
    if ((state & 8u) != 0u) {
        off = (uint8_t)(off + 48u);
    }
    return off;
}

/* The first q-value of a state's row. */
static const uint16_t *cfql_cql_row(const cfql_cql_t *s, uint8_t state)
{
    return (const uint16_t *)(const void *)((const uint8_t *)&s->q[0][0] +
                                            cfql_cql_offset(state));
}

/* The first maximal action of a row and, in *ties, the set of maximal
 * actions (bit k for action k). */
static uint8_t cfql_cql_best(const uint16_t *row, uint8_t *ties)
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

uint8_t cfql_cql_greedy(const cfql_cql_t *s, uint8_t state)
{
    uint8_t ties;
    return cfql_cql_best(cfql_cql_row(s, state), &ties);
}

uint8_t cfql_cql_act(cfql_cql_t *s, uint16_t in0, uint16_t in1)
{
    uint8_t state = cfql_cql_state(s, in0, in1);
    uint8_t ties;
    uint8_t action = cfql_cql_best(cfql_cql_row(s, state), &ties);
    /* Epsilon-greedy: the low byte of one xorshift16 draw against
     * epsilon / 256; exploring draws among all 3 actions. With epsilon > 0
     * a greedy choice among tied maxima is drawn among them too, not the
     * lowest index (which would always turn left in an untried state).
     * epsilon = 0 is the deterministic greedy policy, equal to greedy(). */
    if (s->epsilon != 0u) {
        if ((uint8_t)cfql_cfql_rng_next(&s->rng) < s->epsilon) {
            ties = 7u;
        }
        if ((ties & (uint8_t)(ties - 1u)) != 0u) {
            action = cfql_cfql_rng_pick(&s->rng, ties);
        }
    }
    s->last_state = state;
    s->last_action = action;
    s->has_last = 1u;
    return action;
}

static uint32_t cfql_cql_shr32(uint32_t x, uint8_t n)
{
    /* A run-time shift count as a loop of one-bit shifts. */
    while (n != 0u) {
        x >>= 1;
        --n;
    }
    return x;
}

void cfql_cql_update(cfql_cql_t *s, uint8_t state, uint8_t action, uint8_t reward,
                     uint8_t next_state)
{
    const uint16_t *next;
    uint16_t *q;
    uint16_t best;
    uint32_t target;
    uint32_t magnitude;
    uint8_t ties;
    if ((state >= CFQL_STATES) || (action >= CFQL_ACTIONS) || (next_state >= CFQL_STATES)) {
        return;
    }
    next = cfql_cql_row(s, next_state);
    best = next[cfql_cql_best(next, &ties)];
    q = (uint16_t *)(void *)((uint8_t *)&s->q[0][0] + cfql_cql_offset(state)) + action;
    /* Eq. (1) with gamma max Q' = best - (best >> gamma_shift). */
    target = ((uint32_t)reward << CFQL_Q_SHIFT) + best -
             cfql_cql_shr32(best, (uint8_t)(s->shifts >> 4));
    if (target >= *q) {
        magnitude = cfql_cql_shr32(target - *q, (uint8_t)(s->shifts & 15u));
        *q = (magnitude > (uint32_t)(UINT16_MAX - *q)) ? (uint16_t)UINT16_MAX
                                                        : (uint16_t)(*q + magnitude);
    } else {
        magnitude = cfql_cql_shr32(*q - target, (uint8_t)(s->shifts & 15u));
        *q = (magnitude > *q) ? (uint16_t)0u : (uint16_t)(*q - magnitude);
    }
}

void cfql_cql_learn(cfql_cql_t *s, uint8_t reward, uint16_t in0, uint16_t in1)
{
    if (!s->has_last) {
        return;
    }
    cfql_cql_update(s, s->last_state, s->last_action, reward, cfql_cql_state(s, in0, in1));
    s->has_last = 0u;
}
