/*
 * bench/mcu/fw_common.h - helpers shared by the fw_NAME.c step files.
 */
#ifndef BENCH_FW_COMMON_H
#define BENCH_FW_COMMON_H

#include "bench_proto.h"

#ifndef BENCH_IR_LOW
/* Tabular learners' IR discretisation: <= 100 is "far", the paper's reward
 * threshold (Section 4.2). */
#define BENCH_IR_LOW CFQL_IR_FAR_THRESHOLD
#endif

#ifndef BENCH_IR_HIGH
/* Tabular learners' "near" level starts above this IR value. */
#define BENCH_IR_HIGH 500u
#endif

/* Writes a wheel pair as four little-endian bytes; returns 4. */
static inline uint8_t bench_put_wheels(uint8_t *out, cfql_wheels_t w)
{
    uint16_t l = (uint16_t)w.left;
    uint16_t r = (uint16_t)w.right;
    out[0] = (uint8_t)(l & 0xFFu);
    out[1] = (uint8_t)(l >> 8);
    out[2] = (uint8_t)(r & 0xFFu);
    out[3] = (uint8_t)(r >> 8);
    return 4u;
}

#endif /* BENCH_FW_COMMON_H */
