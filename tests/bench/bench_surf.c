/* bench_surf.c - surface meshing throughput (target: >= 50 k triangles
 * per second), on a sphere and a NACA wing from graft shape, timed as CPU
 * time (clock(): the machine may be shared) against a reference measured
 * in the same run: building an octree over the output triangles (one pass
 * of spatial sorting over the same data).  The coarsening case (a fine
 * background, few output triangles) is bound by the background: its
 * rate is also given per background facet.  Each case runs with both
 * triangulators: the remesher and the advancing front; the one graft
 * uses by default (gr_surf_opts.method 0, found by meshing a small case
 * with each) is named first and marked in its lines.  Each line ends with
 * a hash of the output (FNV-1a of its coordinates' and triangles' bytes)
 * to tell a speed-up that changed the mesh. */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "graft.h"

static double bs_cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static unsigned long long bs_hash(const gr_mesh *m)
{
    const unsigned char *p[2];
    size_t n[2], i;
    unsigned long long h = 1469598103934665603ULL;
    int k;
    p[0] = (const unsigned char *)m->xyz;
    n[0] = 3 * sizeof(double) * (size_t)m->nnode;
    p[1] = (const unsigned char *)m->tri;
    n[1] = 3 * sizeof(int32_t) * (size_t)m->ntri;
    for (k = 0; k < 2; k++)
        for (i = 0; i < n[k]; i++) {
            h ^= p[k][i];
            h *= 1099511628211ULL;
        }
    return h;
}

/* Did method 0 mesh as `method` does (same nodes and triangles)? */
static int bs_same(const gr_mesh *a, const gr_mesh *b)
{
    return a->nnode == b->nnode && a->ntri == b->ntri &&
           memcmp(a->xyz, b->xyz, 3 * sizeof(double) * (size_t)a->nnode) == 0 &&
           memcmp(a->tri, b->tri, 3 * sizeof(int32_t) * (size_t)a->ntri) == 0;
}

/* The method graft uses by default, GR_SURF_DEFAULT when it is neither. */
static int bs_default_method(gr_ctx *ctx)
{
    gr_shape_opts so;
    gr_surf_opts o;
    gr_mesh bg, m[3];
    int k, found = GR_SURF_DEFAULT;
    memset(&so, 0, sizeof so);
    so.size = 0.1;
    if (gr_shape_make(ctx, "sphere", &so, &bg) != GR_OK)
        return found;
    for (k = 0; k < 3; k++) {
        memset(&o, 0, sizeof o);
        o.size = 0.1;
        o.method = k;
        gr_mesh_init(&m[k]);
        if (gr_surf_mesh(ctx, &bg, &o, &m[k], NULL) != GR_OK)
            m[k].ntri = -1;
    }
    for (k = GR_SURF_REMESH; k <= GR_SURF_FRONT; k++)
        if (found == GR_SURF_DEFAULT && m[0].ntri > 0 && bs_same(&m[0], &m[k]))
            found = k;
    for (k = 0; k < 3; k++)
        gr_mesh_free(ctx, &m[k]);
    gr_mesh_free(ctx, &bg);
    return found;
}

static const char *bs_name(int method)
{
    return method == GR_SURF_FRONT ? "front" : method == GR_SURF_REMESH ? "remesh" : "?";
}

static void bs_case(gr_ctx *ctx, const char *kind, double bg_size, double h, int method,
                    int dflt)
{
    gr_shape_opts so;
    gr_surf_opts o;
    gr_surf_report r;
    gr_mesh bg, m;
    gr_octree *t;
    double t0, t1, t2;
    int64_t nx = 0;
    int32_t xa, xb;
    memset(&so, 0, sizeof so);
    so.size = bg_size;
    if (gr_shape_make(ctx, kind, &so, &bg) != GR_OK) {
        printf("%s: %s\n", kind, gr_ctx_message(ctx));
        return;
    }
    memset(&o, 0, sizeof o);
    o.size = h;
    o.method = method;
    t0 = bs_cpu();
    if (gr_surf_mesh(ctx, &bg, &o, &m, &r) != GR_OK) {
        printf("%s: %s\n", kind, gr_ctx_message(ctx));
        gr_mesh_free(ctx, &bg);
        return;
    }
    t1 = bs_cpu();
    gr_octree_build_tris(ctx, m.xyz, m.tri, m.ntri, &t);
    t2 = bs_cpu();
    gr_octree_free(ctx, t);
    /* outside the timing: the "no self-intersection" */
    if (gr_surface_intersections(ctx, &m, &nx, &xa, &xb) != GR_OK)
        nx = -1;
    printf("surf %-7s %-6s%s background %7d facets, h %-7g -> %8d triangles in %6.2f s CPU: %7.0f "
           "triangles/s (target >= 50000), %7.0f background facets/s; %.0f x an octree build "
           "of the output; min angle %.1f, q>=0.7 %.1f%%, %lld crossing triangle pairs; hash "
           "%016llx\n",
           kind, bs_name(method), method == dflt ? "*" : " ", bg.ntri, h, m.ntri, t1 - t0, m.ntri / (t1 - t0 + 1e-12),
           bg.ntri / (t1 - t0 + 1e-12), (t1 - t0) / (t2 - t1 + 1e-12), r.min_angle,
           100 * r.q07_fraction, (long long)nx, bs_hash(&m));
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &bg);
}

int main(void)
{
    gr_ctx *ctx;
    int method, dflt;
    gr_ctx_create(&ctx);
    dflt = bs_default_method(ctx);
    printf("surf: graft's default method (gr_surf_opts.method 0) is %s%s; its lines are marked *\n",
           dflt == GR_SURF_DEFAULT ? "neither method (the default meshed differently)"
                                   : bs_name(dflt),
           dflt == GR_SURF_FRONT ? "" : " (issue 4 targets the front: --method front)");
    for (method = GR_SURF_REMESH; method <= GR_SURF_FRONT; method++) {
        bs_case(ctx, "sphere", 0.05, 0.011, method, dflt); /* finer than the background */
        bs_case(ctx, "sphere", 0.005, 0.02, method, dflt); /* coarser than the background */
        bs_case(ctx, "naca", 0.02, 0.01, method, dflt);
    }
    gr_ctx_destroy(ctx);
    return 0;
}
