/*
 * obstacle_avoidance.c - the ObstacleAvoidance example's control loop
 * (see obstacle_avoidance.h): integer only, no multiply, no divide.
 */
#include "obstacle_avoidance.h"

int oa_setup(oa_robot_t *r, uint32_t seed)
{
    cfql_cfql_params_t p = cfql_cfql_default_params();
    p.seed = seed;
    r->steps = 0u;
    r->last_reward = 0u;
    oa_write_motors(0u, 0u);
    return cfql_cfql_init(&r->learner, &p);
}

uint8_t oa_speed_to_pwm(int16_t speed)
{
    uint16_t v;
    if (speed <= 0) {
        return 0u;
    }
    v = (speed > CFQL_SPEED_LIMIT) ? (uint16_t)CFQL_SPEED_LIMIT : (uint16_t)speed;
    /* 2.5 v = 2 v + v / 2, at most 250 for the default limit of 100. */
    v = (uint16_t)((v << 1) + (v >> 1));
    return (uint8_t)((v > 255u) ? 255u : v);
}

void oa_step(oa_robot_t *r)
{
    uint16_t ir0 = oa_read_ir(0u);
    uint16_t ir1 = oa_read_ir(1u);
    cfql_wheels_t w;
    /* The reward of the state the last action led to, then the update
     * (paper Section 3.3: learning online inside the control step). */
    r->last_reward = cfql_reward_avoid_compact(ir0, ir1);
    cfql_cfql_learn(&r->learner, r->last_reward, ir0, ir1);
    w = cfql_cfql_act(&r->learner, ir0, ir1);
    oa_write_motors(oa_speed_to_pwm(w.left), oa_speed_to_pwm(w.right));
    ++r->steps;
}
