/* test_params.c - the baseline parameter file (input E): every key, the
 * far-field forms, symmetry planes, comments, errors naming the line, and
 * the formatted report reading back to the same values. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

static int prt_parse(gr_ctx *ctx, const char *text, gr_vol_params *p)
{
    gr_vol_params_default(p);
    return gr_vol_params_parse(ctx, text, strlen(text), "E.txt", p);
}

static void test_defaults(void)
{
    gr_vol_params p;
    gr_vol_params_default(&p);
    GR_CHECK_NEAR(p.growth_ratio, 1.2, 0);
    GR_CHECK_NEAR(p.gradation, 1.2, 0);
    GR_CHECK_NEAR(p.alpha, 2.0, 0);
    GR_CHECK_EQ(p.sym_axis, -1);
    GR_CHECK_EQ(p.has_box, 0);
}

static void test_every_key(void)
{
    gr_ctx *ctx;
    gr_vol_params p;
    const char *text = "# baseline\n"
                       "first_height = 1e-5\n"
                       "growth_ratio=1.15   # per layer\n"
                       "\n"
                       "  layers = 25\n"
                       "convex_angle = 60\r\n"
                       "surface_size = 0.02\n"
                       "gradation = 1.3\n"
                       "farfield = -10, -10, -10, 20, 0, 10\n"
                       "symmetry = y=0\n"
                       "alpha = 3\n"
                       "feature_angle = 30\n"
                       "merge_tol = 1e-4\n"
                       "surface_method = front\n";
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, prt_parse(ctx, text, &p));
    GR_CHECK_NEAR(p.first_height, 1e-5, 0);
    GR_CHECK_NEAR(p.growth_ratio, 1.15, 0);
    GR_CHECK_EQ(p.layers, 25);
    GR_CHECK_NEAR(p.convex_angle, 60, 0);
    GR_CHECK_NEAR(p.surface_size, 0.02, 0);
    GR_CHECK_NEAR(p.gradation, 1.3, 0);
    GR_CHECK_EQ(p.has_box, 1);
    GR_CHECK_NEAR(p.box[0], -10, 0);
    GR_CHECK_NEAR(p.box[4], 0, 0);
    GR_CHECK_NEAR(p.box[5], 10, 0);
    GR_CHECK_EQ(p.sym_axis, 1);
    GR_CHECK_NEAR(p.sym_value, 0, 0);
    GR_CHECK_NEAR(p.alpha, 3, 0);
    GR_CHECK_NEAR(p.feature_angle, 30, 0);
    GR_CHECK_NEAR(p.merge_tol, 1e-4, 0);
    GR_CHECK_EQ(p.surface_method, GR_SURF_FRONT);
    GR_CHECK_OK(ctx, gr_vol_params_check(ctx, &p));
    GR_CHECK_OK(ctx, prt_parse(ctx, "farfield = 15\nsymmetry = z = -1.5\n"
                                    "total_height = 0.1\n", &p));
    GR_CHECK_EQ(p.has_box, 0);
    GR_CHECK_NEAR(p.farfield, 15, 0);
    GR_CHECK_EQ(p.sym_axis, 2);
    GR_CHECK_NEAR(p.sym_value, -1.5, 0);
    GR_CHECK_NEAR(p.total_height, 0.1, 0);
    gr_ctx_destroy(ctx);
}

/* The error names the file and line and says what is wrong. */
static void prt_bad(gr_ctx *ctx, const char *text, const char *want)
{
    gr_vol_params p;
    int rc = prt_parse(ctx, text, &p);
    GR_CHECK(rc == GR_EINVAL || rc == GR_EFORMAT);
    if (!strstr(gr_ctx_message(ctx), want)) {
        printf("  message '%s' lacks '%s'\n", gr_ctx_message(ctx), want);
        GR_CHECK(0);
    }
}

static void test_errors_name_the_line(void)
{
    gr_ctx *ctx;
    gr_ctx_create(&ctx);
    prt_bad(ctx, "layers = 5\nwall_spacing = 3\n", "E.txt:2: unknown key 'wall_spacing'");
    prt_bad(ctx, "first_height 1e-5\n", "E.txt:1: expected 'key = value'");
    prt_bad(ctx, "\n\nfirst_height = abc\n", "E.txt:3: first_height: 'abc' is not a number");
    prt_bad(ctx, "first_height = nan\n", "E.txt:1");
    prt_bad(ctx, "first_height = -1\n", "out of range");
    prt_bad(ctx, "growth_ratio = 0.9\n", "E.txt:1: growth_ratio");
    prt_bad(ctx, "layers = 2.5\n", "E.txt:1: layers");
    prt_bad(ctx, "layers = 0\n", "E.txt:1: layers");
    prt_bad(ctx, "farfield = 1,2,3\n", "E.txt:1: farfield");
    prt_bad(ctx, "farfield = 0,0,0,1,-1,1\n", "not below max");
    prt_bad(ctx, "farfield = 0.5\n", "E.txt:1: farfield");
    prt_bad(ctx, "farfield = 0.2\n", "out of range");
    prt_bad(ctx, "symmetry = w=0\n", "E.txt:1: symmetry");
    prt_bad(ctx, "symmetry = y=\n", "E.txt:1: symmetry");
    prt_bad(ctx, "alpha =\n", "E.txt:1: alpha needs a value");
    prt_bad(ctx, "layers = 3\nlayers = 4\n", "E.txt:2: layers is given twice");
    prt_bad(ctx, "merge_tol = -1e-3\n", "E.txt:1: merge_tol");
    prt_bad(ctx, "surface_method = delaunay\n", "E.txt:1: surface_method: 'delaunay'");
    {
        gr_vol_params p;
        gr_vol_params_default(&p);
        GR_CHECK_EQ(gr_vol_params_parse(ctx, "layers = 3\0\n", 12, "E.txt", &p), GR_EFORMAT);
        GR_CHECK(strstr(gr_ctx_message(ctx), "E.txt:1: NUL") != NULL);
    }
    gr_ctx_destroy(ctx);
}

static void test_consistency(void)
{
    gr_ctx *ctx;
    gr_vol_params p;
    gr_ctx_create(&ctx);
    gr_vol_params_default(&p);
    GR_CHECK_EQ(gr_vol_params_check(ctx, &p), GR_EINVAL); /* no first height */
    GR_CHECK(strstr(gr_ctx_message(ctx), "first_height") != NULL);
    p.first_height = 0.1;
    p.surface_size = 0.05;
    GR_CHECK_EQ(gr_vol_params_check(ctx, &p), GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(ctx), "surface size") != NULL);
    p.first_height = 1e-3;
    p.layers = 5;
    p.total_height = 1;
    GR_CHECK_EQ(gr_vol_params_check(ctx, &p), GR_EINVAL);
    p.layers = 0;
    GR_CHECK_OK(ctx, gr_vol_params_check(ctx, &p));
    gr_ctx_destroy(ctx);
}

/* The report form parses back to the same values (doubles bit-exact). */
static void test_format_round_trip(void)
{
    gr_ctx *ctx;
    gr_vol_params p, q;
    char buf[2048];
    int n;
    gr_ctx_create(&ctx);
    gr_vol_params_default(&p);
    p.first_height = 1.0 / 3e5;
    p.layers = 17;
    p.surface_size = 0.1 / 7;
    p.has_box = 1;
    p.box[0] = -1.0 / 3;
    p.box[1] = 0;
    p.box[2] = -2;
    p.box[3] = 5;
    p.box[4] = 3;
    p.box[5] = 2.0 / 3;
    p.sym_axis = 1;
    p.sym_value = 0.0;
    p.merge_tol = 1e-4 / 3;
    p.surface_method = GR_SURF_REMESH;
    n = gr_vol_params_format(&p, buf, sizeof buf);
    GR_CHECK(n > 0 && (size_t)n < sizeof buf);
    GR_CHECK_EQ(gr_vol_params_format(&p, NULL, 0), n);
    GR_CHECK_OK(ctx, prt_parse(ctx, buf, &q));
    GR_CHECK(memcmp(&p, &q, sizeof p) == 0);
    /* truncated output is still NUL-terminated */
    GR_CHECK_EQ(gr_vol_params_format(&p, buf, 10), n);
    GR_CHECK_EQ((long long)strlen(buf), 9);
    gr_ctx_destroy(ctx);
}

static void test_read_file(void)
{
    gr_ctx *ctx;
    gr_vol_params p;
    const char *path = gr_test_tmp("params_e.txt");
    FILE *f = fopen(path, "w");
    gr_ctx_create(&ctx);
    GR_CHECK(f != NULL);
    if (!f)
        return;
    fputs("first_height = 2e-4\nlayers = 8\n", f);
    fclose(f);
    gr_vol_params_default(&p);
    GR_CHECK_OK(ctx, gr_vol_params_read(ctx, path, &p));
    GR_CHECK_EQ(p.layers, 8);
    GR_CHECK_EQ(gr_vol_params_read(ctx, gr_test_tmp("no_such_params.txt"), &p), GR_EIO);
    GR_CHECK(strstr(gr_ctx_message(ctx), "no_such_params.txt") != NULL);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_defaults);
    GR_RUN(test_every_key);
    GR_RUN(test_errors_name_the_line);
    GR_RUN(test_consistency);
    GR_RUN(test_format_round_trip);
    GR_RUN(test_read_file);
    return gr_test_end("test_params");
}
