/* test_pairs.c - gr_tri_box_pairs visits every pair of triangles whose
 * closed boxes meet exactly once, on the grid (triangles of one size) and
 * on the octree (sizes that vary too much for a grid), as a scan of all
 * pairs finds them; gr_tri_pair_crosses answers as gr_tri_pair_improper
 * (pairs sharing a node, a side or none). */
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "graft.h"
#include "mesh/mesh.h"
#include "mesh/pairs.h"

#define TP_N 300

typedef struct tp_seen {
    int32_t n;
    unsigned char *hit; /* n x n, a < b */
    int32_t visits, repeats;
} tp_seen;

static int tp_visit(void *user, int32_t a, int32_t b)
{
    tp_seen *s = (tp_seen *)user;
    if (!(a < b) || a < 0 || b >= s->n) {
        s->repeats++;
        return 0;
    }
    s->repeats += s->hit[(size_t)a * s->n + b]++ > 0;
    s->visits++;
    return 0;
}

static double tp_unit(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

/* ntri triangles of 3 fresh nodes each near random points of the unit
 * cube: size h, or (every 50th) big. */
static void tp_make(double *xyz, int32_t *tri, int32_t n, double h, double big, uint32_t *s)
{
    int32_t t, k, j;
    for (t = 0; t < n; t++) {
        double c[3], r = t % 50 == 0 ? big : h;
        for (j = 0; j < 3; j++)
            c[j] = tp_unit(s);
        for (k = 0; k < 3; k++) {
            for (j = 0; j < 3; j++)
                xyz[9 * t + 3 * k + j] = c[j] + r * (tp_unit(s) - 0.5);
            tri[3 * t + k] = 3 * t + k;
        }
    }
}

static int tp_meet(const double *xyz, const int32_t *tri, int32_t a, int32_t b)
{
    int j, k;
    for (j = 0; j < 3; j++) {
        double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
        int32_t t[2];
        t[0] = a;
        t[1] = b;
        for (k = 0; k < 6; k++) {
            double x = xyz[3 * tri[3 * t[k / 3] + k % 3] + j];
            if (x < lo[k / 3]) lo[k / 3] = x;
            if (x > hi[k / 3]) hi[k / 3] = x;
        }
        if (lo[0] > hi[1] || lo[1] > hi[0])
            return 0;
    }
    return 1;
}

static void tp_case(double h, double big)
{
    gr_ctx *ctx;
    double *xyz = (double *)malloc(9 * TP_N * sizeof(double));
    int32_t *tri = (int32_t *)malloc(3 * TP_N * sizeof(int32_t)), a, b, want = 0, missing = 0;
    tp_seen s;
    uint32_t seed = 7;
    gr_ctx_create(&ctx);
    s.n = TP_N;
    s.hit = (unsigned char *)calloc((size_t)TP_N * TP_N, 1);
    s.visits = s.repeats = 0;
    tp_make(xyz, tri, TP_N, h, big, &seed);
    GR_CHECK_OK(ctx, gr_tri_box_pairs(ctx, xyz, tri, TP_N, tp_visit, &s));
    for (a = 0; a < TP_N; a++)
        for (b = a + 1; b < TP_N; b++) {
            int m = tp_meet(xyz, tri, a, b);
            want += m;
            missing += m && !s.hit[(size_t)a * TP_N + b];
        }
    GR_CHECK(want > 0);
    GR_CHECK_EQ(missing, 0);
    GR_CHECK_EQ(s.repeats, 0);
    GR_CHECK_EQ(s.visits, want);
    free(s.hit);
    free(xyz);
    free(tri);
    gr_ctx_destroy(ctx);
}

static void test_grid(void)
{
    tp_case(0.08, 0.08);
}

static void test_octree_fallback(void)
{
    tp_case(0.01, 1.5); /* a big triangle meets thousands of small cells */
}

/* Pairs sharing one node, crossing or not, against gr_tri_pair_improper. */
static void test_crosses(void)
{
    double x[3 * 5];
    int32_t A[3] = {0, 1, 2}, B[3] = {0, 3, 4};
    uint32_t s = 99;
    int i, j, agree = 0;
    for (i = 0; i < 2000; i++) {
        for (j = 0; j < 15; j++)
            x[j] = i % 3 == 0 ? (double)(int)(4 * tp_unit(&s)) : tp_unit(&s);
        agree += gr_tri_pair_crosses(x, A, B) == gr_tri_pair_improper(x, A, B);
    }
    GR_CHECK_EQ(agree, 2000);
}

/* Pairs sharing no node or one side, against gr_tri_pair_improper: a
 * third on small integer coordinates (degenerate and coplanar ones), a
 * third in the plane z = 0 (coplanar: the projected test), the rest
 * random; both answers must occur. */
static void test_crosses_apart(void)
{
    double x[3 * 6];
    int32_t A[3] = {0, 1, 2}, B[3] = {3, 4, 5}, S[3] = {1, 0, 3}, T[3] = {0, 1, 3};
    uint32_t s = 7;
    int i, j, agree = 0, hits = 0;
    for (i = 0; i < 6000; i++) {
        const int32_t *b = i % 4 == 0 ? S : i % 4 == 1 ? T : B;
        for (j = 0; j < 18; j++)
            x[j] = i % 3 == 0 ? (double)(int)(4 * tp_unit(&s))
                   : i % 3 == 1 && j % 3 == 2 ? 0.0 : tp_unit(&s);
        agree += gr_tri_pair_crosses(x, A, b) == gr_tri_pair_improper(x, A, b);
        hits += gr_tri_pair_improper(x, A, b);
    }
    GR_CHECK_EQ(agree, 6000);
    GR_CHECK(hits > 100 && hits < 5900);
}

int main(void)
{
    GR_RUN(test_grid);
    GR_RUN(test_octree_fallback);
    GR_RUN(test_crosses);
    GR_RUN(test_crosses_apart);
    return gr_test_end("test_pairs");
}
