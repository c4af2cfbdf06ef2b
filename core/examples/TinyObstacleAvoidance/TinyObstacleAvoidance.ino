/*
 * TinyObstacleAvoidance.ino - obstacle-avoidance learning on an ATtiny85:
 * Compact Fuzzy Q-learning (integers only, no multiply, no divide, 64 bytes
 * of learner state) on two analog IR sensors and two forward-only motors.
 *
 * Build it with the board "Arduino Gemma" (an ATtiny85 at 8 MHz, 5310
 * bytes of flash after its bootloader); it fits a bare ATtiny85 as well.
 *
 * Pin map, ATtiny85:
 *   PB2 (A1)   left analog IR distance sensor (value rises as an obstacle
 *              nears; <= 100 counts as "far")
 *   PB3 (A3)   right analog IR distance sensor
 *   PB0, PB1   PWM of the left and right motor driver (a logic-level
 *              MOSFET or one half of an H-bridge per motor: CFQL's actions
 *              are non-negative, paper Fig. 9, so the motors only go forward)
 *   PB4 (A2)   left unconnected: its noise seeds the exploration PRNG
 */
#include <cfql.h>

static const uint8_t IR_PIN[2] = {A1, A3};
static const uint8_t MOTOR_PIN[2] = {0, 1};
static const uint8_t NOISE_PIN = A2;
static const unsigned long CONTROL_STEP_MS = 32; /* As the simulator's step. */

static cfql_cfql_t learner;

/* Wheel speed (0..CFQL_SPEED_LIMIT) to a duty cycle 0..250 by shift-add. */
static uint8_t speed_to_pwm(int16_t speed)
{
    uint16_t v = (speed <= 0) ? 0u : (uint16_t)speed;
    if (v > CFQL_SPEED_LIMIT) {
        v = CFQL_SPEED_LIMIT;
    }
    return (uint8_t)((v << 1) + (v >> 1));
}

void setup()
{
    cfql_cfql_params_t p = cfql_cfql_default_params();
    uint32_t seed = 0;
    pinMode(MOTOR_PIN[0], OUTPUT);
    pinMode(MOTOR_PIN[1], OUTPUT);
    for (uint8_t i = 0; i < 32; ++i) {
        seed = (seed << 1) ^ (uint32_t)analogRead(NOISE_PIN);
    }
    p.seed = seed;
    cfql_cfql_init(&learner, &p);
}

void loop()
{
    unsigned long start = millis();
    uint16_t ir0 = (uint16_t)analogRead(IR_PIN[0]);
    uint16_t ir1 = (uint16_t)analogRead(IR_PIN[1]);
    /* Reward of the state the last action led to, then the update and the
     * next action (paper Section 3.3: learning inside the control step). */
    cfql_cfql_learn(&learner, cfql_reward_avoid_compact(ir0, ir1), ir0, ir1);
    cfql_wheels_t w = cfql_cfql_act(&learner, ir0, ir1);
    analogWrite(MOTOR_PIN[0], speed_to_pwm(w.left));
    analogWrite(MOTOR_PIN[1], speed_to_pwm(w.right));
    while (millis() - start < CONTROL_STEP_MS) {
    }
}
