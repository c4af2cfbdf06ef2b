/*
 * main_cfql.c - image for the integer-only proof of the CFQL learner: calls
 * every public function of cfql/cfql.h with run-time (volatile) operands,
 * so the linker keeps all of it and nothing is constant-folded.
 */
#include "cfql/cfql.h"

volatile uint16_t avr_in[4];
volatile int16_t avr_out[4];
static cfql_cfql_t learner;

int main(void)
{
    cfql_cfql_params_t p = cfql_cfql_default_params();
    uint8_t mu[3];
    uint8_t choice[CFQL_RULES] = {0, 1, 2, 0, 1, 2, 0, 1, 2};
    uint16_t rng = cfql_xorshift16_seed(avr_in[2]);
    p.seed = avr_in[3];
    if (cfql_cfql_init(&learner, &p) != CFQL_OK) {
        return 1;
    }
    for (;;) {
        uint16_t ir0 = avr_in[0];
        uint16_t ir1 = avr_in[1];
        cfql_wheels_t w;
        cfql_cfql_learn(&learner, (uint8_t)avr_in[2], ir0, ir1);
        w = cfql_cfql_act(&learner, ir0, ir1);
        avr_out[0] = w.left;
        avr_out[1] = w.right;
        w = cfql_cfql_greedy(&learner, ir1, ir0);
        avr_out[3] = cfql_cfql_act_choice(&learner, ir1, ir0, choice).left;
        cfql_cfql_membership(ir0, mu);
        avr_out[2] = (int16_t)(w.left + mu[0] + mu[1] + mu[2] + cfql_cfql_position(ir1));
        avr_out[3] = (int16_t)(cfql_cfql_value(&learner, ir0, ir1) + cfql_cfql_last_q(&learner) +
                               cfql_xorshift16_next(&rng));
    }
}
