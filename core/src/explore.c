/*
 * Explore behaviour (cfql/behaviours.h): a wall follower, so that a light
 * behind a wall is found.
 *
 * Inputs:  the two IR values, whether an obstacle is sensed (avoid
 *          active) and whether the light is near.
 * Outputs: 1 and an arc, a straight step or a turn on the spot while it
 *          drives, 0 when the other layers drive.
 *
 * Integers only: compares, additions, a shift and counters, so it is legal
 * inside the integer-only CFQL robot.
 */
#include "cfql/behaviours.h"

cfql_explore_params_t cfql_explore_default_params(void)
{
    cfql_explore_params_t p;
    p.level = CFQL_EXPLORE_LEVEL_DEFAULT;
    p.speed = (uint8_t)CFQL_EXPLORE_SPEED_DEFAULT;
    p.turn = (uint8_t)CFQL_EXPLORE_TURN_DEFAULT;
    /* Two and a half periods of the polygon that rounds a wall end
     * (explore_steer()), about 3.8 rad of turning: enough to find the far
     * side of a wall end again, short of circling in open space. */
    p.lost_steps = CFQL_EXPLORE_LOST_STEPS_DEFAULT;
    /* About 4 m of wall at the follower's pace: the boundary of a 1 m
     * arena's half, so a gap in a wall joined to the arena's walls is
     * reached from wherever the wall was met. */
    p.follow_steps = CFQL_EXPLORE_FOLLOW_STEPS_DEFAULT;
    p.cool_steps = CFQL_EXPLORE_COOL_STEPS_DEFAULT;
    return p;
}

#if CFQL_FIXED_BEHAVIOURS
/* The checks of cfql_explore_init() on the compiled-in parameters. */
#if (CFQL_EXPLORE_SPEED_DEFAULT < 1) || (CFQL_EXPLORE_SPEED_DEFAULT > CFQL_SPEED_LIMIT) || \
    (CFQL_EXPLORE_TURN_DEFAULT < 0) || (CFQL_EXPLORE_TURN_DEFAULT > CFQL_EXPLORE_SPEED_DEFAULT) || \
    (CFQL_EXPLORE_LOST_STEPS_DEFAULT > 255) || (CFQL_EXPLORE_COOL_STEPS_DEFAULT > 255) || \
    (CFQL_EXPLORE_FOLLOW_STEPS_DEFAULT > 65535) || \
    (CFQL_EXPLORE_LEVEL_DEFAULT > 65535)
#error "CFQL_EXPLORE_*_DEFAULT: outside the ranges of cfql_explore_params_t"
#endif
#endif

/* A light value above this with the wall out of both IR rays ends the
 * following: the light is in view past the wall's end, and the search
 * target takes over. Well above the search target's level (130), which
 * the ambient part of a light behind a wall reaches near that wall. */
#ifndef CFQL_EXPLORE_SEEN_LEVEL
#define CFQL_EXPLORE_SEEN_LEVEL 200u
#endif

/* Steps of arc away from the wall side after the wall leaves both IR
 * rays: 16 steps at (80, 32) are about 2.3 cm, most of the body's radius. */
#ifndef CFQL_EXPLORE_CLEAR_STEPS
#define CFQL_EXPLORE_CLEAR_STEPS 16u
#endif

#define EXPLORE_SPEED(p) ((int16_t)CFQL_PARAM((p)->speed, EXPLORE_SPEED))
#define EXPLORE_INNER(p) \
    ((int16_t)(EXPLORE_SPEED(p) - (int16_t)CFQL_PARAM((p)->turn, EXPLORE_TURN)))
#define EXPLORE_LEVEL(p) ((uint16_t)CFQL_PARAM((p)->level, EXPLORE_LEVEL))

int cfql_explore_init(cfql_explore_t *x, const cfql_explore_params_t *p)
{
#if CFQL_FIXED_BEHAVIOURS
    (void)p;
    if (x == NULL) {
        return CFQL_ERR_NULL;
    }
#else
    if (x == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
    if (p->speed < 1u || p->speed > CFQL_SPEED_LIMIT || p->turn > p->speed) {
        return CFQL_ERR_PARAM;
    }
#endif
    x->side = 0u;
    x->lost = 0u;
    x->time = 0u;
    return CFQL_OK;
}

static void explore_leave(cfql_explore_t *x, uint8_t cool)
{
    x->side = 0u;
    x->lost = 0u;
    x->time = cool;
}

/* The wheels of one following step, wall on the left when `left`:
 * worked out for a wall on the left and mirrored (wheels swapped) for one
 * on the right, which keeps the code small on the MCU. */
static cfql_wheels_t explore_steer(const cfql_explore_params_t *p, uint16_t wall,
                                   uint16_t other, uint8_t left, uint8_t lost)
{
    cfql_wheels_t out;
    int16_t v = EXPLORE_SPEED(p);
    int16_t h = (int16_t)(v >> 1);
    int16_t a, b;
    (void)p; /* Not read with CFQL_FIXED_BEHAVIOURS. */
    if (other > EXPLORE_LEVEL(p) || wall > (uint16_t)(EXPLORE_LEVEL(p) << 1)) {
        /* A wall ahead (concave corner), or the wall side far above the
         * level (the nose against the wall): turn on the spot away from
         * the wall side at half the speed, as the escape reflex does; an
         * arc would push a body that touches a wall on into it, a turn in
         * place is always possible. */
        a = h;
        b = (int16_t)-h;
    } else if (lost != 0u &&
               (uint8_t)((uint8_t)(lost - 1u) & 63u) >= CFQL_EXPLORE_CLEAR_STEPS) {
        /* The wall has left both IR rays: its end is rounded as a polygon,
         * in periods of 64 steps, an arc away from the wall side for the
         * first CFQL_EXPLORE_CLEAR_STEPS (below: so a body that still
         * touches the end with its side, where the rays, 30 degrees off
         * the heading, do not look, clears it; straight on was measured
         * and stayed pinned at wall ends more often), then this turn on
         * the spot towards the wall side (about 1.9 rad at the default
         * speed), in which the rays sweep over the wall again. An arc
         * towards it instead would push a body that touches the end on
         * into it for good. */
        a = (int16_t)-h;
        b = h;
    } else if (lost != 0u || wall > EXPLORE_LEVEL(p)) {
        /* Clearing a wall end, or too close: arc away. */
        a = v;
        b = EXPLORE_INNER(p);
    } else {
        /* Arc towards the wall, which keeps it at the set level. */
        a = EXPLORE_INNER(p);
        b = v;
    }
    out.left = left ? a : b;
    out.right = left ? b : a;
    return out;
}

uint8_t cfql_explore_follow(cfql_explore_t *x, const cfql_explore_params_t *p,
                            const cfql_sensors_t *s, uint8_t avoid, cfql_wheels_t *out)
{
    uint8_t near = (uint8_t)((s->light[0] > CFQL_LIGHT_NEAR_THRESHOLD) ||
                             (s->light[1] > CFQL_LIGHT_NEAR_THRESHOLD));
    uint8_t left;
    uint16_t wall, other;
    (void)p; /* Not read with CFQL_FIXED_BEHAVIOURS. */
    if (CFQL_PARAM(p->follow_steps, EXPLORE_FOLLOW_STEPS) == 0u) {
        return 0u;
    }
    if (x->side == 0u) {
        if (x->time != 0u) {
            x->time--;
            return 0u;
        }
        if (!avoid || near) {
            return 0u;
        }
        /* Take the wall on the side that senses it more. */
        x->side = (uint8_t)((s->ir[0] > s->ir[1]) ? 1u : 2u);
    }
    left = (uint8_t)(x->side == 1u);
    wall = left ? s->ir[0] : s->ir[1];
    other = left ? s->ir[1] : s->ir[0];
    /* The light near: the stop and search target layers take over. A
     * light merely above the search target's level is no sign that the
     * way to it is free: behind a wall, the ambient part of its light is
     * above that level near the wall. Handing every such step to the
     * search target was measured and lost (docs/controller.md); the
     * follower lets go at a wall's end when the light is well above it
     * (CFQL_EXPLORE_SEEN_LEVEL, below). */
    if (near) {
        explore_leave(x, 0u);
        return 0u;
    }
    x->time++;
    if (x->time >= CFQL_PARAM(p->follow_steps, EXPLORE_FOLLOW_STEPS)) {
        explore_leave(x, (uint8_t)CFQL_PARAM(p->cool_steps, EXPLORE_COOL_STEPS));
        return 0u;
    }
    if (wall == 0u && other == 0u) {
        x->lost++;
        if (x->lost >= CFQL_PARAM(p->lost_steps, EXPLORE_LOST_STEPS) ||
            s->light[0] > CFQL_EXPLORE_SEEN_LEVEL || s->light[1] > CFQL_EXPLORE_SEEN_LEVEL) {
            explore_leave(x, 0u);
            return 0u;
        }
    } else {
        x->lost = 0u;
    }
    *out = explore_steer(p, wall, other, left, x->lost);
    return 1u;
}
