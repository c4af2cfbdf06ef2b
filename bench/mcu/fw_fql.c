/*
 * bench/mcu/fw_fql.c - one obstacle-avoidance step of float FQL
 * (cfql/fql.h): reward of x_t (-1/0/+1), learn(r, x_t) (V(x_t), TD error,
 * update of the rules fired at t-1), then act(x_t) (fuzzify, per-rule
 * epsilon-greedy choice, global action). Output: the wheel pair.
 */
#include "cfql/fql.h"
#include "cfql/rewards.h"
#include "fw_common.h"

static cfql_fql_t learner;

uint16_t bench_init(void)
{
    cfql_fql_params_t p = cfql_fql_default_params();
    (void)cfql_fql_init(&learner, &p);
    return (uint16_t)sizeof learner;
}

uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out)
{
    int8_t r = cfql_reward_avoid(s->ir[0], s->ir[1]);
    cfql_fql_learn(&learner, (float)r, s->ir[0], s->ir[1]);
    return bench_put_wheels(out, cfql_fql_act(&learner, s->ir[0], s->ir[1]));
}
