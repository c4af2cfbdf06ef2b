/* Host tests of Compact FQL: integer membership closed forms (Fig. 7), the
 * shift-add interpolation against exact arithmetic, a worked example, the
 * saturating update under adversarial rewards, exploration, init. */
#include <string.h>

#include "cfql/cfql.h"
#include "test_util.h"

#define ONE ((long long)CFQL_CFQL_DEGREE_ONE)
#define M ((long long)CFQL_CFQL_MF_MEDIUM)
#define N ((long long)CFQL_CFQL_MF_NEAR)
/* Inputs over the whole membership axis and a little beyond, so every rule
 * is visited whatever the breakpoint options. */
#define SPAN ((unsigned)(CFQL_CFQL_MF_NEAR + (CFQL_CFQL_MF_NEAR >> 2)))

static void test_init_rejects(void)
{
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    CHECK_EQ_INT(cfql_cfql_init(NULL, &p), CFQL_ERR_NULL);
    CHECK_EQ_INT(cfql_cfql_init(&s, NULL), CFQL_ERR_NULL);
    p.alpha_shift = 16;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cfql_default_params();
    p.gamma_shift = 200;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cfql_default_params();
    p.speed = 0;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cfql_default_params();
    p.speed = (uint8_t)(CFQL_SPEED_LIMIT + 1);
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
    p = cfql_cfql_default_params();
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_OK);
    CHECK_EQ_INT(s.has_last, 0);
    CHECK_EQ_INT(s.q[8][2], p.q_init);
}

static void test_membership(void)
{
    long long ir;
    uint8_t last = 0;
    for (ir = 0; ir <= 65535; ++ir) {
        uint8_t mu[3];
        uint8_t pos = cfql_cfql_position((uint16_t)ir);
        /* Closed forms: floor(ONE x / M) etc.; exact integers (Fig. 7). */
        long long medium_up = (ir < M) ? (ir * ONE) / M : ONE;
        long long near = (ir < M) ? 0 : ((ir < N) ? ((ir - M) * ONE) / (N - M) : ONE);
        cfql_cfql_membership((uint16_t)ir, mu);
        CHECK_EQ_INT(mu[0], (ir < M) ? ONE - medium_up : 0);
        CHECK_EQ_INT(mu[1], (ir < M) ? medium_up : ONE - near);
        CHECK_EQ_INT(mu[2], near);
        CHECK_EQ_INT(mu[0] + mu[1] + mu[2], ONE);
        CHECK(pos >= last);
        CHECK(pos <= 2 * ONE);
        last = pos;
    }
    CHECK_EQ_INT(cfql_cfql_position(0), 0);
    CHECK_EQ_INT(cfql_cfql_position((uint16_t)M), ONE);
    CHECK_EQ_INT(cfql_cfql_position((uint16_t)N), 2 * ONE);
}

/* Exact degrees of the cell rules for the reference computations. */
static void exact_weights(uint16_t ir0, uint16_t ir1, long long w[9])
{
    uint8_t mu0[3];
    uint8_t mu1[3];
    int i;
    cfql_cfql_membership(ir0, mu0);
    cfql_cfql_membership(ir1, mu1);
    for (i = 0; i < 9; ++i) {
        w[i] = (long long)mu0[i / 3] * mu1[i % 3];
    }
}

static void test_interpolation_exactness(void)
{
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    cfql_rng_t rng;
    double worst_v = 0.0;
    double worst_w = 0.0;
    int n;
    p.epsilon = 0;
    cfql_cfql_init(&s, &p);
    cfql_rng_seed(&rng, 5u);
    for (n = 0; n < 20000; ++n) {
        uint16_t ir0 = (uint16_t)(cfql_rng_next(&rng) % 600u);
        uint16_t ir1 = (uint16_t)(cfql_rng_next(&rng) % 600u);
        long long w[9];
        double v_exact = 0.0;
        double left_exact = 0.0;
        double right_exact = 0.0;
        cfql_wheels_t wh;
        int i;
        int k;
        for (i = 0; i < 9; ++i) {
            for (k = 0; k < 3; ++k) {
                s.q[i][k] = (cfql_cfql_q_t)cfql_rng_next(&rng);
            }
        }
        exact_weights(ir0, ir1, w);
        for (i = 0; i < 9; ++i) {
            int best = 0;
            for (k = 1; k < 3; ++k) {
                if (s.q[i][k] > s.q[i][best]) {
                    best = k;
                }
            }
            v_exact += (double)w[i] * s.q[i][best];
            /* Fig. 9 actions: left (0, v), forward (v, v), right (v, 0). */
            left_exact += (best != 0) ? (double)w[i] * p.speed : 0.0;
            right_exact += (best != 2) ? (double)w[i] * p.speed : 0.0;
        }
        v_exact /= (double)(ONE * ONE);
        left_exact /= (double)(ONE * ONE);
        right_exact /= (double)(ONE * ONE);
        /* Three floored lerps: within 2 LSB of sum_i phi_i max_k q. */
        CHECK_NEAR(cfql_cfql_value(&s, ir0, ir1), v_exact, 2.0);
        wh = cfql_cfql_greedy(&s, ir0, ir1);
        CHECK_NEAR(wh.left, left_exact, 2.0);
        CHECK_NEAR(wh.right, right_exact, 2.0);
        if (fabs(cfql_cfql_value(&s, ir0, ir1) - v_exact) > worst_v) {
            worst_v = fabs(cfql_cfql_value(&s, ir0, ir1) - v_exact);
        }
        if (fabs(wh.left - left_exact) > worst_w) {
            worst_w = fabs(wh.left - left_exact);
        }
    }
    printf("worst |V - exact| = %.3f LSB, worst |left - exact| = %.3f units\n", worst_v,
           worst_w);
}

static void test_worked_example(void)
{
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    cfql_wheels_t w;
    p.epsilon = 0;
    cfql_cfql_init(&s, &p);
    /* Default q_init is 1 / (1 - 7/8) reward units. */
    CHECK_EQ_INT(p.q_init, 8u << CFQL_Q_SHIFT);
    w = cfql_cfql_act(&s, 0, 0);
    /* One rule fires (far, far); all q equal so it turns left: (0, v). */
    CHECK_EQ_INT(w.left, 0);
    CHECK_EQ_INT(w.right, p.speed);
#if CFQL_CFQL_DEGREE_BITS == 4 && CFQL_CFQL_MF_MEDIUM_LOG2 == 7 && \
    CFQL_CFQL_MF_NEAR_SPAN_LOG2 == 8 && CFQL_Q_SHIFT == 10
    int rules[4] = {1, 2, 4, 5};
    int i;
    cfql_cfql_init(&s, &p);
    /* ir0 = 64: far 8/16, medium 8/16; ir1 = 256: medium 8/16, near 8/16.
     * Rules 1, 2, 4, 5 fire with phi = 1/4; all turn left: (0, 50). */
    CHECK_EQ_INT(cfql_cfql_position(64), 8);
    CHECK_EQ_INT(cfql_cfql_position(256), 24);
    w = cfql_cfql_act(&s, 64, 256);
    CHECK_EQ_INT(w.left, 0);
    CHECK_EQ_INT(w.right, 50);
    CHECK_EQ_INT(cfql_cfql_last_q(&s), 8192);
    /* r = 2 in x' = (0, 0): target = 2048 + 8192 - 1024 = 9216,
     * beta |e| = 1024 >> 3 = 128, 32 per rule: exactly FQL's 1/32 of a
     * reward unit (test_fql.c) in fixed point. */
    cfql_cfql_learn(&s, 2, 0, 0);
    for (i = 0; i < 4; ++i) {
        CHECK_EQ_INT(s.q[rules[i]][0], 8224);
    }
    CHECK_EQ_INT(s.q[0][0], 8192);
    CHECK_EQ_INT(s.has_last, 0);
    /* A has_last with an empty slot is forgotten, not applied. */
    s.has_last = 1u;
    cfql_cfql_learn(&s, 2, 0, 0);
    CHECK_EQ_INT(s.has_last, 0);
    CHECK_EQ_INT(s.q[1][0], 8224);
    /* r = 0 in x' = x: target = 8224 - 1028 = 7196, beta |e| = 1028 >> 3 =
     * 128, back to 8192 (FQL: 8192 - 0.125). */
    cfql_cfql_act(&s, 64, 256);
    CHECK_EQ_INT(cfql_cfql_value(&s, 64, 256), 8224);
    cfql_cfql_learn(&s, 0, 64, 256);
    for (i = 0; i < 4; ++i) {
        CHECK_EQ_INT(s.q[rules[i]][0], 8192);
    }
    /* Rules 1, 2 turn right, 4, 5 go forward at ir0 = 32 (far 12/16):
     * left = 50, right = 3/4 * 0 + 1/4 * 50 = 12.5, floored parts give 12. */
    for (i = 0; i < 4; ++i) {
        s.q[rules[i]][(i < 2) ? 2 : 1] = 9000;
    }
    w = cfql_cfql_greedy(&s, 32, 256);
    CHECK_EQ_INT(w.left, 50);
    CHECK_EQ_INT(w.right, 12);
#endif
}

static void test_saturation(void)
{
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    cfql_rng_t rng;
    int n;
    /* Top: q = CFQL_CFQL_Q_MAX everywhere, reward 255, alpha 1, gamma ~1. */
    p.alpha_shift = 0;
    p.gamma_shift = 15;
    p.q_init = CFQL_CFQL_Q_MAX;
    cfql_cfql_init(&s, &p);
    for (n = 0; n < 1000; ++n) {
        cfql_cfql_act(&s, (uint16_t)(n * 7 % SPAN), (uint16_t)(n * 13 % SPAN));
        cfql_cfql_learn(&s, 255, (uint16_t)(n * 3 % SPAN), 5);
    }
    for (n = 0; n < 27; ++n) {
        CHECK_EQ_INT((&s.q[0][0])[n], CFQL_CFQL_Q_MAX);
    }
    /* Bottom: reward 0 and gamma 0 drive q to 0, never below. */
    p.gamma_shift = 0;
    cfql_cfql_init(&s, &p);
    for (n = 0; n < 1000; ++n) {
        cfql_cfql_act(&s, (uint16_t)(n * 7 % SPAN), (uint16_t)(n * 13 % SPAN));
        cfql_cfql_learn(&s, 0, (uint16_t)(n * 3 % SPAN), 5);
    }
    for (n = 0; n < 27; ++n) {
        CHECK((&s.q[0][0])[n] < (cfql_cfql_q_t)((CFQL_CFQL_Q_BITS == 16) ? 1000u : 16u));
    }
    /* Adversarial: random shifts, q, rewards and inputs. Every update moves
     * the remembered entries in the direction of the TD error, by shares that
     * sum to beta |e| unless an entry hit a bound. */
    cfql_rng_seed(&rng, 4242u);
    for (n = 0; n < 100000; ++n) {
        cfql_cfql_q_t before[27];
        uint16_t ir0 = (uint16_t)(cfql_rng_next(&rng) % 800u);
        uint16_t ir1 = (uint16_t)(cfql_rng_next(&rng) % 800u);
        uint16_t nx0 = (uint16_t)(cfql_rng_next(&rng) % 800u);
        uint16_t nx1 = (uint16_t)(cfql_rng_next(&rng) % 800u);
        uint8_t r = (uint8_t)cfql_rng_next(&rng);
        long long qa;
        long long v;
        long long target;
        long long expect;
        long long moved = 0;
        int clamped = 0;
        int i;
        if ((n & 255) == 0) {
            p.alpha_shift = (uint8_t)(cfql_rng_next(&rng) & 15u);
            p.gamma_shift = (uint8_t)(cfql_rng_next(&rng) & 15u);
            p.epsilon = (uint8_t)cfql_rng_next(&rng);
            p.seed = cfql_rng_next(&rng);
            cfql_cfql_init(&s, &p);
            for (i = 0; i < 27; ++i) {
                (&s.q[0][0])[i] = (cfql_cfql_q_t)cfql_rng_next(&rng);
            }
        }
        cfql_cfql_act(&s, ir0, ir1);
        qa = cfql_cfql_last_q(&s);
        v = cfql_cfql_value(&s, nx0, nx1);
        /* The target r + gamma V saturates at CFQL_CFQL_Q_MAX; then
         * |e| >> alpha. */
        target = ((long long)r << CFQL_Q_SHIFT) + v - (v >> p.gamma_shift);
        target = target > CFQL_CFQL_Q_MAX ? CFQL_CFQL_Q_MAX : target;
        expect = (target >= qa ? target - qa : qa - target) >> p.alpha_shift;
        memcpy(before, &s.q[0][0], sizeof(before));
        cfql_cfql_learn(&s, r, nx0, nx1);
        for (i = 0; i < 27; ++i) {
            long long d = (long long)(&s.q[0][0])[i] - before[i];
            CHECK(target >= qa ? d >= 0 : d <= 0);
            moved += d >= 0 ? d : -d;
            clamped |= ((&s.q[0][0])[i] == 0u) || ((&s.q[0][0])[i] == CFQL_CFQL_Q_MAX);
        }
        CHECK(moved <= expect);
        if (!clamped) {
            CHECK_EQ_INT(moved, expect);
        }
    }
}

static void test_exploration(void)
{
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    int seen[3] = {0, 0, 0};
    int non_greedy = 0;
    uint16_t state;
    int n;
    p.epsilon = 0;
    cfql_cfql_init(&s, &p);
    state = s.rng;
    for (n = 0; n < 100; ++n) {
        cfql_cfql_act(&s, (uint16_t)(n * 11), 40);
    }
    /* Greedy (epsilon 0) never draws. */
    CHECK_EQ_INT(s.rng, state);
    p.epsilon = 128;
    cfql_cfql_init(&s, &p);
    s.q[0][1] = CFQL_CFQL_Q_MAX;
    for (n = 0; n < 4000; ++n) {
        cfql_wheels_t w = cfql_cfql_act(&s, 0, 0);
        int k = (w.left == 0) ? 0 : ((w.right == 0) ? 2 : 1);
        seen[k] = 1;
        non_greedy += k != 1;
    }
    /* Only rule 0 fires: non-greedy share = 1/2 * 2/3 = 1/3 (+-5 sigma). */
    CHECK(seen[0] && seen[1] && seen[2]);
    CHECK(non_greedy > 1184 && non_greedy < 1482);
}

static void test_spin(void)
{
    cfql_cfql_t a;
    cfql_cfql_t b;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    cfql_rng_t rng;
    int n;
    p.epsilon = 0;
    p.spin = 2;
    CHECK_EQ_INT(cfql_cfql_init(&a, &p), CFQL_ERR_PARAM);
    p.spin = 0;
    cfql_cfql_init(&a, &p);
    p.spin = 1;
#if CFQL_CFQL_SPIN
    CHECK_EQ_INT(cfql_cfql_init(&b, &p), CFQL_OK);
    /* All rules turn left: Fig. 8's (-v, v) instead of Fig. 9's (0, v). */
    {
        cfql_wheels_t w = cfql_cfql_greedy(&b, 0, 0);
        CHECK_EQ_INT(w.left, -(int)p.speed);
        CHECK_EQ_INT(w.right, p.speed);
    }
    /* With the same q-values the spin output is 2 w - v of the plain one. */
    cfql_rng_seed(&rng, 77u);
    for (n = 0; n < 20000; ++n) {
        uint16_t ir0 = (uint16_t)(cfql_rng_next(&rng) % 700u);
        uint16_t ir1 = (uint16_t)(cfql_rng_next(&rng) % 700u);
        cfql_wheels_t wa;
        cfql_wheels_t wb;
        int i;
        if ((n & 63) == 0) {
            for (i = 0; i < 27; ++i) {
                (&a.q[0][0])[i] = (cfql_cfql_q_t)cfql_rng_next(&rng);
            }
            memcpy(b.q, a.q, sizeof(a.q));
        }
        wa = cfql_cfql_greedy(&a, ir0, ir1);
        wb = cfql_cfql_greedy(&b, ir0, ir1);
        CHECK_EQ_INT(wb.left, 2 * wa.left - p.speed);
        CHECK_EQ_INT(wb.right, 2 * wa.right - p.speed);
    }
#else
    CHECK_EQ_INT(cfql_cfql_init(&b, &p), CFQL_ERR_PARAM);
    (void)rng;
    (void)n;
#endif
}

static void test_act_choice(void)
{
    cfql_cfql_t a;
    cfql_cfql_t b;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    uint8_t right[CFQL_RULES] = {2, 2, 2, 2, 2, 2, 2, 2, 2};
    cfql_rng_t rng;
    int n;
    p.epsilon = 0;
    cfql_cfql_init(&a, &p);
    /* Forced "right" in the single firing rule: (v, 0), then learned. */
    {
        cfql_wheels_t w = cfql_cfql_act_choice(&a, 0, 0, right);
        CHECK_EQ_INT(w.left, p.speed);
        CHECK_EQ_INT(w.right, 0);
        cfql_cfql_learn(&a, 2, 0, 0);
        CHECK(a.q[0][2] > a.q[0][0]);
    }
    /* Forcing the greedy choices reproduces act() exactly (epsilon 0). */
    cfql_rng_seed(&rng, 3u);
    for (n = 0; n < 5000; ++n) {
        uint8_t greedy[CFQL_RULES];
        uint16_t ir0 = (uint16_t)(cfql_rng_next(&rng) % 700u);
        uint16_t ir1 = (uint16_t)(cfql_rng_next(&rng) % 700u);
        cfql_wheels_t wa;
        cfql_wheels_t wb;
        int i;
        if ((n & 63) == 0) {
            for (i = 0; i < 27; ++i) {
                (&a.q[0][0])[i] = (cfql_cfql_q_t)cfql_rng_next(&rng);
            }
        }
        for (i = 0; i < 9; ++i) {
            int k = 0;
            k = (a.q[i][1] > a.q[i][k]) ? 1 : k;
            k = (a.q[i][2] > a.q[i][k]) ? 2 : k;
            greedy[i] = (uint8_t)k;
        }
        b = a;
        wa = cfql_cfql_act(&a, ir0, ir1);
        wb = cfql_cfql_act_choice(&b, ir0, ir1, greedy);
        CHECK_EQ_INT(wa.left, wb.left);
        CHECK_EQ_INT(wa.right, wb.right);
        CHECK_EQ_INT(a.has_last, b.has_last);
        CHECK_EQ_INT(a.last_q, b.last_q);
    }
}

/* With epsilon > 0, act() breaks ties between maximal q-values uniformly
 * at random instead of taking the lowest index (which always turns left at
 * the start, whatever side the obstacle is on). */
static void test_random_ties(void)
{
#if CFQL_CFQL_RANDOM_TIES
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    int count[3] = {0, 0, 0};
    int n;
    p.epsilon = 1u; /* Explores 1/256 of the time: nearly pure greedy. */
    cfql_cfql_init(&s, &p);
    /* All three tied in the one firing rule (0, 0): each about 1/3. */
    for (n = 0; n < 3000; ++n) {
        cfql_wheels_t w = cfql_cfql_act(&s, 0, 0);
        int k = (w.left == 0) ? 0 : ((w.right == 0) ? 2 : 1);
        CHECK_EQ_INT((s.has_last & 3u), k + 1);
        ++count[k];
    }
    /* 1000 +- 5 sigma (sigma = 25.8). */
    for (n = 0; n < 3; ++n) {
        CHECK(count[n] > 871 && count[n] < 1129);
    }
    /* Two tied maxima (left, right), forward lower: only those two, each
     * about 1/2, apart from the rare exploration. */
    s.q[0][1] = 100u;
    count[0] = count[1] = count[2] = 0;
    for (n = 0; n < 3000; ++n) {
        cfql_wheels_t w = cfql_cfql_act(&s, 0, 0);
        ++count[(w.left == 0) ? 0 : ((w.right == 0) ? 2 : 1)];
    }
    CHECK(count[1] < 40);
    CHECK(count[0] > 1400 - 140 && count[0] < 1500 + 140);
    CHECK(count[2] > 1400 - 140 && count[2] < 1500 + 140);
    /* A unique maximum is always taken (bar exploration). */
    s.q[0][2] = 101u;
    s.q[0][0] = 99u;
    s.q[0][1] = 200u;
    count[0] = count[1] = count[2] = 0;
    for (n = 0; n < 3000; ++n) {
        cfql_wheels_t w = cfql_cfql_act(&s, 0, 0);
        ++count[(w.left == 0) ? 0 : ((w.right == 0) ? 2 : 1)];
    }
    CHECK(count[1] > 2950);
    /* The four rules of a cell break their ties independently: at the
     * middle of each input's segment (M / 2, between far and medium, and
     * M + (N - M) / 2, between medium and near; degree ONE / 2 each with
     * any membership option) all 4 fire; over many acts every rule sees
     * every action. Fixed IR values such as (64, 256) are not enough:
     * with CFQL_CFQL_MF_MEDIUM_LOG2 = 6 they sit on whole degrees, where
     * one rule fires and the others keep k = 0. */
    cfql_cfql_init(&s, &p);
    {
        int seen[4][3];
        int j;
        memset(seen, 0, sizeof seen);
        for (n = 0; n < 400; ++n) {
            cfql_cfql_act(&s, (uint16_t)(M / 2), (uint16_t)(M + ((N - M) / 2)));
            for (j = 0; j < 4; ++j) {
                seen[j][((s.has_last >> (2 * j)) & 3u) - 1u] = 1;
            }
        }
        for (j = 0; j < 4; ++j) {
            CHECK(seen[j][0] && seen[j][1] && seen[j][2]);
        }
    }
    /* greedy() is a read-only query: ties go to the lowest index. */
    {
        cfql_wheels_t w = cfql_cfql_greedy(&s, 0, 0);
        CHECK_EQ_INT(w.left, 0);
        CHECK_EQ_INT(w.right, p.speed);
    }
#else
    /* Lowest index wins ties even while exploring: all tied -> left. */
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    int n;
    int left = 0;
    p.epsilon = 1u;
    cfql_cfql_init(&s, &p);
    for (n = 0; n < 3000; ++n) {
        left += cfql_cfql_act(&s, 0, 0).left == 0;
    }
    CHECK(left > 2950);
#endif
}

/* step() is learn() then act() on the same inputs, bit for bit, over random
 * streams that visit 1-, 2- and 4-rule cells and every option. */
static void test_step(void)
{
    cfql_cfql_t a;
    cfql_cfql_t b;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    cfql_rng_t rng;
    int n;
    cfql_rng_seed(&rng, 31u);
    for (n = 0; n < 50000; ++n) {
        /* Half of the inputs on whole degrees (one rule), half anywhere. */
        uint32_t r = cfql_rng_next(&rng);
        uint16_t ir0 = (r & 1u) ? (uint16_t)((r >> 8) % SPAN) : (uint16_t)((r >> 8) & 1u ? 0u : M);
        uint16_t ir1 = (r & 2u) ? (uint16_t)((r >> 12) % SPAN) : (uint16_t)((r >> 9) & 1u ? 0u : N);
        uint8_t reward = (uint8_t)((r >> 20) % 3u);
        cfql_wheels_t wa;
        cfql_wheels_t wb;
        if ((n % 1000) == 0) {
            p.epsilon = (uint8_t)(cfql_rng_next(&rng) & 63u);
            p.alpha_shift = (uint8_t)(cfql_rng_next(&rng) & 7u);
            p.seed = cfql_rng_next(&rng);
#if CFQL_CFQL_SPIN
            p.spin = (uint8_t)(cfql_rng_next(&rng) & 1u);
#endif
            cfql_cfql_init(&a, &p);
            b = a;
        }
        cfql_cfql_learn(&a, reward, ir0, ir1);
        wa = cfql_cfql_act(&a, ir0, ir1);
        wb = cfql_cfql_step(&b, reward, ir0, ir1);
        CHECK_EQ_INT(wa.left, wb.left);
        CHECK_EQ_INT(wa.right, wb.right);
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
}

static void test_rng16(void)
{
    uint16_t x = 1u;
    long period = 0;
    /* xorshift16 (7, 9, 8) has the full period 2^16 - 1 and never hits 0. */
    do {
        cfql_xorshift16_next(&x);
        ++period;
        if (x == 0u) {
            break;
        }
    } while (x != 1u && period < 70000);
    CHECK_EQ_INT(period, 65535);
    CHECK(cfql_xorshift16_seed(0u) != 0u);
    CHECK(cfql_xorshift16_seed(0x00010001u) != 0u);
    CHECK_EQ_INT(cfql_xorshift16_seed(0x12345678u), 0x1234u ^ 0x5678u);
}

/* The decay schedule: every decay_period-th update (that update itself
 * included) epsilon halves down to epsilon_min and alpha_shift grows up to
 * alpha_shift_max; an update with nothing remembered does not count. */
static void test_schedule(void)
{
    cfql_cfql_t s;
    cfql_cfql_params_t p = cfql_cfql_default_params();
    uint8_t eps[8] = {100u, 50u, 25u, 12u, 7u, 7u, 7u, 7u};
    uint8_t alpha[8] = {3u, 4u, 5u, 5u, 5u, 5u, 5u, 5u};
    int i;
    p.epsilon = 200u;
    p.alpha_shift = 2u;
    p.decay_period = 4u;
    p.epsilon_min = 7u;
    p.alpha_shift_max = 5u;
#if CFQL_CFQL_SCHEDULE
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_OK);
    for (i = 0; i < 32; ++i) {
        (void)cfql_cfql_act(&s, 200u, 300u);
        cfql_cfql_learn(&s, 1u, 200u, 300u);
        if ((i & 3) == 3) {
            CHECK_EQ_INT(s.epsilon, eps[i >> 2]);
            CHECK_EQ_INT(s.shifts & 15u, alpha[i >> 2]);
        } else if (i < 3) {
            CHECK_EQ_INT(s.epsilon, 200);
            CHECK_EQ_INT(s.shifts & 15u, 2);
        }
    }
    cfql_cfql_learn(&s, 1u, 200u, 300u); /* Nothing remembered: no count. */
    CHECK_EQ_INT(s.decay_left, 4);
    p.decay_period = 0u; /* No schedule: constant for ever. */
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_OK);
    for (i = 0; i < 300; ++i) {
        (void)cfql_cfql_step(&s, 1u, 200u, 300u);
    }
    CHECK_EQ_INT(s.epsilon, 200);
    CHECK_EQ_INT(s.shifts & 15u, 2);
    p.epsilon_min = 16u;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
    p.epsilon_min = 0u;
    p.alpha_shift_max = 16u;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
#else
    (void)eps;
    (void)alpha;
    (void)i;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_ERR_PARAM);
    p.decay_period = 0u;
    CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_OK);
#endif
}

int main(void)
{
    test_schedule();
    test_rng16();
    test_random_ties();
    test_step();
    test_spin();
    test_act_choice();
    test_init_rejects();
    test_membership();
    test_interpolation_exactness();
    test_worked_example();
    test_saturation();
    test_exploration();
    CFQL_TEST_END();
}
