/* front_adv.c - the advancing front of one patch (Ito and Nakahashi's
 * direct triangulation; the front logic after Lohner and Parikh 1988).
 *
 * The shortest live front edge a -> b goes first.  In the tangent plane at
 * its midpoint (normal from the background facets under it) the ideal
 * point is the apex of a triangle on a -> b with sides from the local size
 * (bounded by 0.75 and 1.5 times |ab|), projected onto the background
 * patch.  Candidates, in order: front nodes near the ideal point, the
 * point itself, the point pulled toward the edge, then every front node
 * around by quality.  A candidate is valid when, in the tangent plane, the
 * triangle is counter-clockwise, its new sides cross no front edge, no
 * front node lies in it, and at each of its front nodes it fills a part of
 * the unmeshed angle; in 3-D its normal agrees with the background and (in
 * the first tries) it keeps away from the front.  An edge that fails is
 * tried again later, then with every check of distance and quality
 * dropped (the best valid triangle wins), and last the triangles around
 * its two nodes are removed and the front there advances again. */
#include "surf/front_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"

#define FR_TWO_PI 6.28318530717958647692
/* A patch's triangles covering more than this times its background area
 * overlap: the front ran over its own mesh (ilmatar-wing at size 0.02,
 * the leading edge's radius under the size: a front that wrapped round
 * it went back over the meshed side without end) and is given up. */
#define FR_OVERLAP 1.3
/* Removals in a row that never take the patch's triangle count past its
 * best: the front is going round in circles (bench_surf's naca case made
 * and removed the same triangles at a trailing edge for minutes) and is
 * given up at once, so that the retry or the remesher comes soon. */
#define FR_STUCK 400

typedef struct fr_cand {
    double x[3];
    double key;
    double f;     /* FR_LATER: the ideal point's height fraction */
    int32_t node; /* -1: a new point at x; FR_LATER: one not yet placed */
    int32_t bt;
} fr_cand;

/* A new point projected only when its turn comes (the first valid
 * candidate wins in the strict tries: most steps never need it). */
#define FR_LATER (-2)

/* State of one try at one front edge. */
typedef struct fr_try {
    fr_mesh *m;
    int32_t e, a, b; /* the front edge a -> b */
    const double *pa, *pb;
    double o[3], n[3], e1[3], e2[3]; /* tangent frame at the midpoint */
    double A[2], B[2];
    double L, d, R;
    double h;      /* the local size, d before bounding by L */
    int32_t tmid;
    int strict;
    int spread;      /* a gathered edge's sheet turns by 60 to 150 degrees
                        from the frame's: the tangent plane tests may be
                        blind, the new triangle is also tried in 3-D */
    int32_t tiny[2]; /* |ab| far under the size and its front neighbours:
                        those neighbours' other nodes (-1 none) */
    gr_vec nodes; /* int32: front nodes within R */
    gr_vec edges; /* int32: live edges with a node within R */
    gr_vec cand;  /* fr_cand */
} fr_try;

/* ---- small geometry ---- */

static double fr_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void fr_cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double fr_len2(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return fr_dot(d, d);
}

static double fr_len(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(fr_dot(d, d));
}

static void fr_unit(double *a)
{
    double l = sqrt(fr_dot(a, a));
    if (l > 0) {
        a[0] /= l;
        a[1] /= l;
        a[2] /= l;
    }
}

static void fr_to2d(const fr_try *t, const double *x, double *p)
{
    double d[3] = {x[0] - t->o[0], x[1] - t->o[1], x[2] - t->o[2]};
    p[0] = fr_dot(d, t->e1);
    p[1] = fr_dot(d, t->e2);
}

/* Squared distance from p to the segment a-b. */
static double fr_seg_dist2(const double *p, const double *a, const double *b)
{
    double u[3], w[3], f, q[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        w[k] = p[k] - a[k];
    }
    f = fr_dot(u, u) > 0 ? fr_dot(w, u) / fr_dot(u, u) : 0.0;
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    for (k = 0; k < 3; k++)
        q[k] = a[k] + f * u[k];
    return fr_len2(p, q);
}

/* Is p nearer than r to the segment a-b? */
static int fr_seg_near(const double *p, const double *a, const double *b, double r)
{
    return fr_seg_dist2(p, a, b) < r * r;
}

static int fr_sgn(double x)
{
    return (x > 0) - (x < 0);
}

/* Do the closed segments p1-p2 and q1-q2 meet (exact on the 2-D points)? */
static int fr_seg_meet(const double *p1, const double *p2, const double *q1, const double *q2)
{
    int o1 = fr_sgn(gr_orient2d(p1, p2, q1)), o2 = fr_sgn(gr_orient2d(p1, p2, q2));
    int o3, o4, k;
    if (o1 * o2 > 0)
        return 0;
    o3 = fr_sgn(gr_orient2d(q1, q2, p1));
    o4 = fr_sgn(gr_orient2d(q1, q2, p2));
    if (o3 * o4 > 0)
        return 0;
    if (o1 || o2 || o3 || o4)
        return 1;
    for (k = 0; k < 2; k++) { /* collinear: overlapping boxes */
        double plo = fmin(p1[k], p2[k]), phi = fmax(p1[k], p2[k]);
        double qlo = fmin(q1[k], q2[k]), qhi = fmax(q1[k], q2[k]);
        if (phi < qlo || qhi < plo)
            return 0;
    }
    return 1;
}

/* ---- the frame and the neighbourhood ---- */

/* Does front edge e border the sheet of the frame: its normal is less
 * than acos(lim) from the frame's (or unknown)?  The other side of a thin
 * part, a trailing edge inside the patch, faces the other way. */
static int fr_faces(const fr_try *t, const fr_edge *e, double lim)
{
    double d = fr_dot(e->sn, t->n);
    return d > lim || (e->sn[0] == 0 && e->sn[1] == 0 && e->sn[2] == 0);
}

static void fr_frame(fr_try *t)
{
    fr_mesh *m = t->m;
    const fr_edge *fe = FR_E(m, t->e);
    double mid[3], u[3], p[3];
    const double *n0, *na, *nb, *ns = fe->sn;
    int32_t start = fe->side >= 0 ? fe->side : FR_N(m, t->a)->bgtri;
    int k;
    for (k = 0; k < 3; k++)
        mid[k] = 0.5 * (t->pa[k] + t->pb[k]);
    t->tmid = gr_front_project(m, start, mid, p);
    memcpy(t->o, mid, sizeof mid);
    /* the midpoint of an edge on a ridge inside the patch is as near to
     * the other side: the edge's own facet then (the ideal point's
     * projection starts there) */
    if (fe->side >= 0 && fr_dot(gr_front_bg_normal(m, t->tmid), ns) < 0)
        t->tmid = fe->side;
    n0 = gr_front_bg_normal(m, t->tmid);
    na = gr_front_bg_normal(m, FR_N(m, t->a)->bgtri);
    nb = gr_front_bg_normal(m, FR_N(m, t->b)->bgtri);
    /* beside a trailing edge inside the patch (the upper and lower sides
     * a hair apart) the facets under the edge or its nodes may be the
     * other side's: a normal facing away from the edge's sheet is
     * replaced by the sheet's */
    if (fr_dot(ns, ns) > 0) {
        if (fr_dot(n0, ns) < 0)
            n0 = ns;
        if (fr_dot(na, ns) < 0)
            na = ns;
        if (fr_dot(nb, ns) < 0)
            nb = ns;
    }
    for (k = 0; k < 3; k++)
        t->n[k] = 2 * n0[k] + na[k] + nb[k];
    if (!(fr_dot(t->n, t->n) > 1e-12))
        memcpy(t->n, n0, sizeof t->n);
    fr_unit(t->n);
    for (k = 0; k < 3; k++)
        u[k] = t->pb[k] - t->pa[k];
    t->L = sqrt(fr_dot(u, u));
    for (k = 0; k < 3; k++)
        t->e1[k] = u[k] - fr_dot(u, t->n) * t->n[k];
    fr_unit(t->e1);
    fr_cross(t->n, t->e1, t->e2);
    fr_to2d(t, t->pa, t->A);
    fr_to2d(t, t->pb, t->B);
    t->h = gr_front_size(m, t->tmid, p);
    t->d = fmin(fmax(t->h, 0.75 * t->L), 1.5 * t->L);
}

static int fr_gather_one(void *user, int32_t id)
{
    fr_try *t = (fr_try *)user;
    fr_mesh *m = t->m;
    fr_edge *e = FR_E(m, id);
    fr_node *p, *q;
    int np, nq;
    if (e->pos < 0 || e->stamp == m->stamp)
        return GR_OK;
    e->stamp = m->stamp;
    p = FR_N(m, e->a);
    q = FR_N(m, e->b);
    np = fr_len2(p->x, t->o) < t->R * t->R;
    nq = fr_len2(q->x, t->o) < t->R * t->R;
    if (!np && !nq)
        return GR_OK;
    /* a sheet turned by 60 to 150 degrees: the surface folds within R (the
     * far side of a thin trailing edge, past 150, is told apart by the
     * sheet tests) */
    if (!fr_faces(t, e, 0.5) && fr_faces(t, e, -0.87))
        t->spread = 1;
    if (!fr_faces(t, e, 0.0))
        return GR_OK;
    GR_TRY(gr_vec_push_i32(m->ctx, &t->edges, id));
    if (np && p->stamp != m->stamp) {
        p->stamp = m->stamp;
        GR_TRY(gr_vec_push_i32(m->ctx, &t->nodes, e->a));
    }
    if (nq && q->stamp != m->stamp) {
        q->stamp = m->stamp;
        GR_TRY(gr_vec_push_i32(m->ctx, &t->nodes, e->b));
    }
    return GR_OK;
}

/* The live edges of the frame's sheet with a node within R of the
 * midpoint, and those nodes. */
static int fr_gather(fr_try *t)
{
    t->nodes.n = t->edges.n = 0;
    t->spread = 0;
    ++t->m->stamp;
    return gr_front_near_edges(t->m, t->o, t->R, fr_gather_one, t);
}

/* Is front node v (of a gathered edge) near enough the tangent plane to
 * be compared in it? */
static int fr_on_sheet(const fr_try *t, int32_t v)
{
    const fr_node *nd = FR_N(t->m, v);
    double d[3] = {nd->x[0] - t->o[0], nd->x[1] - t->o[1], nd->x[2] - t->o[2]};
    return fabs(fr_dot(d, t->n)) < 0.5 * t->R;
}

/* ---- validity ---- */

static double fr_angle(const fr_try *t, const double *from, const double *to)
{
    double p[2], q[2];
    fr_to2d(t, from, p);
    fr_to2d(t, to, q);
    return atan2(q[1] - p[1], q[0] - p[0]);
}

static double fr_ccw(double from, double to)
{
    double a = to - from;
    while (a < 0)
        a += FR_TWO_PI;
    while (a >= FR_TWO_PI)
        a -= FR_TWO_PI;
    return a;
}

/* Does the wedge at front node v from the direction toward x1
 * counter-clockwise to x2 lie in one unmeshed angle of v: no front edge of
 * v inside it, the first one clockwise from x1 leaving v, the first one
 * counter-clockwise from x2 arriving? */
static int fr_wedge_ok(const fr_try *t, int32_t v, const double *x1, const double *x2)
{
    const fr_mesh *m = t->m;
    const double *xv = FR_N(m, v)->x;
    double t1 = fr_angle(t, xv, x1), t2 = fr_angle(t, xv, x2), w = fr_ccw(t1, t2);
    double best1 = 10, best2 = 10;
    int out1 = 0, in2 = 0, pass, any = 0;
    int32_t l;
    if (!(w > 0) || w >= 0.5 * FR_TWO_PI)
        return 0;
    for (pass = 0; pass < 2; pass++)
        for (l = pass ? FR_N(m, v)->in : FR_N(m, v)->out; l >= 0; l = FR_L(m, l)->next) {
            const fr_edge *e = FR_E(m, FR_L(m, l)->item);
            double th, c1, c2;
            if (e->pos < 0 || !fr_faces(t, e, -0.5))
                continue;
            any = 1;
            th = fr_angle(t, xv, FR_N(m, pass ? e->a : e->b)->x);
            c1 = fr_ccw(th, t1);
            c2 = fr_ccw(t2, th);
            if (c1 > 1e-12 && fr_ccw(t1, th) < w - 1e-12)
                return 0; /* strictly inside the wedge */
            if (c1 < best1 || (c1 == best1 && !pass)) {
                best1 = c1;
                out1 = !pass;
            }
            if (c2 < best2 || (c2 == best2 && pass)) {
                best2 = c2;
                in2 = pass;
            }
        }
    return any && out1 && in2;
}

/* May triangle side u -> v be made: it closes a front edge u -> v, or it
 * is new (no edge of any patch, no ridge, no front edge the other way:
 * two patches that share two border nodes must not both join them). */
static int fr_side_ok(const fr_mesh *m, int32_t u, int32_t v)
{
    int32_t e[2] = {u, v};
    if (gr_front_find_edge(m, u, v) >= 0)
        return 1;
    if (gr_front_find_edge(m, v, u) >= 0 || gr_hash_get(&m->ridge, e) >= 0)
        return 0;
    return gr_front_edge_tris(m, u, v, 1) == 0;
}

/* The new sides b-c, c-a against the front near the edge. */
static int fr_clear(const fr_try *t, int32_t c, const double *x, const double *C)
{
    const fr_mesh *m = t->m;
    size_t i;
    for (i = 0; i < t->edges.n; i++) {
        const fr_edge *e = FR_E(m, GR_VEC_AT(&t->edges, int32_t, i));
        const double *xp = FR_N(m, e->a)->x, *xq = FR_N(m, e->b)->x;
        double P[2], Q[2];
        if (!fr_on_sheet(t, e->a) && !fr_on_sheet(t, e->b))
            continue;
        fr_to2d(t, xp, P);
        fr_to2d(t, xq, Q);
        if (e->a != t->b && e->b != t->b && e->a != c && e->b != c && fr_seg_meet(t->B, C, P, Q))
            return 0;
        if (e->a != t->a && e->b != t->a && e->a != c && e->b != c && fr_seg_meet(C, t->A, P, Q))
            return 0;
        if (c < 0 && (e->a != t->a || e->b != t->b)) {
            /* a new point keeps off the front (a projection may have put
             * it onto the patch border) */
            int touch = e->a == t->a || e->b == t->a || e->a == t->b || e->b == t->b;
            double lim = !t->strict ? 0.1 : touch ? 0.2 : 0.35;
            if (fr_seg_near(x, xp, xq, lim * t->d))
                return 0;
        } else if (c >= 0 && t->strict && e->a != t->a && e->b != t->a && e->a != t->b &&
                   e->b != t->b && e->a != c && e->b != c &&
                   fr_seg_near(x, xp, xq, 0.15 * t->d)) {
            return 0;
        }
    }
    for (i = 0; i < t->nodes.n; i++) {
        int32_t v = GR_VEC_AT(&t->nodes, int32_t, i);
        const double *xv = FR_N(m, v)->x;
        double P[2];
        if (v == t->a || v == t->b || v == c || !fr_on_sheet(t, v))
            continue;
        fr_to2d(t, xv, P);
        if (gr_orient2d(t->A, t->B, P) >= 0 && gr_orient2d(t->B, C, P) >= 0 &&
            gr_orient2d(C, t->A, P) >= 0)
            return 0;
        if (c < 0 && fr_len(xv, x) < (t->strict ? 0.5 : 0.3) * t->d)
            return 0;
        if (t->strict && (fr_seg_near(xv, t->pa, x, 0.2 * t->d) ||
                          fr_seg_near(xv, t->pb, x, 0.2 * t->d)))
            return 0;
    }
    return 1;
}

/* Quality of triangle (a, b, c at x) if valid, else -1. */
static double fr_valid(const fr_try *t, int32_t c, const double *x, int32_t bt)
{
    const fr_mesh *m = t->m;
    double C[2], u[3], w[3], nt[3], ln, q;
    int k;
    if (c == t->a || c == t->b)
        return -1;
    fr_to2d(t, x, C);
    if (!(gr_orient2d(t->A, t->B, C) > 0))
        return -1;
    for (k = 0; k < 3; k++) {
        u[k] = t->pb[k] - t->pa[k];
        w[k] = x[k] - t->pa[k];
    }
    fr_cross(u, w, nt);
    ln = sqrt(fr_dot(nt, nt));
    if (!(ln > 0) || fr_dot(nt, t->n) < (t->strict ? 0.5 : 0.05) * ln ||
        (bt >= 0 && fr_dot(nt, gr_front_bg_normal(m, bt)) < (t->strict ? 0.3 : -0.2) * ln))
        return -1;
    q = gr_tri_quality(t->pa, t->pb, x);
    if (!(q > 0) ||
        (c != t->tiny[0] && c != t->tiny[1] && q < (t->strict ? 0.3 : 1e-6)))
        return -1;
    if (c >= 0 && (!fr_side_ok(m, t->b, c) || !fr_side_ok(m, c, t->a) ||
                   !fr_wedge_ok(t, c, t->pa, t->pb)))
        return -1;
    if (!fr_wedge_ok(t, t->a, t->pb, x) || !fr_wedge_ok(t, t->b, x, t->pa))
        return -1;
    return fr_clear(t, c, x, C) ? q : -1;
}

/* ---- the 3-D check ----
 * Where a gathered edge's sheet turns by 60 to 150 degrees from the
 * frame's (a leading edge of radius far under the size), the tangent-
 * plane tests may not see the mesh on the far side: a triangle
 * about to be made is then also tested, exactly, against the patch's
 * triangles whose boxes meet its own (gr_tri_tri_overlap; the candidate
 * shrunk by 2% about its centroid, since it shares nodes and sides with
 * the mesh).  naca background 0.01 at h 0.22 ran over its own mesh on its
 * first tries and closed at 0.343 x (now after one local retry, 1318
 * triangles); ilmatar-wing at 0.04 closed at 0.49 x (127 k triangles, min
 * angle 18.9; now on the first try, 35.8 k, 22.8). */

typedef struct fr_x3 {
    const fr_mesh *m;
    double tri[9];       /* the shrunk candidate */
    double lo[3], hi[3]; /* its box */
    int hit;
} fr_x3;

static int fr_x3_tri(void *user, int32_t id)
{
    fr_x3 *s = (fr_x3 *)user;
    const int32_t *T = FR_T(s->m, id);
    const double *a = FR_N(s->m, T[0])->x, *b = FR_N(s->m, T[1])->x, *c = FR_N(s->m, T[2])->x;
    double o[9];
    int k;
    if (s->hit)
        return GR_OK;
    for (k = 0; k < 3; k++)
        if (fmax(a[k], fmax(b[k], c[k])) < s->lo[k] || fmin(a[k], fmin(b[k], c[k])) > s->hi[k])
            return GR_OK;
    memcpy(o, a, 3 * sizeof(double));
    memcpy(o + 3, b, 3 * sizeof(double));
    memcpy(o + 6, c, 3 * sizeof(double));
    s->hit = gr_tri_tri_overlap(s->tri, o);
    return GR_OK;
}

/* Does triangle pa, pb, x keep off the patch's triangles (in 3-D)? */
static int fr_clear3d(const fr_mesh *m, const double *pa, const double *pb, const double *x,
                      int *ok)
{
    const double *v[3];
    fr_x3 s;
    double g[3], c[3], r = 0;
    int k, j;
    v[0] = pa;
    v[1] = pb;
    v[2] = x;
    s.m = m;
    s.hit = 0;
    for (j = 0; j < 3; j++)
        g[j] = (v[0][j] + v[1][j] + v[2][j]) / 3.0;
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            s.tri[3 * k + j] = g[j] + 0.98 * (v[k][j] - g[j]);
    for (j = 0; j < 3; j++) {
        s.lo[j] = fmin(s.tri[j], fmin(s.tri[3 + j], s.tri[6 + j]));
        s.hi[j] = fmax(s.tri[j], fmax(s.tri[3 + j], s.tri[6 + j]));
        c[j] = 0.5 * (s.lo[j] + s.hi[j]);
        r = fmax(r, 0.5 * (s.hi[j] - s.lo[j]));
    }
    GR_TRY(gr_front_near_tris(m, c, r, fr_x3_tri, &s));
    *ok = !s.hit;
    return GR_OK;
}

/* ---- candidates ---- */

static int fr_cand_cmp(const void *x, const void *y)
{
    const fr_cand *p = (const fr_cand *)x, *q = (const fr_cand *)y;
    if (p->key != q->key)
        return p->key < q->key ? -1 : 1;
    return (p->node > q->node) - (p->node < q->node);
}

/* The candidates of a try by fr_cand_cmp: a top-down merge sort, halves
 * of n / 2 and the rest, the left one first on ties, as glibc's qsort
 * sorts (so the same order whatever the keys); tmp: n entries.  A call
 * to qsort per try cost about 1400 instructions (a buffer allocated for
 * it each time). */
#define FR_SORT_MAX 64

static void fr_cand_sort(fr_cand *c, size_t n, fr_cand *tmp)
{
    size_t n1 = n / 2, n2 = n - n1, k = 0;
    fr_cand *b1 = c, *b2 = c + n1;
    if (n <= 1)
        return;
    fr_cand_sort(b1, n1, tmp);
    fr_cand_sort(b2, n2, tmp);
    while (n1 > 0 && n2 > 0) {
        if (fr_cand_cmp(b1, b2) <= 0) {
            tmp[k++] = *b1++;
            n1--;
        } else {
            tmp[k++] = *b2++;
            n2--;
        }
    }
    if (n1 > 0)
        memcpy(tmp + k, b1, n1 * sizeof *b1);
    memcpy(c, tmp, (n - n2) * sizeof *c);
}

static int fr_push_node(fr_try *t, int32_t v, double key)
{
    fr_cand c;
    const fr_node *nd = FR_N(t->m, v);
    memcpy(c.x, nd->x, sizeof c.x);
    c.key = key;
    c.f = 0;
    c.node = v;
    /* a ridge node's facet may be the other side's (a trailing edge
     * inside the patch): no facet check */
    c.bt = nd->curve == -1 ? nd->bgtri : -1;
    return gr_vec_push(t->m->ctx, &t->cand, &c);
}

/* The ideal point at a fraction f of the apex height, projected (out,
 * facet returned); *moved: how far the projection took it. */
static int32_t fr_ideal(const fr_try *t, double f, double *out, double *moved)
{
    double ht = sqrt(fmax(t->d * t->d - 0.25 * t->L * t->L, 0.0)), x[3];
    int32_t bt;
    int k;
    for (k = 0; k < 3; k++)
        x[k] = t->o[k] + f * ht * t->e2[k];
    bt = gr_front_project(t->m, t->tmid, x, out);
    *moved = fr_len(x, out) / (f * ht > 0 ? f * ht : 1.0);
    return bt;
}

/* Is x (on background facet bt) within tol of a ridge edge or ridge node
 * of bt: the patch's border, where its mesh's border nodes already are? */
static int fr_on_border(const fr_mesh *m, int32_t bt, const double *x, double tol)
{
    const gr_bg *bg = m->bg;
    const double *xyz = bg->m->xyz;
    int k;
    if (bt < 0)
        return 0;
    for (k = 0; k < 3; k++) {
        int32_t e = bg->tri_edge[3 * bt + k], v = bg->m->tri[3 * bt + k];
        if (bg->edge_ridge[e] &&
            fr_seg_near(x, xyz + 3 * bg->edge[2 * e], xyz + 3 * bg->edge[2 * e + 1], tol))
            return 1;
        if (bg->node_kind[v] != GR_BG_SMOOTH && fr_len(x, xyz + 3 * v) < tol)
            return 1;
    }
    return 0;
}

/* The ideal point as a candidate, unless the projection moved it by half
 * its height or more, or put it on the patch's border: then it fell off
 * the patch (where the mesh already is: a new node on the border of a
 * wall that turns round a sharp leading edge, wbn --full's nacelle, left
 * a second front along the border) or the surface turns too fast for
 * this step. */
static int fr_point_ok(const fr_try *t, const fr_cand *c, double moved)
{
    return moved < 0.5 && !fr_on_border(t->m, c->bt, c->x, 0.05 * t->d);
}

/* Place candidate c (FR_LATER) at its fraction of the apex height: 0
 * when it is no candidate. */
static int fr_place(const fr_try *t, fr_cand *c)
{
    double moved;
    c->bt = fr_ideal(t, c->f, c->x, &moved);
    c->node = -1;
    return fr_point_ok(t, c, moved);
}

/* The ideal point at fraction f of the apex height, to be placed when
 * its turn comes. */
static int fr_push_point(fr_try *t, double f, double key)
{
    fr_cand c;
    memset(&c, 0, sizeof c);
    c.key = key;
    c.f = f;
    c.node = FR_LATER;
    return gr_vec_push(t->m->ctx, &t->cand, &c);
}

/* A loop of three edges is closed first, then a small unmeshed angle at
 * a or b (below 70 degrees): its other front neighbour is the candidate
 * (Lohner and Parikh). */
static int fr_close_angles(fr_try *t)
{
    const fr_mesh *m = t->m;
    double tab = fr_angle(t, t->pa, t->pb), tba = fr_angle(t, t->pb, t->pa);
    double lim = 70.0 / 360.0 * FR_TWO_PI;
    int32_t l;
    for (l = FR_N(m, t->a)->in; l >= 0; l = FR_L(m, l)->next) {
        const fr_edge *e = FR_E(m, FR_L(m, l)->item);
        double w;
        if (e->pos < 0 || e->a == t->b || !fr_faces(t, e, 0.0))
            continue;
        w = fr_ccw(tab, fr_angle(t, t->pa, FR_N(m, e->a)->x));
        if (w > 0 && w < lim)
            GR_TRY(fr_push_node(t, e->a, -2.0 + w));
    }
    for (l = FR_N(m, t->b)->out; l >= 0; l = FR_L(m, l)->next) {
        const fr_edge *e = FR_E(m, FR_L(m, l)->item);
        double w;
        if (e->pos < 0 || e->b == t->a || !fr_faces(t, e, 0.0))
            continue;
        if (gr_front_find_edge(m, e->b, t->a) >= 0) { /* a loop of three */
            GR_TRY(fr_push_node(t, e->b, -3.0));
            continue;
        }
        w = fr_ccw(fr_angle(t, t->pb, FR_N(m, e->b)->x), tba);
        if (w > 0 && w < lim)
            GR_TRY(fr_push_node(t, e->b, -2.0 + w));
    }
    return GR_OK;
}

/* An edge far shorter than the size and than a front neighbour (the
 * border of a strip under the size: tcad-wing's trailing edge, 7.4e-5
 * wide at a size near 1) makes a sliver whatever is done: with that
 * neighbour's other node, closing the angle there, rather than a fan of
 * triangles grading from its length out to the size, which the ridge
 * nodes beside it (at the size) cannot meet. */
static int fr_tiny_edge(fr_try *t)
{
    const fr_mesh *m = t->m;
    int32_t l;
    int pass;
    t->tiny[0] = t->tiny[1] = -1;
    if (!(t->L < 0.1 * t->h))
        return GR_OK;
    for (pass = 0; pass < 2; pass++)
        for (l = pass ? FR_N(m, t->b)->out : FR_N(m, t->a)->in; l >= 0;
             l = FR_L(m, l)->next) {
            const fr_edge *e = FR_E(m, FR_L(m, l)->item);
            int32_t v = pass ? e->b : e->a;
            if (e->pos < 0 || v == t->a || v == t->b || !(e->len > 10.0 * t->L) ||
                !fr_faces(t, e, 0.0))
                continue;
            t->tiny[pass] = v;
            GR_TRY(fr_push_node(t, v, -4.0 - gr_tri_quality(t->pa, t->pb, FR_N(m, v)->x)));
        }
    return GR_OK;
}

/* Candidates in the order they are tried (strict) or all of them
 * (relaxed, the best wins). */
static int fr_candidates(fr_try *t)
{
    const fr_mesh *m = t->m;
    fr_cand ip;
    double moved;
    size_t i;
    t->cand.n = 0;
    GR_TRY(fr_tiny_edge(t));
    GR_TRY(fr_close_angles(t));
    memset(&ip, 0, sizeof ip);
    ip.bt = fr_ideal(t, 1.0, ip.x, &moved);
    ip.key = 0.7;
    ip.node = -1;
    for (i = 0; i < t->nodes.n; i++) {
        int32_t v = GR_VEC_AT(&t->nodes, int32_t, i);
        double dv = fr_len(FR_N(m, v)->x, ip.x);
        if (v != t->a && v != t->b && dv < 0.7 * t->d)
            GR_TRY(fr_push_node(t, v, dv / t->d));
    }
    if (fr_point_ok(t, &ip, moved))
        GR_TRY(gr_vec_push(m->ctx, &t->cand, &ip));
    GR_TRY(fr_push_point(t, 0.6, 0.8));
    GR_TRY(fr_push_point(t, 0.35, 0.9));
    for (i = 0; i < t->nodes.n; i++) {
        int32_t v = GR_VEC_AT(&t->nodes, int32_t, i);
        const double *x = FR_N(m, v)->x;
        if (v != t->a && v != t->b &&
            (fr_len(x, t->o) < 2.0 * t->d || gr_front_find_edge(m, v, t->a) >= 0 ||
             gr_front_find_edge(m, t->b, v) >= 0))
            GR_TRY(fr_push_node(t, v, 2.0 - gr_tri_quality(t->pa, t->pb, x)));
    }
    if (t->cand.n > FR_SORT_MAX)
        qsort(t->cand.data, t->cand.n, sizeof(fr_cand), fr_cand_cmp);
    else if (t->cand.n > 1) {
        fr_cand tmp[FR_SORT_MAX];
        fr_cand_sort((fr_cand *)t->cand.data, t->cand.n, tmp);
    }
    return GR_OK;
}

/* ---- making and unmaking triangles ---- */

static int fr_make(fr_mesh *m, int32_t e, const fr_cand *c, const fr_try *t)
{
    int32_t v = c->node, s[2][2], k, id, T[3], side;
    double sn[3];
    if (v < 0)
        GR_TRY(gr_front_add_node(m, c->x, c->bt, -1, &v));
    T[0] = t->a;
    T[1] = t->b;
    T[2] = v;
    side = gr_front_tri_side(m, T, sn);
    gr_front_kill_edge(m, e);
    s[0][0] = t->b;
    s[0][1] = v;
    s[1][0] = v;
    s[1][1] = t->a;
    for (k = 0; k < 2; k++) {
        int32_t f = gr_front_find_edge(m, s[k][0], s[k][1]);
        if (f >= 0)
            gr_front_kill_edge(m, f);
        else
            GR_TRY(gr_front_add_edge(m, s[k][1], s[k][0], sn, side));
    }
    return gr_front_add_tri(m, t->a, t->b, v, &id);
}

/* Remove the patch's triangles around v, the front taking their place. */
static int fr_unmesh(fr_mesh *m, int32_t v)
{
    int32_t l;
    for (l = FR_N(m, v)->tris; l >= 0; l = FR_L(m, l)->next) {
        int32_t *T = FR_T(m, FR_L(m, l)->item), k, n[3], side;
        double sn[3];
        if (T[0] < 0 || T[3] != m->patch)
            continue;
        memcpy(n, T, sizeof n);
        side = gr_front_tri_side(m, n, sn);
        m->area_made -= gr_front_tri_area(m, T);
        T[0] = -1;
        m->ntri_patch--;
        for (k = 0; k < 3; k++) {
            int32_t u = n[k], w = n[(k + 1) % 3], f = gr_front_find_edge(m, w, u);
            if (f >= 0)
                gr_front_kill_edge(m, f);
            else
                GR_TRY(gr_front_add_edge(m, u, w, sn, side));
        }
    }
    return GR_OK;
}

/* How far the front neighbours of a and b are from the midpoint: they
 * are always candidates (a thin wedge, a tiny edge between long ones). */
static double fr_neighbour_reach(const fr_try *t)
{
    const fr_mesh *m = t->m;
    double r = 0;
    int32_t l;
    for (l = FR_N(m, t->a)->in; l >= 0; l = FR_L(m, l)->next) {
        const fr_edge *e = FR_E(m, FR_L(m, l)->item);
        if (e->pos >= 0 && fr_faces(t, e, 0.0))
            r = fmax(r, fr_len(FR_N(m, e->a)->x, t->o));
    }
    for (l = FR_N(m, t->b)->out; l >= 0; l = FR_L(m, l)->next) {
        const fr_edge *e = FR_E(m, FR_L(m, l)->item);
        if (e->pos >= 0 && fr_faces(t, e, 0.0))
            r = fmax(r, fr_len(FR_N(m, e->b)->x, t->o));
    }
    return r;
}

/* One try at edge e: 1 when a triangle was made. */
static int fr_try_edge(fr_try *t, int32_t e, int relaxed, int *made)
{
    fr_mesh *m = t->m;
    const fr_edge *fe = FR_E(m, e);
    size_t i, best = 0;
    double qbest = -1;
    *made = 0;
    t->e = e;
    t->a = fe->a;
    t->b = fe->b;
    t->pa = FR_N(m, t->a)->x;
    t->pb = FR_N(m, t->b)->x;
    t->strict = !relaxed;
    fr_frame(t);
    t->R = fmax((relaxed ? 3.0 : 2.2) * t->d, 1.1 * fr_neighbour_reach(t));
    GR_TRY(fr_gather(t));
    GR_TRY(fr_candidates(t));
    /* relaxed: the best triangle on an existing node, a new point only
     * when there is none (new points there keep a stuck front going) */
    for (i = 0; i < t->cand.n; i++) {
        fr_cand *c = &GR_VEC_AT(&t->cand, fr_cand, i);
        double q;
        if (c->node == FR_LATER && !fr_place(t, c))
            continue;
        q = fr_valid(t, c->node, c->x, c->bt);
        if (q >= 0 && t->spread) {
            int ok;
            GR_TRY(fr_clear3d(m, t->pa, t->pb, c->x, &ok));
            if (!ok)
                q = -1;
        }
        if (q >= 0 && relaxed && c->node >= 0)
            q += 2.0;
        if (q > qbest) {
            qbest = q;
            best = i;
            if (!relaxed)
                break;
        }
    }
    if (qbest < 0)
        return GR_OK;
    *made = 1;
    return fr_make(m, e, &GR_VEC_AT(&t->cand, fr_cand, best), t);
}

/* The loop of live edges through e (each node leaving by one edge only)
 * into loop; its length, 0 when longer than cap or ambiguous. */
static int32_t fr_loop(const fr_mesh *m, int32_t e, int32_t *loop, int32_t cap)
{
    int32_t n = 0, cur = e;
    do {
        int32_t l, next = -1, count = 0;
        if (n == cap)
            return 0;
        loop[n++] = cur;
        for (l = FR_N(m, FR_E(m, cur)->b)->out; l >= 0; l = FR_L(m, l)->next)
            if (FR_E(m, FR_L(m, l)->item)->pos >= 0) {
                next = FR_L(m, l)->item;
                count++;
            }
        if (count != 1)
            return 0;
        cur = next;
    } while (cur != e);
    return n;
}

/* May fan triangle f->a, f->b, p (p on facet bt) be made? */
static int fr_fan_ok(const fr_mesh *m, const fr_edge *f, const double *p, int32_t bt, int *ok)
{
    const double *pa = FR_N(m, f->a)->x, *pb = FR_N(m, f->b)->x;
    const double *fs = fr_dot(f->sn, f->sn) > 0 ? f->sn
                                                : gr_front_bg_normal(m, FR_N(m, f->a)->bgtri);
    double u[3], w[3], nt[3], gi[3], q[3], ln;
    int32_t bti;
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = pb[k] - pa[k];
        w[k] = p[k] - pa[k];
        gi[k] = (pa[k] + pb[k] + p[k]) / 3.0;
    }
    fr_cross(u, w, nt);
    ln = sqrt(fr_dot(nt, nt));
    /* the background under the triangle's own centroid: a loop folded
     * round a leading edge has its fan's normals as far apart as the
     * upper and lower sides are */
    bti = gr_front_project(m, bt, gi, q);
    if (bti < 0)
        bti = gr_bg_project(m->bg, m->patch, gi, q);
    *ok = 0;
    if (!(ln > 0) || fr_dot(nt, gr_front_bg_normal(m, bti)) < 0.1 * ln ||
        fr_dot(nt, fs) < -0.5 * ln || gr_tri_quality(pa, pb, p) < 0.05)
        return GR_OK;
    return fr_clear3d(m, pa, pb, p, ok);
}

/* Last resort for a small loop (3 to 12 edges) the front could not close:
 * a fan from its centroid projected onto the patch, when every triangle of
 * the fan faces the way the background does under its own centroid, turns
 * by less than 120 degrees from its edge's sheet and keeps off the patch's
 * mesh in 3-D (an end cap thinner than the size: a tube's rounded tip; a
 * loop folded round a leading edge, whose fan faces up and down: naca on
 * a 0.01 background at h 0.22 stalled there and closed on a retry). */
static int fr_close_loop(fr_mesh *m, int32_t e, int *closed)
{
    int32_t loop[12], n = fr_loop(m, e, loop, 12), i, bt, c, id;
    double g[3] = {0, 0, 0}, ns[3] = {0, 0, 0}, p[3], r = 0;
    int k;
    *closed = 0;
    if (n < 3)
        return GR_OK;
    for (i = 0; i < n; i++) {
        const fr_node *nd = FR_N(m, FR_E(m, loop[i])->a);
        const double *nn = gr_front_bg_normal(m, nd->bgtri);
        for (k = 0; k < 3; k++) {
            g[k] += nd->x[k] / n;
            ns[k] += nn[k];
        }
    }
    /* a loop round a tube: its centroid is inside, the cap lies along the
     * nodes' mean normal */
    for (i = 0; i < n; i++)
        r += fr_len(FR_N(m, FR_E(m, loop[i])->a)->x, g) / n;
    if (fr_dot(ns, ns) > 0.01 * n * n) {
        fr_unit(ns);
        for (k = 0; k < 3; k++)
            g[k] += r * ns[k];
    }
    bt = gr_front_project(m, FR_N(m, FR_E(m, e)->a)->bgtri, g, p);
    for (i = 0; i < n; i++) {
        int ok;
        GR_TRY(fr_fan_ok(m, FR_E(m, loop[i]), p, bt, &ok));
        if (!ok)
            return GR_OK;
    }
    GR_TRY(gr_front_add_node(m, p, bt, -1, &c));
    for (i = 0; i < n; i++) {
        const fr_edge *f = FR_E(m, loop[i]);
        int32_t a = f->a, b = f->b;
        gr_front_kill_edge(m, loop[i]);
        GR_TRY(gr_front_add_tri(m, a, b, c, &id));
    }
    *closed = 1;
    return GR_OK;
}

/* Patch area over the smallest size: a bound on the work. */
static double fr_budget(const fr_mesh *m)
{
    double h = m->hscale * (m->sf->hmin > 0 ? m->sf->hmin : 1);
    if (m->shrink.n > 0)
        h *= pow(FR_SHRINK, GR_VEC_AT(&m->shrink, fr_shrink, m->shrink.n - 1).round + 1);
    return fmin(50.0 * (m->area_patch / (0.433 * h * h)) + 20.0 * (double)m->live.n + 1000.0,
                2e8);
}

/* The first live edges of a front that did not close, at debug level. */
static void fr_log_front(fr_mesh *m)
{
    size_t i;
    for (i = 0; i < m->live.n && i < 2000; i++) {
        const fr_edge *e = FR_E(m, GR_VEC_AT(&m->live, int32_t, i));
        const double *p = FR_N(m, e->a)->x, *q = FR_N(m, e->b)->x;
        gr_log(m->ctx, GR_LOG_DEBUG, "surf front: open edge %d -> %d (%.9g %.9g %.9g) (%.9g "
               "%.9g %.9g), %d tries", (int)e->a, (int)e->b, p[0], p[1], p[2], q[0], q[1], q[2],
               (int)e->tries);
    }
    gr_log(m->ctx, GR_LOG_DEBUG, "surf front: %d live edges, %d triangles", (int)m->live.n,
           (int)m->ntri_patch);
}

int gr_front_advance(fr_mesh *m)
{
    fr_try t;
    double budget, steps = 0;
    int32_t e, unmeshed = 0, stuck = 0, ntri_best = 0;
    int rc = GR_OK;
    memset(&t, 0, sizeof t);
    t.m = m;
    m->overlapped = 0;
    budget = fr_budget(m);
    gr_vec_init(&t.nodes, sizeof(int32_t));
    gr_vec_init(&t.edges, sizeof(int32_t));
    gr_vec_init(&t.cand, sizeof(fr_cand));
    while (rc == GR_OK && (e = gr_front_heap_pop(m)) >= 0) {
        fr_edge *fe = FR_E(m, e);
        int made;
        if (fe->pos < 0)
            continue;
        if (m->ntri_patch > ntri_best) {
            ntri_best = m->ntri_patch;
            stuck = 0;
        }
        if (++steps > budget || steps > 10.0 * (m->ntri_patch + (double)m->live.n) + 5e3 ||
            unmeshed > 500 + m->ntri_patch / 4 || stuck > FR_STUCK) {
            const double *x = FR_N(m, fe->a)->x;
            rc = gr_error(m->ctx, GR_EGEOM, "surface front: patch %d does not close near "
                          "(%g, %g, %g)", (int)m->patch + 1, x[0], x[1], x[2]);
            break;
        }
        if (m->area_made > FR_OVERLAP * m->area_patch) {
            const double *x = FR_N(m, fe->a)->x;
            m->overlapped = 1;
            rc = gr_error(m->ctx, GR_EGEOM, "surface front: patch %d overlaps itself near "
                          "(%g, %g, %g)", (int)m->patch + 1, x[0], x[1], x[2]);
            break;
        }
        if (fmod(steps, 20000.0) == 0)
            gr_log(m->ctx, GR_LOG_DEBUG, "surf front: %.0f steps, %d live edges, %d triangles, "
                   "%d removals", steps, (int)m->live.n, (int)m->ntri_patch, (int)unmeshed);
        rc = fr_try_edge(&t, e, fe->tries >= 2, &made);
        if (rc != GR_OK || made)
            continue;
        fe = FR_E(m, e);
        fe->tries++;
        if (fe->tries >= 4) {
            int32_t a = fe->a, b = fe->b;
            int closed = 0;
            rc = fr_close_loop(m, e, &closed);
            if (rc != GR_OK || closed)
                continue;
            fe = FR_E(m, e);
            unmeshed++;
            stuck++;
            rc = fr_unmesh(m, a);
            if (rc == GR_OK)
                rc = fr_unmesh(m, b);
            fe = FR_E(m, e);
            fe->tries = 2;
        }
        if (rc == GR_OK && fe->pos >= 0)
            rc = gr_front_heap_push(m, e);
    }
    if (rc != GR_OK)
        fr_log_front(m);
    if (rc == GR_OK && m->live.n > 0)
        rc = gr_error(m->ctx, GR_EGEOM, "surface front: patch %d left %d front edges open",
                      (int)m->patch + 1, (int)m->live.n);
    if (unmeshed)
        gr_log(m->ctx, GR_LOG_DEBUG, "surf front: patch %d: %d removals", (int)m->patch + 1,
               (int)unmeshed);
    gr_vec_free(m->ctx, &t.nodes);
    gr_vec_free(m->ctx, &t.edges);
    gr_vec_free(m->ctx, &t.cand);
    return rc;
}
