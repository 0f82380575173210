/* trimesh.c - surface triangulation on a background by local operations.
 *
 * The working mesh starts as the background itself.  Every ridge curve
 * gets its target nodes inserted at their exact arc lengths (the facets
 * along it fanned from a projected centroid) and the old background ridge
 * nodes are marked for removal ("doomed").  Then sweeps in the manner of
 * Botsch and Kobbelt's isotropic remeshing, with the size field as target:
 * split edges longer than 4/3 h, collapse edges shorter than 4/5 h (and
 * every doomed node along its ridge), swap edges toward the Delaunay
 * property when the smallest angle improves, and move smooth nodes to the
 * area-weighted centroid of their ring in the tangent plane, re-projected
 * onto their background patch.  Ridge edges are never split, swapped or
 * crossed; corners never move; each operation is undone when it would fold
 * a facet.  Topology (edges, node-to-facet lists) is rebuilt between
 * passes, and a pass touches each neighbourhood once. */
#include "surf/trimesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "core/hash.h"

typedef struct tm_vert {
    double x[3];
    int32_t curve;  /* ridge node: its curve; else -1 */
    int32_t bgtri;  /* background facet it lies on */
    int8_t kind;    /* GR_BG_SMOOTH, GR_BG_RIDGE, GR_BG_CORNER */
    int8_t doomed;  /* old background ridge node, to be removed */
    int8_t dead;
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
    gr_vec r;    /* tm_ridge */
    /* topology */
    int32_t nedge;
    int32_t *edge, *etri, *ent, *tedge, *eridge;
    int32_t *vt_ptr, *vt;
    uint8_t *lock;
    double *vh;
} tm_mesh;

#define TM_V(m, i) (&GR_VEC_AT(&(m)->v, tm_vert, i))
#define TM_T(m, i) (&GR_VEC_AT(&(m)->t, int32_t, 4 * (size_t)(i)))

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

double gr_tri_quality(const double a[3], const double b[3], const double c[3])
{
    double n[3], l = 0, d[3];
    tm_normal(a, b, c, n);
    tm_sub(a, b, d);
    l += tm_dot(d, d);
    tm_sub(b, c, d);
    l += tm_dot(d, d);
    tm_sub(c, a, d);
    l += tm_dot(d, d);
    return l > 0 ? 2.0 * sqrt(3.0) * sqrt(tm_dot(n, n)) / l : 0.0;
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
    *id = (int32_t)m->v.n;
    return gr_vec_push(m->ctx, &m->v, &nv);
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


static void tm_topo_free(tm_mesh *m)
{
    gr_ctx *ctx = m->ctx;
    gr_free(ctx, m->edge);
    gr_free(ctx, m->etri);
    gr_free(ctx, m->ent);
    gr_free(ctx, m->tedge);
    gr_free(ctx, m->eridge);
    gr_free(ctx, m->vt_ptr);
    gr_free(ctx, m->vt);
    gr_free(ctx, m->lock);
    gr_free(ctx, m->vh);
    m->edge = m->etri = m->ent = m->tedge = m->eridge = m->vt_ptr = m->vt = NULL;
    m->lock = NULL;
    m->vh = NULL;
    m->nedge = 0;
}

/* Node-to-facet lists (CSR) of the live facets. */
static int tm_build_vt(tm_mesh *m, size_t nt, size_t nv)
{
    const int32_t *T = (const int32_t *)m->t.data;
    int32_t *fill;
    size_t i;
    int k;
    for (i = 0; i < nt; i++)
        for (k = 0; k < 3; k++)
            m->vt_ptr[T[4 * i + k] + 1]++;
    for (i = 0; i < nv; i++)
        m->vt_ptr[i + 1] += m->vt_ptr[i];
    fill = (int32_t *)gr_alloc(m->ctx, nv + 1, sizeof(int32_t));
    if (!fill)
        return GR_ENOMEM;
    memcpy(fill, m->vt_ptr, nv * sizeof(int32_t));
    for (i = 0; i < nt; i++)
        for (k = 0; k < 3; k++)
            m->vt[fill[T[4 * i + k]]++] = (int32_t)i;
    gr_free(m->ctx, fill);
    return GR_OK;
}

/* Edges numbered from the node-to-facet lists: node v owns the edges to
 * its higher-numbered neighbours, found in its own short list (no hash). */
static int tm_build_edges(tm_mesh *m, size_t nv)
{
    const int32_t *T = (const int32_t *)m->t.data;
    int32_t v, maxdeg = 0, *other, *id;
    for (v = 0; v < (int32_t)nv; v++)
        if (m->vt_ptr[v + 1] - m->vt_ptr[v] > maxdeg)
            maxdeg = m->vt_ptr[v + 1] - m->vt_ptr[v];
    other = (int32_t *)gr_alloc(m->ctx, 2 * (size_t)maxdeg + 1, sizeof(int32_t));
    id = (int32_t *)gr_alloc(m->ctx, 2 * (size_t)maxdeg + 1, sizeof(int32_t));
    if (!other || !id) {
        gr_free(m->ctx, other);
        gr_free(m->ctx, id);
        return GR_ENOMEM;
    }
    for (v = 0; v < (int32_t)nv; v++) {
        int32_t i, n = 0;
        for (i = m->vt_ptr[v]; i < m->vt_ptr[v + 1]; i++) {
            int32_t t = m->vt[i];
            int k;
            for (k = 0; k < 3; k++) {
                int32_t a = T[4 * t + k], b = T[4 * t + (k + 1) % 3], w, j, e;
                if ((a != v || b < v) && (b != v || a < v))
                    continue;
                w = a == v ? b : a;
                for (j = 0; j < n && other[j] != w; j++)
                    ;
                if (j == n) {
                    e = m->nedge++;
                    other[n] = w;
                    id[n++] = e;
                    m->edge[2 * e] = a;
                    m->edge[2 * e + 1] = b;
                    m->etri[2 * e] = m->etri[2 * e + 1] = -1;
                } else {
                    e = id[j];
                }
                if (m->ent[e] < 2)
                    m->etri[2 * e + m->ent[e]] = t;
                m->ent[e]++;
                m->tedge[3 * t + k] = e;
            }
        }
    }
    gr_free(m->ctx, other);
    gr_free(m->ctx, id);
    return GR_OK;
}

/* The edge a-b, or -1. */
static int32_t tm_edge_id(const tm_mesh *m, int32_t a, int32_t b)
{
    int32_t i;
    for (i = m->vt_ptr[a]; i < m->vt_ptr[a + 1]; i++) {
        int32_t t = m->vt[i];
        const int32_t *T = TM_T(m, t);
        int k;
        for (k = 0; k < 3; k++)
            if ((T[k] == a && T[(k + 1) % 3] == b) || (T[k] == b && T[(k + 1) % 3] == a))
                return m->tedge[3 * t + k];
    }
    return -1;
}

/* Are a and b neighbours in the facets as they are now?  Both nodes' lists
 * are scanned, so facets rewritten by swaps earlier in the same pass are
 * seen from at least one side. */
static int tm_adjacent(const tm_mesh *m, int32_t a, int32_t b)
{
    int32_t i;
    for (i = m->vt_ptr[a]; i < m->vt_ptr[a + 1]; i++)
        if (tm_has(TM_T(m, m->vt[i]), a) && tm_has(TM_T(m, m->vt[i]), b))
            return 1;
    for (i = m->vt_ptr[b]; i < m->vt_ptr[b + 1]; i++)
        if (tm_has(TM_T(m, m->vt[i]), a) && tm_has(TM_T(m, m->vt[i]), b))
            return 1;
    return 0;
}

/* Drop removed facets and ridge entries, then rebuild edges and lists. */
static int tm_topo(tm_mesh *m)
{
    gr_ctx *ctx = m->ctx;
    size_t nt0 = m->t.n / 4, nt = 0, i, nv = m->v.n, nr = 0;
    int32_t *T = (int32_t *)m->t.data;
    tm_topo_free(m);
    for (i = 0; i < nt0; i++)
        if (T[4 * i] >= 0) {
            memmove(T + 4 * nt, T + 4 * i, 4 * sizeof(int32_t));
            nt++;
        }
    m->t.n = 4 * nt;
    for (i = 0; i < m->r.n; i++) {
        tm_ridge *r = &GR_VEC_AT(&m->r, tm_ridge, i);
        if (r->a >= 0)
            GR_VEC_AT(&m->r, tm_ridge, nr++) = *r;
    }
    m->r.n = nr;
    m->edge = (int32_t *)gr_alloc(ctx, 6 * nt + 2, sizeof(int32_t));
    m->etri = (int32_t *)gr_alloc(ctx, 6 * nt + 2, sizeof(int32_t));
    m->ent = (int32_t *)gr_calloc(ctx, 3 * nt + 1, sizeof(int32_t));
    m->tedge = (int32_t *)gr_alloc(ctx, 3 * nt + 1, sizeof(int32_t));
    m->eridge = (int32_t *)gr_alloc(ctx, 3 * nt + 1, sizeof(int32_t));
    m->vt_ptr = (int32_t *)gr_calloc(ctx, nv + 2, sizeof(int32_t));
    m->vt = (int32_t *)gr_alloc(ctx, 3 * nt + 1, sizeof(int32_t));
    m->lock = (uint8_t *)gr_calloc(ctx, nv + 1, 1);
    m->vh = (double *)gr_alloc(ctx, nv + 1, sizeof(double));
    if (!m->edge || !m->etri || !m->ent || !m->tedge || !m->eridge || !m->vt_ptr || !m->vt ||
        !m->lock || !m->vh)
        return GR_ENOMEM;
    GR_TRY(tm_build_vt(m, nt, nv));
    GR_TRY(tm_build_edges(m, nv));
    for (i = 0; i < (size_t)m->nedge; i++)
        m->eridge[i] = -1;
    for (i = 0; i < m->r.n; i++) {
        tm_ridge *r = &GR_VEC_AT(&m->r, tm_ridge, i);
        int32_t id = tm_edge_id(m, r->a, r->b);
        if (id >= 0)
            m->eridge[id] = (int32_t)i;
    }
    for (i = 0; i < nv; i++) {
        tm_vert *v = TM_V(m, i);
        m->vh[i] = gr_sizef_at(m->sf, m->bg, v->bgtri, v->x);
    }
    return GR_OK;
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

/* Inserted ridge nodes per background ridge segment, in curve order. */
typedef struct tm_ins {
    int32_t a;           /* the segment's first node in curve order */
    int32_t first, n;    /* range in the inserted-node list */
} tm_ins;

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

/* Polygon of facet t with the inserted nodes on its sides. */
static int32_t tm_polygon(const tm_mesh *m, const int32_t *T, gr_hash *seg, const gr_vec *ins,
                          const int32_t *list, int32_t *poly, int32_t cap)
{
    int32_t n = 0;
    int k;
    for (k = 0; k < 3; k++) {
        int32_t a = T[k], b = T[(k + 1) % 3], e[2] = {a, b}, s = gr_hash_get(seg, e), j;
        if (n < cap)
            poly[n++] = a;
        if (s < 0)
            continue;
        {
            const tm_ins *in = &GR_VEC_AT(ins, tm_ins, s);
            for (j = 0; j < in->n && n < cap; j++)
                poly[n++] = in->a == a ? list[in->first + j] : list[in->first + in->n - 1 - j];
        }
    }
    (void)m;
    return n;
}

static int tm_init_ridges(tm_mesh *m, const gr_ridges *rd)
{
    const gr_bg *bg = m->bg;
    gr_ctx *ctx = m->ctx;
    gr_hash seg;
    gr_vec ins, list;
    int32_t c, i, nt0, t, *pbuf;
    int rc;
    gr_vec_init(&ins, sizeof(tm_ins));
    gr_vec_init(&list, sizeof(int32_t));
    GR_TRY(gr_hash_init(ctx, &seg, 2, 16));
    rc = GR_OK;
    for (c = 0; c < bg->ncurve && rc == GR_OK; c++) {
        const double *s = rd->s + rd->ptr[c];
        int32_t ns = rd->ptr[c + 1] - rd->ptr[c], j = 1;
        for (i = bg->curve_ptr[c]; i < bg->curve_ptr[c + 1] - 1 && rc == GR_OK; i++) {
            double s0 = bg->curve_s[i], s1 = bg->curve_s[i + 1];
            int32_t a = bg->curve_node[i], b = bg->curve_node[i + 1], prev = a;
            tm_ins in;
            in.a = a;
            in.first = (int32_t)list.n;
            in.n = 0;
            /* a target within a fifth of its spacing of this background
             * node takes the node (moved to the target) rather than a
             * near-duplicate beside it */
            while (j < ns - 1 && s[j] <= s0 + tm_snap(s, j)) {
                if (i > bg->curve_ptr[c] && TM_V(m, a)->doomed) {
                    TM_V(m, a)->doomed = 0;
                    gr_bg_curve_point(bg, c, s[j], TM_V(m, a)->x);
                }
                j++;
            }
            while (j < ns - 1 && rc == GR_OK &&
                   (s[j] < s1 - tm_snap(s, j) ||
                    (i + 2 == bg->curve_ptr[c + 1] && s[j] < s1))) {
                double x[3];
                int32_t id;
                tm_curve_xyz(bg, i, s[j], x);
                rc = tm_add_vert(m, x, GR_BG_RIDGE, c, -1, &id);
                if (rc == GR_OK)
                    rc = gr_vec_push_i32(ctx, &list, id);
                if (rc == GR_OK)
                    rc = tm_add_ridge(m, prev, id, c);
                prev = id;
                in.n++;
                j++;
            }
            if (rc == GR_OK)
                rc = tm_add_ridge(m, prev, b, c);
            if (rc == GR_OK && in.n > 0) {
                int32_t e[2] = {a, b};
                rc = gr_hash_put(ctx, &seg, e, (int32_t)ins.n, NULL);
                if (rc == GR_OK)
                    rc = gr_vec_push(ctx, &ins, &in);
            }
        }
    }
    /* inserted nodes take the facet of their segment */
    for (i = 0; i < (int32_t)ins.n && rc == GR_OK; i++) {
        const tm_ins *in = &GR_VEC_AT(&ins, tm_ins, i);
        int32_t k;
        for (k = 0; k < in->n; k++)
            TM_V(m, GR_VEC_AT(&list, int32_t, in->first + k))->bgtri = TM_V(m, in->a)->bgtri;
    }
    /* fan every facet with inserted nodes from its projected centroid; a
     * polygon holds at most its 3 corners and every inserted node */
    nt0 = (int32_t)(m->t.n / 4);
    pbuf = rc == GR_OK ? (int32_t *)gr_alloc(ctx, list.n + 3, sizeof(int32_t)) : NULL;
    if (rc == GR_OK && !pbuf)
        rc = GR_ENOMEM;
    for (t = 0; t < nt0 && rc == GR_OK; t++) {
        int32_t T[4], np, id, k;
        double g[3] = {0, 0, 0}, x[3];
        memcpy(T, TM_T(m, t), sizeof T);
        np = tm_polygon(m, T, &seg, &ins, (const int32_t *)list.data, pbuf,
                        (int32_t)list.n + 3);
        if (np == 3)
            continue;
        for (k = 0; k < 3; k++) {
            int j;
            for (j = 0; j < 3; j++)
                g[j] += TM_V(m, T[k])->x[j] / 3.0;
        }
        k = tm_project(m, T[3], TM_V(m, T[0])->bgtri, g, x);
        rc = tm_add_vert(m, x, GR_BG_SMOOTH, -1, k, &id);
        for (k = 0; k < np && rc == GR_OK; k++)
            rc = tm_add_tri(m, pbuf[k], pbuf[(k + 1) % np], id, T[3]);
        TM_T(m, t)[0] = -1;
    }
    gr_free(ctx, pbuf);
    gr_hash_free(ctx, &seg);
    gr_vec_free(ctx, &ins);
    gr_vec_free(ctx, &list);
    /* the original ridge segments are replaced by the chains above */
    return rc;
}

/* ---- split ---- */

static double tm_target(const tm_mesh *m, int32_t a, int32_t b)
{
    return 0.5 * (m->vh[a] + m->vh[b]);
}

static int tm_split_pass(tm_mesh *m, int32_t *count)
{
    gr_ctx *ctx = m->ctx;
    int32_t e, t, nt, *mark;
    int rc = GR_OK;
    GR_TRY(tm_topo(m));
    nt = (int32_t)(m->t.n / 4);
    mark = (int32_t *)gr_alloc(ctx, (size_t)m->nedge + 1, sizeof(int32_t));
    if (!mark)
        return GR_ENOMEM;
    *count = 0;
    for (e = 0; e < m->nedge && rc == GR_OK; e++) {
        int32_t a = m->edge[2 * e], b = m->edge[2 * e + 1];
        double len, mid[3], x[3];
        int k;
        mark[e] = -1;
        if (m->eridge[e] >= 0 || m->ent[e] != 2)
            continue;
        len = tm_dist(TM_V(m, a)->x, TM_V(m, b)->x);
        if (len <= 4.0 / 3.0 * tm_target(m, a, b))
            continue;
        for (k = 0; k < 3; k++)
            mid[k] = 0.5 * (TM_V(m, a)->x[k] + TM_V(m, b)->x[k]);
        k = tm_project(m, TM_T(m, m->etri[2 * e])[3], TM_V(m, a)->bgtri, mid, x);
        rc = tm_add_vert(m, x, GR_BG_SMOOTH, -1, k, &mark[e]);
        (*count)++;
    }
    for (t = 0; t < nt && rc == GR_OK; t++) {
        int32_t T[4], p[3], n = 0, k;
        memcpy(T, TM_T(m, t), sizeof T);
        for (k = 0; k < 3; k++) {
            p[k] = mark[m->tedge[3 * t + k]];
            n += p[k] >= 0;
        }
        if (n == 0)
            continue;
        TM_T(m, t)[0] = -1;
        if (n == 1) {
            for (k = 0; p[k] < 0; k++)
                ;
            rc = tm_add_tri(m, T[k], p[k], T[(k + 2) % 3], T[3]);
            if (rc == GR_OK)
                rc = tm_add_tri(m, p[k], T[(k + 1) % 3], T[(k + 2) % 3], T[3]);
        } else if (n == 2) {
            int32_t a, b, c, pb, pc;
            for (k = 0; p[k] >= 0; k++)
                ; /* side k (a -> b) is not split */
            a = T[k];
            b = T[(k + 1) % 3];
            c = T[(k + 2) % 3];
            pb = p[(k + 1) % 3]; /* on b -> c */
            pc = p[(k + 2) % 3]; /* on c -> a */
            rc = tm_add_tri(m, pb, c, pc, T[3]);
            if (rc == GR_OK) {
                if (tm_dist(TM_V(m, a)->x, TM_V(m, pb)->x) <= tm_dist(TM_V(m, b)->x, TM_V(m, pc)->x)) {
                    rc = tm_add_tri(m, a, b, pb, T[3]);
                    if (rc == GR_OK)
                        rc = tm_add_tri(m, a, pb, pc, T[3]);
                } else {
                    rc = tm_add_tri(m, a, b, pc, T[3]);
                    if (rc == GR_OK)
                        rc = tm_add_tri(m, b, pb, pc, T[3]);
                }
            }
        } else {
            rc = tm_add_tri(m, T[0], p[0], p[2], T[3]);
            if (rc == GR_OK) rc = tm_add_tri(m, p[0], T[1], p[1], T[3]);
            if (rc == GR_OK) rc = tm_add_tri(m, p[2], p[1], T[2], T[3]);
            if (rc == GR_OK) rc = tm_add_tri(m, p[0], p[1], p[2], T[3]);
        }
    }
    gr_free(ctx, mark);
    return rc;
}

/* ---- collapse ---- */

typedef struct tm_cand {
    double len;
    int32_t e;
} tm_cand;

static int tm_cand_cmp(const void *x, const void *y)
{
    const tm_cand *a = (const tm_cand *)x, *b = (const tm_cand *)y;
    return a->len < b->len ? -1 : a->len > b->len ? 1 : (a->e > b->e) - (a->e < b->e);
}

/* Nodes adjacent to v (at most cap; -1 if more). */
static int32_t tm_ring(const tm_mesh *m, int32_t v, int32_t *ring, int32_t cap)
{
    int32_t i, n = 0, j;
    for (i = m->vt_ptr[v]; i < m->vt_ptr[v + 1]; i++) {
        const int32_t *T = TM_T(m, m->vt[i]);
        int k;
        for (k = 0; k < 3; k++) {
            int32_t w = T[k];
            if (w == v)
                continue;
            for (j = 0; j < n && ring[j] != w; j++)
                ;
            if (j < n)
                continue;
            if (n == cap)
                return -1;
            ring[n++] = w;
        }
    }
    return n;
}

/* Link condition: the nodes adjacent to both a and b are exactly the
 * apexes of the facets on edge a-b, so the collapse keeps a manifold. */
static int tm_link_ok(const tm_mesh *m, int32_t a, int32_t b)
{
    int32_t ra[128], rb[128], na = tm_ring(m, a, ra, 128), nb = tm_ring(m, b, rb, 128);
    int32_t i, j, common = 0, apex = 0;
    if (na < 0 || nb < 0)
        return 0;
    for (i = m->vt_ptr[a]; i < m->vt_ptr[a + 1]; i++)
        apex += tm_has(TM_T(m, m->vt[i]), b);
    for (i = 0; i < na; i++)
        for (j = 0; j < nb; j++)
            common += ra[i] == rb[j];
    return common == apex;
}

/* Facets of v's ring (except those on edge a-b) checked with a and b both
 * at xn: no fold, quality, and (strict) no edge longer than lmax. */
static int tm_ring_ok(const tm_mesh *m, int32_t v, int32_t a, int32_t b, const double *xn,
                      int strict, double lmax, double *qold, double *qnew)
{
    int32_t i;
    for (i = m->vt_ptr[v]; i < m->vt_ptr[v + 1]; i++) {
        const int32_t *T = TM_T(m, m->vt[i]);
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
        qo = gr_tri_quality(p[0], p[1], p[2]);
        qn = gr_tri_quality(q[0], q[1], q[2]);
        if (qo < *qold) *qold = qo;
        if (qn < *qnew) *qnew = qn;
        if (strict)
            for (k = 0; k < 3; k++)
                if (T[k] != a && T[k] != b && tm_dist(xn, p[k]) > lmax)
                    return 0;
    }
    return 1;
}

/* May a and b merge into one node at xn (a removed, b kept)?  strict:
 * quality and length limits; otherwise only no fold (doomed ridge nodes). */
static int tm_collapse_ok(const tm_mesh *m, int32_t a, int32_t b, const double *xn, int strict)
{
    double qold = 1.0, qnew = 1.0, lmax = 4.0 / 3.0 * m->vh[b];
    if (!tm_ring_ok(m, a, a, b, xn, strict, lmax, &qold, &qnew) ||
        !tm_ring_ok(m, b, a, b, xn, strict, lmax, &qold, &qnew))
        return 0;
    if (strict)
        return qnew >= 0.3 || qnew >= qold;
    return qnew > 0.02 || qnew >= qold;
}

static void tm_lock_ring(tm_mesh *m, int32_t a)
{
    int32_t i;
    for (i = m->vt_ptr[a]; i < m->vt_ptr[a + 1]; i++) {
        const int32_t *T = TM_T(m, m->vt[i]);
        m->lock[T[0]] = m->lock[T[1]] = m->lock[T[2]] = 1;
    }
}

static void tm_do_collapse(tm_mesh *m, int32_t a, int32_t b, const double *xn, int32_t bgtri)
{
    int32_t i;
    memcpy(TM_V(m, b)->x, xn, 3 * sizeof(double));
    if (bgtri >= 0)
        TM_V(m, b)->bgtri = bgtri;
    tm_lock_ring(m, a);
    tm_lock_ring(m, b);
    for (i = m->vt_ptr[a]; i < m->vt_ptr[a + 1]; i++) {
        int32_t t = m->vt[i], *T = TM_T(m, t);
        int k;
        for (k = 0; k < 3; k++) {
            int32_t e = m->tedge[3 * t + k];
            if (m->eridge[e] >= 0) {
                tm_ridge *r = &GR_VEC_AT(&m->r, tm_ridge, m->eridge[e]);
                if ((r->a == a && r->b == b) || (r->a == b && r->b == a))
                    r->a = r->b = -1;
                else if (r->a == a)
                    r->a = b;
                else if (r->b == a)
                    r->b = b;
            }
        }
        if (tm_has(T, b))
            T[0] = -1;
        else
            for (k = 0; k < 3; k++)
                if (T[k] == a)
                    T[k] = b;
    }
    TM_V(m, a)->dead = 1;
}

/* Which end of edge e may move onto the other: 0 = a, 1 = b, -1 none. */
static int tm_movable(const tm_mesh *m, int32_t e, int32_t a)
{
    const tm_vert *v = TM_V(m, a);
    if (m->eridge[e] >= 0)
        return v->kind == GR_BG_RIDGE && v->doomed;
    return v->kind == GR_BG_SMOOTH;
}

static int tm_collapse_pass(tm_mesh *m, int32_t *count)
{
    gr_ctx *ctx = m->ctx;
    tm_cand *cand;
    int32_t e, nc = 0, i;
    GR_TRY(tm_topo(m));
    cand = (tm_cand *)gr_alloc(ctx, (size_t)m->nedge + 1, sizeof *cand);
    if (!cand)
        return GR_ENOMEM;
    for (e = 0; e < m->nedge; e++) {
        int32_t a = m->edge[2 * e], b = m->edge[2 * e + 1];
        double len = tm_dist(TM_V(m, a)->x, TM_V(m, b)->x);
        int doomed = m->eridge[e] >= 0 && (TM_V(m, a)->doomed || TM_V(m, b)->doomed);
        if (m->ent[e] > 2)
            continue;
        if (doomed || (m->eridge[e] < 0 && len < 0.8 * tm_target(m, a, b))) {
            cand[nc].len = doomed ? -1.0 / (1.0 + len) : len; /* doomed first */
            cand[nc++].e = e;
        }
    }
    qsort(cand, (size_t)nc, sizeof *cand, tm_cand_cmp);
    *count = 0;
    for (i = 0; i < nc; i++) {
        int32_t a, b, from = -1, to = -1, side, bt = -1;
        double mid[3], xn[3];
        int strict;
        e = cand[i].e;
        a = m->edge[2 * e];
        b = m->edge[2 * e + 1];
        if (m->lock[a] || m->lock[b] || TM_V(m, a)->dead || TM_V(m, b)->dead)
            continue;
        if (!tm_link_ok(m, a, b))
            continue;
        strict = m->eridge[e] < 0;
        if (TM_V(m, a)->kind == GR_BG_SMOOTH && TM_V(m, b)->kind == GR_BG_SMOOTH) {
            /* both free: merge at the projected midpoint */
            int k;
            for (k = 0; k < 3; k++)
                mid[k] = 0.5 * (TM_V(m, a)->x[k] + TM_V(m, b)->x[k]);
            bt = tm_project(m, TM_T(m, m->etri[2 * e])[3], TM_V(m, a)->bgtri, mid, xn);
            if (tm_collapse_ok(m, a, b, xn, strict)) {
                from = a;
                to = b;
            }
        }
        for (side = 0; side < 2 && from < 0; side++) {
            int32_t x = side ? b : a, y = side ? a : b;
            if (tm_movable(m, e, x) && tm_collapse_ok(m, x, y, TM_V(m, y)->x, strict)) {
                from = x;
                to = y;
                memcpy(xn, TM_V(m, y)->x, sizeof xn);
                bt = -1;
            }
        }
        if (from < 0)
            continue;
        tm_do_collapse(m, from, to, xn, bt);
        (*count)++;
    }
    gr_free(ctx, cand);
    return GR_OK;
}

/* ---- swaps ---- */

static int tm_flip_pass(tm_mesh *m, int32_t *count)
{
    gr_ctx *ctx = m->ctx;
    int32_t e, nt;
    uint8_t *tlock;
    GR_TRY(tm_topo(m));
    nt = (int32_t)(m->t.n / 4);
    tlock = (uint8_t *)gr_calloc(ctx, (size_t)nt + 1, 1);
    if (!tlock)
        return GR_ENOMEM;
    *count = 0;
    for (e = 0; e < m->nedge; e++) {
        int32_t t0 = m->etri[2 * e], t1 = m->etri[2 * e + 1], *A, *B, a = -1, b = -1, c = -1, d = -1;
        const double *pa, *pb, *pc, *pd;
        double n0[3], n1[3], m0[3], m1[3], old_min, new_min, u[3], w[3], cc, cd;
        int k;
        if (m->eridge[e] >= 0 || m->ent[e] != 2 || tlock[t0] || tlock[t1])
            continue;
        A = TM_T(m, t0);
        B = TM_T(m, t1);
        if (A[3] != B[3])
            continue;
        for (k = 0; k < 3; k++)
            if (!tm_has(B, A[k])) {
                c = A[k];
                a = A[(k + 1) % 3];
                b = A[(k + 2) % 3];
            }
        /* A = (a, b, c) rotated: A runs a -> b; B must run b -> a */
        for (k = 0; k < 3; k++)
            if (!tm_has(A, B[k])) {
                d = B[k];
                if (B[(k + 1) % 3] != b)
                    d = -1;
            }
        if (c < 0 || d < 0 || c == d || tm_adjacent(m, c, d))
            continue;
        pa = TM_V(m, a)->x;
        pb = TM_V(m, b)->x;
        pc = TM_V(m, c)->x;
        pd = TM_V(m, d)->x;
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
            continue;
        old_min = fmin(tm_min_angle(pa, pb, pc), tm_min_angle(pb, pa, pd));
        new_min = fmin(tm_min_angle(pa, pd, pc), tm_min_angle(pd, pb, pc));
        if (!(new_min > old_min))
            continue;
        tm_normal(pa, pb, pc, n0);
        tm_normal(pb, pa, pd, n1);
        tm_normal(pa, pd, pc, m0);
        tm_normal(pd, pb, pc, m1);
        if (!tm_same_side(m0, n0, 0.0) || !tm_same_side(m0, n1, 0.0) ||
            !tm_same_side(m1, n0, 0.0) || !tm_same_side(m1, n1, 0.0) ||
            !tm_same_side(m0, m1, 0.5))
            continue;
        A[0] = a; A[1] = d; A[2] = c;
        B[0] = d; B[1] = b; B[2] = c;
        tlock[t0] = tlock[t1] = 1;
        (*count)++;
    }
    gr_free(ctx, tlock);
    return GR_OK;
}

/* ---- smoothing ---- */

static void tm_ring_quality(const tm_mesh *m, int32_t v, const double *xv, double *qmin, int *folded,
                            const double *oldn)
{
    int32_t i;
    *qmin = 1.0;
    *folded = 0;
    for (i = m->vt_ptr[v]; i < m->vt_ptr[v + 1]; i++) {
        const int32_t *T = TM_T(m, m->vt[i]);
        const double *p[3];
        double n[3], q;
        int k;
        for (k = 0; k < 3; k++)
            p[k] = T[k] == v ? xv : TM_V(m, T[k])->x;
        q = gr_tri_quality(p[0], p[1], p[2]);
        if (q < *qmin)
            *qmin = q;
        if (oldn) {
            tm_normal(p[0], p[1], p[2], n);
            if (!tm_same_side(n, oldn + 3 * (i - m->vt_ptr[v]), 0.5))
                *folded = 1;
        }
    }
}

static int tm_smooth_pass(tm_mesh *m, int32_t *count)
{
    int32_t v, nv = (int32_t)m->v.n;
    double oldn[3 * 64];
    *count = 0;
    for (v = 0; v < nv; v++) {
        tm_vert *tv = TM_V(m, v);
        double g[3] = {0, 0, 0}, nsum[3] = {0, 0, 0}, area = 0, d[3], x[3], p[3], qold, qnew;
        int32_t i, deg = m->vt_ptr[v + 1] - m->vt_ptr[v], bt, patch;
        int k, folded, step;
        if (tv->dead || tv->kind != GR_BG_SMOOTH || deg == 0 || deg > 64)
            continue;
        patch = TM_T(m, m->vt[m->vt_ptr[v]])[3];
        for (i = m->vt_ptr[v]; i < m->vt_ptr[v + 1]; i++) {
            const int32_t *T = TM_T(m, m->vt[i]);
            const double *a = TM_V(m, T[0])->x, *b = TM_V(m, T[1])->x, *c = TM_V(m, T[2])->x;
            double n[3], A;
            tm_normal(a, b, c, n);
            memcpy(oldn + 3 * (i - m->vt_ptr[v]), n, sizeof n);
            A = 0.5 * sqrt(tm_dot(n, n));
            for (k = 0; k < 3; k++) {
                g[k] += A * (a[k] + b[k] + c[k]) / 3.0;
                nsum[k] += n[k];
            }
            area += A;
        }
        if (!(area > 0))
            continue;
        for (k = 0; k < 3; k++)
            g[k] /= area;
        {
            double nl = sqrt(tm_dot(nsum, nsum)), dn;
            if (!(nl > 0))
                continue;
            for (k = 0; k < 3; k++)
                nsum[k] /= nl;
            tm_sub(g, tv->x, d);
            dn = tm_dot(d, nsum);
            for (k = 0; k < 3; k++)
                d[k] -= dn * nsum[k];
        }
        tm_ring_quality(m, v, tv->x, &qold, &folded, NULL);
        for (step = 0; step < 3; step++) {
            double f = step == 0 ? 1.0 : step == 1 ? 0.5 : 0.25;
            for (k = 0; k < 3; k++)
                x[k] = tv->x[k] + f * d[k];
            bt = tm_project(m, patch, tv->bgtri, x, p);
            tm_ring_quality(m, v, p, &qnew, &folded, oldn);
            if (!folded && (qnew >= qold || qnew >= 0.5)) {
                memcpy(tv->x, p, sizeof p);
                if (bt >= 0)
                    tv->bgtri = bt;
                (*count)++;
                break;
            }
        }
    }
    return GR_OK;
}

/* ---- driver ---- */

static int tm_output(tm_mesh *m, gr_mesh *out, int32_t *nleft)
{
    gr_ctx *ctx = m->ctx;
    const gr_mesh *g = m->bg->m;
    int32_t nv = (int32_t)m->v.n, nt, i, n = 0, *map;
    int rc;
    GR_TRY(tm_topo(m));
    nt = (int32_t)(m->t.n / 4);
    map = (int32_t *)gr_alloc(ctx, (size_t)nv + 1, sizeof(int32_t));
    if (!map)
        return GR_ENOMEM;
    *nleft = 0;
    for (i = 0; i < nv; i++) {
        map[i] = -1;
        if (m->vt_ptr[i + 1] > m->vt_ptr[i]) {
            map[i] = n++;
            if (TM_V(m, i)->doomed)
                (*nleft)++;
        }
    }
    gr_mesh_init(out);
    out->nnode = n;
    out->ntri = nt;
    out->xyz = (double *)gr_alloc(ctx, 3 * (size_t)n + 1, sizeof(double));
    out->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)nt + 1, sizeof(int32_t));
    out->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)nt + 1, sizeof(int32_t));
    out->zone = (gr_zone *)gr_alloc(ctx, (size_t)g->nzone + 1, sizeof(gr_zone));
    rc = out->xyz && out->tri && out->tri_zone && out->zone ? GR_OK : GR_ENOMEM;
    if (rc == GR_OK) {
        for (i = 0; i < nv; i++)
            if (map[i] >= 0)
                memcpy(out->xyz + 3 * map[i], TM_V(m, i)->x, 3 * sizeof(double));
        for (i = 0; i < nt; i++) {
            const int32_t *T = TM_T(m, i);
            out->tri[3 * i] = map[T[0]];
            out->tri[3 * i + 1] = map[T[1]];
            out->tri[3 * i + 2] = map[T[2]];
            out->tri_zone[i] = m->bg->patch_zone[T[3]];
        }
        out->nzone = g->nzone;
        if (g->nzone)
            memcpy(out->zone, g->zone, (size_t)g->nzone * sizeof(gr_zone));
    }
    gr_free(ctx, map);
    if (rc != GR_OK)
        gr_mesh_free(ctx, out);
    return rc;
}

int gr_trimesh_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                   int32_t iterations, gr_mesh *out, int32_t *nleft)
{
    tm_mesh m;
    int32_t it, ns = 0, nc = 0, nf = 0, nm = 0;
    int rc;
    memset(&m, 0, sizeof m);
    m.ctx = ctx;
    m.bg = bg;
    m.sf = sf;
    gr_vec_init(&m.v, sizeof(tm_vert));
    gr_vec_init(&m.t, sizeof(int32_t));
    gr_vec_init(&m.r, sizeof(tm_ridge));
    rc = tm_init_verts(&m);
    if (rc == GR_OK)
        rc = tm_init_ridges(&m, rd);
    for (it = 0; it < iterations && rc == GR_OK; it++) {
        int last = it >= iterations - 3, k;
        if (!last) {
            rc = tm_split_pass(&m, &ns);
            /* coarsening needs several independent sets per sweep */
            for (k = 0; k < 8 && rc == GR_OK; k++) {
                rc = tm_collapse_pass(&m, &nc);
                if (nc * 100 < (int32_t)(m.t.n / 4))
                    break;
            }
        }
        if (rc == GR_OK)
            rc = tm_flip_pass(&m, &nf);
        if (rc == GR_OK)
            rc = tm_topo(&m);
        if (rc == GR_OK)
            rc = tm_smooth_pass(&m, &nm);
        if (rc == GR_OK)
            rc = tm_smooth_pass(&m, &nm);
        gr_log(ctx, GR_LOG_DEBUG, "sweep %d: %d splits, %d collapses, %d swaps, %d moves",
               (int)it + 1, (int)ns, (int)nc, (int)nf, (int)nm);
        gr_progress(ctx, "surface", (double)(it + 1) / iterations);
    }
    if (rc == GR_OK)
        rc = tm_output(&m, out, nleft);
    tm_topo_free(&m);
    gr_vec_free(ctx, &m.v);
    gr_vec_free(ctx, &m.t);
    gr_vec_free(ctx, &m.r);
    return rc;
}
