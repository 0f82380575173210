/* aft_front.c - the advancing front's storage: nodes, faces with a hash by
 * their nodes, a queue (buckets by size class, smallest face first within each
 * attempt level), tetrahedra with face toggling, and a loose octree over
 * the faces for range queries (see aft.h). */
#include "vol/aft.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"

/* ---------------- loose octree ---------------- */

/* The line `ahead` bytes past the end of v fetched for writing when it is
 * allocated: the arrays that only grow (faces, tets, nodes) are appended
 * one element every few microseconds, too seldom for the hardware to
 * stream them, and each append waited on a fresh line. */
static void aft_append_ahead(const gr_vec *v, size_t ahead)
{
    size_t off = v->n * v->esz + ahead;
    if (off < v->cap * v->esz)
        AFT_PREFETCH_W((const char *)v->data + off);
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

/* the group of cell i and its lane */
#define AFT_G(a, i) (&GR_VEC_AT(&(a)->tree.group, gr_aft_group, (size_t)(i) >> 3))
#define AFT_L(i) ((i) & 7)

static void aft_cell_clear(gr_aft_group *G, int k, int32_t parent)
{
    int j;
    for (j = 0; j < 3; j++) {
        G->lo[j][k] = HUGE_VALF;
        G->hi[j][k] = -HUGE_VALF;
    }
    G->live[k] = 0;
    G->n[k] = 0;
    G->kids[k] = -1;
    G->first[k] = -1;
    G->parent[k] = parent;
    G->capk[k] = -1;
}

/* 8 empty children of cell parent at *id .. *id + 7 (a freed group when
 * there is one). */
static int aft_new_kids(gr_aft *a, int32_t parent, int32_t *id)
{
    gr_aft_group *G;
    int k;
    if (a->tree.freekids >= 0) {
        *id = a->tree.freekids;
        a->tree.freekids = AFT_G(a, *id)->kids[0];
    } else {
        if (a->tree.group.n >= (size_t)INT32_MAX / 8 - 1)
            return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: front search over 2^31 cells");
        *id = (int32_t)(8 * a->tree.group.n);
        GR_TRY(gr_vec_resize(a->ctx, &a->tree.group, a->tree.group.n + 1));
    }
    G = AFT_G(a, *id);
    for (k = 0; k < 8; k++)
        aft_cell_clear(G, k, parent);
    return GR_OK;
}
#define AFT_E(a, i) (&GR_VEC_AT(&(a)->tree.ent, gr_aft_ent, (size_t)(i)))

/* A block of 2^k entries in the pool (reused from the free list of its
 * size when there is one; a free block links on through its first f). */
static int aft_block_get(gr_aft *a, int k, int32_t *first)
{
    gr_aft_tree *T = &a->tree;
    size_t n = (size_t)1 << k;
    if (T->freeblk[k] >= 0) {
        *first = T->freeblk[k];
        T->freeblk[k] = AFT_E(a, *first)->f;
        return GR_OK;
    }
    if (T->ent.n + n >= (size_t)INT32_MAX)
        return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: front search pool over 2^31 entries");
    *first = (int32_t)T->ent.n;
    return gr_vec_resize(a->ctx, &T->ent, T->ent.n + n);
}

static void aft_block_put(gr_aft *a, int32_t first, int k)
{
    AFT_E(a, first)->f = a->tree.freeblk[k];
    a->tree.freeblk[k] = first;
}

/* Append entry e to the cell's block, doubling it when full. */
static int aft_cell_append(gr_aft *a, int32_t cell, const gr_aft_ent *e)
{
    gr_aft_group *G = AFT_G(a, cell);
    int c = AFT_L(cell);
    int32_t slot;
    if (G->capk[c] < 0 || G->n[c] == (int32_t)1 << G->capk[c]) {
        int k = G->capk[c] < 0 ? 2 : G->capk[c] + 1;
        int32_t first = -1;
        if (k > 30)
            return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: front search cell too full");
        GR_TRY(aft_block_get(a, k, &first));
        if (G->n[c] > 0)
            memcpy(AFT_E(a, first), AFT_E(a, G->first[c]), (size_t)G->n[c] * sizeof(gr_aft_ent));
        if (G->capk[c] >= 0)
            aft_block_put(a, G->first[c], G->capk[c]);
        G->first[c] = first;
        G->capk[c] = k;
    }
    slot = G->n[c]++;
    *AFT_E(a, G->first[c] + slot) = *e;
    GR_VEC_AT(&a->tree.face_at, int32_t, 2 * (size_t)e->f) = cell;
    GR_VEC_AT(&a->tree.face_at, int32_t, 2 * (size_t)e->f + 1) = slot;
    return GR_OK;
}

/* Face f, of box [lo, hi] (flo, fhi: that box in float, rounded
 * outwards), into its cell. */
static int aft_tree_put(gr_aft *a, int32_t f, const double lo[3], const double hi[3],
                        const float flo[3], const float fhi[3])
{
    gr_aft_tree *T = &a->tree;
    gr_aft_ent e;
    double c[3], r = 0, clo[3], s = T->size;
    int32_t cell = 0, depth = 0, zero = -1;
    int j, grow;
    for (j = 0; j < 3; j++) {
        c[j] = 0.5 * (lo[j] + hi[j]);
        if (0.5 * (hi[j] - lo[j]) > r)
            r = 0.5 * (hi[j] - lo[j]);
        clo[j] = T->lo[j];
    }
    /* cells at least 4 half extents wide: fewer, fuller cells to visit */
    while (depth < AFT_MAXDEPTH && 0.25 * s >= r) {
        int oct = 0;
        int32_t ch;
        s *= 0.5;
        for (j = 0; j < 3; j++)
            if (c[j] >= clo[j] + s) {
                oct |= 1 << j;
                clo[j] += s;
            }
        ch = AFT_G(a, cell)->kids[AFT_L(cell)];
        if (ch < 0) {
            GR_TRY(aft_new_kids(a, cell, &ch));
            AFT_G(a, cell)->kids[AFT_L(cell)] = ch;
        }
        cell = ch + oct;
        depth++;
    }
    aft_append_ahead(&T->face_at, 256);
    if (T->face_at.n <= 2 * (size_t)f) {
        size_t i, n0 = T->face_at.n;
        GR_TRY(gr_vec_resize(a->ctx, &T->face_at, 2 * (size_t)f + 2));
        for (i = n0; i < 2 * (size_t)f + 2; i++)
            GR_VEC_AT(&T->face_at, int32_t, i) = zero;
    }
    aft_box8_ent(e.b, flo, fhi);
    memcpy(e.v, AFT_F(a, f)->v, sizeof e.v);
    e.f = f;
    GR_TRY(aft_cell_append(a, cell, &e));
    for (grow = 1; cell > 0; cell = AFT_G(a, cell)->parent[AFT_L(cell)]) {
        gr_aft_group *G = AFT_G(a, cell);
        int k = AFT_L(cell);
        G->live[k]++;
        if (grow) { /* the box of every face put below; once one holds e, */
            grow = 0; /* so do its ancestors' */
            for (j = 0; j < 3; j++) {
                if (flo[j] < G->lo[j][k]) {
                    G->lo[j][k] = flo[j];
                    grow = 1;
                }
                if (fhi[j] > G->hi[j][k]) {
                    G->hi[j][k] = fhi[j];
                    grow = 1;
                }
            }
        }
    }
    AFT_G(a, 0)->live[0]++;
    return GR_OK;
}

/* Face f leaves its cell (the last entry takes its slot). */
static void aft_tree_kill(gr_aft *a, int32_t f)
{
    int32_t cell = GR_VEC_AT(&a->tree.face_at, int32_t, 2 * (size_t)f);
    int32_t slot = GR_VEC_AT(&a->tree.face_at, int32_t, 2 * (size_t)f + 1);
    gr_aft_group *G = AFT_G(a, cell);
    int c = AFT_L(cell);
    int32_t last = --G->n[c];
    if (slot != last) {
        gr_aft_ent *e = AFT_E(a, G->first[c] + slot);
        *e = *AFT_E(a, G->first[c] + last);
        GR_VEC_AT(&a->tree.face_at, int32_t, 2 * (size_t)e->f + 1) = slot;
    }
    if (G->n[c] == 0) { /* the block goes back to the pool */
        aft_block_put(a, G->first[c], G->capk[c]);
        G->first[c] = -1;
        G->capk[c] = -1;
    }
    for (; cell > 0; cell = AFT_G(a, cell)->parent[AFT_L(cell)])
        AFT_G(a, cell)->live[AFT_L(cell)]--;
    AFT_G(a, 0)->live[0]--;
}

/* The query box [lo, hi] (float, rounded outwards), built once per query:
 * as it is and in the entries' 8-lane form (aft.h). */
typedef struct aft_qbox {
    float lo[3], hi[3];
    float q[8];
} aft_qbox;

static void aft_qbox_make(aft_qbox *Q, const float lo[3], const float hi[3])
{
    int j;
    for (j = 0; j < 3; j++) {
        Q->lo[j] = lo[j];
        Q->hi[j] = hi[j];
    }
    aft_box8_query(Q->q, lo, hi);
}

/* The entries of a cell whose boxes meet Q; their nodes' records
 * are fetched ahead for aft_query_nodes (they are far apart in memory). */
static int aft_query_cell(gr_aft *a, int32_t first, int32_t n, const aft_qbox *Q)
{
    const gr_aft_ent *e = AFT_E(a, first), *end = e + n;
    gr_aft_ent *out;
    size_t nf = a->qface.n;
    if (nf + (size_t)n > a->qface.cap)
        GR_TRY(gr_vec_reserve(a->ctx, &a->qface, 2 * (nf + (size_t)n)));
    out = (gr_aft_ent *)a->qface.data;
    /* written always, kept when it meets the box: no branch to mispredict
     * (about half the entries scanned are kept) */
    for (; e < end; e++) {
        int keep = !aft_box8_apart(e->b, Q->q);
        out[nf] = *e;
        nf += keep;
    }
    a->qface.n = nf;
    return GR_OK;
}

#define AFT_NODE_AHEAD 8

/* The nodes of the queried faces, each once, in the order of the faces. */
static int aft_query_nodes(gr_aft *a)
{
    gr_aft_node *node = (gr_aft_node *)a->node.data;
    const gr_aft_ent *out;
    int32_t *qn, stamp = a->stamp;
    size_t nn = 0, i;
    if (3 * a->qface.n > a->qnode.cap)
        GR_TRY(gr_vec_reserve(a->ctx, &a->qnode, 6 * a->qface.n));
    out = (const gr_aft_ent *)a->qface.data;
    qn = (int32_t *)a->qnode.data;
    for (i = 0; i < a->qface.n && i < AFT_NODE_AHEAD; i++) {
        AFT_PREFETCH(&node[out[i].v[0]]);
        AFT_PREFETCH(&node[out[i].v[1]]);
        AFT_PREFETCH(&node[out[i].v[2]]);
    }
    for (i = 0; i < a->qface.n; i++) { /* unrolled: the loop cost as much as the marks */
        int32_t v0 = out[i].v[0], v1 = out[i].v[1], v2 = out[i].v[2];
        if (i + AFT_NODE_AHEAD < a->qface.n) {
            const int32_t *w = out[i + AFT_NODE_AHEAD].v;
            AFT_PREFETCH(&node[w[0]]);
            AFT_PREFETCH(&node[w[1]]);
            AFT_PREFETCH(&node[w[2]]);
        }
        qn[nn] = v0;
        nn += node[v0].mark != stamp;
        node[v0].mark = stamp;
        qn[nn] = v1;
        nn += node[v1].mark != stamp;
        node[v1].mark = stamp;
        qn[nn] = v2;
        nn += node[v2].mark != stamp;
        node[v2].mark = stamp;
    }
    a->qnode.n = nn;
    return GR_OK;
}

/* The children of cell c and every group below them go back to the free
 * list (they hold no live face). */
static void aft_free_kids(gr_aft *a, int32_t c)
{
    int32_t g = AFT_G(a, c)->kids[AFT_L(c)], k;
    if (g < 0)
        return;
    for (k = 0; k < 8; k++)
        aft_free_kids(a, g + k);
    AFT_G(a, g)->kids[0] = a->tree.freekids;
    a->tree.freekids = g;
    AFT_G(a, c)->kids[AFT_L(c)] = -1;
}

/* Bit k: child k of group G holds live faces and its box meets Q.  The
 * lanes are computed side by side into masks (bit k of a lane's weight
 * or 0), one loop the compiler turns into vector compares, then or-ed
 * together: a shift by k in the loop kept it scalar (3 times the work). */
static unsigned aft_group_hits(const gr_aft_group *G, const aft_qbox *Q)
{
    static const int32_t weight[8] = {1, 2, 4, 8, 16, 32, 64, 128};
    const float l0 = Q->lo[0], l1 = Q->lo[1], l2 = Q->lo[2];
    const float h0 = Q->hi[0], h1 = Q->hi[1], h2 = Q->hi[2];
    int32_t m[8];
    int k;
    for (k = 0; k < 8; k++)
        m[k] = weight[k] & -((G->live[k] > 0) & (G->lo[0][k] <= h0) & (G->hi[0][k] >= l0) &
                             (G->lo[1][k] <= h1) & (G->hi[1][k] >= l1) &
                             (G->lo[2][k] <= h2) & (G->hi[2][k] >= l2));
    return (unsigned)((m[0] | m[1] | m[2] | m[3]) | (m[4] | m[5] | m[6] | m[7]));
}

/* Depth-first over the cells whose face box meets [lo, hi].  A cell put on
 * the stack has its entries and its children's group fetched ahead (they
 * lie far apart in memory: the query waited on them); its own record is
 * in the group just tested. */
static int aft_query_tree(gr_aft *a, const float lo[3], const float hi[3])
{
    int32_t stack[8 * AFT_MAXDEPTH + 8], top = 0;
    aft_qbox Q;
    aft_qbox_make(&Q, lo, hi);
    stack[top++] = 0;
    while (top > 0) {
        int32_t id = stack[--top];
        const gr_aft_group *P = AFT_G(a, id), *G;
        int c = AFT_L(id);
        int32_t g = P->kids[c], n = P->n[c];
        unsigned hit;
        if (n > 0)
            GR_TRY(aft_query_cell(a, P->first[c], n, &Q));
        if (g < 0)
            continue;
        if (P->live[c] == n) {
            /* the front has left the children: they go (a new face there
             * gets new ones) */
            aft_free_kids(a, id);
            continue;
        }
        G = AFT_G(a, g);
        for (hit = aft_group_hits(G, &Q); hit != 0; hit &= hit - 1) {
            int k = AFT_LOW_BIT(hit);
            if (G->n[k] > 0) { /* its first two lines */
                const char *pe = (const char *)AFT_E(a, G->first[k]);
                AFT_PREFETCH(pe);
                AFT_PREFETCH(pe + 64);
            }
            if (G->kids[k] >= 0) { /* the 5 lines a query reads of 6 */
                const char *pg = (const char *)AFT_G(a, G->kids[k]);
                AFT_PREFETCH(pg);
                AFT_PREFETCH(pg + 64);
                AFT_PREFETCH(pg + 128);
                AFT_PREFETCH(pg + 192);
                AFT_PREFETCH(pg + 256);
            }
            stack[top++] = g + k;
        }
    }
    return GR_OK;
}

/* Float rounding moves a value by at most 2^-24 of it (6e-8): widening by
 * 2.4e-7 of it (plus a floor for tiny values) before rounding stays
 * outside without nextafterf. */
#define AFT_FWIDE 2.4e-7
#define AFT_FBIG 1e37

void gr_aft_fbox(const double lo[3], const double hi[3], float flo[3], float fhi[3])
{
    int j;
    for (j = 0; j < 3; j++) {
        double l = lo[j] - (fabs(lo[j]) * AFT_FWIDE + 1e-36);
        double h = hi[j] + (fabs(hi[j]) * AFT_FWIDE + 1e-36);
        flo[j] = l > -AFT_FBIG ? (float)l : -HUGE_VALF;
        fhi[j] = h < AFT_FBIG ? (float)h : HUGE_VALF;
    }
}

int gr_aft_query(gr_aft *a, const double lo[3], const double hi[3])
{
    float flo[3], fhi[3];
    a->qface.n = a->qnode.n = 0;
    a->stamp++;
    if (a->stamp == INT32_MAX) { /* restart the stamps */
        size_t i;
        for (i = 0; i < a->node.n; i++)
            AFT_N(a, i)->mark = 0;
        a->stamp = 1;
    }
    if (AFT_G(a, 0)->live[0] <= 0)
        return GR_OK;
    gr_aft_fbox(lo, hi, flo, fhi);
    GR_TRY(aft_query_tree(a, flo, fhi));
    return aft_query_nodes(a);
}

/* ---------------- queue ---------------- */

/* Faces are taken smallest first by size classes of 2^(1/AFT_KEY_STEPS),
 * newest first within a class, so that the front advances where it just
 * did (its nodes and faces still in cache) instead of jumping across the
 * domain.  Buckets per class: O(1) per push and pop (a binary heap of every
 * queued face missed the cache at each of its levels). */
#define AFT_KEY_STEPS 8
#define AFT_KEY_SPAN 64 /* buckets added at a time */

static int32_t aft_box_key(const double lo[3], const double hi[3])
{
    return (int32_t)floor(AFT_KEY_STEPS * log2((hi[0] - lo[0]) + (hi[1] - lo[1]) +
                                               (hi[2] - lo[2]) + 1e-300));
}

/* Buckets of level Q for keys base .. base + n - 1 hold key. */
static int aft_queue_cover(gr_aft *a, gr_aft_queue *Q, int32_t key)
{
    size_t i, old = Q->bucket.n;
    if (old == 0) {
        Q->base = key - AFT_KEY_SPAN / 2;
        Q->lowest = (size_t)AFT_KEY_SPAN;
    }
    if (key < Q->base) { /* new buckets in front */
        size_t add = (size_t)(Q->base - key) + AFT_KEY_SPAN;
        GR_TRY(gr_vec_resize(a->ctx, &Q->bucket, old + add));
        memmove(&GR_VEC_AT(&Q->bucket, gr_vec, add), Q->bucket.data, old * sizeof(gr_vec));
        for (i = 0; i < add; i++)
            gr_vec_init(&GR_VEC_AT(&Q->bucket, gr_vec, i), sizeof(gr_aft_qitem));
        Q->base -= (int32_t)add;
        Q->lowest += add;
        old += add;
    }
    if ((size_t)(key - Q->base) >= old) {
        size_t n = (size_t)(key - Q->base) + AFT_KEY_SPAN;
        GR_TRY(gr_vec_resize(a->ctx, &Q->bucket, n));
        for (i = old; i < n; i++)
            gr_vec_init(&GR_VEC_AT(&Q->bucket, gr_vec, i), sizeof(gr_aft_qitem));
    }
    return GR_OK;
}

/* Heap order: smaller key first, then larger face id. */
static int aft_h_before(const gr_aft_hitem *x, const gr_aft_hitem *y)
{
    return x->key < y->key || (x->key == y->key && x->face > y->face);
}

static int aft_heap_push(gr_aft *a, gr_vec *H, const gr_aft_hitem *it)
{
    gr_aft_hitem *h;
    size_t i;
    GR_TRY(gr_vec_push(a->ctx, H, it));
    h = (gr_aft_hitem *)H->data;
    for (i = H->n - 1; i > 0 && aft_h_before(it, &h[(i - 1) / 2]); i = (i - 1) / 2)
        h[i] = h[(i - 1) / 2];
    h[i] = *it;
    return GR_OK;
}

static gr_aft_hitem aft_heap_pop(gr_vec *H)
{
    gr_aft_hitem *h = (gr_aft_hitem *)H->data, top = h[0], x = h[--H->n];
    size_t i = 0, n = H->n;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= n)
            break;
        if (c + 1 < n && aft_h_before(&h[c + 1], &h[c]))
            c++;
        if (!aft_h_before(&h[c], &x))
            break;
        h[i] = h[c];
        i = c;
    }
    if (n > 0)
        h[i] = x;
    return top;
}

int gr_aft_push(gr_aft *a, int32_t f)
{
    gr_aft_face *F = AFT_F(a, f);
    gr_aft_queue *Q = &a->queue[F->tries < AFT_MAXTRIES ? F->tries : AFT_MAXTRIES - 1];
    gr_aft_qitem it;
    int32_t key = F->key;
    size_t k;
    gr_vec *B;
    it.face = f;
    it.gen = ++F->gen;
    GR_TRY(aft_queue_cover(a, Q, key));
    k = (size_t)(key - Q->base);
    B = &GR_VEC_AT(&Q->bucket, gr_vec, k);
    if (B->n > 0 && GR_VEC_AT(B, gr_aft_qitem, B->n - 1).face > f) {
        /* an older face queued again */
        gr_aft_hitem h;
        h.key = key;
        h.face = f;
        h.gen = it.gen;
        GR_TRY(aft_heap_push(a, &Q->heap, &h));
    } else {
        GR_TRY(gr_vec_push(a->ctx, B, &it));
        if (k < Q->lowest)
            Q->lowest = k;
    }
    Q->n++;
    return GR_OK;
}

/* The next item of level Q (Q->n > 0): the bucket's or the heap's. */
static gr_aft_qitem aft_queue_take(gr_aft_queue *Q)
{
    gr_vec *B = NULL;
    gr_aft_qitem it;
    while (Q->lowest < Q->bucket.n) {
        B = &GR_VEC_AT(&Q->bucket, gr_vec, Q->lowest);
        if (B->n > 0)
            break;
        B = NULL;
        Q->lowest++;
    }
    if (Q->heap.n > 0) {
        const gr_aft_hitem *h = (const gr_aft_hitem *)Q->heap.data;
        int32_t bkey = Q->base + (int32_t)Q->lowest;
        if (!B || h->key < bkey ||
            (h->key == bkey && h->face > GR_VEC_AT(B, gr_aft_qitem, B->n - 1).face)) {
            gr_aft_hitem x = aft_heap_pop(&Q->heap);
            it.face = x.face;
            it.gen = x.gen;
            return it;
        }
    }
    return GR_VEC_AT(B, gr_aft_qitem, --B->n);
}

int32_t gr_aft_pop(gr_aft *a)
{
    int l;
    for (l = 0; l < AFT_MAXTRIES; l++) {
        gr_aft_queue *Q = &a->queue[l];
        while (Q->n > 0) {
            gr_aft_qitem it = aft_queue_take(Q);
            gr_aft_face *F;
            Q->n--;
            F = AFT_F(a, it.face);
            if (F->v[0] >= 0 && F->gen == it.gen)
                return it.face;
        }
    }
    return -1;
}

static void aft_queue_free(gr_aft *a)
{
    int l;
    for (l = 0; l < AFT_MAXTRIES; l++) {
        gr_aft_queue *Q = &a->queue[l];
        size_t i;
        for (i = 0; i < Q->bucket.n; i++)
            gr_vec_free(a->ctx, &GR_VEC_AT(&Q->bucket, gr_vec, i));
        gr_vec_free(a->ctx, &Q->heap);
        gr_vec_free(a->ctx, &Q->bucket);
    }
}

/* ---------------- face hash (live faces only) ---------------- */

static void aft_sort3(const int32_t v[3], int32_t k[3])
{
    int32_t x = v[0], y = v[1], z = v[2], t;
    if (x > y) { t = x; x = y; y = t; }
    if (y > z) { t = y; y = z; z = t; }
    if (x > y) { t = x; x = y; y = t; }
    k[0] = x;
    k[1] = y;
    k[2] = z;
}

static size_t aft_fh_hash(const int32_t k[3])
{
    uint64_t h = (uint64_t)(uint32_t)k[0] * 0x9e3779b97f4a7c15u;
    h ^= (uint64_t)(uint32_t)k[1] * 0xc2b2ae3d27d4eb4fu;
    h ^= (uint64_t)(uint32_t)k[2] * 0x165667b19e3779f9u;
    return (size_t)(h ^ (h >> 29));
}

/* The slot of key k, or the empty slot where it would go. */
static size_t aft_fh_slot(const gr_aft *a, const int32_t k[3])
{
    size_t mask = a->fcap - 1, s = aft_fh_hash(k) & mask;
    for (;;) {
        const gr_aft_slot *e = &a->fslot[s];
        if (e->k[0] < 0 || (e->k[0] == k[0] && e->k[1] == k[1] && e->k[2] == k[2]))
            return s;
        s = (s + 1) & mask;
    }
}

static int aft_fh_alloc(gr_aft *a, size_t cap)
{
    size_t i;
    a->fslot = (gr_aft_slot *)gr_alloc(a->ctx, cap, sizeof(gr_aft_slot));
    if (!a->fslot)
        return GR_ENOMEM;
    for (i = 0; i < cap; i++)
        a->fslot[i].k[0] = -1;
    a->fcap = cap;
    return GR_OK;
}

static int aft_fh_grow(gr_aft *a)
{
    gr_aft_slot *old = a->fslot;
    size_t ocap = a->fcap, i;
    GR_TRY(aft_fh_alloc(a, 2 * ocap));
    for (i = 0; i < ocap; i++)
        if (old[i].k[0] >= 0)
            a->fslot[aft_fh_slot(a, old[i].k)] = old[i];
    gr_free(a->ctx, old);
    return GR_OK;
}

static int aft_fh_put(gr_aft *a, const int32_t v[3], int32_t f)
{
    int32_t k[3];
    size_t s;
    if (4 * (a->fn + 1) > 3 * a->fcap) /* at most 3/4 full */
        GR_TRY(aft_fh_grow(a));
    aft_sort3(v, k);
    s = aft_fh_slot(a, k);
    if (a->fslot[s].k[0] < 0)
        a->fn++;
    memcpy(a->fslot[s].k, k, sizeof k);
    a->fslot[s].f = f;
    return GR_OK;
}

/* Remove key v; the entries after it in its run move back (Knuth 6.4,
 * algorithm R) so that no probe sequence breaks. */
static void aft_fh_del_slot(gr_aft *a, size_t i)
{
    size_t mask = a->fcap - 1, j;
    if (a->fslot[i].k[0] < 0)
        return;
    a->fn--;
    for (j = i;;) {
        size_t h;
        a->fslot[i].k[0] = -1;
        do {
            j = (j + 1) & mask;
            if (a->fslot[j].k[0] < 0)
                return;
            h = aft_fh_hash(a->fslot[j].k) & mask;
        } while (i <= j ? (i < h && h <= j) : (i < h || h <= j));
        a->fslot[i] = a->fslot[j];
        i = j;
    }
}

static void aft_fh_del(gr_aft *a, const int32_t v[3])
{
    int32_t k[3];
    aft_sort3(v, k);
    aft_fh_del_slot(a, aft_fh_slot(a, k));
}

/* ---------------- nodes, faces, tets ---------------- */

int gr_aft_init(gr_aft *a, gr_ctx *ctx, const double *xyz, int32_t nnode, const double lo[3],
                double size, size_t nface_hint)
{
    memset(a, 0, sizeof *a);
    a->ctx = ctx;
    a->nin = nnode;
    gr_vec_init(&a->node, sizeof(gr_aft_node));
    gr_vec_init(&a->face, sizeof(gr_aft_face));
    gr_vec_init(&a->tet, sizeof(int32_t));
    {
        int l;
        for (l = 0; l < AFT_MAXTRIES; l++) {
            gr_vec_init(&a->queue[l].bucket, sizeof(gr_vec));
            gr_vec_init(&a->queue[l].heap, sizeof(gr_aft_hitem));
        }
    }
    gr_vec_init(&a->stuck, sizeof(int32_t));
    gr_vec_init(&a->node_h, sizeof(double));
    gr_vec_init(&a->qface, sizeof(gr_aft_ent));
    gr_vec_init(&a->qnode, sizeof(int32_t));
    gr_vec_init(&a->tree.group, sizeof(gr_aft_group));
    gr_vec_init(&a->tree.face_at, sizeof(int32_t));
    gr_vec_init(&a->tree.ent, sizeof(gr_aft_ent));
    {
        int k;
        for (k = 0; k < 32; k++)
            a->tree.freeblk[k] = -1;
    }
    memcpy(a->tree.lo, lo, sizeof a->tree.lo);
    a->tree.size = size;
    a->tree.freekids = -1;
    a->stamp = 1;
    a->last_clash.f = -1;
    GR_TRY(gr_vec_resize(ctx, &a->node, (size_t)nnode));
    GR_TRY(gr_vec_resize(ctx, &a->node_h, (size_t)nnode));
    {
        int32_t i;
        for (i = 0; i < nnode; i++) {
            gr_aft_node *N = AFT_N(a, i);
            memcpy(N->x, xyz + 3 * (size_t)i, sizeof N->x);
            N->mark = 0;
            N->code = 0;
            GR_VEC_AT(&a->node_h, double, i) = -1;
        }
    }
    {
        size_t cap = 1024;
        while (cap < 2 * nface_hint && cap < ((size_t)1 << 40))
            cap *= 2;
        GR_TRY(aft_fh_alloc(a, cap));
    }
    GR_TRY(gr_vec_resize(ctx, &a->tree.group, 1));
    {
        int k;
        for (k = 0; k < 8; k++)
            aft_cell_clear(AFT_G(a, 0), k, -1);
    }
    return GR_OK;
}

void gr_aft_free(gr_aft *a)
{
    gr_ctx *ctx = a->ctx;
    gr_vec_free(ctx, &a->node);
    gr_vec_free(ctx, &a->face);
    gr_vec_free(ctx, &a->tet);
    aft_queue_free(a);
    gr_vec_free(ctx, &a->stuck);
    gr_vec_free(ctx, &a->node_h);
    gr_vec_free(ctx, &a->qface);
    gr_vec_free(ctx, &a->qnode);
    gr_vec_free(ctx, &a->tree.group);
    gr_vec_free(ctx, &a->tree.face_at);
    gr_vec_free(ctx, &a->tree.ent);
    gr_free(ctx, a->fslot);
    a->fslot = NULL;
    gr_free(ctx, a->pt_start);
    gr_free(ctx, a->pt_tet);
    a->pt_start = NULL;
    a->pt_tet = NULL;
}

int gr_aft_add_node(gr_aft *a, const double p[3], int32_t *id)
{
    gr_aft_node N;
    if (a->node.n >= (size_t)INT32_MAX - 1)
        return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: more than 2^31 nodes");
    *id = (int32_t)a->node.n;
    memcpy(N.x, p, sizeof N.x);
    N.mark = 0;
    N.code = 0;
    if (a->node_h.n <= (size_t)*id) { /* ids of nodes taken back are given again */
        double none = -1;
        GR_TRY(gr_vec_push(a->ctx, &a->node_h, &none));
    }
    GR_VEC_AT(&a->node_h, double, *id) = -1;
    aft_append_ahead(&a->node, 256);
    aft_append_ahead(&a->node_h, 256);
    return gr_vec_push(a->ctx, &a->node, &N);
}

int32_t gr_aft_find(const gr_aft *a, const int32_t v[3])
{
    int32_t k[3];
    const gr_aft_slot *e;
    aft_sort3(v, k);
    e = &a->fslot[aft_fh_slot(a, k)];
    return e->k[0] < 0 ? -1 : e->f;
}

/* Add face v; slot: its empty slot in the face hash when known (the table
 * not grown since), else (size_t)-1. */
static int aft_add_face(gr_aft *a, const int32_t v[3], size_t slot, int32_t *id)
{
    gr_aft_face F;
    double lo[3], hi[3];
    float flo[3], fhi[3];
    int32_t f;
    if (a->face.n >= (size_t)INT32_MAX - 1)
        return gr_error(a->ctx, GR_ENOMEM, "gr_tet_fill: more than 2^31 faces");
    f = (int32_t)a->face.n;
    memcpy(F.v, v, sizeof F.v);
    F.tries = 0;
    F.gen = 0;
    F.hf = -1;
    aft_face_box(a, v, lo, hi);
    gr_aft_fbox(lo, hi, flo, fhi);
    F.key = aft_box_key(lo, hi);
    if (a->face.n == a->face.cap)
        GR_TRY(gr_vec_reserve(a->ctx, &a->face, a->face.n + 1));
    aft_append_ahead(&a->face, 384);
    GR_VEC_AT(&a->face, gr_aft_face, a->face.n++) = F;
    if (slot == (size_t)-1) {
        GR_TRY(aft_fh_put(a, v, f));
    } else {
        aft_sort3(v, a->fslot[slot].k);
        a->fslot[slot].f = f;
        a->fn++;
    }
    a->nalive++;
    GR_TRY(aft_tree_put(a, f, lo, hi, flo, fhi));
    if (id)
        *id = f;
    return gr_aft_push(a, f);
}

int gr_aft_add_face(gr_aft *a, const int32_t v[3], int32_t *id)
{
    return aft_add_face(a, v, (size_t)-1, id);
}

/* Face f leaves the front; slot: its slot in the face hash, or (size_t)-1. */
static void aft_kill_face(gr_aft *a, int32_t f, size_t slot)
{
    gr_aft_face *F = AFT_F(a, f);
    if (F->v[0] < 0)
        return;
    if (slot == (size_t)-1)
        aft_fh_del(a, F->v);
    else
        aft_fh_del_slot(a, slot);
    aft_tree_kill(a, f);
    F->v[0] = -1 - F->v[0]; /* keeps the node recoverable for messages */
    a->nalive--;
}

void gr_aft_kill_face(gr_aft *a, int32_t f)
{
    aft_kill_face(a, f, (size_t)-1);
}

/* Toggle face v on the front with one probe of the face hash. */
static int aft_toggle_face(gr_aft *a, const int32_t v[3])
{
    int32_t k[3];
    size_t s;
    aft_sort3(v, k);
    s = aft_fh_slot(a, k);
    if (a->fslot[s].k[0] >= 0) {
        aft_kill_face(a, a->fslot[s].f, s);
        return GR_OK;
    }
    return aft_add_face(a, v, s, NULL);
}

/* Room in the face hash for n more faces (so that toggling never grows it
 * between its probe and its insertion). */
static int aft_fh_room(gr_aft *a, size_t n)
{
    while (4 * (a->fn + n) > 3 * a->fcap)
        GR_TRY(aft_fh_grow(a));
    return GR_OK;
}

/* Outward faces of a tetrahedron (measure.h): opposite node 0, 1, 2, 3. */
static const int aft_tet_face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

int gr_aft_add_tet(gr_aft *a, const int32_t t[4])
{
    int i;
    GR_TRY(aft_fh_room(a, 4));
    for (i = 0; i < 4; i++) { /* the four probes' first slots fetched at once */
        int32_t v[3], k[3];
        v[0] = t[aft_tet_face[i][0]];
        v[1] = t[aft_tet_face[i][1]];
        v[2] = t[aft_tet_face[i][2]];
        aft_sort3(v, k);
        AFT_PREFETCH(&a->fslot[aft_fh_hash(k) & (a->fcap - 1)]);
    }
    for (i = 0; i < 4; i++) {
        int32_t v[3];
        v[0] = t[aft_tet_face[i][0]];
        v[1] = t[aft_tet_face[i][1]];
        v[2] = t[aft_tet_face[i][2]];
        GR_TRY(aft_toggle_face(a, v));
    }
    aft_append_ahead(&a->tet, 256);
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
