/*
 * Subsumption arbiter (Brooks 1986; paper Section 2, Fig. 1).
 *
 * Inputs:  the activation flags of the avoid, stop and search target layers
 *          (wander is always active), and the robot mode.
 * Outputs: the winning behaviour, whose wheel pair drives the motors.
 *
 * Wiring, highest layer first (DESIGN.md section 2): AVOID suppresses the
 * outputs of STOP, SEEK and WANDER; STOP suppresses SEEK and WANDER; SEEK
 * suppresses WANDER. Every suppression node is written out below as one
 * test so the wiring can be read off the code.
 */
#include "cfql/robot.h"

cfql_behaviour_t cfql_subsumption_arbitrate(const cfql_activation_t *a)
{
    /* Suppression node S1: obstacle avoidance over everything below. */
    if (a->avoid) {
        return CFQL_BEHAVIOUR_AVOID;
    }
    /* Suppression node S2: stop (light very near) over seek and wander. */
    if (a->stop) {
        return CFQL_BEHAVIOUR_STOP;
    }
    /* Suppression node S3: search target (light sensed) over wander. */
    if (a->seek) {
        return CFQL_BEHAVIOUR_SEEK;
    }
    return CFQL_BEHAVIOUR_WANDER;
}

cfql_behaviour_t cfql_robot_select(uint8_t mode, const cfql_sensors_t *s,
                                   uint16_t avoid_level,
                                   const cfql_seek_params_t *seek)
{
    cfql_activation_t a;
    /* The learning modes wire one layer straight to the motors (the paper's
     * per-behaviour learning experiments, Figs. 11-14). */
    if (mode == (uint8_t)CFQL_MODE_AVOID) {
        return CFQL_BEHAVIOUR_AVOID;
    }
    if (mode == (uint8_t)CFQL_MODE_SEEK) {
        return CFQL_BEHAVIOUR_SEEK;
    }
    a.avoid = cfql_avoid_active(s, avoid_level);
    a.stop = cfql_stop_active(s);
    a.seek = cfql_seek_active(s, seek);
    return cfql_subsumption_arbitrate(&a);
}
