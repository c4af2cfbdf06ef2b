/*
 * bench/mcu/fw_main.c - AVR side of the benchmark protocol (see
 * bench_proto.h): reads the trace from the harness, brackets every
 * bench_step() call with START / END markers and reports the outputs.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "bench_proto.h"

static uint16_t read_u16(void)
{
    /* Two separate volatile reads: the harness hands out bytes in order. */
    uint16_t lo = GPIOR2;
    uint16_t hi = GPIOR2;
    return (uint16_t)(lo | (uint16_t)(hi << 8));
}

int main(void)
{
    static uint8_t out[BENCH_MAX_OUT];
    cfql_sensors_t s;
    uint16_t size = bench_init();
    GPIOR2 = (uint8_t)(size & 0xFFu);
    GPIOR2 = (uint8_t)(size >> 8);
    uint16_t steps = read_u16();
    for (uint16_t t = 0; t < steps; ++t) {
        s.ir[0] = read_u16();
        s.ir[1] = read_u16();
        s.light[0] = read_u16();
        s.light[1] = read_u16();
        /* The markers are volatile writes and bench_step() is an external
         * call, so the compiler cannot move step code across them. */
        GPIOR0 = BENCH_MARK_START;
        uint8_t n = bench_step(&s, out);
        GPIOR0 = BENCH_MARK_END;
        for (uint8_t i = 0; i < n; ++i) {
            GPIOR1 = out[i];
        }
    }
    GPIOR0 = BENCH_MARK_DONE;
    /* Sleeping with interrupts off ends the simulation in simavr. */
    cli();
    sleep_cpu();
    for (;;) {
    }
}
