/*
 * main_example.c - an Arduino-free ATmega328P main for the ObstacleAvoidance
 * example: implements its two hardware hooks with the ADC (A0, A1 as on the
 * Uno) and Timer0 fast PWM (OC0B = D5 left, OC0A = D6 right), then runs
 * the example's real control loop every 32 ms. Built by avr_check.py.
 */
#ifndef F_CPU
#define F_CPU 16000000UL
#endif
#include <avr/io.h>
#include <util/delay.h>

#include "../../examples/ObstacleAvoidance/obstacle_avoidance.h"

uint16_t oa_read_ir(uint8_t side)
{
    /* AVcc reference, channel ADC0 or ADC1, prescaler 128 (125 kHz). */
    ADMUX = (uint8_t)((1u << REFS0) | (side & 1u));
    ADCSRA = (uint8_t)((1u << ADEN) | (1u << ADSC) | 7u);
    while ((ADCSRA & (1u << ADSC)) != 0u) {
    }
    return ADC;
}

void oa_write_motors(uint8_t left_pwm, uint8_t right_pwm)
{
    OCR0B = left_pwm;
    OCR0A = right_pwm;
}

int main(void)
{
    static oa_robot_t robot;
    uint32_t seed = 0u;
    uint8_t i;
    DDRD |= (uint8_t)((1u << DDD5) | (1u << DDD6));
    /* Fast PWM, non-inverting on both outputs, clock / 8 (7.8 kHz). */
    TCCR0A = (uint8_t)((1u << COM0A1) | (1u << COM0B1) | (1u << WGM01) | (1u << WGM00));
    TCCR0B = (uint8_t)(1u << CS01);
    for (i = 0; i < 32u; ++i) {
        seed = (seed << 1) ^ oa_read_ir((uint8_t)(i & 1u));
    }
    if (oa_setup(&robot, seed) != CFQL_OK) {
        return 1;
    }
    for (;;) {
        oa_step(&robot);
        _delay_ms(32);
    }
}
