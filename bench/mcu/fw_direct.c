/*
 * bench/mcu/fw_direct.c - markers and a delay loop written in assembly with
 * nothing in between, so the expected raw count is known to the cycle: from
 * the START OUT to the END OUT lie the START OUT itself (1 cycle), the
 * 3 N-cycle loop of fw_calib.c and the LDI of the END value (1 cycle), so
 * END stamp - START stamp = 3 N + 2. Used by tests/bench.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "bench_proto.h"

#ifndef CALIB_N
#define CALIB_N 100
#endif

int main(void)
{
    __asm__ __volatile__("ldi r24, %1\n out %0, r24\n"
                         "ldi r25, %3\n1: dec r25\n brne 1b\n"
                         "ldi r24, %2\n out %0, r24\n"
                         :
                         : "I"(_SFR_IO_ADDR(GPIOR0)), "M"(BENCH_MARK_START),
                           "M"(BENCH_MARK_END), "M"(CALIB_N)
                         : "r24", "r25");
    GPIOR0 = BENCH_MARK_DONE;
    cli();
    sleep_cpu();
    for (;;) {
    }
}
