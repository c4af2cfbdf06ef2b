/*
 * main_cfql_robot.c - the CFQL learner as a robot links it: init, act and
 * learn only (what the ObstacleAvoidance example uses), so the footprint
 * shows the learner a firmware carries, without the inspection helpers
 * (membership, value, greedy, act_choice) that main_cfql.c also calls.
 */
#include "cfql/cfql.h"

volatile uint16_t avr_in[3];
volatile int16_t avr_out[2];
static cfql_cfql_t learner;

int main(void)
{
    cfql_cfql_params_t p = cfql_cfql_default_params();
    p.seed = avr_in[2];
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
    }
}
