/* size.c - size field on the background nodes.
 *
 * Curvature: across every non-ridge background edge the normals of its two
 * facets turn by an angle theta over roughly the distance d between the
 * facet centroids, so kappa ~ theta / d; with p points per radian the
 * size is at most 1 / (p kappa).  Thin parts (strips, tip caps) bound
 * the size by their width, see size_thin.  Gradation: h_i <= h_j + (g - 1) |x_i - x_j|
 * along background edges, relaxed until nothing changes. */
#include "surf/size.h"

#include <math.h>
#include "core/ctx.h"

static void size_centroid(const gr_mesh *m, int32_t t, double c[3])
{
    int k;
    for (k = 0; k < 3; k++)
        c[k] = (m->xyz[3 * m->tri[3 * t] + k] + m->xyz[3 * m->tri[3 * t + 1] + k] +
                m->xyz[3 * m->tri[3 * t + 2] + k]) / 3.0;
}

static void size_curvature(gr_sizef *sf, const gr_bg *bg, double ppr)
{
    const gr_mesh *m = bg->m;
    int32_t e;
    for (e = 0; e < bg->nedge; e++) {
        int32_t t0 = bg->edge_tri[2 * e], t1 = bg->edge_tri[2 * e + 1];
        const double *n0, *n1;
        double c0[3], c1[3], d, dot, theta, h;
        if (bg->edge_ridge[e] || t1 < 0)
            continue;
        n0 = bg->tri_n + 3 * t0;
        n1 = bg->tri_n + 3 * t1;
        dot = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
        if (dot > 1) dot = 1;
        if (dot < -1) dot = -1;
        theta = acos(dot);
        if (theta <= 0)
            continue;
        size_centroid(m, t0, c0);
        size_centroid(m, t1, c1);
        d = sqrt((c0[0] - c1[0]) * (c0[0] - c1[0]) + (c0[1] - c1[1]) * (c0[1] - c1[1]) +
                 (c0[2] - c1[2]) * (c0[2] - c1[2]));
        h = d / (theta * ppr);
        if (h < sf->h[bg->edge[2 * e]]) sf->h[bg->edge[2 * e]] = h;
        if (h < sf->h[bg->edge[2 * e + 1]]) sf->h[bg->edge[2 * e + 1]] = h;
    }
}

static void size_gradation(gr_sizef *sf, const gr_bg *bg, double g)
{
    const double *x = bg->m->xyz;
    int changed = 1, sweep;
    for (sweep = 0; changed && sweep < 1000; sweep++) {
        int32_t e;
        changed = 0;
        for (e = 0; e < bg->nedge; e++) {
            int32_t a = bg->edge[2 * e], b = bg->edge[2 * e + 1];
            double dx = x[3 * a] - x[3 * b], dy = x[3 * a + 1] - x[3 * b + 1];
            double dz = x[3 * a + 2] - x[3 * b + 2];
            double l = (g - 1) * sqrt(dx * dx + dy * dy + dz * dz);
            if (sf->h[a] > sf->h[b] + l * (1 + 1e-12)) {
                sf->h[a] = sf->h[b] + l;
                changed = 1;
            } else if (sf->h[b] > sf->h[a] + l * (1 + 1e-12)) {
                sf->h[b] = sf->h[a] + l;
                changed = 1;
            }
        }
    }
}

/* Arc length from node v (interior to curve c at s, or a corner: s < 0)
 * to the end e of curve c, HUGE_VAL when e is not an end of c. */
static double size_to_end(const gr_bg *bg, int32_t c, double s, int32_t e)
{
    double L = gr_bg_curve_length(bg, c), best = HUGE_VAL;
    if (bg->curve_node[bg->curve_ptr[c]] == e)
        best = s;
    if (bg->curve_node[bg->curve_ptr[c + 1] - 1] == e && L - s < best)
        best = L - s;
    return best;
}

/* Length of the way from a to b along the ridges (a, b: interior to
 * curves ca, cb at sa, sb, or corners with c = -1), through at most one
 * corner; HUGE_VAL when there is no such way. */
static double size_ridge_way(const gr_bg *bg, int32_t a, int32_t ca, double sa, int32_t b,
                             int32_t cb, double sb)
{
    double best = HUGE_VAL;
    int32_t c, k;
    if (ca >= 0 && ca == cb)
        return fabs(sa - sb);
    if (ca >= 0 && cb < 0)
        return size_to_end(bg, ca, sa, b);
    if (cb >= 0 && ca < 0)
        return size_to_end(bg, cb, sb, a);
    if (ca >= 0) { /* two curves sharing an end */
        for (k = 0; k < 2; k++) {
            int32_t e = bg->curve_node[k ? bg->curve_ptr[ca + 1] - 1 : bg->curve_ptr[ca]];
            double w = size_to_end(bg, ca, sa, e) + size_to_end(bg, cb, sb, e);
            if (w < best)
                best = w;
        }
        return best;
    }
    for (c = 0; c < bg->ncurve; c++) /* two corners: a curve between them */
        if (size_to_end(bg, c, 0, a) == 0 && size_to_end(bg, c, 0, b) < best)
            best = size_to_end(bg, c, 0, b);
    return best;
}

/* Thin parts: a background edge off the ridges between two ridge nodes
 * whose way along the ridges is over 3 times longer spans a strip, a
 * wedge or a tip cap about as narrow as the edge, so the size there is at
 * most the edge's length: triangles across the part are then not
 * slivers.  Parts narrower than the smallest size, or than a quarter of
 * the size around, are left as they are: the size is interpolated on the
 * background facets, so a steeper drop than that would not be graded on a
 * coarse background and would make slivers beside the part (the tips of
 * sharp trailing edges), and a strip much thinner than the size would
 * cost too many triangles. */
#define SIZE_THIN_MAX_REFINE 0.25
static int size_thin(gr_ctx *ctx, gr_sizef *sf, const gr_bg *bg, double hmin)
{
    const double *x = bg->m->xyz;
    int32_t n = bg->m->nnode, c, i, e, *nc = (int32_t *)gr_alloc(ctx, (size_t)n + 1, sizeof(int32_t));
    double *ns = (double *)gr_alloc(ctx, (size_t)n + 1, sizeof(double));
    if (!nc || !ns) {
        gr_free(ctx, nc);
        gr_free(ctx, ns);
        return GR_ENOMEM;
    }
    for (i = 0; i < n; i++)
        nc[i] = -1;
    for (c = 0; c < bg->ncurve; c++)
        for (i = bg->curve_ptr[c] + 1; i < bg->curve_ptr[c + 1] - 1; i++) {
            nc[bg->curve_node[i]] = c;
            ns[bg->curve_node[i]] = bg->curve_s[i];
        }
    for (e = 0; e < bg->nedge; e++) {
        int32_t a = bg->edge[2 * e], b = bg->edge[2 * e + 1];
        double d, way;
        if (bg->edge_ridge[e] || bg->node_kind[a] == GR_BG_SMOOTH ||
            bg->node_kind[b] == GR_BG_SMOOTH)
            continue;
        d = sqrt((x[3 * a] - x[3 * b]) * (x[3 * a] - x[3 * b]) +
                 (x[3 * a + 1] - x[3 * b + 1]) * (x[3 * a + 1] - x[3 * b + 1]) +
                 (x[3 * a + 2] - x[3 * b + 2]) * (x[3 * a + 2] - x[3 * b + 2]));
        if (d < hmin || d < SIZE_THIN_MAX_REFINE * fmax(sf->h[a], sf->h[b]) ||
            (d >= sf->h[a] && d >= sf->h[b]))
            continue;
        way = size_ridge_way(bg, a, nc[a], nc[a] >= 0 ? ns[a] : 0, b, nc[b],
                             nc[b] >= 0 ? ns[b] : 0);
        if (!(way > 3 * d))
            continue;
        if (d < sf->h[a]) sf->h[a] = d;
        if (d < sf->h[b]) sf->h[b] = d;
    }
    gr_free(ctx, nc);
    gr_free(ctx, ns);
    return GR_OK;
}

int gr_sizef_build(gr_ctx *ctx, gr_sizef *sf, const gr_bg *bg, const gr_surf_opts *o)
{
    const gr_mesh *m = bg->m;
    double h = o->size > 0 ? o->size : bg->diag / 40.0;
    double hmin = o->min_size > 0 ? o->min_size : h / 100.0;
    double g = o->gradation > 1 ? o->gradation : 1.2;
    int32_t v, b;
    sf->h = (double *)gr_alloc(ctx, (size_t)m->nnode + 1, sizeof(double));
    if (!sf->h)
        return GR_ENOMEM;
    for (v = 0; v < m->nnode; v++)
        sf->h[v] = h;
    if (o->curvature > 0)
        size_curvature(sf, bg, o->curvature);
    for (b = 0; b < o->nbox; b++) {
        const gr_size_box *bx = &o->box[b];
        if (!(bx->h > 0))
            return gr_error(ctx, GR_EINVAL, "size box %d: size must be positive", (int)b + 1);
        for (v = 0; v < m->nnode; v++) {
            const double *p = m->xyz + 3 * v;
            if (p[0] >= bx->lo[0] && p[0] <= bx->hi[0] && p[1] >= bx->lo[1] &&
                p[1] <= bx->hi[1] && p[2] >= bx->lo[2] && p[2] <= bx->hi[2] && bx->h < sf->h[v])
                sf->h[v] = bx->h;
        }
    }
    GR_TRY(size_thin(ctx, sf, bg, hmin));
    for (v = 0; v < m->nnode; v++)
        if (sf->h[v] < hmin)
            sf->h[v] = hmin;
    size_gradation(sf, bg, g);
    sf->hmin = sf->hmax = sf->h[0];
    for (v = 0; v < m->nnode; v++) {
        if (sf->h[v] < sf->hmin) sf->hmin = sf->h[v];
        if (sf->h[v] > sf->hmax) sf->hmax = sf->h[v];
    }
    return GR_OK;
}

void gr_sizef_free(gr_ctx *ctx, gr_sizef *sf)
{
    gr_free(ctx, sf->h);
    sf->h = NULL;
}

double gr_sizef_at(const gr_sizef *sf, const gr_bg *bg, int32_t t, const double x[3])
{
    const gr_mesh *m = bg->m;
    const int32_t *n;
    double w[3], sum = 0, r = 0;
    int k;
    if (t < 0)
        return sf->hmax;
    n = m->tri + 3 * t;
    /* barycentric weights from sub-triangle areas, clamped */
    for (k = 0; k < 3; k++) {
        const double *b = m->xyz + 3 * n[(k + 1) % 3], *c = m->xyz + 3 * n[(k + 2) % 3];
        double u[3], v[3], cr[3];
        int j;
        for (j = 0; j < 3; j++) {
            u[j] = b[j] - x[j];
            v[j] = c[j] - x[j];
        }
        cr[0] = u[1] * v[2] - u[2] * v[1];
        cr[1] = u[2] * v[0] - u[0] * v[2];
        cr[2] = u[0] * v[1] - u[1] * v[0];
        w[k] = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
        sum += w[k];
    }
    if (!(sum > 0))
        return (sf->h[n[0]] + sf->h[n[1]] + sf->h[n[2]]) / 3.0;
    for (k = 0; k < 3; k++)
        r += w[k] / sum * sf->h[n[k]];
    return r;
}
