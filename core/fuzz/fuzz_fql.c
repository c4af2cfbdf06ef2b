/*
 * fuzz_fql.c - libFuzzer harness of the float Fuzzy Q-learner (cfql/fql.h).
 *
 * Input: a parameter struct (defaults with fuzzer-chosen fields replaced by
 * raw bytes: NaN/inf gains, degenerate breakpoints, wheel speeds past the
 * limit), then a stream of act/learn/greedy steps with arbitrary IR values.
 *
 * Invariants (abort on violation):
 *  - init() returns 0 or a negative status, rejects every struct outside the
 *    documented ranges (0 < beta <= 1, 0 <= gamma < 1, 0 <= epsilon <= 1,
 *    mf_near > mf_medium, |actions| <= CFQL_SPEED_LIMIT) and accepts the
 *    defaults;
 *  - membership degrees lie in [0, 1] and sum to 1; firing strengths phi_i
 *    are >= 0 and sum to 1 (strong partition, Fig. 6);
 *  - every wheel command lies in the hull of the candidate actions (up to
 *    rounding) and so within +-CFQL_SPEED_LIMIT;
 *  - learn() changes only q[i][k_i] of the rules that fired, by
 *    beta * e * phi_i with e = r + gamma V(x') - Q(x, A) (double shadow);
 *  - no q-value, V(x) or Q(x, A) is ever NaN or infinite.
 */
#include "fuzz_util.h"

#include "cfql/fql.h"

static int params_valid(const cfql_fql_params_t *p)
{
    unsigned k;
    unsigned w;
    if (!(p->beta > 0.0f && p->beta <= 1.0f) || !(p->gamma >= 0.0f && p->gamma < 1.0f) ||
        !(p->epsilon >= 0.0f && p->epsilon <= 1.0f) || !(p->mf_near > p->mf_medium)) {
        return 0;
    }
    for (k = 0; k < CFQL_ACTIONS; ++k) {
        for (w = 0; w < 2u; ++w) {
            if (p->actions[k][w] > CFQL_SPEED_LIMIT || p->actions[k][w] < -CFQL_SPEED_LIMIT) {
                return 0;
            }
        }
    }
    return 1;
}

static void read_params(cfql_fz_t *f, cfql_fql_params_t *p)
{
    uint8_t mask = cfql_fz_u8(f);
    *p = cfql_fql_default_params();
    if (mask & 1u) {
        p->beta = cfql_fz_float_bits(f);
    }
    if (mask & 2u) {
        p->gamma = cfql_fz_float_bits(f);
    }
    if (mask & 4u) {
        p->epsilon = cfql_fz_float_bits(f);
    }
    if (mask & 8u) {
        p->mf_medium = cfql_fz_u16(f);
    }
    if (mask & 16u) {
        p->mf_near = cfql_fz_u16(f);
    }
    if (mask & 32u) {
        unsigned k;
        for (k = 0; k < CFQL_ACTIONS; ++k) {
            p->actions[k][0] = (int16_t)cfql_fz_u16(f);
            p->actions[k][1] = (int16_t)cfql_fz_u16(f);
        }
    }
    if (mask & 64u) {
        p->seed = cfql_fz_u32(f);
    }
}

static void check_wheels(const cfql_fql_params_t *p, cfql_wheels_t w)
{
    int lo[2] = {p->actions[0][0], p->actions[0][1]};
    int hi[2] = {p->actions[0][0], p->actions[0][1]};
    unsigned k;
    for (k = 1; k < CFQL_ACTIONS; ++k) {
        unsigned j;
        for (j = 0; j < 2u; ++j) {
            lo[j] = p->actions[k][j] < lo[j] ? p->actions[k][j] : lo[j];
            hi[j] = p->actions[k][j] > hi[j] ? p->actions[k][j] : hi[j];
        }
    }
    /* A(x) is a convex combination of the candidate actions; rounding to an
     * integer may add at most one unit. */
    CFQL_FZ_CHECK(w.left >= lo[0] - 1 && w.left <= hi[0] + 1 && w.right >= lo[1] - 1 &&
                      w.right <= hi[1] + 1,
                  "wheels (%d, %d) outside the action hull", w.left, w.right);
    CFQL_FZ_CHECK(w.left >= -CFQL_SPEED_LIMIT && w.left <= CFQL_SPEED_LIMIT &&
                      w.right >= -CFQL_SPEED_LIMIT && w.right <= CFQL_SPEED_LIMIT,
                  "wheels (%d, %d) beyond the speed limit", w.left, w.right);
}

static void check_fuzzy_sets(const cfql_fql_t *s, uint16_t ir0, uint16_t ir1)
{
    float mu[3];
    float phi[CFQL_RULES];
    double sum = 0.0;
    unsigned i;
    cfql_fql_membership(s, ir0, mu);
    for (i = 0; i < 3u; ++i) {
        CFQL_FZ_CHECK(mu[i] >= 0.0f && mu[i] <= 1.0f, "mu[%u](%u) = %g", i, ir0, (double)mu[i]);
        sum += mu[i];
    }
    CFQL_FZ_CHECK(fabs(sum - 1.0) <= 1e-5, "memberships of %u sum to %g", ir0, sum);
    cfql_fql_firing(s, ir0, ir1, phi);
    sum = 0.0;
    for (i = 0; i < CFQL_RULES; ++i) {
        CFQL_FZ_CHECK(phi[i] >= 0.0f && phi[i] <= 1.0f, "phi[%u] = %g", i, (double)phi[i]);
        sum += phi[i];
    }
    CFQL_FZ_CHECK(fabs(sum - 1.0) <= 1e-5, "firing strengths sum to %g", sum);
}

static void check_table(const cfql_fql_t *s)
{
    unsigned i;
    unsigned k;
    for (i = 0; i < CFQL_RULES; ++i) {
        for (k = 0; k < CFQL_ACTIONS; ++k) {
            CFQL_FZ_CHECK(isfinite(s->q[i][k]), "q[%u][%u] is not finite", i, k);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cfql_fz_t f;
    cfql_fql_params_t p;
    cfql_fql_t s;
    cfql_fql_t before;
    unsigned step;
    int rc;

    cfql_fz_start(&f, data, size);
    read_params(&f, &p);
    rc = cfql_fql_init(&s, &p);
    CFQL_FZ_CHECK_STATUS(rc);
    if (!params_valid(&p)) {
        CFQL_FZ_CHECK(rc < 0, "init accepted invalid params (beta %g gamma %g eps %g mf %u/%u)",
                      (double)p.beta, (double)p.gamma, (double)p.epsilon, p.mf_medium, p.mf_near);
        return 0;
    }
    if (rc < 0) {
        /* Stricter than the header (e.g. mf_medium = 0) is allowed. */
        return 0;
    }

    for (step = 0; step < CFQL_FZ_MAX_STEPS && cfql_fz_left(&f) > 0; ++step) {
        uint8_t op = cfql_fz_u8(&f);
        uint16_t ir0 = cfql_fz_sensor(&f);
        uint16_t ir1 = cfql_fz_sensor(&f);
        float reward = (float)(int8_t)cfql_fz_u8(&f) / 32.0f;
        check_fuzzy_sets(&s, ir0, ir1);
        CFQL_FZ_CHECK(isfinite(cfql_fql_value(&s, ir0, ir1)), "V(x) not finite");
        before = s;
        if ((op & 3u) == 0u) {
            check_wheels(&p, cfql_fql_greedy(&s, ir0, ir1));
            CFQL_FZ_CHECK(memcmp(&before, &s, sizeof s) == 0, "greedy changed the learner");
        } else if (op & 1u) {
            cfql_wheels_t w = cfql_fql_act(&s, ir0, ir1);
            check_wheels(&p, w);
            CFQL_FZ_CHECK(s.has_last && isfinite(s.last_q), "act left no finite Q(x, A)");
            CFQL_FZ_CHECK(memcmp(before.q, s.q, sizeof s.q) == 0, "act changed the table");
        } else {
            double v_next = cfql_fql_value(&before, ir0, ir1);
            double e = (double)reward + (double)p.gamma * v_next - (double)before.last_q;
            unsigned i;
            unsigned k;
            cfql_fql_learn(&s, reward, ir0, ir1);
            CFQL_FZ_CHECK(!s.has_last, "learn left has_last set");
            for (i = 0; i < CFQL_RULES; ++i) {
                for (k = 0; k < CFQL_ACTIONS; ++k) {
                    double q0 = before.q[i][k];
                    if (before.has_last && before.last_phi[i] > 0.0f && k == before.last_choice[i]) {
                        double want = q0 + (double)p.beta * e * (double)before.last_phi[i];
                        CFQL_FZ_CHECK(fabs(s.q[i][k] - want) <= 1e-4 * (1.0 + fabs(q0) + fabs(e)),
                                      "q[%u][%u]: update gives %g, learn gave %g", i, k, want,
                                      (double)s.q[i][k]);
                    } else {
                        CFQL_FZ_CHECK(memcmp(&s.q[i][k], &before.q[i][k], sizeof(float)) == 0,
                                      "learn changed q[%u][%u] of a rule that did not fire", i, k);
                    }
                }
            }
        }
        check_table(&s);
    }
    return 0;
}
