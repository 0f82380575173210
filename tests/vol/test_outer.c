/* test_outer.c - graft mesh with a far-field surface given in the geometry
 * (zones named "farfield...", or typed fixed) instead of the box: a box
 * wall inside a sphere.  The sphere's faces must come out unchanged (same
 * triangles, turned to face the domain), under their own zones typed
 * fixed, and the mesh valid; bad far fields (open, not around the wall,
 * crossing it, with a symmetry plane) are errors with no mesh. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"
#include "core/ctx.h"
#include "mesh/mesh.h"

/* A box (size 1 at the origin) and, unless radius is 0, a sphere around
 * (0.2, 0.1, 0) of that radius, in zone "FarField-outer" (tag 50). */
static int to_geom(gr_ctx *ctx, double radius, double shift, gr_mesh *g)
{
    gr_shape_opts o;
    gr_mesh s;
    int32_t i, n0;
    int rc;
    memset(&o, 0, sizeof o);
    o.n = 4;
    gr_mesh_init(g);
    GR_TRY(gr_shape_make(ctx, "box", &o, g));
    memset(&o, 0, sizeof o);
    o.n = 8;
    o.radius = radius;
    o.at[0] = 0.2 + shift;
    o.at[1] = 0.1;
    gr_mesh_init(&s);
    rc = gr_shape_make(ctx, "sphere", &o, &s);
    n0 = g->nnode;
    if (rc == GR_OK)
        rc = gr_realloc(ctx, (void **)&g->xyz, 3 * ((size_t)g->nnode + (size_t)s.nnode),
                        sizeof(double));
    if (rc == GR_OK)
        rc = gr_realloc(ctx, (void **)&g->tri, 3 * ((size_t)g->ntri + (size_t)s.ntri),
                        sizeof(int32_t));
    if (rc == GR_OK)
        rc = gr_realloc(ctx, (void **)&g->tri_zone, (size_t)g->ntri + (size_t)s.ntri,
                        sizeof(int32_t));
    if (rc == GR_OK) {
        memcpy(g->xyz + 3 * (size_t)n0, s.xyz, 3 * (size_t)s.nnode * sizeof(double));
        for (i = 0; i < 3 * s.ntri; i++)
            g->tri[3 * g->ntri + i] = s.tri[i] + n0;
        for (i = 0; i < s.ntri; i++)
            g->tri_zone[g->ntri + i] = 50;
        g->nnode += s.nnode;
        g->ntri += s.ntri;
        rc = gr_mesh_add_zone(ctx, g, 50, GR_BC_NONE, "FarField-outer");
    }
    gr_mesh_free(ctx, &s);
    return rc;
}

static void to_params(gr_vol_params *p)
{
    gr_vol_params_default(p);
    p->surface_size = 0.25;
    p->first_height = 0.01;
    p->layers = 3;
    p->gradation = 1.4;
}

/* The far-field faces of m: all in zone 50, typed fixed, as many as given,
 * each one of the given triangles with its corners in the other order. */
static void to_faces_kept(const gr_mesh *m, const gr_mesh *g)
{
    int32_t i, n = 0, nfar = 0, bad = 0;
    const gr_zone *z = gr_mesh_zone(m, 50);
    GR_CHECK(z != NULL);
    if (z)
        GR_CHECK_EQ(z->type, GR_BC_FIXED);
    for (i = 0; i < g->ntri; i++)
        nfar += g->tri_zone[i] == 50;
    for (i = 0; i < m->ntri; i++) {
        const double *a, *b, *c;
        int32_t j, found = 0;
        if (m->tri_zone[i] != 50)
            continue;
        n++;
        a = m->xyz + 3 * (size_t)m->tri[3 * i];
        b = m->xyz + 3 * (size_t)m->tri[3 * i + 1];
        c = m->xyz + 3 * (size_t)m->tri[3 * i + 2];
        for (j = 0; j < g->ntri && !found; j++) {
            const double *p = g->xyz + 3 * (size_t)g->tri[3 * j];
            const double *q = g->xyz + 3 * (size_t)g->tri[3 * j + 1];
            const double *r = g->xyz + 3 * (size_t)g->tri[3 * j + 2];
            size_t d = 3 * sizeof(double);
            if (g->tri_zone[j] != 50)
                continue;
            found = (!memcmp(a, p, d) && !memcmp(b, r, d) && !memcmp(c, q, d)) ||
                    (!memcmp(a, q, d) && !memcmp(b, p, d) && !memcmp(c, r, d)) ||
                    (!memcmp(a, r, d) && !memcmp(b, q, d) && !memcmp(c, p, d));
        }
        bad += !found;
    }
    GR_CHECK_EQ(n, nfar);
    GR_CHECK_EQ(bad, 0);
}

static void test_sphere_around_box(void)
{
    gr_ctx *ctx;
    gr_mesh g, m;
    gr_vol_params p;
    gr_mesh_report r;
    gr_check_report cr;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, to_geom(ctx, 3.0, 0.0, &g));
    to_params(&p);
    gr_mesh_init(&m);
    GR_CHECK_OK(ctx, gr_mesh_make(ctx, &g, &p, &m, &r));
    if (m.nnode) {
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &cr));
        GR_CHECK(cr.valid);
        GR_CHECK(m.ntet > 0);
        GR_CHECK(m.npri >= 3 * r.layers.nwall_faces);
        GR_CHECK(gr_mesh_zone(&m, 1) != NULL); /* the box's zones stay walls */
        to_faces_kept(&m, &g);
        printf("  %d nodes, %d tets, %d prisms; dihedral %.2f..%.2f\n", (int)m.nnode,
               (int)m.ntet, (int)m.npri, r.tets.min_dihedral, r.tets.max_dihedral);
    }
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

/* Each bad far field: GR_EGEOM or GR_EINVAL, a message, no mesh. */
static void to_refused(double radius, double shift, int open, int sym, const char *what)
{
    gr_ctx *ctx;
    gr_mesh g, m;
    gr_vol_params p;
    int rc;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, to_geom(ctx, radius, shift, &g));
    if (open)
        g.ntri--; /* the sphere's last triangle */
    to_params(&p);
    if (sym) {
        p.sym_axis = 1;
        p.sym_value = -0.5;
    }
    gr_mesh_init(&m);
    rc = gr_mesh_make(ctx, &g, &p, &m, NULL);
    GR_CHECK(rc == GR_EGEOM || rc == GR_EINVAL);
    GR_CHECK_EQ(m.nnode, 0);
    GR_CHECK(strstr(gr_ctx_message(ctx), what) != NULL);
    printf("  %s\n", gr_ctx_message(ctx));
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

static void test_bad_far_fields(void)
{
    to_refused(3.0, 0.0, 1, 0, "not closed");
    to_refused(3.0, 10.0, 0, 0, "does not contain");
    to_refused(0.6, 0.0, 0, 0, "does not contain"); /* cuts through the box */
    to_refused(3.0, 0.0, 0, 1, "symmetry");
}

int main(void)
{
    GR_RUN(test_sphere_around_box);
    GR_RUN(test_bad_far_fields);
    return gr_test_end("test_outer");
}
