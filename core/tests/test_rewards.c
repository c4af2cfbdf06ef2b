/* Host tests of the paper's reward designs at their exact thresholds. */
#include "cfql/rewards.h"
#include "test_util.h"

int main(void)
{
    const uint16_t far = CFQL_IR_FAR_THRESHOLD;
    const uint16_t near = (uint16_t)(CFQL_IR_FAR_THRESHOLD + 1u);
    const uint16_t dark = CFQL_LIGHT_NEAR_THRESHOLD;
    const uint16_t bright = (uint16_t)(CFQL_LIGHT_NEAR_THRESHOLD + 1u);
    uint16_t a;
    uint16_t b;

    /* Obstacle avoidance: "<= threshold" is far (Section 4.2). */
    CHECK_EQ_INT(cfql_reward_avoid(far, far), 1);
    CHECK_EQ_INT(cfql_reward_avoid(0, far), 1);
    CHECK_EQ_INT(cfql_reward_avoid(far, near), 0);
    CHECK_EQ_INT(cfql_reward_avoid(near, 0), 0);
    CHECK_EQ_INT(cfql_reward_avoid(near, near), -1);
    CHECK_EQ_INT(cfql_reward_avoid(65535u, 1023u), -1);

    /* Search target: "> 300" on both is at the target. */
    CHECK_EQ_INT(cfql_reward_seek(dark, dark), -2);
    CHECK_EQ_INT(cfql_reward_seek(bright, dark), -1);
    CHECK_EQ_INT(cfql_reward_seek(0, bright), -1);
    CHECK_EQ_INT(cfql_reward_seek(bright, bright), 2);

    /* The compact designs are the shifted ones, everywhere. */
    for (a = 0; a < 1100u; a = (uint16_t)(a + 7u)) {
        for (b = 0; b < 1100u; b = (uint16_t)(b + 13u)) {
            CHECK_EQ_INT(cfql_reward_avoid_compact(a, b), cfql_reward_avoid(a, b) + 1);
            CHECK_EQ_INT(cfql_reward_seek_compact(a, b), cfql_reward_seek(a, b) + 2);
        }
    }
    CHECK_EQ_INT(cfql_reward_seek_compact(bright, bright), 4);
    CHECK_EQ_INT(cfql_reward_seek_compact(dark, dark), 0);
    CFQL_TEST_END();
}
