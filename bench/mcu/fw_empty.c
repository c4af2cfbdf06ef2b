/*
 * bench/mcu/fw_empty.c - an empty step: its cycle count is the overhead of
 * the markers, the call and the return, which the bench subtracts from every
 * other firmware's raw counts.
 */
#include "bench_proto.h"

uint16_t bench_init(void)
{
    return 0u;
}

uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out)
{
    (void)s;
    (void)out;
    return 0u;
}
