/* test_tritri.c - gr_tri_tri_overlap and gr_tri_tri_intersect: hand cases
 * (coplanar, shared vertex/edge, vertex on edge, edge on edge, one-ulp near
 * misses), invariance under swapping, cyclic permutation and flipping,
 * labels and constructed points checked against both triangles, and random
 * integer-grid pairs against the exact separating-axis oracle. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "harness.h"
#include "graft.h"
#include "tri_oracle.h"

static unsigned long long tt_rng = 0x9e3779b97f4a7c15ULL;
static unsigned tt_rand(void)
{
    tt_rng ^= tt_rng >> 12;
    tt_rng ^= tt_rng << 25;
    tt_rng ^= tt_rng >> 27;
    return (unsigned)((tt_rng * 2685821657736338717ULL) >> 32);
}
static double tt_unif(void)
{
    return tt_rand() / 4294967296.0;
}

static double tt_scale(const double *t1, const double *t2)
{
    double s = 0;
    int k;
    for (k = 0; k < 9; k++) {
        if (fabs(t1[k]) > s) s = fabs(t1[k]);
        if (fabs(t2[k]) > s) s = fabs(t2[k]);
    }
    return s > 0 ? s : 1;
}

static double tt_dist_tri(const double *p, const double *t)
{
    double o[3];
    return gr_closest_point_tri(p, t, o);
}

static double tt_dist_seg(const double *p, const double *a, const double *b)
{
    double t[9], o[3];
    memcpy(t, a, 3 * sizeof(double));
    memcpy(t + 3, b, 3 * sizeof(double));
    memcpy(t + 6, b, 3 * sizeof(double));
    return gr_closest_point_tri(p, t, o);
}

/* Every point lies on both triangles and on the feature it is labeled
 * with; returns the number of violations. */
static int tt_validate(const double *t1, const double *t2, const gr_tri_isect *r, double tol)
{
    int i, bad = 0;
    if (r->npt < 0 || r->npt > 6)
        return 1;
    if ((r->kind == GR_ISECT_NONE) != (r->npt == 0) || (r->kind == GR_ISECT_POINT) != (r->npt == 1) ||
        (r->kind == GR_ISECT_SEGMENT) != (r->npt == 2) || (r->kind == GR_ISECT_POLYGON) != (r->npt >= 3))
        bad++;
    for (i = 0; i < r->npt; i++) {
        const gr_isect_point *p = &r->pt[i];
        const double *t = p->tri == 0 ? t1 : t2;
        if (tt_dist_tri(p->xyz, t1) > tol || tt_dist_tri(p->xyz, t2) > tol)
            bad++;
        if (p->tri != 0 && p->tri != 1) {
            bad++;
            continue;
        }
        if (p->feature >= 3 && p->feature <= 5) {
            const double *v = t + 3 * (p->feature - 3);
            if (memcmp(v, p->xyz, 3 * sizeof(double)) != 0)
                bad++;
        } else if (p->feature >= 0 && p->feature <= 2) {
            int k = p->feature;
            if (tt_dist_seg(p->xyz, t + 3 * k, t + 3 * ((k + 1) % 3)) > tol)
                bad++;
        } else {
            bad++;
        }
    }
    return bad;
}

/* Same point sets up to order (within tol). */
static int tt_same_sets(const gr_tri_isect *a, const gr_tri_isect *b, double tol)
{
    int i, j;
    if (a->kind != b->kind || a->npt != b->npt)
        return 0;
    for (i = 0; i < a->npt; i++) {
        int found = 0;
        for (j = 0; j < b->npt && !found; j++)
            found = fabs(a->pt[i].xyz[0] - b->pt[j].xyz[0]) <= tol &&
                    fabs(a->pt[i].xyz[1] - b->pt[j].xyz[1]) <= tol &&
                    fabs(a->pt[i].xyz[2] - b->pt[j].xyz[2]) <= tol;
        if (!found)
            return 0;
    }
    return 1;
}

/* Vertex order variant v of t: 0..2 cyclic shifts, 3..5 the same flipped. */
static void tt_perm(const double *t, int v, double *o)
{
    static const int perm[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
    int i;
    for (i = 0; i < 3; i++)
        memcpy(o + 3 * i, t + 3 * perm[v][i], 3 * sizeof(double));
}

/* Check all invariances of one pair; returns the number of violations. */
static int tt_invariance(const double *t1, const double *t2, const gr_tri_isect *ref, double tol)
{
    int v1, v2, bad = 0;
    for (v1 = 0; v1 < 6; v1++)
        for (v2 = 0; v2 < 6; v2++) {
            double a[9], b[9];
            gr_tri_isect r;
            tt_perm(t1, v1, a);
            tt_perm(t2, v2, b);
            gr_tri_tri_intersect(a, b, &r);
            bad += !tt_same_sets(ref, &r, tol);
            bad += gr_tri_tri_overlap(a, b) != (ref->kind != GR_ISECT_NONE);
            gr_tri_tri_intersect(b, a, &r);
            bad += !tt_same_sets(ref, &r, tol);
            bad += gr_tri_tri_overlap(b, a) != (ref->kind != GR_ISECT_NONE);
        }
    return bad;
}

/* Run one case: expected kind and point count, full checks. */
static void tt_case(const char *name, const double *t1, const double *t2, int kind, int npt)
{
    gr_tri_isect r;
    double tol = 1e-12 * tt_scale(t1, t2);
    gr_tri_tri_intersect(t1, t2, &r);
    if (r.kind != kind || r.npt != npt) {
        printf("case %s: kind %d npt %d, expected %d %d\n", name, r.kind, r.npt, kind, npt);
        gr_test_fail(__FILE__, __LINE__, name);
        return;
    }
    GR_CHECK_EQ(gr_tri_tri_overlap(t1, t2), kind != GR_ISECT_NONE);
    GR_CHECK_EQ(tt_validate(t1, t2, &r, tol), 0);
    GR_CHECK_EQ(tt_invariance(t1, t2, &r, tol), 0);
}

static const double tt_T1[9] = {0, 0, 0, 4, 0, 0, 0, 4, 0};

static void test_transversal(void)
{
    const double t2[9] = {1, 1, -1, 1, 1, 1, 1, 5, 0};
    const double t3[9] = {1, 1, -1, 1, 1, 1, 1, 3, 0};
    gr_tri_isect r;
    tt_case("transversal", tt_T1, t2, GR_ISECT_SEGMENT, 2);
    /* one end: t2's edge 0 pierces t1; the other: t1's edge 1 pierces t2 */
    gr_tri_tri_intersect(tt_T1, t2, &r);
    GR_CHECK((r.pt[0].tri == 1 && r.pt[0].feature == 0 && r.pt[1].tri == 0 && r.pt[1].feature == 1) ||
             (r.pt[1].tri == 1 && r.pt[1].feature == 0 && r.pt[0].tri == 0 && r.pt[0].feature == 1));
    /* t3's vertex 2 lies on t1's edge 1: the end is labeled with the vertex */
    tt_case("vertex end", tt_T1, t3, GR_ISECT_SEGMENT, 2);
    gr_tri_tri_intersect(tt_T1, t3, &r);
    GR_CHECK((r.pt[0].tri == 1 && r.pt[0].feature == 5) || (r.pt[1].tri == 1 && r.pt[1].feature == 5));
    {
        const double far[9] = {1, 1, 1, 2, 1, 1, 1, 2, 1};
        tt_case("parallel", tt_T1, far, GR_ISECT_NONE, 0);
    }
}

static void test_touching(void)
{
    const double shared_v[9] = {0, 0, 0, 0, 0, 1, -1, -1, 1};
    const double shared_e[9] = {0, 0, 0, 4, 0, 0, 0, 0, 1};
    const double v_on_e[9] = {2, 0, 0, 0, -1, 1, 3, -1, 1};
    const double e_on_e[9] = {2, 0, -1, 2, 0, 1, 2, -1, 0};
    const double v_on_f[9] = {1, 1, 0, 0, 0, 1, 4, 0, 1};
    gr_tri_isect r;
    tt_case("shared vertex", tt_T1, shared_v, GR_ISECT_POINT, 1);
    gr_tri_tri_intersect(tt_T1, shared_v, &r);
    GR_CHECK(r.pt[0].feature == 3); /* vertex 0 of either */
    tt_case("shared edge", tt_T1, shared_e, GR_ISECT_SEGMENT, 2);
    tt_case("vertex on edge", tt_T1, v_on_e, GR_ISECT_POINT, 1);
    gr_tri_tri_intersect(tt_T1, v_on_e, &r);
    GR_CHECK(r.pt[0].tri == 1 && r.pt[0].feature == 3);
    tt_case("edge on edge", tt_T1, e_on_e, GR_ISECT_POINT, 1);
    gr_tri_tri_intersect(tt_T1, e_on_e, &r);
    GR_CHECK(r.pt[0].tri == 0 && r.pt[0].feature == 0);
    tt_case("vertex on face", tt_T1, v_on_f, GR_ISECT_POINT, 1);
    {
        /* an edge of t2 lying in t1's plane, crossing t1 */
        const double e_in[9] = {-1, 1, 0, 5, 1, 0, 1, 1, 3};
        tt_case("edge in plane", tt_T1, e_in, GR_ISECT_SEGMENT, 2);
    }
}

static void test_coplanar(void)
{
    const double a[9] = {0, 0, 0, 6, 0, 0, 3, 6, 0};
    const double star[9] = {0, 4, 0, 6, 4, 0, 3, -2, 0};
    const double away[9] = {10, 0, 0, 16, 0, 0, 13, 6, 0};
    const double b[9] = {0, 0, 0, 2, 0, 0, 0, 2, 0};
    const double near_box[9] = {2, 2, 0, 1.1, 2, 0, 2, 1.1, 0};
    const double inside[9] = {2, 1, 0, 4, 1, 0, 3, 3, 0};
    const double edge_opp[9] = {0, 0, 0, 6, 0, 0, 3, -6, 0};
    const double vtx[9] = {6, 0, 0, 8, 0, 0, 8, 1, 0};
    const double same_tri[9] = {3, 6, 0, 0, 0, 0, 6, 0, 0};
    double tilt1[9], tilt2[9];
    int i;
    tt_case("star of David", a, star, GR_ISECT_POLYGON, 6);
    tt_case("coplanar apart", a, away, GR_ISECT_NONE, 0);
    tt_case("coplanar boxes overlap", b, near_box, GR_ISECT_NONE, 0);
    tt_case("coplanar inside", a, inside, GR_ISECT_POLYGON, 3);
    tt_case("coplanar shared edge", a, edge_opp, GR_ISECT_SEGMENT, 2);
    tt_case("coplanar vertex", a, vtx, GR_ISECT_POINT, 1);
    tt_case("identical", a, same_tri, GR_ISECT_POLYGON, 3);
    /* the same in a tilted plane: (x, y, 0) -> (x, y, x + 2y) */
    for (i = 0; i < 3; i++) {
        tilt1[3 * i] = a[3 * i];
        tilt1[3 * i + 1] = a[3 * i + 1];
        tilt1[3 * i + 2] = a[3 * i] + 2 * a[3 * i + 1];
        tilt2[3 * i] = star[3 * i];
        tilt2[3 * i + 1] = star[3 * i + 1];
        tilt2[3 * i + 2] = star[3 * i] + 2 * star[3 * i + 1];
    }
    tt_case("tilted star", tilt1, tilt2, GR_ISECT_POLYGON, 6);
    {
        /* the polygon is convex, in t1's rotation sense */
        gr_tri_isect r;
        int k, bad = 0;
        gr_tri_tri_intersect(tilt1, tilt2, &r);
        for (k = 0; k < r.npt; k++) {
            const double *p = r.pt[k].xyz, *q = r.pt[(k + 1) % r.npt].xyz,
                         *s = r.pt[(k + 2) % r.npt].xyz;
            double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            double v[3] = {s[0] - q[0], s[1] - q[1], s[2] - q[2]};
            /* t1 normal is (-1, -2, 1) times positive: z component of u x v */
            bad += u[0] * v[1] - u[1] * v[0] <= 0;
        }
        GR_CHECK_EQ(bad, 0);
    }
}

static void test_degenerate(void)
{
    const double t2[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
    const double seg_v[9] = {0, 0, -1, 0, 0, 1, 0, 0, 0};   /* collinear, middle vertex */
    const double seg_in[9] = {-2, 0, 0, 2, 0, 0, 0, 0, 0}; /* in the plane, across */
    const double seg_off[9] = {5, 5, -1, 5, 5, 1, 5, 5, 0};
    const double pt_in[9] = {0.25, 0, 0, 0.25, 0, 0, 0.25, 0, 0};
    const double pt_off[9] = {0.25, 0, 1, 0.25, 0, 1, 0.25, 0, 1};
    const double pt_v[9] = {0, 1, 0, 0, 1, 0, 0, 1, 0};
    const double s1[9] = {-1, 0, 0, 1, 0, 0, 1, 0, 0};
    const double s2[9] = {0, -1, 0, 0, 1, 0, 0, 0, 0};
    const double s3[9] = {0, 0, 0, 3, 0, 0, 2, 0, 0};
    const double s4[9] = {0, 1, 0, 0, 2, 0, 0, 2, 0};
    tt_case("segment through", seg_v, t2, GR_ISECT_POINT, 1);
    tt_case("segment in plane", seg_in, t2, GR_ISECT_SEGMENT, 2);
    tt_case("segment off", seg_off, t2, GR_ISECT_NONE, 0);
    tt_case("point in", pt_in, t2, GR_ISECT_POINT, 1);
    tt_case("point off", pt_off, t2, GR_ISECT_NONE, 0);
    tt_case("point at vertex", pt_v, t2, GR_ISECT_POINT, 1);
    tt_case("segments crossing", s1, s2, GR_ISECT_POINT, 1);
    tt_case("segments collinear", s1, s3, GR_ISECT_SEGMENT, 2);
    tt_case("segments apart", s1, s4, GR_ISECT_NONE, 0);
    tt_case("point point", pt_in, pt_in, GR_ISECT_POINT, 1);
}

static void test_ulp(void)
{
    double t1[9] = {0, 0, 1, 1, 0, 1, 0, 1, 1};
    double t2[9] = {0.25, 0.375, 1, 0, 0, 3, 1, 0, 3};
    double e1[9] = {0, 1, 0, 1, 1, 0, 0, 2, 0};
    double e2[9] = {0.5, 1, -1, 0.5, 1, 1, 0.5, 0, 0};
    double c1[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    double c2[9] = {1, 0, 0, 2, 0, 0, 2, 1, 0};
    /* vertex of t2 on t1's face, then one ulp above and below */
    tt_case("vertex touch", t1, t2, GR_ISECT_POINT, 1);
    t2[2] = nextafter(1.0, 2.0);
    tt_case("vertex ulp above", t1, t2, GR_ISECT_NONE, 0);
    t2[2] = nextafter(1.0, 0.0);
    tt_case("vertex ulp below", t1, t2, GR_ISECT_SEGMENT, 2);
    /* edge of t2 touching edge 0 of t1, then one ulp off and in */
    tt_case("edge touch", e1, e2, GR_ISECT_POINT, 1);
    e2[1] = e2[4] = nextafter(1.0, 0.0);
    e2[7] = e2[1] - 1;
    tt_case("edge ulp off", e1, e2, GR_ISECT_NONE, 0);
    e2[1] = e2[4] = nextafter(1.0, 2.0);
    e2[7] = e2[1] - 1;
    tt_case("edge ulp in", e1, e2, GR_ISECT_SEGMENT, 2);
    /* coplanar vertex touching, one ulp apart and overlapping */
    tt_case("coplanar touch", c1, c2, GR_ISECT_POINT, 1);
    c2[0] = nextafter(1.0, 2.0);
    tt_case("coplanar ulp apart", c1, c2, GR_ISECT_NONE, 0);
    c2[0] = nextafter(1.0, 0.0);
    tt_case("coplanar ulp overlap", c1, c2, GR_ISECT_POLYGON, 3);
    /* coplanar-ness itself decided to the ulp */
    {
        double c3[9] = {0.5, 0.25, 0, 3, 3, 0, 3, -3, 0};
        tt_case("coplanar poke", c1, c3, GR_ISECT_POLYGON, 4);
        c3[5] = 0x1p-100; /* lift vertex 1: only edge 2-0 stays in the plane */
        tt_case("tilted poke", c1, c3, GR_ISECT_SEGMENT, 2);
    }
}

/* Random pairs on an integer grid against the oracle. */
static void tt_grid_run(int side, long n, int transform)
{
    long it, bad_overlap = 0, bad_kind = 0, bad_valid = 0, bad_inv = 0, hits = 0;
    for (it = 0; it < n; it++) {
        oracle_ll A[9], B[9];
        double t1[9], t2[9], sc = 1, off = 0;
        gr_tri_isect r;
        int k, want, cop;
        for (k = 0; k < 9; k++) {
            A[k] = (oracle_ll)(tt_rand() % (unsigned)side);
            B[k] = (oracle_ll)(tt_rand() % (unsigned)side);
        }
        /* an exact power-of-two scale and integer offset keep the problem */
        if (transform) {
            sc = ldexp(1.0, (int)(tt_rand() % 81) - 40);
            off = (double)((int)(tt_rand() % 2001) - 1000);
        }
        for (k = 0; k < 9; k++) {
            t1[k] = ((double)A[k] + off) * sc;
            t2[k] = ((double)B[k] + off) * sc;
        }
        want = oracle_overlap(A, B);
        hits += want;
        bad_overlap += gr_tri_tri_overlap(t1, t2) != want;
        gr_tri_tri_intersect(t1, t2, &r);
        cop = oracle_orient3d(A, A + 3, A + 6, B) == 0 && oracle_orient3d(A, A + 3, A + 6, B + 3) == 0 &&
              oracle_orient3d(A, A + 3, A + 6, B + 6) == 0 && oracle_orient3d(B, B + 3, B + 6, A) == 0 &&
              oracle_orient3d(B, B + 3, B + 6, A + 3) == 0 && oracle_orient3d(B, B + 3, B + 6, A + 6) == 0;
        bad_kind += (r.kind != GR_ISECT_NONE) != want || (r.kind == GR_ISECT_POLYGON && !cop);
        bad_valid += tt_validate(t1, t2, &r, 1e-12 * tt_scale(t1, t2)) != 0;
        if (it % 16 == 0)
            bad_inv += tt_invariance(t1, t2, &r, 1e-12 * tt_scale(t1, t2)) != 0;
        if ((bad_overlap || bad_kind || bad_valid || bad_inv) && it < 1000000) {
            printf("grid failure at %ld: t1", it);
            for (k = 0; k < 9; k++)
                printf(" %lld", A[k]);
            printf(" t2");
            for (k = 0; k < 9; k++)
                printf(" %lld", B[k]);
            printf(" oracle %d overlap %d kind %d npt %d\n", want, gr_tri_tri_overlap(t1, t2), r.kind,
                   r.npt);
            break;
        }
    }
    GR_CHECK_EQ(bad_overlap, 0);
    GR_CHECK_EQ(bad_kind, 0);
    GR_CHECK_EQ(bad_valid, 0);
    GR_CHECK_EQ(bad_inv, 0);
    GR_CHECK(hits > 0 && hits < n);
}

static void test_grid3(void)
{
    tt_grid_run(3, 200000, 0);
}
static void test_grid4(void)
{
    tt_grid_run(4, 200000, 0);
}
static void test_grid6_scaled(void)
{
    tt_grid_run(6, 200000, 1);
}

/* Coplanar pairs in a tilted integer plane z = x + 2y + 1. */
static void test_grid_coplanar(void)
{
    long it, bad = 0;
    for (it = 0; it < 100000 && !bad; it++) {
        oracle_ll A[9], B[9];
        double t1[9], t2[9];
        gr_tri_isect r;
        int k, want;
        for (k = 0; k < 3; k++) {
            A[3 * k] = tt_rand() % 5;
            A[3 * k + 1] = tt_rand() % 5;
            A[3 * k + 2] = A[3 * k] + 2 * A[3 * k + 1] + 1;
            B[3 * k] = tt_rand() % 5;
            B[3 * k + 1] = tt_rand() % 5;
            B[3 * k + 2] = B[3 * k] + 2 * B[3 * k + 1] + 1;
        }
        for (k = 0; k < 9; k++) {
            t1[k] = (double)A[k];
            t2[k] = (double)B[k];
        }
        want = oracle_overlap(A, B);
        gr_tri_tri_intersect(t1, t2, &r);
        bad += gr_tri_tri_overlap(t1, t2) != want || (r.kind != GR_ISECT_NONE) != want;
        bad += tt_validate(t1, t2, &r, 1e-12 * tt_scale(t1, t2)) != 0;
        if (it % 8 == 0)
            bad += tt_invariance(t1, t2, &r, 1e-12 * tt_scale(t1, t2)) != 0;
    }
    GR_CHECK_EQ(bad, 0);
}

/* Random floating-point pairs: constructed points on both triangles to
 * 1e-12 relative. */
static void test_random_float(void)
{
    long it, nseg = 0, bad = 0;
    for (it = 0; it < 200000; it++) {
        double t1[9], t2[9];
        gr_tri_isect r;
        int k;
        for (k = 0; k < 9; k++) {
            t1[k] = tt_unif();
            t2[k] = tt_unif();
        }
        gr_tri_tri_intersect(t1, t2, &r);
        nseg += r.kind == GR_ISECT_SEGMENT;
        bad += (r.kind != GR_ISECT_NONE) != gr_tri_tri_overlap(t1, t2);
        bad += tt_validate(t1, t2, &r, 1e-12) != 0;
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK(nseg > 1000);
}

int main(void)
{
    GR_RUN(test_transversal);
    GR_RUN(test_touching);
    GR_RUN(test_coplanar);
    GR_RUN(test_degenerate);
    GR_RUN(test_ulp);
    GR_RUN(test_grid3);
    GR_RUN(test_grid4);
    GR_RUN(test_grid6_scaled);
    GR_RUN(test_grid_coplanar);
    GR_RUN(test_random_float);
    return gr_test_end("test_tritri");
}
