/*
 * LearnedPolicy.ino - the CFQL robot driving with a policy learned in the
 * simulator: learn there, flash it here.
 *
 *   cfql learn --out run              # CFQL learns obstacle avoidance
 *   cfql export --policy run/policy.json --out policy.h
 *
 * and put that policy.h in this sketch's folder (the one here was exported
 * from `cfql learn` with its defaults: 20 000 steps, seed 0). The tables
 * stay in flash (PROGMEM); setup() copies them into the robot's learners,
 * which then act greedily with learning off: the robot drives the learned
 * policy as it is.
 *
 * Every q-value width: with 16-bit q-values (the default) the obstacle
 * avoidance table is copied as it is. With 8-bit q-values
 * (`#define CFQL_CFQL_Q_BITS 8` and `#define CFQL_Q_SHIFT 4` in the
 * library's cfql/options.h) it is shifted right by the fewest bits that fit
 * its largest value in a byte. A rule's greedy choice depends only on the
 * order of its q-values, which the shift keeps, except for two values closer
 * than 2^shift: they then tie and the lower action index wins. The search
 * target's table (16-bit in every build) is converted from the fixed point
 * it was learned at (CFQL_POLICY_Q_SHIFT) to the build's (CFQL_Q_SHIFT), so
 * the phototactic prior keeps its weight against it.
 *
 * Wiring, Arduino Uno: as the Navigation example (A0, A1 left, right IR
 * sensor; A2, A3 left, right light sensor; D5, D6 PWM of the left, right
 * motor through an H-bridge, D7, D8 and D9, D10 their direction; A5
 * unconnected, its noise seeds wander's turns). The default policy turns on
 * the spot (fig8 actions), so the motors must reverse: an H-bridge.
 */
#include <cfql.h>
#include <avr/pgmspace.h>

#define CFQL_POLICY_STORAGE PROGMEM
#include "policy.h"

#ifndef CFQL_POLICY_Q_SHIFT
#error "policy.h is not a CFQL policy (export one with cfql export)"
#endif
#if CFQL_POLICY_Q_SHIFT < CFQL_Q_SHIFT
#error "policy.h was learned at a coarser fixed point than this build's CFQL_Q_SHIFT"
#endif
#if defined(CFQL_POLICY_SPIN) && CFQL_POLICY_SPIN && !CFQL_CFQL_SPIN
#error "policy.h turns on the spot (fig8 actions): build with CFQL_CFQL_SPIN 1"
#endif

static const uint8_t SENSOR_PIN[4] = {A0, A1, A2, A3};
static const uint8_t MOTOR_PWM_PIN[2] = {5, 6};
static const uint8_t MOTOR_DIR_PIN[2][2] = {{7, 8}, {9, 10}};
static const uint8_t NOISE_PIN = A5;
static const unsigned long CONTROL_STEP_MS = 32; /* As the simulator's step. */

static cfql_robot_cfql_t robot;

/* The right shift that fits the avoid table in this build's q-values. */
static uint8_t avoid_shift(void)
{
    uint8_t shift = 0;
#if CFQL_CFQL_Q_BITS < 16
    uint16_t top = 0;
    for (uint8_t i = 0; i < CFQL_RULES; ++i) {
        for (uint8_t k = 0; k < CFQL_ACTIONS; ++k) {
            uint16_t v = pgm_read_word(&cfql_policy_avoid_q[i][k]);
            top = (v > top) ? v : top;
        }
    }
    while ((top >> shift) > CFQL_CFQL_Q_MAX) {
        ++shift;
    }
#endif
    return shift;
}

/* The exported tables, from flash into the learners (after init()). */
static void load_policy(cfql_robot_cfql_t *r)
{
    const uint8_t shift = avoid_shift();
    for (uint8_t i = 0; i < CFQL_RULES; ++i) {
        for (uint8_t k = 0; k < CFQL_ACTIONS; ++k) {
            uint16_t avoid = pgm_read_word(&cfql_policy_avoid_q[i][k]);
            uint16_t seek = pgm_read_word(&cfql_policy_seek_q[i][k]);
            r->avoid.q[i][k] = (cfql_cfql_q_t)(avoid >> shift);
            r->seek.q[i][k] = (uint16_t)(seek >> (CFQL_POLICY_Q_SHIFT - CFQL_Q_SHIFT));
        }
    }
}

static uint32_t noise_seed(void)
{
    uint32_t seed = 0;
    for (uint8_t i = 0; i < 32; ++i) {
        seed = (seed << 1) ^ (uint32_t)analogRead(NOISE_PIN);
    }
    return seed;
}

static void write_motor(uint8_t side, int16_t speed)
{
    uint16_t magnitude = (uint16_t)((speed < 0) ? -speed : speed);
    digitalWrite(MOTOR_DIR_PIN[side][0], (speed > 0) ? HIGH : LOW);
    digitalWrite(MOTOR_DIR_PIN[side][1], (speed < 0) ? HIGH : LOW);
    /* Duty 2.5 x speed (250 at CFQL_SPEED_LIMIT), by shift-add. */
    analogWrite(MOTOR_PWM_PIN[side], (uint8_t)((magnitude << 1) + (magnitude >> 1)));
}

void setup()
{
    for (uint8_t side = 0; side < 2; ++side) {
        pinMode(MOTOR_PWM_PIN[side], OUTPUT);
        pinMode(MOTOR_DIR_PIN[side][0], OUTPUT);
        pinMode(MOTOR_DIR_PIN[side][1], OUTPUT);
    }
    cfql_robot_cfql_params_t p = cfql_robot_cfql_default_params();
    p.learning = 0; /* Greedy: the learned policy, unchanged. */
#ifdef CFQL_POLICY_SPIN
    p.avoid.spin = CFQL_POLICY_SPIN;
#endif
    const uint32_t seed = noise_seed();
    cfql_robot_cfql_set_seeds(&p, seed, seed ^ 0x5A5A5A5Au, seed ^ 0xA5A5A5A5u);
    if (cfql_robot_cfql_init(&robot, &p) != CFQL_OK) {
        for (;;) { /* Parameters refused: stay still. */
        }
    }
    load_policy(&robot);
}

void loop()
{
    unsigned long start = millis();
    cfql_sensors_t s;
    for (uint8_t i = 0; i < 2; ++i) {
        s.ir[i] = (uint16_t)analogRead(SENSOR_PIN[i]);
        s.light[i] = (uint16_t)analogRead(SENSOR_PIN[2 + i]);
    }
    cfql_wheels_t w;
    cfql_robot_cfql_step(&robot, &s, &w);
    write_motor(0, w.left);
    write_motor(1, w.right);
    while (millis() - start < CONTROL_STEP_MS) {
    }
}
