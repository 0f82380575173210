/* test_stretch.c - Vinokur stretching: the closed forms' end slopes, the
 * interval matching over a sweep of (N, s0, s1) with extreme ratios,
 * monotonicity, exact endpoints, the exact uniform case, mirror symmetry,
 * and every impossible request. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "surf/stretch.h"

static double rel(double a, double b)
{
    return fabs(a - b) / fabs(b);
}

/* Checks every property of one distribution; returns 1 if all hold. */
static int check_dist(const double *x, int32_t n, double L, double s0, double s1)
{
    int32_t i;
    int ok = 1;
    if (x[0] != 0.0 || x[n - 1] != L)
        ok = 0;
    for (i = 1; i < n; i++)
        if (!(x[i] > x[i - 1]))
            ok = 0;
    if (s0 > 0 && rel(x[1] - x[0], s0) > 1e-6)
        ok = 0;
    if (s1 > 0 && rel(x[n - 1] - x[n - 2], s1) > 1e-6)
        ok = 0;
    return ok;
}

/* The plain formulas have the requested end slopes ds/dt. */
static void test_closed_form_slopes(void)
{
    const int32_t nint = 200000;
    double *lo = (double *)malloc(sizeof(double) * (nint + 1));
    double *hi = (double *)malloc(sizeof(double) * (nint + 1));
    const double S[][2] = {{0.1, 0.1}, {0.05, 3.0}, {2.0, 0.5}, {1.5, 1.7}, {1.0, 1.0}, {0.001, 0.3}};
    size_t k;
    int32_t i;
    for (k = 0; k < sizeof S / sizeof S[0]; k++) {
        double S0 = S[k][0], S1 = S[k][1], err = 0.0;
        gr_vinokur_two_sided(S0, S1, nint, lo, hi);
        GR_CHECK_NEAR(lo[0], 0.0, 0.0);
        GR_CHECK_NEAR(lo[nint], 1.0, 1e-15);
        GR_CHECK_NEAR((lo[1] - lo[0]) * nint / S0, 1.0, 1e-4);
        GR_CHECK_NEAR(hi[nint - 1] * nint / S1, 1.0, 1e-4);
        for (i = 0; i <= nint; i++)
            err = fmax(err, fabs(lo[i] + hi[i] - 1.0));
        GR_CHECK_NEAR(err, 0.0, 1e-15);
        if (S0 * S1 < 1.0) { /* the sin form needs S0 S1 > 1 only */
            gr_vinokur_one_sided(S0, nint, lo, hi);
            GR_CHECK_NEAR((lo[1] - lo[0]) * nint / S0, 1.0, 1e-4);
            GR_CHECK_NEAR(lo[nint], 1.0, 1e-15);
        }
        gr_vinokur_one_sided(S1, nint, lo, hi);
        GR_CHECK_NEAR((lo[1] - lo[0]) * nint / S1, 1.0, 1e-4);
        for (i = 1; i <= nint; i++)
            if (!(lo[i] > lo[i - 1]))
                break;
        GR_CHECK_EQ(i, nint + 1);
    }
    free(lo);
    free(hi);
}

static void test_uniform_exact(void)
{
    gr_ctx *ctx;
    const int32_t ns[] = {2, 3, 4, 7, 101, 1000};
    size_t k;
    gr_ctx_create(&ctx);
    for (k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        int32_t n = ns[k], i;
        double L = 3.7, h = L / (n - 1);
        double *x = (double *)malloc(sizeof(double) * (size_t)n);
        int bad = 0;
        GR_CHECK_OK(ctx, gr_vinokur(ctx, L, n, h, h, x));
        for (i = 0; i < n; i++)
            if (fabs(x[i] - L * i / (n - 1)) > 1e-15 * L)
                bad++;
        GR_CHECK_EQ(bad, 0);
        GR_CHECK_OK(ctx, gr_vinokur(ctx, L, n, h, 0.0, x));
        for (i = 0; i < n; i++)
            if (fabs(x[i] - L * i / (n - 1)) > 1e-15 * L)
                bad++;
        GR_CHECK_EQ(bad, 0);
        free(x);
    }
    gr_ctx_destroy(ctx);
}

/* Sweep: ratios of the end spacings to the uniform one from 1e-6 L up to
 * nearly all of the length, every N from tiny to large. */
static void test_sweep(void)
{
    gr_ctx *ctx;
    const int32_t ns[] = {4, 5, 6, 10, 17, 50, 200, 2001};
    const double fr[] = {1e-6, 1e-5, 1e-3, 0.01, 0.05, 0.2, 0.5, 0.9, 1.0, 1.1, 2.0, 5.0, 20.0};
    size_t a, b, k;
    long ncase = 0, nbad = 0;
    gr_ctx_create(&ctx);
    for (k = 0; k < sizeof ns / sizeof ns[0]; k++) {
        int32_t n = ns[k];
        double L = 2.5, h = L / (n - 1);
        double *x = (double *)malloc(sizeof(double) * (size_t)n);
        for (a = 0; a < sizeof fr / sizeof fr[0]; a++) {
            double s0 = fr[a] < 1e-4 ? fr[a] * L : fr[a] * h;
            /* one-sided */
            if (s0 < L) {
                int rc = gr_vinokur(ctx, L, n, s0, 0.0, x);
                ncase++;
                if (rc != GR_OK || !check_dist(x, n, L, s0, 0.0)) {
                    nbad++;
                    gr_test_fail_d(__FILE__, __LINE__, "one-sided n, s0", n, s0, 0);
                }
            }
            for (b = 0; b < sizeof fr / sizeof fr[0]; b++) {
                double s1 = fr[b] < 1e-4 ? fr[b] * L : fr[b] * h;
                int rc;
                if (s0 + s1 > 0.98 * L)
                    continue;
                rc = gr_vinokur(ctx, L, n, s0, s1, x);
                ncase++;
                if (rc != GR_OK || !check_dist(x, n, L, s0, s1)) {
                    nbad++;
                    gr_test_fail_s(__FILE__, __LINE__, "two-sided", "ok",
                                   rc ? gr_ctx_message(ctx) : "bad distribution");
                }
            }
        }
        free(x);
    }
    GR_CHECK_EQ(nbad, 0);
    GR_CHECK(ncase > 900);
    gr_ctx_destroy(ctx);
}

/* Random requests anywhere in the feasible triangle s0 + s1 < L. */
static void test_random(void)
{
    gr_ctx *ctx;
    int k, nbad = 0;
    unsigned long seed = 12345;
    gr_ctx_create(&ctx);
    for (k = 0; k < 2000; k++) {
        int32_t n;
        double L, s0, s1, *x;
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        n = 4 + (int32_t)((seed >> 33) % 300);
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        L = 0.01 + (double)((seed >> 11) % 100000) / 1000.0;
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        /* log-uniform in [1e-6 L, L/2) */
        s0 = L * pow(10.0, -6.0 + 5.7 * (double)((seed >> 11) % 1000000) / 1e6);
        seed = seed * 6364136223846793005UL + 1442695040888963407UL;
        s1 = L * pow(10.0, -6.0 + 5.7 * (double)((seed >> 11) % 1000000) / 1e6);
        x = (double *)malloc(sizeof(double) * (size_t)n);
        if (gr_vinokur(ctx, L, n, s0, s1, x) != GR_OK || !check_dist(x, n, L, s0, s1)) {
            if (nbad++ < 5)
                gr_test_fail_s(__FILE__, __LINE__, "random two-sided", "ok",
                               gr_ctx_message(ctx));
        }
        if (gr_vinokur(ctx, L, n, s0, 0.0, x) != GR_OK || !check_dist(x, n, L, s0, 0.0)) {
            if (nbad++ < 5)
                gr_test_fail_s(__FILE__, __LINE__, "random one-sided", "ok",
                               gr_ctx_message(ctx));
        }
        free(x);
    }
    GR_CHECK_EQ(nbad, 0);
    gr_ctx_destroy(ctx);
}

/* Swapping s0 and s1 mirrors the distribution: x'(i) = L - x(n-1-i). */
static void test_mirror(void)
{
    gr_ctx *ctx;
    const double req[][3] = {{20, 0.01, 0.2}, {100, 1e-6, 0.05}, {7, 0.3, 0.05}, {1000, 1e-4, 1e-3},
                             {5, 0.45, 0.1}};
    size_t k;
    gr_ctx_create(&ctx);
    for (k = 0; k < sizeof req / sizeof req[0]; k++) {
        int32_t n = (int32_t)req[k][0], i;
        double L = 1.0, *x = (double *)malloc(sizeof(double) * (size_t)n);
        double *y = (double *)malloc(sizeof(double) * (size_t)n), err = 0.0;
        GR_CHECK_OK(ctx, gr_vinokur(ctx, L, n, req[k][1], req[k][2], x));
        GR_CHECK_OK(ctx, gr_vinokur(ctx, L, n, req[k][2], req[k][1], y));
        for (i = 0; i < n; i++)
            err = fmax(err, fabs(y[i] - (L - x[n - 1 - i])));
        GR_CHECK_NEAR(err, 0.0, 1e-9);
        /* one-sided from the far end mirrors one-sided from the start */
        GR_CHECK_OK(ctx, gr_vinokur(ctx, L, n, req[k][1], 0.0, x));
        GR_CHECK_OK(ctx, gr_vinokur(ctx, L, n, 0.0, req[k][1], y));
        err = 0.0;
        for (i = 0; i < n; i++)
            err = fmax(err, fabs(y[i] - (L - x[n - 1 - i])));
        GR_CHECK_NEAR(err, 0.0, 1e-15);
        GR_CHECK_NEAR((y[n - 1] - y[n - 2]) / req[k][1], 1.0, 1e-6);
        free(x);
        free(y);
    }
    gr_ctx_destroy(ctx);
}

/* Strong stretching: 1e-6 L at both ends, and 1e-6 against most of L. */
static void test_strong(void)
{
    gr_ctx *ctx;
    double x[64];
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 64, 1e-6, 1e-6, x));
    GR_CHECK(check_dist(x, 64, 1.0, 1e-6, 1e-6));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 64, 1e-6, 0.3, x));
    GR_CHECK(check_dist(x, 64, 1.0, 1e-6, 0.3));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 5, 1e-6, 1e-6, x));
    GR_CHECK(check_dist(x, 5, 1.0, 1e-6, 1e-6));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 4, 1e-6, 0.0, x));
    GR_CHECK(check_dist(x, 4, 1.0, 1e-6, 0.0));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 40, 1e-9, 1e-9, x));
    GR_CHECK(check_dist(x, 40, 1.0, 1e-9, 1e-9));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1000.0, 40, 1e-9, 1e-6, x));
    GR_CHECK(check_dist(x, 40, 1000.0, 1e-9, 1e-6));
    /* 1e-12 L at the far end is below the rounding of L = 1000 */
    GR_CHECK_EQ(gr_vinokur(ctx, 1000.0, 40, 1e-9, 1e-9, x), GR_EFAIL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "rounding") != NULL);
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 10, 0.45, 0.45, x));
    GR_CHECK(check_dist(x, 10, 1.0, 0.45, 0.45));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 10, 0.9, 0.0, x));
    GR_CHECK(check_dist(x, 10, 1.0, 0.9, 0.0));
    gr_ctx_destroy(ctx);
}

static void test_small_n(void)
{
    gr_ctx *ctx;
    double x[3];
    gr_ctx_create(&ctx);
    /* N = 2: only s0 = L is possible */
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 2.0, 2, 2.0, 0.0, x));
    GR_CHECK(x[0] == 0.0 && x[1] == 2.0);
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 2.0, 2, 2.0, 2.0, x));
    GR_CHECK_EQ(gr_vinokur(ctx, 2.0, 2, 1.0, 0.0, x), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "2 nodes") != NULL);
    GR_CHECK_EQ(gr_vinokur(ctx, 2.0, 2, 2.0, 0.5, x), GR_EINVAL);
    /* N = 3 two-sided: s0 + s1 = L */
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 3, 0.3, 0.7, x));
    GR_CHECK(check_dist(x, 3, 1.0, 0.3, 0.7));
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 3, 0.3, 0.3, x), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "3 nodes") != NULL);
    /* N = 3 one-sided: anything below L */
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 3, 0.1, 0.0, x));
    GR_CHECK(check_dist(x, 3, 1.0, 0.1, 0.0));
    GR_CHECK_OK(ctx, gr_vinokur(ctx, 1.0, 3, 0.9, 0.0, x));
    GR_CHECK(check_dist(x, 3, 1.0, 0.9, 0.0));
    gr_ctx_destroy(ctx);
}

static void test_impossible(void)
{
    gr_ctx *ctx;
    double x[10];
    gr_ctx_create(&ctx);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 0.6, 0.5, x), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "s0 + s1") != NULL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 0.5, 0.5, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 1.5, 0.0, x), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "larger than the length") != NULL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 1.0, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 0.0, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, -1.0, -1.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 1, 1.0, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 0, 1.0, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 0.0, 10, 0.1, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, -1.0, 10, 0.1, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, (double)NAN, 10, 0.1, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, (double)NAN, 0.0, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 0.1, (double)INFINITY, x), GR_EINVAL);
    GR_CHECK_EQ(gr_vinokur(ctx, 1.0, 10, 0.1, 0.1, NULL), GR_EINVAL);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_closed_form_slopes);
    GR_RUN(test_uniform_exact);
    GR_RUN(test_sweep);
    GR_RUN(test_random);
    GR_RUN(test_mirror);
    GR_RUN(test_strong);
    GR_RUN(test_small_n);
    GR_RUN(test_impossible);
    return gr_test_end("test_stretch");
}
