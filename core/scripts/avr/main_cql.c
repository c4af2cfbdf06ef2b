/*
 * main_cql.c - image for the integer-only proof of compact QL: calls every
 * public function of cfql/cql.h with run-time (volatile) operands.
 */
#include "cfql/cql.h"
#include "cfql/rewards.h"

volatile uint16_t avr_in[4];
volatile uint16_t avr_out[2];
static cfql_cql_t learner;

int main(void)
{
    cfql_cql_params_t p = cfql_cql_default_params(avr_in[2], avr_in[3]);
    if (cfql_cql_init(&learner, &p) != CFQL_OK) {
        return 1;
    }
    for (;;) {
        uint16_t a = avr_in[0];
        uint16_t b = avr_in[1];
        uint8_t s;
        cfql_cql_learn(&learner, cfql_reward_seek_compact(a, b), a, b);
        avr_out[0] = cfql_cql_act(&learner, a, b);
        s = cfql_cql_state(&learner, b, a);
        cfql_cql_update(&learner, s, (uint8_t)(a & 1u), (uint8_t)b, cfql_cql_greedy(&learner, s));
        avr_out[1] = (&learner.q[0][0])[learner.last_state];
    }
}
