/*
 * Subsumption wiring (Brooks 1986; paper Section 2, Fig. 1): every node of
 * the controller in one function, highest layer first.
 *
 * Inputs:  the sensors, the robot mode, wander's state (with its stuck
 *          watch), the escape reflex's state and the layers' parameters.
 * Outputs: the winning behaviour; its wheel pair, unless the winner is a
 *          learning layer whose learner must act (CFQL_SUBSUMPTION_LEARNER).
 *
 * Nodes, in priority order:
 *   U  unstick: while wander's unstick pivot runs it suppresses every
 *      driving layer below (never stop);
 *   A  obstacle avoidance (either IR above avoid_level): its escape reflex
 *      first, then (F) the explore layer's wall follower unless the light
 *      is near (it also drives while it follows a wall it lost, below the
 *      avoid level, and then suppresses seek too), then its learner;
 *      suppresses stop, seek and wander;
 *   S  stop (both light values near): suppresses seek and wander;
 *   T  search target (either light value above seek->level): its learner;
 *      suppresses wander;
 *   W  wander: always active.
 * x == NULL (or CFQL_EXPLORE 0) leaves the explore layer out (the
 * controller without it).
 * In CFQL_MODE_AVOID only A is wired (escape reflex, then learner) and the
 * stuck watch is idle; in CFQL_MODE_SEEK only U and T (the paper's
 * per-behaviour learning experiments, Figs. 11-14).
 */
#include "cfql/robot.h"

/* Node F: 1 when the wall follower drives (navigation only, and only when
 * compiled in: CFQL_EXPLORE), with the wheels in *out. */
CFQL_INLINE uint8_t subsumption_explore(cfql_explore_t *x, const cfql_explore_params_t *p,
                                        uint8_t mode, uint8_t avoid, const cfql_sensors_t *s,
                                        cfql_wheels_t *out)
{
#if CFQL_EXPLORE
    return (uint8_t)((x != NULL) && (mode == (uint8_t)CFQL_MODE_NAVIGATE) &&
                     cfql_explore_follow(x, p, s, avoid, out));
#else
    (void)x;
    (void)p;
    (void)mode;
    (void)avoid;
    (void)s;
    (void)out;
    return 0u;
#endif
}

/* Why the watch sits above everything: the robot's two IR rays miss
 * obstacles touched at 60-90 degrees from the heading (wall ends, posts),
 * and the learned OA policy can push into one it sees on one side only,
 * where every action earns the same reward; in both cases the layers below
 * keep commanding a move the world refuses, for thousands of steps. Light
 * readings that do not change while the robot drives are the one sign of
 * that the controller can sense (docs/controller.md, "Stuck watch"). */
uint8_t cfql_subsumption_step(cfql_wander_t *w, cfql_escape_t *e,
                              const cfql_escape_params_t *escape, cfql_explore_t *x,
                              const cfql_explore_params_t *explore, uint8_t mode,
                              uint16_t avoid_level, const cfql_seek_params_t *seek,
                              const cfql_sensors_t *s, cfql_wheels_t *out)
{
    uint8_t avoid;
    uint8_t stop = 0u;
    uint8_t drives;
    (void)avoid_level; /* Not read with CFQL_FIXED_BEHAVIOURS. */
    /* Activations; the learning modes wire one layer to the motors. */
    if (mode == (uint8_t)CFQL_MODE_AVOID) {
        avoid = 1u;
    } else if (mode == (uint8_t)CFQL_MODE_SEEK) {
        avoid = 0u;
    } else {
        avoid = cfql_avoid_active(s, CFQL_PARAM(avoid_level, AVOID_LEVEL));
        stop = (uint8_t)(!avoid && cfql_stop_active(s));
    }
    /* Node U: the watch counts the steps that drive (not stop; not avoid
     * mode, where the escape reflex frees a pinned robot). */
    drives = (uint8_t)((mode != (uint8_t)CFQL_MODE_AVOID) && !stop);
    cfql_wander_watch(w, s, drives);
    if (drives && (w->unstick != 0u)) {
        cfql_escape_reset(e);
        *out = cfql_wander_step(w);
        return (uint8_t)CFQL_BEHAVIOUR_WANDER;
    }
    /* Node A, first part: a pinned robot turns out first. The reflex
     * forgets its counters whenever avoid is not active. */
    if (avoid) {
        if (cfql_escape_step(e, escape, s, out)) {
            return (uint8_t)CFQL_BEHAVIOUR_AVOID;
        }
    } else {
        cfql_escape_reset(e);
    }
    /* Node F: the explore layer's wall follower; it reports avoid where an
     * obstacle is sensed. */
    if (subsumption_explore(x, explore, mode, avoid, s, out)) {
        return (uint8_t)(avoid ? CFQL_BEHAVIOUR_AVOID : CFQL_BEHAVIOUR_WANDER);
    }
    /* Node A, second part: the learner. */
    if (avoid) {
        return (uint8_t)(CFQL_BEHAVIOUR_AVOID | CFQL_SUBSUMPTION_LEARNER);
    }
    /* Node S: motors off. */
    if (stop) {
        *out = cfql_stop_output();
        return (uint8_t)CFQL_BEHAVIOUR_STOP;
    }
    /* Node T: the search target's learner. */
    if ((mode == (uint8_t)CFQL_MODE_SEEK) || cfql_seek_active(s, seek)) {
        return (uint8_t)(CFQL_BEHAVIOUR_SEEK | CFQL_SUBSUMPTION_LEARNER);
    }
    /* Node W. */
    *out = cfql_wander_step(w);
    return (uint8_t)CFQL_BEHAVIOUR_WANDER;
}
