/*
 * FQL robot: Fuzzy Q-learning obstacle avoidance (global continuous
 * action, paper Section 3.2, Figs. 18-22) + tabular Q-learning search
 * target inside the subsumption controller. Float code.
 *
 * Inputs:  the four sensor values of one control step.
 * Outputs: the wheel pair of the winning behaviour and its index; the
 *          rewards of the step on the QL/FQL scale (the paper scale).
 */
#include "cfql/robot.h"

cfql_robot_fql_params_t cfql_robot_fql_default_params(void)
{
    cfql_robot_fql_params_t p;
    p.mode = (uint8_t)CFQL_MODE_NAVIGATE;
    p.learning = 1u;
    p.avoid_level = CFQL_AVOID_LEVEL_DEFAULT;
    p.wander = cfql_wander_default_params();
    p.escape = cfql_escape_default_params();
    p.avoid = cfql_fql_default_params();
    p.avoid.seed = 2u;
    /* Fig. 9's forward pivots instead of the learner's Fig. 8 default (in
     * place turns): the three robots then share one action set, and every
     * action moves the robot forward (docs/controller.md, "Avoid mode"). */
    cfql_robot_avoid_actions_fig9(p.avoid.actions, CFQL_ROBOT_AVOID_SPEED_DEFAULT);
    p.seek_enc = cfql_seek_default_params();
    p.seek = cfql_robot_seek_ql_default_params();
    cfql_seek_actions(p.seek_actions, CFQL_SEEK_INNER_DEFAULT, CFQL_SEEK_OUTER_DEFAULT);
    p.seek_prior = 1.0f;
    return p;
}

int cfql_robot_fql_init(cfql_robot_fql_t *r, const cfql_robot_fql_params_t *p)
{
    int rc;
    if (r == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->mode > (uint8_t)CFQL_MODE_SEEK || p->learning > 1u ||
        !(p->seek_prior >= 0.0f && p->seek_prior <= 1000.0f)) {
        return CFQL_ERR_PARAM;
    }
    if ((rc = cfql_check_wheel_pairs(p->seek_actions)) != CFQL_OK ||
        (rc = cfql_seek_check_params(&p->seek_enc)) != CFQL_OK) {
        return rc;
    }
    r->p = *p;
    r->p.seek.low = 0u;
    r->p.seek.high = 1u;
    if ((rc = cfql_wander_init(&r->wander, &r->p.wander)) != CFQL_OK ||
        (rc = cfql_escape_init(&r->escape, &r->p.escape)) != CFQL_OK ||
        (rc = cfql_fql_init(&r->avoid, &r->p.avoid)) != CFQL_OK ||
        (rc = cfql_ql_init(&r->seek, &r->p.seek)) != CFQL_OK) {
        return rc;
    }
    /* Same prior as the QL robot: base = -2 / (1 - gamma). */
    /* Same seek policy as the QL robot: a flat table at -2 / (1 - gamma),
     * the prior in the choice (cfql_seek_choose_ql()). */
    cfql_seek_prior_ql(&r->seek, -2.0f / (1.0f - r->p.seek.gamma), 0.0f);
    cfql_rng_seed(&r->seek_rng, r->p.seek.seed ^ 0x5EEDu);
    r->seek_epsilon_u32 = r->seek.epsilon_u32;
    r->steps = 0u;
    r->last_behaviour = (uint8_t)CFQL_BEHAVIOUR_WANDER;
    r->last_learned = 0u;
    r->last_reward_avoid = 0;
    r->last_reward_avoid_paper = 0;
    r->last_reward_seek = 0;
    r->last_reward_seek_paper = 0;
    return CFQL_OK;
}

/* ---- The shared step's hooks (robot_step.h) ---------------------------- */

/* FQL's own scale is the paper scale. */
static void robot_rewards(cfql_robot_fql_t *r, const cfql_sensors_t *s)
{
    r->last_reward_avoid = cfql_reward_avoid(s->ir[0], s->ir[1]);
    r->last_reward_avoid_paper = r->last_reward_avoid;
    r->last_reward_seek = cfql_reward_seek(s->light[0], s->light[1]);
    r->last_reward_seek_paper = r->last_reward_seek;
}

/* The FQL update with x_t as x' (TD error e = r + gamma V(x') - Q(x, A)). */
static void robot_learn_avoid(cfql_robot_fql_t *r, const cfql_sensors_t *s)
{
    cfql_fql_learn(&r->avoid, (float)r->last_reward_avoid, s->ir[0], s->ir[1]);
}

static void robot_learn_seek(cfql_robot_fql_t *r, const uint16_t seek_in[2])
{
    cfql_ql_learn(&r->seek, (float)r->last_reward_seek, seek_in[0], seek_in[1]);
}

static void robot_act_avoid(cfql_robot_fql_t *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    *out = r->p.learning ? cfql_fql_act(&r->avoid, s->ir[0], s->ir[1])
                         : cfql_fql_greedy(&r->avoid, s->ir[0], s->ir[1]);
}

static void robot_act_seek(cfql_robot_fql_t *r, const uint16_t seek_in[2], cfql_wheels_t *out)
{
    uint8_t a = cfql_seek_choose_ql(&r->seek, &r->seek_rng, r->seek_epsilon_u32, r->p.learning,
                                    seek_in, r->p.seek_prior);
    out->left = r->p.seek_actions[a][0];
    out->right = r->p.seek_actions[a][1];
}

#define CFQL_ROBOT_T cfql_robot_fql_t
#define CFQL_ROBOT_STEP cfql_robot_fql_step
#include "robot_step.h"

uint8_t cfql_robot_fql_step(cfql_robot_fql_t *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    return robot_step(r, s, out);
}

void cfql_robot_fql_step_batch(cfql_robot_fql_t *robots, size_t n,
                               const uint16_t *sensors, int16_t *wheels,
                               uint8_t *behaviours, int8_t *rewards_paper)
{
    robot_step_batch(robots, n, sensors, wheels, behaviours, rewards_paper);
}

void cfql_robot_fql_set_seeds(cfql_robot_fql_params_t *p, uint32_t wander, uint32_t avoid,
                              uint32_t seek)
{
    p->wander.seed = wander;
    p->avoid.seed = avoid;
    p->seek.seed = seek;
}
