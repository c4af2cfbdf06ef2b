/*
 * bench/host/replay.c - the host build of a benchmark firmware's loop: runs
 * the same bench/mcu/fw_NAME.c step over a trace, compiled with the host C
 * compiler from the same core sources, and prints the output bytes in hex
 * (one line), so bench/run_bench.py can compare them with the emulated MCU's
 * byte for byte.
 *
 *   replay_NAME TRACE.csv
 */
#include <stdio.h>

#include "bench_proto.h"
#include "trace.h"

int main(int argc, char **argv)
{
    uint8_t out[BENCH_MAX_OUT];
    bench_trace_t t;
    if (argc != 2) {
        fprintf(stderr, "usage: %s TRACE.csv\n", argv[0]);
        return 2;
    }
    if (bench_trace_load(argv[1], &t) != 0) {
        return 2;
    }
    (void)bench_init();
    for (uint16_t i = 0; i < t.steps; ++i) {
        cfql_sensors_t s;
        s.ir[0] = t.values[4u * i];
        s.ir[1] = t.values[4u * i + 1u];
        s.light[0] = t.values[4u * i + 2u];
        s.light[1] = t.values[4u * i + 3u];
        uint8_t n = bench_step(&s, out);
        for (uint8_t k = 0; k < n; ++k) {
            printf("%02x", out[k]);
        }
    }
    printf("\n");
    bench_trace_free(&t);
    return 0;
}
