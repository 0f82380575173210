/* cmd_convert.c - `graft convert IN OUT [--msh 22|41] [--binary] [--ascii]`:
 * read any supported mesh format and write another, chosen by extension. */
#include <stdio.h>
#include <string.h>
#include "cli/cli.h"

static void convert_usage(FILE *f)
{
    fprintf(f, "usage: graft convert IN OUT [--msh 22|41] [--binary|--ascii] [--progress]\n"
               "  formats by extension: .stl .ugrid .lb8.ugrid .b8.ugrid (.lb8l/.b8l read)\n"
               "  .su2 .msh .vtk .vtu\n");
}

int gr_cmd_convert(int argc, char **argv)
{
    const char *in = NULL, *out = NULL, *val;
    gr_write_opts o;
    gr_mesh m;
    gr_ctx *ctx;
    int i, rc, bad = 0, progress = 0;
    memset(&o, 0, sizeof o);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            convert_usage(stdout);
            return GR_EXIT_OK;
        } else if (gr_cli_flag_value(argc, argv, &i, "--msh", &val, &bad)) {
            if (strcmp(val, "22") == 0 || strcmp(val, "2.2") == 0)
                o.msh_version = 22;
            else if (strcmp(val, "41") == 0 || strcmp(val, "4.1") == 0)
                o.msh_version = 41;
            else {
                fprintf(stderr, "graft convert: --msh takes 22 or 41, got '%s'\n", val);
                return GR_EXIT_USAGE;
            }
        } else if (bad) {
            return GR_EXIT_USAGE;
        } else if (strcmp(argv[i], "--binary") == 0) {
            o.binary = 1;
        } else if (strcmp(argv[i], "--progress") == 0) {
            progress = 1;
        } else if (strcmp(argv[i], "--ascii") == 0) {
            o.binary = -1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "graft convert: unknown option '%s'\n", argv[i]);
            return GR_EXIT_USAGE;
        } else if (!in) {
            in = argv[i];
        } else if (!out) {
            out = argv[i];
        } else {
            fprintf(stderr, "graft convert: too many arguments\n");
            return GR_EXIT_USAGE;
        }
    }
    if (!in || !out) {
        fprintf(stderr, "graft convert: %s is missing\n", !in ? "IN" : "OUT");
        convert_usage(stderr);
        return GR_EXIT_USAGE;
    }
    if (!(ctx = gr_cli_ctx("convert", progress)))
        return GR_EXIT_FAIL;
    rc = gr_mesh_read(ctx, in, &m);
    if (rc != GR_OK) {
        gr_cli_fail(ctx, "convert", rc);
        gr_ctx_destroy(ctx);
        return GR_EXIT_USAGE;
    }
    rc = gr_mesh_write(ctx, out, &m, &o);
    if (rc == GR_OK)
        fprintf(stderr, "graft convert: %s -> %s: %d nodes, %d tri, %d quad, %d tet, %d pyr, "
                        "%d prism, %d hex\n", in, out, m.nnode, m.ntri, m.nquad, m.ntet,
                m.npyr, m.npri, m.nhex);
    else
        gr_cli_fail(ctx, "convert", rc);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return rc == GR_OK ? GR_EXIT_OK : GR_EXIT_FAIL;
}
