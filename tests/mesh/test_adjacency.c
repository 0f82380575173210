/* test_adjacency.c - face matching, neighbours across faces, node to
 * elements and boundary extraction against brute force on structured and
 * hand-made hybrid meshes, under node renumbering. */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "box_tets.h"
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/adjacency.h"
#include "mesh/mesh.h"

static void *adj_dup(gr_ctx *ctx, const void *src, size_t n, size_t esz)
{
    void *p = gr_alloc(ctx, n ? n : 1, esz);
    if (p && n)
        memcpy(p, src, n * esz);
    return p;
}

static void build_box_tets(gr_ctx *ctx, gr_mesh *m, int n)
{
    tb_box_tets(ctx, m, n);
}

/* The hand-made hybrid: a unit hex, a pyramid on its top, a prism on its
 * x = 1 side, a tetrahedron on one side of the pyramid. */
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
    m->xyz = (double *)adj_dup(ctx, xyz, 36, sizeof(double));
    m->nhex = 1;
    m->hex = (int32_t *)adj_dup(ctx, hex, 8, sizeof(int32_t));
    m->npyr = 1;
    m->pyr = (int32_t *)adj_dup(ctx, pyr, 5, sizeof(int32_t));
    m->npri = 1;
    m->pri = (int32_t *)adj_dup(ctx, pri, 6, sizeof(int32_t));
    m->ntet = 1;
    m->tet = (int32_t *)adj_dup(ctx, tet, 4, sizeof(int32_t));
}

static void test_cycle_cmp(void)
{
    const int32_t a[4] = {5, 8, 2, 9}, same[4] = {2, 9, 5, 8}, rev[4] = {9, 2, 8, 5},
                  bow[4] = {5, 2, 8, 9}, t[3] = {1, 2, 3}, tr[3] = {3, 1, 2}, tf[3] = {2, 1, 3};
    GR_CHECK_EQ(gr_face_cycle_cmp(4, a, same), 1);
    GR_CHECK_EQ(gr_face_cycle_cmp(4, a, rev), -1);
    GR_CHECK_EQ(gr_face_cycle_cmp(4, a, bow), 0);
    GR_CHECK_EQ(gr_face_cycle_cmp(3, t, tr), 1);
    GR_CHECK_EQ(gr_face_cycle_cmp(3, t, tf), -1);
}

static int elem_has_node(const gr_mesh *m, int32_t id, int32_t v)
{
    int kind, i;
    int32_t local;
    const int32_t *c;
    gr_mesh_elem_split(m, id, &kind, &local);
    c = gr_mesh_conn(m, kind) + (size_t)local * gr_kind_nodes(kind);
    for (i = 0; i < gr_kind_nodes(kind); i++)
        if (c[i] == v)
            return 1;
    return 0;
}

/* node-to-element lists against a brute-force scan */
static void check_node_elems(gr_ctx *ctx, const gr_mesh *m)
{
    int64_t *start;
    int32_t *elems, v;
    int64_t e, ne = gr_mesh_nelem(m), i;
    GR_CHECK_OK(ctx, gr_adj_node_elems(ctx, m, &start, &elems));
    if (!start)
        return;
    for (v = 0; v < m->nnode; v++) {
        int64_t cnt = 0;
        for (e = 0; e < ne; e++)
            if (elem_has_node(m, (int32_t)e, v)) {
                GR_CHECK(start[v] + cnt < start[v + 1]);
                if (start[v] + cnt < start[v + 1])
                    GR_CHECK_EQ(elems[start[v] + cnt], e);
                cnt++;
            }
        GR_CHECK_EQ(start[v + 1] - start[v], cnt);
    }
    for (i = 0; i < start[m->nnode]; i++)
        GR_CHECK(elems[i] >= 0 && elems[i] < ne);
    gr_free(ctx, start);
    gr_free(ctx, elems);
}

/* neighbours are symmetric and share exactly the face's nodes; the number
 * of boundary faces is as expected; boundary faces point into their
 * element. */
static void check_faces(gr_ctx *ctx, const gr_mesh *m, int64_t nbnd_expect)
{
    int32_t *nbr;
    int64_t code = 0, nb = 0;
    int k, f, i;
    int32_t e, gid = 0;
    gr_bfaces b;
    GR_CHECK_OK(ctx, gr_adj_face_neighbors(ctx, m, &nbr));
    if (!nbr)
        return;
    for (k = GR_TET; k <= GR_HEX; k++)
        for (e = 0; e < gr_mesh_count(m, k); e++, gid++)
            for (f = 0; f < gr_elem_nface_tab[k]; f++, code++) {
                int32_t o = nbr[code];
                GR_CHECK_EQ(gr_adj_face_code(m, k, e, f), code);
                GR_CHECK(o >= -1);
                if (o == -1) {
                    nb++;
                } else {
                    /* the neighbour has all the face's nodes, and some face of
                     * it points back at us */
                    const int8_t *fc = gr_elem_face_tab[k][f];
                    const int32_t *c = gr_mesh_conn(m, k) + (size_t)e * gr_kind_nodes(k);
                    int ok = 1, back = 0, ok2, k2, f2;
                    int32_t l2;
                    for (i = 0; i < fc[0]; i++)
                        ok &= elem_has_node(m, o, c[fc[1 + i]]);
                    GR_CHECK(ok);
                    gr_mesh_elem_split(m, o, &k2, &l2);
                    for (f2 = 0; f2 < gr_elem_nface_tab[k2]; f2++)
                        if (nbr[gr_adj_face_code(m, k2, l2, f2)] == gid)
                            back++;
                    ok2 = back == 1;
                    GR_CHECK(ok2);
                }
            }
    GR_CHECK_EQ(nb, nbnd_expect);
    gr_free(ctx, nbr);
    GR_CHECK_OK(ctx, gr_adj_boundary(ctx, m, &b));
    GR_CHECK_EQ(b.ntri + b.nquad, nbnd_expect);
    for (i = 0; i < b.ntri; i++) {
        int kind, j, n;
        int32_t local;
        const int32_t *c, *t = b.tri + 3 * (size_t)i;
        gr_mesh_elem_split(m, b.tri_elem[i], &kind, &local);
        c = gr_mesh_conn(m, kind) + (size_t)local * gr_kind_nodes(kind);
        n = gr_kind_nodes(kind);
        /* every element node off the face lies on the normal's side:
         * Shewchuk's orient3d < 0 */
        for (j = 0; j < n; j++)
            if (c[j] != t[0] && c[j] != t[1] && c[j] != t[2])
                GR_CHECK(gr_orient3d(m->xyz + 3 * (size_t)t[0], m->xyz + 3 * (size_t)t[1],
                                     m->xyz + 3 * (size_t)t[2], m->xyz + 3 * (size_t)c[j]) < 0);
    }
    for (i = 0; i < b.nquad; i++) {
        int kind, j, n;
        int32_t local;
        const int32_t *c, *q = b.quad + 4 * (size_t)i;
        gr_mesh_elem_split(m, b.quad_elem[i], &kind, &local);
        c = gr_mesh_conn(m, kind) + (size_t)local * gr_kind_nodes(kind);
        n = gr_kind_nodes(kind);
        for (j = 0; j < n; j++)
            if (c[j] != q[0] && c[j] != q[1] && c[j] != q[2] && c[j] != q[3])
                GR_CHECK(gr_orient3d(m->xyz + 3 * (size_t)q[0], m->xyz + 3 * (size_t)q[1],
                                     m->xyz + 3 * (size_t)q[2], m->xyz + 3 * (size_t)c[j]) < 0);
    }
    gr_bfaces_free(ctx, &b);
}

static void test_box(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    int n = 4;
    gr_ctx_create(&ctx);
    build_box_tets(ctx, &m, n);
    check_faces(ctx, &m, 12 * n * n);
    check_node_elems(ctx, &m);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_mixed(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    int32_t *nbr;
    gr_bfaces b;
    gr_ctx_create(&ctx);
    build_mixed(ctx, &m);
    check_faces(ctx, &m, 3 + 3 + 4 + 4);
    check_node_elems(ctx, &m);
    GR_CHECK_OK(ctx, gr_adj_face_neighbors(ctx, &m, &nbr));
    /* ids: tet 0, pyramid 1, prism 2, hex 3 */
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_HEX, 0, 1)], 1);  /* top: pyramid */
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_HEX, 0, 3)], 2);  /* x = 1: prism */
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_PYR, 0, 0)], 3);  /* base: hex */
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_PYR, 0, 1)], 0);  /* side: tet */
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_TET, 0, 3)], 1);
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_PRI, 0, 2)], 3);
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_HEX, 0, 0)], -1);
    gr_free(ctx, nbr);
    GR_CHECK_OK(ctx, gr_adj_boundary(ctx, &m, &b));
    GR_CHECK_EQ(b.ntri, 8);
    GR_CHECK_EQ(b.nquad, 6);
    gr_bfaces_free(ctx, &b);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* A face on three elements is marked -2 on each. */
static void test_nonmanifold(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    int32_t *nbr;
    static const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0.2, 0.2, 2};
    static const int32_t tet[] = {0, 1, 2, 3, 0, 2, 1, 4, 0, 1, 2, 5};
    gr_ctx_create(&ctx);
    gr_mesh_init(&m);
    m.nnode = 6;
    m.xyz = (double *)adj_dup(ctx, xyz, 18, sizeof(double));
    m.ntet = 3;
    m.tet = (int32_t *)adj_dup(ctx, tet, 12, sizeof(int32_t));
    GR_CHECK_OK(ctx, gr_adj_face_neighbors(ctx, &m, &nbr));
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_TET, 0, 3)], -2);
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_TET, 1, 3)], -2);
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_TET, 2, 3)], -2);
    GR_CHECK_EQ(nbr[gr_adj_face_code(&m, GR_TET, 0, 0)], -1);
    gr_free(ctx, nbr);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Renumbering the nodes at random changes nothing in the topology. */
static void test_renumber(void)
{
    gr_ctx *ctx;
    gr_mesh m, r;
    int32_t *perm, i, *n1, *n2;
    int64_t k, nf;
    gr_ctx_create(&ctx);
    build_box_tets(ctx, &m, 3);
    srand(5);
    perm = (int32_t *)gr_alloc(ctx, (size_t)m.nnode, sizeof *perm);
    for (i = 0; i < m.nnode; i++)
        perm[i] = i;
    for (i = m.nnode - 1; i > 0; i--) {
        int32_t j = rand() % (i + 1), s = perm[i];
        perm[i] = perm[j];
        perm[j] = s;
    }
    GR_CHECK_OK(ctx, gr_mesh_copy(ctx, &r, &m));
    for (i = 0; i < m.nnode; i++)
        memcpy(r.xyz + 3 * (size_t)perm[i], m.xyz + 3 * (size_t)i, 3 * sizeof(double));
    for (k = 0; k < 4 * (int64_t)m.ntet; k++)
        r.tet[k] = perm[m.tet[k]];
    GR_CHECK_OK(ctx, gr_adj_face_neighbors(ctx, &m, &n1));
    GR_CHECK_OK(ctx, gr_adj_face_neighbors(ctx, &r, &n2));
    nf = 4 * (int64_t)m.ntet;
    for (k = 0; k < nf; k++)
        GR_CHECK_EQ(n1[k], n2[k]);
    gr_free(ctx, n1);
    gr_free(ctx, n2);
    gr_free(ctx, perm);
    gr_mesh_free(ctx, &m);
    gr_mesh_free(ctx, &r);
    gr_ctx_destroy(ctx);
}

/* An allocator that fails the k-th call. */
static long adj_fail_at, adj_calls;
static void *adj_failing_realloc(void *user, void *ptr, size_t size)
{
    (void)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (++adj_calls == adj_fail_at)
        return NULL;
    return realloc(ptr, size);
}

static void test_alloc_failures(void)
{
    gr_ctx *ctx, *mk;
    gr_mesh m;
    long k, n;
    gr_bfaces b;
    gr_ctx_create(&mk);
    build_mixed(mk, &m);
    adj_fail_at = -1;
    adj_calls = 0;
    gr_ctx_create_with(&ctx, adj_failing_realloc, NULL);
    GR_CHECK_OK(ctx, gr_adj_boundary(ctx, &m, &b));
    gr_bfaces_free(ctx, &b);
    gr_ctx_destroy(ctx);
    n = adj_calls;
    GR_CHECK(n > 2);
    for (k = 2; k <= n; k++) { /* call 1 is the context itself */
        int rc;
        adj_fail_at = k;
        adj_calls = 0;
        gr_ctx_create_with(&ctx, adj_failing_realloc, NULL);
        rc = gr_adj_boundary(ctx, &m, &b);
        GR_CHECK(rc == GR_ENOMEM || rc == GR_OK);
        gr_bfaces_free(ctx, &b);
        gr_ctx_destroy(ctx);
    }
    gr_mesh_free(mk, &m);
    gr_ctx_destroy(mk);
}

int main(void)
{
    GR_RUN(test_cycle_cmp);
    GR_RUN(test_box);
    GR_RUN(test_mixed);
    GR_RUN(test_nonmanifold);
    GR_RUN(test_renumber);
    GR_RUN(test_alloc_failures);
    return gr_test_end("test_adjacency");
}
