/* cmd_shape.c - `graft shape KIND [options] -o OUT`: write a parametric
 * test geometry (gr_shape_make) to any mesh format, STL by default one
 * solid per zone. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli/cli.h"

static void shape_usage(FILE *f)
{
    fprintf(f,
            "usage: graft shape KIND [options] -o OUT.stl\n"
            "kinds: box plate sphere naca nacelle pylon wbn chine vg pitot\n"
            "  --n N            resolution (segments of the kind's main curve)\n"
            "  --size H         target edge length instead of --n\n"
            "  --scale S        multiply every coordinate (after building)\n"
            "  --at X,Y,Z       then translate (half models keep Y = 0)\n"
            "  --half | --full  half model open in y = 0 (naca, wbn) or full\n"
            "  --plate          also a plate under vg, chine, pitot\n"
            "  --length --width --height --radius --thickness --depth L\n"
            "  --naca DDDD --chord C --span B --taper T\n"
            "  --sweep DEG --dihedral DEG --angle DEG\n"
            "  --binary | --ascii  STL flavour (default: ASCII, one solid per zone, when\n"
            "                   there are several zones, else binary)\n"
            "see README.md for each kind's parameters and defaults\n");
}

typedef struct shape_flag {
    const char *flag;
    size_t off;
    int kind; /* 0: > 0 length, 1: angle (0 allowed), 2: depth (>= 0) */
} shape_flag;

static const shape_flag shape_flags[] = {
    {"--size", offsetof(gr_shape_opts, size), 0},
    {"--scale", offsetof(gr_shape_opts, scale), 0},
    {"--length", offsetof(gr_shape_opts, length), 0},
    {"--width", offsetof(gr_shape_opts, width), 0},
    {"--height", offsetof(gr_shape_opts, height), 0},
    {"--radius", offsetof(gr_shape_opts, radius), 0},
    {"--thickness", offsetof(gr_shape_opts, thickness), 0},
    {"--chord", offsetof(gr_shape_opts, chord), 0},
    {"--span", offsetof(gr_shape_opts, span), 0},
    {"--taper", offsetof(gr_shape_opts, taper), 0},
    {"--depth", offsetof(gr_shape_opts, depth), 2},
    {"--sweep", offsetof(gr_shape_opts, sweep), 1},
    {"--dihedral", offsetof(gr_shape_opts, dihedral), 1},
    {"--angle", offsetof(gr_shape_opts, angle), 1},
};

static int shape_parse_at(const char *s, double at[3])
{
    char *e;
    int k;
    for (k = 0; k < 3; k++) {
        at[k] = strtod(s, &e);
        if (e == s || (k < 2 && *e != ',') || (k == 2 && *e != '\0'))
            return 0;
        s = e + 1;
    }
    return 1;
}

static int shape_parse_naca(const char *s, int32_t *out)
{
    int k;
    for (k = 0; k < 4; k++)
        if (s[k] < '0' || s[k] > '9')
            return 0;
    if (s[4] != '\0')
        return 0;
    *out = (int32_t)atoi(s);
    return 1;
}

int gr_cmd_shape(int argc, char **argv)
{
    const char *cmd = "shape", *kind = NULL, *out = NULL, *val;
    gr_shape_opts o;
    gr_write_opts wo;
    gr_mesh m;
    gr_ctx *ctx;
    int i, rc, bad = 0;
    size_t k;

    memset(&o, 0, sizeof o);
    memset(&wo, 0, sizeof wo);
    for (i = 1; i < argc && !bad; i++) {
        int done = 0;
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            shape_usage(stdout);
            return GR_EXIT_OK;
        }
        for (k = 0; k < sizeof shape_flags / sizeof shape_flags[0] && !done; k++) {
            const shape_flag *f = &shape_flags[k];
            double x;
            if (!gr_cli_flag_value(argc, argv, &i, f->flag, &val, &bad))
                continue;
            done = 1;
            if (!gr_cli_double(cmd, f->flag, val, &x)) {
                bad = 1;
            } else if (f->kind == 0 && !(x > 0.0)) {
                fprintf(stderr, "graft shape: %s must be positive, got %s\n", f->flag, val);
                bad = 1;
            } else if (f->kind == 2 && x < 0.0) {
                fprintf(stderr, "graft shape: %s must be >= 0, got %s\n", f->flag, val);
                bad = 1;
            } else {
                /* the library reads 0 as "default": say "really zero" */
                if (x == 0.0)
                    x = f->kind == 1 ? 1e-300 : -1.0;
                *(double *)((char *)&o + f->off) = x;
            }
        }
        if (done || bad)
            continue;
        if (gr_cli_flag_value(argc, argv, &i, "--n", &val, &bad)) {
            long n;
            if (!gr_cli_int(cmd, "--n", val, &n) || n < 1 || n > 100000) {
                fprintf(stderr, "graft shape: --n must be between 1 and 100000\n");
                bad = 1;
            }
            o.n = (int32_t)n;
        } else if (gr_cli_flag_value(argc, argv, &i, "--at", &val, &bad)) {
            if (!shape_parse_at(val, o.at)) {
                fprintf(stderr, "graft shape: --at expects X,Y,Z, got '%s'\n", val);
                bad = 1;
            }
        } else if (gr_cli_flag_value(argc, argv, &i, "--naca", &val, &bad)) {
            if (!shape_parse_naca(val, &o.naca)) {
                fprintf(stderr, "graft shape: --naca expects 4 digits such as 0012, got '%s'\n",
                        val);
                bad = 1;
            }
        } else if (gr_cli_flag_value(argc, argv, &i, "-o", &val, &bad) ||
                   gr_cli_flag_value(argc, argv, &i, "--output", &val, &bad)) {
            out = val;
        } else if (bad) {
            break;
        } else if (strcmp(argv[i], "--half") == 0) {
            o.half = 1;
        } else if (strcmp(argv[i], "--full") == 0) {
            o.half = 2;
        } else if (strcmp(argv[i], "--plate") == 0) {
            o.plate = 1;
        } else if (strcmp(argv[i], "--binary") == 0) {
            wo.binary = 1;
        } else if (strcmp(argv[i], "--ascii") == 0) {
            wo.binary = -1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "graft shape: unknown option '%s'\n", argv[i]);
            bad = 1;
        } else if (!kind) {
            kind = argv[i];
        } else {
            fprintf(stderr, "graft shape: one KIND only ('%s' and '%s')\n", kind, argv[i]);
            bad = 1;
        }
    }
    if (!bad && (!kind || !out)) {
        fprintf(stderr, "graft shape: %s\n", !kind ? "KIND is missing" : "-o OUT is missing");
        bad = 1;
    }
    if (bad) {
        shape_usage(stderr);
        return GR_EXIT_USAGE;
    }
    if (!(ctx = gr_cli_ctx(cmd, 0)))
        return GR_EXIT_FAIL;
    gr_mesh_init(&m);
    rc = gr_shape_make(ctx, kind, &o, &m);
    if (rc != GR_OK) {
        gr_cli_fail(ctx, cmd, rc);
        gr_ctx_destroy(ctx);
        return rc == GR_EINVAL ? GR_EXIT_USAGE : GR_EXIT_FAIL;
    }
    rc = gr_mesh_write(ctx, out, &m, &wo);
    if (rc == GR_OK) {
        int32_t z;
        fprintf(stderr, "graft shape: %s -> %s: %d nodes, %d triangles, zones", kind, out,
                (int)m.nnode, (int)m.ntri);
        for (z = 0; z < m.nzone; z++)
            fprintf(stderr, " %s", m.zone[z].name);
        fputc('\n', stderr);
    } else {
        gr_cli_fail(ctx, cmd, rc);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return rc == GR_OK ? GR_EXIT_OK : GR_EXIT_FAIL;
}
