/* surf.c - gr_surf_mesh: the surface mesher's pipeline.  Analyse the
 * background (ridges, corners, patches), refuse what cannot be meshed with
 * a message naming the place, build the size field and the ridge node
 * distribution, triangulate, project onto the original geometry when
 * given, and measure the result. */
#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/mesh.h"
#include "mesh/validate.h"
#include "surf/bg.h"
#include "surf/front.h"
#include "surf/ridge.h"
#include "surf/size.h"
#include "surf/trimesh.h"

static int surf_refuse(gr_ctx *ctx, const gr_bg *bg)
{
    const double *x = bg->m->xyz;
    if (bg->nnonmanifold > 0) {
        const int32_t *e = bg->edge + 2 * bg->first_nonmanifold;
        return gr_error(ctx, GR_EGEOM,
                        "%d non-manifold edges (three or more facets), the first from "
                        "(%g, %g, %g) to (%g, %g, %g)", (int)bg->nnonmanifold,
                        x[3 * e[0]], x[3 * e[0] + 1], x[3 * e[0] + 2], x[3 * e[1]],
                        x[3 * e[1] + 1], x[3 * e[1] + 2]);
    }
    if (bg->ninconsistent > 0) {
        const int32_t *e = bg->edge + 2 * bg->first_inconsistent;
        return gr_error(ctx, GR_EGEOM,
                        "inconsistent orientation: %d edges where neighbouring facets "
                        "disagree, the first from (%g, %g, %g) to (%g, %g, %g)",
                        (int)bg->ninconsistent, x[3 * e[0]], x[3 * e[0] + 1], x[3 * e[0] + 2],
                        x[3 * e[1]], x[3 * e[1] + 1], x[3 * e[1] + 2]);
    }
    if (bg->ndegenerate > 0) {
        const int32_t *t = bg->m->tri + 3 * bg->first_degenerate;
        return gr_error(ctx, GR_EGEOM,
                        "%d zero-area facets, the first (facet %d) at (%g, %g, %g)",
                        (int)bg->ndegenerate, (int)bg->first_degenerate + 1, x[3 * t[0]],
                        x[3 * t[0] + 1], x[3 * t[0] + 2]);
    }
    return GR_OK;
}

/* Say where the geometry bounds the angles: corners sharper than 20
 * degrees keep their angle in the facet there. */
static int surf_say_sharp(gr_ctx *ctx, const gr_bg *bg)
{
    int32_t n, v;
    double amin;
    GR_TRY(gr_ridges_sharp_corners(ctx, bg, 20.0, &n, &amin, &v));
    if (n > 0) {
        const double *x = bg->m->xyz + 3 * v;
        gr_log(ctx, GR_LOG_INFO, "surf: %d corners sharper than 20 degrees, the sharpest %.1f "
               "degrees at (%g, %g, %g): the facets there keep those angles", (int)n, amin,
               x[0], x[1], x[2]);
    }
    return GR_OK;
}

static void surf_measure(const gr_mesh *m, gr_surf_report *r)
{
    int32_t t, good = 0;
    double qsum = 0;
    r->nnode = m->nnode;
    r->ntri = m->ntri;
    r->min_angle = 180;
    r->max_angle = 0;
    r->q_min = 1;
    r->area = 0;
    for (t = 0; t < m->ntri; t++) {
        const double *p[3];
        double q;
        int k;
        for (k = 0; k < 3; k++)
            p[k] = m->xyz + 3 * m->tri[3 * t + k];
        q = gr_tri_quality(p[0], p[1], p[2]);
        qsum += q;
        good += q >= 0.7;
        if (q < r->q_min)
            r->q_min = q;
        for (k = 0; k < 3; k++) {
            double ang = gr_corner_angle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            if (ang < r->min_angle) r->min_angle = ang;
            if (ang > r->max_angle) r->max_angle = ang;
        }
        r->area += gr_tri_area(p[0], p[1], p[2]);
    }
    r->q_mean = m->ntri ? qsum / m->ntri : 0;
    r->q07_fraction = m->ntri ? (double)good / m->ntri : 0;
}

static int surf_project_original(gr_ctx *ctx, const gr_mesh *orig, gr_mesh *m)
{
    gr_octree *t;
    int32_t i;
    if (orig->ntri <= 0)
        return gr_error(ctx, GR_EGEOM, "original geometry has no triangles");
    GR_TRY(gr_octree_build_tris(ctx, orig->xyz, orig->tri, orig->ntri, &t));
    for (i = 0; i < m->nnode; i++) {
        double c[3], d;
        if (gr_octree_nearest_tri(t, m->xyz + 3 * i, c, &d) >= 0)
            memcpy(m->xyz + 3 * i, c, sizeof c);
    }
    gr_octree_free(ctx, t);
    return GR_OK;
}

/* A warning when the surface intersects itself.  The exact check costs
 * about as much as the meshing, so it runs on whichever of the background
 * and the result has fewer facets: either way an interpenetrating input
 * shows, and the result is what the user gets. */
/* The triangulators' output contract: three distinct nodes per triangle.
 * A breach is a mesher bug; it is reported (with the place) rather than
 * handed out. */
static int surf_check_output(gr_ctx *ctx, const gr_mesh *m)
{
    int32_t i;
    for (i = 0; i < m->ntri; i++) {
        const int32_t *t = m->tri + 3 * (size_t)i;
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
            const double *x = m->xyz + 3 * (size_t)t[0];
            return gr_error(ctx, GR_EFAIL,
                            "surface mesher: triangle %ld repeats node %ld at (%g, %g, %g) "
                            "(a mesher bug: please report the input)",
                            (long)i, (long)t[0], x[0], x[1], x[2]);
        }
    }
    return GR_OK;
}

/* ---- the self-intersection count of the warning ----
 * gr_surface_intersections' count by a uniform grid instead of its
 * octree (which cost more than the front's whole meshing of a coarse
 * output): each triangle's box goes into the cells of width twice the
 * mean box size it meets, hashed into buckets by a counting sort; a pair
 * sharing a cell is tested once, in the cell of the lower corner of the
 * two boxes' overlap.  A pair sharing one node is proper when the other
 * triangle's two other nodes lie strictly on one side of either's plane
 * (two exact orientations instead of two segment-triangle tests). */

typedef struct surf_grid {
    const gr_mesh *m;
    double lo[3], inv;   /* grid origin, 1 / cell width */
    double *box;         /* 6 per triangle: low, high corner */
    int32_t *ptr, *ent;  /* bucket offsets; entries: triangle, cell i, j, k */
    uint32_t nbucket;    /* a power of two */
} surf_grid;

/* Monotone in x (x >= lo): all a pair needs to share the cell of its
 * overlap's corner. */
static int32_t surf_cell(const surf_grid *g, double x, int axis)
{
    return (int32_t)((x - g->lo[axis]) * g->inv);
}

static uint32_t surf_bucket(const surf_grid *g, int32_t i, int32_t j, int32_t k)
{
    uint32_t h = (uint32_t)i * 73856093u ^ (uint32_t)j * 19349663u ^ (uint32_t)k * 83492791u;
    return h & (g->nbucket - 1);
}

/* The cells of triangle t's box along each axis: c[0..2] low, c[3..5]
 * high; returns how many. */
static int64_t surf_cells(const surf_grid *g, int32_t t, int32_t c[6])
{
    const double *b = g->box + 6 * (size_t)t;
    int64_t n = 1;
    int k;
    for (k = 0; k < 3; k++) {
        c[k] = surf_cell(g, b[k], k);
        c[3 + k] = surf_cell(g, b[3 + k], k);
        n *= (int64_t)c[3 + k] - c[k] + 1;
    }
    return n;
}

/* Boxes, cell width and bucket count; 0 when a grid would not pay (too
 * many cells per triangle: sizes that vary too much, or a flat model). */
static int surf_grid_boxes(gr_ctx *ctx, surf_grid *g, int64_t *nent)
{
    const gr_mesh *m = g->m;
    double ext = 0;
    int32_t t, c[6];
    int k;
    g->box = (double *)gr_alloc(ctx, 6 * (size_t)m->ntri, sizeof(double));
    if (!g->box)
        return 0;
    for (k = 0; k < 3; k++)
        g->lo[k] = HUGE_VAL;
    for (t = 0; t < m->ntri; t++) {
        double *b = g->box + 6 * (size_t)t, e = 0;
        int j;
        for (k = 0; k < 3; k++) {
            b[k] = b[3 + k] = m->xyz[3 * (size_t)m->tri[3 * (size_t)t] + k];
            for (j = 1; j < 3; j++) {
                double x = m->xyz[3 * (size_t)m->tri[3 * (size_t)t + j] + k];
                if (x < b[k]) b[k] = x;
                if (x > b[3 + k]) b[3 + k] = x;
            }
            if (b[3 + k] - b[k] > e) e = b[3 + k] - b[k];
            if (b[k] < g->lo[k]) g->lo[k] = b[k];
        }
        ext += e;
    }
    g->inv = 0.5 * m->ntri / ext;
    if (!(ext > 0) || !(g->inv < 1e300))
        return 0;
    *nent = 0;
    for (t = 0; t < m->ntri && *nent <= 16 * (int64_t)m->ntri; t++)
        *nent += surf_cells(g, t, c);
    if (*nent > 16 * (int64_t)m->ntri || *nent > (1 << 28))
        return 0;
    for (g->nbucket = 1; g->nbucket < 2 * (uint64_t)*nent; g->nbucket *= 2)
        ;
    return 1;
}

/* The entries by bucket (counting sort). */
static int surf_grid_fill(gr_ctx *ctx, surf_grid *g, int64_t nent)
{
    int32_t t, c[6], i, j, k;
    uint32_t b;
    g->ptr = (int32_t *)gr_calloc(ctx, (size_t)g->nbucket + 1, sizeof(int32_t));
    g->ent = (int32_t *)gr_alloc(ctx, 4 * (size_t)nent, sizeof(int32_t));
    if (!g->ptr || !g->ent)
        return GR_ENOMEM;
    for (t = 0; t < g->m->ntri; t++) {
        surf_cells(g, t, c);
        for (i = c[0]; i <= c[3]; i++)
            for (j = c[1]; j <= c[4]; j++)
                for (k = c[2]; k <= c[5]; k++)
                    g->ptr[surf_bucket(g, i, j, k) + 1]++;
    }
    for (b = 0; b < g->nbucket; b++)
        g->ptr[b + 1] += g->ptr[b];
    for (t = 0; t < g->m->ntri; t++) {
        surf_cells(g, t, c);
        for (i = c[0]; i <= c[3]; i++)
            for (j = c[1]; j <= c[4]; j++)
                for (k = c[2]; k <= c[5]; k++) {
                    int32_t *e = g->ent + 4 * (size_t)g->ptr[surf_bucket(g, i, j, k)]++;
                    e[0] = t;
                    e[1] = i;
                    e[2] = j;
                    e[3] = k;
                }
    }
    for (b = g->nbucket; b > 0; b--) /* the fill moved each offset to the next */
        g->ptr[b] = g->ptr[b - 1];
    g->ptr[0] = 0;
    return GR_OK;
}

/* Do triangles a and b meet other than at shared nodes? */
static int surf_pair_improper(const gr_mesh *m, int32_t a, int32_t b)
{
    const int32_t *A = m->tri + 3 * (size_t)a, *B = m->tri + 3 * (size_t)b;
    int shared = 0, i, j, ia = 0, ib = 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (A[i] == B[j]) {
                shared++;
                ia = i;
                ib = j;
            }
    if (shared == 1) {
        const double *x = m->xyz;
        const double *a0 = x + 3 * (size_t)A[0], *a1 = x + 3 * (size_t)A[1],
                     *a2 = x + 3 * (size_t)A[2], *b0 = x + 3 * (size_t)B[0],
                     *b1 = x + 3 * (size_t)B[1], *b2 = x + 3 * (size_t)B[2];
        double s = gr_orient3d(a0, a1, a2, x + 3 * (size_t)B[(ib + 1) % 3]);
        double r = gr_orient3d(a0, a1, a2, x + 3 * (size_t)B[(ib + 2) % 3]);
        if ((s > 0 && r > 0) || (s < 0 && r < 0))
            return 0;
        s = gr_orient3d(b0, b1, b2, x + 3 * (size_t)A[(ia + 1) % 3]);
        r = gr_orient3d(b0, b1, b2, x + 3 * (size_t)A[(ia + 2) % 3]);
        if ((s > 0 && r > 0) || (s < 0 && r < 0))
            return 0;
    }
    return gr_tri_pair_improper(m->xyz, A, B);
}

/* The pairs of bucket b's entries in one cell whose boxes meet, each
 * tested in the cell of its overlap's lower corner. */
static void surf_grid_bucket(const surf_grid *g, uint32_t b, int64_t *nx, int32_t *fa,
                             int32_t *fb)
{
    int32_t p, q;
    for (p = g->ptr[b]; p < g->ptr[b + 1]; p++) {
        const int32_t *e = g->ent + 4 * (size_t)p;
        const double *bp = g->box + 6 * (size_t)e[0];
        for (q = p + 1; q < g->ptr[b + 1]; q++) {
            const int32_t *f = g->ent + 4 * (size_t)q;
            const double *bq = g->box + 6 * (size_t)f[0];
            int32_t t = e[0] < f[0] ? e[0] : f[0], u = e[0] < f[0] ? f[0] : e[0];
            int k, ok = e[1] == f[1] && e[2] == f[2] && e[3] == f[3];
            for (k = 0; k < 3 && ok; k++)
                ok = bp[k] <= bq[3 + k] && bq[k] <= bp[3 + k] &&
                     surf_cell(g, bp[k] > bq[k] ? bp[k] : bq[k], k) == e[1 + k];
            if (!ok || !surf_pair_improper(g->m, t, u))
                continue;
            if ((*nx)++ == 0 || t < *fa || (t == *fa && u < *fb)) {
                *fa = t;
                *fb = u;
            }
        }
    }
}

/* As gr_surface_intersections (the first pair: the lowest), by the grid
 * where it pays, else by it. */
static int surf_intersections(gr_ctx *ctx, const gr_mesh *m, int64_t *nx, int32_t *fa,
                              int32_t *fb)
{
    surf_grid g;
    int64_t nent = 0;
    uint32_t b;
    int rc;
    memset(&g, 0, sizeof g);
    g.m = m;
    *nx = 0;
    *fa = *fb = -1;
    if (m->ntri < 2 || !surf_grid_boxes(ctx, &g, &nent)) {
        gr_free(ctx, g.box);
        return gr_surface_intersections(ctx, m, nx, fa, fb);
    }
    rc = surf_grid_fill(ctx, &g, nent);
    for (b = 0; b < g.nbucket && rc == GR_OK; b++)
        surf_grid_bucket(&g, b, nx, fa, fb);
    gr_free(ctx, g.box);
    gr_free(ctx, g.ptr);
    gr_free(ctx, g.ent);
    return rc;
}

static int surf_warn_intersections(gr_ctx *ctx, const gr_mesh *bgm, const gr_mesh *out)
{
    int use_out = out->ntri < bgm->ntri;
    const gr_mesh *m = use_out ? out : bgm;
    const double *p;
    int64_t nx;
    int32_t a, b;
    GR_TRY(surf_intersections(ctx, m, &nx, &a, &b));
    if (nx <= 0)
        return GR_OK;
    p = m->xyz + 3 * m->tri[3 * a];
    if (use_out)
        gr_log(ctx, GR_LOG_WARN, "the surface mesh intersects itself: %lld triangle pairs, the "
               "first triangles %d and %d near (%g, %g, %g)", (long long)nx, (int)a + 1,
               (int)b + 1, p[0], p[1], p[2]);
    else
        gr_log(ctx, GR_LOG_WARN, "the surface intersects itself: %lld facet pairs, the first "
               "facets %d and %d near (%g, %g, %g); the mesh will intersect too",
               (long long)nx, (int)a + 1, (int)b + 1, p[0], p[1], p[2]);
    return GR_OK;
}

int gr_surf_mesh(gr_ctx *ctx, const gr_mesh *bgm, const gr_surf_opts *opts, gr_mesh *out,
                 gr_surf_report *rep)
{
    gr_surf_opts o;
    gr_surf_report r;
    gr_bg bg;
    gr_sizef sf;
    gr_ridges rd;
    double t0 = gr_time_now(), fa;
    int32_t c, nleft = 0;
    int rc;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    memset(&r, 0, sizeof r);
    memset(&sf, 0, sizeof sf);
    memset(&rd, 0, sizeof rd);
    gr_mesh_init(out);
    fa = o.feature_angle > 0 ? o.feature_angle : 40.0;
    if (o.size < 0 || o.feature_angle < 0 || o.feature_angle >= 180 || o.curvature < 0 ||
        (o.gradation != 0 && o.gradation < 1) || o.method < 0 || o.method > GR_SURF_FRONT)
        return gr_error(ctx, GR_EINVAL, "surface options: size, curvature >= 0, feature angle in "
                                        "(0, 180), gradation >= 1, a known method");
    /* indices and finite coordinates first: the analysis trusts them */
    GR_TRY(gr_mesh_validate(ctx, bgm, "background surface"));
    if (o.original)
        GR_TRY(gr_mesh_validate(ctx, o.original, "original geometry"));
    rc = gr_bg_build(ctx, &bg, bgm, fa);
    gr_log(ctx, GR_LOG_DEBUG, "surf: background analysed in %.3f s", gr_time_now() - t0);
    if (rc != GR_OK) {
        gr_bg_free(ctx, &bg);
        return rc;
    }
    rc = surf_refuse(ctx, &bg);
    if (rc == GR_OK && o.size > bg.diag)
        rc = gr_error(ctx, GR_EINVAL, "size %g is larger than the model (bounding-box diagonal %g)",
                      o.size, bg.diag);
    if (rc == GR_OK)
        rc = gr_sizef_build(ctx, &sf, &bg, &o);
    if (rc == GR_OK)
        rc = gr_ridges_build(ctx, &rd, &bg, &sf, &o);
    if (rc == GR_OK)
        rc = surf_say_sharp(ctx, &bg);
    gr_log(ctx, GR_LOG_DEBUG, "surf: size field (%g to %g) and ridges done at %.3f s",
           rc == GR_OK ? sf.hmin : 0.0, rc == GR_OK ? sf.hmax : 0.0, gr_time_now() - t0);
    /* The remesher is the default: on a flat plate the front's almost
     * regular triangles make the tetrahedral front three times slower and
     * leave a flat sliver (graft mesh of the vg plate at 0.08: front 59 s
     * and 0.00 degrees against 20 s and 11.9). */
    if (o.method == GR_SURF_DEFAULT)
        o.method = GR_SURF_REMESH;
    if (rc == GR_OK && o.method == GR_SURF_FRONT) {
        rc = gr_front_run(ctx, &bg, &sf, &rd, o.iterations > 0 ? o.iterations : 6, out,
                          &nleft);
        if (rc == GR_EGEOM) { /* the front did not close: a mesh all the same */
            gr_log(ctx, GR_LOG_WARN, "%s; the remesher takes over", gr_ctx_message(ctx));
            o.method = GR_SURF_REMESH;
            rc = GR_OK;
        }
    }
    if (rc == GR_OK && o.method != GR_SURF_FRONT)
        rc = gr_trimesh_run(ctx, &bg, &sf, &rd, o.iterations > 0 ? o.iterations : 12, out,
                            &nleft);
    if (rc == GR_OK)
        rc = surf_check_output(ctx, out);
    if (rc == GR_OK && o.original)
        rc = surf_project_original(ctx, o.original, out);
    gr_log(ctx, GR_LOG_DEBUG, "surf: triangulated at %.3f s", gr_time_now() - t0);
    if (rc == GR_OK)
        rc = surf_warn_intersections(ctx, bgm, out);
    gr_log(ctx, GR_LOG_DEBUG, "surf: self-intersection check done at %.3f s", gr_time_now() - t0);
    if (rc == GR_OK) {
        r.ncurve = bg.ncurve;
        r.npatch = bg.npatch;
        r.nopen_edges = bg.nopen;
        for (c = 0; c < bgm->nnode; c++)
            r.ncorner += bg.node_kind[c] == GR_BG_CORNER;
        r.nleft_ridge_nodes = nleft;
        surf_measure(out, &r);
        r.seconds = gr_time_now() - t0;
        if (rep)
            *rep = r;
    } else {
        gr_mesh_free(ctx, out);
    }
    gr_ridges_free(ctx, &rd);
    gr_sizef_free(ctx, &sf);
    gr_bg_free(ctx, &bg);
    return rc;
}
