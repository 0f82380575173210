/* test_ugrid.c - UGRID (ASCII, lb8, b8, lb8l, b8l) and FUN3D .mapbc:
 * round trips of every variant array for array, the node order of known
 * positive elements and inward faces, FUN3D code mapping, and bad input
 * (truncation at every byte, lying / negative counts, bad indices, NaN,
 * garbage, failing allocations), plus the real cape-bullet grid. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "harness.h"
#include "core/ctx.h"
#include "io/formats.h"
#include "io/ioutil.h"
#include "mesh/mesh.h"

static const struct {
    int format;
    const char *ext;
} ugt_variants[] = {{GR_FMT_UGRID, "ugrid"},
                    {GR_FMT_UGRID_LB8, "lb8.ugrid"},
                    {GR_FMT_UGRID_B8, "b8.ugrid"},
                    {GR_FMT_UGRID_LB8L, "lb8l.ugrid"},
                    {GR_FMT_UGRID_B8L, "b8l.ugrid"}};
#define UGT_NVAR 5

static uint64_t ugt_rng = 0x9E3779B97F4A7C15ULL;
static uint64_t ugt_next(void)
{
    ugt_rng ^= ugt_rng << 13;
    ugt_rng ^= ugt_rng >> 7;
    ugt_rng ^= ugt_rng << 17;
    return ugt_rng;
}
static double ugt_rand(void)
{
    return (double)(ugt_next() >> 11) / 9007199254740992.0;
}

static size_t ugt_max_alloc;
static long ugt_calls, ugt_fail_at = -1;
static void *ugt_realloc(void *user, void *p, size_t n)
{
    (void)user;
    if (n == 0) {
        free(p);
        return NULL;
    }
    if (n > ugt_max_alloc)
        ugt_max_alloc = n;
    if (++ugt_calls == ugt_fail_at)
        return NULL;
    return realloc(p, n);
}

static int32_t *ugt_ints(gr_ctx *ctx, size_t n)
{
    return (int32_t *)gr_alloc(ctx, n + 1, sizeof(int32_t));
}

/* Random mesh: every kind, odd doubles, random indices and tags, zones of
 * every type (one without faces). */
static void ugt_random_mesh(gr_ctx *ctx, gr_mesh *m)
{
    static const double odd[] = {0.0, -0.0, 1e-310, -1e300, 0.1, 1.0 / 3.0, 6.02e23};
    static const int32_t tags[] = {1, 2, 7, 3};
    int32_t i, *arrs[6], counts[6], nv[6] = {3, 4, 4, 5, 6, 8}, k;
    gr_mesh_init(m);
    m->nnode = 57;
    m->ntri = 23;
    m->nquad = 9;
    m->ntet = 31;
    m->npyr = 5;
    m->npri = 13;
    m->nhex = 7;
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    for (i = 0; i < 3 * m->nnode; i++)
        m->xyz[i] = i < 7 ? odd[i] : (ugt_rand() - 0.5) * pow(10.0, (double)(i % 9) - 4.0);
    counts[0] = m->ntri, counts[1] = m->nquad, counts[2] = m->ntet;
    counts[3] = m->npyr, counts[4] = m->npri, counts[5] = m->nhex;
    for (k = 0; k < 6; k++) {
        arrs[k] = ugt_ints(ctx, (size_t)counts[k] * (size_t)nv[k]);
        for (i = 0; i < counts[k] * nv[k]; i++)
            arrs[k][i] = (int32_t)(ugt_next() % (uint64_t)m->nnode);
    }
    arrs[0][0] = 0;
    arrs[0][1] = m->nnode - 1; /* both ends of the range */
    m->tri = arrs[0], m->quad = arrs[1], m->tet = arrs[2];
    m->pyr = arrs[3], m->pri = arrs[4], m->hex = arrs[5];
    m->tri_zone = ugt_ints(ctx, (size_t)m->ntri);
    m->quad_zone = ugt_ints(ctx, (size_t)m->nquad);
    for (i = 0; i < m->ntri; i++)
        m->tri_zone[i] = tags[ugt_next() % 3];
    for (i = 0; i < m->nquad; i++)
        m->quad_zone[i] = tags[1 + ugt_next() % 3];
    gr_mesh_add_zone(ctx, m, 1, GR_BC_WALL, "wing");
    gr_mesh_add_zone(ctx, m, 2, GR_BC_ADJACENT, "symmetry");
    gr_mesh_add_zone(ctx, m, 7, GR_BC_FIXED, "farfield");
    gr_mesh_add_zone(ctx, m, 3, GR_BC_FIXED_ADJACENT, "interface");
    gr_mesh_add_zone(ctx, m, 11, GR_BC_INNER_TET, "inner_t");
    gr_mesh_add_zone(ctx, m, 12, GR_BC_INNER_LAYER, "inner_l");
    gr_mesh_add_zone(ctx, m, 13, GR_BC_NONE, "nothing");
    gr_mesh_add_zone(ctx, m, 14, GR_BC_ADJACENT, "slip_wall");
}

static void ugt_same_arrays(const gr_mesh *a, const gr_mesh *b)
{
    int k;
    GR_CHECK_EQ(a->nnode, b->nnode);
    GR_CHECK_EQ(a->ntri, b->ntri);
    GR_CHECK_EQ(a->nquad, b->nquad);
    GR_CHECK_EQ(a->ntet, b->ntet);
    GR_CHECK_EQ(a->npyr, b->npyr);
    GR_CHECK_EQ(a->npri, b->npri);
    GR_CHECK_EQ(a->nhex, b->nhex);
    if (a->nnode != b->nnode || a->ntri != b->ntri || a->nquad != b->nquad)
        return;
    GR_CHECK(memcmp(a->xyz, b->xyz, 3 * sizeof(double) * (size_t)a->nnode) == 0);
    GR_CHECK(memcmp(a->tri, b->tri, 12 * (size_t)a->ntri) == 0);
    GR_CHECK(memcmp(a->quad, b->quad, 16 * (size_t)a->nquad) == 0);
    GR_CHECK(memcmp(a->tri_zone, b->tri_zone, 4 * (size_t)a->ntri) == 0);
    GR_CHECK(memcmp(a->quad_zone, b->quad_zone, 4 * (size_t)a->nquad) == 0);
    for (k = 0; k < 4; k++) {
        int32_t n = gr_mesh_count(a, k);
        if (n != gr_mesh_count(b, k))
            return;
        GR_CHECK(n == 0 ||
                 memcmp(gr_mesh_conn(a, k), gr_mesh_conn(b, k), 4 * (size_t)n * gr_kind_nodes(k)) == 0);
    }
}

static void ugt_same_zones(const gr_mesh *a, const gr_mesh *b)
{
    int32_t i;
    GR_CHECK_EQ(a->nzone, b->nzone);
    for (i = 0; i < a->nzone; i++) {
        const gr_zone *z = gr_mesh_zone(b, a->zone[i].tag);
        GR_CHECK(z != NULL);
        if (!z)
            continue;
        GR_CHECK_STR(z->name, a->zone[i].name);
        GR_CHECK_EQ(z->type, a->zone[i].type);
    }
}

static void test_roundtrip_every_variant(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int v;
    gr_ctx_create(&ctx);
    ugt_random_mesh(ctx, &m);
    for (v = 0; v < UGT_NVAR; v++) {
        char name[64];
        const char *path;
        snprintf(name, sizeof name, "rt_%d.%s", v, ugt_variants[v].ext);
        path = gr_test_tmp(name);
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL));
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
        ugt_same_arrays(&m, &r);
        ugt_same_zones(&m, &r);
        gr_mesh_free(ctx, &r);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* ---- known positive elements ---- */

static double ugt_det(const double *xyz, int32_t a, int32_t b, int32_t c, int32_t d)
{
    const double *p = xyz + 3 * a, *q = xyz + 3 * b, *r = xyz + 3 * c, *s = xyz + 3 * d;
    double u[3], v[3], w[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = q[k] - p[k];
        v[k] = r[k] - p[k];
        w[k] = s[k] - p[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/* graft.h's conventions, checked with corner tetrahedra. */
static int ugt_positive(const gr_mesh *m)
{
    const double *x = m->xyz;
    const int32_t *t = m->tet, *p = m->pyr, *w = m->pri, *h = m->hex;
    int i, ok = 1;
    ok &= ugt_det(x, t[0], t[1], t[2], t[3]) > 0;
    /* pyramid: VTK base ugrid(1,0,3,4) has its normal towards apex 2 */
    ok &= ugt_det(x, p[1], p[0], p[3], p[2]) > 0 && ugt_det(x, p[1], p[3], p[4], p[2]) > 0;
    for (i = 0; i < 3; i++) /* prism: 0-1-2 normal towards 3-4-5 */
        ok &= ugt_det(x, w[i], w[(i + 1) % 3], w[(i + 2) % 3], w[i + 3]) > 0;
    for (i = 0; i < 4; i++) /* hex: 0-1-2-3 normal towards the top */
        ok &= ugt_det(x, h[i], h[(i + 1) % 4], h[(i + 3) % 4], h[i + 4]) > 0;
    /* boundary faces: normals into the element they bound */
    ok &= ugt_det(x, m->tri[0], m->tri[1], m->tri[2], t[3]) > 0;
    ok &= ugt_det(x, m->tri[3], m->tri[4], m->tri[5], t[2]) > 0;
    ok &= ugt_det(x, m->quad[0], m->quad[1], m->quad[2], h[4]) > 0;
    ok &= ugt_det(x, m->quad[4], m->quad[5], m->quad[6], h[0]) > 0;
    return ok;
}

static void ugt_known_mesh(gr_ctx *ctx, gr_mesh *m)
{
    static const double xyz[] = {
        /* tet 0-3 */ 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1,
        /* pyramid 4-8: base 0-1-4-3 counterclockwise seen from +z, apex below */
        10, 0, 0, 11, 0, 0, 10.5, 0.5, -1, 10, 1, 0, 11, 1, 0,
        /* prism 9-14 */ 20, 0, 0, 21, 0, 0, 20, 1, 0, 20, 0, 1, 21, 0, 1, 20, 1, 1,
        /* hex 15-22 */ 30, 0, 0, 31, 0, 0, 31, 1, 0, 30, 1, 0, 30, 0, 1, 31, 0, 1, 31, 1, 1,
        30, 1, 1};
    static const int32_t tri[] = {0, 1, 2, 0, 3, 1}, quad[] = {15, 16, 17, 18, 19, 22, 21, 20};
    static const int32_t tet[] = {0, 1, 2, 3}, pyr[] = {4, 5, 6, 7, 8},
                         pri[] = {9, 10, 11, 12, 13, 14},
                         hex[] = {15, 16, 17, 18, 19, 20, 21, 22};
    gr_mesh_init(m);
#define UGT_SET(field, count, src, n)                                   \
    do {                                                                \
        m->count = (int32_t)((sizeof src / sizeof src[0]) / (n));       \
        m->field = ugt_ints(ctx, sizeof src / sizeof src[0]);           \
        memcpy(m->field, src, sizeof src);                              \
    } while (0)
    m->nnode = 23;
    m->xyz = (double *)gr_alloc(ctx, sizeof xyz / sizeof xyz[0], sizeof(double));
    memcpy(m->xyz, xyz, sizeof xyz);
    UGT_SET(tri, ntri, tri, 3);
    UGT_SET(quad, nquad, quad, 4);
    UGT_SET(tet, ntet, tet, 4);
    UGT_SET(pyr, npyr, pyr, 5);
    UGT_SET(pri, npri, pri, 6);
    UGT_SET(hex, nhex, hex, 8);
#undef UGT_SET
    m->tri_zone = ugt_ints(ctx, 2);
    m->quad_zone = ugt_ints(ctx, 2);
    m->tri_zone[0] = m->tri_zone[1] = 1;
    m->quad_zone[0] = m->quad_zone[1] = 2;
    gr_mesh_add_zone(ctx, m, 1, GR_BC_WALL, "body");
    gr_mesh_add_zone(ctx, m, 2, GR_BC_FIXED, "farfield");
}

static void test_known_elements(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int v;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    GR_CHECK(ugt_positive(&m)); /* the fixture follows graft.h */
    for (v = 0; v < UGT_NVAR; v++) {
        char name[64];
        const char *path;
        snprintf(name, sizeof name, "known_%d.%s", v, ugt_variants[v].ext);
        path = gr_test_tmp(name);
        GR_CHECK_OK(ctx, gr_mesh_write(ctx, path, &m, NULL));
        GR_CHECK_OK(ctx, gr_mesh_read(ctx, path, &r));
        ugt_same_arrays(&m, &r);
        ugt_same_zones(&m, &r);
        if (r.ntet == 1 && r.npyr == 1 && r.npri == 1 && r.nhex == 1 && r.ntri == 2 && r.nquad == 2)
            GR_CHECK(ugt_positive(&r));
        gr_mesh_free(ctx, &r);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* An ASCII file as AFLR3 writes it: 1-based, the tet's faces inward. */
static void test_ascii_literal(void)
{
    const char *text = "4 4 0 1 0 0 0\n"
                       "0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                       "1 2 3\n1 4 2\n2 4 3\n1 3 4\n"
                       "1\n1\n2\n2\n"
                       "1 2 3 4\n";
    gr_ctx *ctx;
    gr_mesh m;
    int i;
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, GR_FMT_UGRID, text, strlen(text), "lit.ugrid", &m));
    GR_CHECK_EQ(m.ntet, 1);
    GR_CHECK_EQ(m.nzone, 2);
    if (m.ntet == 1 && m.ntri == 4) {
        for (i = 0; i < 4; i++)
            GR_CHECK_EQ(m.tet[i], i);
        GR_CHECK(ugt_det(m.xyz, m.tet[0], m.tet[1], m.tet[2], m.tet[3]) > 0);
        for (i = 0; i < 4; i++) { /* inward: the opposite node is on the normal side */
            int32_t opp = 6 - m.tri[3 * i] - m.tri[3 * i + 1] - m.tri[3 * i + 2];
            GR_CHECK(ugt_det(m.xyz, m.tri[3 * i], m.tri[3 * i + 1], m.tri[3 * i + 2], opp) > 0);
        }
        GR_CHECK_EQ(m.tri_zone[3], 2);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* ---- mapbc ---- */

static void test_mapbc_codes(void)
{
    const char *text = "10\n"
                       "1 4000 wall\n2 3000 slip\n3 6662 symm_y\n4 5000 farfield\n"
                       "5 5050 freestream\n6 7011 inflow\n7 1234 odd\n8 9003 iface\n"
                       "9 6661 symx   extra words\n10 4110\n";
    static const int want[] = {GR_BC_WALL,  GR_BC_ADJACENT, GR_BC_ADJACENT,       GR_BC_FIXED,
                               GR_BC_FIXED, GR_BC_FIXED,    GR_BC_NONE, GR_BC_FIXED_ADJACENT,
                               GR_BC_ADJACENT, GR_BC_WALL};
    gr_ctx *ctx;
    gr_mesh m;
    int i;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    gr_mesh_add_zone(ctx, &m, 3, GR_BC_NONE, NULL); /* existing zones get updated */
    GR_CHECK_OK(ctx, gr_mapbc_read(ctx, text, strlen(text), "t.mapbc", &m));
    GR_CHECK_EQ(m.nzone, 10);
    for (i = 0; i < 10; i++) {
        const gr_zone *z = gr_mesh_zone(&m, i + 1);
        GR_CHECK(z != NULL);
        if (z)
            GR_CHECK_EQ(z->type, want[i]);
    }
    if (m.nzone == 10) {
        GR_CHECK_STR(gr_mesh_zone(&m, 3)->name, "symm_y");
        GR_CHECK_STR(gr_mesh_zone(&m, 9)->name, "symx");
        GR_CHECK_STR(gr_mesh_zone(&m, 10)->name, "zone10");
    }
    gr_mesh_free(ctx, &m);
    /* errors with the line */
    gr_mesh_init(&m);
    GR_CHECK_EQ(gr_mapbc_read(ctx, "2\n1 4000 a\n1 5000 b\n", 20, "d.mapbc", &m), GR_EFORMAT);
    GR_CHECK(strstr(gr_ctx_message(ctx), "d.mapbc:3:") != NULL);
    gr_mesh_free(ctx, &m);
    GR_CHECK(gr_mapbc_read(ctx, "3\n1 4000 a\n", 11, "e.mapbc", &m) != GR_OK);
    GR_CHECK(strstr(gr_ctx_message(ctx), "e.mapbc:") != NULL);
    gr_mesh_free(ctx, &m);
    GR_CHECK(gr_mapbc_read(ctx, "2000000000\n", 11, "f.mapbc", &m) != GR_OK);
    gr_mesh_free(ctx, &m);
    GR_CHECK(gr_mapbc_read(ctx, "1\n1 x a\n", 8, "g.mapbc", &m) != GR_OK);
    GR_CHECK(strstr(gr_ctx_message(ctx), "g.mapbc:2:") != NULL);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* The writer's codes: symmetry planes by their constant coordinate. */
static void test_mapbc_write_codes(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_wfile w;
    const char *path = gr_test_tmp("codes.mapbc");
    char *buf = NULL;
    size_t len;
    static const double xyz[] = {0, 5, 0, 1, 5, 0, 0, 5, 1, 2, 0, 0, 2, 1, 0, 2, 0, 1};
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    m.nnode = 6;
    m.xyz = (double *)gr_alloc(ctx, 18, sizeof(double));
    memcpy(m.xyz, xyz, sizeof xyz);
    m.ntri = 2;
    m.tri = ugt_ints(ctx, 6);
    m.tri_zone = ugt_ints(ctx, 2);
    m.tri[0] = 0, m.tri[1] = 1, m.tri[2] = 2, m.tri_zone[0] = 2; /* y = 5 */
    m.tri[3] = 3, m.tri[4] = 4, m.tri[5] = 5, m.tri_zone[1] = 1; /* x = 2 */
    gr_mesh_add_zone(ctx, &m, 2, GR_BC_ADJACENT, "Symmetry");
    gr_mesh_add_zone(ctx, &m, 1, GR_BC_ADJACENT, "sym x");
    gr_mesh_add_zone(ctx, &m, 3, GR_BC_ADJACENT, "slip");
    gr_mesh_add_zone(ctx, &m, 4, GR_BC_WALL, "");
    gr_mesh_add_zone(ctx, &m, 5, GR_BC_FIXED, "far");
    gr_mesh_add_zone(ctx, &m, 6, GR_BC_INNER_LAYER, "lay");
    GR_CHECK_OK(ctx, gr_wfile_open(ctx, &w, path));
    GR_CHECK_OK(ctx, gr_mapbc_write(ctx, &w, &m));
    GR_CHECK_OK(ctx, gr_wfile_commit(ctx, &w));
    GR_CHECK_OK(ctx, gr_file_read_all(ctx, path, &buf, &len));
    GR_CHECK_STR(buf, "6\n1 6661 sym_x\n2 6662 Symmetry\n3 3000 slip\n4 4000 zone4\n"
                      "5 5000 far\n6 9006 lay\n");
    gr_free(ctx, buf);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* ---- bad input ---- */

static char *ugt_file_of(gr_ctx *ctx, const gr_mesh *m, int v, size_t *len)
{
    char name[64], *buf = NULL;
    const char *path;
    snprintf(name, sizeof name, "bytes_%d.%s", v, ugt_variants[v].ext);
    path = gr_test_tmp(name);
    if (gr_mesh_write(ctx, path, m, NULL) != GR_OK || gr_file_read_all(ctx, path, &buf, len))
        return NULL;
    return buf;
}

static void test_truncated_everywhere(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int v;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    for (v = 0; v < UGT_NVAR; v++) {
        size_t len, cut, last, nbad = 0;
        char *buf = ugt_file_of(ctx, &m, v, &len);
        GR_CHECK(buf != NULL);
        if (!buf)
            continue;
        last = len;
        if (v == 0) { /* ASCII: a cut inside the last number may still parse */
            while (last > 0 && (buf[last - 1] == '\n' || buf[last - 1] == ' '))
                last--;
            while (last > 0 && buf[last - 1] != ' ' && buf[last - 1] != '\n')
                last--;
        }
        for (cut = 0; cut <= last && cut < len; cut++) {
            int rc = gr_mesh_read_mem(ctx, ugt_variants[v].format, buf, cut, "cut", &r);
            const char *msg = gr_ctx_message(ctx);
            if (rc == GR_OK) {
                gr_mesh_free(ctx, &r);
                if (nbad++ < 3)
                    printf("%s cut at %zu of %zu read without error\n", ugt_variants[v].ext, cut,
                           len);
            } else if (!strstr(msg, v == 0 ? "cut:" : "cut: ")) {
                if (nbad++ < 3)
                    printf("message without name: %s\n", msg);
            } else if (v > 0 && !strstr(msg, "byte") && !strstr(msg, "bytes")) {
                if (nbad++ < 3)
                    printf("message without offset: %s\n", msg);
            }
        }
        GR_CHECK_EQ(nbad, 0);
        gr_free(ctx, buf);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* gr_mesh_read streams binary files: truncated files on disk, a missing
 * file, trailing bytes, all four binary variants. */
static void test_file_stream(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int v;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    for (v = 1; v < UGT_NVAR; v++) {
        size_t len, cut;
        char *buf = ugt_file_of(ctx, &m, v, &len), name[64];
        const char *path;
        FILE *f;
        if (!buf)
            continue;
        snprintf(name, sizeof name, "stream_%d.%s", v, ugt_variants[v].ext);
        path = gr_test_tmp(name);
        for (cut = 0; cut <= len + 8; cut += cut < len ? 1 + cut / 8 : 8) {
            int rc;
            f = fopen(path, "wb");
            fwrite(buf, 1, cut < len ? cut : len, f);
            if (cut > len)
                fwrite("\0\1\2\3\4\5\6\7", 1, 8, f);
            fclose(f);
            rc = gr_mesh_read(ctx, path, &r);
            if (cut < len) {
                GR_CHECK_EQ(rc, GR_EFORMAT);
                GR_CHECK(strstr(gr_ctx_message(ctx), path) && strstr(gr_ctx_message(ctx), "byte"));
            } else {
                GR_CHECK_OK(ctx, rc);
                if (rc == GR_OK)
                    ugt_same_arrays(&m, &r);
            }
            if (rc == GR_OK)
                gr_mesh_free(ctx, &r);
        }
        gr_free(ctx, buf);
    }
    GR_CHECK_EQ(gr_mesh_read(ctx, gr_test_tmp("no_such_file.lb8.ugrid"), &r), GR_EIO);
    GR_CHECK(strstr(gr_ctx_message(ctx), "no_such_file") != NULL);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Trailing records (volume ids ...) are ignored. */
static void test_trailing_bytes(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int v;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    for (v = 0; v < UGT_NVAR; v++) {
        size_t len;
        char *buf = ugt_file_of(ctx, &m, v, &len), *big;
        if (!buf)
            continue;
        big = (char *)malloc(len + 64);
        memcpy(big, buf, len);
        memset(big + len, '7', 64);
        big[len] = '\n';
        GR_CHECK_OK(ctx, gr_mesh_read_mem(ctx, ugt_variants[v].format, big, len + 64, "x", &r));
        ugt_same_arrays(&m, &r);
        gr_mesh_free(ctx, &r);
        free(big);
        gr_free(ctx, buf);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void ugt_expect(int format, const void *buf, size_t len, int code, const char *needle)
{
    gr_ctx *ctx;
    gr_mesh m;
    int rc;
    gr_ctx_create(&ctx);
    rc = gr_mesh_read_mem(ctx, format, buf, len, "bad.ugrid", &m);
    if (rc == GR_OK)
        gr_mesh_free(ctx, &m);
    GR_CHECK_EQ(rc, code);
    if (rc != GR_OK && !strstr(gr_ctx_message(ctx), needle))
        gr_test_fail_s(__FILE__, __LINE__, "message contains", gr_ctx_message(ctx), needle);
    gr_ctx_destroy(ctx);
}

static void ugt_expect_text(const char *text, int code, const char *needle)
{
    ugt_expect(GR_FMT_UGRID, text, strlen(text), code, needle);
}

#define UGT_HEAD "4 1 0 1 0 0 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"

static void test_ascii_errors(void)
{
    ugt_expect_text(UGT_HEAD "1 2 3\n1\n1 2 3 4\n", GR_OK, "");
    ugt_expect_text(UGT_HEAD "1 2 0\n1\n1 2 3 4\n", GR_ERANGE,
                    "bad.ugrid:6: triangle 1 node 3 is 0, outside [1, 4]");
    ugt_expect_text(UGT_HEAD "1 2 3\n1\n1 2 5 4\n", GR_ERANGE, "bad.ugrid:8: tetrahedron 1 node 3 is 5");
    ugt_expect_text(UGT_HEAD "1 2 3\n1\n1 -3 3 4\n", GR_ERANGE, "bad.ugrid:8:");
    ugt_expect_text(UGT_HEAD "1 2 3\n1\n1 2 3 4x\n", GR_EFORMAT, "bad.ugrid:8: expected an integer");
    ugt_expect_text(UGT_HEAD "1 2 3\n1\n1 2 3\n", GR_EFORMAT, "bad.ugrid:");
    ugt_expect_text("4 1 0 1 0 0 0\n0 0 0\n1 nan 0\n0 1 0\n0 0 1\n1 2 3\n1\n1 2 3 4\n", GR_EFORMAT,
                    "bad.ugrid:3: non-finite");
    ugt_expect_text("4 1 0 1 0 0 0\n0 0 0\n1 0 0\n0 1 -inf\n0 0 1\n1 2 3\n1\n1 2 3 4\n",
                    GR_EFORMAT, "bad.ugrid:4: non-finite");
    ugt_expect_text("4 -1 0 1 0 0 0\n", GR_ERANGE, "bad.ugrid:1:");
    ugt_expect_text("4 1 0 1 0 0\n", GR_EFORMAT, "bad.ugrid:");
    ugt_expect_text("4 1 0 1 0 0 0 garbage\n", GR_EFORMAT, "bad.ugrid:1:");
    ugt_expect_text("2147483647 0 0 2147483647 0 0 0\n0 0 0\n", GR_EFORMAT, "bad.ugrid:1: header");
    ugt_expect_text("4 1 0 1 0 0 99999999999\n", GR_ERANGE, "bad.ugrid:1:");
    ugt_expect_text(UGT_HEAD "1 2 3\n99999999999\n1 2 3 4\n", GR_ERANGE, "not a 32-bit tag");
    ugt_expect_text("", GR_EFORMAT, "bad.ugrid:1:");
}

/* Binary header/arrays patched in place. */
static void ugt_put32(char *b, size_t off, int32_t v, int big)
{
    uint32_t u = (uint32_t)v;
    int i;
    for (i = 0; i < 4; i++)
        b[off + (size_t)(big ? 3 - i : i)] = (char)(u >> (8 * i) & 0xFF);
}

static void test_binary_errors(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    size_t len, off;
    char *buf, *b;
    double nan = strtod("nan", NULL);
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    buf = ugt_file_of(ctx, &m, 1, &len); /* lb8 */
    GR_CHECK(buf != NULL);
    if (!buf)
        goto done;
    b = (char *)malloc(len);
    /* negative count */
    memcpy(b, buf, len);
    ugt_put32(b, 4, -1, 0);
    ugt_expect(GR_FMT_UGRID_LB8, b, len, GR_ERANGE, "bad.ugrid: byte 4: triangle count -1");
    /* out-of-range index: the first tet node (after 23 nodes, 2 tris, 2 quads, 4 tags) */
    off = 28 + 24 * 23 + 4 * (6 + 8 + 4);
    memcpy(b, buf, len);
    ugt_put32(b, off, 24, 0);
    ugt_expect(GR_FMT_UGRID_LB8, b, len, GR_ERANGE, "tetrahedron 1 node 1 is 24, outside [1, 23]");
    ugt_put32(b, off, 0, 0);
    ugt_expect(GR_FMT_UGRID_LB8, b, len, GR_ERANGE, "byte 652: tetrahedron 1 node 1 is 0");
    ugt_put32(b, off, INT32_MIN, 0);
    ugt_expect(GR_FMT_UGRID_LB8, b, len, GR_ERANGE, "tetrahedron 1 node 1 is -2147483648");
    /* NaN coordinate */
    memcpy(b, buf, len);
    if (gr_host_little()) {
        memcpy(b + 28 + 8 * 4, &nan, 8);
        ugt_expect(GR_FMT_UGRID_LB8, b, len, GR_EFORMAT, "bad.ugrid: byte 60: node 2 has a non-finite");
    }
    /* lying counts: fast error, tiny allocations */
    memcpy(b, buf, len);
    ugt_put32(b, 0, INT32_MAX, 0);
    ugt_put32(b, 12, INT32_MAX, 0);
    ugt_put32(b, 24, INT32_MAX, 0);
    {
        gr_ctx *c2;
        gr_mesh r;
        ugt_max_alloc = 0;
        ugt_fail_at = -1;
        gr_ctx_create_with(&c2, ugt_realloc, NULL);
        GR_CHECK_EQ(gr_mesh_read_mem(c2, GR_FMT_UGRID_LB8, b, len, "huge", &r), GR_EFORMAT);
        GR_CHECK(strstr(gr_ctx_message(c2), "huge: header counts") != NULL);
        GR_CHECK(ugt_max_alloc < 4096);
        GR_CHECK_EQ(gr_mesh_read_mem(c2, GR_FMT_UGRID, "2000000000 1 1 1 1 1 1\n1 2 3\n", 29,
                                     "huge", &r), GR_EFORMAT);
        GR_CHECK(ugt_max_alloc < 4096);
        gr_ctx_destroy(c2);
    }
    /* the big-endian file read as little-endian: counts are nonsense */
    free(b);
    gr_free(ctx, buf);
    buf = ugt_file_of(ctx, &m, 2, &len);
    ugt_expect(GR_FMT_UGRID_LB8, buf, len, GR_EFORMAT, "bytes");
    gr_free(ctx, buf);
    /* int64 counts beyond int32 */
    buf = ugt_file_of(ctx, &m, 3, &len);
    if (buf) {
        buf[7] = 1;
        ugt_expect(GR_FMT_UGRID_LB8L, buf, len, GR_ERANGE, "bad.ugrid: byte 0: node count");
        gr_free(ctx, buf);
    }
done:
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_alloc_failures(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    size_t len;
    char *buf;
    int v;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    for (v = 0; v < 2; v++) {
        long k, n;
        buf = ugt_file_of(ctx, &m, v, &len);
        if (!buf)
            continue;
        ugt_fail_at = -1;
        ugt_calls = 0;
        {
            gr_ctx *c2;
            gr_ctx_create_with(&c2, ugt_realloc, NULL);
            GR_CHECK_OK(c2, gr_mesh_read_mem(c2, ugt_variants[v].format, buf, len, "a", &r));
            gr_mesh_free(c2, &r);
            gr_ctx_destroy(c2);
        }
        n = ugt_calls;
        for (k = 1; k <= n; k++) {
            gr_ctx *c2;
            ugt_calls = 0;
            ugt_fail_at = k;
            if (gr_ctx_create_with(&c2, ugt_realloc, NULL) != GR_OK)
                continue;
            GR_CHECK_EQ(gr_mesh_read_mem(c2, ugt_variants[v].format, buf, len, "a", &r),
                        GR_ENOMEM);
            gr_ctx_destroy(c2);
        }
        ugt_fail_at = -1;
        gr_free(ctx, buf);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* The writer refuses a broken mesh and leaves no file behind. */
static void test_write_refuses(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    const char *path = gr_test_tmp("refused.lb8.ugrid");
    struct stat st;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    remove(path);
    m.hex[7] = m.nnode;
    GR_CHECK_EQ(gr_mesh_write(ctx, path, &m, NULL), GR_ERANGE);
    GR_CHECK(strstr(gr_ctx_message(ctx), "hexahedron 1 node 8") != NULL);
    GR_CHECK(stat(path, &st) != 0);
    m.hex[7] = 22;
    m.ntet = -1;
    GR_CHECK_EQ(gr_mesh_write(ctx, path, &m, NULL), GR_EINVAL);
    m.ntet = 1;
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Random bytes and mutated valid files through every variant. */
static void test_random_bytes(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    size_t len[UGT_NVAR];
    char *file[UGT_NVAR], b[2048];
    int it, v;
    gr_ctx_create(&ctx);
    ugt_known_mesh(ctx, &m);
    for (v = 0; v < UGT_NVAR; v++)
        file[v] = ugt_file_of(ctx, &m, v, &len[v]);
    for (it = 0; it < 4000; it++) {
        int src = it % UGT_NVAR;
        size_t n = len[src] < sizeof b ? len[src] : sizeof b, i;
        if (!file[src])
            continue;
        memcpy(b, file[src], n);
        for (i = 0; i < 1 + (size_t)(it % 4); i++)
            b[ugt_next() % n] = (char)(ugt_next() & 0xFF);
        for (v = 0; v < UGT_NVAR; v++)
            if (gr_mesh_read_mem(ctx, ugt_variants[v].format, b, n, "r", &r) == GR_OK)
                gr_mesh_free(ctx, &r);
    }
    for (v = 0; v < UGT_NVAR; v++)
        gr_free(ctx, file[v]);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* ---- the real AFLR3 grid ---- */

static void test_real_cape_bullet(void)
{
    const char *p = gr_test_data("mesh/cape-bullet-inviscid.ugrid");
    gr_ctx *ctx;
    gr_mesh m;
    int32_t i, npos = 0;
    double vol = 0, bvol = 0;
    if (!p) {
        gr_test_skip("../shared/data absent");
        return;
    }
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_mesh_read(ctx, p, &m));
    GR_CHECK_EQ(m.nnode, 14504);
    GR_CHECK_EQ(m.ntri, 6634);
    GR_CHECK_EQ(m.ntet, 76096);
    GR_CHECK_EQ(m.nquad + m.npyr + m.npri + m.nhex, 0);
    for (i = 0; i < m.ntet; i++) {
        double d = ugt_det(m.xyz, m.tet[4 * i], m.tet[4 * i + 1], m.tet[4 * i + 2], m.tet[4 * i + 3]);
        npos += d > 0;
        vol += d / 6;
    }
    GR_CHECK_EQ(npos, m.ntet);
    /* inward faces: the divergence theorem with right-hand normals gives
     * minus the domain volume */
    for (i = 0; i < m.ntri; i++) {
        const double *a = m.xyz + 3 * m.tri[3 * i], *b = m.xyz + 3 * m.tri[3 * i + 1],
                     *c = m.xyz + 3 * m.tri[3 * i + 2];
        bvol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                 a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
    }
    GR_CHECK_NEAR(bvol, -vol, 1e-9 * fabs(vol));
    printf("cape-bullet: %d nodes, %d triangles, %d tets, %d zones, volume %.6g\n", (int)m.nnode,
           (int)m.ntri, (int)m.ntet, (int)m.nzone, vol);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_roundtrip_every_variant);
    GR_RUN(test_known_elements);
    GR_RUN(test_ascii_literal);
    GR_RUN(test_mapbc_codes);
    GR_RUN(test_mapbc_write_codes);
    GR_RUN(test_truncated_everywhere);
    GR_RUN(test_trailing_bytes);
    GR_RUN(test_file_stream);
    GR_RUN(test_ascii_errors);
    GR_RUN(test_binary_errors);
    GR_RUN(test_alloc_failures);
    GR_RUN(test_write_refuses);
    GR_RUN(test_random_bytes);
    GR_RUN(test_real_cape_bullet);
    return gr_test_end("test_ugrid");
}
