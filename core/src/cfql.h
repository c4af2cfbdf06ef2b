/* Forwards to the library's top-level header in include/, so that the library folder core/ is
 * an Arduino (1.5 format) and PlatformIO library as it is in the repository: the Arduino IDE
 * finds a library by the headers directly in its src/ folder and puts only src/ on the include
 * path. */
#include "../include/cfql.h"
