/*
 * fuzz_cql.c - libFuzzer harness of compact integer Q-learning (cfql/cql.h).
 *
 * Input: a parameter struct (defaults with fuzzer-chosen fields replaced by
 * raw bytes), then a stream of act/learn/update steps with arbitrary input
 * values and rewards 0..255 (the documented ones are 0/1/4).
 *
 * Invariants (abort on violation):
 *  - init() returns 0 or a negative status, rejects alpha_shift or
 *    gamma_shift > 15 and low > high, accepts everything else, and fills the
 *    table with q_init;
 *  - state() is Table 1's 3 * level(in0) + level(in1); act() and greedy()
 *    return 0..2, greedy() is the lowest-index argmax;
 *  - every update equals a 64-bit shadow of the integer eq. (1),
 *      target = r 2^CFQL_Q_SHIFT + best - floor(best / 2^gamma_shift),
 *      q' = clamp(q + sign(e) floor(|e| / 2^alpha_shift), 0, UINT16_MAX),
 *    computed without any wrap-around, so a wrapped value can never pass;
 *    no other entry changes.
 */
#include "fuzz_util.h"

#include "cfql/cql.h"

static uint8_t level_of(uint16_t v, uint16_t low, uint16_t high)
{
    if (v <= low) {
        return 0u;
    }
    return (v > high) ? 2u : 1u;
}

static void read_params(cfql_fz_t *f, cfql_cql_params_t *p)
{
    uint8_t mask = cfql_fz_u8(f);
    *p = cfql_cql_default_params(0u, 1u);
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
        p->low = cfql_fz_u16(f);
    }
    if (mask & 16u) {
        p->high = cfql_fz_u16(f);
    }
    if (mask & 32u) {
        p->seed = cfql_fz_u32(f);
    }
    if (mask & 64u) {
        p->q_init = cfql_fz_u16(f);
    }
}

/* The 64-bit shadow of one integer eq. (1) update of q[state][action]. */
static uint16_t shadow_update(const uint16_t q[CFQL_STATES][CFQL_ACTIONS], const cfql_cql_params_t *p,
                              uint8_t state, uint8_t action, uint8_t reward, uint8_t next_state)
{
    int64_t best = q[next_state][0];
    int64_t target;
    int64_t e;
    int64_t v;
    best = q[next_state][1] > best ? q[next_state][1] : best;
    best = q[next_state][2] > best ? q[next_state][2] : best;
    target = ((int64_t)reward << CFQL_Q_SHIFT) + best - (best >> p->gamma_shift);
    e = target - (int64_t)q[state][action];
    v = (int64_t)q[state][action] + (e >= 0 ? (e >> p->alpha_shift) : -((-e) >> p->alpha_shift));
    return (uint16_t)(v < 0 ? 0 : (v > UINT16_MAX ? UINT16_MAX : v));
}

static void check_one_change(const cfql_cql_t *before, const cfql_cql_t *after, int changed_s,
                             int changed_a, uint16_t want)
{
    unsigned i;
    unsigned k;
    for (i = 0; i < CFQL_STATES; ++i) {
        for (k = 0; k < CFQL_ACTIONS; ++k) {
            if ((int)i == changed_s && (int)k == changed_a) {
                CFQL_FZ_CHECK(after->q[i][k] == want,
                              "q[%u][%u]: 64-bit shadow gives %u, update gave %u (was %u)", i, k,
                              want, after->q[i][k], before->q[i][k]);
            } else {
                CFQL_FZ_CHECK(after->q[i][k] == before->q[i][k], "q[%u][%u] changed unexpectedly",
                              i, k);
            }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cfql_fz_t f;
    cfql_cql_params_t p;
    cfql_cql_t s;
    cfql_cql_t before;
    unsigned step;
    int valid;
    int rc;

    cfql_fz_start(&f, data, size);
    read_params(&f, &p);
    rc = cfql_cql_init(&s, &p);
    CFQL_FZ_CHECK_STATUS(rc);
    valid = p.alpha_shift <= 15u && p.gamma_shift <= 15u && p.low <= p.high;
    CFQL_FZ_CHECK(valid ? rc == 0 : rc < 0, "init returned %d for alpha_shift %u gamma_shift %u low %u high %u",
                  rc, p.alpha_shift, p.gamma_shift, p.low, p.high);
    if (rc != 0) {
        return 0;
    }
    {
        unsigned i;
        unsigned k;
        for (i = 0; i < CFQL_STATES; ++i) {
            for (k = 0; k < CFQL_ACTIONS; ++k) {
                CFQL_FZ_CHECK(s.q[i][k] == p.q_init, "table not filled with q_init");
            }
        }
    }

    for (step = 0; step < CFQL_FZ_MAX_STEPS && cfql_fz_left(&f) > 0; ++step) {
        uint8_t op = cfql_fz_u8(&f);
        uint16_t in0 = cfql_fz_sensor(&f);
        uint16_t in1 = cfql_fz_sensor(&f);
        uint8_t reward = cfql_fz_u8(&f);
        uint8_t state = cfql_cql_state(&s, in0, in1);
        uint8_t g;
        if (op & 0x80u) {
            /* Mostly the documented rewards 0, 1 and 4. */
            static const uint8_t paper[4] = {0u, 1u, 4u, 4u};
            reward = paper[reward & 3u];
        }
        CFQL_FZ_CHECK(state == 3u * level_of(in0, p.low, p.high) + level_of(in1, p.low, p.high),
                      "state(%u, %u) = %u", in0, in1, state);
        g = cfql_cql_greedy(&s, state);
        CFQL_FZ_CHECK(g < CFQL_ACTIONS && s.q[state][g] >= s.q[state][0] &&
                          s.q[state][g] >= s.q[state][1] && s.q[state][g] >= s.q[state][2],
                      "greedy %u is not an argmax", g);
        before = s;
        if ((op & 3u) == 3u) {
            uint8_t st = (uint8_t)(cfql_fz_u8(&f) % 12u);
            uint8_t a = (uint8_t)(cfql_fz_u8(&f) % 5u);
            uint8_t nx = (uint8_t)(cfql_fz_u8(&f) % 12u);
            cfql_cql_update(&s, st, a, reward, nx);
            if (st >= CFQL_STATES || a >= CFQL_ACTIONS || nx >= CFQL_STATES) {
                check_one_change(&before, &s, -1, -1, 0u);
            } else {
                check_one_change(&before, &s, st, a, shadow_update(before.q, &p, st, a, reward, nx));
            }
        } else if (op & 1u) {
            uint8_t a = cfql_cql_act(&s, in0, in1);
            CFQL_FZ_CHECK(a < CFQL_ACTIONS, "act returned %u", a);
            CFQL_FZ_CHECK(s.has_last && s.last_state == state && s.last_action == a,
                          "act did not remember (s, a)");
            if (p.epsilon == 0u) {
                CFQL_FZ_CHECK(a == g, "epsilon 0 but act not greedy");
            }
            check_one_change(&before, &s, -1, -1, 0u);
        } else {
            cfql_cql_learn(&s, reward, in0, in1);
            CFQL_FZ_CHECK(!s.has_last, "learn left has_last set");
            if (before.has_last) {
                check_one_change(&before, &s, before.last_state, before.last_action,
                                 shadow_update(before.q, &p, before.last_state, before.last_action,
                                               reward, state));
            } else {
                check_one_change(&before, &s, -1, -1, 0u);
            }
        }
    }
    return 0;
}
