/*
 * cfql.h - the library's top-level header, for the Arduino IDE and
 * PlatformIO: `#include <cfql.h>` brings in the whole core (learners,
 * rewards, behaviours, the subsumption arbiter and the three robot builds).
 *
 * The Arduino IDE finds a library by the headers directly inside its src/
 * folder, so this file is what makes `#include <cfql.h>` select the library.
 * A sketch is C++ and the core is C99: the core's declarations get C linkage
 * here, so include this header (not the module headers under cfql/) from
 * C++ code.
 */
#ifndef CFQL_H
#define CFQL_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#include "cfql/core.h"
#include "cfql/behaviours.h"

#ifdef __cplusplus
}
#endif

/* The build's options in one symbol name (cfql/options.h says why), e.g.
 * cfql_options_size0_fixed0_qbits16_qshift10_spin1_sched0 in the default build:
 * core/src/options.c defines it with the options the core was compiled
 * with, and every file that includes this header refers to it with the
 * options it sees, so files that disagree do not link and the error names
 * the options. The reference sits in a section that is not loaded (no flash,
 * no RAM) and that the linker keeps, as it keeps debug sections; GNU
 * toolchains on ELF targets only (AVR, ARM, Linux hosts); defining
 * CFQL_OPTIONS_NO_CHECK (for every file) leaves the check out. */
#if CFQL_PROFILE_SIZE
#define CFQL_OPTIONS_SIZE_ "1"
#else
#define CFQL_OPTIONS_SIZE_ "0"
#endif
#if CFQL_FIXED_BEHAVIOURS
#define CFQL_OPTIONS_FIXED_ "1"
#else
#define CFQL_OPTIONS_FIXED_ "0"
#endif
#if CFQL_CFQL_SPIN
#define CFQL_OPTIONS_SPIN_ "1"
#else
#define CFQL_OPTIONS_SPIN_ "0"
#endif
#if CFQL_CFQL_SCHEDULE
#define CFQL_OPTIONS_SCHED_ "1"
#else
#define CFQL_OPTIONS_SCHED_ "0"
#endif
#define CFQL_OPTIONS_STR_(x) #x
#define CFQL_OPTIONS_STR(x) CFQL_OPTIONS_STR_(x)
#define CFQL_OPTIONS_SIGNATURE                                                \
    "cfql_options_size" CFQL_OPTIONS_SIZE_ "_fixed" CFQL_OPTIONS_FIXED_       \
    "_qbits" CFQL_OPTIONS_STR(CFQL_CFQL_Q_BITS)                               \
    "_qshift" CFQL_OPTIONS_STR(CFQL_Q_SHIFT) "_spin" CFQL_OPTIONS_SPIN_       \
    "_sched" CFQL_OPTIONS_SCHED_
#if defined(__GNUC__) && defined(__ELF__) && !defined(CFQL_OPTIONS_NO_CHECK)
#define CFQL_OPTIONS_CHECK 1
__asm__(".pushsection .debug_cfql_options,\"\"\n\t.long " CFQL_OPTIONS_SIGNATURE
        "\n\t.popsection");
#else
#define CFQL_OPTIONS_CHECK 0
#endif

#endif /* CFQL_H */
