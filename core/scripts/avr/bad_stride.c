/*
 * bad_stride.c - the trap the issue warns about: indexing q[state][a] with a
 * run-time state and a row stride of 3 makes gcc multiply, with no '*' in
 * the source. The self-test expects the checker to flag it.
 */
#include <stdint.h>

volatile uint8_t avr_in[2];
volatile uint16_t avr_out[1];
uint16_t table[9][3];

uint16_t cfql_bad_stride(uint8_t state, uint8_t a)
{
    return table[state][a];
}

int main(void)
{
    for (;;) {
        avr_out[0] = cfql_bad_stride(avr_in[0], avr_in[1]);
    }
}
