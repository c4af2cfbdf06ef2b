/*
 * ObstacleAvoidance.ino - a two-wheeled robot learns to avoid obstacles
 * online with Compact Fuzzy Q-learning (integer only, 64 bytes of state).
 *
 * Wiring (Arduino Uno / ATmega328P):
 *   A0, A1  left and right analog IR distance sensors (value rises as an
 *           obstacle nears, e.g. Sharp GP2Y0A21 or a reflective IR pair)
 *   D5, D6  PWM inputs of the left and right motor drivers (forward only)
 *   A5      left unconnected: its noise seeds the exploration PRNG
 *
 * The logic lives in obstacle_avoidance.c so CI can compile the very same
 * code with avr-gcc without Arduino (core/scripts/avr_check.py).
 */
#include <cfql.h>

#include "obstacle_avoidance.h"

static const uint8_t IR_PIN[2] = {A0, A1};
static const uint8_t MOTOR_PIN[2] = {5, 6};
static const unsigned long CONTROL_STEP_MS = 32; /* As the simulator's step. */

static oa_robot_t robot;

extern "C" uint16_t oa_read_ir(uint8_t side)
{
    return (uint16_t)analogRead(IR_PIN[side]);
}

extern "C" void oa_write_motors(uint8_t left_pwm, uint8_t right_pwm)
{
    analogWrite(MOTOR_PIN[0], left_pwm);
    analogWrite(MOTOR_PIN[1], right_pwm);
}

void setup()
{
    pinMode(MOTOR_PIN[0], OUTPUT);
    pinMode(MOTOR_PIN[1], OUTPUT);
    uint32_t seed = 0;
    for (uint8_t i = 0; i < 32; ++i) {
        seed = (seed << 1) ^ (uint32_t)analogRead(A5);
    }
    oa_setup(&robot, seed);
}

void loop()
{
    unsigned long start = millis();
    oa_step(&robot);
    while (millis() - start < CONTROL_STEP_MS) {
    }
}
