/*
 * options.c - defines the symbol named after the options the core is
 * compiled with (CFQL_OPTIONS_SIGNATURE, cfql.h), which every file that
 * includes cfql.h refers to: a sketch compiled with other options than the
 * core does not link. The symbol is an absolute one (value 0): it takes no
 * flash and no RAM.
 */
#include "cfql.h"

#if CFQL_OPTIONS_CHECK
__asm__(".globl " CFQL_OPTIONS_SIGNATURE "\n\t.set " CFQL_OPTIONS_SIGNATURE ", 0");
#endif

/* ISO C wants a declaration in every translation unit. */
typedef int cfql_options_unit_t;
