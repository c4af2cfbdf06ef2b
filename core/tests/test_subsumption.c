/*
 * Host tests of the subsumption wiring (cfql_subsumption_step()): the
 * priority order of every mode on sensor values at the thresholds, the
 * unstick node above everything but stop, and the escape reflex before the
 * avoid learner.
 */
#include <stdio.h>
#include <stdlib.h>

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

#define LEARNER CFQL_SUBSUMPTION_LEARNER

/* Independent statement of the priority order. */
static cfql_behaviour_t expected(unsigned avoid, unsigned stop, unsigned seek)
{
    if (avoid) {
        return CFQL_BEHAVIOUR_AVOID;
    }
    if (stop) {
        return CFQL_BEHAVIOUR_STOP;
    }
    return seek ? CFQL_BEHAVIOUR_SEEK : CFQL_BEHAVIOUR_WANDER;
}

typedef struct {
    cfql_wander_t w;
    cfql_escape_t e;
    cfql_escape_params_t ep;
    cfql_seek_params_t sp;
} layers_t;

static void layers_init(layers_t *l)
{
    cfql_wander_params_t wp = cfql_wander_default_params();
    l->ep = cfql_escape_default_params();
    l->sp = cfql_seek_default_params();
    l->sp.level = 20;
    CHECK(cfql_wander_init(&l->w, &wp) == CFQL_OK);
    CHECK(cfql_escape_init(&l->e, &l->ep) == CFQL_OK);
}

static uint8_t step(layers_t *l, uint8_t mode, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    /* Without the explore layer (NULL): the wiring of the other layers. */
    return cfql_subsumption_step(&l->w, &l->e, &l->ep, NULL, NULL, mode, 50, &l->sp, s, out);
}

/* One step from fresh layers (idle watch, no blocked steps): the winner
 * of the priority order; learners asked for avoid and seek only; stop is
 * (0, 0) and wander drives as cfql_wander_step() would. */
static void test_order_on_sensors(void)
{
    static const uint16_t ir_vals[] = {0, 50, 51, 1023};
    static const uint16_t light_vals[] = {0, 20, 21, 300, 301, 1023};
    size_t i0, i1, l0, l1;
    unsigned mode;
    int seen[4] = {0, 0, 0, 0};
    for (i0 = 0; i0 < 4; i0++) {
        for (i1 = 0; i1 < 4; i1++) {
            for (l0 = 0; l0 < 6; l0++) {
                for (l1 = 0; l1 < 6; l1++) {
                    cfql_sensors_t s;
                    unsigned avoid, stop, seek;
                    s.ir[0] = ir_vals[i0];
                    s.ir[1] = ir_vals[i1];
                    s.light[0] = light_vals[l0];
                    s.light[1] = light_vals[l1];
                    avoid = (s.ir[0] > 50) || (s.ir[1] > 50);
                    stop = (s.light[0] > 300) && (s.light[1] > 300);
                    seek = (s.light[0] > 20) || (s.light[1] > 20);
                    for (mode = 0; mode < 3; mode++) {
                        layers_t l, copy;
                        cfql_wheels_t out = {-7, -7};
                        cfql_behaviour_t want;
                        uint8_t got;
                        layers_init(&l);
                        copy = l;
                        got = step(&l, (uint8_t)mode, &s, &out);
                        if (mode == CFQL_MODE_NAVIGATE) {
                            want = expected(avoid, stop, seek);
                        } else if (mode == CFQL_MODE_AVOID) {
                            want = CFQL_BEHAVIOUR_AVOID;
                        } else {
                            want = CFQL_BEHAVIOUR_SEEK;
                        }
                        CHECK((got & (uint8_t)~LEARNER) == (uint8_t)want);
                        if (want == CFQL_BEHAVIOUR_AVOID || want == CFQL_BEHAVIOUR_SEEK) {
                            CHECK((got & LEARNER) != 0u);
                            CHECK(out.left == -7 && out.right == -7);
                        } else if (want == CFQL_BEHAVIOUR_STOP) {
                            CHECK(got == (uint8_t)CFQL_BEHAVIOUR_STOP);
                            CHECK(out.left == 0 && out.right == 0);
                        } else {
                            cfql_wheels_t w = cfql_wander_step(&copy.w);
                            CHECK(got == (uint8_t)CFQL_BEHAVIOUR_WANDER);
                            CHECK(out.left == w.left && out.right == w.right);
                        }
                        if (mode == CFQL_MODE_NAVIGATE) {
                            seen[want]++;
                        }
                    }
                }
            }
        }
    }
    CHECK(seen[0] > 0 && seen[1] > 0 && seen[2] > 0 && seen[3] > 0);
}

/* Node U: while wander's unstick pivot runs, it suppresses avoid, seek
 * and wander's own turns in navigation and seek modes, never stop, and
 * never in avoid mode (where the watch is idle and cancels the pivot). */
static void test_unstick_is_the_top_node(void)
{
    static const cfql_sensors_t blocked = {{900, 900}, {0, 0}};
    static const cfql_sensors_t at_light = {{0, 0}, {400, 400}};
    static const cfql_sensors_t light = {{0, 0}, {100, 50}};
    layers_t l;
    cfql_wheels_t out;
    layers_init(&l);
    l.w.unstick = 3u;
    l.w.turn_to_left = 1u;
    CHECK(step(&l, CFQL_MODE_NAVIGATE, &blocked, &out) == (uint8_t)CFQL_BEHAVIOUR_WANDER);
    CHECK(out.left == -l.w.p.speed && out.right == l.w.p.speed && l.w.unstick == 2u);
    CHECK(step(&l, CFQL_MODE_SEEK, &light, &out) == (uint8_t)CFQL_BEHAVIOUR_WANDER);
    CHECK(l.w.unstick == 1u);
    /* Stop does not drive: the watch resets, stop wins. */
    CHECK(step(&l, CFQL_MODE_NAVIGATE, &at_light, &out) == (uint8_t)CFQL_BEHAVIOUR_STOP);
    CHECK(l.w.unstick == 0u);
    l.w.unstick = 3u;
    CHECK(step(&l, CFQL_MODE_AVOID, &light, &out) ==
          (uint8_t)(CFQL_BEHAVIOUR_AVOID | LEARNER));
    CHECK(l.w.unstick == 0u);
}

/* Node A: the escape reflex drives after `patience` blocked steps in a row
 * and the learner is not asked; losing arbitration clears the count. */
static void test_escape_before_the_learner(void)
{
    static const cfql_sensors_t blocked = {{900, 500}, {0, 0}};
    static const cfql_sensors_t clear = {{0, 0}, {0, 0}};
    layers_t l;
    cfql_wheels_t out;
    uint8_t k;
    layers_init(&l);
    for (k = 1u; k < l.ep.patience; k++) {
        CHECK(step(&l, CFQL_MODE_NAVIGATE, &blocked, &out) ==
              (uint8_t)(CFQL_BEHAVIOUR_AVOID | LEARNER));
    }
    /* Wander wins once: the blocked count starts again. */
    CHECK(step(&l, CFQL_MODE_NAVIGATE, &clear, &out) == (uint8_t)CFQL_BEHAVIOUR_WANDER);
    CHECK(l.e.blocked == 0u);
    for (k = 1u; k < l.ep.patience; k++) {
        CHECK(step(&l, CFQL_MODE_NAVIGATE, &blocked, &out) ==
              (uint8_t)(CFQL_BEHAVIOUR_AVOID | LEARNER));
    }
    /* Right IR lower: it turns right on the spot, (speed / 2, -speed / 2). */
    CHECK(step(&l, CFQL_MODE_NAVIGATE, &blocked, &out) == (uint8_t)CFQL_BEHAVIOUR_AVOID);
    CHECK(out.left == (int16_t)(l.ep.speed >> 1) && out.right == -(int16_t)(l.ep.speed >> 1));
    CHECK(l.e.left == (uint8_t)(l.ep.steps - 1u));
}

int main(void)
{
    test_order_on_sensors();
    test_unstick_is_the_top_node();
    test_escape_before_the_learner();
    if (failures) {
        fprintf(stderr, "test_subsumption: %d failure(s)\n", failures);
        return EXIT_FAILURE;
    }
    printf("test_subsumption: ok\n");
    return EXIT_SUCCESS;
}
