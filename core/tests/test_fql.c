/* Host tests of float Fuzzy Q-learning: membership closed forms, firing,
 * the global action, a worked example pinned to numbers, exploration. */
#include "cfql/fql.h"
#include "test_util.h"

static double clamp01(double x)
{
    return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

static void test_init_rejects(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    CHECK_EQ_INT(cfql_fql_init(NULL, &p), CFQL_ERR_NULL);
    CHECK_EQ_INT(cfql_fql_init(&s, NULL), CFQL_ERR_NULL);
    p.beta = 0.0f;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_fql_default_params();
    p.gamma = NAN;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_fql_default_params();
    p.epsilon = 1.01f;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_fql_default_params();
    p.mf_near = p.mf_medium;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_fql_default_params();
    p.mf_medium = 0;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_fql_default_params();
    p.actions[2][1] = (int16_t)(-CFQL_SPEED_LIMIT - 1);
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_fql_default_params();
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_OK);
}

static void test_membership(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    unsigned ir;
    cfql_fql_init(&s, &p);
    for (ir = 0; ir <= 2000u; ++ir) {
        double m = p.mf_medium;
        double n = p.mf_near;
        double x = ir;
        float mu[3];
        double medium = (x <= m) ? x / m : clamp01((n - x) / (n - m));
        cfql_fql_membership(&s, (uint16_t)ir, mu);
        /* Closed forms of the three triangles (Fig. 6). */
        CHECK_NEAR(mu[0], clamp01(1.0 - x / m), 1e-6);
        CHECK_NEAR(mu[1], medium, 1e-6);
        CHECK_NEAR(mu[2], clamp01((x - m) / (n - m)), 1e-6);
        CHECK_NEAR(mu[0] + mu[1] + mu[2], 1.0, 1e-6);
    }
}

static void test_firing(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    unsigned a;
    unsigned b;
    cfql_fql_init(&s, &p);
    for (a = 0; a < 1100u; a += 37u) {
        for (b = 0; b < 1100u; b += 41u) {
            float phi[CFQL_RULES];
            float mu0[3];
            float mu1[3];
            double sum = 0.0;
            int firing = 0;
            int i;
            cfql_fql_firing(&s, (uint16_t)a, (uint16_t)b, phi);
            cfql_fql_membership(&s, (uint16_t)a, mu0);
            cfql_fql_membership(&s, (uint16_t)b, mu1);
            for (i = 0; i < 9; ++i) {
                /* Product t-norm over Table 1's rules. */
                CHECK_NEAR(phi[i], mu0[i / 3] * mu1[i % 3], 1e-6);
                sum += phi[i];
                firing += phi[i] > 0.0f;
            }
            CHECK_NEAR(sum, 1.0, 1e-6);
            CHECK(firing >= 1 && firing <= 4);
        }
    }
}

static void test_worked_example(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    cfql_wheels_t w;
    int rules[4] = {1, 2, 4, 5};
    int i;
    p.epsilon = 0.0f;
    /* The default breakpoints; set here so other CFQL_CFQL_MF_* options
     * leave this example unchanged. */
    p.mf_medium = 128;
    p.mf_near = 384;
    cfql_fql_init(&s, &p);
    /* ir0 = 64: far 1/2, medium 1/2; ir1 = 256: medium 1/2, near 1/2, so
     * rules 1, 2, 4, 5 fire with phi = 1/4 each. All q = 0: every rule's
     * greedy choice is "left" (lowest index), A = (-50, 50). */
    w = cfql_fql_act(&s, 64, 256);
    CHECK_EQ_INT(w.left, -50);
    CHECK_EQ_INT(w.right, 50);
    CHECK_NEAR(s.last_q, 0.0, 0.0);
    /* r = 1, V(x') = 0: e = 1, q[i][left] += 1/8 * 1 * 1/4 = 1/32. */
    cfql_fql_learn(&s, 1.0f, 0, 0);
    for (i = 0; i < 4; ++i) {
        CHECK_NEAR(s.q[rules[i]][0], 0.03125, 1e-9);
    }
    CHECK_NEAR(s.q[0][0], 0.0, 0.0);
    /* Again in x = x' = (64, 256) with r = -1: Q = V = 1/32,
     * e = -1 + 7/8 / 32 - 1/32 = -1.00390625,
     * q = 1/32 + 1/8 * e / 4 = -0.0001220703125. */
    cfql_fql_act(&s, 64, 256);
    CHECK_NEAR(s.last_q, 0.03125, 1e-9);
    CHECK_NEAR(cfql_fql_value(&s, 64, 256), 0.03125, 1e-9);
    cfql_fql_learn(&s, -1.0f, 64, 256);
    for (i = 0; i < 4; ++i) {
        CHECK_NEAR(s.q[rules[i]][0], -0.0001220703125, 1e-9);
    }
    /* Now "forward" (q = 0) wins in those rules: A = (50, 50). */
    w = cfql_fql_greedy(&s, 64, 256);
    CHECK_EQ_INT(w.left, 50);
    CHECK_EQ_INT(w.right, 50);
    /* Blended: rules 1, 2 (ir0 far side) say right, 4, 5 forward at
     * ir0 = 32 (far 3/4): A = 3/4 (50, -50) + 1/4 (50, 50) = (50, -25). */
    for (i = 0; i < 2; ++i) {
        s.q[rules[i]][2] = 1.0f;
    }
    w = cfql_fql_greedy(&s, 32, 256);
    CHECK_EQ_INT(w.left, 50);
    CHECK_EQ_INT(w.right, -25);
    /* learn() without a remembered act() is a no-op. */
    cfql_fql_learn(&s, 100.0f, 0, 0);
    CHECK_NEAR(s.q[0][0], 0.0, 0.0);
}

static void test_exploration(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    int distinct[3] = {0, 0, 0};
    int i;
    p.epsilon = 1.0f;
    p.seed = 7u;
    cfql_fql_init(&s, &p);
    /* One firing rule (ir = 0, 0) exploring every time: all 3 actions. */
    for (i = 0; i < 300; ++i) {
        cfql_wheels_t w = cfql_fql_act(&s, 0, 0);
        distinct[(w.left < 0) ? 0 : ((w.right < 0) ? 2 : 1)] = 1;
    }
    CHECK(distinct[0] && distinct[1] && distinct[2]);
    /* Greedy never moves the PRNG. */
    {
        uint32_t before = s.rng.state;
        cfql_fql_greedy(&s, 500, 10);
        CHECK_EQ_INT(s.rng.state, before);
    }
}

static void test_act_choice(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    uint8_t choice[CFQL_RULES] = {2, 2, 2, 2, 1, 1, 0, 0, 0};
    cfql_wheels_t w;
    uint32_t before;
    p.epsilon = 1.0f;
    p.mf_medium = 128;
    p.mf_near = 384;
    cfql_fql_init(&s, &p);
    before = s.rng.state;
    /* ir0 = 64 (far 1/2, medium 1/2), ir1 = 0: rules 0 (right) and 3
     * (right) fire: A = (50, -50); no PRNG draw even at epsilon 1. */
    w = cfql_fql_act_choice(&s, 64, 0, choice);
    CHECK_EQ_INT(w.left, 50);
    CHECK_EQ_INT(w.right, -50);
    CHECK_EQ_INT(s.rng.state, before);
    cfql_fql_learn(&s, 1.0f, 0, 0);
    CHECK_NEAR(s.q[0][2], 0.0625, 1e-7);
    CHECK_NEAR(s.q[3][2], 0.0625, 1e-7);
}

/* Greedy ties of a firing rule are broken at random in act(); a rule with
 * a unique maximum always takes it; greedy() keeps the lowest index. */
static void test_random_ties(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    unsigned left = 0, right = 0;
    int i;
    cfql_wheels_t w;
    p.epsilon = 0.0f;
    CHECK(cfql_fql_init(&s, &p) == CFQL_OK);
    /* ir = (0, 0): only rule 0 fires (phi = 1), so A is that rule's action. */
    for (i = 0; i < 3000; i++) {
        w = cfql_fql_act(&s, 0, 0);
        left += (w.left < w.right);
        right += (w.left > w.right);
    }
    CHECK(left > 900 && left < 1100);
    CHECK(right > 900 && right < 1100);
    w = cfql_fql_greedy(&s, 0, 0);
    CHECK_EQ_INT(w.left, p.actions[0][0]);
    s.q[0][1] = 0.25f;
    for (i = 0; i < 100; i++) {
        w = cfql_fql_act(&s, 0, 0);
        CHECK_EQ_INT(w.left, p.actions[1][0]);
        CHECK_EQ_INT(w.right, p.actions[1][1]);
    }
}

/* The decay schedule, as QL's: every decay_period-th update halves beta
 * and epsilon, not below their floors. */
static void test_schedule(void)
{
    cfql_fql_t s;
    cfql_fql_params_t p = cfql_fql_default_params();
    int i;
    p.beta = 0.5f;
    p.epsilon = 1.0f;
    p.decay_period = 2u;
    p.beta_min = 0.2f;
    p.epsilon_min = 0.0f;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_OK);
    CHECK(s.epsilon_u32 == UINT32_MAX);
    for (i = 1; i <= 6; ++i) {
        (void)cfql_fql_act(&s, 200, 300);
        cfql_fql_learn(&s, 1.0f, 200, 300);
        if (i == 2) {
            CHECK(s.p.beta == 0.25f && s.p.epsilon == 0.5f);
            CHECK(s.epsilon_u32 == 2147483648u);
        } else if (i == 4) {
            CHECK(s.p.beta == 0.2f && s.p.epsilon == 0.25f);
        }
    }
    CHECK(s.p.beta == 0.2f && s.p.epsilon == 0.125f);
    p.beta_min = 1.5f;
    CHECK_EQ_INT(cfql_fql_init(&s, &p), CFQL_ERR_PARAM);
}

int main(void)
{
    test_schedule();
    test_random_ties();
    test_act_choice();
    test_init_rejects();
    test_membership();
    test_firing();
    test_worked_example();
    test_exploration();
    CFQL_TEST_END();
}
