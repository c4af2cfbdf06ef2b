/* Forwards to the header in include/, so that the library folder core/ is an Arduino (1.5
 * format) and PlatformIO library as it is in the repository: those put only src/ on the
 * include path. */
#include "../../include/cfql/robot.h"
