/* test_vgplate.c - a vortex generator through a flat plate, end to end
 * (gr_mesh_make: union, surface, prism layers, tetrahedra), one of issue
 * 5's must-shows, at a coarse size so that it also runs under ASan.  The
 * vane's thin leading and trailing edges leave small pockets in the
 * tetrahedral front that are not star-shaped from any of their nodes; the
 * front closes them with cones from their Chebyshev centres (aft_repair.c)
 * instead of rounds of repairs (4 on this case before that). */
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

static void test_vg_plate(void)
{
    gr_ctx *ctx;
    gr_mesh g, m;
    gr_shape_opts o;
    gr_vol_params p;
    gr_mesh_report r;
    gr_check_report cr;
    gr_ctx_create(&ctx);
    memset(&o, 0, sizeof o);
    o.plate = 1;
    gr_mesh_init(&g);
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "vg", &o, &g));
    gr_vol_params_default(&p);
    p.surface_size = 0.8;
    p.first_height = 2e-3;
    p.layers = 3;
    p.farfield = 1.0;
    p.gradation = 2.0;
    gr_mesh_init(&m);
    GR_CHECK_OK(ctx, gr_mesh_make(ctx, &g, &p, &m, &r));
    if (m.nnode) {
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &cr));
        GR_CHECK(cr.valid);
        GR_CHECK(m.ntet > 0);
        GR_CHECK(m.npri >= 3 * (int64_t)r.layers.nwall_faces);
        GR_CHECK(r.tets.min_dihedral >= 5.0);
        GR_CHECK(r.tets.frac_10_160 >= 0.99);
        GR_CHECK(r.tets.nretries <= 2);
        printf("  %d nodes, %d tets, %d prisms; %d repairs; dihedral %.2f..%.2f, in [10,160] "
               "%.2f%%\n",
               (int)m.nnode, (int)m.ntet, (int)m.npri, (int)r.tets.nretries,
               r.tets.min_dihedral, r.tets.max_dihedral, 100 * r.tets.frac_10_160);
    }
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_vg_plate);
    return gr_test_end("test_vgplate");
}
