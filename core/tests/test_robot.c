/*
 * Host tests of the three robot builds: parameter checks, rewards of every
 * branch at the thresholds (IR 99/100/101, light 299/300/301), the learning
 * order inside the step (learn from x_t, then arbitrate, then act), no
 * update across a gap, frozen evaluation, modes, the phototactic prior and
 * batch stepping equal to N single steps.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cfql/robot.h"

static int failures = 0;

#define CHECK(cond)                                                        \
    do {                                                                   \
        if (!(cond)) {                                                     \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, \
                    #cond);                                                \
            failures++;                                                    \
        }                                                                  \
    } while (0)

static cfql_sensors_t sensors(uint16_t ir0, uint16_t ir1, uint16_t l0, uint16_t l1)
{
    cfql_sensors_t s;
    s.ir[0] = ir0;
    s.ir[1] = ir1;
    s.light[0] = l0;
    s.light[1] = l1;
    return s;
}

/* Independent statements of the paper's reward tables (Section 4). */
static int paper_avoid(uint16_t a, uint16_t b)
{
    int far = (a <= 100) + (b <= 100);
    return far == 2 ? 1 : (far == 1 ? 0 : -1);
}

static int paper_seek(uint16_t a, uint16_t b)
{
    int near = (a > 300) + (b > 300);
    return near == 2 ? 2 : (near == 1 ? -1 : -2);
}

/* Test-side PRNG for sensor streams (independent of the core's). */
static uint32_t test_rng = 12345u;
static uint16_t rnd(uint16_t n)
{
    test_rng = test_rng * 1664525u + 1013904223u;
    return (uint16_t)((test_rng >> 8) % n);
}

/* A random sensor reading that visits every behaviour: IR mostly low, light
 * over the whole range, sometimes dark. */
static cfql_sensors_t random_sensors(void)
{
    uint16_t ir0 = (rnd(4) == 0) ? rnd(1024) : rnd(60);
    uint16_t ir1 = (rnd(4) == 0) ? rnd(1024) : rnd(60);
    /* Dark now and then (1 in 16), so wander gets its turn. */
    int dark = (rnd(16) == 0);
    uint16_t l0 = dark ? 0 : rnd(500), l1 = dark ? 0 : rnd(500);
    return sensors(ir0, ir1, l0, l1);
}

static void test_params(void)
{
    cfql_robot_ql_t rq;
    cfql_robot_fql_t rf;
    cfql_robot_cfql_t rc;
    cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
    cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_OK);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    CHECK(cfql_robot_ql_init(NULL, &pq) == CFQL_ERR_NULL);
    CHECK(cfql_robot_fql_init(&rf, NULL) == CFQL_ERR_NULL);
    CHECK(cfql_robot_cfql_init(NULL, &pc) == CFQL_ERR_NULL);
    /* Mode and learning flag. */
    pq.mode = 3;
    pf.mode = 3;
    pc.mode = 3;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_ERR_PARAM);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pf = cfql_robot_fql_default_params();
    pc = cfql_robot_cfql_default_params();
    pq.learning = 2;
    pf.learning = 2;
    pc.learning = 2;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_ERR_PARAM);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_ERR_PARAM);
    /* Seek encoding, wander and learner parameters are checked too. */
    pq = cfql_robot_ql_default_params();
    pq.seek_enc.bright_low = 400;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pq.wander.turn_shift = 40;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pq.avoid.alpha = 0.0f;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pq.seek.gamma = 1.0f;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pq.avoid_actions[2][1] = -101;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pq.seek_actions[0][0] = 101;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq = cfql_robot_ql_default_params();
    pq.seek_prior = -0.5f;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pq.seek_prior = (float)NAN;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_ERR_PARAM);
    pf = cfql_robot_fql_default_params();
    pf.avoid.beta = 2.0f;
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_ERR_PARAM);
    pf = cfql_robot_fql_default_params();
    pf.seek_prior = (float)INFINITY;
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_ERR_PARAM);
    pf = cfql_robot_fql_default_params();
    pf.seek_enc.bright_high = 10;
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_ERR_PARAM);
    pc = cfql_robot_cfql_default_params();
    pc.avoid.speed = 0;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_ERR_PARAM);
    pc = cfql_robot_cfql_default_params();
    pc.seek.alpha_shift = 16;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_ERR_PARAM);
    pc = cfql_robot_cfql_default_params();
    pc.seek_actions[2][0] = 101;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_ERR_PARAM);
    pc = cfql_robot_cfql_default_params();
    pc.wander.speed = -101;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_ERR_PARAM);
}

static void test_set_seeds(void)
{
    cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
    cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_robot_ql_set_seeds(&pq, 11u, 12u, 13u);
    cfql_robot_fql_set_seeds(&pf, 21u, 22u, 23u);
    cfql_robot_cfql_set_seeds(&pc, 31u, 32u, 33u);
    CHECK(pq.wander.seed == 11u && pq.avoid.seed == 12u && pq.seek.seed == 13u);
    CHECK(pf.wander.seed == 21u && pf.avoid.seed == 22u && pf.seek.seed == 23u);
    CHECK(pc.wander.seed == 31u && pc.avoid.seed == 32u && pc.seek.seed == 33u);
}

static void test_null_step(void)
{
    cfql_robot_cfql_t rc;
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_sensors_t s = sensors(0, 0, 0, 0);
    cfql_wheels_t w;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    CHECK(cfql_robot_cfql_step(NULL, &s, &w) == 0xFFu);
    CHECK(cfql_robot_cfql_step(&rc, NULL, &w) == 0xFFu);
    CHECK(cfql_robot_cfql_step(&rc, &s, NULL) == 0xFFu);
    CHECK(rc.steps == 0u);
}

/* Every reward branch at the thresholds, for every robot and both scales,
 * through the step and through the batch's rewards_paper output. */
static void test_rewards(void)
{
    static const uint16_t irv[] = {99, 100, 101};
    static const uint16_t lv[] = {299, 300, 301};
    size_t a, b, c, d;
    cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
    cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_robot_ql_t rq;
    cfql_robot_fql_t rf;
    cfql_robot_cfql_t rc, rcs;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_OK);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    pc.mode = CFQL_MODE_SEEK;
    CHECK(cfql_robot_cfql_init(&rcs, &pc) == CFQL_OK);
    for (a = 0; a < 3; a++) {
        for (b = 0; b < 3; b++) {
            for (c = 0; c < 3; c++) {
                for (d = 0; d < 3; d++) {
                    cfql_sensors_t s = sensors(irv[a], irv[b], lv[c], lv[d]);
                    uint16_t raw[4];
                    int16_t wheels[2];
                    int8_t rp;
                    cfql_wheels_t w;
                    int ea = paper_avoid(irv[a], irv[b]);
                    int es = paper_seek(lv[c], lv[d]);
                    raw[0] = s.ir[0];
                    raw[1] = s.ir[1];
                    raw[2] = s.light[0];
                    raw[3] = s.light[1];
                    (void)cfql_robot_ql_step(&rq, &s, &w);
                    CHECK(rq.last_reward_avoid == ea && rq.last_reward_avoid_paper == ea);
                    CHECK(rq.last_reward_seek == es && rq.last_reward_seek_paper == es);
                    (void)cfql_robot_fql_step(&rf, &s, &w);
                    CHECK(rf.last_reward_avoid == ea && rf.last_reward_avoid_paper == ea);
                    CHECK(rf.last_reward_seek == es && rf.last_reward_seek_paper == es);
                    cfql_robot_cfql_step_batch(&rc, 1, raw, wheels, NULL, &rp);
                    /* Compact scales: avoid + 1 (2/1/0), seek + 2 (0/1/4). */
                    CHECK(rc.last_reward_avoid == ea + 1 && rc.last_reward_avoid_paper == ea);
                    CHECK(rc.last_reward_seek == es + 2 && rc.last_reward_seek_paper == es);
                    CHECK(rp == ea);
                    cfql_robot_cfql_step_batch(&rcs, 1, raw, wheels, NULL, &rp);
                    CHECK(rp == es);
                }
            }
        }
    }
}

/* Learn from x_t first, then act: in AVOID mode with epsilon 0 the first
 * step only acts, the second applies eq. (1) to the first step's pair. */
static void test_learning_order(void)
{
    cfql_robot_ql_params_t p = cfql_robot_ql_default_params();
    cfql_robot_ql_t r;
    cfql_sensors_t x1 = sensors(200, 50, 0, 0);  /* levels (1, 0): state 3 */
    cfql_sensors_t x2 = sensors(101, 400, 0, 0); /* levels (1, 2): state 5, r = -1 */
    cfql_wheels_t w;
    float expect;
    p.mode = CFQL_MODE_AVOID;
    p.avoid.epsilon = 0.0f;
    CHECK(cfql_robot_ql_init(&r, &p) == CFQL_OK);
    CHECK(cfql_robot_ql_step(&r, &x1, &w) == CFQL_BEHAVIOUR_AVOID);
    CHECK(r.last_learned == 0u);
    /* Greedy over an all-zero row picks the lowest index: turn left. */
    CHECK(r.avoid.has_last == 1u && r.avoid.last_state == 3u && r.avoid.last_action == 0u);
    CHECK(w.left == p.avoid_actions[0][0] && w.right == p.avoid_actions[0][1]);
    CHECK(cfql_robot_ql_step(&r, &x2, &w) == CFQL_BEHAVIOUR_AVOID);
    CHECK(r.last_learned == CFQL_LEARNED_AVOID);
    expect = 0.0f + p.avoid.alpha * (-1.0f + p.avoid.gamma * 0.0f - 0.0f);
    CHECK(r.avoid.q[3][0] == expect);
    CHECK(r.avoid.q[3][1] == 0.0f && r.avoid.q[3][2] == 0.0f && r.avoid.q[5][0] == 0.0f);
    /* The seek learner never acted, so it never learned. */
    CHECK(r.seek.has_last == 0u);
    CHECK(r.steps == 2u);
}

/* A learner that loses arbitration keeps no remembered action, so no
 * update spans the gap (online learning inside the step). */
static void test_no_gap(void)
{
    static const struct {
        uint16_t ir0, ir1, l0, l1;
        uint8_t behaviour, learned;
    } seq[] = {
        {200, 0, 0, 0, CFQL_BEHAVIOUR_AVOID, 0},
        {0, 0, 200, 220, CFQL_BEHAVIOUR_SEEK, CFQL_LEARNED_AVOID},
        {0, 0, 200, 220, CFQL_BEHAVIOUR_SEEK, CFQL_LEARNED_SEEK},
        {0, 300, 200, 220, CFQL_BEHAVIOUR_AVOID, CFQL_LEARNED_SEEK},
        {0, 0, 310, 320, CFQL_BEHAVIOUR_STOP, CFQL_LEARNED_AVOID},
        {0, 0, 310, 320, CFQL_BEHAVIOUR_STOP, 0},
        {0, 0, 0, 0, CFQL_BEHAVIOUR_WANDER, 0},
        {0, 0, 200, 220, CFQL_BEHAVIOUR_SEEK, 0},
        {60, 0, 200, 220, CFQL_BEHAVIOUR_AVOID, CFQL_LEARNED_SEEK},
        {60, 0, 200, 220, CFQL_BEHAVIOUR_AVOID, CFQL_LEARNED_AVOID},
    };
    cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
    cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_robot_ql_t rq;
    cfql_robot_fql_t rf;
    cfql_robot_cfql_t rc;
    size_t i;
    /* Without the wall follower, which would drive the dark avoid steps
     * instead of the learner (tested in tests/controller/test_explore.py). */
    pq.explore.follow_steps = 0u;
    pf.explore.follow_steps = 0u;
    pc.explore.follow_steps = 0u;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_OK);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (i = 0; i < sizeof seq / sizeof seq[0]; i++) {
        cfql_sensors_t s = sensors(seq[i].ir0, seq[i].ir1, seq[i].l0, seq[i].l1);
        cfql_wheels_t w;
        CHECK(cfql_robot_ql_step(&rq, &s, &w) == seq[i].behaviour);
        CHECK(rq.last_learned == seq[i].learned && rq.last_behaviour == seq[i].behaviour);
        CHECK(cfql_robot_fql_step(&rf, &s, &w) == seq[i].behaviour);
        CHECK(rf.last_learned == seq[i].learned);
        CHECK(cfql_robot_cfql_step(&rc, &s, &w) == seq[i].behaviour);
        CHECK(rc.last_learned == seq[i].learned);
        if (seq[i].behaviour == CFQL_BEHAVIOUR_STOP) {
            CHECK(w.left == 0 && w.right == 0);
        }
    }
}

/* Phototactic prior: the seek tables start flat (at -2 / (1 - gamma) for
 * the float robots, 0 for the compact one) and the prior acts in the
 * choice, so the frozen greedy seek turns towards the brighter side; the
 * prior survives flat-table learning (cfql_seek_choose_*()), and learned
 * differences larger than it win. */
static void test_seek_prior_and_frozen(void)
{
    static const struct {
        uint16_t l0, l1;
        int16_t left, right;
    } cases[] = {{200, 100, 32, 80}, {100, 200, 80, 32}, {150, 152, 80, 80},
                 {290, 180, 32, 80}, {40, 90, 80, 32}};
    cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
    cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_robot_ql_t rq;
    cfql_robot_fql_t rf;
    cfql_robot_cfql_t rc;
    cfql_rng_t rng;
    uint16_t rng16 = 1u;
    size_t i;
    uint8_t st, a;
    uint16_t in[2];
    float base;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
    base = -2.0f / (1.0f - pq.seek.gamma);
    for (st = 0; st < CFQL_STATES; st++) {
        for (a = 0; a < CFQL_ACTIONS; a++) {
            CHECK(rq.seek.q[st][a] == base);
        }
    }
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (st = 0; st < CFQL_STATES; st++) {
        for (a = 0; a < CFQL_ACTIONS; a++) {
            CHECK(rc.seek.q[st][a] == 0u);
        }
    }
    /* The biased greedy choice: direction level d -> action 2 - d, in every
     * brightness level, remembered for the update when learning. */
    cfql_rng_seed(&rng, 1u);
    for (in[0] = 0; in[0] < 3u; in[0]++) {
        for (in[1] = 0; in[1] < 3u; in[1]++) {
            CHECK(cfql_seek_choose_ql(&rq.seek, &rng, 0u, 1u, in, 1.0f) == 2u - in[1]);
            CHECK(rq.seek.has_last == 1u && rq.seek.last_action == 2u - in[1]);
            CHECK(rq.seek.last_state == 3u * in[0] + in[1]);
            CHECK(cfql_seek_choose_cql(&rc.seek, &rng16, 0u, 1u, in, 1024u) == 2u - in[1]);
            CHECK(rc.seek.has_last == 1u && rc.seek.last_state == 3u * in[0] + in[1]);
        }
    }
    /* A learned difference larger than the bias wins; a smaller one not. */
    in[0] = 1u;
    in[1] = 0u; /* Right brighter: the prior says turn right (2). */
    rq.seek.q[3][0] = base + 1.5f;
    CHECK(cfql_seek_choose_ql(&rq.seek, &rng, 0u, 0u, in, 1.0f) == 0u);
    rq.seek.q[3][0] = base + 0.5f;
    CHECK(cfql_seek_choose_ql(&rq.seek, &rng, 0u, 0u, in, 1.0f) == 2u);
    rc.seek.q[3][0] = 1500u;
    CHECK(cfql_seek_choose_cql(&rc.seek, &rng16, 0u, 0u, in, 1024u) == 0u);
    rc.seek.q[3][0] = 1000u;
    CHECK(cfql_seek_choose_cql(&rc.seek, &rng16, 0u, 0u, in, 1024u) == 2u);
    /* Exploration: epsilon = 1 (all ones) draws uniform actions. */
    {
        unsigned count[3] = {0, 0, 0};
        unsigned k;
        for (k = 0; k < 3000u; k++) {
            count[cfql_seek_choose_ql(&rq.seek, &rng, UINT32_MAX, 1u, in, 1.0f)]++;
        }
        CHECK(count[0] > 900u && count[1] > 900u && count[2] > 900u);
    }
    pq.learning = 0;
    pf.learning = 0;
    pc.learning = 0;
    /* Seek mode: the search target drives whatever the brightness. */
    pq.mode = pf.mode = pc.mode = CFQL_MODE_SEEK;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_OK);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        cfql_sensors_t s = sensors(0, 0, cases[i].l0, cases[i].l1);
        cfql_wheels_t w;
        CHECK(cfql_robot_ql_step(&rq, &s, &w) == CFQL_BEHAVIOUR_SEEK);
        CHECK(w.left == cases[i].left && w.right == cases[i].right);
        CHECK(cfql_robot_fql_step(&rf, &s, &w) == CFQL_BEHAVIOUR_SEEK);
        CHECK(w.left == cases[i].left && w.right == cases[i].right);
        CHECK(cfql_robot_cfql_step(&rc, &s, &w) == CFQL_BEHAVIOUR_SEEK);
        CHECK(w.left == cases[i].left && w.right == cases[i].right);
    }
}

/* Frozen robots never change their tables and never remember an action. */
static void test_frozen_tables(void)
{
    cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
    cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_robot_ql_t rq;
    cfql_robot_fql_t rf;
    cfql_robot_cfql_t rc;
    float q_avoid[CFQL_STATES][CFQL_ACTIONS], q_seek[CFQL_STATES][CFQL_ACTIONS];
    float f_avoid[CFQL_RULES][CFQL_ACTIONS], f_seek[CFQL_STATES][CFQL_ACTIONS];
    uint16_t c_avoid[CFQL_RULES][CFQL_ACTIONS], c_seek[CFQL_STATES][CFQL_ACTIONS];
    int i;
    pq.learning = pf.learning = pc.learning = 0;
    CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
    CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_OK);
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    memcpy(q_avoid, rq.avoid.q, sizeof q_avoid);
    memcpy(q_seek, rq.seek.q, sizeof q_seek);
    memcpy(f_avoid, rf.avoid.q, sizeof f_avoid);
    memcpy(f_seek, rf.seek.q, sizeof f_seek);
    memcpy(c_avoid, rc.avoid.q, sizeof c_avoid);
    memcpy(c_seek, rc.seek.q, sizeof c_seek);
    for (i = 0; i < 3000; i++) {
        cfql_sensors_t s = random_sensors();
        cfql_wheels_t w;
        (void)cfql_robot_ql_step(&rq, &s, &w);
        (void)cfql_robot_fql_step(&rf, &s, &w);
        (void)cfql_robot_cfql_step(&rc, &s, &w);
        CHECK(rq.last_learned == 0u && rf.last_learned == 0u && rc.last_learned == 0u);
    }
    CHECK(memcmp(q_avoid, rq.avoid.q, sizeof q_avoid) == 0);
    CHECK(memcmp(q_seek, rq.seek.q, sizeof q_seek) == 0);
    CHECK(memcmp(f_avoid, rf.avoid.q, sizeof f_avoid) == 0);
    CHECK(memcmp(f_seek, rf.seek.q, sizeof f_seek) == 0);
    CHECK(memcmp(c_avoid, rc.avoid.q, sizeof c_avoid) == 0);
    CHECK(memcmp(c_seek, rc.seek.q, sizeof c_seek) == 0);
}

/* The learning modes drive with one behaviour at every step; every robot
 * respects the speed limit, the CFQL robot only ever commands non-negative
 * speeds (Fig. 9 actions, non-negative wander defaults), and learning
 * actually changes the tables. */
static void test_modes_and_limits(void)
{
    uint8_t mode;
    for (mode = 0; mode < 3; mode++) {
        cfql_robot_ql_params_t pq = cfql_robot_ql_default_params();
        cfql_robot_fql_params_t pf = cfql_robot_fql_default_params();
        cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
        cfql_robot_ql_t rq;
        cfql_robot_fql_t rf;
        cfql_robot_cfql_t rc;
        cfql_robot_cfql_t rc0;
        int i, seen[4] = {0, 0, 0, 0};
        pq.mode = pf.mode = pc.mode = mode;
        CHECK(cfql_robot_ql_init(&rq, &pq) == CFQL_OK);
        CHECK(cfql_robot_fql_init(&rf, &pf) == CFQL_OK);
        CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
        rc0 = rc;
        for (i = 0; i < 5000; i++) {
            cfql_sensors_t s = random_sensors();
            cfql_wheels_t w;
            uint8_t b = cfql_robot_ql_step(&rq, &s, &w);
            CHECK(b <= 3u);
            seen[b]++;
            CHECK(w.left >= -100 && w.left <= 100 && w.right >= -100 && w.right <= 100);
            CHECK(cfql_robot_fql_step(&rf, &s, &w) == b);
            CHECK(w.left >= -100 && w.left <= 100 && w.right >= -100 && w.right <= 100);
            CHECK(cfql_robot_cfql_step(&rc, &s, &w) == b);
            /* Turns on the spot (the escape reflex, the stuck watch, the
             * wall follower) are (-v, v) or (v, -v). */
            CHECK((w.left >= 0 && w.left <= 100 && w.right >= 0 && w.right <= 100) ||
                  (w.left == -w.right && w.left >= -100 && w.left <= 100));
        }
        if (mode == CFQL_MODE_AVOID) {
            CHECK(seen[CFQL_BEHAVIOUR_AVOID] == 5000);
            CHECK(memcmp(rc0.avoid.q, rc.avoid.q, sizeof rc.avoid.q) != 0);
            CHECK(memcmp(rc0.seek.q, rc.seek.q, sizeof rc.seek.q) == 0);
        } else if (mode == CFQL_MODE_SEEK) {
            CHECK(seen[CFQL_BEHAVIOUR_SEEK] == 5000);
            CHECK(memcmp(rc0.avoid.q, rc.avoid.q, sizeof rc.avoid.q) == 0);
            CHECK(memcmp(rc0.seek.q, rc.seek.q, sizeof rc.seek.q) != 0);
        } else {
            CHECK(seen[0] > 0 && seen[1] > 0 && seen[2] > 0 && seen[3] > 0);
        }
    }
}

/* One batch call per step over N robots equals N single steps exactly. */
#define N_BATCH 5
#define BATCH_TEST(NAME, TYPE, PTYPE, PARAMS_FN, INIT_FN, STEP_FN, BATCH_FN)              \
    static void NAME(void)                                                          \
    {                                                                               \
        static TYPE a[N_BATCH], b[N_BATCH];                                         \
        uint16_t raw[N_BATCH * 4];                                                  \
        int16_t wheels[N_BATCH * 2];                                                \
        uint8_t beh[N_BATCH];                                                       \
        int8_t rew[N_BATCH];                                                        \
        int i, t;                                                                   \
        for (i = 0; i < N_BATCH; i++) {                                             \
            PTYPE p = PARAMS_FN();                                                   \
            p.wander.seed = (uint32_t)(100 + i);                                    \
            p.avoid.seed = (uint32_t)(200 + i);                                     \
            p.seek.seed = (uint32_t)(300 + i);                                      \
            CHECK(INIT_FN(&a[i], &p) == CFQL_OK);                                   \
            CHECK(INIT_FN(&b[i], &p) == CFQL_OK);                                   \
        }                                                                           \
        for (t = 0; t < 4000; t++) {                                                \
            for (i = 0; i < N_BATCH; i++) {                                         \
                cfql_sensors_t s = random_sensors();                                \
                raw[4 * i] = s.ir[0];                                               \
                raw[4 * i + 1] = s.ir[1];                                           \
                raw[4 * i + 2] = s.light[0];                                        \
                raw[4 * i + 3] = s.light[1];                                        \
            }                                                                       \
            BATCH_FN(a, N_BATCH, raw, wheels, beh, rew);                            \
            for (i = 0; i < N_BATCH; i++) {                                         \
                cfql_sensors_t s = sensors(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2], \
                                           raw[4 * i + 3]);                         \
                cfql_wheels_t w;                                                    \
                uint8_t bb = STEP_FN(&b[i], &s, &w);                                \
                CHECK(bb == beh[i]);                                                \
                CHECK(w.left == wheels[2 * i] && w.right == wheels[2 * i + 1]);     \
                CHECK(b[i].last_reward_avoid_paper == rew[i]);                      \
            }                                                                       \
        }                                                                           \
        for (i = 0; i < N_BATCH; i++) {                                             \
            CHECK(memcmp(a[i].avoid.q, b[i].avoid.q, sizeof a[i].avoid.q) == 0);    \
            CHECK(memcmp(a[i].seek.q, b[i].seek.q, sizeof a[i].seek.q) == 0);       \
            CHECK(a[i].steps == 4000u && b[i].steps == 4000u);                      \
        }                                                                           \
        /* Different seeds give different learned tables. */                       \
        CHECK(memcmp(a[0].avoid.q, a[1].avoid.q, sizeof a[0].avoid.q) != 0);        \
    }

BATCH_TEST(test_batch_ql, cfql_robot_ql_t, cfql_robot_ql_params_t,
           cfql_robot_ql_default_params, cfql_robot_ql_init,
           cfql_robot_ql_step, cfql_robot_ql_step_batch)
BATCH_TEST(test_batch_fql, cfql_robot_fql_t, cfql_robot_fql_params_t,
           cfql_robot_fql_default_params,
           cfql_robot_fql_init, cfql_robot_fql_step, cfql_robot_fql_step_batch)
BATCH_TEST(test_batch_cfql, cfql_robot_cfql_t, cfql_robot_cfql_params_t,
           cfql_robot_cfql_default_params,
           cfql_robot_cfql_init, cfql_robot_cfql_step, cfql_robot_cfql_step_batch)

/* Stuck watch above the arbiter: in navigation a robot whose light readings
 * do not change while it drives gets a 48-step wander pivot that suppresses
 * avoid and seek (never stop), in navigation and seek modes (seek mode has
 * no obstacle avoidance); avoid mode never gets one. The
 * pinned-robot case of the escape reflex: both IR > 200 for 4 steps pivots
 * the CFQL robot away with non-negative wheels, and its learner makes no
 * update across the escape. */
static void test_unstick_and_escape(void)
{
    cfql_robot_cfql_params_t pc = cfql_robot_cfql_default_params();
    cfql_robot_cfql_t rc;
    cfql_sensors_t seen = sensors(150, 0, 120, 118);  /* Avoid active, one IR. */
    cfql_sensors_t stop = sensors(0, 0, 400, 400);
    cfql_sensors_t pinned = sensors(210, 900, 0, 0);
    cfql_wheels_t w;
    unsigned t, pivots = 0;
    uint8_t b;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (t = 0; t < 3u * 64u + 47u; t++) {
        b = cfql_robot_cfql_step(&rc, &seen, &w);
        if (t >= 3u * 64u - 1u) {
            CHECK(b == CFQL_BEHAVIOUR_WANDER);
            CHECK((w.left == -80 && w.right == 80) || (w.left == 80 && w.right == -80));
            pivots++;
        } else {
            CHECK(b == CFQL_BEHAVIOUR_AVOID);
        }
    }
    CHECK(pivots == 48u);
    /* Stop is never overridden, and it resets the watch. */
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (t = 0; t < 1000u; t++) {
        CHECK(cfql_robot_cfql_step(&rc, &stop, &w) == CFQL_BEHAVIOUR_STOP);
    }
    /* Seek mode: the same pivot after the same three window ends. */
    pc.mode = CFQL_MODE_SEEK;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    pivots = 0u;
    for (t = 0; t < 3u * 64u + 47u; t++) {
        b = cfql_robot_cfql_step(&rc, &seen, &w);
        pivots += (b == CFQL_BEHAVIOUR_WANDER);
        CHECK(b == ((t >= 3u * 64u - 1u) ? CFQL_BEHAVIOUR_WANDER : CFQL_BEHAVIOUR_SEEK));
    }
    CHECK(pivots == 48u);
    /* Avoid mode: the OA layer drives at every step. */
    pc.mode = CFQL_MODE_AVOID;
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (t = 0; t < 1000u; t++) {
        CHECK(cfql_robot_cfql_step(&rc, &seen, &w) == CFQL_BEHAVIOUR_AVOID);
    }
    /* Escape reflex: the 4th pinned step starts a left pivot (right IR
     * higher) of 64 steps; the learner remembers nothing meanwhile. */
    CHECK(cfql_robot_cfql_init(&rc, &pc) == CFQL_OK);
    for (t = 0; t < 3u; t++) {
        CHECK(cfql_robot_cfql_step(&rc, &pinned, &w) == CFQL_BEHAVIOUR_AVOID);
        CHECK(rc.avoid.has_last != 0u);
    }
    for (t = 0; t < 64u; t++) {
        CHECK(cfql_robot_cfql_step(&rc, &pinned, &w) == CFQL_BEHAVIOUR_AVOID);
        CHECK(w.left == -40 && w.right == 40);
        CHECK(rc.avoid.has_last == 0u);
        CHECK(t == 0u ? 1 : (rc.last_learned & CFQL_LEARNED_AVOID) == 0u);
    }
    CHECK(cfql_robot_cfql_step(&rc, &pinned, &w) == CFQL_BEHAVIOUR_AVOID);
    CHECK(rc.avoid.has_last != 0u);
}

int main(void)
{
    test_params();
    test_set_seeds();
    test_null_step();
    test_rewards();
    test_learning_order();
    test_no_gap();
    test_seek_prior_and_frozen();
    test_frozen_tables();
    test_modes_and_limits();
    test_batch_ql();
    test_batch_fql();
    test_batch_cfql();
    test_unstick_and_escape();
    if (failures) {
        fprintf(stderr, "test_robot: %d failure(s)\n", failures);
        return EXIT_FAILURE;
    }
    printf("test_robot: ok\n");
    return EXIT_SUCCESS;
}
