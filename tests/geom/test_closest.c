/* test_closest.c - gr_closest_point_tri: hand cases for each Voronoi
 * region, and random, sliver and degenerate triangles against dense
 * brute-force sampling of the triangle; coordinates near 2^-1000 and
 * 2^+1000 against a long double reference. */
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

/* Reference distance in long double, by another method: the projection
 * on the plane (normal equations) if it falls inside, else the nearest of
 * the three edges. */
static long double cl_ref_seg(const double *p, const double *a, const double *b)
{
    long double ab[3], ap[3], l2 = 0, w = 0, d2 = 0;
    int k;
    for (k = 0; k < 3; k++) {
        ab[k] = (long double)b[k] - a[k];
        ap[k] = (long double)p[k] - a[k];
        l2 += ab[k] * ab[k];
        w += ap[k] * ab[k];
    }
    w = l2 > 0 ? w / l2 : 0;
    w = w < 0 ? 0 : w > 1 ? 1 : w;
    for (k = 0; k < 3; k++) {
        long double x = ap[k] - w * ab[k];
        d2 += x * x;
    }
    return sqrtl(d2);
}

static long double cl_ref(const double *p, const double *t)
{
    long double e1[3], e2[3], r[3], a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0, det, u, v,
                best, d;
    int k;
    for (k = 0; k < 3; k++) {
        e1[k] = (long double)t[3 + k] - t[k];
        e2[k] = (long double)t[6 + k] - t[k];
        r[k] = (long double)p[k] - t[k];
        a11 += e1[k] * e1[k];
        a12 += e1[k] * e2[k];
        a22 += e2[k] * e2[k];
        b1 += e1[k] * r[k];
        b2 += e2[k] * r[k];
    }
    best = cl_ref_seg(p, t, t + 3);
    d = cl_ref_seg(p, t + 3, t + 6);
    best = d < best ? d : best;
    d = cl_ref_seg(p, t + 6, t);
    best = d < best ? d : best;
    det = a11 * a22 - a12 * a12;
    if (det > 1e-12L * a11 * a22) {
        u = (a22 * b1 - a12 * b2) / det;
        v = (a11 * b2 - a12 * b1) / det;
        if (u >= 0 && v >= 0 && u + v <= 1) {
            long double d2 = 0;
            for (k = 0; k < 3; k++) {
                long double x = r[k] - u * e1[k] - v * e2[k];
                d2 += x * x;
            }
            d = sqrtl(d2);
            best = d < best ? d : best;
        }
    }
    return best;
}

/* Coordinates near 2^-1000 ... 2^+1000: the region tests multiply four
 * coordinates, which underflowed or overflowed before the inputs were
 * scaled by a power of two.  Scaling by 2^k is exact, so the answer must
 * be the unit-scale answer times 2^k bit for bit, and match the long
 * double reference (computed at unit scale) to rounding. */
static void test_extreme_scale(void)
{
    static const int ks[] = {-1000, -600, -400, 256, 300, 600, 1000};
    int it, k, j, bad_ref = 0, bad_equi = 0;
    for (it = 0; it < 3000; it++) {
        double t[9], p[3], o[3], d, ts[9], ps[3], os[3], ds;
        long double ref;
        for (k = 0; k < 9; k++)
            t[k] = cl_unif();
        if (it % 3 == 1) /* a sliver */
            for (k = 0; k < 3; k++)
                t[6 + k] = t[k] + 0.5 * (t[3 + k] - t[k]) + 1e-7 * (cl_unif() - 0.5);
        for (k = 0; k < 3; k++)
            p[k] = it % 2 ? t[k] + 0.3 * (t[3 + k] - t[k]) + 0.3 * (t[6 + k] - t[k]) +
                                0.1 * (cl_unif() - 0.5)
                          : 3 * cl_unif() - 1;
        d = gr_closest_point_tri(p, t, o);
        ref = cl_ref(p, t);
        if (fabsl((long double)d - ref) > 1e-13L)
            bad_ref++;
        for (j = 0; j < (int)(sizeof ks / sizeof *ks); j++) {
            for (k = 0; k < 9; k++)
                ts[k] = ldexp(t[k], ks[j]);
            for (k = 0; k < 3; k++)
                ps[k] = ldexp(p[k], ks[j]);
            ds = gr_closest_point_tri(ps, ts, os);
            if (fabsl((long double)ldexp(ds, -ks[j]) - ref) > 1e-13L) {
                if (bad_ref + bad_equi < 5)
                    printf("  scale 2^%d: d %.17g, reference %.17Lg\n", ks[j], ldexp(ds, -ks[j]),
                           ref);
                bad_ref++;
            }
            if (ds != ldexp(d, ks[j]) || os[0] != ldexp(o[0], ks[j]) ||
                os[1] != ldexp(o[1], ks[j]) || os[2] != ldexp(o[2], ks[j]))
                bad_equi++;
        }
    }
    GR_CHECK_EQ(bad_ref, 0);
    GR_CHECK_EQ(bad_equi, 0);
}

int main(void)
{
    GR_RUN(test_regions);
    GR_RUN(test_random);
    GR_RUN(test_slivers);
    GR_RUN(test_degenerate);
    GR_RUN(test_extreme_scale);
    return gr_test_end("test_closest");
}
