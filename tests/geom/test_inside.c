/* test_inside.c - winding number, exact ray parity and signed distance on
 * triangulated cubes (coarse, finely subdivided, with a face missing), a
 * sphere-like closed mesh, and constructed rays through an edge and a
 * vertex. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "core/ctx.h"
#include "geom/inside.h"
#include "geom/octree.h"

/* Far-field error bound of the accelerated winding number (beta = 2 with
 * second-moment terms: about 1e-2 in the worst case, a point at the centre
 * of a subdivided cube; 2e-3 on smooth surfaces). */
#define WN_TOL 1.5e-2

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;

static double urand(void) /* xorshift64*, [0,1) */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (double)((rng_state * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct surf {
    int32_t nnode, ntri;
    double *xyz;
    int32_t *tri;
} surf;

static void surf_free(surf *s)
{
    free(s->xyz);
    free(s->tri);
    memset(s, 0, sizeof *s);
}

/* Unit cube [0,1]^3, each face an n x n grid of squares cut in two, outward
 * right-hand normals; face `skip` (0..5, -1 none) left out.  Faces keep
 * their own copies of the border nodes (geometrically closed). */
static void cube_make(surf *s, int n, int skip)
{
    /* origin, u, v with u x v the outward normal */
    static const double f[6][9] = {
        {0, 0, 0, 0, 0, 1, 0, 1, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1},
        {0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 1, 0, 0, 0, 1, 1, 0, 0},
        {0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 1, 1, 0, 0, 0, 1, 0}};
    int face, i, j, a;
    int32_t nn = 0, nt = 0, m = n + 1;
    s->xyz = (double *)malloc(sizeof(double) * 3 * 6 * (size_t)(m * m));
    s->tri = (int32_t *)malloc(sizeof(int32_t) * 3 * 12 * (size_t)(n * n));
    for (face = 0; face < 6; face++) {
        int32_t base = nn;
        if (face == skip)
            continue;
        for (j = 0; j <= n; j++)
            for (i = 0; i <= n; i++) {
                for (a = 0; a < 3; a++)
                    s->xyz[3 * nn + a] = f[face][a] + f[face][3 + a] * i / n +
                                         f[face][6 + a] * j / n;
                nn++;
            }
        for (j = 0; j < n; j++)
            for (i = 0; i < n; i++) {
                int32_t p00 = base + j * m + i, p10 = p00 + 1, p01 = p00 + m, p11 = p01 + 1;
                int32_t *t = s->tri + 3 * nt;
                t[0] = p00, t[1] = p10, t[2] = p11;
                t[3] = p00, t[4] = p11, t[5] = p01;
                nt += 2;
            }
    }
    s->nnode = nn;
    s->ntri = nt;
}

/* The cube [-1,1]^3 (n x n per face) with its nodes pushed onto the unit
 * sphere: a closed, convex, outward surface. */
static void sphere_make(surf *s, int n)
{
    int32_t i;
    cube_make(s, n, -1);
    for (i = 0; i < s->nnode; i++) {
        double *x = s->xyz + 3 * i, r;
        x[0] = 2 * x[0] - 1, x[1] = 2 * x[1] - 1, x[2] = 2 * x[2] - 1;
        r = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        x[0] /= r, x[1] /= r, x[2] /= r;
    }
}

static void tri_xyz(const surf *s, int32_t i, double v[9])
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(v + 3 * k, s->xyz + 3 * s->tri[3 * i + k], 3 * sizeof(double));
}

/* Six times the enclosed volume (divergence theorem): > 0 when outward. */
static double surf_volume6(const surf *s)
{
    double sum = 0;
    int32_t i;
    for (i = 0; i < s->ntri; i++) {
        double v[9];
        tri_xyz(s, i, v);
        sum += v[0] * (v[4] * v[8] - v[5] * v[7]) - v[1] * (v[3] * v[8] - v[5] * v[6]) +
               v[2] * (v[3] * v[7] - v[4] * v[6]);
    }
    return sum;
}

/* Brute-force winding number, Van Oosterom-Strackee on every triangle. */
static double winding_brute(const surf *s, const double p[3])
{
    double sum = 0;
    int32_t i;
    for (i = 0; i < s->ntri; i++) {
        double v[9], a[3], b[3], c[3], la, lb, lc, det, den;
        int k;
        tri_xyz(s, i, v);
        for (k = 0; k < 3; k++)
            a[k] = v[k] - p[k], b[k] = v[3 + k] - p[k], c[k] = v[6 + k] - p[k];
        la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
              a[2] * (b[0] * c[1] - b[1] * c[0]);
        den = la * lb * lc + (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * lc +
              (a[0] * c[0] + a[1] * c[1] + a[2] * c[2]) * lb +
              (b[0] * c[0] + b[1] * c[1] + b[2] * c[2]) * la;
        sum += 2 * atan2(det, den);
    }
    return sum / (4 * 3.14159265358979323846);
}

/* A tree with the winding expansion (gr_octree_prepare_winding). */
static gr_octree *build(gr_ctx *ctx, const surf *s)
{
    gr_octree *t = NULL;
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s->xyz, s->tri, s->ntri, &t));
    if (t)
        GR_CHECK_OK(ctx, gr_octree_prepare_winding(ctx, t));
    return t;
}

static void rand_in(double p[3], double lo, double hi)
{
    int a;
    for (a = 0; a < 3; a++)
        p[a] = lo + (hi - lo) * urand();
}

static int in_unit_cube(const double p[3])
{
    return p[0] > 0 && p[0] < 1 && p[1] > 0 && p[1] < 1 && p[2] > 0 && p[2] < 1;
}

static void test_cube_orientation(void)
{
    surf s;
    cube_make(&s, 1, -1);
    GR_CHECK_EQ(s.ntri, 12);
    GR_CHECK_NEAR(surf_volume6(&s), 6.0, 1e-12);
    surf_free(&s);
    sphere_make(&s, 8);
    GR_CHECK(surf_volume6(&s) > 6 * 4.0);
    surf_free(&s);
}

static void test_winding_coarse_cube(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    int q;
    double on_face[3] = {1, 0.3, 0.7}, on_diag[3] = {0.4, 0.4, 1}, w;
    gr_ctx_create(&ctx);
    cube_make(&s, 1, -1);
    t = build(ctx, &s);
    for (q = 0; q < 200; q++) {
        double p[3];
        rand_in(p, -1, 2);
        w = gr_winding_number(t, p);
        GR_CHECK_NEAR(w, in_unit_cube(p) ? 1.0 : 0.0, 1e-12);
    }
    GR_CHECK_NEAR(gr_winding_number(t, on_face), 0.5, 1e-12);
    GR_CHECK_NEAR(gr_winding_number(t, on_diag), 0.5, 1e-12); /* on two triangles' edge */
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

static void test_winding_fine_cube(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    int q;
    double maxerr = 0, on_face[3] = {1, 0.3, 0.7};
    gr_ctx_create(&ctx);
    cube_make(&s, 32, -1); /* 12288 triangles: far nodes by expansion */
    t = build(ctx, &s);
    for (q = 0; q < 300; q++) {
        double p[3], w, wb;
        rand_in(p, -0.5, 1.5);
        if (q % 3 == 0) { /* close to a face */
            p[q % 2] = q % 4 < 2 ? 1e-6 : 1 - 1e-6;
            if (q % 5 == 0)
                p[q % 2] = 1 + 1e-6;
        }
        w = gr_winding_number(t, p);
        wb = winding_brute(&s, p);
        GR_CHECK_NEAR(w, in_unit_cube(p) ? 1.0 : 0.0, WN_TOL);
        if (fabs(w - wb) > maxerr)
            maxerr = fabs(w - wb);
    }
    GR_CHECK(maxerr < WN_TOL);
    GR_CHECK(maxerr > 0); /* the far-field expansion was used */
    GR_CHECK_NEAR(gr_winding_number(t, on_face), 0.5, WN_TOL);
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

static void test_winding_open_cube(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    double c[3] = {0.5, 0.5, 0.5};
    int n;
    gr_ctx_create(&ctx);
    for (n = 1; n <= 32; n *= 32) {
        cube_make(&s, n, 5); /* no top face */
        t = build(ctx, &s);
        GR_CHECK_NEAR(gr_winding_number(t, c), 5.0 / 6.0, n == 1 ? 1e-12 : WN_TOL);
        gr_octree_free(ctx, t);
        surf_free(&s);
    }
    gr_ctx_destroy(ctx);
}

static void test_parity_cube(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    int q, bad = 0;
    static const double on[][3] = {
        {1, 0.3, 0.7}, {0.3, 0, 0.9}, {1, 0.5, 0}, {0, 0, 0}, {1, 1, 1},
        {0.5, 0.5, 1}, {0.1, 0.1, 1}, {0.2, 1, 0.3}};
    double p[3];
    gr_ctx_create(&ctx);
    cube_make(&s, 4, -1);
    t = build(ctx, &s);
    for (q = 0; q < 1000; q++) {
        rand_in(p, -0.5, 1.5);
        bad += gr_point_inside(t, p) != in_unit_cube(p);
    }
    GR_CHECK_EQ(bad, 0);
    for (q = 0; q < (int)(sizeof on / sizeof on[0]); q++)
        GR_CHECK_EQ(gr_point_inside(t, on[q]), -1);
    for (q = 0; q < s.nnode; q++)
        bad += gr_point_inside(t, s.xyz + 3 * q) != -1;
    GR_CHECK_EQ(bad, 0);
    /* exactly one ulp-ish off a face */
    p[0] = 1 + ldexp(1, -40), p[1] = 0.3, p[2] = 0.7;
    GR_CHECK_EQ(gr_point_inside(t, p), 0);
    p[0] = 1 - ldexp(1, -40);
    GR_CHECK_EQ(gr_point_inside(t, p), 1);
    p[0] = 0.25, p[1] = 0.5, p[2] = 0.75; /* grid-aligned, inside */
    GR_CHECK_EQ(gr_point_inside(t, p), 1);
    p[0] = 3;
    GR_CHECK_EQ(gr_point_inside(t, p), 0);
    p[0] = (double)NAN;
    GR_CHECK_EQ(gr_point_inside(t, p), GR_EINVAL);
    GR_CHECK_EQ(gr_point_inside(NULL, p), GR_EINVAL);
    GR_CHECK(gr_winding_number(NULL, p) != gr_winding_number(NULL, p)); /* NaN */
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

static void test_parity_sphere(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    int q, bad = 0, badw = 0, nin = 0;
    gr_ctx_create(&ctx);
    sphere_make(&s, 16); /* 3072 triangles */
    t = build(ctx, &s);
    for (q = 0; q < 2000; q++) {
        double p[3], r, w;
        int in;
        rand_in(p, -1.3, 1.3);
        r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        in = gr_point_inside(t, p);
        w = gr_winding_number(t, p);
        nin += in == 1;
        bad += in != (w >= 0.5);
        badw += fabs(w - (in == 1)) > WN_TOL;
        if (r < 0.98 || r > 1.0)
            bad += in != (r < 1.0);
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK_EQ(badw, 0);
    GR_CHECK(nin > 350); /* about 4.19 / 17.6 of 2000 */
    for (q = 0; q < s.nnode; q += 7)
        bad += gr_point_inside(t, s.xyz + 3 * q) != -1;
    GR_CHECK_EQ(bad, 0);
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

/* Outward faces of tetrahedron x[0..3]. */
static void tet_surf(surf *s, const double x[12])
{
    static const int32_t pos[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    double a[3], b[3], c[3], det;
    int k;
    s->nnode = 4;
    s->ntri = 4;
    s->xyz = (double *)malloc(sizeof(double) * 12);
    s->tri = (int32_t *)malloc(sizeof(int32_t) * 12);
    memcpy(s->xyz, x, sizeof(double) * 12);
    memcpy(s->tri, pos, sizeof pos);
    for (k = 0; k < 3; k++)
        a[k] = x[3 + k] - x[k], b[k] = x[6 + k] - x[k], c[k] = x[9 + k] - x[k];
    det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0]);
    if (det < 0)
        for (k = 0; k < 4; k++) { /* flip every face */
            int32_t tmp = s->tri[3 * k + 1];
            s->tri[3 * k + 1] = s->tri[3 * k + 2];
            s->tri[3 * k + 2] = tmp;
        }
}

/* The first ray from the origin runs along the integer direction d0 (exact
 * multiples of it are exact doubles): put an edge, then a vertex, of a
 * tetrahedron around the origin exactly on it. */
static void test_reshoot_edge_vertex(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    double o[3] = {0, 0, 0}, q[3], e[3], x[12], far[3];
    int k;
    gr_ctx_create(&ctx);
    /* edge: A, B = e +- w; C, D = -e +- (0,0,1/2); centroid = origin */
    {
        surf probe;
        cube_make(&probe, 1, -1); /* any tree: the direction does not depend on it */
        t = build(ctx, &probe);
        gr_inside_ray(t, o, 0, q);
        gr_octree_free(ctx, t);
        surf_free(&probe);
    }
    { /* q = 2^j d0: scale it exactly to a largest component in [1/2, 1) */
        int ex;
        double m = fabs(q[0]) > fabs(q[1]) ? fabs(q[0]) : fabs(q[1]);
        (void)frexp(fabs(q[2]) > m ? fabs(q[2]) : m, &ex);
        for (k = 0; k < 3; k++)
            e[k] = ldexp(q[k], -ex);
    }
    GR_CHECK(fabs(e[0]) > 0.3 && fabs(e[0]) < 1.0);
    x[0] = e[0] + 0.25, x[1] = e[1] - 0.25, x[2] = e[2];
    x[3] = e[0] - 0.25, x[4] = e[1] + 0.25, x[5] = e[2];
    x[6] = -e[0], x[7] = -e[1], x[8] = -e[2] + 0.5;
    x[9] = -e[0], x[10] = -e[1], x[11] = -e[2] - 0.5;
    tet_surf(&s, x);
    t = build(ctx, &s);
    gr_inside_ray(t, o, 0, q);
    GR_CHECK_EQ(gr_inside_parity(t, o, q), -1); /* meets edge AB exactly */
    GR_CHECK_EQ(gr_point_inside(t, o), 1);
    GR_CHECK_NEAR(gr_winding_number(t, o), 1.0, 1e-12);
    far[0] = -2 * e[0], far[1] = -2 * e[1], far[2] = -2 * e[2]; /* outside, same line */
    gr_inside_ray(t, far, 0, q);
    GR_CHECK_EQ(gr_inside_parity(t, far, q), -1);
    GR_CHECK_EQ(gr_point_inside(t, far), 0);
    gr_octree_free(ctx, t);
    surf_free(&s);
    /* vertex: A = e, B, C, D with the origin inside */
    memcpy(x, e, sizeof e);
    x[3] = -2, x[4] = 0, x[5] = -1;
    x[6] = 0, x[7] = -2, x[8] = -1;
    x[9] = -1, x[10] = -1, x[11] = 2;
    tet_surf(&s, x);
    t = build(ctx, &s);
    GR_CHECK_NEAR(gr_winding_number(t, o), 1.0, 1e-12);
    gr_inside_ray(t, o, 0, q);
    GR_CHECK_EQ(gr_inside_parity(t, o, q), -1);
    GR_CHECK_EQ(gr_point_inside(t, o), 1);
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

/* Zero-area triangles inside the solid on the first ray: re-shot, and the
 * winding number does not change. */
static void test_degenerate_inside(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s, c;
    double p[3] = {0.25, 0.25, 0.25}, q[3], e[3], d0[3];
    int k;
    int32_t n;
    gr_ctx_create(&ctx);
    cube_make(&c, 2, -1);
    t = build(ctx, &c);
    gr_inside_ray(t, p, 0, q);
    gr_octree_free(ctx, t);
    s.nnode = c.nnode + 4;
    s.ntri = c.ntri + 2;
    s.xyz = (double *)malloc(sizeof(double) * 3 * (size_t)s.nnode);
    s.tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)s.ntri);
    memcpy(s.xyz, c.xyz, sizeof(double) * 3 * (size_t)c.nnode);
    memcpy(s.tri, c.tri, sizeof(int32_t) * 3 * (size_t)c.ntri);
    { /* a point of the ray, exactly: p + 2^-m (q - p), inside the cube */
        int ex;
        double m = 0;
        for (k = 0; k < 3; k++) {
            d0[k] = q[k] - p[k];
            if (fabs(d0[k]) > m)
                m = fabs(d0[k]);
        }
        (void)frexp(m, &ex);
        for (k = 0; k < 3; k++)
            e[k] = p[k] + ldexp(d0[k], -ex - 3);
    }
    n = c.nnode;
    memcpy(s.xyz + 3 * n, e, sizeof e); /* collinear: e - h, e, e + h */
    memcpy(s.xyz + 3 * (n + 1), e, sizeof e);
    memcpy(s.xyz + 3 * (n + 2), e, sizeof e);
    s.xyz[3 * (n + 1)] -= 0.0009765625;
    s.xyz[3 * (n + 2)] += 0.0009765625;
    memcpy(s.xyz + 3 * (n + 3), e, sizeof e);
    s.tri[3 * c.ntri] = n + 1, s.tri[3 * c.ntri + 1] = n, s.tri[3 * c.ntri + 2] = n + 2;
    s.tri[3 * c.ntri + 3] = n, s.tri[3 * c.ntri + 4] = n + 3, s.tri[3 * c.ntri + 5] = n;
    t = build(ctx, &s);
    gr_inside_ray(t, p, 0, q);
    GR_CHECK_EQ(gr_inside_parity(t, p, q), -1);
    GR_CHECK_EQ(gr_point_inside(t, p), 1);
    GR_CHECK_EQ(gr_point_inside(t, e), -1); /* on the degenerate triangles */
    GR_CHECK_NEAR(gr_winding_number(t, p), 1.0, WN_TOL);
    gr_octree_free(ctx, t);
    surf_free(&s);
    surf_free(&c);
    gr_ctx_destroy(ctx);
}

static void test_signed_distance(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    surf s;
    int q, bad = 0, bads = 0;
    double v0[3];
    gr_ctx_create(&ctx);
    sphere_make(&s, 8);
    t = build(ctx, &s);
    for (q = 0; q < 400; q++) {
        double p[3], v[9], cp[3], best = HUGE_VAL, sd, r;
        int32_t i;
        rand_in(p, -1.5, 1.5);
        for (i = 0; i < s.ntri; i++) {
            double d;
            tri_xyz(&s, i, v);
            d = gr_closest_point_tri(p, v, cp);
            if (d < best)
                best = d;
        }
        sd = gr_signed_distance(t, p);
        r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        bad += fabs(sd) != best;
        if (r < 0.95 || r > 1.0)
            bads += (sd < 0) != (r < 1.0);
    }
    GR_CHECK_EQ(bad, 0);
    GR_CHECK_EQ(bads, 0);
    memcpy(v0, s.xyz, sizeof v0);
    GR_CHECK(gr_signed_distance(t, v0) == 0.0);
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

static void test_points_tree(void)
{
    gr_ctx *ctx;
    gr_octree *t;
    double x[6] = {0, 0, 0, 1, 1, 1}, p[3] = {0.5, 0.5, 0.5};
    gr_ctx_create(&ctx);
    GR_CHECK_OK(ctx, gr_octree_build_points(ctx, x, 2, &t));
    GR_CHECK_EQ(gr_point_inside(t, p), GR_EINVAL);
    GR_CHECK(gr_winding_number(t, p) != gr_winding_number(t, p));
    gr_octree_free(ctx, t);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, x, NULL, 0, &t));
    GR_CHECK_EQ(gr_point_inside(t, p), 0);
    GR_CHECK(gr_winding_number(t, p) == 0.0);
    gr_octree_free(ctx, t);
    gr_ctx_destroy(ctx);
}

/* The build leaves the winding expansion to gr_octree_prepare_winding:
 * before it the winding number is the exact sum (brute force to rounding),
 * after it the expansion, the same as a tree prepared right after its
 * build; a second prepare changes nothing; the batch prepares the tree
 * itself and then equals the single queries. */
static void test_winding_prepare(void)
{
    gr_ctx *ctx;
    surf s;
    gr_octree *t, *u;
    int32_t i, n = 400, bad = 0, badx = 0, bads = 0;
    double p[3 * 400], w0[400], wb[400], maxerr = 0.0;
    gr_ctx_create(&ctx);
    sphere_make(&s, 12);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    u = build(ctx, &s);
    for (i = 0; i < n; i++) {
        double e, w;
        rand_in(p + 3 * i, -1.3, 1.3);
        if (i % 4 == 0) { /* near the surface too */
            memcpy(p + 3 * i, s.xyz + 3 * (size_t)(i % s.nnode), 3 * sizeof(double));
            p[3 * i] += 1e-3 * (urand() - 0.5);
        }
        w = gr_winding_number(t, p + 3 * i);
        e = fabs(w - winding_brute(&s, p + 3 * i));
        badx += !(e <= 1e-9);
        w0[i] = gr_winding_number(u, p + 3 * i);
        e = fabs(w0[i] - w);
        maxerr = e > maxerr ? e : maxerr;
    }
    GR_CHECK_EQ(badx, 0);
    GR_CHECK(maxerr < WN_TOL);
    GR_CHECK(maxerr > 0.0); /* u does use the expansion */
    GR_CHECK_OK(ctx, gr_octree_prepare_winding(ctx, t));
    GR_CHECK_OK(ctx, gr_octree_prepare_winding(ctx, t)); /* again: nothing */
    for (i = 0; i < n; i++)
        bad += !(gr_winding_number(t, p + 3 * i) == w0[i]);
    GR_CHECK_EQ(bad, 0);
    gr_octree_free(ctx, t);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, s.tri, s.ntri, &t));
    GR_CHECK_OK(ctx, gr_winding_numbers(ctx, t, n, p, 2, wb));
    for (i = 0; i < n; i++)
        bads += !(wb[i] == w0[i]) + !(gr_winding_number(t, p + 3 * i) == w0[i]);
    GR_CHECK_EQ(bads, 0);
    GR_CHECK_EQ(gr_octree_prepare_winding(ctx, NULL), GR_EINVAL);
    GR_CHECK_EQ(gr_octree_prepare_winding(NULL, t), GR_EINVAL);
    gr_octree_free(ctx, t);
    gr_octree_free(ctx, u);
    GR_CHECK_OK(ctx, gr_octree_build_points(ctx, s.xyz, s.nnode, &t));
    GR_CHECK_EQ(gr_octree_prepare_winding(ctx, t), GR_EINVAL);
    gr_octree_free(ctx, t);
    GR_CHECK_OK(ctx, gr_octree_build_tris(ctx, s.xyz, NULL, 0, &t));
    GR_CHECK_OK(ctx, gr_octree_prepare_winding(ctx, t));
    GR_CHECK(gr_winding_number(t, p) == 0.0);
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

/* A double holding a float exactly. */
static int is_float(double x)
{
    return (double)(float)x == x;
}

/* The query's winding data (gr_octree_wq) holds the build's float values
 * widened: every field but the centre is a float exactly (GCC 12.2's SLP
 * vectorizer dropped a (double)(float) rounding here once). */
static void test_winding_data_floats(void)
{
    gr_ctx *ctx;
    surf s;
    gr_octree *t;
    int32_t i, nonfloat = 0;
    int a;
    gr_ctx_create(&ctx);
    sphere_make(&s, 12);
    t = build(ctx, &s);
    GR_CHECK(t && t->wn);
    for (i = 0; t && t->wn && i < t->nnode; i++) {
        const gr_octree_wq *w = &t->wn[i];
        nonfloat += !is_float(w->far2) + !is_float(w->mt);
        for (a = 0; a < 3; a++)
            nonfloat += !is_float(w->n[a]) + !is_float(w->hl[a]);
        for (a = 0; a < 6; a++)
            nonfloat += !is_float(w->ms[a]);
        for (a = 0; a < 10; a++)
            nonfloat += !is_float(w->hs[a]);
    }
    GR_CHECK_EQ(nonfloat, 0);
    GR_CHECK(t && t->nnode > 1);
    gr_octree_free(ctx, t);
    surf_free(&s);
    gr_ctx_destroy(ctx);
}

int main(void)
{
    GR_RUN(test_cube_orientation);
    GR_RUN(test_winding_coarse_cube);
    GR_RUN(test_winding_fine_cube);
    GR_RUN(test_winding_open_cube);
    GR_RUN(test_parity_cube);
    GR_RUN(test_parity_sphere);
    GR_RUN(test_reshoot_edge_vertex);
    GR_RUN(test_degenerate_inside);
    GR_RUN(test_signed_distance);
    GR_RUN(test_points_tree);
    GR_RUN(test_winding_prepare);
    GR_RUN(test_winding_data_floats);
    return gr_test_end("test_inside");
}
