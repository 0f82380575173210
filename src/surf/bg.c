/* bg.c - background surface analysis for the surface mesher.
 *
 * Edges come from the facet sides grouped by their lower node.  An edge
 * is a ridge when it is open (one facet), non-manifold (three or more), a
 * zone border, or when the normals of its two facets differ by more than
 * the feature angle.  A
 * corner is a node where other than two ridge edges meet, where the two
 * ridge edges turn by more than the feature angle, or where the zones on
 * the two sides change; a closed ridge loop without one gets its first node
 * as corner.  Ridge edges chained between corners form the curves; facets
 * connected across non-ridge edges form the patches, each with its own
 * octree for projection, built when a projection first needs it: the walk
 * of gr_bg_project_near answers most, and on a fine background the
 * octree cost more than the rest of the analysis. */
#include "surf/bg.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"

/* gr_orient2d's filter constants (geom/predicates.c) */
#define BG_O2_EPS (1.0 / 9007199254740992.0)
#define BG_O2_FILTER ((3.0 + 16.0 * BG_O2_EPS) * BG_O2_EPS)
#define BG_O2_TINY 0x1p-1018

/* Unit normal of facet t (0 when zero-area); returns 1 when the facet is
 * exactly collinear: every coordinate-plane projection has zero orient2d
 * (the plane across the largest normal component first, nonzero for all
 * but slivers). */
static int bg_normal(const double *x, const int32_t *t, double n[3])
{
    const double *p[3];
    double u[3], v[3], len;
    int k, first;
    for (k = 0; k < 3; k++)
        p[k] = x + 3 * t[k];
    for (k = 0; k < 3; k++) {
        u[k] = p[1][k] - p[0][k];
        v[k] = p[2][k] - p[0][k];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    first = fabs(n[0]) >= fabs(n[1]) ? (fabs(n[0]) >= fabs(n[2]) ? 0 : 2)
                                     : (fabs(n[1]) >= fabs(n[2]) ? 1 : 2);
    for (k = 0; k < 3; k++)
        n[k] = len > 0 ? n[k] / len : 0.0;
    { /* gr_orient2d's one-branch filter on the first plane, inline (the
       * same operations: where it decides, gr_orient2d is that nonzero) */
        int iu = first == 2 ? 0 : first + 1, iv = iu == 2 ? 0 : iu + 1;
        double l = (p[0][iu] - p[2][iu]) * (p[1][iv] - p[2][iv]);
        double r = (p[0][iv] - p[2][iv]) * (p[1][iu] - p[2][iu]);
        if (fabs(l - r) > BG_O2_FILTER * (fabs(l) + fabs(r) + 2.0 * BG_O2_TINY))
            return 0;
    }
    for (k = 0; k < 3; k++) {
        int i = first + k > 2 ? first + k - 3 : first + k;
        int iu = i == 2 ? 0 : i + 1, iv = iu == 2 ? 0 : iu + 1;
        double a[2], b[2], c[2];
        a[0] = p[0][iu], a[1] = p[0][iv];
        b[0] = p[1][iu], b[1] = p[1][iv];
        c[0] = p[2][iu], c[1] = p[2][iv];
        if (gr_orient2d(a, b, c) != 0.0)
            return 0;
    }
    return 1;
}

/* The analysis' per-facet, per-edge and per-node arrays share one block
 * (bg->block), and each temporary lies where a later array will be: fresh
 * memory costs a page fault per page at its first touch (14 us per 4 KB
 * page on the bench machine, more than the writes themselves), so the
 * pages the edge grouping or the union-find used are written again by
 * the edges and the patches instead of new ones.  The block is reserved
 * for the most edges there can be (3 per facet; untouched pages cost
 * nothing) and cut to the arrays at the end.  Offsets in bytes, 8-aligned:
 *   tri_n | tri_edge | edge, edge_tri, edge_nt, edge_ridge, node_kind |
 *   top: tri_patch, patch_tri
 * Temporaries: the grouping's (bg_edges) from `edge` on, the ridge
 * lists' (bg_node_ridges, bg_curves) and the union-find's (in the
 * patch_tri slot) from `top` on. */
typedef struct bg_layout {
    size_t tri_edge, edge, edge_tri, edge_nt, edge_ridge, node_kind, top, patch_tri;
    size_t keep, end; /* the arrays' end; the temporaries' too */
} bg_layout;

static size_t bg_up8(size_t x)
{
    return (x + 7) & ~(size_t)7;
}

/* The layout for nt facets, nn nodes, ne edges and nlist ridge-list
 * entries; end covers every phase's temporaries. */
static void bg_lay(bg_layout *l, size_t nt, size_t nn, size_t ne, size_t nlist)
{
    size_t grouping, lists;
    l->tri_edge = 24 * nt;
    l->edge = bg_up8(l->tri_edge + 12 * nt);
    l->edge_tri = l->edge + 8 * ne + 8;
    l->edge_nt = l->edge_tri + 8 * ne + 8;
    l->edge_ridge = l->edge_nt + 4 * ne + 8;
    l->node_kind = bg_up8(l->edge_ridge + ne + 1);
    l->top = bg_up8(l->node_kind + nn + 1);
    l->patch_tri = bg_up8(l->top + 4 * nt + 4);
    l->keep = l->end = bg_up8(l->patch_tri + 4 * nt + 4);
    /* sh, ptr, first; ptr, list, fill, used */
    grouping = l->edge + 4 * (6 * nt + 2) + 4 * (nn + 2) + 4 * (nn + 1);
    lists = l->top + bg_up8(4 * (nn + 1)) + bg_up8(4 * (nlist + 1)) + bg_up8(4 * (nn + 1)) +
            ne + 1;
    if (grouping > l->end)
        l->end = bg_up8(grouping);
    if (lists > l->end)
        l->end = bg_up8(lists);
}

/* Edges numbered in the order of their first side (facet t, side k),
 * found by grouping the sides by their lower node (counting sort): no
 * hash table, whose random probes dominated large backgrounds.  Each
 * group keeps its sides' upper nodes beside them, and a side finds the
 * group's first with its upper node from a slot per node (the scan of
 * the group before it was 27 M instructions on 394 k facets); the edge
 * arrays are sized by the edges found.  edge_ridge
 * gets BG_UP when the edge's first side runs from its lower node, BG_FLIP
 * when its second runs the same way (for bg_mark_ridges). */
enum { BG_UP = 2, BG_FLIP = 4 };

static void bg_edges(gr_bg *bg, bg_layout *lay)
{
    const gr_mesh *m = bg->m;
    const int32_t *tri = m->tri;
    char *blk = (char *)bg->block;
    int32_t i, t, cap = 3 * m->ntri, nn = m->nnode, ne = 0;
    int32_t *ptr, *sh, *rep, *first;
    /* sh: per slot, the side and its upper node side by side (one write
     * per side where two arrays took two cache misses); rep: per side,
     * the first side of its edge, kept in tri_edge until the last pass
     * puts the edge there (a side's first side is never after it) */
    sh = (int32_t *)(blk + lay->edge);
    ptr = sh + 2 * (size_t)cap + 2;
    first = ptr + (size_t)nn + 2;
    memset(ptr, 0, ((size_t)nn + 2) * sizeof(int32_t));
    bg->tri_edge = (int32_t *)(blk + lay->tri_edge);
    rep = bg->tri_edge;
    for (i = 0; i < cap; i += 3) { /* side k of a facet: nodes k, k + 1 */
        int k;
        for (k = 0; k < 3; k++) {
            int32_t a = tri[i + k], b = tri[i + (k == 2 ? 0 : k + 1)];
            ptr[(a < b ? a : b) + 2]++;
        }
    }
    for (i = 0; i < nn; i++)
        ptr[i + 2] += ptr[i + 1];
    for (i = 0; i < cap; i += 3) { /* in side order: each group ascending */
        int k;
        for (k = 0; k < 3; k++) {
            int32_t a = tri[i + k], b = tri[i + (k == 2 ? 0 : k + 1)];
            int32_t at = ptr[(a < b ? a : b) + 1]++;
            sh[2 * at] = i + k;
            sh[2 * at + 1] = a < b ? b : a;
        }
    }
    /* first side of each (lo, hi) in its group: first[hi], the group's
     * first slot with that upper node (a slot before the group's start is
     * an earlier group's) */
    for (i = 0; i < nn; i++)
        first[i] = -1;
    for (i = 0; i < nn; i++) {
        int32_t j;
        for (j = ptr[i]; j < ptr[i + 1]; j++) {
            int32_t hj = sh[2 * j + 1], l = first[hj];
            if (l >= ptr[i]) {
                rep[sh[2 * j]] = sh[2 * l];
            } else {
                first[hj] = j;
                rep[sh[2 * j]] = sh[2 * j];
                ne++;
            }
        }
    }
    /* the grouping's arrays are dead: the edges take their pages */
    bg_lay(lay, (size_t)m->ntri, (size_t)nn, (size_t)ne, 0);
    bg->edge = (int32_t *)(blk + lay->edge);
    bg->edge_tri = (int32_t *)(blk + lay->edge_tri);
    bg->edge_nt = (int32_t *)(blk + lay->edge_nt);
    bg->edge_ridge = (uint8_t *)(blk + lay->edge_ridge);
    memset(bg->edge_nt, 0, (size_t)ne * sizeof(int32_t));
    for (t = 0, i = 0; t < m->ntri; t++) {
        int k;
        for (k = 0; k < 3; k++, i++) {
            int32_t e, a = tri[i], b = tri[k == 2 ? i - 2 : i + 1], r = rep[i];
            if (r == i) {
                e = bg->nedge++;
                bg->edge[2 * e] = a < b ? a : b;
                bg->edge[2 * e + 1] = a < b ? b : a;
                bg->edge_tri[2 * e] = bg->edge_tri[2 * e + 1] = -1;
                bg->edge_ridge[e] = a < b ? BG_UP : 0;
            } else {
                e = bg->tri_edge[r]; /* r < i: already its edge */
                if (bg->edge_nt[e] == 1 && (a < b) == ((bg->edge_ridge[e] & BG_UP) != 0))
                    bg->edge_ridge[e] |= BG_FLIP;
            }
            if (bg->edge_nt[e] < 2)
                bg->edge_tri[2 * e + bg->edge_nt[e]] = t;
            bg->edge_nt[e]++;
            bg->tri_edge[i] = e;
        }
    }
}

/* edge_ridge: 1 on a ridge, else 0 (it held bg_edges' BG_UP, BG_FLIP). */
static void bg_mark_ridges(gr_bg *bg, double feature_deg)
{
    const gr_mesh *m = bg->m;
    double cosf = cos(feature_deg * 3.14159265358979323846 / 180.0);
    int32_t e;
    bg->first_open = bg->first_nonmanifold = bg->first_inconsistent = -1;
    for (e = 0; e < bg->nedge; e++) {
        int32_t t0 = bg->edge_tri[2 * e], t1 = bg->edge_tri[2 * e + 1];
        const double *n0, *n1;
        double d;
        /* both sides in one facet (a repeated node) count as a flip */
        int flip = (bg->edge_ridge[e] & BG_FLIP) != 0 || t0 == t1;
        bg->edge_ridge[e] = 0;
        if (bg->edge_nt[e] == 1) {
            if (bg->nopen++ == 0)
                bg->first_open = e;
            bg->edge_ridge[e] = 1;
            continue;
        }
        if (bg->edge_nt[e] > 2) {
            if (bg->nnonmanifold++ == 0)
                bg->first_nonmanifold = e;
            bg->edge_ridge[e] = 1;
            continue;
        }
        if (flip && bg->ninconsistent++ == 0)
            bg->first_inconsistent = e;
        if (m->tri_zone[t0] != m->tri_zone[t1]) {
            bg->edge_ridge[e] = 1;
            continue;
        }
        n0 = bg->tri_n + 3 * t0;
        n1 = bg->tri_n + 3 * t1;
        d = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
        if (flip)
            d = -d;
        if (d < cosf)
            bg->edge_ridge[e] = 1;
    }
}

/* Ridge edges per node (CSR), at the block's top (bg_lay's `lists`);
 * *end: the first byte after the list. */
static void bg_node_ridges(gr_bg *bg, const bg_layout *lay, int32_t **ptr_out,
                           int32_t **list_out, size_t *end)
{
    int32_t n = bg->m->nnode, e, i;
    char *blk = (char *)bg->block;
    int32_t *ptr = (int32_t *)(blk + lay->top);
    int32_t *list, *fill;
    memset(ptr, 0, ((size_t)n + 1) * sizeof(int32_t));
    for (e = 0; e < bg->nedge; e++)
        if (bg->edge_ridge[e]) {
            ptr[bg->edge[2 * e] + 1]++;
            ptr[bg->edge[2 * e + 1] + 1]++;
        }
    for (i = 0; i < n; i++)
        ptr[i + 1] += ptr[i];
    list = (int32_t *)(blk + lay->top + bg_up8(4 * ((size_t)n + 1)));
    *end = lay->top + bg_up8(4 * ((size_t)n + 1)) + bg_up8(4 * ((size_t)ptr[n] + 1));
    fill = (int32_t *)(blk + *end);
    memcpy(fill, ptr, ((size_t)n + 1) * sizeof(int32_t));
    for (e = 0; e < bg->nedge; e++)
        if (bg->edge_ridge[e]) {
            list[fill[bg->edge[2 * e]]++] = e;
            list[fill[bg->edge[2 * e + 1]]++] = e;
        }
    *ptr_out = ptr;
    *list_out = list;
}

/* Zones on the two sides of an edge, sorted. */
static void bg_edge_zones(const gr_bg *bg, int32_t e, int32_t z[2])
{
    int32_t t0 = bg->edge_tri[2 * e], t1 = bg->edge_tri[2 * e + 1];
    int32_t a = bg->m->tri_zone[t0], b = t1 >= 0 ? bg->m->tri_zone[t1] : a;
    z[0] = a < b ? a : b;
    z[1] = a < b ? b : a;
}

static void bg_classify_nodes(gr_bg *bg, const int32_t *ptr, const int32_t *list,
                              double feature_deg)
{
    const double *x = bg->m->xyz;
    double cosf = cos(feature_deg * 3.14159265358979323846 / 180.0);
    int32_t v;
    for (v = 0; v < bg->m->nnode; v++) {
        int32_t deg = ptr[v + 1] - ptr[v];
        if (deg == 0) {
            bg->node_kind[v] = GR_BG_SMOOTH;
        } else if (deg != 2) {
            bg->node_kind[v] = GR_BG_CORNER;
        } else {
            int32_t e0 = list[ptr[v]], e1 = list[ptr[v] + 1], z0[2], z1[2];
            int32_t a = bg->edge[2 * e0] == v ? bg->edge[2 * e0 + 1] : bg->edge[2 * e0];
            int32_t b = bg->edge[2 * e1] == v ? bg->edge[2 * e1 + 1] : bg->edge[2 * e1];
            double u[3], w[3], lu = 0, lw = 0, d = 0;
            int k;
            for (k = 0; k < 3; k++) {
                u[k] = x[3 * v + k] - x[3 * a + k];
                w[k] = x[3 * b + k] - x[3 * v + k];
                lu += u[k] * u[k];
                lw += w[k] * w[k];
                d += u[k] * w[k];
            }
            bg_edge_zones(bg, e0, z0);
            bg_edge_zones(bg, e1, z1);
            if (z0[0] != z1[0] || z0[1] != z1[1] || bg->edge_nt[e0] != bg->edge_nt[e1] ||
                lu == 0 || lw == 0 || d < cosf * sqrt(lu * lw))
                bg->node_kind[v] = GR_BG_CORNER;
            else
                bg->node_kind[v] = GR_BG_RIDGE;
        }
    }
}

static double bg_dist(const double *x, int32_t a, int32_t b)
{
    double dx = x[3 * a] - x[3 * b], dy = x[3 * a + 1] - x[3 * b + 1], dz = x[3 * a + 2] - x[3 * b + 2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Walk from node v along ridge edge e until a corner; append to curve. */
static int bg_walk(gr_ctx *ctx, gr_bg *bg, const int32_t *ptr, const int32_t *list,
                   uint8_t *used, int32_t v, int32_t e, int32_t *n, int32_t *cap)
{
    const double *x = bg->m->xyz;
    double s = 0;
    int32_t z[2];
    bg_edge_zones(bg, e, z);
    bg->curve_zone[2 * bg->ncurve] = z[0];
    bg->curve_zone[2 * bg->ncurve + 1] = z[1];
    for (;;) {
        int32_t w, j, next = -1;
        if (*n + 2 > *cap) {
            int32_t nc = 2 * *cap + 16;
            GR_TRY(gr_realloc(ctx, (void **)&bg->curve_node, (size_t)nc, sizeof(int32_t)));
            GR_TRY(gr_realloc(ctx, (void **)&bg->curve_s, (size_t)nc, sizeof(double)));
            *cap = nc;
        }
        if (bg->curve_ptr[bg->ncurve] == *n) {
            bg->curve_node[*n] = v;
            bg->curve_s[(*n)++] = 0;
        }
        used[e] = 1;
        w = bg->edge[2 * e] == v ? bg->edge[2 * e + 1] : bg->edge[2 * e];
        s += bg_dist(x, v, w);
        bg->curve_node[*n] = w;
        bg->curve_s[(*n)++] = s;
        if (bg->node_kind[w] == GR_BG_CORNER)
            break;
        for (j = ptr[w]; j < ptr[w + 1]; j++)
            if (!used[list[j]])
                next = list[j];
        if (next < 0)
            break;
        v = w;
        e = next;
    }
    bg->curve_ptr[++bg->ncurve] = *n;
    return GR_OK;
}

/* used: nedge bytes of scratch. */
static int bg_curves(gr_ctx *ctx, gr_bg *bg, const int32_t *ptr, const int32_t *list,
                     uint8_t *used)
{
    int32_t nridge = 0, e, v, j, n = 0, cap = 0;
    int rc = GR_OK, pass;
    memset(used, 0, (size_t)bg->nedge + 1);
    for (e = 0; e < bg->nedge; e++)
        nridge += bg->edge_ridge[e];
    bg->curve_ptr = (int32_t *)gr_calloc(ctx, (size_t)nridge + 2, sizeof(int32_t));
    bg->curve_zone = (int32_t *)gr_calloc(ctx, 2 * (size_t)nridge + 2, sizeof(int32_t));
    if (!bg->curve_ptr || !bg->curve_zone)
        return GR_ENOMEM;
    /* pass 0: curves leaving corners; pass 1: closed loops (first node
     * becomes a corner) */
    for (pass = 0; pass < 2 && rc == GR_OK; pass++)
        for (v = 0; v < bg->m->nnode && rc == GR_OK; v++) {
            if (pass == 0 && bg->node_kind[v] != GR_BG_CORNER)
                continue;
            for (j = ptr[v]; j < ptr[v + 1] && rc == GR_OK; j++)
                if (!used[list[j]]) {
                    if (pass == 1)
                        bg->node_kind[v] = GR_BG_CORNER;
                    rc = bg_walk(ctx, bg, ptr, list, used, v, list[j], &n, &cap);
                }
        }
    return rc;
}

/* The root of facet t's set (path halving); a set's root is its lowest
 * facet. */
static int32_t bg_root(int32_t *par, int32_t t)
{
    while (par[t] != t) {
        par[t] = par[par[t]];
        t = par[t];
    }
    return t;
}

/* Patches by union-find over the non-ridge edges (in edge order: no
 * walk of random neighbours), numbered by their lowest facet as a flood
 * from each unlabelled facet in turn would number them. */
static int bg_patches(gr_ctx *ctx, gr_bg *bg, const bg_layout *lay)
{
    const gr_mesh *m = bg->m;
    /* the union-find's parents in patch_tri's slot, filled after them */
    int32_t *stack = (int32_t *)((char *)bg->block + lay->patch_tri);
    int32_t t, p, e, *fill;
    bg->tri_patch = (int32_t *)((char *)bg->block + lay->top);
    for (t = 0; t < m->ntri; t++)
        stack[t] = t;
    for (e = 0; e < bg->nedge; e++) {
        int32_t a, b;
        if (bg->edge_ridge[e] || bg->edge_tri[2 * e + 1] < 0)
            continue;
        a = bg_root(stack, bg->edge_tri[2 * e]);
        b = bg_root(stack, bg->edge_tri[2 * e + 1]);
        if (a < b)
            stack[b] = a;
        else
            stack[a] = b;
    }
    for (t = 0; t < m->ntri; t++) {
        int32_t r = bg_root(stack, t);
        bg->tri_patch[t] = r == t ? bg->npatch++ : bg->tri_patch[r];
    }
    bg->patch_ptr = (int32_t *)gr_calloc(ctx, (size_t)bg->npatch + 1, sizeof(int32_t));
    bg->patch_zone = (int32_t *)gr_calloc(ctx, (size_t)bg->npatch + 1, sizeof(int32_t));
    bg->patch_tri = stack;
    bg->patch_conn = (int32_t **)gr_calloc(ctx, (size_t)bg->npatch + 1, sizeof(int32_t *));
    bg->patch_tree = (gr_octree **)gr_calloc(ctx, (size_t)bg->npatch + 1, sizeof(gr_octree *));
    fill = (int32_t *)gr_alloc(ctx, (size_t)bg->npatch + 1, sizeof(int32_t));
    if (!bg->patch_ptr || !bg->patch_zone || !bg->patch_tri || !bg->patch_conn ||
        !bg->patch_tree || !fill) {
        gr_free(ctx, fill);
        return GR_ENOMEM;
    }
    for (t = 0; t < m->ntri; t++) {
        bg->patch_ptr[bg->tri_patch[t] + 1]++;
        bg->patch_zone[bg->tri_patch[t]] = m->tri_zone[t];
    }
    for (p = 0; p < bg->npatch; p++)
        bg->patch_ptr[p + 1] += bg->patch_ptr[p];
    memcpy(fill, bg->patch_ptr, (size_t)bg->npatch * sizeof(int32_t));
    for (t = 0; t < m->ntri; t++)
        bg->patch_tri[fill[bg->tri_patch[t]]++] = t;
    gr_free(ctx, fill);
    return GR_OK;
}

/* Cut the block to its use (a realloc that may move it: the arrays are
 * set again from their offsets). */
static void bg_shrink(gr_ctx *ctx, gr_bg *bg, const bg_layout *lay)
{
    void *b = bg->block;
    char *c;
    if (gr_realloc(ctx, &b, lay->keep, 1) != GR_OK || b == bg->block)
        return; /* a failed cut keeps the whole block */
    bg->block = b;
    c = (char *)b;
    bg->tri_n = (double *)c;
    bg->tri_edge = (int32_t *)(c + lay->tri_edge);
    bg->edge = (int32_t *)(c + lay->edge);
    bg->edge_tri = (int32_t *)(c + lay->edge_tri);
    bg->edge_nt = (int32_t *)(c + lay->edge_nt);
    bg->edge_ridge = (uint8_t *)(c + lay->edge_ridge);
    bg->node_kind = (int8_t *)(c + lay->node_kind);
    bg->tri_patch = (int32_t *)(c + lay->top);
    bg->patch_tri = (int32_t *)(c + lay->patch_tri);
}

int gr_bg_build(gr_ctx *ctx, gr_bg *bg, const gr_mesh *m, double feature_deg)
{
    int32_t t, i, *ptr = NULL, *list = NULL;
    size_t used;
    bg_layout lay;
    memset(bg, 0, sizeof *bg);
    bg->m = m;
    bg->ctx = ctx;
    bg->first_degenerate = -1;
    if (m->ntri <= 0)
        return gr_error(ctx, GR_EGEOM, "background surface has no triangles");
    for (i = 0; i < 3; i++) {
        bg->bbox[i] = m->xyz[i];
        bg->bbox[3 + i] = m->xyz[i];
    }
    for (t = 0; t < m->nnode; t++)
        for (i = 0; i < 3; i++) {
            double c = m->xyz[3 * t + i];
            if (c < bg->bbox[i]) bg->bbox[i] = c;
            if (c > bg->bbox[3 + i]) bg->bbox[3 + i] = c;
        }
    bg->diag = sqrt((bg->bbox[3] - bg->bbox[0]) * (bg->bbox[3] - bg->bbox[0]) +
                    (bg->bbox[4] - bg->bbox[1]) * (bg->bbox[4] - bg->bbox[1]) +
                    (bg->bbox[5] - bg->bbox[2]) * (bg->bbox[5] - bg->bbox[2]));
    /* the most edges (3 per facet) and ridge-list entries (2 per edge) */
    if ((size_t)m->ntri > ((size_t)-1 - 4096) / 256 || (size_t)m->nnode > ((size_t)-1 - 4096) / 64)
        return gr_error(ctx, GR_ENOMEM, "background of %ld facets is too large",
                        (long)m->ntri);
    bg_lay(&lay, (size_t)m->ntri, (size_t)m->nnode, 3 * (size_t)m->ntri, 6 * (size_t)m->ntri);
    bg->block = gr_alloc(ctx, lay.end, 1);
    if (!bg->block)
        return GR_ENOMEM;
    bg->tri_n = (double *)bg->block;
    for (t = 0; t < m->ntri; t++) {
        if (bg_normal(m->xyz, m->tri + 3 * t, bg->tri_n + 3 * t) && bg->ndegenerate++ == 0)
            bg->first_degenerate = t;
    }
    bg_edges(bg, &lay);
    bg->node_kind = (int8_t *)((char *)bg->block + lay.node_kind);
    bg_mark_ridges(bg, feature_deg);
    bg_node_ridges(bg, &lay, &ptr, &list, &used);
    bg_classify_nodes(bg, ptr, list, feature_deg);
    GR_TRY(bg_curves(ctx, bg, ptr, list, (uint8_t *)bg->block + used));
    GR_TRY(bg_patches(ctx, bg, &lay));
    bg_shrink(ctx, bg, &lay);
    return GR_OK;
}

int gr_bg_emit(gr_ctx *ctx, const gr_bg *bg, const int32_t *tri4, int32_t nt0,
               const void *nodes, size_t stride, int32_t nv, int32_t *map, gr_mesh *out)
{
    const gr_mesh *g = bg->m;
    int32_t nt = 0, n = 0, i;
    int k;
    for (i = 0; i < nv; i++)
        map[i] = -1;
    for (i = 0; i < nt0; i++) {
        const int32_t *T = tri4 + 4 * (size_t)i;
        if (T[0] < 0)
            continue;
        nt++;
        for (k = 0; k < 3; k++)
            map[T[k]] = 0;
    }
    for (i = 0; i < nv; i++)
        if (map[i] >= 0)
            map[i] = n++;
    gr_mesh_init(out);
    out->nnode = n;
    out->ntri = nt;
    out->xyz = (double *)gr_alloc(ctx, 3 * (size_t)n + 1, sizeof(double));
    out->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)nt + 1, sizeof(int32_t));
    out->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)nt + 1, sizeof(int32_t));
    out->zone = (gr_zone *)gr_alloc(ctx, (size_t)g->nzone + 1, sizeof(gr_zone));
    if (!out->xyz || !out->tri || !out->tri_zone || !out->zone) {
        gr_mesh_free(ctx, out);
        return GR_ENOMEM;
    }
    for (i = 0; i < nv; i++)
        if (map[i] >= 0)
            memcpy(out->xyz + 3 * (size_t)map[i], (const char *)nodes + (size_t)i * stride,
                   3 * sizeof(double));
    for (i = 0, nt = 0; i < nt0; i++) {
        const int32_t *T = tri4 + 4 * (size_t)i;
        if (T[0] < 0)
            continue;
        for (k = 0; k < 3; k++)
            out->tri[3 * (size_t)nt + k] = map[T[k]];
        out->tri_zone[nt++] = bg->patch_zone[T[3]];
    }
    out->nzone = g->nzone;
    if (g->nzone)
        memcpy(out->zone, g->zone, (size_t)g->nzone * sizeof(gr_zone));
    return GR_OK;
}

void gr_bg_free(gr_ctx *ctx, gr_bg *bg)
{
    int32_t p;
    if (bg->patch_tree)
        for (p = 0; p < bg->npatch; p++)
            gr_octree_free(ctx, bg->patch_tree[p]);
    if (bg->patch_conn)
        for (p = 0; p < bg->npatch; p++)
            gr_free(ctx, bg->patch_conn[p]);
    gr_free(ctx, bg->patch_tree);
    gr_free(ctx, bg->block);
    gr_free(ctx, bg->curve_ptr);
    gr_free(ctx, bg->curve_node);
    gr_free(ctx, bg->curve_s);
    gr_free(ctx, bg->curve_zone);
    gr_free(ctx, bg->patch_zone);
    gr_free(ctx, bg->patch_ptr);
    gr_free(ctx, bg->patch_conn);
    memset(bg, 0, sizeof *bg);
}

static double bg_closest(const gr_bg *bg, int32_t t, const double p[3], double out[3]);

/* The nearest facet of the patch by a scan (no memory for its octree):
 * the lowest index among equal distances, as the octree's answer. */
static int32_t bg_scan(const gr_bg *bg, int32_t patch, const double p[3], double out[3])
{
    int32_t i, best = -1;
    double dbest = 0, c[3];
    for (i = bg->patch_ptr[patch]; i < bg->patch_ptr[patch + 1]; i++) {
        double d = bg_closest(bg, bg->patch_tri[i], p, c);
        if (best < 0 || d < dbest) {
            best = bg->patch_tri[i];
            dbest = d;
            memcpy(out, c, sizeof c);
        }
    }
    return best;
}

int32_t gr_bg_project(const gr_bg *bg, int32_t patch, const double p[3], double out[3])
{
    double d;
    int32_t i, n0;
    if (patch < 0 || patch >= bg->npatch || bg->patch_ptr[patch + 1] <= bg->patch_ptr[patch])
        return -1;
    n0 = bg->patch_ptr[patch];
    if (!bg->patch_tree[patch]) {
        int32_t n = bg->patch_ptr[patch + 1] - n0, *conn = bg->patch_conn[patch];
        gr_octree *t = NULL;
        if (!conn) {
            conn = (int32_t *)gr_alloc(bg->ctx, 3 * (size_t)n, sizeof(int32_t));
            if (!conn)
                return bg_scan(bg, patch, p, out);
            for (i = 0; i < n; i++)
                memcpy(conn + 3 * i, bg->m->tri + 3 * bg->patch_tri[n0 + i], 3 * sizeof(int32_t));
            bg->patch_conn[patch] = conn;
        }
        if (gr_octree_build_tris(bg->ctx, bg->m->xyz, conn, n, &t) != GR_OK)
            return bg_scan(bg, patch, p, out);
        bg->patch_tree[patch] = t;
    }
    i = gr_octree_nearest_tri(bg->patch_tree[patch], p, out, &d);
    return i < 0 ? -1 : bg->patch_tri[n0 + i];
}

static double bg_closest(const gr_bg *bg, int32_t t, const double p[3], double out[3])
{
    const int32_t *n = bg->m->tri + 3 * t;
    double tri[9];
    int k;
    for (k = 0; k < 3; k++)
        memcpy(tri + 3 * k, bg->m->xyz + 3 * n[k], 3 * sizeof(double));
    return gr_closest_point_tri(p, tri, out);
}

/* The sides of facet t that x (on its plane) is not strictly inside of:
 * bit k for side k (nodes k, k+1); 0 when x is inside the facet. */
static int bg_outside(const gr_bg *bg, int32_t t, const double x[3])
{
    const int32_t *n = bg->m->tri + 3 * t;
    const double *nt = bg->tri_n + 3 * t;
    int k, mask = 0;
    for (k = 0; k < 3; k++) {
        const double *a = bg->m->xyz + 3 * n[k], *b = bg->m->xyz + 3 * n[(k + 1) % 3];
        double u[3], w[3], c[3], len2;
        int j;
        for (j = 0; j < 3; j++) {
            u[j] = b[j] - a[j];
            w[j] = x[j] - a[j];
        }
        c[0] = u[1] * w[2] - u[2] * w[1];
        c[1] = u[2] * w[0] - u[0] * w[2];
        c[2] = u[0] * w[1] - u[1] * w[0];
        len2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        /* distance from the edge line above a small margin of the edge */
        if (!(c[0] * nt[0] + c[1] * nt[1] + c[2] * nt[2] > 1e-9 * len2))
            mask |= 1 << k;
    }
    return mask;
}

/* The facets around node v of facet t, across non-ridge edges: the first
 * strictly nearer than *d (the distance and point updated, at most
 * *budget looked at); -1 when none is, -2 when a ridge or an open side
 * ends the fan (the patch may go on beyond it). */
static int32_t bg_fan_nearer(const gr_bg *bg, int32_t t, int32_t v, const double p[3],
                             double *d, double out[3], int32_t *budget)
{
    int32_t u = t, e_in = -1;
    while ((*budget)-- > 0) {
        const int32_t *T = bg->m->tri + 3 * u;
        int k = T[0] == v ? 0 : T[1] == v ? 1 : 2;
        int32_t e0 = bg->tri_edge[3 * u + k], e1 = bg->tri_edge[3 * u + (k + 2) % 3], e, o;
        double c[3], dk;
        e = e_in < 0 || e1 == e_in ? e0 : e1;
        if (bg->edge_ridge[e])
            return -2;
        o = bg->edge_tri[2 * e] == u ? bg->edge_tri[2 * e + 1] : bg->edge_tri[2 * e];
        if (o == t)
            return -1; /* all round: nothing nearer */
        dk = bg_closest(bg, o, p, c);
        if (dk < *d) {
            *d = dk;
            memcpy(out, c, sizeof c);
            return o;
        }
        u = o;
        e_in = e;
    }
    return -2;
}

/* Distance from p to facet t's plane: a lower bound of its distance to t
 * (0 for a zero-area facet). */
static double bg_plane_dist(const gr_bg *bg, int32_t t, const double p[3])
{
    const double *a = bg->m->xyz + 3 * bg->m->tri[3 * t], *n = bg->tri_n + 3 * t;
    return fabs((p[0] - a[0]) * n[0] + (p[1] - a[1]) * n[1] + (p[2] - a[2]) * n[2]);
}

#if defined(__GNUC__) || defined(__clang__)
#define BG_PREFETCH(p) __builtin_prefetch(p)
#else
#define BG_PREFETCH(p) ((void)(p))
#endif

/* The side of facet t to leave by toward p's foot on its plane: the one
 * p is farthest outside of (a sign-keeping square of the distance from
 * the side's line, no root), never entering side e_in; -1 when p's foot
 * is inside (or outside only e_in: the walk came from there), or the side
 * is a ridge or open.  A few products per facet where the closest point of
 * each neighbour costs hundreds. */
static int32_t bg_toward(const gr_bg *bg, int32_t t, const double p[3], int32_t e_in)
{
    const int32_t *n = bg->m->tri + 3 * t, *te = bg->tri_edge + 3 * t;
    const double *nt = bg->tri_n + 3 * t, *x = bg->m->xyz;
    double worst = 0;
    int32_t e_out = -1, o, nb[3];
    int k;
    /* the neighbours first, and their records asked for: a step costs
     * its chain of cache misses (facet, its edges, the neighbour, its
     * nodes), not its products */
    for (k = 0; k < 3; k++) {
        const int32_t *et = bg->edge_tri + 2 * te[k];
        nb[k] = et[0] == t ? et[1] : et[0];
        if (te[k] != e_in && nb[k] >= 0) {
            BG_PREFETCH(bg->m->tri + 3 * nb[k]);
            BG_PREFETCH(bg->tri_n + 3 * nb[k]);
            BG_PREFETCH(bg->tri_edge + 3 * nb[k]);
        }
    }
    for (k = 0; k < 3; k++) {
        const double *a = x + 3 * n[k], *b = x + 3 * n[k == 2 ? 0 : k + 1];
        double u[3], w[3], s, len2;
        int32_t e = te[k];
        int j;
        if (e == e_in)
            continue;
        for (j = 0; j < 3; j++) {
            u[j] = b[j] - a[j];
            w[j] = p[j] - a[j];
        }
        s = (u[1] * w[2] - u[2] * w[1]) * nt[0] + (u[2] * w[0] - u[0] * w[2]) * nt[1] +
            (u[0] * w[1] - u[1] * w[0]) * nt[2];
        if (!(s < 0))
            continue;
        len2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        if (len2 > 0 && -s * s / len2 < worst) {
            worst = -s * s / len2;
            e_out = e;
            o = nb[k];
        }
    }
    if (e_out < 0 || bg->edge_ridge[e_out])
        return -1;
    return o < 0 ? -1 : e_out;
}

/* Steps of a walk before the octree: a step costs about a thousand
 * instructions, a query several thousand, the patch's first query the
 * octree's build (about two thousand per facet). */
#define BG_WALK_MAX 4096
#define BG_TOWARD_MAX 64

/* The walk first goes facet by facet toward p's foot on the plane of each
 * (bg_toward), then descends across non-ridge edges to a facet no edge
 * neighbour of which is nearer.  The closest point is then inside that facet, on a
 * non-ridge side (the neighbour there is no nearer: a local minimum of
 * the distance on the patch), or at a node whose fan, searched whole, has
 * no nearer facet (else the walk goes on from that one).  Elsewhere, at a
 * ridge (the patch may go on beyond it: folds, slits), the octree. */
int32_t gr_bg_project_near(const gr_bg *bg, int32_t patch, int32_t start, const double p[3],
                           double out[3])
{
    double d, c[3];
    int32_t t = start, budget = BG_WALK_MAX;
    int32_t e_from = -1, e_out;
    /* one patch: every facet is in it (no read of tri_patch, the first
     * cache miss of every walk) */
    if (start < 0 || start >= bg->m->ntri ||
        (bg->npatch == 1 ? patch != 0 : bg->tri_patch[start] != patch))
        return gr_bg_project(bg, patch, p, out);
    /* the steps toward the feet may circle (round a node of a convex
     * part, p above or below it): a few, then the descent, which cannot */
    while (budget > BG_WALK_MAX - BG_TOWARD_MAX && (e_out = bg_toward(bg, t, p, e_from)) >= 0) {
        budget--;
        t = bg->edge_tri[2 * e_out] == t ? bg->edge_tri[2 * e_out + 1] : bg->edge_tri[2 * e_out];
        e_from = e_out;
    }
    d = bg_closest(bg, t, p, out);
    while (budget-- > 0) {
        int32_t next = -1, k;
        int mask;
        for (k = 0; k < 3; k++) {
            int32_t e = bg->tri_edge[3 * t + k], o;
            double dk;
            if (bg->edge_ridge[e])
                continue;
            o = bg->edge_tri[2 * e] == t ? bg->edge_tri[2 * e + 1] : bg->edge_tri[2 * e];
            if (o < 0 || bg_plane_dist(bg, o, p) >= d)
                continue; /* no nearer than its plane */
            dk = bg_closest(bg, o, p, c);
            if (dk < d) {
                d = dk;
                next = o;
                memcpy(out, c, sizeof c);
            }
        }
        if (next >= 0) {
            t = next;
            continue;
        }
        mask = bg_outside(bg, t, out);
        if (mask == 0)
            return t;
        if (mask == 1 || mask == 2 || mask == 4) {
            if (bg->edge_ridge[bg->tri_edge[3 * t + (mask == 1 ? 0 : mask == 2 ? 1 : 2)]])
                break;
            return t;
        }
        if (mask == 7) /* a sliver: every side within the margin */
            break;
        /* two sides: their common node (3: node 1, 5: node 0, 6: node 2) */
        next = bg_fan_nearer(bg, t, bg->m->tri[3 * t + (mask == 3 ? 1 : mask == 5 ? 0 : 2)],
                             p, &d, out, &budget);
        if (next == -1)
            return t;
        if (next < 0)
            break;
        t = next;
    }
    return gr_bg_project(bg, patch, p, out);
}

double gr_bg_curve_length(const gr_bg *bg, int32_t c)
{
    return bg->curve_s[bg->curve_ptr[c + 1] - 1];
}

int32_t gr_bg_curve_point(const gr_bg *bg, int32_t c, double s, double out[3])
{
    int32_t lo = bg->curve_ptr[c], hi = bg->curve_ptr[c + 1] - 1, k;
    const double *x = bg->m->xyz, *sv = bg->curve_s;
    const double *a, *b;
    double f;
    if (s <= sv[lo]) s = sv[lo];
    if (s >= sv[hi]) s = sv[hi];
    while (hi - lo > 1) { /* binary search for the segment holding s */
        int32_t mid = (lo + hi) / 2;
        if (sv[mid] <= s) lo = mid;
        else hi = mid;
    }
    a = x + 3 * bg->curve_node[lo];
    b = x + 3 * bg->curve_node[hi];
    f = sv[hi] > sv[lo] ? (s - sv[lo]) / (sv[hi] - sv[lo]) : 0.0;
    for (k = 0; k < 3; k++)
        out[k] = a[k] + f * (b[k] - a[k]);
    if (f == 1.0)
        for (k = 0; k < 3; k++)
            out[k] = b[k];
    return lo - bg->curve_ptr[c];
}
