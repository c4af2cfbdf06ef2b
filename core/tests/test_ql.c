/* Host tests of float tabular Q-learning (paper eq. 1). */
#include "cfql/ql.h"
#include "test_util.h"

static void test_init_rejects(void)
{
    cfql_ql_t s;
    cfql_ql_params_t p = cfql_ql_default_params(100, 500);
    CHECK_EQ_INT(cfql_ql_init(NULL, &p), CFQL_ERR_NULL);
    CHECK_EQ_INT(cfql_ql_init(&s, NULL), CFQL_ERR_NULL);
    p.alpha = 0.0f;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p.alpha = 1.5f;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p.alpha = NAN;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_ql_default_params(100, 500);
    p.gamma = 1.0f;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_ql_default_params(100, 500);
    p.epsilon = -0.1f;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_ql_default_params(500, 100);
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_ql_default_params(100, 500);
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_OK);
}

static void test_state(void)
{
    cfql_ql_t s;
    cfql_ql_params_t p = cfql_ql_default_params(100, 500);
    cfql_ql_init(&s, &p);
    /* Level 0 at <= low, 2 above high, Table 1 order. */
    CHECK_EQ_INT(cfql_ql_state(&s, 100, 100), 0);
    CHECK_EQ_INT(cfql_ql_state(&s, 100, 101), 1);
    CHECK_EQ_INT(cfql_ql_state(&s, 100, 501), 2);
    CHECK_EQ_INT(cfql_ql_state(&s, 101, 0), 3);
    CHECK_EQ_INT(cfql_ql_state(&s, 500, 500), 4);
    CHECK_EQ_INT(cfql_ql_state(&s, 501, 0), 6);
    CHECK_EQ_INT(cfql_ql_state(&s, 65535u, 65535u), 8);
}

static void test_worked_example(void)
{
    cfql_ql_t s;
    cfql_ql_params_t p = cfql_ql_default_params(100, 500);
    p.epsilon = 0.0f;
    cfql_ql_init(&s, &p);
    /* Eq. (1) with alpha 1/4, gamma 7/8 from zeros: 1/4, then
     * 1/4 + 1/4 (1 + 7/8 * 1/4 - 1/4) = 0.4921875. */
    cfql_ql_update(&s, 0, 1, 1.0f, 0);
    CHECK_NEAR(s.q[0][1], 0.25, 1e-7);
    cfql_ql_update(&s, 0, 1, 1.0f, 0);
    CHECK_NEAR(s.q[0][1], 0.4921875, 1e-7);
    CHECK_EQ_INT(cfql_ql_greedy(&s, 0), 1);
    /* Ties go to the lowest index. */
    CHECK_EQ_INT(cfql_ql_greedy(&s, 5), 0);
    /* act/learn: greedy, the remembered pair is updated once. */
    CHECK_EQ_INT(cfql_ql_act(&s, 0, 0), 1);
    CHECK_EQ_INT(s.has_last, 1);
    cfql_ql_learn(&s, -1.0f, 600, 600);
    CHECK_EQ_INT(s.has_last, 0);
    CHECK_NEAR(s.q[0][1], 0.4921875 + 0.25 * (-1.0 - 0.4921875), 1e-6);
    /* Out-of-range transitions are ignored; learn without act is a no-op. */
    cfql_ql_update(&s, 9, 0, 1.0f, 0);
    cfql_ql_learn(&s, 5.0f, 0, 0);
    CHECK_NEAR(s.q[0][1], 0.4921875 + 0.25 * (-1.0 - 0.4921875), 1e-6);
}

static void test_exploration(void)
{
    cfql_ql_t s;
    cfql_ql_params_t p = cfql_ql_default_params(100, 500);
    unsigned counts[3] = {0, 0, 0};
    int explored = 0;
    int i;
    p.epsilon = 1.0f;
    cfql_ql_init(&s, &p);
    s.q[0][2] = 1.0f;
    for (i = 0; i < 3000; ++i) {
        ++counts[cfql_ql_act(&s, 0, 0)];
    }
    /* Always exploring: every action about a third of the time. */
    for (i = 0; i < 3; ++i) {
        CHECK(counts[i] > 850u && counts[i] < 1150u);
    }
    p.epsilon = 0.1f;
    cfql_ql_init(&s, &p);
    s.q[0][2] = 1.0f;
    for (i = 0; i < 10000; ++i) {
        explored += cfql_ql_act(&s, 0, 0) != 2u;
    }
    /* Non-greedy share is epsilon * 2/3 = 6.7 %. */
    CHECK(explored > 550 && explored < 800);
    p.epsilon = 0.0f;
    cfql_ql_init(&s, &p);
    s.q[0][2] = 1.0f;
    for (i = 0; i < 1000; ++i) {
        CHECK_EQ_INT(cfql_ql_act(&s, 0, 0), 2);
    }
}

/* Greedy ties in act() are broken uniformly at random (about 1/3 each among
 * three equal q-values, 1/2 each among two), never towards an action that
 * is not a maximum; greedy() keeps the lowest index. */
static void test_random_ties(void)
{
    cfql_ql_t s;
    cfql_ql_params_t p = cfql_ql_default_params(100, 300);
    unsigned count[3] = {0, 0, 0};
    int i;
    p.epsilon = 0.0f;
    CHECK(cfql_ql_init(&s, &p) == CFQL_OK);
    for (i = 0; i < 3000; i++) {
        count[cfql_ql_act(&s, 0, 0)]++;
    }
    for (i = 0; i < 3; i++) {
        CHECK(count[i] > 900 && count[i] < 1100);
    }
    CHECK_EQ_INT(cfql_ql_greedy(&s, 0), 0);
    s.q[0][0] = -1.0f;
    count[0] = count[1] = count[2] = 0;
    for (i = 0; i < 2000; i++) {
        count[cfql_ql_act(&s, 0, 0)]++;
    }
    CHECK_EQ_INT(count[0], 0);
    CHECK(count[1] > 900 && count[1] < 1100);
    s.q[0][2] = 0.5f;
    for (i = 0; i < 100; i++) {
        CHECK_EQ_INT(cfql_ql_act(&s, 0, 0), 2);
    }
}

/* The decay schedule: every decay_period-th update halves alpha and
 * epsilon, not below their floors; act() and update() do not count. */
static void test_schedule(void)
{
    cfql_ql_t s;
    cfql_ql_params_t p = cfql_ql_default_params(100, 500);
    int i;
    p.alpha = 0.5f;
    p.epsilon = 0.4f;
    p.decay_period = 3u;
    p.alpha_min = 0.1f;
    p.epsilon_min = 0.06f;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_OK);
    for (i = 1; i <= 12; ++i) {
        cfql_ql_update(&s, 0, 0, 1.0f, 0); /* Not a schedule update. */
        (void)cfql_ql_act(&s, 0, 0);
        cfql_ql_learn(&s, 1.0f, 0, 0);
        if (i == 2) {
            CHECK(s.p.alpha == 0.5f && s.p.epsilon == 0.4f);
        } else if (i == 3) {
            CHECK(s.p.alpha == 0.25f && s.p.epsilon == 0.2f);
            CHECK(s.epsilon_u32 == (uint32_t)(0.2f * 4294967296.0f));
        } else if (i == 6) {
            CHECK(s.p.alpha == 0.125f && s.p.epsilon == 0.1f);
        } else if (i == 9) {
            CHECK(s.p.alpha == 0.1f && s.p.epsilon == 0.06f); /* The floors. */
        }
    }
    CHECK(s.p.alpha == 0.1f && s.p.epsilon == 0.06f);
    cfql_ql_learn(&s, 1.0f, 0, 0); /* Nothing remembered: no update, no count. */
    CHECK_EQ_INT((int)s.decay_left, 3);
    p.alpha_min = -0.1f;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
    p.alpha_min = 0.0f;
    p.epsilon_min = NAN;
    CHECK_EQ_INT(cfql_ql_init(&s, &p), CFQL_ERR_PARAM);
}

int main(void)
{
    test_schedule();
    test_random_ties();
    test_init_rejects();
    test_state();
    test_worked_example();
    test_exploration();
    CFQL_TEST_END();
}
