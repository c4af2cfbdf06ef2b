/*
 * bench/host/speed.c - host speed of one learner or controller step in C:
 * the same bench/mcu/fw_NAME.c step, replayed over the trace again and
 * again (the state keeps learning across passes, as on a robot).
 *
 *   speed_NAME TRACE.csv [STEPS_PER_REPEAT [REPEATS]]
 *
 * Prints one JSON object: ns per step of every repeat, their median and
 * minimum, and a checksum of all outputs (which also keeps the compiler
 * from discarding the work).
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench_proto.h"
#include "trace.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a;
    double y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    uint8_t out[BENCH_MAX_OUT];
    bench_trace_t t;
    if (argc < 2) {
        fprintf(stderr, "usage: %s TRACE.csv [STEPS_PER_REPEAT [REPEATS]]\n", argv[0]);
        return 2;
    }
    long steps = argc > 2 ? atol(argv[2]) : 200000L;
    int repeats = argc > 3 ? atoi(argv[3]) : 11;
    if (steps < 1 || repeats < 1 || repeats > 1000) {
        fprintf(stderr, "speed: STEPS_PER_REPEAT >= 1 and REPEATS in 1..1000\n");
        return 2;
    }
    if (bench_trace_load(argv[1], &t) != 0) {
        return 2;
    }
    if (t.steps == 0) {
        fprintf(stderr, "%s: trace is empty\n", argv[1]);
        return 2;
    }
    cfql_sensors_t *xs = malloc(sizeof *xs * t.steps);
    double *ns = malloc(sizeof *ns * (size_t)repeats);
    if (xs == NULL || ns == NULL) {
        return 1;
    }
    for (uint16_t i = 0; i < t.steps; ++i) {
        xs[i].ir[0] = t.values[4u * i];
        xs[i].ir[1] = t.values[4u * i + 1u];
        xs[i].light[0] = t.values[4u * i + 2u];
        xs[i].light[1] = t.values[4u * i + 3u];
    }
    (void)bench_init();
    unsigned long checksum = 0;
    /* One untimed warm-up repeat, then the timed ones. */
    for (int rep = -1; rep < repeats; ++rep) {
        double t0 = now_ns();
        uint16_t i = 0;
        for (long k = 0; k < steps; ++k) {
            uint8_t n = bench_step(&xs[i], out);
            for (uint8_t b = 0; b < n; ++b) {
                checksum = checksum * 31ul + out[b];
            }
            i = (uint16_t)(i + 1u == t.steps ? 0u : i + 1u);
        }
        double dt = now_ns() - t0;
        if (rep >= 0) {
            ns[rep] = dt / (double)steps;
        }
    }
    printf("{\"steps_per_repeat\": %ld, \"repeats\": %d, \"ns_per_step\": [", steps, repeats);
    for (int rep = 0; rep < repeats; ++rep) {
        printf("%s%.3f", rep ? ", " : "", ns[rep]);
    }
    qsort(ns, (size_t)repeats, sizeof *ns, cmp_double);
    printf("], \"ns_per_step_median\": %.3f, \"ns_per_step_min\": %.3f, \"checksum\": %lu}\n",
           0.5 * (ns[(repeats - 1) / 2] + ns[repeats / 2]), ns[0], checksum);
    free(xs);
    free(ns);
    bench_trace_free(&t);
    return 0;
}
