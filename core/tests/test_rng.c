/* Host tests of the xorshift32 PRNG shared by every learner (common.h). */
#include "cfql/common.h"
#include "test_util.h"

int main(void)
{
    cfql_rng_t rng;
    unsigned counts[3] = {0, 0, 0};
    uint32_t first;
    int i;

    /* Marsaglia's xorshift32 (13, 17, 5) from state 1: 270369, 67634689. */
    cfql_rng_seed(&rng, 1u);
    CHECK_EQ_INT(cfql_rng_next(&rng), 270369u);
    CHECK_EQ_INT(cfql_rng_next(&rng), 67634689u);

    /* Seed 0 is the fixed point of xorshift; it must be remapped. */
    cfql_rng_seed(&rng, 0u);
    CHECK(rng.state != 0u);
    first = cfql_rng_next(&rng);
    CHECK(first != 0u);
    for (i = 0; i < 100000; ++i) {
        CHECK(cfql_rng_next(&rng) != 0u);
    }

    /* Random actions are 0..2 and close to uniform (3 sigma is ~450). */
    cfql_rng_seed(&rng, 12345u);
    for (i = 0; i < 90000; ++i) {
        uint8_t a = cfql_rng_action(&rng);
        CHECK(a < 3u);
        if (a < 3u) {
            ++counts[a];
        }
    }
    for (i = 0; i < 3; ++i) {
        CHECK(counts[i] > 29500u && counts[i] < 30500u);
    }
    CFQL_TEST_END();
}
