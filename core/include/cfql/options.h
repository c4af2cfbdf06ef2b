/*
 * cfql/options.h - the compile-time options of the whole build, in one
 * place: edit this file (in the library's folder) to build the core, your
 * sketch and every other file that includes cfql.h with the same options.
 *
 * Why a file and not -D flags: the Arduino IDE compiles C files (the core)
 * and C++ files (a sketch) with separate flag lists, so a -D given in
 * compiler.c.extra_flags alone gives the sketch other struct layouts than
 * the core (a robot of 259 B instead of 175 B, a "fixed" field that can
 * still be set). This file is included first by cfql/common.h, so C and
 * C++ see the same values. -D flags still work when every file gets them
 * (PlatformIO's build_flags; both compiler.c.extra_flags and
 * compiler.cpp.extra_flags with arduino-builder).
 *
 * A build whose C and C++ files disagree on the options that change the
 * layout or the meaning of the core's data (CFQL_PROFILE_SIZE,
 * CFQL_FIXED_BEHAVIOURS, CFQL_CFQL_Q_BITS, CFQL_Q_SHIFT, CFQL_CFQL_SPIN,
 * CFQL_CFQL_SCHEDULE) does not link: the error names the options the file
 * including cfql.h saw, e.g. "undefined reference to
 * `cfql_options_size1_fixed1_qbits16_qshift10_spin1_sched0'"
 * (cfql.h explains the name). It costs no flash and no RAM; define
 * CFQL_OPTIONS_NO_CHECK (for every file) to leave it out.
 *
 * Every option's meaning and range is documented where its default is
 * (cfql/common.h, cfql/behaviours.h, cfql/cfql.h, cfql/fixed.h); values must
 * be plain integers. Uncomment a line to set an option:
 */
#ifndef CFQL_OPTIONS_H
#define CFQL_OPTIONS_H

/* Size profile: fewest bytes, the same outputs (cfql/common.h). */
/* #define CFQL_PROFILE_SIZE 1 */

/* The behaviours' parameters as compile-time constants (cfql/behaviours.h). */
/* #define CFQL_FIXED_BEHAVIOURS 1 */

/* 8-bit q-values (a 42-byte CFQL learner) need CFQL_Q_SHIFT <= 4
 * (cfql/cfql.h, cfql/fixed.h). */
/* #define CFQL_CFQL_Q_BITS 8 */
/* #define CFQL_Q_SHIFT 4 */

/* The CFQL learner's decay schedule of epsilon and the learning rate: 5 bytes
 * of state and about 150 B of flash more (cfql/cfql.h). */
/* #define CFQL_CFQL_SCHEDULE 1 */

/* No explore layer (the wall follower): about 530 B of flash less, as the
 * Gemma's Navigation build needs (cfql/behaviours.h). */
/* #define CFQL_EXPLORE 0 */

#endif /* CFQL_OPTIONS_H */
