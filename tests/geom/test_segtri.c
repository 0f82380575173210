/* test_segtri.c - gr_seg_tri: hand cases for every kind and endpoint case,
 * one-ulp near misses, invariance under reversing the segment and
 * permuting or flipping the triangle, and random integer-grid segments
 * and triangles against the exact brute-force oracle of tri_oracle.h. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"
#include "tri_oracle.h"

static unsigned long long st_rng = 0x2545f4914f6cdd1dULL;
static unsigned st_rand(void)
{
    st_rng ^= st_rng >> 12;
    st_rng ^= st_rng << 25;
    st_rng ^= st_rng >> 27;
    return (unsigned)((st_rng * 2685821657736338717ULL) >> 32);
}

static const int st_perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};

static double st_dist_seg(const double *x, const double *p, const double *q)
{
    double t[9], o[3];
    memcpy(t, p, 3 * sizeof(double));
    memcpy(t + 3, q, 3 * sizeof(double));
    memcpy(t + 6, q, 3 * sizeof(double));
    return gr_closest_point_tri(x, t, o);
}

/* Checks of one answer; returns the number of violations. */
static int st_validate(const double *p, const double *q, const double *t, const gr_seg_hit *h,
                       double tol)
{
    double o[3];
    int bad = 0;
    if (h->kind == GR_SEG_MISS)
        return h->seg_end != -1 || h->feature != -1;
    if (h->kind == GR_SEG_COPLANAR)
        return gr_closest_point_tri(h->xyz, t, o) > tol || st_dist_seg(h->xyz, p, q) > tol;
    bad += gr_closest_point_tri(h->xyz, t, o) > tol;
    bad += st_dist_seg(h->xyz, p, q) > tol;
    if (h->seg_end == 0)
        bad += memcmp(h->xyz, p, 3 * sizeof(double)) != 0;
    if (h->seg_end == 1)
        bad += memcmp(h->xyz, q, 3 * sizeof(double)) != 0;
    if (h->kind == GR_SEG_VERTEX)
        bad += h->feature < 0 || h->feature > 2 ||
               memcmp(h->xyz, t + 3 * h->feature, 3 * sizeof(double)) != 0;
    if (h->kind == GR_SEG_EDGE)
        bad += h->feature < 0 || h->feature > 2 ||
               st_dist_seg(h->xyz, t + 3 * h->feature, t + 3 * ((h->feature + 1) % 3)) > tol;
    if (h->kind == GR_SEG_INTERIOR)
        bad += h->feature != -1;
    return bad;
}

/* Reversed segment and the 6 vertex orders give the same answer (features
 * renumbered).  exact_features: compare features too (non-degenerate). */
static int st_invariance(const double *p, const double *q, const double *t, const gr_seg_hit *ref,
                         int exact_features)
{
    int v, rev, bad = 0;
    for (v = 0; v < 6; v++)
        for (rev = 0; rev < 2; rev++) {
            double u[9];
            gr_seg_hit h;
            int i, f;
            for (i = 0; i < 3; i++)
                memcpy(u + 3 * i, t + 3 * st_perm[v][i], 3 * sizeof(double));
            gr_seg_tri(rev ? q : p, rev ? p : q, u, &h);
            if (h.kind != ref->kind) {
                bad++;
                continue;
            }
            if (ref->kind == GR_SEG_MISS || ref->kind == GR_SEG_COPLANAR)
                continue;
            if (memcmp(p, q, 3 * sizeof(double)) == 0) /* a point: seg_end is 0 */
                bad += h.seg_end != 0;
            else if (ref->seg_end < 0 ? h.seg_end != -1
                                      : h.seg_end != (rev ? 1 - ref->seg_end : ref->seg_end))
                bad++;
            if (!exact_features)
                continue;
            /* compare the features' coordinates: repeated vertices make
             * indices ambiguous */
            f = h.feature;
            if (h.kind == GR_SEG_VERTEX) {
                bad += memcmp(u + 3 * f, t + 3 * ref->feature, 3 * sizeof(double)) != 0;
            } else if (h.kind == GR_SEG_EDGE) {
                const double *a = u + 3 * f, *b = u + 3 * ((f + 1) % 3);
                const double *c = t + 3 * ref->feature, *d = t + 3 * ((ref->feature + 1) % 3);
                size_t sz = 3 * sizeof(double);
                bad += !((!memcmp(a, c, sz) && !memcmp(b, d, sz)) ||
                         (!memcmp(a, d, sz) && !memcmp(b, c, sz)));
            }
        }
    return bad;
}

static void st_case(const char *name, const double *p, const double *q, const double *t, int kind,
                    int feature, int seg_end)
{
    gr_seg_hit h;
    gr_seg_tri(p, q, t, &h);
    if (h.kind != kind || (kind != GR_SEG_COPLANAR && kind != GR_SEG_MISS && h.feature != feature) ||
        h.seg_end != seg_end) {
        printf("case %s: kind %d feature %d seg_end %d, expected %d %d %d\n", name, h.kind, h.feature,
               h.seg_end, kind, feature, seg_end);
        gr_test_fail(__FILE__, __LINE__, name);
        return;
    }
    GR_CHECK_EQ(st_validate(p, q, t, &h, 1e-12 * 8), 0);
    GR_CHECK_EQ(st_invariance(p, q, t, &h, 1), 0);
}

static const double st_T[9] = {0, 0, 0, 4, 0, 0, 0, 4, 0};

static void test_kinds(void)
{
    const double a[3] = {1, 1, -1}, b[3] = {1, 1, 1};
    const double e0[3] = {2, 0, -1}, e1[3] = {2, 0, 1};
    const double h0[3] = {2, 2, -1}, h1[3] = {2, 2, 1};
    const double v0[3] = {4, 0, -1}, v1[3] = {4, 0, 1};
    const double on[3] = {1, 1, 0}, up[3] = {3, 3, 5};
    const double out[3] = {5, 5, -1}, out2[3] = {5, 5, 1};
    const double c0[3] = {-1, 1, 0}, c1[3] = {5, 1, 0}, c2[3] = {6, 1, 0}, c3[3] = {9, 1, 0};
    const double oe[3] = {2, 0, 0}, ov[3] = {0, 4, 0};
    gr_seg_hit h;
    st_case("interior", a, b, st_T, GR_SEG_INTERIOR, -1, -1);
    st_case("edge 0", e0, e1, st_T, GR_SEG_EDGE, 0, -1);
    st_case("edge 1", h0, h1, st_T, GR_SEG_EDGE, 1, -1);
    st_case("vertex 1", v0, v1, st_T, GR_SEG_VERTEX, 1, -1);
    st_case("p on face", on, up, st_T, GR_SEG_INTERIOR, -1, 0);
    st_case("q on face", up, on, st_T, GR_SEG_INTERIOR, -1, 1);
    st_case("p on edge", oe, up, st_T, GR_SEG_EDGE, 0, 0);
    st_case("q at vertex", up, ov, st_T, GR_SEG_VERTEX, 2, 1);
    st_case("miss", out, out2, st_T, GR_SEG_MISS, -1, -1);
    st_case("above", up, b, st_T, GR_SEG_MISS, -1, -1);
    st_case("coplanar across", c0, c1, st_T, GR_SEG_COPLANAR, -1, -1);
    st_case("coplanar from inside", on, c1, st_T, GR_SEG_COPLANAR, -1, 0);
    st_case("coplanar outside", c2, c3, st_T, GR_SEG_MISS, -1, -1);
    st_case("point on face", on, on, st_T, GR_SEG_COPLANAR, -1, 0);
    st_case("point off", up, up, st_T, GR_SEG_MISS, -1, -1);
    gr_seg_tri(c0, c1, st_T, &h);
    GR_CHECK(h.xyz[1] == 1 && h.xyz[0] >= 0 && h.xyz[0] <= 3); /* a common point */
}

static void test_degenerate_tri(void)
{
    const double seg[9] = {0, 0, 0, 4, 0, 0, 2, 0, 0}; /* collinear, vertex 2 in the middle */
    const double pt[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    const double a[3] = {1, -1, 0}, b[3] = {1, 1, 0}, m0[3] = {2, -1, 5}, m1[3] = {2, 1, -5};
    const double c0[3] = {-1, 0, 0}, c1[3] = {1, 0, 0}, far0[3] = {5, 0, 0}, far1[3] = {6, 0, 0};
    const double p0[3] = {0, 0, 0}, p1[3] = {2, 2, 2};
    st_case("cross hull edge", a, b, seg, GR_SEG_EDGE, 0, -1);
    st_case("through middle vertex", m0, m1, seg, GR_SEG_VERTEX, 2, -1);
    st_case("collinear overlap", c0, c1, seg, GR_SEG_COPLANAR, -1, 1);
    st_case("collinear apart", far0, far1, seg, GR_SEG_MISS, -1, -1);
    st_case("point triangle hit", p0, p1, pt, GR_SEG_VERTEX, 0, -1);
    st_case("point triangle miss", a, b, pt, GR_SEG_MISS, -1, -1);
    st_case("endpoint on hull", c1, m0, seg, GR_SEG_EDGE, 0, 0);
}

static void test_ulp(void)
{
    /* through the plane z = 1 at a point of edge 0 (y = 1), then one ulp
     * off to each side */
    const double t[9] = {0, 1, 1, 2, 1, 1, 0, 3, 1};
    double p[3] = {0.5, 1, 0}, q[3] = {0.5, 1, 2};
    st_case("edge exact", p, q, t, GR_SEG_EDGE, 0, -1);
    p[1] = q[1] = nextafter(1.0, 0.0);
    st_case("edge ulp out", p, q, t, GR_SEG_MISS, -1, -1);
    p[1] = q[1] = nextafter(1.0, 2.0);
    st_case("edge ulp in", p, q, t, GR_SEG_INTERIOR, -1, -1);
    /* endpoint on the plane, then one ulp short */
    p[1] = q[1] = 1.5;
    q[2] = 1;
    st_case("touch", p, q, t, GR_SEG_INTERIOR, -1, 1);
    q[2] = nextafter(1.0, 0.0);
    st_case("touch ulp short", p, q, t, GR_SEG_MISS, -1, -1);
    /* coplanar, then tilted by one ulp at one end */
    {
        double a[3] = {0.5, 1.5, 1}, b[3] = {3, 1.5, 1};
        st_case("coplanar", a, b, t, GR_SEG_COPLANAR, -1, 0);
        b[2] = nextafter(1.0, 2.0);
        st_case("tilted ulp", a, b, t, GR_SEG_INTERIOR, -1, 0);
    }
}

static void st_grid_run(int side, long n, int transform)
{
    long it, bad = 0, nhit = 0;
    for (it = 0; it < n && !bad; it++) {
        oracle_ll P[3], Q[3], T[9];
        double p[3], q[3], t[9], sc = 1, off = 0, tol;
        gr_seg_hit h;
        int k, kind, feature, seg_end, deg;
        for (k = 0; k < 3; k++) {
            P[k] = st_rand() % (unsigned)side;
            Q[k] = st_rand() % (unsigned)side;
        }
        for (k = 0; k < 9; k++)
            T[k] = st_rand() % (unsigned)side;
        if (transform) {
            sc = ldexp(1.0, (int)(st_rand() % 81) - 40);
            off = (double)((int)(st_rand() % 2001) - 1000);
        }
        for (k = 0; k < 3; k++) {
            p[k] = ((double)P[k] + off) * sc;
            q[k] = ((double)Q[k] + off) * sc;
        }
        for (k = 0; k < 9; k++)
            t[k] = ((double)T[k] + off) * sc;
        tol = 1e-12 * (fabs(off) + side) * sc;
        kind = oracle_seg_tri(P, Q, T, &feature, &seg_end);
        deg = oracle_degenerate(T);
        gr_seg_tri(p, q, t, &h);
        nhit += kind != GR_SEG_MISS;
        if (deg)
            bad += (h.kind == GR_SEG_MISS) != (kind == GR_SEG_MISS);
        else
            bad += h.kind != kind || h.seg_end != seg_end ||
                   ((kind == GR_SEG_EDGE || kind == GR_SEG_VERTEX) && h.feature != feature);
        bad += st_validate(p, q, t, &h, tol) != 0;
        if (it % 8 == 0)
            bad += st_invariance(p, q, t, &h, !deg) != 0;
        if (bad) {
            printf("grid failure: p %lld %lld %lld q %lld %lld %lld t", P[0], P[1], P[2], Q[0], Q[1],
                   Q[2]);
            for (k = 0; k < 9; k++)
                printf(" %lld", T[k]);
            printf(" oracle %d %d %d got %d %d %d\n", kind, feature, seg_end, h.kind, h.feature,
                   h.seg_end);
        }
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK(nhit > 0 && nhit < n);
}

static void test_grid3(void)
{
    st_grid_run(3, 300000, 0);
}
static void test_grid5_scaled(void)
{
    st_grid_run(5, 300000, 1);
}

int main(void)
{
    GR_RUN(test_kinds);
    GR_RUN(test_degenerate_tri);
    GR_RUN(test_ulp);
    GR_RUN(test_grid3);
    GR_RUN(test_grid5_scaled);
    return gr_test_end("test_segtri");
}
