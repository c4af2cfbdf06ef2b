/*
 * test_cfql_reference.c - the tuned CFQL (core/src/cfql.c) against the plain
 * reference (cfql_reference.c), bit for bit: the same state after every
 * call and the same outputs, over random parameters and random call
 * sequences whose IR values favour the segment ends, where the one-rule and
 * two-rule paths and the cell normalisation run. It runs in every build of
 * core/scripts/test_options.py, so each compile-time option is covered.
 */
#include <string.h>

#include "cfql/cfql.h"
#include "cfql_reference.h"
#include "test_util.h"

#define RUNS 300
#define CALLS 3000

/* IR values: mostly the ends of the segments and their neighbours, where
 * a degree is 0 or crosses a step, else any 16-bit value. */
static uint16_t draw_ir(cfql_rng_t *rng)
{
    static const uint16_t ends[10] = {0u,
                                      1u,
                                      CFQL_CFQL_MF_MEDIUM - 1u,
                                      CFQL_CFQL_MF_MEDIUM,
                                      CFQL_CFQL_MF_MEDIUM + 1u,
                                      CFQL_CFQL_MF_NEAR - 1u,
                                      CFQL_CFQL_MF_NEAR,
                                      CFQL_CFQL_MF_NEAR + 1u,
                                      1023u,
                                      65535u};
    uint32_t x = cfql_rng_next(rng);
    switch (x & 3u) {
    case 0u:
        return ends[(x >> 8) % 10u];
    case 1u: /* a multiple of the degree step: a degree of exactly 0 */
        return (uint16_t)(((x >> 8) % 3u) << (CFQL_CFQL_MF_MEDIUM_LOG2 - CFQL_CFQL_DEGREE_BITS));
    case 2u:
        return (uint16_t)((x >> 8) % (CFQL_CFQL_MF_NEAR + 8u));
    default:
        return (uint16_t)(x >> 16);
    }
}

static cfql_cfql_params_t draw_params(cfql_rng_t *rng)
{
    cfql_cfql_params_t p = cfql_cfql_default_params();
    uint32_t x = cfql_rng_next(rng);
    uint8_t speed_max = (CFQL_SPEED_LIMIT > 127) ? 127u : (uint8_t)CFQL_SPEED_LIMIT;
    if ((x & 1u) != 0u) { /* half the runs away from the defaults */
        p.alpha_shift = (uint8_t)((x >> 1) & 15u);
        p.gamma_shift = (uint8_t)((x >> 5) & 15u);
        p.epsilon = (uint8_t)(x >> 9);
        p.speed = (uint8_t)(1u + (x >> 17) % speed_max);
        p.spin = (uint8_t)((x >> 25) & (uint32_t)CFQL_CFQL_SPIN);
        p.q_init = (uint16_t)(cfql_rng_next(rng) % (CFQL_CFQL_Q_MAX + 1u));
    }
    if (CFQL_CFQL_SCHEDULE && (x & 0x0C000000u) != 0u) { /* three runs in four: a schedule */
        uint32_t y = cfql_rng_next(rng);
        p.decay_period = (uint16_t)(1u + (y & 63u)); /* short, so it fires often */
        p.epsilon_min = (uint8_t)((y >> 6) & 15u);
        p.alpha_shift_max = (uint8_t)((y >> 10) & 15u);
    }
    if ((x & 0x30000000u) == 0u) {
        p.epsilon = (uint8_t)(((x >> 30) != 0u) ? 255u : 0u);
    }
    p.seed = cfql_rng_next(rng);
    return p;
}

static int same_wheels(cfql_wheels_t a, cfql_wheels_t b)
{
    return a.left == b.left && a.right == b.right;
}

/* One random call on both learners; 1 when they still agree. */
static int one_call(cfql_cfql_t *s, cfql_cfql_t *r, cfql_rng_t *rng)
{
    uint32_t x = cfql_rng_next(rng);
    uint16_t ir0 = draw_ir(rng);
    uint16_t ir1 = draw_ir(rng);
    uint8_t reward = (uint8_t)(((x >> 8) & 15u) == 0u ? 255u : (x >> 12) % 3u);
    uint8_t choice[CFQL_RULES];
    uint8_t mu[3];
    uint8_t want_mu[3];
    unsigned i;
    int same = 1;
    switch (x & 7u) {
    case 0u:
    case 1u:
        same = same_wheels(cfql_cfql_act(s, ir0, ir1), cfql_ref_act(r, ir0, ir1));
        break;
    case 2u:
        for (i = 0; i < CFQL_RULES; ++i) {
            choice[i] = (uint8_t)(cfql_rng_next(rng) % 4u); /* 3: out of range, taken as 0 */
        }
        same = same_wheels(cfql_cfql_act_choice(s, ir0, ir1, choice),
                           cfql_ref_act_choice(r, ir0, ir1, choice));
        break;
    case 3u:
        same = same_wheels(cfql_cfql_greedy(s, ir0, ir1), cfql_ref_greedy(r, ir0, ir1)) &&
               cfql_cfql_value(s, ir0, ir1) == cfql_ref_value(r, ir0, ir1) &&
               cfql_cfql_last_q(s) == ((r->has_last == 0u) ? 0u : r->last_q);
        break;
    case 4u:
    case 5u:
        cfql_cfql_learn(s, reward, ir0, ir1);
        cfql_ref_learn(r, reward, ir0, ir1);
        break;
    case 6u:
        same = same_wheels(cfql_cfql_step(s, reward, ir0, ir1), cfql_ref_step(r, reward, ir0, ir1));
        break;
    default: /* forget, or write has_last = 1 (no slot valid): both skip the next learn */
        s->has_last = r->has_last = (uint8_t)((x >> 8) & 1u);
        break;
    }
    cfql_cfql_membership(ir0, mu);
    cfql_ref_membership(ir0, want_mu);
    return same && cfql_ref_same_state(s, r) && memcmp(mu, want_mu, sizeof mu) == 0 &&
           cfql_cfql_position(ir1) == cfql_ref_position(ir1);
}

static void test_random_sequences(void)
{
    cfql_rng_t rng;
    int run;
    cfql_rng_seed(&rng, 20240601u);
    for (run = 0; run < RUNS; ++run) {
        cfql_cfql_params_t p = draw_params(&rng);
        cfql_cfql_t s;
        cfql_cfql_t r;
        int call;
        memset(&s, 0, sizeof s);
        memset(&r, 0, sizeof r);
        CHECK_EQ_INT(cfql_cfql_init(&s, &p), CFQL_OK);
        CHECK_EQ_INT(cfql_ref_init(&r, &p), CFQL_OK);
        for (call = 0; call < CALLS; ++call) {
            if (!one_call(&s, &r, &rng)) {
                fprintf(stderr, "run %d call %d: the tuned and the reference CFQL differ\n",
                        run, call);
                CHECK(0);
                break;
            }
        }
    }
}

/* init() of both on parameters one field out of range, and the NULLs. */
static void test_init_agrees(void)
{
    cfql_cfql_t s;
    cfql_cfql_t r;
    unsigned field;
    unsigned value;
    CHECK_EQ_INT(cfql_ref_init(NULL, NULL), cfql_cfql_init(NULL, NULL));
    for (field = 0; field < 7u; ++field) {
        for (value = 0; value < 256u; value += 3u) {
            cfql_cfql_params_t p = cfql_cfql_default_params();
            uint8_t *b = (field == 0u) ? &p.alpha_shift
                         : (field == 1u) ? &p.gamma_shift
                         : (field == 2u) ? &p.speed
                         : (field == 3u) ? &p.spin
                         : (field == 4u) ? &p.epsilon
                         : (field == 5u) ? &p.epsilon_min : &p.alpha_shift_max;
            p.decay_period = (uint16_t)(value * 255u);
            *b = (uint8_t)value;
            p.q_init = (uint16_t)(value * 257u);
            memset(&s, 0, sizeof s);
            memset(&r, 0, sizeof r);
            CHECK_EQ_INT(cfql_ref_init(&r, &p), cfql_cfql_init(&s, &p));
            CHECK(cfql_ref_same_state(&s, &r));
        }
    }
}

int main(void)
{
    test_init_agrees();
    test_random_sequences();
    CFQL_TEST_END();
}
