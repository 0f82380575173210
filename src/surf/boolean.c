/* boolean.c - surface Boolean union of interpenetrating triangulated
 * solids (gr_surf_union): the paper's step "Boolean" for the baseline
 * geometry (wing, pylon, nacelle and body given as separate solids).
 *
 * Method, as in mesh arrangements (Attene's, Zhou et al. 2016) but kept to
 * what a union of a few solids needs:
 *  1. components: triangles connected through nodes; each one closed or
 *     open only on the symmetry plane (checked);
 *  2. candidate pairs from an octree over all triangles, exact
 *     gr_tri_tri_intersect on pairs from different components;
 *  3. every intersection point gets a key from the features that hold it
 *     exactly (a node; an edge crossing a triangle; two crossing edges),
 *     so the two triangles of a pair and the neighbours along the curve
 *     share one node whatever the rounding of its coordinates; points on
 *     an edge are kept per edge, so both triangles of the edge split it
 *     the same way;
 *  4. each cut triangle is triangulated in its plane with its points and
 *     cut segments as constraints (boolean_cdt.c);
 *  5. pieces are grouped by flood fill across uncut edges, each group is
 *     classified by an exact ray-parity test (gr_point_inside) of a point
 *     of its largest piece against every other component (half models:
 *     against the component and its mirror image), groups inside another
 *     solid are dropped;
 *  6. the result is checked: every edge in two triangles running in
 *     opposite directions (or on the symmetry plane), no intersections.
 * Coplanar overlaps, coinciding nodes of different components, edges
 * lying in another component's triangle and curves of three solids
 * crossing inside a triangle are reported as GR_EGEOM. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "core/hash.h"
#include "surf/boolean.h"

typedef struct bln_ep { int32_t u, v, pt; } bln_ep;   /* point on edge u < v */
typedef struct bln_tp { int32_t tri, pt; } bln_tp;    /* point inside a triangle */
typedef struct bln_sg { int32_t tri, a, b, oth; } bln_sg; /* cut segment a < b, with oth */
typedef struct bln_cut { int32_t a, b, pt; } bln_cut;       /* triple point on segment a-b */

typedef struct bln {
    gr_ctx *ctx;
    const gr_mesh *m;
    int32_t sym_axis;
    double sym_value;
    int32_t *comp;  /* per triangle */
    int32_t ncomp;
    gr_hash et;     /* (edge, triangle) -> point */
    gr_hash ee;     /* (edge, edge) -> point */
    gr_vec pts;     /* double[3] of the new points, ids nnode + i */
    gr_vec ep, tp, sg;
    gr_hash pair;   /* (t1, t2) -> index in psg */
    gr_hash triple; /* (t1, t2, t3) -> point */
    gr_vec psg;     /* int32[2]: the segment of each crossing pair */
    gr_vec cuts;    /* bln_cut */
    const int32_t *so_orig; /* while visiting a component's tree */
    char *split_src; /* per input triangle: split */
    char *near_out;  /* per output triangle: from a split triangle */
    int64_t npair;
    int32_t cur;
    int rc;
} bln;

static const double *bln_xyz(const bln *b, int32_t g)
{
    if (g < b->m->nnode)
        return b->m->xyz + 3 * (size_t)g;
    return (const double *)b->pts.data + 3 * (size_t)(g - b->m->nnode);
}

static void bln_corners(const gr_mesh *m, int32_t t, double *x)
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(x + 3 * k, m->xyz + 3 * (size_t)m->tri[3 * t + k], 3 * sizeof(double));
}

/* The projection axis of a triangle (the normal's largest component) and
 * whether the two kept coordinates must swap to keep it counterclockwise. */
static void bln_axis(const double *x, int *ax, int *flip)
{
    double u[3], w[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = x[3 + k] - x[k];
        w[k] = x[6 + k] - x[k];
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    *ax = fabs(n[0]) >= fabs(n[1]) && fabs(n[0]) >= fabs(n[2]) ? 0
          : fabs(n[1]) >= fabs(n[2])                          ? 1
                                                              : 2;
    *flip = n[*ax] < 0.0;
}

static void bln_proj(const double *p, int ax, int flip, double *o)
{
    int x = (ax + 1) % 3, y = (ax + 2) % 3;
    o[0] = p[flip ? y : x];
    o[1] = p[flip ? x : y];
}

/* Where the point p, known to lie on the closed triangle t, lies: 3 + k at
 * vertex k, k on the open edge k, -1 inside (exact). */
static int bln_where(const bln *b, int32_t t, const double *p)
{
    double x[9], q[2], c[6];
    int ax, flip, k;
    bln_corners(b->m, t, x);
    for (k = 0; k < 3; k++)
        if (x[3 * k] == p[0] && x[3 * k + 1] == p[1] && x[3 * k + 2] == p[2])
            return 3 + k;
    bln_axis(x, &ax, &flip);
    for (k = 0; k < 3; k++)
        bln_proj(x + 3 * k, ax, flip, c + 2 * k);
    bln_proj(p, ax, flip, q);
    for (k = 0; k < 3; k++)
        if (gr_orient2d(c + 2 * k, c + 2 * ((k + 1) % 3), q) == 0.0)
            return k;
    return -1;
}

static int bln_push_ep(bln *b, int32_t u, int32_t v, int32_t pt)
{
    bln_ep e;
    e.u = u < v ? u : v;
    e.v = u < v ? v : u;
    e.pt = pt;
    return gr_vec_push(b->ctx, &b->ep, &e);
}

static int bln_push_tp(bln *b, int32_t t, int32_t pt)
{
    bln_tp e;
    e.tri = t;
    e.pt = pt;
    return gr_vec_push(b->ctx, &b->tp, &e);
}

/* A point on an edge of the symmetry plane stays exactly on it. */
static void bln_snap(const bln *b, double *xyz, int32_t u, int32_t v)
{
    int32_t a = b->sym_axis;
    if (a >= 0 && b->m->xyz[3 * (size_t)u + a] == b->sym_value &&
        b->m->xyz[3 * (size_t)v + a] == b->sym_value)
        xyz[a] = b->sym_value;
}

static int bln_new_point(bln *b, const double *xyz, int32_t *g)
{
    if (b->pts.n >= (size_t)(INT32_MAX - b->m->nnode))
        return gr_error(b->ctx, GR_ENOMEM, "boolean: too many intersection points");
    *g = b->m->nnode + (int32_t)b->pts.n;
    return gr_vec_push(b->ctx, &b->pts, xyz);
}

/* Edge u-v (u < v) against the plane of triangle t: a + s (b - a). */
static void bln_edge_plane(const bln *b, int32_t u, int32_t v, int32_t t, double *o)
{
    double x[9], d0, d1, s;
    const double *p = b->m->xyz + 3 * (size_t)u, *q = b->m->xyz + 3 * (size_t)v;
    int k;
    bln_corners(b->m, t, x);
    d0 = gr_orient3d(x, x + 3, x + 6, p);
    d1 = gr_orient3d(x, x + 3, x + 6, q);
    s = d0 / (d0 - d1);
    if (!(s >= 0.0))
        s = 0.0;
    if (s > 1.0)
        s = 1.0;
    for (k = 0; k < 3; k++)
        o[k] = p[k] + s * (q[k] - p[k]);
}

/* A node of one component lying on triangle oth of another. */
static int bln_node_on(bln *b, int32_t node, int32_t oth)
{
    const int32_t *T = b->m->tri + 3 * (size_t)oth;
    int w = bln_where(b, oth, b->m->xyz + 3 * (size_t)node);
    if (w >= 3)
        return gr_error(b->ctx, GR_EGEOM,
                        "boolean: node %d coincides with node %d of another component "
                        "(touching solids are not supported)",
                        (int)node, (int)T[w - 3]);
    if (w >= 0)
        return bln_push_ep(b, T[w], T[(w + 1) % 3], node);
    return bln_push_tp(b, oth, node);
}

/* Edge p-q lies in the plane of t2 and holds the point near xyz where it
 * crosses an edge of t2: which one (exact crossings, the nearest). */
static int bln_coplanar_cross(bln *b, const double *p, const double *q, int32_t t2,
                              const double *xyz, int *j)
{
    double x[9], c[6], pp[2], qq[2], best = HUGE_VAL;
    int ax, flip, k;
    bln_corners(b->m, t2, x);
    bln_axis(x, &ax, &flip);
    for (k = 0; k < 3; k++)
        bln_proj(x + 3 * k, ax, flip, c + 2 * k);
    bln_proj(p, ax, flip, pp);
    bln_proj(q, ax, flip, qq);
    *j = -1;
    for (k = 0; k < 3; k++) {
        const double *f0 = c + 2 * k, *f1 = c + 2 * ((k + 1) % 3);
        double s1 = gr_orient2d(pp, qq, f0), s2 = gr_orient2d(pp, qq, f1);
        double s3 = gr_orient2d(f0, f1, pp), s4 = gr_orient2d(f0, f1, qq), s, d = 0.0;
        int i;
        if (!(((s1 > 0.0 && s2 < 0.0) || (s1 < 0.0 && s2 > 0.0)) &&
              ((s3 > 0.0 && s4 < 0.0) || (s3 < 0.0 && s4 > 0.0))))
            continue;
        s = s3 / (s3 - s4);
        for (i = 0; i < 3; i++) {
            double y = p[i] + s * (q[i] - p[i]) - xyz[i];
            d += y * y;
        }
        if (d < best) {
            best = d;
            *j = k;
        }
    }
    if (*j < 0)
        return gr_error(b->ctx, GR_EGEOM,
                        "boolean: edge of a triangle lies in the plane of triangle %d of "
                        "another component without crossing its edges", (int)t2);
    return GR_OK;
}

/* The edge e of t1 that holds the point also lies on edge j of t2: its
 * index, or -1. */
static int bln_edge_on_edge(bln *b, const int32_t *e, int32_t t2, const double *xyz, int *j)
{
    const int32_t *T = b->m->tri + 3 * (size_t)t2;
    const double *p = b->m->xyz + 3 * (size_t)e[0], *q = b->m->xyz + 3 * (size_t)e[1];
    double x[9];
    bln_corners(b->m, t2, x);
    if (gr_orient3d(x, x + 3, x + 6, p) == 0.0 && gr_orient3d(x, x + 3, x + 6, q) == 0.0)
        return bln_coplanar_cross(b, p, q, t2, xyz, j);
    for (*j = 0; *j < 3; (*j)++)
        if (gr_orient3d(p, q, b->m->xyz + 3 * (size_t)T[*j],
                        b->m->xyz + 3 * (size_t)T[(*j + 1) % 3]) == 0.0)
            return GR_OK;
    *j = -1;
    return GR_OK;
}

/* A point exactly inside triangle t whose rounded coordinates are not
 * strictly inside (in t's projection): the edge it is taken to lie on,
 * so that both triangles of that edge split it; -1 when inside. */
static int bln_rounded_out(const bln *b, int32_t t, const double *xyz)
{
    double x[9], c[6], q[2], best = HUGE_VAL;
    int ax, flip, k, kb = -1;
    bln_corners(b->m, t, x);
    bln_axis(x, &ax, &flip);
    for (k = 0; k < 3; k++)
        bln_proj(x + 3 * k, ax, flip, c + 2 * k);
    bln_proj(xyz, ax, flip, q);
    for (k = 0; k < 3; k++) {
        const double *a = c + 2 * k, *e = c + 2 * ((k + 1) % 3);
        double o = gr_orient2d(a, e, q), d;
        if (o > 0.0)
            continue;
        d = o / sqrt((e[0] - a[0]) * (e[0] - a[0]) + (e[1] - a[1]) * (e[1] - a[1]));
        if (d < best) {
            best = d;
            kb = k;
        }
    }
    return kb;
}

/* The key of the point where edge key[0] < key[1] crosses edge j of the
 * triangle O: the two edges, each ordered, the smaller first, so that the
 * point gets one id whichever triangle of a pair reports it. */
static void bln_ee_key(int32_t *key, const int32_t *O, int j)
{
    int32_t u = O[j] < O[(j + 1) % 3] ? O[j] : O[(j + 1) % 3];
    int32_t v = O[j] < O[(j + 1) % 3] ? O[(j + 1) % 3] : O[j];
    if (u < key[0] || (u == key[0] && v < key[1])) {
        key[2] = key[0];
        key[3] = key[1];
        key[0] = u;
        key[1] = v;
    } else {
        key[2] = u;
        key[3] = v;
    }
}

/* Global id of one labelled intersection point of the pair (t1, t2). */
static int bln_point(bln *b, int32_t t1, int32_t t2, const gr_isect_point *ip, int32_t *g)
{
    int32_t own = ip->tri == 0 ? t1 : t2, oth = ip->tri == 0 ? t2 : t1, key[4], old;
    const int32_t *T = b->m->tri + 3 * (size_t)own;
    int f = ip->feature, j = -1;
    double xyz[3];
    if (f >= 3) {
        *g = T[f - 3];
        return bln_node_on(b, *g, oth);
    }
    key[0] = T[f] < T[(f + 1) % 3] ? T[f] : T[(f + 1) % 3];
    key[1] = T[f] < T[(f + 1) % 3] ? T[(f + 1) % 3] : T[f];
    GR_TRY(bln_edge_on_edge(b, key, oth, ip->xyz, &j));
    if (j >= 0) {
        bln_ee_key(key, b->m->tri + 3 * (size_t)oth, j);
        *g = gr_hash_get(&b->ee, key);
        if (*g >= 0)
            return GR_OK;
        memcpy(xyz, ip->xyz, sizeof xyz);
        bln_snap(b, xyz, key[0], key[1]);
        bln_snap(b, xyz, key[2], key[3]);
        GR_TRY(bln_new_point(b, xyz, g));
        GR_TRY(gr_hash_put(b->ctx, &b->ee, key, *g, &old));
        GR_TRY(bln_push_ep(b, key[0], key[1], *g));
        return bln_push_ep(b, key[2], key[3], *g);
    }
    key[2] = b->m->nnode + oth;
    *g = gr_hash_get(&b->et, key);
    if (*g >= 0)
        return GR_OK;
    bln_edge_plane(b, key[0], key[1], oth, xyz);
    bln_snap(b, xyz, key[0], key[1]);
    GR_TRY(bln_new_point(b, xyz, g));
    GR_TRY(gr_hash_put(b->ctx, &b->et, key, *g, &old));
    GR_TRY(bln_push_ep(b, key[0], key[1], *g));
    j = bln_rounded_out(b, oth, xyz);
    if (j >= 0) {
        const int32_t *O = b->m->tri + 3 * (size_t)oth;
        return bln_push_ep(b, O[j], O[(j + 1) % 3], *g);
    }
    return bln_push_tp(b, oth, *g);
}

static int bln_pair(bln *b, int32_t t1, int32_t t2)
{
    double x1[9], x2[9];
    gr_tri_isect is;
    int32_t g[2];
    int i;
    bln_corners(b->m, t1, x1);
    bln_corners(b->m, t2, x2);
    if (gr_tri_tri_intersect(x1, x2, &is) == GR_ISECT_NONE)
        return GR_OK;
    if (is.kind == GR_ISECT_POLYGON)
        return gr_error(b->ctx, GR_EGEOM,
                        "boolean: triangles %d and %d of different components overlap in "
                        "a common plane (coplanar contact is not supported)",
                        (int)t1, (int)t2);
    for (i = 0; i < is.npt && i < 2; i++)
        GR_TRY(bln_point(b, t1, t2, &is.pt[i], &g[i]));
    if (is.kind == GR_ISECT_SEGMENT && g[0] != g[1]) {
        bln_sg s;
        s.a = g[0] < g[1] ? g[0] : g[1];
        s.b = g[0] < g[1] ? g[1] : g[0];
        int32_t key[2], old;
        s.tri = t1;
        s.oth = t2;
        GR_TRY(gr_vec_push(b->ctx, &b->sg, &s));
        s.tri = t2;
        s.oth = t1;
        GR_TRY(gr_vec_push(b->ctx, &b->sg, &s));
        key[0] = t1;
        key[1] = t2;
        GR_TRY(gr_hash_put(b->ctx, &b->pair, key, (int32_t)b->psg.n, &old));
        key[0] = s.a;
        key[1] = s.b;
        GR_TRY(gr_vec_push(b->ctx, &b->psg, key));
        b->npair++;
    }
    return GR_OK;
}

static void bln_box(const double *x, int n, double *lo, double *hi)
{
    int i, k;
    for (k = 0; k < 3; k++)
        lo[k] = hi[k] = x[k];
    for (i = 1; i < n; i++)
        for (k = 0; k < 3; k++) {
            if (x[3 * i + k] < lo[k]) lo[k] = x[3 * i + k];
            if (x[3 * i + k] > hi[k]) hi[k] = x[3 * i + k];
        }
}

static int bln_cmp_ep(const void *pa, const void *pb)
{
    const bln_ep *a = (const bln_ep *)pa, *b = (const bln_ep *)pb;
    if (a->u != b->u) return a->u < b->u ? -1 : 1;
    if (a->v != b->v) return a->v < b->v ? -1 : 1;
    return (a->pt > b->pt) - (a->pt < b->pt);
}

static int bln_cmp_tp(const void *pa, const void *pb)
{
    const bln_tp *a = (const bln_tp *)pa, *b = (const bln_tp *)pb;
    if (a->tri != b->tri) return a->tri < b->tri ? -1 : 1;
    return (a->pt > b->pt) - (a->pt < b->pt);
}

static int bln_cmp_sg(const void *pa, const void *pb)
{
    const bln_sg *a = (const bln_sg *)pa, *b = (const bln_sg *)pb;
    if (a->tri != b->tri) return a->tri < b->tri ? -1 : 1;
    if (a->a != b->a) return a->a < b->a ? -1 : 1;
    if (a->b != b->b) return a->b < b->b ? -1 : 1;
    return (a->oth > b->oth) - (a->oth < b->oth);
}

static int bln_cmp_cut(const void *pa, const void *pb)
{
    const bln_cut *a = (const bln_cut *)pa, *b = (const bln_cut *)pb;
    if (a->a != b->a) return a->a < b->a ? -1 : 1;
    if (a->b != b->b) return a->b < b->b ? -1 : 1;
    return (a->pt > b->pt) - (a->pt < b->pt);
}

/* Sort a vector and drop repeated entries. */
static void bln_sort_unique(gr_vec *v, int (*cmp)(const void *, const void *))
{
    size_t i, n = 0;
    char *d = (char *)v->data;
    if (v->n == 0)
        return;
    qsort(d, v->n, v->esz, cmp);
    for (i = 0; i < v->n; i++)
        if (n == 0 || cmp(d + (n - 1) * v->esz, d + i * v->esz) != 0)
            memmove(d + (n++) * v->esz, d + i * v->esz, v->esz);
    v->n = n;
}

static int32_t bln_find(int32_t *p, int32_t x)
{
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

/* Components: triangles connected through nodes, numbered 0.. in order of
 * their first triangle. */
static int bln_components(bln *b)
{
    const gr_mesh *m = b->m;
    int32_t *p = (int32_t *)gr_alloc(b->ctx, (size_t)m->nnode, sizeof *p), i, t;
    if (!p)
        return GR_ENOMEM;
    for (i = 0; i < m->nnode; i++)
        p[i] = i;
    for (t = 0; t < m->ntri; t++) {
        int32_t r0 = bln_find(p, m->tri[3 * t]);
        int k;
        for (k = 1; k < 3; k++) {
            int32_t r = bln_find(p, m->tri[3 * t + k]);
            if (r != r0)
                p[r] = r0;
        }
    }
    b->ncomp = 0;
    for (t = 0; t < m->ntri; t++) {
        int32_t r = bln_find(p, m->tri[3 * t]);
        b->comp[t] = r;
    }
    {
        int32_t *id = (int32_t *)gr_alloc(b->ctx, (size_t)m->nnode, sizeof *id);
        if (!id) {
            gr_free(b->ctx, p);
            return GR_ENOMEM;
        }
        for (i = 0; i < m->nnode; i++)
            id[i] = -1;
        for (t = 0; t < m->ntri; t++) {
            if (id[b->comp[t]] < 0)
                id[b->comp[t]] = b->ncomp++;
            b->comp[t] = id[b->comp[t]];
        }
        gr_free(b->ctx, id);
    }
    gr_free(b->ctx, p);
    return GR_OK;
}

/* Every edge in exactly two triangles running it in opposite directions,
 * or in one with both nodes on the symmetry plane.  Returns the number of
 * bad edges (*bad_a, *bad_b: the first), or a negative status. */
static int64_t bln_open_edges(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                              int32_t sym_axis, double sym_value, int32_t *bad_a,
                              int32_t *bad_b)
{
    gr_hash h;
    int32_t *cnt, t, nedge = 0;
    int64_t nbad = 0;
    int rc;
    size_t i;
    *bad_a = *bad_b = -1;
    if (ntri > INT32_MAX / 3)
        return GR_ENOMEM;
    cnt = (int32_t *)gr_calloc(ctx, 3 * (size_t)ntri + 1, 2 * sizeof *cnt);
    if (!cnt)
        return GR_ENOMEM;
    rc = gr_hash_init(ctx, &h, 2, 3 * (size_t)ntri / 2 + 1);
    for (t = 0; rc == GR_OK && t < ntri; t++) {
        int k;
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t e[2], old;
            e[0] = tri[3 * t + k];
            e[1] = tri[3 * t + (k + 1) % 3];
            rc = gr_hash_put(ctx, &h, e, nedge, &old);
            if (old < 0)
                old = nedge++;
            cnt[2 * old]++;
            cnt[2 * old + 1] += e[0] < e[1] ? 1 : -1;
        }
    }
    for (i = 0; rc == GR_OK && i < h.cap; i++) {
        const int32_t *e = h.keys + 2 * i;
        int32_t v = h.vals[i];
        int ok;
        if (e[0] < 0)
            continue;
        ok = cnt[2 * v] == 2 && cnt[2 * v + 1] == 0;
        if (!ok && cnt[2 * v] == 1 && sym_axis >= 0)
            ok = xyz[3 * (size_t)e[0] + sym_axis] == sym_value &&
                 xyz[3 * (size_t)e[1] + sym_axis] == sym_value;
        if (!ok && nbad++ == 0) {
            *bad_a = e[0];
            *bad_b = e[1];
        }
    }
    gr_hash_free(ctx, &h);
    gr_free(ctx, cnt);
    return rc != GR_OK ? rc : nbad;
}

/* ---------------------------------------------- equal constructed points */

/* Two keys can name one point in degenerate contacts (a curve through an
 * edge of the other solid, or an edge crossing an edge): constructed from
 * different planes, the two copies differ by a few rounding errors.
 * Points closer than BLN_MERGE_ULPS units in the last place of the
 * model's largest coordinate, in every axis, become one node (the first
 * made).  They are found through a grid of cells twice that size. */

#define BLN_MERGE_ULPS 64.0

typedef struct bln_px { int64_t q[3]; int32_t i; } bln_px;

static int bln_cmp_px(const void *pa, const void *pb)
{
    const bln_px *a = (const bln_px *)pa, *b = (const bln_px *)pb;
    int k;
    for (k = 0; k < 3; k++)
        if (a->q[k] != b->q[k])
            return a->q[k] < b->q[k] ? -1 : 1;
    return (a->i > b->i) - (a->i < b->i);
}

static double bln_merge_eps(const gr_mesh *m)
{
    double s = 0.0;
    size_t i;
    for (i = 0; i < 3 * (size_t)m->nnode; i++)
        if (fabs(m->xyz[i]) > s)
            s = fabs(m->xyz[i]);
    return s > 0.0 ? BLN_MERGE_ULPS * DBL_EPSILON * s : DBL_MIN;
}

/* The first entry with cell q, or n. */
static size_t bln_px_lower(const bln_px *px, size_t n, const int64_t *q)
{
    size_t lo = 0, hi = n;
    bln_px key;
    memcpy(key.q, q, sizeof key.q);
    key.i = INT32_MIN;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (bln_cmp_px(&px[mid], &key) < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static int32_t bln_root(int32_t *up, int32_t i)
{
    while (up[i] != i)
        i = up[i] = up[up[i]];
    return i;
}

static int bln_close(const double *a, const double *c, double eps)
{
    return fabs(a[0] - c[0]) <= eps && fabs(a[1] - c[1]) <= eps && fabs(a[2] - c[2]) <= eps;
}

/* Join point i with the points of the 27 cells around its own. */
static int bln_join_near(const bln_px *px, size_t n, const double *x, size_t i, double eps,
                         int32_t *up)
{
    int d, dup = 0;
    for (d = 0; d < 27; d++) {
        int64_t q[3];
        size_t j;
        q[0] = px[i].q[0] + d % 3 - 1;
        q[1] = px[i].q[1] + d / 3 % 3 - 1;
        q[2] = px[i].q[2] + d / 9 - 1;
        for (j = bln_px_lower(px, n, q); j < n && px[j].q[0] == q[0] && px[j].q[1] == q[1] &&
                                          px[j].q[2] == q[2]; j++) {
            int32_t a = px[i].i, c = px[j].i, ra, rc;
            if (c >= a || !bln_close(x + 3 * (size_t)a, x + 3 * (size_t)c, eps))
                continue;
            ra = bln_root(up, a);
            rc = bln_root(up, c);
            if (ra != rc) {
                up[ra > rc ? ra : rc] = ra < rc ? ra : rc;
                dup = 1;
            }
        }
    }
    return dup;
}

static void bln_rename(const bln *b, const int32_t *alias, int32_t *g)
{
    if (*g >= b->m->nnode)
        *g = b->m->nnode + alias[*g - b->m->nnode];
}

static void bln_apply_alias(bln *b, const int32_t *alias)
{
    size_t i, n = 0;
    bln_sg *sg = (bln_sg *)b->sg.data;
    int32_t *psg = (int32_t *)b->psg.data;
    for (i = 0; i < b->ep.n; i++)
        bln_rename(b, alias, &((bln_ep *)b->ep.data)[i].pt);
    for (i = 0; i < b->tp.n; i++)
        bln_rename(b, alias, &((bln_tp *)b->tp.data)[i].pt);
    for (i = 0; i < 2 * b->psg.n; i++)
        bln_rename(b, alias, &psg[i]);
    for (i = 0; i < b->sg.n; i++) {
        bln_sg e = sg[i];
        bln_rename(b, alias, &e.a);
        bln_rename(b, alias, &e.b);
        if (e.a == e.b)
            continue;
        sg[n] = e;
        if (e.a > e.b) {
            sg[n].a = e.b;
            sg[n].b = e.a;
        }
        n++;
    }
    b->sg.n = n;
    bln_sort_unique(&b->ep, bln_cmp_ep);
    bln_sort_unique(&b->tp, bln_cmp_tp);
    bln_sort_unique(&b->sg, bln_cmp_sg);
}

static int bln_merge_equal(bln *b)
{
    size_t n = b->pts.n, i;
    const double *x = (const double *)b->pts.data;
    double eps = bln_merge_eps(b->m), cell;
    bln_px *px;
    int32_t *up;
    int dup = 0, k;
    if (n < 2)
        return GR_OK;
    px = (bln_px *)gr_alloc(b->ctx, n, sizeof *px);
    up = (int32_t *)gr_alloc(b->ctx, n, sizeof *up);
    if (!px || !up) {
        gr_free(b->ctx, px);
        gr_free(b->ctx, up);
        return GR_ENOMEM;
    }
    cell = 2.0 * eps;
    for (i = 0; i < n; i++) {
        for (k = 0; k < 3; k++)
            px[i].q[k] = (int64_t)floor(x[3 * i + (size_t)k] / cell);
        px[i].i = (int32_t)i;
        up[i] = (int32_t)i;
    }
    qsort(px, n, sizeof *px, bln_cmp_px);
    for (i = 0; i < n; i++)
        dup |= bln_join_near(px, n, x, i, eps, up);
    if (dup) {
        for (i = 0; i < n; i++)
            up[i] = bln_root(up, (int32_t)i);
        bln_apply_alias(b, up);
    }
    gr_free(b->ctx, px);
    gr_free(b->ctx, up);
    return GR_OK;
}

/* ------------------------------------------------------- triple points */

/* Where three solids meet inside three triangles, their pairwise curves
 * cross: the point where the three planes meet is inserted in all three
 * triangles and splits the three segments.  Found wherever two segments
 * of one triangle cross properly (orient2d on the rounded ends). */

static int bln_cross2(const double *p, const double *q, const double *a, const double *c)
{
    double s1 = gr_orient2d(p, q, a), s2 = gr_orient2d(p, q, c);
    double s3 = gr_orient2d(a, c, p), s4 = gr_orient2d(a, c, q);
    return ((s1 > 0.0 && s2 < 0.0) || (s1 < 0.0 && s2 > 0.0)) &&
           ((s3 > 0.0 && s4 < 0.0) || (s3 < 0.0 && s4 > 0.0));
}

static void bln_plane(const gr_mesh *m, int32_t t, double *n, double *d)
{
    double x[9], u[3], w[3];
    int k;
    bln_corners(m, t, x);
    for (k = 0; k < 3; k++) {
        u[k] = x[3 + k] - x[k];
        w[k] = x[6 + k] - x[k];
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    *d = n[0] * x[0] + n[1] * x[1] + n[2] * x[2];
}

static double bln_det3(const double *a, const double *b, const double *c)
{
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/* The point of the three planes (Cramer). */
static int bln_three_planes(bln *b, const int32_t *t, double *xyz)
{
    double n[9], d[3], det, c[9];
    int k, i;
    for (k = 0; k < 3; k++)
        bln_plane(b->m, t[k], n + 3 * k, d + k);
    det = bln_det3(n, n + 3, n + 6);
    if (!(fabs(det) > 0.0))
        return gr_error(b->ctx, GR_EGEOM, "boolean: triangles %d, %d, %d meet along a line",
                        (int)t[0], (int)t[1], (int)t[2]);
    for (i = 0; i < 3; i++) {
        memcpy(c, n, sizeof c);
        for (k = 0; k < 3; k++)
            c[3 * k + i] = d[k];
        xyz[i] = bln_det3(c, c + 3, c + 6) / det;
    }
    return GR_OK;
}

static int bln_push_cut_pt(bln *b, int32_t a, int32_t c, int32_t pt)
{
    bln_cut e;
    e.a = a;
    e.b = c;
    e.pt = pt;
    return gr_vec_push(b->ctx, &b->cuts, &e);
}

static int bln_triple(bln *b, int32_t x, const bln_sg *s1, const bln_sg *s2)
{
    int32_t t[3], key[2], old, g = -1, ip;
    double xyz[3];
    const int32_t *seg3;
    int k;
    t[0] = x;
    t[1] = s1->oth;
    t[2] = s2->oth;
    if (gr_hash_get(&b->triple, t) >= 0)
        return GR_OK;
    key[0] = t[1];
    key[1] = t[2];
    ip = gr_hash_get(&b->pair, key);
    if (ip < 0)
        return gr_error(b->ctx, GR_EGEOM,
                        "boolean: curves of three solids cross in triangle %d but triangles "
                        "%d and %d do not cross (near-degenerate triple point)",
                        (int)x, (int)t[1], (int)t[2]);
    seg3 = (const int32_t *)b->psg.data + 2 * ip;
    {
        /* two of the segments end at one point: the triple point is that
         * point (the third curve passes through an edge point of two) */
        const int32_t sa[3][2] = {{s1->a, s1->b}, {s2->a, s2->b}, {seg3[0], seg3[1]}};
        int i, j;
        for (i = 0; i < 3; i++)
            for (j = i + 1; j < 3; j++)
                for (k = 0; k < 4; k++)
                    if (sa[i][k / 2] == sa[j][k % 2]) {
                        int o = 3 - i - j;
                        g = sa[i][k / 2];
                        GR_TRY(gr_hash_put(b->ctx, &b->triple, t, g, &old));
                        if (sa[o][0] == g || sa[o][1] == g)
                            return GR_OK;
                        return bln_push_cut_pt(b, sa[o][0], sa[o][1], g);
                    }
    }
    GR_TRY(bln_three_planes(b, t, xyz));
    GR_TRY(bln_new_point(b, xyz, &g));
    GR_TRY(gr_hash_put(b->ctx, &b->triple, t, g, &old));
    for (k = 0; k < 3; k++)
        GR_TRY(bln_push_tp(b, t[k], g));
    GR_TRY(bln_push_cut_pt(b, s1->a, s1->b, g));
    GR_TRY(bln_push_cut_pt(b, s2->a, s2->b, g));
    return bln_push_cut_pt(b, seg3[0], seg3[1], g);
}

/* The segments s0..s1-1 of triangle t, pairwise. */
static int bln_triples_of(bln *b, int32_t t, size_t s0, size_t s1)
{
    const bln_sg *sg = (const bln_sg *)b->sg.data;
    double x[9], p[4][2];
    int ax, flip;
    size_t i, j;
    bln_corners(b->m, t, x);
    bln_axis(x, &ax, &flip);
    for (i = s0; i < s1; i++)
        for (j = i + 1; j < s1; j++) {
            if (b->comp[sg[i].oth] == b->comp[sg[j].oth] || sg[i].a == sg[j].a ||
                sg[i].a == sg[j].b || sg[i].b == sg[j].a || sg[i].b == sg[j].b)
                continue;
            bln_proj(bln_xyz(b, sg[i].a), ax, flip, p[0]);
            bln_proj(bln_xyz(b, sg[i].b), ax, flip, p[1]);
            bln_proj(bln_xyz(b, sg[j].a), ax, flip, p[2]);
            bln_proj(bln_xyz(b, sg[j].b), ax, flip, p[3]);
            if (bln_cross2(p[0], p[1], p[2], p[3]))
                GR_TRY(bln_triple(b, t, &sg[i], &sg[j]));
        }
    return GR_OK;
}

static int bln_cmp_d2(const void *pa, const void *pb);

/* Replace every segment holding triple points by its chain. */
static int bln_split_segments(bln *b)
{
    const bln_cut *c;
    gr_vec nsg, par;
    size_t i;
    int rc = GR_OK;
    if (b->cuts.n == 0)
        return GR_OK;
    bln_sort_unique(&b->cuts, bln_cmp_cut);
    c = (const bln_cut *)b->cuts.data;
    gr_vec_init(&nsg, sizeof(bln_sg));
    gr_vec_init(&par, 2 * sizeof(double));
    for (i = 0; rc == GR_OK && i < b->sg.n; i++) {
        bln_sg s = ((const bln_sg *)b->sg.data)[i], o;
        size_t lo = 0, hi = b->cuts.n, k;
        const double *pa = bln_xyz(b, s.a), *pb = bln_xyz(b, s.b);
        int32_t prev = s.a;
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (c[mid].a < s.a || (c[mid].a == s.a && c[mid].b < s.b))
                lo = mid + 1;
            else
                hi = mid;
        }
        par.n = 0;
        for (k = lo; rc == GR_OK && k < b->cuts.n && c[k].a == s.a && c[k].b == s.b; k++) {
            const double *q = bln_xyz(b, c[k].pt);
            double r[2];
            r[0] = (q[0] - pa[0]) * (pb[0] - pa[0]) + (q[1] - pa[1]) * (pb[1] - pa[1]) +
                   (q[2] - pa[2]) * (pb[2] - pa[2]);
            r[1] = (double)c[k].pt;
            rc = gr_vec_push(b->ctx, &par, r);
        }
        if (par.n > 1)
            qsort(par.data, par.n, par.esz, bln_cmp_d2);
        o = s;
        for (k = 0; rc == GR_OK && k <= par.n; k++) {
            int32_t nx = k < par.n ? (int32_t)((const double *)par.data)[2 * k + 1] : s.b;
            o.a = prev < nx ? prev : nx;
            o.b = prev < nx ? nx : prev;
            rc = gr_vec_push(b->ctx, &nsg, &o);
            prev = nx;
        }
    }
    gr_vec_free(b->ctx, &par);
    if (rc != GR_OK) {
        gr_vec_free(b->ctx, &nsg);
        return rc;
    }
    gr_vec_free(b->ctx, &b->sg);
    b->sg = nsg;
    bln_sort_unique(&b->sg, bln_cmp_sg);
    return GR_OK;
}

static int bln_triples(bln *b)
{
    const bln_sg *sg = (const bln_sg *)b->sg.data;
    size_t i = 0;
    while (i < b->sg.n) {
        size_t j = i;
        while (j < b->sg.n && sg[j].tri == sg[i].tri)
            j++;
        if (j - i > 1)
            GR_TRY(bln_triples_of(b, sg[i].tri, i, j));
        sg = (const bln_sg *)b->sg.data;
        i = j;
    }
    return bln_split_segments(b);
}

/* ------------------------------------------------------------ splitting */

typedef struct bln_split {
    gr_bln_cdt cdt;
    gr_vec lg;     /* int32: local vertex -> global id */
    gr_vec lab;    /* int32: -1 inside, k on edge k, 3 + k corner k */
    gr_vec chain;  /* int32: border vertices, chain_at[k] .. chain_at[k+1] */
    gr_vec sortv;  /* double[2]: (parameter, global) */
    gr_vec map;    /* int32[2]: (global, local) sorted */
    gr_vec piece;  /* int32[3] global ids of the output triangles */
    gr_vec src;    /* int32 source triangle */
    gr_vec cut;    /* int32[2] cut edges (global) */
    size_t chain_at[4];
} bln_split;

static int bln_cmp_d2(const void *pa, const void *pb)
{
    const double *a = (const double *)pa, *b = (const double *)pb;
    return (a[0] > b[0]) - (a[0] < b[0]);
}

static int bln_cmp_i2(const void *pa, const void *pb)
{
    const int32_t *a = (const int32_t *)pa, *b = (const int32_t *)pb;
    return (a[0] > b[0]) - (a[0] < b[0]);
}

/* First entry of the sorted ep with (u, v) >= (u, v) given. */
static size_t bln_ep_lower(const gr_vec *ep, int32_t u, int32_t v)
{
    const bln_ep *e = (const bln_ep *)ep->data;
    size_t lo = 0, hi = ep->n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (e[mid].u < u || (e[mid].u == u && e[mid].v < v))
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static int bln_local(bln_split *s, const double *p, int ax, int flip, int32_t g, int32_t lab,
                     gr_ctx *ctx, int32_t *id)
{
    double q[2];
    bln_proj(p, ax, flip, q);
    GR_TRY(gr_bln_cdt_vertex(ctx, &s->cdt, q, id));
    GR_TRY(gr_vec_push_i32(ctx, &s->lg, g));
    return gr_vec_push_i32(ctx, &s->lab, lab);
}

/* Border: the points of edge k in order from corner k, each splitting. */
static int bln_border(bln *b, bln_split *s, const int32_t *T, int k, int ax, int flip)
{
    int32_t u = T[k], v = T[(k + 1) % 3], lo = u < v ? u : v, hi = u < v ? v : u;
    const bln_ep *e = (const bln_ep *)b->ep.data;
    const double *a = bln_xyz(b, u), *c = bln_xyz(b, v);
    size_t i = bln_ep_lower(&b->ep, lo, hi), n;
    int32_t prev = k, id;
    double d[3];
    d[0] = c[0] - a[0];
    d[1] = c[1] - a[1];
    d[2] = c[2] - a[2];
    s->sortv.n = 0;
    for (; i < b->ep.n && e[i].u == lo && e[i].v == hi; i++) {
        const double *p = bln_xyz(b, e[i].pt);
        double r[2];
        r[0] = (p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1] + (p[2] - a[2]) * d[2];
        r[1] = (double)e[i].pt;
        GR_TRY(gr_vec_push(b->ctx, &s->sortv, r));
    }
    if (s->sortv.n > 1)
        qsort(s->sortv.data, s->sortv.n, s->sortv.esz, bln_cmp_d2);
    s->chain_at[k] = s->chain.n;
    GR_TRY(gr_vec_push_i32(b->ctx, &s->chain, k));
    for (n = 0; n < s->sortv.n; n++) {
        int32_t g = (int32_t)((double *)s->sortv.data)[2 * n + 1];
        GR_TRY(bln_local(s, bln_xyz(b, g), ax, flip, g, k, b->ctx, &id));
        GR_TRY(gr_bln_cdt_split_border(b->ctx, &s->cdt, prev, (k + 1) % 3, id));
        GR_TRY(gr_vec_push_i32(b->ctx, &s->chain, id));
        prev = id;
    }
    return GR_OK;
}

static int bln_on_closure(int32_t lab, int k)
{
    return lab == k || lab == 3 + k || lab == 3 + (k + 1) % 3;
}

static int32_t bln_to_local(const bln_split *s, int32_t g)
{
    const int32_t *m = (const int32_t *)s->map.data;
    size_t lo = 0, hi = s->map.n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (m[2 * mid] < g)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < s->map.n && m[2 * lo] == g ? m[2 * lo + 1] : -1;
}

static int bln_push_cut(gr_ctx *ctx, bln_split *s, int32_t ga, int32_t gb)
{
    int32_t e[2];
    e[0] = ga;
    e[1] = gb;
    return gr_vec_push(ctx, &s->cut, e);
}

/* A cut segment along the border of edge k: its chain edges are cut. */
static int bln_border_cut(gr_ctx *ctx, bln_split *s, int k, int32_t la, int32_t lb)
{
    const int32_t *ch = (const int32_t *)s->chain.data, *lg = (const int32_t *)s->lg.data;
    size_t i0 = s->chain_at[k], i1 = s->chain_at[k + 1], i, ia = SIZE_MAX, ib = SIZE_MAX;
    for (i = i0; i <= i1; i++) {
        int32_t l = i < i1 ? ch[i] : (k + 1) % 3;
        if (l == la) ia = i;
        if (l == lb) ib = i;
    }
    if (ia == SIZE_MAX || ib == SIZE_MAX)
        return gr_error(ctx, GR_EFAIL, "boolean: a cut point of a border is not on it");
    if (ia > ib) {
        i = ia;
        ia = ib;
        ib = i;
    }
    for (i = ia; i < ib; i++) {
        int32_t l0 = ch[i], l1 = i + 1 < i1 ? ch[i + 1] : (k + 1) % 3;
        GR_TRY(bln_push_cut(ctx, s, lg[l0], lg[l1]));
    }
    return GR_OK;
}

static int bln_constraints(bln *b, bln_split *s, size_t s0, size_t s1, int32_t t)
{
    const bln_sg *sg = (const bln_sg *)b->sg.data;
    const int32_t *lab = (const int32_t *)s->lab.data, *lg;
    size_t i, nv = s->lg.n;
    int32_t e[2];
    s->map.n = 0;
    for (i = 0; i < nv; i++) {
        e[0] = ((const int32_t *)s->lg.data)[i];
        e[1] = (int32_t)i;
        GR_TRY(gr_vec_push(b->ctx, &s->map, e));
    }
    qsort(s->map.data, s->map.n, s->map.esz, bln_cmp_i2);
    for (i = s0; i < s1; i++) {
        int32_t la = bln_to_local(s, sg[i].a), lb = bln_to_local(s, sg[i].b);
        int k, along = -1;
        if (la < 0 || lb < 0)
            return gr_error(b->ctx, GR_EFAIL,
                            "boolean: an end of a cut segment of triangle %d was not "
                            "registered on it", (int)t);
        for (k = 0; k < 3; k++)
            if (bln_on_closure(lab[la], k) && bln_on_closure(lab[lb], k))
                along = k;
        if (along >= 0)
            GR_TRY(bln_border_cut(b->ctx, s, along, la, lb));
        else
            GR_TRY(gr_bln_cdt_constrain(b->ctx, &s->cdt, la, lb));
    }
    lg = (const int32_t *)s->lg.data;
    for (i = 0; i < s->cdt.cons.n; i++) {
        const int32_t *c = (const int32_t *)s->cdt.cons.data + 2 * i;
        GR_TRY(bln_push_cut(b->ctx, s, lg[c[0]], lg[c[1]]));
    }
    return GR_OK;
}

static int bln_emit(gr_ctx *ctx, bln_split *s, const int32_t *v, int32_t t)
{
    GR_TRY(gr_vec_push(ctx, &s->piece, v));
    return gr_vec_push_i32(ctx, &s->src, t);
}

/* Point g is already on an edge of T: two points that were merged
 * because their rounded coordinates are equal, one found inside the
 * triangle and one on its edge. */
static int bln_on_border(const bln *b, const int32_t *T, int32_t g)
{
    const bln_ep *e = (const bln_ep *)b->ep.data;
    int k;
    for (k = 0; k < 3; k++) {
        int32_t u = T[k], v = T[(k + 1) % 3], lo = u < v ? u : v, hi = u < v ? v : u;
        size_t i = bln_ep_lower(&b->ep, lo, hi);
        for (; i < b->ep.n && e[i].u == lo && e[i].v == hi; i++)
            if (e[i].pt == g)
                return 1;
    }
    return 0;
}

/* Split triangle t by its points and segments. */
static int bln_split_tri(bln *b, bln_split *s, int32_t t, size_t p0, size_t p1, size_t s0,
                         size_t s1)
{
    const int32_t *T = b->m->tri + 3 * (size_t)t;
    const bln_tp *tp = (const bln_tp *)b->tp.data;
    double x[9], c[6];
    int ax, flip, k;
    size_t i;
    int32_t id;
    bln_corners(b->m, t, x);
    bln_axis(x, &ax, &flip);
    for (k = 0; k < 3; k++)
        bln_proj(x + 3 * k, ax, flip, c + 2 * k);
    if (!(gr_orient2d(c, c + 2, c + 4) > 0.0))
        return gr_error(b->ctx, GR_EGEOM, "boolean: triangle %d has zero area", (int)t);
    GR_TRY(gr_bln_cdt_begin(b->ctx, &s->cdt, c));
    s->lg.n = s->lab.n = s->chain.n = 0;
    for (k = 0; k < 3; k++) {
        GR_TRY(gr_vec_push_i32(b->ctx, &s->lg, T[k]));
        GR_TRY(gr_vec_push_i32(b->ctx, &s->lab, 3 + k));
    }
    for (k = 0; k < 3; k++)
        GR_TRY(bln_border(b, s, T, k, ax, flip));
    s->chain_at[3] = s->chain.n;
    for (i = p0; i < p1; i++) {
        if (bln_on_border(b, T, tp[i].pt))
            continue;
        GR_TRY(bln_local(s, bln_xyz(b, tp[i].pt), ax, flip, tp[i].pt, -1, b->ctx, &id));
        GR_TRY(gr_bln_cdt_insert(b->ctx, &s->cdt, id));
    }
    GR_TRY(bln_constraints(b, s, s0, s1, t));
    for (i = 0; i < s->cdt.tri.n; i++) {
        const gr_bln_lt *L = (const gr_bln_lt *)s->cdt.tri.data + i;
        const int32_t *lg = (const int32_t *)s->lg.data;
        int32_t v[3];
        v[0] = lg[L->v[0]];
        v[1] = lg[L->v[1]];
        v[2] = lg[L->v[2]];
        GR_TRY(bln_emit(b->ctx, s, v, t));
    }
    return GR_OK;
}

static int bln_split_all(bln *b, bln_split *s)
{
    const gr_mesh *m = b->m;
    const bln_tp *tp = (const bln_tp *)b->tp.data;
    const bln_sg *sg = (const bln_sg *)b->sg.data;
    size_t ip = 0, is = 0;
    int32_t t;
    for (t = 0; t < m->ntri; t++) {
        const int32_t *T = m->tri + 3 * (size_t)t;
        size_t p0 = ip, s0 = is;
        int k, any = 0;
        while (ip < b->tp.n && tp[ip].tri == t)
            ip++;
        while (is < b->sg.n && sg[is].tri == t)
            is++;
        for (k = 0; k < 3 && !any; k++) {
            int32_t u = T[k], v = T[(k + 1) % 3], lo = u < v ? u : v, hi = u < v ? v : u;
            size_t i = bln_ep_lower(&b->ep, lo, hi);
            const bln_ep *e = (const bln_ep *)b->ep.data;
            any = i < b->ep.n && e[i].u == lo && e[i].v == hi;
        }
        if (!any && ip == p0 && is == s0)
            GR_TRY(bln_emit(b->ctx, s, T, t));
        else
        {
            b->split_src[t] = 1;
            GR_TRY(bln_split_tri(b, s, t, p0, ip, s0, is));
        }
    }
    return GR_OK;
}

/* ------------------------------------------------------- classification */

typedef struct bln_solids {
    double *xyz;       /* the nodes, then their mirror images */
    int32_t *tri;      /* per component, mirrored triangles reversed */
    int32_t *orig;     /* per entry of tri: the input triangle, -1 for a mirror */
    int32_t *start;    /* ncomp + 1 */
    double *box;       /* 6 per component */
    gr_octree **tree;
} bln_solids;

static void bln_solids_free(gr_ctx *ctx, bln_solids *so, int32_t ncomp)
{
    int32_t c;
    if (so->tree)
        for (c = 0; c < ncomp; c++)
            if (so->tree[c])
                gr_octree_free(ctx, so->tree[c]);
    gr_free(ctx, so->tree);
    gr_free(ctx, so->xyz);
    gr_free(ctx, so->tri);
    gr_free(ctx, so->orig);
    gr_free(ctx, so->start);
    gr_free(ctx, so->box);
    memset(so, 0, sizeof *so);
}

static int bln_solids_make(bln *b, bln_solids *so)
{
    const gr_mesh *m = b->m;
    int mirror = b->sym_axis >= 0;
    size_t nn = (size_t)m->nnode, i;
    int32_t t, c, *fill;
    memset(so, 0, sizeof *so);
    so->xyz = (double *)gr_alloc(b->ctx, (mirror ? 2 : 1) * nn, 3 * sizeof(double));
    so->tri = (int32_t *)gr_alloc(b->ctx, (mirror ? 2 : 1) * (size_t)m->ntri, 3 * sizeof(int32_t));
    so->orig = (int32_t *)gr_alloc(b->ctx, (mirror ? 2 : 1) * (size_t)m->ntri + 1, sizeof(int32_t));
    so->start = (int32_t *)gr_calloc(b->ctx, (size_t)b->ncomp + 2, sizeof(int32_t));
    so->box = (double *)gr_alloc(b->ctx, (size_t)b->ncomp, 6 * sizeof(double));
    so->tree = (gr_octree **)gr_calloc(b->ctx, (size_t)b->ncomp, sizeof *so->tree);
    if (!so->xyz || !so->tri || !so->orig || !so->start || !so->box || !so->tree)
        return GR_ENOMEM;
    memcpy(so->xyz, m->xyz, nn * 3 * sizeof(double));
    if (mirror)
        for (i = 0; i < nn; i++) {
            memcpy(so->xyz + 3 * (nn + i), m->xyz + 3 * i, 3 * sizeof(double));
            so->xyz[3 * (nn + i) + b->sym_axis] = 2.0 * b->sym_value - m->xyz[3 * i + b->sym_axis];
        }
    for (t = 0; t < m->ntri; t++)
        so->start[b->comp[t] + 1] += mirror ? 2 : 1;
    for (c = 0; c < b->ncomp; c++)
        so->start[c + 1] += so->start[c];
    fill = (int32_t *)gr_alloc(b->ctx, (size_t)b->ncomp, sizeof *fill);
    if (!fill)
        return GR_ENOMEM;
    memcpy(fill, so->start, (size_t)b->ncomp * sizeof *fill);
    for (t = 0; t < m->ntri; t++) {
        const int32_t *T = m->tri + 3 * (size_t)t;
        int32_t *o;
        so->orig[fill[b->comp[t]]] = t;
        o = so->tri + 3 * (size_t)fill[b->comp[t]]++;
        o[0] = T[0];
        o[1] = T[1];
        o[2] = T[2];
        if (mirror) {
            so->orig[fill[b->comp[t]]] = -1;
            o = so->tri + 3 * (size_t)fill[b->comp[t]]++;
            o[0] = T[0] + (int32_t)nn;
            o[1] = T[2] + (int32_t)nn;
            o[2] = T[1] + (int32_t)nn;
        }
    }
    gr_free(b->ctx, fill);
    for (c = 0; c < b->ncomp; c++) {
        int32_t n = so->start[c + 1] - so->start[c], j;
        double *lo = so->box + 6 * c, *hi = lo + 3;
        const int32_t *tr = so->tri + 3 * (size_t)so->start[c];
        bln_box(so->xyz + 3 * (size_t)tr[0], 1, lo, hi);
        for (j = 0; j < 3 * n; j++) {
            const double *p = so->xyz + 3 * (size_t)tr[j];
            int k;
            for (k = 0; k < 3; k++) {
                if (p[k] < lo[k]) lo[k] = p[k];
                if (p[k] > hi[k]) hi[k] = p[k];
            }
        }
        GR_TRY(gr_octree_build_tris(b->ctx, so->xyz, tr, n, &so->tree[c]));
    }
    return GR_OK;
}

/* 1 when p lies inside a component other than c. */
static int bln_inside_other(const bln *b, const bln_solids *so, int32_t c, const double *p)
{
    int32_t o;
    for (o = 0; o < b->ncomp; o++) {
        const double *lo = so->box + 6 * o, *hi = lo + 3;
        int r;
        if (o == c || p[0] < lo[0] || p[1] < lo[1] || p[2] < lo[2] || p[0] > hi[0] ||
            p[1] > hi[1] || p[2] > hi[2])
            continue;
        r = gr_point_inside(so->tree[o], p);
        if (r == -1)
            return 2; /* on that surface */
        if (r < 0)
            return gr_error(b->ctx, r, "boolean: inside test failed");
        if (r == 1)
            return 1;
    }
    return 0;
}

static double bln_area2(const bln *b, const int32_t *v, double *centroid)
{
    const double *p = bln_xyz(b, v[0]), *q = bln_xyz(b, v[1]), *r = bln_xyz(b, v[2]);
    double u[3], w[3], n[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = q[k] - p[k];
        w[k] = r[k] - p[k];
        centroid[k] = (p[k] + q[k] + r[k]) / 3.0;
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    return sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

/* Group pieces across uncut edges (union-find into grp). */
static int bln_group(bln *b, const bln_split *s, int32_t *grp)
{
    gr_hash cut, edge;
    const int32_t *P = (const int32_t *)s->piece.data, *src = (const int32_t *)s->src.data;
    int32_t np = (int32_t)s->src.n, i, old;
    size_t j;
    int rc;
    for (i = 0; i < np; i++)
        grp[i] = i;
    GR_TRY(gr_hash_init(b->ctx, &cut, 2, s->cut.n + 1));
    rc = gr_hash_init(b->ctx, &edge, 2, 3 * (size_t)np / 2 + 1);
    for (j = 0; rc == GR_OK && j < s->cut.n; j++)
        rc = gr_hash_put(b->ctx, &cut, (const int32_t *)s->cut.data + 2 * j, 1, &old);
    for (i = 0; rc == GR_OK && i < np; i++) {
        int k;
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t e[2];
            e[0] = P[3 * i + k];
            e[1] = P[3 * i + (k + 1) % 3];
            if (gr_hash_get(&cut, e) >= 0)
                continue;
            rc = gr_hash_put(b->ctx, &edge, e, i, &old);
            if (rc == GR_OK && old >= 0 && b->comp[src[old]] == b->comp[src[i]]) {
                int32_t r0 = bln_find(grp, old), r1 = bln_find(grp, i);
                if (r0 != r1)
                    grp[r1] = r0;
            }
        }
    }
    gr_hash_free(b->ctx, &cut);
    gr_hash_free(b->ctx, &edge);
    return rc;
}

typedef struct bln_ga { int32_t root, i; double area; } bln_ga;

static int bln_cmp_ga(const void *pa, const void *pb)
{
    const bln_ga *a = (const bln_ga *)pa, *b = (const bln_ga *)pb;
    if (a->root != b->root) return a->root < b->root ? -1 : 1;
    if (a->area != b->area) return a->area > b->area ? -1 : 1;
    return (a->i > b->i) - (a->i < b->i);
}

/* The state of the group ga[g0..g1) (pieces by decreasing area): 1 keep,
 * 0 drop, 2 undecided (the centroids of its 16 largest pieces all lie on
 * another solid's surface: a touching or near-degenerate contact). */
static int bln_decide(bln *b, const bln_split *s, const bln_solids *so, const bln_ga *ga,
                      size_t g0, size_t g1, char *state)
{
    const int32_t *P = (const int32_t *)s->piece.data, *src = (const int32_t *)s->src.data;
    size_t k;
    double cen[3];
    for (k = g0; k < g1 && k < g0 + 16; k++) {
        int r;
        bln_area2(b, P + 3 * (size_t)ga[k].i, cen);
        r = bln_inside_other(b, so, b->comp[src[ga[k].i]], cen);
        if (r < 0)
            return r;
        if (r < 2) {
            *state = (char)(r == 0);
            return GR_OK;
        }
    }
    *state = 2;
    return GR_OK;
}

/* keep[i] = 1 for the pieces outside every other component. */
static int bln_classify(bln *b, const bln_split *s, const bln_solids *so, char *keep)
{
    int32_t np = (int32_t)s->src.n, i, *grp, nund = 0;
    const int32_t *P = (const int32_t *)s->piece.data;
    bln_ga *ga;
    double cen[3];
    size_t g0 = 0;
    int rc;
    grp = (int32_t *)gr_alloc(b->ctx, (size_t)np + 1, sizeof *grp);
    ga = (bln_ga *)gr_alloc(b->ctx, (size_t)np + 1, sizeof *ga);
    if (!grp || !ga) {
        gr_free(b->ctx, grp);
        gr_free(b->ctx, ga);
        return GR_ENOMEM;
    }
    rc = bln_group(b, s, grp);
    for (i = 0; rc == GR_OK && i < np; i++) {
        ga[i].root = bln_find(grp, i);
        ga[i].i = i;
        ga[i].area = bln_area2(b, P + 3 * (size_t)i, cen);
    }
    if (rc == GR_OK && np > 1)
        qsort(ga, (size_t)np, sizeof *ga, bln_cmp_ga);
    while (rc == GR_OK && g0 < (size_t)np) {
        size_t g1 = g0, k;
        char st = 0;
        while (g1 < (size_t)np && ga[g1].root == ga[g0].root)
            g1++;
        rc = bln_decide(b, s, so, ga, g0, g1, &st);
        for (k = g0; k < g1; k++)
            keep[ga[k].i] = st;
        nund += st == 2;
        g0 = g1;
    }
    if (rc == GR_OK && nund > 0)
        rc = gr_error(b->ctx, GR_EGEOM,
                      "boolean: %d groups of pieces lie on another solid's surface (touching "
                      "solids are not supported)", (int)nund);
    gr_free(b->ctx, grp);
    gr_free(b->ctx, ga);
    return rc;
}

/* ----------------------------------------------------------------- output */

static int bln_output(bln *b, const bln_split *s, const char *keep, gr_mesh *out)
{
    const gr_mesh *m = b->m;
    const int32_t *P = (const int32_t *)s->piece.data, *src = (const int32_t *)s->src.data;
    int32_t np = (int32_t)s->src.n, ng = m->nnode + (int32_t)b->pts.n, i, nk = 0, nn = 0;
    int32_t *id = (int32_t *)gr_alloc(b->ctx, (size_t)ng, sizeof *id);
    if (!id)
        return GR_ENOMEM;
    for (i = 0; i < ng; i++)
        id[i] = -1;
    for (i = 0; i < np; i++)
        if (keep[i]) {
            int k;
            nk++;
            for (k = 0; k < 3; k++)
                id[P[3 * i + k]] = 0;
        }
    /* kept nodes in their input order, then the new ones */
    for (i = 0; i < ng; i++)
        if (id[i] == 0)
            id[i] = nn++ + 1;
    for (i = 0; i < ng; i++)
        id[i]--;
    out->xyz = (double *)gr_alloc(b->ctx, (size_t)nn + 1, 3 * sizeof(double));
    out->tri = (int32_t *)gr_alloc(b->ctx, (size_t)nk + 1, 3 * sizeof(int32_t));
    out->tri_zone = (int32_t *)gr_alloc(b->ctx, (size_t)nk + 1, sizeof(int32_t));
    out->zone = (gr_zone *)gr_alloc(b->ctx, (size_t)m->nzone + 1, sizeof(gr_zone));
    b->near_out = (char *)gr_alloc(b->ctx, (size_t)nk + 1, 1);
    if (!out->xyz || !out->tri || !out->tri_zone || !out->zone || !b->near_out) {
        gr_free(b->ctx, id);
        return GR_ENOMEM;
    }
    for (i = 0; i < ng; i++)
        if (id[i] >= 0)
            memcpy(out->xyz + 3 * (size_t)id[i], bln_xyz(b, i), 3 * sizeof(double));
    out->nnode = nn;
    for (i = 0; i < np; i++)
        if (keep[i]) {
            int k;
            for (k = 0; k < 3; k++)
                out->tri[3 * (size_t)out->ntri + k] = id[P[3 * i + k]];
            b->near_out[out->ntri] = b->split_src[src[i]];
            out->tri_zone[out->ntri++] = m->tri_zone ? m->tri_zone[src[i]] : 0;
        }
    if (m->nzone > 0)
        memcpy(out->zone, m->zone, (size_t)m->nzone * sizeof(gr_zone));
    out->nzone = m->nzone;
    gr_free(b->ctx, id);
    return GR_OK;
}

typedef struct bln_mark { const gr_mesh *m; char *mark; } bln_mark;

static int bln_mark_visit(void *user, int32_t t)
{
    ((bln_mark *)user)->mark[t] = 1;
    return 0;
}

/* Self-intersections of the result: only pairs with a triangle from a
 * split one can be new (uncut triangles of different solids do not
 * meet, or they would have been cut), so the check runs on the split
 * triangles and every triangle whose box meets one of theirs. */
static int bln_verify_crossings(bln *b, const gr_mesh *out)
{
    gr_octree *tree;
    gr_mesh sub;
    bln_mark mk;
    int32_t t, *map, fa, fb;
    int64_t nx = 0;
    int rc;
    mk.m = out;
    mk.mark = (char *)gr_calloc(b->ctx, (size_t)out->ntri + 1, 1);
    map = (int32_t *)gr_alloc(b->ctx, (size_t)out->ntri + 1, 4 * sizeof(int32_t));
    if (!mk.mark || !map) {
        gr_free(b->ctx, mk.mark);
        gr_free(b->ctx, map);
        return GR_ENOMEM;
    }
    rc = gr_octree_build_tris(b->ctx, out->xyz, out->tri, out->ntri, &tree);
    for (t = 0; rc == GR_OK && t < out->ntri; t++) {
        double x[9], lo[3], hi[3];
        if (!b->near_out[t])
            continue;
        bln_corners(out, t, x);
        bln_box(x, 3, lo, hi);
        gr_octree_box_tris(tree, lo, hi, bln_mark_visit, &mk);
    }
    if (rc == GR_OK)
        gr_octree_free(b->ctx, tree);
    gr_mesh_init(&sub);
    sub.nnode = out->nnode;
    sub.xyz = out->xyz;
    sub.tri = map + out->ntri + 1;
    for (t = 0; rc == GR_OK && t < out->ntri; t++)
        if (mk.mark[t]) {
            memcpy(sub.tri + 3 * (size_t)sub.ntri, out->tri + 3 * (size_t)t, 3 * sizeof(int32_t));
            map[sub.ntri++] = t;
        }
    if (rc == GR_OK && sub.ntri > 0)
        rc = gr_surface_intersections(b->ctx, &sub, &nx, &fa, &fb);
    if (rc == GR_OK && nx > 0)
        rc = gr_error(b->ctx, GR_EFAIL,
                      "boolean: the union intersects itself: %lld triangle pairs, the "
                      "first %d and %d", (long long)nx, (int)map[fa], (int)map[fb]);
    gr_free(b->ctx, mk.mark);
    gr_free(b->ctx, map);
    return rc;
}

static int bln_verify(bln *b, const gr_mesh *out)
{
    int32_t ea, eb;
    int64_t nbad = bln_open_edges(b->ctx, out->xyz, out->tri, out->ntri, b->sym_axis,
                                  b->sym_value, &ea, &eb);
    if (nbad < 0)
        return (int)nbad;
    if (nbad > 0)
        return gr_error(b->ctx, GR_EFAIL,
                        "boolean: the union is not watertight: %lld edges not in two "
                        "opposite triangles, the first %d-%d at (%g, %g, %g)",
                        (long long)nbad, (int)ea, (int)eb, out->xyz[3 * (size_t)ea],
                        out->xyz[3 * (size_t)ea + 1], out->xyz[3 * (size_t)ea + 2]);
    return bln_verify_crossings(b, out);
}

/* ----------------------------------------------------------------- driver */

static int bln_check_input(gr_ctx *ctx, const gr_mesh *surf, int32_t sym_axis,
                           double sym_value)
{
    int32_t i, ea, eb;
    int64_t nbad;
    if (!surf || sym_axis < -1 || sym_axis > 2 || (sym_axis >= 0 && !isfinite(sym_value)))
        return gr_error(ctx, GR_EINVAL, "boolean: bad arguments (sym_axis %d)", (int)sym_axis);
    if (surf->nnode < 0 || surf->ntri < 0 || (surf->ntri > 0 && (!surf->tri || !surf->xyz)))
        return gr_error(ctx, GR_EINVAL, "boolean: bad surface arrays");
    for (i = 0; i < 3 * surf->nnode; i++)
        if (!isfinite(surf->xyz[i]))
            return gr_error(ctx, GR_EGEOM, "boolean: node %d has a non-finite coordinate",
                            (int)(i / 3));
    for (i = 0; i < 3 * surf->ntri; i++)
        if (surf->tri[i] < 0 || surf->tri[i] >= surf->nnode)
            return gr_error(ctx, GR_ERANGE, "boolean: triangle %d has node %d out of range",
                            (int)(i / 3), (int)surf->tri[i]);
    nbad = bln_open_edges(ctx, surf->xyz, surf->tri, surf->ntri, sym_axis, sym_value, &ea, &eb);
    if (nbad < 0)
        return (int)nbad;
    if (nbad > 0)
        return gr_error(ctx, GR_EGEOM,
                        "boolean: the solids are not closed (or open only on the symmetry "
                        "plane): %lld bad edges, the first %d-%d",
                        (long long)nbad, (int)ea, (int)eb);
    return GR_OK;
}

/* Visitor over the tree of one component: item i of that component. */
static int bln_visit(void *user, int32_t i)
{
    bln *b = (bln *)user;
    int32_t t = b->so_orig[i];
    int rc;
    if (t < 0)
        return 0; /* a mirror image */
    rc = bln_pair(b, b->cur, t);
    if (rc != GR_OK) {
        b->rc = rc;
        return 1;
    }
    return 0;
}

/* Each triangle against the trees of the later components whose box it
 * meets: every pair from different components once. */
static int bln_intersect_all(bln *b, const bln_solids *so)
{
    int32_t t, o;
    for (t = 0; t < b->m->ntri && b->rc == GR_OK; t++) {
        double x[9], lo[3], hi[3];
        bln_corners(b->m, t, x);
        bln_box(x, 3, lo, hi);
        b->cur = t;
        for (o = b->comp[t] + 1; o < b->ncomp && b->rc == GR_OK; o++) {
            const double *bl = so->box + 6 * o, *bh = bl + 3;
            if (lo[0] > bh[0] || lo[1] > bh[1] || lo[2] > bh[2] || hi[0] < bl[0] ||
                hi[1] < bl[1] || hi[2] < bl[2])
                continue;
            b->so_orig = so->orig + so->start[o];
            gr_octree_box_tris(so->tree[o], lo, hi, bln_visit, b);
        }
    }
    return b->rc;
}

static int bln_run(bln *b, bln_split *s, bln_solids *so, gr_mesh *out)
{
    char *keep;
    int rc;
    double t0 = gr_time_now(), t1, t2, t3;
    GR_TRY(bln_components(b));
    GR_TRY(bln_solids_make(b, so));
    GR_TRY(bln_intersect_all(b, so));
    bln_sort_unique(&b->ep, bln_cmp_ep);
    bln_sort_unique(&b->tp, bln_cmp_tp);
    bln_sort_unique(&b->sg, bln_cmp_sg);
    GR_TRY(bln_merge_equal(b));
    GR_TRY(bln_triples(b));
    bln_sort_unique(&b->tp, bln_cmp_tp);
    t1 = gr_time_now();
    GR_TRY(bln_split_all(b, s));
    keep = (char *)gr_calloc(b->ctx, s->src.n + 1, 1);
    if (!keep)
        return GR_ENOMEM;
    t2 = gr_time_now();
    rc = bln_classify(b, s, so, keep);
    if (rc == GR_OK)
        rc = bln_output(b, s, keep, out);
    gr_free(b->ctx, keep);
    t3 = gr_time_now();
    if (rc == GR_OK)
        rc = bln_verify(b, out);
    gr_log(b->ctx, GR_LOG_DEBUG,
           "boolean: intersect %.3f s, split %.3f s, classify %.3f s, verify %.3f s", t1 - t0,
           t2 - t1, t3 - t2, gr_time_now() - t3);
    return rc;
}

int gr_surf_union(gr_ctx *ctx, const gr_mesh *surf, int32_t sym_axis, double sym_value,
                  gr_mesh *out, int64_t *nisect)
{
    bln b;
    bln_split s;
    bln_solids so;
    double t0 = gr_time_now();
    int rc;
    if (!out)
        return gr_error(ctx, GR_EINVAL, "boolean: NULL output");
    gr_mesh_init(out);
    if (nisect)
        *nisect = 0;
    GR_TRY(bln_check_input(ctx, surf, sym_axis, sym_value));
    if ((int64_t)surf->nnode + surf->ntri >= INT32_MAX / 2)
        return gr_error(ctx, GR_ENOMEM, "boolean: the surface is too large");
    memset(&b, 0, sizeof b);
    memset(&s, 0, sizeof s);
    memset(&so, 0, sizeof so);
    b.ctx = ctx;
    b.m = surf;
    b.sym_axis = sym_axis;
    b.sym_value = sym_value;
    gr_vec_init(&b.pts, 3 * sizeof(double));
    gr_vec_init(&b.ep, sizeof(bln_ep));
    gr_vec_init(&b.tp, sizeof(bln_tp));
    gr_vec_init(&b.sg, sizeof(bln_sg));
    gr_vec_init(&b.psg, 2 * sizeof(int32_t));
    gr_vec_init(&b.cuts, sizeof(bln_cut));
    gr_bln_cdt_init(&s.cdt);
    gr_vec_init(&s.lg, sizeof(int32_t));
    gr_vec_init(&s.lab, sizeof(int32_t));
    gr_vec_init(&s.chain, sizeof(int32_t));
    gr_vec_init(&s.sortv, 2 * sizeof(double));
    gr_vec_init(&s.map, 2 * sizeof(int32_t));
    gr_vec_init(&s.piece, 3 * sizeof(int32_t));
    gr_vec_init(&s.src, sizeof(int32_t));
    gr_vec_init(&s.cut, 2 * sizeof(int32_t));
    b.comp = (int32_t *)gr_alloc(ctx, (size_t)surf->ntri + 1, sizeof *b.comp);
    b.split_src = (char *)gr_calloc(ctx, (size_t)surf->ntri + 1, 1);
    rc = b.comp && b.split_src ? gr_hash_init(ctx, &b.et, 3, 1024) : GR_ENOMEM;
    if (rc == GR_OK)
        rc = gr_hash_init(ctx, &b.ee, 4, 64);
    if (rc == GR_OK)
        rc = gr_hash_init(ctx, &b.pair, 2, 1024);
    if (rc == GR_OK)
        rc = gr_hash_init(ctx, &b.triple, 3, 64);
    if (rc == GR_OK)
        rc = bln_run(&b, &s, &so, out);
    bln_solids_free(ctx, &so, b.ncomp);
    if (rc != GR_OK)
        gr_mesh_free(ctx, out);
    else {
        if (nisect)
            *nisect = b.npair;
        gr_log(ctx, GR_LOG_INFO,
               "boolean: %d components, %lld crossing pairs, %d new points, %d -> %d "
               "triangles, %.3f s",
               (int)b.ncomp, (long long)b.npair, (int)b.pts.n, (int)surf->ntri, (int)out->ntri,
               gr_time_now() - t0);
    }
    gr_hash_free(ctx, &b.et);
    gr_hash_free(ctx, &b.ee);
    gr_hash_free(ctx, &b.pair);
    gr_hash_free(ctx, &b.triple);
    gr_vec_free(ctx, &b.psg);
    gr_vec_free(ctx, &b.cuts);
    gr_free(ctx, b.comp);
    gr_free(ctx, b.split_src);
    gr_free(ctx, b.near_out);
    gr_vec_free(ctx, &b.pts);
    gr_vec_free(ctx, &b.ep);
    gr_vec_free(ctx, &b.tp);
    gr_vec_free(ctx, &b.sg);
    gr_bln_cdt_free(ctx, &s.cdt);
    gr_vec_free(ctx, &s.lg);
    gr_vec_free(ctx, &s.lab);
    gr_vec_free(ctx, &s.chain);
    gr_vec_free(ctx, &s.sortv);
    gr_vec_free(ctx, &s.map);
    gr_vec_free(ctx, &s.piece);
    gr_vec_free(ctx, &s.src);
    gr_vec_free(ctx, &s.cut);
    return rc;
}
