/*
 * Wander behaviour (lowest priority layer, paper Section 2, Fig. 1).
 *
 * Inputs:  none (it is the default when no other layer is active) and its
 *          own seeded xorshift PRNG.
 * Outputs: active = always 1; wheels = (speed, speed) going straight, or
 *          (speed - turn_speed, speed + turn_speed) turning left /
 *          (speed + turn_speed, speed - turn_speed) turning right.
 *
 * A turn starts with probability 2^-turn_shift at each driving step and
 * lasts 1 + (random & (2^turn_bits - 1)) steps. Both draws are masks on the
 * xorshift output, so the behaviour needs no '%' or '/' and is legal inside
 * the integer-only CFQL robot.
 */
#include "cfql/behaviours.h"

cfql_wander_params_t cfql_wander_default_params(void)
{
    cfql_wander_params_t p;
    /* 80 speed units = 8 rad/s, about 6.4 cm/s on a Khepera-sized wheel:
     * faster than the first default (50) because the robot explores by a
     * random walk and the navigation budget is counted in steps; at 80 the
     * measured success within 6000 steps rose by 10-25 points for FQL and
     * CFQL (docs/controller.md). Turns at +-20 keep both wheels within the
     * speed limit 100. */
    p.speed = CFQL_WANDER_SPEED_DEFAULT;
    p.turn_speed = CFQL_WANDER_TURN_SPEED_DEFAULT;
    /* One turn every 32 steps on average (about 1 s at 32 ms per step). */
    p.turn_shift = CFQL_WANDER_TURN_SHIFT_DEFAULT;
    p.stuck_steps = CFQL_WANDER_STUCK_STEPS_DEFAULT;
    p.stuck_band = CFQL_WANDER_STUCK_BAND_DEFAULT;
    p.unstick_steps = CFQL_WANDER_UNSTICK_STEPS_DEFAULT;
    /* Turns of 1..16 steps, i.e. up to about half a second. */
    p.turn_bits = CFQL_WANDER_TURN_BITS_DEFAULT;
    p.seed = 1u;
    return p;
}

#if CFQL_FIXED_BEHAVIOURS
/* The checks of cfql_wander_init() on the compiled-in parameters. */
#if (CFQL_WANDER_TURN_SHIFT_DEFAULT > 16) || (CFQL_WANDER_TURN_BITS_DEFAULT > 8) || \
    (CFQL_WANDER_UNSTICK_STEPS_DEFAULT == 0) || (CFQL_WANDER_STUCK_STEPS_DEFAULT > 255) || \
    (CFQL_WANDER_STUCK_BAND_DEFAULT > 255) || (CFQL_WANDER_UNSTICK_STEPS_DEFAULT > 255) || \
    (CFQL_WANDER_TURN_SPEED_DEFAULT < 0) || \
    (CFQL_WANDER_SPEED_DEFAULT + CFQL_WANDER_TURN_SPEED_DEFAULT > CFQL_SPEED_LIMIT) || \
    (CFQL_WANDER_SPEED_DEFAULT - CFQL_WANDER_TURN_SPEED_DEFAULT < -CFQL_SPEED_LIMIT)
#error "CFQL_WANDER_*_DEFAULT: outside the ranges of cfql_wander_params_t"
#endif
/* 2^turn_shift - 1 and 2^turn_bits - 1, constants. */
#define WANDER_START_MASK(w) ((((uint32_t)1u) << CFQL_WANDER_TURN_SHIFT_DEFAULT) - 1u)
#define WANDER_LENGTH_MASK(w) ((uint8_t)((1u << CFQL_WANDER_TURN_BITS_DEFAULT) - 1u))
#else
#define WANDER_START_MASK(w) ((w)->start_mask)
#define WANDER_LENGTH_MASK(w) ((w)->length_mask)
#endif
/* The speeds of a step. */
#define WANDER_SPEED(w) ((int16_t)CFQL_PARAM((w)->p.speed, WANDER_SPEED))
#define WANDER_TURN(w) ((int16_t)CFQL_PARAM((w)->p.turn_speed, WANDER_TURN_SPEED))

int cfql_wander_init(cfql_wander_t *w, const cfql_wander_params_t *p)
{
#if !CFQL_FIXED_BEHAVIOURS
    uint32_t start_mask;
    uint8_t length_mask;
    uint8_t i;
#endif
    if (w == NULL || p == NULL) {
        return CFQL_ERR_NULL;
    }
#if !CFQL_FIXED_BEHAVIOURS
    if (p->turn_shift > 16u || p->turn_bits > 8u || p->unstick_steps == 0u) {
        return CFQL_ERR_PARAM;
    }
    /* Both wheel speeds of a turn must stay within the speed limit. */
    if (p->speed < -(int16_t)CFQL_SPEED_LIMIT || p->speed > (int16_t)CFQL_SPEED_LIMIT ||
        p->turn_speed < 0 || p->turn_speed > (int16_t)CFQL_SPEED_LIMIT ||
        p->speed + p->turn_speed > (int16_t)CFQL_SPEED_LIMIT ||
        p->speed - p->turn_speed < -(int16_t)CFQL_SPEED_LIMIT) {
        return CFQL_ERR_PARAM;
    }
    w->p = *p;
    /* 2^turn_shift - 1 and 2^turn_bits - 1 as loops of one-bit shifts:
     * a run-time shift count is a loop on the 8-bit MCU either way, and
     * one loop per mask is smaller than the 32-bit shift of the complement
     * (turn_shift <= 16 and turn_bits <= 8, checked above). */
    start_mask = 0u;
    for (i = p->turn_shift; i != 0u; --i) {
        start_mask = (start_mask << 1) | 1u;
    }
    length_mask = 0u;
    for (i = p->turn_bits; i != 0u; --i) {
        length_mask = (uint8_t)((uint8_t)(length_mask << 1) | 1u);
    }
    w->start_mask = start_mask;
    w->length_mask = length_mask;
#endif
    cfql_rng_seed(&w->rng, p->seed);
    w->turn_left = 0u;
    w->turn_to_left = 0u;
    w->ref = 0u;
    w->still = 0u;
    w->windows = 0u;
    w->unstick = 0u;
    return CFQL_OK;
}

/* |a - b| <= band without a signed type. */
static uint8_t cfql_wander_close(uint16_t a, uint16_t b, uint8_t band)
{
    return (uint8_t)((a > b) ? ((uint16_t)(a - b) <= band) : ((uint16_t)(b - a) <= band));
}

void cfql_wander_watch(cfql_wander_t *w, const cfql_sensors_t *s, uint8_t drives)
{
    uint16_t sum;
    sum = (uint16_t)(s->light[0] + s->light[1]);
#if CFQL_EXPLORE
    /* And half the IR readings: a robot that follows a wall in the shadow
     * of a light sees its light unchanged, its IR readings not; a pinned
     * one sees both unchanged. */
    sum = (uint16_t)(sum + (uint16_t)((uint16_t)(s->ir[0] + s->ir[1]) >> 1));
#endif
    if (!drives || CFQL_PARAM(w->p.stuck_steps, WANDER_STUCK_STEPS) == 0u) {
        w->still = 0u;
        w->windows = 0u;
        w->unstick = drives ? w->unstick : 0u;
        w->ref = sum;
        return;
    }
    if (w->unstick != 0u) {
        return;
    }
    /* Compare with a checkpoint once per window of stuck_steps driving
     * steps, not step by step: a pinned robot's readings jitter by several
     * units (sensor noise, heading slip), while a driving robot moves
     * 2 mm per step, so over a window its readings drift well beyond the
     * band except in rare tangential runs; two still windows in a row are
     * required. */
    w->still++;
    if (w->still < CFQL_PARAM(w->p.stuck_steps, WANDER_STUCK_STEPS)) {
        return;
    }
    w->still = 0u;
    if (cfql_wander_close(sum, w->ref, CFQL_PARAM(w->p.stuck_band, WANDER_STUCK_BAND))) {
        w->windows++;
    } else {
        w->windows = 0u;
    }
    w->ref = sum;
    if (w->windows >= 2u) {
        /* Stuck: pivot, in a random direction (bit 31 of a fresh draw). */
        w->windows = 0u;
        w->unstick = CFQL_PARAM(w->p.unstick_steps, WANDER_UNSTICK_STEPS);
        w->turn_left = 0u;
        w->turn_to_left = (uint8_t)(cfql_rng_next(&w->rng) >> 31);
    }
}

cfql_wheels_t cfql_wander_step(cfql_wander_t *w)
{
    cfql_wheels_t out;
    if (w->unstick != 0u) {
        w->unstick--;
        /* A turn on the spot: a round body pressed against a wall can always
         * turn in place, where a forward pivot would push it into the wall. */
        out.left = (int16_t)(w->turn_to_left ? -WANDER_SPEED(w) : WANDER_SPEED(w));
        out.right = (int16_t)(w->turn_to_left ? WANDER_SPEED(w) : -WANDER_SPEED(w));
        return out;
    }
    if (w->turn_left == 0u) {
        uint32_t r = cfql_rng_next(&w->rng);
        /* The low bits decide whether a turn starts; independent higher bits
         * give its direction (bit 31) and its length (bits 16..23). */
        if ((r & WANDER_START_MASK(w)) == 0u) {
            w->turn_to_left = (uint8_t)(r >> 31);
            w->turn_left = (uint8_t)(1u + ((r >> 16) & WANDER_LENGTH_MASK(w)));
        }
    }
    if (w->turn_left == 0u) {
        out.left = WANDER_SPEED(w);
        out.right = WANDER_SPEED(w);
        return out;
    }
    w->turn_left--;
    if (w->turn_to_left) {
        out.left = (int16_t)(WANDER_SPEED(w) - WANDER_TURN(w));
        out.right = (int16_t)(WANDER_SPEED(w) + WANDER_TURN(w));
    } else {
        out.left = (int16_t)(WANDER_SPEED(w) + WANDER_TURN(w));
        out.right = (int16_t)(WANDER_SPEED(w) - WANDER_TURN(w));
    }
    return out;
}
