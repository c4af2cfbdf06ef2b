/*
 * navigation.c - the Navigation example's control step (see navigation.h).
 */
#include "navigation.h"

int nav_setup(nav_robot_t *r, uint32_t wander_seed, uint32_t avoid_seed, uint32_t seek_seed)
{
    cfql_robot_cfql_params_t p = cfql_robot_cfql_default_params();
    cfql_robot_cfql_set_seeds(&p, wander_seed, avoid_seed, seek_seed);
    r->behaviour = 0u;
    nav_write_motor(0u, 0);
    nav_write_motor(1u, 0);
    return cfql_robot_cfql_init(&r->robot, &p);
}

uint8_t nav_speed_to_pwm(uint16_t magnitude)
{
    uint16_t v = (magnitude > CFQL_SPEED_LIMIT) ? (uint16_t)CFQL_SPEED_LIMIT : magnitude;
    /* 2.5 v = 2 v + v / 2: 250 at the default limit of 100. */
    v = (uint16_t)((v << 1) + (v >> 1));
    return (uint8_t)((v > 255u) ? 255u : v);
}

void nav_step(nav_robot_t *r)
{
    cfql_sensors_t s;
    cfql_wheels_t w;
    s.ir[0] = nav_read_sensor(NAV_IR_LEFT);
    s.ir[1] = nav_read_sensor(NAV_IR_RIGHT);
    s.light[0] = nav_read_sensor(NAV_LIGHT_LEFT);
    s.light[1] = nav_read_sensor(NAV_LIGHT_RIGHT);
    /* Learning from these readings, arbitration and the winner's action all
     * happen inside the one call (cfql/robot.h). */
    r->behaviour = cfql_robot_cfql_step(&r->robot, &s, &w);
    nav_write_motor(0u, w.left);
    nav_write_motor(1u, w.right);
}
