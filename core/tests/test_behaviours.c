/*
 * Host tests of the behaviour modules: wander (seeded turns, parameter
 * checks), the avoid / stop / seek activation rules at their thresholds and
 * the search target's state encoding.
 */
#include <stdio.h>
#include <stdlib.h>

#include "cfql/behaviours.h"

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

static void test_wander_params(void)
{
    cfql_wander_t w;
    cfql_wander_params_t p = cfql_wander_default_params();
    CHECK(p.speed == 80 && p.turn_speed == 20);
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    CHECK(cfql_wander_init(NULL, &p) == CFQL_ERR_NULL);
    CHECK(cfql_wander_init(&w, NULL) == CFQL_ERR_NULL);
    p.turn_shift = 17;
    CHECK(cfql_wander_init(&w, &p) == CFQL_ERR_PARAM);
    p = cfql_wander_default_params();
    p.turn_bits = 9;
    CHECK(cfql_wander_init(&w, &p) == CFQL_ERR_PARAM);
    p = cfql_wander_default_params();
    p.speed = 80;
    p.turn_speed = 21; /* 80 + 21 > 100 */
    CHECK(cfql_wander_init(&w, &p) == CFQL_ERR_PARAM);
    p.turn_speed = 20;
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    p.turn_speed = -1;
    CHECK(cfql_wander_init(&w, &p) == CFQL_ERR_PARAM);
    p = cfql_wander_default_params();
    p.speed = 101;
    p.turn_speed = 0;
    CHECK(cfql_wander_init(&w, &p) == CFQL_ERR_PARAM);
}

/* Same seed, same sequence; different seed, different sequence; only the
 * three documented wheel pairs; turn starts near 2^-turn_shift per straight
 * step; turn lengths within 1..2^turn_bits. */
static void test_wander_sequence(void)
{
    enum { N = 200000 };
    cfql_wander_t a, b, c;
    cfql_wander_params_t p = cfql_wander_default_params();
    long straight = 0, turns = 0, run = 0, max_run = 0, min_run = 1000;
    int prev_turning = 0, differ = 0, i;
    p.seed = 7u;
    CHECK(cfql_wander_init(&a, &p) == CFQL_OK);
    CHECK(cfql_wander_init(&b, &p) == CFQL_OK);
    p.seed = 8u;
    CHECK(cfql_wander_init(&c, &p) == CFQL_OK);
    for (i = 0; i < N; i++) {
        cfql_wheels_t wa = cfql_wander_step(&a);
        cfql_wheels_t wb = cfql_wander_step(&b);
        cfql_wheels_t wc = cfql_wander_step(&c);
        int turning = (wa.left != wa.right);
        CHECK(wa.left == wb.left && wa.right == wb.right);
        if (wa.left != wc.left || wa.right != wc.right) {
            differ++;
        }
        CHECK((wa.left == 80 && wa.right == 80) || (wa.left == 60 && wa.right == 100) ||
              (wa.left == 100 && wa.right == 60));
        if (turning) {
            run++;
        } else {
            straight++;
            if (prev_turning) {
                /* Back-to-back turns merge into one run; only count
                 * completed runs bounded by straight steps. */
                if (run > max_run) {
                    max_run = run;
                }
                if (run < min_run) {
                    min_run = run;
                }
                turns++;
            }
            run = 0;
        }
        prev_turning = turning;
    }
    CHECK(differ > 1000);
    /* Expected turns per straight step: 1/32 (minus starts merged into a
     * run at the last step of a turn, which are rare). */
    {
        double rate = (double)turns / (double)straight;
        printf("wander: %ld turns over %ld straight steps (rate %.4f, expected 1/32 = %.4f),"
               " run lengths %ld..%ld\n",
               turns, straight, rate, 1.0 / 32.0, min_run, max_run);
        CHECK(rate > 0.028 && rate < 0.034);
    }
    CHECK(min_run == 1);
    CHECK(max_run >= 16);
}

static void test_wander_always_turning(void)
{
    cfql_wander_t w;
    cfql_wander_params_t p = cfql_wander_default_params();
    int i;
    p.turn_shift = 0; /* A turn starts at every straight step. */
    p.turn_bits = 0;  /* Each turn lasts one step. */
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    for (i = 0; i < 1000; i++) {
        cfql_wheels_t o = cfql_wander_step(&w);
        CHECK(o.left != o.right);
    }
}

static void test_activation(void)
{
    /* Avoid: either IR > level (strict). */
    static const struct {
        uint16_t ir0, ir1;
        uint8_t active;
    } av[] = {{49, 49, 0}, {50, 50, 0}, {51, 0, 1}, {0, 51, 1}, {50, 51, 1}, {0, 0, 0},
              {1023, 1023, 1}};
    /* Stop: both light > 300 (strict). */
    static const struct {
        uint16_t l0, l1;
        uint8_t active;
    } st[] = {{299, 299, 0}, {299, 301, 0}, {300, 300, 0}, {300, 301, 0}, {301, 300, 0},
              {301, 301, 1}, {301, 299, 0}, {1023, 1023, 1}};
    size_t i;
    cfql_seek_params_t sp = cfql_seek_default_params();
    cfql_sensors_t s;
    for (i = 0; i < sizeof av / sizeof av[0]; i++) {
        s = sensors(av[i].ir0, av[i].ir1, 0, 0);
        CHECK(cfql_avoid_active(&s, 50) == av[i].active);
    }
    for (i = 0; i < sizeof st / sizeof st[0]; i++) {
        cfql_wheels_t w = cfql_stop_output();
        s = sensors(0, 0, st[i].l0, st[i].l1);
        CHECK(cfql_stop_active(&s) == st[i].active);
        CHECK(w.left == 0 && w.right == 0);
    }
    sp.level = 10;
    s = sensors(0, 0, 10, 10);
    CHECK(cfql_seek_active(&s, &sp) == 0);
    s = sensors(0, 0, 11, 0);
    CHECK(cfql_seek_active(&s, &sp) == 1);
    s = sensors(0, 0, 0, 11);
    CHECK(cfql_seek_active(&s, &sp) == 1);
}

static void test_seek_encoding(void)
{
    static const struct {
        uint16_t l0, l1;
        uint16_t bright, dir;
    } enc[] = {
        /* Brightness of max(l0, l1): <= 150 -> 0, > 300 -> 2. */
        {150, 150, 0, 1}, {151, 150, 1, 1}, {300, 300, 1, 1}, {301, 300, 2, 1},
        /* Direction: |l0 - l1| <= 4 balanced, l0 brighter -> 2, l1 -> 0. */
        {104, 100, 0, 1}, {105, 100, 0, 2}, {100, 105, 0, 0}, {100, 104, 0, 1},
        {0, 1023, 2, 0}, {1023, 0, 2, 2}, {0, 0, 0, 1}, {65535, 0, 2, 2},
    };
    cfql_seek_params_t p = cfql_seek_default_params();
    size_t i;
    CHECK(cfql_seek_check_params(&p) == CFQL_OK);
    CHECK(cfql_seek_check_params(NULL) == CFQL_ERR_NULL);
    for (i = 0; i < sizeof enc / sizeof enc[0]; i++) {
        uint16_t in[2];
        cfql_sensors_t s = sensors(0, 0, enc[i].l0, enc[i].l1);
        cfql_seek_encode(&s, &p, in);
        CHECK(in[0] == enc[i].bright);
        CHECK(in[1] == enc[i].dir);
    }
    p.bright_low = 301;
    CHECK(cfql_seek_check_params(&p) == CFQL_ERR_PARAM);
}

static void test_wheel_pairs(void)
{
    int16_t a[CFQL_ACTIONS][2];
    cfql_seek_actions(a, 20, 50);
    CHECK(a[0][0] == 20 && a[0][1] == 50);
    CHECK(a[1][0] == 50 && a[1][1] == 50);
    CHECK(a[2][0] == 50 && a[2][1] == 20);
    CHECK(cfql_check_wheel_pairs(a) == CFQL_OK);
    a[1][1] = 101;
    CHECK(cfql_check_wheel_pairs(a) == CFQL_ERR_PARAM);
    a[1][1] = -101;
    CHECK(cfql_check_wheel_pairs(a) == CFQL_ERR_PARAM);
    a[1][1] = -100;
    CHECK(cfql_check_wheel_pairs(a) == CFQL_OK);
}

/* Escape reflex: starts after `patience` blocked steps (both IR > level),
 * turns on the spot away from the nearer side for `steps` steps, is reset by
 * one clear step, and is disabled by patience 0. */
static void test_escape(void)
{
    cfql_escape_t e;
    cfql_escape_params_t p = cfql_escape_default_params();
    cfql_sensors_t pinned_right = sensors(201, 900, 0, 0);
    cfql_sensors_t pinned_left = sensors(900, 201, 0, 0);
    cfql_sensors_t at_level = sensors(200, 900, 0, 0);
    cfql_wheels_t w = {7, 7};
    uint8_t i;
    CHECK(p.level == 200u && p.patience == 4u && p.steps == 64u && p.speed == 80u);
    CHECK(cfql_escape_init(NULL, &p) == CFQL_ERR_NULL);
    CHECK(cfql_escape_init(&e, NULL) == CFQL_ERR_NULL);
    p.steps = 0u;
    CHECK(cfql_escape_init(&e, &p) == CFQL_ERR_PARAM);
    p.steps = 64u;
    p.speed = CFQL_SPEED_LIMIT + 1u;
    CHECK(cfql_escape_init(&e, &p) == CFQL_ERR_PARAM);
    p.speed = 0u;
    CHECK(cfql_escape_init(&e, &p) == CFQL_ERR_PARAM);
    p = cfql_escape_default_params();
    CHECK(cfql_escape_init(&e, &p) == CFQL_OK);
    /* Three blocked steps leave the learner in charge and write nothing. */
    for (i = 0u; i < 3u; i++) {
        CHECK(cfql_escape_step(&e, &p, &pinned_right, &w) == 0u);
    }
    CHECK(w.left == 7 && w.right == 7);
    /* A step exactly at the level is clear: the count starts again. */
    CHECK(cfql_escape_step(&e, &p, &at_level, &w) == 0u);
    for (i = 0u; i < 3u; i++) {
        CHECK(cfql_escape_step(&e, &p, &pinned_right, &w) == 0u);
    }
    /* The 4th blocked step in a row starts a left turn on the spot (right IR
     * higher) at half the escape speed, which lasts 64 steps whatever the
     * sensors say. */
    for (i = 0u; i < 64u; i++) {
        cfql_sensors_t any = (i & 1u) ? pinned_left : sensors(0, 0, 0, 0);
        CHECK(cfql_escape_step(&e, &p, i == 0u ? &pinned_right : &any, &w) == 1u);
        CHECK(w.left == -40 && w.right == 40);
    }
    CHECK(cfql_escape_step(&e, &p, &at_level, &w) == 0u);
    /* Left IR higher: a right turn on the spot. */
    for (i = 0u; i < 4u; i++) {
        CHECK(cfql_escape_step(&e, &p, &pinned_left, &w) == (i == 3u ? 1u : 0u));
    }
    CHECK(w.left == 40 && w.right == -40);
    cfql_escape_reset(&e);
    CHECK(e.left == 0u && e.blocked == 0u);
    p.patience = 0u;
    CHECK(cfql_escape_init(&e, &p) == CFQL_OK);
    for (i = 0u; i < 200u; i++) {
        CHECK(cfql_escape_step(&e, &p, &pinned_left, &w) == 0u);
    }
}

/* Stuck watch: light unchanged at the ends of two driving windows in a row
 * (the first window end records the reference) starts an unstick turn on the spot of
 * unstick_steps steps; a step that does not drive resets the watch; drift
 * beyond the band never trips it. */
static void test_wander_stuck_watch(void)
{
    cfql_wander_t w;
    cfql_wander_params_t p = cfql_wander_default_params();
    cfql_sensors_t still = sensors(0, 0, 120, 118);
    cfql_wheels_t out;
    unsigned t;
    CHECK(p.stuck_steps == 64u && p.stuck_band == 8u && p.unstick_steps == 48u);
    p.unstick_steps = 0u;
    CHECK(cfql_wander_init(&w, &p) == CFQL_ERR_PARAM);
    p = cfql_wander_default_params();
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    for (t = 0u; t < 3u * 64u - 1u; t++) {
        cfql_wander_watch(&w, &still, 1u);
        CHECK(w.unstick == 0u);
        (void)cfql_wander_step(&w);
    }
    cfql_wander_watch(&w, &still, 1u);
    CHECK(w.unstick == 48u);
    for (t = 0u; t < 48u; t++) {
        cfql_wander_watch(&w, &still, 1u);
        out = cfql_wander_step(&w);
        CHECK((out.left == -80 && out.right == 80) || (out.left == 80 && out.right == -80));
    }
    CHECK(w.unstick == 0u);
    /* A non-driving step resets the window and any running pivot. */
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    for (t = 0u; t < 1000u; t++) {
        cfql_wander_watch(&w, &still, (uint8_t)((t & 127u) != 127u));
        CHECK(w.unstick == 0u);
    }
    /* A drift of the sum by 18 units per window never trips it. */
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    for (t = 0u; t < 1000u; t++) {
        uint16_t l = (uint16_t)(100u + (9u * (t >> 6)));
        cfql_sensors_t s = sensors(0, 0, l, l);
        cfql_wander_watch(&w, &s, 1u);
        CHECK(w.unstick == 0u);
    }
    /* stuck_steps = 0 disables the watch. */
    p.stuck_steps = 0u;
    CHECK(cfql_wander_init(&w, &p) == CFQL_OK);
    for (t = 0u; t < 1000u; t++) {
        cfql_wander_watch(&w, &still, 1u);
        CHECK(w.unstick == 0u);
    }
}

int main(void)
{
    test_escape();
    test_wander_stuck_watch();
    test_wander_params();
    test_wander_sequence();
    test_wander_always_turning();
    test_activation();
    test_seek_encoding();
    test_wheel_pairs();
    if (failures) {
        fprintf(stderr, "test_behaviours: %d failure(s)\n", failures);
        return EXIT_FAILURE;
    }
    printf("test_behaviours: ok\n");
    return EXIT_SUCCESS;
}
