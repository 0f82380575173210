/* boolean_cdt.c - constrained triangulation of one triangle with points
 * on its edges, points inside and cut segments, in the triangle's plane
 * (for the surface Boolean, boolean.c).
 *
 * Incremental: border points split border edges in the order given (their
 * place is known from the intersection labels, not from rounded
 * coordinates), inner points are located with exact orient2d and inserted
 * with Lawson's Delaunay flips (exact incircle); each constraint is then
 * recovered by flipping the edges that cross it properly (Sloan 1993),
 * and split at vertices lying exactly on it.  Small, linear scans: one
 * triangle of a surface rarely carries more than a few dozen points. */
#include <string.h>
#include "core/ctx.h"
#include "surf/boolean.h"

#define CDT_T(c) ((gr_bln_lt *)(c)->tri.data)
#define CDT_XY(c, i) (((const double *)(c)->xy.data) + 2 * (size_t)(i))

void gr_bln_cdt_init(gr_bln_cdt *c)
{
    gr_vec_init(&c->xy, 2 * sizeof(double));
    gr_vec_init(&c->tri, sizeof(gr_bln_lt));
    gr_vec_init(&c->cons, 2 * sizeof(int32_t));
    gr_vec_init(&c->stack, 2 * sizeof(int32_t));
    gr_vec_init(&c->todo, 2 * sizeof(int32_t));
}

void gr_bln_cdt_free(gr_ctx *ctx, gr_bln_cdt *c)
{
    gr_vec_free(ctx, &c->xy);
    gr_vec_free(ctx, &c->tri);
    gr_vec_free(ctx, &c->cons);
    gr_vec_free(ctx, &c->stack);
    gr_vec_free(ctx, &c->todo);
}

static void blc_set(gr_bln_lt *t, int32_t a, int32_t b, int32_t d, int32_t na, int32_t nb,
                    int32_t nd)
{
    t->v[0] = a;
    t->v[1] = b;
    t->v[2] = d;
    t->n[0] = na;
    t->n[1] = nb;
    t->n[2] = nd;
}

/* In triangle x (if any), the neighbour link old becomes nu. */
static void blc_relink(gr_bln_cdt *c, int32_t x, int32_t old, int32_t nu)
{
    int k;
    if (x < 0)
        return;
    for (k = 0; k < 3; k++)
        if (CDT_T(c)[x].n[k] == old)
            CDT_T(c)[x].n[k] = nu;
}

static int blc_new(gr_ctx *ctx, gr_bln_cdt *c, int32_t *id)
{
    gr_bln_lt z;
    memset(&z, 0, sizeof z);
    *id = (int32_t)c->tri.n;
    return gr_vec_push(ctx, &c->tri, &z);
}

int gr_bln_cdt_begin(gr_ctx *ctx, gr_bln_cdt *c, const double xy[6])
{
    int32_t t;
    c->xy.n = c->tri.n = c->cons.n = c->stack.n = c->todo.n = 0;
    GR_TRY(gr_vec_append(ctx, &c->xy, xy, 3));
    GR_TRY(blc_new(ctx, c, &t));
    blc_set(CDT_T(c), 0, 1, 2, -1, -1, -1);
    return GR_OK;
}

int gr_bln_cdt_vertex(gr_ctx *ctx, gr_bln_cdt *c, const double xy[2], int32_t *id)
{
    *id = (int32_t)c->xy.n;
    return gr_vec_push(ctx, &c->xy, xy);
}

/* The edge a->b: its triangle and local edge index, or -1. */
static int32_t blc_find_edge(const gr_bln_cdt *c, int32_t a, int32_t b, int *k)
{
    int32_t t;
    const gr_bln_lt *T = (const gr_bln_lt *)c->tri.data;
    for (t = 0; t < (int32_t)c->tri.n; t++)
        for (*k = 0; *k < 3; (*k)++)
            if (T[t].v[*k] == a && T[t].v[(*k + 1) % 3] == b)
                return t;
    return -1;
}

/* Flip the edge k of t (a-b, apex c) with its neighbour u (b-a, apex d):
 * t becomes (a, d, c) and u (d, b, c), so edge 0 of both faces c. */
static void blc_flip(gr_bln_cdt *c, int32_t t, int k)
{
    gr_bln_lt *T = CDT_T(c);
    int32_t u = T[t].n[k], a = T[t].v[k], b = T[t].v[(k + 1) % 3], cc = T[t].v[(k + 2) % 3];
    int32_t tn1 = T[t].n[(k + 1) % 3], tn2 = T[t].n[(k + 2) % 3], d, un1, un2;
    int j;
    for (j = 0; j < 3; j++)
        if (T[u].n[j] == t && T[u].v[j] == b)
            break;
    d = T[u].v[(j + 2) % 3];
    un1 = T[u].n[(j + 1) % 3]; /* across a-d */
    un2 = T[u].n[(j + 2) % 3]; /* across d-b */
    blc_set(&T[t], a, d, cc, un1, u, tn2);
    blc_set(&T[u], d, b, cc, un2, tn1, t);
    blc_relink(c, un1, u, t);
    blc_relink(c, tn1, t, u);
}

/* Lawson: legalise the stacked edges, each opposite the new vertex. */
static int blc_legalise(gr_ctx *ctx, gr_bln_cdt *c)
{
    while (c->stack.n > 0) {
        int32_t *e = (int32_t *)c->stack.data + 2 * (c->stack.n - 1);
        int32_t t = e[0], u, d;
        int k = (int)e[1], j;
        gr_bln_lt *T = CDT_T(c);
        c->stack.n--;
        u = T[t].n[k];
        if (u < 0)
            continue;
        for (j = 0; j < 3; j++)
            if (T[u].n[j] == t)
                break;
        d = T[u].v[(j + 2) % 3];
        if (gr_incircle(CDT_XY(c, T[t].v[k]), CDT_XY(c, T[t].v[(k + 1) % 3]),
                        CDT_XY(c, T[t].v[(k + 2) % 3]), CDT_XY(c, d)) > 0.0) {
            int32_t *s;
            blc_flip(c, t, k);
            GR_TRY(gr_vec_reserve(ctx, &c->stack, c->stack.n + 2));
            s = (int32_t *)c->stack.data + 2 * c->stack.n;
            s[0] = t;
            s[1] = 0;
            s[2] = u;
            s[3] = 0;
            c->stack.n += 2;
        }
    }
    return GR_OK;
}

static int blc_push(gr_ctx *ctx, gr_bln_cdt *c, int32_t t, int32_t k)
{
    int32_t e[2];
    e[0] = t;
    e[1] = k;
    return gr_vec_push(ctx, &c->stack, e);
}

int gr_bln_cdt_split_border(gr_ctx *ctx, gr_bln_cdt *c, int32_t a, int32_t b, int32_t p)
{
    int k;
    int32_t t = blc_find_edge(c, a, b, &k), t1, cc, n1, n2;
    gr_bln_lt *T;
    if (t < 0 || CDT_T(c)[t].n[k] >= 0)
        return gr_error(ctx, GR_EFAIL, "boolean: local border edge %d-%d not found", (int)a,
                        (int)b);
    GR_TRY(blc_new(ctx, c, &t1));
    T = CDT_T(c);
    cc = T[t].v[(k + 2) % 3];
    n1 = T[t].n[(k + 1) % 3];
    n2 = T[t].n[(k + 2) % 3];
    blc_set(&T[t], a, p, cc, -1, t1, n2);
    blc_set(&T[t1], p, b, cc, -1, n1, t);
    blc_relink(c, n1, t, t1);
    GR_TRY(blc_push(ctx, c, t, 2));
    GR_TRY(blc_push(ctx, c, t1, 1));
    return blc_legalise(ctx, c);
}

/* 1 -> 3: p strictly inside t. */
static int blc_split_face(gr_ctx *ctx, gr_bln_cdt *c, int32_t t, int32_t p)
{
    int32_t t1, t2, a, b, cc, n0, n1, n2;
    gr_bln_lt *T;
    GR_TRY(blc_new(ctx, c, &t1));
    GR_TRY(blc_new(ctx, c, &t2));
    T = CDT_T(c);
    a = T[t].v[0];
    b = T[t].v[1];
    cc = T[t].v[2];
    n0 = T[t].n[0];
    n1 = T[t].n[1];
    n2 = T[t].n[2];
    blc_set(&T[t], a, b, p, n0, t1, t2);
    blc_set(&T[t1], b, cc, p, n1, t2, t);
    blc_set(&T[t2], cc, a, p, n2, t, t1);
    blc_relink(c, n1, t, t1);
    blc_relink(c, n2, t, t2);
    GR_TRY(blc_push(ctx, c, t, 0));
    GR_TRY(blc_push(ctx, c, t1, 0));
    GR_TRY(blc_push(ctx, c, t2, 0));
    return blc_legalise(ctx, c);
}

/* 2 -> 4: p exactly on the inner edge k of t. */
static int blc_split_edge(gr_ctx *ctx, gr_bln_cdt *c, int32_t t, int k, int32_t p)
{
    int32_t u, t1, u2, a, b, cc, d, tn1, tn2, un1, un2;
    int j;
    gr_bln_lt *T;
    GR_TRY(blc_new(ctx, c, &t1));
    GR_TRY(blc_new(ctx, c, &u2));
    T = CDT_T(c);
    u = T[t].n[k];
    a = T[t].v[k];
    b = T[t].v[(k + 1) % 3];
    cc = T[t].v[(k + 2) % 3];
    tn1 = T[t].n[(k + 1) % 3];
    tn2 = T[t].n[(k + 2) % 3];
    for (j = 0; j < 3; j++)
        if (T[u].n[j] == t && T[u].v[j] == b)
            break;
    d = T[u].v[(j + 2) % 3];
    un1 = T[u].n[(j + 1) % 3];
    un2 = T[u].n[(j + 2) % 3];
    blc_set(&T[t], a, p, cc, u2, t1, tn2);
    blc_set(&T[t1], p, b, cc, u, tn1, t);
    blc_set(&T[u], b, p, d, t1, u2, un2);
    blc_set(&T[u2], p, a, d, t, un1, u);
    blc_relink(c, tn1, t, t1);
    blc_relink(c, un1, u, u2);
    GR_TRY(blc_push(ctx, c, t, 2));
    GR_TRY(blc_push(ctx, c, t1, 1));
    GR_TRY(blc_push(ctx, c, u, 2));
    GR_TRY(blc_push(ctx, c, u2, 1));
    return blc_legalise(ctx, c);
}

int gr_bln_cdt_insert(gr_ctx *ctx, gr_bln_cdt *c, int32_t p)
{
    int32_t t;
    const double *xp = CDT_XY(c, p);
    for (t = 0; t < (int32_t)c->tri.n; t++) {
        const gr_bln_lt *T = CDT_T(c) + t;
        double o[3];
        int k, nzero = 0, kz = -1;
        for (k = 0; k < 3; k++) {
            o[k] = gr_orient2d(CDT_XY(c, T->v[k]), CDT_XY(c, T->v[(k + 1) % 3]), xp);
            if (o[k] == 0.0) {
                nzero++;
                kz = k;
            }
        }
        if (o[0] < 0.0 || o[1] < 0.0 || o[2] < 0.0)
            continue;
        if (nzero == 0)
            return blc_split_face(ctx, c, t, p);
        if (nzero > 1)
            return gr_error(ctx, GR_EGEOM, "boolean: two cut points coincide after rounding");
        if (T->n[kz] < 0)
            return gr_bln_cdt_split_border(ctx, c, T->v[kz], T->v[(kz + 1) % 3], p);
        return blc_split_edge(ctx, c, t, kz, p);
    }
    return gr_error(ctx, GR_EFAIL,
                    "boolean: a cut point falls outside its triangle after rounding");
}

static int blc_has_edge(const gr_bln_cdt *c, int32_t a, int32_t b)
{
    int k;
    return blc_find_edge(c, a, b, &k) >= 0 || blc_find_edge(c, b, a, &k) >= 0;
}

static int blc_is_cons(const gr_bln_cdt *c, int32_t a, int32_t b)
{
    size_t i;
    const int32_t *e = (const int32_t *)c->cons.data;
    for (i = 0; i < c->cons.n; i++)
        if ((e[2 * i] == a && e[2 * i + 1] == b) || (e[2 * i] == b && e[2 * i + 1] == a))
            return 1;
    return 0;
}

/* The vertex strictly inside segment p-q nearest p, exactly on it; -1. */
static int32_t blc_on_segment(const gr_bln_cdt *c, int32_t p, int32_t q)
{
    const double *a = CDT_XY(c, p), *b = CDT_XY(c, q);
    double dx = b[0] - a[0], dy = b[1] - a[1], best = 2.0;
    int32_t r, br = -1;
    for (r = 0; r < (int32_t)c->xy.n; r++) {
        const double *x = CDT_XY(c, r);
        double s;
        if (r == p || r == q || gr_orient2d(a, b, x) != 0.0)
            continue;
        s = ((x[0] - a[0]) * dx + (x[1] - a[1]) * dy) / (dx * dx + dy * dy);
        if (s > 0.0 && s < 1.0 && s < best) {
            best = s;
            br = r;
        }
    }
    return br;
}

static int blc_cross(const double *p, const double *q, const double *a, const double *b)
{
    double s1 = gr_orient2d(p, q, a), s2 = gr_orient2d(p, q, b);
    double s3 = gr_orient2d(a, b, p), s4 = gr_orient2d(a, b, q);
    return ((s1 > 0.0 && s2 < 0.0) || (s1 < 0.0 && s2 > 0.0)) &&
           ((s3 > 0.0 && s4 < 0.0) || (s3 < 0.0 && s4 > 0.0));
}

/* One flip that removes a crossing of p-q: 1 flipped, 0 nothing crosses,
 * or a negative status. */
static int blc_flip_crossing(gr_ctx *ctx, gr_bln_cdt *c, int32_t p, int32_t q)
{
    const double *xp = CDT_XY(c, p), *xq = CDT_XY(c, q);
    int32_t t, ncross = 0;
    for (t = 0; t < (int32_t)c->tri.n; t++) {
        int k;
        for (k = 0; k < 3; k++) {
            const gr_bln_lt *T = CDT_T(c);
            int32_t u = T[t].n[k], a = T[t].v[k], b = T[t].v[(k + 1) % 3];
            int32_t cc = T[t].v[(k + 2) % 3], d = -1;
            int j;
            if (u < t || a == p || a == q || b == p || b == q)
                continue;
            if (!blc_cross(xp, xq, CDT_XY(c, a), CDT_XY(c, b)))
                continue;
            if (blc_is_cons(c, a, b))
                return gr_error(ctx, GR_EGEOM,
                                "boolean: two intersection curves cross inside one "
                                "triangle (three solids meet there: not supported)");
            ncross++;
            for (j = 0; j < 3; j++)
                if (T[u].n[j] == t)
                    d = T[u].v[(j + 2) % 3];
            if (gr_orient2d(CDT_XY(c, a), CDT_XY(c, d), CDT_XY(c, cc)) > 0.0 &&
                gr_orient2d(CDT_XY(c, d), CDT_XY(c, b), CDT_XY(c, cc)) > 0.0) {
                blc_flip(c, t, k);
                return 1;
            }
        }
    }
    if (ncross > 0)
        return gr_error(ctx, GR_EFAIL, "boolean: cannot recover a cut segment by flips");
    return 0;
}

int gr_bln_cdt_constrain(gr_ctx *ctx, gr_bln_cdt *c, int32_t p, int32_t q)
{
    int32_t e[2];
    e[0] = p;
    e[1] = q;
    c->todo.n = 0;
    GR_TRY(gr_vec_push(ctx, &c->todo, e));
    while (c->todo.n > 0) {
        int32_t a, b, r;
        size_t guard = 0, cap = 4 * c->tri.n * c->tri.n + 64;
        c->todo.n--;
        a = ((int32_t *)c->todo.data)[2 * c->todo.n];
        b = ((int32_t *)c->todo.data)[2 * c->todo.n + 1];
        r = blc_on_segment(c, a, b);
        if (r >= 0) {
            e[0] = r;
            e[1] = b;
            GR_TRY(gr_vec_push(ctx, &c->todo, e));
            e[0] = a;
            e[1] = r;
            GR_TRY(gr_vec_push(ctx, &c->todo, e));
            continue;
        }
        while (!blc_has_edge(c, a, b)) {
            int rc = blc_flip_crossing(ctx, c, a, b);
            if (rc < 0)
                return rc;
            if (rc == 0 || ++guard > cap)
                return gr_error(ctx, GR_EFAIL, "boolean: cut segment recovery did not end");
        }
        if (!blc_is_cons(c, a, b)) {
            e[0] = a;
            e[1] = b;
            GR_TRY(gr_vec_push(ctx, &c->cons, e));
        }
    }
    return GR_OK;
}
