/*
 * robot_step.h - the control step shared by the three robot builds
 * (private to the core; included once by each robot_*.c).
 *
 * One step with sensors x_t (cfql/robot.h): (1) the rewards of x_t on the
 * robot's scale, and every learning behaviour that acted at t-1 learns
 * from them with x_t as next state; (2) the subsumption wiring
 * (cfql_subsumption_step()) picks the winner and drives the motors,
 * unless (3) the winner is a learning layer, whose learner then acts on
 * x_t. A learner that did not win has no remembered action, so no update
 * ever spans a gap.
 *
 * A robot file defines CFQL_ROBOT_T and CFQL_ROBOT_PARAMS_T (its robot and
 * parameter types, whose fields the step reads by name), the names of its
 * public functions (cfql/robot.h) CFQL_ROBOT_STEP, CFQL_ROBOT_STEP_BATCH
 * and CFQL_ROBOT_SET_SEEDS before including this header, and defines these
 * hooks (declared here, so the header can come first):
 *
 *   void robot_rewards(CFQL_ROBOT_T *r, const cfql_sensors_t *s);
 *       last_reward_{avoid,seek}{,_paper} of x_t on the robot's scales;
 *   void robot_learn_avoid(CFQL_ROBOT_T *r, const cfql_sensors_t *s);
 *   void robot_learn_seek(CFQL_ROBOT_T *r, const uint16_t seek_in[2]);
 *       the learners' updates with those rewards;
 *   void robot_act_avoid(CFQL_ROBOT_T *r, const cfql_sensors_t *s, cfql_wheels_t *out);
 *   void robot_act_seek(CFQL_ROBOT_T *r, const uint16_t seek_in[2], cfql_wheels_t *out);
 *       the learners' actions.
 *
 * It defines robot_step() and robot_step_batch(), forced inline into the
 * robot's public step and batch functions, so each build compiles to the
 * code it had when the step was written out three times (the hooks are
 * inlined too); the batch calls the public step rather than a second copy.
 * It also defines those public functions, the seed setter, and
 * robot_reset() for the robot's init().
 */
#ifndef CFQL_ROBOT_STEP_H
#define CFQL_ROBOT_STEP_H

#include "cfql/robot.h"

static void robot_rewards(CFQL_ROBOT_T *r, const cfql_sensors_t *s);
static void robot_learn_avoid(CFQL_ROBOT_T *r, const cfql_sensors_t *s);
static void robot_learn_seek(CFQL_ROBOT_T *r, const uint16_t seek_in[2]);
static void robot_act_avoid(CFQL_ROBOT_T *r, const cfql_sensors_t *s, cfql_wheels_t *out);
static void robot_act_seek(CFQL_ROBOT_T *r, const uint16_t seek_in[2], cfql_wheels_t *out);

/* A behaviour's params pointer, NULL when its parameters are compile-time
 * constants (CFQL_FIXED_BEHAVIOURS), which the behaviours then do not read. */
#if CFQL_FIXED_BEHAVIOURS
#define ROBOT_PARAMS(ptr) NULL
#else
#define ROBOT_PARAMS(ptr) (ptr)
#endif

CFQL_INLINE uint8_t robot_step(CFQL_ROBOT_T *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    uint16_t seek_in[2];
    uint8_t b;
    if (r == NULL || s == NULL || out == NULL) {
        return 0xFFu;
    }
    /* (1) Rewards of the previous action, observed in x_t (Section 4). */
    robot_rewards(r, s);
    r->last_learned = 0u;
    cfql_seek_encode(s, ROBOT_PARAMS(&r->p.seek_enc), seek_in);
    /* Eq. (1) (or the FQL / CFQL update) for each learner that acted at
     * t-1; clearing has_last makes sure a learner that loses arbitration
     * never bridges the gap. */
    if (r->avoid.has_last) {
        robot_learn_avoid(r, s);
        r->avoid.has_last = 0u;
        r->last_learned |= CFQL_LEARNED_AVOID;
    }
    if (r->seek.has_last) {
        robot_learn_seek(r, seek_in);
        r->seek.has_last = 0u;
        r->last_learned |= CFQL_LEARNED_SEEK;
    }
    /* (2) The wiring; (3) the winning layer's learner acts on x_t. */
    b = cfql_subsumption_step(&r->wander, &r->escape, ROBOT_PARAMS(&r->p.escape), &r->explore,
                              ROBOT_PARAMS(&r->p.explore), r->p.mode,
                              CFQL_PARAM(r->p.avoid_level, AVOID_LEVEL),
                              ROBOT_PARAMS(&r->p.seek_enc), s, out);
    if (b == (uint8_t)(CFQL_BEHAVIOUR_AVOID | CFQL_SUBSUMPTION_LEARNER)) {
        robot_act_avoid(r, s, out);
    } else if (b == (uint8_t)(CFQL_BEHAVIOUR_SEEK | CFQL_SUBSUMPTION_LEARNER)) {
        robot_act_seek(r, seek_in, out);
    }
    b = (uint8_t)(b & (uint8_t)~CFQL_SUBSUMPTION_LEARNER);
    r->steps++;
    r->last_behaviour = b;
    return b;
}

CFQL_INLINE void robot_step_batch(CFQL_ROBOT_T *r, size_t n, const uint16_t *sensors,
                                  int16_t *wheels, uint8_t *behaviours, int8_t *rewards_paper)
{
    cfql_sensors_t s;
    cfql_wheels_t w;
    /* Pointer walks and a count-down instead of robots[i] and i < n:
     * indexing an array of structs, or forming its end pointer, multiplies
     * by sizeof on targets without a multiplier. */
    for (; n > 0u; n--) {
        uint8_t b;
        s.ir[0] = sensors[0];
        s.ir[1] = sensors[1];
        s.light[0] = sensors[2];
        s.light[1] = sensors[3];
        b = CFQL_ROBOT_STEP(r, &s, &w);
        wheels[0] = w.left;
        wheels[1] = w.right;
        if (behaviours != NULL) {
            *behaviours++ = b;
        }
        if (rewards_paper != NULL) {
            *rewards_paper++ = (r->p.mode == (uint8_t)CFQL_MODE_SEEK)
                                   ? r->last_reward_seek_paper
                                   : r->last_reward_avoid_paper;
        }
        sensors += 4;
        wheels += 2;
        r++;
    }
}

/* init()'s start of the step's memory: no step yet, wander last, nothing
 * learned, no rewards. */
CFQL_INLINE void robot_reset(CFQL_ROBOT_T *r)
{
    r->steps = 0u;
    r->last_behaviour = (uint8_t)CFQL_BEHAVIOUR_WANDER;
    r->last_learned = 0u;
    r->last_reward_avoid = 0;
    r->last_reward_avoid_paper = 0;
    r->last_reward_seek = 0;
    r->last_reward_seek_paper = 0;
}

/* ---- The robot's public step, batch and seed setter (cfql/robot.h) ---- */

uint8_t CFQL_ROBOT_STEP(CFQL_ROBOT_T *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    return robot_step(r, s, out);
}

void CFQL_ROBOT_STEP_BATCH(CFQL_ROBOT_T *robots, size_t n, const uint16_t *sensors,
                           int16_t *wheels, uint8_t *behaviours, int8_t *rewards_paper)
{
    robot_step_batch(robots, n, sensors, wheels, behaviours, rewards_paper);
}

void CFQL_ROBOT_SET_SEEDS(CFQL_ROBOT_PARAMS_T *p, uint32_t wander, uint32_t avoid,
                          uint32_t seek)
{
    p->wander.seed = wander;
    p->avoid.seed = avoid;
    p->seek.seed = seek;
}

#endif /* CFQL_ROBOT_STEP_H */
