/*
 * fuzz_ql.c - libFuzzer harness of the float tabular Q-learner (cfql/ql.h).
 *
 * Input: a parameter struct (defaults with fuzzer-chosen fields replaced by
 * raw bytes, so NaN, infinities and out-of-range values reach init()), then
 * a stream of steps, each (in0, in1, reward) or an explicit transition for
 * cfql_ql_update() with possibly out-of-range indices.
 *
 * Invariants (abort on violation):
 *  - init() returns 0 or a negative status; it rejects every struct outside
 *    the documented ranges (0 < alpha <= 1, 0 <= gamma < 1,
 *    0 <= epsilon <= 1, low <= high) and accepts the defaults;
 *  - state() is 3 * level(in0) + level(in1) (Table 1), act() and greedy()
 *    return an action 0..2, greedy() is the lowest-index argmax, and with
 *    epsilon = 0 act() is greedy;
 *  - learn() changes exactly the remembered entry, by eq. (1) (checked
 *    against a double-precision shadow), update() with an index out of range
 *    changes nothing;
 *  - every q-value is finite and inside the invariant box of eq. (1):
 *    [min(0, r_min / (1 - gamma)), max(0, r_max / (1 - gamma))].
 */
#include "fuzz_util.h"

#include "cfql/ql.h"

static uint8_t level_of(uint16_t v, uint16_t low, uint16_t high)
{
    if (v <= low) {
        return 0u;
    }
    return (v > high) ? 2u : 1u;
}

static int params_valid(const cfql_ql_params_t *p)
{
    return (p->alpha > 0.0f && p->alpha <= 1.0f) && (p->gamma >= 0.0f && p->gamma < 1.0f) &&
           (p->epsilon >= 0.0f && p->epsilon <= 1.0f) && (p->low <= p->high);
}

static void read_params(cfql_fz_t *f, cfql_ql_params_t *p)
{
    uint8_t mask = cfql_fz_u8(f);
    *p = cfql_ql_default_params(100u, 300u);
    if (mask & 1u) {
        p->alpha = cfql_fz_float_bits(f);
    }
    if (mask & 2u) {
        p->gamma = cfql_fz_float_bits(f);
    }
    if (mask & 4u) {
        p->epsilon = cfql_fz_float_bits(f);
    }
    if (mask & 8u) {
        p->low = cfql_fz_u16(f);
    }
    if (mask & 16u) {
        p->high = cfql_fz_u16(f);
    }
    if (mask & 32u) {
        p->seed = cfql_fz_u32(f);
    }
}

static void check_table(const cfql_ql_t *s, double lo, double hi)
{
    uint8_t i;
    uint8_t k;
    /* Slack for float rounding: a few ulps of the bound's magnitude. */
    double slack = 1e-4 * (1.0 + (hi - lo));
    for (i = 0; i < CFQL_STATES; ++i) {
        for (k = 0; k < CFQL_ACTIONS; ++k) {
            double q = s->q[i][k];
            CFQL_FZ_CHECK(isfinite(q), "q[%u][%u] is not finite", i, k);
            CFQL_FZ_CHECK(q >= lo - slack && q <= hi + slack,
                          "q[%u][%u] = %g outside the eq. (1) box [%g, %g]", i, k, q, lo, hi);
        }
    }
}

static void check_greedy(const cfql_ql_t *s, uint8_t state)
{
    uint8_t g = cfql_ql_greedy(s, state);
    uint8_t k;
    CFQL_FZ_CHECK(g < CFQL_ACTIONS, "greedy returned %u", g);
    for (k = 0; k < CFQL_ACTIONS; ++k) {
        CFQL_FZ_CHECK(s->q[state][k] <= s->q[state][g], "greedy %u is not an argmax", g);
        if (k < g) {
            CFQL_FZ_CHECK(s->q[state][k] < s->q[state][g], "greedy tie not broken to lowest");
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cfql_fz_t f;
    cfql_ql_params_t p;
    cfql_ql_t s;
    cfql_ql_t before;
    double r_min = 0.0;
    double r_max = 0.0;
    unsigned step;
    int rc;

    cfql_fz_start(&f, data, size);
    read_params(&f, &p);
    rc = cfql_ql_init(&s, &p);
    CFQL_FZ_CHECK_STATUS(rc);
    if (!params_valid(&p)) {
        CFQL_FZ_CHECK(rc < 0, "init accepted invalid params (alpha %g gamma %g eps %g low %u high %u)",
                      (double)p.alpha, (double)p.gamma, (double)p.epsilon, p.low, p.high);
        return 0;
    }
    CFQL_FZ_CHECK(rc == 0, "init rejected valid params (rc %d)", rc);
    CFQL_FZ_CHECK(cfql_ql_init(NULL, &p) < 0 && cfql_ql_init(&s, NULL) < 0, "NULL accepted");
    rc = cfql_ql_init(&s, &p);
    CFQL_FZ_CHECK(rc == 0, "re-init failed");

    for (step = 0; step < CFQL_FZ_MAX_STEPS && cfql_fz_left(&f) > 0; ++step) {
        uint8_t op = cfql_fz_u8(&f);
        uint16_t in0 = cfql_fz_sensor(&f);
        uint16_t in1 = cfql_fz_sensor(&f);
        /* Rewards in [-4, 4): the paper's are -2..+2. */
        float reward = (float)(int8_t)cfql_fz_u8(&f) / 32.0f;
        uint8_t state = cfql_ql_state(&s, in0, in1);
        uint8_t want_state = (uint8_t)(3u * level_of(in0, p.low, p.high) + level_of(in1, p.low, p.high));
        CFQL_FZ_CHECK(state == want_state, "state(%u, %u) = %u, expected %u", in0, in1, state,
                      want_state);
        check_greedy(&s, state);
        if (reward < r_min) {
            r_min = reward;
        }
        if (reward > r_max) {
            r_max = reward;
        }
        before = s;
        if ((op & 3u) == 3u) {
            /* Explicit transition; indices deliberately reach past the table. */
            uint8_t st = (uint8_t)(cfql_fz_u8(&f) % 12u);
            uint8_t a = (uint8_t)(cfql_fz_u8(&f) % 5u);
            uint8_t nx = (uint8_t)(cfql_fz_u8(&f) % 12u);
            cfql_ql_update(&s, st, a, reward, nx);
            if (st >= CFQL_STATES || a >= CFQL_ACTIONS || nx >= CFQL_STATES) {
                CFQL_FZ_CHECK(memcmp(before.q, s.q, sizeof s.q) == 0,
                              "update with an index out of range changed the table");
            }
        } else if (op & 1u) {
            uint8_t a = cfql_ql_act(&s, in0, in1);
            CFQL_FZ_CHECK(a < CFQL_ACTIONS, "act returned %u", a);
            CFQL_FZ_CHECK(s.has_last && s.last_state == state && s.last_action == a,
                          "act did not remember (s, a)");
            if (p.epsilon == 0.0f) {
                /* Ties among maximal q-values are broken at random, so a greedy act must
                 * pick an action of maximal q-value, not necessarily greedy()'s index. */
                uint8_t g = cfql_ql_greedy(&s, state);
                CFQL_FZ_CHECK(s.q[state][a] == s.q[state][g], "epsilon 0 but act not greedy");
            }
            CFQL_FZ_CHECK(memcmp(before.q, s.q, sizeof s.q) == 0, "act changed the table");
        } else {
            uint8_t i;
            uint8_t k;
            cfql_ql_learn(&s, reward, in0, in1);
            CFQL_FZ_CHECK(!s.has_last, "learn left has_last set");
            for (i = 0; i < CFQL_STATES; ++i) {
                for (k = 0; k < CFQL_ACTIONS; ++k) {
                    int remembered = before.has_last && i == before.last_state &&
                                     k == before.last_action;
                    if (remembered) {
                        /* Double-precision shadow of eq. (1). */
                        double q0 = before.q[i][k];
                        const float *nq = before.q[state];
                        double best = nq[0] > nq[1] ? nq[0] : nq[1];
                        double want;
                        best = best > nq[2] ? best : nq[2];
                        want = q0 + (double)p.alpha * ((double)reward + (double)p.gamma * best - q0);
                        CFQL_FZ_CHECK(fabs(s.q[i][k] - want) <= 1e-5 * (1.0 + fabs(q0) + fabs(best) + 4.0),
                                      "eq. (1) gives %g, learn gave %g", want, (double)s.q[i][k]);
                    } else {
                        CFQL_FZ_CHECK(memcmp(&s.q[i][k], &before.q[i][k], sizeof(float)) == 0,
                                      "learn changed q[%u][%u], not the remembered entry", i, k);
                    }
                }
            }
        }
        check_table(&s, r_min / (1.0 - (double)p.gamma), r_max / (1.0 - (double)p.gamma));
    }
    return 0;
}
