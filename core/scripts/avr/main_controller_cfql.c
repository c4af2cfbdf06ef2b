/*
 * main_controller_cfql.c - image for the integer-only proof of the whole
 * CFQL robot (cfql/robot.h): init, single and batch steps, plus the
 * behaviour functions, with run-time (volatile) sensor values.
 */
#include "cfql/robot.h"

volatile uint16_t avr_in[4];
volatile int16_t avr_out[4];
static cfql_robot_cfql_t robot[1];

int main(void)
{
    cfql_robot_cfql_params_t p = cfql_robot_cfql_default_params();
    uint16_t sensors[8];
    int16_t wheels[4];
    uint8_t behaviours[2];
    int8_t rewards[2];
    uint8_t i;
    p.mode = (uint8_t)(avr_in[0] & 3u);
    if (cfql_robot_cfql_init(&robot[0], &p) != CFQL_OK) {
        return 1;
    }
    for (;;) {
        cfql_sensors_t s;
        cfql_wheels_t w;
        s.ir[0] = avr_in[0];
        s.ir[1] = avr_in[1];
        s.light[0] = avr_in[2];
        s.light[1] = avr_in[3];
        avr_out[0] = cfql_robot_cfql_step(&robot[0], &s, &w);
        avr_out[1] = w.left;
        avr_out[2] = w.right;
        for (i = 0; i < 8u; ++i) {
            sensors[i] = avr_in[i & 3u];
        }
        cfql_robot_cfql_step_batch(robot, (size_t)(avr_in[1] & 1u), sensors, wheels, behaviours,
                                   rewards);
        avr_out[3] = (int16_t)(wheels[0] + behaviours[1] + rewards[0]);
    }
}
