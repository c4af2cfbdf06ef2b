/*
 * bad_mul.c - a deliberate violation for the checker's self-test: a
 * product and a quotient of run-time operands, which must appear as
 * __mulhi3 / __udivmodhi4 on the ATtiny85 and as a mul instruction on the
 * ATmega328P. The checker must flag this file; if it does not, the check
 * itself is broken.
 */
#include <stdint.h>

volatile uint16_t avr_in[2];
volatile uint16_t avr_out[2];

uint16_t cfql_bad_product(uint16_t a, uint16_t b)
{
    return (uint16_t)(a * b);
}

uint16_t cfql_bad_quotient(uint16_t a, uint16_t b)
{
    return (uint16_t)(a / (uint16_t)(b | 1u));
}

int main(void)
{
    for (;;) {
        avr_out[0] = cfql_bad_product(avr_in[0], avr_in[1]);
        avr_out[1] = cfql_bad_quotient(avr_in[0], avr_in[1]);
    }
}
