/*
 * navigation.h - the Navigation example's logic as plain C: the whole CFQL
 * subsumption robot (wander, obstacle avoidance learned with Compact FQL,
 * search target learned with compact integer Q-learning, stop) reading two
 * IR distance sensors and two light sensors and driving two motors.
 *
 * The hardware is reached only through the two hooks below, which the
 * sketch (Navigation.ino) implements with analogRead(), analogWrite() and
 * digitalWrite(). Everything here is integer only: no multiply, no divide.
 */
#ifndef NAVIGATION_H
#define NAVIGATION_H

#include "cfql.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Sensor indices of nav_read_sensor(), in the order of cfql_sensors_t. */
#define NAV_IR_LEFT 0u
#define NAV_IR_RIGHT 1u
#define NAV_LIGHT_LEFT 2u
#define NAV_LIGHT_RIGHT 3u

/* One reading, 10-bit ADC counts 0..1023. IR values rise as an obstacle
 * nears (<= 100 is "far"); light values rise towards the light (both > 300
 * is "at the target"). */
uint16_t nav_read_sensor(uint8_t which);
/* One motor's signed speed, speed units (1 unit = 0.1 rad/s of wheel
 * speed, |speed| <= CFQL_SPEED_LIMIT), positive forward. side: 0 = left,
 * 1 = right. */
void nav_write_motor(uint8_t side, int16_t speed);

typedef struct {
    /* cfql_behaviour_t of the last step. It is the first byte so that a
     * debugger, or the processor-in-the-loop harness, finds it at the
     * variable's address whatever the learners' layout. */
    uint8_t behaviour;
    cfql_robot_cfql_t robot; /* Controller and both learners (about 240 B). */
} nav_robot_t;

/* Sets up the CFQL robot with its default parameters and the three PRNG
 * seeds (wander turns, obstacle-avoidance exploration, search-target
 * exploration). Returns CFQL_OK or a negative cfql_status_t. */
int nav_setup(nav_robot_t *r, uint32_t wander_seed, uint32_t avoid_seed, uint32_t seek_seed);
/* One sense-learn-act cycle: read the four sensors, let the learners learn
 * from them, arbitrate, drive the winner's wheel command. */
void nav_step(nav_robot_t *r);
/* |speed| (0..CFQL_SPEED_LIMIT) to a duty cycle 0..250 by shift-add
 * (x 2.5, rounded down): no multiplication, and no two speeds share a duty
 * cycle, so the speed can be read back from the PWM compare register. */
uint8_t nav_speed_to_pwm(uint16_t magnitude);

#ifdef __cplusplus
}
#endif

#endif /* NAVIGATION_H */
