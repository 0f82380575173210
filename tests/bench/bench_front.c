/* bench_front.c - the surface mesher's two methods side by side: the
 * direct advancing front (--method front) and the local remesher, on
 * every graft shape with its defaults and on the STL files of
 * ../shared/data/stl when present.  Per case: triangles, smallest angle,
 * share of triangles with quality >= 0.7, and process CPU time (clock(),
 * so the figures do not depend on how busy the machine is), with the
 * ratio front / remesh.
 *
 *   bench_front [-v] [FILE.stl|KIND ...]   (no argument: every case)
 *   -v: the surface mesher's debug log on stderr */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "graft.h"

static double bf_cpu(void)
{
    return (double)clock() / CLOCKS_PER_SEC;
}

static void bf_log(void *user, int level, const char *msg)
{
    (void)user;
    (void)level;
    fprintf(stderr, "  [log] %s\n", msg);
}

/* One method on bg: 0 when it ran. */
static int bf_run(gr_ctx *ctx, const gr_mesh *bg, int method, gr_surf_report *r, double *cpu)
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
    gr_mesh_free(ctx, &m);
    return 0;
}

static void bf_case(gr_ctx *ctx, const char *name, const gr_mesh *bg)
{
    gr_surf_report r[2];
    double cpu[2] = {0, 0};
    int ok[2], k;
    static const int method[2] = {GR_SURF_FRONT, GR_SURF_REMESH};
    for (k = 0; k < 2; k++) {
        ok[k] = bf_run(ctx, bg, method[k], &r[k], &cpu[k]) == 0;
        if (!ok[k])
            printf("%-40s %-6s failed: %s\n", name, k ? "remesh" : "front", gr_ctx_message(ctx));
    }
    for (k = 0; k < 2; k++)
        if (ok[k])
            printf("%-40s %-6s %7d triangles  min angle %6.2f  q>=0.7 %5.1f%%  cpu %7.3f s%s",
                   name, k ? "remesh" : "front", r[k].ntri, r[k].min_angle,
                   100 * r[k].q07_fraction, cpu[k], k == 0 ? "\n" : "");
    if (ok[0] && ok[1])
        printf("  front/remesh cpu %.2f\n", cpu[0] / (cpu[1] > 0 ? cpu[1] : 1e-9));
    else if (ok[1])
        printf("\n");
}

static void bf_one(gr_ctx *ctx, const char *what)
{
    gr_mesh bg;
    size_t n = strlen(what);
    int rc = n > 4 && strcmp(what + n - 4, ".stl") == 0 ? gr_mesh_read(ctx, what, &bg)
                                                         : gr_shape_make(ctx, what, NULL, &bg);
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
    if (gr_ctx_create(&ctx) != GR_OK)
        return 1;
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-v") == 0) {
            gr_ctx_set_log(ctx, bf_log, NULL);
            continue;
        }
        bf_one(ctx, argv[i]);
        any = 1;
    }
    if (!any) {
        const char *kind;
        for (i = 0; (kind = gr_shape_kind(i)) != NULL; i++)
            bf_one(ctx, kind);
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
