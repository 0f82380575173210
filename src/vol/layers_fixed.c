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
    for (k = 1; k < n; k++)
        if (memcmp(p + 3 * k, p + 3 * (k - 1), 3 * sizeof(double)) == 0)
            return gr_error(S->ctx, GR_EINVAL, "layers: column %d (wall node %d): points %d "
                            "and %d coincide", (int)i, (int)v, (int)(k - 1), (int)k);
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
    for (v = 0; v < S->nn; v++) {
        dist[v] = S->pin[v] >= 0 ? 0 : -1;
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
    for (i = 0; i < S->cols->ncol; i++)
        S->pin_col[i] = -1;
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
        else if (blend && s >= 0) /* its stack's length toward the prescribed one's */
            S->col_T[c] = (1 - S->pin_w[c]) * S->col_T[c] +
                          S->pin_w[c] * lay_pin_height(S, s) / S->col_scale[c];
    }
}

/* Height s of layer k of free column c (s_top at the top layer) with the
 * layer distribution blended toward its prescribed column's: the first
 * height and growth follow the retained stack near the border, the
 * column's top stays. */
double lay_pin_profile(const lay_state *S, int32_t c, int32_t k, double s, double s_top)
{
    int32_t i;
    double w, f, H;
    const double *a, *b, *t;
    if (!S->pin || S->pin_src[c] < 0 || lay_pinned(S, c) >= 0)
        return s;
    i = S->pin_src[c];
    w = S->pin_w[c];
    H = lay_pin_height(S, i);
    if (!(H > 0))
        return s;
    a = lay_pin_xyz(S, i, 0);
    b = lay_pin_xyz(S, i, k);
    t = lay_pin_xyz(S, i, S->L);
    /* the fraction of the stack below layer k, along the column */
    f = ((b[0] - a[0]) * (t[0] - a[0]) + (b[1] - a[1]) * (t[1] - a[1]) +
         (b[2] - a[2]) * (t[2] - a[2])) / (H * H);
    return (1 - w) * s + w * f * s_top;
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
