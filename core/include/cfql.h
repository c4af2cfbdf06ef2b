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

#endif /* CFQL_H */
