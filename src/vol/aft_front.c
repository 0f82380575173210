/* aft_front.c - the advancing front's storage: nodes, faces with a hash by
 * their nodes, a queue (binary heap, smallest face first within each
 * attempt level), tetrahedra with face toggling, and a hierarchical hash
 * grid over the faces for range queries (see aft.h). */
#include "vol/aft.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"

/* ---------------- grid ---------------- */

static size_t aft_cell_hash(int32_t lev, int32_t i, int32_t j, int32_t k)
{
    uint64_t h = 0x9e3779b97f4a7c15u ^ (uint64_t)(uint32_t)lev;
    h = (h ^ (uint64_t)(uint32_t)i) * 0xff51afd7ed558ccdu;
    h = (h ^ (uint64_t)(uint32_t)j) * 0xc4ceb9fe1a85ec53u;
    h = (h ^ (uint64_t)(uint32_t)k) * 0xff51afd7ed558ccdu;
    return (size_t)(h ^ (h >> 29));
}

static gr_aft_cell *aft_cell_slot(gr_aft_cell *cell, size_t cap, int32_t lev, int32_t i,
                                  int32_t j, int32_t k)
{
    size_t s = aft_cell_hash(lev, i, j, k) & (cap - 1);
    for (;;) {
        gr_aft_cell *c = &cell[s];
        if (c->lev < 0 || (c->lev == lev && c->i == i && c->j == j && c->k == k))
            return c;
        s = (s + 1) & (cap - 1);
    }
}

static int aft_grid_grow(gr_aft *a)
{
    gr_aft_grid *g = &a->grid;
    size_t cap = g->cap ? 2 * g->cap : 1024, s;
    gr_aft_cell *nc = (gr_aft_cell *)gr_alloc(a->ctx, cap, sizeof *nc);
    if (!nc)
        return GR_ENOMEM;
    for (s = 0; s < cap; s++)
        nc[s].lev = -1;
    for (s = 0; s < g->cap; s++) {
        gr_aft_cell *c = &g->cell[s];
        if (c->lev >= 0)
            *aft_cell_slot(nc, cap, c->lev, c->i, c->j, c->k) = *c;
    }
    gr_free(a->ctx, g->cell);
    g->cell = nc;
    g->cap = cap;
    return GR_OK;
}

static int32_t aft_icoord(double x, double s)
{
    double q = floor(x / s);
    if (q < -1e9)
        return -1000000000;
    if (q > 1e9)
        return 1000000000;
    return (int32_t)q;
}

static void aft_face_box(const gr_aft *a, const int32_t v[3], double lo[3], double hi[3])
{
    int j, k;
    for (j = 0; j < 3; j++) {
        lo[j] = hi[j] = AFT_X(a, v[0])[j];
        for (k = 1; k < 3; k++) {
            double x = AFT_X(a, v[k])[j];
            if (x < lo[j]) lo[j] = x;
            if (x > hi[j]) hi[j] = x;
        }
    }
}

static int aft_grid_put(gr_aft *a, int32_t f)
{
    gr_aft_grid *g = &a->grid;
    double lo[3], hi[3], e = 0, s;
    int32_t il[3], ih[3], i, j, k, lev = 0;
    aft_face_box(a, AFT_F(a, f)->v, lo, hi);
    for (j = 0; j < 3; j++)
        if (hi[j] - lo[j] > e)
            e = hi[j] - lo[j];
    s = g->s0;
    while (s < e && lev < AFT_NLEV - 1) {
        s *= 2;
        lev++;
    }
    for (j = 0; j < 3; j++) {
        il[j] = aft_icoord(lo[j], s);
        ih[j] = aft_icoord(hi[j], s);
        if (ih[j] > il[j] + 1) /* only at the top level */
            ih[j] = il[j] + 1;
    }
    for (i = il[0]; i <= ih[0]; i++)
        for (j = il[1]; j <= ih[1]; j++)
            for (k = il[2]; k <= ih[2]; k++) {
                gr_aft_cell *c;
                int32_t e2[2];
                if (2 * (g->n + 1) > g->cap)
                    GR_TRY(aft_grid_grow(a));
                c = aft_cell_slot(g->cell, g->cap, lev, i, j, k);
                if (c->lev < 0) {
                    c->lev = lev;
                    c->i = i;
                    c->j = j;
                    c->k = k;
                    c->head = -1;
                    g->n++;
                }
                e2[0] = f;
                e2[1] = c->head;
                c->head = (int32_t)(g->ent.n / 2);
                GR_TRY(gr_vec_append(a->ctx, &g->ent, e2, 2));
            }
    if (g->lev_face[lev].n == 0) {
        memcpy(g->lev_lo[lev], lo, sizeof lo);
        memcpy(g->lev_hi[lev], hi, sizeof hi);
    }
    for (j = 0; j < 3; j++) {
        if (lo[j] < g->lev_lo[lev][j]) g->lev_lo[lev][j] = lo[j];
        if (hi[j] > g->lev_hi[lev][j]) g->lev_hi[lev][j] = hi[j];
    }
    return gr_vec_push_i32(a->ctx, &g->lev_face[lev], f);
}

static int aft_box_meet(const double alo[3], const double ahi[3], const double blo[3],
                        const double bhi[3])
{
    return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] &&
           alo[2] <= bhi[2] && blo[2] <= ahi[2];
}

/* Take face f into the query result if it is live, new and meets the box. */
static int aft_take(gr_aft *a, int32_t f, const double lo[3], const double hi[3])
{
    gr_aft_face *F = AFT_F(a, f);
    double flo[3], fhi[3];
    int k;
    if (F->v[0] < 0 || F->mark == a->stamp)
        return GR_OK;
    F->mark = a->stamp;
    aft_face_box(a, F->v, flo, fhi);
    if (!aft_box_meet(flo, fhi, lo, hi))
        return GR_OK;
    GR_TRY(gr_vec_push_i32(a->ctx, &a->qface, f));
    for (k = 0; k < 3; k++) {
        int32_t *m = &GR_VEC_AT(&a->node_mark, int32_t, F->v[k]);
        if (*m != a->stamp) {
            *m = a->stamp;
            GR_TRY(gr_vec_push_i32(a->ctx, &a->qnode, F->v[k]));
        }
    }
    return GR_OK;
}

static int aft_query_level(gr_aft *a, int lev, const double lo[3], const double hi[3])
{
    gr_aft_grid *g = &a->grid;
    double s = ldexp(g->s0, lev), clo[3], chi[3], ncell = 1;
    int32_t il[3], ih[3], i, j, k;
    size_t n = g->lev_face[lev].n, q;
    if (n == 0 || !aft_box_meet(lo, hi, g->lev_lo[lev], g->lev_hi[lev]))
        return GR_OK;
    for (j = 0; j < 3; j++) {
        clo[j] = lo[j] > g->lev_lo[lev][j] ? lo[j] : g->lev_lo[lev][j];
        chi[j] = hi[j] < g->lev_hi[lev][j] ? hi[j] : g->lev_hi[lev][j];
        il[j] = aft_icoord(clo[j], s);
        ih[j] = aft_icoord(chi[j], s);
        ncell *= (double)(ih[j] - il[j] + 1);
    }
    if (ncell > (double)n || lev == AFT_NLEV - 1) {
        for (q = 0; q < n; q++)
            GR_TRY(aft_take(a, GR_VEC_AT(&g->lev_face[lev], int32_t, q), lo, hi));
        return GR_OK;
    }
    for (i = il[0]; i <= ih[0]; i++)
        for (j = il[1]; j <= ih[1]; j++)
            for (k = il[2]; k <= ih[2]; k++) {
                gr_aft_cell *c = aft_cell_slot(g->cell, g->cap, lev, i, j, k);
                int32_t e;
                if (c->lev < 0)
                    continue;
                for (e = c->head; e >= 0; e = GR_VEC_AT(&g->ent, int32_t, 2 * (size_t)e + 1))
                    GR_TRY(aft_take(a, GR_VEC_AT(&g->ent, int32_t, 2 * (size_t)e), lo, hi));
            }
    return GR_OK;
}

int gr_aft_query(gr_aft *a, const double lo[3], const double hi[3])
{
    int lev;
    a->qface.n = a->qnode.n = 0;
    a->stamp++;
    if (a->stamp == INT32_MAX) { /* restart the stamps */
        size_t i;
        for (i = 0; i < a->face.n; i++)
            AFT_F(a, i)->mark = 0;
        for (i = 0; i < a->node_mark.n; i++)
            GR_VEC_AT(&a->node_mark, int32_t, i) = 0;
        a->stamp = 1;
    }
    for (lev = 0; lev < AFT_NLEV; lev++)
        GR_TRY(aft_query_level(a, lev, lo, hi));
    return GR_OK;
}

/* ---------------- heap ---------------- */

static int aft_heap_less(const gr_aft_heap_item *x, const gr_aft_heap_item *y)
{
    if (x->tries != y->tries)
        return x->tries < y->tries;
    if (x->key != y->key)
        return x->key < y->key;
    return x->face < y->face;
}

int gr_aft_push(gr_aft *a, int32_t f)
{
    gr_aft_face *F = AFT_F(a, f);
    gr_aft_heap_item it, *h;
    size_t i;
    double lo[3], hi[3];
    aft_face_box(a, F->v, lo, hi);
    it.tries = F->tries;
    it.face = f;
    it.gen = ++F->gen;
    it.key = (hi[0] - lo[0]) + (hi[1] - lo[1]) + (hi[2] - lo[2]);
    GR_TRY(gr_vec_push(a->ctx, &a->heap, &it));
    h = (gr_aft_heap_item *)a->heap.data;
    i = a->heap.n - 1;
    while (i > 0 && aft_heap_less(&it, &h[(i - 1) / 2])) {
        h[i] = h[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    h[i] = it;
    return GR_OK;
}

static gr_aft_heap_item aft_heap_take(gr_aft *a)
{
    gr_aft_heap_item *h = (gr_aft_heap_item *)a->heap.data, top = h[0], last;
    size_t n = --a->heap.n, i = 0;
    if (n == 0)
        return top;
    last = h[n];
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= n)
            break;
        if (c + 1 < n && aft_heap_less(&h[c + 1], &h[c]))
            c++;
        if (!aft_heap_less(&h[c], &last))
            break;
        h[i] = h[c];
        i = c;
    }
    h[i] = last;
    return top;
}

int32_t gr_aft_pop(gr_aft *a)
{
    while (a->heap.n > 0) {
        gr_aft_heap_item it = aft_heap_take(a);
        gr_aft_face *F = AFT_F(a, it.face);
        if (F->v[0] >= 0 && F->gen == it.gen)
            return it.face;
    }
    return -1;
}

/* ---------------- nodes, faces, tets ---------------- */

int gr_aft_init(gr_aft *a, gr_ctx *ctx, const double *xyz, int32_t nnode, double s0,
                size_t nface_hint)
{
    int l;
    memset(a, 0, sizeof *a);
    a->ctx = ctx;
    a->nin = nnode;
    gr_vec_init(&a->xyz, sizeof(double));
    gr_vec_init(&a->face, sizeof(gr_aft_face));
    gr_vec_init(&a->tet, sizeof(int32_t));
    gr_vec_init(&a->heap, sizeof(gr_aft_heap_item));
    gr_vec_init(&a->stuck, sizeof(int32_t));
    gr_vec_init(&a->node_mark, sizeof(int32_t));
    gr_vec_init(&a->qface, sizeof(int32_t));
    gr_vec_init(&a->qnode, sizeof(int32_t));
    gr_vec_init(&a->grid.ent, sizeof(int32_t));
    for (l = 0; l < AFT_NLEV; l++)
        gr_vec_init(&a->grid.lev_face[l], sizeof(int32_t));
    a->grid.s0 = s0;
    a->stamp = 1;
    GR_TRY(gr_vec_append(ctx, &a->xyz, xyz, 3 * (size_t)nnode));
    GR_TRY(gr_vec_resize(ctx, &a->node_mark, (size_t)nnode));
    memset(a->node_mark.data, 0, (size_t)nnode * sizeof(int32_t));
    GR_TRY(gr_hash_init(ctx, &a->fhash, 3, 4 * nface_hint));
    return aft_grid_grow(a);
}

void gr_aft_free(gr_aft *a)
{
    gr_ctx *ctx = a->ctx;
    int l;
    gr_vec_free(ctx, &a->xyz);
    gr_vec_free(ctx, &a->face);
    gr_vec_free(ctx, &a->tet);
    gr_vec_free(ctx, &a->heap);
    gr_vec_free(ctx, &a->stuck);
    gr_vec_free(ctx, &a->node_mark);
    gr_vec_free(ctx, &a->qface);
    gr_vec_free(ctx, &a->qnode);
    gr_vec_free(ctx, &a->grid.ent);
    for (l = 0; l < AFT_NLEV; l++)
        gr_vec_free(ctx, &a->grid.lev_face[l]);
    gr_free(ctx, a->grid.cell);
    gr_hash_free(ctx, &a->fhash);
}

int gr_aft_add_node(gr_aft *a, const double p[3], int32_t *id)
{
    int32_t zero = 0;
    if (a->xyz.n / 3 >= (size_t)INT32_MAX - 1)
        return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: more than 2^31 nodes");
    *id = (int32_t)(a->xyz.n / 3);
    GR_TRY(gr_vec_append(a->ctx, &a->xyz, p, 3));
    return gr_vec_push(a->ctx, &a->node_mark, &zero);
}

int32_t gr_aft_find(const gr_aft *a, const int32_t v[3])
{
    return gr_hash_get(&a->fhash, v);
}

int gr_aft_add_face(gr_aft *a, const int32_t v[3], int32_t *id)
{
    gr_aft_face F;
    int32_t f, old;
    if (a->face.n >= (size_t)INT32_MAX - 1)
        return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: more than 2^31 faces");
    f = (int32_t)a->face.n;
    memcpy(F.v, v, sizeof F.v);
    F.tries = 0;
    F.gen = 0;
    F.mark = 0;
    GR_TRY(gr_vec_push(a->ctx, &a->face, &F));
    GR_TRY(gr_hash_put(a->ctx, &a->fhash, v, f, &old));
    if (old != -1 || gr_hash_get(&a->fhash, v) != f)
        GR_TRY(gr_hash_set(&a->fhash, v, f));
    a->nalive++;
    GR_TRY(aft_grid_put(a, f));
    if (id)
        *id = f;
    return gr_aft_push(a, f);
}

void gr_aft_kill_face(gr_aft *a, int32_t f)
{
    gr_aft_face *F = AFT_F(a, f);
    if (F->v[0] < 0)
        return;
    gr_hash_set(&a->fhash, F->v, -1);
    F->v[0] = -1 - F->v[0]; /* keeps the node recoverable for messages */
    a->nalive--;
}

/* Outward faces of a tetrahedron (measure.h): opposite node 0, 1, 2, 3. */
static const int aft_tet_face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

int gr_aft_add_tet(gr_aft *a, const int32_t t[4])
{
    int i;
    for (i = 0; i < 4; i++) {
        int32_t v[3], f;
        v[0] = t[aft_tet_face[i][0]];
        v[1] = t[aft_tet_face[i][1]];
        v[2] = t[aft_tet_face[i][2]];
        f = gr_aft_find(a, v);
        if (f >= 0)
            gr_aft_kill_face(a, f);
        else
            GR_TRY(gr_aft_add_face(a, v, NULL));
    }
    return gr_vec_append(a->ctx, &a->tet, t, 4);
}

int gr_aft_remove_tet(gr_aft *a, int32_t id)
{
    int32_t *t = AFT_T(a, id), tt[4];
    int i;
    memcpy(tt, t, sizeof tt);
    if (tt[0] < 0)
        return GR_OK;
    t[0] = -1;
    for (i = 0; i < 4; i++) {
        int32_t v[3], f;
        v[0] = tt[aft_tet_face[i][0]];
        v[1] = tt[aft_tet_face[i][2]];
        v[2] = tt[aft_tet_face[i][1]];
        f = gr_aft_find(a, v);
        if (f >= 0)
            gr_aft_kill_face(a, f);
        else
            GR_TRY(gr_aft_add_face(a, v, NULL));
    }
    return GR_OK;
}
