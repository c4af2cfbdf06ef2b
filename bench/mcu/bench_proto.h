/*
 * bench/mcu/bench_proto.h - the protocol between a benchmark firmware and the
 * libsimavr harness (bench/mcu/harness.c), and the interface every
 * bench/mcu/fw_NAME.c implements.
 *
 * The firmware talks to the harness through the three general-purpose I/O
 * registers, which no peripheral uses, so a write or read of them costs one
 * OUT / IN instruction and disturbs nothing else:
 *   GPIOR0 write: a marker (BENCH_MARK_*). The harness stamps avr->cycle at
 *                 every START and END marker; END - START is one raw step.
 *   GPIOR1 write: one byte of the step's output (the action sequence that is
 *                 compared with the host build for bit-exactness).
 *   GPIOR2 read:  the next byte of the recorded trace (fed by the harness).
 *   GPIOR2 write: one byte of metadata (sizeof the learner state, LE).
 *
 * The trace stream is: uint16 step count, then per step four uint16 sensor
 * values ir0, ir1, light0, light1 (all little-endian). Feeding the trace
 * through a register keeps it out of flash, so an image's size is the code
 * under test plus this small glue, and the 8 KB ATtiny85 can run it too.
 */
#ifndef BENCH_PROTO_H
#define BENCH_PROTO_H

#include <stdint.h>

#include "cfql/common.h"

#define BENCH_MARK_START 1u
#define BENCH_MARK_END 2u
#define BENCH_MARK_DONE 0xFFu

/* Largest number of output bytes one step may emit. */
#define BENCH_MAX_OUT 8u

/* Sets up the learner or controller under test with its default parameters.
 * Returns sizeof the state object, in bytes, so the footprint table can
 * report the state size as the target compiler lays it out. */
uint16_t bench_init(void);

/* One full step on the sensor reading s: for a learner, the reward of s,
 * learn(reward, s) on the previous act() and act(s); for a controller, the
 * whole controller step. Writes the step's output bytes to out and returns
 * how many it wrote (<= BENCH_MAX_OUT). This is the timed region. */
uint8_t bench_step(const cfql_sensors_t *s, uint8_t *out);

#endif /* BENCH_PROTO_H */
