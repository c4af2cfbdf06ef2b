/*
 * bench/mcu/fw_ql_int.c - one obstacle-avoidance step of the compact integer
 * QL (cfql/cql.h): non-negative reward of x_t (2/1/0), learn(r, x_t) on the
 * previous action, then act(x_t). Output: the action index.
 */
#include "cfql/cql.h"
#include "cfql/rewards.h"
#include "fw_common.h"

static cfql_cql_t learner;

uint16_t bench_init(void)
{
    cfql_cql_params_t p = cfql_cql_default_params(BENCH_IR_LOW, BENCH_IR_HIGH);
    (void)cfql_cql_init(&learner, &p);
    return (uint16_t)sizeof learner;
}

uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out)
{
    uint8_t r = cfql_reward_avoid_compact(s->ir[0], s->ir[1]);
    cfql_cql_learn(&learner, r, s->ir[0], s->ir[1]);
    out[0] = cfql_cql_act(&learner, s->ir[0], s->ir[1]);
    return 1u;
}
