/* test_tetopt.c - gr_tet_improve on boxes of Kuhn tets with perturbed and
 * nearly flattened interior nodes, and on a sliver between two caps:
 * every tet stays positive, the boundary faces and fixed nodes do not
 * change, the volume is kept, the mesh stays conforming, the worst
 * dihedral angle and the worst quality do not get worse (and get better
 * on the damaged meshes), and the result is deterministic. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "mesh/box_tets.h"
#include "core/ctx.h"

static const int tt_face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

typedef struct tt_key {
    int32_t v[3];
} tt_key;

static int tt_cmp(const void *pa, const void *pb)
{
    const tt_key *a = (const tt_key *)pa, *b = (const tt_key *)pb;
    int i;
    for (i = 0; i < 3; i++)
        if (a->v[i] != b->v[i])
            return a->v[i] < b->v[i] ? -1 : 1;
    return 0;
}

static void tt_sort3(int32_t *k)
{
    int32_t s;
    if (k[0] > k[1]) { s = k[0]; k[0] = k[1]; k[1] = s; }
    if (k[1] > k[2]) { s = k[1]; k[1] = k[2]; k[2] = s; }
    if (k[0] > k[1]) { s = k[0]; k[0] = k[1]; k[1] = s; }
}

/* The faces in one tet only, sorted; *nb their count; *bad counts faces
 * in three or more tets. */
static tt_key *tt_boundary(const int32_t *tet, int32_t ntet, int32_t *nb, int32_t *bad)
{
    tt_key *all = (tt_key *)malloc(4 * (size_t)ntet * sizeof(tt_key) + 1), *out;
    int32_t i, n = 0, j;
    for (i = 0; i < ntet; i++) {
        int f, c;
        for (f = 0; f < 4; f++) {
            for (c = 0; c < 3; c++)
                all[4 * i + f].v[c] = tet[4 * i + tt_face[f][c]];
            tt_sort3(all[4 * i + f].v);
        }
    }
    qsort(all, 4 * (size_t)ntet, sizeof(tt_key), tt_cmp);
    out = (tt_key *)malloc(4 * (size_t)ntet * sizeof(tt_key) + 1);
    *bad = 0;
    for (i = 0; i < 4 * ntet; i = j) {
        for (j = i + 1; j < 4 * ntet && tt_cmp(&all[i], &all[j]) == 0; j++)
            ;
        if (j - i == 1)
            out[n++] = all[i];
        else if (j - i > 2)
            (*bad)++;
    }
    free(all);
    *nb = n;
    return out;
}

typedef struct tt_stats {
    double dmin, dmax, qmin, vol;
    int32_t npos;
} tt_stats;

static void tt_measure(const double *xyz, const int32_t *tet, int32_t ntet, tt_stats *s)
{
    int32_t i;
    s->dmin = 180;
    s->dmax = 0;
    s->qmin = 1;
    s->vol = 0;
    s->npos = 0;
    for (i = 0; i < ntet; i++) {
        double a, b, q = gr_elem_quality(GR_TET, xyz, tet + 4 * i);
        gr_elem_dihedral(GR_TET, xyz, tet + 4 * i, &a, &b);
        s->dmin = a < s->dmin ? a : s->dmin;
        s->dmax = b > s->dmax ? b : s->dmax;
        s->qmin = q < s->qmin ? q : s->qmin;
        s->vol += gr_elem_volume(GR_TET, xyz, tet + 4 * i);
        s->npos += gr_elem_positive(GR_TET, xyz, tet + 4 * i);
    }
}

static uint64_t tt_rng = 88172645463325252ull;
static double tt_rand(void) /* [-1, 1) */
{
    tt_rng ^= tt_rng << 13;
    tt_rng ^= tt_rng >> 7;
    tt_rng ^= tt_rng << 17;
    return (double)(tt_rng >> 11) / 4503599627370496.0 - 1.0;
}

/* 1 if every tet holding node v is positive. */
static int tt_star_ok(const gr_mesh *m, int32_t v)
{
    int32_t i;
    for (i = 0; i < m->ntet; i++) {
        const int32_t *t = m->tet + 4 * i;
        if ((t[0] == v || t[1] == v || t[2] == v || t[3] == v) &&
            !gr_elem_positive(GR_TET, m->xyz, t))
            return 0;
    }
    return 1;
}

static int tt_interior(int n, int32_t v)
{
    int p = n + 1, i = v % p, j = (v / p) % p, k = v / (p * p);
    return i > 0 && j > 0 && k > 0 && i < n && j < n && k < n;
}

/* Random moves of the interior nodes by up to amp, each kept only when
 * its star stays positive. */
static void tt_perturb(gr_mesh *m, int n, double amp)
{
    int32_t v;
    for (v = 0; v < m->nnode; v++) {
        double *x = m->xyz + 3 * v, old[3];
        int d;
        if (!tt_interior(n, v))
            continue;
        memcpy(old, x, sizeof old);
        for (d = 0; d < 3; d++)
            x[d] += amp * tt_rand();
        if (!tt_star_ok(m, v))
            memcpy(x, old, sizeof old);
    }
}

/* Flatten some tets: move an interior node most of the way to the plane
 * of its opposite face in one of its tets. */
static void tt_flatten(gr_mesh *m, int n, int every, double frac)
{
    int32_t v, t;
    for (v = 0; v < m->nnode; v += every) {
        if (!tt_interior(n, v))
            continue;
        for (t = 0; t < m->ntet; t++) {
            int32_t *tv = m->tet + 4 * t;
            int i, d;
            for (i = 0; i < 4 && tv[i] != v; i++)
                ;
            if (i < 4) {
                const double *a = m->xyz + 3 * tv[tt_face[i][0]], *b = m->xyz + 3 * tv[tt_face[i][1]],
                             *c = m->xyz + 3 * tv[tt_face[i][2]];
                double *x = m->xyz + 3 * v, old[3], u[3], w[3], nr[3], h, nn;
                memcpy(old, x, sizeof old);
                for (d = 0; d < 3; d++) {
                    u[d] = b[d] - a[d];
                    w[d] = c[d] - a[d];
                }
                nr[0] = u[1] * w[2] - u[2] * w[1];
                nr[1] = u[2] * w[0] - u[0] * w[2];
                nr[2] = u[0] * w[1] - u[1] * w[0];
                nn = nr[0] * nr[0] + nr[1] * nr[1] + nr[2] * nr[2];
                h = ((x[0] - a[0]) * nr[0] + (x[1] - a[1]) * nr[1] + (x[2] - a[2]) * nr[2]) / nn;
                for (d = 0; d < 3; d++)
                    x[d] -= frac * h * nr[d];
                if (!tt_star_ok(m, v))
                    memcpy(x, old, sizeof old);
                break;
            }
        }
    }
}

/* Improve a copy of m and check every invariant; returns the stats after. */
static void tt_improve_check(gr_ctx *ctx, const gr_mesh *m, int32_t nfixed, int strict,
                             tt_stats *before, tt_stats *after)
{
    double *xyz = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    double *xyz2 = (double *)gr_alloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    int32_t *tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m->ntet, sizeof(int32_t));
    int32_t *tet2 = (int32_t *)gr_alloc(ctx, 4 * (size_t)m->ntet, sizeof(int32_t));
    int32_t ntet = m->ntet, ntet2 = m->ntet, nb0, nb1, bad0, bad1, v;
    tt_key *b0, *b1;
    gr_tet_report rep;
    memcpy(xyz, m->xyz, 3 * (size_t)m->nnode * sizeof(double));
    memcpy(xyz2, m->xyz, 3 * (size_t)m->nnode * sizeof(double));
    memcpy(tet, m->tet, 4 * (size_t)m->ntet * sizeof(int32_t));
    memcpy(tet2, m->tet, 4 * (size_t)m->ntet * sizeof(int32_t));
    tt_measure(m->xyz, m->tet, m->ntet, before);
    b0 = tt_boundary(m->tet, m->ntet, &nb0, &bad0);
    memset(&rep, 0, sizeof rep);
    GR_CHECK_OK(ctx, gr_tet_improve(ctx, xyz, m->nnode, nfixed, &tet, &ntet, 0, &rep));
    tt_measure(xyz, tet, ntet, after);
    if (getenv("TT_VERBOSE"))
        printf("  ntet %d -> %d dmin %.2f -> %.2f dmax %.2f -> %.2f qmin %.3f -> %.3f flips %d smoothed %d frac %.4f\n", (int)m->ntet, (int)ntet, before->dmin, after->dmin, before->dmax, after->dmax, before->qmin, after->qmin, (int)rep.nflips, (int)rep.nsmoothed, rep.frac_10_160);
    GR_CHECK_EQ(after->npos, ntet);
    GR_CHECK_NEAR(after->vol, before->vol, 1e-12 * fabs(before->vol));
    b1 = tt_boundary(tet, ntet, &nb1, &bad1);
    GR_CHECK_EQ(bad1, 0);
    GR_CHECK_EQ(nb1, nb0);
    GR_CHECK(nb1 == nb0 && memcmp(b0, b1, (size_t)nb0 * sizeof(tt_key)) == 0);
    for (v = 0; v < m->nnode; v++) {
        int i, onb = v < nfixed;
        for (i = 0; i < nb0 && !onb; i++)
            onb = b0[i].v[0] == v || b0[i].v[1] == v || b0[i].v[2] == v;
        if (onb && memcmp(xyz + 3 * v, m->xyz + 3 * v, 3 * sizeof(double)) != 0) {
            GR_CHECK(!"fixed node moved");
            break;
        }
    }
    GR_CHECK(after->dmin >= before->dmin);
    if (strict)
        GR_CHECK(after->qmin >= before->qmin);
    GR_CHECK_NEAR(rep.min_dihedral, after->dmin, 1e-6);
    GR_CHECK_NEAR(rep.max_dihedral, after->dmax, 1e-6);
    GR_CHECK_EQ(rep.ntet, ntet);
    /* deterministic */
    GR_CHECK_OK(ctx, gr_tet_improve(ctx, xyz2, m->nnode, nfixed, &tet2, &ntet2, 0, NULL));
    GR_CHECK_EQ(ntet2, ntet);
    GR_CHECK(ntet2 == ntet && memcmp(tet, tet2, 4 * (size_t)ntet * sizeof(int32_t)) == 0);
    GR_CHECK(memcmp(xyz, xyz2, 3 * (size_t)m->nnode * sizeof(double)) == 0);
    free(b0);
    free(b1);
    gr_free(ctx, xyz);
    gr_free(ctx, xyz2);
    gr_free(ctx, tet);
    gr_free(ctx, tet2);
}

static void test_box_unchanged_quality(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    tt_stats b, a;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    tb_box_tets(ctx, &m, 3);
    tt_improve_check(ctx, &m, 0, 1, &b, &a);
    GR_CHECK(a.dmin >= 45.0 - 1e-9);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_perturbed(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    tt_stats b, a;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    tb_box_tets(ctx, &m, 6);
    tt_perturb(&m, 6, 0.4);
    tt_improve_check(ctx, &m, 0, 1, &b, &a);
    GR_CHECK(a.dmin > b.dmin + 5.0);
    GR_CHECK(a.qmin > b.qmin + 0.05);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_flattened(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    tt_stats b, a;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    tb_box_tets(ctx, &m, 6);
    tt_perturb(&m, 6, 0.2);
    tt_flatten(&m, 6, 3, 0.97);
    tt_improve_check(ctx, &m, 0, 1, &b, &a);
    GR_CHECK(b.dmin < 5.0);
    GR_CHECK(a.dmin > 15.0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Nodes below nfixed never move: with every node fixed only flips act. */
static void test_fixed_flips_only(void)
{
    gr_ctx *ctx;
    gr_mesh m;
    tt_stats b, a;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    tb_box_tets(ctx, &m, 5);
    tt_perturb(&m, 5, 0.4);
    tt_flatten(&m, 5, 2, 0.95);
    tt_improve_check(ctx, &m, m.nnode, 0, &b, &a);
    GR_CHECK(a.dmin > b.dmin);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* Many small random cases (seeds, amplitudes, nfixed): the invariants
 * hold on each. */
static void test_random_cases(void)
{
    gr_ctx *ctx;
    int c;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    for (c = 0; c < 12; c++) {
        gr_mesh m;
        tt_stats b, a;
        int n = 3 + c % 3;
        tt_rng = 0x9E3779B97F4A7C15ull * (uint64_t)(c + 1);
        tb_box_tets(ctx, &m, n);
        tt_perturb(&m, n, 0.1 + 0.05 * (c % 7));
        if (c % 2)
            tt_flatten(&m, n, 1 + c % 4, 0.9 + 0.01 * c);
        tt_improve_check(ctx, &m, c % 4 == 3 ? m.nnode / 2 : 0, 0, &b, &a);
        gr_mesh_free(ctx, &m);
    }
    gr_ctx_destroy(ctx);
}

/* A sliver p0 p1 p2 p3 (p2 raised by eps) capped by T above and B below:
 * removing its top diagonal p0-p2 (a 3-2 flip) leaves four good tets. */
static void test_sliver(void)
{
    static const double x[6][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 1e-3}, {0, 1, 0},
                                   {0.5, 0.5, 1}, {0.5, 0.5, -1}};
    static const int32_t t0[5][4] = {{0, 1, 2, 3}, {4, 0, 1, 2}, {4, 0, 2, 3},
                                     {5, 1, 2, 3}, {5, 1, 3, 0}};
    gr_ctx *ctx;
    gr_mesh m;
    tt_stats b, a;
    int32_t i;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    gr_mesh_init(&m);
    m.nnode = 6;
    m.xyz = (double *)gr_alloc(ctx, 18, sizeof(double));
    memcpy(m.xyz, x, sizeof x);
    m.ntet = 5;
    m.tet = (int32_t *)gr_alloc(ctx, 20, sizeof(int32_t));
    memcpy(m.tet, t0, sizeof t0);
    for (i = 0; i < 5; i++)
        if (gr_elem_volume(GR_TET, m.xyz, m.tet + 4 * i) < 0) {
            int32_t s = m.tet[4 * i + 1];
            m.tet[4 * i + 1] = m.tet[4 * i + 2];
            m.tet[4 * i + 2] = s;
        }
    tt_improve_check(ctx, &m, 0, 1, &b, &a);
    GR_CHECK(b.dmin < 1.0);
    GR_CHECK(a.dmin > 30.0);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

static void test_bad_input(void)
{
    gr_ctx *ctx;
    double x[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    int32_t *tet, ntet = 1;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    tet = (int32_t *)gr_alloc(ctx, 4, sizeof(int32_t));
    tet[0] = 0;
    tet[1] = 1;
    tet[2] = 2;
    tet[3] = 7;
    GR_CHECK_EQ(gr_tet_improve(ctx, x, 4, 0, &tet, &ntet, 0, NULL), GR_ERANGE);
    tet[3] = 3;
    GR_CHECK_OK(ctx, gr_tet_improve(ctx, x, 4, 0, &tet, &ntet, 0, NULL));
    GR_CHECK_EQ(ntet, 1);
    gr_free(ctx, tet);
    gr_ctx_destroy(ctx);
}

/* A face in three tets is GR_EMESH naming the face of the smallest node,
 * also when the faces lie in different chunks of the adjacency's buckets
 * (chunks of 4096 nodes here: 9000 in the third, 4500 in the second). */
static void test_face_in_three(void)
{
    static const int32_t t[6][4] = {{9000, 9001, 9002, 9003}, {9000, 9002, 9001, 9004},
                                    {9000, 9001, 9002, 9005}, {4500, 4501, 4502, 4503},
                                    {4500, 4502, 4501, 4504}, {4500, 4501, 4502, 4505}};
    gr_ctx *ctx;
    double *x = (double *)calloc(3 * 10000, sizeof(double));
    int32_t *tet, ntet = 6, i;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    tet = (int32_t *)gr_alloc(ctx, 4 * 6, sizeof(int32_t));
    for (i = 0; i < 6; i++)
        memcpy(tet + 4 * i, t[i], sizeof t[i]);
    GR_CHECK_EQ(gr_tet_improve(ctx, x, 10000, 0, &tet, &ntet, 0, NULL), GR_EMESH);
    GR_CHECK(strstr(gr_ctx_message(ctx), "face 4500 4501 4502 in three") != NULL);
    gr_free(ctx, tet);
    gr_ctx_destroy(ctx);
    free(x);
}

/* A double cone: centre node 0, poles 1 and 2, a ring of nr nodes; tets
 * (0, pole, r_i, r_i+1).  Node 0's adjacency bucket holds 6 nr faces and
 * each pole's nr: at nr 40 the bucket matching runs its sorted path (over
 * 96 faces) and its larger hash (25..96), at nr 12 the small hash. */
static void tt_double_cone(gr_ctx *ctx, int nr, gr_mesh *m)
{
    int32_t i, t = 0;
    gr_mesh_init(m);
    m->nnode = 3 + nr;
    m->ntet = 2 * nr;
    m->xyz = (double *)gr_calloc(ctx, 3 * (size_t)m->nnode, sizeof(double));
    m->tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m->ntet, sizeof(int32_t));
    m->xyz[3 * 0 + 0] = 0.01; /* the centre a little off the axis */
    m->xyz[3 * 1 + 2] = 0.7;
    m->xyz[3 * 2 + 2] = -0.6;
    for (i = 0; i < nr; i++) {
        double a = 6.283185307179586 * i / nr;
        m->xyz[3 * (3 + i)] = cos(a);
        m->xyz[3 * (3 + i) + 1] = sin(a);
        m->xyz[3 * (3 + i) + 2] = 0.02 * tt_rand();
    }
    for (i = 0; i < nr; i++) {
        int p;
        for (p = 1; p <= 2; p++) {
            int32_t *v = m->tet + 4 * t++;
            v[0] = 0;
            v[1] = p;
            v[2] = 3 + i;
            v[3] = 3 + (i + 1) % nr;
            if (!gr_elem_positive(GR_TET, m->xyz, v)) {
                v[2] = 3 + (i + 1) % nr;
                v[3] = 3 + i;
            }
        }
    }
}

/* The adjacency's bucket matching on buckets of every size class: the
 * invariants hold, and with every node fixed the flips see the right
 * neighbours (a wrong one would break the boundary or conformity). */
static void test_large_buckets(void)
{
    static const int nr[3] = {12, 40, 70};
    gr_ctx *ctx;
    int c;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    for (c = 0; c < 3; c++) {
        gr_mesh m;
        tt_stats b, a;
        int32_t i;
        tt_double_cone(ctx, nr[c], &m);
        for (i = 0; i < m.ntet; i++)
            GR_CHECK(gr_elem_positive(GR_TET, m.xyz, m.tet + 4 * i));
        tt_improve_check(ctx, &m, 0, 0, &b, &a);
        tt_improve_check(ctx, &m, m.nnode, 0, &b, &a);
        gr_mesh_free(ctx, &m);
    }
    gr_ctx_destroy(ctx);
}

/* An allocator that fails its k-th allocation (frees always work). */
typedef struct tt_fail {
    long left;
} tt_fail;

static void *tt_failing_realloc(void *user, void *ptr, size_t size)
{
    tt_fail *f = (tt_fail *)user;
    if (size == 0) {
        free(ptr);
        return NULL;
    }
    if (f->left-- == 0)
        return NULL;
    return realloc(ptr, size);
}

/* Every allocation failing in turn: GR_ENOMEM or GR_OK, and the mesh
 * handed back is always valid (positive, same boundary, same volume). */
static void test_alloc_failure(void)
{
    tt_fail f = {-1};
    gr_ctx *ctx;
    gr_mesh m;
    tt_stats b, a;
    long k;
    int ok = 0;
    GR_CHECK_OK(NULL, gr_ctx_create_with(&ctx, tt_failing_realloc, &f));
    tb_box_tets(ctx, &m, 3);
    tt_perturb(&m, 3, 0.3);
    tt_flatten(&m, 3, 1, 0.95);
    tt_measure(m.xyz, m.tet, m.ntet, &b);
    for (k = 0; k < 200 && !ok; k++) {
        double *xyz = (double *)gr_alloc(ctx, 3 * (size_t)m.nnode, sizeof(double));
        int32_t *tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m.ntet, sizeof(int32_t));
        int32_t ntet = m.ntet, nb0, nb1, bad;
        tt_key *b0 = tt_boundary(m.tet, m.ntet, &nb0, &bad), *b1;
        int rc;
        memcpy(xyz, m.xyz, 3 * (size_t)m.nnode * sizeof(double));
        memcpy(tet, m.tet, 4 * (size_t)m.ntet * sizeof(int32_t));
        f.left = k;
        rc = gr_tet_improve(ctx, xyz, m.nnode, 0, &tet, &ntet, 0, NULL);
        f.left = -1;
        GR_CHECK(rc == GR_OK || rc == GR_ENOMEM);
        ok = rc == GR_OK;
        tt_measure(xyz, tet, ntet, &a);
        GR_CHECK_EQ(a.npos, ntet);
        GR_CHECK_NEAR(a.vol, b.vol, 1e-12 * b.vol);
        b1 = tt_boundary(tet, ntet, &nb1, &bad);
        GR_CHECK_EQ(bad, 0);
        GR_CHECK(nb1 == nb0 && memcmp(b0, b1, (size_t)nb0 * sizeof(tt_key)) == 0);
        free(b0);
        free(b1);
        gr_free(ctx, xyz);
        gr_free(ctx, tet);
    }
    GR_CHECK(ok);
    if (getenv("TT_VERBOSE"))
        printf("  succeeded with %ld allocations\n", k - 1);
    GR_CHECK(k > 5);
    gr_mesh_free(ctx, &m);
    gr_ctx_destroy(ctx);
}

/* The report's figures (taken from the improver's cached qualities) are
 * those measured on the mesh handed back, also with sweeps -1 (nothing
 * changed, some tets out of [10, 160]) and 1. */
static void test_report_figures(void)
{
    static const int32_t sweeps[3] = {-1, 1, 0};
    gr_ctx *ctx;
    int c;
    GR_CHECK_OK(NULL, gr_ctx_create(&ctx));
    for (c = 0; c < 6; c++) {
        gr_mesh m;
        gr_tet_report rep;
        int32_t *tet, ntet, i, good = 0;
        double *xyz, dmin = 180, dmax = 0;
        tt_rng = 0xD1B54A32D192ED03ull * (uint64_t)(c + 1);
        tb_box_tets(ctx, &m, 6);
        tt_perturb(&m, 6, 0.3);
        tt_flatten(&m, 6, 4, 0.99);
        xyz = (double *)gr_alloc(ctx, 3 * (size_t)m.nnode, sizeof(double));
        tet = (int32_t *)gr_alloc(ctx, 4 * (size_t)m.ntet, sizeof(int32_t));
        memcpy(xyz, m.xyz, 3 * (size_t)m.nnode * sizeof(double));
        memcpy(tet, m.tet, 4 * (size_t)m.ntet * sizeof(int32_t));
        ntet = m.ntet;
        memset(&rep, 0, sizeof rep);
        GR_CHECK_OK(ctx, gr_tet_improve(ctx, xyz, m.nnode, c % 2 ? m.nnode / 3 : 0, &tet, &ntet,
                                        sweeps[c % 3], &rep));
        for (i = 0; i < ntet; i++) {
            double a, b;
            gr_elem_dihedral(GR_TET, xyz, tet + 4 * i, &a, &b);
            dmin = a < dmin ? a : dmin;
            dmax = b > dmax ? b : dmax;
            good += a >= 10.0 && b <= 160.0;
        }
        if (c % 3 == 0)
            GR_CHECK(good < ntet);
        GR_CHECK_NEAR(rep.min_dihedral, dmin, 1e-6);
        GR_CHECK_NEAR(rep.max_dihedral, dmax, 1e-6);
        GR_CHECK_NEAR(rep.frac_10_160, (double)good / ntet, 1e-12);
        GR_CHECK_EQ(rep.ntet, ntet);
        gr_free(ctx, xyz);
        gr_free(ctx, tet);
        gr_mesh_free(ctx, &m);
    }
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_box_unchanged_quality);
    GR_RUN(test_perturbed);
    GR_RUN(test_flattened);
    GR_RUN(test_fixed_flips_only);
    GR_RUN(test_random_cases);
    GR_RUN(test_sliver);
    GR_RUN(test_report_figures);
    GR_RUN(test_bad_input);
    GR_RUN(test_face_in_three);
    GR_RUN(test_large_buckets);
    GR_RUN(test_alloc_failure);
    return gr_test_end("test_tetopt");
}
