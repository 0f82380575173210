/* ridge.c - node distribution on ridge curves (see ridge.h). */
#include "surf/ridge.h"

#include <math.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "core/hash.h"
#include "geom/measure.h"

/* Cumulative integral of 1/h at the curve's nodes. */
static double ridge_integral(const gr_bg *bg, const gr_sizef *sf, int32_t c, double *cum)
{
    int32_t i0 = bg->curve_ptr[c], i1 = bg->curve_ptr[c + 1], i;
    cum[0] = 0;
    for (i = i0 + 1; i < i1; i++) {
        double ds = bg->curve_s[i] - bg->curve_s[i - 1];
        double ha = sf->h[bg->curve_node[i - 1]], hb = sf->h[bg->curve_node[i]];
        cum[i - i0] = cum[i - i0 - 1] + 0.5 * ds * (1.0 / ha + 1.0 / hb);
    }
    return cum[i1 - i0 - 1];
}

/* Equidistribute n intervals of the integral: out[0..n]. */
static void ridge_equidistribute(const gr_bg *bg, int32_t c, const double *cum, int32_t n,
                                 double *out)
{
    int32_t i0 = bg->curve_ptr[c], m = bg->curve_ptr[c + 1] - i0, j = 0, i;
    double total = cum[m - 1];
    out[0] = 0;
    for (i = 1; i < n; i++) {
        double t = total * (double)i / (double)n, f;
        while (j < m - 2 && cum[j + 1] < t)
            j++;
        f = cum[j + 1] > cum[j] ? (t - cum[j]) / (cum[j + 1] - cum[j]) : 0;
        out[i] = bg->curve_s[i0 + j] + f * (bg->curve_s[i0 + j + 1] - bg->curve_s[i0 + j]);
    }
    out[n] = bg->curve_s[i0 + m - 1];
}

/* Angles (degrees) of the patches at the corners: sum of the facet angles
 * at corner e in patch p, keyed (e, nnode + p) in h, values in *ang. */
static int ridge_corner_angles(gr_ctx *ctx, const gr_bg *bg, gr_hash *h, gr_vec *ang)
{
    const gr_mesh *m = bg->m;
    int32_t t;
    GR_TRY(gr_hash_init(ctx, h, 2, 64));
    if (bg->ncurve == 0) /* no ridge edge, so no corner */
        return GR_OK;
    for (t = 0; t < m->ntri; t++) {
        int k;
        for (k = 0; k < 3; k++) {
            int32_t e = m->tri[3 * t + k], key[2], old;
            const double *a = m->xyz + 3 * e, *b = m->xyz + 3 * m->tri[3 * t + (k + 1) % 3];
            const double *c = m->xyz + 3 * m->tri[3 * t + (k + 2) % 3];
            if (bg->node_kind[e] != GR_BG_CORNER)
                continue;
            key[0] = e;
            key[1] = m->nnode + bg->tri_patch[t];
            GR_TRY(gr_hash_put(ctx, h, key, (int32_t)ang->n, &old));
            if (old < 0) {
                double z = 0;
                GR_TRY(gr_vec_push(ctx, ang, &z));
                old = (int32_t)ang->n - 1;
            }
            GR_VEC_AT(ang, double, old) += gr_corner_angle(a, b, c);
        }
    }
    return GR_OK;
}

/* Smallest angle (degrees) of the patches on both sides of the ridge edge
 * e - n at corner e; 360 when unknown. */
static double ridge_wedge_angle(const gr_bg *bg, const gr_hash *eh, const gr_hash *ch,
                                const gr_vec *ang, int32_t e, int32_t n)
{
    int32_t key[2] = {e, n}, id = gr_hash_get(eh, key), k;
    double best = 360;
    if (id < 0)
        return best;
    for (k = 0; k < 2; k++) {
        int32_t t = bg->edge_tri[2 * id + k], a;
        if (t < 0)
            continue;
        key[0] = e;
        key[1] = bg->m->nnode + bg->tri_patch[t];
        a = gr_hash_get(ch, key);
        if (a >= 0 && GR_VEC_AT(ang, double, a) < best)
            best = GR_VEC_AT(ang, double, a);
    }
    return best;
}

/* Near a corner whose patch angle alpha is small the patch is a wedge of
 * width k t at distance t from the corner (k = 2 tan(alpha / 2)): a ridge
 * node at t whose next interval is longer than RIDGE_WEDGE_RATIO k t
 * would make a sliver across the wedge, so the nodes next to the corner,
 * up to the first one whose interval is short enough, are moved toward
 * the corner in a geometric progression of ratio 1 + RIDGE_WEDGE_RATIO k
 * (the corner facet then alone takes the corner's angle; beyond, the
 * size field, bounded by the width, spaces the nodes).  t: distances
 * from the corner of the n + 1 nodes, t[0] = 0, changed in place. */
#define RIDGE_WEDGE_RATIO 2.0
#define RIDGE_WEDGE_MAX_ANGLE 40.0
static void ridge_wedge_fix(double *t, int32_t n, double alpha)
{
    double k = 2 * tan(0.5 * alpha * 3.14159265358979323846 / 180.0), q = 1 + RIDGE_WEDGE_RATIO * k;
    int32_t j = 1;
    while (j < n && t[j + 1] - t[j] > RIDGE_WEDGE_RATIO * k * t[j])
        j++;
    /* (none short enough: a wedge all along, from t[n] down) */
    for (j--; j >= 1; j--)
        t[j] = t[j + 1] / q;
}

/* The wedge rule at both ends of every curve of the size field (not the
 * table's: those counts are the user's). */
static int ridge_wedges(gr_ctx *ctx, gr_ridges *r, const gr_bg *bg, const int32_t *nodes)
{
    gr_hash eh, ch;
    gr_vec ang, t;
    int32_t c, e;
    int rc;
    /* freed below whatever failed first (eh was freed unset when the
     * corner angles ran out of memory) */
    memset(&eh, 0, sizeof eh);
    memset(&ch, 0, sizeof ch);
    gr_vec_init(&ang, sizeof(double));
    gr_vec_init(&t, sizeof(double));
    rc = ridge_corner_angles(ctx, bg, &ch, &ang);
    if (rc == GR_OK)
        rc = gr_hash_init(ctx, &eh, 2, 64);
    for (e = 0; e < bg->nedge && rc == GR_OK; e++)
        if (bg->edge_ridge[e] && (bg->node_kind[bg->edge[2 * e]] == GR_BG_CORNER ||
                                  bg->node_kind[bg->edge[2 * e + 1]] == GR_BG_CORNER))
            rc = gr_hash_put(ctx, &eh, bg->edge + 2 * e, e, NULL);
    for (c = 0; c < bg->ncurve && rc == GR_OK; c++) {
        int32_t i0 = bg->curve_ptr[c], i1 = bg->curve_ptr[c + 1] - 1, n, j;
        double *s = r->s + r->ptr[c], L, a0, a1;
        n = r->ptr[c + 1] - r->ptr[c] - 1;
        L = s[n];
        if (nodes[c] || n < 3)
            continue;
        a0 = ridge_wedge_angle(bg, &eh, &ch, &ang, bg->curve_node[i0], bg->curve_node[i0 + 1]);
        a1 = ridge_wedge_angle(bg, &eh, &ch, &ang, bg->curve_node[i1], bg->curve_node[i1 - 1]);
        if (a0 < RIDGE_WEDGE_MAX_ANGLE)
            ridge_wedge_fix(s, n / 2, a0); /* each end fixes at most half the curve */
        if (a1 < RIDGE_WEDGE_MAX_ANGLE) {
            rc = gr_vec_resize(ctx, &t, (size_t)n + 1);
            if (rc != GR_OK)
                break;
            for (j = 0; j <= n; j++)
                GR_VEC_AT(&t, double, j) = L - s[n - j];
            ridge_wedge_fix((double *)t.data, n / 2, a1);
            for (j = 1; j <= n / 2; j++)
                s[n - j] = L - GR_VEC_AT(&t, double, j);
        }
    }
    gr_hash_free(ctx, &eh);
    gr_hash_free(ctx, &ch);
    gr_vec_free(ctx, &ang);
    gr_vec_free(ctx, &t);
    return rc;
}

int gr_ridges_sharp_corners(gr_ctx *ctx, const gr_bg *bg, double below, int32_t *count,
                            double *min_angle, int32_t *where)
{
    gr_hash ch;
    gr_vec ang;
    size_t s;
    int rc;
    *count = 0;
    *min_angle = 360;
    *where = -1;
    gr_vec_init(&ang, sizeof(double));
    rc = ridge_corner_angles(ctx, bg, &ch, &ang);
    if (rc == GR_OK)
        for (s = 0; s < ch.cap; s++) {
            const int32_t *key = ch.keys + 2 * s;
            double a;
            if (key[0] == -1)
                continue;
            a = GR_VEC_AT(&ang, double, ch.vals[s]);
            if (a < below)
                (*count)++;
            if (a < *min_angle) {
                *min_angle = a;
                *where = key[0]; /* keys are sorted: the node, then nnode + patch */
            }
        }
    gr_hash_free(ctx, &ch);
    gr_vec_free(ctx, &ang);
    return rc;
}

static int32_t ridge_start(const gr_bg *bg, int32_t c)
{
    return bg->curve_node[bg->curve_ptr[c]];
}

static int32_t ridge_end(const gr_bg *bg, int32_t c)
{
    return bg->curve_node[bg->curve_ptr[c + 1] - 1];
}

/* Smallest interval count that keeps the triangulation valid: a loop needs
 * 3, two curves with the same two ends need 2 each. */
static int ridge_min_counts(gr_ctx *ctx, const gr_bg *bg, int32_t *nmin)
{
    gr_hash h;
    int32_t c, *count = (int32_t *)gr_calloc(ctx, (size_t)bg->ncurve + 1, sizeof(int32_t));
    int rc;
    if (!count)
        return GR_ENOMEM;
    rc = gr_hash_init(ctx, &h, 2, (size_t)bg->ncurve);
    for (c = 0; c < bg->ncurve && rc == GR_OK; c++) {
        int32_t key[2] = {ridge_start(bg, c), ridge_end(bg, c)}, old;
        rc = gr_hash_put(ctx, &h, key, c, &old);
        if (rc == GR_OK && old >= 0) {
            count[old]++;
            count[c]++;
        }
    }
    for (c = 0; c < bg->ncurve && rc == GR_OK; c++) {
        int32_t key[2] = {ridge_start(bg, c), ridge_end(bg, c)};
        int32_t first = gr_hash_get(&h, key);
        nmin[c] = ridge_start(bg, c) == ridge_end(bg, c) ? 3 : (count[first] || count[c]) ? 2 : 1;
    }
    gr_hash_free(ctx, &h);
    gr_free(ctx, count);
    return rc;
}

static double ridge_mid(const gr_bg *bg, int32_t c, int axis)
{
    double p[3];
    gr_bg_curve_point(bg, c, 0.5 * gr_bg_curve_length(bg, c), p);
    return p[axis];
}

/* Sort curves by their midpoint along axis (insertion sort: few curves
 * share two zones; no global state for qsort). */
static void ridge_sort_along(const gr_bg *bg, int32_t *c, int32_t n, int axis)
{
    int32_t i, j;
    for (i = 1; i < n; i++) {
        int32_t x = c[i];
        double key = ridge_mid(bg, x, axis);
        for (j = i - 1; j >= 0 && ridge_mid(bg, c[j], axis) > key; j--)
            c[j + 1] = c[j];
        c[j + 1] = x;
    }
}

/* nodes[c] = node count from the table, 0 where no rule applies. */
static int ridge_apply_table(gr_ctx *ctx, const gr_bg *bg, const gr_surf_opts *o,
                             int32_t *nodes)
{
    int32_t r, c, *match = (int32_t *)gr_alloc(ctx, (size_t)bg->ncurve + 1, sizeof(int32_t));
    if (!match)
        return GR_ENOMEM;
    for (r = 0; r < o->nrule; r++) {
        const gr_ridge_rule *ru = &o->rule[r];
        int32_t za = ru->zone_a < ru->zone_b ? ru->zone_a : ru->zone_b;
        int32_t zb = ru->zone_a < ru->zone_b ? ru->zone_b : ru->zone_a, nm = 0;
        if (ru->nodes < 2) {
            gr_free(ctx, match);
            return gr_error(ctx, GR_EINVAL, "ridge table entry %d: %d nodes (need >= 2)",
                            (int)r + 1, (int)ru->nodes);
        }
        for (c = 0; c < bg->ncurve; c++)
            if (bg->curve_zone[2 * c] == za && bg->curve_zone[2 * c + 1] == zb)
                match[nm++] = c;
        if (ru->axis) {
            int ax = ru->axis == 'x' ? 0 : ru->axis == 'y' ? 1 : 2;
            ridge_sort_along(bg, match, nm, ax);
            if (ru->order < 1 || ru->order > nm) {
                gr_free(ctx, match);
                return gr_error(ctx, GR_EINVAL,
                                "ridge table entry %d: ridge %c%d between zones %d and %d "
                                "asked, but there are %d such ridges",
                                (int)r + 1, (char)ru->axis, (int)ru->order, (int)ru->zone_a,
                                (int)ru->zone_b, (int)nm);
            }
            match[0] = match[ru->order - 1];
            nm = 1;
        }
        if (nm == 0) {
            gr_free(ctx, match);
            return gr_error(ctx, GR_EINVAL, "ridge table entry %d: no ridge between zones %d and %d",
                            (int)r + 1, (int)ru->zone_a, (int)ru->zone_b);
        }
        for (c = 0; c < nm; c++)
            nodes[match[c]] = ru->nodes;
    }
    gr_free(ctx, match);
    return GR_OK;
}

int gr_ridges_build(gr_ctx *ctx, gr_ridges *r, const gr_bg *bg, const gr_sizef *sf,
                    const gr_surf_opts *o)
{
    int32_t nc = bg->ncurve, c, maxm = 0, total = 0;
    int32_t *nmin, *nint, *nodes;
    double *cum, *corner_h;
    int rc = GR_OK;
    memset(r, 0, sizeof *r);
    for (c = 0; c < nc; c++) {
        int32_t m = bg->curve_ptr[c + 1] - bg->curve_ptr[c];
        if (m > maxm) maxm = m;
    }
    nmin = (int32_t *)gr_calloc(ctx, (size_t)nc + 1, sizeof(int32_t));
    nint = (int32_t *)gr_calloc(ctx, (size_t)nc + 1, sizeof(int32_t));
    nodes = (int32_t *)gr_calloc(ctx, (size_t)nc + 1, sizeof(int32_t));
    cum = (double *)gr_alloc(ctx, (size_t)maxm + 1, sizeof(double));
    corner_h = (double *)gr_alloc(ctx, (size_t)bg->m->nnode + 1, sizeof(double));
    r->ptr = (int32_t *)gr_calloc(ctx, (size_t)nc + 1, sizeof(int32_t));
    if (!nmin || !nint || !nodes || !cum || !corner_h || !r->ptr) {
        rc = GR_ENOMEM;
        goto done;
    }
    if ((rc = ridge_min_counts(ctx, bg, nmin)) != GR_OK)
        goto done;
    if ((rc = ridge_apply_table(ctx, bg, o, nodes)) != GR_OK)
        goto done;
    for (c = 0; c < nc; c++) {
        double integral = ridge_integral(bg, sf, c, cum);
        double want = nodes[c] ? nodes[c] - 1.0 : floor(integral + 0.5);
        int32_t n;
        /* the sum must stay an int32 (and a cast of a huge double is UB) */
        if (!(want < (double)(INT32_MAX / 2 - total))) {
            rc = gr_error(ctx, GR_ERANGE, "ridge %d asks for %g nodes, more than the %d left "
                          "(ridge table or size too small)", (int)c + 1, want + 1,
                          (int)(INT32_MAX / 2 - total));
            goto done;
        }
        n = (int32_t)want;
        if (n < nmin[c]) n = nmin[c];
        nint[c] = n;
        r->ptr[c + 1] = r->ptr[c] + n + 1;
        total += n + 1;
    }
    r->s = (double *)gr_alloc(ctx, (size_t)total + 1, sizeof(double));
    if (!r->s) {
        rc = GR_ENOMEM;
        goto done;
    }
    for (c = 0; c < nc; c++) {
        ridge_integral(bg, sf, c, cum);
        ridge_equidistribute(bg, c, cum, nint[c], r->s + r->ptr[c]);
    }
    if ((rc = ridge_wedges(ctx, r, bg, nodes)) != GR_OK)
        goto done;
    /* junction spacing: the smallest end interval of the curves meeting */
    for (c = 0; c < bg->m->nnode; c++)
        corner_h[c] = HUGE_VAL;
    for (c = 0; c < nc; c++) {
        const double *s = r->s + r->ptr[c];
        int32_t n = nint[c], a = ridge_start(bg, c), b = ridge_end(bg, c);
        if (s[1] - s[0] < corner_h[a]) corner_h[a] = s[1] - s[0];
        if (s[n] - s[n - 1] < corner_h[b]) corner_h[b] = s[n] - s[n - 1];
    }
    for (c = 0; c < nc; c++) {
        double L = gr_bg_curve_length(bg, c), *s = r->s + r->ptr[c];
        double s0 = corner_h[ridge_start(bg, c)], s1 = corner_h[ridge_end(bg, c)];
        double u = L / nint[c];
        if (!nodes[c] || nint[c] < 3)
            continue;
        if (s0 > u) s0 = u;
        if (s1 > u) s1 = u;
        if (gr_vinokur(ctx, L, nint[c] + 1, s0, s1, s) != GR_OK) {
            gr_log(ctx, GR_LOG_WARN, "ridge %d: stretching from %g to %g over %g with %d "
                   "nodes failed; nodes spaced uniformly", (int)c + 1, s0, s1, L,
                   (int)nint[c] + 1);
            ridge_equidistribute(bg, c, cum, nint[c], s);
        }
    }
done:
    gr_free(ctx, nmin);
    gr_free(ctx, nint);
    gr_free(ctx, nodes);
    gr_free(ctx, cum);
    gr_free(ctx, corner_h);
    if (rc != GR_OK)
        gr_ridges_free(ctx, r);
    return rc;
}

void gr_ridges_free(gr_ctx *ctx, gr_ridges *r)
{
    gr_free(ctx, r->ptr);
    gr_free(ctx, r->s);
    r->ptr = NULL;
    r->s = NULL;
}
