/* A minimal assertion helper for the C tests: counts failures, prints where,
 * and the test's main returns check_summary() (non-zero if anything failed). */
#ifndef OSAMPC_TEST_CHECK_H
#define OSAMPC_TEST_CHECK_H

#include <stdio.h>
#include <math.h>

static int check_failures = 0;
static int check_count = 0;

#define CHECK(cond, ...) do { \
    check_count++; \
    if (!(cond)) { \
        check_failures++; \
        fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond); \
        fprintf(stderr, __VA_ARGS__); \
        fprintf(stderr, "\n"); \
    } \
} while (0)

#define CHECK_NEAR(a, b, tol, what) \
    CHECK(fabs((double)(a) - (double)(b)) <= (double)(tol), "%s: %.12g vs %.12g (tol %.3g)", \
          what, (double)(a), (double)(b), (double)(tol))

static int check_summary(const char *name) {
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

#endif
