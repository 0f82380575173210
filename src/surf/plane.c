/* plane.c - 2-D constrained Delaunay triangulation and refinement (see
 * plane.h).  Bowyer-Watson insertion (Bowyer 1981, Watson 1981) with a
 * remembering stochastic walk (Devillers, Pion, Teillaud 2002), segment
 * recovery by flips (Sloan 1993), Lawson flips back to constrained
 * Delaunay, parity classification of the domain, then Delaunay refinement
 * (Ruppert 1995, Chew 1993, Shewchuk 2002) with off-centres (Ungor 2004)
 * and unsplittable segments.  Geometric decisions use the exact
 * gr_orient2d and gr_incircle; only new points are constructed in floating
 * point. */
#include "surf/plane.h"

#include <math.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"

#define PL_PI 3.14159265358979323846
/* A triangle is too large when its circumradius exceeds PL_RSIZE * h. */
#define PL_RSIZE 0.75
/* A fallback point keeps PL_GAP times the local size from other vertices. */
#define PL_GAP 0.4
/* A point sees an encroached segment at more than 120 degrees. */
#define PL_LENS_COS (-0.5)

typedef struct pl_tri {
    int32_t v[3], n[3];   /* n[i] across edge i (opposite v[i]), -1: none */
    uint32_t mark;        /* cavity stamp */
    uint8_t cons;         /* bit i: edge i is a segment */
    uint8_t dead, skip;
} pl_tri;

/* An edge a -> b of a cavity boundary (cavity on its left). */
typedef struct pl_bedge {
    int32_t a, b, out, cons, t;
} pl_bedge;

typedef struct pl_mesh {
    gr_ctx *ctx;
    gr_vec xy;    /* double, 2 per vertex */
    gr_vec vt;    /* int32: one triangle of each vertex (-1: none) */
    gr_vec link;  /* int32 scratch per vertex, -1 */
    gr_vec tri;   /* pl_tri */
    gr_vec cav;   /* int32 cavity triangles */
    gr_vec bnd;   /* pl_bedge */
    gr_vec queue; /* int32 */
    uint32_t stamp, rng;
    double lens_cos, base_cos; /* encroachment (see pl_encroaches) */
    int32_t last, npt;
    const int32_t *pid;
} pl_mesh;

#define PL_T(m, t) (&GR_VEC_AT(&(m)->tri, pl_tri, t))
#define PL_P(m, v) (&GR_VEC_AT(&(m)->xy, double, 2 * (size_t)(v)))
#define PL_I(vec, i) GR_VEC_AT(vec, int32_t, i)

enum { PL_CAV_OK = 0, PL_CAV_BAD = 1, PL_CAV_ENC = 2 };

static long long pl_id(const pl_mesh *m, int32_t v)
{
    if (v < m->npt && m->pid)
        return m->pid[v];
    return v;
}

static uint32_t pl_rand(pl_mesh *m)
{
    m->rng = m->rng * 1103515245u + 12345u;
    return m->rng >> 16;
}

static int pl_index(const pl_tri *t, int32_t v)
{
    return t->v[0] == v ? 0 : t->v[1] == v ? 1 : t->v[2] == v ? 2 : -1;
}

static double pl_orient(const pl_mesh *m, int32_t a, int32_t b, int32_t c)
{
    return gr_orient2d(PL_P(m, a), PL_P(m, b), PL_P(m, c));
}

static int pl_new_tri(pl_mesh *m, int32_t *t)
{
    pl_tri z;
    memset(&z, 0, sizeof z);
    z.n[0] = z.n[1] = z.n[2] = -1;
    *t = (int32_t)m->tri.n;
    return gr_vec_push(m->ctx, &m->tri, &z);
}

static int pl_add_vertex(pl_mesh *m, const double p[2], int32_t *v)
{
    *v = (int32_t)m->vt.n;
    GR_TRY(gr_vec_append(m->ctx, &m->xy, p, 2));
    GR_TRY(gr_vec_push_i32(m->ctx, &m->vt, -1));
    return gr_vec_push_i32(m->ctx, &m->link, -1);
}

/* In triangle u, the neighbour across edge {a, b} becomes t. */
static void pl_nb_set(pl_mesh *m, int32_t u, int32_t a, int32_t b, int32_t t)
{
    pl_tri *tu = PL_T(m, u);
    int j;
    for (j = 0; j < 3; j++)
        if (tu->v[j] != a && tu->v[j] != b)
            tu->n[j] = t;
}

/* The edge {u, w}: triangle *ot and edge index *oi; 0 if not an edge. */
static int pl_find_edge(pl_mesh *m, int32_t u, int32_t w, int32_t *ot, int *oi)
{
    int32_t t0 = PL_I(&m->vt, u), t = t0;
    int dir;
    size_t steps = 0;
    if (t0 < 0)
        return 0;
    for (dir = 1; dir <= 2; dir++) {
        t = t0;
        do {
            const pl_tri *tr = PL_T(m, t);
            int k = pl_index(tr, u);
            if (k < 0)
                return 0;
            if (tr->v[(k + 1) % 3] == w || tr->v[(k + 2) % 3] == w) {
                *ot = t;
                *oi = tr->v[(k + 1) % 3] == w ? (k + 2) % 3 : (k + 1) % 3;
                return 1;
            }
            t = tr->n[(k + dir) % 3];
            if (++steps > m->tri.n)
                return 0;
        } while (t >= 0 && t != t0);
        if (t == t0)
            return 0;
    }
    return 0;
}

/* Flip edge i of t1 (the quad must be strictly convex). */
static void pl_flip(pl_mesh *m, int32_t t1, int i1)
{
    pl_tri *a = PL_T(m, t1), *b;
    int32_t t2 = a->n[i1], x, u, w, y, A, B, C, D;
    int i2, cA, cB, cC, cD;
    b = PL_T(m, t2);
    x = a->v[i1];
    u = a->v[(i1 + 1) % 3];
    w = a->v[(i1 + 2) % 3];
    for (i2 = 0; i2 < 3; i2++)
        if (b->v[i2] != u && b->v[i2] != w)
            break;
    y = b->v[i2];
    A = a->n[(i1 + 1) % 3], cA = (a->cons >> ((i1 + 1) % 3)) & 1;
    B = a->n[(i1 + 2) % 3], cB = (a->cons >> ((i1 + 2) % 3)) & 1;
    C = b->n[(i2 + 1) % 3], cC = (b->cons >> ((i2 + 1) % 3)) & 1;
    D = b->n[(i2 + 2) % 3], cD = (b->cons >> ((i2 + 2) % 3)) & 1;
    a->v[0] = x, a->v[1] = u, a->v[2] = y;
    a->n[0] = C, a->n[1] = t2, a->n[2] = B;
    a->cons = (uint8_t)(cC | cB << 2);
    b->v[0] = y, b->v[1] = w, b->v[2] = x;
    b->n[0] = A, b->n[1] = t1, b->n[2] = D;
    b->cons = (uint8_t)(cA | cD << 2);
    a->skip = b->skip = 0;
    if (C >= 0)
        pl_nb_set(m, C, u, y, t1);
    if (A >= 0)
        pl_nb_set(m, A, w, x, t2);
    PL_I(&m->vt, x) = t1, PL_I(&m->vt, u) = t1;
    PL_I(&m->vt, y) = t2, PL_I(&m->vt, w) = t2;
}

/* Visibility walk from t to the triangle whose closure holds p (-1: none). */
static int32_t pl_locate(pl_mesh *m, const double p[2], int32_t t)
{
    size_t steps = 0;
    while (t >= 0) {
        const pl_tri *tr = PL_T(m, t);
        int k, r = (int)(pl_rand(m) % 3u), moved = 0;
        for (k = 0; k < 3 && !moved; k++) {
            int i = (r + k) % 3;
            if (gr_orient2d(PL_P(m, tr->v[(i + 1) % 3]), PL_P(m, tr->v[(i + 2) % 3]), p) < 0) {
                t = tr->n[i];
                moved = 1;
            }
        }
        if (!moved)
            return t;
        if (++steps > 4 * m->tri.n + 64)
            return -1;
    }
    return -1;
}

/* Straight walk from o (inside t) to p.  Returns the triangle holding p;
 * -1 when a segment (or the domain border) is in the way: *ht, *hi name it;
 * -2 when the walk failed. */
static int32_t pl_walk(pl_mesh *m, int32_t t, const double o[2], const double p[2], int32_t *ht,
                       int *hi)
{
    size_t steps = 0;
    for (;;) {
        const pl_tri *tr = PL_T(m, t);
        int i, exit_i = -1, any = -1;
        for (i = 0; i < 3; i++) {
            const double *a = PL_P(m, tr->v[(i + 1) % 3]), *b = PL_P(m, tr->v[(i + 2) % 3]);
            if (gr_orient2d(a, b, p) >= 0)
                continue;
            any = i;
            if (gr_orient2d(o, p, a) <= 0 && gr_orient2d(o, p, b) >= 0)
                exit_i = i;
        }
        if (any < 0)
            return t;
        if (exit_i < 0)
            exit_i = any;
        if (((tr->cons >> exit_i) & 1) || tr->n[exit_i] < 0) {
            *ht = t;
            *hi = exit_i;
            return -1;
        }
        t = tr->n[exit_i];
        if (++steps > m->tri.n + 16)
            return -2;
    }
}

/* Would the new triangle a, b, p on segment a-b be beyond repair?  When
 * p sees a-b at more than the lens angle, or one of its base angles is
 * below the quality bound. */
static int pl_encroaches(const pl_mesh *m, const double a[2], const double b[2],
                         const double p[2])
{
    double ax = a[0] - p[0], ay = a[1] - p[1], bx = b[0] - p[0], by = b[1] - p[1];
    double ex = b[0] - a[0], ey = b[1] - a[1];
    double la = sqrt(ax * ax + ay * ay), lb = sqrt(bx * bx + by * by), le = hypot(ex, ey);
    if (ax * bx + ay * by <= m->lens_cos * la * lb)
        return 1;
    return -(ax * ex + ay * ey) > m->base_cos * la * le || (bx * ex + by * ey) > m->base_cos * lb * le;
}

/* The boundary edges form one cycle: link[a] = edge index (kept on OK). */
static int pl_cavity_cycle(pl_mesh *m)
{
    size_t nb = m->bnd.n, k, count = 0;
    int ok = 1;
    int32_t j = 0;
    for (k = 0; k < nb; k++) {
        pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        if (PL_I(&m->link, e->a) >= 0)
            ok = 0;
        else
            PL_I(&m->link, e->a) = (int32_t)k;
    }
    while (ok) {
        j = PL_I(&m->link, GR_VEC_AT(&m->bnd, pl_bedge, j).b);
        count++;
        if (j < 0 || count > nb)
            ok = 0;
        else if (j == 0)
            break;
    }
    if (ok && count == nb)
        return 1;
    for (k = 0; k < nb; k++) {
        pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        if (PL_I(&m->link, e->a) == (int32_t)k)
            PL_I(&m->link, e->a) = -1;
    }
    return 0;
}

/* Collect the Bowyer-Watson cavity of p from t0 (never across segments).
 * Returns PL_CAV_OK (boundary in m->bnd, linked), PL_CAV_BAD, PL_CAV_ENC
 * (with check_enc: *enc is an encroached segment, cavity on its left),
 * or a negative error. */
static int pl_cavity(pl_mesh *m, const double p[2], int32_t t0, int check_enc, pl_bedge *enc)
{
    size_t k;
    m->stamp++;
    m->cav.n = 0;
    m->bnd.n = 0;
    PL_T(m, t0)->mark = m->stamp;
    GR_TRY(gr_vec_push_i32(m->ctx, &m->cav, t0));
    for (k = 0; k < m->cav.n; k++) {
        int32_t t = PL_I(&m->cav, k);
        int i;
        for (i = 0; i < 3; i++) {
            pl_tri *tr = PL_T(m, t);
            pl_bedge e;
            int32_t nb = tr->n[i];
            int cons = (tr->cons >> i) & 1;
            if (!cons && nb >= 0) {
                pl_tri *tn = PL_T(m, nb);
                if (tn->mark == m->stamp)
                    continue;
                if (gr_incircle(PL_P(m, tn->v[0]), PL_P(m, tn->v[1]), PL_P(m, tn->v[2]), p) > 0) {
                    tn->mark = m->stamp;
                    GR_TRY(gr_vec_push_i32(m->ctx, &m->cav, nb));
                    continue;
                }
            }
            e.a = tr->v[(i + 1) % 3];
            e.b = tr->v[(i + 2) % 3];
            e.out = nb;
            e.cons = cons;
            e.t = -1;
            GR_TRY(gr_vec_push(m->ctx, &m->bnd, &e));
        }
    }
    for (k = 0; k < m->bnd.n; k++) {
        const pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        if (check_enc && e->cons && pl_encroaches(m, PL_P(m, e->a), PL_P(m, e->b), p)) {
            *enc = *e;
            return PL_CAV_ENC;
        }
        if (!(gr_orient2d(PL_P(m, e->a), PL_P(m, e->b), p) > 0))
            return PL_CAV_BAD;
    }
    return pl_cavity_cycle(m) ? PL_CAV_OK : PL_CAV_BAD;
}

/* Replace the cavity by the fan of vertex v (after pl_cavity said OK). */
static int pl_commit(pl_mesh *m, int32_t v)
{
    size_t nb = m->bnd.n, nc = m->cav.n, k;
    GR_TRY(gr_vec_reserve(m->ctx, &m->tri, m->tri.n + nb - nc));
    for (k = 0; k < nb; k++) {
        pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        if (k < nc)
            e->t = PL_I(&m->cav, k);
        else
            GR_TRY(pl_new_tri(m, &e->t));
    }
    for (k = 0; k < nb; k++) {
        const pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        pl_tri *tr = PL_T(m, e->t);
        tr->v[0] = e->a, tr->v[1] = e->b, tr->v[2] = v;
        tr->n[2] = e->out;
        tr->cons = (uint8_t)(e->cons ? 4 : 0);
        tr->dead = tr->skip = 0;
    }
    for (k = 0; k < nb; k++) {
        const pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        const pl_bedge *f = &GR_VEC_AT(&m->bnd, pl_bedge, PL_I(&m->link, e->b));
        PL_T(m, e->t)->n[0] = f->t;
        PL_T(m, f->t)->n[1] = e->t;
    }
    for (k = 0; k < nb; k++) {
        const pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        if (e->out >= 0)
            pl_nb_set(m, e->out, e->a, e->b, e->t);
        PL_I(&m->vt, e->a) = e->t;
        PL_I(&m->link, e->a) = -1;
    }
    PL_I(&m->vt, v) = GR_VEC_AT(&m->bnd, pl_bedge, 0).t;
    m->last = PL_I(&m->vt, v);
    return GR_OK;
}

/* Insert input vertex v (initial Delaunay triangulation). */
static int pl_insert_input(pl_mesh *m, int32_t v)
{
    const double *p = PL_P(m, v);
    pl_bedge enc;
    int32_t t = pl_locate(m, p, m->last);
    int rc, i;
    if (t < 0)
        return gr_error(m->ctx, GR_EFAIL, "plane: cannot locate point %lld", pl_id(m, v));
    for (i = 0; i < 3; i++) {
        int32_t w = PL_T(m, t)->v[i];
        const double *q = PL_P(m, w);
        if (q[0] == p[0] && q[1] == p[1])
            return gr_error(m->ctx, GR_EGEOM, "plane: points %lld and %lld coincide (%g, %g)",
                            pl_id(m, w), pl_id(m, v), p[0], p[1]);
    }
    rc = pl_cavity(m, p, t, 0, &enc);
    if (rc < 0)
        return rc;
    if (rc != PL_CAV_OK)
        return gr_error(m->ctx, GR_EFAIL, "plane: cannot insert point %lld", pl_id(m, v));
    return pl_commit(m, v);
}

static int pl_push_pair(pl_mesh *m, gr_vec *v, int32_t a, int32_t b)
{
    GR_TRY(gr_vec_push_i32(m->ctx, v, a));
    return gr_vec_push_i32(m->ctx, v, b);
}

/* The first edge that segment a-b crosses, as triangle *ot, edge *oi. */
static int pl_first_crossing(pl_mesh *m, int32_t a, int32_t b, int32_t *ot, int *oi)
{
    int32_t t0 = PL_I(&m->vt, a), t = t0;
    size_t steps = 0;
    do {
        const pl_tri *tr = PL_T(m, t);
        int k = pl_index(tr, a);
        int32_t p = tr->v[(k + 1) % 3], q = tr->v[(k + 2) % 3];
        double sp = pl_orient(m, a, p, b), sq = pl_orient(m, a, q, b);
        const double *pa = PL_P(m, a), *pb = PL_P(m, b), *pp = PL_P(m, p);
        if (sp == 0 && (pp[0] - pa[0]) * (pb[0] - pa[0]) + (pp[1] - pa[1]) * (pb[1] - pa[1]) > 0)
            return gr_error(m->ctx, GR_EGEOM, "plane: point %lld lies on segment %lld-%lld",
                            pl_id(m, p), pl_id(m, a), pl_id(m, b));
        if (sp > 0 && sq < 0) {
            *ot = t;
            *oi = k;
            return GR_OK;
        }
        t = tr->n[(k + 1) % 3];
    } while (t >= 0 && t != t0 && ++steps <= m->tri.n);
    return gr_error(m->ctx, GR_EFAIL, "plane: cannot start segment %lld-%lld", pl_id(m, a),
                    pl_id(m, b));
}

/* Queue (in q, as pairs) every edge that segment a-b crosses. */
static int pl_crossings(pl_mesh *m, int32_t a, int32_t b, gr_vec *q)
{
    int32_t t = -1, p, r;
    int e = 0;
    size_t steps = 0;
    GR_TRY(pl_first_crossing(m, a, b, &t, &e));
    for (;;) {
        const pl_tri *tr = PL_T(m, t);
        const pl_tri *tn;
        int32_t lft, rgt, nt = tr->n[e];
        double s;
        rgt = tr->v[(e + 1) % 3], lft = tr->v[(e + 2) % 3];
        if ((tr->cons >> e) & 1)
            return gr_error(m->ctx, GR_EGEOM, "plane: segments %lld-%lld and %lld-%lld cross",
                            pl_id(m, a), pl_id(m, b), pl_id(m, rgt), pl_id(m, lft));
        GR_TRY(pl_push_pair(m, q, rgt, lft));
        if (nt < 0 || ++steps > m->tri.n)
            return gr_error(m->ctx, GR_EFAIL, "plane: lost segment %lld-%lld", pl_id(m, a),
                            pl_id(m, b));
        tn = PL_T(m, nt);
        for (p = 0; p < 3; p++)
            if (tn->v[p] != rgt && tn->v[p] != lft)
                break;
        r = tn->v[p];
        if (r == b)
            return GR_OK;
        s = pl_orient(m, a, b, r);
        if (s == 0)
            return gr_error(m->ctx, GR_EGEOM, "plane: point %lld lies on segment %lld-%lld",
                            pl_id(m, r), pl_id(m, a), pl_id(m, b));
        /* leave through the edge joining r to the vertex on its other side */
        e = pl_index(tn, s > 0 ? lft : rgt);
        t = nt;
    }
}

/* Lawson flips from the edges queued in st (pairs) until constrained
 * Delaunay; segments are never flipped. */
static int pl_legalize(pl_mesh *m, gr_vec *st)
{
    size_t flips = 0;
    while (st->n >= 2) {
        int32_t u = PL_I(st, st->n - 2), w = PL_I(st, st->n - 1), t, t2, x, y;
        const pl_tri *tr;
        int i, j;
        st->n -= 2;
        if (!pl_find_edge(m, u, w, &t, &i))
            continue;
        tr = PL_T(m, t);
        t2 = tr->n[i];
        if (((tr->cons >> i) & 1) || t2 < 0)
            continue;
        x = tr->v[i], u = tr->v[(i + 1) % 3], w = tr->v[(i + 2) % 3];
        for (j = 0; j < 3; j++)
            if (PL_T(m, t2)->v[j] != u && PL_T(m, t2)->v[j] != w)
                break;
        y = PL_T(m, t2)->v[j];
        if (!(gr_incircle(PL_P(m, x), PL_P(m, u), PL_P(m, w), PL_P(m, y)) > 0))
            continue;
        pl_flip(m, t, i);
        if (++flips > 64 * m->tri.n + 1024)
            return gr_error(m->ctx, GR_EFAIL, "plane: Lawson flips do not end");
        GR_TRY(pl_push_pair(m, st, u, y));
        GR_TRY(pl_push_pair(m, st, y, w));
        GR_TRY(pl_push_pair(m, st, w, x));
        GR_TRY(pl_push_pair(m, st, x, u));
    }
    return GR_OK;
}

static int pl_mark_segment(pl_mesh *m, int32_t a, int32_t b)
{
    int32_t t;
    int i;
    pl_tri *tr;
    if (!pl_find_edge(m, a, b, &t, &i))
        return gr_error(m->ctx, GR_EFAIL, "plane: segment %lld-%lld not recovered",
                        pl_id(m, a), pl_id(m, b));
    tr = PL_T(m, t);
    if ((tr->cons >> i) & 1)
        return gr_error(m->ctx, GR_EGEOM, "plane: segment %lld-%lld given twice", pl_id(m, a),
                        pl_id(m, b));
    tr->cons |= (uint8_t)(1u << i);
    if (tr->n[i] >= 0) {
        pl_tri *tn = PL_T(m, tr->n[i]);
        int j;
        for (j = 0; j < 3; j++)
            if (tn->n[j] == t && tn->v[j] != a && tn->v[j] != b)
                tn->cons |= (uint8_t)(1u << j);
    }
    return GR_OK;
}

/* Sloan's flips: the crossing edges in q until a-b is an edge; the new
 * edges go to fresh (for Lawson). */
static int pl_flip_crossings(pl_mesh *m, int32_t a, int32_t b, gr_vec *q, gr_vec *fresh)
{
    size_t head = 0, iter = 0;
    while (head < q->n) {
        int32_t u = PL_I(q, head), w = PL_I(q, head + 1), t, t2, x, y;
        const pl_tri *tr;
        int i, j;
        head += 2;
        if (++iter > 64 * m->tri.n + 1024)
            return gr_error(m->ctx, GR_EFAIL, "plane: flips for segment %lld-%lld do not end",
                            pl_id(m, a), pl_id(m, b));
        if (!pl_find_edge(m, u, w, &t, &i))
            return gr_error(m->ctx, GR_EFAIL, "plane: lost edge %lld-%lld", pl_id(m, u),
                            pl_id(m, w));
        tr = PL_T(m, t);
        t2 = tr->n[i];
        x = tr->v[i], u = tr->v[(i + 1) % 3], w = tr->v[(i + 2) % 3];
        for (j = 0; j < 3; j++)
            if (PL_T(m, t2)->v[j] != u && PL_T(m, t2)->v[j] != w)
                break;
        y = PL_T(m, t2)->v[j];
        if (!(pl_orient(m, x, u, y) > 0 && pl_orient(m, y, w, x) > 0)) {
            GR_TRY(pl_push_pair(m, q, u, w));
            continue;
        }
        pl_flip(m, t, i);
        if (x != a && x != b && y != a && y != b &&
            pl_orient(m, a, b, x) * pl_orient(m, a, b, y) < 0)
            GR_TRY(pl_push_pair(m, q, x, y));
        else if (!((x == a && y == b) || (x == b && y == a)))
            GR_TRY(pl_push_pair(m, fresh, x, y));
    }
    return GR_OK;
}

static int pl_recover(pl_mesh *m, int32_t a, int32_t b, gr_vec *q, gr_vec *fresh)
{
    int32_t t;
    int i;
    if (!pl_find_edge(m, a, b, &t, &i)) {
        q->n = 0;
        fresh->n = 0;
        GR_TRY(pl_crossings(m, a, b, q));
        GR_TRY(pl_flip_crossings(m, a, b, q, fresh));
        GR_TRY(pl_mark_segment(m, a, b));
        return pl_legalize(m, fresh);
    }
    return pl_mark_segment(m, a, b);
}

/* Keep the triangles inside an odd number of loops (parity of the segments
 * crossed from the super triangle); kill the rest. */
static int pl_classify(pl_mesh *m)
{
    size_t nt = m->tri.n, k, top = 0;
    gr_vec st;
    int rc = GR_OK;
    int32_t t0 = PL_I(&m->vt, m->npt);
    gr_vec_init(&st, sizeof(int32_t));
    for (k = 0; k < nt; k++)
        PL_T(m, k)->mark = 0; /* 0 unknown, 1 outside, 2 inside */
    PL_T(m, t0)->mark = 1;
    rc = gr_vec_push_i32(m->ctx, &st, t0);
    while (rc == GR_OK && top < st.n) {
        int32_t t = PL_I(&st, top++);
        int i;
        for (i = 0; i < 3 && rc == GR_OK; i++) {
            const pl_tri *tr = PL_T(m, t);
            int32_t nb = tr->n[i];
            uint32_t want = tr->mark ^ (((tr->cons >> i) & 1) ? 3u : 0u);
            if (nb < 0)
                continue;
            if (PL_T(m, nb)->mark == 0) {
                PL_T(m, nb)->mark = want;
                rc = gr_vec_push_i32(m->ctx, &st, nb);
            } else if (PL_T(m, nb)->mark != want) {
                rc = gr_error(m->ctx, GR_EGEOM,
                              "plane: the segments do not close into loops (near point %lld)",
                              pl_id(m, tr->v[(i + 1) % 3]));
            }
        }
    }
    gr_vec_free(m->ctx, &st);
    if (rc != GR_OK)
        return rc;
    for (k = 0; k < nt; k++)
        PL_T(m, k)->dead = PL_T(m, k)->mark != 2;
    for (k = 0; k < m->vt.n; k++)
        PL_I(&m->vt, k) = -1;
    for (k = 0; k < nt; k++) {
        pl_tri *tr = PL_T(m, k);
        int i;
        tr->mark = 0;
        if (tr->dead)
            continue;
        for (i = 0; i < 3; i++) {
            if (tr->n[i] >= 0 && PL_T(m, tr->n[i])->dead)
                tr->n[i] = -1;
            PL_I(&m->vt, tr->v[i]) = (int32_t)k;
        }
    }
    m->stamp = 0;
    return GR_OK;
}

/* ---------------------------------------------------------------------- */
/* refinement                                                              */

typedef struct pl_ref {
    gr_plane_size_fn size;
    void *user;
    double beta;     /* radius-edge bound, 0: none */
    double beta_off; /* the same, a degree better, for off-centres */
    double angle;    /* degrees */
    double min_edge;
    size_t max_new, nnew;
} pl_ref;

static double pl_dist(const double a[2], const double b[2])
{
    double dx = a[0] - b[0], dy = a[1] - b[1];
    return sqrt(dx * dx + dy * dy);
}

/* Circumcentre of a, b, c (counterclockwise, nondegenerate). */
static void pl_circumcenter(const double a[2], const double b[2], const double c[2], double o[2])
{
    double bx = b[0] - a[0], by = b[1] - a[1], cx = c[0] - a[0], cy = c[1] - a[1];
    double d = 2.0 * (bx * cy - by * cx);
    double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    o[0] = a[0] + (cy * b2 - by * c2) / d;
    o[1] = a[1] + (bx * c2 - cx * b2) / d;
}

/* Try to insert p for triangle t; on PL_CAV_ENC *enc is the segment. */
static int pl_try(pl_mesh *m, int32_t t, const double p[2], double min_dist, pl_bedge *enc)
{
    const pl_tri *tr = PL_T(m, t);
    double o[2];
    int32_t tc, ht = -1, v;
    int hi = 0, rc, i;
    size_t k;
    o[0] = o[1] = 0;
    for (i = 0; i < 3; i++) {
        o[0] += PL_P(m, tr->v[i])[0] / 3.0;
        o[1] += PL_P(m, tr->v[i])[1] / 3.0;
    }
    if (!(p[0] == p[0] && p[1] == p[1]) || !isfinite(p[0]) || !isfinite(p[1]))
        return PL_CAV_BAD;
    tc = pl_walk(m, t, o, p, &ht, &hi);
    if (tc == -2)
        return PL_CAV_BAD;
    if (tc == -1) {
        const pl_tri *th = PL_T(m, ht);
        if (!((th->cons >> hi) & 1))
            return PL_CAV_BAD; /* the domain border is always a segment */
        enc->a = th->v[(hi + 1) % 3];
        enc->b = th->v[(hi + 2) % 3];
        return PL_CAV_ENC;
    }
    rc = pl_cavity(m, p, tc, 1, enc);
    if (rc != PL_CAV_OK)
        return rc;
    for (k = 0; k < m->bnd.n && min_dist > 0; k++) {
        const pl_bedge *e = &GR_VEC_AT(&m->bnd, pl_bedge, k);
        if (pl_dist(PL_P(m, e->a), p) < min_dist) {
            for (k = 0; k < m->bnd.n; k++)
                PL_I(&m->link, GR_VEC_AT(&m->bnd, pl_bedge, k).a) = -1;
            return PL_CAV_BAD;
        }
    }
    GR_TRY(pl_add_vertex(m, p, &v));
    GR_TRY(pl_commit(m, v));
    return PL_CAV_OK;
}

/* The apex of the equilateral triangle on a-b, on its left. */
static void pl_apex(pl_mesh *m, const pl_bedge *e, double p[2])
{
    const double *a = PL_P(m, e->a), *b = PL_P(m, e->b);
    double h = 0.5 * sqrt(3.0);
    p[0] = 0.5 * (a[0] + b[0]) - h * (b[1] - a[1]);
    p[1] = 0.5 * (a[1] + b[1]) + h * (b[0] - a[0]);
}

/* Is t too large or too skinny?  p: the point to insert (circumcentre,
 * or the off-centre when t is only skinny); g: the centroid; *gap: how
 * near other vertices a fallback point may come. */
static int pl_bad(pl_mesh *m, const pl_ref *r, int32_t t, double p[2], double g[2], double *gap)
{
    const pl_tri *tr = PL_T(m, t);
    const double *v[3];
    double len[3], c[2], R, s, hg = HUGE_VAL;
    int i, imin = 0, bad_size = 0, bad_q = 0;
    for (i = 0; i < 3; i++)
        v[i] = PL_P(m, tr->v[i]);
    for (i = 0; i < 3; i++) {
        len[i] = pl_dist(v[(i + 1) % 3], v[(i + 2) % 3]);
        if (len[i] < len[imin])
            imin = i;
    }
    pl_circumcenter(v[0], v[1], v[2], c);
    R = pl_dist(c, v[0]);
    s = len[imin];
    g[0] = (v[0][0] + v[1][0] + v[2][0]) / 3.0;
    g[1] = (v[0][1] + v[1][1] + v[2][1]) / 3.0;
    if (r->size) {
        hg = r->size(r->user, g);
        bad_size = R > PL_RSIZE * hg;
    }
    if (r->beta > 0 && s >= r->min_edge)
        bad_q = R > r->beta * s;
    if (!bad_size && !bad_q)
        return 0;
    *gap = PL_GAP * (bad_size ? hg : s);
    p[0] = c[0], p[1] = c[1];
    if (!bad_size) {
        const double *a = v[(imin + 1) % 3], *b = v[(imin + 2) % 3];
        double mid[2], dmc, d;
        mid[0] = 0.5 * (a[0] + b[0]), mid[1] = 0.5 * (a[1] + b[1]);
        dmc = pl_dist(mid, c);
        d = s * (r->beta_off + sqrt(r->beta_off * r->beta_off - 0.25));
        if (d < dmc) {
            p[0] = mid[0] + (c[0] - mid[0]) * (d / dmc);
            p[1] = mid[1] + (c[1] - mid[1]) * (d / dmc);
        }
    }
    return 1;
}

static int pl_queue_new(pl_mesh *m)
{
    size_t k;
    for (k = 0; k < m->bnd.n; k++)
        GR_TRY(gr_vec_push_i32(m->ctx, &m->queue, GR_VEC_AT(&m->bnd, pl_bedge, k).t));
    return GR_OK;
}

/* Refine one bad triangle: 1 if a point went in, 0 if t is left as is.
 * The circumcentre (or off-centre) first; if it encroaches a segment, the
 * apex of that segment's equilateral triangle; then points on the way from
 * the centroid to the circumcentre, kept apart from other vertices. */
static int pl_refine_tri(pl_mesh *m, pl_ref *r, int32_t t)
{
    static const double way[2] = {0.5, 0.2};
    double p[2], g[2], q[2], gap = 0;
    pl_bedge enc;
    int rc, k;
    if (!pl_bad(m, r, t, p, g, &gap))
        return 0;
    if (r->nnew >= r->max_new)
        return gr_error(m->ctx, GR_EFAIL, "plane: more than %zu new points", r->max_new);
    rc = pl_try(m, t, p, 0.0, &enc);
    if (rc == PL_CAV_ENC) {
        pl_apex(m, &enc, q);
        rc = pl_try(m, t, q, 0.5 * pl_dist(PL_P(m, enc.a), PL_P(m, enc.b)), &enc);
    }
    for (k = 0; k < 2 && rc > 0; k++) {
        q[0] = g[0] + way[k] * (p[0] - g[0]);
        q[1] = g[1] + way[k] * (p[1] - g[1]);
        rc = pl_try(m, t, q, gap, &enc);
    }
    if (rc < 0)
        return rc;
    if (rc != PL_CAV_OK) {
        PL_T(m, t)->skip = 1;
        return 0;
    }
    r->nnew++;
    GR_TRY(pl_queue_new(m));
    return 1;
}

static int pl_refine(pl_mesh *m, pl_ref *r)
{
    int pass;
    for (pass = 0; pass < 3; pass++) {
        size_t head = 0, k, inserted = 0;
        m->queue.n = 0;
        for (k = 0; k < m->tri.n; k++) {
            PL_T(m, k)->skip = 0;
            if (!PL_T(m, k)->dead)
                GR_TRY(gr_vec_push_i32(m->ctx, &m->queue, (int32_t)k));
        }
        while (head < m->queue.n) {
            int32_t t = PL_I(&m->queue, head++);
            int rc;
            if (PL_T(m, t)->dead || PL_T(m, t)->skip)
                continue;
            rc = pl_refine_tri(m, r, t);
            if (rc < 0)
                return rc;
            inserted += (size_t)rc;
        }
        if (inserted == 0)
            break;
    }
    return GR_OK;
}

/* ---------------------------------------------------------------------- */
/* set-up and output                                                       */

double gr_plane_min_angle(const double a[2], const double b[2], const double c[2])
{
    double la = pl_dist(b, c), lb = pl_dist(c, a), lc = pl_dist(a, b);
    double ang[3], m;
    ang[0] = acos(fmax(-1.0, fmin(1.0, (lb * lb + lc * lc - la * la) / (2 * lb * lc))));
    ang[1] = acos(fmax(-1.0, fmin(1.0, (la * la + lc * lc - lb * lb) / (2 * la * lc))));
    ang[2] = PL_PI - ang[0] - ang[1];
    m = fmin(ang[0], fmin(ang[1], ang[2]));
    return m * 180.0 / PL_PI;
}

static int pl_check_input(gr_ctx *ctx, const double *xy, int32_t npt, const int32_t *seg,
                          int32_t nseg, const gr_plane_opts *o)
{
    int32_t i;
    if (npt < 3 || nseg < 3 || !xy || !seg)
        return gr_error(ctx, GR_EINVAL, "plane: need at least 3 points and 3 segments");
    if (npt > INT32_MAX / 4)
        return gr_error(ctx, GR_ENOMEM, "plane: %d points are too many", npt);
    if (!(o->min_angle <= 34.0) || o->min_edge < 0 || o->max_new < 0)
        return gr_error(ctx, GR_EINVAL, "plane: min_angle %g above 34, or negative options",
                        o->min_angle);
    for (i = 0; i < 2 * npt; i++)
        if (!isfinite(xy[i]))
            return gr_error(ctx, GR_EGEOM, "plane: point %lld is not finite",
                            (long long)(o->point_id ? o->point_id[i / 2] : i / 2));
    for (i = 0; i < 2 * nseg; i++)
        if (seg[i] < 0 || seg[i] >= npt)
            return gr_error(ctx, GR_ERANGE, "plane: segment %d uses point %d (of %d)", i / 2,
                            seg[i], npt);
    for (i = 0; i < nseg; i++)
        if (seg[2 * i] == seg[2 * i + 1])
            return gr_error(ctx, GR_EINVAL, "plane: segment %d has equal ends", i);
    return GR_OK;
}

/* Points, super triangle (vertices npt .. npt + 2) and the Delaunay
 * triangulation of all points. */
static int pl_delaunay(pl_mesh *m, const double *xy, int32_t npt)
{
    double lo[2] = {xy[0], xy[1]}, hi[2] = {xy[0], xy[1]}, c[2], d, s[6];
    int32_t i, t;
    pl_tri *tr;
    for (i = 1; i < npt; i++) {
        lo[0] = fmin(lo[0], xy[2 * i]), hi[0] = fmax(hi[0], xy[2 * i]);
        lo[1] = fmin(lo[1], xy[2 * i + 1]), hi[1] = fmax(hi[1], xy[2 * i + 1]);
    }
    c[0] = 0.5 * (lo[0] + hi[0]), c[1] = 0.5 * (lo[1] + hi[1]);
    d = 10.0 * fmax(hi[0] - lo[0], hi[1] - lo[1]);
    if (!(d > 0) || !isfinite(d))
        return gr_error(m->ctx, GR_EGEOM, "plane: the points span no area");
    s[0] = c[0] - 3 * d, s[1] = c[1] - d;
    s[2] = c[0] + 3 * d, s[3] = c[1] - d;
    s[4] = c[0], s[5] = c[1] + 3 * d;
    for (i = 0; i < npt + 3; i++)
        GR_TRY(pl_add_vertex(m, i < npt ? xy + 2 * i : s + 2 * (i - npt), &t));
    GR_TRY(pl_new_tri(m, &t));
    tr = PL_T(m, t);
    tr->v[0] = npt, tr->v[1] = npt + 1, tr->v[2] = npt + 2;
    for (i = 0; i < 3; i++)
        PL_I(&m->vt, npt + i) = t;
    m->last = t;
    for (i = 0; i < npt; i++)
        GR_TRY(pl_insert_input(m, i));
    return GR_OK;
}

static int pl_segments(pl_mesh *m, const int32_t *seg, int32_t nseg)
{
    gr_vec q, fresh;
    int32_t i;
    int rc = GR_OK;
    gr_vec_init(&q, sizeof(int32_t));
    gr_vec_init(&fresh, sizeof(int32_t));
    for (i = 0; i < nseg && rc == GR_OK; i++)
        rc = pl_recover(m, seg[2 * i], seg[2 * i + 1], &q, &fresh);
    gr_vec_free(m->ctx, &q);
    gr_vec_free(m->ctx, &fresh);
    return rc;
}

static int pl_output(pl_mesh *m, const pl_ref *r, gr_plane_out *out)
{
    size_t nv = m->vt.n - 3, k, nt = 0;
    int32_t *tri;
    double *xy;
    for (k = 0; k < m->tri.n; k++)
        nt += !PL_T(m, k)->dead;
    xy = (double *)gr_alloc(m->ctx, nv * 2, sizeof(double));
    tri = (int32_t *)gr_alloc(m->ctx, nt ? nt * 3 : 1, sizeof(int32_t));
    if (!xy || !tri) {
        gr_free(m->ctx, xy);
        gr_free(m->ctx, tri);
        return GR_ENOMEM;
    }
    for (k = 0; k < nv; k++) {
        const double *p = PL_P(m, k < (size_t)m->npt ? k : k + 3);
        xy[2 * k] = p[0], xy[2 * k + 1] = p[1];
    }
    out->min_angle = 180.0;
    out->nbad = 0;
    nt = 0;
    for (k = 0; k < m->tri.n; k++) {
        const pl_tri *tr = PL_T(m, k);
        double ang;
        int i;
        if (tr->dead)
            continue;
        for (i = 0; i < 3; i++)
            tri[3 * nt + i] = tr->v[i] < m->npt ? tr->v[i] : tr->v[i] - 3;
        ang = gr_plane_min_angle(xy + 2 * tri[3 * nt], xy + 2 * tri[3 * nt + 1],
                                 xy + 2 * tri[3 * nt + 2]);
        out->min_angle = fmin(out->min_angle, ang);
        out->nbad += ang < r->angle;
        nt++;
    }
    out->npt = (int32_t)nv;
    out->xy = xy;
    out->ntri = (int32_t)nt;
    out->tri = tri;
    return GR_OK;
}

static void pl_free(pl_mesh *m)
{
    gr_vec_free(m->ctx, &m->xy);
    gr_vec_free(m->ctx, &m->vt);
    gr_vec_free(m->ctx, &m->link);
    gr_vec_free(m->ctx, &m->tri);
    gr_vec_free(m->ctx, &m->cav);
    gr_vec_free(m->ctx, &m->bnd);
    gr_vec_free(m->ctx, &m->queue);
}

static void pl_init(pl_mesh *m, gr_ctx *ctx, int32_t npt, const int32_t *pid)
{
    memset(m, 0, sizeof *m);
    m->ctx = ctx;
    gr_vec_init(&m->xy, sizeof(double));
    gr_vec_init(&m->vt, sizeof(int32_t));
    gr_vec_init(&m->link, sizeof(int32_t));
    gr_vec_init(&m->tri, sizeof(pl_tri));
    gr_vec_init(&m->cav, sizeof(int32_t));
    gr_vec_init(&m->bnd, sizeof(pl_bedge));
    gr_vec_init(&m->queue, sizeof(int32_t));
    m->npt = npt;
    m->pid = pid;
    m->rng = 12345u;
}

static void pl_ref_init(pl_ref *r, const gr_plane_opts *o, const double *xy, const int32_t *seg,
                        int32_t nseg)
{
    double ang = o->min_angle == 0 ? 25.0 : o->min_angle, smin = HUGE_VAL;
    int32_t i;
    for (i = 0; i < nseg; i++)
        smin = fmin(smin, pl_dist(xy + 2 * seg[2 * i], xy + 2 * seg[2 * i + 1]));
    r->size = o->size;
    r->angle = ang;
    r->user = o->size_user;
    r->beta = ang > 0 ? 1.0 / (2.0 * sin(ang * PL_PI / 180.0)) : 0.0;
    r->beta_off = ang > 0 ? 1.0 / (2.0 * sin((ang + 1.0) * PL_PI / 180.0)) : 0.0;
    r->min_edge = o->min_edge > 0 ? o->min_edge : 0.5 * smin;
    r->max_new = o->max_new > 0 ? (size_t)o->max_new : (size_t)1 << 26;
    r->nnew = 0;
}

int gr_plane_mesh(gr_ctx *ctx, const double *xy, int32_t npt, const int32_t *seg, int32_t nseg,
                  const gr_plane_opts *opts, gr_plane_out *out)
{
    gr_plane_opts o;
    pl_mesh m;
    pl_ref r;
    int rc;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (!out)
        return gr_error(ctx, GR_EINVAL, "plane: NULL output");
    memset(out, 0, sizeof *out);
    GR_TRY(pl_check_input(ctx, xy, npt, seg, nseg, &o));
    pl_init(&m, ctx, npt, o.point_id);
    pl_ref_init(&r, &o, xy, seg, nseg);
    m.lens_cos = PL_LENS_COS;
    /* a little below the bound: measured best on random domains */
    m.base_cos = r.beta > 0 ? cos((r.angle - 3.5) * PL_PI / 180.0) : 2.0;
    rc = pl_delaunay(&m, xy, npt);
    if (rc == GR_OK)
        rc = pl_segments(&m, seg, nseg);
    if (rc == GR_OK)
        rc = pl_classify(&m);
    if (rc == GR_OK)
        rc = pl_refine(&m, &r);
    if (rc == GR_OK)
        rc = pl_output(&m, &r, out);
    pl_free(&m);
    return rc;
}

void gr_plane_out_free(gr_ctx *ctx, gr_plane_out *out)
{
    if (!out)
        return;
    gr_free(ctx, out->xy);
    gr_free(ctx, out->tri);
    memset(out, 0, sizeof *out);
}
