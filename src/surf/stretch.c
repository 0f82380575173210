/* stretch.c - node distributions on a segment with prescribed end spacings:
 * Vinokur's stretching functions, M. Vinokur, "On one-dimensional stretching
 * functions for finite-difference calculations", J. Comput. Phys. 50 (1983).
 *
 * With t = i/I over I = N-1 intervals and s(t) in [0,1]:
 *   two-sided: u(t) = 1/2 (1 + tanh(d (t - 1/2)) / tanh(d/2))   (B > 1)
 *              u(t) = 1/2 (1 + tan (d (t - 1/2)) / tan (d/2))   (B < 1)
 *              u(t) = t                                         (B = 1)
 *   with B = 1/sqrt(S0 S1) and sinh(d)/d = B (resp. sin(d)/d = B), then the
 *   asymmetric correction s = u / (A + (1 - A) u), A = sqrt(S1/S0), so that
 *   ds/dt = S0 at t = 0 and S1 at t = 1;
 *   one-sided: s(t) = 1 + tanh(d/2 (t - 1)) / tanh(d/2) (tan for B < 1),
 *   B = 1/S0, which has slope S0 at t = 0 and a free end at t = 1.
 *
 * Vinokur's formulas match SLOPES; a mesh wants the first and last
 * INTERVALS.  We therefore solve for the slopes that give the requested
 * intervals: Newton's method on the logarithms of the slopes (residuals are
 * log(interval / wanted)), finite-difference Jacobian, step halving.
 *
 * Every quantity is evaluated in a cancellation-free form: 1 + tanh(a) /
 * tanh(b) = sinh(a + b) / (cosh(a) sinh(b)), and 1 - s is computed from the
 * symmetry u(1 - t) = 1 - u(t), so that the intervals at both ends keep their
 * relative accuracy even for spacings of 1e-12 of the length (the nodes near
 * the far end are placed as L - L (1 - s)). */
#include "surf/stretch.h"

#include <math.h>
#include "core/ctx.h"

enum { STRETCH_LINEAR = 0, STRETCH_SINH = 1, STRETCH_SIN = 2 };

typedef struct stretch_fn {
    int two;    /* two-sided? */
    int kind;   /* STRETCH_* */
    double d;   /* Vinokur's delta */
    double A;   /* asymmetry, two-sided only */
} stretch_fn;

#define STRETCH_PI 3.14159265358979323846

/* log(sinh(d)/d) without overflow. */
static double stretch_log_sinhc(double d)
{
    if (d < 1e-4)
        return log1p(d * d / 6.0 * (1.0 + d * d / 20.0));
    if (d < 20.0)
        return log(sinh(d) / d);
    return d + log1p(-exp(-2.0 * d)) - log(2.0 * d);
}

static double stretch_sinc(double d)
{
    return d < 1e-4 ? 1.0 - d * d / 6.0 * (1.0 - d * d / 20.0) : sin(d) / d;
}

/* d with sinh(d)/d = B (log_b = log B > 0) or sin(d)/d = B (log_b < 0),
 * by bisection, which cannot fail and costs ~100 evaluations. */
static double stretch_delta(double log_b, int *kind)
{
    double lo = 0.0, hi;
    int it;
    if (log_b == 0.0) {
        *kind = STRETCH_LINEAR;
        return 0.0;
    }
    if (log_b > 0.0) {
        *kind = STRETCH_SINH;
        if (log_b > 690.0)
            log_b = 690.0; /* keeps sinh(d) finite; spacings below 1e-290 */
        hi = 1.0;
        while (stretch_log_sinhc(hi) < log_b)
            hi *= 2.0;
        for (it = 0; it < 200; it++) {
            double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi)
                break;
            if (stretch_log_sinhc(mid) < log_b)
                lo = mid;
            else
                hi = mid;
        }
    } else {
        double b = exp(log_b);
        *kind = STRETCH_SIN;
        hi = STRETCH_PI;
        for (it = 0; it < 200; it++) {
            double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi)
                break;
            if (stretch_sinc(mid) > b)
                lo = mid;
            else
                hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

/* Symmetric two-sided u(t); u(t) + u(1-t) = 1. */
static double stretch_u(int kind, double d, double t)
{
    if (kind == STRETCH_SINH)
        return sinh(d * t) / (2.0 * cosh(d * (t - 0.5)) * sinh(0.5 * d));
    if (kind == STRETCH_SIN)
        return sin(d * t) / (2.0 * cos(d * (t - 0.5)) * sin(0.5 * d));
    return t;
}

/* Set up from the logarithms of the end slopes (ds/dt). */
static void stretch_setup(stretch_fn *f, int two, double lS0, double lS1)
{
    f->two = two;
    if (two) {
        f->d = stretch_delta(-0.5 * (lS0 + lS1), &f->kind);
        f->A = exp(0.5 * (lS1 - lS0));
    } else {
        f->d = stretch_delta(-lS0, &f->kind);
        f->A = 1.0;
    }
}

/* s(t) and 1 - s(t) at t = i/nint. */
static void stretch_eval(const stretch_fn *f, int32_t i, int32_t nint, double *lo, double *hi)
{
    double t = (double)i / (double)nint, tc = (double)(nint - i) / (double)nint;
    if (f->two) {
        double u = stretch_u(f->kind, f->d, t), w = stretch_u(f->kind, f->d, tc);
        double den = f->A * w + u;
        *lo = u / den;
        *hi = f->A * w / den;
    } else {
        double c = 0.5 * f->d;
        if (f->kind == STRETCH_SINH) {
            *lo = sinh(c * t) / (cosh(c * tc) * sinh(c));
            *hi = tanh(c * tc) / tanh(c);
        } else if (f->kind == STRETCH_SIN) {
            *lo = sin(c * t) / (cos(c * tc) * sin(c));
            *hi = tan(c * tc) / tan(c);
        } else {
            *lo = t;
            *hi = tc;
        }
    }
}

void gr_vinokur_two_sided(double S0, double S1, int32_t nint, double *lo, double *hi)
{
    stretch_fn f;
    int32_t i;
    stretch_setup(&f, 1, log(S0), log(S1));
    for (i = 0; i <= nint; i++) {
        double a, b;
        stretch_eval(&f, i, nint, &a, &b);
        if (lo)
            lo[i] = a;
        if (hi)
            hi[i] = b;
    }
}

void gr_vinokur_one_sided(double S0, int32_t nint, double *lo, double *hi)
{
    stretch_fn f;
    int32_t i;
    stretch_setup(&f, 0, log(S0), 0.0);
    for (i = 0; i <= nint; i++) {
        double a, b;
        stretch_eval(&f, i, nint, &a, &b);
        if (lo)
            lo[i] = a;
        if (hi)
            hi[i] = b;
    }
}

/* Residuals log(first/a0), log(last/a1) for slopes exp(p[0]), exp(p[1]). */
static void stretch_resid(int two, const double p[2], int32_t nint, double a0, double a1,
                          double r[2])
{
    stretch_fn f;
    double lo, hi, dummy;
    stretch_setup(&f, two, p[0], p[1]);
    stretch_eval(&f, 1, nint, &lo, &dummy);
    r[0] = lo > 0.0 ? log(lo / a0) : 1e300;
    if (two) {
        stretch_eval(&f, nint - 1, nint, &dummy, &hi);
        r[1] = hi > 0.0 ? log(hi / a1) : 1e300;
    } else {
        r[1] = 0.0;
    }
}

static double stretch_norm(const double r[2])
{
    return fabs(r[0]) > fabs(r[1]) ? fabs(r[0]) : fabs(r[1]);
}

/* Newton on the log slopes; returns the final residual norm. */
static double stretch_match(int two, int32_t nint, double a0, double a1, double p[2])
{
    double r[2], nr;
    int it;
    p[0] = log((double)nint * a0);
    p[1] = two ? log((double)nint * a1) : 0.0;
    stretch_resid(two, p, nint, a0, a1, r);
    nr = stretch_norm(r);
    for (it = 0; it < 200 && nr > 1e-13; it++) {
        const double h = 1e-7;
        double J[4], q[2], rq[2], step[2], det, lam;
        int k, j;
        for (j = 0; j < (two ? 2 : 1); j++) {
            q[0] = p[0];
            q[1] = p[1];
            q[j] += h;
            stretch_resid(two, q, nint, a0, a1, rq);
            J[0 + j] = (rq[0] - r[0]) / h;
            J[2 + j] = (rq[1] - r[1]) / h;
        }
        if (two) {
            det = J[0] * J[3] - J[1] * J[2];
            if (fabs(det) > 1e-12) {
                step[0] = -(J[3] * r[0] - J[1] * r[1]) / det;
                step[1] = -(-J[2] * r[0] + J[0] * r[1]) / det;
            } else { /* fixed-point step: intervals scale like slopes */
                step[0] = -r[0];
                step[1] = -r[1];
            }
        } else {
            step[0] = fabs(J[0]) > 1e-12 ? -r[0] / J[0] : -r[0];
            step[1] = 0.0;
        }
        /* at most a factor e^2 per step on a slope, then halve until better */
        for (k = 0; k < 2; k++)
            if (fabs(step[k]) > 2.0)
                step[k] = step[k] > 0 ? 2.0 : -2.0;
        for (lam = 1.0, k = 0; k < 60; k++, lam *= 0.5) {
            double nq;
            q[0] = p[0] + lam * step[0];
            q[1] = p[1] + lam * step[1];
            stretch_resid(two, q, nint, a0, a1, rq);
            nq = stretch_norm(rq);
            if (nq < nr) {
                p[0] = q[0];
                p[1] = q[1];
                r[0] = rq[0];
                r[1] = rq[1];
                nr = nq;
                break;
            }
        }
        if (k == 60)
            break; /* no descent: at the accuracy floor */
    }
    return nr;
}

int gr_vinokur(gr_ctx *ctx, double length, int32_t n, double s0, double s1, double *x)
{
    const double tol = 1e-6;
    int32_t nint, i;
    int have0 = s0 > 0.0, have1 = s1 > 0.0, mirror = 0;
    double L = length, a0, a1, p[2], res;
    stretch_fn f;

    if (!x)
        return gr_error(ctx, GR_EINVAL, "vinokur: output array is NULL");
    if (!(isfinite(L) && L > 0.0))
        return gr_error(ctx, GR_EINVAL, "vinokur: length %g must be positive and finite", L);
    if (n < 2)
        return gr_error(ctx, GR_EINVAL, "vinokur: %d nodes: at least 2 are needed", (int)n);
    if (!isfinite(s0) || !isfinite(s1) || isnan(s0) || isnan(s1))
        return gr_error(ctx, GR_EINVAL, "vinokur: spacings must be finite numbers");
    if (!have0 && !have1)
        return gr_error(ctx, GR_EINVAL, "vinokur: no end spacing given (s0 and s1 <= 0)");
    if ((have0 && s0 > L * (1.0 + tol)) || (have1 && s1 > L * (1.0 + tol)))
        return gr_error(ctx, GR_EINVAL, "vinokur: spacing %g is larger than the length %g",
                        have0 && s0 > L * (1.0 + tol) ? s0 : s1, L);
    nint = n - 1;
    if (!have0) { /* only the end spacing: mirror the one-sided form */
        s0 = s1;
        s1 = 0.0;
        have0 = 1;
        have1 = 0;
        mirror = 1;
    }
    a0 = s0 / L;
    a1 = have1 ? s1 / L : 0.0;

    if (nint == 1) {
        if (fabs(a0 - 1.0) > tol || (have1 && fabs(a1 - 1.0) > tol))
            return gr_error(ctx, GR_EINVAL,
                            "vinokur: 2 nodes make one interval of length %g, so the end "
                            "spacing must equal the length; got %g (use more nodes)",
                            L, fabs(a0 - 1.0) > tol ? s0 : s1);
        x[0] = 0.0;
        x[1] = L;
        return GR_OK;
    }
    if (have1 && nint == 2) {
        /* one free node: both intervals are fixed by it */
        if (fabs(a0 + a1 - 1.0) > tol)
            return gr_error(ctx, GR_EINVAL,
                            "vinokur: 3 nodes make two intervals, so s0 + s1 must equal "
                            "the length %g; got %g + %g (use more nodes or one spacing)",
                            L, s0, s1);
        x[0] = 0.0;
        x[1] = L * a0 / (a0 + a1);
        x[2] = L;
        return GR_OK;
    }
    if (have1 && a0 + a1 >= 1.0)
        return gr_error(ctx, GR_EINVAL,
                        "vinokur: s0 + s1 = %g leaves no room for the %d inner intervals "
                        "of a segment of length %g",
                        s0 + s1, (int)nint - 2, L);
    if (!have1 && a0 >= 1.0)
        return gr_error(ctx, GR_EINVAL,
                        "vinokur: first spacing %g equals the length %g but %d intervals "
                        "are asked for",
                        s0, L, (int)nint);

    /* the uniform request is answered exactly */
    if (fabs(a0 * nint - 1.0) <= 1e-14 && (!have1 || fabs(a1 * nint - 1.0) <= 1e-14)) {
        for (i = 0; i <= nint; i++)
            x[i] = L * ((double)i / (double)nint);
        x[nint] = L;
        return GR_OK;
    }

    res = stretch_match(have1, nint, a0, a1, p);
    stretch_setup(&f, have1, p[0], p[1]);
    for (i = 0; i <= nint; i++) {
        double lo, hi;
        stretch_eval(&f, i, nint, &lo, &hi);
        x[i] = 2 * i <= nint ? L * lo : L - L * hi;
    }
    x[0] = 0.0;
    x[nint] = L;
    if (mirror)
        for (i = 0; i <= nint / 2; i++) {
            double a = x[i], b = x[nint - i];
            x[i] = L - b;
            x[nint - i] = L - a;
        }
    for (i = 1; i <= nint; i++)
        if (!(x[i] > x[i - 1]))
            return gr_error(ctx, GR_EFAIL,
                            "vinokur: nodes %d and %d coincide: spacings %g, %g are too "
                            "extreme for %d nodes on length %g",
                            (int)i - 1, (int)i, s0, have1 ? s1 : 0.0, (int)n, L);
    {
        double e0 = mirror ? (x[nint] - x[nint - 1]) : (x[1] - x[0]);
        double e1 = x[nint] - x[nint - 1];
        double r0 = fabs(e0 - s0) / s0, r1 = have1 ? fabs(e1 - s1) / s1 : 0.0;
        double ulp = nextafter(L, 2.0 * L) - L;
        if (r0 > tol || r1 > tol)
            return gr_error(ctx, GR_EFAIL,
                            "vinokur: cannot meet spacings %g, %g with %d nodes on length "
                            "%g (got %g, %g; residual %.3g)%s",
                            s0, have1 ? s1 : 0.0, (int)n, L, e0, have1 ? e1 : 0.0, res,
                            r1 > tol && ulp > 0.1 * tol * s1
                                ? ": the far-end interval is below the double rounding of "
                                  "the length"
                                : "");
    }
    return GR_OK;
}
