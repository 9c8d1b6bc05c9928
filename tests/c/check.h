/* A minimal test harness: CHECK records a failure and goes on; check_summary() prints the
 * closing line "N passed, N failed" and returns the exit code. */
#ifndef SG_TEST_CHECK_H
#define SG_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_passed_, check_failed_;

#define CHECK(cond)                                                                         \
    do {                                                                                    \
        if (cond) {                                                                         \
            ++check_passed_;                                                                \
        } else {                                                                            \
            ++check_failed_;                                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);        \
        }                                                                                   \
    } while (0)

#define CHECK_EQ_INT(a, b)                                                                  \
    do {                                                                                    \
        long check_a_ = (long)(a), check_b_ = (long)(b);                                    \
        if (check_a_ == check_b_) {                                                         \
            ++check_passed_;                                                                \
        } else {                                                                            \
            ++check_failed_;                                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s == %s (%ld != %ld)\n", __FILE__,       \
                    __LINE__, #a, #b, check_a_, check_b_);                                  \
        }                                                                                   \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                               \
    do {                                                                                    \
        double check_a_ = (a), check_b_ = (b);                                              \
        if (fabs(check_a_ - check_b_) <= (tol)) {                                           \
            ++check_passed_;                                                                \
        } else {                                                                            \
            ++check_failed_;                                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s ~ %s (%.17g vs %.17g)\n", __FILE__,    \
                    __LINE__, #a, #b, check_a_, check_b_);                                  \
        }                                                                                   \
    } while (0)

static int check_summary(const char *suite)
{
    printf("%s: %d passed, %d failed\n", suite, check_passed_, check_failed_);
    return check_failed_ == 0 ? 0 : 1;
}

#endif
