/* pairs.c - the pairs of triangles whose boxes meet, by a uniform grid:
 * each triangle's box goes into the cells (twice the mean box size wide)
 * it meets, the cells hashed into buckets filled by a counting sort; a
 * pair that shares cells is visited in one, that of the lower corner of
 * the two boxes' overlap.  Where a triangle would meet more than 16 cells
 * on average (sizes that vary too much) the octree's box queries instead.
 * A bucket's entries go by their boxes' low x, so that a pair's loop stops
 * at the first box that starts beyond its own.  On a uniform surface the grid costs a fifth of the octree's build and
 * queries (the bench_surf coarsening sphere's 18 k triangles: ~40 M
 * instructions against ~120 M). */
#include "mesh/pairs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "mesh/mesh.h"

/* gr_orient3d's filter constants (geom/predicates.c) */
#define PRED_Q_EPS (1.0 / 9007199254740992.0)
#define PRED_Q_SLACK (0x1p10 * ((7.0 + 56.0 * PRED_Q_EPS) * PRED_Q_EPS))

/* An entry: a triangle in one cell, and its box's low x (the bucket's
 * entries go in that order: a pair's loop stops at the first box that
 * starts beyond its own in x). */
typedef struct pr_ent {
    double lo;       /* +inf for NaN: the order stays total */
    int32_t t, c[3]; /* triangle, cell i, j, k */
} pr_ent;

typedef struct pr_grid {
    const double *xyz;
    const int32_t *tri;
    int32_t ntri;
    double lo[3], inv;  /* grid origin, 1 / cell width */
    double *box;        /* 6 per triangle: low, high corner */
    int32_t *ptr;       /* bucket offsets into ent */
    pr_ent *ent;
    uint32_t nbucket;   /* a power of two */
} pr_grid;

/* Monotone in x (x >= lo): all a pair needs to share the cell of its
 * overlap's corner. */
static int32_t pr_cell(const pr_grid *g, double x, int axis)
{
    return (int32_t)((x - g->lo[axis]) * g->inv);
}

static uint32_t pr_bucket(const pr_grid *g, int32_t i, int32_t j, int32_t k)
{
    uint32_t h = (uint32_t)i * 73856093u ^ (uint32_t)j * 19349663u ^ (uint32_t)k * 83492791u;
    return h & (g->nbucket - 1);
}

/* The cells of triangle t's box along each axis: c[0..2] low, c[3..5]
 * high; returns how many. */
static int64_t pr_cells(const pr_grid *g, int32_t t, int32_t c[6])
{
    const double *b = g->box + 6 * (size_t)t;
    int64_t n = 1;
    int k;
    for (k = 0; k < 3; k++) {
        c[k] = pr_cell(g, b[k], k);
        c[3 + k] = pr_cell(g, b[3 + k], k);
        n *= (int64_t)c[3 + k] - c[k] + 1;
    }
    return n;
}

static void pr_box(const pr_grid *g, int32_t t, double *b)
{
    int j, k;
    for (k = 0; k < 3; k++) {
        b[k] = b[3 + k] = g->xyz[3 * (size_t)g->tri[3 * (size_t)t] + k];
        for (j = 1; j < 3; j++) {
            double x = g->xyz[3 * (size_t)g->tri[3 * (size_t)t + j] + k];
            if (x < b[k]) b[k] = x;
            if (x > b[3 + k]) b[3 + k] = x;
        }
    }
}

/* Boxes, cell width and bucket count; 0 when a grid would not pay. */
static int pr_grid_boxes(gr_ctx *ctx, pr_grid *g, int64_t *nent)
{
    double ext = 0;
    int32_t t, c[6];
    int k;
    g->box = (double *)gr_alloc(ctx, 6 * (size_t)g->ntri, sizeof(double));
    if (!g->box)
        return 0;
    for (k = 0; k < 3; k++)
        g->lo[k] = HUGE_VAL;
    for (t = 0; t < g->ntri; t++) {
        double *b = g->box + 6 * (size_t)t, e = 0;
        pr_box(g, t, b);
        for (k = 0; k < 3; k++) {
            if (b[3 + k] - b[k] > e) e = b[3 + k] - b[k];
            if (b[k] < g->lo[k]) g->lo[k] = b[k];
        }
        ext += e;
    }
    g->inv = 0.5 * g->ntri / ext;
    if (!(ext > 0) || !(g->inv < 1e300))
        return 0;
    *nent = 0;
    for (t = 0; t < g->ntri && *nent <= 16 * (int64_t)g->ntri; t++)
        *nent += pr_cells(g, t, c);
    if (*nent > 16 * (int64_t)g->ntri || *nent > (1 << 28))
        return 0;
    for (g->nbucket = 1; g->nbucket < 2 * (uint64_t)*nent; g->nbucket *= 2)
        ;
    return 1;
}

static int pr_ent_cmp(const void *x, const void *y)
{
    const pr_ent *a = (const pr_ent *)x, *b = (const pr_ent *)y;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    return (a->t > b->t) - (a->t < b->t);
}

/* A bucket's n entries by low x (insertion sort for the few). */
static void pr_sort(pr_ent *e, int32_t n)
{
    int32_t i, j;
    if (n > 24) {
        qsort(e, (size_t)n, sizeof *e, pr_ent_cmp);
        return;
    }
    for (i = 1; i < n; i++) {
        pr_ent x = e[i];
        for (j = i; j > 0 && pr_ent_cmp(&e[j - 1], &x) > 0; j--)
            e[j] = e[j - 1];
        e[j] = x;
    }
}

/* The entries by bucket (counting sort), each bucket by low x. */
static int pr_grid_fill(gr_ctx *ctx, pr_grid *g, int64_t nent)
{
    int32_t t, c[6], i, j, k;
    uint32_t b;
    g->ptr = (int32_t *)gr_calloc(ctx, (size_t)g->nbucket + 1, sizeof(int32_t));
    g->ent = (pr_ent *)gr_alloc(ctx, (size_t)nent, sizeof(pr_ent));
    if (!g->ptr || !g->ent)
        return GR_ENOMEM;
    for (t = 0; t < g->ntri; t++) {
        pr_cells(g, t, c);
        for (i = c[0]; i <= c[3]; i++)
            for (j = c[1]; j <= c[4]; j++)
                for (k = c[2]; k <= c[5]; k++)
                    g->ptr[pr_bucket(g, i, j, k) + 1]++;
    }
    for (b = 0; b < g->nbucket; b++)
        g->ptr[b + 1] += g->ptr[b];
    for (t = 0; t < g->ntri; t++) {
        pr_cells(g, t, c);
        for (i = c[0]; i <= c[3]; i++)
            for (j = c[1]; j <= c[4]; j++)
                for (k = c[2]; k <= c[5]; k++) {
                    pr_ent *e = g->ent + g->ptr[pr_bucket(g, i, j, k)]++;
                    double lo = g->box[6 * (size_t)t];
                    e->lo = lo == lo ? lo : HUGE_VAL;
                    e->t = t;
                    e->c[0] = i;
                    e->c[1] = j;
                    e->c[2] = k;
                }
    }
    for (b = g->nbucket; b > 0; b--) /* the fill moved each offset to the next */
        g->ptr[b] = g->ptr[b - 1];
    g->ptr[0] = 0;
    for (b = 0; b < g->nbucket; b++)
        pr_sort(g->ent + g->ptr[b], g->ptr[b + 1] - g->ptr[b]);
    return GR_OK;
}

/* The pairs of bucket b's entries in one cell whose boxes meet, each in
 * the cell of its overlap's lower corner. */
static int pr_grid_bucket(const pr_grid *g, uint32_t b, gr_pair_visit_fn fn, void *user)
{
    int32_t p, q;
    for (p = g->ptr[b]; p < g->ptr[b + 1]; p++) {
        const pr_ent *e = g->ent + p;
        const double *bp = g->box + 6 * (size_t)e->t;
        for (q = p + 1; q < g->ptr[b + 1]; q++) {
            const pr_ent *f = g->ent + q;
            const double *bq;
            int k, ok, rc;
            if (f->lo > bp[3])
                break; /* it and the rest start beyond bp in x */
            ok = e->c[0] == f->c[0] && e->c[1] == f->c[1] && e->c[2] == f->c[2];
            bq = g->box + 6 * (size_t)f->t;
            for (k = 0; k < 3 && ok; k++)
                ok = bp[k] <= bq[3 + k] && bq[k] <= bp[3 + k] &&
                     pr_cell(g, bp[k] > bq[k] ? bp[k] : bq[k], k) == e->c[k];
            if (!ok)
                continue;
            rc = e->t < f->t ? fn(user, e->t, f->t) : fn(user, f->t, e->t);
            if (rc)
                return rc;
        }
    }
    return 0;
}

/* ---- the octree's way ---- */

typedef struct pr_oct {
    int32_t t;
    gr_pair_visit_fn fn;
    void *user;
    int rc;
} pr_oct;

static int pr_oct_visit(void *user, int32_t u)
{
    pr_oct *o = (pr_oct *)user;
    if (u <= o->t)
        return 0;
    o->rc = o->fn(o->user, o->t, u);
    return o->rc != 0;
}

static int pr_octree_pairs(gr_ctx *ctx, const pr_grid *g, gr_pair_visit_fn fn, void *user)
{
    gr_octree *tree;
    pr_oct o;
    GR_TRY(gr_octree_build_tris(ctx, g->xyz, g->tri, g->ntri, &tree));
    o.fn = fn;
    o.user = user;
    o.rc = 0;
    for (o.t = 0; o.t < g->ntri && o.rc == 0; o.t++) {
        double b[6];
        pr_box(g, o.t, b);
        gr_octree_box_tris(tree, b, b + 3, pr_oct_visit, &o);
    }
    gr_octree_free(ctx, tree);
    return o.rc;
}

int gr_tri_box_pairs(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                     gr_pair_visit_fn fn, void *user)
{
    pr_grid g;
    int64_t nent = 0;
    uint32_t b;
    int rc;
    memset(&g, 0, sizeof g);
    g.xyz = xyz;
    g.tri = tri;
    g.ntri = ntri;
    if (ntri < 2)
        return GR_OK;
    if (!pr_grid_boxes(ctx, &g, &nent)) {
        gr_free(ctx, g.box);
        return pr_octree_pairs(ctx, &g, fn, user);
    }
    rc = pr_grid_fill(ctx, &g, nent);
    for (b = 0; b < g.nbucket && rc == GR_OK; b++)
        rc = pr_grid_bucket(&g, b, fn, user);
    gr_free(ctx, g.box);
    gr_free(ctx, g.ptr);
    gr_free(ctx, g.ent);
    return rc;
}

/* Is segment s-p's line, in the plane of axes x, y, strictly between q
 * (on one side) and both r1, r2 (on the other)? */
static int pr_line_parts(const double *s, const double *p, const double *q, const double *r1,
                         const double *r2, int x, int y)
{
    double S[2], P[2], Q[2], R1[2], R2[2], o, o1, o2;
    S[0] = s[x], S[1] = s[y], P[0] = p[x], P[1] = p[y], Q[0] = q[x], Q[1] = q[y];
    R1[0] = r1[x], R1[1] = r1[y], R2[0] = r2[x], R2[1] = r2[y];
    o = gr_orient2d(S, P, Q);
    if (o == 0)
        return 0;
    o1 = gr_orient2d(S, P, R1);
    o2 = gr_orient2d(S, P, R2);
    return o > 0 ? o1 < 0 && o2 < 0 : o1 > 0 && o2 > 0;
}

/* The two axes kept when triangle (o, p, q) is projected along the axis
 * of its normal's largest component (x, y in cyclic order). */
static void pr_drop_axes(const double *o, const double *p, const double *q, int *x, int *y)
{
    double n[3], u[3], w[3];
    int k, ax;
    for (k = 0; k < 3; k++) {
        u[k] = p[k] - o[k];
        w[k] = q[k] - o[k];
    }
    n[0] = fabs(u[1] * w[2] - u[2] * w[1]);
    n[1] = fabs(u[2] * w[0] - u[0] * w[2]);
    n[2] = fabs(u[0] * w[1] - u[1] * w[0]);
    ax = n[0] >= n[1] && n[0] >= n[2] ? 0 : n[1] >= n[2] ? 1 : 2;
    *x = ax == 2 ? 0 : ax + 1;
    *y = *x == 2 ? 0 : *x + 1;
}

/* Triangles A = (s, a1, a2) and B = (s, b1, b2) sharing node s only meet
 * at s when, projected along the axis A's normal is longest on (A's
 * projection exactly non-degenerate: the projection is one-to-one on A),
 * a line through s along one of the four sides at s parts the other
 * nodes: then the projections share s alone, so do A and B.  Two to nine
 * filtered orient2d, where the 3-D tests of coplanar neighbours (a flat
 * wing tip) run the exact orient3d's slowest stage. */
static int pr_apart_at_node(const double *s, const double *a1, const double *a2,
                            const double *b1, const double *b2)
{
    double S[2], P[2], Q[2];
    int x, y;
    pr_drop_axes(s, a1, a2, &x, &y);
    S[0] = s[x], S[1] = s[y], P[0] = a1[x], P[1] = a1[y], Q[0] = a2[x], Q[1] = a2[y];
    if (gr_orient2d(S, P, Q) == 0)
        return 0;
    return pr_line_parts(s, a1, a2, b1, b2, x, y) || pr_line_parts(s, a2, a1, b1, b2, x, y) ||
           pr_line_parts(s, b1, b2, a1, a2, x, y) || pr_line_parts(s, b2, b1, a1, a2, x, y);
}

/* Triangles A = (e0, e1, a) and B = (e0, e1, b) sharing side e0-e1 meet
 * along it only when, projected as in pr_apart_at_node, a and b lie
 * strictly on opposite sides of its line (the fold test's orient3d is
 * zero, its slowest stage, on flat parts). */
static int pr_apart_at_side(const double *e0, const double *e1, const double *a,
                            const double *b)
{
    double S[2], P[2], Q[2], R[2], oa, ob;
    int x, y;
    pr_drop_axes(e0, e1, a, &x, &y);
    S[0] = e0[x], S[1] = e0[y], P[0] = e1[x], P[1] = e1[y];
    Q[0] = a[x], Q[1] = a[y], R[0] = b[x], R[1] = b[y];
    oa = gr_orient2d(S, P, Q);
    ob = gr_orient2d(S, P, R);
    return (oa > 0 && ob < 0) || (oa < 0 && ob > 0);
}

/* gr_orient3d's first, one-branch filter (the same operations, so the
 * same value when it decides): *sure 0 when it does not. */
static double pr_orient3d_quick(const double *a, const double *b, const double *c,
                                const double *d, int *sure)
{
    static const double w = (7.0 + 128.0 * PRED_Q_EPS) * PRED_Q_EPS;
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
    *sure = fabs(det) > w * perm + PRED_Q_SLACK;
    return det;
}

/* Do p and q lie strictly on one side of the plane of (a, b, c), as far as
 * the quick filter tells (0: apart, or not known)? */
static int pr_one_side_quick(const double *a, const double *b, const double *c, const double *p,
                             const double *q)
{
    int sp, sq;
    double s = pr_orient3d_quick(a, b, c, p, &sp), r;
    if (!sp)
        return 0;
    r = pr_orient3d_quick(a, b, c, q, &sq);
    return sq && ((s > 0 && r > 0) || (s < 0 && r < 0));
}

/* Does the line of side p-q of a triangle (third node r), projected on
 * axes x, y, have r strictly on one side and s0, s1, s2 strictly on the
 * other? */
static int pr_side_parts(const double *p, const double *q, const double *r, const double *s0,
                         const double *s1, const double *s2, int x, int y)
{
    double P[2], Q[2], R[2], S[2], o;
    int k;
    const double *s[3];
    s[0] = s0, s[1] = s1, s[2] = s2;
    P[0] = p[x], P[1] = p[y], Q[0] = q[x], Q[1] = q[y], R[0] = r[x], R[1] = r[y];
    o = gr_orient2d(P, Q, R);
    if (o == 0)
        return 0;
    for (k = 0; k < 3; k++) {
        double ok;
        S[0] = s[k][x], S[1] = s[k][y];
        ok = gr_orient2d(P, Q, S);
        if (!(o > 0 ? ok < 0 : ok > 0))
            return 0;
    }
    return 1;
}

/* Do the projections of triangles A and B sharing no node, along the
 * axis of A's normal's largest component, lie strictly apart (a side's
 * line parts them)?  Then so do A and B: coplanar facets (a flat wing
 * tip's fan, bench_surf's naca background) where the exact overlap test
 * takes its slowest path. */
static int pr_apart_projected(const double *a0, const double *a1, const double *a2,
                              const double *b0, const double *b1, const double *b2)
{
    int x, y;
    pr_drop_axes(a0, a1, a2, &x, &y);
    return pr_side_parts(a0, a1, a2, b0, b1, b2, x, y) ||
           pr_side_parts(a1, a2, a0, b0, b1, b2, x, y) ||
           pr_side_parts(a2, a0, a1, b0, b1, b2, x, y) ||
           pr_side_parts(b0, b1, b2, a0, a1, a2, x, y) ||
           pr_side_parts(b1, b2, b0, a0, a1, a2, x, y) ||
           pr_side_parts(b2, b0, b1, a0, a1, a2, x, y);
}

/* Sufficient conditions first, each exact, then gr_tri_pair_improper.
 * A pair sharing one node: proper when either's two other nodes lie
 * strictly on one side of the other's plane (gr_orient3d's filter where it
 * decides: a curved part; the exact orientations later), or when the
 * projection parts them (pr_apart_at_node: flat parts); sharing a side:
 * the second apex off the first's plane (the filter), or the projection
 * (pr_apart_at_side); sharing none: the second strictly on one side of
 * the first's plane (the filter), or the projections apart
 * (pr_apart_projected: coplanar facets). */
int gr_tri_pair_crosses(const double *xyz, const int32_t A[3], const int32_t B[3])
{
    int shared = 0, i, j, ia = 0, ib = 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (A[i] == B[j]) {
                shared++;
                ia = i;
                ib = j;
            }
    if (shared == 2) {
        int ka = 0, kb = 0;
        for (i = 0; i < 3; i++) {
            if (A[i] != B[0] && A[i] != B[1] && A[i] != B[2])
                ka = i;
            if (B[i] != A[0] && B[i] != A[1] && B[i] != A[2])
                kb = i;
        }
        int sure;
        /* B's apex off A's plane: they meet along the side only (the fold
         * test of gr_tri_pair_improper) */
        pr_orient3d_quick(xyz + 3 * (size_t)A[0], xyz + 3 * (size_t)A[1], xyz + 3 * (size_t)A[2],
                          xyz + 3 * (size_t)B[kb], &sure);
        if (sure)
            return 0;
        if (pr_apart_at_side(xyz + 3 * (size_t)A[(ka + 1) % 3], xyz + 3 * (size_t)A[(ka + 2) % 3],
                             xyz + 3 * (size_t)A[ka], xyz + 3 * (size_t)B[kb]))
            return 0;
    }
    if (shared == 1) {
        const double *a0 = xyz + 3 * (size_t)A[0], *a1 = xyz + 3 * (size_t)A[1],
                     *a2 = xyz + 3 * (size_t)A[2], *b0 = xyz + 3 * (size_t)B[0],
                     *b1 = xyz + 3 * (size_t)B[1], *b2 = xyz + 3 * (size_t)B[2];
        const double *pa = xyz + 3 * (size_t)A[(ia + 1) % 3], *qa = xyz + 3 * (size_t)A[(ia + 2) % 3];
        const double *pb = xyz + 3 * (size_t)B[(ib + 1) % 3], *qb = xyz + 3 * (size_t)B[(ib + 2) % 3];
        double s, r;
        /* on a curved part the planes part them at once (the sign is
         * gr_orient3d's when its filter decides): no projection needed */
        if (pr_one_side_quick(a0, a1, a2, pb, qb) || pr_one_side_quick(b0, b1, b2, pa, qa))
            return 0;
        if (pr_apart_at_node(xyz + 3 * (size_t)A[ia], pa, qa, pb, qb))
            return 0;
        s = gr_orient3d(a0, a1, a2, pb);
        r = gr_orient3d(a0, a1, a2, qb);
        if ((s > 0 && r > 0) || (s < 0 && r < 0))
            return 0;
        s = gr_orient3d(b0, b1, b2, pa);
        r = gr_orient3d(b0, b1, b2, qa);
        if ((s > 0 && r > 0) || (s < 0 && r < 0))
            return 0;
    }
    if (shared == 0) {
        const double *a0 = xyz + 3 * (size_t)A[0], *a1 = xyz + 3 * (size_t)A[1],
                     *a2 = xyz + 3 * (size_t)A[2], *b0 = xyz + 3 * (size_t)B[0],
                     *b1 = xyz + 3 * (size_t)B[1], *b2 = xyz + 3 * (size_t)B[2];
        int s0, s1, s2;
        double d0 = pr_orient3d_quick(a0, a1, a2, b0, &s0);
        double d1 = pr_orient3d_quick(a0, a1, a2, b1, &s1);
        double d2 = pr_orient3d_quick(a0, a1, a2, b2, &s2);
        if (s0 && s1 && s2 && ((d0 > 0 && d1 > 0 && d2 > 0) || (d0 < 0 && d1 < 0 && d2 < 0)))
            return 0; /* B strictly on one side of A's plane */
        if (pr_apart_projected(a0, a1, a2, b0, b1, b2))
            return 0;
    }
    return gr_tri_pair_improper(xyz, A, B);
}

/* ---- crossing pairs ---- */

typedef struct pr_cross {
    const double *xyz;
    const int32_t *tri;
    void (*pair)(void *user, int32_t a, int32_t b);
    void *user;
    gr_xcount *out;
} pr_cross;

static int pr_cross_visit(void *user, int32_t a, int32_t b)
{
    pr_cross *c = (pr_cross *)user;
    gr_xcount *x = c->out;
    if (!gr_tri_pair_crosses(c->xyz, c->tri + 3 * (size_t)a, c->tri + 3 * (size_t)b))
        return 0;
    if (x->n++ == 0 || a < x->a || (a == x->a && b < x->b)) {
        x->a = a;
        x->b = b;
    }
    if (c->pair)
        c->pair(c->user, a, b);
    return 0;
}

int gr_tri_crossings(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                     void (*pair)(void *user, int32_t a, int32_t b), void *user,
                     gr_xcount *out)
{
    pr_cross c;
    c.xyz = xyz;
    c.tri = tri;
    c.pair = pair;
    c.user = user;
    c.out = out;
    out->n = 0;
    out->a = out->b = -1;
    return gr_tri_box_pairs(ctx, xyz, tri, ntri, pr_cross_visit, &c);
}
