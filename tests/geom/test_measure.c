/* test_measure.c - element measures: known values on ideal and hand-made
 * elements, consistency of the topology tables, symmetry, permutation,
 * scaling and translation invariance, inverted elements, exactness of the
 * volume for warped (trilinear) hexahedra. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "geom/measure.h"

static const int32_t meas_iota[9] = {0, 1, 2, 3, 4, 5, 6, 7, 8};

/* Ideal elements (the ones that score 1), UGRID order. */
static const double tet_reg[12] = {0, 0, 0, 1, 0, 0, 0.5, 0.86602540378443865, 0,
                                   0.5, 0.28867513459481288, 0.81649658092772603};
static const double cube[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
                                0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
static const double prism_ideal[18] = {0, 0, 0, 1, 0, 0, 0.5, 0.86602540378443865, 0,
                                       0, 0, 1, 1, 0, 1, 0.5, 0.86602540378443865, 1};
/* base 0-1-4-3 as seen from below is counterclockwise: 0 (0,0) 1 (0,1)
 * 4 (1,1) 3 (1,0); apex 2 above the centre, equilateral side faces */
static const double pyr_ideal[15] = {0, 0, 0, 0, 1, 0, 0.5, 0.5, 0.70710678118654752,
                                     1, 0, 0, 1, 1, 0};

static const double *ideal_of(int kind)
{
    switch (kind) {
    case GR_TET: return tet_reg;
    case GR_PYR: return pyr_ideal;
    case GR_PRI: return prism_ideal;
    default: return cube;
    }
}

static const int kind_nv[4] = {4, 5, 6, 8};

static double urand(void)
{
    return rand() / (RAND_MAX + 1.0);
}

static void test_ideal_elements(void)
{
    int k;
    /* volume, dihedral min, dihedral max */
    const double expect[4][3] = {{0.11785113019775792, 70.528779365509308, 70.528779365509308},
                                 {0.23570226039551584, 54.735610317245346, 109.47122063449069},
                                 {0.43301270189221932, 60.0, 90.0},
                                 {1.0, 90.0, 90.0}};
    for (k = 0; k < 4; k++) {
        const double *x = ideal_of(k);
        double dmin, dmax;
        gr_elem_meas m;
        GR_CHECK_NEAR(gr_elem_volume(k, x, meas_iota), expect[k][0], 1e-14);
        GR_CHECK_EQ(gr_elem_positive(k, x, meas_iota), 1);
        GR_CHECK_NEAR(gr_elem_quality(k, x, meas_iota), 1.0, 1e-12);
        gr_elem_dihedral(k, x, meas_iota, &dmin, &dmax);
        GR_CHECK_NEAR(dmin, expect[k][1], 1e-9);
        GR_CHECK_NEAR(dmax, expect[k][2], 1e-9);
        GR_CHECK_NEAR(gr_elem_aspect(k, x, meas_iota), 1.0, 1e-12);
        gr_elem_measure_all(k, x, meas_iota, &m);
        GR_CHECK_NEAR(m.volume, expect[k][0], 1e-14);
        GR_CHECK_NEAR(m.quality, 1.0, 1e-12);
        GR_CHECK_NEAR(m.dih_min, expect[k][1], 1e-9);
        GR_CHECK_NEAR(m.dih_max, expect[k][2], 1e-9);
        GR_CHECK_NEAR(m.aspect, 1.0, 1e-12);
        GR_CHECK_NEAR(m.skew, 0.0, 1e-7);
    }
}

static void test_hand_made(void)
{
    /* trirectangular corner tetrahedron */
    const double t[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    /* box 1 x 2 x 4 */
    double box[24];
    double dmin, dmax;
    gr_elem_meas m;
    int i;
    GR_CHECK_NEAR(gr_elem_volume(GR_TET, t, meas_iota), 1.0 / 6.0, 1e-15);
    GR_CHECK_NEAR(gr_elem_quality(GR_TET, t, meas_iota), 12.0 * cbrt(0.25) / 9.0, 1e-14);
    gr_elem_dihedral(GR_TET, t, meas_iota, &dmin, &dmax);
    GR_CHECK_NEAR(dmin, 54.735610317245346, 1e-9);
    GR_CHECK_NEAR(dmax, 90.0, 1e-9);
    /* L = sqrt 2, area = 3/2 + sqrt(3)/2, 6V = 1 */
    GR_CHECK_NEAR(gr_elem_aspect(GR_TET, t, meas_iota),
                  sqrt(2.0) * (1.5 + sqrt(3.0) / 2) / sqrt(6.0), 1e-12);
    gr_elem_measure_all(GR_TET, t, meas_iota, &m);
    GR_CHECK_NEAR(m.skew, 0.25, 1e-12); /* 45-45-90 faces */
    for (i = 0; i < 8; i++) {
        box[3 * i] = cube[3 * i];
        box[3 * i + 1] = 2 * cube[3 * i + 1];
        box[3 * i + 2] = 4 * cube[3 * i + 2];
    }
    GR_CHECK_NEAR(gr_elem_volume(GR_HEX, box, meas_iota), 8.0, 1e-13);
    GR_CHECK_NEAR(gr_elem_aspect(GR_HEX, box, meas_iota), 4.0, 1e-12);
    GR_CHECK_NEAR(gr_elem_quality(GR_HEX, box, meas_iota), 3.0 * cbrt(64.0) / 21.0, 1e-12);
    gr_elem_measure_all(GR_HEX, box, meas_iota, &m);
    GR_CHECK_NEAR(m.skew, 0.0, 1e-7);
    GR_CHECK_NEAR(m.dih_min, 90.0, 1e-9);
    /* flat prism layer: height 0.01 over the equilateral triangle */
    {
        double p[18];
        memcpy(p, prism_ideal, sizeof p);
        for (i = 3; i < 6; i++)
            p[3 * i + 2] = 0.01;
        GR_CHECK_NEAR(gr_elem_volume(GR_PRI, p, meas_iota), 0.01 * sqrt(3.0) / 4, 1e-15);
        GR_CHECK_NEAR(gr_elem_aspect(GR_PRI, p, meas_iota), 100.0 * sqrt(3.0) / 2, 1e-9);
        GR_CHECK(gr_elem_quality(GR_PRI, p, meas_iota) < 0.1);
    }
    /* a square pyramid of height h has volume h / 3 */
    {
        double p[15];
        memcpy(p, pyr_ideal, sizeof p);
        p[8] = 3.0;
        GR_CHECK_NEAR(gr_elem_volume(GR_PYR, p, meas_iota), 1.0, 1e-14);
    }
}

/* Each edge entry joins two faces that both contain it, in opposite
 * directions; every face side is in exactly one entry; the corner tables
 * list each node's three neighbours. */
static void test_tables(void)
{
    int k, f, i, e;
    for (k = 0; k < 4; k++) {
        int seen[6][4];
        memset(seen, 0, sizeof seen);
        for (e = 0; e < gr_elem_nedge_tab[k]; e++) {
            const int8_t *ed = gr_elem_edge_tab[k][e];
            int dir[2] = {0, 0}, s;
            for (s = 0; s < 2; s++) {
                const int8_t *fc = gr_elem_face_tab[k][ed[2 + s]];
                for (i = 0; i < fc[0]; i++) {
                    int a = fc[1 + i], b = fc[1 + (i + 1) % fc[0]];
                    if (a == ed[0] && b == ed[1]) {
                        dir[s] = 1;
                        seen[ed[2 + s]][i]++;
                    } else if (a == ed[1] && b == ed[0]) {
                        dir[s] = -1;
                        seen[ed[2 + s]][i]++;
                    }
                }
            }
            GR_CHECK(dir[0] != 0 && dir[1] != 0 && dir[0] == -dir[1]);
        }
        for (f = 0; f < gr_elem_nface_tab[k]; f++)
            for (i = 0; i < gr_elem_face_tab[k][f][0]; i++)
                GR_CHECK_EQ(seen[f][i], 1);
        for (i = 0; i < gr_elem_ncorner_tab[k]; i++) {
            const int8_t *t = gr_elem_corner_tab[k][i];
            int j, hits = 0;
            for (j = 1; j < 4; j++)
                for (e = 0; e < gr_elem_nedge_tab[k]; e++) {
                    const int8_t *ed = gr_elem_edge_tab[k][e];
                    if ((ed[0] == t[0] && ed[1] == t[j]) || (ed[1] == t[0] && ed[0] == t[j]))
                        hits++;
                }
            GR_CHECK_EQ(hits, 3);
        }
        /* outward: on the ideal element each face normal points away from
         * the centroid */
        {
            const double *x = ideal_of(k);
            double c[3] = {0, 0, 0};
            int n = kind_nv[k], d;
            for (i = 0; i < n; i++)
                for (d = 0; d < 3; d++)
                    c[d] += x[3 * i + d] / n;
            for (f = 0; f < gr_elem_nface_tab[k]; f++) {
                const int8_t *fc = gr_elem_face_tab[k][f];
                const double *a = x + 3 * fc[1], *b = x + 3 * fc[2], *cc = x + 3 * fc[3];
                double u[3], v[3], nn[3], w[3];
                for (d = 0; d < 3; d++) {
                    u[d] = b[d] - a[d];
                    v[d] = cc[d] - a[d];
                    w[d] = a[d] - c[d];
                }
                nn[0] = u[1] * v[2] - u[2] * v[1];
                nn[1] = u[2] * v[0] - u[0] * v[2];
                nn[2] = u[0] * v[1] - u[1] * v[0];
                GR_CHECK(nn[0] * w[0] + nn[1] * w[1] + nn[2] * w[2] > 0);
            }
        }
    }
}

/* Orientation-preserving symmetries of each kind: new node i = old p[i]. */
static const int sym_perm[4][3][8] = {
    {{1, 2, 0, 3}, {0, 2, 3, 1}, {1, 0, 3, 2}},
    {{1, 4, 2, 0, 3}, {4, 3, 2, 1, 0}, {3, 0, 2, 4, 1}},
    {{1, 2, 0, 4, 5, 3}, {3, 5, 4, 0, 2, 1}, {2, 0, 1, 5, 3, 4}},
    {{1, 2, 3, 0, 5, 6, 7, 4}, {4, 7, 6, 5, 0, 3, 2, 1}, {1, 5, 6, 2, 0, 4, 7, 3}}};

static void perturb(int kind, double *x, double amp)
{
    int i;
    memcpy(x, ideal_of(kind), sizeof(double) * 3 * (size_t)kind_nv[kind]);
    for (i = 0; i < 3 * kind_nv[kind]; i++)
        x[i] += amp * (2 * urand() - 1);
}

static void check_same(const gr_elem_meas *a, const gr_elem_meas *b, double s)
{
    GR_CHECK_NEAR(b->volume, a->volume * s * s * s, 1e-12 * fabs(a->volume) * s * s * s);
    GR_CHECK_NEAR(b->quality, a->quality, 1e-11);
    GR_CHECK_NEAR(b->dih_min, a->dih_min, 1e-8);
    GR_CHECK_NEAR(b->dih_max, a->dih_max, 1e-8);
    GR_CHECK_NEAR(b->aspect, a->aspect, 1e-10 * a->aspect);
    GR_CHECK_NEAR(b->skew, a->skew, 1e-9);
}

static void test_invariance(void)
{
    int k, it, s, i;
    srand(7);
    for (k = 0; k < 4; k++)
        for (it = 0; it < 200; it++) {
            double x[24], y[24];
            int32_t nodes[8];
            gr_elem_meas a, b;
            int n = kind_nv[k], pos;
            perturb(k, x, 0.2);
            gr_elem_measure_all(k, x, meas_iota, &a);
            pos = gr_elem_positive(k, x, meas_iota);
            GR_CHECK_EQ(pos, 1);
            for (s = 0; s < 3; s++) {
                /* the nodes array remaps ids, coordinates stay put */
                for (i = 0; i < n; i++)
                    nodes[i] = sym_perm[k][s][i];
                gr_elem_measure_all(k, x, nodes, &b);
                check_same(&a, &b, 1.0);
                GR_CHECK_EQ(gr_elem_positive(k, x, nodes), pos);
            }
            /* scaling and translation */
            {
                const double sc = 1e-3 * (1 + 7 * urand());
                const double t[3] = {100 * urand(), -50 * urand(), 3};
                for (i = 0; i < 3 * n; i++)
                    y[i] = x[i] * sc + t[i % 3] * sc;
                gr_elem_measure_all(k, y, meas_iota, &b);
                check_same(&a, &b, sc);
            }
            /* mirror image: inverted */
            for (i = 0; i < 3 * n; i++)
                y[i] = i % 3 == 0 ? -x[i] : x[i];
            gr_elem_measure_all(k, y, meas_iota, &b);
            GR_CHECK(b.volume < 0);
            GR_CHECK(b.quality < 0);
            GR_CHECK_EQ(gr_elem_positive(k, y, meas_iota), 0);
            GR_CHECK_NEAR(b.volume, -a.volume, 1e-12);
        }
}

/* Exact trilinear volume by 2x2x2 Gauss points (det J is of degree 2 in
 * each parameter, so this is exact). */
static double hex_gauss_volume(const double *x)
{
    const double g[2] = {0.5 - 0.5 / 1.7320508075688772, 0.5 + 0.5 / 1.7320508075688772};
    static const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    double v = 0;
    int a, b, c, i, d;
    for (a = 0; a < 2; a++)
        for (b = 0; b < 2; b++)
            for (c = 0; c < 2; c++) {
                double u[3] = {g[a], g[b], g[c]}, J[3][3] = {{0}};
                for (i = 0; i < 8; i++) {
                    double w[3], dw[3];
                    for (d = 0; d < 3; d++) {
                        w[d] = corner[i][d] ? u[d] : 1 - u[d];
                        dw[d] = corner[i][d] ? 1 : -1;
                    }
                    for (d = 0; d < 3; d++) {
                        J[d][0] += x[3 * i + d] * dw[0] * w[1] * w[2];
                        J[d][1] += x[3 * i + d] * w[0] * dw[1] * w[2];
                        J[d][2] += x[3 * i + d] * w[0] * w[1] * dw[2];
                    }
                }
                v += 0.125 * (J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                              J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                              J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]));
            }
    return v;
}

static void test_warped_volume(void)
{
    int it, f, i, d;
    srand(11);
    for (it = 0; it < 100; it++) {
        double x[27], vh, vp = 0;
        perturb(GR_HEX, x, 0.25);
        vh = gr_elem_volume(GR_HEX, x, meas_iota);
        GR_CHECK_NEAR(vh, hex_gauss_volume(x), 1e-13);
        /* six pyramids from an inner point on the six (bilinear) faces */
        for (d = 0; d < 3; d++) {
            x[24 + d] = 0;
            for (i = 0; i < 8; i++)
                x[24 + d] += x[3 * i + d] / 8;
        }
        for (f = 0; f < 6; f++) {
            const int8_t *fc = gr_elem_face_tab[GR_HEX][f];
            int32_t p[5];
            p[0] = fc[1];
            p[1] = fc[2];
            p[4] = fc[3];
            p[3] = fc[4];
            p[2] = 8;
            vp += gr_elem_volume(GR_PYR, x, p);
            GR_CHECK_EQ(gr_elem_positive(GR_PYR, x, p), 1);
        }
        GR_CHECK_NEAR(vp, vh, 1e-13);
    }
}

static void test_degenerate(void)
{
    /* coplanar tetrahedron: not positive, zero volume, aspect infinite */
    const double t[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
    double p[18];
    double dmin, dmax;
    GR_CHECK_EQ(gr_elem_positive(GR_TET, t, meas_iota), 0);
    GR_CHECK_EQ(gr_elem_volume(GR_TET, t, meas_iota), 0);
    GR_CHECK_EQ(gr_elem_quality(GR_TET, t, meas_iota), 0);
    GR_CHECK(gr_elem_aspect(GR_TET, t, meas_iota) == HUGE_VAL);
    gr_elem_dihedral(GR_TET, t, meas_iota, &dmin, &dmax);
    GR_CHECK(dmin <= 1e-9 && dmax >= 180 - 1e-9);
    /* prism whose node 3 dips below the bottom plane: volume still
     * positive, one corner inverted */
    memcpy(p, prism_ideal, sizeof p);
    p[11] = -0.1;
    GR_CHECK(gr_elem_volume(GR_PRI, p, meas_iota) > 0);
    GR_CHECK_EQ(gr_elem_positive(GR_PRI, p, meas_iota), 0);
    GR_CHECK(gr_elem_quality(GR_PRI, p, meas_iota) < 0);
    /* repeated node */
    {
        int32_t nodes[4] = {0, 1, 2, 2};
        GR_CHECK_EQ(gr_elem_positive(GR_TET, tet_reg, nodes), 0);
    }
    /* bad kind */
    GR_CHECK_EQ(gr_elem_volume(7, t, meas_iota), 0);
    GR_CHECK_EQ(gr_elem_positive(-1, t, meas_iota), 0);
}

/* orient3d's exact sign agrees with the volume's sign on random tets far
 * from degenerate, and positivity never depends on the node rotation. */
static void test_positive_random(void)
{
    int it, agree = 0;
    srand(3);
    for (it = 0; it < 2000; it++) {
        double x[12];
        int i;
        double v;
        for (i = 0; i < 12; i++)
            x[i] = urand();
        v = gr_elem_volume(GR_TET, x, meas_iota);
        if (fabs(v) < 1e-6)
            continue;
        agree += gr_elem_positive(GR_TET, x, meas_iota) == (v > 0);
        {
            int32_t r[4] = {1, 2, 0, 3};
            GR_CHECK_EQ(gr_elem_positive(GR_TET, x, r), gr_elem_positive(GR_TET, x, meas_iota));
        }
        GR_CHECK_EQ(gr_elem_positive(GR_TET, x, meas_iota), v > 0);
    }
    GR_CHECK(agree > 1500);
}

static void test_face_skew(void)
{
    const double sq[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const double rh[12] = {0, 0, 0, 1, 0, 0, 1.5, 0.8660254037844386, 0, 0.5,
                           0.8660254037844386, 0};
    double amin, amax;
    GR_CHECK_NEAR(gr_face_skew(4, sq, meas_iota, &amin, &amax), 0, 1e-12);
    GR_CHECK_NEAR(amin, 90, 1e-9);
    /* rhombus 60/120: (120-90)/90 */
    GR_CHECK_NEAR(gr_face_skew(4, rh, meas_iota, &amin, &amax), 1.0 / 3.0, 1e-9);
    GR_CHECK_NEAR(amin, 60, 1e-9);
    GR_CHECK_NEAR(amax, 120, 1e-9);
    GR_CHECK_NEAR(gr_face_skew(3, tet_reg, meas_iota, NULL, NULL), 0, 1e-7);
}

/* Corner angles and triangle areas: right, straight, tiny and zero-length
 * sides; the three angles of a triangle sum to 180. */
static void test_corner_angle(void)
{
    const double o[3] = {0, 0, 0}, x[3] = {1, 0, 0}, y[3] = {0, 2, 0}, mx[3] = {-3, 0, 0};
    const double t[3] = {1, 1e-12, 0}, a[3] = {0.3, -1.2, 0.7}, b[3] = {2.5, 0.4, -1},
                 c[3] = {-0.8, 1.9, 0.2};
    GR_CHECK_NEAR(gr_corner_angle(o, x, y), 90.0, 1e-13);
    GR_CHECK_NEAR(gr_corner_angle(o, x, mx), 180.0, 1e-13);
    GR_CHECK_NEAR(gr_corner_angle(o, x, x), 0.0, 0.0);
    GR_CHECK_NEAR(gr_corner_angle(o, o, y), 0.0, 0.0);
    GR_CHECK_NEAR(gr_corner_angle(o, x, t), 1e-12 * 180.0 / 3.14159265358979323846, 1e-24);
    GR_CHECK_NEAR(gr_corner_angle(a, b, c) + gr_corner_angle(b, c, a) + gr_corner_angle(c, a, b),
                  180.0, 1e-12);
    GR_CHECK_NEAR(gr_tri_area(o, x, y), 1.0, 0.0);
    GR_CHECK_NEAR(gr_tri_area(o, x, mx), 0.0, 0.0);
}

int main(void)
{
    GR_RUN(test_ideal_elements);
    GR_RUN(test_hand_made);
    GR_RUN(test_tables);
    GR_RUN(test_invariance);
    GR_RUN(test_warped_volume);
    GR_RUN(test_degenerate);
    GR_RUN(test_positive_random);
    GR_RUN(test_face_skew);
    GR_RUN(test_corner_angle);
    return gr_test_end("test_measure");
}
