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
    cfql_rng_seed(&s->rng, p->seed);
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

/* Flat offset 3 state of a row, by conditional additions of 3, 6, 12, 24
 * for the bits of state: written as state + state + state, gcc turns it into
 * a multiplication by 6 bytes, i.e. a __mulhi3 call on the ATtiny85. */
static uint8_t cfql_cql_offset(uint8_t state)
{
    uint8_t off = 0u;
    if ((state & 1u) != 0u) {
        off = (uint8_t)(off + 3u);
    }
    if ((state & 2u) != 0u) {
        off = (uint8_t)(off + 6u);
    }
    if ((state & 4u) != 0u) {
        off = (uint8_t)(off + 12u);
    }
    if ((state & 8u) != 0u) {
        off = (uint8_t)(off + 24u);
    }
    return off;
}

/* The first q-value of a state's row. */
static const uint16_t *cfql_cql_row(const cfql_cql_t *s, uint8_t state)
{
    return &s->q[0][0] + cfql_cql_offset(state);
}

uint8_t cfql_cql_greedy(const cfql_cql_t *s, uint8_t state)
{
    const uint16_t *row = cfql_cql_row(s, state);
    uint8_t best = 0u;
    if (row[1] > row[best]) {
        best = 1u;
    }
    if (row[2] > row[best]) {
        best = 2u;
    }
    return best;
}

uint8_t cfql_cql_act(cfql_cql_t *s, uint16_t in0, uint16_t in1)
{
    uint8_t state = cfql_cql_state(s, in0, in1);
    uint8_t action;
    /* Epsilon-greedy: the low byte of one draw against epsilon / 256. */
    if ((s->epsilon != 0u) && ((uint8_t)cfql_rng_next(&s->rng) < s->epsilon)) {
        action = cfql_rng_action(&s->rng);
    } else {
        action = cfql_cql_greedy(s, state);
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
    if ((state >= CFQL_STATES) || (action >= CFQL_ACTIONS) || (next_state >= CFQL_STATES)) {
        return;
    }
    next = cfql_cql_row(s, next_state);
    best = next[cfql_cql_greedy(s, next_state)];
    q = &s->q[0][0] + (uint8_t)(cfql_cql_offset(state) + action);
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
