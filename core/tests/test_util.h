/*
 * test_util.h - a minimal assertion kit for the core's host tests: each
 * check prints file:line and the failed expression and counts the failure;
 * CFQL_TEST_END returns the exit code CTest reads (0 = all passed).
 */
#ifndef CFQL_TEST_UTIL_H
#define CFQL_TEST_UTIL_H

#include <math.h>
#include <stdio.h>

static int cfql_test_failures = 0;
static int cfql_test_checks = 0;

#define CHECK(cond)                                                              \
    do {                                                                         \
        ++cfql_test_checks;                                                      \
        if (!(cond)) {                                                           \
            ++cfql_test_failures;                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
        }                                                                        \
    } while (0)

#define CHECK_EQ_INT(a, b)                                                        \
    do {                                                                          \
        long long cfql_a_ = (long long)(a);                                       \
        long long cfql_b_ = (long long)(b);                                       \
        ++cfql_test_checks;                                                       \
        if (cfql_a_ != cfql_b_) {                                                 \
            ++cfql_test_failures;                                                 \
            fprintf(stderr, "%s:%d: %s == %s failed: %lld != %lld\n", __FILE__,   \
                    __LINE__, #a, #b, cfql_a_, cfql_b_);                          \
        }                                                                         \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                     \
    do {                                                                          \
        double cfql_a_ = (double)(a);                                             \
        double cfql_b_ = (double)(b);                                             \
        ++cfql_test_checks;                                                       \
        if (!(fabs(cfql_a_ - cfql_b_) <= (double)(tol))) {                        \
            ++cfql_test_failures;                                                 \
            fprintf(stderr, "%s:%d: %s ~= %s failed: %.9g vs %.9g (tol %g)\n",    \
                    __FILE__, __LINE__, #a, #b, cfql_a_, cfql_b_, (double)(tol)); \
        }                                                                         \
    } while (0)

#define CFQL_TEST_END()                                                           \
    do {                                                                          \
        printf("%d checks, %d failures\n", cfql_test_checks, cfql_test_failures); \
        return cfql_test_failures == 0 ? 0 : 1;                                   \
    } while (0)

#endif /* CFQL_TEST_UTIL_H */
