/* test_realdata.c - every mesh in ../shared/data/mesh (files written by
 * other tools) loads, passes gr_mesh_check, and survives a round trip
 * through every format graft writes with its counts and its verdict intact.
 * Skipped when ../shared/data is absent. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "mesh/mesh.h"

/* What the data folder's README says, and one known exception: the mixed
 * SU2 mesh is a structural test case whose two markers cover 80 of its
 * 5032 boundary faces (the "load" marker even lies inside the volume), so
 * its open faces are expected and it passes with allow_open. */
static const struct {
    const char *name;
    long long nnode, ntri, ntet;   /* -1: not stated */
    long long open_faces;          /* expected open faces (0: strictly valid) */
} rd_known[] = {
    {"cape-bullet-inviscid.ugrid", 14504, 6634, 76096, 0},
    {"su2-mixed-hex-prism-pyr.su2", 9161, -1, -1, 4952},
    {"su2-brick-prisms.su2", 16800, -1, 0, 0},
    {"su2-sphere-slice-hybrid.su2", 5652, -1, -1, 0},
};

static const char *const rd_ext[] = {".ugrid", ".lb8.ugrid", ".b8.ugrid", ".su2", ".msh",
                                     ".vtk", ".vtu", ".stl"};

static int rd_is_mesh(const char *n)
{
    size_t l = strlen(n);
    const char *e[] = {".ugrid", ".su2", ".msh", ".vtk", ".vtu"};
    size_t i;
    for (i = 0; i < sizeof e / sizeof e[0]; i++)
        if (l > strlen(e[i]) && strcmp(n + l - strlen(e[i]), e[i]) == 0)
            return 1;
    return 0;
}

static int rd_cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void rd_counts_equal(const gr_mesh *a, const gr_mesh *b, int surface_only)
{
    if (surface_only) {
        GR_CHECK_EQ(b->ntri, a->ntri);
        return;
    }
    GR_CHECK_EQ(b->nnode, a->nnode);
    GR_CHECK_EQ(b->ntri, a->ntri);
    GR_CHECK_EQ(b->nquad, a->nquad);
    GR_CHECK_EQ(b->ntet, a->ntet);
    GR_CHECK_EQ(b->npyr, a->npyr);
    GR_CHECK_EQ(b->npri, a->npri);
    GR_CHECK_EQ(b->nhex, a->nhex);
}

static long long rd_open_expected(const char *name)
{
    size_t i;
    for (i = 0; i < sizeof rd_known / sizeof rd_known[0]; i++)
        if (strcmp(rd_known[i].name, name) == 0)
            return rd_known[i].open_faces;
    return 0;
}

/* valid, or (for the known partial-boundary mesh) invalid by open faces only */
static void rd_expect_pass(gr_ctx *ctx, const char *what, const gr_mesh *m, long long open)
{
    gr_check_report r;
    gr_check_opts o;
    int i;
    memset(&o, 0, sizeof o);
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, m, &o, &r));
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        if (r.fatal[i] && r.issue[i] > 0 && !(i == GR_ISSUE_OPEN_FACE && open > 0)) {
            char msg[256];
            snprintf(msg, sizeof msg, "%s: %lld %s", what, (long long)r.issue[i],
                     gr_check_issue_name(i));
            gr_test_fail(__FILE__, __LINE__, msg);
        }
    GR_CHECK_EQ(r.issue[GR_ISSUE_OPEN_FACE], open);
    GR_CHECK_EQ(r.valid, open == 0);
    if (open > 0) {
        o.allow_open = 1;
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, m, &o, &r));
        GR_CHECK_EQ(r.valid, 1);
    }
    GR_CHECK(r.all.vol_min > 0);
}

static void rd_one(const char *dir, const char *name)
{
    char path[4096];
    gr_ctx *ctx;
    gr_mesh m;
    int rc;
    size_t i, e;
    long long open = rd_open_expected(name);
    snprintf(path, sizeof path, "%s/%s", dir, name);
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    rc = gr_mesh_read(ctx, path, &m);
    if (rc != GR_OK) {
        char msg[4400];
        snprintf(msg, sizeof msg, "%s does not load: %s", name, gr_ctx_message(ctx));
        gr_test_fail(__FILE__, __LINE__, msg);
        gr_ctx_destroy(ctx);
        return;
    }
    for (i = 0; i < sizeof rd_known / sizeof rd_known[0]; i++)
        if (strcmp(rd_known[i].name, name) == 0) {
            if (rd_known[i].nnode >= 0)
                GR_CHECK_EQ(m.nnode, rd_known[i].nnode);
            if (rd_known[i].ntri >= 0)
                GR_CHECK_EQ(m.ntri, rd_known[i].ntri);
            if (rd_known[i].ntet >= 0)
                GR_CHECK_EQ(m.ntet, rd_known[i].ntet);
        }
    GR_CHECK(gr_mesh_nelem(&m) > 0);
    rd_expect_pass(ctx, name, &m, open);
    for (e = 0; e < sizeof rd_ext / sizeof rd_ext[0]; e++) {
        char tmpname[512], what[600];
        const char *out;
        gr_mesh b;
        int stl = strcmp(rd_ext[e], ".stl") == 0;
        snprintf(tmpname, sizeof tmpname, "realdata-%s%s", name, rd_ext[e]);
        out = gr_test_tmp(tmpname);
        snprintf(what, sizeof what, "%s via %s", name, rd_ext[e]);
        if (stl && m.nquad > 0)
            continue; /* STL holds triangles only */
        rc = gr_mesh_write(ctx, out, &m, NULL);
        if (rc != GR_OK) {
            char msg[4800];
            snprintf(msg, sizeof msg, "%s: write failed: %s", what, gr_ctx_message(ctx));
            gr_test_fail(__FILE__, __LINE__, msg);
            continue;
        }
        gr_mesh_init(&b);
        rc = gr_mesh_read(ctx, out, &b);
        if (rc != GR_OK) {
            char msg[4800];
            snprintf(msg, sizeof msg, "%s: read back failed: %s", what, gr_ctx_message(ctx));
            gr_test_fail(__FILE__, __LINE__, msg);
            continue;
        }
        rd_counts_equal(&m, &b, stl);
        if (!stl)
            rd_expect_pass(ctx, what, &b, open);
        gr_mesh_free(ctx, &b);
        remove(out);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_real_meshes(void)
{
    const char *dir = gr_test_data("mesh");
    DIR *d;
    struct dirent *de;
    char *names[256];
    int n = 0, i;
    if (!dir) {
        gr_test_skip("../shared/data/mesh absent");
        return;
    }
    d = opendir(dir);
    GR_CHECK(d != NULL);
    if (!d)
        return;
    while ((de = readdir(d)) != NULL && n < 256)
        if (rd_is_mesh(de->d_name)) {
            names[n] = (char *)malloc(strlen(de->d_name) + 1);
            strcpy(names[n++], de->d_name);
        }
    closedir(d);
    GR_CHECK(n >= 4);
    qsort(names, (size_t)n, sizeof names[0], rd_cmp);
    for (i = 0; i < n; i++) {
        rd_one(dir, names[i]);
        free(names[i]);
    }
}

int main(void)
{
    GR_RUN(test_real_meshes);
    return gr_test_end("test_realdata");
}
