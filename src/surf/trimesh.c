/* trimesh.c - surface triangulation on a background by local operations.
 *
 * The working mesh starts as the background itself.  Every ridge curve
 * gets its target nodes inserted at their exact arc lengths by splits of
 * its edges, the middle pending target of every ridge edge per round,
 * with swaps in between (so a coarse facet along a finely spaced ridge
 * does not become one fan of slivers), and the old background ridge
 * nodes are marked for removal
 * ("doomed").  Sizes: the size field, at most the ridge spacing at ridge
 * nodes, graded along the working mesh's edges (so a short ridge spacing
 * is not left beside long edges where the background is coarse).  Then
 * sweeps in the manner of
 * Botsch and Kobbelt's isotropic remeshing, with the size field as target:
 * split edges longer than 4/3 h (longest side first), collapse edges
 * shorter than 4/5 h (and every doomed node along its ridge), swap edges
 * toward the Delaunay property when the smallest angle improves, and move
 * smooth nodes to the area-weighted centroid of their ring in the tangent
 * plane, re-projected onto their background patch.  Ridge edges are never
 * split, swapped or crossed; corners never move; an operation is refused
 * when it would fold a facet.  The last sweeps also repair the facets
 * with small angles by the local operation that raises the smallest
 * angle around most (see "angle repair").
 *
 * Topology is kept up to date by every operation: each facet knows its
 * three neighbours (side k, nodes k -> k+1, glued to a side of the facet
 * across) and which of its sides are ridges, each node one facet around
 * it, so rings are walked, not rebuilt.  Smoothing visits only nodes whose
 * ring changed or moved since their last visit. */
#include "surf/trimesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "core/hash.h"
#include "mesh/pairs.h"

typedef struct tm_vert {
    double x[3];
    double h;       /* size wanted at x: hbg, graded from the ridge spacing */
    double hbg;     /* size field at x */
    double hr;      /* ridge and corner nodes: their spacing along the ridge */
    int32_t curve;  /* ridge node: its curve; else -1 */
    int32_t bgtri;  /* background facet it lies on */
    int32_t tri;    /* one facet around it (-1: none) */
    int32_t stamp;  /* scratch marks of ring walks */
    int8_t kind;    /* GR_BG_SMOOTH, GR_BG_RIDGE, GR_BG_CORNER */
    int8_t doomed;  /* old background ridge node, to be removed */
    int8_t dead;
    int8_t pinned;  /* its facets do not form one fan: never moved or removed */
    int8_t calm;    /* smoothing would not move it until its ring changes */
} tm_vert;

typedef struct tm_ridge {
    int32_t a, b, curve; /* a < 0: removed */
} tm_ridge;

typedef struct tm_mesh {
    gr_ctx *ctx;
    const gr_bg *bg;
    const gr_sizef *sf;
    gr_vec v;    /* tm_vert */
    gr_vec t;    /* 4 int32 per facet: nodes, patch; node 0 < 0: removed */
    gr_vec adj;  /* 3 int32 per facet: side 3u+j across side k, -1 open */
    gr_vec rf;   /* 3 uint8 per facet: side k is a ridge */
    gr_vec dirty; /* uint8 per facet: changed since the last swap pass saw it */
    gr_vec r;    /* tm_ridge, only while the initial mesh is made */
    gr_vec fan[2]; /* scratch: facets around a node */
    int32_t stamp;
    int oom;     /* a fan walk ran out of memory */
    int capped;  /* the angle repair stopped refining (said once) */
    double qkeep; /* a smoothing move is kept while the ring's worst quality
                     stays >= min(old, qkeep) */
    double smooth_min; /* shortest smoothing move made, times the size */
} tm_mesh;

#define TM_V(m, i) (&GR_VEC_AT(&(m)->v, tm_vert, i))
#define TM_T(m, i) (&GR_VEC_AT(&(m)->t, int32_t, 4 * (size_t)(i)))
#define TM_A(m, s) GR_VEC_AT(&(m)->adj, int32_t, s)
#define TM_R(m, s) GR_VEC_AT(&(m)->rf, uint8_t, s)
#define TM_D(m, t) GR_VEC_AT(&(m)->dirty, uint8_t, t)
#define TM_NT(m) ((int32_t)((m)->t.n / 4))

/* ---- small geometry ---- */

static void tm_sub(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static double tm_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void tm_cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double tm_dist(const double *a, const double *b)
{
    double d[3];
    tm_sub(a, b, d);
    return sqrt(tm_dot(d, d));
}

/* Unnormalised normal (twice the area vector). */
static void tm_normal(const double *a, const double *b, const double *c, double *n)
{
    double u[3], w[3];
    tm_sub(b, a, u);
    tm_sub(c, a, w);
    tm_cross(u, w, n);
}

/* Quality of (a b c) whose area A is known. */
static double tm_quality_n(const double *a, const double *b, const double *c, double A)
{
    double l = 0, d[3];
    tm_sub(a, b, d);
    l += tm_dot(d, d);
    tm_sub(b, c, d);
    l += tm_dot(d, d);
    tm_sub(c, a, d);
    l += tm_dot(d, d);
    return l > 0 ? 4.0 * sqrt(3.0) * A / l : 0.0;
}

/* Quality of (a b c) whose tm_normal n is known (the same arithmetic as
 * gr_tri_quality's). */
static double tm_quality_nn(const double *a, const double *b, const double *c, const double *n)
{
    double l = 0, d[3];
    tm_sub(a, b, d);
    l += tm_dot(d, d);
    tm_sub(b, c, d);
    l += tm_dot(d, d);
    tm_sub(c, a, d);
    l += tm_dot(d, d);
    return l > 0 ? 2.0 * sqrt(3.0) * sqrt(tm_dot(n, n)) / l : 0.0;
}

double gr_tri_quality(const double a[3], const double b[3], const double c[3])
{
    double n[3];
    tm_normal(a, b, c, n);
    return tm_quality_nn(a, b, c, n);
}

/* Smallest angle of a triangle, in radians. */
static double tm_min_angle(const double *a, const double *b, const double *c)
{
    const double *p[3] = {a, b, c};
    double best = 4.0;
    int k;
    for (k = 0; k < 3; k++) {
        double u[3], w[3], n[3], ang;
        tm_sub(p[(k + 1) % 3], p[k], u);
        tm_sub(p[(k + 2) % 3], p[k], w);
        tm_cross(u, w, n);
        ang = atan2(sqrt(tm_dot(n, n)), tm_dot(u, w));
        if (ang < best)
            best = ang;
    }
    return best;
}

/* Cosine of the smallest angle of a triangle (the one opposite its
 * shortest side): a larger value is a smaller angle. */
static double tm_min_angle_cos(const double *a, const double *b, const double *c)
{
    double d[3], la, lb, lc, t;
    tm_sub(b, c, d);
    la = tm_dot(d, d);
    tm_sub(c, a, d);
    lb = tm_dot(d, d);
    tm_sub(a, b, d);
    lc = tm_dot(d, d);
    if (la > lb) { t = la; la = lb; lb = t; }
    if (la > lc) { t = la; la = lc; lc = t; }
    t = lb * lc;
    return t > 0 ? (lb + lc - la) / (2 * sqrt(t)) : 1.0;
}

/* Do unnormalised normals n and o agree to within acos(cosmin)? */
static int tm_same_side(const double *n, const double *o, double cosmin)
{
    double nn = tm_dot(n, n), oo = tm_dot(o, o), no = tm_dot(n, o);
    if (!(nn > 0) || !(oo > 0))
        return 0;
    return no > cosmin * sqrt(nn * oo);
}

/* ---- storage ---- */

static int tm_add_vert(tm_mesh *m, const double *x, int kind, int32_t curve, int32_t bgtri,
                       int32_t *id)
{
    tm_vert nv;
    memset(&nv, 0, sizeof nv);
    memcpy(nv.x, x, sizeof nv.x);
    nv.kind = (int8_t)kind;
    nv.curve = curve;
    nv.bgtri = bgtri;
    nv.tri = -1;
    nv.hr = HUGE_VAL;
    *id = (int32_t)m->v.n;
    return gr_vec_push(m->ctx, &m->v, &nv);
}

/* Size of v: the field at its place, at most its ridge spacing. */
static void tm_size(const tm_mesh *m, tm_vert *v)
{
    v->hbg = gr_sizef_at(m->sf, m->bg, v->bgtri, v->x);
    v->h = fmin(v->hbg, v->hr);
}

/* Limit h_b by h_a + (g - 1) |x_a - x_b| and the other way round. */
static void tm_grade_edge(tm_vert *a, tm_vert *b, double g1)
{
    double d[3], l2, dh = a->h - b->h, l;
    d[0] = a->x[0] - b->x[0];
    d[1] = a->x[1] - b->x[1];
    d[2] = a->x[2] - b->x[2];
    l2 = g1 * g1 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(dh * dh > l2)) /* within the gradation: most edges */
        return;
    l = sqrt(l2);
    if (dh > 0)
        a->h = b->h + l;
    else
        b->h = a->h + l;
}

static int tm_add_tri(tm_mesh *m, int32_t a, int32_t b, int32_t c, int32_t patch)
{
    int32_t t[4];
    t[0] = a;
    t[1] = b;
    t[2] = c;
    t[3] = patch;
    return gr_vec_append(m->ctx, &m->t, t, 4);
}

static int tm_add_ridge(tm_mesh *m, int32_t a, int32_t b, int32_t curve)
{
    tm_ridge r;
    r.a = a;
    r.b = b;
    r.curve = curve;
    return gr_vec_push(m->ctx, &m->r, &r);
}

/* Project x onto patch p, starting the search at background facet near
 * (-1: none); returns the facet. */
static int32_t tm_project(const tm_mesh *m, int32_t patch, int32_t near, const double *x,
                          double *out)
{
    int32_t t = gr_bg_project_near(m->bg, patch, near, x, out);
    if (t < 0)
        memcpy(out, x, 3 * sizeof(double));
    return t;
}

/* ---- topology ---- */

static int tm_has(const int32_t *T, int32_t v)
{
    return T[0] == v || T[1] == v || T[2] == v;
}

/* Position of v in facet T (-1: absent). */
static int tm_local(const int32_t *T, int32_t v)
{
    return T[0] == v ? 0 : T[1] == v ? 1 : T[2] == v ? 2 : -1;
}

/* Glue sides s and o (either may be -1: open) with ridge flag r. */
static void tm_glue(tm_mesh *m, int32_t s, int32_t o, uint8_t r)
{
    if (s >= 0) {
        TM_A(m, s) = o;
        TM_R(m, s) = r;
    }
    if (o >= 0) {
        TM_A(m, o) = s;
        TM_R(m, o) = r;
    }
}

/* A new facet (nodes unset, sides open); the arrays may move. */
static int tm_new_tri(tm_mesh *m, int32_t patch, int32_t *id)
{
    int32_t T[4] = {-1, -1, -1, 0}, A[3] = {-1, -1, -1};
    uint8_t R[3] = {0, 0, 0};
    T[3] = patch;
    *id = TM_NT(m);
    GR_TRY(gr_vec_reserve(m->ctx, &m->adj, m->adj.n + 3));
    GR_TRY(gr_vec_reserve(m->ctx, &m->rf, m->rf.n + 3));
    GR_TRY(gr_vec_reserve(m->ctx, &m->dirty, m->dirty.n + 1));
    GR_TRY(gr_vec_append(m->ctx, &m->t, T, 4));
    gr_vec_append(m->ctx, &m->adj, A, 3); /* reserved above: cannot fail */
    gr_vec_append(m->ctx, &m->rf, R, 3);
    R[0] = 1;
    gr_vec_append(m->ctx, &m->dirty, R, 1);
    return GR_OK;
}

static void tm_set_tri(tm_mesh *m, int32_t t, int32_t a, int32_t b, int32_t c)
{
    int32_t *T = TM_T(m, t);
    T[0] = a;
    T[1] = b;
    T[2] = c;
    TM_D(m, t) = 1;
}

/* Append t to fan f (m->oom when memory runs out). */
static int tm_fan_push(tm_mesh *m, gr_vec *f, int32_t t)
{
    if (f->n == f->cap && gr_vec_reserve(m->ctx, f, 2 * f->cap + 64) != GR_OK) {
        m->oom = 1;
        return 0;
    }
    ((int32_t *)f->data)[f->n++] = t;
    return 1;
}

/* Facets around v into m->fan[w], in walking order (one way round, then
 * the other way from the start when the fan is open); returns their
 * number, -1 when v is not on a proper fan or memory ran out (m->oom),
 * or cap + 1 (the fan left incomplete) when it has more than cap. */
static int32_t tm_fan_upto(tm_mesh *m, int32_t v, int w, int32_t cap)
{
    gr_vec *f = &m->fan[w];
    const int32_t *tri = (const int32_t *)m->t.data, *adj = (const int32_t *)m->adj.data;
    int32_t t0 = TM_V(m, v)->tri, t = t0, s, guard = TM_NT(m);
    if (cap < guard)
        guard = cap + 1;
    f->n = 0;
    if (t0 < 0)
        return 0;
    for (;;) {
        int i = tm_local(tri + 4 * t, v);
        if (i < 0 || --guard < 0 || !tm_fan_push(m, f, t))
            return i >= 0 && guard < 0 && cap < TM_NT(m) ? cap + 1 : -1;
        s = adj[3 * t + (i + 2) % 3];
        if (s < 0)
            break;
        t = s / 3;
        if (t == t0)
            return (int32_t)f->n;
    }
    for (t = t0;;) {
        int i = tm_local(tri + 4 * t, v);
        if (i < 0)
            return -1;
        s = adj[3 * t + i];
        if (s < 0)
            return (int32_t)f->n;
        t = s / 3;
        if (--guard < 0 || !tm_fan_push(m, f, t))
            return guard < 0 && cap < TM_NT(m) ? cap + 1 : -1;
    }
}

static int32_t tm_fan(tm_mesh *m, int32_t v, int w)
{
    return tm_fan_upto(m, v, w, INT32_MAX);
}

#define TM_FAN(m, w, i) GR_VEC_AT(&(m)->fan[w], int32_t, i)

/* Mark the nodes adjacent to v (its fan in m->fan[w]) with a new stamp. */
static int32_t tm_mark_ring(tm_mesh *m, int32_t v, int w, int32_t n)
{
    int32_t i, s = ++m->stamp;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, w, i));
        int k;
        for (k = 0; k < 3; k++)
            if (T[k] != v)
                TM_V(m, T[k])->stamp = s;
    }
    return s;
}

/* Is there an edge a-b?  (Uses m->fan[1].) */
static int tm_adjacent(tm_mesh *m, int32_t a, int32_t b)
{
    int32_t n = tm_fan(m, a, 1), i;
    if (n < 0)
        return 1; /* unknown: say yes, so nothing is done */
    for (i = 0; i < n; i++)
        if (tm_has(TM_T(m, TM_FAN(m, 1, i)), b))
            return 1;
    return 0;
}

/* Let every node of the facets around v be smoothed again, and the
 * facets be looked at by the next swap pass. */
static void tm_wake(tm_mesh *m, int32_t v, int w, int32_t n)
{
    int32_t i;
    int k;
    TM_V(m, v)->calm = 0;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, w, i));
        TM_D(m, TM_FAN(m, w, i)) = 1;
        /* after a collapse the fan holds its removed facets (node 0 is
         * -1): no write before the node array (ASan found it) */
        for (k = 0; k < 3; k++)
            if (T[k] >= 0)
                TM_V(m, T[k])->calm = 0;
    }
}

/* Grade the size of v (fan in m->fan[w], n facets) from its neighbours:
 * the size field alone would let a short ridge spacing sit beside long
 * edges where the background facets are coarse. */
static void tm_grade_ring(tm_mesh *m, int32_t v, int w, int32_t n)
{
    tm_vert *tv = TM_V(m, v);
    double g1 = m->sf->grad - 1;
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, w, i));
        int k;
        for (k = 0; k < 3; k++)
            if (T[k] != v && TM_V(m, T[k])->h < tv->h) {
                const tm_vert *u = TM_V(m, T[k]);
                double l = u->h + g1 * tm_dist(u->x, tv->x);
                if (l < tv->h)
                    tv->h = l;
            }
    }
}

/* One Gauss-Seidel pass of the gradation over every edge. */
static void tm_grade_pass(tm_mesh *m)
{
    int32_t t, nt = TM_NT(m);
    double g1 = m->sf->grad - 1;
    for (t = 0; t < nt; t++) {
        const int32_t *T = TM_T(m, t);
        int k;
        if (T[0] < 0)
            continue;
        for (k = 0; k < 3; k++)
            tm_grade_edge(TM_V(m, T[k]), TM_V(m, T[(k + 1) % 3]), g1);
    }
}

/* Node-to-facet lists (CSR) of the facets, for the one-time gluing. */
static int tm_build_vt(tm_mesh *m, int32_t **ptr, int32_t **vt)
{
    const int32_t *T = (const int32_t *)m->t.data;
    size_t nt = m->t.n / 4, nv = m->v.n, i;
    int32_t *fill;
    int k;
    *ptr = (int32_t *)gr_calloc(m->ctx, nv + 2, sizeof(int32_t));
    *vt = (int32_t *)gr_alloc(m->ctx, 3 * nt + 1, sizeof(int32_t));
    fill = (int32_t *)gr_alloc(m->ctx, nv + 1, sizeof(int32_t));
    if (!*ptr || !*vt || !fill) {
        gr_free(m->ctx, fill);
        return GR_ENOMEM;
    }
    for (i = 0; i < nt; i++)
        for (k = 0; k < 3; k++)
            (*ptr)[T[4 * i + k] + 1]++;
    for (i = 0; i < nv; i++)
        (*ptr)[i + 1] += (*ptr)[i];
    memcpy(fill, *ptr, nv * sizeof(int32_t));
    for (i = 0; i < nt; i++)
        for (k = 0; k < 3; k++)
            (*vt)[fill[T[4 * i + k]]++] = (int32_t)i;
    gr_free(m->ctx, fill);
    return GR_OK;
}

/* Glue side k of facet t (a -> b) to the side b -> a of a facet of b's
 * list.  A third facet on an edge (never in a checked background) is
 * left open, and its nodes pinned. */
static void tm_glue_side(tm_mesh *m, const int32_t *ptr, const int32_t *vt, int32_t t, int k)
{
    const int32_t *T = TM_T(m, t);
    int32_t a = T[k], b = T[(k + 1) % 3], i;
    if (TM_A(m, 3 * t + k) >= 0)
        return;
    for (i = ptr[b]; i < ptr[b + 1]; i++) {
        int32_t u = vt[i];
        const int32_t *U = TM_T(m, u);
        int j = tm_local(U, b);
        if (u != t && U[(j + 1) % 3] == a) {
            if (TM_A(m, 3 * u + j) < 0) {
                tm_glue(m, 3 * t + k, 3 * u + j, 0);
                return;
            }
            TM_V(m, a)->pinned = TM_V(m, b)->pinned = 1;
        }
    }
}

/* Drop removed facets (none today), glue the rest, mark
 * ridge and open sides, pin the nodes whose facets are not one fan. */
static int tm_build_topo(tm_mesh *m)
{
    gr_ctx *ctx = m->ctx;
    int32_t *T = (int32_t *)m->t.data, *ptr = NULL, *vt = NULL, nt = 0, t, v, nv = (int32_t)m->v.n;
    size_t i;
    gr_hash rh;
    int rc, k;
    for (t = 0; t < TM_NT(m); t++)
        if (T[4 * t] >= 0) {
            memmove(T + 4 * nt, T + 4 * t, 4 * sizeof(int32_t));
            nt++;
        }
    m->t.n = 4 * (size_t)nt;
    GR_TRY(gr_vec_resize(ctx, &m->adj, 3 * (size_t)nt));
    GR_TRY(gr_vec_resize(ctx, &m->rf, 3 * (size_t)nt));
    GR_TRY(gr_vec_resize(ctx, &m->dirty, (size_t)nt));
    for (i = 0; i < 3 * (size_t)nt; i++) {
        TM_A(m, i) = -1;
        TM_R(m, i) = 0;
    }
    memset(m->dirty.data, 1, (size_t)nt);
    rc = tm_build_vt(m, &ptr, &vt);
    for (t = 0; t < nt && rc == GR_OK; t++)
        for (k = 0; k < 3; k++)
            tm_glue_side(m, ptr, vt, t, k);
    if (rc == GR_OK)
        rc = gr_hash_init(ctx, &rh, 2, m->r.n + 1);
    if (rc == GR_OK) {
        /* only sides between two ridge ends are looked up */
        uint8_t *end = (uint8_t *)gr_calloc(ctx, (size_t)nv + 1, 1);
        rc = end ? GR_OK : GR_ENOMEM;
        for (i = 0; i < m->r.n && rc == GR_OK; i++) {
            const tm_ridge *r = &GR_VEC_AT(&m->r, tm_ridge, i);
            int32_t e[2] = {r->a, r->b};
            rc = gr_hash_put(ctx, &rh, e, 1, NULL);
            if (r->a >= 0 && r->b >= 0)
                end[r->a] = end[r->b] = 1;
        }
        for (t = 0; t < nt && rc == GR_OK; t++)
            for (k = 0; k < 3; k++) {
                const int32_t *U = TM_T(m, t);
                int32_t e[2] = {U[k], U[(k + 1) % 3]};
                if (TM_A(m, 3 * t + k) < 0 ||
                    (end[e[0]] && end[e[1]] && gr_hash_get(&rh, e) >= 0))
                    TM_R(m, 3 * t + k) = 1;
            }
        gr_free(ctx, end);
        gr_hash_free(ctx, &rh);
    }
    for (v = 0; v < nv && rc == GR_OK; v++) {
        tm_vert *tv = TM_V(m, v);
        int32_t n;
        tv->tri = ptr[v + 1] > ptr[v] ? vt[ptr[v]] : -1;
        tv->dead = tv->tri < 0;
        tm_size(m, tv);
        n = tm_fan(m, v, 0);
        if (n != ptr[v + 1] - ptr[v])
            tv->pinned = 1;
    }
    if (rc == GR_OK && m->oom)
        rc = GR_ENOMEM;
    gr_free(ctx, ptr);
    gr_free(ctx, vt);
    return rc;
}

/* ---- initial mesh: background with redistributed ridges ---- */

static int tm_init_verts(tm_mesh *m)
{
    const gr_bg *bg = m->bg;
    const gr_mesh *g = bg->m;
    int32_t i, c, t;
    GR_TRY(gr_vec_reserve(m->ctx, &m->v, (size_t)g->nnode * 2 + 16));
    for (i = 0; i < g->nnode; i++) {
        int32_t id;
        GR_TRY(tm_add_vert(m, g->xyz + 3 * i, bg->node_kind[i], -1, -1, &id));
        TM_V(m, id)->dead = 1; /* alive once a facet uses it */
    }
    for (t = 0; t < g->ntri; t++) {
        int k;
        for (k = 0; k < 3; k++) {
            tm_vert *v = TM_V(m, g->tri[3 * t + k]);
            v->bgtri = t;
            v->dead = 0;
        }
        GR_TRY(tm_add_tri(m, g->tri[3 * t], g->tri[3 * t + 1], g->tri[3 * t + 2],
                          bg->tri_patch[t]));
    }
    for (c = 0; c < bg->ncurve; c++)
        for (i = bg->curve_ptr[c] + 1; i < bg->curve_ptr[c + 1] - 1; i++) {
            tm_vert *v = TM_V(m, bg->curve_node[i]);
            v->curve = c;
            v->doomed = 1;
        }
    return GR_OK;
}

/* Ridge targets not yet inserted on the ridge edge a-b (a first along
 * curve c, on its background segment seg): targets j0 <= j < j1. */
typedef struct tm_pend {
    int32_t a, b, c, seg, j0, j1;
} tm_pend;

/* How close a target may come to a background node and take it. */
static double tm_snap(const double *s, int32_t j)
{
    return 0.2 * fmin(s[j] - s[j - 1], s[j + 1] - s[j]);
}

static void tm_curve_xyz(const gr_bg *bg, int32_t i, double s, double *out)
{
    const double *a = bg->m->xyz + 3 * bg->curve_node[i];
    const double *b = bg->m->xyz + 3 * bg->curve_node[i + 1];
    double f = (s - bg->curve_s[i]) / (bg->curve_s[i + 1] - bg->curve_s[i]);
    int k;
    for (k = 0; k < 3; k++)
        out[k] = a[k] + f * (b[k] - a[k]);
}

/* The background ridge segments become the working mesh's ridges. */
static int tm_init_ridges(tm_mesh *m)
{
    const gr_bg *bg = m->bg;
    int32_t c, i;
    for (c = 0; c < bg->ncurve; c++)
        for (i = bg->curve_ptr[c]; i < bg->curve_ptr[c + 1] - 1; i++)
            GR_TRY(tm_add_ridge(m, bg->curve_node[i], bg->curve_node[i + 1], c));
    return GR_OK;
}

static int tm_ring_ok(const tm_mesh *m, int w, int32_t n, int32_t a, int32_t b,
                      const double *xn, int strict, double lmax, double *qold, double *qnew);

/* May doomed ridge node v (curve index i) move to arc length s of its
 * curve?  Only within its own two segments, and only when no facet around
 * it folds (a coarse background's fans hold slivers whose apex lies near
 * the ridge: ilmatar's tip cap). */
static int tm_snap_ok(tm_mesh *m, int32_t i, double s, double *x)
{
    const gr_bg *bg = m->bg;
    int32_t v = bg->curve_node[i], n;
    double q = 1.0;
    if (!TM_V(m, v)->doomed || TM_V(m, v)->pinned || s < bg->curve_s[i - 1] ||
        s > bg->curve_s[i + 1])
        return 0;
    n = tm_fan(m, v, 0);
    gr_bg_curve_point(bg, TM_V(m, v)->curve, s, x);
    return n > 0 && tm_ring_ok(m, 0, n, v, -1, x, 0, 0.0, NULL, &q);
}

static void tm_snap_take(tm_mesh *m, int32_t v, const double *x, const double *s, int32_t j)
{
    tm_vert *tv = TM_V(m, v);
    tv->doomed = 0;
    tv->hr = 0.5 * (s[j + 1] - s[j - 1]);
    memcpy(tv->x, x, 3 * sizeof(double));
}

/* Place the ridge targets of curve c: a target within a fifth of its
 * spacing of a background node takes the node (moved onto the target) rather
 * than a near-duplicate beside it, when the node may move there (a fixed
 * node, or one that took a target already, stands in for it); the others
 * wait in pend, per segment, for tm_insert_targets. */
static int tm_curve_targets(tm_mesh *m, const gr_ridges *rd, int32_t c, gr_vec *pend)
{
    const gr_bg *bg = m->bg;
    const double *s = rd->s + rd->ptr[c], *cs = bg->curve_s;
    int32_t ns = rd->ptr[c + 1] - rd->ptr[c], first = bg->curve_ptr[c];
    int32_t last = bg->curve_ptr[c + 1] - 1, i = first, j;
    tm_pend pd;
    pd.j0 = pd.j1 = 0;
    pd.seg = -1;
    for (j = 1; j < ns - 1; j++) {
        double x[3], snap = tm_snap(s, j);
        int32_t a, b;
        while (i < last - 1 && cs[i + 1] <= s[j])
            i++;
        a = bg->curve_node[i];
        b = bg->curve_node[i + 1];
        if (s[j] - cs[i] <= snap) {
            if (i > first && tm_snap_ok(m, i, s[j], x)) {
                tm_snap_take(m, a, x, s, j);
                continue;
            }
            if (i == first || !TM_V(m, a)->doomed)
                continue; /* the fixed node stands in */
        }
        if (cs[i + 1] - s[j] <= snap) {
            if (i + 1 < last && tm_snap_ok(m, i + 1, s[j], x)) {
                tm_snap_take(m, b, x, s, j);
                continue;
            }
            if (i + 1 == last || !TM_V(m, b)->doomed)
                continue;
        }
        if (pd.seg != i || pd.j1 != j) { /* a new run of targets on segment i */
            if (pd.j1 > pd.j0)
                GR_TRY(gr_vec_push(m->ctx, pend, &pd));
            pd.a = a;
            pd.b = b;
            pd.c = c;
            pd.seg = i;
            pd.j0 = j;
        }
        pd.j1 = j + 1;
    }
    if (pd.j1 > pd.j0)
        GR_TRY(gr_vec_push(m->ctx, pend, &pd));
    return GR_OK;
}

static int tm_init_targets(tm_mesh *m, const gr_ridges *rd, gr_vec *pend)
{
    int32_t c;
    for (c = 0; c < m->bg->ncurve; c++)
        GR_TRY(tm_curve_targets(m, rd, c, pend));
    return m->oom ? GR_ENOMEM : GR_OK;
}

/* ---- split ---- */

typedef struct tm_cand {
    double len;
    int32_t a, b;
} tm_cand;

static int tm_cand_cmp(const void *x, const void *y)
{
    const tm_cand *a = (const tm_cand *)x, *b = (const tm_cand *)y;
    if (a->len != b->len)
        return a->len < b->len ? -1 : 1;
    return a->a != b->a ? (a->a > b->a) - (a->a < b->a) : (a->b > b->b) - (a->b < b->b);
}

/* The length as an unsigned key in the same order (lengths are never
 * NaN; -0 is taken as 0, which it equals). */
static uint64_t tm_len_key(double len)
{
    uint64_t u;
    if (len == 0)
        len = 0.0;
    memcpy(&u, &len, sizeof u);
    return (u >> 63) ? ~u : u | ((uint64_t)1 << 63);
}

/* Sort the candidates as qsort with tm_cand_cmp would (the same order:
 * the comparison is a total order on distinct edges): a least significant
 * digit radix sort on the length's bits (a byte a pass, passes whose
 * byte is the same everywhere skipped), stable, then each run of equal
 * lengths by its nodes.  The coarsening of a fine background sorts most
 * of its edges each pass, many of equal length (a regular background):
 * comparison sorts were 9% of its run. */
static int tm_cand_sort(gr_ctx *ctx, gr_vec *cand)
{
    tm_cand *c = (tm_cand *)cand->data, *tmp;
    uint64_t *key, *ktmp;
    size_t n = cand->n, i, j, cnt[256];
    int pass;
    if (n < 256) {
        if (n > 1)
            qsort(c, n, sizeof(tm_cand), tm_cand_cmp);
        return GR_OK;
    }
    tmp = (tm_cand *)gr_alloc(ctx, n, sizeof(tm_cand));
    key = (uint64_t *)gr_alloc(ctx, 2 * n, sizeof(uint64_t));
    if (!tmp || !key) {
        gr_free(ctx, tmp);
        gr_free(ctx, key);
        return GR_ENOMEM;
    }
    ktmp = key + n;
    for (i = 0; i < n; i++)
        key[i] = tm_len_key(c[i].len);
    for (pass = 0; pass < 8; pass++) {
        int sh = 8 * pass;
        size_t sum = 0;
        tm_cand *cs;
        uint64_t *ks;
        memset(cnt, 0, sizeof cnt);
        for (i = 0; i < n; i++)
            cnt[(key[i] >> sh) & 255]++;
        if (cnt[(key[0] >> sh) & 255] == n)
            continue; /* one byte value: the order stays */
        for (i = 0; i < 256; i++) {
            size_t k = cnt[i];
            cnt[i] = sum;
            sum += k;
        }
        for (i = 0; i < n; i++) {
            size_t at = cnt[(key[i] >> sh) & 255]++;
            tmp[at] = c[i];
            ktmp[at] = key[i];
        }
        cs = c, c = tmp, tmp = cs;
        ks = key, key = ktmp, ktmp = ks;
    }
    for (i = 0; i < n; i = j) { /* equal lengths: by their nodes */
        for (j = i + 1; j < n && key[j] == key[i]; j++)
            ;
        if (j - i > 16) {
            qsort(c + i, j - i, sizeof(tm_cand), tm_cand_cmp);
        } else {
            size_t q, k;
            for (q = i + 1; q < j; q++) {
                tm_cand x = c[q];
                for (k = q; k > i && tm_cand_cmp(&x, &c[k - 1]) < 0; k--)
                    c[k] = c[k - 1];
                c[k] = x;
            }
        }
    }
    if (c != (tm_cand *)cand->data) { /* an odd number of passes moved it */
        memcpy(tmp, c, n * sizeof(tm_cand));
        gr_free(ctx, c);
    } else {
        gr_free(ctx, tmp);
    }
    gr_free(ctx, key < ktmp ? key : ktmp);
    return GR_OK;
}

/* The side of a's fan (m->fan[0], n facets) on edge a-b, -1 if none. */
static int32_t tm_find_side(const tm_mesh *m, int32_t a, int32_t b, int32_t n)
{
    int32_t i;
    for (i = 0; i < n; i++) {
        int32_t t = TM_FAN(m, 0, i);
        const int32_t *T = TM_T(m, t);
        int l = tm_local(T, a);
        if (T[(l + 1) % 3] == b)
            return 3 * t + l;
        if (T[(l + 2) % 3] == b)
            return 3 * t + (l + 2) % 3;
    }
    return -1;
}


static double tm_target(const tm_mesh *m, int32_t a, int32_t b)
{
    return 0.5 * (TM_V(m, a)->h + TM_V(m, b)->h);
}

static int tm_new_vert(tm_mesh *m, const double *x, int32_t bgtri, int32_t *id)
{
    GR_TRY(tm_add_vert(m, x, GR_BG_SMOOTH, -1, bgtri, id));
    tm_size(m, TM_V(m, *id));
    return GR_OK;
}

/* Split side k of facet t (a -> b) at w:
 *
 *          c                 c
 *         / \               /|\
 *        / t \             / | \      t = (a w c)   t2 = (w b c)
 *       a-----b    ->     a--w--b
 *        \ u /             \ | /      u = (b w d)   u2 = (w a d)
 *         \ /               \|/
 *          d                 d
 *
 * (no u, u2 on an open side).  The halves a-w, w-b keep the side's ridge
 * flag.  id receives w. */
static int tm_split_at(tm_mesh *m, int32_t t, int k, int32_t w)
{
    const int32_t *T = TM_T(m, t);
    int32_t a = T[k], b = T[(k + 1) % 3], c = T[(k + 2) % 3], patch = T[3];
    int32_t s = TM_A(m, 3 * t + k), u = s >= 0 ? s / 3 : -1, j = s >= 0 ? s % 3 : 0, d = -1;
    int32_t s_bc = TM_A(m, 3 * t + (k + 1) % 3), s_ca = TM_A(m, 3 * t + (k + 2) % 3);
    int32_t s_ad = -1, s_db = -1, t2, u2 = -1;
    uint8_t r_bc = TM_R(m, 3 * t + (k + 1) % 3), r_ca = TM_R(m, 3 * t + (k + 2) % 3);
    uint8_t r_ad = 0, r_db = 0, r = TM_R(m, 3 * t + k);
    if (u >= 0) {
        d = TM_T(m, u)[(j + 2) % 3];
        s_ad = TM_A(m, 3 * u + (j + 1) % 3);
        s_db = TM_A(m, 3 * u + (j + 2) % 3);
        r_ad = TM_R(m, 3 * u + (j + 1) % 3);
        r_db = TM_R(m, 3 * u + (j + 2) % 3);
    }
    GR_TRY(tm_new_tri(m, patch, &t2));
    if (u >= 0)
        GR_TRY(tm_new_tri(m, TM_T(m, u)[3], &u2));
    tm_set_tri(m, t, a, w, c);
    tm_set_tri(m, t2, w, b, c);
    tm_glue(m, 3 * t + 1, 3 * t2 + 2, 0);
    tm_glue(m, 3 * t + 2, s_ca, r_ca);
    tm_glue(m, 3 * t2 + 1, s_bc, r_bc);
    if (u >= 0) {
        tm_set_tri(m, u, b, w, d);
        tm_set_tri(m, u2, w, a, d);
        tm_glue(m, 3 * t, 3 * u2, r);
        tm_glue(m, 3 * t2, 3 * u, r);
        tm_glue(m, 3 * u + 1, 3 * u2 + 2, 0);
        tm_glue(m, 3 * u + 2, s_db, r_db);
        tm_glue(m, 3 * u2 + 1, s_ad, r_ad);
        TM_V(m, d)->tri = u;
        TM_V(m, d)->calm = 0;
    } else {
        tm_glue(m, 3 * t, -1, r);
        tm_glue(m, 3 * t2, -1, r);
    }
    TM_V(m, a)->tri = TM_V(m, c)->tri = TM_V(m, w)->tri = t;
    TM_V(m, b)->tri = t2;
    TM_V(m, a)->calm = TM_V(m, b)->calm = TM_V(m, c)->calm = 0;
    return GR_OK;
}

/* A background facet on facet t's side of the sheet, to start a
 * projection from: a smooth node's (a ridge node's facet may be across
 * the ridge: the other side of a thin trailing edge), else node a's. */
static int32_t tm_side_bgtri(const tm_mesh *m, int32_t t, int32_t a)
{
    const int32_t *T = TM_T(m, t);
    int k;
    for (k = 0; k < 3; k++) {
        const tm_vert *v = TM_V(m, T[k]);
        if (v->kind == GR_BG_SMOOTH && v->bgtri >= 0)
            return v->bgtri;
    }
    return TM_V(m, a)->bgtri;
}

/* Are both halves of splitting side k of facet t at x (and of the facet
 * across) triangles, not flat?  (Halves may turn: the midpoint goes onto
 * a curved background.) */
static int tm_split_fits(const tm_mesh *m, int32_t t, int k, const double *x)
{
    int side;
    for (side = 0; side < 2; side++) {
        int32_t s = side ? TM_A(m, 3 * t + k) : 3 * t + k, j = s % 3;
        const int32_t *T;
        const double *pa, *pb, *pc;
        double n1[3], n2[3];
        if (s < 0)
            continue;
        T = TM_T(m, s / 3);
        pa = TM_V(m, T[j])->x;
        pb = TM_V(m, T[(j + 1) % 3])->x;
        pc = TM_V(m, T[(j + 2) % 3])->x;
        tm_normal(pa, x, pc, n1);
        tm_normal(x, pb, pc, n2);
        if (!(tm_dot(n1, n1) > 0) || !(tm_dot(n2, n2) > 0))
            return 0;
    }
    return 1;
}

/* Split side k of facet t (not a ridge) at its midpoint projected onto
 * the patch, unless a half would be flat (tm_split_fits).  *done: 1
 * when split. */
static int tm_split(tm_mesh *m, int32_t t, int k, int *done)
{
    const int32_t *T = TM_T(m, t);
    int32_t a = T[k], b = T[(k + 1) % 3], w, bt;
    double mid[3], x[3];
    int q;
    *done = 0;
    for (q = 0; q < 3; q++)
        mid[q] = 0.5 * (TM_V(m, a)->x[q] + TM_V(m, b)->x[q]);
    bt = tm_project(m, T[3], tm_side_bgtri(m, t, a), mid, x);
    if (!tm_split_fits(m, t, k, x))
        return GR_OK;
    GR_TRY(tm_new_vert(m, x, bt, &w));
    tm_grade_edge(TM_V(m, a), TM_V(m, w), m->sf->grad - 1);
    tm_grade_edge(TM_V(m, b), TM_V(m, w), m->sf->grad - 1);
    *done = 1;
    return tm_split_at(m, t, k, w);
}

/* Split every side longer than 4/3 h, longest first, each at most once
 * per pass (the sides made by splits wait for the next sweep, after the
 * swaps and smoothing have evened them out). */
static int tm_split_pass(tm_mesh *m, int32_t *count)
{
    gr_vec cand;
    int32_t t, nt = TM_NT(m);
    size_t i;
    int rc = GR_OK, k, done;
    gr_vec_init(&cand, sizeof(tm_cand));
    *count = 0;
    for (t = 0; t < nt && rc == GR_OK; t++) {
        const int32_t *T = TM_T(m, t);
        if (T[0] < 0)
            continue;
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t s = TM_A(m, 3 * t + k);
            tm_cand c;
            if (s < t * 3 || TM_R(m, 3 * t + k))
                continue; /* open, a ridge, or seen from the other side */
            c.a = T[k];
            c.b = T[(k + 1) % 3];
            c.len = tm_dist(TM_V(m, c.a)->x, TM_V(m, c.b)->x);
            if (c.len > 4.0 / 3.0 * tm_target(m, c.a, c.b)) {
                c.len = -c.len;
                rc = gr_vec_push(m->ctx, &cand, &c);
            }
        }
    }
    if (rc == GR_OK)
        rc = tm_cand_sort(m->ctx, &cand);
    for (i = 0; i < cand.n && rc == GR_OK; i++) {
        const tm_cand *c = &GR_VEC_AT(&cand, tm_cand, i);
        int32_t n = tm_fan(m, c->a, 0), s = n > 0 ? tm_find_side(m, c->a, c->b, n) : -1;
        if (s < 0 || TM_A(m, s) < 0 || TM_T(m, TM_A(m, s) / 3)[(TM_A(m, s) % 3 + 2) % 3] ==
                                           TM_T(m, s / 3)[(s % 3 + 2) % 3])
            continue;
        rc = tm_split(m, s / 3, s % 3, &done);
        *count += done;
    }
    gr_vec_free(m->ctx, &cand);
    return rc == GR_OK && m->oom ? GR_ENOMEM : rc;
}

static int tm_flip_pass(tm_mesh *m, int32_t *count);

/* Insert the pending ridge targets by splits of their ridge edges, the
 * middle target of every edge per round, each round followed by swaps:
 * the facets along a ridge are reshaped in step with it, so a strip's
 * two sides zigzag rather than each fan out from one node (which the
 * sweeps' splits would over-refine and collapses undo). */
static int tm_insert_targets(tm_mesh *m, const gr_ridges *rd, gr_vec *pend)
{
    gr_vec next;
    int rc = GR_OK;
    gr_vec_init(&next, sizeof(tm_pend));
    while (pend->n > 0 && rc == GR_OK) {
        size_t i;
        int32_t cnt;
        next.n = 0;
        for (i = 0; i < pend->n && rc == GR_OK; i++) {
            tm_pend pd = GR_VEC_AT(pend, tm_pend, i), ch;
            const double *s = rd->s + rd->ptr[pd.c];
            int32_t jm = (pd.j0 + pd.j1 - 1) / 2, n = tm_fan(m, pd.a, 0), side, w;
            double x[3];
            side = n > 0 ? tm_find_side(m, pd.a, pd.b, n) : -1;
            /* not expected, the ridge keeps fewer nodes: the edge is
             * gone, or its two facets have the same apex (a pillow: the
             * split would join its two sheets by two edges w-apex) */
            if (side < 0 || (TM_A(m, side) >= 0 &&
                             TM_T(m, TM_A(m, side) / 3)[(TM_A(m, side) % 3 + 2) % 3] ==
                                 TM_T(m, side / 3)[(side % 3 + 2) % 3]))
                continue;
            tm_curve_xyz(m->bg, pd.seg, s[jm], x);
            rc = tm_add_vert(m, x, GR_BG_RIDGE, pd.c, TM_V(m, pd.a)->bgtri, &w);
            if (rc != GR_OK)
                break;
            TM_V(m, w)->hr = 0.5 * (s[jm + 1] - s[jm - 1]);
            tm_size(m, TM_V(m, w));
            rc = tm_split_at(m, side / 3, side % 3, w);
            ch = pd;
            ch.b = w;
            ch.j1 = jm;
            if (rc == GR_OK && ch.j1 > ch.j0)
                rc = gr_vec_push(m->ctx, &next, &ch);
            ch = pd;
            ch.a = w;
            ch.j0 = jm + 1;
            if (rc == GR_OK && ch.j1 > ch.j0)
                rc = gr_vec_push(m->ctx, &next, &ch);
        }
        /* swaps (two fans facing each other across a strip turn into a
         * zigzag).  Splitting the long sides of crowded nodes here too
         * was faster, but it splits chords of the coarse background far
         * longer than its curvature radius (ilmatar's 128 facets at size
         * 0.01: the skin folded over itself); the sweeps' splits come
         * after the swaps and smoothing instead. */
        if (rc == GR_OK)
            rc = tm_flip_pass(m, &cnt);
        if (rc == GR_OK)
            rc = tm_flip_pass(m, &cnt);
        {
            gr_vec tmp = *pend;
            *pend = next;
            next = tmp;
        }
    }
    gr_vec_free(m->ctx, &next);
    return rc == GR_OK && m->oom ? GR_ENOMEM : rc;
}

/* ---- collapse ---- */

/* Sides a-x and x-b of a facet (a, b, x) around a, in some rotation. */
static void tm_wing(const tm_mesh *m, int32_t t, int32_t a, int32_t b, int32_t *sax, int32_t *sbx)
{
    const int32_t *T = TM_T(m, t);
    int l = tm_local(T, a);
    *sax = T[(l + 1) % 3] == b ? 3 * t + (l + 2) % 3 : 3 * t + l;
    *sbx = 3 * t + (l + 1) % 3;
    (void)b;
}

/* Link condition (fans of a and b in m->fan[wa], m->fan[wb]): the nodes
 * adjacent to both are exactly the apexes of the facets on edge a-b, and
 * each of those facets leaves two distinct facets to glue. */
static int tm_link_ok(tm_mesh *m, int32_t a, int32_t b, int wa, int32_t na, int wb, int32_t nb)
{
    int32_t s1 = tm_mark_ring(m, a, wa, na), s2, i, common = 0, apex = 0;
    for (i = 0; i < na; i++) {
        int32_t t = TM_FAN(m, wa, i), sax, sbx, o1, o2;
        if (!tm_has(TM_T(m, t), b))
            continue;
        apex++;
        tm_wing(m, t, a, b, &sax, &sbx);
        o1 = TM_A(m, sax);
        o2 = TM_A(m, sbx);
        if ((o1 < 0 && o2 < 0) || (o1 >= 0 && o2 >= 0 && o1 / 3 == o2 / 3))
            return 0;
    }
    s2 = ++m->stamp;
    for (i = 0; i < nb; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, wb, i));
        int k;
        for (k = 0; k < 3; k++)
            if (T[k] != a && T[k] != b && TM_V(m, T[k])->stamp == s1) {
                common++;
                TM_V(m, T[k])->stamp = s2;
            }
    }
    return common == apex;
}

/* Facets of v's fan m->fan[w] (except those on edge a-b) checked with a
 * and b both at xn: no fold, quality (the smallest into *qnew, and the
 * smallest before into *qold unless NULL), and (strict) no edge longer
 * than lmax. */
static int tm_ring_ok(const tm_mesh *m, int w, int32_t n, int32_t a, int32_t b,
                      const double *xn, int strict, double lmax, double *qold, double *qnew)
{
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, w, i));
        const double *p[3], *q[3];
        double no[3], nn[3], qo, qn;
        int k;
        if (tm_has(T, a) && tm_has(T, b))
            continue;
        for (k = 0; k < 3; k++) {
            p[k] = TM_V(m, T[k])->x;
            q[k] = (T[k] == a || T[k] == b) ? xn : p[k];
        }
        tm_normal(p[0], p[1], p[2], no);
        tm_normal(q[0], q[1], q[2], nn);
        if (!tm_same_side(nn, no, strict ? 0.7 : 0.2))
            return 0;
        qn = tm_quality_nn(q[0], q[1], q[2], nn);
        if (qn < *qnew) *qnew = qn;
        if (qold) {
            qo = tm_quality_nn(p[0], p[1], p[2], no);
            if (qo < *qold) *qold = qo;
        }
        if (strict)
            for (k = 0; k < 3; k++)
                if (T[k] != a && T[k] != b && tm_dist(xn, p[k]) > lmax)
                    return 0;
    }
    return 1;
}

/* May x (fan wx) and y (fan wy) merge into one node at xn, y kept?
 * strict: quality and length limits; otherwise only no fold (doomed
 * ridge nodes). */
static int tm_collapse_ok(const tm_mesh *m, int32_t x, int wx, int32_t nx, int32_t y, int wy,
                          int32_t ny, const double *xn, int strict)
{
    double qold = 1.0, qnew = 1.0, lmax = 4.0 / 3.0 * TM_V(m, y)->h;
    /* the old qualities only when the new ones are low (rarely) */
    if (!tm_ring_ok(m, wx, nx, x, y, xn, strict, lmax, NULL, &qnew) ||
        !tm_ring_ok(m, wy, ny, x, y, xn, strict, lmax, NULL, &qnew))
        return 0;
    if (strict ? qnew >= 0.3 : qnew > 0.02)
        return 1;
    qnew = 1.0;
    tm_ring_ok(m, wx, nx, x, y, xn, strict, lmax, &qold, &qnew);
    tm_ring_ok(m, wy, ny, x, y, xn, strict, lmax, &qold, &qnew);
    return qnew >= qold;
}

/* Remove a (fan m->fan[w], n facets) onto b placed at xn: the facets on
 * a-b go, the two other sides of each are glued together (a ridge if
 * either was), a becomes b in the rest. */
static void tm_do_collapse(tm_mesh *m, int32_t a, int32_t b, int w, int32_t n, const double *xn,
                           int32_t bgtri)
{
    tm_vert *vb = TM_V(m, b);
    int32_t i;
    memcpy(vb->x, xn, 3 * sizeof(double));
    if (bgtri >= 0) {
        vb->bgtri = bgtri;
        tm_size(m, vb);
    }
    tm_wake(m, a, w, n);
    for (i = 0; i < n; i++) {
        int32_t t = TM_FAN(m, w, i), *T = TM_T(m, t);
        if (tm_has(T, b)) {
            int32_t sax, sbx, o1, o2, x = T[0], keep;
            uint8_t r;
            int k;
            for (k = 1; k < 3; k++)
                if (x == a || x == b)
                    x = T[k];
            tm_wing(m, t, a, b, &sax, &sbx);
            o1 = TM_A(m, sax);
            o2 = TM_A(m, sbx);
            r = (uint8_t)(TM_R(m, sax) | TM_R(m, sbx));
            tm_glue(m, o1, o2, r);
            keep = o2 >= 0 ? o2 / 3 : o1 / 3;
            TM_V(m, x)->tri = keep;
            vb->tri = keep;
            T[0] = T[1] = T[2] = -1;
        } else {
            T[tm_local(T, a)] = b;
        }
    }
    TM_V(m, a)->dead = 1;
    TM_V(m, a)->tri = -1;
}

/* May node x move onto its neighbour across an edge (ridge or not)? */
static int tm_movable(const tm_mesh *m, int ridge, int32_t x)
{
    const tm_vert *v = TM_V(m, x);
    if (v->pinned)
        return 0;
    if (ridge)
        return v->kind == GR_BG_RIDGE && v->doomed;
    return v->kind == GR_BG_SMOOTH;
}

static int tm_collapse_cands(const tm_mesh *m, gr_vec *cand)
{
    int32_t t, nt = TM_NT(m);
    for (t = 0; t < nt; t++) {
        const int32_t *T = TM_T(m, t);
        int k;
        if (T[0] < 0)
            continue;
        for (k = 0; k < 3; k++) {
            int32_t a = T[k], b = T[(k + 1) % 3], s = TM_A(m, 3 * t + k);
            int ridge = TM_R(m, 3 * t + k);
            int doomed = ridge && (TM_V(m, a)->doomed || TM_V(m, b)->doomed);
            tm_cand c;
            if (s >= 0 && s / 3 < t)
                continue; /* each edge once */
            c.len = tm_dist(TM_V(m, a)->x, TM_V(m, b)->x);
            if (!doomed && (ridge || c.len >= 0.8 * tm_target(m, a, b)))
                continue;
            if (doomed)
                c.len = -1.0 / (1.0 + c.len); /* doomed first */
            c.a = a;
            c.b = b;
            GR_TRY(gr_vec_push(m->ctx, cand, &c));
        }
    }
    return GR_OK;
}

/* Edges shorter than this times the size collapse onto one of their
 * nodes (on the background already) without trying the midpoint first,
 * whose projection was a fifth of the coarsening of a fine background;
 * the smoothing places the node afterwards. */
#define TM_COLLAPSE_MID 0.3

/* Try to collapse edge a-b: 1 when done. */
static int tm_try_collapse(tm_mesh *m, int32_t a, int32_t b)
{
    int32_t na, nb, s, from = -1, to = -1, bt = -1, side;
    double xn[3];
    int ridge, strict;
    if (TM_V(m, a)->dead || TM_V(m, b)->dead)
        return 0;
    na = tm_fan(m, a, 0);
    s = na > 0 ? tm_find_side(m, a, b, na) : -1;
    if (s < 0)
        return 0;
    ridge = TM_R(m, s);
    if (ridge ? !(TM_V(m, a)->doomed || TM_V(m, b)->doomed)
              : tm_dist(TM_V(m, a)->x, TM_V(m, b)->x) >= 0.8 * tm_target(m, a, b))
        return 0;
    nb = tm_fan(m, b, 1);
    if (nb <= 0 || !tm_link_ok(m, a, b, 0, na, 1, nb))
        return 0;
    strict = !ridge;
    if (!ridge && tm_movable(m, 0, a) && tm_movable(m, 0, b) &&
        tm_dist(TM_V(m, a)->x, TM_V(m, b)->x) >= TM_COLLAPSE_MID * tm_target(m, a, b)) {
        /* both free: merge at the projected midpoint */
        double mid[3];
        int k;
        for (k = 0; k < 3; k++)
            mid[k] = 0.5 * (TM_V(m, a)->x[k] + TM_V(m, b)->x[k]);
        /* the unprojected midpoint first: most refusals cost no projection */
        if (tm_collapse_ok(m, a, 0, na, b, 1, nb, mid, strict)) {
            bt = tm_project(m, TM_T(m, s / 3)[3], TM_V(m, a)->bgtri, mid, xn);
            if (!tm_collapse_ok(m, a, 0, na, b, 1, nb, xn, strict))
                bt = -1;
        }
        if (bt >= 0) {
            from = a;
            to = b;
        }
    }
    for (side = 0; side < 2 && from < 0; side++) {
        int32_t x = side ? b : a, y = side ? a : b;
        int wx = side, wy = !side;
        int32_t nx = side ? nb : na, ny = side ? na : nb;
        if (tm_movable(m, ridge, x) && !TM_V(m, y)->pinned &&
            tm_collapse_ok(m, x, wx, nx, y, wy, ny, TM_V(m, y)->x, strict)) {
            from = x;
            to = y;
            memcpy(xn, TM_V(m, y)->x, sizeof xn);
            bt = -1;
        }
    }
    if (from < 0)
        return 0;
    tm_do_collapse(m, from, to, from == a ? 0 : 1, from == a ? na : nb, xn, bt);
    if (bt >= 0) /* to moved: its own facets changed too */
        tm_wake(m, to, from == a ? 1 : 0, from == a ? nb : na);
    return 1;
}

/* Collapse the short edges (and doomed ridge nodes) shortest first; each
 * is checked again when its turn comes, so collapses cascade. */
static int tm_collapse_pass(tm_mesh *m, int32_t *count)
{
    gr_vec cand;
    size_t i;
    int rc;
    gr_vec_init(&cand, sizeof(tm_cand));
    *count = 0;
    rc = tm_collapse_cands(m, &cand);
    if (rc == GR_OK)
        rc = tm_cand_sort(m->ctx, &cand);
    if (rc == GR_OK) {
        for (i = 0; i < cand.n; i++) {
            const tm_cand *c = &GR_VEC_AT(&cand, tm_cand, i);
            *count += tm_try_collapse(m, c->a, c->b);
        }
    }
    gr_vec_free(m->ctx, &cand);
    return rc;
}

/* ---- swaps ---- */

static int tm_flip_better(const double *pa, const double *pb, const double *pc,
                          const double *pd);

/* Would swapping a-b for c-d (facets (a b c), (b a d)) move toward
 * Delaunay, raise the smallest angle and fold nothing? */
static int tm_flip_wanted(const double *pa, const double *pb, const double *pc, const double *pd)
{
    double n0[3], n1[3], u[3], w[3], cc, cd;
    /* Delaunay: angles at c and d sum beyond pi */
    tm_sub(pa, pc, u);
    tm_sub(pb, pc, w);
    tm_cross(u, w, n0);
    cc = tm_dot(u, w) / sqrt(tm_dot(n0, n0) + 1e-300);
    tm_sub(pa, pd, u);
    tm_sub(pb, pd, w);
    tm_cross(u, w, n1);
    cd = tm_dot(u, w) / sqrt(tm_dot(n1, n1) + 1e-300);
    if (cc + cd >= 0)
        return 0;
    return tm_flip_better(pa, pb, pc, pd);
}

/* Would swapping a-b for c-d raise the smallest angle and fold nothing? */
static int tm_flip_better(const double *pa, const double *pb, const double *pc, const double *pd)
{
    double n0[3], n1[3], m0[3], m1[3];
    if (!(fmax(tm_min_angle_cos(pa, pd, pc), tm_min_angle_cos(pd, pb, pc)) <
          fmax(tm_min_angle_cos(pa, pb, pc), tm_min_angle_cos(pb, pa, pd))))
        return 0;
    tm_normal(pa, pb, pc, n0);
    tm_normal(pb, pa, pd, n1);
    tm_normal(pa, pd, pc, m0);
    tm_normal(pd, pb, pc, m1);
    return tm_same_side(m0, n0, 0.0) && tm_same_side(m0, n1, 0.0) &&
           tm_same_side(m1, n0, 0.0) && tm_same_side(m1, n1, 0.0) &&
           tm_same_side(m0, m1, 0.5);
}

/* Swap side k of t (a -> b) with the facet u across (b a d):
 *
 *          c               c
 *         / \             /|\
 *        / t \           / | \      t = (a d c)
 *       a-----b   ->    a  |  b
 *        \ u /           \ | /      u = (d b c)
 *         \ /             \|/
 *          d               d
 */
static void tm_flip(tm_mesh *m, int32_t t, int k)
{
    const int32_t *T = TM_T(m, t);
    int32_t a = T[k], b = T[(k + 1) % 3], c = T[(k + 2) % 3];
    int32_t s = TM_A(m, 3 * t + k), u = s / 3, j = s % 3, d = TM_T(m, u)[(j + 2) % 3];
    int32_t s_bc = TM_A(m, 3 * t + (k + 1) % 3), s_ca = TM_A(m, 3 * t + (k + 2) % 3);
    int32_t s_ad = TM_A(m, 3 * u + (j + 1) % 3), s_db = TM_A(m, 3 * u + (j + 2) % 3);
    uint8_t r_bc = TM_R(m, 3 * t + (k + 1) % 3), r_ca = TM_R(m, 3 * t + (k + 2) % 3);
    uint8_t r_ad = TM_R(m, 3 * u + (j + 1) % 3), r_db = TM_R(m, 3 * u + (j + 2) % 3);
    tm_set_tri(m, t, a, d, c);
    tm_set_tri(m, u, d, b, c);
    tm_glue(m, 3 * t, s_ad, r_ad);
    tm_glue(m, 3 * t + 1, 3 * u + 2, 0);
    tm_glue(m, 3 * t + 2, s_ca, r_ca);
    tm_glue(m, 3 * u, s_db, r_db);
    tm_glue(m, 3 * u + 1, s_bc, r_bc);
    TM_V(m, a)->tri = TM_V(m, c)->tri = TM_V(m, d)->tri = t;
    TM_V(m, b)->tri = u;
    TM_V(m, a)->calm = TM_V(m, b)->calm = TM_V(m, c)->calm = TM_V(m, d)->calm = 0;
}

static int tm_flip_pass(tm_mesh *m, int32_t *count)
{
    int32_t t, nt = TM_NT(m);
    *count = 0;
    for (t = 0; t < nt; t++) {
        int k, dt;
        if (TM_T(m, t)[0] < 0)
            continue;
        dt = TM_D(m, t);
        TM_D(m, t) = 0;
        for (k = 0; k < 3; k++) {
            const int32_t *T = TM_T(m, t), *U;
            int32_t s = TM_A(m, 3 * t + k), c = T[(k + 2) % 3], d;
            /* only sides of facets changed since the last pass */
            if (s < 0 || TM_R(m, 3 * t + k) || (!dt && !TM_D(m, s / 3)))
                continue;
            U = TM_T(m, s / 3);
            d = U[(s % 3 + 2) % 3];
            if (U[3] != T[3] || c == d ||
                !tm_flip_wanted(TM_V(m, T[k])->x, TM_V(m, T[(k + 1) % 3])->x, TM_V(m, c)->x,
                                TM_V(m, d)->x) ||
                tm_adjacent(m, c, d))
                continue;
            tm_flip(m, t, k);
            dt = 1;
            (*count)++;
        }
    }
    return m->oom ? GR_ENOMEM : GR_OK;
}

/* ---- smoothing ---- */

/* Smallest quality of v's fan (m->fan[0], n facets) with v at xv; 0
 * when a facet turns by more than 60 degrees from its normal in oldn. */
static double tm_ring_quality(const tm_mesh *m, int32_t v, int32_t n, const double *xv,
                              const double *oldn)
{
    double qmin = 1.0;
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, 0, i));
        const double *p[3];
        double nrm[3], q;
        int k;
        for (k = 0; k < 3; k++)
            p[k] = T[k] == v ? xv : TM_V(m, T[k])->x;
        tm_normal(p[0], p[1], p[2], nrm);
        if (!tm_same_side(nrm, oldn + 3 * i, 0.5))
            return 0.0;
        q = tm_quality_n(p[0], p[1], p[2], 0.5 * sqrt(tm_dot(nrm, nrm)));
        if (q < qmin)
            qmin = q;
    }
    return qmin;
}

/* The tangential move of v toward the area-weighted centroid of its fan
 * (normals of the fan into oldn, its smallest quality into qmin); 0 when
 * the fan has no area. */
static int tm_smooth_move(const tm_mesh *m, int32_t v, int32_t n, double *oldn, double *d,
                          double *qmin)
{
    double g[3] = {0, 0, 0}, nsum[3] = {0, 0, 0}, area = 0, nl, dn;
    int32_t i;
    int k;
    *qmin = 1.0;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, 0, i));
        const double *a = TM_V(m, T[0])->x, *b = TM_V(m, T[1])->x, *c = TM_V(m, T[2])->x;
        double *nrm = oldn + 3 * i, A, q;
        tm_normal(a, b, c, nrm);
        A = 0.5 * sqrt(tm_dot(nrm, nrm));
        q = tm_quality_n(a, b, c, A);
        if (q < *qmin)
            *qmin = q;
        for (k = 0; k < 3; k++) {
            g[k] += A * (a[k] + b[k] + c[k]) / 3.0;
            nsum[k] += nrm[k];
        }
        area += A;
    }
    nl = sqrt(tm_dot(nsum, nsum));
    if (!(area > 0) || !(nl > 0))
        return 0;
    for (k = 0; k < 3; k++) {
        g[k] /= area;
        nsum[k] /= nl;
    }
    tm_sub(g, TM_V(m, v)->x, d);
    dn = tm_dot(d, nsum);
    for (k = 0; k < 3; k++)
        d[k] -= dn * nsum[k];
    return 1;
}

/* Move v (fan in m->fan[0]) if its ring improves: 1 when it moved by
 * more than TM_SMOOTH_TOL of its size (its neighbours are then smoothed
 * again); a move shorter than that is not made. */
#define TM_SMOOTH_TOL 0.03
static int tm_smooth_node(tm_mesh *m, int32_t v, int32_t n, double *oldn)
{
    tm_vert *tv = TM_V(m, v);
    double d[3], x[3], p[3], qold, qnew;
    int32_t bt, patch = TM_T(m, TM_FAN(m, 0, 0))[3];
    int k, step;
    if (!tm_smooth_move(m, v, n, oldn, d, &qold))
        return 0;
    if (tm_dot(d, d) < m->smooth_min * m->smooth_min * tv->h * tv->h) /* close enough */
        return 0;
    for (step = 0; step < 3; step++) {
        double f = step == 0 ? 1.0 : step == 1 ? 0.5 : 0.25;
        for (k = 0; k < 3; k++)
            x[k] = tv->x[k] + f * d[k];
        bt = tm_project(m, patch, tv->bgtri, x, p);
        qnew = tm_ring_quality(m, v, n, p, oldn);
        if (qnew > 0 && (qnew >= qold || qnew >= m->qkeep)) {
            int moved = tm_dist(p, tv->x) > TM_SMOOTH_TOL * tv->h;
            memcpy(tv->x, p, sizeof p);
            if (bt >= 0) {
                tv->bgtri = bt;
                tm_size(m, tv);
                tm_grade_ring(m, v, 0, n);
            }
            return moved;
        }
    }
    return 0;
}

/* Smooth every node whose ring changed or moved since it was last
 * found in place. */
static int tm_smooth_pass(tm_mesh *m, int32_t *count)
{
    int32_t v, nv = (int32_t)m->v.n;
    gr_vec nrm;
    int rc = GR_OK;
    gr_vec_init(&nrm, 3 * sizeof(double));
    *count = 0;
    for (v = 0; v < nv && rc == GR_OK; v++) {
        tm_vert *tv = TM_V(m, v);
        int32_t n;
        if (tv->dead || tv->calm || tv->pinned || tv->kind != GR_BG_SMOOTH)
            continue;
        n = tm_fan(m, v, 0);
        if (n <= 0)
            continue;
        rc = gr_vec_reserve(m->ctx, &nrm, (size_t)n);
        if (rc != GR_OK)
            break;
        if (tm_smooth_node(m, v, n, (double *)nrm.data)) {
            tm_wake(m, v, 0, n);
            (*count)++;
        } else {
            tv->calm = 1;
        }
    }
    gr_vec_free(m->ctx, &nrm);
    return rc == GR_OK && m->oom ? GR_ENOMEM : rc;
}


/* ---- angle repair ----
 *
 * Splits, collapses and Delaunay swaps driven by lengths leave a few
 * small angles where the size changes fast or the ridges are close (tip
 * caps, strips, corners).  Each facet with an angle under TM_ANGLE_BAD is
 * repaired by the first local operation that raises the smallest angle
 * of the facets it touches: a swap of one of its sides (Delaunay or not),
 * a collapse of its shortest side or of one of its smooth nodes, a split
 * of its longest side when that is over TM_ANGLE_SPLIT times the size, or
 * a move of one of its smooth nodes to the best of a few candidate
 * places. */
#define TM_ANGLE_BAD (22.0 * 3.14159265358979323846 / 180.0)
#define TM_ANGLE_BAD_COS 0.92718385456678742 /* cos 22 degrees */
#define TM_ANGLE_SPLIT 1.2
/* Nodes with more facets than this (hubs: a coarse facet's apex facing a
 * finely spaced ridge) are left out of the angle repair's collapses and
 * moves: each candidate costs a walk of the hub's fan, for each of the
 * hub's facets, and no collapse or move of one node raises the angles
 * of hundreds of slivers; splits and swaps still work there. */
#define TM_ANGLE_HUB 48
/* The angle repair's splits stop once the mesh has this many times the
 * facets its sizes ask for (area / (0.433 h^2) summed over the facets):
 * beside a ridge spaced hundreds of times finer than the facets around
 * (a ridge table's node count on a coarse background) each split made
 * new small angles, and the repair refined without end (a fuzz input:
 * 47.6 k facets where the sizes asked for 5 k, 45 s). */
#define TM_ANGLE_GROWTH 2.0

/* Smallest angles over the facets of fan w (n facets) before and with a
 * (and b, when b >= 0) at xn, skipping the facets on edge a-b; 0 when a
 * facet would turn by more than 60 degrees or a new edge (to a node not
 * marked with stamp old) be longer than lmax. */
static int tm_ring_angles(const tm_mesh *m, int w, int32_t n, int32_t a, int32_t b,
                          const double *xn, double lmax, int32_t old, double *aold,
                          double *anew)
{
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, w, i));
        const double *p[3], *q[3];
        double no[3], nn[3], x;
        int k;
        if (b >= 0 && tm_has(T, a) && tm_has(T, b))
            continue;
        for (k = 0; k < 3; k++) {
            p[k] = TM_V(m, T[k])->x;
            q[k] = (T[k] == a || T[k] == b) ? xn : p[k];
        }
        tm_normal(p[0], p[1], p[2], no);
        tm_normal(q[0], q[1], q[2], nn);
        if (!tm_same_side(nn, no, 0.5))
            return 0;
        for (k = 0; k < 3; k++)
            if (q[k] != xn && TM_V(m, T[k])->stamp != old && tm_dist(xn, q[k]) > lmax)
                return 0;
        x = tm_min_angle(p[0], p[1], p[2]);
        if (x < *aold) *aold = x;
        x = tm_min_angle(q[0], q[1], q[2]);
        if (x < *anew) *anew = x;
    }
    return 1;
}

/* The smallest angle around after x (fan w, nx facets) merges into y
 * (fan !w, ny facets) at y's place, 0 when not allowed (see
 * tm_ring_angles; edges new to y at most lmax); *aold: the smallest
 * angle around before. */
static double tm_merge_angle(tm_mesh *m, int32_t x, int w, int32_t nx, int32_t y, int32_t ny,
                             double *aold)
{
    double o = 4.0, nw = 4.0, lmax = 2.0 * TM_V(m, y)->h;
    int32_t st, i;
    for (i = 0; i < nx; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, w, i));
        if (tm_has(T, y))
            o = fmin(o, tm_min_angle(TM_V(m, T[0])->x, TM_V(m, T[1])->x, TM_V(m, T[2])->x));
    }
    st = tm_mark_ring(m, y, !w, ny);
    if (!tm_ring_angles(m, w, nx, x, y, TM_V(m, y)->x, lmax, st, &o, &nw) ||
        !tm_ring_angles(m, !w, ny, x, y, TM_V(m, y)->x, HUGE_VAL, st, &o, &nw))
        return 0;
    *aold = o;
    return nw;
}

/* Remove smooth node x by a collapse onto the neighbour (across a side
 * that is not a ridge) that raises the smallest angle around the most.
 * 1 when done. */
static int tm_angle_remove(tm_mesh *m, int32_t x)
{
    int32_t nx, i, best_y = -1;
    double best = 0;
    if (!tm_movable(m, 0, x))
        return 0;
    nx = tm_fan_upto(m, x, 0, TM_ANGLE_HUB);
    if (nx <= 0 || nx > TM_ANGLE_HUB)
        return 0;
    for (i = 0; i < nx; i++) {
        int32_t t = TM_FAN(m, 0, i), l = tm_local(TM_T(m, t), x), y, ny, s;
        double aold = 4.0, anew;
        /* each neighbour once: the one after x in each facet */
        y = TM_T(m, t)[(l + 1) % 3];
        s = 3 * t + l;
        if (TM_R(m, s) || TM_V(m, y)->pinned)
            continue;
        ny = tm_fan_upto(m, y, 1, TM_ANGLE_HUB);
        if (ny <= 0 || ny > TM_ANGLE_HUB || !tm_link_ok(m, x, y, 0, nx, 1, ny))
            continue;
        anew = tm_merge_angle(m, x, 0, nx, y, ny, &aold);
        if (anew > aold + 1e-3 && anew > best) {
            best = anew;
            best_y = y;
        }
    }
    if (best_y < 0)
        return 0;
    {
        double xn[3];
        memcpy(xn, TM_V(m, best_y)->x, sizeof xn);
        tm_do_collapse(m, x, best_y, 0, nx, xn, -1);
    }
    return 1;
}

/* Collapse edge a-b (not a ridge) when that raises the smallest angle
 * around: x onto y for whichever smooth x does better.  1 when done. */
static int tm_angle_collapse(tm_mesh *m, int32_t a, int32_t b)
{
    int32_t na = tm_fan_upto(m, a, 0, TM_ANGLE_HUB), nb, s, from = -1;
    double best = 0; /* a collapse that is not allowed has angle 0 */
    int side;
    if (na > TM_ANGLE_HUB)
        return 0;
    s = na > 0 ? tm_find_side(m, a, b, na) : -1;
    if (s < 0 || TM_R(m, s))
        return 0;
    nb = tm_fan_upto(m, b, 1, TM_ANGLE_HUB);
    if (nb <= 0 || nb > TM_ANGLE_HUB || !tm_link_ok(m, a, b, 0, na, 1, nb))
        return 0;
    for (side = 0; side < 2; side++) {
        int32_t x = side ? b : a, y = side ? a : b;
        double aold = 4.0, anew;
        if (!tm_movable(m, 0, x) || TM_V(m, y)->pinned)
            continue;
        anew = side ? tm_merge_angle(m, b, 1, nb, a, na, &aold)
                    : tm_merge_angle(m, a, 0, na, b, nb, &aold);
        if (anew > aold + 1e-3 && anew > best) {
            best = anew;
            from = x;
        }
    }
    if (from < 0)
        return 0;
    {
        double xn[3];
        int32_t to = from == a ? b : a;
        memcpy(xn, TM_V(m, to)->x, sizeof xn);
        tm_do_collapse(m, from, to, from == a ? 0 : 1, from == a ? na : nb, xn, -1);
    }
    return 1;
}

/* Move smooth node v to the candidate place that most raises the
 * smallest angle of its fan: toward the centroid of the fan, or toward
 * the apex that would make its worst facet equilateral.  1 when moved. */
static int tm_angle_smooth(tm_mesh *m, int32_t v, double *oldn)
{
    tm_vert *tv = TM_V(m, v);
    int32_t n, i, worst = -1, patch, bt, bestbt = -1;
    double d[3], q, aold = 4.0, anew, best, bestx[3], cand[3], nrm[3], wa = 4.0;
    int c, k;
    if (tv->dead || tv->pinned || tv->kind != GR_BG_SMOOTH)
        return 0;
    n = tm_fan_upto(m, v, 0, TM_ANGLE_HUB);
    if (n <= 0 || n > TM_ANGLE_HUB || !tm_smooth_move(m, v, n, oldn, d, &q))
        return 0;
    for (i = 0; i < n; i++) {
        const int32_t *T = TM_T(m, TM_FAN(m, 0, i));
        double x = tm_min_angle(TM_V(m, T[0])->x, TM_V(m, T[1])->x, TM_V(m, T[2])->x);
        if (x < wa) {
            wa = x;
            worst = i;
        }
    }
    aold = wa;
    best = aold + 1e-3;
    patch = TM_T(m, TM_FAN(m, 0, 0))[3];
    for (c = 0; c < 5; c++) {
        double x[3], p[3];
        if (c < 3) {
            double f = c == 0 ? 1.0 : c == 1 ? 0.5 : 0.25;
            for (k = 0; k < 3; k++)
                x[k] = tv->x[k] + f * d[k];
        } else {
            /* apex of the equilateral facet on the side of the worst
             * facet opposite v, in that facet's plane */
            const int32_t *T = TM_T(m, TM_FAN(m, 0, worst));
            int l = tm_local(T, v);
            const double *pb = TM_V(m, T[(l + 1) % 3])->x, *pc = TM_V(m, T[(l + 2) % 3])->x;
            double e[3], mid[3], u[3], len, nl;
            tm_normal(tv->x, pb, pc, nrm);
            tm_sub(pc, pb, e);
            tm_cross(nrm, e, u); /* points from edge b-c toward v */
            len = sqrt(tm_dot(e, e));
            nl = sqrt(tm_dot(u, u));
            if (!(nl > 0))
                continue;
            for (k = 0; k < 3; k++) {
                mid[k] = 0.5 * (pb[k] + pc[k]);
                cand[k] = mid[k] - u[k] / nl * len * 0.8660254037844386;
            }
            for (k = 0; k < 3; k++)
                x[k] = c == 3 ? cand[k] : 0.5 * (tv->x[k] + cand[k]);
        }
        bt = tm_project(m, patch, tv->bgtri, x, p);
        {
            double o = 4.0;
            anew = 4.0;
            if (!tm_ring_angles(m, 0, n, v, -1, p, 2.0 * tv->h, -1, &o, &anew))
                continue;
        }
        if (anew > best) {
            best = anew;
            memcpy(bestx, p, sizeof bestx);
            bestbt = bt;
        }
    }
    if (!(best > aold + 1e-3) || bestbt < 0)
        return 0;
    memcpy(tv->x, bestx, sizeof bestx);
    tv->bgtri = bestbt;
    tm_size(m, tv);
    tm_grade_ring(m, v, 0, n);
    tm_wake(m, v, 0, n);
    return 1;
}

/* The facets the sizes ask for (area / (0.433 h^2) summed over the
 * facets, h the mean of the nodes') and the live facets (*nlive). */
static double tm_wanted(const tm_mesh *m, int32_t *nlive)
{
    int32_t t, nt = TM_NT(m);
    double want = 0;
    *nlive = 0;
    for (t = 0; t < nt; t++) {
        const int32_t *T = TM_T(m, t);
        double n[3], h;
        if (T[0] < 0)
            continue;
        tm_normal(TM_V(m, T[0])->x, TM_V(m, T[1])->x, TM_V(m, T[2])->x, n);
        h = (TM_V(m, T[0])->h + TM_V(m, T[1])->h + TM_V(m, T[2])->h) / 3.0;
        want += 0.5 * sqrt(tm_dot(n, n)) / (0.433 * h * h);
        (*nlive)++;
    }
    return want;
}

/* Repair the facets with an angle under TM_ANGLE_BAD; *count: done. */
static int tm_angle_pass(tm_mesh *m, int32_t *count)
{
    int32_t t, nt = TM_NT(m), nlive;
    double room = TM_ANGLE_GROWTH * tm_wanted(m, &nlive) + 64 - nlive; /* splits left */
    gr_vec nrm;
    int rc = GR_OK;
    gr_vec_init(&nrm, 3 * sizeof(double));
    *count = 0;
    for (t = 0; t < nt && rc == GR_OK; t++) {
        const int32_t *T = TM_T(m, t);
        const double *p[3];
        double ang[3];
        int k, kmin = 0, done = 0;
        if (T[0] < 0)
            continue;
        for (k = 0; k < 3; k++)
            p[k] = TM_V(m, T[k])->x;
        if (tm_min_angle_cos(p[0], p[1], p[2]) < TM_ANGLE_BAD_COS)
            continue; /* the common case, without arc tangents */
        for (k = 0; k < 3; k++) {
            double u[3], w[3], c[3];
            tm_sub(p[(k + 1) % 3], p[k], u);
            tm_sub(p[(k + 2) % 3], p[k], w);
            tm_cross(u, w, c);
            ang[k] = atan2(sqrt(tm_dot(c, c)), tm_dot(u, w));
            if (ang[k] < ang[kmin])
                kmin = k;
        }
        if (ang[kmin] >= TM_ANGLE_BAD)
            continue;
        /* swaps of its sides */
        for (k = 0; k < 3 && !done; k++) {
            int32_t s = TM_A(m, 3 * t + k), c = T[(k + 2) % 3], d;
            const int32_t *U;
            if (s < 0 || TM_R(m, 3 * t + k))
                continue;
            U = TM_T(m, s / 3);
            d = U[(s % 3 + 2) % 3];
            if (U[3] != T[3] || c == d ||
                !tm_flip_better(p[k], p[(k + 1) % 3], TM_V(m, c)->x, TM_V(m, d)->x) ||
                tm_adjacent(m, c, d))
                continue;
            tm_flip(m, t, k);
            done = 1;
        }
        /* collapse of the side opposite the small angle, or of one of
         * its smooth nodes onto any neighbour */
        if (!done)
            done = tm_angle_collapse(m, T[(kmin + 1) % 3], T[(kmin + 2) % 3]);
        for (k = 0; k < 3 && !done; k++)
            if (TM_T(m, t)[0] >= 0)
                done = tm_angle_remove(m, TM_T(m, t)[k]);
        /* a split of its longest side when that is long for the size
         * (a fine ridge beside coarse facets: the point opposite the
         * small angle the sizes ask for) */
        if (!done) {
            int kl = 0;
            int32_t su;
            double l[3];
            for (k = 0; k < 3; k++)
                l[k] = tm_dist(p[k], p[(k + 1) % 3]);
            for (k = 1; k < 3; k++)
                if (l[k] > l[kl])
                    kl = k;
            su = TM_A(m, 3 * t + kl);
            if (room < 1 && !m->capped) {
                m->capped = 1;
                gr_log(m->ctx, GR_LOG_INFO, "surf: the angle repair stopped refining at %d "
                       "facets, %.0f times what the sizes ask for: some small angles are left",
                       (int)nlive, TM_ANGLE_GROWTH);
            }
            if (room >= 1 && su >= 0 && !TM_R(m, 3 * t + kl) &&
                l[kl] > TM_ANGLE_SPLIT * tm_target(m, T[kl], T[(kl + 1) % 3]) &&
                TM_T(m, su / 3)[3] == T[3] &&
                TM_T(m, su / 3)[(su % 3 + 2) % 3] != T[(kl + 2) % 3]) {
                rc = tm_split(m, t, kl, &done);
                room -= 2;
            }
        }
        /* moves of its smooth nodes, the small angle's node last */
        for (k = 1; k <= 3 && !done; k++) {
            int32_t v = TM_T(m, t)[(kmin + k) % 3], n;
            if (TM_T(m, t)[0] < 0)
                break;
            n = tm_fan_upto(m, v, 0, TM_ANGLE_HUB);
            if (n <= 0 || n > TM_ANGLE_HUB)
                continue;
            rc = gr_vec_reserve(m->ctx, &nrm, (size_t)n);
            if (rc != GR_OK)
                break;
            done = tm_angle_smooth(m, v, (double *)nrm.data);
        }
        *count += done;
    }
    gr_vec_free(m->ctx, &nrm);
    return rc == GR_OK && m->oom ? GR_ENOMEM : rc;
}

/* ---- crossing repair (the front's polishing only) ----
 *
 * The facets are chords of the background: where a part is thinner than
 * the sag of its chords (a wing tip 0.01 thick meshed at 0.11:
 * tcad-shuttle at diag/80 to diag/160, a smoothing move there or the
 * front's own triangles) two facets of one part can cross although the
 * background does not.  After the sweeps every pair of crossing facets
 * (exact: gr_tri_pair_crosses over gr_tri_box_pairs, as the warning of
 * gr_surf_mesh counts them)
 * of one connected part is looked for, also with the coordinates rounded
 * to float (an STL file's: shuttle diag/80 and /120 crossed only there);
 * each facet of a pair has its longest side that is not a ridge split at
 * its midpoint projected onto the patch, which brings its chords nearer
 * the background, until none crosses; after TM_CROSS_ROUNDS rounds, or
 * when the splits make crossings faster than they remove them, the mesh is
 * put back as it was.  Facets of different parts are left
 * alone: parts that interpenetrate (a pitot tube through its plate) cross
 * by design. */
#define TM_CROSS_ROUNDS 8
/* More pairs than this to begin with: the background itself crosses (a
 * fuzz input's folded open sheet: the rounds of splits multiplied the
 * facets past the replay's 600 s); no repair. */
#define TM_CROSS_MAX 500
/* The search gives up after 32 box pairs per facet (the alike neighbours
 * skipped, a mesh has about 13 per facet):
 * the same fuzz input's facets all met in one box (6230 facets, 19 M
 * pairs of exact tests on huge coordinates). */
#define TM_CROSS_GAVE_UP 2

typedef struct tm_xq {
    const double *xyz;
    const double *xyzf;  /* the same rounded to float, as STL keeps them */
    const int32_t *tri;  /* packed live facets */
    const int32_t *part; /* per node: its part's root */
    double *n;           /* per packed facet: its normal */
    uint8_t *bad;        /* per packed facet */
    double budget;       /* pairs of boxes left to look at */
    int32_t npair;
    gr_xcount *all;      /* NULL, or every crossing pair counted (the
                            warning's count, ready for gr_surf_mesh) */
} tm_xq;

static int32_t tm_root(int32_t *up, int32_t a)
{
    while (up[a] != a)
        a = up[a] = up[up[a]];
    return a;
}

/* Do facets A and B share a node while facing alike?  (Then they do not
 * cross: the sweeps never let a facet turn by 60 degrees from its
 * neighbours'; most of the boxes that meet are of such neighbours.) */
static int tm_cross_alike(const tm_xq *q, const int32_t *A, const int32_t *B)
{
    int i, j, shared = 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            shared += A[i] == B[j];
    /* facet i's nodes open tri + 3 i, its normal n + 3 i */
    return shared > 0 && tm_dot(q->n + (A - q->tri), q->n + (B - q->tri)) > 0;
}

static int tm_cross_visit(void *user, int32_t t, int32_t u)
{
    tm_xq *q = (tm_xq *)user;
    const int32_t *A = q->tri + 3 * (size_t)t, *B = q->tri + 3 * (size_t)u;
    int c = -1; /* gr_tri_pair_crosses on the doubles, -1 not yet */
    if (--q->budget < 0)
        return TM_CROSS_GAVE_UP;
    if (q->all && (c = gr_tri_pair_crosses(q->xyz, A, B)) != 0) {
        gr_xcount *x = q->all;
        if (x->n++ == 0 || t < x->a || (t == x->a && u < x->b)) {
            x->a = t;
            x->b = u;
        }
    }
    if (q->part[A[0]] != q->part[B[0]] || tm_cross_alike(q, A, B))
        return 0;
    if (c < 0)
        c = gr_tri_pair_crosses(q->xyz, A, B);
    if (!c && !gr_tri_pair_crosses(q->xyzf, A, B))
        return 0;
    q->bad[t] = q->bad[u] = 1;
    q->npair++;
    return 0;
}

/* Does facet T's box meet box[6] (lo, hi)? */
static int tm_in_box(const tm_mesh *m, const int32_t *T, const double *box)
{
    int j;
    for (j = 0; j < 3; j++) {
        double a = TM_V(m, T[0])->x[j], b = TM_V(m, T[1])->x[j], c = TM_V(m, T[2])->x[j];
        if (fmax(a, fmax(b, c)) < box[j] || fmin(a, fmin(b, c)) > box[3 + j])
            return 0;
    }
    return 1;
}

/* The facets of crossing pairs inside one part into bad (facet ids), and
 * the pair count; only among the facets whose boxes meet box (NULL: all).
 * all (box NULL only; NULL none): every crossing pair of the live facets
 * counted, numbered as gr_bg_emit numbers them (n = -1 when the search
 * gave up, or when there are no fewer facets than on the background). */
static int tm_cross_find(tm_mesh *m, const double *box, gr_vec *bad, int32_t *npair,
                         gr_xcount *all)
{
    int32_t nv = (int32_t)m->v.n, nt = TM_NT(m), n = 0, t, i;
    double *xyz = (double *)gr_alloc(m->ctx, 3 * (size_t)nv + 3, sizeof(double));
    double *xyzf = (double *)gr_alloc(m->ctx, 3 * (size_t)nv + 3, sizeof(double));
    int32_t *tri = (int32_t *)gr_alloc(m->ctx, 3 * (size_t)nt + 3, sizeof(int32_t));
    int32_t *id = (int32_t *)gr_alloc(m->ctx, (size_t)nt + 1, sizeof(int32_t));
    int32_t *up = (int32_t *)gr_alloc(m->ctx, (size_t)nv + 1, sizeof(int32_t));
    uint8_t *flag = (uint8_t *)gr_alloc(m->ctx, (size_t)nt + 1, 1);
    double *nrm = (double *)gr_alloc(m->ctx, 3 * (size_t)nt + 3, sizeof(double));
    tm_xq q;
    int rc = xyz && xyzf && tri && id && up && flag && nrm ? GR_OK : GR_ENOMEM;
    bad->n = 0;
    *npair = 0;
    for (i = 0; i < nv && rc == GR_OK; i++) {
        int k;
        memcpy(xyz + 3 * (size_t)i, TM_V(m, i)->x, 3 * sizeof(double));
        for (k = 0; k < 3; k++)
            xyzf[3 * (size_t)i + k] = (double)(float)TM_V(m, i)->x[k];
        up[i] = i;
    }
    for (t = 0; t < nt && rc == GR_OK; t++) {
        const int32_t *T = TM_T(m, t);
        int k;
        if (T[0] < 0 || (box && !tm_in_box(m, T, box)))
            continue;
        for (k = 0; k < 3; k++) {
            int32_t r0 = tm_root(up, T[0]), r = tm_root(up, T[k]);
            tri[3 * (size_t)n + k] = T[k];
            if (r != r0)
                up[r] = r0;
        }
        flag[n] = 0;
        tm_normal(xyz + 3 * (size_t)T[0], xyz + 3 * (size_t)T[1], xyz + 3 * (size_t)T[2],
                  nrm + 3 * (size_t)n);
        id[n++] = t;
    }
    for (i = 0; i < nv && rc == GR_OK; i++)
        up[i] = tm_root(up, i);
    q.xyz = xyz;
    q.xyzf = xyzf;
    q.tri = tri;
    q.part = up;
    q.n = nrm;
    q.bad = flag;
    q.npair = 0;
    q.budget = 32.0 * n + 1e4;
    /* the warning counts on the output only when it has fewer facets than
     * the background (surf.c): else no count (bench_surf's naca: 1.16 M
     * pairs for nothing) */
    q.all = !box && all && n < m->bg->m->ntri ? all : NULL;
    if (all) {
        all->n = q.all ? 0 : -1;
        all->a = all->b = -1;
    }
    if (rc == GR_OK && n > 0)
        rc = gr_tri_box_pairs(m->ctx, xyz, tri, n, tm_cross_visit, &q);
    if (rc == TM_CROSS_GAVE_UP) { /* no repair: as if none crossed */
        rc = GR_OK;
        if (all)
            all->n = -1;
        q.npair = 0;
        memset(flag, 0, (size_t)n);
    }
    for (t = 0; t < n && rc == GR_OK; t++)
        if (flag[t])
            rc = gr_vec_push_i32(m->ctx, bad, id[t]);
    *npair = q.npair;
    gr_free(m->ctx, xyz);
    gr_free(m->ctx, xyzf);
    gr_free(m->ctx, tri);
    gr_free(m->ctx, id);
    gr_free(m->ctx, up);
    gr_free(m->ctx, flag);
    gr_free(m->ctx, nrm);
    return rc;
}

/* Split facet t's longest side that is not a ridge and not open. */
static int tm_split_longest(tm_mesh *m, int32_t t, int *done)
{
    const int32_t *T = TM_T(m, t);
    double best = -1;
    int k, kb = -1;
    *done = 0;
    if (T[0] < 0)
        return GR_OK;
    for (k = 0; k < 3; k++) {
        double l = tm_dist(TM_V(m, T[k])->x, TM_V(m, T[(k + 1) % 3])->x);
        if (!TM_R(m, 3 * t + k) && TM_A(m, 3 * t + k) >= 0 && l > best) {
            best = l;
            kb = k;
        }
    }
    return kb < 0 ? GR_OK : tm_split(m, t, kb, done);
}

/* Grow box to hold the facets in bad, each grown by twice its longest
 * side: the splits change facets only in there. */
static void tm_cross_box(const tm_mesh *m, const gr_vec *bad, double *box)
{
    size_t i;
    int j, k;
    for (i = 0; i < bad->n; i++) {
        const int32_t *T = TM_T(m, GR_VEC_AT(bad, int32_t, i));
        double l = 0;
        for (k = 0; k < 3; k++)
            l = fmax(l, tm_dist(TM_V(m, T[k])->x, TM_V(m, T[(k + 1) % 3])->x));
        for (k = 0; k < 3; k++)
            for (j = 0; j < 3; j++) {
                box[j] = fmin(box[j], TM_V(m, T[k])->x[j] - 2 * l);
                box[3 + j] = fmax(box[3 + j], TM_V(m, T[k])->x[j] + 2 * l);
            }
    }
}

/* The working mesh's arrays into (save) or back from (!save) keep[5]. */
static int tm_keep(tm_mesh *m, gr_vec *keep, int save)
{
    gr_vec *a[5];
    int i;
    a[0] = &m->v;
    a[1] = &m->t;
    a[2] = &m->adj;
    a[3] = &m->rf;
    a[4] = &m->dirty;
    for (i = 0; i < 5; i++) {
        gr_vec *to = save ? &keep[i] : a[i], *from = save ? a[i] : &keep[i];
        to->n = 0;
        GR_TRY(gr_vec_append(m->ctx, to, from->data, from->n));
    }
    return GR_OK;
}

static int tm_cross_repair(tm_mesh *m, int32_t *left, gr_xcount *xc)
{
    gr_vec bad, keep[5];
    int32_t round, npair = 0, first = -1, nsplit = 0, i5;
    double box[6] = {HUGE_VAL, HUGE_VAL, HUGE_VAL, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    int rc = GR_OK;
    gr_vec_init(&bad, sizeof(int32_t));
    gr_vec_init(&keep[0], sizeof(tm_vert));
    gr_vec_init(&keep[1], sizeof(int32_t));
    gr_vec_init(&keep[2], sizeof(int32_t));
    gr_vec_init(&keep[3], sizeof(uint8_t));
    gr_vec_init(&keep[4], sizeof(uint8_t));
    for (round = 0; round <= TM_CROSS_ROUNDS && rc == GR_OK; round++) {
        size_t i;
        int any = 0, done;
        /* after the first round only where the splits were */
        rc = tm_cross_find(m, round ? box : NULL, &bad, &npair, round ? NULL : xc);
        if (npair > 0 || rc != GR_OK)
            xc->n = -1; /* the repair may change the mesh */
        if (first < 0) {
            first = npair;
            if (rc == GR_OK && npair > 0)
                rc = tm_keep(m, keep, 1);
        }
        /* splits that make crossings faster than they remove them (two
         * walls on the same nodes) are given up; a round may make a few
         * (wbn at diag/10, the remesher's: 20 pairs, then 0 after 34
         * splits) */
        if (rc != GR_OK || npair == 0 || round == TM_CROSS_ROUNDS || npair > 2 * first + 8 ||
            first > TM_CROSS_MAX || nsplit > 8 * first + 64)
            break;
        tm_cross_box(m, &bad, box);
        for (i = 0; i < bad.n && rc == GR_OK; i++) {
            rc = tm_split_longest(m, GR_VEC_AT(&bad, int32_t, i), &done);
            any |= done;
            nsplit += done;
        }
        if (!any)
            break;
    }
    /* splits that leave crossings are undone: they only cost angles
     * (wbn's nacelle walls at diag/20: 10 pairs -> 7 after 190 facets
     * more, the smallest angle 11.4 -> 1.3 degrees) */
    if (rc == GR_OK && npair > 0 && nsplit > 0) {
        rc = tm_keep(m, keep, 0);
        npair = first;
        nsplit = 0;
    }
    *left = npair;
    if (first > 0)
        gr_log(m->ctx, npair ? GR_LOG_WARN : GR_LOG_DEBUG, "surf: %d pairs of crossing facets "
               "in one part, %d splits: %d left", (int)first, (int)nsplit, (int)npair);
    gr_vec_free(m->ctx, &bad);
    for (i5 = 0; i5 < 5; i5++)
        gr_vec_free(m->ctx, &keep[i5]);
    return rc == GR_OK && m->oom ? GR_ENOMEM : rc;
}

/* ---- driver ---- */

static int tm_output(tm_mesh *m, gr_mesh *out, int32_t *nleft)
{
    int32_t nv = (int32_t)m->v.n, i, *map;
    int rc;
    map = (int32_t *)gr_alloc(m->ctx, (size_t)nv + 1, sizeof(int32_t));
    if (!map)
        return GR_ENOMEM;
    rc = gr_bg_emit(m->ctx, m->bg, (const int32_t *)m->t.data, TM_NT(m), m->v.data,
                    sizeof(tm_vert), nv, map, out);
    *nleft = 0;
    for (i = 0; i < nv && rc == GR_OK; i++)
        if (map[i] >= 0 && TM_V(m, i)->doomed)
            (*nleft)++;
    gr_free(m->ctx, map);
    return rc;
}

/* One sweep: splits and collapses (unless polishing), swaps, smoothing;
 * *changes counts what was done. */
static int tm_sweep(tm_mesh *m, int polish, int32_t it, int32_t *changes)
{
    int32_t ns = 0, nc = 0, c = 0, nf = 0, nm = 0, na = 0, k;
    tm_grade_pass(m);
    if (!polish) {
        GR_TRY(tm_split_pass(m, &ns));
        for (k = 0; k < 4; k++) {
            GR_TRY(tm_collapse_pass(m, &c));
            nc += c;
            if (c * 100 < TM_NT(m))
                break;
        }
    }
    if (polish || it >= 2)
        for (k = 0; k < (polish ? 3 : 1); k++) {
            GR_TRY(tm_angle_pass(m, &c));
            na += c;
            if (c == 0)
                break;
        }
    GR_TRY(tm_flip_pass(m, &nf));
    /* two smoothing passes: with one (10% cheaper, as good by the angles)
     * the wing of test_aft's box_wing made the volume front stall */
    GR_TRY(tm_smooth_pass(m, &nm));
    GR_TRY(tm_smooth_pass(m, &c));
    nm += c;
    gr_log(m->ctx, GR_LOG_DEBUG, "sweep %d: %d splits, %d collapses, %d swaps, %d moves, "
           "%d angle repairs", (int)it + 1, (int)ns, (int)nc, (int)nf, (int)nm, (int)na);
    *changes = ns + nc + nf + nm + na;
    return GR_OK;
}

/* An empty working mesh. */
static void tm_setup(tm_mesh *m, gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf)
{
    memset(m, 0, sizeof *m);
    m->ctx = ctx;
    m->bg = bg;
    m->sf = sf;
    m->qkeep = 0.5;
    m->smooth_min = TM_SMOOTH_TOL;
    gr_vec_init(&m->v, sizeof(tm_vert));
    gr_vec_init(&m->t, sizeof(int32_t));
    gr_vec_init(&m->adj, sizeof(int32_t));
    gr_vec_init(&m->rf, sizeof(uint8_t));
    gr_vec_init(&m->dirty, sizeof(uint8_t));
    gr_vec_init(&m->r, sizeof(tm_ridge));
    gr_vec_init(&m->fan[0], sizeof(int32_t));
    gr_vec_init(&m->fan[1], sizeof(int32_t));
}

static void tm_release(tm_mesh *m)
{
    gr_vec_free(m->ctx, &m->v);
    gr_vec_free(m->ctx, &m->t);
    gr_vec_free(m->ctx, &m->adj);
    gr_vec_free(m->ctx, &m->rf);
    gr_vec_free(m->ctx, &m->dirty);
    gr_vec_free(m->ctx, &m->r);
    gr_vec_free(m->ctx, &m->fan[0]);
    gr_vec_free(m->ctx, &m->fan[1]);
}

int gr_trimesh_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                   int32_t iterations, gr_mesh *out, int32_t *nleft)
{
    tm_mesh m;
    gr_vec pend;
    int32_t it, changes = 1;
    int rc;
    tm_setup(&m, ctx, bg, sf);
    gr_vec_init(&pend, sizeof(tm_pend));
    rc = tm_init_verts(&m);
    if (rc == GR_OK)
        rc = tm_init_ridges(&m);
    if (rc == GR_OK)
        rc = tm_build_topo(&m);
    if (rc == GR_OK)
        rc = tm_init_targets(&m, rd, &pend);
    if (rc == GR_OK)
        rc = tm_insert_targets(&m, rd, &pend);
    gr_vec_free(ctx, &pend);
    /* stop early once a sweep changes nothing: the rest would not either */
    for (it = 0; it < iterations && rc == GR_OK; it++) {
        int polish = it >= iterations - 3;
        if (changes == 0 && !polish) {
            it = iterations - 4; /* settled: on to the polishing sweeps */
            continue;
        }
        changes = 1;
        rc = tm_sweep(&m, polish, it, &changes);
        gr_progress(ctx, "surface", (double)(it + 1) / iterations);
        if (polish && changes == 0)
            break;
    }
    if (rc == GR_OK)
        rc = tm_output(&m, out, nleft);
    tm_release(&m);
    return rc;
}

int gr_trimesh_polish(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, int32_t nnode,
                      const double *xyz, const int32_t *bgtri, const int8_t *kind,
                      int32_t ntri, const int32_t *tri4, int32_t nridge, const int32_t *ridge,
                      int32_t iterations, double qkeep, gr_mesh *out, gr_xcount *xc)
{
    tm_mesh m;
    int32_t i, it, changes, nleft, left = 0;
    int rc;
    xc->n = -1;
    tm_setup(&m, ctx, bg, sf);
    m.qkeep = qkeep;
    m.smooth_min = 1e-4; /* converge: the front's nodes start close */
    rc = gr_vec_reserve(ctx, &m.v, (size_t)nnode + 1);
    for (i = 0; i < nnode && rc == GR_OK; i++) {
        int32_t id;
        rc = tm_add_vert(&m, xyz + 3 * i, kind[i], -1, bgtri[i], &id);
    }
    for (i = 0; i < ntri && rc == GR_OK; i++) {
        const int32_t *T = tri4 + 4 * i;
        int k;
        if (T[0] < 0)
            continue;
        rc = tm_add_tri(&m, T[0], T[1], T[2], T[3]);
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            tm_vert *v = TM_V(&m, T[k]);
            double p[3];
            if (v->bgtri < 0) /* a ridge node: any facet of the patch gives its size */
                v->bgtri = tm_project(&m, T[3], -1, v->x, p);
        }
    }
    for (i = 0; i < nridge && rc == GR_OK; i++)
        rc = tm_add_ridge(&m, ridge[2 * i], ridge[2 * i + 1], -1);
    if (rc == GR_OK)
        rc = tm_build_topo(&m);
    for (it = 0; it < iterations && rc == GR_OK; it++) {
        rc = tm_sweep(&m, 1, it, &changes);
        if (changes == 0)
            break;
    }
    if (rc == GR_OK)
        rc = tm_cross_repair(&m, &left, xc);
    /* the caller (the front) has the remesher take over */
    if (rc == GR_OK && left > 0)
        rc = gr_error(ctx, GR_EGEOM, "surface front: %d pairs of its triangles cross (a part "
                      "thinner than the size)", (int)left);
    if (rc == GR_OK)
        rc = tm_output(&m, out, &nleft);
    if (rc != GR_OK)
        xc->n = -1;
    tm_release(&m);
    return rc;
}
