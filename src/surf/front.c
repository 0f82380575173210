/* front.c - direct advancing-front surface triangulation in 3-D physical
 * space on the background triangulation, after Ito and Nakahashi (2002,
 * "Direct surface triangulation using stereolithography data", AIAA J.
 * 40(3)).
 *
 * The ridge curves get their nodes from the ridge distribution (size field
 * or ridge table, Vinokur's stretching), corners shared between curves.
 * Each patch (background facets connected across non-ridge edges) is then
 * triangulated on its own: its front is the chain of ridge segments around
 * it, oriented so that the patch lies on the left seen from the outward
 * normal (a patch with no ridge at all starts from one seed triangle), and
 * advances inward (front_adv.c).  The remesher's polishing follows
 * (swaps, smoothing, angle repair: gr_trimesh_polish). */
#include "surf/front_int.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"
#include "surf/trimesh.h"

/* Tries at a patch whose front does not close (fr_one_patch). */
#define FR_RETRIES 5
/* No retry after a try that made more triangles than this: the next
 * would make twice as many, and a patch that large rarely fails for
 * being thinner than the size (the remesher takes over sooner). */
#define FR_RETRY_TRIS 100000

/* ---- storage ---- */

static int fr_link_push(fr_mesh *m, int32_t *head, int32_t item)
{
    fr_link l;
    l.item = item;
    l.next = *head;
    *head = (int32_t)m->link.n;
    return gr_vec_push(m->ctx, &m->link, &l);
}

int gr_front_add_node(fr_mesh *m, const double x[3], int32_t bgtri, int32_t curve, int32_t *id)
{
    fr_node nd;
    memset(&nd, 0, sizeof nd);
    memcpy(nd.x, x, sizeof nd.x);
    nd.bgtri = bgtri;
    nd.curve = curve;
    nd.out = nd.in = nd.tris = -1;
    nd.h = gr_sizef_at(m->sf, m->bg, bgtri, x);
    *id = (int32_t)m->node.n;
    return gr_vec_push(m->ctx, &m->node, &nd);
}

static double fr_dist(const double *a, const double *b)
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* ---- sizes ---- */

double gr_front_size(const fr_mesh *m, int32_t bt, const double x[3])
{
    double h = m->hscale * gr_sizef_at(m->sf, m->bg, bt, x), f = 1;
    size_t i;
    int32_t round = -1;
    for (i = 0; i < m->shrink.n; i++) {
        const fr_shrink *b = &GR_VEC_AT(&m->shrink, fr_shrink, i);
        double d = fr_dist(b->c, x), g;
        if (b->round != round) { /* balls of one round do not compound */
            h *= f;
            f = 1;
            round = b->round;
        }
        if (d >= 2 * b->r)
            continue;
        g = d <= b->r ? FR_SHRINK : FR_SHRINK + (1 - FR_SHRINK) * (d - b->r) / b->r;
        f = fmin(f, g);
    }
    return h * f;
}

/* Shrink balls round the live front edges of a failed try, one per
 * cluster (no two centres of a round within half a radius). */
static int fr_shrink_front(fr_mesh *m, int32_t round)
{
    size_t i, n0 = m->shrink.n, step = m->live.n / 2000 + 1;
    for (i = 0; i < m->live.n; i += step) {
        const fr_edge *e = FR_E(m, GR_VEC_AT(&m->live, int32_t, i));
        const fr_node *a = FR_N(m, e->a), *b = FR_N(m, e->b);
        fr_shrink s;
        size_t j;
        int k, near = 0;
        for (k = 0; k < 3; k++)
            s.c[k] = 0.5 * (a->x[k] + b->x[k]);
        s.r = 2.5 * fmax(gr_front_size(m, e->side >= 0 ? e->side : a->bgtri, s.c), e->len);
        s.round = round;
        for (j = n0; j < m->shrink.n && !near; j++)
            near = fr_dist(GR_VEC_AT(&m->shrink, fr_shrink, j).c, s.c) <
                   0.5 * GR_VEC_AT(&m->shrink, fr_shrink, j).r;
        if (!near)
            GR_TRY(gr_vec_push(m->ctx, &m->shrink, &s));
    }
    return GR_OK;
}

/* Heap of edges: fewer tries first, then shorter.  The keys are kept in
 * the entries (an edge's tries change only once it is popped), so that
 * sifting reads no edge. */
static int fr_before(const fr_hent *x, const fr_hent *y)
{
    if (x->tries != y->tries)
        return x->tries < y->tries;
    return x->len < y->len;
}

int gr_front_heap_push(fr_mesh *m, int32_t e)
{
    fr_hent *h, x;
    size_t i;
    x.len = FR_E(m, e)->len;
    x.tries = FR_E(m, e)->tries;
    x.id = e;
    GR_TRY(gr_vec_push(m->ctx, &m->heap, &x));
    h = (fr_hent *)m->heap.data;
    i = m->heap.n - 1;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!fr_before(&x, h + p))
            break;
        h[i] = h[p];
        i = p;
    }
    h[i] = x;
    return GR_OK;
}

int32_t gr_front_heap_pop(fr_mesh *m)
{
    fr_hent *h = (fr_hent *)m->heap.data, x;
    size_t n = m->heap.n, i = 0;
    int32_t top;
    if (n == 0)
        return -1;
    top = h[0].id;
    x = h[--n];
    m->heap.n = n;
    for (;;) {
        size_t l = 2 * i + 1, r = l + 1, s;
        if (l >= n)
            break;
        s = r < n && fr_before(h + r, h + l) ? r : l;
        if (!fr_before(h + s, &x))
            break;
        h[i] = h[s];
        i = s;
    }
    if (n > 0)
        h[i] = x;
    return top;
}

/* ---- a loose octree over the front edges of the patch ----
 * An edge sits in the smallest cell at least twice as wide as it is that
 * holds its midpoint; a query visits the cells whose box grown by a
 * quarter of their width meets the query box, so its cost follows the
 * local sizes, however much they vary over the patch.  (Cells as wide as
 * the edges, grown by half: twice the cells visited for two thirds of
 * the edges, and 20% more CPU on bench_surf's naca.)  Dead edges are
 * unlinked when met. */

typedef struct fr_onode {
    int32_t child[8];
    int32_t head;  /* link list of edges (or triangles) */
    unsigned kids; /* bit k: child k exists */
} fr_onode;

#define FR_O(cells, i) (&GR_VEC_AT(cells, fr_onode, i))

static int fr_oct_new(fr_mesh *m, gr_vec *cells, int32_t *id)
{
    fr_onode o;
    int k;
    for (k = 0; k < 8; k++)
        o.child[k] = -1;
    o.head = -1;
    o.kids = 0;
    *id = (int32_t)cells->n;
    return gr_vec_push(m->ctx, cells, &o);
}

/* Item of size len about mid into the octree of cells (the edges' when
 * olink: its link holds the ball of radius len / 2 about mid). */
static int fr_oct_put(fr_mesh *m, gr_vec *cells, const double *mid, double len, int32_t item,
                      int olink)
{
    double lo[3], s = m->osize;
    int32_t node = 0, depth;
    int k;
    for (k = 0; k < 3; k++)
        lo[k] = m->lo[k];
    for (depth = 0; depth < 48 && 0.25 * s >= len; depth++) {
        int oct = 0;
        int32_t c;
        s *= 0.5;
        for (k = 0; k < 3; k++)
            if (mid[k] >= lo[k] + s) {
                oct |= 1 << k;
                lo[k] += s;
            }
        c = FR_O(cells, node)->child[oct];
        if (c < 0) {
            GR_TRY(fr_oct_new(m, cells, &c));
            FR_O(cells, node)->child[oct] = c;
            FR_O(cells, node)->kids |= 1u << oct;
        }
        node = c;
    }
    if (olink) {
        fr_olink l;
        int big = !(0.5 * len < 1e30);
        l.item = item;
        l.next = FR_O(cells, node)->head;
        for (k = 0; k < 3; k++) {
            big |= !(fabs(mid[k]) < 1e30);
            l.c[k] = (float)mid[k];
        }
        l.r = big ? HUGE_VALF : (float)(0.5 * len); /* inf: never rejected */
        FR_O(cells, node)->head = (int32_t)m->olink.n;
        return gr_vec_push(m->ctx, &m->olink, &l);
    } else {
        fr_link l;
        l.item = item;
        l.next = FR_O(cells, node)->head;
        FR_O(cells, node)->head = (int32_t)m->link.n;
        return gr_vec_push(m->ctx, &m->link, &l);
    }
}

static int fr_oct_put_edge(fr_mesh *m, int32_t e)
{
    const fr_edge *x = FR_E(m, e);
    const double *p = FR_N(m, x->a)->x, *q = FR_N(m, x->b)->x;
    double mid[3];
    int k;
    for (k = 0; k < 3; k++)
        mid[k] = 0.5 * (p[k] + q[k]);
    return fr_oct_put(m, &m->oct, mid, x->len, e, 1);
}

typedef struct fr_ostack {
    int32_t node;
    double lo[3], s;
} fr_ostack;

/* Which children (bit k: child k, whose bit j is 1 when it is the upper
 * half along axis j) of a cell at lo of width s, grown by a quarter of
 * their width, meet the query box [qlo, qhi]: along every axis, its half
 * must. */
static unsigned fr_oct_meet(const double *lo, double s, const double *qlo, const double *qhi)
{
    static const unsigned upper[3] = {0xAAu, 0xCCu, 0xF0u};
    double h = 0.5 * s;
    unsigned meet = 0xFFu;
    int j;
    for (j = 0; j < 3; j++) {
        unsigned axis = 0;
        if (qhi[j] >= lo[j] - 0.25 * h && qlo[j] <= lo[j] + 1.25 * h)
            axis |= ~upper[j] & 0xFFu;
        if (qhi[j] >= lo[j] + 0.75 * h && qlo[j] <= lo[j] + 2.25 * h)
            axis |= upper[j];
        meet &= axis;
    }
    return meet;
}

/* Is item i of the octree (an edge, or a triangle when tris) dead? */
static int fr_oct_dead(const fr_mesh *m, int tris, int32_t i)
{
    return tris ? FR_T(m, i)[0] < 0 : FR_E(m, i)->pos < 0;
}

/* Does edge link lk's ball lie farther than r from x, by more than the
 * floats' roundings (tol at x, and the same relative to the ball)?  Then
 * both its nodes do: the gathering (front_adv.c) would pass it over. */
static int fr_oct_far(const fr_olink *lk, const double x[3], double r, double tol)
{
    double dx = (double)lk->c[0] - x[0], dy = (double)lk->c[1] - x[1];
    double dz = (double)lk->c[2] - x[2], lim = r + (1.0 + 2e-6) * (double)lk->r + tol;
    return dx * dx + dy * dy + dz * dz > lim * lim;
}

static int fr_oct_visit(const fr_mesh *m, gr_vec *cells, int tris, const double x[3], double r,
                        gr_front_visit fn, void *user)
{
    fr_ostack st[8 * 48 + 8];
    double qlo[3], qhi[3], tol = 1e-6 * (fabs(x[0]) + fabs(x[1]) + fabs(x[2]) + r) + 1e-30;
    int top = 0, k;
    if (cells->n == 0)
        return GR_OK;
    for (k = 0; k < 3; k++) {
        qlo[k] = x[k] - r;
        qhi[k] = x[k] + r;
        if (qhi[k] < m->lo[k] - 0.25 * m->osize || qlo[k] > m->lo[k] + 1.25 * m->osize)
            return GR_OK;
    }
    /* the stack holds cells whose grown box meets the query box */
    st[0].node = 0;
    st[0].s = m->osize;
    memcpy(st[0].lo, m->lo, sizeof st[0].lo);
    top = 1;
    while (top > 0) {
        fr_ostack c = st[--top];
        int32_t *prev = &FR_O(cells, c.node)->head, l;
        unsigned bits;
        if (tris) {
            for (l = *prev; l >= 0; l = *prev) {
                fr_link *lk = FR_L(m, l);
                if (fr_oct_dead(m, tris, lk->item)) {
                    *prev = lk->next; /* dead: unlink */
                    continue;
                }
                GR_TRY(fn(user, lk->item));
                prev = &FR_L(m, l)->next;
            }
        } else {
            for (l = *prev; l >= 0; l = *prev) {
                fr_olink *lk = FR_OL(m, l);
                if (fr_oct_far(lk, x, r, tol)) {
                    prev = &lk->next;
                    continue;
                }
                if (fr_oct_dead(m, tris, lk->item)) {
                    *prev = lk->next; /* dead: unlink */
                    continue;
                }
                GR_TRY(fn(user, lk->item));
                prev = &FR_OL(m, l)->next;
            }
        }
        /* the children that exist and meet the box, in ascending order */
        bits = FR_O(cells, c.node)->kids & fr_oct_meet(c.lo, c.s, qlo, qhi);
        for (k = 0; bits; k++, bits >>= 1) {
            int32_t ch;
            int j;
            if (!(bits & 1u))
                continue;
            ch = FR_O(cells, c.node)->child[k];
            st[top].node = ch;
            st[top].s = 0.5 * c.s;
            for (j = 0; j < 3; j++)
                st[top].lo[j] = c.lo[j] + ((k >> j) & 1 ? 0.5 * c.s : 0.0);
            top++;
        }
    }
    return GR_OK;
}

int gr_front_near_edges(const fr_mesh *m, const double x[3], double r, gr_front_visit fn,
                        void *user)
{
    return fr_oct_visit(m, (gr_vec *)&m->oct, 0, x, r, fn, user);
}

int gr_front_near_tris(const fr_mesh *m, const double x[3], double r, gr_front_visit fn,
                       void *user)
{
    return fr_oct_visit(m, (gr_vec *)&m->toct, 1, x, r, fn, user);
}

int gr_front_add_edge(fr_mesh *m, int32_t a, int32_t b, const double *sn, int32_t side)
{
    fr_edge e;
    int32_t id = (int32_t)m->edge.n;
    e.a = a;
    e.b = b;
    e.tries = 0;
    e.side = side;
    if (sn)
        memcpy(e.sn, sn, sizeof e.sn);
    else
        e.sn[0] = e.sn[1] = e.sn[2] = 0;
    e.len = fr_dist(FR_N(m, a)->x, FR_N(m, b)->x);
    e.stamp = 0;
    e.pos = (int32_t)m->live.n;
    GR_TRY(gr_vec_push(m->ctx, &m->edge, &e));
    GR_TRY(gr_vec_push_i32(m->ctx, &m->live, id));
    GR_TRY(fr_link_push(m, &FR_N(m, a)->out, id));
    GR_TRY(fr_link_push(m, &FR_N(m, b)->in, id));
    GR_TRY(fr_oct_put_edge(m, id));
    return gr_front_heap_push(m, id);
}

void gr_front_kill_edge(fr_mesh *m, int32_t e)
{
    fr_edge *x = FR_E(m, e);
    int32_t *live = (int32_t *)m->live.data, last;
    if (x->pos < 0)
        return;
    last = live[m->live.n - 1];
    live[x->pos] = last;
    FR_E(m, last)->pos = x->pos;
    m->live.n--;
    x->pos = -1;
}

int32_t gr_front_find_edge(const fr_mesh *m, int32_t a, int32_t b)
{
    int32_t l;
    for (l = FR_N(m, a)->out; l >= 0; l = FR_L(m, l)->next) {
        const fr_edge *e = FR_E(m, FR_L(m, l)->item);
        if (e->pos >= 0 && e->b == b)
            return FR_L(m, l)->item;
    }
    return -1;
}

double gr_front_tri_area(const fr_mesh *m, const int32_t *t)
{
    return gr_tri_area(FR_N(m, t[0])->x, FR_N(m, t[1])->x, FR_N(m, t[2])->x);
}

int32_t gr_front_tri_side(const fr_mesh *m, const int32_t *t, double *n)
{
    int32_t best = -1, k;
    double l, dbest = -2;
    gr_tri_normal(FR_N(m, t[0])->x, FR_N(m, t[1])->x, FR_N(m, t[2])->x, n);
    l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0)) {
        n[0] = n[1] = n[2] = 0;
        return FR_N(m, t[0])->bgtri;
    }
    for (k = 0; k < 3; k++)
        n[k] /= l;
    for (k = 0; k < 3; k++) {
        int32_t bt = FR_N(m, t[k])->bgtri;
        const double *nb;
        double d;
        if (bt < 0)
            continue;
        nb = m->bg->tri_n + 3 * bt;
        d = n[0] * nb[0] + n[1] * nb[1] + n[2] * nb[2];
        if (d > dbest) {
            dbest = d;
            best = bt;
        }
    }
    return best;
}

int gr_front_add_tri(fr_mesh *m, int32_t a, int32_t b, int32_t c, int32_t *id)
{
    int32_t t[4];
    t[0] = a;
    t[1] = b;
    t[2] = c;
    t[3] = m->patch;
    *id = FR_NT(m);
    m->area_made += gr_front_tri_area(m, t);
    GR_TRY(gr_vec_append(m->ctx, &m->tri, t, 4));
    GR_TRY(fr_link_push(m, &FR_N(m, a)->tris, *id));
    GR_TRY(fr_link_push(m, &FR_N(m, b)->tris, *id));
    GR_TRY(fr_link_push(m, &FR_N(m, c)->tris, *id));
    m->ntri_patch++;
    if (m->toct.n > 0) {
        const double *pa = FR_N(m, a)->x, *pb = FR_N(m, b)->x, *pc = FR_N(m, c)->x;
        double g[3];
        int k;
        for (k = 0; k < 3; k++)
            g[k] = (pa[k] + pb[k] + pc[k]) / 3.0;
        /* twice its longest side: the cell, grown by a quarter, holds it */
        GR_TRY(fr_oct_put(m, &m->toct, g,
                          2 * fmax(fr_dist(pa, pb), fmax(fr_dist(pb, pc), fr_dist(pc, pa))),
                          *id, 0));
    }
    return GR_OK;
}

int32_t gr_front_edge_tris(const fr_mesh *m, int32_t a, int32_t b, int any_patch)
{
    int32_t l, n = 0;
    for (l = FR_N(m, a)->tris; l >= 0; l = FR_L(m, l)->next) {
        const int32_t *T = FR_T(m, FR_L(m, l)->item);
        if (T[0] >= 0 && (any_patch || T[3] == m->patch) &&
            (T[0] == b || T[1] == b || T[2] == b))
            n++;
    }
    return n;
}

const double *gr_front_bg_normal(const fr_mesh *m, int32_t t)
{
    static const double up[3] = {0, 0, 1};
    return t >= 0 ? m->bg->tri_n + 3 * t : up;
}

int32_t gr_front_project(const fr_mesh *m, int32_t start, const double x[3], double out[3])
{
    int32_t t = gr_bg_project_near(m->bg, m->patch, start, x, out);
    if (t < 0)
        memcpy(out, x, 3 * sizeof(double));
    return t;
}

/* ---- ridge nodes and patch borders ---- */

typedef struct fr_border {
    int32_t curve, patch, dir; /* dir +1: along the curve, -1: against */
} fr_border;

/* Mesh nodes of every curve (cptr/cnode), corners shared, and the ridge
 * edge set. */
static int fr_curve_nodes(fr_mesh *m, const gr_ridges *rd, gr_vec *cptr, gr_vec *cnode)
{
    const gr_bg *bg = m->bg;
    int32_t *corner, c, nbn = bg->m->nnode;
    int rc = GR_OK;
    corner = (int32_t *)gr_alloc(m->ctx, (size_t)nbn + 1, sizeof(int32_t));
    if (!corner)
        return GR_ENOMEM;
    for (c = 0; c < nbn; c++)
        corner[c] = -1;
    rc = gr_vec_push_i32(m->ctx, cptr, 0);
    for (c = 0; c < bg->ncurve && rc == GR_OK; c++) {
        const double *s = rd->s + rd->ptr[c];
        int32_t ns = rd->ptr[c + 1] - rd->ptr[c], j, prev = -1;
        for (j = 0; j < ns && rc == GR_OK; j++) {
            int32_t id = -1, end = j == 0 ? bg->curve_ptr[c] : bg->curve_ptr[c + 1] - 1;
            if (j == 0 || j == ns - 1) {
                int32_t g = bg->curve_node[end];
                if (corner[g] < 0)
                    rc = gr_front_add_node(m, bg->m->xyz + 3 * g, -1, -2, &corner[g]);
                id = corner[g];
            } else {
                double x[3];
                gr_bg_curve_point(bg, c, s[j], x);
                rc = gr_front_add_node(m, x, -1, c, &id);
            }
            if (rc == GR_OK)
                rc = gr_vec_push_i32(m->ctx, cnode, id);
            if (rc == GR_OK && prev >= 0) {
                int32_t e[2] = {prev, id};
                rc = gr_hash_put(m->ctx, &m->ridge, e, c, NULL);
                if (rc == GR_OK)
                    rc = gr_vec_append(m->ctx, &m->ridges, e, 2);
            }
            prev = id;
        }
        if (rc == GR_OK)
            rc = gr_vec_push_i32(m->ctx, cptr, (int32_t)cnode->n);
    }
    gr_free(m->ctx, corner);
    return rc;
}

/* The curves and how they border the patches. */
typedef struct fr_curves {
    const gr_ridges *rd;
    gr_vec cptr, cnode; /* mesh nodes of each curve */
    gr_vec borders;     /* fr_border */
    gr_hash eh;         /* background ridge edges (node pairs) -> edge id */
} fr_curves;

/* Does facet t run p -> q (counter-clockwise)? */
static int fr_facet_runs(const gr_mesh *g, int32_t t, int32_t p, int32_t q)
{
    int j;
    for (j = 0; j < 3; j++)
        if (g->tri[3 * t + j] == p && g->tri[3 * t + (j + 1) % 3] == q)
            return 1;
    return 0;
}

/* Which patches lie on each side of each curve, and which way round. */
static int fr_borders(fr_mesh *m, fr_curves *cv)
{
    const gr_bg *bg = m->bg;
    const gr_mesh *g = bg->m;
    int32_t e, c;
    int rc = GR_OK;
    for (e = 0; e < bg->nedge && rc == GR_OK; e++)
        if (bg->edge_ridge[e])
            rc = gr_hash_put(m->ctx, &cv->eh, bg->edge + 2 * e, e, NULL);
    for (c = 0; c < bg->ncurve && rc == GR_OK; c++) {
        int32_t p = bg->curve_node[bg->curve_ptr[c]], q = bg->curve_node[bg->curve_ptr[c] + 1];
        int32_t key[2] = {p, q}, k;
        e = gr_hash_get(&cv->eh, key);
        if (e < 0)
            continue;
        for (k = 0; k < 2 && k < bg->edge_nt[e] && rc == GR_OK; k++) {
            int32_t t = bg->edge_tri[2 * e + k];
            fr_border b;
            if (t < 0)
                continue;
            b.curve = c;
            b.patch = bg->tri_patch[t];
            b.dir = fr_facet_runs(g, t, p, q) ? 1 : -1;
            rc = gr_vec_push(m->ctx, &cv->borders, &b);
        }
    }
    return rc;
}

/* The facet of the current patch on border b's side of the background
 * ridge edge under arc length s of its curve (-1 none): inside one patch
 * (a trailing edge) the two sides are told apart by their direction. */
static int32_t fr_border_facet(const fr_mesh *m, const fr_curves *cv, const fr_border *b,
                               double s)
{
    const gr_bg *bg = m->bg;
    double x[3];
    int32_t seg = gr_bg_curve_point(bg, b->curve, s, x) + bg->curve_ptr[b->curve];
    int32_t key[2], e, k;
    key[0] = bg->curve_node[seg];
    key[1] = bg->curve_node[seg + 1];
    e = gr_hash_get(&cv->eh, key);
    if (e < 0)
        return -1;
    for (k = 0; k < 2 && k < bg->edge_nt[e]; k++) {
        int32_t t = bg->edge_tri[2 * e + k];
        if (t >= 0 && bg->tri_patch[t] == m->patch &&
            fr_facet_runs(bg->m, t, key[0], key[1]) == (b->dir > 0))
            return t;
    }
    return -1;
}

/* One seed triangle for a patch without ridges: equilateral of the local
 * size in the tangent plane at a facet centroid, projected. */
static int fr_seed(fr_mesh *m)
{
    const gr_bg *bg = m->bg;
    int32_t t0 = bg->patch_tri[bg->patch_ptr[m->patch]], id[3], tri, k, side;
    const int32_t *T = bg->m->tri + 3 * t0;
    const double *n = bg->tri_n + 3 * t0;
    double g[3], u[3], w[3], h, len, sn[3];
    int j;
    for (j = 0; j < 3; j++)
        g[j] = (bg->m->xyz[3 * T[0] + j] + bg->m->xyz[3 * T[1] + j] + bg->m->xyz[3 * T[2] + j]) /
               3.0;
    h = gr_front_size(m, t0, g);
    for (j = 0; j < 3; j++)
        u[j] = bg->m->xyz[3 * T[1] + j] - bg->m->xyz[3 * T[0] + j];
    len = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (j = 0; j < 3; j++)
        u[j] /= len;
    w[0] = n[1] * u[2] - n[2] * u[1];
    w[1] = n[2] * u[0] - n[0] * u[2];
    w[2] = n[0] * u[1] - n[1] * u[0];
    for (k = 0; k < 3; k++) {
        double a = 2.0 * 3.14159265358979323846 * k / 3.0, x[3], p[3];
        int32_t bt;
        for (j = 0; j < 3; j++)
            x[j] = g[j] + h / sqrt(3.0) * (cos(a) * u[j] + sin(a) * w[j]);
        bt = gr_front_project(m, t0, x, p);
        GR_TRY(gr_front_add_node(m, p, bt, -1, &id[k]));
    }
    GR_TRY(gr_front_add_tri(m, id[0], id[1], id[2], &tri));
    side = gr_front_tri_side(m, id, sn);
    /* the unmeshed side is outside the triangle */
    GR_TRY(gr_front_add_edge(m, id[1], id[0], sn, side));
    GR_TRY(gr_front_add_edge(m, id[2], id[1], sn, side));
    return gr_front_add_edge(m, id[0], id[2], sn, side);
}

/* Put the curves bordering the current patch into its front; border
 * nodes get their facet in this patch, border edges the facet on their
 * side. */
static int fr_patch_front(fr_mesh *m, const fr_curves *cv)
{
    size_t i;
    int any = 0;
    for (i = 0; i < cv->borders.n; i++) {
        const fr_border *b = &GR_VEC_AT(&cv->borders, fr_border, i);
        int32_t lo = GR_VEC_AT(&cv->cptr, int32_t, b->curve);
        int32_t hi = GR_VEC_AT(&cv->cptr, int32_t, b->curve + 1), j;
        const double *s = cv->rd->s + cv->rd->ptr[b->curve] - lo;
        if (b->patch != m->patch)
            continue;
        any = 1;
        for (j = lo; j < hi; j++) {
            fr_node *nd = FR_N(m, GR_VEC_AT(&cv->cnode, int32_t, j));
            double p[3];
            nd->bgtri = gr_bg_project(m->bg, m->patch, nd->x, p);
            nd->h = gr_sizef_at(m->sf, m->bg, nd->bgtri, nd->x);
        }
        for (j = lo; j + 1 < hi; j++) {
            int32_t a = GR_VEC_AT(&cv->cnode, int32_t, j), c = GR_VEC_AT(&cv->cnode, int32_t, j + 1);
            int32_t side = fr_border_facet(m, cv, b, 0.5 * (s[j] + s[j + 1]));
            const double *sn = side >= 0 ? m->bg->tri_n + 3 * side : NULL;
            GR_TRY(b->dir > 0 ? gr_front_add_edge(m, a, c, sn, side)
                              : gr_front_add_edge(m, c, a, sn, side));
        }
    }
    return any ? GR_OK : fr_seed(m);
}

/* Forget the patch's front: dead edges only remain in the node lists. */
static void fr_patch_reset(fr_mesh *m)
{
    size_t i;
    for (i = 0; i < m->edge.n; i++) {
        const fr_edge *e = FR_E(m, i);
        FR_N(m, e->a)->out = FR_N(m, e->a)->in = -1;
        FR_N(m, e->b)->out = FR_N(m, e->b)->in = -1;
    }
    m->edge.n = 0;
    m->live.n = 0;
    m->heap.n = 0;
}

/* The current patch's box, b[0..2] low and b[3..5] high corner: by
 * comparisons in locals (fmin/fmax were two libm calls per coordinate,
 * 130 M instructions on a 394 k-facet patch). */
/* The box of the patch's background facets, and their area into
 * m->area_patch (one pass over a fine background where two took twice
 * its memory traffic). */
static void fr_patch_box(fr_mesh *m, double b[6])
{
    const gr_bg *bg = m->bg;
    const double *x = bg->m->xyz;
    double x0 = HUGE_VAL, y0 = HUGE_VAL, z0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL,
           z1 = -HUGE_VAL, area = 0;
    int32_t i;
    for (i = bg->patch_ptr[m->patch]; i < bg->patch_ptr[m->patch + 1]; i++) {
        const int32_t *T = bg->m->tri + 3 * bg->patch_tri[i];
        double u[3], w[3], c[3];
        int j;
        for (j = 0; j < 3; j++) {
            const double *p = x + 3 * T[j];
            x0 = p[0] < x0 ? p[0] : x0;
            x1 = p[0] > x1 ? p[0] : x1;
            y0 = p[1] < y0 ? p[1] : y0;
            y1 = p[1] > y1 ? p[1] : y1;
            z0 = p[2] < z0 ? p[2] : z0;
            z1 = p[2] > z1 ? p[2] : z1;
        }
        for (j = 0; j < 3; j++) {
            u[j] = x[3 * T[1] + j] - x[3 * T[0] + j];
            w[j] = x[3 * T[2] + j] - x[3 * T[0] + j];
        }
        c[0] = u[1] * w[2] - u[2] * w[1];
        c[1] = u[2] * w[0] - u[0] * w[2];
        c[2] = u[0] * w[1] - u[1] * w[0];
        area += 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    }
    m->area_patch = area;
    b[0] = x0;
    b[1] = y0;
    b[2] = z0;
    b[3] = x1;
    b[4] = y1;
    b[5] = z1;
}

/* An empty octree for the next patch, its root the patch's box. */
static int fr_oct_reset(fr_mesh *m)
{
    double b[6];
    int32_t root;
    int k;
    fr_patch_box(m, b);
    m->osize = 0;
    for (k = 0; k < 3; k++)
        m->osize = fmax(m->osize, b[3 + k] - b[k]);
    m->osize = m->osize > 0 ? 1.01 * m->osize : 1.0;
    for (k = 0; k < 3; k++)
        m->lo[k] = 0.5 * (b[k] + b[3 + k]) - 0.5 * m->osize;
    m->oct.n = 0;
    m->toct.n = 0;
    m->olink.n = 0; /* the edge octree's links all go with it */
    GR_TRY(fr_oct_new(m, &m->toct, &root));
    return fr_oct_new(m, &m->oct, &root);
}

/* ---- output ---- */

/* The remesher's polishing sweeps on the closed front's mesh (a smoothing
 * move kept while the ring's worst quality stays >= min(old, 0.8):
 * trimesh's 0.5 let nodes beside finely spaced ridge nodes be pulled out
 * into tall triangles, ilmatar-wing 17.6 deg against 25.0 with 0.8), then
 * the output. */
static int fr_polish_output(fr_mesh *m, int32_t iterations, gr_mesh *out, gr_xcount *xc)
{
    int32_t nv = (int32_t)m->node.n, i, *bgtri;
    double *xyz = (double *)gr_alloc(m->ctx, 3 * (size_t)nv + 3, sizeof(double));
    int8_t *kind = (int8_t *)gr_alloc(m->ctx, (size_t)nv + 1, 1);
    int rc = GR_ENOMEM;
    bgtri = (int32_t *)gr_alloc(m->ctx, (size_t)nv + 1, sizeof(int32_t));
    if (xyz && kind && bgtri) {
        for (i = 0; i < nv; i++) {
            const fr_node *n = FR_N(m, i);
            memcpy(xyz + 3 * i, n->x, sizeof n->x);
            bgtri[i] = n->bgtri;
            kind[i] = (int8_t)(n->curve == -1 ? GR_BG_SMOOTH
                                              : n->curve == -2 ? GR_BG_CORNER : GR_BG_RIDGE);
        }
        rc = gr_trimesh_polish(m->ctx, m->bg, m->sf, nv, xyz, bgtri, kind, FR_NT(m),
                               (const int32_t *)m->tri.data, (int32_t)(m->ridges.n / 2),
                               (const int32_t *)m->ridges.data, iterations, 0.8, out, xc);
    }
    gr_free(m->ctx, xyz);
    gr_free(m->ctx, kind);
    gr_free(m->ctx, bgtri);
    return rc;
}

/* ---- quads across narrow strips ----
 * A patch about one ridge spacing wide between two ridge curves (ilmatar-
 * wing's blunt trailing edge, 5e-4 wide, the size graded down to about
 * that) closes with one row of quads, each two triangles whose nodes all
 * lie on the two ridges.  The prism layers there march from ridge columns
 * only, and next to them the stacks distort (test_mesh's large case: 168
 * of 36220 wall faces lowered, 98.9% first heights, against the
 * remesher's 0 and 100%: its strip has a middle row).  Each such quad
 * gets a node at its centre (splitting the rungs across the strip
 * instead leaves right-angled halves of quality 0.69: the plate's q >= 0.7
 * fell from 100% to 86%): its diagonal, an edge between nodes of two
 * different curves that run alike, slanted to them, whose two opposite
 * nodes lie one on each curve, is split at its midpoint (projected onto
 * the patch, unless that moves it by a quarter of its length). */

#define FR_QUAD_COS 0.866  /* the two curves' tangents within 30 degrees */
#define FR_QUAD_SLANT 0.3  /* the diagonal's cosine with each tangent at least */

typedef struct fr_quads {
    int32_t *nb;  /* 2 ridge neighbours per node (-1 none) */
    gr_hash side; /* edge -> 3 * triangle + side, the first seen */
    gr_hash mid;  /* diagonal -> midpoint node */
} fr_quads;

static int fr_quad_neighbours(fr_mesh *m, fr_quads *r)
{
    size_t nv = m->node.n, i;
    const int32_t *e = (const int32_t *)m->ridges.data;
    r->nb = (int32_t *)gr_alloc(m->ctx, 2 * nv + 2, sizeof(int32_t));
    if (!r->nb)
        return GR_ENOMEM;
    for (i = 0; i < 2 * nv; i++)
        r->nb[i] = -1;
    for (i = 0; i < m->ridges.n / 2; i++) {
        int k;
        for (k = 0; k < 2; k++) {
            int32_t *s = r->nb + 2 * (size_t)e[2 * i + k];
            s[s[0] < 0 ? 0 : 1] = e[2 * i + 1 - k];
        }
    }
    return GR_OK;
}

/* Unit tangent of ridge node v along its curve; 0 when it lacks two
 * ridge neighbours. */
static int fr_quad_tangent(const fr_mesh *m, const fr_quads *r, int32_t v, double *t)
{
    const int32_t *s = r->nb + 2 * (size_t)v;
    const double *p, *q;
    double l;
    int k;
    if (s[0] < 0 || s[1] < 0)
        return 0;
    p = FR_N(m, s[0])->x;
    q = FR_N(m, s[1])->x;
    for (k = 0; k < 3; k++)
        t[k] = q[k] - p[k];
    l = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    if (!(l > 0))
        return 0;
    for (k = 0; k < 3; k++)
        t[k] /= l;
    return 1;
}

/* Is a-b, with opposite nodes c and d, the diagonal of a strip quad? */
static int fr_is_diagonal(const fr_mesh *m, const fr_quads *r, int32_t a, int32_t b, int32_t c,
                          int32_t d)
{
    int32_t ca = FR_N(m, a)->curve, cb = FR_N(m, b)->curve;
    int32_t cc = FR_N(m, c)->curve, cd = FR_N(m, d)->curve;
    double ta[3], tb[3], u[3], l, ua, ub;
    int k;
    if (ca < 0 || cb < 0 || ca == cb || !((cc == ca && cd == cb) || (cc == cb && cd == ca)) ||
        !fr_quad_tangent(m, r, a, ta) || !fr_quad_tangent(m, r, b, tb) ||
        fabs(ta[0] * tb[0] + ta[1] * tb[1] + ta[2] * tb[2]) < FR_QUAD_COS)
        return 0;
    for (k = 0; k < 3; k++)
        u[k] = FR_N(m, b)->x[k] - FR_N(m, a)->x[k];
    l = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    ua = u[0] * ta[0] + u[1] * ta[1] + u[2] * ta[2];
    ub = u[0] * tb[0] + u[1] * tb[1] + u[2] * tb[2];
    return fabs(ua) >= FR_QUAD_SLANT * l && fabs(ub) >= FR_QUAD_SLANT * l;
}

/* Side k of live triangle t: when it is the second sighting of a strip
 * quad's diagonal, its midpoint node. */
static int fr_quad_side(fr_mesh *m, fr_quads *r, int32_t t, int k)
{
    const int32_t *T = FR_T(m, t);
    int32_t key[2] = {T[k], T[(k + 1) % 3]}, first, c, d, bt, id;
    double x[3], p[3];
    int j;
    GR_TRY(gr_hash_put(m->ctx, &r->side, key, 3 * t + k, &first));
    if (first < 0)
        return GR_OK;
    c = T[(k + 2) % 3];
    d = FR_T(m, first / 3)[(first % 3 + 2) % 3];
    if (!fr_is_diagonal(m, r, key[0], key[1], c, d))
        return GR_OK;
    for (j = 0; j < 3; j++)
        x[j] = 0.5 * (FR_N(m, key[0])->x[j] + FR_N(m, key[1])->x[j]);
    bt = gr_bg_project(m->bg, T[3], x, p);
    if (bt < 0 || fr_dist(x, p) > 0.25 * fr_dist(FR_N(m, key[0])->x, FR_N(m, key[1])->x))
        return GR_OK;
    GR_TRY(gr_front_add_node(m, p, bt, -1, &id));
    return gr_hash_put(m->ctx, &r->mid, key, id, NULL);
}

/* Triangle t with midpoints mid[k] on its sides k -> k+1 (-1 none) as
 * two, three or four triangles. */
static int fr_quad_split(fr_mesh *m, int32_t t, const int32_t *mid)
{
    int32_t n[3], nm = 0, k, id;
    memcpy(n, FR_T(m, t), sizeof n);
    m->patch = FR_T(m, t)[3];
    for (k = 0; k < 3; k++)
        nm += mid[k] >= 0;
    FR_T(m, t)[0] = FR_T(m, t)[1] = FR_T(m, t)[2] = -1;
    if (nm == 3) {
        for (k = 0; k < 3; k++)
            GR_TRY(gr_front_add_tri(m, n[k], mid[k], mid[(k + 2) % 3], &id));
        return gr_front_add_tri(m, mid[0], mid[1], mid[2], &id);
    }
    for (k = 0; k < 3; k++) {
        int32_t a = n[k], b = n[(k + 1) % 3], c = n[(k + 2) % 3];
        if (nm == 1 && mid[k] >= 0) {
            GR_TRY(gr_front_add_tri(m, a, mid[k], c, &id));
            return gr_front_add_tri(m, mid[k], b, c, &id);
        }
        if (nm == 2 && mid[k] < 0) {
            int32_t m1 = mid[(k + 1) % 3], m2 = mid[(k + 2) % 3];
            GR_TRY(gr_front_add_tri(m, a, b, m1, &id));
            GR_TRY(gr_front_add_tri(m, a, m1, m2, &id));
            return gr_front_add_tri(m, m2, m1, c, &id);
        }
    }
    return GR_OK;
}

static int fr_split_quads(fr_mesh *m)
{
    fr_quads r;
    int32_t nt = FR_NT(m), t, nsplit = 0;
    int rc, k;
    r.nb = NULL;
    memset(&r.side, 0, sizeof r.side);
    rc = gr_hash_init(m->ctx, &r.mid, 2, 64);
    if (rc == GR_OK)
        rc = gr_hash_init(m->ctx, &r.side, 2, 3 * (size_t)nt / 2 + 1);
    if (rc == GR_OK)
        rc = fr_quad_neighbours(m, &r);
    for (t = 0; t < nt && rc == GR_OK; t++)
        for (k = 0; k < 3 && rc == GR_OK && FR_T(m, t)[0] >= 0; k++)
            rc = fr_quad_side(m, &r, t, k);
    for (t = 0; t < nt && rc == GR_OK && r.mid.n > 0; t++) {
        int32_t mid[3], any = 0;
        const int32_t *T = FR_T(m, t);
        if (T[0] < 0)
            continue;
        for (k = 0; k < 3; k++) {
            int32_t key[2] = {T[k], T[(k + 1) % 3]};
            mid[k] = gr_hash_get(&r.mid, key);
            any |= mid[k] >= 0;
        }
        if (any) {
            rc = fr_quad_split(m, t, mid);
            nsplit++;
        }
    }
    if (nsplit)
        gr_log(m->ctx, GR_LOG_DEBUG, "surf front: %d strip quads split at their centres (%d "
               "triangles)", (int)r.mid.n, (int)nsplit);
    gr_free(m->ctx, r.nb);
    gr_hash_free(m->ctx, &r.side);
    gr_hash_free(m->ctx, &r.mid);
    return rc;
}

/* ---- driver ---- */

/* Forget what a failed try made in the current patch: its triangles die,
 * the nodes from nn0 on go (only dead triangles and dead links name them). */
static void fr_patch_drop(fr_mesh *m, size_t nn0, int32_t nt0)
{
    int32_t t;
    for (t = nt0; t < FR_NT(m); t++) {
        int32_t *T = FR_T(m, t);
        T[0] = T[1] = T[2] = -1;
    }
    m->node.n = nn0;
}

/* Triangulate the current patch; when its front does not close (the
 * surface turns faster than the size allows: a leading edge of radius
 * far under the size; a part thinner than the size: a tube, a narrow
 * strip), again from its border, the border spacing kept (the front
 * grades from it).  The sizes shrink round the live edges of a front
 * that stalled (ilmatar-wing at 0.02: a loop of 9 edges folded round the
 * leading edge; 36 k triangles after one retry where the whole patch at
 * 0.7 x made 65 k) on the first retry.  After a front that ran over its
 * own mesh (where it went wrong is not known), and from the second retry
 * on, the sizes are 0.7 times the try before's everywhere, without the
 * balls (wbn --full's nacelle walls close at 0.49 x, not with the balls
 * kept: their stalls move round). */
static int fr_one_patch(fr_mesh *m, const fr_curves *cv)
{
    size_t nn0 = m->node.n;
    int32_t nt0 = FR_NT(m), k;
    int rc = GR_OK;
    m->shrink.n = 0;
    for (k = 0, m->hscale = 1.0; k < FR_RETRIES; k++) {
        m->ntri_patch = 0;
        m->area_made = 0;
        rc = fr_oct_reset(m);
        if (rc == GR_OK)
            rc = fr_patch_front(m, cv);
        gr_log(m->ctx, GR_LOG_DEBUG, "surf front: patch %d, %d facets, front of %d edges, "
               "size x %.3g, %d shrink balls", (int)m->patch + 1,
               (int)(m->bg->patch_ptr[m->patch + 1] - m->bg->patch_ptr[m->patch]),
               (int)m->live.n, m->hscale, (int)m->shrink.n);
        if (rc == GR_OK)
            rc = gr_front_advance(m);
        if (rc == GR_EGEOM)
            gr_log(m->ctx, GR_LOG_DEBUG, "surf front: %s", gr_ctx_message(m->ctx));
        if (rc == GR_EGEOM && !m->overlapped && k == 0) {
            int rs = fr_shrink_front(m, k);
            if (rs != GR_OK)
                rc = rs;
        }
        fr_patch_reset(m);
        if (rc != GR_EGEOM || k + 1 == FR_RETRIES || m->ntri_patch > FR_RETRY_TRIS)
            break;
        fr_patch_drop(m, nn0, nt0);
        if (m->overlapped || k > 0) {
            m->hscale *= 0.7;
            m->shrink.n = 0;
        }
    }
    m->hscale = 1.0;
    m->shrink.n = 0;
    return rc;
}

static int fr_run_patches(fr_mesh *m, const gr_ridges *rd)
{
    fr_curves cv;
    size_t nridge = 0;
    int32_t e;
    int rc;
    cv.rd = rd;
    gr_vec_init(&cv.cptr, sizeof(int32_t));
    gr_vec_init(&cv.cnode, sizeof(int32_t));
    gr_vec_init(&cv.borders, sizeof(fr_border));
    for (e = 0; e < m->bg->nedge; e++)
        nridge += m->bg->edge_ridge[e] != 0;
    rc = gr_hash_init(m->ctx, &cv.eh, 2, nridge + 1);
    if (rc != GR_OK)
        return rc;
    rc = fr_curve_nodes(m, rd, &cv.cptr, &cv.cnode);
    if (rc == GR_OK)
        rc = fr_borders(m, &cv);
    for (m->patch = 0; m->patch < m->bg->npatch && rc == GR_OK; m->patch++) {
        if (m->bg->patch_ptr[m->patch + 1] == m->bg->patch_ptr[m->patch])
            continue;
        rc = fr_one_patch(m, &cv);
        gr_progress(m->ctx, "surface front", (double)(m->patch + 1) / m->bg->npatch);
    }
    gr_hash_free(m->ctx, &cv.eh);
    gr_vec_free(m->ctx, &cv.cptr);
    gr_vec_free(m->ctx, &cv.cnode);
    gr_vec_free(m->ctx, &cv.borders);
    return rc;
}

int gr_front_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                 int32_t iterations, gr_mesh *out, int32_t *nleft, gr_xcount *xc)
{
    fr_mesh m;
    int rc;
    xc->n = -1;
    memset(&m, 0, sizeof m);
    m.ctx = ctx;
    m.bg = bg;
    m.sf = sf;
    m.hscale = 1.0;
    *nleft = 0;
    gr_vec_init(&m.node, sizeof(fr_node));
    gr_vec_init(&m.tri, sizeof(int32_t));
    gr_vec_init(&m.edge, sizeof(fr_edge));
    gr_vec_init(&m.live, sizeof(int32_t));
    gr_vec_init(&m.link, sizeof(fr_link));
    gr_vec_init(&m.olink, sizeof(fr_olink));
    gr_vec_init(&m.heap, sizeof(fr_hent));
    gr_vec_init(&m.oct, sizeof(fr_onode));
    gr_vec_init(&m.toct, sizeof(fr_onode));
    gr_vec_init(&m.ridges, sizeof(int32_t));
    gr_vec_init(&m.shrink, sizeof(fr_shrink));
    rc = gr_hash_init(ctx, &m.ridge, 2, 64);
    if (rc == GR_OK)
        rc = fr_run_patches(&m, rd);
    m.toct.n = 0; /* no patch being triangulated */
    if (rc == GR_OK)
        rc = fr_split_quads(&m);
    gr_log(ctx, GR_LOG_DEBUG, "surf front: %d triangles before improvement", (int)FR_NT(&m));
    if (rc == GR_OK)
        rc = fr_polish_output(&m, iterations, out, xc);
    gr_hash_free(ctx, &m.ridge);
    gr_vec_free(ctx, &m.oct);
    gr_vec_free(ctx, &m.toct);
    gr_vec_free(ctx, &m.ridges);
    gr_vec_free(ctx, &m.shrink);
    gr_vec_free(ctx, &m.node);
    gr_vec_free(ctx, &m.tri);
    gr_vec_free(ctx, &m.edge);
    gr_vec_free(ctx, &m.live);
    gr_vec_free(ctx, &m.link);
    gr_vec_free(ctx, &m.olink);
    gr_vec_free(ctx, &m.heap);
    return rc;
}
