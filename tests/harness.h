/* harness.h - graft's tiny test harness: typed checks that print both
 * values, skips, and a closing line "N passed, N failed, N skipped".
 *
 *   int main(void) { GR_RUN(test_x); return gr_test_end("test_foo"); }
 */
#ifndef GR_TEST_HARNESS_H
#define GR_TEST_HARNESS_H

#include <stddef.h>

extern long gr_test_npass, gr_test_nfail, gr_test_nskip;

void gr_test_fail(const char *file, int line, const char *what);
void gr_test_fail_ll(const char *file, int line, const char *expr, long long a,
                     long long b);
void gr_test_fail_d(const char *file, int line, const char *expr, double a,
                    double b, double tol);
void gr_test_fail_s(const char *file, int line, const char *expr, const char *a,
                    const char *b);
void gr_test_run(const char *name, void (*fn)(void));
/* Mark the running test skipped (reason printed); return right after. */
void gr_test_skip(const char *reason);
int gr_test_end(const char *suite);
/* 1 under AddressSanitizer or with GRAFT_QUICK set, unless GRAFT_FULL is
 * set: tests then leave their biggest cases to the -O2 run. */
int gr_test_quick(void);

/* Path of a file in the shared real-data folder ($GRAFT_DATA or
 * ../shared/data seen from the repository top); NULL if it is absent. */
const char *gr_test_data(const char *rel);
/* A scratch path $BUILD/tmp/<name> (default build/; directory created). */
const char *gr_test_tmp(const char *name);

#define GR_CHECK(c)                                            \
    do {                                                       \
        if (!(c))                                              \
            gr_test_fail(__FILE__, __LINE__, #c);              \
    } while (0)
#define GR_CHECK_EQ(a, b)                                                      \
    do {                                                                       \
        long long gr_a_ = (long long)(a), gr_b_ = (long long)(b);              \
        if (gr_a_ != gr_b_)                                                    \
            gr_test_fail_ll(__FILE__, __LINE__, #a " == " #b, gr_a_, gr_b_);   \
    } while (0)
#define GR_CHECK_NEAR(a, b, tol)                                               \
    do {                                                                       \
        double gr_a_ = (double)(a), gr_b_ = (double)(b), gr_t_ = (tol);        \
        if (!(gr_a_ - gr_b_ <= gr_t_ && gr_b_ - gr_a_ <= gr_t_))               \
            gr_test_fail_d(__FILE__, __LINE__, #a " ~ " #b, gr_a_, gr_b_,      \
                           gr_t_);                                             \
    } while (0)
#define GR_CHECK_STR(a, b)                                                     \
    do {                                                                       \
        const char *gr_a_ = (a), *gr_b_ = (b);                                 \
        if (!gr_a_ || !gr_b_ || strcmp(gr_a_, gr_b_) != 0)                     \
            gr_test_fail_s(__FILE__, __LINE__, #a " == " #b, gr_a_, gr_b_);    \
    } while (0)
/* Check a status is GR_OK, printing the context message otherwise. */
#define GR_CHECK_OK(ctx, expr)                                                 \
    do {                                                                       \
        int gr_rc_ = (expr);                                                   \
        if (gr_rc_ != 0)                                                       \
            gr_test_fail_s(__FILE__, __LINE__, #expr, gr_strerror(gr_rc_),     \
                           gr_ctx_message(ctx));                               \
    } while (0)

#define GR_RUN(fn) gr_test_run(#fn, fn)

#endif
