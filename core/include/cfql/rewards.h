/*
 * cfql/rewards.h - the paper's reward designs (Section 4), exact thresholds.
 *
 * Obstacle avoidance (QL and FQL): +1 when both IR values are <= 100 (far),
 * 0 when exactly one is, -1 when both are > 100.
 * Obstacle avoidance (CFQL): the same design shifted by +1 so it is
 * non-negative: 2 / 1 / 0. The paper prints this table inverted (2 when both
 * are > 100, i.e. near an obstacle), contradicting its own QL design and
 * text; we use the shifted design and say so in docs/algorithms.md.
 * Search target (QL): -2 when both light values are <= 300, -1 when exactly
 * one is, +2 when both are > 300. Compact (integer QL): shifted by +2 to
 * 0 / 1 / 4.
 */
#ifndef CFQL_REWARDS_H
#define CFQL_REWARDS_H

#include "cfql/common.h"

#ifdef __cplusplus
extern "C" {
#endif

#ifndef CFQL_IR_FAR_THRESHOLD
/* An IR value <= this is "far" from obstacles (paper Section 4.2). */
#define CFQL_IR_FAR_THRESHOLD 100u
#endif

#ifndef CFQL_LIGHT_NEAR_THRESHOLD
/* A light value > this is "near" the target (paper Section 4.2). */
#define CFQL_LIGHT_NEAR_THRESHOLD 300u
#endif

/* QL/FQL obstacle-avoidance reward: +1, 0 or -1. */
int8_t cfql_reward_avoid(uint16_t ir_left, uint16_t ir_right);

/* CFQL obstacle-avoidance reward: 2, 1 or 0 (= cfql_reward_avoid() + 1). */
uint8_t cfql_reward_avoid_compact(uint16_t ir_left, uint16_t ir_right);

/* QL search-target reward: -2, -1 or +2. */
int8_t cfql_reward_seek(uint16_t light_left, uint16_t light_right);

/* Compact QL search-target reward: 0, 1 or 4 (= cfql_reward_seek() + 2). */
uint8_t cfql_reward_seek_compact(uint16_t light_left, uint16_t light_right);

#ifdef __cplusplus
}
#endif

#endif /* CFQL_REWARDS_H */
