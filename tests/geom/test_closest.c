/* test_closest.c - gr_closest_point_tri: hand cases for each Voronoi
 * region, and random, sliver and degenerate triangles against dense
 * brute-force sampling of the triangle. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"

static unsigned long long cl_rng = 0x853c49e6748fea9bULL;
static double cl_unif(void)
{
    cl_rng ^= cl_rng >> 12;
    cl_rng ^= cl_rng << 25;
    cl_rng ^= cl_rng >> 27;
    return (double)((cl_rng * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static double cl_dist(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Min distance from p to the samples a + u (b - a) + v (c - a), u, v on an
 * n-grid with u + v <= 1; *h receives the largest gap between samples. */
static double cl_brute(const double *p, const double *t, int n, double *h)
{
    double best = HUGE_VAL, x[3];
    int i, j, k;
    for (i = 0; i <= n; i++)
        for (j = 0; i + j <= n; j++) {
            double u = (double)i / n, v = (double)j / n, d;
            for (k = 0; k < 3; k++)
                x[k] = t[k] + u * (t[3 + k] - t[k]) + v * (t[6 + k] - t[k]);
            d = cl_dist(p, x);
            if (d < best)
                best = d;
        }
    *h = (cl_dist(t, t + 3) + cl_dist(t, t + 6) + cl_dist(t + 3, t + 6)) / n;
    return best;
}

/* One check: our distance is at most the sampled one and within the sample
 * spacing of it; the point is consistent and lies on the triangle. */
static int cl_check(const double *p, const double *t)
{
    double o[3], d, db, h, scale = 1 + fabs(p[0]) + fabs(p[1]) + fabs(p[2]);
    d = gr_closest_point_tri(p, t, o);
    db = cl_brute(p, t, 200, &h);
    if (!(d <= db + 1e-12 * scale) || !(d >= db - h) || fabs(cl_dist(p, o) - d) > 1e-12 * scale)
        return 1;
    /* the closest point is itself on the triangle */
    if (gr_closest_point_tri(o, t, o) > 1e-12 * scale)
        return 1;
    return 0;
}

static void test_regions(void)
{
    const double t[9] = {0, 0, 0, 2, 0, 0, 0, 2, 0};
    const double face[3] = {0.5, 0.5, 3}, va[3] = {-1, -1, 1}, vb[3] = {3, -1, 0},
                 vc[3] = {-0.5, 3, 0}, eab[3] = {1, -2, 0}, ebc[3] = {2, 2, 1}, eca[3] = {-3, 1, 0};
    double o[3], d;
    d = gr_closest_point_tri(face, t, o);
    GR_CHECK_NEAR(d, 3, 1e-15);
    GR_CHECK(o[0] == 0.5 && o[1] == 0.5 && o[2] == 0);
    d = gr_closest_point_tri(va, t, o);
    GR_CHECK_NEAR(d, sqrt(3.0), 1e-15);
    GR_CHECK(o[0] == 0 && o[1] == 0 && o[2] == 0);
    gr_closest_point_tri(vb, t, o);
    GR_CHECK(o[0] == 2 && o[1] == 0);
    gr_closest_point_tri(vc, t, o);
    GR_CHECK(o[0] == 0 && o[1] == 2);
    d = gr_closest_point_tri(eab, t, o);
    GR_CHECK_NEAR(d, 2, 1e-15);
    GR_CHECK_NEAR(o[0], 1, 1e-15);
    d = gr_closest_point_tri(ebc, t, o);
    GR_CHECK_NEAR(d, sqrt(3.0), 1e-15);
    GR_CHECK_NEAR(o[0], 1, 1e-15);
    GR_CHECK_NEAR(o[1], 1, 1e-15);
    d = gr_closest_point_tri(eca, t, o);
    GR_CHECK_NEAR(d, 3, 1e-15);
    GR_CHECK_NEAR(o[1], 1, 1e-15);
    /* on the triangle: distance 0 */
    GR_CHECK_EQ(gr_closest_point_tri(t + 3, t, o) == 0, 1);
}

static void test_random(void)
{
    int it, k, bad = 0;
    for (it = 0; it < 3000; it++) {
        double t[9], p[3];
        for (k = 0; k < 9; k++)
            t[k] = cl_unif();
        for (k = 0; k < 3; k++)
            p[k] = 3 * cl_unif() - 1;
        bad += cl_check(p, t);
    }
    GR_CHECK_EQ(bad, 0);
}

static void test_slivers(void)
{
    int it, k, bad = 0;
    for (it = 0; it < 2000; it++) {
        double t[9], p[3], w = cl_unif(), eps = ldexp(1.0, -(it % 60));
        for (k = 0; k < 6; k++)
            t[k] = cl_unif();
        /* third vertex near the line of the first two */
        for (k = 0; k < 3; k++)
            t[6 + k] = t[k] + w * (t[3 + k] - t[k]) + eps * (cl_unif() - 0.5);
        for (k = 0; k < 3; k++)
            p[k] = 3 * cl_unif() - 1;
        bad += cl_check(p, t);
    }
    GR_CHECK_EQ(bad, 0);
}

static void test_degenerate(void)
{
    int it, k, bad = 0;
    for (it = 0; it < 2000; it++) {
        double t[9], p[3], w = cl_unif();
        int kind = it % 4;
        for (k = 0; k < 6; k++)
            t[k] = cl_unif();
        for (k = 0; k < 3; k++) {
            if (kind == 0) /* collinear, third vertex inside */
                t[6 + k] = t[k] + w * (t[3 + k] - t[k]);
            else if (kind == 1) /* collinear, third vertex outside */
                t[6 + k] = t[k] + (1 + w) * (t[3 + k] - t[k]);
            else if (kind == 2) /* two equal vertices */
                t[6 + k] = t[3 + k];
            else /* a point */
                t[3 + k] = t[6 + k] = t[k];
        }
        for (k = 0; k < 3; k++)
            p[k] = 3 * cl_unif() - 1;
        bad += cl_check(p, t);
        /* the exact answer for a point triangle */
        if (kind == 3) {
            double o[3];
            bad += gr_closest_point_tri(p, t, o) != cl_dist(p, t) || memcmp(o, t, sizeof o) != 0;
        }
    }
    GR_CHECK_EQ(bad, 0);
}

int main(void)
{
    GR_RUN(test_regions);
    GR_RUN(test_random);
    GR_RUN(test_slivers);
    GR_RUN(test_degenerate);
    return gr_test_end("test_closest");
}
