/* cmd_mesh.c - `graft mesh GEOM.stl -o MESH [--params E.txt] [--key value]`:
 * the baseline hybrid mesh (surface, prism layers, far field, tetrahedra)
 * with a timing line per stage, the graft check table at the end and a
 * report file holding the parameters used (readable back as --params). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli/cli.h"
#include "core/ctx.h"
#include "io/ioutil.h"

static const char *const cmesh_keys[] = {"first_height", "growth_ratio", "layers",
                                         "total_height", "convex_angle", "surface_size",
                                         "gradation", "farfield", "symmetry", "alpha",
                                         "feature_angle", "merge_tol", "surface_method"};
#define CMESH_NKEY (int)(sizeof cmesh_keys / sizeof cmesh_keys[0])

static void cmesh_usage(FILE *f)
{
    fprintf(f,
            "usage: graft mesh GEOM.stl -o MESH.ugrid|.msh|.su2|.vtu|... [options]\n"
            "  --params E.txt        parameter file: 'key = value' lines, '#' comments\n"
            "  --first_height h      first prism layer height (required)\n"
            "  --growth_ratio r      layer height ratio (default 1.2)\n"
            "  --layers n            prism layers (default 10, or from total_height)\n"
            "  --total_height H      total layer height instead of --layers\n"
            "  --convex_angle deg    sharper convex ridges get multiple marching\n"
            "                        directions (default 75; 0: off)\n"
            "  --surface_size h      surface edge length (default model diagonal / 40)\n"
            "  --gradation g         size growth (default 1.2)\n"
            "  --farfield f|x0,y0,z0,x1,y1,z1  far-field box: f model sizes around the\n"
            "                        model (default 10), or the box itself; solids of\n"
            "                        GEOM named farfield* replace the box\n"
            "  --symmetry y=0        symmetry plane (half models; 'none' by default)\n"
            "  --alpha a             remeshing-domain factor kept for graft insert (2)\n"
            "  --feature_angle deg   surface ridges (default 40)\n"
            "  --merge_tol d         first merge wall nodes closer than d (model units):\n"
            "                        trailing-edge strips thinner than the mesh should see\n"
            "  --surface_method m    front or remesh (default front; see graft surf)\n"
            "  --report R.txt        where the report goes (default MESH.report)\n"
            "  --progress            show progress on stderr even when not a terminal\n"
            "Flags override the parameter file.  Exit 0: mesh written and valid; 1:\n"
            "failed (nothing written); 2: bad usage or unreadable input.\n");
}

static int cmesh_key(const char *flag)
{
    int k;
    if (strncmp(flag, "--", 2) != 0)
        return -1;
    for (k = 0; k < CMESH_NKEY; k++)
        if (strcmp(flag + 2, cmesh_keys[k]) == 0)
            return k;
    return -1;
}

static void cmesh_times(const gr_mesh_report *r)
{
    fprintf(stderr, "graft mesh: surface     %8.3f s  %d nodes, %d triangles, min angle %.1f deg\n",
            r->seconds_surf, r->surf.nnode, r->surf.ntri, r->surf.min_angle);
    fprintf(stderr, "graft mesh: layers      %8.3f s  %d wall faces x %d layers, %d reduced "
                    "(%d at ridge ends), %d nodes with %d marching directions\n",
            r->seconds_layers, r->layers.nwall_faces, r->layers.nlayers, r->layers.nreduced,
            r->layers.nridge_end_faces, r->layers.nmulti_nodes, r->layers.nmulti_dirs);
    fprintf(stderr, "graft mesh: farfield    %8.3f s\n", r->seconds_farfield);
    fprintf(stderr, "graft mesh: tetrahedra  %8.3f s  %d tetrahedra (front %.3f s, improvement "
                    "%.3f s), %d repairs, dihedral %.2f..%.2f deg, %.2f%% in [10, 160]\n",
            r->seconds_tets, r->tets.ntet, r->tets.seconds_front, r->tets.seconds_improve,
            r->tets.nretries, r->tets.min_dihedral, r->tets.max_dihedral,
            100.0 * r->tets.frac_10_160);
    fprintf(stderr, "graft mesh: total       %8.3f s\n", r->seconds_total);
}

/* The report: the parameters used (parseable as --params), then figures as
 * comments. */
static int cmesh_report(gr_ctx *ctx, const char *path, const char *geom, const gr_vol_params *p,
                        const gr_mesh_report *r, const gr_check_report *cr)
{
    gr_wfile w;
    char buf[4096];
    gr_vol_params_format(p, buf, sizeof buf);
    GR_TRY(gr_wfile_open(ctx, &w, path));
    gr_wfile_printf(&w, "# graft mesh report: parameters used (read back with --params)\n"
                        "# geometry %s\n", geom);
    gr_wfile_puts(&w, buf);
    gr_wfile_printf(&w, "# surface: %d nodes %d triangles, min angle %.2f deg, q>=0.7 %.2f%%\n",
                    r->surf.nnode, r->surf.ntri, r->surf.min_angle, 100 * r->surf.q07_fraction);
    gr_wfile_printf(&w, "# layers: %d wall faces, %d layers, %d reduced stacks (%d at ridge "
                        "ends, without a prism stack), %d nodes with multiple marching "
                        "directions (%d directions), %d symmetry quads\n",
                    r->layers.nwall_faces, r->layers.nlayers, r->layers.nreduced,
                    r->layers.nridge_end_faces, r->layers.nmulti_nodes, r->layers.nmulti_dirs,
                    r->layers.nsym_quads);
    gr_wfile_printf(&w, "# layers: first height within 1%% on %.2f%% of wall faces, min "
                        "prism corner Jacobian / its own mean %.3f\n",
                    100 * r->layers.first_height_ok, r->layers.min_jac_ratio);
    gr_wfile_printf(&w, "# tetrahedra: %d, %d repairs, dihedral %.2f..%.2f deg, %.3f%% in "
                        "[10, 160]\n",
                    r->tets.ntet, r->tets.nretries, r->tets.min_dihedral, r->tets.max_dihedral,
                    100 * r->tets.frac_10_160);
    gr_wfile_printf(&w, "# mesh: %lld nodes, %lld tetrahedra, %lld pyramids, %lld prisms, "
                        "%lld hexahedra, %s\n",
                    (long long)cr->nnode, (long long)cr->ntet, (long long)cr->npyr,
                    (long long)cr->npri, (long long)cr->nhex, cr->valid ? "valid" : "INVALID");
    gr_wfile_printf(&w, "# seconds: surface %.3f layers %.3f farfield %.3f tetrahedra %.3f "
                        "total %.3f\n",
                    r->seconds_surf, r->seconds_layers, r->seconds_farfield, r->seconds_tets,
                    r->seconds_total);
    return gr_wfile_commit(ctx, &w);
}

typedef struct cmesh_args {
    const char *in, *out, *params, *report;
    const char *val[CMESH_NKEY];
    int progress;
} cmesh_args;

static int cmesh_parse(int argc, char **argv, cmesh_args *a)
{
    int i, bad = 0, k;
    const char *val;
    memset(a, 0, sizeof *a);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0) {
            cmesh_usage(stdout);
            return -1;
        } else if (gr_cli_flag_value(argc, argv, &i, "-o", &val, &bad)) {
            a->out = val;
        } else if (gr_cli_flag_value(argc, argv, &i, "--params", &val, &bad)) {
            a->params = val;
        } else if (gr_cli_flag_value(argc, argv, &i, "--report", &val, &bad)) {
            a->report = val;
        } else if (bad) {
            return GR_EXIT_USAGE;
        } else if (strcmp(argv[i], "--progress") == 0) {
            a->progress = 1;
        } else if ((k = cmesh_key(argv[i])) >= 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "graft mesh: %s needs a value\n", argv[i]);
                return GR_EXIT_USAGE;
            }
            a->val[k] = argv[++i];
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "graft mesh: unknown option '%s'\n", argv[i]);
            return GR_EXIT_USAGE;
        } else if (!a->in) {
            a->in = argv[i];
        } else {
            fprintf(stderr, "graft mesh: too many arguments\n");
            return GR_EXIT_USAGE;
        }
    }
    if (!a->in || !a->out) {
        fprintf(stderr, "graft mesh: %s is missing\n", !a->in ? "GEOM.stl" : "-o MESH");
        cmesh_usage(stderr);
        return GR_EXIT_USAGE;
    }
    return GR_EXIT_OK;
}

/* The values' check (gr_vol_params_check) before any work, its message
 * naming the parameter file when a value it compares came from there. */
static int cmesh_params_check(gr_ctx *ctx, const cmesh_args *a, const gr_vol_params *p)
{
    char msg[GR_MSG_MAX];
    const char *m;
    int rc = gr_vol_params_check(ctx, p), k, from_file = 0;
    if (rc == GR_OK || !a->params)
        return rc;
    for (k = 0; k < CMESH_NKEY; k++)
        if (!a->val[k] && (strcmp(cmesh_keys[k], "first_height") == 0 ||
                           strcmp(cmesh_keys[k], "surface_size") == 0 ||
                           strcmp(cmesh_keys[k], "layers") == 0 ||
                           strcmp(cmesh_keys[k], "total_height") == 0))
            from_file = 1;
    if (!from_file)
        return rc;
    m = gr_ctx_message(ctx);
    if (strncmp(m, "params: ", 8) == 0)
        m += 8;
    snprintf(msg, sizeof msg, "%s: %s", a->params, m);
    return gr_error(ctx, rc, "%s", msg);
}

/* The parameter file, then the flags over it. */
static int cmesh_params(gr_ctx *ctx, const cmesh_args *a, gr_vol_params *p)
{
    int k;
    gr_vol_params_default(p);
    if (a->params)
        GR_TRY(gr_vol_params_read(ctx, a->params, p));
    for (k = 0; k < CMESH_NKEY; k++)
        if (a->val[k]) {
            char where[80];
            snprintf(where, sizeof where, "--%s", cmesh_keys[k]);
            GR_TRY(gr_vol_params_set(ctx, p, cmesh_keys[k], a->val[k], where));
        }
    return GR_OK;
}

int gr_cmd_mesh(int argc, char **argv)
{
    cmesh_args a;
    gr_vol_params p;
    gr_mesh_report rep;
    gr_check_report cr;
    gr_check_opts co;
    gr_mesh geom, m;
    gr_ctx *ctx;
    char rpath[4200];
    int rc = cmesh_parse(argc, argv, &a);
    if (rc != GR_EXIT_OK)
        return rc < 0 ? GR_EXIT_OK : rc;
    if (!(ctx = gr_cli_ctx("mesh", a.progress)))
        return GR_EXIT_FAIL;
    gr_mesh_init(&geom);
    gr_mesh_init(&m);
    /* a bad -o is found before the meshing, not after it */
    if ((rc = cmesh_params(ctx, &a, &p)) != GR_OK ||
        (rc = gr_mesh_write_check(ctx, a.out, NULL)) != GR_OK ||
        (rc = gr_mesh_read(ctx, a.in, &geom)) != GR_OK) {
        gr_cli_fail(ctx, "mesh", rc);
        gr_ctx_destroy(ctx);
        return GR_EXIT_USAGE;
    }
    if ((rc = cmesh_params_check(ctx, &a, &p)) != GR_OK)
        goto fail;
    rc = gr_mesh_make(ctx, &geom, &p, &m, &rep);
    if (rc != GR_OK) {
        fprintf(stderr, "graft mesh: %s: %s\n", a.in, gr_ctx_message(ctx));
        rc = GR_EXIT_FAIL;
        goto done;
    }
    cmesh_times(&rep);
    memset(&co, 0, sizeof co);
    if ((rc = gr_mesh_check(ctx, &m, &co, &cr)) != GR_OK)
        goto fail;
    if (!cr.valid) {
        gr_cli_check_table(a.in, &cr, 1, 0);
        fprintf(stderr, "graft mesh: %s: the mesh made is INVALID (a bug: please report it "
                        "with the input); nothing written\n", a.in);
        rc = GR_EXIT_FAIL;
        goto done;
    }
    snprintf(rpath, sizeof rpath, "%s.report", a.out);
    /* the report first: a mesh is never left without it, nor it without the mesh */
    if ((rc = cmesh_report(ctx, a.report ? a.report : rpath, a.in, &rep.params, &rep, &cr)) !=
        GR_OK)
        goto fail;
    if ((rc = gr_mesh_write(ctx, a.out, &m, NULL)) != GR_OK) {
        remove(a.report ? a.report : rpath);
        goto fail;
    }
    gr_cli_check_table(a.out, &cr, 1, 0);
    rc = GR_EXIT_OK;
    goto done;
fail:
    gr_cli_fail(ctx, "mesh", rc);
    rc = GR_EXIT_FAIL;
done:
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &geom);
    gr_ctx_destroy(ctx);
    return rc;
}
