/* octree.c - octree over triangles or points: nearest triangle, box and
 * segment queries, k nearest points, and the per-node data of the fast
 * winding number (used by src/geom/inside.c).
 *
 * Layout: a loose octree by item box centre, built from Morton codes.
 *  - Each item (triangle or point) is stored exactly once, so range queries
 *    report every item once with no "visited" marks: the tree has no mutable
 *    state and all queries are safe from several threads.
 *  - Items are sorted by the 63-bit Morton code of their box centre inside
 *    the cube that bounds the centres (LSD radix sort, 11-bit digits).  A
 *    node is then a contiguous range of the sorted item array; its children
 *    split the range by the next octal digit (the octant of the centre).
 *  - Loose criterion: an item whose largest box side exceeds the cell size of
 *    a child stays in the node as one of its "own" items (kept at the front
 *    of the range by a stable partition).  So a child cell's items never
 *    stick out of it by more than half its size, and a few big triangles do
 *    not inflate the boxes of the small ones.
 *  - Every node stores the tight bounding box of everything below it (float,
 *    rounded outwards, 24 bytes): queries prune on true content, not on
 *    cells.  A node whose items all share the next digit is not created:
 *    the split moves one level down instead, so there are no one-child
 *    chains and fewer than 2 n nodes.  Depth is capped at 21 levels (the
 *    code's resolution): any number of identical points ends in one leaf
 *    and the build never recurses (it is a breadth-first loop).
 *  - Nodes are one flat array, children contiguous; item ids one int32
 *    array.  Traversal uses a fixed explicit stack (see octree.h).
 *  - Triangle trees can also keep, per node, once gr_octree_prepare_winding
 *    has run (0.25-0.3 s per M triangles, a third of the build, so only for
 *    the callers that need it), the far-field expansion of Barill
 *    et al. 2018 ("Fast winding numbers for soups and clouds", SIGGRAPH):
 *    the area-weighted normal sum as a dipole at the area centroid plus its
 *    first and second moments (built as floats, gr_octree_wn, and kept
 *    widened to doubles for the query, gr_octree_wq: 216 bytes per node).
 *    Measured: the dipole alone errs by 5% at beta = 2, with the first
 *    moment 1-3%, with both moments 0.2-1%.
 *  - Triangle trees also keep a layout for nearest queries (164 bytes per
 *    triangle plus 240 per node, 0.3 nodes per triangle): per node the
 *    children's float boxes axis-major (gr_octree_qnode) and a free box
 *    (gr_octree_free), subtrees of up to OCT_NEAR_LEAF triangles scanned as
 *    one leaf, and, in item order, each triangle's float box, a plane and
 *    edge bound (oct_tri_bound) and a copy of its coordinates, so a leaf
 *    scan reads memory sequentially.  The build writes the copy first and
 *    the later passes read it instead of going through tri.
 *
 * Nearest queries are depth-first, nearest child first, pruned by lower
 * bounds on the box distance against the best distance so far (with a tiny
 * relative slack so rounding never prunes the true answer); ties go to the
 * lowest index.  A triangle whose box passes is tested against a proven
 * lower bound from its plane and edge lines before the exact distance
 * (which then runs for about 3 triangles per query instead of 12).  A
 * batch (gr_octree_nearest_tris) sorts its queries along the Morton curve
 * and starts each from the previous answer (random order is bound by
 * memory latency), and below the root: at the deepest node whose free box
 * (no outside item enters it) holds the ball that the previous answer's
 * distance bounds, found from the previous query's start (gr_octree_free,
 * oct_free_start).  Measured (callgrind, bench_octree's 1 M surface, 1 M
 * queries in Morton order): 5.5 k instructions per query (6.4 k before
 * the free boxes and the leaves' box lanes, 8.3 k before the plane bound
 * and the previous answer),
 * about 11 node visits (15 from the root), 23 triangle boxes, 10 plane
 * bounds and 2.6 exact distances besides the previous answer's.
 * Exact decisions (segment meets triangle) go through gr_seg_tri;
 * distances through gr_closest_point_tri. */
#include "geom/octree.h"

#include <float.h>
#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/closest.h"

#ifndef OCT_LEAF_TRIS
#define OCT_LEAF_TRIS 8
#endif
#define OCT_LEAF_POINTS 12
/* Nearest-triangle queries scan a subtree of at most this many triangles
 * as one leaf (sequential coordinates are cheaper than a node visit). */
#ifndef OCT_NEAR_LEAF
#define OCT_NEAR_LEAF 8
#endif
/* Far field when |p - c| > OCT_BETA * node radius (Barill et al. use 2). */
#ifndef OCT_BETA
#define OCT_BETA 2.0
#endif
/* Float box distances when every coordinate lies within this (no float
 * square overflows). */
#define OCT_FLOAT_SAFE 0x1p+60
/* Relative slack on squared distances before a box is pruned. */
#define OCT_SLACK 1e-9

/* ---- small helpers ---- */

void gr_octree_tri_xyz(const gr_octree *t, int32_t i, double out[9])
{
    const int32_t *v = t->tri + 3 * (size_t)i;
    int k;
    for (k = 0; k < 3; k++) {
        const double *x = t->xyz + 3 * (size_t)v[k];
        out[3 * k] = x[0];
        out[3 * k + 1] = x[1];
        out[3 * k + 2] = x[2];
    }
}

/* Exact bounding box of item i. */
static void oct_item_box(const gr_octree *t, int32_t i, double lo[3], double hi[3])
{
    int k;
    if (t->kind == GR_OCTREE_POINTS) {
        const double *x = t->xyz + 3 * (size_t)i;
        for (k = 0; k < 3; k++)
            lo[k] = hi[k] = x[k];
    } else {
        const int32_t *v = t->tri + 3 * (size_t)i;
        const double *a = t->xyz + 3 * (size_t)v[0];
        const double *b = t->xyz + 3 * (size_t)v[1];
        const double *c = t->xyz + 3 * (size_t)v[2];
        for (k = 0; k < 3; k++) {
            double l = a[k], h = a[k];
            if (b[k] < l) l = b[k];
            if (b[k] > h) h = b[k];
            if (c[k] < l) l = c[k];
            if (c[k] > h) h = c[k];
            lo[k] = l;
            hi[k] = h;
        }
    }
}

/* The float next to f towards -infinity (f > -infinity, not NaN) or
 * +infinity (dir > 0): one step of the sign-magnitude bit pattern, as
 * nextafterf without the libm call (the build rounds 12 M coordinates). */
static float oct_step(float f, int dir)
{
    uint32_t u;
    if (f == 0.0f)
        return dir > 0 ? 0x1p-149f : -0x1p-149f; /* the smallest subnormal */
    memcpy(&u, &f, sizeof u);
    u = (f > 0.0f) == (dir > 0) ? u + 1u : u - 1u;
    memcpy(&f, &u, sizeof f);
    return f;
}

static float oct_down(double x)
{
    float f = (float)x;
    return (double)f > x ? oct_step(f, -1) : f;
}

static float oct_up(double x)
{
    float f = (float)x;
    return (double)f < x ? oct_step(f, 1) : f;
}

/* max(x, 0) exactly (x + |x| is 2x or 0) and without a branch: gcc made
 * x > 0.0 ? x : 0.0 a conditional branch, mispredicted in the searches. */
static double oct_pos(double x)
{
    return 0.5 * (x + fabs(x));
}

/* Squared distance from p to a node box (0 inside); branch-free. */
static double oct_box_d2(const gr_octree_node *nd, const double p[3])
{
    double dx = (double)nd->lo[0] - p[0], dy = (double)nd->lo[1] - p[1],
           dz = (double)nd->lo[2] - p[2];
    double ex = p[0] - (double)nd->hi[0], ey = p[1] - (double)nd->hi[1],
           ez = p[2] - (double)nd->hi[2];
    dx = dx > ex ? dx : ex;
    dy = dy > ey ? dy : ey;
    dz = dz > ez ? dz : ez;
    dx = oct_pos(dx);
    dy = oct_pos(dy);
    dz = oct_pos(dz);
    return dx * dx + dy * dy + dz * dz;
}

static double oct_limit(const gr_octree *t, double best2)
{
    (void)t;
    return best2 + best2 * OCT_SLACK;
}

/* Spread the low 21 bits of x to every third bit. */
static uint64_t oct_spread(uint64_t x)
{
    x &= 0x1fffffULL;
    x = (x | x << 32) & 0x1f00000000ffffULL;
    x = (x | x << 16) & 0x1f0000ff0000ffULL;
    x = (x | x << 8) & 0x100f00f00f00f00fULL;
    x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
    x = (x | x << 2) & 0x1249249249249249ULL;
    return x;
}

static int oct_digit(uint64_t key, int depth)
{
    return (int)((key >> (3 * (GR_OCTREE_MAXDEPTH - 1 - depth))) & 7u);
}

/* LSD radix sort of keys with their ids, 11-bit digits up to the highest
 * bit set; a pass whose digit is the same for every key is skipped.
 * Scratch k2, i2 of n entries. */
static void oct_radix_sort(uint64_t *key, int32_t *id, uint64_t *k2, int32_t *i2, size_t n)
{
    static const int bits = 11;
    size_t cnt[1 << 11];
    uint64_t *ka = key, *kb = k2, *kt;
    int32_t *ia = id, *ib = i2, *it;
    int shift;
    size_t i, sum;
    uint64_t all = 0;
    if (n < 2)
        return;
    for (i = 0; i < n; i++)
        all |= key[i];
    for (shift = 0; shift < 64 && (all >> shift) != 0; shift += bits) {
        memset(cnt, 0, sizeof cnt);
        for (i = 0; i < n; i++)
            cnt[(ka[i] >> shift) & 2047u]++;
        if (cnt[(ka[0] >> shift) & 2047u] == n)
            continue;
        sum = 0;
        for (i = 0; i < (size_t)1 << bits; i++) {
            size_t c = cnt[i];
            cnt[i] = sum;
            sum += c;
        }
        for (i = 0; i < n; i++) {
            size_t d = cnt[(ka[i] >> shift) & 2047u]++;
            kb[d] = ka[i];
            ib[d] = ia[i];
        }
        kt = ka, ka = kb, kb = kt;
        it = ia, ia = ib, ib = it;
    }
    if (ka != key) {
        memcpy(key, ka, n * sizeof *key);
        memcpy(id, ia, n * sizeof *id);
    }
}

int gr_morton_order(gr_ctx *ctx, const double *p, int32_t n, int32_t *order)
{
    return gr_morton_order_levels(ctx, p, n, GR_OCTREE_MAXDEPTH, order);
}

int gr_morton_order_levels(gr_ctx *ctx, const double *p, int32_t n, int levels, int32_t *order)
{
    uint64_t *key, *k2;
    int32_t *i2, i;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, side = 0.0, scale;
    int a, drop;
    if (n <= 0)
        return GR_OK;
    levels = levels < 1 ? 1 : levels > GR_OCTREE_MAXDEPTH ? GR_OCTREE_MAXDEPTH : levels;
    drop = 3 * (GR_OCTREE_MAXDEPTH - levels);
    key = (uint64_t *)gr_alloc(ctx, (size_t)n, sizeof *key);
    k2 = (uint64_t *)gr_alloc(ctx, (size_t)n, sizeof *k2);
    i2 = (int32_t *)gr_alloc(ctx, (size_t)n, sizeof *i2);
    if (!key || !k2 || !i2) {
        gr_free(ctx, key);
        gr_free(ctx, k2);
        gr_free(ctx, i2);
        return GR_ENOMEM;
    }
    for (a = 0; a < 3; a++) {
        double hi = -HUGE_VAL;
        for (i = 0; i < n; i++) {
            double x = p[3 * (size_t)i + a];
            if (x - x == 0.0) { /* finite */
                lo[a] = x < lo[a] ? x : lo[a];
                hi = x > hi ? x : hi;
            }
        }
        if (hi - lo[a] > side)
            side = hi - lo[a];
    }
    scale = side > 0.0 && side < HUGE_VAL ? ldexp(1.0, GR_OCTREE_MAXDEPTH) / side : 0.0;
    for (i = 0; i < n; i++) {
        const double *x = p + 3 * (size_t)i;
        uint64_t q[3];
        order[i] = i;
        if (!(x[0] - x[0] + x[1] - x[1] + x[2] - x[2] == 0.0)) {
            key[i] = UINT64_MAX >> drop; /* not finite: last */
            continue;
        }
        for (a = 0; a < 3; a++) {
            double f = (x[a] - lo[a]) * scale;
            q[a] = f <= 0.0 ? 0 : f >= 2097151.0 ? 2097151u : (uint64_t)f;
        }
        key[i] = (oct_spread(q[0]) << 2 | oct_spread(q[1]) << 1 | oct_spread(q[2])) >> drop;
    }
    oct_radix_sort(key, order, k2, i2, (size_t)n); /* passes over zero digits are skipped */
    gr_free(ctx, key);
    gr_free(ctx, k2);
    gr_free(ctx, i2);
    return GR_OK;
}

/* ---- build ---- */

typedef struct oct_build {
    gr_ctx *ctx;
    gr_octree *t;
    uint64_t *key, *key2;
    int32_t *id2;
    uint8_t *level, *level2;
    int32_t cap;
} oct_builder;

static int oct_push_node(oct_builder *b, int32_t begin, int32_t end, int depth)
{
    gr_octree *t = b->t;
    gr_octree_node *nd;
    if (t->nnode == b->cap) {
        int32_t cap = b->cap + b->cap / 2 + 16;
        GR_TRY(gr_realloc(b->ctx, (void **)&t->node, (size_t)cap, sizeof *t->node));
        b->cap = cap;
    }
    nd = &t->node[t->nnode++];
    memset(nd, 0, sizeof *nd);
    nd->child = -1;
    nd->begin = begin;
    nd->own_end = end;
    nd->end = end;
    nd->depth = (uint8_t)depth;
    return GR_OK;
}

/* Breadth-first split of every node (children of a node contiguous). */
static int oct_split_all(oct_builder *b, int32_t leaf)
{
    gr_octree *t = b->t;
    int32_t i;
    GR_TRY(oct_push_node(b, 0, t->nitem, 0));
    for (i = 0; i < t->nnode; i++) {
        int32_t lo = t->node[i].begin, hi = t->node[i].end, k, own, w, first;
        int d = t->node[i].depth;
        for (;;) {
            if (hi - lo <= leaf || d >= GR_OCTREE_MAXDEPTH)
                break;
            own = 0;
            for (k = lo; k < hi; k++)
                own += b->level[k] <= d;
            if (own == hi - lo)
                break;
            if (own == 0 && oct_digit(b->key[lo], d) == oct_digit(b->key[hi - 1], d)) {
                d++; /* one occupied octant: descend without a node */
                continue;
            }
            if (own > 0) { /* stable partition: own items first */
                int32_t a = lo, c = lo + own;
                for (k = lo; k < hi; k++) {
                    w = b->level[k] <= d ? a++ : c++;
                    b->key2[w] = b->key[k];
                    b->id2[w] = t->item[k];
                    b->level2[w] = b->level[k];
                }
                memcpy(b->key + lo, b->key2 + lo, (size_t)(hi - lo) * sizeof *b->key);
                memcpy(t->item + lo, b->id2 + lo, (size_t)(hi - lo) * sizeof *t->item);
                memcpy(b->level + lo, b->level2 + lo, (size_t)(hi - lo));
            }
            t->node[i].own_end = lo + own;
            t->node[i].depth = (uint8_t)d;
            t->node[i].child = t->nnode;
            first = lo + own;
            for (k = first + 1; k <= hi; k++) {
                if (k == hi || oct_digit(b->key[k], d) != oct_digit(b->key[first], d)) {
                    GR_TRY(oct_push_node(b, first, k, d + 1));
                    t->node[i].nchild++;
                    first = k;
                }
            }
            break;
        }
        if (t->node[i].child < 0) { /* leaf: everything is its own */
            t->node[i].own_end = hi;
            t->node[i].depth = (uint8_t)d;
        }
    }
    return GR_OK;
}

/* Bottom-up node boxes: own items' boxes rounded outwards to float (for
 * triangles the records' boxes, tb), then the union with the children's
 * float boxes (exact in float). */
static void oct_boxes(gr_octree *t)
{
    int32_t i, j, k;
    int a;
    for (i = t->nnode - 1; i >= 0; i--) {
        gr_octree_node *nd = &t->node[i];
        double lo[3], hi[3], l[3], h[3];
        for (a = 0; a < 3; a++) {
            lo[a] = HUGE_VAL;
            hi[a] = -HUGE_VAL;
        }
        for (k = nd->begin; k < nd->own_end; k++) {
            if (t->tb) { /* rounding is monotone: the union of the rounded boxes */
                const float *tb = t->tb + 6 * (size_t)k;
                for (a = 0; a < 3; a++) {
                    l[a] = (double)tb[a];
                    h[a] = (double)tb[3 + a];
                }
            } else {
                oct_item_box(t, t->item[k], l, h);
            }
            for (a = 0; a < 3; a++) {
                if (l[a] < lo[a]) lo[a] = l[a];
                if (h[a] > hi[a]) hi[a] = h[a];
            }
        }
        for (a = 0; a < 3; a++) {
            nd->lo[a] = oct_down(lo[a]);
            nd->hi[a] = oct_up(hi[a]);
        }
        for (j = 0; j < nd->nchild; j++) {
            const gr_octree_node *c = &t->node[nd->child + j];
            for (a = 0; a < 3; a++) {
                if (c->lo[a] < nd->lo[a]) nd->lo[a] = c->lo[a];
                if (c->hi[a] > nd->hi[a]) nd->hi[a] = c->hi[a];
            }
        }
    }
}

/* Area vector (half the right-hand normal) and centroid of the triangle
 * with vertices v. */
static void oct_tri_moment(const double v[9], double av[3], double x[3])
{
    double e1[3], e2[3];
    int a;
    for (a = 0; a < 3; a++) {
        e1[a] = v[3 + a] - v[a];
        e2[a] = v[6 + a] - v[a];
        x[a] = (v[a] + v[3 + a] + v[6 + a]) / 3.0;
    }
    av[0] = 0.5 * (e1[1] * e2[2] - e1[2] * e2[1]);
    av[1] = 0.5 * (e1[2] * e2[0] - e1[0] * e2[2]);
    av[2] = 0.5 * (e1[0] * e2[1] - e1[1] * e2[0]);
}

/* Index of the symmetric pair (k, l) in 6 entries: xx yy zz xy yz zx. */
static int oct_sym(int k, int l)
{
    static const int idx[3][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}};
    return idx[k][l];
}

/* The parts of the expansion the query needs in a form it evaluates
 * cheaply (see gr_octree_wn): trace and symmetric part of m, and the
 * linear term of h. */
/* First and second moments of a node in the build's scratch: 9 + 18. */
#define OCT_MH 27

static void oct_far_terms(gr_octree_wn *w, const double m[9], const double h[18])
{
    const double *h0 = h, *h1 = h + 6, *h2 = h + 12;
    w->mt = (float)(m[0] + m[4] + m[8]);
    w->ms[0] = (float)m[0];
    w->ms[1] = (float)m[4];
    w->ms[2] = (float)m[8];
    w->ms[3] = (float)(0.5 * (m[1] + m[3]));
    w->ms[4] = (float)(0.5 * (m[5] + m[7]));
    w->ms[5] = (float)(0.5 * (m[2] + m[6]));
    w->hl[0] = (float)(1.5 * (2.0 * (h0[0] + h1[3] + h2[5]) + (h0[0] + h0[1] + h0[2])));
    w->hl[1] = (float)(1.5 * (2.0 * (h0[3] + h1[1] + h2[4]) + (h1[0] + h1[1] + h1[2])));
    w->hl[2] = (float)(1.5 * (2.0 * (h0[5] + h1[4] + h2[2]) + (h2[0] + h2[1] + h2[2])));
    /* r . C r r = sum_j r_j (r^T C_j r): only the symmetric part counts */
    w->hs[0] = (float)h0[0];                                 /* x^3 */
    w->hs[1] = (float)h1[1];                                 /* y^3 */
    w->hs[2] = (float)h2[2];                                 /* z^3 */
    w->hs[3] = (float)(2.0 * h0[3] + h1[0]);                 /* x^2 y */
    w->hs[4] = (float)(2.0 * h0[5] + h2[0]);                 /* x^2 z */
    w->hs[5] = (float)(2.0 * h1[3] + h0[1]);                 /* y^2 x */
    w->hs[6] = (float)(2.0 * h1[4] + h2[1]);                 /* y^2 z */
    w->hs[7] = (float)(2.0 * h2[5] + h0[2]);                 /* z^2 x */
    w->hs[8] = (float)(2.0 * h2[4] + h1[2]);                 /* z^2 y */
    w->hs[9] = (float)(2.0 * (h0[4] + h1[5] + h2[3]));       /* x y z */
}

/* Bottom-up far-field expansions (tmp: area and radius per node; mh: the
 * full first and second moments per node, float, for the parent's shift).  Own
 * triangles enter exactly: on a triangle the area vector is constant and
 * int (x - c)(x - c)^T dA = A [(g - c)(g - c)^T + (1/12) sum_v (v - g)(v - g)^T]
 * with g its centroid; children are shifted from their centre to the
 * parent's (parallel-axis rules; float storage is ample for a far-field
 * approximation, and shifting from each child's own centre loses nothing
 * to cancellation).  Radius about c: own vertices exactly, children by the
 * triangle inequality, never more than the farthest box corner. */
static void oct_winding_data(const gr_octree *t, gr_octree_wn *wn, double *tmp, float *mh)
{
    int32_t i, j, k;
    int a, b, l;
    for (i = t->nnode - 1; i >= 0; i--) {
        const gr_octree_node *nd = &t->node[i];
        gr_octree_wn *w = &wn[i];
        double area = 0.0, n[3] = {0, 0, 0}, ax[3] = {0, 0, 0}, m[9], h[18];
        double av[3], x[3], c[3], r2 = 0.0, rb = 0.0;
        const double *v;
        memset(m, 0, sizeof m);
        memset(h, 0, sizeof h);
        for (k = nd->begin; k < nd->own_end; k++) {
            double ar;
            oct_tri_moment(t->tv + 9 * (size_t)k, av, x);
            ar = sqrt(av[0] * av[0] + av[1] * av[1] + av[2] * av[2]);
            area += ar;
            for (a = 0; a < 3; a++) {
                n[a] += av[a];
                ax[a] += ar * x[a];
            }
        }
        for (j = 0; j < nd->nchild; j++) {
            const gr_octree_wn *cw = &wn[nd->child + j];
            double ca = tmp[2 * (size_t)(nd->child + j)];
            area += ca;
            for (a = 0; a < 3; a++) {
                n[a] += (double)cw->n[a];
                ax[a] += ca * cw->c[a];
            }
        }
        for (a = 0; a < 3; a++)
            c[a] = area > 0.0 ? ax[a] / area : 0.5 * ((double)nd->lo[a] + (double)nd->hi[a]);
        for (k = nd->begin; k < nd->own_end; k++) {
            double g[3], cov[6];
            v = t->tv + 9 * (size_t)k;
            oct_tri_moment(v, av, x);
            for (a = 0; a < 3; a++)
                g[a] = x[a] - c[a];
            for (a = 0; a < 3; a++)
                for (b = a; b < 3; b++) {
                    double q = 0.0;
                    for (l = 0; l < 3; l++)
                        q += (v[3 * l + a] - x[a]) * (v[3 * l + b] - x[b]);
                    cov[oct_sym(a, b)] = g[a] * g[b] + q / 12.0;
                }
            for (a = 0; a < 3; a++) {
                for (b = 0; b < 3; b++)
                    m[3 * a + b] += av[a] * g[b];
                for (l = 0; l < 6; l++)
                    h[6 * a + l] += av[a] * cov[l];
            }
            for (l = 0; l < 3; l++) {
                double d2 = 0.0, d;
                for (a = 0; a < 3; a++) {
                    d = v[3 * l + a] - c[a];
                    d2 += d * d;
                }
                if (d2 > r2)
                    r2 = d2;
            }
        }
        for (j = 0; j < nd->nchild; j++) {
            const gr_octree_wn *cw = &wn[nd->child + j];
            const float *cm = mh + OCT_MH * (size_t)(nd->child + j), *ch = cm + 9;
            double sh[3], d2 = 0.0, d;
            for (a = 0; a < 3; a++) {
                sh[a] = cw->c[a] - c[a];
                d2 += sh[a] * sh[a];
            }
            for (a = 0; a < 3; a++) {
                double cn = (double)cw->n[a];
                for (b = 0; b < 3; b++)
                    m[3 * a + b] += (double)cm[3 * a + b] + cn * sh[b];
                for (b = 0; b < 3; b++)
                    for (l = b; l < 3; l++)
                        h[6 * a + oct_sym(b, l)] += (double)ch[6 * a + oct_sym(b, l)] +
                                                    (double)cm[3 * a + b] * sh[l] +
                                                    (double)cm[3 * a + l] * sh[b] +
                                                    cn * sh[b] * sh[l];
            }
            d = sqrt(d2) + tmp[2 * (size_t)(nd->child + j) + 1];
            if (d * d > r2)
                r2 = d * d;
        }
        for (k = 0; k < 8; k++) {
            double d2 = 0.0, d;
            for (a = 0; a < 3; a++) {
                d = ((k >> a) & 1 ? (double)nd->hi[a] : (double)nd->lo[a]) - c[a];
                d2 += d * d;
            }
            if (d2 > rb)
                rb = d2;
        }
        if (rb < r2)
            r2 = rb;
        tmp[2 * (size_t)i] = area;
        tmp[2 * (size_t)i + 1] = sqrt(r2) * (1.0 + 1e-12);
        for (a = 0; a < 3; a++) {
            w->c[a] = c[a];
            w->n[a] = (float)n[a];
        }
        for (a = 0; a < 9; a++)
            mh[OCT_MH * (size_t)i + (size_t)a] = (float)m[a];
        for (a = 0; a < 18; a++)
            mh[OCT_MH * (size_t)i + 9 + (size_t)a] = (float)h[a];
        oct_far_terms(w, m, h);
        w->far2 = oct_up(OCT_BETA * OCT_BETA * r2 * (1.0 + 1e-12));
    }
}

/* The query's copy of a node's winding data (gr_octree_wq). */
static void oct_wq(gr_octree_wq *q, const gr_octree_wn *w)
{
    int a;
    for (a = 0; a < 3; a++) {
        q->c[a] = w->c[a];
        q->n[a] = (double)w->n[a];
        q->hl[a] = (double)w->hl[a];
    }
    q->far2 = (double)w->far2;
    q->mt = (double)w->mt;
    for (a = 0; a < 6; a++)
        q->ms[a] = (double)w->ms[a];
    for (a = 0; a < 10; a++)
        q->hs[a] = (double)w->hs[a];
}

int gr_octree_prepare_winding(gr_ctx *ctx, gr_octree *t)
{
    gr_octree_wn *wn;
    double *tmp;
    float *mh;
    int32_t i;
    if (!ctx)
        return GR_EINVAL;
    if (!t || t->kind != GR_OCTREE_TRIS)
        return gr_error(ctx, GR_EINVAL, "winding data: no triangle tree");
    if (t->wn || t->nnode == 0)
        return GR_OK;
    wn = (gr_octree_wn *)gr_alloc(ctx, (size_t)t->nnode, sizeof *wn);
    tmp = (double *)gr_alloc(ctx, (size_t)t->nnode, 2 * sizeof *tmp);
    mh = (float *)gr_alloc(ctx, (size_t)t->nnode, OCT_MH * sizeof *mh);
    if (wn && tmp && mh) {
        oct_winding_data(t, wn, tmp, mh);
        gr_free(ctx, tmp); /* before the copy: less memory at once */
        gr_free(ctx, mh);
        tmp = NULL;
        mh = NULL;
        t->wn = (gr_octree_wq *)gr_alloc(ctx, (size_t)t->nnode, sizeof *t->wn);
        for (i = 0; t->wn && i < t->nnode; i++)
            oct_wq(&t->wn[i], &wn[i]);
    }
    gr_free(ctx, wn);
    gr_free(ctx, tmp);
    gr_free(ctx, mh);
    return t->wn ? GR_OK : GR_ENOMEM;
}

/* ---- nearest-triangle layout ---- */

/* A node for nearest queries: its children's float boxes (rounded
 * outwards) axis-major, so the eight box distances are one vectorisable
 * loop; empty slots hold lo = FLT_MAX > hi = -FLT_MAX and are never
 * pushed.  A leaf of at most 8 triangles keeps its triangles' boxes there
 * instead (tbox), for the same loop.  208 bytes. */
struct gr_octree_qnode {
    int32_t child;     /* first child (children contiguous), as in node[] */
    int32_t begin;     /* own items: item[begin .. begin + nown) */
    int32_t nown;
    uint8_t nchild;
    uint8_t tbox;      /* 1: lo, hi hold the own triangles' boxes (a leaf) */
    uint8_t pad[2];
    float lo[3][8];    /* children's (or triangles') boxes, axis-major (empty slots: lo > hi) */
    float hi[3][8];
};

typedef struct gr_octree_qnode oct_qnode;

#if defined(__GNUC__) || defined(__clang__)
#define OCT_PREFETCH(p) __builtin_prefetch(p)
#else
#define OCT_PREFETCH(p) ((void)(p))
#endif

/* Plane and edge bound of a triangle (16 floats per triangle, tq): n (3),
 * c, w, then the in-plane outward normals m_0 (3), h_0, m_1 (3), h_1 of
 * the edges ab and bc, and alpha, beta, h_2 for the edge ca, whose normal
 * is taken as m_2 = -(alpha m_0 + beta m_1) (the edge normals weighted by
 * the edge lengths sum to zero), such that n.v is in [c - w, c + w] and
 * m_e.v <= h_e at the three vertices v (rounded outwards, with slack for
 * the double evaluation).  Both are linear, so they hold at every point x
 * of the triangle, and
 *   |n.(p - x)| >= gn = |n.p - c| - w,   m_e.(p - x) >= ge = m_e.p - h_e;
 * when the Gram matrix of (n, m_e) has largest eigenvalue <= 1 + 2^-16
 * (checked here by Gershgorin on the vectors the query uses; vectors that
 * fail are zeroed, which only weakens the bound),
 *   |p - x|^2 >= (gn+^2 + max_e ge+^2) / (1 + 2^-16).
 * The bound holds for any stored vectors: their directions only decide
 * how tight it is.  The query reads no vertex (one cache line per
 * triangle); the float supports cost at most 2^-23 of the largest
 * coordinate in tightness, as the float boxes do.  Zero-area triangles
 * get zeros (no bound).  Stored by component (oct_tq_at), so that the
 * query's three dot products are one 4-lane loop:
 *   n_x m0_x m1_x w | n_y m0_y m1_y alpha | n_z m0_z m1_z beta | c h_0 h_1 h_2 */
#define OCT_TQ 16
#define OCT_GRAM (1.0 + 0x1p-17)

static double oct_dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* A float >= x without a branch or a call: the relative margin beats the
 * rounding to nearest (2^-24), the absolute one a subnormal's half ulp. */
static float oct_up_fast(double x)
{
    return (float)(x + fabs(x) * 0x1p-20 + 0x1p-148);
}

/* The range of u.v over the three vertices v, widened by a bound on the
 * rounding of the double dot products. */
static void oct_range(const double u[3], const double v[9], double *lo, double *hi)
{
    double l = HUGE_VAL, h = -HUGE_VAL, e = 0.0;
    int k;
    for (k = 0; k < 3; k++) {
        const double *x = v + 3 * k;
        double sv = u[0] * x[0] + u[1] * x[1] + u[2] * x[2];
        double mv = fabs(u[0] * x[0]) + fabs(u[1] * x[1]) + fabs(u[2] * x[2]);
        l = sv < l ? sv : l;
        h = sv > h ? sv : h;
        e = mv > e ? mv : e;
    }
    *lo = l - e * 0x1p-40;
    *hi = h + e * 0x1p-40;
}

/* Whether the pair (n, m) passes the Gram check. */
static int oct_gram_ok(const double n[3], const double m[3])
{
    double nn = oct_dot3(n, n), mm = oct_dot3(m, m);
    return (nn > mm ? nn : mm) + fabs(oct_dot3(n, m)) <= OCT_GRAM;
}

/* The unit vectors are computed side by side from the unrounded normal
 * (m_e = d_e x n / (|d_e| |n|)): independent square roots instead of a
 * chain (the build runs this for every triangle). */
/* Where each entry of the bound (n, c, w, m_0, h_0, m_1, h_1, alpha,
 * beta, h_2, in that order) is stored in tq. */
static const unsigned char oct_tq_at[OCT_TQ] = {0, 4, 8, 12, 3, 1, 5, 9,
                                                13, 2, 6, 10, 14, 7, 11, 15};
#define OCT_AT(k) oct_tq_at[k]

static void oct_tri_bound(const double v[9], float q[OCT_TQ])
{
    /* scalars, not arrays: arrays filled lane by lane and read as pairs
     * stalled the store forwarding (half the cost of this function) */
    const double ax = v[0], ay = v[1], az = v[2];
    const double d0x = v[3] - ax, d0y = v[4] - ay, d0z = v[5] - az;       /* ab */
    const double d1x = v[6] - v[3], d1y = v[7] - v[4], d1z = v[8] - v[5]; /* bc */
    const double d2x = ax - v[6], d2y = ay - v[7], d2z = az - v[8];       /* ca */
    const double nx = d0z * d2y - d0y * d2z, ny = d0x * d2z - d0z * d2x, /* ab x ac */
        nz = d0y * d2x - d0x * d2y;
    const double l0 = sqrt(d0x * d0x + d0y * d0y + d0z * d0z),
                 l1 = sqrt(d1x * d1x + d1y * d1y + d1z * d1z),
                 l2 = sqrt(d2x * d2x + d2y * d2y + d2z * d2z),
                 ln = sqrt(nx * nx + ny * ny + nz * nz);
    const double rn = ln > 0.0 && ln < HUGE_VAL ? 1.0 / ln : 0.0;
    const double r0 = l0 * ln > 0.0 && l0 * ln < HUGE_VAL ? 1.0 / (l0 * ln) : 0.0;
    const double r1 = l1 * ln > 0.0 && l1 * ln < HUGE_VAL ? 1.0 / (l1 * ln) : 0.0;
    const double al = l2 > 0.0 ? l0 / l2 : 0.0, be = l2 > 0.0 ? l1 / l2 : 0.0;
    double u[3][3], lo, hi;
    float c;
    int a, e;
    memset(q, 0, OCT_TQ * sizeof *q);
    q[OCT_AT(0)] = (float)(nx * rn); /* the floats, read back as the query reads them */
    q[OCT_AT(1)] = (float)(ny * rn);
    q[OCT_AT(2)] = (float)(nz * rn);
    q[OCT_AT(5)] = (float)((d0y * nz - d0z * ny) * r0); /* d_e x n / (|d_e| |n|) */
    q[OCT_AT(6)] = (float)((d0z * nx - d0x * nz) * r0);
    q[OCT_AT(7)] = (float)((d0x * ny - d0y * nx) * r0);
    q[OCT_AT(9)] = (float)((d1y * nz - d1z * ny) * r1);
    q[OCT_AT(10)] = (float)((d1z * nx - d1x * nz) * r1);
    q[OCT_AT(11)] = (float)((d1x * ny - d1y * nx) * r1);
    for (a = 0; a < 3; a++) {
        u[0][a] = (double)q[OCT_AT(a)];
        u[1][a] = (double)q[OCT_AT(5 + a)];
        u[2][a] = (double)q[OCT_AT(9 + a)];
    }
    if (oct_dot3(u[0], u[0]) > OCT_GRAM || oct_dot3(u[0], u[0]) == 0.0) {
        memset(q, 0, OCT_TQ * sizeof *q); /* no plane: zero area (or a failed normal) */
        return;
    }
    oct_range(u[0], v, &lo, &hi);
    c = (float)(0.5 * lo + 0.5 * hi);
    if (!(lo > -HUGE_VAL && hi < HUGE_VAL && c - c == 0.0f)) {
        memset(q, 0, OCT_TQ * sizeof *q);
        return;
    }
    q[OCT_AT(3)] = c;
    hi = hi - (double)c > (double)c - lo ? hi - (double)c : (double)c - lo;
    q[OCT_AT(4)] = oct_up_fast(hi * (1.0 + 0x1p-40));
    for (e = 1; e < 3; e++) {
        if (!oct_gram_ok(u[0], u[e])) {
            memset(u[e], 0, sizeof u[e]);
            for (a = 0; a < 3; a++) /* this edge's vector stays zero */
                q[OCT_AT(1 + 4 * e + a)] = 0.0f;
            continue;
        }
        oct_range(u[e], v, &lo, &hi);
        q[OCT_AT(4 + 4 * e)] = oct_up_fast(hi);
    }
    /* m_2 from the stored floats: alpha m_0 and beta m_1 are exact in
     * double, so u[1] below is m_2 within one rounding, which the range's
     * slack covers */
    q[OCT_AT(13)] = (float)(al < 0x1p10 ? al : 0.0);
    q[OCT_AT(14)] = (float)(be < 0x1p10 ? be : 0.0);
    for (a = 0; a < 3; a++)
        u[1][a] = -((double)q[OCT_AT(13)] * (double)q[OCT_AT(5 + a)] +
                    (double)q[OCT_AT(14)] * (double)q[OCT_AT(9 + a)]);
    if (!oct_gram_ok(u[0], u[1])) {
        q[OCT_AT(13)] = q[OCT_AT(14)] = 0.0f;
        return;
    }
    oct_range(u[1], v, &lo, &hi);
    q[OCT_AT(15)] = oct_up_fast(hi);
}

/* A lower bound on the squared distance from p to the triangle with bound
 * tq, less slack (>= the rounding of this evaluation and of
 * gr_closest_point_tri's distance, so a triangle it rejects is farther
 * than any distance it is compared with; alpha, beta < 2^10 keep the
 * rounding of m_2.p within it). */
static double oct_tri_lb2(const float *tq, const double p[3], double slack)
{
    const double p0 = p[0], p1 = p[1], p2 = p[2];
    double s[4], g[4], gn, ge, g2;
    int j;
    /* n.p, m_0.p, m_1.p (and a spare lane), each summed x, y, z */
    for (j = 0; j < 4; j++)
        s[j] = (double)tq[j] * p0 + (double)tq[4 + j] * p1 + (double)tq[8 + j] * p2;
    for (j = 0; j < 4; j++)
        g[j] = s[j] - (double)tq[12 + j];
    gn = fabs(g[0]) - (double)tq[3] - slack;
    g2 = -((double)tq[7] * s[1] + (double)tq[11] * s[2]) - (double)tq[15];
    ge = g[1] > g[2] ? g[1] : g[2];
    ge = ge > g2 ? ge : g2;
    ge -= slack;
    gn = oct_pos(gn);
    ge = oct_pos(ge);
    return (gn * gn + ge * ge) * (1.0 - 0x1p-15);
}

/* The per-triangle records in item order: a copy of the coordinates
 * (every later pass reads them sequentially instead of through tri), the
 * float box and the plane and edge bound. */
static int oct_tri_records(gr_ctx *ctx, gr_octree *t)
{
    uintptr_t at;
    int32_t k;
    int a;
    t->tv = (double *)gr_alloc(ctx, (size_t)t->nitem, 9 * sizeof *t->tv);
    t->tb = (float *)gr_alloc(ctx, (size_t)t->nitem, 6 * sizeof *t->tb);
    t->tq_mem = gr_alloc(ctx, (size_t)t->nitem + 1, OCT_TQ * sizeof *t->tq);
    if (!t->tv || !t->tb || !t->tq_mem)
        return GR_ENOMEM;
    at = (uintptr_t)t->tq_mem; /* one cache line per triangle */
    at = (at + 63u) & ~(uintptr_t)63u;
    t->tq = (float *)at;
    t->unscaled = t->fsafe = 1;
    for (a = 0; a < 3; a++) {
        if (!(fabs(t->lo[a]) <= GR_CLOSEST_SAFE_HI && fabs(t->hi[a]) <= GR_CLOSEST_SAFE_HI))
            t->unscaled = 0;
        if (!(fabs(t->lo[a]) <= OCT_FLOAT_SAFE && fabs(t->hi[a]) <= OCT_FLOAT_SAFE))
            t->fsafe = 0;
        if (fabs(t->lo[a]) > t->qslack)
            t->qslack = fabs(t->lo[a]);
        if (fabs(t->hi[a]) > t->qslack)
            t->qslack = fabs(t->hi[a]);
    }
    t->qslack *= 0x1p-36;
    for (k = 0; k < t->nitem; k++) {
        float *tb = t->tb + 6 * (size_t)k;
        double *v = t->tv + 9 * (size_t)k;
        gr_octree_tri_xyz(t, t->item[k], v);
        for (a = 0; a < 3; a++) {
            double l = v[a], h = v[a];
            if (v[3 + a] < l) l = v[3 + a];
            if (v[3 + a] > h) h = v[3 + a];
            if (v[6 + a] < l) l = v[6 + a];
            if (v[6 + a] > h) h = v[6 + a];
            tb[a] = oct_down(l);
            tb[3 + a] = oct_up(h);
        }
        if (t->unscaled) /* else never read (and beyond float range) */
            oct_tri_bound(v, t->tq + OCT_TQ * (size_t)k);
        else
            memset(t->tq + OCT_TQ * (size_t)k, 0, OCT_TQ * sizeof *t->tq);
    }
    return GR_OK;
}

/* The nearest-query nodes: the children's float boxes, axis-major. */
static int oct_qnodes(gr_ctx *ctx, gr_octree *t)
{
    oct_qnode *qn;
    uintptr_t at;
    int32_t i, j;
    int a;
    t->qn_mem = gr_alloc(ctx, (size_t)t->nnode + 1, sizeof *qn);
    if (!t->qn_mem)
        return GR_ENOMEM;
    at = (uintptr_t)t->qn_mem;
    at = (at + 63u) & ~(uintptr_t)63u;
    qn = (oct_qnode *)at;
    for (i = 0; i < t->nnode; i++) {
        const gr_octree_node *nd = &t->node[i];
        oct_qnode *q = &qn[i];
        memset(q, 0, sizeof *q);
        q->child = nd->child;
        q->begin = nd->begin;
        q->nown = nd->own_end - nd->begin;
        q->nchild = nd->nchild;
        if (nd->end - nd->begin <= OCT_NEAR_LEAF) {
            q->nown = nd->end - nd->begin;
            q->nchild = 0;
            q->child = -1;
        }
        q->tbox = q->nchild == 0 && q->nown <= 8;
        for (j = 0; j < 8; j++)
            for (a = 0; a < 3; a++) {
                if (q->tbox) {
                    const float *tb = t->tb + 6 * (size_t)(q->begin + (j < q->nown ? j : 0));
                    q->lo[a][j] = j < q->nown ? tb[a] : FLT_MAX;
                    q->hi[a][j] = j < q->nown ? tb[3 + a] : -FLT_MAX;
                } else {
                    q->lo[a][j] = j < q->nchild ? t->node[nd->child + j].lo[a] : FLT_MAX;
                    q->hi[a][j] = j < q->nchild ? t->node[nd->child + j].hi[a] : -FLT_MAX;
                }
            }
    }
    t->qn = qn;
    return GR_OK;
}

/* ---- free boxes: where a batch query may start below the root ---- */

/* A node's free box F: no item outside the node's subtree has a box that
 * meets the interior of F.  So a query whose ball of candidates (radius:
 * the bound from its first best) lies inside F needs only the subtree, and
 * a batch query starts there instead of at the root (the ten levels above
 * a leaf were a third of the node visits).  Built top-down: F of the root
 * is all space; F of a child is its parent's F cut, plane by plane, so
 * that it misses the boxes of its siblings and of the parent's own items
 * (each of which holds every item of its kind outside the child below the
 * parent).  A cut is a face of the obstacle, chosen to keep the most of
 * the child's box grown by a quarter of its size (a heuristic: any choice
 * gives a valid F).  An F that would lose the child's box entirely is
 * empty (lo > hi), as is every F below a node with many own items. */
#define OCT_FREE_OWN 16
#ifndef OCT_FREE_GROW
#define OCT_FREE_GROW 0.1
#endif

typedef struct gr_octree_free oct_free;

/* The measure of F (lo, hi) within the box k (lo, hi): product of the
 * overlaps' extents, 0 when empty. */
static double oct_free_keep(const double f[6], const double k[6])
{
    double v = 1.0;
    int a;
    for (a = 0; a < 3; a++) {
        double l = f[a] > k[a] ? f[a] : k[a], h = f[3 + a] < k[3 + a] ? f[3 + a] : k[3 + a];
        v *= h > l ? h - l : 0.0;
    }
    return v;
}

/* Cut f (double copy of float faces) so that its interior misses the box
 * o (float lo, hi); keeps the most of k.  Returns 0 when nothing of k is
 * left. */
static int oct_free_cut(double f[6], const double k[6], const float ol[3], const float oh[3])
{
    double best = -1.0, g[6];
    int a, side, ba = -1, bs = 0;
    for (a = 0; a < 3; a++)
        if (!((double)ol[a] < f[3 + a] && (double)oh[a] > f[a]))
            return 1; /* already apart */
    for (a = 0; a < 3; a++)
        for (side = 0; side < 2; side++) {
            double keep;
            memcpy(g, f, sizeof g);
            if (side == 0)
                g[3 + a] = (double)ol[a] < g[3 + a] ? (double)ol[a] : g[3 + a];
            else
                g[a] = (double)oh[a] > g[a] ? (double)oh[a] : g[a];
            keep = oct_free_keep(g, k);
            if (keep > best) {
                best = keep;
                ba = a;
                bs = side;
            }
        }
    if (!(best > 0.0))
        return 0;
    if (bs == 0)
        f[3 + ba] = (double)ol[ba] < f[3 + ba] ? (double)ol[ba] : f[3 + ba];
    else
        f[ba] = (double)oh[ba] > f[ba] ? (double)oh[ba] : f[ba];
    return 1;
}

static void oct_free_child(const gr_octree *t, const oct_qnode *q, const oct_free *fp, int j,
                           oct_free *fc)
{
    double f[6], k[6], m = 0.0;
    int a, i, ok = 1;
    for (a = 0; a < 3; a++) {
        double e = (double)q->hi[a][j] - (double)q->lo[a][j];
        m = e > m ? e : m;
    }
    m *= OCT_FREE_GROW;
    for (a = 0; a < 3; a++) {
        double l = (double)q->lo[a][j], h = (double)q->hi[a][j];
        f[a] = (double)fp->lo[a];
        f[3 + a] = (double)fp->hi[a];
        k[a] = l - m;
        k[3 + a] = h + m;
    }
    if (fp->lo[0] > fp->hi[0] || q->nown > OCT_FREE_OWN)
        ok = 0;
    for (i = 0; ok && i < q->nchild; i++) {
        float ol[3], oh[3];
        if (i == j)
            continue;
        for (a = 0; a < 3; a++) {
            ol[a] = q->lo[a][i];
            oh[a] = q->hi[a][i];
        }
        ok = oct_free_cut(f, k, ol, oh);
    }
    for (i = 0; ok && i < q->nown; i++) {
        const float *bx = t->tb + 6 * (size_t)(q->begin + i);
        ok = oct_free_cut(f, k, bx, bx + 3);
    }
    for (a = 0; a < 3; a++) { /* faces of float boxes or infinities: exact */
        fc->lo[a] = ok ? (float)f[a] : HUGE_VALF;
        fc->hi[a] = ok ? (float)f[3 + a] : -HUGE_VALF;
    }
}

static int oct_free_boxes(gr_ctx *ctx, gr_octree *t)
{
    oct_free *fr;
    int32_t i;
    int a, j;
    fr = (oct_free *)gr_alloc(ctx, (size_t)t->nnode, sizeof *fr);
    if (!fr)
        return GR_ENOMEM;
    for (i = 0; i < t->nnode; i++) { /* below the nearest leaves: empty, never read */
        for (a = 0; a < 3; a++) {
            fr[i].lo[a] = HUGE_VALF;
            fr[i].hi[a] = -HUGE_VALF;
        }
        fr[i].parent = -1;
        fr[i].end = t->node[i].end;
    }
    for (a = 0; a < 3; a++) {
        fr[0].lo[a] = -HUGE_VALF;
        fr[0].hi[a] = HUGE_VALF;
    }
    fr[0].parent = -1;
    for (i = 0; i < t->nnode; i++) { /* parents before children (breadth-first) */
        const oct_qnode *q = &t->qn[i];
        for (j = 0; j < q->nchild; j++) {
            /* a nearest leaf stays empty: starting there would save one visit,
             * and leaves are most of the nodes */
            if (t->qn[q->child + j].nchild > 0)
                oct_free_child(t, q, &fr[i], j, &fr[q->child + j]);
            fr[q->child + j].parent = i;
        }
    }
    t->qf = fr;
    return GR_OK;
}

static int oct_build(gr_ctx *ctx, int kind, const double *xyz, const int32_t *tri,
                     int32_t n, gr_octree **out)
{
    oct_builder b;
    gr_octree *t;
    double clo[3], chi[3], side, scale;
    int32_t i;
    int a, rc = GR_OK;
    const char *what = kind == GR_OCTREE_TRIS ? "triangles" : "points";

    if (!ctx)
        return GR_EINVAL;
    if (!out)
        return gr_error(ctx, GR_EINVAL, "octree: no output pointer");
    *out = NULL;
    if (n < 0 || n > (INT32_MAX - 16) / 2)
        return gr_error(ctx, GR_ERANGE, "octree: %ld %s is out of range", (long)n, what);
    if (n > 0 && (!xyz || (kind == GR_OCTREE_TRIS && !tri)))
        return gr_error(ctx, GR_EINVAL, "octree: NULL coordinate or triangle array");
    if (kind == GR_OCTREE_TRIS) {
        size_t j;
        for (j = 0; j < 3 * (size_t)n; j++)
            if (tri[j] < 0)
                return gr_error(ctx, GR_ERANGE, "octree: triangle %ld has node id %ld",
                                (long)(j / 3), (long)tri[j]);
    }
    t = (gr_octree *)gr_calloc(ctx, 1, sizeof *t);
    if (!t)
        return GR_ENOMEM;
    t->kind = kind;
    t->nitem = n;
    t->xyz = xyz;
    t->tri = kind == GR_OCTREE_TRIS ? tri : NULL;
    memset(&b, 0, sizeof b);
    b.ctx = ctx;
    b.t = t;
    t->item = (int32_t *)gr_alloc(ctx, (size_t)n, sizeof *t->item);
    b.key = (uint64_t *)gr_alloc(ctx, (size_t)n, sizeof *b.key);
    b.key2 = (uint64_t *)gr_alloc(ctx, (size_t)n, sizeof *b.key2);
    b.id2 = (int32_t *)gr_alloc(ctx, (size_t)n, sizeof *b.id2);
    b.level = (uint8_t *)gr_alloc(ctx, (size_t)n, 1);
    b.level2 = (uint8_t *)gr_alloc(ctx, (size_t)n, 1);
    if (!t->item || !b.key || !b.key2 || !b.id2 || !b.level || !b.level2) {
        rc = GR_ENOMEM;
        goto done;
    }

    /* centres' bounding cube; coordinates must be finite */
    for (a = 0; a < 3; a++) {
        clo[a] = t->lo[a] = HUGE_VAL;
        chi[a] = t->hi[a] = -HUGE_VAL;
    }
    for (i = 0; i < n; i++) {
        double l[3], h[3], c, v[9], fin = 0.0;
        if (kind == GR_OCTREE_TRIS) {
            gr_octree_tri_xyz(t, i, v);
            for (a = 0; a < 9; a++)
                fin += v[a] - v[a]; /* NaN if any is NaN or infinite */
        } else {
            const double *x = xyz + 3 * (size_t)i;
            fin = (x[0] - x[0]) + (x[1] - x[1]) + (x[2] - x[2]);
        }
        if (fin != 0.0) {
            rc = gr_error(ctx, GR_EGEOM, "octree: %s %ld has a non-finite coordinate",
                          kind == GR_OCTREE_TRIS ? "triangle" : "point", (long)i);
            goto done;
        }
        oct_item_box(t, i, l, h);
        for (a = 0; a < 3; a++) {
            c = 0.5 * l[a] + 0.5 * h[a];
            if (c < clo[a]) clo[a] = c;
            if (c > chi[a]) chi[a] = c;
            if (l[a] < t->lo[a]) t->lo[a] = l[a];
            if (h[a] > t->hi[a]) t->hi[a] = h[a];
        }
    }
    side = 0.0;
    for (a = 0; a < 3; a++)
        if (n > 0 && chi[a] - clo[a] > side)
            side = chi[a] - clo[a];
    if (!(side > 0.0 && side < HUGE_VAL))
        side = 1.0; /* all centres equal (or a span that overflows) */
    scale = ldexp(1.0, GR_OCTREE_MAXDEPTH) / side;

    /* Morton keys and levels */
    for (i = 0; i < n; i++) {
        double l[3], h[3], ext = 0.0, cell = side;
        uint64_t q[3];
        int lev = 0;
        oct_item_box(t, i, l, h);
        for (a = 0; a < 3; a++) {
            double c = 0.5 * l[a] + 0.5 * h[a], f = (c - clo[a]) * scale;
            q[a] = f <= 0.0 ? 0 : f >= 2097151.0 ? 2097151u : (uint64_t)f;
            if (h[a] - l[a] > ext)
                ext = h[a] - l[a];
        }
        b.key[i] = oct_spread(q[0]) << 2 | oct_spread(q[1]) << 1 | oct_spread(q[2]);
        if (ext == 0.0)
            lev = GR_OCTREE_MAXDEPTH;
        else
            while (lev < GR_OCTREE_MAXDEPTH && ext <= 0.5 * cell) {
                cell *= 0.5;
                lev++;
            }
        b.level2[i] = (uint8_t)lev;
        t->item[i] = i;
    }
    oct_radix_sort(b.key, t->item, b.key2, b.id2, (size_t)n);
    for (i = 0; i < n; i++)
        b.level[i] = b.level2[t->item[i]];

    b.cap = n / 4 + 16;
    t->node = (gr_octree_node *)gr_alloc(ctx, (size_t)b.cap, sizeof *t->node);
    if (!t->node) {
        rc = GR_ENOMEM;
        goto done;
    }
    rc = oct_split_all(&b, kind == GR_OCTREE_TRIS ? OCT_LEAF_TRIS : OCT_LEAF_POINTS);
    if (rc)
        goto done;
    /* scratch no longer needed: free before the bottom-up passes */
    gr_free(ctx, b.key);
    b.key = NULL;
    gr_free(ctx, b.key2);
    b.key2 = NULL;
    gr_free(ctx, b.id2);
    b.id2 = NULL;
    gr_free(ctx, b.level);
    b.level = NULL;
    gr_free(ctx, b.level2);
    b.level2 = NULL;
    if (t->nnode < b.cap)
        (void)gr_realloc(ctx, (void **)&t->node, (size_t)t->nnode, sizeof *t->node);

    if (kind == GR_OCTREE_TRIS) {
        rc = oct_tri_records(ctx, t);
        if (rc)
            goto done;
    }
    oct_boxes(t);
    if (kind == GR_OCTREE_TRIS)
        rc = oct_qnodes(ctx, t);
    if (kind == GR_OCTREE_TRIS && rc == GR_OK)
        rc = oct_free_boxes(ctx, t);
done:
    gr_free(ctx, b.key);
    gr_free(ctx, b.key2);
    gr_free(ctx, b.id2);
    gr_free(ctx, b.level);
    gr_free(ctx, b.level2);
    if (rc) {
        gr_octree_free(ctx, t);
        return rc;
    }
    *out = t;
    return GR_OK;
}

int gr_octree_build_tris(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                         gr_octree **out)
{
    return oct_build(ctx, GR_OCTREE_TRIS, xyz, tri, ntri, out);
}

int gr_octree_build_points(gr_ctx *ctx, const double *xyz, int32_t n, gr_octree **out)
{
    return oct_build(ctx, GR_OCTREE_POINTS, xyz, NULL, n, out);
}

void gr_octree_free(gr_ctx *ctx, gr_octree *t)
{
    if (!ctx || !t)
        return;
    gr_free(ctx, t->node);
    gr_free(ctx, t->item);
    gr_free(ctx, t->wn);
    gr_free(ctx, t->qn_mem);
    gr_free(ctx, (void *)t->qf);
    gr_free(ctx, t->tv);
    gr_free(ctx, t->tb);
    gr_free(ctx, t->tq_mem);
    gr_free(ctx, t);
}

/* ---- queries ---- */

typedef struct oct_entry {
    int32_t node;
    double d2;
} oct_entry;

/* Push the children of nd whose box distance is within lim, farthest
 * first so that the nearest is popped next. */
static int oct_push_children(const gr_octree *t, const gr_octree_node *nd, const double p[3],
                             double lim, oct_entry *stack, int sp)
{
    oct_entry c[8], e;
    int nc = 0, j, k;
    for (j = 0; j < nd->nchild; j++) {
        double d2 = oct_box_d2(&t->node[nd->child + j], p);
        if (d2 > lim)
            continue;
        e.node = nd->child + j;
        e.d2 = d2;
        for (k = nc; k > 0 && c[k - 1].d2 < d2; k--) /* descending */
            c[k] = c[k - 1];
        c[k] = e;
        nc++;
    }
    for (j = 0; j < nc; j++)
        stack[sp++] = c[j];
    return sp;
}

/* A node to visit, with the squared distance to its box. */
typedef struct oct_qentry {
    double d2;
    int32_t node;
} oct_qentry;

/* A nearest query's point, also as floats below and above it (pl <= p <= pu) when the
 * float box distances are safe (fl): every coordinate of the tree and of p
 * within 2^60, so no square overflows a float. */
typedef struct oct_qpoint {
    const double *p;
    float pl[3], pu[3];
    int fl;
} oct_qpoint;

typedef struct oct_best {
    int32_t id;
    int unscaled; /* gr_closest_point_tri needs no scaling (closest.h) */
    double d, lim, cp[3];
    double slack; /* of the plane and edge bound (oct_tri_lb2) */
    int32_t hint; /* a triangle already counted in (d, id) */
    int32_t hpos; /* its item position (-1: none or unknown) */
    int32_t pos;  /* item position of id (-1: none) */
} oct_best;

/* Squared distance from p to a float box (exact gaps, rounded squares:
 * the query's relative slack covers them); scalar double is cheaper here
 * than the float lanes of oct_gaps4. */
static double oct_tri_box_d2(const float *bx, const double p[3])
{
    double u0 = (double)bx[0] - p[0], w0 = p[0] - (double)bx[3];
    double u1 = (double)bx[1] - p[1], w1 = p[1] - (double)bx[4];
    double u2 = (double)bx[2] - p[2], w2 = p[2] - (double)bx[5];
    u0 = u0 > w0 ? u0 : w0;
    u1 = u1 > w1 ? u1 : w1;
    u2 = u2 > w2 ? u2 : w2;
    u0 = u0 + fabs(u0); /* 2 max(u, 0) */
    u1 = u1 + fabs(u1);
    u2 = u2 + fabs(u2);
    return 0.25 * (u0 * u0 + u1 * u1 + u2 * u2);
}

/* Triangle k, whose box is within lim, against the best so far: the
 * plane and edge bound (on pp, the caller's private copy of p), then the
 * exact distance from the coordinate copy; the limit after it. */
static double oct_try_tri(const gr_octree *t, int32_t k, const double *p, const double *pp,
                          double slack, int unscaled, double lim, oct_best *b)
{
    const double *v = t->tv + 9 * (size_t)k;
    double d, cp[3];
    int32_t id;
    if (unscaled && oct_tri_lb2(t->tq + OCT_TQ * (size_t)k, pp, slack) > lim)
        return lim;
    id = t->item[k];
    if (id == b->hint)
        return lim;
    d = unscaled ? gr_closest_point_tri_unscaled(p, v, cp) : gr_closest_point_tri(p, v, cp);
    if (d < b->d || (d == b->d && id < b->id)) {
        b->d = d;
        b->id = id;
        b->pos = k;
        lim = b->lim = oct_limit(t, d * d);
        b->cp[0] = cp[0];
        b->cp[1] = cp[1];
        b->cp[2] = cp[2];
    }
    return lim;
}

/* Own triangles of a node against the best so far: the float box first
 * (rounded outwards, so the bound is a lower one), then the plane and
 * edge bound, then the exact distance from the coordinate copy. */
static void oct_scan_tris(const gr_octree *t, int32_t begin, int32_t n, const oct_qpoint *qp,
                          oct_best *b)
{
    const float *bx = t->tb + 6 * (size_t)begin;
    const double *p = qp->p;
    /* private copies: the stores into b could alias p, which the box and
     * bound tests would then reload for every triangle */
    const double pp[3] = {p[0], p[1], p[2]}, slack = b->slack;
    const int unscaled = b->unscaled;
    const int32_t hpos = b->hpos;
    double lim = b->lim;
    int32_t k;
    for (k = begin; k < begin + n; k++, bx += 6) {
        if (oct_tri_box_d2(bx, pp) > lim || k == hpos) /* the hint: counted */
            continue;
        lim = oct_try_tri(t, k, p, pp, slack, unscaled, lim, b);
    }
}

/* Lower bounds on the squared distances of p to the children's boxes.
 * Float path: gaps from the outward-rounded point, each of the six
 * roundings errs by at most 2^-24 relative (and underflow only lowers a
 * bound), so shrinking by 2^-20 keeps them lower bounds; twice 8 lanes of
 * 4.  Double path: exact gaps, rounded squares (the query's relative
 * slack covers them). */
/* The float path of oct_child_gaps for children j0 .. j0 + 3 (one
 * 4-lane vector per operation). */
static void oct_gaps4(const oct_qnode *q, const oct_qpoint *qp, int j0, double g2[4])
{
    const float *lx = q->lo[0] + j0, *ly = q->lo[1] + j0, *lz = q->lo[2] + j0;
    const float *hx = q->hi[0] + j0, *hy = q->hi[1] + j0, *hz = q->hi[2] + j0;
    const float ux = qp->pu[0], uy = qp->pu[1], uz = qp->pu[2];
    const float vx = qp->pl[0], vy = qp->pl[1], vz = qp->pl[2];
    float f2[4];
    int j;
    for (j = 0; j < 4; j++) {
        float x0 = lx[j] - ux, x1 = vx - hx[j];
        float y0 = ly[j] - uy, y1 = vy - hy[j];
        float z0 = lz[j] - uz, z1 = vz - hz[j];
        float gx = (x0 + fabsf(x0)) + (x1 + fabsf(x1)); /* twice the gap */
        float gy = (y0 + fabsf(y0)) + (y1 + fabsf(y1));
        float gz = (z0 + fabsf(z0)) + (z1 + fabsf(z1));
        f2[j] = gx * gx + gy * gy + gz * gz;
    }
    for (j = 0; j < 4; j++)
        g2[j] = (double)f2[j] * (0.25 - 0x1p-22);
}

static void oct_child_gaps(const oct_qnode *q, int n, const oct_qpoint *qp, double g2[8])
{
    int j, a;
    if (qp->fl) {
        int h, nh = n > 4 ? 2 : 1;
        for (h = 0; h < nh; h++) /* one call site: inlined */
            oct_gaps4(q, qp, 4 * h, g2 + 4 * h);
        return;
    }
    for (j = 0; j < 8; j++)
        g2[j] = 0.0;
    for (a = 0; a < 3; a++) {
        const float *lo = q->lo[a], *hi = q->hi[a];
        double pa = qp->p[a];
        for (j = 0; j < 8; j++) {
            double x = (double)lo[j] - pa, y = pa - (double)hi[j];
            double u = (x + fabs(x)) + (y + fabs(y)); /* twice the gap, exactly */
            g2[j] += u * u;
        }
    }
    for (j = 0; j < 8; j++)
        g2[j] *= 0.25;
}

/* A leaf's triangles (tbox) against the best so far: the eight box
 * distances in one loop (lower bounds, as the children's), then as
 * oct_scan_tris. */
static void oct_scan_leaf(const gr_octree *t, const oct_qnode *q, const oct_qpoint *qp,
                          oct_best *b)
{
    const double *p = qp->p;
    const double pp[3] = {p[0], p[1], p[2]}, slack = b->slack;
    const int unscaled = b->unscaled;
    const int32_t hpos = b->hpos;
    double g2[8], lim = b->lim;
    int32_t j;
    oct_child_gaps(q, q->nown, qp, g2);
    for (j = 0; j < q->nown; j++) {
        int32_t k = q->begin + j;
        if (g2[j] > lim || k == hpos) /* the hint: counted */
            continue;
        lim = oct_try_tri(t, k, p, pp, slack, unscaled, lim, b);
    }
}

/* Push the children of node i within lim, the nearest last so that it is
 * popped next. */
static int oct_push_qchildren(const gr_octree *t, int32_t i, const oct_qpoint *qp, double lim,
                              oct_qentry *stack, int sp)
{
    const oct_qnode *q = &t->qn[i];
    double g2[8], best;
    int j, top, n = q->nchild, sp0 = sp;
    oct_child_gaps(q, n, qp, g2);
    for (j = 0; j < n; j++) { /* no branch on the (unpredictable) test */
        stack[sp].d2 = g2[j];
        stack[sp].node = q->child + j;
        sp += !(g2[j] > lim); /* NaN (a box beyond float range) is kept */
    }
    if (sp - sp0 < 2)
        return sp;
    top = sp0;
    best = stack[sp0].d2;
    for (j = sp0 + 1; j < sp; j++) {
        int lt = stack[j].d2 < best;
        top = lt ? j : top;
        best = lt ? stack[j].d2 : best;
    }
    if (top != sp - 1) {
        oct_qentry x = stack[top];
        stack[top] = stack[sp - 1];
        stack[sp - 1] = x;
    }
    return sp;
}

int32_t gr_octree_nearest_tri(const gr_octree *t, const double p[3], double closest[3],
                              double *dist)
{
    return gr_octree_nearest_tri_from(t, p, -1, closest, dist);
}

/* The start of a nearest query at a finite p: the point's float
 * roundings and the best so far, the hint triangle when there is one. */
static void oct_query_init(const gr_octree *t, const double p[3], int32_t hint,
                           const double *hv, int32_t hpos, oct_qpoint *qpo, oct_best *bo)
{
    oct_qpoint qp;
    oct_best b;
    double pm;
    int a;
    b.id = b.hint = -1;
    b.d = b.lim = HUGE_VAL;
    b.cp[0] = b.cp[1] = b.cp[2] = 0.0;
    pm = fabs(p[0]) > fabs(p[1]) ? fabs(p[0]) : fabs(p[1]);
    pm = pm > fabs(p[2]) ? pm : fabs(p[2]);
    b.unscaled = t->unscaled && pm >= GR_CLOSEST_SAFE_LO && pm <= GR_CLOSEST_SAFE_HI;
    b.slack = t->qslack > pm * 0x1p-36 ? t->qslack : pm * 0x1p-36;
    b.pos = b.hpos = -1;
    if (hv) { /* a first best: prunes from the root down */
        double cp[3], d;
        d = b.unscaled ? gr_closest_point_tri_unscaled(p, hv, cp) : gr_closest_point_tri(p, hv, cp);
        b.id = b.hint = hint;
        b.pos = b.hpos = hpos;
        b.d = d;
        b.lim = oct_limit(t, d * d);
        b.cp[0] = cp[0];
        b.cp[1] = cp[1];
        b.cp[2] = cp[2];
    }
    qp.p = p;
    qp.fl = t->fsafe && pm <= OCT_FLOAT_SAFE;
    for (a = 0; a < 3; a++) { /* a float or two outside p: branch-free */
        qp.pl[a] = -oct_up_fast(-p[a]);
        qp.pu[a] = oct_up_fast(p[a]);
    }
    *qpo = qp;
    *bo = b;
}

static void oct_query_end(const oct_best *b, double closest[3], double *dist)
{
    if (closest && b->id >= 0) {
        closest[0] = b->cp[0];
        closest[1] = b->cp[1];
        closest[2] = b->cp[2];
    }
    if (dist)
        *dist = b->d;
}

static int oct_finite3(const double p[3])
{
    return p[0] - p[0] + p[1] - p[1] + p[2] - p[2] == 0.0;
}

/* Depth-first from node s (the root, or a node whose free box holds the
 * ball of candidates), nearest child first. */
static void oct_walk(const gr_octree *t, int32_t s, const oct_qpoint *qp, oct_best *b)
{
    oct_qentry stack[GR_OCTREE_STACK];
    int sp;
    if (t->qn[s].nown > 0)
        oct_scan_tris(t, t->qn[s].begin, t->qn[s].nown, qp, b);
    sp = oct_push_qchildren(t, s, qp, b->lim, stack, 0);
    while (sp > 0) {
        const oct_qentry e = stack[--sp];
        const oct_qnode *q;
        if (e.d2 > b->lim)
            continue;
        q = &t->qn[e.node];
        if (q->tbox)
            oct_scan_leaf(t, q, qp, b);
        else if (q->nown > 0)
            oct_scan_tris(t, q->begin, q->nown, qp, b);
        if (q->nchild > 0)
            sp = oct_push_qchildren(t, e.node, qp, b->lim, stack, sp);
    }
}

int32_t gr_octree_nearest_tri_from(const gr_octree *t, const double p[3], int32_t hint,
                                   double closest[3], double *dist)
{
    oct_qpoint qp;
    oct_best b;
    double v[9];
    if (dist)
        *dist = HUGE_VAL;
    if (!t || !p || t->kind != GR_OCTREE_TRIS || t->nitem == 0)
        return -1;
    if (!oct_finite3(p))
        return -1; /* NaN or infinite: no triangle is nearer than another */
    if (hint >= 0 && hint < t->nitem) {
        gr_octree_tri_xyz(t, hint, v);
        oct_query_init(t, p, hint, v, -1, &qp, &b);
    } else {
        oct_query_init(t, p, -1, NULL, -1, &qp, &b);
    }
    oct_walk(t, 0, &qp, &b);
    oct_query_end(&b, closest, dist);
    return b.id;
}

/* ---- batches of nearest queries ---- */

/* Whether the ball about p of radius r lies inside node s's free box
 * (strictly, with room for the rounding of the differences). */
static int oct_free_fits(const gr_octree *t, int32_t s, const double p[3], double r)
{
    const oct_free *f = &t->qf[s];
    return p[0] - (double)f->lo[0] > r && (double)f->hi[0] - p[0] > r &&
           p[1] - (double)f->lo[1] > r && (double)f->hi[1] - p[1] > r &&
           p[2] - (double)f->lo[2] > r && (double)f->hi[2] - p[2] > r;
}

/* The node to start from: up from s while the ball does not fit, then
 * down along the path to item position pos while it does. */
static int32_t oct_free_start(const gr_octree *t, int32_t s, int32_t pos, const double p[3],
                              double r)
{
    while (s > 0 && !oct_free_fits(t, s, p, r))
        s = t->qf[s].parent;
    for (;;) {
        const oct_qnode *q = &t->qn[s];
        int32_t c = -1;
        int j;
        for (j = 0; j < q->nchild; j++)
            if (pos < t->qf[q->child + j].end) {
                c = q->child + j;
                break;
            }
        if (c < 0 || pos < t->qn[c].begin || !oct_free_fits(t, c, p, r))
            return s;
        s = c;
    }
}

void gr_octree_nearest_run(const gr_octree *t, const double *p, const int32_t *order,
                           int32_t n, int32_t *id, double *closest, double *dist)
{
    int32_t k, pos = -1, s = 0;
    if (!t || t->kind != GR_OCTREE_TRIS || t->nitem == 0) {
        for (k = 0; k < n; k++) {
            size_t i = (size_t)order[k];
            if (id)
                id[i] = -1;
            if (dist)
                dist[i] = HUGE_VAL;
        }
        return;
    }
    for (k = 0; k < n; k++) {
        size_t i = (size_t)order[k];
        const double *x = p + 3 * i;
        double d = HUGE_VAL;
        int32_t r = -1;
        if (k + 8 < n) /* the points are scattered in memory: ask early */
            OCT_PREFETCH(p + 3 * (size_t)order[k + 8]);
        if (oct_finite3(x)) {
            oct_best b;
            oct_qpoint qp;
            if (pos >= 0) { /* the previous answer, from the records: in the cache */
                oct_query_init(t, x, t->item[pos], t->tv + 9 * (size_t)pos, pos, &qp, &b);
                /* the candidates' ball, grown by more than the rounding */
                s = oct_free_start(t, s, pos, x, sqrt(b.lim) * (1.0 + 0x1p-40));
            } else {
                oct_query_init(t, x, -1, NULL, -1, &qp, &b);
                s = 0;
            }
            oct_walk(t, s, &qp, &b);
            oct_query_end(&b, closest ? closest + 3 * i : NULL, &d);
            r = b.id;
            pos = b.pos;
        }
        if (id)
            id[i] = r;
        if (dist)
            dist[i] = d;
    }
}

/* Max-heap on (d2, id) in d2[0..m), id[0..m). */
static int oct_heap_less(double da, int32_t ia, double db, int32_t ib)
{
    return da < db || (da == db && ia < ib);
}

static void oct_heap_down(double *d2, int32_t *id, int32_t m, int32_t i)
{
    for (;;) {
        int32_t l = 2 * i + 1, r = l + 1, g = i;
        double td;
        int32_t ti;
        if (l < m && oct_heap_less(d2[g], id[g], d2[l], id[l])) g = l;
        if (r < m && oct_heap_less(d2[g], id[g], d2[r], id[r])) g = r;
        if (g == i)
            return;
        td = d2[i], d2[i] = d2[g], d2[g] = td;
        ti = id[i], id[i] = id[g], id[g] = ti;
        i = g;
    }
}

static void oct_heap_up(double *d2, int32_t *id, int32_t i)
{
    while (i > 0) {
        int32_t pa = (i - 1) / 2;
        double td;
        int32_t ti;
        if (!oct_heap_less(d2[pa], id[pa], d2[i], id[i]))
            return;
        td = d2[i], d2[i] = d2[pa], d2[pa] = td;
        ti = id[i], id[i] = id[pa], id[pa] = ti;
        i = pa;
    }
}

int32_t gr_octree_knn_points(const gr_octree *t, const double p[3], int32_t k, int32_t *idx,
                             double *dist)
{
    oct_entry stack[GR_OCTREE_STACK];
    int sp = 0;
    int32_t m = 0, j;
    double lim = HUGE_VAL;
    if (!t || !p || !idx || !dist || k <= 0 || t->kind != GR_OCTREE_POINTS || t->nitem == 0)
        return 0;
    stack[sp].node = 0;
    stack[sp++].d2 = oct_box_d2(&t->node[0], p);
    while (sp > 0) {
        const oct_entry e = stack[--sp];
        const gr_octree_node *nd = &t->node[e.node];
        if (e.d2 > lim)
            continue;
        for (j = nd->begin; j < nd->own_end; j++) {
            int32_t id = t->item[j];
            const double *x = t->xyz + 3 * (size_t)id;
            double dx = x[0] - p[0], dy = x[1] - p[1], dz = x[2] - p[2];
            double d2 = dx * dx + dy * dy + dz * dz;
            if (m < k) {
                dist[m] = d2;
                idx[m] = id;
                oct_heap_up(dist, idx, m);
                m++;
            } else if (oct_heap_less(d2, id, dist[0], idx[0])) {
                dist[0] = d2;
                idx[0] = id;
                oct_heap_down(dist, idx, m, 0);
            } else {
                continue;
            }
            if (m == k)
                lim = oct_limit(t, dist[0]);
        }
        sp = oct_push_children(t, nd, p, lim, stack, sp);
    }
    for (j = m - 1; j > 0; j--) { /* heap sort: ascending */
        double td = dist[0];
        int32_t ti = idx[0];
        dist[0] = dist[j], idx[0] = idx[j];
        dist[j] = td, idx[j] = ti;
        oct_heap_down(dist, idx, j, 0);
    }
    for (j = 0; j < m; j++)
        dist[j] = sqrt(dist[j]);
    return m;
}

int gr_octree_box_tris(const gr_octree *t, const double lo[3], const double hi[3],
                       gr_octree_visit_fn fn, void *user)
{
    int32_t stack[GR_OCTREE_STACK];
    int sp = 0, a;
    int32_t k, j;
    if (!t || !lo || !hi || !fn)
        return GR_EINVAL;
    if (t->nitem == 0)
        return 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const gr_octree_node *nd = &t->node[stack[--sp]];
        for (a = 0; a < 3; a++)
            if (!((double)nd->lo[a] <= hi[a] && (double)nd->hi[a] >= lo[a]))
                break;
        if (a < 3)
            continue;
        for (k = nd->begin; k < nd->own_end; k++) {
            double l[3], h[3];
            oct_item_box(t, t->item[k], l, h);
            for (a = 0; a < 3; a++)
                if (!(l[a] <= hi[a] && h[a] >= lo[a]))
                    break;
            if (a == 3 && fn(user, t->item[k]))
                return 1;
        }
        for (j = 0; j < nd->nchild; j++)
            stack[sp++] = nd->child + j;
    }
    return 0;
}

/* Does the segment p + s d, s in [0,1], meet the node box grown by pad?
 * Conservative: pad covers the rounding of the slab parameters. */
static int oct_seg_box(const gr_octree_node *nd, const double p[3], const double d[3],
                       double pad)
{
    double s0 = 0.0, s1 = 1.0;
    int a;
    for (a = 0; a < 3; a++) {
        double lo = (double)nd->lo[a] - pad, hi = (double)nd->hi[a] + pad;
        if (d[a] == 0.0) {
            if (p[a] < lo || p[a] > hi)
                return 0;
        } else {
            double sa = (lo - p[a]) / d[a], sb = (hi - p[a]) / d[a];
            if (sa > sb) {
                double x = sa;
                sa = sb;
                sb = x;
            }
            if (sa > s0) s0 = sa;
            if (sb < s1) s1 = sb;
            if (s0 > s1)
                return 0;
        }
    }
    return 1;
}

int gr_octree_segment_walk(const gr_octree *t, const double p[3], const double q[3],
                           gr_octree_seg_fn fn, void *user)
{
    int32_t stack[GR_OCTREE_STACK];
    int sp = 0, a;
    int32_t k, j;
    double d[3], slo[3], shi[3], pad = 0.0;
    if (!t || !p || !q || !fn || t->kind != GR_OCTREE_TRIS)
        return GR_EINVAL;
    if (t->nitem == 0)
        return 0;
    for (a = 0; a < 3; a++) {
        d[a] = q[a] - p[a];
        slo[a] = p[a] < q[a] ? p[a] : q[a];
        shi[a] = p[a] < q[a] ? q[a] : p[a];
        pad += fabs(p[a]) + fabs(q[a]);
    }
    pad = ldexp(pad, -30);
    stack[sp++] = 0;
    while (sp > 0) {
        const gr_octree_node *nd = &t->node[stack[--sp]];
        if (!oct_seg_box(nd, p, d, pad))
            continue;
        for (k = nd->begin; k < nd->own_end; k++) {
            int32_t id = t->item[k];
            double v[9];
            gr_seg_hit hit;
            gr_octree_tri_xyz(t, id, v);
            for (a = 0; a < 3; a++) { /* exact reject on boxes */
                double l = v[a], h = v[a];
                if (v[3 + a] < l) l = v[3 + a];
                if (v[3 + a] > h) h = v[3 + a];
                if (v[6 + a] < l) l = v[6 + a];
                if (v[6 + a] > h) h = v[6 + a];
                if (h < slo[a] || l > shi[a])
                    break;
            }
            if (a < 3)
                continue;
            if (gr_seg_tri(p, q, v, &hit) != GR_SEG_MISS && fn(user, id, &hit))
                return 1;
        }
        for (j = 0; j < nd->nchild; j++)
            stack[sp++] = nd->child + j;
    }
    return 0;
}

typedef struct oct_seg_visit {
    gr_octree_visit_fn fn;
    void *user;
} oct_seg_visit;

static int oct_seg_forward(void *user, int32_t tri, const gr_seg_hit *hit)
{
    const oct_seg_visit *v = (const oct_seg_visit *)user;
    (void)hit;
    return v->fn(v->user, tri);
}

int gr_octree_segment_tris(const gr_octree *t, const double p[3], const double q[3],
                           gr_octree_visit_fn fn, void *user)
{
    oct_seg_visit v;
    if (!fn)
        return GR_EINVAL;
    v.fn = fn;
    v.user = user;
    return gr_octree_segment_walk(t, p, q, oct_seg_forward, &v);
}
