/*
 * bench/mcu/fw_controller_ql.c - one step of the whole QL robot controller
 * (cfql/robot.h) with its default parameters: learning from x_t, the
 * subsumption arbiter and the winning behaviour's action. Output: the wheel
 * pair and the winning behaviour.
 */
#include "cfql/robot.h"
#include "fw_common.h"

static cfql_robot_ql_t robot;

uint16_t bench_init(void)
{
    cfql_robot_ql_params_t p = cfql_robot_ql_default_params();
    (void)cfql_robot_ql_init(&robot, &p);
    return (uint16_t)sizeof robot;
}

uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out)
{
    /* Zeroed: linked with -flto, avr-gcc 5.4 cannot tell that every path of
     * the step sets it (-Werror=maybe-uninitialized). */
    cfql_wheels_t w = {0, 0};
    uint8_t behaviour = cfql_robot_ql_step(&robot, s, &w);
    (void)bench_put_wheels(out, w);
    out[4] = behaviour;
    return 5u;
}
