/* test_stl.c - STL reader and writer: round trips (ASCII, binary, zones),
 * exact vertex merging, ASCII/binary detection, and bad input (truncation at
 * every byte, NaN, garbage, lying counts, failing allocations, random bytes),
 * plus the real STL files of ../shared/data/stl. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "io/ioutil.h"
#include "mesh/mesh.h"

/* ---- helpers ---- */

static uint64_t stlt_rng = 88172645463325252ULL;
static double stlt_rand(void) /* [0,1) */
{
    stlt_rng ^= stlt_rng << 13;
    stlt_rng ^= stlt_rng >> 7;
    stlt_rng ^= stlt_rng << 17;
    return (double)(stlt_rng >> 11) / 9007199254740992.0;
}

/* An allocator that records the largest request and can fail call k. */
static size_t stlt_max_alloc;
static long stlt_calls, stlt_fail_at = -1;
static void *stlt_realloc(void *user, void *p, size_t n)
{
    (void)user;
    if (n == 0) {
        free(p);
        return NULL;
    }
    if (n > stlt_max_alloc)
        stlt_max_alloc = n;
    if (++stlt_calls == stlt_fail_at)
        return NULL;
    return realloc(p, n);
}

static int stlt_read_text(gr_ctx *ctx, const char *text, gr_mesh *m)
{
    return gr_mesh_read_mem(ctx, GR_FMT_STL, text, strlen(text), "t.stl", m);
}

static char *stlt_slurp(gr_ctx *ctx, const char *path, size_t *len)
{
    char *buf = NULL;
    if (gr_file_read_all(ctx, path, &buf, len) != GR_OK)
        return NULL;
    return buf;
}

/* Renumber nodes by first use in the triangle list (what the reader's merge
 * produces), so a round trip can be compared array for array. */
static void stlt_canonical(gr_mesh *m)
{
    int32_t *map = (int32_t *)malloc(sizeof(int32_t) * (size_t)m->nnode + 1);
    double *xyz = (double *)malloc(sizeof(double) * 3 * (size_t)m->nnode + 1);
    int32_t i, n = 0;
    for (i = 0; i < m->nnode; i++)
        map[i] = -1;
    for (i = 0; i < 3 * m->ntri; i++) {
        int32_t v = m->tri[i];
        if (map[v] < 0) {
            map[v] = n;
            memcpy(xyz + 3 * n, m->xyz + 3 * v, 3 * sizeof(double));
            n++;
        }
        m->tri[i] = map[v];
    }
    memcpy(m->xyz, xyz, 3 * sizeof(double) * (size_t)n);
    m->nnode = n;
    free(map);
    free(xyz);
}

/* A closed octahedron per zone, zones side by side sharing one vertex with
 * the previous one; coordinates random doubles, or floats when asked. */
static void stlt_make(gr_ctx *ctx, gr_mesh *m, int nzone, int as_float)
{
    static const int f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    int z, i, k;
    gr_mesh_init(m);
    m->nnode = 6 * nzone;
    m->ntri = 8 * nzone;
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    m->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)m->ntri, sizeof(int32_t));
    m->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)m->ntri, sizeof(int32_t));
    for (z = 0; z < nzone; z++) {
        double c[3];
        char name[32];
        for (k = 0; k < 3; k++)
            c[k] = 3.0 * z * (k == 0) + (stlt_rand() - 0.5) * 0.1;
        for (i = 0; i < 6; i++)
            for (k = 0; k < 3; k++) {
                double x = c[k] + (i / 2 == k ? (i % 2 ? -1.0 : 1.0) : 0.0) +
                           (stlt_rand() - 0.5) * 0.01;
                m->xyz[3 * (6 * z + i) + k] = as_float ? (double)(float)x : x;
            }
        for (i = 0; i < 8; i++) {
            for (k = 0; k < 3; k++)
                m->tri[3 * (8 * z + i) + k] = 6 * z + f[i][k];
            m->tri_zone[8 * z + i] = z + 1;
        }
        if (z > 0) /* zone z's vertex 1 is zone z-1's vertex 0: merged by exactness */
            for (i = 0; i < 8; i++)
                for (k = 0; k < 3; k++)
                    if (m->tri[3 * (8 * z + i) + k] == 6 * z + 1)
                        m->tri[3 * (8 * z + i) + k] = 6 * (z - 1);
        snprintf(name, sizeof name, z == 1 ? "wing tip %d" : "body%d", z + 1);
        gr_mesh_add_zone(ctx, m, z + 1, GR_BC_WALL, name);
    }
    stlt_canonical(m);
}

static void stlt_same(const gr_mesh *a, const gr_mesh *b)
{
    int32_t i;
    GR_CHECK_EQ(a->nnode, b->nnode);
    GR_CHECK_EQ(a->ntri, b->ntri);
    if (a->nnode != b->nnode || a->ntri != b->ntri)
        return;
    GR_CHECK(memcmp(a->xyz, b->xyz, 3 * sizeof(double) * (size_t)a->nnode) == 0);
    GR_CHECK(memcmp(a->tri, b->tri, 3 * sizeof(int32_t) * (size_t)a->ntri) == 0);
    for (i = 0; i < a->ntri; i++)
        if (a->tri_zone[i] != b->tri_zone[i]) {
            GR_CHECK_EQ(a->tri_zone[i], b->tri_zone[i]);
            break;
        }
}

/* ---- round trips ---- */

static void test_binary_roundtrip(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    const char *path = gr_test_tmp("rt_bin.stl");
    char *buf;
    size_t len;
    gr_ctx_create(&ctx);
    stlt_make(ctx, &m, 1, 1);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL)); /* one zone: binary */
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK(buf != NULL);
    GR_CHECK_EQ(len, 84 + 50 * (size_t)m.ntri);
    gr_free(ctx, buf);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    stlt_same(&m, &r);
    GR_CHECK_EQ(r.nzone, 1);
    if (r.nzone == 1) {
        GR_CHECK_STR(r.zone[0].name, "body1");
        GR_CHECK_EQ(r.zone[0].type, GR_BC_WALL);
        GR_CHECK_EQ(r.zone[0].tag, 1);
    }
    gr_mesh_free(ctx, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_ascii_roundtrip_zones(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    const char *path = gr_test_tmp("rt_ascii.stl");
    char *buf;
    size_t len;
    int32_t z;
    gr_ctx_create(&ctx);
    stlt_make(ctx, &m, 3, 0); /* random doubles: ASCII must be exact */
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL)); /* 3 zones: ASCII */
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK(buf && len > 5 && memcmp(buf, "solid", 5) == 0);
    gr_free(ctx, buf);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    stlt_same(&m, &r);
    /* zones 2 and 3 reuse a vertex of the previous solid: merged across solids */
    GR_CHECK_EQ(r.nnode, 6 * 3 - 2);
    GR_CHECK_EQ(r.nzone, 3);
    for (z = 0; z < 3 && z < r.nzone; z++) {
        const gr_zone *a = gr_mesh_zone(&m, z + 1), *b = gr_mesh_zone(&r, z + 1);
        GR_CHECK(a && b);
        if (a && b) {
            GR_CHECK_STR(a->name, b->name);
            GR_CHECK_EQ(b->type, GR_BC_WALL);
        }
    }
    gr_mesh_free(ctx, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_forced_modes(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    gr_write_opts o;
    const char *path = gr_test_tmp("forced.stl");
    char *buf;
    size_t len;
    gr_ctx_create(&ctx);
    memset(&o, 0, sizeof o);
    /* binary forced on 2 zones: one zone comes back, geometry intact */
    stlt_make(ctx, &m, 2, 1);
    o.binary = 1;
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &o));
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK_EQ(len, 84 + 50 * (size_t)m.ntri);
    gr_free(ctx, buf);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    GR_CHECK_EQ(r.nzone, 1);
    GR_CHECK_EQ(r.nnode, m.nnode);
    GR_CHECK(r.ntri == m.ntri && memcmp(r.xyz, m.xyz, 3 * sizeof(double) * (size_t)m.nnode) == 0);
    gr_mesh_free(ctx, &r);
    gr_mesh_free(ctx, &m);
    /* ASCII forced on one zone */
    stlt_make(ctx, &m, 1, 0);
    o.binary = -1;
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, &o));
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK(buf && len != 84 + 50 * (size_t)m.ntri && memcmp(buf, "solid body1\n", 12) == 0);
    gr_free(ctx, buf);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    stlt_same(&m, &r);
    gr_mesh_free(ctx, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Normals come from the vertex order; the file's normals are ignored. */
static void test_normals_recomputed(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    const char *path = gr_test_tmp("normal.stl");
    const char *text = "solid n\n facet normal 1 2 3\n  outer loop\n   vertex 0 0 0\n"
                       "   vertex 2 0 0\n   vertex 0 2 0\n  endloop\n endfacet\nendsolid n\n";
    char *buf;
    size_t len;
    float nrm[3];
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, stlt_read_text(ctx, text, &m));
    GR_CHECK_EQ(m.ntri, 1);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL));
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK_EQ(len, 134);
    if (buf && len == 134) {
        memcpy(nrm, buf + 84, sizeof nrm); /* little-endian host assumed by x86/arm tests */
        if (gr_host_little()) {
            GR_CHECK(nrm[0] == 0.0f && nrm[1] == 0.0f && nrm[2] == 1.0f);
        }
        GR_CHECK(memcmp(buf, "solid n", 7) == 0);
    }
    gr_free(ctx, buf);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
    GR_CHECK_EQ(r.ntri, 1);
    GR_CHECK(r.nzone == 1 && strcmp(r.zone[0].name, "n") == 0);
    gr_mesh_free(ctx, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* ---- exact merging and detection ---- */

static void test_exact_merge(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    /* the same doubles spelled differently merge; one ulp apart does not;
     * -0 merges with +0 */
    const char *text =
        "solid a\n"
        "facet normal 0 0 0\nouter loop\n"
        "vertex 1 0.1 0\nvertex 1e0 0.10000000000000001 -0\nvertex 1.0 0.1 0.0\n"
        "endloop\nendfacet\n"
        "facet normal nan nan nan\nouter loop\n"
        "vertex 1 0.10000000000000002 0\nvertex 0 0 0\nvertex -0.0 0 -0\n"
        "endloop\nendfacet\n"
        "endsolid a\n";
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, stlt_read_text(ctx, text, &m));
    GR_CHECK_EQ(m.ntri, 2);
    GR_CHECK_EQ(m.nnode, 3); /* (1,0.1,0), (1,0.1+ulp,0), (0,0,0) */
    if (m.ntri == 2) {
        GR_CHECK(m.tri[0] == m.tri[1] && m.tri[1] == m.tri[2]); /* zero-area facet kept */
        GR_CHECK(m.tri[3] != m.tri[0]);
        GR_CHECK(m.tri[4] == m.tri[5]);
        GR_CHECK(!signbit(m.xyz[3 * m.tri[5] + 2]));
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_multiple_solids(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    const char *text = "solid  left wing  \r\n"
                       "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                       "endloop\nendfacet\nendsolid left wing\n"
                       "SOLID\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 0 0 0\nVERTEX 1 0 0\n"
                       "VERTEX 0 0 1\nENDLOOP\nENDFACET\nENDSOLID\n"
                       "solid fin\nendsolid fin\n";
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, stlt_read_text(ctx, text, &m));
    GR_CHECK_EQ(m.ntri, 2);
    GR_CHECK_EQ(m.nnode, 4);
    GR_CHECK_EQ(m.nzone, 3);
    if (m.nzone == 3 && m.ntri == 2) {
        GR_CHECK_STR(m.zone[0].name, "left wing");
        GR_CHECK_EQ(m.zone[0].tag, 1);
        GR_CHECK_STR(m.zone[1].name, "solid2");
        GR_CHECK_EQ(m.zone[1].tag, 2);
        GR_CHECK_STR(m.zone[2].name, "fin");
        GR_CHECK_EQ(m.zone[2].type, GR_BC_WALL);
        GR_CHECK_EQ(m.tri_zone[0], 1);
        GR_CHECK_EQ(m.tri_zone[1], 2);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* A binary file with one facet, header text chosen by the caller. */
static size_t stlt_binary(unsigned char *b, const char *header, uint32_t count, int nfacet)
{
    size_t n = 84 + 50 * (size_t)nfacet;
    int i, k;
    memset(b, 0, n);
    memcpy(b, header, strlen(header));
    b[80] = (unsigned char)(count & 0xFF);
    b[81] = (unsigned char)(count >> 8 & 0xFF);
    b[82] = (unsigned char)(count >> 16 & 0xFF);
    b[83] = (unsigned char)(count >> 24 & 0xFF);
    for (i = 0; i < nfacet; i++)
        for (k = 0; k < 3; k++) {
            float x = (float)(k + i), one = 1.0f;
            unsigned char *v = b + 84 + 50 * i + 12 + 12 * k + 4 * (k % 3);
            if (gr_host_little())
                memcpy(v, k == 0 ? &one : &x, 4);
        }
    return n;
}

static void test_binary_detection(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    unsigned char b[84 + 50 * 3];
    size_t n;
    gr_ctx_create(&ctx);
    /* header says "solid", size agrees: binary, name from the header */
    n = stlt_binary(b, "solid  part_7  exported", 3, 3);
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_STL, b, n, "s.stl", &m));
    GR_CHECK_EQ(m.ntri, 3);
    GR_CHECK(m.nzone == 1 && strcmp(m.zone[0].name, "part_7  exported") == 0);
    gr_mesh_free(ctx, &m);
    n = stlt_binary(b, "Exported from Blender", 3, 3);
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_STL, b, n, "s.stl", &m));
    GR_CHECK(m.nzone == 1 && strcmp(m.zone[0].name, "solid") == 0);
    gr_mesh_free(ctx, &m);
    /* count disagrees with the size: an error naming both sizes */
    n = stlt_binary(b, "binary", 4, 3);
    GR_CHECK_EQ(gr_mesh_read_mem(ctx, GR_FMT_STL, b, n, "s.stl", &m), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "284") && strstr(gr_ctx_message(ctx), "234"));
    GR_CHECK(strstr(gr_ctx_message(ctx), "s.stl") != NULL);
    /* same with a "solid" header: not ASCII either, both sizes named */
    n = stlt_binary(b, "solid x", 2, 3);
    GR_CHECK(gr_mesh_read_mem(ctx, GR_FMT_STL, b, n, "s.stl", &m) != GR_OK);
    GR_CHECK(strstr(gr_ctx_message(ctx), "184") && strstr(gr_ctx_message(ctx), "234"));
    gr_ctx_destroy(ctx);
}

static void test_huge_count_fast(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    unsigned char b[84 + 50];
    size_t n = stlt_binary(b, "x", 0xFFFFFFFFu, 1);
    stlt_max_alloc = 0;
    stlt_fail_at = -1;
    gr_ctx_create_with(&ctx, stlt_realloc, NULL);
    GR_CHECK_EQ(gr_mesh_read_mem(ctx, GR_FMT_STL, b, n, "h.stl", &m), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "214748364834") != NULL); /* 84 + 50*(2^32-1) */
    GR_CHECK(stlt_max_alloc < 4096);
    gr_ctx_destroy(ctx);
}

/* ---- bad input ---- */

static void test_binary_truncated_everywhere(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    const char *path = gr_test_tmp("trunc.stl");
    char *buf;
    size_t len, cut;
    long nerr = 0;
    gr_ctx_create(&ctx);
    stlt_make(ctx, &m, 1, 1);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL));
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK(buf != NULL);
    for (cut = 0; buf && cut < len; cut++) {
        int rc = gr_mesh_read_mem(ctx, GR_FMT_STL, buf, cut, "cut.stl", &r);
        if (rc != GR_OK && strstr(gr_ctx_message(ctx), "cut.stl"))
            nerr++;
        else
            printf("cut at %zu: rc %d, %s\n", cut, rc, gr_ctx_message(ctx));
        if (rc == GR_OK)
            gr_mesh_free(ctx, &r);
    }
    GR_CHECK_EQ(nerr, (long)len);
    gr_free(ctx, buf);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* 1 if text[0..n) ends with a complete "endsolid ..." line (+ blanks). */
static int stlt_ends_a_solid(const char *text, size_t n)
{
    size_t b;
    while (n > 0 && strchr(" \t\r\n", text[n - 1]))
        n--;
    b = n;
    while (b > 0 && text[b - 1] != '\n')
        b--;
    while (b < n && strchr(" \t", text[b]))
        b++;
    return n - b >= 8 && memcmp(text + b, "endsolid", 8) == 0;
}

static void test_ascii_truncated(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    const char *path = gr_test_tmp("trunc_ascii.stl");
    char *buf;
    size_t len, cut, last, nbad = 0;
    gr_ctx_create(&ctx);
    stlt_make(ctx, &m, 2, 0);
    GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL));
    buf = stlt_slurp(ctx, path, &len);
    GR_CHECK(buf != NULL);
    if (!buf) {
        gr_ctx_destroy(ctx);
        return;
    }
    /* cuts before the final "endsolid" keyword is complete must fail */
    for (last = len - 9; last > 0; last--)
        if (memcmp(buf + last, "\nendsolid", 9) == 0)
            break;
    last += 9;
    for (cut = 0; cut < last; cut += 1 + cut % 3) {
        int rc = gr_mesh_read_mem(ctx, GR_FMT_STL, buf, cut, "cut.stl", &r);
        if (rc == GR_OK) {
            gr_mesh_free(ctx, &r);
            if (stlt_ends_a_solid(buf, cut))
                continue; /* the first solids of a file are a valid file */
            if (nbad++ < 5)
                printf("ASCII cut at %zu of %zu read without error\n", cut, len);
        } else if (cut > 0 && !strstr(gr_ctx_message(ctx), "cut.stl:")) {
            if (nbad++ < 5)
                printf("message without file:line: %s\n", gr_ctx_message(ctx));
        } else if (strstr(gr_ctx_message(ctx), "nor is it binary")) {
            /* a text file: no guess at a binary count */
            if (nbad++ < 5)
                printf("text file, binary guess: %s\n", gr_ctx_message(ctx));
        }
    }
    GR_CHECK_EQ(nbad, 0);
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_STL, buf, len, "full.stl", &r));
    gr_mesh_free(ctx, &r);
    gr_free(ctx, buf);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void stlt_expect_error(const char *text, const char *needle)
{
    gr_ctx *ctx;
    gr_mesh m;
    int rc;
    gr_ctx_create(&ctx);
    rc = stlt_read_text(ctx, text, &m);
    GR_CHECK(rc != GR_OK);
    if (rc == GR_OK)
        gr_mesh_free(ctx, &m);
    else if (!strstr(gr_ctx_message(ctx), needle))
        gr_test_fail_s(__FILE__, __LINE__, "message contains", gr_ctx_message(ctx), needle);
    gr_ctx_destroy(ctx);
}

#define STLT_F(v) "facet normal 0 0 1\nouter loop\n" v "endloop\nendfacet\n"
#define STLT_V3 "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"

static void test_ascii_errors(void)
{
    stlt_expect_error("solid a\n" STLT_F("vertex nan 0 0\nvertex 1 0 0\nvertex 0 1 0\n")
                      "endsolid a\n", "t.stl:4:");
    stlt_expect_error("solid a\n" STLT_F("vertex 0 0 0\nvertex inf 0 0\nvertex 0 1 0\n")
                      "endsolid a\n", "t.stl:5:");
    stlt_expect_error("solid a\n" STLT_F("vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 zz\n")
                      "endsolid a\n", "t.stl:6: expected a number, found 'zz'");
    stlt_expect_error("solid a\n" STLT_F("vertex 0 0 0\nvertex 1 0 0\n") "endsolid a\n",
                      "has 2 vertices");
    stlt_expect_error("solid a\n" STLT_F(STLT_V3 "vertex 1 1 1\n") "endsolid a\n",
                      "has 4 vertices");
    stlt_expect_error("solid a\n" STLT_F(STLT_V3) "endsolid a\ngarbage\n",
                      "t.stl:10: expected 'solid', found 'garbage'");
    stlt_expect_error("solid a\n" STLT_F(STLT_V3) "facet\n", "t.stl:");
    stlt_expect_error("solid a\n" STLT_F(STLT_V3), "t.stl:");  /* no endsolid */
    stlt_expect_error("solid a\nfacet normal x 0 0\n", "t.stl:2:");
    stlt_expect_error("solid a\nfacet normal 0 0 1\nouter lop\n", "expected 'loop'");
    stlt_expect_error("solid a\nfacet normal 0 0 1\nouter loop\nvertex 1 2\n", "t.stl:");
    stlt_expect_error("", "84");
    stlt_expect_error("hello", "84");
}

static void test_alloc_failures(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    const char *text = "solid a\n" STLT_F(STLT_V3) STLT_F("vertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\n")
        "endsolid a\nsolid b\n" STLT_F(STLT_V3) "endsolid b\n";
    long k, n;
    stlt_fail_at = -1;
    stlt_calls = 0;
    gr_ctx_create_with(&ctx, stlt_realloc, NULL);
    GR_CHECK_OK(ctx, stlt_read_text(ctx, text, &m));
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
    n = stlt_calls;
    for (k = 1; k <= n; k++) {
        int rc;
        stlt_calls = 0;
        stlt_fail_at = k;
        if (gr_ctx_create_with(&ctx, stlt_realloc, NULL) != GR_OK)
            continue;
        rc = stlt_read_text(ctx, text, &m);
        if (rc == GR_OK)
            gr_mesh_free(ctx, &m); /* a failed shrink is harmless */
        else
            GR_CHECK_EQ(rc, GR_ENOMEM);
        gr_ctx_destroy(ctx);
    }
    stlt_fail_at = -1;
}

/* Random bytes and mutated valid files: an error or a valid mesh, no crash. */
static void test_random_bytes(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    unsigned char b[600];
    const char *text = "solid a\n" STLT_F(STLT_V3) "endsolid a\n";
    int it;
    size_t i, n, tl = strlen(text);
    gr_ctx_create(&ctx);
    for (it = 0; it < 3000; it++) {
        if (it % 2) {
            n = (size_t)(stlt_rand() * sizeof b);
            for (i = 0; i < n; i++)
                b[i] = (unsigned char)(stlt_rand() * 256);
            if (it % 4 == 1 && n >= 84) { /* consistent count */
                uint32_t c = (uint32_t)((n - 84) / 50);
                n = 84 + 50 * (size_t)c;
                b[80] = (unsigned char)c;
                b[81] = b[82] = b[83] = 0;
            }
        } else {
            memcpy(b, text, tl);
            n = tl;
            for (i = 0; i < 3; i++)
                b[(size_t)(stlt_rand() * (double)n)] = (unsigned char)(stlt_rand() * 256);
        }
        if (gr_mesh_read_mem(ctx, GR_FMT_STL, b, n, "r.stl", &m) == GR_OK) {
            GR_CHECK(m.nnode <= 3 * m.ntri);
            gr_mesh_free(ctx, &m);
        }
    }
    gr_ctx_destroy(ctx);
}

/* ---- real files ---- */

static void test_real_files(void)
{
    static const char *files[] = {"stl/tcad-wing.stl", "stl/tcad-fuselage-open.stl",
                                  "stl/tcad-shuttle.stl", "stl/ilmatar-wing-binary.stl",
                                  "stl/cape-bullet-5-interpenetrating.stl"};
    static const int32_t ntri[] = {940, 185, 616, 128, -1};
    gr_ctx *ctx;
    size_t i;
    if (!gr_test_data("stl")) {
        gr_test_skip("../shared/data absent");
        return;
    }
    gr_ctx_create(&ctx);
    for (i = 0; i < sizeof files / sizeof files[0]; i++) {
        const char *p = gr_test_data(files[i]);
        gr_mesh m;
        int32_t t;
        if (!p)
            continue;
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, p, &m));
        printf("%-40s %6d triangles %6d nodes %d zone(s):", files[i], (int)m.ntri, (int)m.nnode,
               (int)m.nzone);
        for (t = 0; t < m.nzone; t++)
            printf(" %s", m.zone[t].name);
        printf("\n");
        if (ntri[i] >= 0)
            GR_CHECK_EQ(m.ntri, ntri[i]);
        else
            GR_CHECK_EQ(m.nzone, 5);
        GR_CHECK(m.nnode > 0 && m.nnode < 3 * m.ntri);
        gr_mesh_free(ctx, &m);
    }
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_binary_roundtrip);
    GR_RUN(test_ascii_roundtrip_zones);
    GR_RUN(test_forced_modes);
    GR_RUN(test_normals_recomputed);
    GR_RUN(test_exact_merge);
    GR_RUN(test_multiple_solids);
    GR_RUN(test_binary_detection);
    GR_RUN(test_huge_count_fast);
    GR_RUN(test_binary_truncated_everywhere);
    GR_RUN(test_ascii_truncated);
    GR_RUN(test_ascii_errors);
    GR_RUN(test_alloc_failures);
    GR_RUN(test_random_bytes);
    GR_RUN(test_real_files);
    return gr_test_end("test_stl");
}
