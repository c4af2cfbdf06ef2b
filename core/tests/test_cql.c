/* Host tests of compact integer Q-learning: worked example, saturation. */
#include "cfql/cql.h"
#include "test_util.h"

static void test_init_rejects(void)
{
    cfql_cql_t s;
    cfql_cql_params_t p = cfql_cql_default_params(0, 1);
    CHECK_EQ_INT(cfql_cql_init(NULL, &p), CFQL_ERR_NULL);
    CHECK_EQ_INT(cfql_cql_init(&s, NULL), CFQL_ERR_NULL);
    p.alpha_shift = 16;
    CHECK_EQ_INT(cfql_cql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cql_default_params(0, 1);
    p.gamma_shift = 16;
    CHECK_EQ_INT(cfql_cql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cql_default_params(2, 1);
    CHECK_EQ_INT(cfql_cql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cql_default_params(0, 1);
    CHECK_EQ_INT(cfql_cql_init(&s, &p), CFQL_OK);
}

static void test_worked_example(void)
{
    cfql_cql_t s;
    cfql_cql_params_t p = cfql_cql_default_params(100, 500);
    const uint32_t one = 1u << CFQL_Q_SHIFT;
    uint32_t q;
    uint32_t target;
    p.epsilon = 0;
    CHECK_EQ_INT(cfql_cql_init(&s, &p), CFQL_OK);
    /* q_init = 2 / (1 - 7/8) reward units (clamped to the uint16 range). */
    CHECK_EQ_INT(s.q[4][2], ((2u * one) << 3) > 65535u ? 65535u : ((2u * one) << 3));
    CHECK_EQ_INT(cfql_cql_state(&s, 101, 501), 5);
    /* Eq. (1) with alpha 1/4, gamma 7/8, reward 4, next state 0. */
    cfql_cql_update(&s, 0, 1, 4, 0);
    q = (2u * one) << 3;
    target = (4u * one) + q - (q >> 3);
    q += (target - q) >> 2;
    CHECK_EQ_INT(s.q[0][1], q);
#if CFQL_Q_SHIFT == 10
    CHECK_EQ_INT(s.q[0][1], 16896);
#endif
    cfql_cql_update(&s, 0, 1, 4, 0);
    target = (4u * one) + q - (q >> 3);
    q += (target - q) >> 2;
    CHECK_EQ_INT(s.q[0][1], q);
#if CFQL_Q_SHIFT == 10
    CHECK_EQ_INT(s.q[0][1], 17392);
#endif
    /* act() is greedy at epsilon 0 and remembers (s, a); learn() applies
     * the negative TD error of reward 0. */
    CHECK_EQ_INT(cfql_cql_act(&s, 0, 0), 1);
    cfql_cql_learn(&s, 0, 600, 600);
    target = 0u + ((2u * one) << 3) - (((2u * one) << 3) >> 3);
    q -= (q - target) >> 2;
    CHECK_EQ_INT(s.q[0][1], q);
    CHECK_EQ_INT(s.has_last, 0);
    /* No-op without a remembered act(); out-of-range transitions ignored. */
    cfql_cql_learn(&s, 4, 0, 0);
    cfql_cql_update(&s, 9, 0, 4, 0);
    cfql_cql_update(&s, 0, 3, 4, 0);
    CHECK_EQ_INT(s.q[0][1], q);
}

static void test_saturation(void)
{
    cfql_cql_t s;
    cfql_cql_params_t p = cfql_cql_default_params(100, 500);
    cfql_rng_t rng;
    int i;
    /* Largest rewards at alpha = 1, gamma = 1 - 2^-15: never wraps. */
    p.alpha_shift = 0;
    p.gamma_shift = 15;
    p.q_init = 65000u;
    cfql_cql_init(&s, &p);
    for (i = 0; i < 100; ++i) {
        cfql_cql_update(&s, 0, 0, 255, 0);
        CHECK_EQ_INT(s.q[0][0], 65535u);
    }
    /* Reward 0, gamma 0, alpha 1: drops to 0 and stays (no wrap below). */
    p.gamma_shift = 0;
    p.q_init = 65535u;
    cfql_cql_init(&s, &p);
    for (i = 0; i < 10; ++i) {
        cfql_cql_update(&s, 1, 2, 0, 1);
        CHECK_EQ_INT(s.q[1][2], 0);
    }
    /* Adversarial random transitions: the change always has the sign of
     * the TD error and the size |e| >> alpha, clamped to the range. */
    cfql_rng_seed(&rng, 99u);
    for (i = 0; i < 200000; ++i) {
        uint8_t st = (uint8_t)(cfql_rng_next(&rng) % 9u);
        uint8_t a = (uint8_t)(cfql_rng_next(&rng) % 3u);
        uint8_t nx = (uint8_t)(cfql_rng_next(&rng) % 9u);
        uint8_t r = (uint8_t)cfql_rng_next(&rng);
        long long before;
        long long best;
        long long target;
        long long expect;
        if ((i & 1023) == 0) {
            p.alpha_shift = (uint8_t)(cfql_rng_next(&rng) & 15u);
            p.gamma_shift = (uint8_t)(cfql_rng_next(&rng) & 15u);
            p.q_init = (uint16_t)cfql_rng_next(&rng);
            cfql_cql_init(&s, &p);
        }
        before = s.q[st][a];
        best = s.q[nx][cfql_cql_greedy(&s, nx)];
        target = ((long long)r << CFQL_Q_SHIFT) + best - (best >> p.gamma_shift);
        if (target >= before) {
            expect = before + ((target - before) >> p.alpha_shift);
        } else {
            expect = before - ((before - target) >> p.alpha_shift);
        }
        expect = expect > 65535 ? 65535 : (expect < 0 ? 0 : expect);
        cfql_cql_update(&s, st, a, r, nx);
        CHECK_EQ_INT(s.q[st][a], expect);
    }
}

static void test_exploration(void)
{
    cfql_cql_t s;
    cfql_cql_params_t p = cfql_cql_default_params(100, 500);
    unsigned counts[3] = {0, 0, 0};
    uint16_t state;
    int i;
    p.epsilon = 255;
    cfql_cql_init(&s, &p);
    for (i = 0; i < 3000; ++i) {
        ++counts[cfql_cql_act(&s, 0, 0)];
    }
    for (i = 0; i < 3; ++i) {
        CHECK(counts[i] > 850u && counts[i] < 1150u);
    }
    p.epsilon = 0;
    cfql_cql_init(&s, &p);
    s.q[3][2] = 60000u;
    state = s.rng;
    for (i = 0; i < 100; ++i) {
        CHECK_EQ_INT(cfql_cql_act(&s, 200, 0), 2);
    }
    /* Greedy (epsilon 0) never draws. */
    CHECK_EQ_INT(s.rng, state);
}

/* With epsilon > 0, ties between maximal q-values are broken uniformly at
 * random, not towards the lowest index (always "left" in an untried
 * state); epsilon 0 keeps the deterministic greedy(). */
static void test_random_ties(void)
{
    cfql_cql_params_t p = cfql_cql_default_params(100, 300);
    cfql_cql_t s;
    unsigned counts[3] = {0u, 0u, 0u};
    int i;
    p.epsilon = 1;
    cfql_cql_init(&s, &p);
    for (i = 0; i < 3000; ++i) {
        ++counts[cfql_cql_act(&s, 0, 0)];
    }
    /* 1000 +- 5 sigma each. */
    for (i = 0; i < 3; ++i) {
        CHECK(counts[i] > 871u && counts[i] < 1129u);
    }
    /* Two tied maxima: only those two (bar exploration), about half each. */
    s.q[0][0] = 100u;
    counts[0] = counts[1] = counts[2] = 0u;
    for (i = 0; i < 3000; ++i) {
        ++counts[cfql_cql_act(&s, 0, 0)];
    }
    CHECK(counts[0] < 40u);
    CHECK(counts[1] > 1260u && counts[1] < 1640u);
    CHECK(counts[2] > 1260u && counts[2] < 1640u);
    /* greedy() and epsilon 0: the lowest index. */
    CHECK_EQ_INT(cfql_cql_greedy(&s, 0), 1);
    p.epsilon = 0;
    cfql_cql_init(&s, &p);
    for (i = 0; i < 100; ++i) {
        CHECK_EQ_INT(cfql_cql_act(&s, 0, 0), 0);
    }
}

int main(void)
{
    test_random_ties();
    test_init_rejects();
    test_worked_example();
    test_saturation();
    test_exploration();
    CFQL_TEST_END();
}
