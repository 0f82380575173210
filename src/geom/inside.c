/* inside.c - inside/outside of a triangulated surface: exact ray parity,
 * generalised winding number, signed distance.
 *
 * Ray parity (gr_point_inside): for a closed surface, p is inside iff a ray
 * from p crosses it an odd number of times.  The ray is the segment from p
 * to a point q far beyond the bounding box; every crossing is classified
 * exactly by gr_seg_tri.  A ray that meets an edge or a vertex, or runs in
 * a triangle's plane, is ambiguous and is shot again in the next direction
 * of a fixed sequence (integer directions, so the sequence is deterministic
 * and reproducible).  Before that, p itself is tested exactly against the
 * triangles whose box holds it (orient3d, then orient2d in a projection that
 * keeps the triangle non-degenerate): on the surface gives -1.
 *
 * Winding number (gr_winding_number): Jacobson, Kavan and Sorkine-Hornung
 * 2013, "Robust inside-outside segmentation using generalized winding
 * numbers": w(p) = sum of the signed solid angles of the triangles / 4 pi,
 * each solid angle by Van Oosterom and Strackee 1983,
 *   tan(Omega/2) = a.(b x c) / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|)
 * with a, b, c the vertices relative to p.  Outward (right-hand, STL)
 * orientation gives 1 inside a closed surface, 0 outside, 1/2 on a face
 * (a triangle whose plane holds p, decided exactly, contributes 0).
 * Acceleration: Barill, Dickson, Schmidt, Levin and Jacobson 2018, "Fast
 * winding numbers for soups and clouds": an octree node far from p
 * (|p - c| > 2 * radius about its area centroid c) contributes through the
 * Taylor expansion of its dipole field to second order (area-weighted
 * normal sum n, first moment m, second moment h; see ins_far_field):
 *   Omega ~ n.r / |r|^3 + tr(m) / |r|^3 - 3 r.m.r / |r|^5 + (h terms),
 * r = c - p; near nodes are opened down to exact triangle terms.  The
 * expansion is built by gr_octree_prepare_winding (octree.c), not by the
 * tree's build; without it every triangle's term is summed exactly. */
#include "geom/inside.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/octree.h"

#define INS_NDIR 16
#define INS_PI 3.14159265358979323846

/* Integer ray directions: large coprime components with mixed signs, so a
 * ray rarely runs along a mesh's structured edges. */
static const int32_t ins_dir[INS_NDIR][3] = {
    {7919, 6007, 4973},   {-6857, 5281, 7477},  {5939, -7789, 4261},
    {4783, 6421, -7247},  {-7411, -4547, 6073}, {6661, -5087, -7069},
    {-5417, 7193, -6311}, {-4129, -6679, -7001}, {7541, 3967, -5861},
    {-3371, 7853, 5519},  {6997, -4651, 3539},  {-7283, -3613, -4889},
    {2719, -6173, 7717},  {-5651, 4441, -3911}, {3187, 5573, 7867},
    {-6389, -7639, 2957}};

static void ins_direction(int k, double d[3])
{
    int a;
    if (k >= 0 && k < INS_NDIR) {
        for (a = 0; a < 3; a++)
            d[a] = (double)ins_dir[k][a];
        return;
    }
    {   /* beyond the table: a fixed linear congruential sequence */
        uint32_t s = 2654435761u * (uint32_t)k + 12345u;
        for (a = 0; a < 3; a++) {
            s = s * 1664525u + 1013904223u;
            d[a] = (double)(2 * (int32_t)(s >> 19) - 8191); /* odd, never 0 */
        }
    }
}

void gr_inside_ray(const gr_octree *t, const double p[3], int k, double q[3])
{
    double d[3], dmax = 0.0, reach = 0.0, x, len;
    int a, e;
    ins_direction(k, d);
    for (a = 0; a < 3; a++) {
        double f = t->hi[a] - p[a], b = p[a] - t->lo[a];
        if (f > reach) reach = f;
        if (b > reach) reach = b;
        if (fabs(d[a]) > dmax) dmax = fabs(d[a]);
    }
    /* |q - p| >= 4 reach along the largest component: q is outside */
    x = 4.0 * reach / dmax;
    if (!(x > 0.0))
        x = 1.0;
    (void)frexp(x, &e);
    len = ldexp(1.0, e);
    for (a = 0; a < 3; a++)
        q[a] = p[a] + len * d[a];
}

typedef struct ins_parity {
    int count;
    int degenerate;
} ins_parity;

static int ins_parity_hit(void *user, int32_t tri, const gr_seg_hit *hit)
{
    ins_parity *s = (ins_parity *)user;
    (void)tri;
    if (hit->kind == GR_SEG_INTERIOR && hit->seg_end < 0) {
        s->count++;
        return 0;
    }
    s->degenerate = 1;
    return 1;
}

int gr_inside_parity(const gr_octree *t, const double p[3], const double q[3])
{
    ins_parity s;
    int rc;
    s.count = 0;
    s.degenerate = 0;
    rc = gr_octree_segment_walk(t, p, q, ins_parity_hit, &s);
    if (rc < 0)
        return rc;
    return s.degenerate ? -1 : (s.count & 1);
}

/* p on the closed segment u-v (exact: collinear in all three coordinate
 * projections and inside the segment's box). */
static int ins_on_seg(const double u[3], const double v[3], const double p[3])
{
    static const int ax[3][2] = {{0, 1}, {1, 2}, {2, 0}};
    int a;
    for (a = 0; a < 3; a++) {
        double l = u[a] < v[a] ? u[a] : v[a], h = u[a] < v[a] ? v[a] : u[a];
        if (p[a] < l || p[a] > h)
            return 0;
    }
    for (a = 0; a < 3; a++) {
        double u2[2], v2[2], p2[2];
        u2[0] = u[ax[a][0]], u2[1] = u[ax[a][1]];
        v2[0] = v[ax[a][0]], v2[1] = v[ax[a][1]];
        p2[0] = p[ax[a][0]], p2[1] = p[ax[a][1]];
        if (gr_orient2d(u2, v2, p2) != 0.0)
            return 0;
    }
    return 1;
}

int gr_point_on_tri(const double v[9], const double p[3])
{
    static const int ax[3][2] = {{0, 1}, {1, 2}, {2, 0}};
    int a, k;
    if (gr_orient3d(v, v + 3, v + 6, p) != 0.0)
        return 0;
    for (a = 0; a < 3; a++) {
        double w[3][2], p2[2], o, s[3];
        for (k = 0; k < 3; k++) {
            w[k][0] = v[3 * k + ax[a][0]];
            w[k][1] = v[3 * k + ax[a][1]];
        }
        o = gr_orient2d(w[0], w[1], w[2]);
        if (o == 0.0)
            continue;
        /* p is coplanar and this projection is one-to-one on the plane */
        p2[0] = p[ax[a][0]];
        p2[1] = p[ax[a][1]];
        s[0] = gr_orient2d(w[0], w[1], p2);
        s[1] = gr_orient2d(w[1], w[2], p2);
        s[2] = gr_orient2d(w[2], w[0], p2);
        if (o > 0.0)
            return s[0] >= 0.0 && s[1] >= 0.0 && s[2] >= 0.0;
        return s[0] <= 0.0 && s[1] <= 0.0 && s[2] <= 0.0;
    }
    /* zero area: the triangle is the union of its edges */
    return ins_on_seg(v, v + 3, p) || ins_on_seg(v + 3, v + 6, p) || ins_on_seg(v + 6, v, p);
}

typedef struct ins_on {
    const gr_octree *t;
    const double *p;
    int found;
} ins_on;

static int ins_on_visit(void *user, int32_t tri)
{
    ins_on *s = (ins_on *)user;
    double v[9];
    gr_octree_tri_xyz(s->t, tri, v);
    if (gr_point_on_tri(v, s->p)) {
        s->found = 1;
        return 1;
    }
    return 0;
}

int gr_point_inside(const gr_octree *t, const double p[3])
{
    ins_on on;
    int a, k;
    if (!t || !p || t->kind != GR_OCTREE_TRIS)
        return GR_EINVAL;
    for (a = 0; a < 3; a++)
        if (!(fabs(p[a]) < HUGE_VAL))
            return GR_EINVAL;
    if (t->nitem == 0)
        return 0;
    for (a = 0; a < 3; a++)
        if (p[a] < t->lo[a] || p[a] > t->hi[a])
            return 0;
    on.t = t;
    on.p = p;
    on.found = 0;
    (void)gr_octree_box_tris(t, p, p, ins_on_visit, &on);
    if (on.found)
        return -1;
    for (k = 0; k < GR_INSIDE_MAX_RAYS; k++) {
        double q[3];
        int r;
        gr_inside_ray(t, p, k, q);
        r = gr_inside_parity(t, p, q);
        if (r >= 0)
            return r;
    }
    /* every ray was ambiguous (an adversarial surface): winding number */
    return gr_winding_number(t, p) >= 0.5;
}

/* Signed solid angle of triangle v seen from p (Van Oosterom-Strackee). */
static double ins_solid_angle(const double v[9], const double p[3])
{
    double a[3], b[3], c[3], la, lb, lc, det, den;
    int k;
    for (k = 0; k < 3; k++) {
        a[k] = v[k] - p[k];
        b[k] = v[3 + k] - p[k];
        c[k] = v[6 + k] - p[k];
    }
    la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    if (la == 0.0 || lb == 0.0 || lc == 0.0)
        return 0.0; /* p is a vertex */
    det = a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
          a[2] * (b[0] * c[1] - b[1] * c[0]);
    den = la * lb * lc + (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * lc +
          (a[0] * c[0] + a[1] * c[1] + a[2] * c[2]) * lb +
          (b[0] * c[0] + b[1] * c[1] + b[2] * c[2]) * la;
    if (den <= 0.0 && fabs(det) <= 1e-8 * la * lb * lc) {
        /* near the plane, over the triangle: the angle jumps by 4 pi across
         * the plane, so take the side from the exact sign (orient3d has the
         * sign of det); in the plane the triangle does not count */
        double o = gr_orient3d(v, v + 3, v + 6, p);
        if (o == 0.0)
            return 0.0;
        det = o > 0.0 ? fabs(det) : -fabs(det);
    }
    return 2.0 * atan2(det, den);
}

/* Solid angle of a far node from its expansion about c; r = c - p.  With
 * f(x) = (x - p) / |x - p|^3 the solid angle of the node is the integral
 * of n . f over its triangles; Taylor-expanding f about c to second order
 * gives the three terms below (gradient J = I/d^3 - 3 r r^T / d^5, Hessian
 * H_jkl = -3 (d_jk r_l + d_jl r_k + d_kl r_j) / d^5 + 15 r_j r_k r_l / d^7). */
static double ins_far_field(const gr_octree_wq *w, const double r[3], double d2)
{
    const double *ms = w->ms, *hs = w->hs;
    const double x = r[0], y = r[1], z = r[2];
    const double xx = x * x, yy = y * y, zz = z * z, xy = 2 * x * y, yz = 2 * y * z,
                 zx = 2 * z * x;
    double inv2 = 1.0 / d2, inv3 = sqrt(inv2) * inv2, inv5 = inv3 * inv2;
    double o0, rmr, lin, rhr;
    /* dipole and first moment: n . r + trace m, r^T m r */
    o0 = w->n[0] * x + w->n[1] * y + w->n[2] * z + w->mt;
    rmr = ms[0] * xx + ms[1] * yy + ms[2] * zz + ms[3] * xy + ms[4] * yz + ms[5] * zx;
    /* second moment: its linear term 3/2 (2 tr2 + rtr) and its cubic term
     * r . C r r (octree.h) */
    lin = w->hl[0] * x + w->hl[1] * y + w->hl[2] * z;
    rhr = x * (hs[0] * xx + hs[5] * yy + hs[7] * zz) +
          y * (hs[1] * yy + hs[3] * xx + hs[8] * zz) +
          z * (hs[2] * zz + hs[4] * xx + hs[6] * yy) + hs[9] * x * y * z;
    return o0 * inv3 - (3.0 * rmr + lin) * inv5 + 7.5 * rhr * inv5 * inv2;
}

double gr_winding_number(const gr_octree *t, const double p[3])
{
    int32_t stack[GR_OCTREE_STACK];
    int sp = 0;
    int32_t k, j;
    double sum = 0.0;
    if (!t || !p || t->kind != GR_OCTREE_TRIS)
        return (double)NAN;
    if (t->nitem == 0)
        return 0.0;
    stack[sp++] = 0;
    while (sp > 0) {
        int32_t i = stack[--sp];
        const gr_octree_node *nd = &t->node[i];
        if (t->wn) { /* else no expansion: every triangle exactly */
            const gr_octree_wq *w = &t->wn[i];
            double r[3], d2;
            r[0] = w->c[0] - p[0];
            r[1] = w->c[1] - p[1];
            r[2] = w->c[2] - p[2];
            d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            if (d2 > w->far2) {
                sum += ins_far_field(w, r, d2);
                continue;
            }
        }
        for (k = nd->begin; k < nd->own_end; k++) /* the tree's copy, in item order */
            sum += ins_solid_angle(t->tv + 9 * (size_t)k, p);
        for (j = 0; j < nd->nchild; j++)
            stack[sp++] = nd->child + j;
    }
    return sum / (4.0 * INS_PI);
}

double gr_signed_distance(const gr_octree *t, const double p[3])
{
    double d;
    if (!t || !p || t->kind != GR_OCTREE_TRIS)
        return (double)NAN;
    (void)gr_octree_nearest_tri(t, p, NULL, &d);
    if (d == 0.0)
        return 0.0;
    return gr_winding_number(t, p) >= 0.5 ? -d : d;
}
