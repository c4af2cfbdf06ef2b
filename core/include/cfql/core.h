/*
 * cfql/core.h - the whole cfql core: learners, rewards, behaviours and the
 * subsumption controller. Include this, or only the module headers you use.
 */
#ifndef CFQL_CORE_H
#define CFQL_CORE_H

#include "cfql/common.h"
#include "cfql/rewards.h"
#include "cfql/ql.h"
#include "cfql/cql.h"
#include "cfql/fql.h"
#include "cfql/cfql.h"
#include "cfql/robot.h"

#ifdef __cplusplus
extern "C" {
#endif

#ifdef __cplusplus
}
#endif

#endif /* CFQL_CORE_H */
