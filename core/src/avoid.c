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
