/*
 * robot_float.h - the search target of the two float robots, written once
 * (private to the core; included by robot_ql.c and robot_fql.c, which
 * differ only in their avoid learner).
 *
 * The search target is tabular Q-learning over the encoded light levels
 * (cfql_seek_encode()), a flat table at the value of never reaching the
 * light with the phototactic prior in its choice (cfql_seek_choose_ql()),
 * and its own exploration stream. Both robots report their rewards on the
 * QL / FQL scale, which is the paper's.
 *
 * A robot file defines, before including this header (which includes
 * robot_step.h), the names robot_step.h asks for and two for init():
 * CFQL_ROBOT_AVOID_INIT, its avoid learner's init function, and
 * CFQL_ROBOT_CHECK_AVOID(p), the check of the avoid parameters that init()
 * makes before any learner starts (CFQL_OK when the learner's own init()
 * checks them all). Macros, not hook functions: through a function, even a
 * forced-inline one, gcc allocates init()'s registers differently and the
 * MCU image changes. The robot file then defines robot_step.h's hooks of
 * its avoid learner, robot_learn_avoid() and robot_act_avoid(). This header
 * defines the robot's default_params() but for the avoid learner
 * (robot_float_defaults(), robot_float_seek_defaults()), its init()
 * (robot_float_init()), and the three other step hooks: robot_rewards(),
 * robot_learn_seek() and robot_act_seek().
 */
#ifndef CFQL_ROBOT_FLOAT_H
#define CFQL_ROBOT_FLOAT_H

#include "robot_step.h"

/* default_params(), in two parts around the avoid learner's defaults (in
 * this order, so each robot's image stays as it was when the parts were
 * written out in both files): navigation, learning on and the behaviours'
 * defaults; then the search target's encoding, QL learner, wheel pairs and
 * prior weight 1. */
CFQL_INLINE void robot_float_defaults(CFQL_ROBOT_PARAMS_T *p)
{
    p->mode = (uint8_t)CFQL_MODE_NAVIGATE;
    p->learning = 1u;
    p->avoid_level = CFQL_AVOID_LEVEL_DEFAULT;
    p->wander = cfql_wander_default_params();
    p->escape = cfql_escape_default_params();
    p->explore = cfql_explore_default_params();
}

CFQL_INLINE void robot_float_seek_defaults(CFQL_ROBOT_PARAMS_T *p)
{
    p->seek_enc = cfql_seek_default_params();
    p->seek = cfql_robot_seek_ql_default_params();
    cfql_seek_actions(p->seek_actions, CFQL_SEEK_INNER_DEFAULT, CFQL_SEEK_OUTER_DEFAULT);
    p->seek_prior = 1.0f;
}

/* The robot's init(), in the order the robots have always made its steps:
 * the parameter checks (mode, learning and prior, the avoid learner's own
 * (CFQL_ROBOT_CHECK_AVOID), the seek wheel pairs, the light encoding), the
 * behaviours and learners on the robot's copy of the parameters, the
 * search target's prior and exploration stream, the step's memory. The
 * search target sees levels 0..2 (low 0, high 1: cfql_seek_encode()), and
 * every one of its actions starts at the value of never reaching the
 * light, -2 / (1 - gamma): the fixed point of eq. (1) under the dark
 * reward, so the prior bonus in the choice is the only initial preference. */
CFQL_INLINE int robot_float_init(CFQL_ROBOT_T *r, const CFQL_ROBOT_PARAMS_T *p)
{
    int rc;
    if (r == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->mode > (uint8_t)CFQL_MODE_SEEK || p->learning > 1u ||
        !(p->seek_prior >= 0.0f && p->seek_prior <= 1000.0f)) {
        return CFQL_ERR_PARAM;
    }
    if ((rc = CFQL_ROBOT_CHECK_AVOID(p)) != CFQL_OK ||
        (rc = cfql_check_wheel_pairs(p->seek_actions)) != CFQL_OK ||
        (rc = cfql_seek_check_params(&p->seek_enc)) != CFQL_OK) {
        return rc;
    }
    r->p = *p;
    r->p.seek.low = 0u;
    r->p.seek.high = 1u;
    if ((rc = cfql_wander_init(&r->wander, &r->p.wander)) != CFQL_OK ||
        (rc = cfql_escape_init(&r->escape, &r->p.escape)) != CFQL_OK ||
        (rc = cfql_explore_init(&r->explore, &r->p.explore)) != CFQL_OK ||
        (rc = CFQL_ROBOT_AVOID_INIT(&r->avoid, &r->p.avoid)) != CFQL_OK ||
        (rc = cfql_ql_init(&r->seek, &r->p.seek)) != CFQL_OK) {
        return rc;
    }
    cfql_seek_prior_ql(&r->seek, -2.0f / (1.0f - r->p.seek.gamma), 0.0f);
    cfql_rng_seed(&r->seek_rng, r->p.seek.seed ^ 0x5EEDu);
    r->seek_epsilon_u32 = r->seek.epsilon_u32;
    robot_reset(r);
    return CFQL_OK;
}

/* ---- The shared step's hooks (robot_step.h) ---------------------------- */

/* QL's and FQL's own scale is the paper scale (Section 4.1). */
static void robot_rewards(CFQL_ROBOT_T *r, const cfql_sensors_t *s)
{
    r->last_reward_avoid = cfql_reward_avoid(s->ir[0], s->ir[1]);
    r->last_reward_avoid_paper = r->last_reward_avoid;
    r->last_reward_seek = cfql_reward_seek(s->light[0], s->light[1]);
    r->last_reward_seek_paper = r->last_reward_seek;
}

static void robot_learn_seek(CFQL_ROBOT_T *r, const uint16_t seek_in[2])
{
    cfql_ql_learn(&r->seek, (float)r->last_reward_seek, seek_in[0], seek_in[1]);
}

static void robot_act_seek(CFQL_ROBOT_T *r, const uint16_t seek_in[2], cfql_wheels_t *out)
{
    uint8_t a = cfql_seek_choose_ql(&r->seek, &r->seek_rng, r->seek_epsilon_u32, r->p.learning,
                                    seek_in, r->p.seek_prior);
    out->left = r->p.seek_actions[a][0];
    out->right = r->p.seek_actions[a][1];
}

#endif /* CFQL_ROBOT_FLOAT_H */
