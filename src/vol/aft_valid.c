/* aft_valid.c - exact validity of a candidate tetrahedron on the front:
 * positive (gr_orient3d), its new faces meet no front face except in the
 * nodes and edges they share (gr_tri_tri_overlap, gr_seg_tri, orient2d on
 * a projection for coplanar neighbours), and no front node lies in it.
 * Decisions are exact; only the quality measure is floating point. */
#include "vol/aft.h"

#include <math.h>
#include <string.h>

double gr_aft_quality(const double *p0, const double *p1, const double *p2, const double *p3)
{
    double e[6][3], l2 = 0, v;
    const double *p[4];
    int i, j, n = 0;
    p[0] = p0;
    p[1] = p1;
    p[2] = p2;
    p[3] = p3;
    for (i = 0; i < 4; i++)
        for (j = i + 1; j < 4; j++, n++) {
            int k;
            for (k = 0; k < 3; k++) {
                e[n][k] = p[j][k] - p[i][k];
                l2 += e[n][k] * e[n][k];
            }
        }
    /* e[0] = p1-p0, e[1] = p2-p0, e[2] = p3-p0 */
    v = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
        e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
        e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    v /= 6;
    if (!(l2 > 0))
        return -1;
    if (v <= 0)
        return v < 0 ? -12 * cbrt(3 * -v) * cbrt(3 * -v) / l2 : 0;
    return 12 * cbrt(3 * v) * cbrt(3 * v) / l2;
}

static void aft_tri_xyz(const gr_aft *a, const int32_t *u, double t[9])
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(t + 3 * k, AFT_X(a, u[k]), 3 * sizeof(double));
}

static void aft_drop(const double *p, int axis, double o[2])
{
    o[0] = p[axis == 0 ? 1 : 0];
    o[1] = p[axis == 2 ? 1 : 2];
}

/* Coplanar triangles (p, q, x) and (p, q, y): do x and y lie on the same
 * side of line pq (or y on it)? */
static int aft_same_side(const double *p, const double *q, const double *x, const double *y)
{
    int axis;
    for (axis = 0; axis < 3; axis++) {
        double P[2], Q[2], X[2], Y[2], sx, sy;
        aft_drop(p, axis, P);
        aft_drop(q, axis, Q);
        aft_drop(x, axis, X);
        aft_drop(y, axis, Y);
        sx = gr_orient2d(P, Q, X);
        if (sx == 0)
            continue;
        sy = gr_orient2d(P, Q, Y);
        return sy == 0 || (sx > 0) == (sy > 0);
    }
    return 1; /* (p, q, x) degenerate */
}

int gr_aft_tri_clash(const gr_aft *a, const int32_t *u, const int32_t *w)
{
    int iu[3], iw[3], s = 0, i, j;
    double tu[9], tw[9];
    gr_seg_hit hit;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (u[i] == w[j]) {
                iu[s] = i;
                iw[s] = j;
                s++;
            }
    if (s == 3)
        return 0;
    aft_tri_xyz(a, u, tu);
    aft_tri_xyz(a, w, tw);
    if (s == 0)
        return gr_tri_tri_overlap(tu, tw);
    if (s == 1) {
        /* they meet beyond the shared node iff an opposite edge meets the
         * other triangle; not when the other two nodes of one lie strictly
         * on one side of the other's plane */
        int u1 = (iu[0] + 1) % 3, u2 = (iu[0] + 2) % 3;
        int w1 = (iw[0] + 1) % 3, w2 = (iw[0] + 2) % 3;
        double s1 = gr_orient3d(tu, tu + 3, tu + 6, tw + 3 * w1);
        double s2 = gr_orient3d(tu, tu + 3, tu + 6, tw + 3 * w2);
        if ((s1 > 0 && s2 > 0) || (s1 < 0 && s2 < 0))
            return 0;
        s1 = gr_orient3d(tw, tw + 3, tw + 6, tu + 3 * u1);
        s2 = gr_orient3d(tw, tw + 3, tw + 6, tu + 3 * u2);
        if ((s1 > 0 && s2 > 0) || (s1 < 0 && s2 < 0))
            return 0;
        if (gr_seg_tri(tu + 3 * u1, tu + 3 * u2, tw, &hit) != GR_SEG_MISS)
            return 1;
        return gr_seg_tri(tw + 3 * w1, tw + 3 * w2, tu, &hit) != GR_SEG_MISS;
    }
    {
        /* shared edge: only a coplanar fold onto the same side clashes */
        int xu = 3 - iu[0] - iu[1], yw = 3 - iw[0] - iw[1];
        const double *p = tu + 3 * iu[0], *q = tu + 3 * iu[1];
        const double *x = tu + 3 * xu, *y = tw + 3 * yw;
        if (gr_orient3d(p, q, x, y) != 0)
            return 0;
        return aft_same_side(p, q, x, y);
    }
}

/* 1 if w is a rotation of the cycle u. */
static int aft_same_cycle(const int32_t *u, const int32_t *w)
{
    int r;
    for (r = 0; r < 3; r++)
        if (u[0] == w[r] && u[1] == w[(r + 1) % 3] && u[2] == w[(r + 2) % 3])
            return 1;
    return 0;
}

static void aft_box4(const gr_aft *a, const int32_t t[4], double lo[3], double hi[3])
{
    int j, k;
    for (j = 0; j < 3; j++) {
        lo[j] = hi[j] = AFT_X(a, t[0])[j];
        for (k = 1; k < 4; k++) {
            double x = AFT_X(a, t[k])[j];
            if (x < lo[j]) lo[j] = x;
            if (x > hi[j]) hi[j] = x;
        }
    }
}

static int aft_face_off_box(const gr_aft *a, int32_t f, const double lo[3], const double hi[3])
{
    const gr_aft_face *F = AFT_F(a, f);
    return (double)F->lo[0] > hi[0] || (double)F->hi[0] < lo[0] || (double)F->lo[1] > hi[1] ||
           (double)F->hi[1] < lo[1] || (double)F->lo[2] > hi[2] || (double)F->hi[2] < lo[2];
}

static const int aft_new_face[3][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}};

/* New faces of t against the queried front faces. */
static int aft_faces_ok(gr_aft *a, const int32_t t[4], int32_t base)
{
    int32_t nf[3][3], match[3];
    double lo[3][3], hi[3][3];
    size_t q;
    int i;
    for (i = 0; i < 3; i++) {
        nf[i][0] = t[aft_new_face[i][0]];
        nf[i][1] = t[aft_new_face[i][1]];
        nf[i][2] = t[aft_new_face[i][2]];
        match[i] = gr_aft_find(a, nf[i]);
        if (match[i] >= 0 && aft_same_cycle(nf[i], AFT_F(a, match[i])->v))
            return 0; /* that face's unfilled side is the other one */
    }
    if (match[0] >= 0 && match[1] >= 0 && match[2] >= 0)
        return 1;
    for (i = 0; i < 3; i++) {
        int32_t b4[4];
        b4[0] = b4[3] = nf[i][0];
        b4[1] = nf[i][1];
        b4[2] = nf[i][2];
        aft_box4(a, b4, lo[i], hi[i]);
    }
    for (q = 0; q < a->qface.n; q++) {
        int32_t f = GR_VEC_AT(&a->qface, int32_t, q);
        const int32_t *w = AFT_F(a, f)->v;
        if (f == base || f == match[0] || f == match[1] || f == match[2] || w[0] < 0)
            continue;
        for (i = 0; i < 3; i++)
            if (match[i] < 0 && !aft_face_off_box(a, f, lo[i], hi[i]) &&
                gr_aft_tri_clash(a, nf[i], w))
                return 0;
    }
    return 1;
}

/* No queried front node in the closed tetrahedron (other than its own). */
static int aft_nodes_ok(gr_aft *a, const int32_t t[4])
{
    static const int of[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    double lo[3], hi[3];
    size_t q;
    aft_box4(a, t, lo, hi);
    for (q = 0; q < a->qnode.n; q++) {
        int32_t n = GR_VEC_AT(&a->qnode, int32_t, q);
        const double *x = AFT_X(a, n);
        int k, in = 1;
        if (n == t[0] || n == t[1] || n == t[2] || n == t[3])
            continue;
        if (x[0] < lo[0] || x[0] > hi[0] || x[1] < lo[1] || x[1] > hi[1] || x[2] < lo[2] ||
            x[2] > hi[2])
            continue;
        for (k = 0; k < 4 && in; k++)
            in = gr_orient3d(AFT_X(a, t[of[k][0]]), AFT_X(a, t[of[k][1]]),
                             AFT_X(a, t[of[k][2]]), x) >= 0;
        if (in)
            return 0;
    }
    return 1;
}

int gr_aft_tet_valid(gr_aft *a, const int32_t t[4], int32_t base)
{
    if (t[3] == t[0] || t[3] == t[1] || t[3] == t[2])
        return 0;
    if (!(gr_orient3d(AFT_X(a, t[0]), AFT_X(a, t[1]), AFT_X(a, t[2]), AFT_X(a, t[3])) < 0))
        return 0;
    return aft_nodes_ok(a, t) && aft_faces_ok(a, t, base);
}
