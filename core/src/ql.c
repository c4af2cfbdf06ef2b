/*
 * ql.c - tabular Q-learning, paper eq. (1), float, epsilon-greedy.
 */
#include "cfql/ql.h"
#include "float_ops.h"

cfql_ql_params_t cfql_ql_default_params(uint16_t low, uint16_t high)
{
    cfql_ql_params_t p;
    p.alpha = 0.25f;
    p.gamma = 0.875f;
    p.epsilon = 0.05f;
    p.low = low;
    p.high = high;
    p.seed = 1u;
    p.decay_period = 0u;
    p.epsilon_min = 0.0f;
    p.alpha_min = 0.0f;
    return p;
}

int cfql_ql_init(cfql_ql_t *s, const cfql_ql_params_t *p)
{
    uint8_t i;
    uint8_t k;
    if ((s == NULL) || (p == NULL)) {
        return CFQL_ERR_NULL;
    }
    /* The negated comparisons also reject NaN. */
    if (!(p->alpha > 0.0f && p->alpha <= 1.0f) || !(p->gamma >= 0.0f && p->gamma < 1.0f) ||
        !(p->epsilon >= 0.0f && p->epsilon <= 1.0f) || (p->low > p->high) ||
        !(p->epsilon_min >= 0.0f && p->epsilon_min <= 1.0f) ||
        !(p->alpha_min >= 0.0f && p->alpha_min <= 1.0f)) {
        return CFQL_ERR_PARAM;
    }
    for (i = 0; i < CFQL_STATES; ++i) {
        for (k = 0; k < CFQL_ACTIONS; ++k) {
            s->q[i][k] = 0.0f;
        }
    }
    s->p = *p;
    s->epsilon_u32 = cfql_probability_u32(p->epsilon);
    cfql_rng_seed(&s->rng, p->seed);
    s->last_state = 0;
    s->last_action = 0;
    s->has_last = 0;
    s->decay_left = p->decay_period;
    return CFQL_OK;
}

/* Level 0 (far / dark), 1 or 2 (near / bright) of one input. */
static uint8_t cfql_ql_level(uint16_t v, uint16_t low, uint16_t high)
{
    if (v <= low) {
        return 0u;
    }
    return (v > high) ? 2u : 1u;
}

uint8_t cfql_ql_state(const cfql_ql_t *s, uint16_t in0, uint16_t in1)
{
    uint8_t l0 = cfql_ql_level(in0, s->p.low, s->p.high);
    /* Table 1 order: 3 * level(in0) + level(in1). */
    return (uint8_t)((l0 + l0 + l0) + cfql_ql_level(in1, s->p.low, s->p.high));
}

uint8_t cfql_ql_greedy(const cfql_ql_t *s, uint8_t state)
{
    const float *q = s->q[state];
    uint8_t best = 0;
    if (q[1] > q[best]) {
        best = 1;
    }
    if (q[2] > q[best]) {
        best = 2;
    }
    return best;
}

/* A greedy action with ties broken uniformly at random: with all q-values
 * equal (an unvisited state), a lowest-index rule would always pick "turn
 * left" and a learner could lock into that one action before it had ever
 * compared the others (docs/controller.md, "Avoid mode"). One extra draw is
 * made only when there is a tie: its top bit picks between two maxima,
 * cfql_rng_action() among three. */
static uint8_t cfql_ql_greedy_random(const float q[CFQL_ACTIONS], cfql_rng_t *rng)
{
    uint8_t best = 0u;
    uint8_t ties[CFQL_ACTIONS];
    uint8_t n = 0u;
    uint8_t k;
    for (k = 1u; k < CFQL_ACTIONS; k++) {
        if (q[k] > q[best]) {
            best = k;
        }
    }
    for (k = 0u; k < CFQL_ACTIONS; k++) {
        if (!(q[k] < q[best])) {
            ties[n++] = k;
        }
    }
    if (n == 2u) {
        return ties[cfql_rng_next(rng) >> 31];
    }
    if (n == 3u) {
        return cfql_rng_action(rng);
    }
    return best;
}

uint8_t cfql_ql_act(cfql_ql_t *s, uint16_t in0, uint16_t in1)
{
    uint8_t state = cfql_ql_state(s, in0, in1);
    uint8_t action;
    if (cfql_rng_next(&s->rng) < s->epsilon_u32) {
        action = cfql_rng_action(&s->rng);
    } else {
        action = cfql_ql_greedy_random(s->q[state], &s->rng);
    }
    s->last_state = state;
    s->last_action = action;
    s->has_last = 1;
    return action;
}

void cfql_ql_update(cfql_ql_t *s, uint8_t state, uint8_t action, float reward,
                    uint8_t next_state)
{
    float *q;
    float best_next;
    if ((state >= CFQL_STATES) || (action >= CFQL_ACTIONS) || (next_state >= CFQL_STATES)) {
        return;
    }
    q = &s->q[state][action];
    best_next = s->q[next_state][cfql_ql_greedy(s, next_state)];
    /* Eq. (1): Q(s,a) += alpha (r + gamma max_a' Q(s',a') - Q(s,a)). */
    *q += s->p.alpha * (reward + s->p.gamma * best_next - *q);
}

void cfql_ql_learn(cfql_ql_t *s, float reward, uint16_t in0, uint16_t in1)
{
    if (!s->has_last) {
        return;
    }
    if ((s->decay_left != 0u) && (--s->decay_left == 0u)) {
        s->decay_left = s->p.decay_period;
        s->p.alpha = cfql_halve_floor(s->p.alpha, s->p.alpha_min);
        s->p.epsilon = cfql_halve_floor(s->p.epsilon, s->p.epsilon_min);
        s->epsilon_u32 = cfql_probability_u32(s->p.epsilon);
    }
    cfql_ql_update(s, s->last_state, s->last_action, reward, cfql_ql_state(s, in0, in1));
    s->has_last = 0;
}
