/* test_sweep.c - gr_mesh_make on the must-show shapes for parameters away
 * from the tests' usual ones, from a sweep of first heights and layer
 * counts (issue 5: "the front must always close").  Each case here was
 * refused before its fix:
 * - the closed NACA wing (size 0.2) under thin layers (first height 1e-3,
 *   3 layers; 2e-4, 2 layers): the front got stuck at the tips' corners,
 *   where the cap over three ridges is about the layer height across and
 *   ringed by the tents' needles ("the front keeps refining ... stopped"
 *   after 41 k -> 177 k tetrahedra); the corners now get a cone;
 * - the demo's half model (wing, pylon, nacelle on y = 0, surface 0.15)
 *   with first height 5e-4 and 2 layers (its wing tip's corner).
 * Checked: valid, every wall face with its full stack count, the front's
 * tetrahedra 99% in [10, 160] degrees.  Under layers this thin for the
 * surface the tents' grooves are left to the front, which closed them with
 * splinters bound to the layers' top faces (0.61 degrees at 2e-4 x 2
 * layers, 99.30% in [10, 160]); the improver now splits their edges at new
 * nodes (tetopt_split.c), so the wing's cases here, the chine at 5e-4 x 4
 * (a flat crease between a fan prism's and a tent's faces: 2.79 degrees)
 * and the vortex generator's plate at 5e-4 x 8 (0.47) require every
 * tetrahedron at 5 degrees or more and 99% of them in [10, 160]. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

static int ts_shape(gr_ctx *ctx, const char *kind, int half, double size, gr_mesh *g)
{
    gr_shape_opts o;
    memset(&o, 0, sizeof o);
    o.half = half;
    o.plate = strcmp(kind, "vg") == 0; /* the vortex generator on its plate */
    o.size = size;
    gr_mesh_init(g);
    return gr_shape_make(ctx, kind, &o, g);
}

/* Mesh g with p; checks that hold for any parameters.  Returns the smallest
 * dihedral angle of the whole mesh's tetrahedra (-1 on failure). */
static double ts_run(const char *name, const gr_mesh *g, const gr_vol_params *p)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_mesh_report r;
    gr_check_report cr;
    double dmin = -1;
    int rc;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    rc = gr_mesh_make(ctx, g, p, &m, &r);
    GR_CHECK_OK(ctx, rc);
    if (rc == GR_OK) {
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &cr));
        GR_CHECK(cr.valid);
        GR_CHECK(m.ntet > 0);
        GR_CHECK_EQ(r.layers.nlayers, p->layers);
        GR_CHECK(cr.layers_min == p->layers);
        GR_CHECK(r.tets.frac_10_160 >= 0.99);
        dmin = cr.kind[GR_TET].dihedral_min;
        GR_CHECK(cr.kind[GR_TET].nout <= cr.kind[GR_TET].n / 100);
        printf("  %s: first height %g, %d layers: %d tets, front %.2f..%.2f (%.2f%% in [10, "
               "160]), all tets from %.2f degrees; %d repairs\n",
               name, p->first_height, (int)p->layers, (int)m.ntet, r.tets.min_dihedral,
               r.tets.max_dihedral, 100 * r.tets.frac_10_160, dmin, (int)r.tets.nretries);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return dmin;
}

static void ts_naca_params(gr_vol_params *p, double first, int layers)
{
    gr_vol_params_default(p);
    p->surface_size = 0.2;
    p->first_height = first;
    p->layers = layers;
    p->farfield = 2.0;
    p->gradation = 1.5;
}

/* The tips' corners under thin layers (the total height 0.027 and 0.053 of
 * the leading- and trailing-edge corners' ridge edges at 1e-3 x 3). */
static void test_naca_thin_layers(void)
{
    gr_ctx *ctx;
    gr_mesh g;
    gr_vol_params p;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, ts_shape(ctx, "naca", 2, 0.2, &g));
    ts_naca_params(&p, 1e-3, 3);
    GR_CHECK(ts_run("naca", &g, &p) >= 5.0);
    ts_naca_params(&p, 2e-4, 2);
    GR_CHECK(ts_run("naca", &g, &p) >= 5.0); /* 0.61 before the edge splits */
    ts_naca_params(&p, 5e-4, 4);
    GR_CHECK(ts_run("naca", &g, &p) >= 5.0); /* 4.14 before */
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

/* The demo's half model (data/wbn-half.params) under thin layers. */
static void test_wbn_thin_layers(void)
{
    gr_ctx *ctx;
    gr_mesh g;
    gr_vol_params p;
    if (gr_test_quick()) {
        gr_test_skip("quick run: the half model's 75 k tetrahedra are left to -O2");
        return;
    }
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, ts_shape(ctx, "wbn", 1, 0, &g));
    gr_vol_params_default(&p);
    p.first_height = 5e-4;
    p.growth_ratio = 1.2;
    p.layers = 2;
    p.surface_size = 0.15;
    p.gradation = 1.5;
    p.farfield = 0.75;
    p.sym_axis = 1;
    p.sym_value = 0.0;
    GR_CHECK(ts_run("wbn", &g, &p) >= 0);
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

/* Front slivers bound to two of the layers' top faces at a nearly flat
 * crease: the chine at first height 5e-4 x 4 (six tets of 2.79 degrees
 * between a fan prism's top and a tent's side), the vortex generator's
 * plate at 5e-4 x 8 (one of 0.47 at the vane's top edge). */
static void test_crease_slivers(void)
{
    gr_ctx *ctx;
    gr_mesh g;
    gr_vol_params p;
    int32_t i;
    if (gr_test_quick()) {
        gr_test_skip("quick run: 2 x 330 k tetrahedra are left to -O2");
        return;
    }
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, ts_shape(ctx, "chine", 0, 0, &g));
    for (i = 0; i < 3 * g.nnode; i++) /* as `graft shape chine` writes it (STL floats) */
        g.xyz[i] = (double)(float)g.xyz[i];
    gr_vol_params_default(&p);
    p.first_height = 5e-4;
    p.layers = 4;
    GR_CHECK(ts_run("chine", &g, &p) >= 5.0);
    gr_mesh_free(ctx, &g);
    GR_CHECK_OK(ctx, ts_shape(ctx, "vg", 0, 0, &g));
    gr_vol_params_default(&p);
    p.surface_size = 0.3;
    p.first_height = 5e-4;
    p.layers = 8;
    GR_CHECK(ts_run("vg", &g, &p) >= 5.0);
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

/* The half model at convex_angle 90: the fan prism at the wing tip's
 * trailing-edge node, where the ridge turns into the tip's upper edge, was
 * inverted at any height and the layers were refused after every repair;
 * since the ridge tangent there runs along the ridge (layers_multi.c,
 * lay_ridge_tangents) it meshes (convex 75 and 95 did before). */
static void test_wbn_convex90(void)
{
    gr_ctx *ctx;
    gr_mesh g;
    gr_vol_params p;
    if (gr_test_quick()) {
        gr_test_skip("quick run: the half model's 63 k tetrahedra are left to -O2");
        return;
    }
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, ts_shape(ctx, "wbn", 1, 0, &g));
    gr_vol_params_default(&p);
    p.first_height = 1e-3;
    p.layers = 4;
    p.surface_size = 0.15;
    p.gradation = 1.5;
    p.farfield = 0.75;
    p.sym_axis = 1;
    p.convex_angle = 90;
    GR_CHECK(ts_run("wbn convex_angle 90", &g, &p) >= 0);
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_naca_thin_layers);
    GR_RUN(test_wbn_thin_layers);
    GR_RUN(test_crease_slivers);
    GR_RUN(test_wbn_convex90);
    return gr_test_end("test_sweep");
}
