/*
 * CFQL robot: Compact Fuzzy Q-learning obstacle avoidance (paper Section
 * 3.3, Figs. 5, 23-27) + compact integer Q-learning search target inside
 * the subsumption controller.
 *
 * Inputs:  the four sensor values of one control step.
 * Outputs: the wheel pair of the winning behaviour and its index; the
 *          rewards of the step on the compact scale (avoid 2/1/0, seek
 *          0/1/4) and on the paper scale (-1/0/+1, -2/-1/+2).
 *
 * Integers only, no multiplication, no division and no float anywhere in
 * this file or the modules it calls (checked by core/scripts/avr_check),
 * so the whole controller runs on an 8-bit MCU without a multiplier.
 */
#include "cfql/robot.h"

#include "fixed_ops.h"

void cfql_seek_prior_cql(cfql_cql_t *q, uint16_t bonus)
{
    /* Rows are 3 * brightness + direction; walk them with a pointer (a
     * row stride of 3 indexed by a variable would make the compiler
     * synthesise a multiplication). Base 0 is the fixed point of the
     * integer eq. (1) under the dark reward 0. */
    uint16_t *row = &q->q[0][0];
    uint8_t s, dir = 0u;
    for (s = 0u; s < CFQL_STATES; s++) {
        /* Direction 0 = right brighter -> turn right (action 2); 1 =
         * balanced -> forward; 2 = left brighter -> turn left. Constant
         * indices only, for the same reason as above. */
        row[CFQL_ACTION_LEFT] = (dir == 2u) ? bonus : 0u;
        row[CFQL_ACTION_FORWARD] = (dir == 1u) ? bonus : 0u;
        row[CFQL_ACTION_RIGHT] = (dir == 0u) ? bonus : 0u;
        dir = (uint8_t)((dir == 2u) ? 0u : (dir + 1u));
        row += CFQL_ACTIONS;
    }
}

uint8_t cfql_seek_choose_cql(cfql_cql_t *q, uint16_t *rng, uint8_t epsilon,
                             uint8_t learning, const uint16_t in[2], uint16_t bias)
{
    uint8_t state = cfql_cql_state(q, in[0], in[1]);
    /* The state's row by a byte offset built from additions (cfql/fixed.h):
     * a variable row index becomes a multiplication in gcc's output. */
    const uint16_t *row = cfql_row_u16(&q->q[0][0], state);
    uint8_t fav = (uint8_t)((in[1] <= 2u) ? (2u - in[1]) : 1u);
    uint8_t a = 0u;
    if (learning && (uint8_t)cfql_xorshift16_next(rng) < epsilon) {
        a = cfql_xorshift16_pick3_high(rng);
    } else {
        /* The first maximum of q + bias (the bias on the favoured action
         * only) in 16 bits: a favoured sum that carries out of 16 bits
         * exceeds every other value, so it wins outright; otherwise the
         * sums are exact. A 32-bit sum is four bytes wide on the MCU. */
        uint16_t v0 = row[0];
        uint16_t v1 = row[1];
        uint16_t v2 = row[2];
        uint16_t best;
        uint8_t over;
        if (fav == 0u) {
            v0 = (uint16_t)(v0 + bias);
            over = (uint8_t)(v0 < bias);
        } else if (fav == 1u) {
            v1 = (uint16_t)(v1 + bias);
            over = (uint8_t)(v1 < bias);
        } else {
            v2 = (uint16_t)(v2 + bias);
            over = (uint8_t)(v2 < bias);
        }
        if (over) {
            a = fav;
        } else {
            best = v0;
            if (v1 > best) {
                best = v1;
                a = 1u;
            }
            if (v2 > best) {
                a = 2u;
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

cfql_robot_cfql_params_t cfql_robot_cfql_default_params(void)
{
    cfql_robot_cfql_params_t p;
    p.mode = (uint8_t)CFQL_MODE_NAVIGATE;
    p.learning = 1u;
    p.wander = cfql_wander_default_params();
#if !CFQL_FIXED_BEHAVIOURS
    p.avoid_level = CFQL_AVOID_LEVEL_DEFAULT;
    p.escape = cfql_escape_default_params();
    p.explore = cfql_explore_default_params();
    p.seek_enc = cfql_seek_default_params();
    cfql_seek_actions(p.seek_actions, CFQL_SEEK_INNER_DEFAULT, CFQL_SEEK_OUTER_DEFAULT);
    p.seek_prior = CFQL_SEEK_PRIOR_CQL_DEFAULT;
#endif
    p.avoid = cfql_cfql_default_params();
    p.avoid.seed = 2u;
    /* The same v as the float robots' OA actions (Fig. 9 pairs). */
    p.avoid.speed = (uint8_t)CFQL_ROBOT_AVOID_SPEED_DEFAULT;
    p.seek = cfql_cql_default_params(0u, 1u);
    /* About 5 % exploration, as in the float robots (13 / 256). */
    p.seek.epsilon = 13u;
    p.seek.seed = 3u;
    return p;
}

#if CFQL_FIXED_BEHAVIOURS
/* The checks of cfql_robot_cfql_init() on the compiled-in parameters. */
#if (CFQL_SEEK_INNER_DEFAULT > CFQL_SPEED_LIMIT) || \
    (CFQL_SEEK_INNER_DEFAULT < -CFQL_SPEED_LIMIT) || \
    (CFQL_SEEK_OUTER_DEFAULT > CFQL_SPEED_LIMIT) || \
    (CFQL_SEEK_OUTER_DEFAULT < -CFQL_SPEED_LIMIT) || \
    (CFQL_SEEK_BRIGHT_LOW_DEFAULT > CFQL_SEEK_BRIGHT_HIGH_DEFAULT)
#error "CFQL_SEEK_*_DEFAULT: outside the ranges of the search target's parameters"
#endif

/* Seek wheel pair of an action index: left = (inner, outer), forward =
 * (outer, outer), right = (outer, inner), as cfql_seek_actions() sets. */
static cfql_wheels_t seek_wheels(uint8_t action)
{
    cfql_wheels_t w;
    w.left = (action == (uint8_t)CFQL_ACTION_LEFT) ? CFQL_SEEK_INNER_DEFAULT
                                                   : CFQL_SEEK_OUTER_DEFAULT;
    w.right = (action == (uint8_t)CFQL_ACTION_RIGHT) ? CFQL_SEEK_INNER_DEFAULT
                                                     : CFQL_SEEK_OUTER_DEFAULT;
    return w;
}
#else
/* Seek wheel pair of an action index. Explicit branches: indexing the pair
 * table by a variable makes avr-gcc scale the index with a multiplication. */
static cfql_wheels_t seek_wheels(const int16_t actions[CFQL_ACTIONS][2], uint8_t action)
{
    const int16_t *row = actions[CFQL_ACTION_LEFT];
    cfql_wheels_t w;
    if (action == (uint8_t)CFQL_ACTION_FORWARD) {
        row = actions[CFQL_ACTION_FORWARD];
    } else if (action == (uint8_t)CFQL_ACTION_RIGHT) {
        row = actions[CFQL_ACTION_RIGHT];
    }
    w.left = row[0];
    w.right = row[1];
    return w;
}
#endif

/* ---- The shared step's hooks (robot_step.h) ---------------------------- */

/* The corrected non-negative designs (rewards.h) the learners use, and
 * the paper scale for reports. */
static void robot_rewards(cfql_robot_cfql_t *r, const cfql_sensors_t *s)
{
    r->last_reward_avoid = (int8_t)cfql_reward_avoid_compact(s->ir[0], s->ir[1]);
    r->last_reward_avoid_paper = (int8_t)(r->last_reward_avoid - 1);
    r->last_reward_seek = (int8_t)cfql_reward_seek_compact(s->light[0], s->light[1]);
    r->last_reward_seek_paper = cfql_reward_seek(s->light[0], s->light[1]);
}

static void robot_learn_avoid(cfql_robot_cfql_t *r, const cfql_sensors_t *s)
{
    cfql_cfql_learn(&r->avoid, (uint8_t)r->last_reward_avoid, s->ir[0], s->ir[1]);
}

static void robot_learn_seek(cfql_robot_cfql_t *r, const uint16_t seek_in[2])
{
    cfql_cql_learn(&r->seek, (uint8_t)r->last_reward_seek, seek_in[0], seek_in[1]);
}

static void robot_act_avoid(cfql_robot_cfql_t *r, const cfql_sensors_t *s, cfql_wheels_t *out)
{
    *out = r->p.learning ? cfql_cfql_act(&r->avoid, s->ir[0], s->ir[1])
                         : cfql_cfql_greedy(&r->avoid, s->ir[0], s->ir[1]);
}

static void robot_act_seek(cfql_robot_cfql_t *r, const uint16_t seek_in[2], cfql_wheels_t *out)
{
    uint8_t a = cfql_seek_choose_cql(&r->seek, &r->seek_rng, r->seek.epsilon, r->p.learning,
                                     seek_in, CFQL_PARAM(r->p.seek_prior, SEEK_PRIOR_CQL));
#if CFQL_FIXED_BEHAVIOURS
    *out = seek_wheels(a);
#else
    *out = seek_wheels(r->p.seek_actions, a);
#endif
}

#define CFQL_ROBOT_T cfql_robot_cfql_t
#define CFQL_ROBOT_PARAMS_T cfql_robot_cfql_params_t
#define CFQL_ROBOT_STEP cfql_robot_cfql_step
#define CFQL_ROBOT_STEP_BATCH cfql_robot_cfql_step_batch
#define CFQL_ROBOT_SET_SEEDS cfql_robot_cfql_set_seeds
#include "robot_step.h"

int cfql_robot_cfql_init(cfql_robot_cfql_t *r, const cfql_robot_cfql_params_t *p)
{
    int rc;
#if CFQL_FIXED_BEHAVIOURS
    cfql_cql_params_t seek;
#endif
    if (r == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->mode > (uint8_t)CFQL_MODE_SEEK || p->learning > 1u) {
        return CFQL_ERR_PARAM;
    }
#if CFQL_FIXED_BEHAVIOURS
    r->p.mode = p->mode;
    r->p.learning = p->learning;
    seek = p->seek;
    seek.low = 0u;
    seek.high = 1u;
    /* A flat table (0, the image of never reaching the light), filled by
     * init; the prior acts in the choice (cfql_seek_choose_cql()). */
    seek.q_init = 0u;
    if ((rc = cfql_wander_init(&r->wander, &p->wander)) != CFQL_OK ||
        (rc = cfql_escape_init(&r->escape, NULL)) != CFQL_OK ||
        (rc = cfql_explore_init(&r->explore, NULL)) != CFQL_OK ||
        (rc = cfql_cfql_init(&r->avoid, &p->avoid)) != CFQL_OK ||
        (rc = cfql_cql_init(&r->seek, &seek)) != CFQL_OK) {
        return rc;
    }
    r->seek_rng = cfql_xorshift16_seed(p->seek.seed ^ 0x5EEDu);
#else
    if ((rc = cfql_check_wheel_pairs(p->seek_actions)) != CFQL_OK ||
        (rc = cfql_seek_check_params(&p->seek_enc)) != CFQL_OK) {
        return rc;
    }
    r->p = *p;
    r->p.seek.low = 0u;
    r->p.seek.high = 1u;
    if ((rc = cfql_wander_init(&r->wander, &r->p.wander)) != CFQL_OK ||
        (rc = cfql_escape_init(&r->escape, &r->p.escape)) != CFQL_OK ||
        (rc = cfql_explore_init(&r->explore, &r->p.explore)) != CFQL_OK ||
        (rc = cfql_cfql_init(&r->avoid, &r->p.avoid)) != CFQL_OK ||
        (rc = cfql_cql_init(&r->seek, &r->p.seek)) != CFQL_OK) {
        return rc;
    }
    /* A flat table (0, the image of never reaching the light); the prior
     * acts in the choice (cfql_seek_choose_cql()). */
    cfql_seek_prior_cql(&r->seek, 0u);
    r->seek_rng = cfql_xorshift16_seed(r->p.seek.seed ^ 0x5EEDu);
#endif
    robot_reset(r);
    return CFQL_OK;
}
