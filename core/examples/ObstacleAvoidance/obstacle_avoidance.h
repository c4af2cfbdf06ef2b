/*
 * obstacle_avoidance.h - the ObstacleAvoidance example's logic as plain C:
 * a robot with two analog IR distance sensors and two PWM-driven motors
 * learns obstacle avoidance online with Compact FQL (cfql/cfql.h).
 *
 * The hardware is reached only through the two hooks below, which the
 * Arduino sketch (ObstacleAvoidance.ino) implements with analogRead() /
 * analogWrite() and core/scripts/avr/main_example.c implements with the
 * ATmega328P's ADC and Timer0 registers, so the same code is compiled by the
 * Arduino IDE and, in CI, by avr-gcc without Arduino.
 */
#ifndef OBSTACLE_AVOIDANCE_H
#define OBSTACLE_AVOIDANCE_H

#include "cfql.h"
#include "cfql/rewards.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One IR reading, 10-bit ADC counts 0..1023; rises as an obstacle nears.
 * side: 0 = left (ir0), 1 = right (ir1). */
uint16_t oa_read_ir(uint8_t side);
/* Motor duty cycles 0..255 (CFQL's actions are non-negative, Fig. 9, so
 * each motor is driven forward only). */
void oa_write_motors(uint8_t left_pwm, uint8_t right_pwm);

typedef struct {
    cfql_cfql_t learner;   /* 64 bytes on AVR. */
    uint16_t steps;        /* Control steps so far (wraps). */
    uint8_t last_reward;   /* 2 / 1 / 0 of the last step. */
} oa_robot_t;

/* Sets up the learner; seed from any noise source (a floating ADC pin).
 * Returns CFQL_OK or a negative cfql_status_t. */
int oa_setup(oa_robot_t *r, uint32_t seed);
/* One sense-learn-act cycle: read both IR values, reward the last action
 * (cfql_reward_avoid_compact), update, choose and drive the next action. */
void oa_step(oa_robot_t *r);
/* Wheel speed (0..CFQL_SPEED_LIMIT speed units) to a duty cycle 0..250 by
 * shift-add (x 2.5): no multiplication, like the learner. */
uint8_t oa_speed_to_pwm(int16_t speed);

#ifdef __cplusplus
}
#endif

#endif /* OBSTACLE_AVOIDANCE_H */
