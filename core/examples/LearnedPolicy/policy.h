/* Learned cfql policy for the CFQL robot, exported by `cfql export`.
 * Rows are the 9 rules/states of Table 1, columns the actions left/forward/right. */
#ifndef CFQL_POLICY_H
#define CFQL_POLICY_H

#include <stdint.h>

#ifndef CFQL_POLICY_STORAGE
#define CFQL_POLICY_STORAGE
#endif

#define CFQL_POLICY_AGENT "cfql"
#define CFQL_POLICY_Q_SHIFT 10 /* reward 1 = 2^this */
#define CFQL_POLICY_SPIN 1 /* fig8 actions */

static const uint16_t cfql_policy_avoid_q[9][3] CFQL_POLICY_STORAGE = {
    {30525u, 32719u, 29770u},
    {25321u, 22252u, 21209u},
    {17481u, 14904u, 15317u},
    {19007u, 17013u, 18766u},
    {18893u, 16681u, 15959u},
    {16477u, 15675u, 15675u},
    {15984u, 16790u, 17581u},
    {16095u, 15439u, 15394u},
    {15827u, 15167u, 15174u},
};

static const uint16_t cfql_policy_seek_q[9][3] CFQL_POLICY_STORAGE = {
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
    {8192u, 8192u, 8192u},
};

#endif /* CFQL_POLICY_H */
