/* bench_mesh.c - the whole baseline pipeline (graft mesh) on a closed NACA
 * wing: elements per second and peak memory, with a target of 5 M
 * elements in under 2 minutes and 4 GB.  The reference, measured in the
 * same run, is graft check of the result (one pass over the same mesh).
 * GRAFT_BENCH_SIZE=h sets the surface size (default 0.08, a case that
 * runs in about 15 s while the front is slow; the 5 M-element target
 * needs about h = 0.006). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include "graft.h"

static double bm_peak_gb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / (1024.0 * 1024.0); /* ru_maxrss is in KiB on Linux */
}

int main(void)
{
    gr_ctx *ctx;
    gr_shape_opts so;
    gr_vol_params p;
    gr_mesh_report r;
    gr_check_report cr;
    gr_mesh g, m;
    const char *env = getenv("GRAFT_BENCH_SIZE");
    double h = env ? atof(env) : 0.08, t0, t1;
    long long nel;
    gr_ctx_create(&ctx);
    memset(&so, 0, sizeof so);
    so.half = 2;
    so.size = 0; /* the default background; the surface mesher refines it */
    gr_mesh_init(&g);
    if (gr_shape_make(ctx, "naca", &so, &g) != GR_OK) {
        printf("bench_mesh: %s\n", gr_ctx_message(ctx));
        return 1;
    }
    gr_vol_params_default(&p);
    p.surface_size = h;
    p.first_height = h / 50;
    p.layers = 10;
    p.farfield = 2;
    gr_mesh_init(&m);
    t0 = gr_time_now();
    if (gr_mesh_make(ctx, &g, &p, &m, &r) != GR_OK) {
        printf("bench_mesh: naca h %g: %s\n", h, gr_ctx_message(ctx));
        return 1;
    }
    t1 = gr_time_now();
    gr_mesh_check(ctx, &m, NULL, &cr);
    nel = (long long)m.ntet + m.npyr + m.npri + m.nhex;
    printf("mesh naca h %g: %lld elements (%d tets, %d prisms, %d pyramids), %d nodes in %.2f s "
           "= %.0f elements/s; peak %.2f GB (target 5 M elements < 120 s, < 4 GB); %s; "
           "%.1f x graft check of the result (%.2f s)\n",
           h, nel, (int)m.ntet, (int)m.npri, (int)m.npyr, (int)m.nnode, t1 - t0,
           (double)nel / (t1 - t0), bm_peak_gb(), cr.valid ? "valid" : "INVALID",
           (t1 - t0) / (cr.seconds + 1e-12), cr.seconds);
    printf("  stages: surface %.2f s, layers %.2f s, farfield %.2f s, tetrahedra %.2f s (front "
           "%.2f, improvement %.2f): %.0f tets/s; dihedral %.2f..%.2f, %.2f%% in [10,160]\n",
           r.seconds_surf, r.seconds_layers, r.seconds_farfield, r.seconds_tets,
           r.tets.seconds_front, r.tets.seconds_improve, r.tets.ntet / (r.seconds_tets + 1e-12),
           r.tets.min_dihedral, r.tets.max_dihedral, 100 * r.tets.frac_10_160);
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &g);
    gr_ctx_destroy(ctx);
    return 0;
}
