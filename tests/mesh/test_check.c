/* test_check.c - gr_mesh_check finds each defect on small hand-made meshes
 * (and nothing else), passes valid hybrid and structured meshes, measures
 * prism stacks, checks surfaces, gives the same answer on one or two
 * threads, and survives every allocation failure. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "box_tets.h"
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/adjacency.h"
#include "mesh/check.h"
#include "mesh/mesh.h"

static void *tc_dup(gr_ctx *ctx, const void *src, size_t n, size_t esz)
{
    void *p = gr_alloc(ctx, n ? n : 1, esz);
    if (p && n)
        memcpy(p, src, n * esz);
    return p;
}

/* Boundary faces from the adjacency (inward), all in zone `tag`. */
static void add_boundary(gr_ctx *ctx, gr_mesh *m, int32_t tag, int type)
{
    gr_bfaces b;
    int32_t i;
    GR_CHECK_OK(ctx, gr_adj_boundary(ctx, m, &b));
    m->ntri = b.ntri;
    m->tri = b.tri;
    m->nquad = b.nquad;
    m->quad = b.quad;
    m->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)b.ntri + 1, sizeof(int32_t));
    m->quad_zone = (int32_t *)gr_alloc(ctx, (size_t)b.nquad + 1, sizeof(int32_t));
    for (i = 0; i < b.ntri; i++)
        m->tri_zone[i] = tag;
    for (i = 0; i < b.nquad; i++)
        m->quad_zone[i] = tag;
    gr_free(ctx, b.tri_elem);
    gr_free(ctx, b.quad_elem);
    GR_CHECK_OK(ctx, gr_mesh_add_zone(ctx, m, tag, type, "wall"));
}

static void build_mixed(gr_ctx *ctx, gr_mesh *m)
{
    static const double xyz[12 * 3] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1,
                                       1, 1, 1, 0, 1, 1, 0.5, 0.5, 1.7, 1.7, 0, 0.5,
                                       1.7, 1, 0.5, -0.6, 0.5, 1.3};
    static const int32_t hex[8] = {0, 1, 2, 3, 4, 5, 6, 7};
    static const int32_t pyr[5] = {4, 7, 8, 5, 6};
    static const int32_t pri[6] = {1, 5, 9, 2, 6, 10};
    static const int32_t tet[4] = {7, 4, 8, 11};
    gr_mesh_init(m);
    m->nnode = 12;
    m->xyz = (double *)tc_dup(ctx, xyz, 36, sizeof(double));
    m->nhex = 1;
    m->hex = (int32_t *)tc_dup(ctx, hex, 8, sizeof(int32_t));
    m->npyr = 1;
    m->pyr = (int32_t *)tc_dup(ctx, pyr, 5, sizeof(int32_t));
    m->npri = 1;
    m->pri = (int32_t *)tc_dup(ctx, pri, 6, sizeof(int32_t));
    m->ntet = 1;
    m->tet = (int32_t *)tc_dup(ctx, tet, 4, sizeof(int32_t));
    add_boundary(ctx, m, 1, GR_BC_WALL);
}

static void build_box_tets(gr_ctx *ctx, gr_mesh *m, int n)
{
    tb_box_tets(ctx, m, n);
    add_boundary(ctx, m, 7, GR_BC_FIXED);
}

static int64_t total_issues(const gr_check_report *r)
{
    int64_t s = 0;
    int i;
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        s += r->issue[i];
    return s;
}

/* Check m and expect exactly `count` of `issue` and no other issue. */
static void expect_only(gr_ctx *ctx, const gr_mesh *m, int issue, int64_t count, int valid,
                        gr_check_report *r)
{
    int i;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, m, NULL, r));
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        if (i != issue && r->issue[i] != 0) {
            gr_test_fail_s(__FILE__, __LINE__, "unexpected issue", gr_check_issue_name(i),
                           gr_check_issue_name(issue));
        }
    if (issue >= 0)
        GR_CHECK_EQ(r->issue[issue], count);
    GR_CHECK_EQ(r->valid, valid);
}

static void test_valid_mixed(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    double vsum;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    expect_only(ctx, &m, -1, 0, 1, &r);
    GR_CHECK_EQ(r.surface, 0);
    GR_CHECK_EQ(r.nface_interior, 3);
    GR_CHECK_EQ(r.nface_boundary, 14);
    GR_CHECK_EQ(r.nlisted, 0);
    GR_CHECK_EQ(r.all.n, 4);
    GR_CHECK_EQ(r.kind[GR_HEX].n, 1);
    GR_CHECK_NEAR(r.kind[GR_HEX].vol_min, 1.0, 1e-15);
    GR_CHECK_NEAR(r.kind[GR_HEX].quality_min, 1.0, 1e-12);
    GR_CHECK_NEAR(r.kind[GR_HEX].dihedral_min, 90.0, 1e-9);
    vsum = 1.0 + 0.7 / 3 + 0.7 * 0.5 + gr_elem_volume(GR_TET, m.xyz, m.tet);
    GR_CHECK_NEAR(r.all.vol_sum, vsum, 1e-12);
    /* the prism's triangles are on the wall: one stack of one layer */
    GR_CHECK_EQ(r.wall_guessed, 0);
    GR_CHECK_EQ(r.nstack, 2);
    GR_CHECK_EQ(r.layers_max, 1);
    GR_CHECK_NEAR(r.first_height_min, 1.0, 1e-12);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_inverted(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    /* push the tet's free node through the pyramid's face: inverted (the
     * face cycles, being combinatorial, still match) */
    m.xyz[3 * 11] = 0.3;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_INVERTED], 1);
    GR_CHECK_EQ(r.valid, 0);
    GR_CHECK(r.nlisted >= 1);
    GR_CHECK_EQ(r.listed[0].issue, GR_ISSUE_INVERTED);
    GR_CHECK_EQ(r.listed[0].what, GR_ITEM_ELEM);
    GR_CHECK_EQ(r.listed[0].kind, GR_TET);
    GR_CHECK_EQ(r.listed[0].id, 1);
    GR_CHECK(r.kind[GR_TET].vol_min < 0);
    /* a hexahedron with a folded corner but positive volume */
    m.xyz[3 * 11] = -0.6;
    m.xyz[2] = 1.2; /* node 0 above node 4 */
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_INVERTED], 1);
    GR_CHECK_EQ(r.listed[0].kind, GR_HEX);
    GR_CHECK_EQ(r.listed[0].id, 4);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_flipped_bface(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    int32_t s;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    s = m.tri[3 * 2 + 1];
    m.tri[3 * 2 + 1] = m.tri[3 * 2 + 2];
    m.tri[3 * 2 + 2] = s;
    expect_only(ctx, &m, GR_ISSUE_BFACE_FLIPPED, 1, 0, &r);
    GR_CHECK_EQ(r.nlisted, 1);
    GR_CHECK_EQ(r.listed[0].what, GR_ITEM_TRI);
    GR_CHECK_EQ(r.listed[0].id, 3);
    /* a quad too */
    s = m.tri[3 * 2 + 1];
    m.tri[3 * 2 + 1] = m.tri[3 * 2 + 2];
    m.tri[3 * 2 + 2] = s;
    s = m.quad[1];
    m.quad[1] = m.quad[3];
    m.quad[3] = s;
    expect_only(ctx, &m, GR_ISSUE_BFACE_FLIPPED, 1, 0, &r);
    GR_CHECK_EQ(r.listed[0].what, GR_ITEM_QUAD);
    /* and a bow-tie quad: same nodes, other edges */
    s = m.quad[1];
    m.quad[1] = m.quad[2];
    m.quad[2] = s;
    expect_only(ctx, &m, GR_ISSUE_FACE_MISMATCH, 1, 0, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_open_boundary(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_check_opts o;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    m.nquad--; /* drop the last boundary quad */
    expect_only(ctx, &m, GR_ISSUE_OPEN_FACE, 1, 0, &r);
    GR_CHECK_EQ(r.listed[0].what, GR_ITEM_ELEM);
    memset(&o, 0, sizeof o);
    o.allow_open = 1;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &o, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_OPEN_FACE], 1);
    GR_CHECK_EQ(r.valid, 1);
    GR_CHECK_EQ(r.fatal[GR_ISSUE_OPEN_FACE], 0);
    m.nquad++;
    m.ntri--; /* and a triangle */
    expect_only(ctx, &m, GR_ISSUE_OPEN_FACE, 1, 0, &r);
    m.ntri++;
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_face_three_elements(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    static const int32_t tets[8] = {7, 4, 8, 11, 7, 4, 8, 12};
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    /* a second tetrahedron on the pyramid's face (7 4 8), with a new node */
    gr_free(ctx, m.tet);
    m.tet = (int32_t *)tc_dup(ctx, tets, 8, sizeof(int32_t));
    m.ntet = 2;
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.xyz, 13 * 3, sizeof(double)));
    m.xyz[36] = -0.8;
    m.xyz[37] = 0.5;
    m.xyz[38] = 1.5;
    m.nnode = 13;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_FACE_MULTI], 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_INVERTED], 0);
    GR_CHECK_EQ(r.valid, 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_same_orientation(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    /* tet (4 7 8 11) with 11 inside the pyramid: positive, but it runs
     * through the shared face the pyramid's way; its three other faces
     * now face the old boundary faces the same way too */
    m.tet[0] = 4;
    m.tet[1] = 7;
    m.xyz[3 * 11] = 0.3;
    m.xyz[3 * 11 + 2] = 1.2;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_INVERTED], 0);
    GR_CHECK_EQ(r.issue[GR_ISSUE_FACE_SAME_ORIENT], 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_BFACE_FLIPPED], 3);
    GR_CHECK_EQ(r.valid, 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_nodes(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.xyz, 13 * 3, sizeof(double)));
    /* an unused node with its own coordinates: orphan */
    m.xyz[36] = 5;
    m.xyz[37] = 5;
    m.xyz[38] = 5;
    m.nnode = 13;
    expect_only(ctx, &m, GR_ISSUE_ORPHAN_NODE, 1, 0, &r);
    GR_CHECK_EQ(r.listed[0].what, GR_ITEM_NODE);
    GR_CHECK_EQ(r.listed[0].id, 13);
    GR_CHECK_NEAR(r.listed[0].xyz[0], 5, 0);
    /* a copy of node 3 (unused itself): duplicate and orphan */
    memcpy(m.xyz + 36, m.xyz + 9, 3 * sizeof(double));
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_DUP_NODE], 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_ORPHAN_NODE], 1);
    GR_CHECK_EQ(total_issues(&r), 2);
    GR_CHECK_EQ(r.nlisted, 2);
    GR_CHECK_EQ(r.listed[0].issue, GR_ISSUE_DUP_NODE);
    GR_CHECK_EQ(r.listed[0].id, 13);
    /* the hex and its faces use the copy instead: node 3 is the orphan,
     * the copy the duplicate */
    {
        int32_t i;
        m.hex[3] = 12;
        for (i = 0; i < 4 * m.nquad; i++)
            if (m.quad[i] == 3)
                m.quad[i] = 12;
    }
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_DUP_NODE], 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_ORPHAN_NODE], 1);
    GR_CHECK_EQ(total_issues(&r), 2);
    GR_CHECK_EQ(r.listed[1].issue, GR_ISSUE_ORPHAN_NODE);
    GR_CHECK_EQ(r.listed[1].id, 4);
    /* -0.0 and 0.0 are different bits: not a duplicate */
    m.xyz[36] = -0.0;
    expect_only(ctx, &m, GR_ISSUE_ORPHAN_NODE, 1, 0, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_zones(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    m.zone[0].type = GR_BC_NONE;
    expect_only(ctx, &m, GR_ISSUE_ZONE_UNTYPED, 1, 1, &r);
    GR_CHECK_EQ(r.listed[0].what, GR_ITEM_ZONE);
    GR_CHECK_EQ(r.listed[0].id, 1);
    GR_CHECK_EQ(r.fatal[GR_ISSUE_ZONE_UNTYPED], 0);
    /* no wall zone left: the prism stacks are guessed */
    GR_CHECK_EQ(r.wall_guessed, 1);
    GR_CHECK_EQ(r.nstack, 2);
    /* a tag without a zone entry */
    m.zone[0].type = GR_BC_WALL;
    m.tri_zone[4] = 9;
    expect_only(ctx, &m, GR_ISSUE_ZONE_UNTYPED, 1, 1, &r);
    GR_CHECK_EQ(r.listed[0].id, 9);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_bface_orphan_dup_interior(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    int32_t n;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    n = m.ntri;
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.tri, 3 * ((size_t)n + 1), sizeof(int32_t)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.tri_zone, (size_t)n + 1, sizeof(int32_t)));
    m.tri_zone[n] = 1;
    m.ntri = n + 1;
    /* a triangle on no element */
    m.tri[3 * n] = 0;
    m.tri[3 * n + 1] = 1;
    m.tri[3 * n + 2] = 8;
    expect_only(ctx, &m, GR_ISSUE_BFACE_ORPHAN, 1, 0, &r);
    GR_CHECK_EQ(r.listed[0].id, n + 1);
    /* a copy of boundary triangle 1 */
    memcpy(m.tri + 3 * n, m.tri, 3 * sizeof(int32_t));
    expect_only(ctx, &m, GR_ISSUE_BFACE_DUP, 1, 0, &r);
    /* the pyramid-tet face as a boundary face: inside the volume */
    m.tri[3 * n] = 7;
    m.tri[3 * n + 1] = 4;
    m.tri[3 * n + 2] = 8;
    expect_only(ctx, &m, GR_ISSUE_BFACE_INTERIOR, 1, 1, &r);
    /* fine in an inner zone */
    GR_CHECK_OK(ctx, gr_mesh_add_zone(ctx, &m, 2, GR_BC_INNER_TET, "inner"));
    m.tri_zone[n] = 2;
    expect_only(ctx, &m, -1, 0, 1, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Prism column over a wall triangle: heights 0.1, 0.12, 0.144, then a
 * tetrahedron on top; the stack walk finds 3 layers and growth 1.2. */
static void test_prism_stack(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    const double h[4] = {0, 0.1, 0.22, 0.364};
    int l, i;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    m.nnode = 13;
    m.xyz = (double *)gr_alloc(ctx, 3 * 13, sizeof(double));
    for (l = 0; l < 4; l++) {
        const double tx[3][2] = {{0, 0}, {1, 0}, {0.5, 0.8}};
        for (i = 0; i < 3; i++) {
            m.xyz[3 * (3 * l + i)] = tx[i][0];
            m.xyz[3 * (3 * l + i) + 1] = tx[i][1];
            m.xyz[3 * (3 * l + i) + 2] = h[l];
        }
    }
    m.xyz[36] = 0.5;
    m.xyz[37] = 0.3;
    m.xyz[38] = 1.0;
    m.npri = 3;
    m.pri = (int32_t *)gr_alloc(ctx, 18, sizeof(int32_t));
    for (l = 0; l < 3; l++) {
        /* alternate which triangle is "bottom" to exercise the side walk */
        int32_t *p = m.pri + 6 * l, b = 3 * l, t = 3 * l + 3;
        if (l == 1) {
            p[0] = t;
            p[1] = t + 2;
            p[2] = t + 1;
            p[3] = b;
            p[4] = b + 2;
            p[5] = b + 1;
        } else {
            for (i = 0; i < 3; i++) {
                p[i] = b + i;
                p[3 + i] = t + i;
            }
        }
    }
    m.ntet = 1;
    m.tet = (int32_t *)gr_alloc(ctx, 4, sizeof(int32_t));
    m.tet[0] = 9;
    m.tet[1] = 10;
    m.tet[2] = 11;
    m.tet[3] = 12;
    GR_CHECK_EQ(gr_elem_positive(GR_PRI, m.xyz, m.pri + 6), 1);
    add_boundary(ctx, &m, 3, GR_BC_ADJACENT);
    /* the bottom triangle (nodes 0 1 2) is the wall */
    GR_CHECK_OK(ctx, gr_mesh_add_zone(ctx, &m, 1, GR_BC_WALL, "wall"));
    for (i = 0; i < m.ntri; i++) {
        const int32_t *t = m.tri + 3 * i;
        if (t[0] < 3 && t[1] < 3 && t[2] < 3)
            m.tri_zone[i] = 1;
    }
    expect_only(ctx, &m, -1, 0, 1, &r);
    GR_CHECK_EQ(r.wall_guessed, 0);
    GR_CHECK_EQ(r.nstack, 1);
    GR_CHECK_EQ(r.layers_min, 3);
    GR_CHECK_EQ(r.layers_max, 3);
    GR_CHECK_NEAR(r.first_height_min, 0.1, 1e-12);
    GR_CHECK_NEAR(r.first_height_max, 0.1, 1e-12);
    GR_CHECK_NEAR(r.growth_min, 1.2, 1e-9);
    GR_CHECK_NEAR(r.growth_max, 1.2, 1e-9);
    GR_CHECK_NEAR(r.growth_mean, 1.2, 1e-9);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_box_valid(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_box_tets(ctx, &m, 5);
    expect_only(ctx, &m, -1, 0, 1, &r);
    GR_CHECK_EQ(r.nface_boundary, 12 * 25);
    GR_CHECK_EQ(r.nface_interior, (4 * 750 - 300) / 2);
    GR_CHECK_NEAR(r.all.vol_sum, 125.0, 1e-10);
    GR_CHECK_NEAR(r.all.dihedral_min, 45.0, 1e-9);
    GR_CHECK_NEAR(r.all.dihedral_max, 90.0, 1e-9);
    GR_CHECK_EQ(r.nstack, 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Random defects on a box: one and two threads agree exactly on counts,
 * the list and the extremes. */
static void test_threads_agree(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r1, r2;
    gr_check_opts o;
    int i, k;
    gr_ctx_create(&ctx);
    build_box_tets(ctx, &m, 8);
    srand(9);
    for (k = 0; k < 40; k++) {
        int32_t t = rand() % m.ntet, s = m.tet[4 * t];
        m.tet[4 * t] = m.tet[4 * t + 1];
        m.tet[4 * t + 1] = s;
    }
    for (k = 0; k < 5; k++)
        m.tri[3 * (rand() % m.ntri)] = m.tri[3 * (rand() % m.ntri) + 1];
    memset(&o, 0, sizeof o);
    o.nthread = 1;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &o, &r1));
    o.nthread = 2;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &o, &r2));
    GR_CHECK(r1.issue[GR_ISSUE_INVERTED] > 30);
    for (i = 0; i < GR_ISSUE_COUNT; i++)
        GR_CHECK_EQ(r1.issue[i], r2.issue[i]);
    GR_CHECK_EQ(r1.nlisted, GR_REPORT_LIST_MAX);
    GR_CHECK_EQ(r1.nlisted, r2.nlisted);
    for (i = 0; i < r1.nlisted; i++) {
        GR_CHECK_EQ(r1.listed[i].issue, r2.listed[i].issue);
        GR_CHECK_EQ(r1.listed[i].id, r2.listed[i].id);
    }
    /* fatal issues first, each issue's ids ascending */
    for (i = 1; i < r1.nlisted; i++) {
        const gr_check_item *a = &r1.listed[i - 1], *b = &r1.listed[i];
        GR_CHECK(r1.fatal[a->issue] >= r1.fatal[b->issue]);
        if (a->issue == b->issue && a->what == b->what)
            GR_CHECK(a->id < b->id);
    }
    GR_CHECK_EQ(r1.all.vol_min, r2.all.vol_min);
    GR_CHECK_EQ(r1.all.quality_min, r2.all.quality_min);
    GR_CHECK_EQ(r1.all.dihedral_max, r2.all.dihedral_max);
    GR_CHECK_NEAR(r1.all.vol_sum, r2.all.vol_sum, 1e-9);
    GR_CHECK(total_issues(&r1) > 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* The angle counts and the worst list against a direct count: a box whose
 * interior nodes are moved so that some tetrahedra get bad angles.  One and
 * two threads agree. */
static void test_angle_counts(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r[2];
    gr_check_opts o;
    int64_t nlow = 0, nout = 0;
    double bad[GR_REPORT_LIST_MAX], prev = -1;
    int32_t i, k;
    int th;
    gr_ctx_create(&ctx);
    build_box_tets(ctx, &m, 6);
    srand(5);
    for (i = 0; i < m.nnode; i++) {
        double *x = m.xyz + 3 * (size_t)i;
        if (x[0] > 0 && x[0] < 6 && x[1] > 0 && x[1] < 6 && x[2] > 0 && x[2] < 6)
            for (k = 0; k < 3; k++)
                x[k] += 0.8 * ((double)rand() / RAND_MAX - 0.5);
    }
    for (k = 0; k < GR_REPORT_LIST_MAX; k++)
        bad[k] = HUGE_VAL;
    for (i = 0; i < m.ntet; i++) {
        gr_elem_meas em;
        double b;
        gr_elem_measure_all(GR_TET, m.xyz, m.tet + 4 * (size_t)i, &em);
        nlow += em.dih_min < 5.0;
        nout += em.dih_min < 10.0 || em.dih_max > 160.0;
        b = fmin(em.dih_min, 180.0 - em.dih_max);
        for (k = GR_REPORT_LIST_MAX - 1; k >= 0 && b < bad[k]; k--)
            if (k + 1 < GR_REPORT_LIST_MAX)
                bad[k + 1] = bad[k];
        if (k + 1 < GR_REPORT_LIST_MAX)
            bad[k + 1] = b;
    }
    GR_CHECK(nout > 0);
    memset(&o, 0, sizeof o);
    for (th = 0; th < 2; th++) {
        o.nthread = th + 1;
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &o, &r[th]));
        GR_CHECK_EQ(r[th].kind[GR_TET].nlow, nlow);
        GR_CHECK_EQ(r[th].kind[GR_TET].nout, nout);
        GR_CHECK_EQ(r[th].all.nout, nout);
        GR_CHECK_EQ(r[th].nworst, GR_REPORT_LIST_MAX);
    }
    for (k = 0; k < r[0].nworst; k++) {
        const gr_check_worst *w = &r[0].worst[k];
        double b = fmin(w->angle_min, 180.0 - w->angle_max);
        GR_CHECK_EQ(w->what, GR_ITEM_ELEM);
        GR_CHECK_EQ(w->kind, GR_TET);
        GR_CHECK_EQ(b, bad[k]);
        GR_CHECK(b >= prev);
        GR_CHECK_EQ(w->id, r[1].worst[k].id);
        GR_CHECK(w->id >= 1 && w->id <= m.ntet);
        prev = b;
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Closed tetrahedron surface, outward. */
static void build_tet_surface(gr_ctx *ctx, gr_mesh *m)
{
    static const double xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const int32_t tri[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    static const int32_t zone[4] = {1, 1, 1, 1};
    gr_mesh_init(m);
    m->nnode = 4;
    m->xyz = (double *)tc_dup(ctx, xyz, 12, sizeof(double));
    m->ntri = 4;
    m->tri = (int32_t *)tc_dup(ctx, tri, 12, sizeof(int32_t));
    m->tri_zone = (int32_t *)tc_dup(ctx, zone, 4, sizeof(int32_t));
    gr_mesh_add_zone(ctx, m, 1, GR_BC_WALL, "body");
}

static void test_surface(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    int32_t s;
    gr_ctx_create(&ctx);
    build_tet_surface(ctx, &m);
    expect_only(ctx, &m, -1, 0, 1, &r);
    GR_CHECK_EQ(r.surface, 1);
    GR_CHECK_EQ(r.nedge, 6);
    GR_CHECK_EQ(r.all.n, 4);
    GR_CHECK_NEAR(r.all.vol_max, sqrt(3.0) / 2, 1e-15);
    GR_CHECK_NEAR(r.all.vol_min, 0.5, 1e-15);
    GR_CHECK_NEAR(r.all.dihedral_max, 90, 1e-9);
    GR_CHECK_NEAR(r.all.quality_min, 4 * sqrt(3.0) * 0.5 / 4, 1e-12);
    /* flip one triangle: its three edges run the same way as a neighbour's */
    s = m.tri[1];
    m.tri[1] = m.tri[2];
    m.tri[2] = s;
    expect_only(ctx, &m, GR_ISSUE_SURF_ORIENT, 3, 0, &r);
    m.tri[2] = m.tri[1];
    m.tri[1] = s;
    /* drop one: three open edges */
    m.ntri = 3;
    expect_only(ctx, &m, GR_ISSUE_SURF_OPEN_EDGE, 3, 0, &r);
    {
        gr_check_opts o;
        memset(&o, 0, sizeof o);
        o.allow_open = 1; /* a half model */
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &o, &r));
        GR_CHECK_EQ(r.valid, 1);
        GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_OPEN_EDGE], 3);
    }
    m.ntri = 4;
    /* a node on the segment between two others: degenerate triangle,
     * decided exactly */
    {
        gr_mesh d;
        static const double xyz[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.25, 0.75, 0};
        static const int32_t tri[9] = {0, 1, 3, 1, 4, 2, 0, 2, 4};
        static const int32_t zone[3] = {1, 1, 1};
        gr_mesh_init(&d);
        d.nnode = 5;
        d.xyz = (double *)tc_dup(ctx, xyz, 15, sizeof(double));
        d.ntri = 3;
        d.tri = (int32_t *)tc_dup(ctx, tri, 9, sizeof(int32_t));
        d.tri_zone = (int32_t *)tc_dup(ctx, zone, 3, sizeof(int32_t));
        gr_mesh_add_zone(ctx, &d, 1, GR_BC_WALL, "body");
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &d, NULL, &r));
        GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_DEGENERATE], 1);
        {
            int i, found = 0;
            for (i = 0; i < r.nlisted; i++)
                if (r.listed[i].issue == GR_ISSUE_SURF_DEGENERATE) {
                    found = 1;
                    GR_CHECK_EQ(r.listed[i].id, 2);
                    GR_CHECK_EQ(r.listed[i].what, GR_ITEM_TRI);
                }
            GR_CHECK(found);
        }
        /* move it off the line by one ulp: not degenerate any more */
        d.xyz[13] = nextafter(0.75, 1.0);
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &d, NULL, &r));
        GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_DEGENERATE], 0);
        gr_mesh_free(ctx, &d);
    }
    /* a fifth triangle on edge 0-1: three faces there */
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.tri, 15, sizeof(int32_t)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.tri_zone, 5, sizeof(int32_t)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m.xyz, 15, sizeof(double)));
    m.xyz[12] = 0.5;
    m.xyz[13] = -1;
    m.xyz[14] = 0;
    m.nnode = 5;
    m.tri[12] = 0;
    m.tri[13] = 1;
    m.tri[14] = 4;
    m.tri_zone[4] = 1;
    m.ntri = 5;
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_MULTI_EDGE], 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_OPEN_EDGE], 2);
    GR_CHECK_EQ(r.valid, 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* High-valence nodes (buckets past the insertion-sort size): a ring of
 * tetrahedra around one axis edge, and a bipyramid surface. */
/* Two tetrahedron surfaces, the second's corners at b[0..11] (its first
 * corner the first's node 0 when shared).  Both oriented outward. */
static void build_two_tets(gr_ctx *ctx, gr_mesh *m, const double b[12], int shared)
{
    static const int32_t tri[12] = {0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2};
    int32_t i, nb = shared ? 3 : 4, off = shared ? 3 : 4;
    build_tet_surface(ctx, m);
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m->xyz, (size_t)(12 + 3 * nb), sizeof(double)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m->tri, 24, sizeof(int32_t)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m->tri_zone, 8, sizeof(int32_t)));
    memcpy(m->xyz + 12, b + 3 * (4 - nb), (size_t)(3 * nb) * sizeof(double));
    for (i = 0; i < 12; i++)
        m->tri[12 + i] = shared && tri[i] == 0 ? 0 : tri[i] + off;
    for (i = 4; i < 8; i++)
        m->tri_zone[i] = 1;
    m->nnode = 4 + nb;
    m->ntri = 8;
}

/* Crossing triangles: within one part (joined through a shared node) an
 * error, between two separate parts (interpenetrating solids) a warning;
 * touching at a node only is neither. */
static void test_surface_crossings(void)
{
    static const double apart[12] = {2, 0, 0, 3, 0, 0, 2, 1, 0, 2, 0, 1};
    static const double through[12] = {0.2, 0.2, 0.2, 1.2, 0.2, 0.2, 0.2, 1.2, 0.2,
                                       0.2, 0.2, 1.2};
    static const double fan[12] = {0, 0, 0, 0.8, 0.3, 0.3, 0.3, 0.8, 0.3, 0.3, 0.3, 0.8};
    static const double outside[12] = {0, 0, 0, -1, 0, 0, 0, -1, 0, 0, 0, -1};
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_two_tets(ctx, &m, apart, 0);
    expect_only(ctx, &m, -1, 0, 1, &r);
    gr_mesh_free(ctx, &m);
    build_two_tets(ctx, &m, through, 0);
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.valid, 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_CROSSING], 0);
    GR_CHECK(r.issue[GR_ISSUE_SURF_OVERLAP] > 0);
    GR_CHECK_EQ(r.fatal[GR_ISSUE_SURF_OVERLAP], 0);
    gr_mesh_free(ctx, &m);
    build_two_tets(ctx, &m, fan, 1);
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.valid, 0);
    GR_CHECK(r.issue[GR_ISSUE_SURF_CROSSING] > 0);
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_OVERLAP], 0);
    GR_CHECK(r.nlisted > 0 && r.listed[0].issue == GR_ISSUE_SURF_CROSSING);
    gr_mesh_free(ctx, &m);
    /* the same node shared by a tetrahedron on the other side: a surface
     * pinched at one node, which crosses nothing */
    build_two_tets(ctx, &m, outside, 1);
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_CROSSING], 0);
    GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_OVERLAP], 0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* A latitude-longitude sphere of radius r about c into m (its nodes and
 * triangles appended, outward), nu x nv cells. */
static void add_uv_sphere(gr_ctx *ctx, gr_mesh *m, const double *c, double r, int nu, int nv)
{
    int32_t base = m->nnode, i, j, nn = 2 + nu * (nv - 1), nt = 2 * nu * (nv - 1), t;
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m->xyz, 3 * (size_t)(base + nn), sizeof(double)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m->tri, 3 * (size_t)(m->ntri + nt), sizeof(int32_t)));
    GR_CHECK_OK(ctx, gr_realloc(ctx, (void **)&m->tri_zone, (size_t)(m->ntri + nt), sizeof(int32_t)));
    for (j = 0; j < 2; j++) {
        double *x = m->xyz + 3 * (size_t)(base + j);
        x[0] = c[0];
        x[1] = c[1];
        x[2] = c[2] + (j ? -r : r);
    }
    for (j = 1; j < nv; j++)
        for (i = 0; i < nu; i++) {
            double th = 3.141592653589793 * j / nv, ph = 2 * 3.141592653589793 * i / nu;
            double *x = m->xyz + 3 * (size_t)(base + 2 + (j - 1) * nu + i);
            x[0] = c[0] + r * sin(th) * cos(ph);
            x[1] = c[1] + r * sin(th) * sin(ph);
            x[2] = c[2] + r * cos(th);
        }
    t = m->ntri;
#define UV(j, i) (base + 2 + ((j) - 1) * nu + ((i) % nu))
    for (i = 0; i < nu; i++) {
        int32_t *a = m->tri + 3 * (size_t)t++, *b = m->tri + 3 * (size_t)t++;
        a[0] = base;
        a[1] = UV(1, i);
        a[2] = UV(1, i + 1);
        b[0] = base + 1;
        b[1] = UV(nv - 1, i + 1);
        b[2] = UV(nv - 1, i);
        for (j = 1; j + 1 < nv; j++) {
            int32_t *p = m->tri + 3 * (size_t)t++, *q = m->tri + 3 * (size_t)t++;
            p[0] = UV(j, i);
            p[1] = UV(j + 1, i);
            p[2] = UV(j + 1, i + 1);
            q[0] = UV(j, i);
            q[1] = UV(j + 1, i + 1);
            q[2] = UV(j, i + 1);
        }
    }
#undef UV
    for (i = m->ntri; i < t; i++)
        m->tri_zone[i] = 1;
    m->nnode = base + nn;
    m->ntri = t;
}

/* Many crossings: two overlapping spheres (another part: overlaps) and a
 * node of the first pushed through its far side (its own part:
 * crossings).  gr_mesh_check's grid search counts every pair the octree
 * scan of gr_surface_intersections finds, on one and two threads. */
static void test_surface_crossings_many(void)
{
    static const double c0[3] = {0, 0, 0}, c1[3] = {0.9, 0.13, 0.07};
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_check_opts o;
    int64_t n;
    int32_t fa, fb;
    int th;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    add_uv_sphere(ctx, &m, c0, 1.0, 40, 21);
    add_uv_sphere(ctx, &m, c1, 0.7, 33, 17);
    gr_mesh_add_zone(ctx, &m, 1, GR_BC_WALL, "body");
    m.xyz[3 * 50 + 0] *= -1.6;
    m.xyz[3 * 50 + 1] *= -1.6;
    GR_CHECK_OK(ctx, gr_surface_intersections(ctx, &m, &n, &fa, &fb));
    GR_CHECK(n > 100);
    for (th = 1; th <= 2; th++) {
        memset(&o, 0, sizeof o);
        o.nthread = th;
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, &o, &r));
        GR_CHECK(r.issue[GR_ISSUE_SURF_CROSSING] > 0);
        GR_CHECK(r.issue[GR_ISSUE_SURF_OVERLAP] > 0);
        GR_CHECK_EQ(r.issue[GR_ISSUE_SURF_CROSSING] + r.issue[GR_ISSUE_SURF_OVERLAP], n);
        GR_CHECK_EQ(r.valid, 0);
    }
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_high_valence(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    const int n = 60;
    int i;
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    m.nnode = n + 2;
    m.xyz = (double *)gr_alloc(ctx, 3 * (size_t)m.nnode, sizeof(double));
    m.xyz[0] = 0;
    m.xyz[1] = 0;
    m.xyz[2] = -1;
    m.xyz[3] = 0;
    m.xyz[4] = 0;
    m.xyz[5] = 1;
    for (i = 0; i < n; i++) {
        m.xyz[3 * (2 + i)] = cos(2 * 3.141592653589793 * i / n);
        m.xyz[3 * (2 + i) + 1] = sin(2 * 3.141592653589793 * i / n);
        m.xyz[3 * (2 + i) + 2] = 0;
    }
    m.ntet = n;
    m.tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)n, sizeof(int32_t));
    for (i = 0; i < n; i++) {
        int32_t *t = m.tet + 4 * i;
        t[0] = 0;
        t[1] = 1;
        t[2] = 2 + i;
        t[3] = 2 + (i + 1) % n;
        if (gr_elem_volume(GR_TET, m.xyz, t) < 0) {
            t[2] = 2 + (i + 1) % n;
            t[3] = 2 + i;
        }
    }
    add_boundary(ctx, &m, 1, GR_BC_WALL);
    GR_CHECK_EQ(m.ntri, 2 * n);
    expect_only(ctx, &m, -1, 0, 1, &r);
    GR_CHECK_EQ(r.nface_interior, n);
    GR_CHECK_EQ(r.nface_boundary, 2 * n);
    {
        int32_t t = m.tet[4 * 7 + 2];
        m.tet[4 * 7 + 2] = m.tet[4 * 7 + 3];
        m.tet[4 * 7 + 3] = t;
    }
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.issue[GR_ISSUE_INVERTED], 1);
    GR_CHECK_EQ(r.issue[GR_ISSUE_FACE_SAME_ORIENT], 2);
    GR_CHECK_EQ(r.issue[GR_ISSUE_BFACE_FLIPPED], 2);
    GR_CHECK_EQ(r.listed[0].id, 8);
    /* the boundary alone is a bipyramid surface: poles of valence n */
    gr_free(ctx, m.tet);
    m.tet = NULL;
    m.ntet = 0;
    expect_only(ctx, &m, -1, 0, 1, &r);
    GR_CHECK_EQ(r.surface, 1);
    GR_CHECK_EQ(r.nedge, 3 * n);
    {
        int32_t t = m.tri[3 * 5 + 1];
        m.tri[3 * 5 + 1] = m.tri[3 * 5 + 2];
        m.tri[3 * 5 + 2] = t;
    }
    expect_only(ctx, &m, GR_ISSUE_SURF_ORIENT, 3, 0, &r);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_bad_input(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    gr_check_report r;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    m.tet[2] = 99;
    GR_CHECK_EQ(gr_mesh_check(ctx, &m, NULL, &r), GR_ERANGE);
    GR_CHECK(strlen(gr_ctx_message(ctx)) > 0);
    GR_CHECK_EQ(gr_mesh_check(ctx, NULL, NULL, &r), GR_EINVAL);
    gr_mesh_free(ctx, &m);
    /* empty mesh: nothing wrong */
    gr_mesh_init(&m);
    GR_CHECK_OK(ctx, gr_mesh_check(ctx, &m, NULL, &r));
    GR_CHECK_EQ(r.valid, 1);
    gr_ctx_destroy(ctx);
}

static long tc_fail_at, tc_calls;
static void *tc_failing_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++tc_calls == tc_fail_at)
        return NULL;
    return realloc(ptr, size);
}

static void test_alloc_failures(void)
{
    gr_ctx *ctx, *mk;
    gr_mesh m, s;
    gr_check_report r, ref;
    long k, n;
    int which;
    gr_ctx_create(&mk);
    build_mixed(mk, &m);
    build_tet_surface(mk, &s);
    for (which = 0; which < 2; which++) {
        const gr_mesh *mm = which ? &s : &m;
        tc_fail_at = -1;
        tc_calls = 0;
        gr_ctx_create_with(&ctx, tc_failing_realloc, NULL);
        GR_CHECK_OK(ctx, gr_mesh_check(ctx, mm, NULL, &ref));
        gr_ctx_destroy(ctx);
        n = tc_calls;
        GR_CHECK(n > 3);
        for (k = 2; k <= n; k++) {
            int rc;
            tc_fail_at = k;
            tc_calls = 0;
            gr_ctx_create_with(&ctx, tc_failing_realloc, NULL);
            rc = gr_mesh_check(ctx, mm, NULL, &r);
            /* or an allocation the code does without (the octree's
             * shrinking realloc of its nodes), with the same verdict */
            GR_CHECK(rc == GR_ENOMEM || (rc == GR_OK && r.valid == ref.valid &&
                                         total_issues(&r) == total_issues(&ref)));
            gr_ctx_destroy(ctx);
        }
    }
    gr_mesh_free(mk, &m);
    gr_mesh_free(mk, &s);
    gr_ctx_destroy(mk);
}

static void test_issue_names(void)
{
    int i, j;
    for (i = 0; i < GR_ISSUE_COUNT; i++) {
        GR_CHECK(strcmp(gr_check_issue_name(i), "unknown") != 0);
        for (j = 0; j < i; j++)
            GR_CHECK(strcmp(gr_check_issue_name(i), gr_check_issue_name(j)) != 0);
    }
    GR_CHECK_STR(gr_check_issue_name(GR_ISSUE_COUNT), "unknown");
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_ZONE_UNTYPED, 0), 0);
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_OPEN_FACE, 0), 1);
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_OPEN_FACE, 1), 0);
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_SURF_OPEN_EDGE, 1), 0);
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_SURF_ORIENT, 1), 1);
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_SURF_CROSSING, 1), 1);
    GR_CHECK_EQ(gr_check_issue_fatal(GR_ISSUE_SURF_OVERLAP, 0), 0);
}

int main(void)
{
    GR_RUN(test_issue_names);
    GR_RUN(test_valid_mixed);
    GR_RUN(test_inverted);
    GR_RUN(test_flipped_bface);
    GR_RUN(test_open_boundary);
    GR_RUN(test_face_three_elements);
    GR_RUN(test_same_orientation);
    GR_RUN(test_nodes);
    GR_RUN(test_zones);
    GR_RUN(test_bface_orphan_dup_interior);
    GR_RUN(test_prism_stack);
    GR_RUN(test_box_valid);
    GR_RUN(test_threads_agree);
    GR_RUN(test_angle_counts);
    GR_RUN(test_surface);
    GR_RUN(test_surface_crossings);
    GR_RUN(test_surface_crossings_many);
    GR_RUN(test_high_valence);
    GR_RUN(test_bad_input);
    GR_RUN(test_alloc_failures);
    return gr_test_end("test_check");
}
