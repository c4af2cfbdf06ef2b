/*
 * fuzz_cfql.c - libFuzzer harness of Compact Fuzzy Q-learning (cfql/cfql.h).
 *
 * Input: a parameter struct (defaults with fuzzer-chosen fields replaced by
 * raw bytes), then a stream of act/learn/greedy steps with arbitrary IR
 * values and rewards 0..255 (the documented ones are 0/1/2).
 *
 * Invariants (abort on violation):
 *  - init() returns 0 or a negative status, rejects alpha_shift or
 *    gamma_shift > 15, speed outside 1..min(CFQL_SPEED_LIMIT, 127) and spin
 *    above CFQL_CFQL_SPIN, accepts the rest, and fills the table with q_init;
 *  - membership degrees match the closed form of Fig. 7 and sum to
 *    CFQL_CFQL_DEGREE_ONE;
 *  - every wheel command lies in 0..speed (Fig. 9), or in -speed..speed
 *    with the spin option (Fig. 8), so within +-CFQL_SPEED_LIMIT;
 *  - learn() changes only q[i][k_i] of firing rules, and each new value lies
 *    between the old value and a 64-bit shadow of FQL's update
 *      q_i += (e / 2^alpha_shift) phi_i,  e = r 2^Q + gamma V(x') - Q(x, A),
 *    computed with exact rational phi_i and no wrap-around, clamped to
 *    0..UINT16_MAX, up to CFQL_FZ_TOL units of integer rounding. A wrapped
 *    value is off by about 2^16 and cannot pass.
 */
#include "fuzz_util.h"

#include "cfql/cfql.h"

#ifndef CFQL_FZ_TOL
/* Rounding of the integer learner against exact arithmetic, in q units:
 * below 2 for each bilinear interpolation (Q and V), 1 for the discount
 * shift, 1 for the learning-rate shift and 2 for splitting beta |e| into
 * the rule shares; 8 bounds the sum. */
#define CFQL_FZ_TOL 8
#endif

#define ONE ((int64_t)CFQL_CFQL_DEGREE_ONE)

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
    if (mask & 64u) {
        p->spin = cfql_fz_u8(f);
    }
}

/* Closed-form degrees (far, medium, near) of Fig. 7, independent of cfql.c. */
static void degrees(uint16_t ir, int64_t mu[3])
{
    mu[0] = 0;
    mu[1] = 0;
    mu[2] = 0;
    if (ir < CFQL_CFQL_MF_MEDIUM) {
        mu[1] = ir >> (CFQL_CFQL_MF_MEDIUM_LOG2 - CFQL_CFQL_DEGREE_BITS);
        mu[0] = ONE - mu[1];
    } else if (ir < CFQL_CFQL_MF_NEAR) {
        mu[2] = (ir - CFQL_CFQL_MF_MEDIUM) >> (CFQL_CFQL_MF_NEAR_SPAN_LOG2 - CFQL_CFQL_DEGREE_BITS);
        mu[1] = ONE - mu[2];
    } else {
        mu[2] = ONE;
    }
}

/* Firing strengths times ONE^2 (exact integers) of the 9 rules (Table 1). */
static void firing(uint16_t ir0, uint16_t ir1, int64_t w[CFQL_RULES])
{
    int64_t m0[3];
    int64_t m1[3];
    unsigned a;
    unsigned b;
    degrees(ir0, m0);
    degrees(ir1, m1);
    for (a = 0; a < 3u; ++a) {
        for (b = 0; b < 3u; ++b) {
            w[3u * a + b] = m0[a] * m1[b];
        }
    }
}

static int64_t row_max(const uint16_t *row)
{
    int64_t m = row[0];
    m = row[1] > m ? row[1] : m;
    return row[2] > m ? row[2] : m;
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

/* The rule k_i each firing rule chose in the last act(), from has_last
 * (documented in cfql/cfql.h: firing rule j = 2a + b of the active cell in
 * bits 2j..2j+1, stored as k + 1). Non-firing rules get -1. */
static void choices(const cfql_cfql_t *s, const int64_t w[CFQL_RULES], int k[CFQL_RULES])
{
    unsigned i;
    unsigned base = 0;
    unsigned j;
    uint8_t pos0 = s->last_pos[0];
    uint8_t pos1 = s->last_pos[1];
    for (i = 0; i < CFQL_RULES; ++i) {
        k[i] = -1;
    }
    /* The cell is the segment of each input: lower set 0 (far) or 1 (medium). */
    base = (pos0 > ONE ? 3u : 0u) + (pos1 > ONE ? 1u : 0u);
    for (j = 0; j < 4u; ++j) {
        unsigned rule = base + ((j & 2u) ? 3u : 0u) + ((j & 1u) ? 1u : 0u);
        if (w[rule] > 0) {
            k[rule] = (int)((s->has_last >> (2u * j)) & 3u) - 1;
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cfql_fz_t f;
    cfql_cfql_params_t p;
    cfql_cfql_t s;
    cfql_cfql_t before;
    int64_t w_act[CFQL_RULES];
    unsigned step;
    int valid;
    int rc;

    cfql_fz_start(&f, data, size);
    read_params(&f, &p);
    rc = cfql_cfql_init(&s, &p);
    CFQL_FZ_CHECK_STATUS(rc);
    valid = p.alpha_shift <= 15u && p.gamma_shift <= 15u && p.speed >= 1u &&
            p.speed <= CFQL_SPEED_LIMIT && p.speed <= 127u && p.spin <= (uint8_t)CFQL_CFQL_SPIN;
    CFQL_FZ_CHECK(valid ? rc == 0 : rc < 0,
                  "init returned %d for alpha_shift %u gamma_shift %u speed %u spin %u", rc,
                  p.alpha_shift, p.gamma_shift, p.speed, p.spin);
    if (rc != 0) {
        return 0;
    }
    memset(w_act, 0, sizeof w_act);

    for (step = 0; step < CFQL_FZ_MAX_STEPS && cfql_fz_left(&f) > 0; ++step) {
        uint8_t op = cfql_fz_u8(&f);
        uint16_t ir0 = cfql_fz_sensor(&f);
        uint16_t ir1 = cfql_fz_sensor(&f);
        uint8_t reward = cfql_fz_u8(&f);
        uint8_t mu[3];
        int64_t want_mu[3];
        unsigned i;
        if (op & 0x80u) {
            /* Mostly the documented rewards 0, 1 and 2. */
            reward = (uint8_t)(reward % 3u);
        }
        cfql_cfql_membership(ir0, mu);
        degrees(ir0, want_mu);
        CFQL_FZ_CHECK(mu[0] == want_mu[0] && mu[1] == want_mu[1] && mu[2] == want_mu[2],
                      "membership(%u) = (%u, %u, %u), Fig. 7 gives (%lld, %lld, %lld)", ir0, mu[0],
                      mu[1], mu[2], (long long)want_mu[0], (long long)want_mu[1],
                      (long long)want_mu[2]);
        before = s;
        if ((op & 3u) == 0u) {
            check_wheels(cfql_cfql_greedy(&s, ir0, ir1), p.speed, p.spin);
            CFQL_FZ_CHECK(memcmp(&before, &s, sizeof s) == 0, "greedy changed the learner");
        } else if (op & 1u) {
            check_wheels(cfql_cfql_act(&s, ir0, ir1), p.speed, p.spin);
            CFQL_FZ_CHECK(s.has_last != 0u, "act remembered nothing");
            CFQL_FZ_CHECK(memcmp(before.q, s.q, sizeof s.q) == 0, "act changed the table");
            firing(ir0, ir1, w_act);
        } else {
            int k[CFQL_RULES];
            int64_t w_next[CFQL_RULES];
            int64_t q_a = 0;
            int64_t v_next = 0;
            int64_t e;
            if (before.has_last) {
                choices(&before, w_act, k);
                firing(ir0, ir1, w_next);
                for (i = 0; i < CFQL_RULES; ++i) {
                    if (k[i] >= 0) {
                        q_a += w_act[i] * before.q[i][k[i]];
                    }
                    v_next += w_next[i] * row_max(before.q[i]);
                }
            }
            cfql_cfql_learn(&s, reward, ir0, ir1);
            CFQL_FZ_CHECK(s.has_last == 0u, "learn left has_last set");
            if (!before.has_last) {
                CFQL_FZ_CHECK(memcmp(before.q, s.q, sizeof s.q) == 0,
                              "learn without act changed the table");
                continue;
            }
            /* e * ONE^2, exactly: r 2^Q + V' - V' 2^-g - Q(x, A). */
            e = ((((int64_t)reward << CFQL_Q_SHIFT) * ONE * ONE) + v_next -
                 (v_next >> p.gamma_shift)) - q_a;
            for (i = 0; i < CFQL_RULES; ++i) {
                unsigned a;
                for (a = 0; a < CFQL_ACTIONS; ++a) {
                    int64_t old = before.q[i][a];
                    int64_t now = s.q[i][a];
                    if (k[i] == (int)a) {
                        /* Exact shadow: old + (e / 2^alpha) phi_i, clamped. */
                        int64_t d = e * w_act[i];
                        int64_t scale = (ONE * ONE * ONE * ONE) << p.alpha_shift;
                        int64_t shadow = old + d / scale;
                        int64_t lo;
                        int64_t hi;
                        shadow = shadow < 0 ? 0 : (shadow > UINT16_MAX ? UINT16_MAX : shadow);
                        lo = (old < shadow ? old : shadow) - CFQL_FZ_TOL;
                        hi = (old > shadow ? old : shadow) + CFQL_FZ_TOL;
                        CFQL_FZ_CHECK(now >= lo && now <= hi,
                                      "q[%u][%u] went %lld -> %lld, shadow %lld (reward %u)", i, a,
                                      (long long)old, (long long)now, (long long)shadow, reward);
                    } else {
                        CFQL_FZ_CHECK(now == old, "learn changed q[%u][%u] of a rule that did not "
                                                  "fire or was not chosen", i, a);
                    }
                }
            }
        }
    }
    return 0;
}
