/*
 * Navigation.ino - a two-wheeled robot finds a light and stops beside it
 * while learning, online, to avoid obstacles (Compact Fuzzy Q-learning) and
 * to steer towards the light (compact integer Q-learning), integers only.
 *
 * Behaviours, highest priority first (subsumption): obstacle sensed ->
 * avoid; both light sensors bright -> stop; light sensed -> search target;
 * otherwise wander.
 *
 * Pin map, Arduino Uno / ATmega328P (16 MHz):
 *   A0, A1   left, right analog IR distance sensor (value rises as an
 *            obstacle nears: e.g. Sharp GP2Y0A41 or a reflective IR pair)
 *   A2, A3   left, right light sensor (LDR divider, value rises with light)
 *   D5, D6   ENA, ENB: PWM of the left and right motor (H-bridge such as
 *            an L298N or TB6612)
 *   D7, D8   IN1, IN2: direction of the left motor
 *   D9, D10  IN3, IN4: direction of the right motor
 *   A5       left unconnected: its noise seeds the learners
 *
 * Pin map, bare ATtiny85 (8 MHz internal clock, RESET disabled by fuse so
 * that PB5 can read the fourth sensor; 8 KB flash, programmed over ISP):
 *   PB2 (A1), PB3 (A3)   left, right IR sensor
 *   PB4 (A2), PB5 (A0)   left, right light sensor
 *   PB0, PB1             PWM of the left and right motor driver (forward
 *                        only: no pins are left for direction, and the
 *                        default robot never drives a wheel backwards)
 *
 * Seeds: if the EEPROM starts with the record "CFQL" + three little-endian
 * uint32 seeds (wander, avoid, seek), the robot uses them, so a run can be
 * repeated exactly (this is how `cfql navigate --mcu` runs the sketch);
 * otherwise the seeds come from ADC noise.
 *
 * Compile-time switch CFQL_PIL (processor in the loop, used only by
 * `cfql navigate --mcu`): instead of waiting for the next 32 ms period, the
 * loop writes 1 to GPIOR0, where the emulator hands the period to the
 * simulator. Nothing else changes.
 */
#include <cfql.h>
#include <string.h>
#include <avr/eeprom.h>

#include "navigation.h"

#if defined(__AVR_ATtiny85__)
static const uint8_t SENSOR_PIN[4] = {A1, A3, A2, A0};
static const uint8_t MOTOR_PWM_PIN[2] = {0, 1};
static const uint8_t NOISE_PIN = A1;
#define NAV_HAS_DIRECTION 0
#else
static const uint8_t SENSOR_PIN[4] = {A0, A1, A2, A3};
static const uint8_t MOTOR_PWM_PIN[2] = {5, 6};
static const uint8_t MOTOR_DIR_PIN[2][2] = {{7, 8}, {9, 10}};
static const uint8_t NOISE_PIN = A5;
#define NAV_HAS_DIRECTION 1
#endif

static const unsigned long CONTROL_STEP_MS = 32; /* As the simulator's step. */

/* Global, not static: the processor-in-the-loop harness reads the active
 * behaviour (which no pin shows) from nav_robot.behaviour, as a debugger
 * would. */
nav_robot_t nav_robot;

extern "C" uint16_t nav_read_sensor(uint8_t which)
{
    return (uint16_t)analogRead(SENSOR_PIN[which]);
}

extern "C" void nav_write_motor(uint8_t side, int16_t speed)
{
    uint16_t magnitude = (uint16_t)((speed < 0) ? -speed : speed);
#if NAV_HAS_DIRECTION
    digitalWrite(MOTOR_DIR_PIN[side][0], (speed > 0) ? HIGH : LOW);
    digitalWrite(MOTOR_DIR_PIN[side][1], (speed < 0) ? HIGH : LOW);
#else
    if (speed < 0) {
        magnitude = 0; /* Forward-only driver: a reverse command coasts. */
    }
#endif
    analogWrite(MOTOR_PWM_PIN[side], nav_speed_to_pwm(magnitude));
}

/* The three seeds from the EEPROM record, or from ADC noise without one. */
static void read_seeds(uint32_t seed[3])
{
    struct {
        char magic[4];
        uint32_t seed[3];
    } record;
    eeprom_read_block(&record, (const void *)0, sizeof record);
    if (memcmp(record.magic, "CFQL", 4) == 0) {
        memcpy(seed, record.seed, sizeof record.seed);
        return;
    }
    for (uint8_t k = 0; k < 3; ++k) {
        seed[k] = 0;
        for (uint8_t i = 0; i < 32; ++i) {
            seed[k] = (seed[k] << 1) ^ (uint32_t)analogRead(NOISE_PIN);
        }
    }
}

static void wait_for_next_period(unsigned long start)
{
#ifdef CFQL_PIL
    (void)start;
    GPIOR0 = 1; /* Processor in the loop: the emulator takes over here. */
#else
    while (millis() - start < CONTROL_STEP_MS) {
    }
#endif
}

void setup()
{
    uint32_t seed[3];
    for (uint8_t side = 0; side < 2; ++side) {
        pinMode(MOTOR_PWM_PIN[side], OUTPUT);
#if NAV_HAS_DIRECTION
        pinMode(MOTOR_DIR_PIN[side][0], OUTPUT);
        pinMode(MOTOR_DIR_PIN[side][1], OUTPUT);
#endif
    }
    read_seeds(seed);
    nav_setup(&nav_robot, seed[0], seed[1], seed[2]);
}

void loop()
{
    unsigned long start = millis();
    nav_step(&nav_robot);
    wait_for_next_period(start);
}
