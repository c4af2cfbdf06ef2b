/*
 * bench/mcu/fw_ql_float.c - one obstacle-avoidance step of float tabular QL
 * (paper eq. 1): reward of x_t (QL scale -1/0/+1), learn(r, x_t) on the
 * previous action, then act(x_t). Output: the action index.
 */
#include "cfql/ql.h"
#include "cfql/rewards.h"
#include "fw_common.h"

static cfql_ql_t learner;

uint16_t bench_init(void)
{
    cfql_ql_params_t p = cfql_ql_default_params(BENCH_IR_LOW, BENCH_IR_HIGH);
    (void)cfql_ql_init(&learner, &p);
    return (uint16_t)sizeof learner;
}

uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out)
{
    int8_t r = cfql_reward_avoid(s->ir[0], s->ir[1]);
    cfql_ql_learn(&learner, (float)r, s->ir[0], s->ir[1]);
    out[0] = cfql_ql_act(&learner, s->ir[0], s->ir[1]);
    return 1u;
}
