/*
 * bench/mcu/trace.h - reads a recorded sensor trace (a CSV file in bench/traces/) on
 * the host, for the simavr harness and the host runners alike.
 *
 * The file is CSV whose header starts "step,ir0,ir1,light0,light1"; further
 * columns (e.g. the recorded reward) are ignored. Values are 0..65535.
 */
#ifndef BENCH_TRACE_H
#define BENCH_TRACE_H

#include <stdint.h>

typedef struct {
    uint16_t steps;
    uint16_t *values; /* 4 * steps values: ir0, ir1, light0, light1 per step. */
} bench_trace_t;

/* Returns 0 on success; on failure prints one line naming the file and
 * returns -1. Free with bench_trace_free(). */
int bench_trace_load(const char *path, bench_trace_t *t);
void bench_trace_free(bench_trace_t *t);

#endif /* BENCH_TRACE_H */
