/* cmd_check.c - `graft check MESH [--json] [--quiet] [--allow-open]
 * [--no-quality] [--worst] [--threads N]`: validity and quality of a mesh or surface
 * (gr_mesh_check).  Human table by default, one JSON object with --json.
 * Exit 0 valid, 1 invalid (offenders listed), 2 unreadable or bad usage. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "cli/cli.h"

static void ccheck_usage(FILE *f)
{
    fprintf(f, "usage: graft check MESH [--json] [--quiet] [--allow-open] [--no-quality]\n"
               "                   [--worst] [--threads N] [--progress]\n"
               "  validity (exact orientation, conforming faces, closed boundary with\n"
               "  inward normals, duplicate/orphan nodes, zone types) and quality of a\n"
               "  hybrid mesh; a file with faces only is checked as a closed surface.\n"
               "  --json        one JSON object on stdout (for scripts)\n"
               "  --quiet       only the verdict line\n"
               "  --allow-open  element faces without a boundary face, and open\n"
               "                surface edges, are warnings (partial boundary, half model)\n"
               "  --no-quality  validity only\n"
               "  --worst       list the 10 worst-shaped elements (faces) with their place\n"
               "  --threads N   1 = serial (default 2)\n"
               "  --progress    progress on stderr even when it is not a terminal\n"
               "  exit 0 valid, 1 invalid, 2 unreadable\n");
}

static const char *const ccheck_kind_names[4] = {"tetrahedra", "pyramids", "prisms",
                                                 "hexahedra"};
static const char *const ccheck_kind_one[4] = {"tetrahedron", "pyramid", "prism",
                                               "hexahedron"};

/* What each issue means, for the human table. */
static const char *ccheck_issue_text(int issue)
{
    switch (issue) {
    case GR_ISSUE_INVERTED: return "inverted or flat elements";
    case GR_ISSUE_FACE_SAME_ORIENT: return "faces run the same way by both elements";
    case GR_ISSUE_FACE_MISMATCH: return "quads with the same nodes, other edges";
    case GR_ISSUE_FACE_MULTI: return "faces of three or more elements";
    case GR_ISSUE_OPEN_FACE: return "element faces without neighbour or boundary";
    case GR_ISSUE_BFACE_FLIPPED: return "boundary faces pointing out of the volume";
    case GR_ISSUE_BFACE_ORPHAN: return "boundary faces on no element";
    case GR_ISSUE_BFACE_DUP: return "duplicate boundary faces";
    case GR_ISSUE_BFACE_INTERIOR: return "boundary faces inside the volume";
    case GR_ISSUE_DUP_NODE: return "duplicate nodes";
    case GR_ISSUE_ORPHAN_NODE: return "unused nodes";
    case GR_ISSUE_ZONE_UNTYPED: return "zones without a boundary type";
    case GR_ISSUE_SURF_OPEN_EDGE: return "open edges";
    case GR_ISSUE_SURF_MULTI_EDGE: return "edges of three or more faces";
    case GR_ISSUE_SURF_ORIENT: return "edges run the same way by two faces";
    case GR_ISSUE_SURF_DEGENERATE: return "degenerate faces";
    case GR_ISSUE_SURF_CROSSING: return "crossing triangle pairs in one part";
    case GR_ISSUE_SURF_OVERLAP: return "crossing triangle pairs of two parts";
    default: return "?";
    }
}

/* Issues worth a line even when zero, for this kind of mesh. */
static int ccheck_relevant(int issue, int surface)
{
    int surf_issue = issue >= GR_ISSUE_SURF_OPEN_EDGE && issue <= GR_ISSUE_SURF_OVERLAP;
    int common = issue == GR_ISSUE_DUP_NODE || issue == GR_ISSUE_ORPHAN_NODE ||
                 issue == GR_ISSUE_ZONE_UNTYPED;
    return common || (surface ? surf_issue : !surf_issue);
}

static const char *ccheck_what(const gr_check_item *it)
{
    switch (it->what) {
    case GR_ITEM_ELEM: return it->kind >= 0 && it->kind < 4 ? ccheck_kind_one[it->kind] : "element";
    case GR_ITEM_TRI: return "boundary triangle";
    case GR_ITEM_QUAD: return "boundary quad";
    case GR_ITEM_NODE: return "node";
    default: return "zone";
    }
}

/* ---- JSON ---- */

static void ccheck_jnum(double x)
{
    if (isfinite(x))
        printf("%.17g", x);
    else
        printf("null");
}

static void ccheck_jstr(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            printf("\\%c", c);
        else if (c < 0x20)
            printf("\\u%04x", c);
        else
            putchar(c);
    }
    putchar('"');
}

static void ccheck_jstats(const char *name, const gr_quality_stats *q, int surface)
{
    printf("\"%s\":{\"n\":%lld,", name, (long long)q->n);
    printf(surface ? "\"area_min\":" : "\"volume_min\":");
    ccheck_jnum(q->vol_min);
    printf(surface ? ",\"area_max\":" : ",\"volume_max\":");
    ccheck_jnum(q->vol_max);
    printf(surface ? ",\"area_total\":" : ",\"volume_total\":");
    ccheck_jnum(q->vol_sum);
    printf(",\"quality_min\":");
    ccheck_jnum(q->quality_min);
    printf(",\"quality_mean\":");
    ccheck_jnum(q->quality_mean);
    printf(surface ? ",\"angle_min\":" : ",\"dihedral_min\":");
    ccheck_jnum(q->dihedral_min);
    printf(surface ? ",\"angle_max\":" : ",\"dihedral_max\":");
    ccheck_jnum(q->dihedral_max);
    printf(",\"aspect_max\":");
    ccheck_jnum(q->aspect_max);
    printf(",\"aspect_mean\":");
    ccheck_jnum(q->aspect_mean);
    printf(",\"skew_max\":");
    ccheck_jnum(q->skew_max);
    printf(",\"skew_mean\":");
    ccheck_jnum(q->skew_mean);
    if (surface)
        printf(",\"angle_below_20\":%lld,\"quality_below_0_7\":%lld}", (long long)q->nlow,
               (long long)q->nout);
    else
        printf(",\"dihedral_below_5\":%lld,\"dihedral_outside_10_160\":%lld}",
               (long long)q->nlow, (long long)q->nout);
}

static const char *ccheck_worst_what(const gr_check_worst *w)
{
    if (w->what == GR_ITEM_ELEM)
        return w->kind >= 0 && w->kind < 4 ? ccheck_kind_one[w->kind] : "element";
    return w->what == GR_ITEM_TRI ? "triangle" : "quad";
}

static void ccheck_jworst(const gr_check_report *r)
{
    int i;
    printf(",\"worst\":[");
    for (i = 0; i < r->nworst; i++) {
        const gr_check_worst *w = &r->worst[i];
        printf("%s{\"what\":\"%s\",\"id\":%lld,\"xyz\":[", i ? "," : "", ccheck_worst_what(w),
               (long long)w->id);
        ccheck_jnum(w->xyz[0]);
        putchar(',');
        ccheck_jnum(w->xyz[1]);
        putchar(',');
        ccheck_jnum(w->xyz[2]);
        printf("],\"angle_min\":");
        ccheck_jnum(w->angle_min);
        printf(",\"angle_max\":");
        ccheck_jnum(w->angle_max);
        putchar('}');
    }
    putchar(']');
}

static void ccheck_json(const char *path, const gr_check_report *r, int quality)
{
    int i, k, first = 1;
    printf("{\"file\":");
    ccheck_jstr(path);
    printf(",\"valid\":%s,\"surface\":%s,\"seconds\":", r->valid ? "true" : "false",
           r->surface ? "true" : "false");
    ccheck_jnum(r->seconds);
    printf(",\"counts\":{\"nodes\":%lld,\"triangles\":%lld,\"quads\":%lld,\"tetrahedra\":%lld,"
           "\"pyramids\":%lld,\"prisms\":%lld,\"hexahedra\":%lld,\"interior_faces\":%lld,"
           "\"boundary_faces\":%lld,\"edges\":%lld}",
           (long long)r->nnode, (long long)r->ntri, (long long)r->nquad, (long long)r->ntet,
           (long long)r->npyr, (long long)r->npri, (long long)r->nhex,
           (long long)r->nface_interior, (long long)r->nface_boundary, (long long)r->nedge);
    printf(",\"issues\":{");
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        printf("%s\"%s\":%lld", i ? "," : "", gr_check_issue_name(i), (long long)r->issue[i]);
    printf("},\"errors\":[");
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        if (r->fatal[i] && r->issue[i] > 0) {
            printf("%s\"%s\"", first ? "" : ",", gr_check_issue_name(i));
            first = 0;
        }
    printf("],\"warnings\":[");
    first = 1;
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        if (!r->fatal[i] && r->issue[i] > 0) {
            printf("%s\"%s\"", first ? "" : ",", gr_check_issue_name(i));
            first = 0;
        }
    printf("]");
    if (quality) {
        printf(",\"quality\":{");
        ccheck_jstats("all", &r->all, r->surface);
        for (k = 0; k < 4 && !r->surface; k++) {
            putchar(',');
            ccheck_jstats(ccheck_kind_names[k], &r->kind[k], 0);
        }
        printf("},\"layers\":{\"wall_guessed\":%s,\"stacks\":%lld,\"layers_min\":%d,"
               "\"layers_max\":%d,\"first_height_min\":",
               r->wall_guessed ? "true" : "false", (long long)r->nstack, (int)r->layers_min,
               (int)r->layers_max);
        ccheck_jnum(r->first_height_min);
        printf(",\"first_height_mean\":");
        ccheck_jnum(r->first_height_mean);
        printf(",\"first_height_max\":");
        ccheck_jnum(r->first_height_max);
        printf(",\"growth_min\":");
        ccheck_jnum(r->growth_min);
        printf(",\"growth_mean\":");
        ccheck_jnum(r->growth_mean);
        printf(",\"growth_max\":");
        ccheck_jnum(r->growth_max);
        printf("}");
        ccheck_jworst(r);
    }
    printf(",\"offenders\":[");
    for (i = 0; i < r->nlisted; i++) {
        const gr_check_item *it = &r->listed[i];
        static const char *const what[5] = {"element", "triangle", "quad", "node", "zone"};
        printf("%s{\"issue\":\"%s\",\"fatal\":%s,\"what\":\"%s\",", i ? "," : "",
               gr_check_issue_name(it->issue), r->fatal[it->issue] ? "true" : "false",
               it->what >= 0 && it->what < 5 ? what[it->what] : "?");
        if (it->what == GR_ITEM_ELEM && it->kind >= 0 && it->kind < 4)
            printf("\"kind\":\"%s\",", ccheck_kind_one[it->kind]);
        printf("\"id\":%lld", (long long)it->id);
        if (it->what != GR_ITEM_ZONE) {
            printf(",\"xyz\":[");
            ccheck_jnum(it->xyz[0]);
            putchar(',');
            ccheck_jnum(it->xyz[1]);
            putchar(',');
            ccheck_jnum(it->xyz[2]);
            putchar(']');
        }
        putchar('}');
    }
    printf("]}\n");
}

/* ---- human table ---- */

static void ccheck_row(const char *name, const gr_quality_stats *q, int surface)
{
    if (q->n == 0)
        return;
    printf("  %-11s %10lld %11.4g %11.4g %8.4f %8.4f %7.2f %7.2f %10.4g %7.4f\n", name,
           (long long)q->n, q->vol_min, q->vol_max, q->quality_min, q->quality_mean,
           q->dihedral_min, q->dihedral_max, q->aspect_max, q->skew_max);
    (void)surface;
}

static void ccheck_angle_row(const char *name, const gr_quality_stats *q)
{
    if (q->n == 0)
        return;
    printf("  %-11s %10lld %10lld %8.3f%% %10lld %8.3f%%\n", name, (long long)q->n,
           (long long)q->nlow, 100.0 * (double)q->nlow / (double)q->n, (long long)q->nout,
           100.0 * (double)q->nout / (double)q->n);
}

/* How many elements have bad angles, kind by kind; the worst with --worst. */
static void ccheck_angles(const gr_check_report *r, int worst)
{
    int i, k;
    if (r->surface) {
        printf("angles        faces   angle < 20            quality < 0.7\n");
        ccheck_angle_row("triangles", &r->all);
    } else {
        printf("angles        count dihedral < 5           outside [10, 160]\n");
        for (k = 0; k < 4; k++)
            if (r->kind[k].n > 0 && r->kind[k].n < r->all.n)
                ccheck_angle_row(ccheck_kind_names[k], &r->kind[k]);
        ccheck_angle_row("all", &r->all);
    }
    if (!worst || r->nworst == 0)
        return;
    printf("worst-shaped %s\n", r->surface ? "faces" : "elements");
    for (i = 0; i < r->nworst; i++) {
        const gr_check_worst *w = &r->worst[i];
        printf("  %-11s %10lld  %7.2f..%6.2f deg at (%.10g, %.10g, %.10g)\n",
               ccheck_worst_what(w), (long long)w->id, w->angle_min, w->angle_max, w->xyz[0],
               w->xyz[1], w->xyz[2]);
    }
}

void gr_cli_check_table(const char *path, const gr_check_report *r, int quality, int worst)
{
    int i, k, nfatal = 0, nwarn = 0;
    printf("%s: %s\n", path, r->surface ? "surface" : "volume mesh");
    printf("  nodes %lld, boundary triangles %lld, boundary quads %lld\n", (long long)r->nnode,
           (long long)r->ntri, (long long)r->nquad);
    if (!r->surface) {
        printf("  elements %lld: tetrahedra %lld, pyramids %lld, prisms %lld, hexahedra %lld\n",
               (long long)(r->ntet + r->npyr + r->npri + r->nhex), (long long)r->ntet,
               (long long)r->npyr, (long long)r->npri, (long long)r->nhex);
        printf("  faces: %lld interior, %lld on the boundary\n", (long long)r->nface_interior,
               (long long)r->nface_boundary);
    } else {
        printf("  edges %lld\n", (long long)r->nedge);
    }
    printf("validity\n");
    for (i = 0; i < GR_ISSUE_COUNT; i++) {
        const char *verdict = "ok";
        if (!ccheck_relevant(i, r->surface) && r->issue[i] == 0)
            continue;
        if (r->issue[i] > 0) {
            verdict = r->fatal[i] ? "ERROR" : "warning";
            if (r->fatal[i])
                nfatal++;
            else
                nwarn++;
        }
        printf("  %-46s %10lld  %s\n", ccheck_issue_text(i), (long long)r->issue[i], verdict);
    }
    if (quality && r->all.n > 0) {
        if (r->surface)
            printf("quality       faces    area min    area max   q min   q mean  ang min ang max"
                   " aspect max skew max\n");
        else
            printf("quality       count     vol min     vol max   q min   q mean  dih min dih max"
                   " aspect max skew max\n");
        for (k = 0; k < 4 && !r->surface; k++)
            if (r->kind[k].n > 0 && r->kind[k].n < r->all.n)
                ccheck_row(ccheck_kind_names[k], &r->kind[k], 0);
        ccheck_row("all", &r->all, r->surface);
        ccheck_angles(r, worst);
        if (r->nstack > 0) {
            printf("prism layers on %s: %lld stacks, %d..%d layers\n",
                   r->wall_guessed ? "all prism-capped boundary triangles (no wall zone)"
                                   : "wall zones",
                   (long long)r->nstack, (int)r->layers_min, (int)r->layers_max);
            printf("  first height min %.4g mean %.4g max %.4g; growth ratio min %.4g mean "
                   "%.4g max %.4g\n",
                   r->first_height_min, r->first_height_mean, r->first_height_max,
                   r->growth_min, r->growth_mean, r->growth_max);
        }
    }
    if (r->nlisted > 0) {
        printf("first offenders\n");
        for (i = 0; i < r->nlisted; i++) {
            const gr_check_item *it = &r->listed[i];
            if (it->what == GR_ITEM_ZONE)
                printf("  %-16s %s tag %lld\n", gr_check_issue_name(it->issue), ccheck_what(it),
                       (long long)it->id);
            else
                printf("  %-16s %s %lld at (%.10g, %.10g, %.10g)\n",
                       gr_check_issue_name(it->issue), ccheck_what(it), (long long)it->id,
                       it->xyz[0], it->xyz[1], it->xyz[2]);
        }
    }
    printf("%s: %s", path, r->valid ? "VALID" : "INVALID");
    if (nfatal || nwarn)
        printf(" (%d error kind%s, %d warning kind%s)", nfatal, nfatal == 1 ? "" : "s", nwarn,
               nwarn == 1 ? "" : "s");
    printf(", checked in %.3f s\n", r->seconds);
}

static void ccheck_quiet(const char *path, const gr_check_report *r)
{
    int i, first = 1;
    printf("%s: %s", path, r->valid ? "valid" : "INVALID");
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        if (r->fatal[i] && r->issue[i] > 0) {
            printf("%s %lld %s", first ? ":" : ",", (long long)r->issue[i],
                   gr_check_issue_name(i));
            first = 0;
        }
    printf("\n");
}

int gr_cmd_check(int argc, char **argv)
{
    const char *path = NULL, *val;
    int i, bad = 0, json = 0, quiet = 0, progress = 0, worst = 0, rc;
    gr_check_opts o;
    gr_check_report rep;
    gr_mesh m;
    gr_ctx *ctx;
    memset(&o, 0, sizeof o);
    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            ccheck_usage(stdout);
            return GR_EXIT_OK;
        } else if (gr_cli_flag_value(argc, argv, &i, "--threads", &val, &bad)) {
            long n;
            if (!gr_cli_int("check", "--threads", val, &n) || n < 1 || n > 64) {
                fprintf(stderr, "graft check: --threads takes 1..64\n");
                return GR_EXIT_USAGE;
            }
            o.nthread = (int32_t)n;
        } else if (bad) {
            return GR_EXIT_USAGE;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (strcmp(argv[i], "--quiet") == 0 || strcmp(argv[i], "-q") == 0) {
            quiet = 1;
        } else if (strcmp(argv[i], "--allow-open") == 0) {
            o.allow_open = 1;
        } else if (strcmp(argv[i], "--no-quality") == 0) {
            o.no_quality = 1;
        } else if (strcmp(argv[i], "--worst") == 0) {
            worst = 1;
        } else if (strcmp(argv[i], "--progress") == 0) {
            progress = 1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            fprintf(stderr, "graft check: unknown option '%s'\n", argv[i]);
            return GR_EXIT_USAGE;
        } else if (!path) {
            path = argv[i];
        } else {
            fprintf(stderr, "graft check: one mesh at a time\n");
            return GR_EXIT_USAGE;
        }
    }
    if (!path) {
        fprintf(stderr, "graft check: MESH is missing\n");
        ccheck_usage(stderr);
        return GR_EXIT_USAGE;
    }
    if (!(ctx = gr_cli_ctx("check", progress)))
        return GR_EXIT_USAGE;
    gr_mesh_init(&m);
    rc = gr_mesh_read(ctx, path, &m);
    if (rc == GR_OK && m.ntet + m.npyr + m.npri + m.nhex + m.ntri + m.nquad == 0) {
        fprintf(stderr, "graft check: %s: empty: no elements and no faces\n", path);
        gr_mesh_free(ctx, &m);
        gr_ctx_destroy(ctx);
        return GR_EXIT_FAIL;
    }
    if (rc == GR_OK)
        rc = gr_mesh_check(ctx, &m, &o, &rep);
    if (rc != GR_OK) {
        gr_cli_fail(ctx, "check", rc);
        gr_mesh_free(ctx, &m);
        gr_ctx_destroy(ctx);
        return GR_EXIT_USAGE;
    }
    if (json)
        ccheck_json(path, &rep, !o.no_quality);
    else if (quiet)
        ccheck_quiet(path, &rep);
    else
        gr_cli_check_table(path, &rep, !o.no_quality, worst);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    return rep.valid ? GR_EXIT_OK : GR_EXIT_FAIL;
}
