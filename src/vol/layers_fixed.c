/* layers_fixed.c - prism layers next to retained ones (graft insert): the
 * wall is open where it meets the interface (a fixed adjacent zone), and
 * every node of that border carries a prescribed column, the nodes of the
 * retained prism stack above it.  Those columns are used as given (their
 * points bit for bit), so the new stacks' side faces along the border are
 * the retained stacks' side faces; the free columns near the border blend
 * into them: the marching directions through the smoothing (the prescribed
 * ones are held), the stack heights and the layer distribution (first
 * height, growth) by a weight falling linearly over LAY_PIN_RINGS rings of
 * wall nodes. */
#include "vol/layers.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "mesh/adjacency.h"

#define LAY_PIN_RINGS 4  /* rings of wall nodes over which the blend fades */

static int lay_pin_zone_used(const gr_mesh *wall, int32_t tag)
{
    int32_t i;
    for (i = 0; i < wall->nzone; i++)
        if (wall->zone[i].tag == tag)
            return 1;
    return 0;
}

/* One column: its layer count, its first point, finite points. */
static int lay_pin_check_col(lay_state *S, int32_t i)
{
    const gr_layer_columns *C = S->cols;
    int32_t v = C->node[i], n = C->start[i + 1] - C->start[i], k;
    const double *p = lay_pin_xyz(S, i, 0), *w;
    if (v < 0 || v >= S->nn)
        return gr_error(S->ctx, GR_EINVAL, "layers: column %d is at wall node %d of %d", (int)i,
                        (int)v, (int)S->nn);
    w = S->x + 3 * (size_t)v;
    if (n - 1 != S->L)
        return gr_error(S->ctx, GR_EINVAL,
                        "layers: column %d (wall node %d) has %d layers, the new layers %d "
                        "(prescribed columns must have the layer count of the new stacks)",
                        (int)i, (int)v, (int)(n - 1), (int)S->L);
    for (k = 0; k < 3 * n; k++)
        if (!isfinite(p[k]))
            return gr_error(S->ctx, GR_EINVAL, "layers: column %d (wall node %d): point %d "
                            "is not finite", (int)i, (int)v, (int)(k / 3));
    if (memcmp(p, w, 3 * sizeof(double)) != 0)
        return gr_error(S->ctx, GR_EINVAL,
                        "layers: column %d does not start at its wall node %d (%.17g,%.17g,"
                        "%.17g; the node is at %.17g,%.17g,%.17g)",
                        (int)i, (int)v, p[0], p[1], p[2], w[0], w[1], w[2]);
    if (C->split && C->split[i] > 2)
        return gr_error(S->ctx, GR_EINVAL, "layers: column %d (wall node %d): split flag %d "
                        "(0, 1 or 2)", (int)i, (int)v, (int)C->split[i]);
    for (k = 1; k < n; k++) {
        int same = memcmp(p + 3 * k, p + 3 * (k - 1), 3 * sizeof(double)) == 0;
        if (lay_pin_closed(S, i) && !same) /* closed: every point the wall node */
            return gr_error(S->ctx, GR_EINVAL, "layers: closed column %d (wall node %d): "
                            "point %d is not the wall node", (int)i, (int)v, (int)k);
        if (!lay_pin_closed(S, i) && same)
            return gr_error(S->ctx, GR_EINVAL, "layers: column %d (wall node %d): points %d "
                            "and %d coincide", (int)i, (int)v, (int)(k - 1), (int)k);
    }
    if (S->pin[v] >= 0)
        return gr_error(S->ctx, GR_EINVAL, "layers: columns %d and %d are both at wall node %d",
                        (int)S->pin[v], (int)i, (int)v);
    S->pin[v] = i;
    return GR_OK;
}

/* The columns fit the wall (after its edges): S->pin. */
int lay_pin_check(lay_state *S, const gr_mesh *wall, int32_t top_zone, int32_t sym_zone)
{
    const gr_layer_columns *C = S->cols;
    uint8_t *open;
    int32_t i, e;
    int rc = GR_OK;
    if (C->ncol < 0 || !C->node || !C->start || !C->xyz)
        return gr_error(S->ctx, GR_EINVAL, "layers: %d prescribed columns without their arrays",
                        (int)C->ncol);
    if (C->iface_zone == top_zone || (S->sym_axis >= 0 && C->iface_zone == sym_zone) ||
        lay_pin_zone_used(wall, C->iface_zone))
        return gr_error(S->ctx, GR_EINVAL, "layers: interface zone tag %d is already used",
                        (int)C->iface_zone);
    if (C->start[0] != 0)
        return gr_error(S->ctx, GR_EINVAL, "layers: column offsets start at %d, not 0",
                        (int)C->start[0]);
    for (i = 0; i < C->ncol; i++)
        if (C->start[i + 1] <= C->start[i] || C->start[i + 1] > INT32_MAX / 4)
            return gr_error(S->ctx, GR_EINVAL, "layers: column offsets %d, %d of column %d",
                            (int)C->start[i], (int)C->start[i + 1], (int)i);
    S->pin = (int32_t *)gr_alloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    S->pin_col = (int32_t *)gr_alloc(S->ctx, (size_t)C->ncol + 1, sizeof(int32_t));
    open = (uint8_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, 1);
    if (!S->pin || !S->pin_col || !open) {
        gr_free(S->ctx, open);
        return GR_ENOMEM;
    }
    for (i = 0; i < S->nn; i++)
        S->pin[i] = -1;
    for (e = 0; e < S->ne; e++)
        if (S->edge_face[2 * e + 1] < 0)
            open[S->edge[2 * e]] = open[S->edge[2 * e + 1]] = 1;
    for (i = 0; !rc && i < C->ncol; i++) {
        rc = lay_pin_check_col(S, i);
        if (!rc && !open[C->node[i]]) {
            const double *p = S->x + 3 * (size_t)C->node[i];
            rc = gr_error(S->ctx, GR_EINVAL,
                          "layers: column %d is at wall node %d (%g,%g,%g), which is not on "
                          "the open border of the wall", (int)i, (int)C->node[i], p[0], p[1],
                          p[2]);
        }
    }
    gr_free(S->ctx, open);
    return rc;
}

/* Blend weights: ring distance from the prescribed border over the wall
 * edges (one sweep of the edges per ring), the nearest prescribed column
 * carried along.  Also the column of each prescribed node. */
int lay_pin_rings(lay_state *S)
{
    int32_t *dist = (int32_t *)gr_alloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    int32_t *src = (int32_t *)gr_alloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    int32_t v, e, c, r, i;
    S->pin_w = (double *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(double));
    S->pin_src = (int32_t *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(int32_t));
    if (!dist || !src || !S->pin_w || !S->pin_src) {
        gr_free(S->ctx, dist);
        gr_free(S->ctx, src);
        return GR_ENOMEM;
    }
    for (v = 0; v < S->nn; v++) { /* a closed column blends nothing (height 0) */
        dist[v] = S->pin[v] >= 0 && !lay_pin_closed(S, S->pin[v]) ? 0 : -1;
        src[v] = S->pin[v];
    }
    for (r = 1; r <= LAY_PIN_RINGS; r++)
        for (e = 0; e < S->ne; e++) {
            int32_t a = S->edge[2 * e], b = S->edge[2 * e + 1];
            if (dist[a] == r - 1 && dist[b] < 0) {
                dist[b] = r;
                src[b] = src[a];
            } else if (dist[b] == r - 1 && dist[a] < 0) {
                dist[a] = r;
                src[a] = src[b];
            }
        }
    S->pin_n = (double *)gr_calloc(S->ctx, 3 * (size_t)S->cols->ncol + 3, sizeof(double));
    if (!S->pin_n) {
        gr_free(S->ctx, dist);
        gr_free(S->ctx, src);
        return GR_ENOMEM;
    }
    for (i = 0; i < S->cols->ncol; i++) {
        int32_t j, u = S->cols->node[i];
        double *n = S->pin_n + 3 * i;
        S->pin_col[i] = -1;
        for (j = S->vf_start[u]; j < S->vf_start[u + 1]; j++) {
            n[0] += S->fn[3 * S->vf[j]];
            n[1] += S->fn[3 * S->vf[j] + 1];
            n[2] += S->fn[3 * S->vf[j] + 2];
        }
        lay_vec3_unit(n);
    }
    for (c = 0; c < S->ncol; c++) {
        v = S->col_node[c];
        S->pin_w[c] = 0;
        S->pin_src[c] = -1;
        if (S->col_free[c] || dist[v] < 0)
            continue;
        S->pin_w[c] = 1 - (double)dist[v] / (LAY_PIN_RINGS + 1);
        S->pin_src[c] = src[v];
        if (dist[v] == 0)
            S->pin_col[S->pin[v]] = c;
    }
    gr_free(S->ctx, dist);
    gr_free(S->ctx, src);
    return GR_OK;
}

/* Height of point k of prescribed column i over its wall node, along the
 * mean normal of its faces. */
static double lay_pin_nh(const lay_state *S, int32_t i, int32_t k)
{
    const double *a = lay_pin_xyz(S, i, 0), *b = lay_pin_xyz(S, i, k), *n = S->pin_n + 3 * i;
    return (b[0] - a[0]) * n[0] + (b[1] - a[1]) * n[1] + (b[2] - a[2]) * n[2];
}

/* Fraction of prescribed column i's stack height below its layer k
 * (normal heights: a leaning retained column gives its layer distribution,
 * not its lean). */
static double lay_pin_frac(const lay_state *S, int32_t i, int32_t k)
{
    double H = lay_pin_nh(S, i, S->L);
    return H > 0 ? lay_pin_nh(S, i, k) / H : (double)k / (double)S->L;
}

/* Length of prescribed column i (wall node to top). */
double lay_pin_height(const lay_state *S, int32_t i)
{
    const double *a = lay_pin_xyz(S, i, 0), *b = lay_pin_xyz(S, i, S->L);
    return sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                (b[2] - a[2]) * (b[2] - a[2]));
}

/* Stack height of prescribed column i in the units of col_T (normal
 * heights: its length over its column's step scale). */
static double lay_pin_T_of(const lay_state *S, int32_t i)
{
    return lay_pin_height(S, i) / S->col_scale[S->pin_col[i]];
}

/* Stack heights: the prescribed columns' own (again after every limit);
 * blend = 1 also moves the free columns near the border toward them
 * (before the collision limits, which may still lower them). */
void lay_pin_T(lay_state *S, int blend)
{
    int32_t c;
    if (!S->pin)
        return;
    for (c = 0; c < S->ncol; c++) {
        int32_t i = lay_pinned(S, c), s = S->pin_src[c];
        if (i >= 0)
            S->col_T[c] = lay_pin_T_of(S, i);
        else if (blend && s >= 0) /* toward the prescribed one's */
            S->col_T[c] = (1 - S->pin_w[c]) * S->col_T[c] +
                          S->pin_w[c] * lay_pin_T_of(S, s);
    }
}

/* Height s of layer k of free column c (s_top at the top layer) with the
 * layer distribution blended toward its prescribed column's: the first
 * height and growth follow the retained stack near the border, the
 * column's top stays. */
double lay_pin_profile(const lay_state *S, int32_t c, int32_t k, double s, double s_top)
{
    double w;
    if (!S->pin || S->pin_src[c] < 0 || lay_pinned(S, c) >= 0)
        return s;
    w = S->pin_w[c];
    return (1 - w) * s + w * lay_pin_frac(S, S->pin_src[c], k) * s_top;
}

/* The prescribed columns' nodes, bit for bit. */
void lay_pin_place(lay_state *S)
{
    int32_t c, k;
    if (!S->pin)
        return;
    for (c = 0; c < S->ncol; c++) {
        int32_t i = lay_pinned(S, c);
        if (i >= 0)
            for (k = 1; k <= S->L; k++)
                memcpy(S->xyz + 3 * (size_t)lay_node(S, c, k), lay_pin_xyz(S, i, k),
                       3 * sizeof(double));
    }
}

/* Marching directions of the prescribed columns: wall node to top. */
void lay_pin_dirs(lay_state *S)
{
    int32_t c;
    int q;
    if (!S->pin)
        return;
    for (c = 0; c < S->ncol; c++) {
        int32_t i = lay_pinned(S, c);
        if (i >= 0) {
            const double *a = lay_pin_xyz(S, i, 0), *b = lay_pin_xyz(S, i, S->L);
            double *d = S->col_dir + 3 * c;
            for (q = 0; q < 3; q++)
                d[q] = b[q] - a[q];
            lay_vec3_unit(d);
        }
    }
}

/* Split columns: the retained sides at them are split as at a ridge end
 * (diagonal from the column's node at layer k to the neighbour's at k + 1),
 * so the new faces at them are too: they become ridge ends here (every
 * layer a pyramid away from the node and a tetrahedron at it).  Closed
 * columns (split 2, graft mesh's closed ridge ends) become closed ends
 * (lay_closed_end): every layer of the faces at them a pyramid with its
 * apex at the wall node, the interface triangles (b, X^k, X^k+1).  A face
 * can be split round one node only. */
int lay_pin_split(lay_state *S)
{
    int32_t i, f;
    int k, n;
    if (!S->cols->split)
        return GR_OK;
    for (i = 0; i < S->cols->ncol; i++)
        if (S->cols->split[i])
            S->ridge_end[S->cols->node[i]] = 1;
    for (f = 0; f < S->nf; f++) {
        const int32_t *t = S->tri + 3 * f;
        for (k = n = 0; k < 3; k++)
            n += S->ridge_end[t[k]];
        if (n > 1) {
            const double *p = S->x + 3 * (size_t)t[0];
            return gr_error(S->ctx, GR_EINVAL,
                            "layers: wall face %d (%d %d %d, near %g,%g,%g) has %d split "
                            "columns or ridge ends: its stack can be split round one only",
                            (int)f, (int)t[0], (int)t[1], (int)t[2], p[0], p[1], p[2], n);
        }
    }
    return GR_OK;
}

/* 1 if every node of cell face v (n nodes) is on a prescribed column. */
int lay_pin_face(const lay_state *S, const int32_t *v, int n)
{
    int k;
    for (k = 0; k < n; k++) {
        int32_t c = lay_col_of(S, v[k]);
        if (c >= S->ncol || (c < 0 ? S->pin[v[k]] : lay_pinned(S, c)) < 0)
            return 0;
    }
    return 1;
}

/* The first-height fit near the border (layers_dir.c): a prescribed
 * column is fixed at its own first step, and its share of its faces'
 * target is its first height (along the mean normal of its faces); a
 * blended one starts from its blended first step (the profile of
 * lay_pin_profile at the blended stack height of lay_pin_T) and its share
 * is the blended first height, so that the faces' first heights go from
 * the retained ones to first_height across the blend (the free corners of
 * a face make up for a prescribed corner's lean). */
void lay_pin_fit(const lay_state *S, double *tau, double *v0, double *w)
{
    int32_t c;
    int q;
    for (c = 0; c < S->ncol; c++) {
        int32_t i = lay_pinned(S, c), s = S->pin_src[c];
        tau[c] = 1;
        if (i >= 0) {
            tau[c] = lay_pin_nh(S, i, 1) / S->h0;
            w[c] = -1;
            for (q = 0; q < 3; q++)
                v0[3 * c + q] = (lay_pin_xyz(S, i, 1)[q] - lay_pin_xyz(S, i, 0)[q]) / S->h0;
        } else if (s >= 0) {
            double wt = S->pin_w[c], T, rho;
            T = (1 - wt) * S->total + wt * lay_pin_T_of(S, s);
            rho = (1 - wt) + wt * lay_pin_frac(S, s, 1) * T / S->h0;
            /* the retained first height */
            tau[c] = (1 - wt) + wt * lay_pin_nh(S, s, 1) / S->h0;
            for (q = 0; q < 3; q++)
                v0[3 * c + q] *= rho;
        }
    }
}

/* ---- columns of an existing layer mesh ---- */

typedef struct lay_colwalk {
    const gr_mesh *m;
    const int64_t *start;
    const int32_t *el;
} lay_colwalk;

/* Element e (global id) as kind and nodes. */
static const int32_t *lay_cw_elem(const gr_mesh *m, int32_t e, int *kind)
{
    if (e < m->ntet) {
        *kind = GR_TET;
        return m->tet + 4 * (size_t)e;
    }
    e -= m->ntet;
    if (e < m->npyr) {
        *kind = GR_PYR;
        return m->pyr + 5 * (size_t)e;
    }
    e -= m->npyr;
    if (e < m->npri) {
        *kind = GR_PRI;
        return m->pri + 6 * (size_t)e;
    }
    *kind = GR_HEX;
    return m->hex + 8 * (size_t)(e - m->npri);
}

/* The node above cur (prev below it): up a prism's vertical edge, or at a
 * face split round cur (a pyramid with apex cur) through the tetrahedron
 * on the pyramid's top edge (*split = 1).  -1 if none, -2 if several. */
static int32_t lay_cw_up(const lay_colwalk *W, int32_t cur, int32_t prev, int *split)
{
    int64_t a = W->start[cur], b = W->start[cur + 1], i, j;
    int32_t up = -1;
    int kind, kj, q;
    *split = 0;
    for (i = a; i < b; i++) {
        const int32_t *p = lay_cw_elem(W->m, W->el[i], &kind);
        for (q = 0; kind == GR_PRI && q < 3; q++)
            if (p[q] == cur && up != p[q + 3])
                up = up == -1 ? p[q + 3] : -2;
    }
    if (up != -1)
        return up;
    for (i = a; i < b; i++) {
        const int32_t *p = lay_cw_elem(W->m, W->el[i], &kind);
        if (kind != GR_PYR || p[2] != cur)
            continue;
        /* base p0 p1 (this layer) p4 p3 (the next): the tetrahedron
         * (cur, above, p3, p4) */
        for (j = a; j < b; j++) {
            const int32_t *t = lay_cw_elem(W->m, W->el[j], &kj);
            int32_t other = -1;
            int n3 = 0, n4 = 0;
            if (kj != GR_TET)
                continue;
            for (q = 0; q < 4; q++) {
                n3 += t[q] == p[3];
                n4 += t[q] == p[4];
                if (t[q] != cur && t[q] != p[3] && t[q] != p[4])
                    other = t[q];
            }
            if (n3 && n4 && other >= 0 && other != prev && other != p[0] && other != p[1] &&
                up != other)
                up = up == -1 ? other : -2;
        }
    }
    *split = up >= 0;
    return up;
}

/* 1 if node v is the apex of a pyramid (with nothing above v: a closed
 * ridge end, every layer's pyramid round it has its apex at v). */
static int lay_cw_apex(const lay_colwalk *W, int32_t v)
{
    int64_t i;
    int kind;
    for (i = W->start[v]; i < W->start[v + 1]; i++)
        if (lay_cw_elem(W->m, W->el[i], &kind)[2] == v && kind == GR_PYR)
            return 1;
    return 0;
}

static int lay_cw_column(gr_ctx *ctx, const lay_colwalk *W, int32_t v, int32_t layers,
                         int32_t *ids, uint8_t *split)
{
    int32_t k, cur = v, prev = -1, nx;
    int sp;
    ids[0] = v;
    if (lay_cw_up(W, v, -1, &sp) == -1 && lay_cw_apex(W, v)) {
        for (k = 1; k <= layers; k++) /* closed: the column is the node */
            ids[k] = v;
        *split = 2;
        return GR_OK;
    }
    for (k = 0; k < layers; k++) {
        nx = lay_cw_up(W, cur, prev, &sp);
        if (nx == -2)
            return gr_error(ctx, GR_EINVAL, "layers: node %d has several columns above it at "
                            "layer %d (multiple marching directions?)", (int)v, (int)k);
        if (nx < 0)
            return gr_error(ctx, GR_EINVAL, "layers: the column of node %d ends at layer %d "
                            "of %d", (int)v, (int)k, (int)layers);
        if (k == 0)
            *split = (uint8_t)sp;
        ids[k + 1] = nx;
        prev = cur;
        cur = nx;
    }
    if (lay_cw_up(W, cur, prev, &sp) != -1)
        return gr_error(ctx, GR_EINVAL, "layers: the column of node %d goes on above layer %d",
                        (int)v, (int)layers);
    return GR_OK;
}

int gr_layers_find_columns(gr_ctx *ctx, const gr_mesh *m, int32_t n, const int32_t *node,
                           int32_t layers, int32_t *ids, uint8_t *split)
{
    lay_colwalk W;
    int64_t *start = NULL;
    int32_t *el = NULL, i;
    int rc;
    if (!ctx || !m || n < 0 || (n && (!node || !ids || !split)) || layers < 1)
        return ctx ? gr_error(ctx, GR_EINVAL, "layers: find_columns: bad arguments") : GR_EINVAL;
    for (i = 0; i < n; i++)
        if (node[i] < 0 || node[i] >= m->nnode)
            return gr_error(ctx, GR_ERANGE, "layers: find_columns: node %d of %d",
                            (int)node[i], (int)m->nnode);
    GR_TRY(gr_adj_node_elems(ctx, m, &start, &el));
    W.m = m;
    W.start = start;
    W.el = el;
    rc = GR_OK;
    for (i = 0; !rc && i < n; i++)
        rc = lay_cw_column(ctx, &W, node[i], layers, ids + (size_t)i * (size_t)(layers + 1),
                           split + i);
    gr_free(ctx, start);
    gr_free(ctx, el);
    return rc;
}
