/* bench_front.c - the surface mesher's two methods side by side: the
 * direct advancing front (--method front) and the local remesher, on
 * every graft shape with its defaults and on the STL files of
 * ../shared/data/stl when present.  Per case: triangles, smallest angle,
 * share of triangles with quality >= 0.7, and process CPU time (clock(),
 * so the figures do not depend on how busy the machine is), with the
 * ratio front / remesh, the output's open edges and, for the front,
 * whether it fell back to the remesher ("fallback").  KIND+plate and
 * KIND+full are the shape with --plate or --full, its coordinates rounded
 * to float (as read back from an STL).
 *
 *   bench_front [-v] [FILE.stl|KIND[+plate|+full] ...]   (no argument: every case)
 *   -v: the surface mesher's debug log on stderr */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "graft.h"

static int bf_verbose, bf_fallbacks;

static double bf_cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static void bf_log(void *user, int level, const char *msg)
{
    (void)user;
    if (strstr(msg, "remesher takes over"))
        bf_fallbacks++;
    if (bf_verbose || level <= GR_LOG_WARN)
        fprintf(stderr, "  [log] %s\n", msg);
}

static int bf_cmp(const void *x, const void *y)
{
    const int64_t *p = (const int64_t *)x, *q = (const int64_t *)y;
    return (*p > *q) - (*p < *q);
}

/* Edges of m on one triangle only (-1: out of memory). */
static int32_t bf_open_edges(const gr_mesh *m)
{
    int64_t *e = (int64_t *)malloc(3 * (size_t)m->ntri * sizeof(int64_t) + 8);
    int32_t t, k, n = 0;
    size_t i, j, ne = 3 * (size_t)m->ntri;
    if (!e)
        return -1;
    for (t = 0; t < m->ntri; t++)
        for (k = 0; k < 3; k++) {
            int64_t a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            e[3 * (size_t)t + (size_t)k] = a < b ? a * m->nnode + b : b * m->nnode + a;
        }
    qsort(e, ne, sizeof *e, bf_cmp);
    for (i = 0; i < ne; i = j) {
        for (j = i + 1; j < ne && e[j] == e[i]; j++)
            ;
        n += j - i == 1;
    }
    free(e);
    return n;
}

/* One method on bg: 0 when it ran. */
static int bf_run(gr_ctx *ctx, const gr_mesh *bg, int method, gr_surf_report *r, double *cpu,
                  int32_t *open)
{
    gr_surf_opts o;
    gr_mesh m;
    double t0;
    memset(&o, 0, sizeof o);
    o.method = method;
    t0 = bf_cpu();
    if (gr_surf_mesh(ctx, bg, &o, &m, r) != GR_OK)
        return -1;
    *cpu = bf_cpu() - t0;
    *open = bf_open_edges(&m);
    gr_mesh_free(ctx, &m);
    return 0;
}

static void bf_case(gr_ctx *ctx, const char *name, const gr_mesh *bg)
{
    gr_surf_report r[2];
    double cpu[2] = {0, 0};
    int32_t open[2] = {0, 0};
    int ok[2], k, fb = 0;
    static const int method[2] = {GR_SURF_FRONT, GR_SURF_REMESH};
    for (k = 0; k < 2; k++) {
        bf_fallbacks = 0;
        ok[k] = bf_run(ctx, bg, method[k], &r[k], &cpu[k], &open[k]) == 0;
        if (k == 0)
            fb = bf_fallbacks;
        if (!ok[k])
            printf("%-40s %-6s failed: %s\n", name, k ? "remesh" : "front", gr_ctx_message(ctx));
    }
    for (k = 0; k < 2; k++)
        if (ok[k])
            printf("%-40s %-6s %7d triangles  min angle %6.2f  q>=0.7 %5.1f%%  open edges %d"
                   "  cpu %7.3f s%s\n", name, k ? "remesh" : "front", r[k].ntri, r[k].min_angle,
                   100 * r[k].q07_fraction, (int)open[k], cpu[k],
                   k == 0 && fb ? "  fallback" : "");
    if (ok[0] && ok[1])
        printf("%-40s front/remesh cpu %.2f\n", name, cpu[0] / (cpu[1] > 0 ? cpu[1] : 1e-9));
}

static void bf_one(gr_ctx *ctx, const char *what)
{
    gr_mesh bg;
    gr_shape_opts so;
    char kind[64];
    const char *plus = strchr(what, '+');
    size_t n = strlen(what);
    int rc;
    memset(&so, 0, sizeof so);
    snprintf(kind, sizeof kind, "%.*s", plus ? (int)(plus - what) : (int)n, what);
    if (plus) {
        so.plate = strcmp(plus, "+plate") == 0;
        so.half = strcmp(plus, "+full") == 0 ? 2 : 0;
    }
    rc = n > 4 && strcmp(what + n - 4, ".stl") == 0 ? gr_mesh_read(ctx, what, &bg)
                                                    : gr_shape_make(ctx, kind, &so, &bg);
    if (rc == GR_OK && plus) {
        int32_t i;
        for (i = 0; i < 3 * bg.nnode; i++)
            bg.xyz[i] = (double)(float)bg.xyz[i];
    }
    if (rc != GR_OK) {
        printf("%s: %s\n", what, gr_ctx_message(ctx));
        return;
    }
    bf_case(ctx, what, &bg);
    gr_mesh_free(ctx, &bg);
}

int main(int argc, char **argv)
{
    static const char *stl[] = {"tcad-wing.stl", "tcad-fuselage-open.stl", "tcad-shuttle.stl",
                                "ilmatar-wing-binary.stl",
                                "cape-bullet-5-interpenetrating.stl"};
    gr_ctx *ctx;
    int i, any = 0;
    static const char *extra[] = {"pitot+plate", "wbn+full", "vg+plate", "chine+plate"};
    if (gr_ctx_create(&ctx) != GR_OK)
        return 1;
    gr_ctx_set_log(ctx, bf_log, NULL);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-v") == 0) {
            bf_verbose = 1;
            continue;
        }
        bf_one(ctx, argv[i]);
        any = 1;
    }
    if (!any) {
        const char *kind;
        for (i = 0; (kind = gr_shape_kind(i)) != NULL; i++)
            bf_one(ctx, kind);
        for (i = 0; i < (int)(sizeof extra / sizeof extra[0]); i++)
            bf_one(ctx, extra[i]);
        for (i = 0; i < (int)(sizeof stl / sizeof stl[0]); i++) {
            char path[512];
            FILE *f;
            snprintf(path, sizeof path, "../shared/data/stl/%s", stl[i]);
            if (!(f = fopen(path, "rb")))
                continue;
            fclose(f);
            bf_one(ctx, path);
        }
    }
    gr_ctx_destroy(ctx);
    return 0;
}
