/*
 * bench/traces/robot_shim.c - a flat C interface to the three robot builds
 * for bench/traces/record_trace.py (loaded with ctypes, so the recorder
 * needs no struct layouts): the caller owns a buffer of
 * shim_robot_size(kind) bytes; kind 0 = QL, 1 = FQL, 2 = CFQL robot.
 */
#include "cfql/robot.h"

size_t shim_robot_size(int kind);
int shim_robot_init(int kind, void *buf);
uint8_t shim_robot_step(int kind, void *buf, const uint16_t sensors[4], int16_t wheels[2]);

size_t shim_robot_size(int kind)
{
    switch (kind) {
    case 0:
        return sizeof(cfql_robot_ql_t);
    case 1:
        return sizeof(cfql_robot_fql_t);
    default:
        return sizeof(cfql_robot_cfql_t);
    }
}

/* Default parameters, exactly the benchmark firmware's configuration. */
int shim_robot_init(int kind, void *buf)
{
    if (kind == 0) {
        cfql_robot_ql_params_t p = cfql_robot_ql_default_params();
        return cfql_robot_ql_init((cfql_robot_ql_t *)buf, &p);
    }
    if (kind == 1) {
        cfql_robot_fql_params_t p = cfql_robot_fql_default_params();
        return cfql_robot_fql_init((cfql_robot_fql_t *)buf, &p);
    }
    cfql_robot_cfql_params_t p = cfql_robot_cfql_default_params();
    return cfql_robot_cfql_init((cfql_robot_cfql_t *)buf, &p);
}

uint8_t shim_robot_step(int kind, void *buf, const uint16_t sensors[4], int16_t wheels[2])
{
    cfql_sensors_t s;
    cfql_wheels_t w;
    uint8_t behaviour;
    s.ir[0] = sensors[0];
    s.ir[1] = sensors[1];
    s.light[0] = sensors[2];
    s.light[1] = sensors[3];
    if (kind == 0) {
        behaviour = cfql_robot_ql_step((cfql_robot_ql_t *)buf, &s, &w);
    } else if (kind == 1) {
        behaviour = cfql_robot_fql_step((cfql_robot_fql_t *)buf, &s, &w);
    } else {
        behaviour = cfql_robot_cfql_step((cfql_robot_cfql_t *)buf, &s, &w);
    }
    wheels[0] = w.left;
    wheels[1] = w.right;
    return behaviour;
}
