/* A minimal test framework for the C tests: named cases, each a function of
 * CHECKs, run in order from a table.
 *
 *   static void hover_is_level(void) { CHECK(...); CHECK_NEAR(...); }
 *   static const check_case cases[] = { CASE(hover_is_level), ... };
 *   int main(void) { return check_run("test_x", cases, CHECK_NCASES(cases)); }
 *
 * The runner prints `case NAME: ok` or `case NAME: FAILED` per case (a failed
 * CHECK prints its file, line and values first) and closes with the line
 * `N passed, N failed` (cases); main returns non-zero if a case failed. A case
 * that runs no CHECK fails: it asserted nothing. */
#ifndef OSAMPC_TEST_CHECK_H
#define OSAMPC_TEST_CHECK_H

#include <stdio.h>
#include <math.h>

static int check_failures = 0;
static int check_count = 0;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        check_count++;                                                                             \
        if (!(cond)) {                                                                             \
            check_failures++;                                                                      \
            fflush(stdout);                                                                        \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
            fflush(stderr);                                                                        \
        }                                                                                          \
    } while (0)

#define CHECK_NEAR(a, b, tol, what)                                                                \
    CHECK(fabs((double)(a) - (double)(b)) <= (double)(tol), "%s: %.12g vs %.12g (tol %.3g)", what, \
          (double)(a), (double)(b), (double)(tol))

typedef struct {
    const char *name;
    void (*run)(void);
} check_case;

/* A table entry named after its function. */
#define CASE(fn)            { #fn, fn }
#define CHECK_NCASES(table) ((int)(sizeof(table) / sizeof((table)[0])))

static int check_run(const char *file, const check_case *cases, int n)
{
    int i, passed = 0, failed = 0;
    for (i = 0; i < n; i++) {
        int failures0 = check_failures, count0 = check_count;
        int checks, bad;
        cases[i].run();
        checks = check_count - count0;
        bad = check_failures - failures0;
        if (bad == 0 && checks > 0) {
            passed++;
            printf("case %s: ok (%d checks)\n", cases[i].name, checks);
        } else {
            failed++;
            if (checks == 0)
                printf("case %s: FAILED (no checks ran)\n", cases[i].name);
            else
                printf("case %s: FAILED (%d of %d checks)\n", cases[i].name, bad, checks);
        }
        fflush(stdout);
    }
    printf("%s: %d checks, %d failed\n", file, check_count, check_failures);
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}

#endif
