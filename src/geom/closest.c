/* closest.c - closest point on a closed triangle (gr_closest_point_tri).
 *
 * Method: Ericson, "Real-Time Collision Detection" (2005), sec. 5.1.5:
 * the Voronoi regions of the vertices and edges are told apart with six
 * dot products, the face region last, so the common cases cost no
 * division.  Degenerate or sliver triangles, where the face region's
 * barycentric denominator is zero or meaningless, fall back to the nearest
 * of the three edges (a zero-area triangle is the union of its edges), so
 * the answer is always a point of the triangle.  Floating point only: no
 * decision here needs to be exact, the distance is a construction.
 *
 * The region tests multiply four coordinates (vc = d1 d4 - d3 d2), which
 * underflow below about 2^-250 and overflow above 2^+250.  Inputs whose
 * largest magnitude lies outside [2^-100, 2^+100] are therefore scaled by
 * the power of two that brings it to [1/2, 1) (exact: IEEE operations
 * commute with it, so the answer is the unit-scale answer times 2^e bit
 * for bit) and the result scaled back.
 */
#include <float.h>
#include <math.h>

#include "geom/closest.h"
#include "graft.h"

static double closest_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* a + w (b - a) */
static void closest_lerp(const double a[3], const double b[3], double w, double o[3])
{
    o[0] = a[0] + w * (b[0] - a[0]);
    o[1] = a[1] + w * (b[1] - a[1]);
    o[2] = a[2] + w * (b[2] - a[2]);
}

static double closest_dist2(const double a[3], const double b[3])
{
    double d[3];
    d[0] = a[0] - b[0];
    d[1] = a[1] - b[1];
    d[2] = a[2] - b[2];
    return closest_dot(d, d);
}

/* Closest point to p on segment a-b into o; returns the squared distance. */
static double closest_seg(const double p[3], const double a[3], const double b[3], double o[3])
{
    double ab[3], ap[3], l2, w;
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ap[k] = p[k] - a[k];
    }
    l2 = closest_dot(ab, ab);
    w = l2 > 0 ? closest_dot(ap, ab) / l2 : 0;
    if (!(w > 0)) /* also NaN */
        w = 0;
    if (w > 1)
        w = 1;
    closest_lerp(a, b, w, o);
    return closest_dist2(p, o);
}

static double closest_edges(const double p[3], const double *t, double out[3])
{
    double o[3], d, best;
    int e, k;
    best = closest_seg(p, t, t + 3, out);
    for (e = 1; e < 3; e++) {
        d = closest_seg(p, t + 3 * e, t + 3 * ((e + 1) % 3), o);
        if (d < best) {
            best = d;
            for (k = 0; k < 3; k++)
                out[k] = o[k];
        }
    }
    return sqrt(best);
}

double gr_closest_point_tri_unscaled(const double p[3], const double tri[9], double out[3])
{
    const double *a = tri, *b = tri + 3, *c = tri + 6;
    double ab[3], ac[3], ap[3], bp[3], cp[3];
    double d1, d2, d3, d4, d5, d6, va, vb, vc, den, v, w;
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = b[k] - a[k];
        ac[k] = c[k] - a[k];
        ap[k] = p[k] - a[k];
        bp[k] = p[k] - b[k];
        cp[k] = p[k] - c[k];
    }
    d1 = closest_dot(ab, ap);
    d2 = closest_dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) { /* vertex a */
        for (k = 0; k < 3; k++)
            out[k] = a[k];
        return sqrt(closest_dist2(p, out));
    }
    d3 = closest_dot(ab, bp);
    d4 = closest_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) { /* vertex b */
        for (k = 0; k < 3; k++)
            out[k] = b[k];
        return sqrt(closest_dist2(p, out));
    }
    vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) { /* edge ab */
        closest_lerp(a, b, d1 / (d1 - d3), out);
        return sqrt(closest_dist2(p, out));
    }
    d5 = closest_dot(ab, cp);
    d6 = closest_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) { /* vertex c */
        for (k = 0; k < 3; k++)
            out[k] = c[k];
        return sqrt(closest_dist2(p, out));
    }
    vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) { /* edge ac */
        closest_lerp(a, c, d2 / (d2 - d6), out);
        return sqrt(closest_dist2(p, out));
    }
    va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0) { /* edge bc */
        closest_lerp(b, c, (d4 - d3) / ((d4 - d3) + (d5 - d6)), out);
        return sqrt(closest_dist2(p, out));
    }
    /* face region, unless the triangle is too thin for the barycentrics */
    den = va + vb + vc;
    if (den > 0) {
        double n[3], nn, l2;
        v = vb / den;
        w = vc / den;
        n[0] = ab[1] * ac[2] - ab[2] * ac[1];
        n[1] = ab[2] * ac[0] - ab[0] * ac[2];
        n[2] = ab[0] * ac[1] - ab[1] * ac[0];
        nn = closest_dot(n, n);
        l2 = closest_dot(ab, ab) * closest_dot(ac, ac);
        if (v >= 0 && w >= 0 && v + w <= 1 && nn > 1e-6 * l2) {
            for (k = 0; k < 3; k++)
                out[k] = a[k] + ab[k] * v + ac[k] * w;
            return sqrt(closest_dist2(p, out));
        }
    }
    {
        /* sliver or degenerate: best of the face point (if it is one) and
         * the edges */
        double e[3], de = closest_edges(p, tri, e);
        if (den > 0) {
            double f[3], df;
            v = vb / den;
            w = vc / den;
            if (v >= 0 && w >= 0 && v + w <= 1) {
                for (k = 0; k < 3; k++)
                    f[k] = a[k] + ab[k] * v + ac[k] * w;
                df = sqrt(closest_dist2(p, f));
                if (df < de) {
                    for (k = 0; k < 3; k++)
                        out[k] = f[k];
                    return df;
                }
            }
        }
        for (k = 0; k < 3; k++)
            out[k] = e[k];
        return de;
    }
}

static double closest_max(double a, double b)
{
    return a > b ? a : b;
}

/* Scaled by 2^-e, solved, scaled back: the rare path, external so that
 * compilers keep it out of line (its stack frame would slow every call). */
double gr_closest_point_tri_scaled(const double p[3], const double tri[9], double m,
                                   double out[3])
{
    double ts[9], ps[3], d;
    int k, e;
    (void)frexp(m, &e);
    for (k = 0; k < 9; k++)
        ts[k] = ldexp(tri[k], -e);
    for (k = 0; k < 3; k++)
        ps[k] = ldexp(p[k], -e);
    d = gr_closest_point_tri_unscaled(ps, ts, out);
    for (k = 0; k < 3; k++)
        out[k] = ldexp(out[k], e);
    return ldexp(d, e);
}

double gr_closest_point_tri(const double p[3], const double tri[9], double out[3])
{
    /* the largest magnitude as a tree of maxima (a short dependency chain:
     * this runs on every call) */
    double m = closest_max(
        closest_max(closest_max(fabs(p[0]), fabs(p[1])), closest_max(fabs(p[2]), fabs(tri[0]))),
        closest_max(
            closest_max(closest_max(fabs(tri[1]), fabs(tri[2])),
                        closest_max(fabs(tri[3]), fabs(tri[4]))),
            closest_max(closest_max(fabs(tri[5]), fabs(tri[6])),
                        closest_max(fabs(tri[7]), fabs(tri[8])))));
    if ((m >= GR_CLOSEST_SAFE_LO && m <= GR_CLOSEST_SAFE_HI) || m == 0.0 || !(m <= DBL_MAX))
        return gr_closest_point_tri_unscaled(p, tri, out); /* safe range, zero, or not finite */
    return gr_closest_point_tri_scaled(p, tri, m, out);
}
