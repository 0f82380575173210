/* aft_valid.c - exact validity of a candidate tetrahedron on the front:
 * positive (gr_orient3d), its new faces meet no front face except in the
 * nodes and edges they share (gr_tri_tri_overlap, gr_seg_tri, orient2d on
 * a projection for coplanar neighbours), and no front node lies in it.
 * Decisions are exact; only the quality measure is floating point. */
#include "vol/aft.h"

#include <math.h>
#include <string.h>

double gr_aft_quality(const double *p0, const double *p1, const double *p2, const double *p3)
{
    /* e0 = p1-p0, e1 = p2-p0, e2 = p3-p0, then p2-p1, p3-p1, p3-p2 */
    const double e00 = p1[0] - p0[0], e01 = p1[1] - p0[1], e02 = p1[2] - p0[2];
    const double e10 = p2[0] - p0[0], e11 = p2[1] - p0[1], e12 = p2[2] - p0[2];
    const double e20 = p3[0] - p0[0], e21 = p3[1] - p0[1], e22 = p3[2] - p0[2];
    double e30, e31, e32, e40, e41, e42, e50, e51, e52, l2, v;
    v = e00 * (e11 * e22 - e12 * e21) - e01 * (e10 * e22 - e12 * e20) +
        e02 * (e10 * e21 - e11 * e20);
    v /= 6;
    if (v < 0)
        return -1; /* inverted: callers only ask whether it passes a bar >= 0 */
    e30 = p2[0] - p1[0];
    e31 = p2[1] - p1[1];
    e32 = p2[2] - p1[2];
    e40 = p3[0] - p1[0];
    e41 = p3[1] - p1[1];
    e42 = p3[2] - p1[2];
    e50 = p3[0] - p2[0];
    e51 = p3[1] - p2[1];
    e52 = p3[2] - p2[2];
    /* one sum from the first term on, in this order (the bits of the
     * original loop over the six edges) */
    l2 = e00 * e00 + e01 * e01 + e02 * e02 + e10 * e10 + e11 * e11 + e12 * e12 + e20 * e20 +
         e21 * e21 + e22 * e22 + e30 * e30 + e31 * e31 + e32 * e32 + e40 * e40 + e41 * e41 +
         e42 * e42 + e50 * e50 + e51 * e51 + e52 * e52;
    if (!(l2 > 0))
        return -1;
    if (v == 0)
        return 0;
    {
        double c = cbrt(3 * v); /* once: (12 c) c as before */
        return 12 * c * c / l2;
    }
}

void gr_aft_qface_make(gr_aft_qface *Q, const double *p0, const double *p1, const double *p2)
{
    int j;
    Q->p0 = p0;
    Q->p1 = p1;
    Q->p2 = p2;
    for (j = 0; j < 3; j++) {
        Q->e0[j] = p1[j] - p0[j];
        Q->e1[j] = p2[j] - p0[j];
        Q->s3[j] = (p2[j] - p1[j]) * (p2[j] - p1[j]);
    }
    Q->l2a = Q->e0[0] * Q->e0[0] + Q->e0[1] * Q->e0[1] + Q->e0[2] * Q->e0[2] +
             Q->e1[0] * Q->e1[0] + Q->e1[1] * Q->e1[1] + Q->e1[2] * Q->e1[2];
}

double gr_aft_quality_on(const gr_aft_qface *Q, const double *p3)
{
    /* gr_aft_quality's operations in its order, the base face's terms
     * taken from Q (the first six squares are the prefix of its sum) */
    const double *p0 = Q->p0, *p1 = Q->p1, *p2 = Q->p2;
    const double e00 = Q->e0[0], e01 = Q->e0[1], e02 = Q->e0[2];
    const double e10 = Q->e1[0], e11 = Q->e1[1], e12 = Q->e1[2];
    const double e20 = p3[0] - p0[0], e21 = p3[1] - p0[1], e22 = p3[2] - p0[2];
    double e40, e41, e42, e50, e51, e52, l2, v;
    v = e00 * (e11 * e22 - e12 * e21) - e01 * (e10 * e22 - e12 * e20) +
        e02 * (e10 * e21 - e11 * e20);
    v /= 6;
    if (v < 0)
        return -1;
    e40 = p3[0] - p1[0];
    e41 = p3[1] - p1[1];
    e42 = p3[2] - p1[2];
    e50 = p3[0] - p2[0];
    e51 = p3[1] - p2[1];
    e52 = p3[2] - p2[2];
    l2 = Q->l2a + e20 * e20 + e21 * e21 + e22 * e22 + Q->s3[0] + Q->s3[1] + Q->s3[2] +
         e40 * e40 + e41 * e41 + e42 * e42 + e50 * e50 + e51 * e51 + e52 * e52;
    if (!(l2 > 0))
        return -1;
    if (v == 0)
        return 0;
    {
        double c = cbrt(3 * v);
        return 12 * c * c / l2;
    }
}

static void aft_tri_xyz(const gr_aft *a, const int32_t *u, double t[9])
{
    int k;
    for (k = 0; k < 3; k++)
        memcpy(t + 3 * k, AFT_X(a, u[k]), 3 * sizeof(double));
}

static void aft_drop(const double *p, int axis, double o[2])
{
    o[0] = p[axis == 0 ? 1 : 0];
    o[1] = p[axis == 2 ? 1 : 2];
}

/* Coplanar triangles (p, q, x) and (p, q, y): do x and y lie on the same
 * side of line pq (or y on it)? */
static int aft_same_side(const double *p, const double *q, const double *x, const double *y)
{
    int axis;
    for (axis = 0; axis < 3; axis++) {
        double P[2], Q[2], X[2], Y[2], sx, sy;
        aft_drop(p, axis, P);
        aft_drop(q, axis, Q);
        aft_drop(x, axis, X);
        aft_drop(y, axis, Y);
        sx = gr_orient2d(P, Q, X);
        if (sx == 0)
            continue;
        sy = gr_orient2d(P, Q, Y);
        return sy == 0 || (sx > 0) == (sy > 0);
    }
    return 1; /* (p, q, x) degenerate */
}

int gr_aft_tri_clash(const gr_aft *a, const int32_t *u, const int32_t *w)
{
    int iu[3], iw[3], s = 0, i, j;
    double tu[9], tw[9];
    gr_seg_hit hit;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (u[i] == w[j]) {
                iu[s] = i;
                iw[s] = j;
                s++;
            }
    if (s == 3)
        return 0;
    aft_tri_xyz(a, u, tu);
    aft_tri_xyz(a, w, tw);
    if (s == 0)
        return gr_tri_tri_overlap(tu, tw);
    if (s == 1) {
        /* they meet beyond the shared node iff an opposite edge meets the
         * other triangle; not when the other two nodes of one lie strictly
         * on one side of the other's plane */
        int u1 = (iu[0] + 1) % 3, u2 = (iu[0] + 2) % 3;
        int w1 = (iw[0] + 1) % 3, w2 = (iw[0] + 2) % 3;
        double s1 = gr_orient3d(tu, tu + 3, tu + 6, tw + 3 * w1);
        double s2 = gr_orient3d(tu, tu + 3, tu + 6, tw + 3 * w2);
        if ((s1 > 0 && s2 > 0) || (s1 < 0 && s2 < 0))
            return 0;
        s1 = gr_orient3d(tw, tw + 3, tw + 6, tu + 3 * u1);
        s2 = gr_orient3d(tw, tw + 3, tw + 6, tu + 3 * u2);
        if ((s1 > 0 && s2 > 0) || (s1 < 0 && s2 < 0))
            return 0;
        if (gr_seg_tri(tu + 3 * u1, tu + 3 * u2, tw, &hit) != GR_SEG_MISS)
            return 1;
        return gr_seg_tri(tw + 3 * w1, tw + 3 * w2, tu, &hit) != GR_SEG_MISS;
    }
    {
        /* shared edge: only a coplanar fold onto the same side clashes */
        int xu = 3 - iu[0] - iu[1], yw = 3 - iw[0] - iw[1];
        const double *p = tu + 3 * iu[0], *q = tu + 3 * iu[1];
        const double *x = tu + 3 * xu, *y = tw + 3 * yw;
        if (gr_orient3d(p, q, x, y) != 0)
            return 0;
        return aft_same_side(p, q, x, y);
    }
}

/* A float filter in front of the exact tests: the plane of a new face,
 * n = (b - a) x (c - a), with the bound of the rounding error of
 * n . (x - a) as a multiple of |x - a| . perm (every term of the 3 x 3
 * determinant counted in absolute value; about 9 roundings, bounded here by
 * 1e-14, over 40 times more).  A sign beyond the bound is the exact sign. */
typedef struct aft_plane {
    const double *a;
    double n[3], perm[3];
    double psum;    /* perm[0] + perm[1] + perm[2]: perm . |d| <= psum max|d_j| */
} aft_plane;

#define AFT_FILTER_EPS 1e-14
#define AFT_FILTER_TINY 1e-200 /* below: products may underflow, go exact */

/* The plane through x0 of n = b x c (b, c: the edges from x0). */
static void aft_plane_edges(const double *x0, const double *b, const double *c, aft_plane *P)
{
    P->a = x0;
    P->n[0] = b[1] * c[2] - b[2] * c[1];
    P->n[1] = b[2] * c[0] - b[0] * c[2];
    P->n[2] = b[0] * c[1] - b[1] * c[0];
    P->perm[0] = fabs(b[1] * c[2]) + fabs(b[2] * c[1]);
    P->perm[1] = fabs(b[2] * c[0]) + fabs(b[0] * c[2]);
    P->perm[2] = fabs(b[0] * c[1]) + fabs(b[1] * c[0]);
    P->psum = P->perm[0] + P->perm[1] + P->perm[2];
}

static void aft_plane_make(const gr_aft *a, const int32_t *u, aft_plane *P)
{
    const double *x0 = AFT_X(a, u[0]), *x1 = AFT_X(a, u[1]), *x2 = AFT_X(a, u[2]);
    double b[3], c[3];
    int j;
    for (j = 0; j < 3; j++) {
        b[j] = x1[j] - x0[j];
        c[j] = x2[j] - x0[j];
    }
    aft_plane_edges(x0, b, c, P);
}

/* The filter's sign of n . d with d = x - a (computed by the caller):
 * +1 / -1 certainly on the side n points to / the other side; 0: not
 * decided. */
static inline int aft_side_d(const double *n, const double *perm, const double *d)
{
    double v, bound;
    v = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    bound = perm[0] * fabs(d[0]) + perm[1] * fabs(d[1]) + perm[2] * fabs(d[2]);
    if (!(bound > AFT_FILTER_TINY))
        return 0;
    bound *= AFT_FILTER_EPS;
    return v > bound ? 1 : v < -bound ? -1 : 0;
}

static inline int aft_plane_side(const aft_plane *P, const double *x)
{
    double d[3];
    d[0] = x[0] - P->a[0];
    d[1] = x[1] - P->a[1];
    d[2] = x[2] - P->a[2];
    return aft_side_d(P->n, P->perm, d);
}

/* 1 when the nodes of w that are not in u lie certainly on one side of
 * plane P (of u). */
static int aft_one_side(const gr_aft *a, const aft_plane *P, const int32_t *u, const int32_t *w)
{
    int k, side = 0;
    for (k = 0; k < 3; k++) {
        int o;
        if (w[k] == u[0] || w[k] == u[1] || w[k] == u[2])
            continue;
        o = aft_plane_side(P, AFT_X(a, w[k]));
        if (o == 0 || (side != 0 && o != side))
            return 0;
        side = o;
    }
    return 1;
}

/* The sign of det(b - a, c - a, d - a) when the float filter is sure of it,
 * else 0. */
static int aft_orient_f(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], w[3], x[3], n0, n1, n2, v, bound;
    int j;
    for (j = 0; j < 3; j++) {
        u[j] = b[j] - a[j];
        w[j] = c[j] - a[j];
        x[j] = d[j] - a[j];
    }
    n0 = u[1] * w[2] - u[2] * w[1];
    n1 = u[2] * w[0] - u[0] * w[2];
    n2 = u[0] * w[1] - u[1] * w[0];
    v = n0 * x[0] + n1 * x[1] + n2 * x[2];
    bound = (fabs(u[1] * w[2]) + fabs(u[2] * w[1])) * fabs(x[0]) +
            (fabs(u[2] * w[0]) + fabs(u[0] * w[2])) * fabs(x[1]) +
            (fabs(u[0] * w[1]) + fabs(u[1] * w[0])) * fabs(x[2]);
    if (!(bound > AFT_FILTER_TINY))
        return 0;
    bound *= AFT_FILTER_EPS;
    return v > bound ? 1 : v < -bound ? -1 : 0;
}

/* Segment pq against the closed triangle t, line part: -1 when it
 * certainly misses (the signs of (p, q) against t's three edges are
 * certainly mixed, so the line pq passes beside t; a line in t's plane
 * would give zeros), +1 when the three signs are certainly alike (pq
 * crosses t's interior when p and q are certainly on either side of t's
 * plane), else 0. */
static int aft_seg_line(const gr_aft *a, int32_t p, int32_t q, const int32_t *t)
{
    const double *xp = AFT_X(a, p), *xq = AFT_X(a, q);
    int k, pos = 0, neg = 0, zero = 0;
    for (k = 0; k < 3; k++) {
        int o = aft_orient_f(xp, xq, AFT_X(a, t[k]), AFT_X(a, t[(k + 1) % 3]));
        pos |= o > 0;
        neg |= o < 0;
        zero |= o == 0;
    }
    if (pos && neg)
        return -1;
    return zero ? 0 : 1;
}

/* The outward faces of a tetrahedron, face k opposite node k; the first
 * three are the new faces of a candidate on base face (0, 1, 2). */
static const int aft_new_face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

#define AFT_FRESH 128

/* A candidate tetrahedron t on base face (t[0], t[1], t[2]): its new
 * faces, the planes of its faces (P[k] opposite node k, outward; P[0] is
 * anchored at t[1], the others at t[0]), its box and the new faces'
 * boxes. */
typedef struct aft_tetc {
    const int32_t *t;
    int32_t base;
    int32_t nf[3][3];
    aft_plane P[4];
    float tlo[3], thi[3];
    float lo[3][3], hi[3][3];
    float tq[8], nq[3][8];     /* the tet's and new faces' boxes as aft_box8_query */
    gr_aft_node *node;     /* a->node (their codes) */
    uint32_t stamp;        /* a->cstamp */
    int nfresh;            /* nodes given a code for this candidate (their first */
    int32_t fresh[AFT_FRESH]; /* AFT_FRESH in fresh) */
} aft_tetc;

/* A node's code for candidate C (each node's computed once per candidate,
 * as faces share nodes): stamp << 11 | slot << 8 | neg << 4 | pos, slot
 * the tet node it is plus one (0: none), bit k of pos (of neg) set when
 * the node is certainly outside (inside) face plane k; tet node i is in
 * every plane but its own, inside that one: its pos holds every k but i
 * (the apart test below), its neg bit i. */
#define AFT_CODE_SHIFT 11
#define AFT_CODE_SLOT(c) (((c) >> 8) & 7u)

/* The side of the node of code c against face plane i: +1 / -1 certainly
 * outside / inside, 0 on it (a tet node of face i) or not decided. */
static inline int aft_code_side(uint32_t c, int i)
{
    uint32_t s = AFT_CODE_SLOT(c);
    if (s != 0 && s != (uint32_t)i + 1)
        return 0;
    return (int)(c >> i & 1u) - (int)(c >> (4 + i) & 1u);
}

/* aft_one_side of face plane i of the candidate against the nodes of
 * codes cw: the nodes not on face i all certainly on one side. */
static int aft_codes_one_side(const uint32_t *cw, int i)
{
    int k, side = 0;
    for (k = 0; k < 3; k++) {
        uint32_t s = AFT_CODE_SLOT(cw[k]);
        int o;
        if (s != 0 && s != (uint32_t)i + 1)
            continue;
        o = (int)(cw[k] >> i & 1u) - (int)(cw[k] >> (4 + i) & 1u);
        if (o == 0 || (side != 0 && o != side))
            return 0;
        side = o;
    }
    return 1;
}

/* The largest |d_j|. */
static inline double aft_max_abs(const double *d)
{
    double m = fabs(d[0]), m1 = fabs(d[1]), m2 = fabs(d[2]);
    m = m1 > m ? m1 : m;
    return m2 > m ? m2 : m;
}

/* aft_side_d's filter with the looser bound psum max|d_j| >= perm . |d|
 * (at most 3 times it) and no branch: a node's pos (bit k) and neg (bit
 * 4 + k) bits for face plane k.  A looser bound only leaves more signs
 * undecided (0 bits), never a wrong one: the bits decide what goes to the
 * exact tests, not their answers. */
static inline uint32_t aft_code_bits(const aft_plane *P, const double *d, double dmax, int k)
{
    double v = P->n[0] * d[0] + P->n[1] * d[1] + P->n[2] * d[2];
    double bound = P->psum * dmax;
    uint32_t ok = bound > AFT_FILTER_TINY;
    bound *= AFT_FILTER_EPS;
    return ((uint32_t)(v > bound) << k | (uint32_t)(v < -bound) << (4 + k)) & -ok;
}

static uint32_t aft_node_code_new(const gr_aft *a, aft_tetc *C, int32_t v)
{
    const double *x = AFT_X(a, v), *x0 = C->P[1].a, *x1 = C->P[0].a;
    double d0[3], d1[3], m0, m1;
    uint32_t m;
    d1[0] = x[0] - x1[0];
    d1[1] = x[1] - x1[1];
    d1[2] = x[2] - x1[2];
    d0[0] = x[0] - x0[0];
    d0[1] = x[1] - x0[1];
    d0[2] = x[2] - x0[2];
    m1 = aft_max_abs(d1);
    m0 = aft_max_abs(d0);
    m = aft_code_bits(&C->P[0], d1, m1, 0) | aft_code_bits(&C->P[1], d0, m0, 1) |
        aft_code_bits(&C->P[2], d0, m0, 2) | aft_code_bits(&C->P[3], d0, m0, 3);
    if (C->nfresh < AFT_FRESH)
        C->fresh[C->nfresh] = v;
    C->nfresh++;
    return C->node[v].code = C->stamp << AFT_CODE_SHIFT | m;
}

static inline uint32_t aft_node_code(const gr_aft *a, aft_tetc *C, int32_t v)
{
    uint32_t e = C->node[v].code;
    return e >> AFT_CODE_SHIFT == C->stamp ? e : aft_node_code_new(a, C, v);
}

/* A new stamp for candidate C and the codes of its own nodes. */
static void aft_codes_start(gr_aft *a, aft_tetc *C)
{
    uint32_t i;
    if (++a->cstamp >= 1u << (32 - AFT_CODE_SHIFT)) { /* restart the stamps */
        size_t n;
        for (n = 0; n < a->node.n; n++)
            AFT_N(a, n)->code = 0;
        a->cstamp = 1;
    }
    C->node = (gr_aft_node *)a->node.data;
    C->stamp = a->cstamp;
    C->nfresh = 0;
    for (i = 0; i < 4; i++)
        C->node[C->t[i]].code =
                C->stamp << AFT_CODE_SHIFT | (i + 1) << 8 | 1u << (4 + i) | (0xfu & ~(1u << i));
}

/* gr_aft_tri_clash(u, w) for new face i of candidate C (u = nf[i]; cw:
 * the codes of w's nodes).  The nodes of one triangle that are not in the
 * other strictly on one side of the other's plane give no clash whatever
 * they share (disjoint: apart; one node: the exact test's first
 * rejections; an edge: not coplanar).  Two triangles with one node in
 * common clash if and only if an opposite edge meets the other triangle:
 * both certain misses give no clash, a certain crossing a clash (what the
 * exact test finds: the crossing point is in both planes, so neither of
 * its first rejections holds).  Everything else goes to the exact test.
 * The sides of w's nodes against face plane i come from their codes. */
static int aft_tri_clash_fast(const gr_aft *a, int i, const int32_t *u, const int32_t *w,
                              const uint32_t *cw)
{
    aft_plane Q;
    int iu = -1, iw = -1, s = 0, k, j;
    if (aft_codes_one_side(cw, i))
        return 0;
    aft_plane_make(a, w, &Q);
    if (aft_one_side(a, &Q, w, u))
        return 0;
    for (k = 0; k < 3; k++)
        for (j = 0; j < 3; j++)
            if (u[k] == w[j]) {
                iu = k;
                iw = j;
                s++;
            }
    if (s == 1) {
        int32_t p = u[(iu + 1) % 3], q = u[(iu + 2) % 3];
        int w1 = (iw + 1) % 3, w2 = (iw + 2) % 3;
        int r = aft_seg_line(a, p, q, w), r2;
        if (r > 0)
            r = aft_plane_side(&Q, AFT_X(a, p)) * aft_plane_side(&Q, AFT_X(a, q)) < 0;
        if (r > 0)
            return 1;
        r2 = aft_seg_line(a, w[w1], w[w2], u);
        if (r2 > 0)
            r2 = aft_code_side(cw[w1], i) * aft_code_side(cw[w2], i) < 0;
        if (r2 > 0)
            return 1;
        if (r < 0 && r2 < 0)
            return 0;
    }
    return gr_aft_tri_clash(a, u, w);
}

/* 1 if w is a rotation of the cycle u. */
static int aft_same_cycle(const int32_t *u, const int32_t *w)
{
    int r;
    for (r = 0; r < 3; r++)
        if (u[0] == w[r] && u[1] == w[(r + 1) % 3] && u[2] == w[(r + 2) % 3])
            return 1;
    return 0;
}

#define AFT_TET_OFF(F, C) aft_box8_apart((F)->b, (C)->tq)
#define AFT_NEW_OFF(F, C, i) aft_box8_apart((F)->b, (C)->nq[i])

/* Does front face F (not the base, its box meeting the tet's) clash with
 * a new face of candidate C?  A front face on
 * the nodes of new face k is that face (the front has one face per node
 * triple): with the same cycle its unfilled side is the other one (a
 * clash), with the opposite cycle the candidate closes it; either way the
 * other new faces need no test against it (front faces do not cross). */
static int aft_face_clash_near(const gr_aft *a, aft_tetc *C, const gr_aft_ent *F)
{
    const int32_t *w = F->v;
    uint32_t c[3];
    int i;
    c[0] = aft_node_code(a, C, w[0]);
    c[1] = aft_node_code(a, C, w[1]);
    c[2] = aft_node_code(a, C, w[2]);
    if (AFT_CODE_SLOT(c[0]) && AFT_CODE_SLOT(c[1]) && AFT_CODE_SLOT(c[2])) {
        int k = 9 - (int)(AFT_CODE_SLOT(c[0]) + AFT_CODE_SLOT(c[1]) + AFT_CODE_SLOT(c[2]));
        return k < 3 && aft_same_cycle(C->nf[k], w);
    }
    /* certainly apart from the closed tetrahedron but for the nodes it
     * shares with it: for some face plane k (outward), every node of w not
     * in t lies certainly outside and every node in t lies on that face (is
     * not node k).  w then meets t only in the hull of the shared nodes,
     * which a new face meets only in the nodes it shares with w. */
    if (c[0] & c[1] & c[2] & 0xfu)
        return 0;
    for (i = 0; i < 3; i++)
        if (!AFT_NEW_OFF(F, C, i) &&
            aft_tri_clash_fast(a, i, C->nf[i], w, c))
            return 1;
    return 0;
}

/* (most faces of a query are off the tet box: that test is inlined) */
static inline int aft_face_clash(const gr_aft *a, aft_tetc *C, const gr_aft_ent *F)
{
    if (AFT_TET_OFF(F, C) || F->f == C->base)
        return 0;
    return aft_face_clash_near(a, C, F);
}

/* gr_aft_fbox of the point x (the same bounds). */
static void aft_point_fbox(const double *x, float *flo, float *fhi)
{
    int j;
    for (j = 0; j < 3; j++) {
        double r = fabs(x[j]) * 2.4e-7 + 1e-36;
        double l = x[j] - r, h = x[j] + r;
        flo[j] = l > -1e37 ? (float)l : -HUGE_VALF;
        fhi[j] = h < 1e37 ? (float)h : HUGE_VALF;
    }
}

/* The boxes of C from its nodes' float boxes (each node rounded outwards
 * once; a box of float bounds of its nodes holds the face: the box tests
 * only skip exact ones, their answers do not change). */
static void aft_tetc_boxes(const gr_aft *a, aft_tetc *C)
{
    float lo[4][3], hi[4][3];
    int i, j;
    for (i = 0; i < 4; i++)
        aft_point_fbox(AFT_X(a, C->t[i]), lo[i], hi[i]);
    for (j = 0; j < 3; j++) {
        float l01 = lo[0][j] < lo[1][j] ? lo[0][j] : lo[1][j];
        float h01 = hi[0][j] > hi[1][j] ? hi[0][j] : hi[1][j];
        float l23 = lo[2][j] < lo[3][j] ? lo[2][j] : lo[3][j];
        float h23 = hi[2][j] > hi[3][j] ? hi[2][j] : hi[3][j];
        C->tlo[j] = l01 < l23 ? l01 : l23;
        C->thi[j] = h01 > h23 ? h01 : h23;
        /* new face i is the tet without node i */
        C->lo[0][j] = lo[1][j] < l23 ? lo[1][j] : l23;
        C->hi[0][j] = hi[1][j] > h23 ? hi[1][j] : h23;
        C->lo[1][j] = lo[0][j] < l23 ? lo[0][j] : l23;
        C->hi[1][j] = hi[0][j] > h23 ? hi[0][j] : h23;
        C->lo[2][j] = l01 < lo[3][j] ? l01 : lo[3][j];
        C->hi[2][j] = h01 > hi[3][j] ? h01 : hi[3][j];
    }
    aft_box8_query(C->tq, C->tlo, C->thi);
    for (i = 0; i < 3; i++)
        aft_box8_query(C->nq[i], C->lo[i], C->hi[i]);
}

static void aft_tetc_make(const gr_aft *a, const int32_t t[4], int32_t base, aft_tetc *C)
{
    const double *x0 = AFT_X(a, t[0]), *x1 = AFT_X(a, t[1]), *x2 = AFT_X(a, t[2]);
    const double *x3 = AFT_X(a, t[3]);
    double e1[3], e2[3], e3[3], f2[3], f3[3];
    int i;
    C->t = t;
    C->base = base;
    for (i = 0; i < 3; i++) {
        C->nf[i][0] = t[aft_new_face[i][0]];
        C->nf[i][1] = t[aft_new_face[i][1]];
        C->nf[i][2] = t[aft_new_face[i][2]];
        e1[i] = x1[i] - x0[i];
        e2[i] = x2[i] - x0[i];
        e3[i] = x3[i] - x0[i];
        f2[i] = x2[i] - x1[i];
        f3[i] = x3[i] - x1[i];
    }
    /* aft_plane_make of (t1, t2, t3), (t0, t3, t2), (t0, t1, t3), (t0, t2, t1):
     * the same edges, each once */
    aft_plane_edges(x1, f2, f3, &C->P[0]);
    aft_plane_edges(x0, e3, e2, &C->P[1]);
    aft_plane_edges(x0, e1, e3, &C->P[2]);
    aft_plane_edges(x0, e2, e1, &C->P[3]);
    aft_tetc_boxes(a, C);
}

#define AFT_SCAN 64

/* New faces of C against the queried front faces, in their order: per run
 * of AFT_SCAN results, those near the tet (box meets, not the base) are
 * listed without a branch, then tested (a branch per result on the box
 * test, taken one time in five, was mispredicted). */
static int aft_faces_ok(gr_aft *a, aft_tetc *C)
{
    gr_aft_ent *ent = (gr_aft_ent *)a->qface.data;
    size_t n = a->qface.n, q0;
    for (q0 = 0; q0 < n; q0 += AFT_SCAN) {
        uint32_t near[AFT_SCAN];
        size_t q1 = n - q0 < AFT_SCAN ? n : q0 + AFT_SCAN, q, nn = 0, i;
        for (q = q0; q < q1; q++) {
            near[nn] = (uint32_t)(q - q0);
            nn += (size_t)(!aft_box8_apart(ent[q].b, C->tq) & (ent[q].f != C->base));
        }
        for (i = 0; i < nn; i++) {
            q = q0 + near[i];
            if (aft_face_clash_near(a, C, &ent[q])) {
                /* it goes first for the next candidates of this query */
                gr_aft_ent e = ent[q];
                ent[q] = ent[0];
                ent[0] = e;
                a->last_clash = e;
                return 0;
            }
        }
    }
    return 1;
}

/* Exactly: x in the closed tetrahedron t (on or inside every face). */
static int aft_tet_holds(const gr_aft *a, const int32_t *t, const double *x)
{
    static const int of[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    int k, in = 1;
    for (k = 0; k < 4 && in; k++)
        in = gr_orient3d(AFT_X(a, t[of[k][0]]), AFT_X(a, t[of[k][1]]), AFT_X(a, t[of[k][2]]),
                         x) >= 0;
    return in;
}

/* No queried front node in the closed tetrahedron (other than its own):
 * a node outside its box or certainly outside a face plane is out; the
 * rest go exact. */
static int aft_nodes_ok(gr_aft *a, aft_tetc *C)
{
    const int32_t *t = C->t;
    const int32_t *qn = (const int32_t *)a->qnode.data;
    const double *x0 = AFT_X(a, t[0]), *x1 = AFT_X(a, t[1]), *x2 = AFT_X(a, t[2]);
    const double *x3 = AFT_X(a, t[3]);
    double lo[3], hi[3];
    size_t q;
    int j;
    for (j = 0; j < 3; j++) {
        double l01 = x0[j] < x1[j] ? x0[j] : x1[j], h01 = x0[j] > x1[j] ? x0[j] : x1[j];
        double l23 = x2[j] < x3[j] ? x2[j] : x3[j], h23 = x2[j] > x3[j] ? x2[j] : x3[j];
        lo[j] = l01 < l23 ? l01 : l23;
        hi[j] = h01 > h23 ? h01 : h23;
    }
    for (q = 0; q < a->qnode.n; q++) {
        int32_t n = qn[q];
        const double *x = AFT_X(a, n);
        if ((x[0] < lo[0]) | (x[0] > hi[0]) | (x[1] < lo[1]) | (x[1] > hi[1]) |
            (x[2] < lo[2]) | (x[2] > hi[2]))
            continue;
        if (n == t[0] || n == t[1] || n == t[2] || n == t[3])
            continue;
        if (aft_node_code(a, C, n) & 0xfu)
            continue;
        if (aft_tet_holds(a, t, x))
            return 0;
    }
    return 1;
}

/* The closed tetrahedron of C holds none of its own fresh nodes (those
 * given a code for it, none of them its own), tested exactly unless
 * certainly outside a face plane. */
static int aft_fresh_ok(gr_aft *a, const aft_tetc *C)
{
    const int32_t *t = C->t;
    int i;
    for (i = 0; i < C->nfresh; i++) {
        int32_t n = C->fresh[i];
        const double *x = AFT_X(a, n);
        if (C->node[n].code & 0xfu)
            continue;
        if (aft_tet_holds(a, t, x))
            return 0;
    }
    return 1;
}

int gr_aft_tet_valid(gr_aft *a, const int32_t t[4], int32_t base)
{
    aft_tetc C;
    if (a->last_clash.f >= 0) /* read below, after the candidate's set-up */
        AFT_PREFETCH(AFT_F(a, a->last_clash.f));
    if (t[3] == t[0] || t[3] == t[1] || t[3] == t[2])
        return 0;
    if (!(gr_orient3d(AFT_X(a, t[0]), AFT_X(a, t[1]), AFT_X(a, t[2]), AFT_X(a, t[3])) < 0))
        return 0;
    aft_tetc_make(a, t, base, &C);
    aft_codes_start(a, &C);
    /* the face that stopped the last candidate often stops this one */
    if (a->last_clash.f >= 0 && AFT_F(a, a->last_clash.f)->v[0] >= 0 &&
        aft_face_clash(a, &C, &a->last_clash))
        return 0;
    if (!aft_faces_ok(a, &C))
        return 0;
    /* A queried node in the tetrahedron's box lies in the box of each of
     * its faces, so each of them met the tet box in the scan just made and
     * gave the node a code: only those fresh nodes need the node test
     * (all the queried ones when there were too many to list). */
    return C.nfresh <= AFT_FRESH ? aft_fresh_ok(a, &C) : aft_nodes_ok(a, &C);
}
