/*
 * Obstacle avoidance behaviour: activation rule (highest priority layer).
 *
 * Inputs:  the two IR values (rise as an obstacle gets closer) and the
 *          activation level.
 * Outputs: active = 1 when either IR value exceeds the level. The wheel pair
 *          comes from the robot's learner (QL, FQL or CFQL, cfql/robot.h).
 *
 * The default level (CFQL_AVOID_LEVEL_DEFAULT = 50) is below the reward
 * threshold 100 (paper Section 4: "far" is <= 100), so the learner takes
 * over, and is rewarded, while the obstacle is still "far" and can learn
 * which action keeps it far; a level at or above 100 would hand it only
 * states that already earn 0 or -1.
 */
#include "cfql/behaviours.h"

uint8_t cfql_avoid_active(const cfql_sensors_t *s, uint16_t level)
{
    return (uint8_t)((s->ir[0] > level) || (s->ir[1] > level));
}

/*
 * Escape reflex of the avoid layer (cfql/behaviours.h).
 *
 * Inputs:  the two IR values of the step.
 * Outputs: 1 and a non-negative pivot wheel pair while an escape drives,
 *          0 otherwise. Integers only (a counter and compares).
 */
cfql_escape_params_t cfql_escape_default_params(void)
{
    cfql_escape_params_t p;
    p.level = CFQL_ESCAPE_LEVEL_DEFAULT;
    p.patience = CFQL_ESCAPE_PATIENCE_DEFAULT;
    p.steps = CFQL_ESCAPE_STEPS_DEFAULT;
    p.speed = CFQL_ESCAPE_SPEED_DEFAULT;
    return p;
}

void cfql_escape_reset(cfql_escape_t *e)
{
    e->blocked = 0u;
    e->left = 0u;
    e->to_left = 0u;
}

int cfql_escape_init(cfql_escape_t *e, const cfql_escape_params_t *p)
{
    if (e == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->steps == 0u || p->speed < 1u || p->speed > CFQL_SPEED_LIMIT) {
        return CFQL_ERR_PARAM;
    }
    cfql_escape_reset(e);
    return CFQL_OK;
}

uint8_t cfql_escape_step(cfql_escape_t *e, const cfql_escape_params_t *p,
                         const cfql_sensors_t *s, cfql_wheels_t *out)
{
    if (e->left == 0u) {
        if (p->patience == 0u || s->ir[0] <= p->level || s->ir[1] <= p->level) {
            e->blocked = 0u;
            return 0u;
        }
        e->blocked++;
        if (e->blocked < p->patience) {
            return 0u;
        }
        /* Pinned: turn away from the nearer side (right IR higher -> left). */
        e->blocked = 0u;
        e->left = p->steps;
        e->to_left = (uint8_t)(s->ir[1] > s->ir[0]);
    }
    e->left--;
    out->left = e->to_left ? 0 : (int16_t)p->speed;
    out->right = e->to_left ? (int16_t)p->speed : 0;
    return 1u;
}
