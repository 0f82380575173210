/* cmd_surf.c - `graft surf IN.stl -o OUT [options]`: the surface mesher on
 * an STL background, with the quality table at the end. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli/cli.h"

static void surf_usage(FILE *f)
{
    fprintf(f,
            "usage: graft surf IN.stl -o OUT.stl|.vtk|.vtu [options]\n"
            "  --size h              target edge length (default: model diagonal / 40)\n"
            "  --feature-angle deg   folds sharper than this are ridges (default 40)\n"
            "  --curvature p         refine to p points per radian of curvature\n"
            "  --gradation g         size ratio limit between neighbours (default 1.2)\n"
            "  --min-size h          lower bound of the size field (default size / 100)\n"
            "  --box x0,y0,z0,x1,y1,z1,h   size at most h in this box (repeatable)\n"
            "  --ridges D.txt        ridge node table: lines 'zoneA zoneB [x1|y2|z3] nodes'\n"
            "  --original C.stl      project the final nodes onto this geometry\n"
            "  --iterations n        improvement sweeps (default 6 with the front, 12\n"
            "                        with the remesher)\n"
            "  --method front|remesh advancing front from the ridges (default), or local\n"
            "                        operations on the background\n"
            "  --merge-tol d         first merge background nodes closer than d (model units)\n"
            "  --progress            show progress on stderr even when not a terminal\n");
}

/* lo <= x <= hi, else a message saying what is wanted. */
static int surf_in_range(const char *flag, double x, double lo, double hi, const char *want)
{
    if (x >= lo && x <= hi)
        return 1;
    fprintf(stderr, "graft surf: %s must be %s, got %g\n", flag, want, x);
    return 0;
}

static int surf_parse_box(const char *s, gr_size_box *b)
{
    double v[7];
    int n = 0;
    const char *p = s;
    while (n < 7) {
        char *e;
        v[n++] = strtod(p, &e);
        if (e == p)
            return 0;
        p = e;
        if (*p == ',')
            p++;
        else
            break;
    }
    if (n != 7 || *p)
        return 0;
    memcpy(b->lo, v, 3 * sizeof(double));
    memcpy(b->hi, v + 3, 3 * sizeof(double));
    b->h = v[6];
    return b->h > 0 && b->lo[0] <= b->hi[0] && b->lo[1] <= b->hi[1] && b->lo[2] <= b->hi[2];
}

static void surf_table(const gr_surf_report *r)
{
    fprintf(stderr,
            "graft surf: %d nodes, %d triangles, %d ridges, %d corners, %d patches, %.3f s\n"
            "  angle min / max      %8.2f / %.2f deg\n"
            "  quality min / mean   %8.3f / %.3f   (>= 0.7: %.1f%%)\n"
            "  area                 %.6g\n",
            r->nnode, r->ntri, r->ncurve, r->ncorner, r->npatch, r->seconds, r->min_angle,
            r->max_angle, r->q_min, r->q_mean, 100.0 * r->q07_fraction, r->area);
    if (r->nopen_edges)
        fprintf(stderr, "  open background edges %d (meshed as an open surface)\n", r->nopen_edges);
    if (r->nleft_ridge_nodes)
        fprintf(stderr, "  %d background ridge nodes could not be removed\n", r->nleft_ridge_nodes);
}

/* gr_surf_mesh checks the smaller of its input and output for crossings
 * (the input when refining); graft surf also checks a refined output, so a
 * crossing the mesher made is said too (graft mesh checks its wall itself). */
static int surf_check_refined(gr_ctx *ctx, const gr_mesh *bg, const gr_mesh *m)
{
    int64_t nx = 0;
    int32_t a = -1, b = -1;
    const double *p;
    int rc;
    if (m->ntri < bg->ntri)
        return GR_OK;
    rc = gr_surface_intersections(ctx, m, &nx, &a, &b);
    if (rc != GR_OK || nx <= 0)
        return rc;
    p = m->xyz + 3 * (size_t)m->tri[3 * a];
    fprintf(stderr, "graft surf: warning: the surface mesh intersects itself: %lld triangle "
            "pairs, the first triangles %d and %d near (%g, %g, %g)\n", (long long)nx,
            (int)a + 1, (int)b + 1, p[0], p[1], p[2]);
    return GR_OK;
}

int gr_cmd_surf(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *ridges = NULL, *orig = NULL, *val;
    gr_size_box boxes[64];
    gr_surf_opts o;
    gr_surf_report rep;
    gr_mesh bg, m, cm;
    gr_ridge_rule *rules = NULL;
    gr_ctx *ctx;
    int i, rc, bad = 0, progress = 0;
    long it;
    double merge_tol = 0;
    memset(&o, 0, sizeof o);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            surf_usage(stdout);
            return GR_EXIT_OK;
        } else if (gr_cli_flag_value(argc, argv, &i, "-o", &val, &bad)) {
            out = val;
        } else if (gr_cli_flag_value(argc, argv, &i, "--size", &val, &bad)) {
            if (!gr_cli_double("surf", "--size", val, &o.size))
                return GR_EXIT_USAGE;
            if (o.size <= 0) {
                fprintf(stderr, "graft surf: --size must be positive, got %s\n", val);
                return GR_EXIT_USAGE;
            }
        } else if (gr_cli_flag_value(argc, argv, &i, "--feature-angle", &val, &bad)) {
            if (!gr_cli_double("surf", "--feature-angle", val, &o.feature_angle) ||
                !surf_in_range("--feature-angle", o.feature_angle, 1e-300, 179.999, "in (0, 180)"))
                return GR_EXIT_USAGE;
        } else if (gr_cli_flag_value(argc, argv, &i, "--curvature", &val, &bad)) {
            if (!gr_cli_double("surf", "--curvature", val, &o.curvature) ||
                !surf_in_range("--curvature", o.curvature, 0.0, 1e300, ">= 0"))
                return GR_EXIT_USAGE;
        } else if (gr_cli_flag_value(argc, argv, &i, "--gradation", &val, &bad)) {
            if (!gr_cli_double("surf", "--gradation", val, &o.gradation) ||
                !surf_in_range("--gradation", o.gradation, 1.0, 1e300, ">= 1"))
                return GR_EXIT_USAGE;
        } else if (gr_cli_flag_value(argc, argv, &i, "--min-size", &val, &bad)) {
            if (!gr_cli_double("surf", "--min-size", val, &o.min_size) ||
                !surf_in_range("--min-size", o.min_size, 1e-300, 1e300, "> 0"))
                return GR_EXIT_USAGE;
        } else if (gr_cli_flag_value(argc, argv, &i, "--box", &val, &bad)) {
            if (o.nbox == 64 || !surf_parse_box(val, &boxes[o.nbox])) {
                fprintf(stderr, "graft surf: --box wants x0,y0,z0,x1,y1,z1,h with h > 0 "
                                "(at most 64 boxes), got '%s'\n", val);
                return GR_EXIT_USAGE;
            }
            o.nbox++;
        } else if (gr_cli_flag_value(argc, argv, &i, "--merge-tol", &val, &bad)) {
            if (!gr_cli_double("surf", "--merge-tol", val, &merge_tol))
                return GR_EXIT_USAGE;
            if (merge_tol <= 0) {
                fprintf(stderr, "graft surf: --merge-tol must be positive, got %s\n", val);
                return GR_EXIT_USAGE;
            }
        } else if (gr_cli_flag_value(argc, argv, &i, "--ridges", &val, &bad)) {
            ridges = val;
        } else if (gr_cli_flag_value(argc, argv, &i, "--original", &val, &bad)) {
            orig = val;
        } else if (gr_cli_flag_value(argc, argv, &i, "--iterations", &val, &bad)) {
            if (!gr_cli_int("surf", "--iterations", val, &it))
                return GR_EXIT_USAGE;
            if (it < 1 || it > 1000) {
                fprintf(stderr, "graft surf: --iterations takes 1..1000, got %s\n", val);
                return GR_EXIT_USAGE;
            }
            o.iterations = (int32_t)it;
        } else if (gr_cli_flag_value(argc, argv, &i, "--method", &val, &bad)) {
            if (strcmp(val, "front") != 0 && strcmp(val, "remesh") != 0) {
                fprintf(stderr, "graft surf: --method takes front or remesh, got '%s'\n", val);
                return GR_EXIT_USAGE;
            }
            o.method = val[0] == 'f' ? GR_SURF_FRONT : GR_SURF_REMESH;
        } else if (bad) {
            return GR_EXIT_USAGE;
        } else if (strcmp(argv[i], "--progress") == 0) {
            progress = 1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "graft surf: unknown option '%s'\n", argv[i]);
            return GR_EXIT_USAGE;
        } else if (!in) {
            in = argv[i];
        } else {
            fprintf(stderr, "graft surf: too many arguments\n");
            return GR_EXIT_USAGE;
        }
    }
    if (!in || !out) {
        fprintf(stderr, "graft surf: %s is missing\n", !in ? "IN.stl" : "-o OUT");
        surf_usage(stderr);
        return GR_EXIT_USAGE;
    }
    o.box = boxes;
    if (!(ctx = gr_cli_ctx("surf", progress)))
        return GR_EXIT_FAIL;
    gr_mesh_init(&cm);
    rc = gr_mesh_write_check(ctx, out, NULL); /* a bad -o before the meshing */
    if (rc == GR_OK)
        rc = gr_mesh_read(ctx, in, &bg);
    if (rc != GR_OK) {
        gr_cli_fail(ctx, "surf", rc);
        gr_ctx_destroy(ctx);
        return GR_EXIT_USAGE;
    }
    if (merge_tol > 0) {
        int32_t nm;
        if ((rc = gr_mesh_merge_nodes(ctx, &bg, merge_tol, &nm)) != GR_OK)
            goto fail;
        fprintf(stderr, "graft surf: merged %d nodes within %g\n", (int)nm, merge_tol);
    }
    if (ridges && (rc = gr_ridge_table_read(ctx, ridges, &rules, &o.nrule)) != GR_OK)
        goto fail;
    o.rule = rules;
    if (orig) {
        if ((rc = gr_mesh_read(ctx, orig, &cm)) != GR_OK)
            goto fail;
        o.original = &cm;
    }
    rc = gr_surf_mesh(ctx, &bg, &o, &m, &rep);
    if (rc != GR_OK) {
        char msg[1200];
        snprintf(msg, sizeof msg, "%s: %s", in, gr_ctx_message(ctx));
        fprintf(stderr, "graft surf: %s\n", msg);
        rc = GR_EXIT_FAIL;
        goto done;
    }
    if ((rc = surf_check_refined(ctx, &bg, &m)) != GR_OK) {
        gr_mesh_free(ctx, &m);
        goto fail;
    }
    rc = gr_mesh_write(ctx, out, &m, NULL);
    gr_mesh_free(ctx, &m);
    if (rc != GR_OK)
        goto fail;
    surf_table(&rep);
    rc = GR_EXIT_OK;
    goto done;
fail:
    gr_cli_fail(ctx, "surf", rc);
    rc = GR_EXIT_FAIL;
done:
    gr_free(ctx, rules);
    gr_mesh_free(ctx, &bg);
    gr_mesh_free(ctx, &cm);
    gr_ctx_destroy(ctx);
    return rc;
}
