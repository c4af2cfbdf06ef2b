/*
 * QL robot: tabular Q-learning obstacle avoidance + tabular Q-learning
 * search target inside the subsumption controller (paper Sections 2, 3.1
 * and 4.1, Figs. 11-17). Float code.
 *
 * Inputs:  the four sensor values of one control step.
 * Outputs: the wheel pair of the winning behaviour and its index; the
 *          rewards of the step on the QL scale (which is the paper scale).
 */
#include "cfql/robot.h"

/* Phototactic prior, shared with the FQL robot: rows are the 9 states
 * 3 * brightness + direction, so the favoured action of row s is
 * 2 - (s mod 3), walked with a counter instead of a division. */
void cfql_seek_prior_ql(cfql_ql_t *q, float base, float bonus)
{
    uint8_t s, a, dir = 0u;
    for (s = 0u; s < CFQL_STATES; s++) {
        for (a = 0u; a < CFQL_ACTIONS; a++) {
            q->q[s][a] = base;
        }
        /* Direction 0 = right brighter -> turn right (action 2). */
        q->q[s][2u - dir] = base + bonus;
        dir = (uint8_t)((dir == 2u) ? 0u : (dir + 1u));
    }
}

void cfql_robot_avoid_actions_fig9(int16_t actions[CFQL_ACTIONS][2], int16_t v)
{
    actions[CFQL_ACTION_LEFT][0] = 0;
    actions[CFQL_ACTION_LEFT][1] = v;
    actions[CFQL_ACTION_FORWARD][0] = v;
    actions[CFQL_ACTION_FORWARD][1] = v;
    actions[CFQL_ACTION_RIGHT][0] = v;
    actions[CFQL_ACTION_RIGHT][1] = 0;
}

uint8_t cfql_seek_choose_ql(cfql_ql_t *q, cfql_rng_t *rng, uint32_t epsilon_u32,
                            uint8_t learning, const uint16_t in[2], float bias)
{
    uint8_t state = cfql_ql_state(q, in[0], in[1]);
    const float *row = q->q[state];
    uint8_t fav = (uint8_t)((in[1] <= 2u) ? (2u - in[1]) : 1u);
    uint8_t a = 0u;
    uint8_t k;
    if (learning && cfql_rng_next(rng) < epsilon_u32) {
        a = cfql_rng_action(rng);
    } else {
        float best = row[0] + ((fav == 0u) ? bias : 0.0f);
        for (k = 1u; k < CFQL_ACTIONS; k++) {
            float v = row[k] + ((fav == k) ? bias : 0.0f);
            if (v > best) {
                best = v;
                a = k;
            }
        }
    }
    if (learning) {
        q->last_state = state;
        q->last_action = a;
        q->has_last = 1u;
    }
    return a;
}

/* Seek learner defaults shared by the QL and FQL robots. */
cfql_ql_params_t cfql_robot_seek_ql_default_params(void)
{
    cfql_ql_params_t q = cfql_ql_default_params(0u, 1u);
    /* Little exploration: the reward is sparse, and the phototactic prior
     * is the behaviour's knowledge far from the light (docs/controller.md). */
    q.epsilon = 0.05f;
    q.seed = 3u;
    return q;
}

cfql_robot_ql_params_t cfql_robot_ql_default_params(void)
{
    cfql_robot_ql_params_t p;
    p.mode = (uint8_t)CFQL_MODE_NAVIGATE;
    p.learning = 1u;
    p.avoid_level = CFQL_AVOID_LEVEL_DEFAULT;
    p.wander = cfql_wander_default_params();
    p.escape = cfql_escape_default_params();
    /* IR levels: far <= 100 (the reward threshold), near > 300. */
    p.avoid = cfql_ql_default_params(CFQL_IR_FAR_THRESHOLD, 300u);
    p.avoid.seed = 2u;
    /* The same turn-left / forward / turn-right pairs as the FQL and CFQL
     * robots: Fig. 9's forward pivots (0, v), (v, v), (v, 0). Every action
     * moves the robot forward, so the OA reward measures avoidance skill
     * rather than spinning in place (docs/controller.md, "Avoid mode"). */
    cfql_robot_avoid_actions_fig9(p.avoid_actions, CFQL_ROBOT_AVOID_SPEED_DEFAULT);
    p.seek_enc = cfql_seek_default_params();
    p.seek = cfql_robot_seek_ql_default_params();
    cfql_seek_actions(p.seek_actions, CFQL_SEEK_INNER_DEFAULT, CFQL_SEEK_OUTER_DEFAULT);
    p.seek_prior = 1.0f;
    return p;
}

/* Value of never reaching the light, -2 / (1 - gamma), the base of the
 * seek prior: every action starts at the fixed point of eq. (1) under the
 * dark reward, so the prior bonus is the only initial preference. */
static float seek_base(const cfql_ql_params_t *q)
{
    return -2.0f / (1.0f - q->gamma);
}

int cfql_robot_ql_init(cfql_robot_ql_t *r, const cfql_robot_ql_params_t *p)
{
    int rc;
    if (r == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->mode > (uint8_t)CFQL_MODE_SEEK || p->learning > 1u ||
        !(p->seek_prior >= 0.0f && p->seek_prior <= 1000.0f)) {
        return CFQL_ERR_PARAM;
    }
    if ((rc = cfql_check_wheel_pairs(p->avoid_actions)) != CFQL_OK ||
        (rc = cfql_check_wheel_pairs(p->seek_actions)) != CFQL_OK ||
        (rc = cfql_seek_check_params(&p->seek_enc)) != CFQL_OK) {
        return rc;
    }
    r->p = *p;
    /* The seek learner sees encoded levels 0..2 (cfql_seek_encode()). */
    r->p.seek.low = 0u;
    r->p.seek.high = 1u;
    if ((rc = cfql_wander_init(&r->wander, &r->p.wander)) != CFQL_OK ||
        (rc = cfql_escape_init(&r->escape, &r->p.escape)) != CFQL_OK ||
        (rc = cfql_ql_init(&r->avoid, &r->p.avoid)) != CFQL_OK ||
        (rc = cfql_ql_init(&r->seek, &r->p.seek)) != CFQL_OK) {
        return rc;
    }
    /* Every seek action starts at the value of never reaching the light;
     * the prior acts in the choice (cfql_seek_choose_ql()). */
    cfql_seek_prior_ql(&r->seek, seek_base(&r->p.seek), 0.0f);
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

static uint8_t ql_choose(cfql_ql_t *q, uint8_t learning, uint16_t in0, uint16_t in1)
{
    if (learning) {
        return cfql_ql_act(q, in0, in1);
    }
    return cfql_ql_greedy(q, cfql_ql_state(q, in0, in1));
}

/* ---- The shared step's hooks (robot_step.h) ---------------------------- */

/* QL's own scale is the paper scale (Section 4.1). */
static void robot_rewards(cfql_robot_ql_t *r, const cfql_sensors_t *s)
{
    r->last_reward_avoid = cfql_reward_avoid(s->ir[0], s->ir[1]);
    r->last_reward_avoid_paper = r->last_reward_avoid;
    r->last_reward_seek = cfql_reward_seek(s->light[0], s->light[1]);
    r->last_reward_seek_paper = r->last_reward_seek;
}

static void robot_learn_avoid(cfql_robot_ql_t *r, const cfql_sensors_t *s)
{
    cfql_ql_learn(&r->avoid, (float)r->last_reward_avoid, s->ir[0], s->ir[1]);
}

static void robot_learn_seek(cfql_robot_ql_t *r, const uint16_t seek_in[2])
{
    cfql_ql_learn(&r->seek, (float)r->last_reward_seek, seek_in[0], seek_in[1]);
}

static void robot_act_avoid(cfql_robot_ql_t *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    uint8_t a = ql_choose(&r->avoid, r->p.learning, s->ir[0], s->ir[1]);
    out->left = r->p.avoid_actions[a][0];
    out->right = r->p.avoid_actions[a][1];
}

static void robot_act_seek(cfql_robot_ql_t *r, const uint16_t seek_in[2], cfql_wheels_t *out)
{
    uint8_t a = cfql_seek_choose_ql(&r->seek, &r->seek_rng, r->seek_epsilon_u32, r->p.learning,
                                    seek_in, r->p.seek_prior);
    out->left = r->p.seek_actions[a][0];
    out->right = r->p.seek_actions[a][1];
}

#define CFQL_ROBOT_T cfql_robot_ql_t
#define CFQL_ROBOT_STEP cfql_robot_ql_step
#include "robot_step.h"

uint8_t cfql_robot_ql_step(cfql_robot_ql_t *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    return robot_step(r, s, out);
}

void cfql_robot_ql_step_batch(cfql_robot_ql_t *robots, size_t n,
                              const uint16_t *sensors, int16_t *wheels,
                              uint8_t *behaviours, int8_t *rewards_paper)
{
    robot_step_batch(robots, n, sensors, wheels, behaviours, rewards_paper);
}

void cfql_robot_ql_set_seeds(cfql_robot_ql_params_t *p, uint32_t wander, uint32_t avoid,
                             uint32_t seek)
{
    p->wander.seed = wander;
    p->avoid.seed = avoid;
    p->seek.seed = seek;
}
