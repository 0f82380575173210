/* segtri.c - exact classification of a closed segment against a closed
 * triangle (gr_seg_tri), and the exact helpers tritri.c builds on.
 *
 * Method.  The side of each endpoint is the sign of orient3d against the
 * triangle's plane.  A segment whose endpoints are strictly on both sides
 * meets the triangle iff the orientations of its line with the three edge
 * lines, orient3d(p, q, v_k, v_k+1), never take opposite strict signs (the
 * Pluecker sidedness test, as in Devillers & Guigue, "Faster
 * triangle-triangle intersection tests", INRIA RR-4488, 2002); the zero
 * ones name the edge or vertex hit.  Points and segments in the plane are
 * handled with orient2d on the projection onto the coordinate plane where
 * the normal has its largest component (the projected orientation sign is
 * carried along, so a flipped projection changes nothing).  A degenerate
 * triangle is its hull segment (or point).  Every decision is a predicate
 * sign or an exact coordinate comparison; only meeting points are
 * constructed in floating point.
 */
#include "geom/segtri.h"

#include <string.h>

int gr_sgn(double x)
{
    return (x > 0) - (x < 0);
}

void gr_proj_drop(const double p[3], int axis, double o[2])
{
    o[0] = p[(axis + 1) % 3];
    o[1] = p[(axis + 2) % 3];
}

static int segtri_same(const double a[3], const double b[3])
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

static double segtri_absd(double x)
{
    return x < 0 ? -x : x;
}

int gr_tri_drop_axis(const double t[9], int *s)
{
    double u[3], v[3], n[3];
    int order[3] = {0, 1, 2}, i, j;
    for (i = 0; i < 3; i++) {
        u[i] = t[3 + i] - t[i];
        v[i] = t[6 + i] - t[i];
    }
    n[0] = segtri_absd(u[1] * v[2] - u[2] * v[1]);
    n[1] = segtri_absd(u[2] * v[0] - u[0] * v[2]);
    n[2] = segtri_absd(u[0] * v[1] - u[1] * v[0]);
    for (i = 1; i < 3; i++)
        for (j = i; j > 0 && n[order[j]] > n[order[j - 1]]; j--) {
            int k = order[j];
            order[j] = order[j - 1];
            order[j - 1] = k;
        }
    for (i = 0; i < 3; i++) {
        double a[2], b[2], c[2];
        int d;
        gr_proj_drop(t, order[i], a);
        gr_proj_drop(t + 3, order[i], b);
        gr_proj_drop(t + 6, order[i], c);
        d = gr_sgn(gr_orient2d(a, b, c));
        if (d) {
            *s = d;
            return order[i];
        }
    }
    *s = 0;
    return -1;
}

/* loc from the (non-negative) signs of the three edge orientations. */
static int segtri_loc_signs(int o0, int o1, int o2)
{
    int z = (o0 == 0) + (o1 == 0) + (o2 == 0);
    if (z == 0)
        return GR_LOC_FACE;
    if (z == 1)
        return o0 == 0 ? 0 : o1 == 0 ? 1 : 2;
    if (z == 2) /* zeros on edges k and k+1 meet at vertex k+1 */
        return o0 != 0 ? 3 + 2 : o1 != 0 ? 3 + 0 : 3 + 1;
    return GR_LOC_OUT; /* degenerate triangle: not reached */
}

int gr_loc_tri_coplanar(const double x[3], const double t[9], int axis, int s)
{
    double a[2], b[2], c[2], p[2];
    int o0, o1, o2;
    gr_proj_drop(t, axis, a);
    gr_proj_drop(t + 3, axis, b);
    gr_proj_drop(t + 6, axis, c);
    gr_proj_drop(x, axis, p);
    o0 = s * gr_sgn(gr_orient2d(a, b, p));
    if (o0 < 0)
        return GR_LOC_OUT;
    o1 = s * gr_sgn(gr_orient2d(b, c, p));
    if (o1 < 0)
        return GR_LOC_OUT;
    o2 = s * gr_sgn(gr_orient2d(c, a, p));
    if (o2 < 0)
        return GR_LOC_OUT;
    return segtri_loc_signs(o0, o1, o2);
}

void gr_tri_hull(const double t[9], int *i0, int *i1)
{
    int k, i;
    for (k = 0; k < 3; k++) {
        int lo = 0, hi = 0;
        for (i = 1; i < 3; i++) {
            if (t[3 * i + k] < t[3 * lo + k])
                lo = i;
            if (t[3 * i + k] > t[3 * hi + k])
                hi = i;
        }
        if (t[3 * lo + k] < t[3 * hi + k]) {
            *i0 = lo;
            *i1 = hi;
            return;
        }
    }
    *i0 = *i1 = 0;
}

/* The point of p-q on the plane of t (p, q strictly on both sides). */
static void segtri_cross_plane(const double p[3], const double q[3], const double t[9],
                               double out[3])
{
    double u[3], v[3], n[3], dp = 0, dq = 0, den, w;
    int i;
    for (i = 0; i < 3; i++) {
        u[i] = t[3 + i] - t[i];
        v[i] = t[6 + i] - t[i];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    for (i = 0; i < 3; i++) {
        dp += (p[i] - t[i]) * n[i];
        dq += (q[i] - t[i]) * n[i];
    }
    den = dp - dq;
    w = den != 0 ? dp / den : 0.5;
    if (!(w >= 0)) /* also NaN */
        w = 0;
    if (w > 1)
        w = 1;
    /* interpolate from the nearer end */
    for (i = 0; i < 3; i++)
        out[i] = w <= 0.5 ? p[i] + w * (q[i] - p[i]) : q[i] + (1 - w) * (p[i] - q[i]);
}

static void segtri_hit_from_loc(gr_seg_hit *hit, int loc)
{
    if (loc == GR_LOC_FACE) {
        hit->kind = GR_SEG_INTERIOR;
        hit->feature = -1;
    } else if (loc >= 3) {
        hit->kind = GR_SEG_VERTEX;
        hit->feature = loc - 3;
    } else {
        hit->kind = GR_SEG_EDGE;
        hit->feature = loc;
    }
}

int gr_seg_tri_nc(const double p[3], const double q[3], const double t[9], int sp, int sq,
                  gr_seg_hit *hit)
{
    int o[3], k, z = 0, pos = 0, neg = 0;
    hit->kind = GR_SEG_MISS;
    hit->feature = -1;
    hit->seg_end = -1;
    if (sp == 0 || sq == 0) {
        /* one endpoint on the plane, the other off it */
        const double *x = sp == 0 ? p : q;
        int s, axis = gr_tri_drop_axis(t, &s), loc;
        if (axis < 0)
            return GR_SEG_MISS;
        loc = gr_loc_tri_coplanar(x, t, axis, s);
        if (loc == GR_LOC_OUT)
            return GR_SEG_MISS;
        segtri_hit_from_loc(hit, loc);
        hit->seg_end = sp == 0 ? 0 : 1;
        memcpy(hit->xyz, x, sizeof hit->xyz);
        return hit->kind;
    }
    for (k = 0; k < 3; k++) {
        o[k] = gr_sgn(gr_orient3d(p, q, t + 3 * k, t + 3 * ((k + 1) % 3)));
        pos |= o[k] > 0;
        neg |= o[k] < 0;
        z += o[k] == 0;
        if (pos && neg)
            return GR_SEG_MISS;
    }
    if (z == 3)
        return GR_SEG_MISS; /* not reached for a non-degenerate t */
    if (z == 2) {
        int v = o[0] != 0 ? 2 : o[1] != 0 ? 0 : 1;
        hit->kind = GR_SEG_VERTEX;
        hit->feature = v;
        memcpy(hit->xyz, t + 3 * v, sizeof hit->xyz);
        return hit->kind;
    }
    if (z == 1) {
        hit->kind = GR_SEG_EDGE;
        hit->feature = o[0] == 0 ? 0 : o[1] == 0 ? 1 : 2;
    } else {
        hit->kind = GR_SEG_INTERIOR;
    }
    segtri_cross_plane(p, q, t, hit->xyz);
    return hit->kind;
}

/* 2-D cross product (b-a) x (c-a) in floating point, for constructions. */
static double segtri_cross2(const double a[2], const double b[2], const double c[2])
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* p + w (q - p) with w from the signed distances da (at p) and db (at q). */
static void segtri_lerp(const double p[3], const double q[3], double da, double db,
                        double out[3])
{
    double den = da - db, w = den != 0 ? da / den : 0.5;
    int i;
    if (!(w >= 0))
        w = 0;
    if (w > 1)
        w = 1;
    for (i = 0; i < 3; i++)
        out[i] = w <= 0.5 ? p[i] + w * (q[i] - p[i]) : q[i] + (1 - w) * (p[i] - q[i]);
}

/* 1 if x is strictly between a and b on coordinate c of 2-D points. */
static int segtri_between(const double a[2], const double b[2], const double x[2])
{
    int c = a[0] != b[0] ? 0 : 1;
    return (a[c] < x[c] && x[c] < b[c]) || (b[c] < x[c] && x[c] < a[c]);
}

static void segtri_put(gr_fpt *out, int *n, int fa, int fb, const double xyz[3])
{
    if (*n >= 2)
        return; /* at most two in exact arithmetic */
    out[*n].fa = fa;
    out[*n].fb = fb;
    memcpy(out[*n].xyz, xyz, sizeof out[*n].xyz);
    (*n)++;
}

int gr_seg_tri_coplanar(const double p[3], const double q[3], const double t[9], int axis,
                        int s, gr_fpt out[2])
{
    double P[2], Q[2], V[3][2];
    int n = 0, loc, k, d[3];
    loc = gr_loc_tri_coplanar(p, t, axis, s);
    if (loc != GR_LOC_OUT)
        segtri_put(out, &n, 0, loc, p);
    if (segtri_same(p, q))
        return n;
    loc = gr_loc_tri_coplanar(q, t, axis, s);
    if (loc != GR_LOC_OUT)
        segtri_put(out, &n, 1, loc, q);
    if (n == 2)
        return n;
    gr_proj_drop(p, axis, P);
    gr_proj_drop(q, axis, Q);
    for (k = 0; k < 3; k++) {
        gr_proj_drop(t + 3 * k, axis, V[k]);
    }
    for (k = 0; k < 3; k++) {
        d[k] = gr_sgn(gr_orient2d(P, Q, V[k]));
        if (d[k] == 0 && segtri_between(P, Q, V[k]))
            segtri_put(out, &n, 2, 3 + k, t + 3 * k);
    }
    for (k = 0; k < 3; k++) {
        int k1 = (k + 1) % 3, a, b;
        if (d[k] * d[k1] >= 0)
            continue;
        a = gr_sgn(gr_orient2d(V[k], V[k1], P));
        b = gr_sgn(gr_orient2d(V[k], V[k1], Q));
        if (a * b < 0) {
            double x[3];
            segtri_lerp(p, q, segtri_cross2(V[k], V[k1], P), segtri_cross2(V[k], V[k1], Q), x);
            segtri_put(out, &n, 2, k, x);
        }
    }
    return n;
}

/* Exact: all three coordinate projections of a, b, c are collinear. */
static int segtri_collinear(const double a[3], const double b[3], const double c[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        double A[2], B[2], C[2];
        gr_proj_drop(a, k, A);
        gr_proj_drop(b, k, B);
        gr_proj_drop(c, k, C);
        if (gr_orient2d(A, B, C) != 0)
            return 0;
    }
    return 1;
}

/* Where x lies on the closed segment a-b (a != b): 0 at a, 1 at b, 2 inside,
 * -1 off it. */
static int segtri_on_seg(const double x[3], const double a[3], const double b[3])
{
    int k;
    if (segtri_same(x, a))
        return 0;
    if (segtri_same(x, b))
        return 1;
    for (k = 0; k < 3; k++)
        if ((x[k] < a[k] && x[k] < b[k]) || (x[k] > a[k] && x[k] > b[k]))
            return -1;
    return segtri_collinear(a, b, x) ? 2 : -1;
}

/* Segment code of the point of collinear segment p-q with coordinate v on
 * axis c. */
static int segtri_code1(const double p[3], const double q[3], int c, double v)
{
    return p[c] == v ? 0 : q[c] == v ? 1 : 2;
}

int gr_seg_seg3(const double p[3], const double q[3], const double a[3], const double b[3],
                gr_fpt out[2])
{
    int n = 0, pp = segtri_same(p, q), aa = segtri_same(a, b), f;
    if (pp && aa) {
        if (segtri_same(p, a))
            segtri_put(out, &n, 0, 0, p);
        return n;
    }
    if (pp) {
        f = segtri_on_seg(p, a, b);
        if (f >= 0)
            segtri_put(out, &n, 0, f, p);
        return n;
    }
    if (aa) {
        f = segtri_on_seg(a, p, q);
        if (f >= 0)
            segtri_put(out, &n, f, 0, a);
        return n;
    }
    if (gr_orient3d(p, q, a, b) != 0)
        return 0;
    {
        int ca = segtri_collinear(p, q, a), cb = segtri_collinear(p, q, b);
        if (ca && cb) {
            int c = p[0] != q[0] ? 0 : p[1] != q[1] ? 1 : 2;
            double lo1 = p[c] < q[c] ? p[c] : q[c], hi1 = p[c] < q[c] ? q[c] : p[c];
            double lo2 = a[c] < b[c] ? a[c] : b[c], hi2 = a[c] < b[c] ? b[c] : a[c];
            double lo = lo1 > lo2 ? lo1 : lo2, hi = hi1 < hi2 ? hi1 : hi2;
            int e;
            if (lo > hi)
                return 0;
            for (e = 0; e < 2; e++) {
                double v = e == 0 ? lo : hi;
                int fa = segtri_code1(p, q, c, v), fb = segtri_code1(a, b, c, v);
                const double *x = fa == 0 ? p : fa == 1 ? q : fb == 0 ? a : b;
                segtri_put(out, &n, fa, fb, x);
                if (lo == hi)
                    break;
            }
            return n;
        } else {
            double tri[9], P[2], Q[2], A[2], B[2];
            int s, axis, da, db, dp, dq;
            memcpy(tri, p, 3 * sizeof(double));
            memcpy(tri + 3, q, 3 * sizeof(double));
            memcpy(tri + 6, ca ? b : a, 3 * sizeof(double));
            axis = gr_tri_drop_axis(tri, &s);
            if (axis < 0)
                return 0; /* not reached */
            gr_proj_drop(p, axis, P);
            gr_proj_drop(q, axis, Q);
            gr_proj_drop(a, axis, A);
            gr_proj_drop(b, axis, B);
            da = gr_sgn(gr_orient2d(P, Q, A));
            db = gr_sgn(gr_orient2d(P, Q, B));
            if (da * db > 0)
                return 0;
            dp = gr_sgn(gr_orient2d(A, B, P));
            dq = gr_sgn(gr_orient2d(A, B, Q));
            if (dp * dq > 0)
                return 0;
            if (dp == 0)
                segtri_put(out, &n, 0, da == 0 ? 0 : db == 0 ? 1 : 2, p);
            else if (dq == 0)
                segtri_put(out, &n, 1, da == 0 ? 0 : db == 0 ? 1 : 2, q);
            else if (da == 0)
                segtri_put(out, &n, 2, 0, a);
            else if (db == 0)
                segtri_put(out, &n, 2, 1, b);
            else {
                double x[3];
                segtri_lerp(p, q, segtri_cross2(A, B, P), segtri_cross2(A, B, Q), x);
                segtri_put(out, &n, 2, 2, x);
            }
            return n;
        }
    }
}

/* Edge index of the edge joining vertices i and j (i != j). */
static int segtri_edge_of(int i, int j)
{
    return i + j == 1 ? 0 : i + j == 3 ? 1 : 2;
}

int gr_seg_tri(const double p[3], const double q[3], const double tri[9], gr_seg_hit *hit)
{
    gr_fpt pt[2];
    int sp, sq, s, axis, n;
    hit->kind = GR_SEG_MISS;
    hit->feature = -1;
    hit->seg_end = -1;
    hit->xyz[0] = hit->xyz[1] = hit->xyz[2] = 0;
    sp = gr_sgn(gr_orient3d(tri, tri + 3, tri + 6, p));
    sq = gr_sgn(gr_orient3d(tri, tri + 3, tri + 6, q));
    if (sp * sq > 0)
        return GR_SEG_MISS;
    if (sp || sq)
        return gr_seg_tri_nc(p, q, tri, sp, sq, hit);
    axis = gr_tri_drop_axis(tri, &s);
    if (axis >= 0) {
        n = gr_seg_tri_coplanar(p, q, tri, axis, s, pt);
    } else {
        int i0, i1;
        gr_tri_hull(tri, &i0, &i1);
        n = gr_seg_seg3(p, q, tri + 3 * i0, tri + 3 * i1, pt);
        if (n == 1) {
            int m = 3 - i0 - i1, fb = pt[0].fb;
            hit->seg_end = pt[0].fa < 2 ? pt[0].fa : -1;
            memcpy(hit->xyz, pt[0].xyz, sizeof hit->xyz);
            if (i0 == i1 || fb < 2) {
                hit->kind = GR_SEG_VERTEX;
                hit->feature = fb == 1 ? i1 : i0;
            } else if (m != i0 && m != i1 && segtri_on_seg(tri + 3 * m, p, q) >= 0 &&
                       !segtri_same(p, q)) {
                hit->kind = GR_SEG_VERTEX;
                hit->feature = m;
            } else if (m != i0 && m != i1 && segtri_same(p, q) && segtri_same(p, tri + 3 * m)) {
                hit->kind = GR_SEG_VERTEX;
                hit->feature = m;
            } else {
                hit->kind = GR_SEG_EDGE;
                hit->feature = segtri_edge_of(i0, i1);
            }
            return hit->kind;
        }
    }
    if (n == 0)
        return GR_SEG_MISS;
    hit->kind = GR_SEG_COPLANAR;
    hit->seg_end = pt[0].fa == 0 || (n == 2 && pt[1].fa == 0) ? 0
                   : pt[0].fa == 1 || (n == 2 && pt[1].fa == 1) ? 1
                                                                : -1;
    memcpy(hit->xyz, pt[0].xyz, sizeof hit->xyz);
    return hit->kind;
}
