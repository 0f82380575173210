/* tri_oracle.h - brute-force exact oracles for triangle tests, on integer
 * coordinates in int64 (|coordinate| <= 1000 keeps every product exact).
 * Shared by tests/geom/test_tritri.c, test_segtri.c and fuzz/fuzz_tritri.c.
 *
 * Overlap is decided by the separating axis theorem, independently of the
 * library's case analysis: two disjoint compact convex sets are strictly
 * separated along the direction joining their closest points, and that
 * direction is orthogonal to the features (vertex, edge, face) holding
 * them, so it is one of: a face normal, a cross product of two edges, a
 * difference of two vertices, or the component of a vertex difference
 * orthogonal to an edge.  Degenerate triangles (segments, points) just
 * give zero candidates, which are skipped.  Segments are triangles (p,q,q). */
#ifndef GR_TESTS_TRI_ORACLE_H
#define GR_TESTS_TRI_ORACLE_H

#include "graft.h"

typedef long long oracle_ll;

static inline void oracle_sub(const oracle_ll *a, const oracle_ll *b, oracle_ll *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static inline void oracle_cross(const oracle_ll *a, const oracle_ll *b, oracle_ll *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static inline oracle_ll oracle_dot(const oracle_ll *a, const oracle_ll *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* 1 if the axis d strictly separates the vertex sets A[9] and B[9]. */
static inline int oracle_separates(const oracle_ll *A, const oracle_ll *B, const oracle_ll *d)
{
    oracle_ll amin, amax, bmin, bmax, x;
    int i;
    if (!d[0] && !d[1] && !d[2])
        return 0;
    amin = amax = oracle_dot(A, d);
    bmin = bmax = oracle_dot(B, d);
    for (i = 1; i < 3; i++) {
        x = oracle_dot(A + 3 * i, d);
        if (x < amin) amin = x;
        if (x > amax) amax = x;
        x = oracle_dot(B + 3 * i, d);
        if (x < bmin) bmin = x;
        if (x > bmax) bmax = x;
    }
    return amax < bmin || bmax < amin;
}

/* Candidate axes of one side: its normal, and for each of its edges e and
 * each vertex w of the other side, e x ((w - e0) x e). */
static inline int oracle_side_axes(const oracle_ll *A, const oracle_ll *B)
{
    oracle_ll e[3][3], d[3], w[3], t[3];
    int i, j;
    for (i = 0; i < 3; i++)
        oracle_sub(A + 3 * ((i + 1) % 3), A + 3 * i, e[i]);
    oracle_cross(e[0], e[1], d);
    if (oracle_separates(A, B, d))
        return 1;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            oracle_sub(B + 3 * j, A + 3 * i, w);
            oracle_cross(w, e[i], t);
            oracle_cross(e[i], t, d);
            if (oracle_separates(A, B, d))
                return 1;
        }
    return 0;
}

/* 1 if the closed (possibly degenerate) triangles A[9] and B[9] meet. */
static inline int oracle_overlap(const oracle_ll *A, const oracle_ll *B)
{
    oracle_ll ea[3], eb[3], d[3];
    int i, j;
    if (oracle_side_axes(A, B) || oracle_side_axes(B, A))
        return 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) {
            oracle_sub(A + 3 * ((i + 1) % 3), A + 3 * i, ea);
            oracle_sub(B + 3 * ((j + 1) % 3), B + 3 * j, eb);
            oracle_cross(ea, eb, d);
            if (oracle_separates(A, B, d))
                return 0;
            oracle_sub(B + 3 * j, A + 3 * i, d);
            if (oracle_separates(A, B, d))
                return 0;
        }
    return 1;
}

/* det(a-d, b-d, c-d): the sign of gr_orient3d(a, b, c, d). */
static inline oracle_ll oracle_orient3d(const oracle_ll *a, const oracle_ll *b, const oracle_ll *c,
                                        const oracle_ll *d)
{
    oracle_ll u[3], v[3], w[3], x[3];
    oracle_sub(a, d, u);
    oracle_sub(b, d, v);
    oracle_sub(c, d, w);
    oracle_cross(v, w, x);
    return oracle_dot(u, x);
}

/* 1 if the closed segment p-q meets the closed segment a-b (or points). */
static inline int oracle_seg_seg(const oracle_ll *p, const oracle_ll *q, const oracle_ll *a,
                                 const oracle_ll *b)
{
    oracle_ll A[9], B[9];
    int k;
    for (k = 0; k < 3; k++) {
        A[k] = p[k];
        A[3 + k] = A[6 + k] = q[k];
        B[k] = a[k];
        B[3 + k] = B[6 + k] = b[k];
    }
    return oracle_overlap(A, B);
}

static inline int oracle_degenerate(const oracle_ll *T)
{
    oracle_ll u[3], v[3], n[3];
    oracle_sub(T + 3, T, u);
    oracle_sub(T + 6, T, v);
    oracle_cross(u, v, n);
    return !n[0] && !n[1] && !n[2];
}

/* gr_seg_tri's answer for a non-degenerate triangle T, by brute force:
 * kind, feature and seg_end.  For a degenerate T only MISS or not is
 * meaningful (returns -2 for "meets"). */
static inline int oracle_seg_tri(const oracle_ll *p, const oracle_ll *q, const oracle_ll *T,
                                 int *feature, int *seg_end)
{
    oracle_ll S[9], sp, sq;
    int k;
    *feature = -1;
    *seg_end = -1;
    for (k = 0; k < 3; k++) {
        S[k] = p[k];
        S[3 + k] = S[6 + k] = q[k];
    }
    if (!oracle_overlap(S, T))
        return GR_SEG_MISS;
    if (oracle_degenerate(T))
        return -2;
    sp = oracle_orient3d(T, T + 3, T + 6, p);
    sq = oracle_orient3d(T, T + 3, T + 6, q);
    if (sp == 0 && sq == 0) {
        oracle_ll P[9], Q[9];
        for (k = 0; k < 9; k++) {
            P[k] = p[k % 3];
            Q[k] = q[k % 3];
        }
        *seg_end = oracle_overlap(P, T) ? 0 : oracle_overlap(Q, T) ? 1 : -1;
        return GR_SEG_COPLANAR;
    }
    *seg_end = sp == 0 ? 0 : sq == 0 ? 1 : -1;
    for (k = 0; k < 3; k++)
        if (oracle_seg_seg(p, q, T + 3 * k, T + 3 * k)) {
            *feature = k;
            return GR_SEG_VERTEX;
        }
    for (k = 0; k < 3; k++)
        if (oracle_seg_seg(p, q, T + 3 * k, T + 3 * ((k + 1) % 3))) {
            *feature = k;
            return GR_SEG_EDGE;
        }
    return GR_SEG_INTERIOR;
}

#endif
