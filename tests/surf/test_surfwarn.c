/* test_surfwarn.c - gr_surf_mesh's self-intersection warning (its own
 * grid search, surf.c) counts the pairs gr_surface_intersections counts:
 * on the interpenetrating cape bullets and on a sphere whose nodes are
 * jittered until facets cross. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

typedef struct tw_log {
    long long pairs; /* from the last warning, -1 none */
} tw_log;

static void tw_on_log(void *user, int level, const char *msg)
{
    tw_log *l = (tw_log *)user;
    const char *p = strstr(msg, "intersects itself: ");
    if (level == GR_LOG_WARN && p)
        l->pairs = strtoll(p + strlen("intersects itself: "), NULL, 10);
}

/* Mesh bg at size h (coarse enough that the warning checks the
 * background) and compare the warning's count with the library's. */
static void tw_compare(gr_ctx *ctx, const gr_mesh *bg, double h, int method, int64_t *count)
{
    gr_surf_opts o;
    gr_surf_report r;
    gr_mesh m;
    tw_log l;
    int32_t a, b;
    l.pairs = -1;
    gr_ctx_set_log(ctx, tw_on_log, &l);
    memset(&o, 0, sizeof o);
    o.size = h;
    o.method = method;
    GR_CHECK_OK(ctx, gr_surf_mesh(ctx, bg, &o, &m, &r));
    GR_CHECK(m.ntri > bg->ntri); /* so the warning checked bg */
    GR_CHECK_OK(ctx, gr_surface_intersections(ctx, bg, count, &a, &b));
    GR_CHECK_EQ(l.pairs, *count > 0 ? (long long)*count : -1LL);
    gr_ctx_set_log(ctx, NULL, NULL);
    gr_mesh_free(ctx, &m);
}

static void test_cape_bullets(void)
{
    const char *path = gr_test_data("stl/cape-bullet-5-interpenetrating.stl");
    gr_ctx *ctx;
    gr_mesh bg;
    int64_t n = 0;
    if (!path) {
        gr_test_skip("../shared/data/stl/cape-bullet-5-interpenetrating.stl absent");
        return;
    }
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &bg));
    tw_compare(ctx, &bg, 0.2, GR_SURF_REMESH, &n);
    GR_CHECK(n > 0);
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

static void test_jittered_sphere(void)
{
    gr_ctx *ctx;
    gr_shape_opts so;
    gr_mesh bg;
    int64_t n = 0;
    uint32_t s = 12345;
    int32_t i;
    gr_ctx_create(&ctx);
    memset(&so, 0, sizeof so);
    so.size = 0.1;
    GR_CHECK_OK(ctx, gr_shape_make(ctx, "sphere", &so, &bg));
    for (i = 0; i < 3 * bg.nnode; i++) {
        s = s * 1664525u + 1013904223u;
        if ((s >> 8) % 7 == 0)
            bg.xyz[i] += 0.08 * ((double)(s >> 8) / 16777216.0 - 0.5);
    }
    tw_compare(ctx, &bg, 0.05, GR_SURF_REMESH, &n);
    GR_CHECK(n > 0);
    gr_mesh_free(ctx, &bg);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_cape_bullets);
    GR_RUN(test_jittered_sphere);
    return gr_test_end("test_surfwarn");
}
