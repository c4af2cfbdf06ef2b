/*
 * bad_float.c - a deliberate float use for the checker's self-test; it must
 * be flagged through the soft-float routines (__mulsf3, __fixunssfsi, ...).
 */
#include <stdint.h>

volatile uint16_t avr_in[1];
volatile uint16_t avr_out[1];

uint16_t cfql_bad_float(uint16_t a)
{
    return (uint16_t)((float)a * 0.37f);
}

int main(void)
{
    for (;;) {
        avr_out[0] = cfql_bad_float(avr_in[0]);
    }
}
