/*
 * Subsumption arbiter (Brooks 1986; paper Section 2, Fig. 1).
 *
 * Inputs:  the activation flags of the avoid, stop and search target layers
 *          (wander is always active), and the robot mode.
 * Outputs: the winning behaviour, whose wheel pair drives the motors.
 *
 * Wiring, highest layer first: AVOID suppresses the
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

/* Why a watch above the arbiter: the robot's two IR rays miss obstacles
 * touched at 60-90 degrees from the heading (wall ends, posts), and the
 * learned OA policy can push into one it sees on one side only, where every
 * action earns the same reward; in both cases the layers below keep
 * commanding a move the world refuses, for thousands of steps. Light
 * readings that do not change while the robot drives are the one sign of
 * that the controller can sense (docs/controller.md, "Stuck watch"). */
cfql_behaviour_t cfql_robot_unstick(cfql_wander_t *w, uint8_t mode, const cfql_sensors_t *s,
                                    cfql_behaviour_t b)
{
    /* Not in avoid mode: there the OA layer drives at every step and its
     * escape reflex handles a pinned robot. */
    uint8_t drives = (uint8_t)((mode != (uint8_t)CFQL_MODE_AVOID) &&
                               (b != CFQL_BEHAVIOUR_STOP));
    cfql_wander_watch(w, s, drives);
    if (drives && w->unstick != 0u) {
        return CFQL_BEHAVIOUR_WANDER;
    }
    return b;
}
