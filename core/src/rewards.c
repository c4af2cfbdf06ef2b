/*
 * rewards.c - the paper's reward designs (Section 4; see cfql/rewards.h for
 * the thresholds and for why the CFQL table is the shifted QL design).
 */
#include "cfql/rewards.h"

/* Number of the two values that satisfy the "good" side of a threshold. */
static uint8_t cfql_count_le(uint16_t a, uint16_t b, uint16_t threshold)
{
    return (uint8_t)((a <= threshold) + (b <= threshold));
}

int8_t cfql_reward_avoid(uint16_t ir_left, uint16_t ir_right)
{
    /* Both far: +1, one far: 0, none far: -1 (Section 4.2). */
    return (int8_t)((int8_t)cfql_count_le(ir_left, ir_right, CFQL_IR_FAR_THRESHOLD) - 1);
}

uint8_t cfql_reward_avoid_compact(uint16_t ir_left, uint16_t ir_right)
{
    /* The QL design shifted by +1 so it is non-negative (Section 3.3). */
    return cfql_count_le(ir_left, ir_right, CFQL_IR_FAR_THRESHOLD);
}

int8_t cfql_reward_seek(uint16_t light_left, uint16_t light_right)
{
    uint8_t dark = cfql_count_le(light_left, light_right, CFQL_LIGHT_NEAR_THRESHOLD);
    /* Both dark: -2, one dark: -1, both bright (> 300): +2 (Section 4.3). */
    if (dark == 2u) {
        return -2;
    }
    return (dark == 1u) ? (int8_t)-1 : (int8_t)2;
}

uint8_t cfql_reward_seek_compact(uint16_t light_left, uint16_t light_right)
{
    /* The QL design shifted by +2: 0 / 1 / 4. */
    return (uint8_t)(cfql_reward_seek(light_left, light_right) + 2);
}
