/*
 * cfql.h - the library's top-level header, for the Arduino IDE and
 * PlatformIO: `#include <cfql.h>` brings in the whole core (learners,
 * rewards, behaviours, the subsumption arbiter and the three robot builds).
 *
 * The Arduino IDE finds a library by the headers directly inside its src/
 * folder, so this file is what makes `#include <cfql.h>` select the library;
 * the module headers stay under cfql/ and can be included one by one.
 */
#ifndef CFQL_H
#define CFQL_H

#include "cfql/core.h"
#include "cfql/behaviours.h"

#endif /* CFQL_H */
