/* predicates.c - exact-sign geometric predicates orient2d, orient3d,
 * incircle and insphere (Shewchuk's sign conventions, see graft.h).
 *
 * Method: J. R. Shewchuk, "Adaptive Precision Floating-Point Arithmetic and
 * Fast Robust Geometric Predicates", Discrete Comput. Geom. 18 (1997).
 * Each predicate is evaluated in stages, stopping as soon as the sign is
 * certain:
 *   A  plain double determinant of the differences, accepted when its
 *      magnitude exceeds an a-priori error bound times the permanent;
 *   B  the determinant of the rounded differences computed exactly as an
 *      expansion (exact outright when no difference was rounded);
 *   C  (orient2d, orient3d) B plus the first-order terms of the difference
 *      round-off, with its own error bound;
 *   D  the exact determinant of the lifted matrix of the raw coordinates,
 *      as a nonoverlapping expansion whose largest component has the sign.
 * Expansions are arrays of doubles in increasing magnitude with zeros
 * removed; two-sum and Dekker's two-product (or fma when the target has a
 * fast one) keep every step exact.  The error-bound constants are compile
 * time constants (eps = 2^-53), so there is no init call and no state.
 *
 * Domain: stage A is right for every finite input (its bound has an
 * absolute slack for underflow; overflow gives inf or NaN and fails the
 * test).  The later stages are exact when the nonzero coordinate
 * magnitudes lie in [2^-140, 2^190] (insphere; wider for the others, see
 * pred_dom_*).  Inputs outside are scaled by a power of two (exact, the
 * sign is unchanged) when that brings them in, i.e. whenever the largest
 * and smallest nonzero magnitudes are within 2^330 (insphere), 2^430
 * (incircle), 2^570 (orient3d) or 2^880 (orient2d) of each other.  Only
 * inputs spread wider than that (say 1e-100 next to 1 for insphere), or
 * not finite, get a best-effort answer.  The exact insphere stage keeps
 * about 100 KB of expansions on the stack.  Requires IEEE double
 * arithmetic without extended precision (FLT_EVAL_METHOD 0) and without
 * fp contraction. */
#include <float.h>
#include <math.h>
#include <string.h>
#include "graft.h"

#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD > 0
#error "predicates.c needs double evaluation (e.g. -msse2 -mfpmath=sse)"
#endif
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF /* gcc ignores it; the Makefile passes -ffp-contract=off */
#endif
#ifdef __FAST_MATH__
#error "predicates.c must not be compiled with -ffast-math"
#endif

#define PRED_EPS (1.0 / 9007199254740992.0) /* 2^-53, half an ulp of 1 */
#define PRED_SPLIT 134217729.0               /* 2^27 + 1 (Dekker split) */

/* Error bounds (section 4 of the paper).  Stage A uses Shewchuk's
 * constants, which match the evaluation order below.  Stages B and C use
 * the same first-order terms with a larger second-order margin, because
 * the estimate of an expansion (pred_value) is only known to be within
 * 2 eps of its value, and the permanent is itself rounded.  Every constant
 * is exact in double. */
static const double pred_res_err = (4.0 + 32.0 * PRED_EPS) * PRED_EPS;
static const double pred_o2_a = (3.0 + 16.0 * PRED_EPS) * PRED_EPS;
static const double pred_o2_b = (2.0 + 64.0 * PRED_EPS) * PRED_EPS;
static const double pred_o2_c = (10.0 + 128.0 * PRED_EPS) * PRED_EPS * PRED_EPS;
static const double pred_o3_a = (7.0 + 56.0 * PRED_EPS) * PRED_EPS;
static const double pred_o3_b = (3.0 + 96.0 * PRED_EPS) * PRED_EPS;
static const double pred_o3_c = (28.0 + 512.0 * PRED_EPS) * PRED_EPS * PRED_EPS;
/* gr_orient3d's first test, |det| > pred_o3_w * perm + PRED_O3_SLACK: the
 * underflow slack of stage A, pred_o3_a * (|adz| + |bdz| + |cdz| + 2) *
 * PRED_TINY, is at most pred_o3_a * 2^9 for finite differences (each below
 * 2^1025), so twice that covers it with the roundings of both sums; the
 * larger factor covers the rounding of the product.  It decides at once
 * every determinant above about 8e-13; smaller ones take stage A as is. */
static const double pred_o3_w = (7.0 + 128.0 * PRED_EPS) * PRED_EPS;
#define PRED_O3_SLACK (0x1p10 * ((7.0 + 56.0 * PRED_EPS) * PRED_EPS))
static const double pred_ic_a = (10.0 + 96.0 * PRED_EPS) * PRED_EPS;
static const double pred_ic_b = (4.0 + 128.0 * PRED_EPS) * PRED_EPS;
static const double pred_is_a = (16.0 + 224.0 * PRED_EPS) * PRED_EPS;
static const double pred_is_b = (5.0 + 192.0 * PRED_EPS) * PRED_EPS;

/* Slack added to the permanent of each stage-A bound so that the filter
 * also holds when products underflow (each loses at most 2^-1075 beyond
 * the relative error): times any A constant it is at least 2^-1070 per
 * unit of the factors multiplying an underflowed product.  It is a normal
 * number, so the fast path never computes with subnormals (slow on many
 * processors).  With it stage A is right for every finite input. */
#define PRED_TINY 0x1p-1018

/* Domain, by degree - 2 of the determinant in the differences: nonzero
 * coordinate magnitudes in [lo, hi] keep every product of the expansion
 * arithmetic clear of underflow and overflow (all values are multiples of
 * the ulp of the smallest coordinate) and every error bound normal. */
static const double pred_dom_lo[4] = {0x1p-400, 0x1p-250, 0x1p-190, 0x1p-140};
static const double pred_dom_hi[4] = {0x1p480, 0x1p320, 0x1p240, 0x1p190};
static const int pred_dom_elo[4] = {-400, -250, -190, -140};
static const int pred_dom_ehi[4] = {480, 320, 240, 190};

/* 0 when the n coordinates v are in the domain of degree deg; 1 when they
 * are once scaled by 2^*k (exact); -1 when no power of two helps (spread
 * too wide, or not finite). */
static int pred_domain(const double *v, int n, int deg, int *k)
{
    double mx = 0.0, mn = HUGE_VAL;
    int i, emx, emn, kmin, kmax;
    for (i = 0; i < n; i++) {
        double x = fabs(v[i]);
        if (!(x <= DBL_MAX))
            return -1;
        if (x > mx)
            mx = x;
        if (x != 0.0 && x < mn)
            mn = x;
    }
    if (mx == 0.0 || (mn >= pred_dom_lo[deg - 2] && mx <= pred_dom_hi[deg - 2]))
        return 0;
    (void)frexp(mx, &emx); /* mx < 2^emx, mn >= 2^(emn - 1) */
    (void)frexp(mn, &emn);
    kmin = pred_dom_elo[deg - 2] - (emn - 1);
    kmax = pred_dom_ehi[deg - 2] - emx;
    if (kmin > kmax)
        return -1;
    *k = kmin + (kmax - kmin) / 2;
    return 1;
}

/* The slow paths stay out of line so that the fast path keeps a small
 * frame (no register saves, no large stack arrays). */
#if defined(__GNUC__) || defined(__clang__)
#define PRED_NOINLINE __attribute__((noinline))
#else
#define PRED_NOINLINE
#endif

/* Undo a scaling of the inputs by 2^k on a determinant of degree deg,
 * keeping the sign even if the magnitude underflows. */
static double pred_unscale(double r, int k, int deg)
{
    double u = ldexp(r, -k * deg);
    if (u == 0.0 && r != 0.0)
        u = r > 0.0 ? 0x1p-1074 : -0x1p-1074;
    return u;
}

/* ---- error-free transformations ---- */

/* x + y == a + b exactly, x = fl(a + b). */
static void pred_two_sum(double a, double b, double *x, double *y)
{
    double s = a + b;
    double bv = s - a;
    double av = s - bv;
    *y = (a - av) + (b - bv);
    *x = s;
}

/* Round-off of d = fl(a - b): a - b == d + tail exactly. */
static double pred_diff_tail(double a, double b, double d)
{
    double bv = a - d;
    double av = d + bv;
    return (a - av) + (bv - b);
}

/* x + y == a * b exactly, x = fl(a * b). */
static void pred_two_prod(double a, double b, double *x, double *y)
{
    double p = a * b;
#ifdef FP_FAST_FMA
    *y = fma(a, b, -p);
#else
    double c, ah, al, bh, bl, err;
    c = PRED_SPLIT * a;
    ah = c - (c - a);
    al = a - ah;
    c = PRED_SPLIT * b;
    bh = c - (c - b);
    bl = b - bh;
    err = p - ah * bh;
    err -= al * bh;
    err -= ah * bl;
    *y = al * bl - err;
#endif
    *x = p;
}

/* ---- expansion arithmetic (zero-eliminating, increasing magnitude) ---- */

/* h = e + f (merge by magnitude, then a chain of two-sums).  h has room for
 * en + fn components and aliases neither input. */
static int pred_sum(int en, const double *e, int fn, const double *f, double *h)
{
    int i = 0, j = 0, k = 0;
    double q, g, s, t;
    if (en + fn == 0) {
        h[0] = 0.0;
        return 1;
    }
    if (j >= fn || (i < en && fabs(e[i]) < fabs(f[j])))
        q = e[i++];
    else
        q = f[j++];
    while (i < en || j < fn) {
        if (j >= fn || (i < en && fabs(e[i]) < fabs(f[j])))
            g = e[i++];
        else
            g = f[j++];
        pred_two_sum(q, g, &s, &t);
        if (t != 0.0)
            h[k++] = t;
        q = s;
    }
    if (q != 0.0 || k == 0)
        h[k++] = q;
    return k;
}

/* h = e * b; h has room for 2 * en components. */
static int pred_scale(int en, const double *e, double b, double *h)
{
    int i, k = 0;
    double q, hi, lo, s, t;
    pred_two_prod(e[0], b, &q, &lo);
    if (lo != 0.0)
        h[k++] = lo;
    for (i = 1; i < en; i++) {
        pred_two_prod(e[i], b, &hi, &lo);
        pred_two_sum(q, lo, &s, &t);
        if (t != 0.0)
            h[k++] = t;
        pred_two_sum(hi, s, &q, &t);
        if (t != 0.0)
            h[k++] = t;
    }
    if (q != 0.0 || k == 0)
        h[k++] = q;
    return k;
}

/* h = e * f, scaling the longer e by each component of f.  h has room for
 * 2 * en * fn, tmp for 2 * en + 2 * en * fn. */
static int pred_mul(int en, const double *e, int fn, const double *f, double *h,
                    double *tmp)
{
    int j, n, m;
    double *part = tmp, *acc = tmp + 2 * en;
    n = pred_scale(en, e, f[0], h);
    for (j = 1; j < fn; j++) {
        m = pred_scale(en, e, f[j], part);
        n = pred_sum(n, h, m, part, acc);
        memcpy(h, acc, (size_t)n * sizeof *h);
    }
    return n;
}

/* A double with the exact sign of the expansion h and within 2 eps of its
 * value: the largest component after compression (Shewchuk's Compress,
 * top-down then bottom-up renormalisation).  h is overwritten. */
static double pred_value(int n, double *h)
{
    int i, b = n - 1;
    double q = h[n - 1], s, t;
    for (i = n - 2; i >= 0; i--) {
        pred_two_sum(q, h[i], &s, &t);
        if (t != 0.0) {
            h[b--] = s; /* b > i: h[0..i] is still unread */
            q = t;
        } else {
            q = s;
        }
    }
    h[b] = q;
    for (i = b + 1; i < n; i++) {
        pred_two_sum(h[i], q, &s, &t);
        q = s;
    }
    return q == 0.0 ? 0.0 : q;
}

/* ---- exact minors ---- */

/* h = px * qy - qx * py (4 components). */
static int pred_minor2(double px, double py, double qx, double qy, double *h)
{
    double e[2], f[2];
    pred_two_prod(px, qy, &e[1], &e[0]);
    pred_two_prod(qx, py, &f[1], &f[0]);
    f[0] = -f[0];
    f[1] = -f[1];
    return pred_sum(2, e, 2, f, h);
}

/* h = x^2 + y^2 (+ z^2 when dim 3): up to 2 * dim components. */
static int pred_lift(const double *p, int dim, double *h)
{
    double s[2], acc[6];
    int n, k;
    pred_two_prod(p[0], p[0], &h[1], &h[0]);
    n = 2;
    for (k = 1; k < dim; k++) {
        pred_two_prod(p[k], p[k], &s[1], &s[0]);
        n = pred_sum(n, h, 2, s, acc);
        memcpy(h, acc, (size_t)n * sizeof *h);
    }
    return n;
}

/* 3x3 determinant of rows (p, q, r) with columns x, y, z (24 components);
 * m[] holds the xy minors m_pq, m_pr, m_qr. */
static int pred_det3_xyz(double pz, double qz, double rz, const double *m_pq, int n_pq,
                         const double *m_pr, int n_pr, const double *m_qr, int n_qr,
                         double *h)
{
    double a[8], b[8], c[8], ab[16];
    int na, nb, nc, nab;
    /* pz m_qr - qz m_pr + rz m_pq */
    na = pred_scale(n_qr, m_qr, pz, a);
    nb = pred_scale(n_pr, m_pr, -qz, b);
    nc = pred_scale(n_pq, m_pq, rz, c);
    nab = pred_sum(na, a, nb, b, ab);
    return pred_sum(nab, ab, nc, c, h);
}

/* Exact xy minors of all pairs among up to 5 points, indexed by pred_pair. */
typedef struct {
    double m[10][4];
    int n[10];
} pred_minors;

static int pred_pair(int i, int j) /* i < j < 5 */
{
    static const int base[4] = {0, 4, 7, 9};
    return base[i] + (j - i - 1);
}

static void pred_minors_all(const double *const *p, int np, pred_minors *mm)
{
    int i, j;
    for (i = 0; i < np; i++)
        for (j = i + 1; j < np; j++) {
            int k = pred_pair(i, j);
            mm->n[k] = pred_minor2(p[i][0], p[i][1], p[j][0], p[j][1], mm->m[k]);
        }
}

/* det3 [x y 1] of points i < j < k: m_ij + m_jk - m_ik (12 components). */
static int pred_det3_xy1(const pred_minors *mm, int i, int j, int k, double *h)
{
    double t[8], neg[4];
    int nt, a = pred_pair(i, j), b = pred_pair(j, k), c = pred_pair(i, k), l;
    nt = pred_sum(mm->n[a], mm->m[a], mm->n[b], mm->m[b], t);
    for (l = 0; l < mm->n[c]; l++)
        neg[l] = -mm->m[c][l];
    return pred_sum(nt, t, mm->n[c], neg, h);
}

/* det4 [x y z 1] of points (i0 < i1 < i2 < i3) (96 components):
 * + z0 T(1,2,3) - z1 T(0,2,3) + z2 T(0,1,3) - z3 T(0,1,2). */
static int pred_det4_xyz1(const double *const *p, const pred_minors *mm, const int *ix,
                          double *h)
{
    double t[12], s[4][24], u[48], v[48];
    int ns[4], nt, nu, nv, r;
    for (r = 0; r < 4; r++) {
        int o[3], k = 0, l;
        for (l = 0; l < 4; l++)
            if (l != r)
                o[k++] = ix[l];
        nt = pred_det3_xy1(mm, o[0], o[1], o[2], t);
        ns[r] = pred_scale(nt, t, (r & 1) ? -p[ix[r]][2] : p[ix[r]][2], s[r]);
    }
    nu = pred_sum(ns[0], s[0], ns[1], s[1], u);
    nv = pred_sum(ns[2], s[2], ns[3], s[3], v);
    return pred_sum(nu, u, nv, v, h);
}

/* ---- orient2d ---- */

static double pred_orient2d_exact(const double *a, const double *b, const double *c)
{
    const double *p[3];
    pred_minors mm;
    double h[12];
    int n;
    p[0] = a;
    p[1] = b;
    p[2] = c;
    pred_minors_all(p, 3, &mm);
    n = pred_det3_xy1(&mm, 0, 1, 2, h);
    return pred_value(n, h);
}

static double pred_orient2d_adapt(const double *a, const double *b, const double *c,
                                  double detsum)
{
    double acx = a[0] - c[0], bcx = b[0] - c[0];
    double acy = a[1] - c[1], bcy = b[1] - c[1];
    double acxt, bcxt, acyt, bcyt, det, bound, h[4];
    int n;
    n = pred_minor2(acx, acy, bcx, bcy, h);
    det = pred_value(n, h);
    bound = pred_o2_b * detsum;
    if (fabs(det) >= bound)
        return det;
    acxt = pred_diff_tail(a[0], c[0], acx);
    bcxt = pred_diff_tail(b[0], c[0], bcx);
    acyt = pred_diff_tail(a[1], c[1], acy);
    bcyt = pred_diff_tail(b[1], c[1], bcy);
    if (acxt == 0.0 && bcxt == 0.0 && acyt == 0.0 && bcyt == 0.0)
        return det;
    bound = pred_o2_c * detsum + pred_res_err * fabs(det);
    det += (acx * bcyt + bcy * acxt) - (acy * bcxt + bcx * acyt);
    if (fabs(det) >= bound)
        return det;
    return pred_orient2d_exact(a, b, c);
}

PRED_NOINLINE static double pred_orient2d_slow(const double *a, const double *b, const double *c,
                                 double detsum)
{
    double v[6], w[6];
    int i, k;
    memcpy(v, a, 2 * sizeof *v);
    memcpy(v + 2, b, 2 * sizeof *v);
    memcpy(v + 4, c, 2 * sizeof *v);
    if (pred_domain(v, 6, 2, &k) == 1) {
        for (i = 0; i < 6; i++)
            w[i] = ldexp(v[i], k);
        if (pred_domain(w, 6, 2, &i) == 0)
            return pred_unscale(gr_orient2d(w, w + 2, w + 4), k, 2);
    }
    return pred_orient2d_adapt(a, b, c, detsum);
}

double gr_orient2d(const double a[2], const double b[2], const double c[2])
{
    double l = (a[0] - c[0]) * (b[1] - c[1]);
    double r = (a[1] - c[1]) * (b[0] - c[0]);
    double det = l - r;
    double detsum = fabs(l) + fabs(r);
    double bound = pred_o2_a * (detsum + 2.0 * PRED_TINY);
    if (fabs(det) > bound) /* one predictable branch, not one per sign */
        return det;
    return pred_orient2d_slow(a, b, c, detsum);
}

/* ---- orient3d ---- */

static double pred_orient3d_exact(const double *a, const double *b, const double *c,
                                  const double *d)
{
    const double *p[4];
    static const int ix[4] = {0, 1, 2, 3};
    pred_minors mm;
    double h[96];
    int n;
    p[0] = a;
    p[1] = b;
    p[2] = c;
    p[3] = d;
    pred_minors_all(p, 4, &mm);
    n = pred_det4_xyz1(p, &mm, ix, h);
    return pred_value(n, h);
}

static double pred_orient3d_adapt(const double *a, const double *b, const double *c,
                                  const double *d, double perm)
{
    double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
    double adxt, bdxt, cdxt, adyt, bdyt, cdyt, adzt, bdzt, cdzt;
    double m_ab[4], m_ac[4], m_bc[4], h[24], det, bound;
    int n_ab, n_ac, n_bc, n;
    /* rows (ad, bd, cd): adz m(bd,cd) - bdz m(ad,cd) + cdz m(ad,bd) */
    n_ab = pred_minor2(adx, ady, bdx, bdy, m_ab);
    n_ac = pred_minor2(adx, ady, cdx, cdy, m_ac);
    n_bc = pred_minor2(bdx, bdy, cdx, cdy, m_bc);
    n = pred_det3_xyz(adz, bdz, cdz, m_ab, n_ab, m_ac, n_ac, m_bc, n_bc, h);
    det = pred_value(n, h);
    bound = pred_o3_b * perm;
    if (fabs(det) >= bound)
        return det;
    adxt = pred_diff_tail(a[0], d[0], adx);
    bdxt = pred_diff_tail(b[0], d[0], bdx);
    cdxt = pred_diff_tail(c[0], d[0], cdx);
    adyt = pred_diff_tail(a[1], d[1], ady);
    bdyt = pred_diff_tail(b[1], d[1], bdy);
    cdyt = pred_diff_tail(c[1], d[1], cdy);
    adzt = pred_diff_tail(a[2], d[2], adz);
    bdzt = pred_diff_tail(b[2], d[2], bdz);
    cdzt = pred_diff_tail(c[2], d[2], cdz);
    if (adxt == 0.0 && bdxt == 0.0 && cdxt == 0.0 && adyt == 0.0 && bdyt == 0.0 &&
        cdyt == 0.0 && adzt == 0.0 && bdzt == 0.0 && cdzt == 0.0)
        return det;
    bound = pred_o3_c * perm + pred_res_err * fabs(det);
    det += (adz * ((bdx * cdyt + cdy * bdxt) - (bdy * cdxt + cdx * bdyt)) +
            adzt * (bdx * cdy - bdy * cdx)) +
           (bdz * ((cdx * adyt + ady * cdxt) - (cdy * adxt + adx * cdyt)) +
            bdzt * (cdx * ady - cdy * adx)) +
           (cdz * ((adx * bdyt + bdy * adxt) - (ady * bdxt + bdx * adyt)) +
            cdzt * (adx * bdy - ady * bdx));
    if (fabs(det) >= bound)
        return det;
    return pred_orient3d_exact(a, b, c, d);
}

/* Is orient3d(a, b, c, d) exactly 0 by its structure: the three
 * differences to d equal to 0 along one axis (the four points in one
 * axis-aligned plane: a plate, a box face, a symmetry plane), or a point
 * equal to d?  A zero column or row of the determinant.  Only for finite
 * products (perm): an infinite coordinate is left to the general path. */
static int pred_o3_zero(const double *a, const double *b, const double *c, const double *d,
                        double perm)
{
    int j;
    if (!(perm <= DBL_MAX))
        return 0;
    for (j = 0; j < 3; j++)
        if (a[j] == d[j] && b[j] == d[j] && c[j] == d[j])
            return 1;
    return (a[0] == d[0] && a[1] == d[1] && a[2] == d[2]) ||
           (b[0] == d[0] && b[1] == d[1] && b[2] == d[2]) ||
           (c[0] == d[0] && c[1] == d[1] && c[2] == d[2]);
}

PRED_NOINLINE static double pred_orient3d_slow(const double *a, const double *b, const double *c,
                                 const double *d, double perm)
{
    double v[12], w[12];
    int i, k;
    if (pred_o3_zero(a, b, c, d, perm))
        return 0.0;
    memcpy(v, a, 3 * sizeof *v);
    memcpy(v + 3, b, 3 * sizeof *v);
    memcpy(v + 6, c, 3 * sizeof *v);
    memcpy(v + 9, d, 3 * sizeof *v);
    if (pred_domain(v, 12, 3, &k) == 1) {
        for (i = 0; i < 12; i++)
            w[i] = ldexp(v[i], k);
        if (pred_domain(w, 12, 3, &i) == 0)
            return pred_unscale(gr_orient3d(w, w + 3, w + 6, w + 9), k, 3);
    }
    return pred_orient3d_adapt(a, b, c, d, perm);
}

double gr_orient3d(const double a[3], const double b[3], const double c[3],
                   const double d[3])
{
    double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
    double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    double cdxady = cdx * ady, adxcdy = adx * cdy;
    double adxbdy = adx * bdy, bdxady = bdx * ady;
    double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) +
                 cdz * (adxbdy - bdxady);
    double perm = (fabs(bdxcdy) + fabs(cdxbdy)) * fabs(adz) +
                  (fabs(cdxady) + fabs(adxcdy)) * fabs(bdz) +
                  (fabs(adxbdy) + fabs(bdxady)) * fabs(cdz);
    double bound;
    if (fabs(det) > pred_o3_w * perm + PRED_O3_SLACK) /* one predictable branch */
        return det;
    bound = pred_o3_a * (perm + (fabs(adz) + fabs(bdz) + fabs(cdz) + 2.0) * PRED_TINY);
    if (fabs(det) > bound)
        return det;
    return pred_orient3d_slow(a, b, c, d, perm);
}

/* ---- incircle ---- */

static double pred_incircle_exact(const double *a, const double *b, const double *c,
                                  const double *d)
{
    const double *p[4];
    pred_minors mm;
    double t[12], w[4], tw[96], tmp[24 + 96], acc[2][384];
    int nt, nw, ntw, n = 0, r, cur = 0;
    p[0] = a;
    p[1] = b;
    p[2] = c;
    p[3] = d;
    pred_minors_all(p, 4, &mm);
    /* det4 [x y w 1] = + w0 T(1,2,3) - w1 T(0,2,3) + w2 T(0,1,3) - w3 T(0,1,2) */
    for (r = 0; r < 4; r++) {
        int o[3], k = 0, l;
        for (l = 0; l < 4; l++)
            if (l != r)
                o[k++] = l;
        nt = pred_det3_xy1(&mm, o[0], o[1], o[2], t);
        if (r & 1)
            for (l = 0; l < nt; l++)
                t[l] = -t[l];
        nw = pred_lift(p[r], 2, w);
        ntw = pred_mul(nt, t, nw, w, tw, tmp);
        if (r == 0) {
            memcpy(acc[0], tw, (size_t)ntw * sizeof *tw);
            n = ntw;
        } else {
            n = pred_sum(n, acc[cur], ntw, tw, acc[1 - cur]);
            cur = 1 - cur;
        }
    }
    return pred_value(n, acc[cur]);
}

static double pred_incircle_adapt(const double *a, const double *b, const double *c,
                                  const double *d, double perm)
{
    double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    double pts[3][2], m[4], w[4], part[32], tmp[8 + 32], acc[2][96];
    double det, bound;
    int r, nm, nw, np, n = 0, cur = 0;
    pts[0][0] = adx;
    pts[0][1] = ady;
    pts[1][0] = bdx;
    pts[1][1] = bdy;
    pts[2][0] = cdx;
    pts[2][1] = cdy;
    /* det3 [x y lift] of (ad, bd, cd) = sum over rows r of
     * lift_r * minor of the next two rows in cyclic order */
    for (r = 0; r < 3; r++) {
        const double *q = pts[(r + 1) % 3], *s = pts[(r + 2) % 3];
        nm = pred_minor2(q[0], q[1], s[0], s[1], m);
        nw = pred_lift(pts[r], 2, w);
        np = pred_mul(nm, m, nw, w, part, tmp);
        if (r == 0) {
            memcpy(acc[0], part, (size_t)np * sizeof *part);
            n = np;
        } else {
            n = pred_sum(n, acc[cur], np, part, acc[1 - cur]);
            cur = 1 - cur;
        }
    }
    det = pred_value(n, acc[cur]);
    bound = pred_ic_b * perm;
    if (fabs(det) >= bound)
        return det;
    if (pred_diff_tail(a[0], d[0], adx) == 0.0 && pred_diff_tail(b[0], d[0], bdx) == 0.0 &&
        pred_diff_tail(c[0], d[0], cdx) == 0.0 && pred_diff_tail(a[1], d[1], ady) == 0.0 &&
        pred_diff_tail(b[1], d[1], bdy) == 0.0 && pred_diff_tail(c[1], d[1], cdy) == 0.0)
        return det;
    return pred_incircle_exact(a, b, c, d);
}

PRED_NOINLINE static double pred_incircle_slow(const double *a, const double *b, const double *c,
                                 const double *d, double perm)
{
    double v[8], w[8];
    int i, k;
    memcpy(v, a, 2 * sizeof *v);
    memcpy(v + 2, b, 2 * sizeof *v);
    memcpy(v + 4, c, 2 * sizeof *v);
    memcpy(v + 6, d, 2 * sizeof *v);
    if (pred_domain(v, 8, 4, &k) == 1) {
        for (i = 0; i < 8; i++)
            w[i] = ldexp(v[i], k);
        if (pred_domain(w, 8, 4, &i) == 0)
            return pred_unscale(gr_incircle(w, w + 2, w + 4, w + 6), k, 4);
    }
    return pred_incircle_adapt(a, b, c, d, perm);
}

double gr_incircle(const double a[2], const double b[2], const double c[2],
                   const double d[2])
{
    double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    double cdxady = cdx * ady, adxcdy = adx * cdy;
    double adxbdy = adx * bdy, bdxady = bdx * ady;
    double alift = adx * adx + ady * ady;
    double blift = bdx * bdx + bdy * bdy;
    double clift = cdx * cdx + cdy * cdy;
    double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) +
                 clift * (adxbdy - bdxady);
    double pa = fabs(bdxcdy) + fabs(cdxbdy), pb = fabs(cdxady) + fabs(adxcdy);
    double pc = fabs(adxbdy) + fabs(bdxady);
    double perm = pa * alift + pb * blift + pc * clift;
    double bound =
        pred_ic_a * (perm + (alift + blift + clift + pa + pb + pc + 4.0) * PRED_TINY);
    if (fabs(det) > bound) /* one predictable branch, not one per sign */
        return det;
    return pred_incircle_slow(a, b, c, d, perm);
}

/* ---- insphere ---- */

static double pred_insphere_exact(const double *a, const double *b, const double *c,
                                  const double *d, const double *e)
{
    const double *p[5];
    pred_minors mm;
    double o[96], w[6], ow[1152], tmp[192 + 1152], acc[2][5760];
    int no, nw, now, n = 0, r, cur = 0;
    p[0] = a;
    p[1] = b;
    p[2] = c;
    p[3] = d;
    p[4] = e;
    pred_minors_all(p, 5, &mm);
    /* det5 [x y z w 1] = sum_r (-1)^(r+1) w_r det4 [x y z 1](others) */
    for (r = 0; r < 5; r++) {
        int ix[4], k = 0, l;
        for (l = 0; l < 5; l++)
            if (l != r)
                ix[k++] = l;
        no = pred_det4_xyz1(p, &mm, ix, o);
        if (!(r & 1))
            for (l = 0; l < no; l++)
                o[l] = -o[l];
        nw = pred_lift(p[r], 3, w);
        now = pred_mul(no, o, nw, w, ow, tmp);
        if (r == 0) {
            memcpy(acc[0], ow, (size_t)now * sizeof *ow);
            n = now;
        } else {
            n = pred_sum(n, acc[cur], now, ow, acc[1 - cur]);
            cur = 1 - cur;
        }
    }
    return pred_value(n, acc[cur]);
}

static double pred_insphere_adapt(const double *a, const double *b, const double *c,
                                  const double *d, const double *e, double perm)
{
    const double *src[4];
    const double *pp[4];
    double dif[4][3], t[24], w[6], part[288], tmp[48 + 288], acc[2][1152];
    double det, bound;
    pred_minors mm;
    int r, k, nt, nw, np, n = 0, cur = 0, exact = 1;
    src[0] = a;
    src[1] = b;
    src[2] = c;
    src[3] = d;
    for (r = 0; r < 4; r++) {
        for (k = 0; k < 3; k++) {
            dif[r][k] = src[r][k] - e[k];
            if (pred_diff_tail(src[r][k], e[k], dif[r][k]) != 0.0)
                exact = 0;
        }
        pp[r] = dif[r];
    }
    pred_minors_all(pp, 4, &mm);
    /* det4 [x y z lift] of (ae, be, ce, de) =
     * sum_r (-1)^(r+1) lift_r det3 [x y z](others) */
    for (r = 0; r < 4; r++) {
        int o[3], l;
        k = 0;
        for (l = 0; l < 4; l++)
            if (l != r)
                o[k++] = l;
        {
            int i01 = pred_pair(o[0], o[1]), i02 = pred_pair(o[0], o[2]);
            int i12 = pred_pair(o[1], o[2]);
            nt = pred_det3_xyz(dif[o[0]][2], dif[o[1]][2], dif[o[2]][2], mm.m[i01],
                               mm.n[i01], mm.m[i02], mm.n[i02], mm.m[i12], mm.n[i12], t);
        }
        if (!(r & 1))
            for (l = 0; l < nt; l++)
                t[l] = -t[l];
        nw = pred_lift(dif[r], 3, w);
        np = pred_mul(nt, t, nw, w, part, tmp);
        if (r == 0) {
            memcpy(acc[0], part, (size_t)np * sizeof *part);
            n = np;
        } else {
            n = pred_sum(n, acc[cur], np, part, acc[1 - cur]);
            cur = 1 - cur;
        }
    }
    det = pred_value(n, acc[cur]);
    bound = pred_is_b * perm;
    if (det >= bound || -det >= bound || exact)
        return det;
    return pred_insphere_exact(a, b, c, d, e);
}

PRED_NOINLINE static double pred_insphere_slow(const double *a, const double *b, const double *c,
                                 const double *d, const double *e, double perm)
{
    double v[15], w[15];
    int i, k;
    memcpy(v, a, 3 * sizeof *v);
    memcpy(v + 3, b, 3 * sizeof *v);
    memcpy(v + 6, c, 3 * sizeof *v);
    memcpy(v + 9, d, 3 * sizeof *v);
    memcpy(v + 12, e, 3 * sizeof *v);
    if (pred_domain(v, 15, 5, &k) == 1) {
        for (i = 0; i < 15; i++)
            w[i] = ldexp(v[i], k);
        if (pred_domain(w, 15, 5, &i) == 0)
            return pred_unscale(gr_insphere(w, w + 3, w + 6, w + 9, w + 12), k, 5);
    }
    return pred_insphere_adapt(a, b, c, d, e, perm);
}

double gr_insphere(const double a[3], const double b[3], const double c[3],
                   const double d[3], const double e[3])
{
    double aex = a[0] - e[0], bex = b[0] - e[0], cex = c[0] - e[0], dex = d[0] - e[0];
    double aey = a[1] - e[1], bey = b[1] - e[1], cey = c[1] - e[1], dey = d[1] - e[1];
    double aez = a[2] - e[2], bez = b[2] - e[2], cez = c[2] - e[2], dez = d[2] - e[2];
    double aexbey = aex * bey, bexaey = bex * aey;
    double bexcey = bex * cey, cexbey = cex * bey;
    double cexdey = cex * dey, dexcey = dex * cey;
    double dexaey = dex * aey, aexdey = aex * dey;
    double aexcey = aex * cey, cexaey = cex * aey;
    double bexdey = bex * dey, dexbey = dex * bey;
    double ab = aexbey - bexaey, bc = bexcey - cexbey, cd = cexdey - dexcey;
    double da = dexaey - aexdey, ac = aexcey - cexaey, bd = bexdey - dexbey;
    double abc = aez * bc - bez * ac + cez * ab;
    double bcd = bez * cd - cez * bd + dez * bc;
    double cda = cez * da + dez * ac + aez * cd;
    double dab = dez * ab + aez * bd + bez * da;
    double alift = aex * aex + aey * aey + aez * aez;
    double blift = bex * bex + bey * bey + bez * bez;
    double clift = cex * cex + cey * cey + cez * cez;
    double dlift = dex * dex + dey * dey + dez * dez;
    double det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
    double p_ab = fabs(aexbey) + fabs(bexaey), p_bc = fabs(bexcey) + fabs(cexbey);
    double p_cd = fabs(cexdey) + fabs(dexcey), p_da = fabs(dexaey) + fabs(aexdey);
    double p_ac = fabs(aexcey) + fabs(cexaey), p_bd = fabs(bexdey) + fabs(dexbey);
    double p_bcd = p_cd * fabs(bez) + p_bd * fabs(cez) + p_bc * fabs(dez);
    double p_cda = p_da * fabs(cez) + p_ac * fabs(dez) + p_cd * fabs(aez);
    double p_dab = p_ab * fabs(dez) + p_bd * fabs(aez) + p_da * fabs(bez);
    double p_abc = p_bc * fabs(aez) + p_ac * fabs(bez) + p_ab * fabs(cez);
    double perm = (p_bcd * alift + p_cda * blift) + (p_dab * clift + p_abc * dlift);
    double tiny = ((alift + blift + clift + dlift) *
                       (fabs(aez) + fabs(bez) + fabs(cez) + fabs(dez) + 2.0) +
                   p_bcd + p_cda + p_dab + p_abc + 2.0) *
                  PRED_TINY;
    double bound = pred_is_a * (perm + tiny);
    if (fabs(det) > bound) /* one predictable branch, not one per sign */
        return det;
    return pred_insphere_slow(a, b, c, d, e, perm);
}
