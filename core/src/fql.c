/*
 * fql.c - Fuzzy Q-learning (Jouffe 1998; Glorennec), float, zero-order TSK
 * with the 9 rules of Table 1. Only the firing rules (at most 4, strong
 * partition) are evaluated; see cfql/fql.h.
 */
#include "cfql/fql.h"
#include "cfql/cfql.h" /* CFQL_CFQL_MF_MEDIUM / _NEAR: the shared breakpoints. */
#include "float_ops.h"

cfql_fql_params_t cfql_fql_default_params(void)
{
    cfql_fql_params_t p;
    p.beta = 0.125f;
    p.gamma = 0.875f;
    p.epsilon = 0.05f;
    p.mf_medium = (uint16_t)CFQL_CFQL_MF_MEDIUM;
    p.mf_near = (uint16_t)CFQL_CFQL_MF_NEAR;
    /* Fig. 8: turn left, go forward, turn right (in place). */
    p.actions[CFQL_ACTION_LEFT][0] = -CFQL_FQL_SPEED_DEFAULT;
    p.actions[CFQL_ACTION_LEFT][1] = CFQL_FQL_SPEED_DEFAULT;
    p.actions[CFQL_ACTION_FORWARD][0] = CFQL_FQL_SPEED_DEFAULT;
    p.actions[CFQL_ACTION_FORWARD][1] = CFQL_FQL_SPEED_DEFAULT;
    p.actions[CFQL_ACTION_RIGHT][0] = CFQL_FQL_SPEED_DEFAULT;
    p.actions[CFQL_ACTION_RIGHT][1] = -CFQL_FQL_SPEED_DEFAULT;
    p.seed = 1u;
    p.decay_period = 0u;
    p.epsilon_min = 0.0f;
    p.beta_min = 0.0f;
    return p;
}

int cfql_fql_init(cfql_fql_t *s, const cfql_fql_params_t *p)
{
    uint8_t i;
    uint8_t k;
    if ((s == NULL) || (p == NULL)) {
        return CFQL_ERR_NULL;
    }
    /* The negated comparisons also reject NaN. */
    if (!(p->beta > 0.0f && p->beta <= 1.0f) || !(p->gamma >= 0.0f && p->gamma < 1.0f) ||
        !(p->epsilon >= 0.0f && p->epsilon <= 1.0f) || (p->mf_medium == 0u) ||
        (p->mf_near <= p->mf_medium) || !(p->epsilon_min >= 0.0f && p->epsilon_min <= 1.0f) ||
        !(p->beta_min >= 0.0f && p->beta_min <= 1.0f)) {
        return CFQL_ERR_PARAM;
    }
    for (k = 0; k < CFQL_ACTIONS; ++k) {
        for (i = 0; i < 2u; ++i) {
            if ((p->actions[k][i] > CFQL_SPEED_LIMIT) || (p->actions[k][i] < -CFQL_SPEED_LIMIT)) {
                return CFQL_ERR_PARAM;
            }
        }
    }
    for (i = 0; i < CFQL_RULES; ++i) {
        for (k = 0; k < CFQL_ACTIONS; ++k) {
            s->q[i][k] = 0.0f;
        }
        s->last_phi[i] = 0.0f;
        s->last_choice[i] = 0;
    }
    s->p = *p;
    s->epsilon_u32 = cfql_probability_u32(p->epsilon);
    cfql_rng_seed(&s->rng, p->seed);
    s->last_q = 0.0f;
    s->has_last = 0;
    s->decay_left = p->decay_period;
    return CFQL_OK;
}

/* Segment of one input: lower set index (0 = far/medium, 1 = medium/near) and
 * the degree of the upper set; the lower set has 1 - that (strong partition,
 * Fig. 6). */
static uint8_t cfql_fql_segment(const cfql_fql_t *s, uint16_t ir, float *upper)
{
    float m = (float)s->p.mf_medium;
    float n = (float)s->p.mf_near;
    if (ir < s->p.mf_medium) {
        *upper = (float)ir / m;
        return 0u;
    }
    if (ir < s->p.mf_near) {
        *upper = ((float)ir - m) / (n - m);
        return 1u;
    }
    *upper = 1.0f;
    return 1u;
}

void cfql_fql_membership(const cfql_fql_t *s, uint16_t ir, float mu[3])
{
    float upper;
    uint8_t seg = cfql_fql_segment(s, ir, &upper);
    mu[0] = 0.0f;
    mu[1] = 0.0f;
    mu[2] = 0.0f;
    mu[seg] = 1.0f - upper;
    mu[seg + 1u] = upper;
}

void cfql_fql_firing(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1, float phi[CFQL_RULES])
{
    float u0;
    float u1;
    uint8_t seg0 = cfql_fql_segment(s, ir0, &u0);
    uint8_t seg1 = cfql_fql_segment(s, ir1, &u1);
    uint8_t base = (uint8_t)((seg0 * 3u) + seg1);
    uint8_t i;
    for (i = 0; i < CFQL_RULES; ++i) {
        phi[i] = 0.0f;
    }
    /* Product t-norm over the 4 rules of the active cell only (the other 5
     * have a zero factor). The products already sum to 1, so phi = alpha. */
    phi[base] = (1.0f - u0) * (1.0f - u1);
    phi[base + 1u] = (1.0f - u0) * u1;
    phi[base + 3u] = u0 * (1.0f - u1);
    phi[base + 4u] = u0 * u1;
}

static uint8_t cfql_fql_argmax(const float q[CFQL_ACTIONS])
{
    uint8_t best = 0;
    if (q[1] > q[best]) {
        best = 1;
    }
    if (q[2] > q[best]) {
        best = 2;
    }
    return best;
}

/* The greedy action of one rule with ties broken uniformly at random (one
 * more draw only when there is a tie: the top bit between two maxima,
 * cfql_rng_action() among three). Without it, every untrained rule would
 * choose "turn left", the lowest index, and the learner could lock into
 * that action before comparing the others (docs/controller.md). */
static uint8_t cfql_fql_argmax_random(const float q[CFQL_ACTIONS], cfql_rng_t *rng)
{
    uint8_t best = cfql_fql_argmax(q);
    uint8_t ties[CFQL_ACTIONS];
    uint8_t n = 0u;
    uint8_t k;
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

/* Rounds half away from zero (no <math.h> in the core). */
static int16_t cfql_fql_round(float x)
{
    return (int16_t)((x >= 0.0f) ? (x + 0.5f) : (x - 0.5f));
}

/* A(x) = sum_i phi_i a[k_i] over the rules with phi_i > 0. */
static cfql_wheels_t cfql_fql_global_action(const cfql_fql_t *s, const float phi[CFQL_RULES],
                                            const uint8_t choice[CFQL_RULES])
{
    float left = 0.0f;
    float right = 0.0f;
    cfql_wheels_t w;
    uint8_t i;
    for (i = 0; i < CFQL_RULES; ++i) {
        if (phi[i] > 0.0f) {
            left += phi[i] * (float)s->p.actions[choice[i]][0];
            right += phi[i] * (float)s->p.actions[choice[i]][1];
        }
    }
    w.left = cfql_fql_round(left);
    w.right = cfql_fql_round(right);
    return w;
}

/* Remembers the choices and Q(x, A) = sum_i phi_i q[i][k_i] (phi already in
 * last_phi); returns A(x). */
static cfql_wheels_t cfql_fql_commit(cfql_fql_t *s)
{
    float qa = 0.0f;
    uint8_t i;
    for (i = 0; i < CFQL_RULES; ++i) {
        if (s->last_phi[i] > 0.0f) {
            qa += s->last_phi[i] * s->q[i][s->last_choice[i]];
        }
    }
    s->last_q = qa;
    s->has_last = 1;
    return cfql_fql_global_action(s, s->last_phi, s->last_choice);
}

cfql_wheels_t cfql_fql_act(cfql_fql_t *s, uint16_t ir0, uint16_t ir1)
{
    uint8_t i;
    cfql_fql_firing(s, ir0, ir1, s->last_phi);
    for (i = 0; i < CFQL_RULES; ++i) {
        uint8_t k = cfql_fql_argmax(s->q[i]);
        /* Per-rule epsilon-greedy (Jouffe 1998), firing rules only; a firing
         * rule that does not explore breaks greedy ties at random. */
        if (s->last_phi[i] > 0.0f) {
            if (cfql_rng_next(&s->rng) < s->epsilon_u32) {
                k = cfql_rng_action(&s->rng);
            } else {
                k = cfql_fql_argmax_random(s->q[i], &s->rng);
            }
        }
        s->last_choice[i] = k;
    }
    return cfql_fql_commit(s);
}

cfql_wheels_t cfql_fql_act_choice(cfql_fql_t *s, uint16_t ir0, uint16_t ir1,
                                  const uint8_t choice[CFQL_RULES])
{
    uint8_t i;
    cfql_fql_firing(s, ir0, ir1, s->last_phi);
    for (i = 0; i < CFQL_RULES; ++i) {
        s->last_choice[i] = (choice[i] < CFQL_ACTIONS) ? choice[i] : 0u;
    }
    return cfql_fql_commit(s);
}

cfql_wheels_t cfql_fql_greedy(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1)
{
    float phi[CFQL_RULES];
    uint8_t choice[CFQL_RULES];
    uint8_t i;
    cfql_fql_firing(s, ir0, ir1, phi);
    for (i = 0; i < CFQL_RULES; ++i) {
        choice[i] = cfql_fql_argmax(s->q[i]);
    }
    return cfql_fql_global_action(s, phi, choice);
}

float cfql_fql_value(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1)
{
    float phi[CFQL_RULES];
    float v = 0.0f;
    uint8_t i;
    cfql_fql_firing(s, ir0, ir1, phi);
    for (i = 0; i < CFQL_RULES; ++i) {
        if (phi[i] > 0.0f) {
            v += phi[i] * s->q[i][cfql_fql_argmax(s->q[i])];
        }
    }
    return v;
}

/* One decay step of the schedule (cfql_fql_params_t). */
static void cfql_fql_decay(cfql_fql_t *s)
{
    s->decay_left = s->p.decay_period;
    s->p.beta = cfql_halve_floor(s->p.beta, s->p.beta_min);
    s->p.epsilon = cfql_halve_floor(s->p.epsilon, s->p.epsilon_min);
    s->epsilon_u32 = cfql_probability_u32(s->p.epsilon);
}

void cfql_fql_learn(cfql_fql_t *s, float reward, uint16_t ir0, uint16_t ir1)
{
    float td_error;
    uint8_t i;
    if (!s->has_last) {
        return;
    }
    if ((s->decay_left != 0u) && (--s->decay_left == 0u)) {
        cfql_fql_decay(s);
    }
    /* e = r + gamma V(x') - Q(x, A); q[i][k_i] += beta e phi_i(x). */
    td_error = reward + (s->p.gamma * cfql_fql_value(s, ir0, ir1)) - s->last_q;
    for (i = 0; i < CFQL_RULES; ++i) {
        if (s->last_phi[i] > 0.0f) {
            s->q[i][s->last_choice[i]] += s->p.beta * td_error * s->last_phi[i];
        }
    }
    s->has_last = 0;
}
