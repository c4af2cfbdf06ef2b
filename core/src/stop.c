/*
 * Stop behaviour (paper Section 2, Fig. 1).
 *
 * Inputs:  the two light values (rise towards the light).
 * Outputs: active = 1 when both exceed CFQL_LIGHT_NEAR_THRESHOLD (300), the
 *          same test that earns the search target its top reward +2 (paper
 *          Section 4.2); wheels = (0, 0), motors off.
 */
#include "cfql/behaviours.h"

uint8_t cfql_stop_active(const cfql_sensors_t *s)
{
    return (uint8_t)((s->light[0] > CFQL_LIGHT_NEAR_THRESHOLD) &&
                     (s->light[1] > CFQL_LIGHT_NEAR_THRESHOLD));
}

cfql_wheels_t cfql_stop_output(void)
{
    cfql_wheels_t w;
    w.left = 0;
    w.right = 0;
    return w;
}
