/* surf.c - gr_surf_mesh: the surface mesher's pipeline.  Analyse the
 * background (ridges, corners, patches), refuse what cannot be meshed with
 * a message naming the place, build the size field and the ridge node
 * distribution, triangulate, project onto the original geometry when
 * given, and measure the result. */
#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/pairs.h"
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

/* known: out's pairs as the front's polishing counted them (n = -1: not
 * counted; NULL: out moved since). */
static int surf_warn_intersections(gr_ctx *ctx, const gr_mesh *bgm, const gr_mesh *out,
                                   const gr_xcount *known)
{
    int use_out = out->ntri < bgm->ntri;
    const gr_mesh *m = use_out ? out : bgm;
    const double *p;
    int64_t nx;
    int32_t a, b;
    if (use_out && known && known->n >= 0) {
        nx = known->n;
        a = known->a;
        b = known->b;
    } else {
        /* gr_tri_box_pairs' grid: its octree cost more than the front's
         * whole meshing of a coarse output */
        gr_xcount x;
        GR_TRY(gr_tri_crossings(ctx, m->xyz, m->tri, m->ntri, NULL, NULL, &x));
        nx = x.n;
        a = x.a;
        b = x.b;
    }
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
    gr_xcount xc;
    double t0 = gr_time_now(), fa;
    int32_t c, nleft = 0;
    int rc;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    memset(&r, 0, sizeof r);
    memset(&sf, 0, sizeof sf);
    memset(&rd, 0, sizeof rd);
    xc.n = -1;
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
    /* The front is the default (issue 4's direct advancing front).  Its
     * almost regular triangles on a flat plate once slowed the tetrahedral
     * front threefold and left a flat sliver there; since f4c2886 (closing
     * 4-face cavities first, no star-fill point beside a node) the vg plate
     * at 0.08 takes 22.8 s CPU and 15.7 degrees against the remesher
     * surface's 21.3 s and 11.9. */
    if (o.method == GR_SURF_DEFAULT)
        o.method = GR_SURF_FRONT;
    if (rc == GR_OK && o.method == GR_SURF_FRONT) {
        rc = gr_front_run(ctx, &bg, &sf, &rd, o.iterations > 0 ? o.iterations : 6, out,
                          &nleft, &xc);
        if (rc == GR_EGEOM) { /* the front did not close: a mesh all the same */
            xc.n = -1;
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
        rc = surf_warn_intersections(ctx, bgm, out, o.original ? NULL : &xc);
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
