/*
 * fuzz_robot.c - libFuzzer harness of the three robot builds (cfql/robot.h):
 * behaviours, the subsumption arbiter and online learning in one step.
 *
 * Input: byte 0 picks the robot (QL, FQL, CFQL); then up to 16 (offset,
 * byte) patches overwrite the default parameter struct anywhere, so every
 * field (modes, flags, float gains with any bit pattern, wheel speeds,
 * thresholds) reaches init(); then a stream of arbitrary sensor readings.
 * Every step runs twice: once through *_step() on one robot and once
 * through *_step_batch() on a twin, and the two must agree exactly.
 *
 * Invariants (abort on violation):
 *  - init() returns 0 or a negative status and never reads past the struct;
 *  - the active behaviour is 0..3 and is the one the documented wiring
 *    selects (obstacle sensed -> avoid; else both light
 *    > 300 -> stop; else light sensed -> seek; else wander; the stuck
 *    watch's unstick turn and the explore layer's following of a lost wall
 *    report wander; the AVOID and SEEK modes wire one layer to the motors);
 *  - wheel commands lie within +-CFQL_SPEED_LIMIT; stop gives (0, 0); the
 *    CFQL robot's obstacle avoidance gives non-negative commands (Fig. 9)
 *    unless its documented spin option maps them to Fig. 8's signed ones;
 *  - the reported rewards are the paper's designs of x_t (cfql/rewards.h);
 *  - no float q-value is NaN or infinite;
 *  - batch stepping equals single stepping, bit for bit.
 */
#include "fuzz_util.h"

#include "cfql/robot.h"

static void patch_params(cfql_fz_t *f, void *params, size_t size)
{
    uint8_t n = (uint8_t)(cfql_fz_u8(f) & 15u);
    uint8_t *bytes = (uint8_t *)params;
    while (n-- > 0u) {
        size_t off = cfql_fz_u8(f) % size;
        bytes[off] = cfql_fz_u8(f);
    }
}

static void read_sensors(cfql_fz_t *f, cfql_sensors_t *s, uint16_t flat[4])
{
    s->ir[0] = cfql_fz_sensor(f);
    s->ir[1] = cfql_fz_sensor(f);
    s->light[0] = cfql_fz_sensor(f);
    s->light[1] = cfql_fz_sensor(f);
    flat[0] = s->ir[0];
    flat[1] = s->ir[1];
    flat[2] = s->light[0];
    flat[3] = s->light[1];
}

static uint8_t expected_behaviour(uint8_t mode, const cfql_sensors_t *s, uint16_t avoid_level,
                                  const cfql_seek_params_t *seek)
{
    if (mode == (uint8_t)CFQL_MODE_AVOID) {
        return CFQL_BEHAVIOUR_AVOID;
    }
    if (mode == (uint8_t)CFQL_MODE_SEEK) {
        return CFQL_BEHAVIOUR_SEEK;
    }
    if (s->ir[0] > avoid_level || s->ir[1] > avoid_level) {
        return CFQL_BEHAVIOUR_AVOID;
    }
    if (s->light[0] > CFQL_LIGHT_NEAR_THRESHOLD && s->light[1] > CFQL_LIGHT_NEAR_THRESHOLD) {
        return CFQL_BEHAVIOUR_STOP;
    }
    if (s->light[0] > seek->level || s->light[1] > seek->level) {
        return CFQL_BEHAVIOUR_SEEK;
    }
    return CFQL_BEHAVIOUR_WANDER;
}

/* The behaviour the wiring selects, composed with the stuck watch and the
 * explore layer, each run on a copy of the robot's state from before the
 * step. While the watch's unstick pivot runs it suppresses every driving
 * behaviour in navigation and seek modes, never stop, and it is idle in
 * avoid mode. The explore layer's wall follower (navigation mode only)
 * reports avoid where an obstacle is sensed and wander where it follows a
 * wall that has left both IR rays; it lets go before the light is near,
 * so it never hides stop (cfql_subsumption_step() in robot.h). The watch's
 * and the follower's own rules are unit-tested in core/tests and
 * tests/controller. */
static uint8_t wired_behaviour(uint8_t mode, const cfql_sensors_t *s, uint16_t avoid_level,
                               const cfql_seek_params_t *seek, cfql_wander_t watch,
                               cfql_explore_t explore, const cfql_explore_params_t *xp)
{
    uint8_t b = expected_behaviour(mode, s, avoid_level, seek);
    uint8_t drives = (uint8_t)(mode != CFQL_MODE_AVOID && b != CFQL_BEHAVIOUR_STOP);
    cfql_wheels_t unused;
    cfql_wander_watch(&watch, s, drives);
    if (drives && watch.unstick != 0u) {
        return CFQL_BEHAVIOUR_WANDER;
    }
#if CFQL_EXPLORE
    if (mode == (uint8_t)CFQL_MODE_NAVIGATE && b != CFQL_BEHAVIOUR_AVOID &&
        cfql_explore_follow(&explore, xp, s, 0u, &unused)) {
        return CFQL_BEHAVIOUR_WANDER;
    }
#else
    (void)explore;
    (void)xp;
    (void)unused;
#endif
    return b;
}

static void check_common(uint8_t b, uint8_t want, cfql_wheels_t w, const cfql_sensors_t *s,
                         int8_t reward_avoid_paper, int8_t reward_seek_paper)
{
    int ir_far = (s->ir[0] <= 100u) + (s->ir[1] <= 100u);
    int light_near = (s->light[0] > 300u) + (s->light[1] > 300u);
    static const int8_t avoid_reward[3] = {-1, 0, 1};
    static const int8_t seek_reward[3] = {-2, -1, 2};
    CFQL_FZ_CHECK(b == want, "behaviour %u, the wiring selects %u", b, want);
    CFQL_FZ_CHECK(w.left >= -CFQL_SPEED_LIMIT && w.left <= CFQL_SPEED_LIMIT &&
                      w.right >= -CFQL_SPEED_LIMIT && w.right <= CFQL_SPEED_LIMIT,
                  "wheels (%d, %d) beyond the speed limit (behaviour %u)", w.left, w.right, b);
    if (b == CFQL_BEHAVIOUR_STOP) {
        CFQL_FZ_CHECK(w.left == 0 && w.right == 0, "stop gave (%d, %d)", w.left, w.right);
    }
    CFQL_FZ_CHECK(reward_avoid_paper == avoid_reward[ir_far], "avoid reward %d of (%u, %u)",
                  reward_avoid_paper, s->ir[0], s->ir[1]);
    CFQL_FZ_CHECK(reward_seek_paper == seek_reward[light_near], "seek reward %d of (%u, %u)",
                  reward_seek_paper, s->light[0], s->light[1]);
}

static void check_float_table(const float *q, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i) {
        CFQL_FZ_CHECK(isfinite(q[i]), "float q-value %zu is %g", i, (double)q[i]);
    }
}

/* One harness body per robot type; X is ql, fql or cfql. */
#define CFQL_FZ_ROBOT(X, FLOAT_AVOID, FLOAT_SEEK, NONNEG_AVOID)                                            \
    static void fuzz_robot_##X(cfql_fz_t *f)                                                 \
    {                                                                                        \
        cfql_robot_##X##_params_t p = cfql_robot_##X##_default_params();                     \
        cfql_robot_##X##_t r;                                                                \
        cfql_robot_##X##_t twin;                                                             \
        unsigned step;                                                                       \
        int rc;                                                                              \
        patch_params(f, &p, sizeof p);                                                       \
        rc = cfql_robot_##X##_init(&r, &p);                                                  \
        CFQL_FZ_CHECK_STATUS(rc);                                                            \
        if (rc != 0) {                                                                       \
            return;                                                                          \
        }                                                                                    \
        CFQL_FZ_CHECK(cfql_robot_##X##_init(&twin, &p) == 0, "second init failed");         \
        for (step = 0; step < CFQL_FZ_MAX_STEPS && cfql_fz_left(f) > 0; ++step) {            \
            cfql_sensors_t s;                                                                \
            uint16_t flat[4];                                                                \
            cfql_wheels_t w;                                                                 \
            int16_t bw[2];                                                                   \
            uint8_t bb;                                                                      \
            int8_t br;                                                                       \
            uint8_t b;                                                                       \
            cfql_wander_t watch_before;                                                      \
            cfql_explore_t explore_before;                                                   \
            read_sensors(f, &s, flat);                                                       \
            watch_before = r.wander;                                                         \
            explore_before = r.explore;                                                      \
            b = cfql_robot_##X##_step(&r, &s, &w);                                           \
            check_common(b, wired_behaviour(p.mode, &s, p.avoid_level, &p.seek_enc,          \
                                            watch_before, explore_before, &r.p.explore),     \
                         w, &s, r.last_reward_avoid_paper, r.last_reward_seek_paper);        \
            /* The learner's Fig. 9 actions are non-negative; only the escape reflex turns  \
             * on the spot, (-v, v) or (v, -v). */                                           \
            if ((NONNEG_AVOID) && b == CFQL_BEHAVIOUR_AVOID && w.left != -w.right) {          \
                CFQL_FZ_CHECK(w.left >= 0 && w.right >= 0,                                   \
                              "CFQL robot avoid (no spin) gave negative wheels (%d, %d)",     \
                              w.left, w.right);                                              \
            }                                                                                \
            if (FLOAT_AVOID) {                                                               \
                check_float_table((const float *)(const void *)r.avoid.q,                    \
                                  CFQL_RULES * CFQL_ACTIONS);                                \
            }                                                                                \
            if (FLOAT_SEEK) {                                                                \
                check_float_table((const float *)(const void *)r.seek.q,                     \
                                  CFQL_STATES * CFQL_ACTIONS);                               \
            }                                                                                \
            cfql_robot_##X##_step_batch(&twin, 1u, flat, bw, &bb, &br);                      \
            CFQL_FZ_CHECK(bb == b && bw[0] == w.left && bw[1] == w.right,                    \
                          "batch step (%u: %d, %d) differs from step (%u: %d, %d)", bb,      \
                          bw[0], bw[1], b, w.left, w.right);                                 \
            CFQL_FZ_CHECK(memcmp(&twin.avoid.q, &r.avoid.q, sizeof r.avoid.q) == 0 &&        \
                              memcmp(&twin.seek.q, &r.seek.q, sizeof r.seek.q) == 0,         \
                          "batch and single stepping learned different tables");             \
        }                                                                                    \
    }

CFQL_FZ_ROBOT(ql, 1, 1, 0)
CFQL_FZ_ROBOT(fql, 1, 1, 0)
CFQL_FZ_ROBOT(cfql, 0, 0, p.avoid.spin == 0u)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    cfql_fz_t f;
    cfql_fz_start(&f, data, size);
    switch (cfql_fz_u8(&f) % 3u) {
    case 0:
        fuzz_robot_ql(&f);
        break;
    case 1:
        fuzz_robot_fql(&f);
        break;
    default:
        fuzz_robot_cfql(&f);
        break;
    }
    return 0;
}
