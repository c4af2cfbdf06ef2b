/*
 * Host tests of the subsumption arbiter: every combination of activation
 * flags, and the mode wiring of cfql_robot_select() on sensor values at the
 * thresholds.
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

static void test_all_combinations(void)
{
    unsigned m;
    int seen[4] = {0, 0, 0, 0};
    for (m = 0; m < 8u; m++) {
        cfql_activation_t a;
        cfql_behaviour_t b;
        a.avoid = (uint8_t)(m & 1u);
        a.stop = (uint8_t)((m >> 1) & 1u);
        a.seek = (uint8_t)((m >> 2) & 1u);
        b = cfql_subsumption_arbitrate(&a);
        CHECK(b == expected(a.avoid, a.stop, a.seek));
        seen[b]++;
    }
    /* avoid wins 4 of 8, stop 2, seek 1, wander 1. */
    CHECK(seen[CFQL_BEHAVIOUR_AVOID] == 4 && seen[CFQL_BEHAVIOUR_STOP] == 2 &&
          seen[CFQL_BEHAVIOUR_SEEK] == 1 && seen[CFQL_BEHAVIOUR_WANDER] == 1);
}

static void test_select_on_sensors(void)
{
    /* IR values around the avoid level 50, light around the seek level 20
     * and the stop threshold 300, for every mode. */
    static const uint16_t ir_vals[] = {0, 50, 51, 1023};
    static const uint16_t light_vals[] = {0, 20, 21, 300, 301, 1023};
    cfql_seek_params_t sp = cfql_seek_default_params();
    size_t i0, i1, l0, l1;
    unsigned mode;
    sp.level = 20;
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
                        cfql_behaviour_t b = cfql_robot_select((uint8_t)mode, &s, 50, &sp);
                        if (mode == CFQL_MODE_NAVIGATE) {
                            CHECK(b == expected(avoid, stop, seek));
                        } else if (mode == CFQL_MODE_AVOID) {
                            CHECK(b == CFQL_BEHAVIOUR_AVOID);
                        } else {
                            CHECK(b == CFQL_BEHAVIOUR_SEEK);
                        }
                    }
                }
            }
        }
    }
}

int main(void)
{
    test_all_combinations();
    test_select_on_sensors();
    if (failures) {
        fprintf(stderr, "test_subsumption: %d failure(s)\n", failures);
        return EXIT_FAILURE;
    }
    printf("test_subsumption: ok\n");
    return EXIT_SUCCESS;
}
