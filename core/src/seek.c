/*
 * Search target behaviour: activation rule and state encoding.
 *
 * Inputs:  the two light values (rise towards the light) and the encoding
 *          parameters.
 * Outputs: active = 1 when either light value exceeds the level; the two
 *          learner inputs (brightness level, direction level). The wheel
 *          pair comes from the robot's tabular learner (QL, or compact QL in
 *          the CFQL robot), which sees the encoded levels with thresholds
 *          low = 0, high = 1, so its 9 states are 3 * brightness + direction.
 *
 * The paper feeds the two light sensors to the search target's QL but does
 * not say how they are discretised. Two raw levels per sensor would hide
 * which side is brighter whenever both sensors fall in the same band, which
 * is most of the arena; the direction level (sign of left - right beyond a
 * dead band) is what a phototactic controller needs to steer, and the
 * brightness level tells the learner how close the light is.
 */
#include "cfql/behaviours.h"

cfql_seek_params_t cfql_seek_default_params(void)
{
    cfql_seek_params_t p;
    p.level = CFQL_SEEK_LEVEL_DEFAULT;
    /* Brightness bands: level 2 is "at least one sensor near" (> 300, the
     * reward threshold), level 0 is "dim" (<= 150). */
    p.bright_low = CFQL_SEEK_BRIGHT_LOW_DEFAULT;
    p.bright_high = CFQL_SEEK_BRIGHT_HIGH_DEFAULT;
    /* Dead band of the left-right difference, in light units. */
    p.diff_band = CFQL_SEEK_DIFF_BAND_DEFAULT;
    return p;
}

int cfql_seek_check_params(const cfql_seek_params_t *p)
{
    if (p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->bright_low > p->bright_high) {
        return CFQL_ERR_PARAM;
    }
    return CFQL_OK;
}

uint8_t cfql_seek_active(const cfql_sensors_t *s, const cfql_seek_params_t *p)
{
    const uint16_t level = CFQL_PARAM(p->level, SEEK_LEVEL);
    (void)p;
    return (uint8_t)((s->light[0] > level) || (s->light[1] > level));
}

void cfql_seek_encode(const cfql_sensors_t *s, const cfql_seek_params_t *p,
                      uint16_t in[2])
{
    uint16_t l = s->light[0];
    uint16_t r = s->light[1];
    uint16_t bright = (l > r) ? l : r;
    const uint16_t band = CFQL_PARAM(p->diff_band, SEEK_DIFF_BAND);
    (void)p;
    in[0] = (bright <= CFQL_PARAM(p->bright_low, SEEK_BRIGHT_LOW))
                ? 0u
                : ((bright > CFQL_PARAM(p->bright_high, SEEK_BRIGHT_HIGH)) ? 2u : 1u);
    /* Compare without forming a signed difference: left brighter by more
     * than the band is level 2, right brighter by more is level 0. */
    if (l > r && (uint16_t)(l - r) > band) {
        in[1] = 2u;
    } else if (r > l && (uint16_t)(r - l) > band) {
        in[1] = 0u;
    } else {
        in[1] = 1u;
    }
}

void cfql_seek_actions(int16_t actions[CFQL_ACTIONS][2], int16_t inner, int16_t outer)
{
    /* Forward arcs, so the search target always progresses while it turns;
     * gentle arcs (inner wheel not stopped) sweep less of the body sideways
     * into obstacles the two IR rays cannot see (docs/controller.md). */
    actions[CFQL_ACTION_LEFT][0] = inner;
    actions[CFQL_ACTION_LEFT][1] = outer;
    actions[CFQL_ACTION_FORWARD][0] = outer;
    actions[CFQL_ACTION_FORWARD][1] = outer;
    actions[CFQL_ACTION_RIGHT][0] = outer;
    actions[CFQL_ACTION_RIGHT][1] = inner;
}

int cfql_check_wheel_pairs(const int16_t actions[CFQL_ACTIONS][2])
{
    uint8_t a, w;
    for (a = 0u; a < CFQL_ACTIONS; a++) {
        for (w = 0u; w < 2u; w++) {
            if (actions[a][w] > (int16_t)CFQL_SPEED_LIMIT ||
                actions[a][w] < -(int16_t)CFQL_SPEED_LIMIT) {
                return CFQL_ERR_PARAM;
            }
        }
    }
    return CFQL_OK;
}
