/* cmd_stretch.c - `graft stretch`: print a Vinokur node distribution
 * (gr_vinokur), one position per line. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli/cli.h"

static void stretch_usage(FILE *f)
{
    fprintf(f, "usage: graft stretch --length L --nodes N --s0 A [--s1 B]\n"
               "  Vinokur's stretching: N node positions from 0 to L, first interval A,\n"
               "  last interval B (one-sided, free far end, when --s1 is absent; give\n"
               "  only --s1 for a distribution clustered at the far end).\n"
               "  Prints one position per line (%%.17g).\n");
}

int gr_cmd_stretch(int argc, char **argv)
{
    const char *cmd = "stretch";
    double L = 0.0, s0 = 0.0, s1 = 0.0;
    long n = 0;
    int i, bad = 0, haveL = 0, haven = 0, have0 = 0, have1 = 0, rc;
    gr_ctx *ctx;
    double *x;

    for (i = 1; i < argc && !bad; i++) {
        const char *v = NULL;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            stretch_usage(stdout);
            return GR_EXIT_OK;
        } else if (gr_cli_flag_value(argc, argv, &i, "--length", &v, &bad)) {
            bad = !gr_cli_double(cmd, "--length", v, &L);
            haveL = 1;
        } else if (gr_cli_flag_value(argc, argv, &i, "--nodes", &v, &bad)) {
            bad = !gr_cli_int(cmd, "--nodes", v, &n);
            haven = 1;
        } else if (gr_cli_flag_value(argc, argv, &i, "--s0", &v, &bad)) {
            bad = !gr_cli_double(cmd, "--s0", v, &s0);
            have0 = 1;
        } else if (gr_cli_flag_value(argc, argv, &i, "--s1", &v, &bad)) {
            bad = !gr_cli_double(cmd, "--s1", v, &s1);
            have1 = 1;
        } else if (!bad) {
            fprintf(stderr, "graft stretch: unknown argument '%s'\n", argv[i]);
            bad = 1;
        }
    }
    if (!bad && (!haveL || !haven || (!have0 && !have1))) {
        fprintf(stderr, "graft stretch: --length, --nodes and --s0 (or --s1) are required\n");
        bad = 1;
    }
    if (!bad && !(L > 0.0)) {
        fprintf(stderr, "graft stretch: --length must be positive, got %g\n", L);
        bad = 1;
    }
    if (!bad && (n < 2 || n > 100000000L)) {
        fprintf(stderr, "graft stretch: --nodes must be between 2 and 1e8, got %ld\n", n);
        bad = 1;
    }
    if (!bad && ((have0 && !(s0 > 0.0)) || (have1 && !(s1 > 0.0)))) {
        fprintf(stderr, "graft stretch: spacings must be positive\n");
        bad = 1;
    }
    if (bad) {
        stretch_usage(stderr);
        return GR_EXIT_USAGE;
    }
    ctx = gr_cli_ctx(cmd, 0);
    if (!ctx)
        return GR_EXIT_FAIL;
    x = (double *)gr_alloc(ctx, (size_t)n, sizeof *x);
    if (!x) {
        rc = gr_cli_fail(ctx, cmd, GR_ENOMEM);
        gr_ctx_destroy(ctx);
        return rc;
    }
    rc = gr_vinokur(ctx, L, (int32_t)n, have0 ? s0 : 0.0, have1 ? s1 : 0.0, x);
    if (rc != GR_OK) {
        /* an impossible request (bad values, or spacings no distribution of
         * n nodes can meet: GR_EFAIL) is a usage error, not a failure */
        int code = rc == GR_EINVAL || rc == GR_EFAIL ? GR_EXIT_USAGE : GR_EXIT_FAIL;
        gr_cli_fail(ctx, cmd, rc);
        gr_free(ctx, x);
        gr_ctx_destroy(ctx);
        return code;
    }
    for (i = 0; i < (int)n; i++)
        printf("%.17g\n", x[i]);
    gr_free(ctx, x);
    gr_ctx_destroy(ctx);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "graft stretch: cannot write the output\n");
        return GR_EXIT_FAIL;
    }
    return GR_EXIT_OK;
}
