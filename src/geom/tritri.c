/* tritri.c - exact triangle-triangle overlap test and intersection with
 * feature labels (gr_tri_tri_overlap, gr_tri_tri_intersect).
 *
 * Method.  Each vertex is placed against the other triangle's plane with
 * orient3d; three equal strict signs separate the triangles (as in
 * Devillers & Guigue, INRIA RR-4488, 2002, and Moeller 1997).  Otherwise:
 *
 *  - Crossing planes.  T1 n T2 is a segment of the line where the planes
 *    meet, and each of its ends lies on an edge of T1 or T2 that is not in
 *    the other's plane.  So the answer is the set of hits of those edges
 *    with the other triangle (gr_seg_tri_nc, exact).  Every hit carries the
 *    pair (feature of T1, feature of T2) of the open cells (vertex, open
 *    edge, open face) that contain it; a point has exactly one such pair,
 *    so hits found twice (a shared vertex, two crossing edges) are merged by
 *    comparing pairs, never coordinates, and at most two remain.
 *  - Coplanar triangles.  The vertices of T1 n T2 are the vertices of
 *    either triangle inside the other and the proper crossings of an edge
 *    of T1 with an edge of T2, all decided with orient2d on the projection
 *    that drops the normal's largest component; each is an extreme point,
 *    so their number gives the kind.  Only their cyclic order is found in
 *    floating point (angles about their centroid).
 *  - A degenerate (zero-area) triangle is its hull segment, or a point.
 *
 * Decisions are predicate signs and exact coordinate comparisons; only
 * the points are constructed, in floating point.
 */
#include "geom/segtri.h"

#include <math.h>
#include <string.h>

typedef struct tritri_set {
    int n;
    gr_fpt p[8]; /* fa: feature on t1, fb: feature on t2 (loc codes) */
} tritri_set;

static void tritri_add(tritri_set *s, int swap, int f1, int f2, const double xyz[3])
{
    int i;
    if (swap) {
        int t = f1;
        f1 = f2;
        f2 = t;
    }
    for (i = 0; i < s->n; i++)
        if (s->p[i].fa == f1 && s->p[i].fb == f2)
            return;
    if (s->n >= 8)
        return;
    s->p[s->n].fa = f1;
    s->p[s->n].fb = f2;
    memcpy(s->p[s->n].xyz, xyz, sizeof s->p[s->n].xyz);
    s->n++;
}

static int tritri_loc_of_hit(const gr_seg_hit *h)
{
    return h->kind == GR_SEG_INTERIOR ? GR_LOC_FACE
           : h->kind == GR_SEG_VERTEX ? 3 + h->feature
                                      : h->feature;
}

static int tritri_edge_of(int i, int j)
{
    return i + j == 1 ? 0 : i + j == 3 ? 1 : 2;
}

/* loc on a degenerate triangle of the point with segment code f on its hull */
static int tritri_hull_loc(int f, int h0, int h1)
{
    return f == 0 ? 3 + h0 : f == 1 ? 3 + h1 : tritri_edge_of(h0, h1);
}

/* Branch-free: the outcome is data dependent, a mispredicted branch costs
 * more than the few comparisons it would skip. */
static int tritri_box_apart(const double *a, const double *b)
{
    int k, apart = 0;
    for (k = 0; k < 3; k++) {
        double alo = a[k], ahi = a[k], blo = b[k], bhi = b[k];
        alo = a[3 + k] < alo ? a[3 + k] : alo;
        ahi = a[3 + k] > ahi ? a[3 + k] : ahi;
        alo = a[6 + k] < alo ? a[6 + k] : alo;
        ahi = a[6 + k] > ahi ? a[6 + k] : ahi;
        blo = b[3 + k] < blo ? b[3 + k] : blo;
        bhi = b[3 + k] > bhi ? b[3 + k] : bhi;
        blo = b[6 + k] < blo ? b[6 + k] : blo;
        bhi = b[6 + k] > bhi ? b[6 + k] : bhi;
        apart |= (ahi < blo) | (bhi < alo);
    }
    return apart;
}

/* Edges of ta against tb; oa[k] = sign of orient3d(tb, vertex k of ta). */
static int tritri_edges(const double *ta, const double *tb, const int *oa, int swap,
                        tritri_set *s, int stop)
{
    int k;
    for (k = 0; k < 3; k++) {
        int k1 = (k + 1) % 3, fa;
        gr_seg_hit h;
        if (oa[k] * oa[k1] > 0 || (oa[k] == 0 && oa[k1] == 0))
            continue;
        if (gr_seg_tri_nc(ta + 3 * k, ta + 3 * k1, tb, oa[k], oa[k1], &h) == GR_SEG_MISS)
            continue;
        fa = h.seg_end < 0 ? k : 3 + (h.seg_end == 0 ? k : k1);
        tritri_add(s, swap, fa, tritri_loc_of_hit(&h), h.xyz);
        if (stop)
            return 1;
    }
    return 0;
}

/* td degenerate, tn not; od[k] = sign of orient3d(tn, vertex k of td). */
static void tritri_degenerate(const double *td, const double *tn, const int *od, int swap,
                              tritri_set *s)
{
    int h0, h1, sa, sb, axis, sg;
    gr_tri_hull(td, &h0, &h1);
    sa = od[h0];
    sb = od[h1];
    if (sa * sb > 0)
        return;
    if (sa || sb) {
        gr_seg_hit h;
        if (h0 == h1)
            return;
        if (gr_seg_tri_nc(td + 3 * h0, td + 3 * h1, tn, sa, sb, &h) == GR_SEG_MISS)
            return;
        tritri_add(s, swap, h.seg_end < 0 ? tritri_edge_of(h0, h1) : 3 + (h.seg_end ? h1 : h0),
                   tritri_loc_of_hit(&h), h.xyz);
        return;
    }
    axis = gr_tri_drop_axis(tn, &sg);
    if (axis < 0)
        return; /* not reached */
    {
        gr_fpt pt[2];
        int n = gr_seg_tri_coplanar(td + 3 * h0, td + 3 * h1, tn, axis, sg, pt), i;
        for (i = 0; i < n; i++)
            tritri_add(s, swap, tritri_hull_loc(pt[i].fa, h0, h1), pt[i].fb, pt[i].xyz);
    }
}

static void tritri_both_degenerate(const double *t1, const double *t2, tritri_set *s)
{
    int h0, h1, g0, g1, n, i;
    gr_fpt pt[2];
    gr_tri_hull(t1, &h0, &h1);
    gr_tri_hull(t2, &g0, &g1);
    n = gr_seg_seg3(t1 + 3 * h0, t1 + 3 * h1, t2 + 3 * g0, t2 + 3 * g1, pt);
    for (i = 0; i < n; i++)
        tritri_add(s, 0, tritri_hull_loc(pt[i].fa, h0, h1), tritri_hull_loc(pt[i].fb, g0, g1),
                   pt[i].xyz);
}

static double tritri_cross2(const double a[2], const double b[2], const double c[2])
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static void tritri_coplanar(const double *t1, const double *t2, tritri_set *s)
{
    double A[3][2], P[3][2];
    int s1, s2, axis, i, j;
    axis = gr_tri_drop_axis(t1, &s1);
    if (axis < 0)
        return; /* not reached */
    for (i = 0; i < 3; i++) {
        gr_proj_drop(t1 + 3 * i, axis, A[i]);
        gr_proj_drop(t2 + 3 * i, axis, P[i]);
    }
    s2 = gr_sgn(gr_orient2d(P[0], P[1], P[2]));
    if (s2 == 0)
        return; /* t2 coplanar and non-degenerate: not reached */
    for (i = 0; i < 3; i++) {
        int loc = gr_loc_tri_coplanar(t1 + 3 * i, t2, axis, s2);
        if (loc != GR_LOC_OUT)
            tritri_add(s, 0, 3 + i, loc, t1 + 3 * i);
    }
    for (j = 0; j < 3; j++) {
        int loc = gr_loc_tri_coplanar(t2 + 3 * j, t1, axis, s1);
        if (loc != GR_LOC_OUT)
            tritri_add(s, 0, loc, 3 + j, t2 + 3 * j);
    }
    for (i = 0; i < 3; i++) {
        int i1 = (i + 1) % 3;
        for (j = 0; j < 3; j++) {
            int j1 = (j + 1) % 3;
            if (gr_sgn(gr_orient2d(A[i], A[i1], P[j])) * gr_sgn(gr_orient2d(A[i], A[i1], P[j1])) >= 0)
                continue;
            if (gr_sgn(gr_orient2d(P[j], P[j1], A[i])) * gr_sgn(gr_orient2d(P[j], P[j1], A[i1])) >= 0)
                continue;
            {
                double da = tritri_cross2(P[j], P[j1], A[i]), db = tritri_cross2(P[j], P[j1], A[i1]);
                double w = da != db ? da / (da - db) : 0.5, x[3];
                int k;
                if (!(w >= 0))
                    w = 0;
                if (w > 1)
                    w = 1;
                for (k = 0; k < 3; k++)
                    x[k] = w <= 0.5 ? t1[3 * i + k] + w * (t1[3 * i1 + k] - t1[3 * i + k])
                                    : t1[3 * i1 + k] + (1 - w) * (t1[3 * i + k] - t1[3 * i1 + k]);
                tritri_add(s, 0, i, j, x);
            }
        }
    }
    /* cyclic order, in the rotation sense of t1 */
    if (s->n >= 3) {
        double c[2] = {0, 0}, ang[8], q[2];
        int n = s->n, k;
        for (k = 0; k < n; k++) {
            gr_proj_drop(s->p[k].xyz, axis, q);
            c[0] += q[0] / n;
            c[1] += q[1] / n;
        }
        for (k = 0; k < n; k++) {
            gr_proj_drop(s->p[k].xyz, axis, q);
            ang[k] = s1 * atan2(q[1] - c[1], q[0] - c[0]);
        }
        for (i = 1; i < n; i++)
            for (j = i; j > 0 && ang[j] < ang[j - 1]; j--) {
                gr_fpt tp = s->p[j];
                double ta = ang[j];
                s->p[j] = s->p[j - 1];
                ang[j] = ang[j - 1];
                s->p[j - 1] = tp;
                ang[j - 1] = ta;
            }
    }
}

/* A vertex i and a sign f such that f*sd[i] >= 0 >= f*sd[j] for the other
 * two, strictly above both: the vertex alone on its (closed) side. */
static void tritri_alone(const int *sd, int *idx, int *flip)
{
    int i, f;
    for (f = 1; f >= -1; f -= 2)
        for (i = 0; i < 3; i++) {
            int v = f * sd[i], u = f * sd[(i + 1) % 3], w = f * sd[(i + 2) % 3];
            if (v >= 0 && u <= 0 && w <= 0 && v > u && v > w) {
                *idx = i;
                *flip = f;
                return;
            }
        }
    *idx = 0; /* not reached when the signs are neither all equal nor all 0 */
    *flip = 1;
}

/* Devillers-Guigue interval test for crossing planes.  o1, o2 as in
 * tritri_run.  With a alone on the positive side of plane 2 and p alone on
 * the positive side of plane 1 (sides taken along the right-hand normals,
 * side = -orient3d), T1 n L = [X_ca, X_ab] and T2 n L = [Y_pq, Y_pr] in the
 * direction n1 x n2, and X_ab >= Y_pq, Y_pr >= X_ca are the signs of
 * orient3d(p, q, a, b) and orient3d(p, r, c, a).  Closed: zeros touch. */
static int tritri_dg(const double *t1, const double *t2, const int *o1, const int *o2)
{
    int s1[3], s2[3], ia, fa, ip, fp, k;
    const double *a, *b, *c, *p, *q, *r;
    for (k = 0; k < 3; k++) {
        s1[k] = -o1[k];
        s2[k] = -o2[k];
    }
    tritri_alone(s1, &ia, &fa);
    tritri_alone(s2, &ip, &fp);
    a = t1 + 3 * ia;
    b = t1 + 3 * ((ia + 1) % 3);
    c = t1 + 3 * ((ia + 2) % 3);
    p = t2 + 3 * ip;
    q = t2 + 3 * ((ip + 1) % 3);
    r = t2 + 3 * ((ip + 2) % 3);
    if (fa < 0) { /* flip plane 2: swap q and r */
        const double *x = q;
        q = r;
        r = x;
    }
    if (fp < 0) { /* flip plane 1: swap b and c */
        const double *x = b;
        b = c;
        c = x;
    }
    return gr_orient3d(p, q, a, b) >= 0 && gr_orient3d(p, r, c, a) >= 0;
}

/* Fill s with the points bounding t1 n t2; stop after the first one when
 * stop (the overlap test).  Returns s->n. */
static int tritri_run(const double *t1, const double *t2, tritri_set *s, int stop)
{
    int o1[3], o2[3], k, z1, z2, d1 = 0, d2 = 0, sg;
    s->n = 0;
    if (tritri_box_apart(t1, t2))
        return 0;
    for (k = 0; k < 3; k++)
        o2[k] = gr_sgn(gr_orient3d(t1, t1 + 3, t1 + 6, t2 + 3 * k));
    if (o2[0] == o2[1] && o2[1] == o2[2] && o2[0] != 0)
        return 0;
    for (k = 0; k < 3; k++)
        o1[k] = gr_sgn(gr_orient3d(t2, t2 + 3, t2 + 6, t1 + 3 * k));
    if (o1[0] == o1[1] && o1[1] == o1[2] && o1[0] != 0)
        return 0;
    z2 = !o2[0] && !o2[1] && !o2[2];
    z1 = !o1[0] && !o1[1] && !o1[2];
    /* a degenerate triangle puts every point on its "plane" */
    if (z2)
        d1 = gr_tri_drop_axis(t1, &sg) < 0;
    if (z1)
        d2 = gr_tri_drop_axis(t2, &sg) < 0;
    if (d1 && d2)
        tritri_both_degenerate(t1, t2, s);
    else if (d1)
        tritri_degenerate(t1, t2, o1, 0, s);
    else if (d2)
        tritri_degenerate(t2, t1, o2, 1, s);
    else if (z1 || z2)
        tritri_coplanar(t1, t2, s);
    else if (stop || tritri_dg(t1, t2, o1, o2)) /* 2 orient3d reject most */
        if (!tritri_edges(t1, t2, o1, 0, s, stop))
            tritri_edges(t2, t1, o2, 1, s, stop);
    return s->n;
}

/* Overlap from exact orient3d signs (any case the filter below leaves). */
static int tritri_overlap_exact(const double t1[9], const double t2[9])
{
    tritri_set s;
    int o1[3], o2[3], k;
    for (k = 0; k < 3; k++)
        o2[k] = gr_sgn(gr_orient3d(t1, t1 + 3, t1 + 6, t2 + 3 * k));
    if (o2[0] == o2[1] && o2[1] == o2[2] && o2[0] != 0)
        return 0;
    for (k = 0; k < 3; k++)
        o1[k] = gr_sgn(gr_orient3d(t2, t2 + 3, t2 + 6, t1 + 3 * k));
    if (o1[0] == o1[1] && o1[1] == o1[2] && o1[0] != 0)
        return 0;
    if ((o1[0] || o1[1] || o1[2]) && (o2[0] || o2[1] || o2[2]))
        return tritri_dg(t1, t2, o1, o2);
    /* coplanar or degenerate: the general path */
    return tritri_run(t1, t2, &s, 1) > 0;
}

/* Floating-point filter of the orient3d signs (Shewchuk's stage A).  The
 * three plane-side tests against one triangle share its normal
 * n = (b - a) x (c - a): n . (d - a) = -orient3d(a, b, c, d), the same 3x3
 * determinant of rounded differences expanded along another row, so
 * Shewchuk's forward error bound (7 + 56 eps) eps times the permanent holds
 * with the permanent built from the same products; TRITRI_ERR rounds it up
 * and TRITRI_TINY covers underflowed products as in predicates.c.  A value
 * within the bound (zero, coplanar, degenerate, not finite) sends the pair
 * to the exact path, so every decision keeps the sign of gr_orient3d. */
#define TRITRI_EPS (1.0 / 9007199254740992.0)
#define TRITRI_ERR ((8.0 + 64.0 * TRITRI_EPS) * TRITRI_EPS)
#define TRITRI_TINY 0x1p-1018

/* d[k] = n . (tb_k - ta_0) = -orient3d(ta, tb_k); returns 1 when all three
 * signs are certain (then none is zero). */
static int tritri_plane_fast(const double *ta, const double *tb, double *d)
{
    double e1x = ta[3] - ta[0], e1y = ta[4] - ta[1], e1z = ta[5] - ta[2];
    double e2x = ta[6] - ta[0], e2y = ta[7] - ta[1], e2z = ta[8] - ta[2];
    double pxa = e1y * e2z, pxb = e1z * e2y, pya = e1z * e2x, pyb = e1x * e2z;
    double pza = e1x * e2y, pzb = e1y * e2x;
    double nx = pxa - pxb, ny = pya - pyb, nz = pza - pzb;
    double ax = fabs(pxa) + fabs(pxb), ay = fabs(pya) + fabs(pyb), az = fabs(pza) + fabs(pzb);
    int k, ok = 1;
    for (k = 0; k < 3; k++) {
        double fx = tb[3 * k] - ta[0], fy = tb[3 * k + 1] - ta[1], fz = tb[3 * k + 2] - ta[2];
        double afx = fabs(fx), afy = fabs(fy), afz = fabs(fz);
        double det = (fx * nx + fy * ny) + fz * nz;
        double perm = (afx * ax + afy * ay) + afz * az;
        ok &= fabs(det) > TRITRI_ERR * (perm + (afx + afy + afz + 2.0) * TRITRI_TINY);
        d[k] = det;
    }
    return ok;
}

/* orient3d(a, b, c, d): stage A inline, gr_orient3d when it is not sure. */
static double tritri_o3(const double *a, const double *b, const double *c, const double *d)
{
    double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
    double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
    double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
    double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
    double cdxady = cdx * ady, adxcdy = adx * cdy;
    double adxbdy = adx * bdy, bdxady = bdx * ady;
    double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    double perm = (fabs(bdxcdy) + fabs(cdxbdy)) * fabs(adz) +
                  (fabs(cdxady) + fabs(adxcdy)) * fabs(bdz) +
                  (fabs(adxbdy) + fabs(bdxady)) * fabs(cdz);
    if (fabs(det) > TRITRI_ERR * (perm + (fabs(adz) + fabs(bdz) + fabs(cdz) + 2.0) * TRITRI_TINY))
        return det;
    return gr_orient3d(a, b, c, d);
}

/* Vertex order for the interval test from the mask of vertices on the
 * positive side (bit k: vertex k), all signs nonzero and not all equal:
 * [mask][flip] = {alone, next, prev}, next and prev swapped by flip.  The
 * alone vertex is on the positive side for masks 1, 2, 4 (flip of the
 * other triangle's plane 0) and on the negative side for 3, 5, 6. */
static const unsigned char tritri_order[8][2][3] = {
    {{0, 1, 2}, {0, 2, 1}}, {{0, 1, 2}, {0, 2, 1}}, {{1, 2, 0}, {1, 0, 2}},
    {{2, 0, 1}, {2, 1, 0}}, {{2, 0, 1}, {2, 1, 0}}, {{1, 2, 0}, {1, 0, 2}},
    {{0, 1, 2}, {0, 2, 1}}, {{0, 1, 2}, {0, 2, 1}}};
#define TRITRI_NEGALONE(m) ((0x68 >> (m)) & 1) /* masks 3, 5, 6 */

int gr_tri_tri_overlap(const double t1[9], const double t2[9])
{
    double d1[3], d2[3];
    int m1, m2;
    const unsigned char *i1, *i2;
    if (tritri_box_apart(t1, t2))
        return 0;
    if (!tritri_plane_fast(t1, t2, d2))
        return tritri_overlap_exact(t1, t2);
    m2 = (d2[0] > 0.0) | (d2[1] > 0.0) << 1 | (d2[2] > 0.0) << 2;
    if (m2 == 0 || m2 == 7)
        return 0;
    if (!tritri_plane_fast(t2, t1, d1))
        return tritri_overlap_exact(t1, t2);
    m1 = (d1[0] > 0.0) | (d1[1] > 0.0) << 1 | (d1[2] > 0.0) << 2;
    if (m1 == 0 || m1 == 7)
        return 0;
    /* tritri_dg with the sides s = -o = sign(d) */
    i1 = tritri_order[m1][TRITRI_NEGALONE(m2)];
    i2 = tritri_order[m2][TRITRI_NEGALONE(m1)];
    {
        const double *a = t1 + 3 * i1[0], *b = t1 + 3 * i1[1], *c = t1 + 3 * i1[2];
        const double *p = t2 + 3 * i2[0], *q = t2 + 3 * i2[1], *r = t2 + 3 * i2[2];
        return tritri_o3(p, q, a, b) >= 0.0 && tritri_o3(p, r, c, a) >= 0.0;
    }
}

int gr_tri_tri_intersect(const double t1[9], const double t2[9], gr_tri_isect *out)
{
    tritri_set s;
    int n = tritri_run(t1, t2, &s, 0), i;
    if (n > 6)
        n = 6; /* not reached: at most six in exact arithmetic */
    out->npt = n;
    out->kind = n == 0 ? GR_ISECT_NONE
                : n == 1 ? GR_ISECT_POINT
                : n == 2 ? GR_ISECT_SEGMENT
                         : GR_ISECT_POLYGON;
    for (i = 0; i < n; i++) {
        int f1 = s.p[i].fa, f2 = s.p[i].fb;
        gr_isect_point *p = &out->pt[i];
        memcpy(p->xyz, s.p[i].xyz, sizeof p->xyz);
        /* vertices before edges, t1 before t2 */
        if (f1 >= 3 && f1 <= 5) {
            p->tri = 0;
            p->feature = f1;
        } else if (f2 >= 3 && f2 <= 5) {
            p->tri = 1;
            p->feature = f2;
        } else if (f1 >= 0 && f1 <= 2) {
            p->tri = 0;
            p->feature = f1;
        } else {
            p->tri = 1;
            p->feature = f2;
        }
    }
    for (; i < 6; i++) {
        memset(&out->pt[i], 0, sizeof out->pt[i]);
        out->pt[i].tri = -1;
        out->pt[i].feature = -1;
    }
    return out->kind;
}
