/*
 * cfql/robot.h - the three robot builds: behaviours + subsumption arbiter +
 * online learning inside the control step (paper Sections 2, 3.3 and 4).
 *
 *   cfql_robot_ql_t    QL obstacle avoidance   + QL search target (float)
 *   cfql_robot_fql_t   FQL obstacle avoidance  + QL search target (float)
 *   cfql_robot_cfql_t  CFQL obstacle avoidance + compact integer QL search
 *                      target (integers only, no multiply, no divide)
 *
 * One step with sensors x_t: (1) every learning behaviour that acted at
 * t-1 learns from the reward computed from x_t (cfql/rewards.h) with x_t as
 * next state; (2) arbitration (or the mode's fixed behaviour); (3) the
 * winner acts on x_t. A learner that did not win has no remembered action,
 * so no update ever spans a gap.
 *
 * The learners are reachable as r->avoid and r->seek (their q tables are
 * r->avoid.q and r->seek.q) for saving and loading policies.
 */
#ifndef CFQL_ROBOT_H
#define CFQL_ROBOT_H

#include "cfql/common.h"
#include "cfql/rewards.h"
#include "cfql/behaviours.h"
#include "cfql/ql.h"
#include "cfql/cql.h"
#include "cfql/fql.h"
#include "cfql/cfql.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What drives the robot. */
typedef enum {
    CFQL_MODE_NAVIGATE = 0, /* Full subsumption controller. */
    CFQL_MODE_AVOID = 1,    /* Obstacle avoidance drives and learns every step. */
    CFQL_MODE_SEEK = 2      /* Search target drives and learns every step. */
} cfql_mode_t;

/* Bits of last_learned: which learner applied an update this step. */
#define CFQL_LEARNED_AVOID 1u
#define CFQL_LEARNED_SEEK 2u

/* Flag of cfql_subsumption_step()'s result: the winning layer (avoid or
 * seek) asks its learner for the wheels. */
#define CFQL_SUBSUMPTION_LEARNER 0x80u

/* The whole subsumption wiring in one function (core/src/subsumption.c
 * lists its nodes): unstick, then obstacle avoidance (escape reflex, then
 * learner), then stop, then search target, then wander. It feeds wander's
 * stuck watch (cfql_wander_watch()), steps the escape reflex, the explore
 * layer (x; NULL leaves it out) and the behaviours that need no learner, and returns the winner
 * (cfql_behaviour_t): with *out set when the winner drove, or with
 * CFQL_SUBSUMPTION_LEARNER added when the avoid or seek learner must set
 * *out. In CFQL_MODE_AVOID only obstacle avoidance is wired (the watch
 * stays idle, the escape reflex frees a pinned robot); in CFQL_MODE_SEEK
 * only the watch and the search target. */
uint8_t cfql_subsumption_step(cfql_wander_t *w, cfql_escape_t *e,
                              const cfql_escape_params_t *escape, cfql_explore_t *x,
                              const cfql_explore_params_t *explore, uint8_t mode,
                              uint16_t avoid_level, const cfql_seek_params_t *seek,
                              const cfql_sensors_t *s, cfql_wheels_t *out);

/* The phototactic prior of the search target (docs/controller.md): the
 * action turning towards the brighter side (direction level 0 -> turn right,
 * 1 -> forward, 2 -> turn left) starts at base + bonus, the others at base. */
void cfql_seek_prior_ql(cfql_ql_t *q, float base, float bonus);
void cfql_seek_prior_cql(cfql_cql_t *q, uint16_t bonus);

/* The default OA wheel pairs of the QL and FQL robots: Fig. 9's
 * non-negative pivots left = (0, v), forward = (v, v), right = (v, 0), the
 * actions of the CFQL robot's learner, so all three robots share them. */
void cfql_robot_avoid_actions_fig9(int16_t actions[CFQL_ACTIONS][2], int16_t v);

#ifndef CFQL_ROBOT_AVOID_SPEED_DEFAULT
/* v of every robot's OA actions (the CFQL learner's speed parameter too),
 * speed units: 80, as wander and the search target (docs/controller.md). */
#define CFQL_ROBOT_AVOID_SPEED_DEFAULT 80
#endif

/* The search target's policy (docs/controller.md, "Prior knowledge in the
 * search target"): with probability epsilon (the seek learner's epsilon
 * parameter) a uniform action from the robot's own seek_rng, otherwise the
 * greedy action of q[s] + bias, where bias = the prior on the phototactic
 * action 2 - direction (in[1]: 0 -> turn right, 1 -> forward, 2 -> turn
 * left) and 0 on the others; ties go to the lowest index. With learning,
 * the learner remembers (s, a) for its eq. (1) update, which is unchanged:
 * the prior shapes the choice, never the learned values. Why not an
 * initial q bonus: under the sparse seek reward (-2 everywhere but near the
 * light) eq. (1) drives every q-value of a state to the same fixed point,
 * so an initial bonus erodes within about a thousand seek steps per state
 * and the phototaxis is lost in long runs; a bias in the choice persists
 * until learned differences exceed it. */
uint8_t cfql_seek_choose_ql(cfql_ql_t *q, cfql_rng_t *rng, uint32_t epsilon_u32,
                            uint8_t learning, const uint16_t in[2], float bias);
uint8_t cfql_seek_choose_cql(cfql_cql_t *q, uint16_t *rng, uint8_t epsilon,
                             uint8_t learning, const uint16_t in[2], uint16_t bias);

/* Search-target QL defaults of the QL and FQL robots (thresholds 0/1 for
 * the encoded levels, small exploration). */
cfql_ql_params_t cfql_robot_seek_ql_default_params(void);

/* ---- QL robot ---------------------------------------------------------- */

typedef struct {
    uint8_t mode;          /* cfql_mode_t. */
    uint8_t learning;      /* 1: epsilon-greedy + online updates; 0: frozen, greedy. */
    uint16_t avoid_level;  /* Avoid active when either IR value > this. */
    cfql_wander_params_t wander;
    cfql_ql_params_t avoid;            /* low/high: IR discretisation. */
    int16_t avoid_actions[CFQL_ACTIONS][2]; /* Wheel pair of each action. */
    cfql_seek_params_t seek_enc;
    cfql_ql_params_t seek;             /* low/high are forced to 0/1. */
    int16_t seek_actions[CFQL_ACTIONS][2];
    float seek_prior;      /* Bias of the phototactic action in the search
                              target's choice (cfql_seek_choose_ql()). */
    cfql_escape_params_t escape; /* Escape reflex of the avoid layer. */
    cfql_explore_params_t explore; /* Wall follower and heading by the light. */
} cfql_robot_ql_params_t;

typedef struct {
    cfql_robot_ql_params_t p;
    cfql_wander_t wander;
    cfql_ql_t avoid;
    cfql_ql_t seek;
    cfql_escape_t escape;
    cfql_explore_t explore;
    cfql_rng_t seek_rng;       /* Exploration of the search target's policy. */
    uint32_t seek_epsilon_u32; /* p.seek.epsilon scaled to the PRNG range. */
    uint32_t steps;
    uint8_t last_behaviour;
    uint8_t last_learned;          /* CFQL_LEARNED_* bits. */
    int8_t last_reward_avoid;      /* Own scale (-1/0/+1) of x_t. */
    int8_t last_reward_avoid_paper;
    int8_t last_reward_seek;       /* Own scale (-2/-1/+2) of x_t. */
    int8_t last_reward_seek_paper;
} cfql_robot_ql_t;

cfql_robot_ql_params_t cfql_robot_ql_default_params(void);
int cfql_robot_ql_init(cfql_robot_ql_t *r, const cfql_robot_ql_params_t *p);
uint8_t cfql_robot_ql_step(cfql_robot_ql_t *r, const cfql_sensors_t *s,
                           cfql_wheels_t *out);
void cfql_robot_ql_step_batch(cfql_robot_ql_t *robots, size_t n,
                              const uint16_t *sensors, int16_t *wheels,
                              uint8_t *behaviours, int8_t *rewards_paper);

/* ---- FQL robot --------------------------------------------------------- */

/* Fields as in cfql_robot_ql_params_t; the OA actions are avoid.actions. */
typedef struct {
    uint8_t mode;
    uint8_t learning;
    uint16_t avoid_level;
    cfql_wander_params_t wander;
    cfql_fql_params_t avoid;
    cfql_seek_params_t seek_enc;
    cfql_ql_params_t seek;
    int16_t seek_actions[CFQL_ACTIONS][2];
    float seek_prior;
    cfql_escape_params_t escape;
    cfql_explore_params_t explore;
} cfql_robot_fql_params_t;

typedef struct {
    cfql_robot_fql_params_t p;
    cfql_wander_t wander;
    cfql_fql_t avoid;
    cfql_ql_t seek;
    cfql_escape_t escape;
    cfql_explore_t explore;
    cfql_rng_t seek_rng;       /* Exploration of the search target's policy. */
    uint32_t seek_epsilon_u32; /* p.seek.epsilon scaled to the PRNG range. */
    uint32_t steps;
    uint8_t last_behaviour;
    uint8_t last_learned;
    int8_t last_reward_avoid;
    int8_t last_reward_avoid_paper;
    int8_t last_reward_seek;
    int8_t last_reward_seek_paper;
} cfql_robot_fql_t;

cfql_robot_fql_params_t cfql_robot_fql_default_params(void);
int cfql_robot_fql_init(cfql_robot_fql_t *r, const cfql_robot_fql_params_t *p);
uint8_t cfql_robot_fql_step(cfql_robot_fql_t *r, const cfql_sensors_t *s,
                            cfql_wheels_t *out);
void cfql_robot_fql_step_batch(cfql_robot_fql_t *robots, size_t n,
                               const uint16_t *sensors, int16_t *wheels,
                               uint8_t *behaviours, int8_t *rewards_paper);

#ifndef CFQL_SEEK_PRIOR_CQL_DEFAULT
/* Default bias of the phototactic seek action in the CFQL robot's choice,
 * in the compact QL's fixed-point q units: one reward unit, the integer
 * image of the float robots' bias 1.0 (docs/controller.md). */
#define CFQL_SEEK_PRIOR_CQL_DEFAULT (1u << CFQL_Q_SHIFT)
#endif

/* ---- CFQL robot (integer only) ---------------------------------------- */

/* Fields as in cfql_robot_ql_params_t, integers only. With
 * CFQL_FIXED_BEHAVIOURS (cfql/behaviours.h) the fields of compile-time
 * parameters are absent: avoid_level, seek_enc, seek_actions, seek_prior
 * escape and explore (and of wander only the seed is read). */
typedef struct {
    uint8_t mode;
    uint8_t learning;
#if !CFQL_FIXED_BEHAVIOURS
    uint16_t avoid_level;
#endif
    cfql_wander_params_t wander;
    cfql_cfql_params_t avoid;
#if !CFQL_FIXED_BEHAVIOURS
    cfql_seek_params_t seek_enc;
#endif
    cfql_cql_params_t seek;            /* low/high are forced to 0/1. */
#if !CFQL_FIXED_BEHAVIOURS
    int16_t seek_actions[CFQL_ACTIONS][2]; /* Wheel pair of each seek action
                                              (default Fig. 9 set, v = 50). */
    uint16_t seek_prior;   /* Bias of the phototactic action in the search
                              target's choice, fixed point
                              (cfql_seek_choose_cql()). */
    cfql_escape_params_t escape;
    cfql_explore_params_t explore;
#endif
} cfql_robot_cfql_params_t;

#if CFQL_FIXED_BEHAVIOURS
/* What the CFQL robot keeps of its parameters when the others are
 * compile-time constants (the learners hold their own). */
typedef struct {
    uint8_t mode;
    uint8_t learning;
} cfql_robot_cfql_kept_t;
#endif

typedef struct {
#if CFQL_FIXED_BEHAVIOURS
    cfql_robot_cfql_kept_t p;
#else
    cfql_robot_cfql_params_t p;
#endif
    cfql_wander_t wander;
    cfql_cfql_t avoid;
    cfql_cql_t seek;
    cfql_escape_t escape;
    cfql_explore_t explore;
    uint16_t seek_rng;         /* Exploration of the search target's policy
                                  (cfql_xorshift16_next()). */
    uint32_t steps;
    uint8_t last_behaviour;
    uint8_t last_learned;
    int8_t last_reward_avoid;      /* Own scale (2/1/0). */
    int8_t last_reward_avoid_paper;
    int8_t last_reward_seek;       /* Own scale (0/1/4). */
    int8_t last_reward_seek_paper;
} cfql_robot_cfql_t;

cfql_robot_cfql_params_t cfql_robot_cfql_default_params(void);
int cfql_robot_cfql_init(cfql_robot_cfql_t *r, const cfql_robot_cfql_params_t *p);
uint8_t cfql_robot_cfql_step(cfql_robot_cfql_t *r, const cfql_sensors_t *s,
                             cfql_wheels_t *out);
void cfql_robot_cfql_step_batch(cfql_robot_cfql_t *robots, size_t n,
                                const uint16_t *sensors, int16_t *wheels,
                                uint8_t *behaviours, int8_t *rewards_paper);

/* Seeds of a robot's three PRNGs (wander turns, OA exploration, seek
 * exploration) in one call, so callers need not know the learner structs. */
void cfql_robot_ql_set_seeds(cfql_robot_ql_params_t *p, uint32_t wander, uint32_t avoid,
                             uint32_t seek);
void cfql_robot_fql_set_seeds(cfql_robot_fql_params_t *p, uint32_t wander, uint32_t avoid,
                              uint32_t seek);
void cfql_robot_cfql_set_seeds(cfql_robot_cfql_params_t *p, uint32_t wander, uint32_t avoid,
                               uint32_t seek);

#ifdef __cplusplus
}
#endif

#endif /* CFQL_ROBOT_H */
