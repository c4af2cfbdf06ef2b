/*
 * fuzz_cfql.c - libFuzzer harness of Compact Fuzzy Q-learning (cfql/cfql.h).
 *
 * Input: a parameter struct (defaults with fuzzer-chosen fields replaced by
 * raw bytes), then a stream of act/act_choice/greedy/learn/step calls with
 * arbitrary IR values and rewards 0..255 (the documented ones are 0/1/2).
 *
 * Invariants (abort on violation):
 *  - init() returns 0 or a negative status, rejects alpha_shift or
 *    gamma_shift > 15, speed outside 1..min(CFQL_SPEED_LIMIT, 127), spin
 *    above CFQL_CFQL_SPIN and a schedule's epsilon_min or alpha_shift_max
 *    above 15, accepts the rest;
 *  - every wheel command lies in 0..speed (Fig. 9), or in -speed..speed
 *    with the spin option (Fig. 8), so within +-CFQL_SPEED_LIMIT;
 *  - greedy() changes nothing, act() no q-value, learn() forgets the act();
 *  - after every call the learner's state, and every output, equals that of
 *    the plain reference CFQL (core/tests/cfql_reference.c) run on the same
 *    calls: its products and divisions cannot wrap and every value clamps,
 *    so a wrapped or mis-rounded value in the tuned learner cannot pass.
 */
#include "fuzz_util.h"

#include "cfql/cfql.h"
/* The reference is compiled into the harness: core/fuzz/run.sh builds each
 * harness from its one file and the library's sources. */
#include "../tests/cfql_reference.c"

static void read_params(cfql_fz_t *f, cfql_cfql_params_t *p)
{
    uint8_t mask = cfql_fz_u8(f);
    *p = cfql_cfql_default_params();
    if (mask & 1u) {
        p->alpha_shift = cfql_fz_u8(f);
    }
    if (mask & 2u) {
        p->gamma_shift = cfql_fz_u8(f);
    }
    if (mask & 4u) {
        p->epsilon = cfql_fz_u8(f);
    }
    if (mask & 8u) {
        p->speed = cfql_fz_u8(f);
    }
    if (mask & 16u) {
        p->seed = cfql_fz_u32(f);
    }
    if (mask & 32u) {
        p->q_init = cfql_fz_u16(f);
    }
    if (mask & 128u) { /* a decay schedule */
        p->decay_period = cfql_fz_u16(f);
        p->epsilon_min = cfql_fz_u8(f);
        p->alpha_shift_max = cfql_fz_u8(f);
    }
    if (mask & 64u) {
        p->spin = cfql_fz_u8(f);
    }
}

/* Fig. 9's non-negative actions blend to 0..speed; with spin the output is
 * mapped to Fig. 8's actions by 2 w - v, i.e. -speed..speed. */
static void check_wheels(cfql_wheels_t w, uint8_t speed, uint8_t spin)
{
    int lo = spin ? -(int)speed : 0;
    CFQL_FZ_CHECK(w.left >= lo && w.right >= lo && w.left <= speed && w.right <= speed &&
                      w.left <= CFQL_SPEED_LIMIT && w.right <= CFQL_SPEED_LIMIT &&
                      w.left >= -CFQL_SPEED_LIMIT && w.right >= -CFQL_SPEED_LIMIT,
                  "wheels (%d, %d) outside %d..%u (spin %u)", w.left, w.right, lo, speed, spin);
}

static int same_wheels(cfql_wheels_t a, cfql_wheels_t b)
{
    return a.left == b.left && a.right == b.right;
}

/* One call on the learner and the reference; the wheels checked, the rest
 * compared after it. */
static void one_call(cfql_fz_t *f, cfql_cfql_t *s, cfql_cfql_t *ref, const cfql_cfql_params_t *p)
{
    uint8_t op = cfql_fz_u8(f);
    uint16_t ir0 = cfql_fz_sensor(f);
    uint16_t ir1 = cfql_fz_sensor(f);
    uint8_t reward = cfql_fz_u8(f);
    cfql_cfql_t before = *s;
    uint8_t choice[CFQL_RULES];
    uint8_t mu[3];
    uint8_t want_mu[3];
    cfql_wheels_t w;
    unsigned i;
    if (op & 0x80u) {
        /* Mostly the documented rewards 0, 1 and 2. */
        reward = (uint8_t)(reward % 3u);
    }
    cfql_cfql_membership(ir0, mu);
    cfql_ref_membership(ir0, want_mu);
    CFQL_FZ_CHECK(memcmp(mu, want_mu, sizeof mu) == 0 &&
                      cfql_cfql_position(ir1) == cfql_ref_position(ir1),
                  "membership(%u) = (%u, %u, %u), the reference's (%u, %u, %u)", ir0, mu[0],
                  mu[1], mu[2], want_mu[0], want_mu[1], want_mu[2]);
    switch (op & 7u) {
    case 0u:
        w = cfql_cfql_greedy(s, ir0, ir1);
        CFQL_FZ_CHECK(same_wheels(w, cfql_ref_greedy(ref, ir0, ir1)), "greedy differs");
        CFQL_FZ_CHECK(memcmp(&before, s, sizeof *s) == 0, "greedy changed the learner");
        CFQL_FZ_CHECK(cfql_cfql_value(s, ir0, ir1) == cfql_ref_value(ref, ir0, ir1),
                      "value differs");
        break;
    case 1u:
    case 3u:
    case 5u:
        w = cfql_cfql_act(s, ir0, ir1);
        CFQL_FZ_CHECK(same_wheels(w, cfql_ref_act(ref, ir0, ir1)), "act differs");
        CFQL_FZ_CHECK(memcmp(before.q, s->q, sizeof s->q) == 0, "act changed the table");
        break;
    case 2u:
        for (i = 0; i < CFQL_RULES; ++i) {
            choice[i] = cfql_fz_u8(f); /* any byte: 3.. are taken as 0 */
        }
        w = cfql_cfql_act_choice(s, ir0, ir1, choice);
        CFQL_FZ_CHECK(same_wheels(w, cfql_ref_act_choice(ref, ir0, ir1, choice)),
                      "act_choice differs");
        break;
    case 7u:
        w = cfql_cfql_step(s, reward, ir0, ir1);
        CFQL_FZ_CHECK(same_wheels(w, cfql_ref_step(ref, reward, ir0, ir1)), "step differs");
        break;
    default:
        cfql_cfql_learn(s, reward, ir0, ir1);
        cfql_ref_learn(ref, reward, ir0, ir1);
        CFQL_FZ_CHECK(s->has_last == 0u, "learn left has_last set");
        w.left = w.right = 0; /* learn() has no command; 0 passes the check below */
        break;
    }
    check_wheels(w, p->speed, p->spin);
    CFQL_FZ_CHECK(cfql_ref_same_state(s, ref),
                  "op %u (ir %u, %u, reward %u): the state differs from the reference's", op & 7u,
                  ir0, ir1, reward);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cfql_fz_t f;
    cfql_cfql_params_t p;
    cfql_cfql_t s;
    cfql_cfql_t ref;
    unsigned step;
    int valid;
    int rc;

    cfql_fz_start(&f, data, size);
    read_params(&f, &p);
    memset(&s, 0, sizeof s);
    memset(&ref, 0, sizeof ref);
    rc = cfql_cfql_init(&s, &p);
    CFQL_FZ_CHECK_STATUS(rc);
    valid = p.alpha_shift <= 15u && p.gamma_shift <= 15u && p.speed >= 1u &&
            p.speed <= CFQL_SPEED_LIMIT && p.speed <= 127u && p.spin <= (uint8_t)CFQL_CFQL_SPIN &&
            p.epsilon_min <= 15u && p.alpha_shift_max <= 15u &&
            (CFQL_CFQL_SCHEDULE || p.decay_period == 0u);
    CFQL_FZ_CHECK(valid ? rc == 0 : rc < 0,
                  "init returned %d for alpha_shift %u gamma_shift %u speed %u spin %u", rc,
                  p.alpha_shift, p.gamma_shift, p.speed, p.spin);
    CFQL_FZ_CHECK(cfql_ref_init(&ref, &p) == rc && cfql_ref_same_state(&s, &ref),
                  "init differs from the reference's");
    if (rc != 0) {
        return 0;
    }
    for (step = 0; step < CFQL_FZ_MAX_STEPS && cfql_fz_left(&f) > 0; ++step) {
        one_call(&f, &s, &ref, &p);
    }
    return 0;
}
