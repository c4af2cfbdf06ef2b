/*
 * cfql/behaviours.h - the four behaviours of the subsumption controller
 * (paper Section 2 and Fig. 2) and the subsumption arbiter.
 *
 * Every behaviour is a small module with an activation test ("is my
 * stimulus present?") and an output (a wheel-speed pair, cfql_wheels_t,
 * speed units). The two learning behaviours (obstacle avoidance and search
 * target) are built into the robot objects of cfql/robot.h, because their
 * learner is chosen by the robot type; their activation tests and the search
 * target's sensor encoding are here. Everything in this header is integer
 * only, so it is legal inside the CFQL robot.
 */
#ifndef CFQL_BEHAVIOURS_H
#define CFQL_BEHAVIOURS_H

#include "cfql/common.h"
#include "cfql/rewards.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The behaviours, in increasing priority. */
typedef enum {
    CFQL_BEHAVIOUR_WANDER = 0,
    CFQL_BEHAVIOUR_SEEK = 1,
    CFQL_BEHAVIOUR_STOP = 2,
    CFQL_BEHAVIOUR_AVOID = 3
} cfql_behaviour_t;

#ifndef CFQL_FIXED_BEHAVIOURS
/* 1: the behaviours' parameters (wander, the escape reflex, the search
 * target's encoding and the activation levels) and the CFQL robot's seek
 * wheel pairs and prior are compile-time constants, the CFQL_*_DEFAULT
 * macros below and in cfql/robot.h, in every robot; only the seeds, the
 * robot's mode and learning flag and the learners' parameters stay run-time
 * parameters. The behaviours then keep no copy of their parameters, the
 * CFQL robot's params type loses those fields (setting one is a compile
 * error) and the constants fold into the code: the bytes that fit the CFQL
 * controller on a 4 KB part; functions given a behaviour's params pointer
 * do not read it (it may be NULL). 0 (default): every parameter is run-time.
 * Outputs are bit-identical with the default parameters. */
#define CFQL_FIXED_BEHAVIOURS 0
#endif

/* A behaviour parameter: the run-time field `expr`, or the constant
 * CFQL_<NAME>_DEFAULT with CFQL_FIXED_BEHAVIOURS (`expr` is then not read). */
#if CFQL_FIXED_BEHAVIOURS
#define CFQL_PARAM(expr, NAME) (CFQL_##NAME##_DEFAULT)
#else
#define CFQL_PARAM(expr, NAME) (expr)
#endif

/* ---- Wander (lowest priority) ---------------------------------------- */

/* Wander's defaults (cfql_wander_default_params() says why). */
#ifndef CFQL_WANDER_SPEED_DEFAULT
#define CFQL_WANDER_SPEED_DEFAULT 80
#endif
#ifndef CFQL_WANDER_TURN_SPEED_DEFAULT
#define CFQL_WANDER_TURN_SPEED_DEFAULT 20
#endif
#ifndef CFQL_WANDER_TURN_SHIFT_DEFAULT
#define CFQL_WANDER_TURN_SHIFT_DEFAULT 5u
#endif
#ifndef CFQL_WANDER_TURN_BITS_DEFAULT
#define CFQL_WANDER_TURN_BITS_DEFAULT 4u
#endif
#ifndef CFQL_WANDER_STUCK_STEPS_DEFAULT
#define CFQL_WANDER_STUCK_STEPS_DEFAULT 64u
#endif
#ifndef CFQL_WANDER_STUCK_BAND_DEFAULT
#define CFQL_WANDER_STUCK_BAND_DEFAULT 8u
#endif
#ifndef CFQL_WANDER_UNSTICK_STEPS_DEFAULT
#define CFQL_WANDER_UNSTICK_STEPS_DEFAULT 48u
#endif

typedef struct {
    int16_t speed;      /* Forward speed of both wheels, speed units. */
    int16_t turn_speed; /* During a turn the wheels are speed -/+ turn_speed. */
    uint8_t turn_shift; /* A turn starts with probability 2^-turn_shift per
                           driving step; 0..16 (0 = turn at every step). */
    uint8_t turn_bits;  /* A turn lasts 1 + (random & (2^turn_bits - 1))
                           steps; 0..8. */
    uint32_t seed;      /* PRNG seed of the turn decisions. */
    uint8_t stuck_steps;   /* Watch window, driving steps: the robot is
                              stuck after two windows in a row at whose ends
                              the watched sum (light_l + light_r, plus half
                              of ir_l + ir_r with the explore layer) is
                              within stuck_band of the previous end's
                              (0 = never; default 64, 2 s). */
    uint8_t stuck_band;    /* Change of the watched sum below which the
                              robot has not moved, ADC units (default 8:
                              a pinned body does not move at all, and its
                              sum changes over a window by 1.4 to 3.2 on
                              average with sensor noise, measured by
                              bench/bench_stuck.py; a wider band takes a
                              wall follower in a light's shadow, whose IR
                              readings it holds near one level, for stuck). */
    uint8_t unstick_steps; /* Length of the turn on the spot that frees a
                              stuck robot, steps, >= 1 (default 48, about
                              3.7 rad at speed 80). */
} cfql_wander_params_t;

typedef struct {
#if !CFQL_FIXED_BEHAVIOURS
    cfql_wander_params_t p;
#endif
    cfql_rng_t rng;
#if !CFQL_FIXED_BEHAVIOURS
    uint32_t start_mask;  /* 2^turn_shift - 1: a turn starts when (r & mask) == 0. */
    uint8_t length_mask;  /* 2^turn_bits - 1. */
#endif
    uint8_t turn_left;    /* Steps left in the current turn, 0 = going straight. */
    uint8_t turn_to_left; /* 1 while turning left, 0 while turning right. */
    uint16_t ref;         /* light_l + light_r at the last window end. */
    uint8_t still;        /* Driving steps in the current watch window. */
    uint8_t windows;      /* Still windows in a row. */
    uint8_t unstick;      /* Steps left in the current unstick turn. */
} cfql_wander_t;

cfql_wander_params_t cfql_wander_default_params(void);
/* CFQL_ERR_NULL / CFQL_ERR_PARAM on bad arguments (with
 * CFQL_FIXED_BEHAVIOURS only p->seed is read). */
int cfql_wander_init(cfql_wander_t *w, const cfql_wander_params_t *p);
/* Wander is always active; one driving step. */
cfql_wheels_t cfql_wander_step(cfql_wander_t *w);
/* The stuck watch of wander, called at every control step before the
 * winner acts: `drives` = 1 when the robot drives this step (in navigation
 * mode: wander, search target or obstacle avoidance, see
 * cfql_subsumption_step()). The robot's two IR rays miss obstacles touched at
 * 60-90 degrees (wall ends, posts), so the layers can push into one for
 * thousands of steps. A robot whose summed light readings (plus half its
 * summed IR readings, with the explore layer), sampled at the
 * ends of windows of stuck_steps driving steps, stayed within stuck_band
 * for two windows in a row has not moved (one sum, not two values, to keep
 * the robot within the ATtiny85's RAM); its next unstick_steps steps are a turn
 * on the spot, (-speed, speed) or (speed, -speed) in a random direction: a
 * round body touching a wall can always turn in place, where a forward pivot
 * would push it on into the wall (a wheeled robot's turn and its motion are
 * one motion, and the simulator models that). On a driver that cannot
 * reverse, the negative wheel coasts and the turn becomes a pivot. A step
 * that does not drive resets the watch. */
void cfql_wander_watch(cfql_wander_t *w, const cfql_sensors_t *s, uint8_t drives);

/* ---- Explore: wall following --------------------------------------- */

/* A light behind a wall is not in view, and a random walk rarely finds the
 * gap that leads to it. The explore layer (core/src/explore.c) is a wall
 * follower, hand-written and integer only: when an obstacle is sensed
 * (avoid active) and the light is not near, the robot takes the wall on
 * the side of the higher IR reading and follows it: an arc away from it
 * while that side's IR exceeds `level`, an arc towards it otherwise; a turn
 * on the spot away from it while the other IR exceeds `level` (a wall
 * ahead: a concave corner) or its own side exceeds 2 * level (the nose on
 * the wall). When the wall leaves both IR rays (its end: a gap, a
 * corridor, a door) the robot rounds the end as a polygon: an arc away
 * from the wall side for 16 steps (clearing the end), then a turn on the
 * spot towards the wall side, in periods of 64 steps. It leaves the wall when the light is near (a
 * light value above CFQL_LIGHT_NEAR_THRESHOLD), when the wall is out of both
 * rays and a light value is above 200 (the light in view past the wall's
 * end, core/src/explore.c), when the wall has been out
 * of both rays for `lost_steps` steps, or after `follow_steps` steps (then
 * it takes no wall for `cool_steps` steps, so it cannot circle an obstacle
 * for ever). follow_steps = 0 disables the layer at run time, CFQL_EXPLORE 0
 * at compile time.
 *
 * While following, the robot's steps report CFQL_BEHAVIOUR_AVOID when an
 * IR value exceeds the avoid level (the follower is the avoid layer's
 * hand-written part there, as the escape reflex is) and
 * CFQL_BEHAVIOUR_WANDER otherwise. The stuck watch and the escape reflex
 * keep their priority above the follower; the avoid and seek learners act
 * only where it does not follow. */
#ifndef CFQL_EXPLORE
/* 1: the explore layer is wired (node F of cfql_subsumption_step()). 0:
 * compiled out, the controller as it was without it (about 530 B less
 * flash in the Navigation sketch with the size profile and fixed
 * behaviours, which then fits the Gemma's 5310 B; the build profile
 * tiny, the ATtiny45's); its state and
 * parameters stay in the robot, unused, so the struct layouts do not
 * depend on this option. */
#define CFQL_EXPLORE 1
#endif
#ifndef CFQL_EXPLORE_LEVEL_DEFAULT
/* About 4.3 cm of IR range left on the wall side: the robot keeps about
 * 0.7 cm between its body and a wall it runs along. */
#define CFQL_EXPLORE_LEVEL_DEFAULT 150u
#endif
#ifndef CFQL_EXPLORE_SPEED_DEFAULT
#define CFQL_EXPLORE_SPEED_DEFAULT 80
#endif
#ifndef CFQL_EXPLORE_TURN_DEFAULT
/* Arcs (speed - turn, speed): (32, 80) turns with a radius of about 6 cm. */
#define CFQL_EXPLORE_TURN_DEFAULT 48
#endif
#ifndef CFQL_EXPLORE_LOST_STEPS_DEFAULT
#define CFQL_EXPLORE_LOST_STEPS_DEFAULT 160u
#endif
#ifndef CFQL_EXPLORE_FOLLOW_STEPS_DEFAULT
#define CFQL_EXPLORE_FOLLOW_STEPS_DEFAULT 3000u
#endif
#ifndef CFQL_EXPLORE_COOL_STEPS_DEFAULT
#define CFQL_EXPLORE_COOL_STEPS_DEFAULT 200u
#endif

/* Byte-sized fields where the range allows: every byte of the robot counts
 * on an ATtiny85 (512 bytes of RAM). */
typedef struct {
    uint16_t level;        /* IR level kept on the wall side, ADC units. */
    uint16_t follow_steps; /* Longest following, steps; 0 = never follow. */
    uint8_t speed;         /* Outer wheel of an arc, speed units, 1..limit. */
    uint8_t turn;          /* The inner wheel is speed - turn, 0..speed. */
    uint8_t lost_steps;    /* Steps without the wall that end following. */
    uint8_t cool_steps;    /* No new wall for this long after follow_steps. */
} cfql_explore_params_t;

/* The layer's state; its parameters stay with the owner (the robot's
 * params), as the escape reflex's do. */
typedef struct {
    uint8_t side;    /* 0: no wall; 1: wall on the left; 2: on the right. */
    uint8_t lost;    /* Steps in a row without the wall in either IR. */
    uint16_t time;   /* Following: its steps so far; no wall: the steps left
                        before a wall may be taken again. */
} cfql_explore_t;

cfql_explore_params_t cfql_explore_default_params(void);
/* CFQL_ERR_NULL / CFQL_ERR_PARAM on bad arguments; no wall. With
 * CFQL_FIXED_BEHAVIOURS, p is not read and may be NULL. */
int cfql_explore_init(cfql_explore_t *x, const cfql_explore_params_t *p);
/* The follower's step: `avoid` = an IR value above the avoid level. 1
 * and the wheels in *out when the follower drives this step, 0 otherwise
 * (the other layers drive). */
uint8_t cfql_explore_follow(cfql_explore_t *x, const cfql_explore_params_t *p,
                            const cfql_sensors_t *s, uint8_t avoid, cfql_wheels_t *out);

/* ---- Obstacle avoidance (highest priority): activation ---------------- */

#ifndef CFQL_AVOID_LEVEL_DEFAULT
/* Default activation level: avoid takes over when either IR value exceeds
 * it. Below the reward threshold (100) so the learner acts before the
 * robot is "near" (docs/controller.md). */
#define CFQL_AVOID_LEVEL_DEFAULT 50u
#endif

/* 1 when ir[0] > level or ir[1] > level. */
uint8_t cfql_avoid_active(const cfql_sensors_t *s, uint16_t level);

/* ---- Obstacle avoidance: escape reflex --------------------------------- */

/* When both IR values stay above `level` (both sensors "near", the state
 * that earns the OA reward -1) for `patience` steps in a row, the avoid
 * layer stops asking its learner and turns on the spot away from the nearer
 * side for `steps` steps at half the speed (the same turn per step as a
 * pivot at `speed`): (-speed/2, speed/2) turns left when the right IR is
 * higher, (speed/2, -speed/2) turns right otherwise. A pinned robot cannot
 * pivot forward out of its contact; it can always turn in place. Why: in that state every action earns -1 until
 * the robot has turned far enough for a sensor to clear, which takes tens
 * of consistent steps; a learner whose q-values are all equal there
 * dithers between left and right and never gets out, so the experiment
 * would measure a pinned robot, not avoidance (docs/controller.md, "Escape
 * reflex"). The learner makes no update across an escape (it has no
 * remembered action); the learner's own actions stay the non-negative ones
 * of the paper's Fig. 9. patience = 0 disables it. */
typedef struct {
    uint16_t level;   /* Both IR > level counts as a blocked step. */
    uint8_t patience; /* Blocked steps in a row that start an escape; 0 = never. */
    uint8_t steps;    /* Length of an escape turn, control steps, >= 1. */
    uint8_t speed;    /* Twice each wheel's speed in the turn, 1..CFQL_SPEED_LIMIT. */
} cfql_escape_params_t;

/* The reflex's state; its parameters stay with the owner (the robot's
 * params), so a robot holds them once (RAM: two robots must fit the
 * ATtiny85's 512 bytes in core/scripts/avr_check.py). */
typedef struct {
    uint8_t blocked;  /* Blocked steps in a row so far. */
    uint8_t left;     /* Steps left in the current escape, 0 = none. */
    uint8_t to_left;  /* 1 while the escape turns left. */
} cfql_escape_t;

/* Defaults (docs/controller.md): both IR > 200 (about 4 cm, inside the
 * OA reward's "near" zone) for 4 steps in a row, then a 64-step turn on the
 * spot at (-40, 40) (about 2.4 rad, 2 s). Measured against 300 / 16 steps / speed 50:
 * navigation success up, OA learning unchanged within noise. */
#ifndef CFQL_ESCAPE_LEVEL_DEFAULT
#define CFQL_ESCAPE_LEVEL_DEFAULT 200u
#endif
#ifndef CFQL_ESCAPE_PATIENCE_DEFAULT
#define CFQL_ESCAPE_PATIENCE_DEFAULT 4u
#endif
#ifndef CFQL_ESCAPE_STEPS_DEFAULT
#define CFQL_ESCAPE_STEPS_DEFAULT 64u
#endif
#ifndef CFQL_ESCAPE_SPEED_DEFAULT
#define CFQL_ESCAPE_SPEED_DEFAULT 80u
#endif

cfql_escape_params_t cfql_escape_default_params(void);
/* CFQL_ERR_NULL / CFQL_ERR_PARAM on bad arguments; clears the counters. */
int cfql_escape_init(cfql_escape_t *e, const cfql_escape_params_t *p);
/* One step of the avoid layer with the parameters given to init: 1 and the
 * escape wheels in *out when the reflex drives this step, 0 when the
 * learner should act. */
uint8_t cfql_escape_step(cfql_escape_t *e, const cfql_escape_params_t *p,
                         const cfql_sensors_t *s, cfql_wheels_t *out);
/* Forgets the counters (the avoid layer lost arbitration). */
void cfql_escape_reset(cfql_escape_t *e);

/* ---- Stop ------------------------------------------------------------- */

/* 1 when both light values are > CFQL_LIGHT_NEAR_THRESHOLD (the same test
 * that gives the search-target reward +2). */
uint8_t cfql_stop_active(const cfql_sensors_t *s);
/* Motors off: (0, 0). */
cfql_wheels_t cfql_stop_output(void);

/* ---- Search target: activation and state encoding --------------------- */

#ifndef CFQL_SEEK_LEVEL_DEFAULT
/* Default activation level: seek takes over when either light value
 * exceeds it, i.e. where the light is directly and clearly sensed (with the
 * simulator's reference light table: within about 0.45 m of the light and
 * facing it; shadowed readings stay below it), so that wander explores
 * elsewhere (measured in docs/controller.md). */
#define CFQL_SEEK_LEVEL_DEFAULT 130u
#endif

/* The encoding's defaults: max(light) <= 150 is "dim" (level 0), above the
 * reward's "near" threshold is level 2; a left-right dead band of 4. */
#ifndef CFQL_SEEK_BRIGHT_LOW_DEFAULT
#define CFQL_SEEK_BRIGHT_LOW_DEFAULT 150u
#endif
#ifndef CFQL_SEEK_BRIGHT_HIGH_DEFAULT
#define CFQL_SEEK_BRIGHT_HIGH_DEFAULT CFQL_LIGHT_NEAR_THRESHOLD
#endif
#ifndef CFQL_SEEK_DIFF_BAND_DEFAULT
#define CFQL_SEEK_DIFF_BAND_DEFAULT 4u
#endif

typedef struct {
    uint16_t level;       /* Active when either light value > level. */
    uint16_t bright_low;  /* max(light) <= bright_low: brightness level 0. */
    uint16_t bright_high; /* max(light) > bright_high: level 2; >= bright_low. */
    uint16_t diff_band;   /* |left - right| <= band: balanced (level 1);
                             left brighter by more: 2; right brighter: 0. */
} cfql_seek_params_t;

cfql_seek_params_t cfql_seek_default_params(void);
/* CFQL_ERR_PARAM when bright_low > bright_high. */
int cfql_seek_check_params(const cfql_seek_params_t *p);
/* 1 when light[0] > level or light[1] > level. */
uint8_t cfql_seek_active(const cfql_sensors_t *s, const cfql_seek_params_t *p);
/* The two learner inputs of the search target: in[0] = brightness level
 * 0..2, in[1] = direction level 0 (right brighter), 1 (balanced),
 * 2 (left brighter). The learners see them with thresholds low = 0,
 * high = 1, so state = 3 * in[0] + in[1]. */
void cfql_seek_encode(const cfql_sensors_t *s, const cfql_seek_params_t *p,
                      uint16_t in[2]);

/* Default seek wheel speeds: turns are arcs (inner, outer), forward is
 * (outer, outer), speed units (docs/controller.md). */
#ifndef CFQL_SEEK_INNER_DEFAULT
#define CFQL_SEEK_INNER_DEFAULT 32
#endif
#ifndef CFQL_SEEK_OUTER_DEFAULT
#define CFQL_SEEK_OUTER_DEFAULT 80
#endif

/* The seek wheel pairs: left = (inner, outer), forward = (outer, outer),
 * right = (outer, inner). */
void cfql_seek_actions(int16_t actions[CFQL_ACTIONS][2], int16_t inner, int16_t outer);
/* CFQL_ERR_PARAM when any speed of the pairs exceeds CFQL_SPEED_LIMIT. */
int cfql_check_wheel_pairs(const int16_t actions[CFQL_ACTIONS][2]);

/* The subsumption wiring of these behaviours is cfql_subsumption_step()
 * in cfql/robot.h. */

#ifdef __cplusplus
}
#endif

#endif /* CFQL_BEHAVIOURS_H */
