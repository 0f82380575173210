/* test_su2.c - SU2 reader and writer: round trips, node-order and face
 * orientation conventions checked against the file text and against real
 * su2code meshes, and bad input (truncation, NaN, ranges, huge counts,
 * garbage, unknown types, failing allocations). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "fgn_check.h"
#include "graft.h"

static gr_ctx *su2t_ctx(void)
{
    gr_ctx *ctx = NULL;
    gr_ctx_create(&ctx);
    gr_ctx_set_log(ctx, chk_log, NULL);
    return ctx;
}

static int su2t_read_text(gr_ctx *ctx, const char *text, gr_mesh *m)
{
    return gr_mesh_read_mem(ctx, GR_FMT_SU2, text, strlen(text), "t.su2", m);
}

static void su2t_reference(chk_build *b, int kind)
{
    chk_reference(b, kind, 1, "wall");
}

/* The test's own tables agree with graft.h's pictures. */
static void test_reference_tables(void)
{
    int kind;
    for (kind = 0; kind < 4; kind++) {
        chk_build b;
        chk_report r;
        su2t_reference(&b, kind);
        GR_CHECK(chk_corner_min(kind, b.m.xyz, b.m.tet ? b.m.tet : b.m.pyr ? b.m.pyr
                                                           : b.m.pri ? b.m.pri : b.m.hex) > 0);
        chk_mesh(&b.m, &r);
        GR_CHECK_EQ(r.nonpos, 0);
        GR_CHECK_EQ(r.outward, 0);
        GR_CHECK_EQ(r.faces_one, chk_nfaces(kind));
        /* a mirrored copy is negative: the check can fail */
        {
            int32_t *e = b.m.tet ? b.m.tet : b.m.pyr ? b.m.pyr : b.m.pri ? b.m.pri : b.m.hex;
            int k;
            for (k = 0; k < chk_nv(kind); k++)
                b.m.xyz[3 * k + 2] = -b.m.xyz[3 * k + 2];
            GR_CHECK(chk_corner_min(kind, b.m.xyz, e) < 0);
            chk_mesh(&b.m, &r);
            GR_CHECK_EQ(r.nonpos, 1);
            GR_CHECK_EQ(r.outward, chk_nfaces(kind));
        }
        chk_free(&b);
    }
}

/* Parse the element and marker lines of SU2 text written by our writer. */
static void su2t_file_conventions(const char *text, const double *xyz, int nnode)
{
    const char *p = strstr(text, "NELEM=");
    long nel, i;
    GR_CHECK(p != NULL);
    if (!p)
        return;
    nel = strtol(p + 6, (char **)&p, 10);
    for (i = 0; i < nel; i++) {
        long t = strtol(p, (char **)&p, 10), v[8];
        int k, nv = t == 10 ? 4 : t == 14 ? 5 : t == 13 ? 6 : 8;
        for (k = 0; k < nv; k++)
            v[k] = strtol(p, (char **)&p, 10);
        strtol(p, (char **)&p, 10); /* index */
#define X(q) (xyz + 3 * v[q])
        if (t == 10)
            GR_CHECK(chk_det(X(0), X(1), X(2), X(3)) > 0);
        if (t == 14) /* VTK: base 0-1-2-3, apex 4 on its right-hand side */
            GR_CHECK(chk_det(X(0), X(1), X(2), X(4)) > 0);
        if (t == 13) /* VTK wedge: 0-1-2 points away from 3-4-5 */
            GR_CHECK(chk_det(X(0), X(1), X(2), X(3)) < 0);
        if (t == 12)
            GR_CHECK(chk_det(X(0), X(1), X(3), X(4)) > 0);
#undef X
    }
    /* marker faces point out of the (single-element) volume */
    p = strstr(text, "MARKER_ELEMS=");
    GR_CHECK(p != NULL);
    if (p) {
        long nf = strtol(p + 13, (char **)&p, 10), j;
        double c[3] = {0, 0, 0};
        int k, n;
        for (n = 0; n < nnode; n++)
            for (k = 0; k < 3; k++)
                c[k] += xyz[3 * n + k] / nnode;
        for (j = 0; j < nf; j++) {
            long t = strtol(p, (char **)&p, 10);
            int32_t f[4];
            int nv = t == 5 ? 3 : 4;
            double nn[3], fc[3] = {0, 0, 0};
            for (k = 0; k < nv; k++) {
                int q;
                f[k] = (int32_t)strtol(p, (char **)&p, 10);
                for (q = 0; q < 3; q++)
                    fc[q] += xyz[3 * f[k] + q] / nv;
            }
            chk_normal(xyz, f, nv, nn);
            GR_CHECK(nn[0] * (c[0] - fc[0]) + nn[1] * (c[1] - fc[1]) + nn[2] * (c[2] - fc[2]) < 0);
        }
    }
}

/* Each reference element: written in SU2's conventions, read back equal. */
static void test_reference_elements(void)
{
    gr_ctx *ctx = su2t_ctx();
    int kind;
    for (kind = 0; kind < 4; kind++) {
        chk_build b;
        gr_mesh r;
        chk_report rep;
        const char *path = gr_test_tmp("ref.su2");
        char *text;
        size_t len;
        su2t_reference(&b, kind);
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &b.m, NULL));
        text = chk_slurp(path, &len);
        GR_CHECK(text != NULL);
        if (text)
            su2t_file_conventions(text, b.m.xyz, b.m.nnode);
        free(text);
        chk_nwarn = 0;
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
        GR_CHECK_EQ(chk_nwarn, 0); /* nothing was repaired */
        GR_CHECK(chk_same_arrays(&b.m, &r));
        chk_mesh(&r, &rep);
        GR_CHECK_EQ(rep.nonpos, 0);
        GR_CHECK_EQ(rep.outward, 0);
        gr_mesh_free(ctx, &r);
        chk_free(&b);
    }
    gr_ctx_destroy(ctx);
}

static void su2t_name(const char *in, char *out)
{
    size_t i;
    for (i = 0; in[i]; i++)
        out[i] = in[i] == ' ' ? '_' : in[i];
    out[i] = 0;
}

static void test_roundtrip_hybrid(void)
{
    gr_ctx *ctx = su2t_ctx();
    int trial;
    for (trial = 0; trial < 4; trial++) {
        chk_build b;
        gr_mesh r;
        chk_report rep;
        const char *path = gr_test_tmp("hybrid.su2");
        int z;
        chk_hybrid(&b, 2 + trial, 1);
        chk_mesh(&b.m, &rep);
        GR_CHECK_EQ(rep.nonpos, 0);
        GR_CHECK_EQ(rep.outward, 0);
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &b.m, NULL));
        chk_nwarn = 0;
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
        GR_CHECK_EQ(chk_nwarn, 0);
        GR_CHECK(chk_same_arrays(&b.m, &r));
        GR_CHECK_EQ(r.nzone, 6);
        for (z = 0; z < 6 && z < r.nzone; z++) {
            char nm[GR_NAME_MAX];
            su2t_name(chk_zone_names[z], nm);
            GR_CHECK_EQ(r.zone[z].tag, z + 1);
            GR_CHECK_STR(r.zone[z].name, nm);
        }
        if (r.nzone == 6) {
            GR_CHECK_EQ(r.zone[0].type, GR_BC_WALL);
            GR_CHECK_EQ(r.zone[1].type, GR_BC_FIXED);
            GR_CHECK_EQ(r.zone[2].type, GR_BC_ADJACENT);
            GR_CHECK_EQ(r.zone[3].type, GR_BC_WALL);
            GR_CHECK_EQ(r.zone[4].type, GR_BC_FIXED);
            GR_CHECK_EQ(r.zone[5].type, GR_BC_FIXED);
        }
        gr_mesh_free(ctx, &r);
        chk_free(&b);
    }
    gr_ctx_destroy(ctx);
}

/* Other zone tags come back as 1..n in tag order, same names. */
static void test_roundtrip_renumbered_tags(void)
{
    gr_ctx *ctx = su2t_ctx();
    chk_build b;
    gr_mesh r;
    const char *path = gr_test_tmp("tags.su2");
    int z;
    chk_hybrid(&b, 2, 10);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &b.m, NULL));
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    GR_CHECK_EQ(r.ntri, b.m.ntri);
    GR_CHECK_EQ(r.nquad, b.m.nquad);
    for (z = 0; z < r.ntri && z < b.m.ntri; z++)
        GR_CHECK_EQ(r.tri_zone[z], b.m.tri_zone[z] - 9);
    for (z = 0; z < r.nzone; z++)
        GR_CHECK_EQ(r.zone[z].tag, z + 1);
    gr_mesh_free(ctx, &r);
    chk_free(&b);
    gr_ctx_destroy(ctx);
}

/* Mirrored elements and inward marker faces in the file are repaired. */
static void test_repair(void)
{
    gr_ctx *ctx = su2t_ctx();
    chk_build b;
    gr_mesh r;
    chk_report rep;
    const char *path = gr_test_tmp("repair.su2");
    char *text, *p;
    size_t len;
    int odd = 0;
    chk_hybrid(&b, 3, 1);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &b.m, NULL));
    text = chk_slurp(path, &len);
    /* reverse every hexahedron line (mirror: swap top and bottom) and every
     * other marker face, in place */
    for (p = text; (p = strchr(p, '\n')) != NULL;) {
        p++;
        if (strncmp(p, "12\t", 3) == 0) {
            long v[9];
            int k;
            char *q = p;
            for (k = 0; k < 9; k++)
                v[k] = strtol(q, &q, 10);
            sprintf(p, "12\t%ld\t%ld\t%ld\t%ld\t%ld\t%ld\t%ld\t%ld", v[5], v[6], v[7], v[8], v[1],
                    v[2], v[3], v[4]);
            p[strlen(p)] = '\t'; /* replace sprintf's NUL, the index stays */
        } else if (strncmp(p, "5\t", 2) == 0 && (odd ^= 1)) {
            long v[4];
            int k;
            char *q = p;
            for (k = 0; k < 4; k++)
                v[k] = strtol(q, &q, 10);
            sprintf(p, "5\t%ld\t%ld\t%ld", v[1], v[3], v[2]);
            p[strlen(p)] = '\n';
        }
    }
    {
        FILE *f = fopen(path, "wb");
        fwrite(text, 1, len, f);
        fclose(f);
    }
    free(text);
    chk_nwarn = 0;
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    GR_CHECK_EQ(chk_nwarn, b.m.nhex > 0);
    chk_mesh(&r, &rep);
    GR_CHECK_EQ(rep.nonpos, 0);
    GR_CHECK_EQ(rep.outward, 0);
    GR_CHECK_EQ(r.nhex, b.m.nhex);
    gr_mesh_free(ctx, &r);
    chk_free(&b);
    gr_ctx_destroy(ctx);
}

static void su2t_real(const char *rel, long nelem, long npoin, int nmark, const char *const *names,
                      const int *types, long nwarn)
{
    const char *path = gr_test_data(rel);
    gr_ctx *ctx;
    gr_mesh m;
    chk_report rep;
    int z;
    if (!path) {
        gr_test_skip("../shared/data absent");
        return;
    }
    ctx = su2t_ctx();
    chk_nwarn = 0;
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &m));
    GR_CHECK_EQ(chk_nwarn, nwarn); /* the mixed beam's mirrored elements */
    GR_CHECK_EQ(m.ntet + m.npyr + m.npri + m.nhex, nelem);
    GR_CHECK_EQ(m.nnode, npoin);
    GR_CHECK_EQ(m.nzone, nmark);
    for (z = 0; z < nmark && z < m.nzone; z++) {
        GR_CHECK_EQ(m.zone[z].tag, z + 1);
        GR_CHECK_STR(m.zone[z].name, names[z]);
        GR_CHECK_EQ(m.zone[z].type, types[z]);
    }
    chk_mesh(&m, &rep);
    GR_CHECK_EQ(rep.nonpos, 0);
    GR_CHECK_EQ(rep.outward, 0);
    GR_CHECK(rep.faces_one > 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_real_sphere(void)
{
    static const char *const n[4] = {"symmetry_left", "symmetry_right", "farfield", "wall"};
    static const int t[4] = {GR_BC_ADJACENT, GR_BC_ADJACENT, GR_BC_FIXED, GR_BC_WALL};
    su2t_real("mesh/su2-sphere-slice-hybrid.su2", 8454, 5652, 4, n, t, 0);
}

static void test_real_mixed(void)
{
    static const char *const n[2] = {"clamped", "load"};
    static const int t[2] = {GR_BC_WALL, GR_BC_WALL};
    su2t_real("mesh/su2-mixed-hex-prism-pyr.su2", 11744, 9161, 2, n, t, 1);
}

static void test_real_brick(void)
{
    static const char *const n[6] = {"x_m", "x_p", "y_m", "y_p", "z_m", "z_p"};
    static const int t[6] = {1, 1, 1, 1, 1, 1};
    su2t_real("mesh/su2-brick-prisms.su2", 29640, 16800, 6, n, t, 0);
}

/* Real file -> SU2 -> read: identical arrays (the writer is the reader's inverse). */
static void test_real_roundtrip(void)
{
    const char *path = gr_test_data("mesh/su2-sphere-slice-hybrid.su2");
    gr_ctx *ctx;
    gr_mesh a, b;
    if (!path) {
        gr_test_skip("../shared/data absent");
        return;
    }
    ctx = su2t_ctx();
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &a));
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, gr_test_tmp("sphere.su2"), &a, NULL));
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, gr_test_tmp("sphere.su2"), &b));
    GR_CHECK(chk_same_arrays(&a, &b));
    gr_mesh_free(ctx, &a);
    gr_mesh_free(ctx, &b);
    gr_ctx_destroy(ctx);
}

static const char *su2t_small =
    "% a comment\n"
    "\n"
    "NDIME= 3\n"
    "NELEM= 2\n"
    "10 0 1 2 3 0\n"
    "10\t0 2 1 4\n"
    "% between\n"
    "NPOIN= 5 5\n"
    "0 0 0 0\n"
    "1 0 0\n"
    "0 1 0 2\n"
    "0 0 1 3\n"
    "0 0 -1 4\n"
    "NMARK= 1\n"
    "MARKER_TAG= Far Field\n"
    "MARKER_ELEMS= 1\n"
    "5 0 2 1\n";

static void test_syntax_variants(void)
{
    gr_ctx *ctx = su2t_ctx();
    gr_mesh m;
    GR_CHECK_OK(ctx, su2t_read_text(ctx, su2t_small, &m));
    GR_CHECK_EQ(m.ntet, 2);
    GR_CHECK_EQ(m.nnode, 5);
    GR_CHECK_EQ(m.ntri, 1);
    GR_CHECK_EQ(m.nzone, 1);
    if (m.nzone == 1) {
        GR_CHECK_STR(m.zone[0].name, "Far Field");
        GR_CHECK_EQ(m.zone[0].type, GR_BC_FIXED);
    }
    gr_mesh_free(ctx, &m);
    /* "NDIME=3" without blank, CRLF line ends */
    GR_CHECK_OK(ctx, su2t_read_text(ctx, "NDIME=3\r\nNELEM=1\r\n10 0 1 2 3\r\nNPOIN=4\r\n0 0 0\r\n"
                                         "1 0 0\r\n0 1 0\r\n0 0 1\r\n", &m));
    GR_CHECK_EQ(m.ntet, 1);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* text with one substitution: the first occurrence of from -> to */
static char *su2t_subst(const char *text, const char *from, const char *to)
{
    const char *p = strstr(text, from);
    size_t n = strlen(text) + strlen(to) + 1;
    char *out = (char *)malloc(n);
    if (!p) {
        strcpy(out, text);
        return out;
    }
    memcpy(out, text, (size_t)(p - text));
    strcpy(out + (p - text), to);
    strcat(out, p + strlen(from));
    return out;
}

/* Expect code and a message naming t.su2 and the given line. */
static void su2t_bad(const char *text, int code, const char *where)
{
    gr_ctx *ctx = su2t_ctx();
    gr_mesh m;
    int rc = su2t_read_text(ctx, text, &m);
    GR_CHECK_EQ(rc, code);
    if (where && !strstr(gr_ctx_message(ctx), where))
        gr_test_fail_s(__FILE__, __LINE__, "message names the place", gr_ctx_message(ctx), where);
    gr_ctx_destroy(ctx);
}

static void test_bad_input(void)
{
    char *t;
    t = su2t_subst(su2t_small, "0 1 0 2", "0 nan 0 2");
    su2t_bad(t, GR_EFORMAT, "t.su2:11:");
    free(t);
    t = su2t_subst(su2t_small, "0 1 0 2", "0 1 inf 2");
    su2t_bad(t, GR_EFORMAT, "t.su2:11:");
    free(t);
    t = su2t_subst(su2t_small, "10\t0 2 1 4", "10\t0 2 1 5");
    su2t_bad(t, GR_ERANGE, "t.su2:6:");
    free(t);
    t = su2t_subst(su2t_small, "10\t0 2 1 4", "10\t0 2 -1 4");
    su2t_bad(t, GR_ERANGE, "t.su2:6:");
    free(t);
    t = su2t_subst(su2t_small, "5 0 2 1", "5 0 2 7");
    su2t_bad(t, GR_ERANGE, "t.su2:17:");
    free(t);
    t = su2t_subst(su2t_small, "10\t0 2 1 4", "11\t0 2 1 4");
    su2t_bad(t, GR_EUNSUPPORTED, "t.su2:6:");
    free(t);
    t = su2t_subst(su2t_small, "5 0 2 1", "3 0 2");
    su2t_bad(t, GR_EUNSUPPORTED, "t.su2:17:");
    free(t);
    t = su2t_subst(su2t_small, "10\t0 2 1 4", "5\t0 2 1");
    su2t_bad(t, GR_EUNSUPPORTED, "t.su2:6:");
    free(t);
    t = su2t_subst(su2t_small, "NDIME= 3", "NDIME= 2");
    su2t_bad(t, GR_EUNSUPPORTED, "2-D");
    free(t);
    t = su2t_subst(su2t_small, "10\t0 2 1 4", "10\t0 2 1");
    su2t_bad(t, GR_EFORMAT, "t.su2:6:");
    free(t);
    t = su2t_subst(su2t_small, "10\t0 2 1 4", "10\t0 2 1 4 5 6");
    su2t_bad(t, GR_EFORMAT, "t.su2:6:");
    free(t);
    t = su2t_subst(su2t_small, "NMARK= 1", "NMARK= x");
    su2t_bad(t, GR_EFORMAT, "t.su2:14:");
    free(t);
    t = su2t_subst(su2t_small, "MARKER_ELEMS= 1", "MARKER_ELEMS= 3");
    su2t_bad(t, GR_ERANGE, "t.su2:16:"); /* more than the bytes left can hold */
    free(t);
    t = su2t_subst(su2t_small, "NELEM= 2", "NELEM= 3");
    su2t_bad(t, GR_EFORMAT, "t.su2:"); /* the NPOIN line is not an element */
    free(t);
    t = su2t_subst(su2t_small, "NELEM= 2", "NELEM=");
    su2t_bad(t, GR_EFORMAT, "t.su2:4:");
    free(t);
    su2t_bad("hello world\n", GR_EFORMAT, "no NPOIN");
    su2t_bad("NPOIN= 1\nxyz\n", GR_EFORMAT, "t.su2:1:"); /* before NDIME */
    su2t_bad("", GR_EFORMAT, "t.su2");
}

/* Huge counts fail fast and allocate nothing in proportion to them. */
static void test_huge_counts(void)
{
    static const char *const texts[] = {
        "NDIME= 3\nNELEM= 99999999999\n10 0 1 2 3\nNPOIN= 4\n",
        "NDIME= 3\nNELEM= 2000000000\n10 0 1 2 3\nNPOIN= 4\n",
        "NDIME= 3\nNELEM= 0\nNPOIN= 2000000000\n0 0 0\n",
        "NDIME= 3\nNELEM= 0\nNPOIN= 99999999999999999999\n",
        "NDIME= 3\nNELEM= 0\nNPOIN= 1\n0 0 0\nNMARK= 1000000000\n",
        "NDIME= 3\nNELEM= 0\nNPOIN= 1\n0 0 0\nNMARK= 1\nMARKER_TAG= a\nMARKER_ELEMS= 900000000\n",
    };
    size_t i;
    for (i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        gr_ctx *ctx;
        gr_mesh m;
        int rc;
        chk_biggest = 0;
        chk_fail_at = 0;
        gr_ctx_create_with(&ctx, chk_realloc, NULL);
        rc = su2t_read_text(ctx, texts[i], &m);
        GR_CHECK(rc == GR_ERANGE || rc == GR_EFORMAT);
        GR_CHECK(chk_biggest < 4096);
        GR_CHECK(strstr(gr_ctx_message(ctx), "t.su2:") != NULL);
        gr_ctx_destroy(ctx);
    }
}

/* Every truncation: an error with a place, or a complete prefix. */
static void test_truncation(void)
{
    gr_ctx *ctx = su2t_ctx();
    chk_build b;
    const char *path = gr_test_tmp("trunc.su2");
    char *text;
    size_t len, cut, npoin_at, nfail = 0;
    chk_hybrid(&b, 1, 1);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &b.m, NULL));
    text = chk_slurp(path, &len);
    npoin_at = (size_t)(strstr(text, "NPOIN=") - text);
    for (cut = 0; cut < len; cut++) {
        gr_mesh m;
        int rc = gr_mesh_read_mem(ctx, GR_FMT_SU2, text, cut, "t.su2", &m);
        if (rc == GR_OK) {
            GR_CHECK(cut > npoin_at);
            gr_mesh_free(ctx, &m);
        } else {
            nfail++;
            if (!strstr(gr_ctx_message(ctx), "t.su2")) {
                gr_test_fail_s(__FILE__, __LINE__, "message", gr_ctx_message(ctx), "t.su2");
                break;
            }
        }
    }
    GR_CHECK(nfail > len / 2);
    free(text);
    chk_free(&b);
    gr_ctx_destroy(ctx);
}

static void test_garbage(void)
{
    gr_ctx *ctx = su2t_ctx();
    char buf[512];
    int trial;
    for (trial = 0; trial < 2000; trial++) {
        gr_mesh m;
        size_t n = chk_rand() % sizeof buf, i;
        static const char alphabet[] = "0123456789 \n\t-.eNDIMELPOTKRAG=%5910";
        for (i = 0; i < n; i++)
            buf[i] = trial % 2 ? (char)chk_rand() : alphabet[chk_rand() % (sizeof alphabet - 1)];
        if (trial % 3 == 0 && n > 40)
            memcpy(buf, "NDIME= 3\nNELEM= 1\n10 0 1 2 3\nNPOIN= 4\n", 38);
        if (gr_mesh_read_mem(ctx, GR_FMT_SU2, buf, n, "g.su2", &m) == GR_OK)
            gr_mesh_free(ctx, &m);
    }
    GR_CHECK(1); /* no crash, no leak (ASan in make check) */
    gr_ctx_destroy(ctx);
}

/* Every allocation of a read and of a write fails once in turn. */
static void test_alloc_failures(void)
{
    chk_build b;
    char *text;
    size_t len;
    long k, nread = 0, nwrite = 0;
    const char *path = gr_test_tmp("allocfail.su2");
    gr_ctx *ctx0 = su2t_ctx();
    chk_hybrid(&b, 2, 1);
    GR_CHECK_OK(ctx0, gr_mesh_write(ctx0, path, &b.m, NULL));
    gr_ctx_destroy(ctx0);
    text = chk_slurp(path, &len);
    for (k = 1; k < 10000; k++) {
        gr_ctx *ctx;
        gr_mesh m;
        int rc;
        chk_calls = 0;
        chk_fail_at = k;
        chk_live = 0;
        if (gr_ctx_create_with(&ctx, chk_realloc, NULL) != GR_OK)
            continue;
        rc = gr_mesh_read_mem(ctx, GR_FMT_SU2, text, len, "a.su2", &m);
        if (rc == GR_OK)
            gr_mesh_free(ctx, &m);
        else
            GR_CHECK_EQ(rc, GR_ENOMEM);
        gr_ctx_destroy(ctx);
        GR_CHECK_EQ(chk_live, 0);
        if (rc == GR_OK && chk_calls < k) {
            nread = k;
            break;
        }
    }
    for (k = 1; k < 10000; k++) {
        gr_ctx *ctx;
        int rc;
        chk_calls = 0;
        chk_fail_at = k;
        chk_live = 0;
        if (gr_ctx_create_with(&ctx, chk_realloc, NULL) != GR_OK)
            continue;
        rc = gr_mesh_write(ctx, path, &b.m, NULL);
        if (rc != GR_OK)
            GR_CHECK_EQ(rc, GR_ENOMEM);
        gr_ctx_destroy(ctx);
        GR_CHECK_EQ(chk_live, 0);
        if (rc == GR_OK && chk_calls < k) {
            nwrite = k;
            break;
        }
    }
    chk_fail_at = 0;
    GR_CHECK(nread > 5);
    GR_CHECK(nwrite > 2);
    free(text);
    chk_free(&b);
}

int main(void)
{
    GR_RUN(test_reference_tables);
    GR_RUN(test_reference_elements);
    GR_RUN(test_roundtrip_hybrid);
    GR_RUN(test_roundtrip_renumbered_tags);
    GR_RUN(test_repair);
    GR_RUN(test_real_sphere);
    GR_RUN(test_real_mixed);
    GR_RUN(test_real_brick);
    GR_RUN(test_real_roundtrip);
    GR_RUN(test_syntax_variants);
    GR_RUN(test_bad_input);
    GR_RUN(test_huge_counts);
    GR_RUN(test_truncation);
    GR_RUN(test_garbage);
    GR_RUN(test_alloc_failures);
    return gr_test_end("test_su2");
}
