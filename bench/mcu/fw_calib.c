/*
 * bench/mcu/fw_calib.c - a step of exactly 3 * CALIB_N cycles (plus the
 * empty step's overhead), used by tests/bench to check that the harness
 * counts cycles exactly: "ldi; 1: dec; brne 1b" takes 1 + N + 2 (N - 1) + 1
 * = 3 N cycles on the AVR core (datasheet instruction set timings).
 */
#include "bench_proto.h"

#ifndef CALIB_N
#define CALIB_N 100
#endif

uint16_t bench_init(void)
{
    return 0u;
}

uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out)
{
    (void)s;
    (void)out;
    /* r25 is call-clobbered in the avr-gcc ABI, so no push/pop is added. */
    __asm__ __volatile__("ldi r25, %0\n1: dec r25\n brne 1b\n" ::"M"(CALIB_N) : "r25");
    return 0u;
}
