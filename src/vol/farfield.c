/* farfield.c - the far-field boundary: a box triangulated with edges of
 * about h, normals into the box (gr_farfield_make in graft.h).
 *
 * The 12 box edges are split uniformly first (n = round(length / h)), so
 * the six faces share their border nodes; each face is then meshed by the
 * 2-D constrained Delaunay mesher (surf/plane.h) in its own coordinates
 * (u, v) = (x[a+1], x[a+2]) for the face normal to axis a, whose
 * counterclockwise triangles have normal +a: they are kept on the low face
 * and flipped on the high one.  On the symmetry face the hole loops are
 * segments too, never split, and the size grows from the loop spacing
 * with the gradation, h(p) = min(h, min_i s_i + (g - 1) |p - x_i|) over the
 * loop nodes x_i of spacing s_i (a kd-tree bounds whole boxes of them),
 * but near a loop segment never below its length (it cannot be split).
 * The region to mesh is decided by parity (outer rectangle, holes, islands
 * in holes), so the loops may run either way. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "surf/plane.h"

/* ---------------------------------------------------------------------- */
/* size field around the loops                                             */

/* A kd-tree box: nodes perm[lo..hi) inside box, smallest spacing smin. */
typedef struct ff_kd {
    double box[4];        /* umin vmin umax vmax */
    double smin, smax;
    int32_t lo, hi, child; /* child, child + 1; -1: leaf */
} ff_kd;

typedef struct ff_key {
    double key;
    int32_t id;
} ff_key;

typedef struct ff_size {
    double h, slope, smin;
    int32_t n;            /* loop nodes */
    double *p;            /* 2*n, (u, v) */
    double *s;            /* n spacings */
    int32_t *perm;        /* node order of the tree */
    ff_kd *kd;
    int32_t nkd;
    ff_key *key;          /* scratch for the build */
} ff_size;

#define FF_LEAF 8

static void ff_size_free(gr_ctx *ctx, ff_size *z)
{
    gr_free(ctx, z->p);
    gr_free(ctx, z->s);
    gr_free(ctx, z->perm);
    gr_free(ctx, z->kd);
    gr_free(ctx, z->key);
    memset(z, 0, sizeof *z);
}

static int ff_key_cmp(const void *pa, const void *pb)
{
    double a = ((const ff_key *)pa)->key, b = ((const ff_key *)pb)->key;
    return a < b ? -1 : a > b;
}

/* Box of perm[lo..hi); split at the median of the longer side. */
static void ff_kd_build(ff_size *z, int32_t node, int32_t lo, int32_t hi, int depth)
{
    ff_kd *k = &z->kd[node];
    int32_t i, mid;
    int ax;
    k->box[0] = k->box[1] = HUGE_VAL;
    k->box[2] = k->box[3] = -HUGE_VAL;
    k->smin = HUGE_VAL;
    k->smax = 0;
    k->lo = lo, k->hi = hi, k->child = -1;
    for (i = lo; i < hi; i++) {
        const double *q = z->p + 2 * z->perm[i];
        k->box[0] = fmin(k->box[0], q[0]), k->box[2] = fmax(k->box[2], q[0]);
        k->box[1] = fmin(k->box[1], q[1]), k->box[3] = fmax(k->box[3], q[1]);
        k->smin = fmin(k->smin, z->s[z->perm[i]]);
        k->smax = fmax(k->smax, z->s[z->perm[i]]);
    }
    if (hi - lo <= FF_LEAF || depth > 60)
        return;
    ax = k->box[2] - k->box[0] >= k->box[3] - k->box[1] ? 0 : 1;
    for (i = lo; i < hi; i++) {
        z->key[i - lo].key = z->p[2 * z->perm[i] + ax];
        z->key[i - lo].id = z->perm[i];
    }
    qsort(z->key, (size_t)(hi - lo), sizeof(ff_key), ff_key_cmp);
    for (i = lo; i < hi; i++)
        z->perm[i] = z->key[i - lo].id;
    mid = lo + (hi - lo) / 2;
    k->child = z->nkd;
    z->nkd += 2;
    ff_kd_build(z, k->child, lo, mid, depth + 1);
    ff_kd_build(z, z->kd[node].child + 1, mid, hi, depth + 1);
}

static int ff_size_tree(gr_ctx *ctx, ff_size *z)
{
    int32_t i;
    z->perm = (int32_t *)gr_alloc(ctx, (size_t)z->n, sizeof(int32_t));
    z->kd = (ff_kd *)gr_alloc(ctx, 2 * (size_t)z->n + 1, sizeof(ff_kd));
    z->key = (ff_key *)gr_alloc(ctx, (size_t)z->n, sizeof(ff_key));
    if (!z->perm || !z->kd || !z->key)
        return GR_ENOMEM;
    for (i = 0; i < z->n; i++)
        z->perm[i] = i;
    z->nkd = 1;
    ff_kd_build(z, 0, 0, z->n, 0);
    return GR_OK;
}

static double ff_kd_bound(const ff_size *z, const ff_kd *k, const double p[2])
{
    double dx = fmax(0.0, fmax(k->box[0] - p[0], p[0] - k->box[2]));
    double dy = fmax(0.0, fmax(k->box[1] - p[1], p[1] - k->box[3]));
    return k->smin + z->slope * sqrt(dx * dx + dy * dy);
}

/* Branch and bound: nodes of the subtree can do no better than its box. */
static double ff_kd_query(const ff_size *z, int32_t node, const double p[2], double best)
{
    const ff_kd *k = &z->kd[node];
    int32_t i;
    if (k->child < 0) {
        for (i = k->lo; i < k->hi; i++) {
            int32_t j = z->perm[i];
            double dx = p[0] - z->p[2 * j], dy = p[1] - z->p[2 * j + 1];
            double v = z->s[j] + z->slope * sqrt(dx * dx + dy * dy);
            best = v < best ? v : best;
        }
        return best;
    }
    {
        int32_t c0 = k->child, c1 = k->child + 1;
        double b0 = ff_kd_bound(z, &z->kd[c0], p), b1 = ff_kd_bound(z, &z->kd[c1], p);
        if (b1 < b0) {
            int32_t tc = c0;
            double tb = b0;
            c0 = c1, c1 = tc, b0 = b1, b1 = tb;
        }
        if (b0 < best)
            best = ff_kd_query(z, c0, p, best);
        if (b1 < best)
            best = ff_kd_query(z, c1, p, best);
    }
    return best;
}

/* The floor from the segments (midpoints x_j, lengths L_j): the size
 * never asks for less than a segment that cannot be split, near it:
 * max_j L_j - slope * max(0, |p - x_j| - L_j / 2). */
static double ff_kd_floor(const ff_size *z, int32_t node, const double p[2], double best)
{
    const ff_kd *k = &z->kd[node];
    double dx = fmax(0.0, fmax(k->box[0] - p[0], p[0] - k->box[2]));
    double dy = fmax(0.0, fmax(k->box[1] - p[1], p[1] - k->box[3]));
    int32_t i;
    if (k->smax - z->slope * fmax(0.0, sqrt(dx * dx + dy * dy) - 0.5 * k->smax) <= best)
        return best;
    if (k->child >= 0) {
        best = ff_kd_floor(z, k->child, p, best);
        return ff_kd_floor(z, k->child + 1, p, best);
    }
    for (i = k->lo; i < k->hi; i++) {
        int32_t j = z->perm[i];
        double ex = p[0] - z->p[2 * j], ey = p[1] - z->p[2 * j + 1];
        double v = z->s[j] - z->slope * fmax(0.0, sqrt(ex * ex + ey * ey) - 0.5 * z->s[j]);
        best = v > best ? v : best;
    }
    return best;
}

/* The loops' size field: grown from the nodes' spacings, floored by the
 * segments, at most h. */
typedef struct ff_field {
    ff_size grow, floor;
} ff_field;

static void ff_field_free(gr_ctx *ctx, ff_field *f)
{
    ff_size_free(ctx, &f->grow);
    ff_size_free(ctx, &f->floor);
}

/* h(p) = min(h, max(floor(p), min_i s_i + slope |p - x_i|)). */
static double ff_size_at(void *user, const double p[2])
{
    const ff_field *f = (const ff_field *)user;
    const ff_size *z = &f->grow;
    double g = z->h;
    if (z->n == 0)
        return z->h;
    if (ff_kd_bound(z, &z->kd[0], p) < z->h)
        g = ff_kd_query(z, 0, p, z->h);
    if (g >= z->h)
        return z->h;
    return fmin(z->h, fmax(g, ff_kd_floor(&f->floor, 0, p, 0.0)));
}

/* ---------------------------------------------------------------------- */
/* the box                                                                 */

typedef struct ff_box {
    gr_ctx *ctx;
    const gr_farfield_opts *o;
    double grad;
    int32_t nnode0;
    gr_vec xyz;           /* new nodes, 3 doubles each */
    int32_t nseg[3];      /* uniform segments along each axis */
    int32_t *edge[12];    /* edge 4 * d + j: nodes from corner c to c + 2^d */
    int32_t edge_n[12];   /* its segments */
    ff_field *sym;        /* the loops' size field (NULL: none) */
    gr_vec tri, zone;
} ff_box;

static int ff_new_node(ff_box *b, const double x[3], int32_t *id)
{
    size_t n = b->xyz.n / 3;
    if ((size_t)b->nnode0 + n >= (size_t)INT32_MAX)
        return gr_error(b->ctx, GR_ENOMEM, "farfield: node ids leave int32");
    *id = b->nnode0 + (int32_t)n;
    return gr_vec_append(b->ctx, &b->xyz, x, 3);
}

/* The corners' coordinate along axis k. */
static double ff_corner_coord(const ff_box *b, int32_t c, int k)
{
    return (c >> k) & 1 ? b->o->hi[k] : b->o->lo[k];
}

/* Edge slot of corner c (bit d clear) along axis d. */
static int ff_edge_slot(int32_t c, int d)
{
    int j = 0, k, bit = 0;
    for (k = 0; k < 3; k++)
        if (k != d)
            j |= ((c >> k) & 1) << bit++;
    return 4 * d + j;
}

/* Is edge (c, d) in the symmetry plane, with loops to grade from? */
static int ff_edge_graded(const ff_box *b, int32_t c, int d)
{
    int a = b->o->sym_axis;
    return b->sym && d != a && ff_corner_coord(b, c, a) == b->o->sym_value;
}

/* Edge positions 0 < s_1 < ... < s_{n-1} < len from corner c along d
 * that equidistribute the integral of 1 / h(s) (h of the loops). */
static int ff_edge_spacing(ff_box *b, int32_t c, int d, gr_vec *pos)
{
    int a = b->o->sym_axis, a1 = (a + 1) % 3, a2 = (a + 2) % 3, k;
    double len = b->o->hi[d] - b->o->lo[d], s = 0, I = 0, x[3], uv[2], hs, target;
    gr_vec smp; /* pairs (s, integral) */
    int32_t n, i, j = 0;
    int rc = GR_OK;
    gr_vec_init(&smp, sizeof(double));
    for (k = 0; k < 3; k++)
        x[k] = ff_corner_coord(b, c, k);
    uv[0] = x[a1], uv[1] = x[a2];
    hs = ff_size_at(b->sym, uv);
    rc = gr_vec_push_f64(b->ctx, &smp, 0.0);
    if (rc == GR_OK)
        rc = gr_vec_push_f64(b->ctx, &smp, 0.0);
    while (rc == GR_OK && s < len) {
        double ds = fmin(fmax(0.25 * hs, 1e-5 * len), len - s), h2;
        x[d] = b->o->lo[d] + (s + ds);
        uv[0] = x[a1], uv[1] = x[a2];
        h2 = ff_size_at(b->sym, uv);
        I += ds * 0.5 * (1.0 / hs + 1.0 / h2);
        s = s + ds >= len ? len : s + ds;
        hs = h2;
        rc = gr_vec_push_f64(b->ctx, &smp, s);
        if (rc == GR_OK)
            rc = gr_vec_push_f64(b->ctx, &smp, I);
    }
    n = (int32_t)fmax(1.0, floor(I + 0.5));
    for (i = 1; i < n && rc == GR_OK; i++) {
        const double *q = (const double *)smp.data;
        target = I * i / n;
        while (q[2 * (j + 1) + 1] < target)
            j++;
        s = q[2 * j] + (q[2 * j + 2] - q[2 * j]) * (target - q[2 * j + 1]) /
                           (q[2 * j + 3] - q[2 * j + 1]);
        rc = gr_vec_push_f64(b->ctx, pos, s);
    }
    gr_vec_free(b->ctx, &smp);
    return rc;
}

/* Nodes of edge (c, d): uniform, or graded in the symmetry plane. */
static int ff_edge(ff_box *b, const int32_t *corner, int32_t c, int d)
{
    gr_vec pos;
    int32_t n, *e, i, slot = ff_edge_slot(c, d);
    int rc = GR_OK, k;
    gr_vec_init(&pos, sizeof(double));
    if (ff_edge_graded(b, c, d))
        GR_TRY(ff_edge_spacing(b, c, d, &pos));
    else
        for (i = 1; i < b->nseg[d] && rc == GR_OK; i++)
            rc = gr_vec_push_f64(b->ctx, &pos, (b->o->hi[d] - b->o->lo[d]) * i / b->nseg[d]);
    n = (int32_t)pos.n + 1;
    e = rc == GR_OK ? (int32_t *)gr_alloc(b->ctx, (size_t)n + 1, sizeof(int32_t)) : NULL;
    rc = e ? rc : GR_ENOMEM;
    b->edge[slot] = e;
    b->edge_n[slot] = n;
    if (e) {
        e[0] = corner[c];
        e[n] = corner[c | 1 << d];
    }
    for (i = 1; i < n && rc == GR_OK; i++) {
        double x[3];
        for (k = 0; k < 3; k++)
            x[k] = ff_corner_coord(b, c, k);
        x[d] = b->o->lo[d] + GR_VEC_AT(&pos, double, i - 1);
        rc = ff_new_node(b, x, &e[i]);
    }
    gr_vec_free(b->ctx, &pos);
    return rc;
}

/* Corners, then the nodes inside each edge. */
static int ff_edges(ff_box *b)
{
    int32_t corner[8], c;
    int d;
    for (c = 0; c < 8; c++) {
        double x[3];
        for (d = 0; d < 3; d++)
            x[d] = ff_corner_coord(b, c, d);
        GR_TRY(ff_new_node(b, x, &corner[c]));
    }
    for (d = 0; d < 3; d++)
        for (c = 0; c < 8; c++)
            if (!((c >> d) & 1))
                GR_TRY(ff_edge(b, corner, c, d));
    return GR_OK;
}

static const double *ff_node(const ff_box *b, const double *xyz, int32_t id)
{
    if (id < b->nnode0)
        return xyz + 3 * (size_t)id;
    return &GR_VEC_AT(&b->xyz, double, 3 * (size_t)(id - b->nnode0));
}

/* A face's 2-D problem: points (global ids in gid) and segments. */
typedef struct ff_face {
    int a, side;          /* normal axis, 0 low / 1 high */
    gr_vec gid, xy, seg;  /* int32, double, int32 */
} ff_face;

static int ff_face_point(ff_box *b, ff_face *f, const double *xyz, int32_t id)
{
    const double *x = ff_node(b, xyz, id);
    double uv[2];
    uv[0] = x[(f->a + 1) % 3], uv[1] = x[(f->a + 2) % 3];
    GR_TRY(gr_vec_push_i32(b->ctx, &f->gid, id));
    return gr_vec_append(b->ctx, &f->xy, uv, 2);
}

/* The face border, counterclockwise in (u, v), as one closed loop. */
static int ff_face_border(ff_box *b, ff_face *f, const double *xyz)
{
    int a = f->a, a1 = (a + 1) % 3, a2 = (a + 2) % 3, side;
    int32_t base = (int32_t)f->gid.n, n, i, k;
    for (side = 0; side < 4; side++) {
        /* corners (0,0) (1,0) (1,1) (0,1) in (u, v); sides along u, v, -u, -v */
        int bu = side == 1 || side == 2, bv = side >= 2, d = side % 2 ? a2 : a1;
        int32_t c = f->side << a | bu << a1 | bv << a2, *e;
        int fwd = side < 2;
        if (!fwd)
            c &= ~(1 << d);
        e = b->edge[ff_edge_slot(c, d)];
        n = b->edge_n[ff_edge_slot(c, d)];
        for (i = 0; i < n; i++)
            GR_TRY(ff_face_point(b, f, xyz, e[fwd ? i : n - i]));
    }
    n = (int32_t)f->gid.n - base;
    for (k = 0; k < n; k++) {
        GR_TRY(gr_vec_push_i32(b->ctx, &f->seg, base + k));
        GR_TRY(gr_vec_push_i32(b->ctx, &f->seg, base + (k + 1) % n));
    }
    return GR_OK;
}

/* Length of loop k without a repeated closing node. */
static int32_t ff_loop_len(const gr_farfield_opts *o, int32_t k)
{
    int32_t s = o->loop_start[k], n = o->loop_start[k + 1] - s;
    if (n > 1 && o->loop_node[s] == o->loop_node[s + n - 1])
        n--;
    return n;
}

/* The hole loops as points and segments of the symmetry face. */
static int ff_face_loops(ff_box *b, ff_face *f, const double *xyz)
{
    const gr_farfield_opts *o = b->o;
    int32_t k, i;
    for (k = 0; k < o->nloop; k++) {
        int32_t s = o->loop_start[k], n = ff_loop_len(o, k), base = (int32_t)f->gid.n;
        for (i = 0; i < n; i++)
            GR_TRY(ff_face_point(b, f, xyz, o->loop_node[s + i]));
        for (i = 0; i < n; i++) {
            GR_TRY(gr_vec_push_i32(b->ctx, &f->seg, base + i));
            GR_TRY(gr_vec_push_i32(b->ctx, &f->seg, base + (i + 1) % n));
        }
    }
    return GR_OK;
}

/* Room for n points and values in a tree. */
static int ff_size_alloc(gr_ctx *ctx, ff_size *z, int32_t n, double h, double slope)
{
    z->h = h;
    z->slope = slope;
    z->smin = HUGE_VAL;
    z->n = n;
    z->p = (double *)gr_alloc(ctx, 2 * (size_t)n, sizeof(double));
    z->s = (double *)gr_alloc(ctx, (size_t)n, sizeof(double));
    return z->p && z->s ? GR_OK : GR_ENOMEM;
}

/* The size field of the loops, in the symmetry face's (u, v). */
static int ff_size_build(gr_ctx *ctx, const double *xyz, const gr_farfield_opts *o, double grad,
                         ff_field *f)
{
    int a1 = (o->sym_axis + 1) % 3, a2 = (o->sym_axis + 2) % 3;
    int32_t k, i, j = 0, n = 0;
    ff_size *z = &f->grow, *w = &f->floor;
    memset(f, 0, sizeof *f);
    for (k = 0; k < o->nloop; k++)
        n += ff_loop_len(o, k);
    GR_TRY(ff_size_alloc(ctx, z, n, o->h, grad - 1.0));
    GR_TRY(ff_size_alloc(ctx, w, n, o->h, grad - 1.0));
    for (k = 0; k < o->nloop; k++) {
        int32_t m = ff_loop_len(o, k);
        const int32_t *ln = o->loop_node + o->loop_start[k];
        for (i = 0; i < m; i++, j++) {
            const double *p = xyz + 3 * (size_t)ln[i], *q = xyz + 3 * (size_t)ln[(i + 1) % m];
            const double *r = xyz + 3 * (size_t)ln[(i + m - 1) % m];
            double lq = hypot(q[a1] - p[a1], q[a2] - p[a2]);
            z->p[2 * j] = p[a1], z->p[2 * j + 1] = p[a2];
            z->s[j] = fmin(o->h, 0.5 * (lq + hypot(r[a1] - p[a1], r[a2] - p[a2])));
            z->smin = fmin(z->smin, z->s[j]);
            w->p[2 * j] = 0.5 * (p[a1] + q[a1]), w->p[2 * j + 1] = 0.5 * (p[a2] + q[a2]);
            w->s[j] = fmin(o->h, lq);
        }
    }
    GR_TRY(ff_size_tree(ctx, z));
    return ff_size_tree(ctx, w);
}

static double ff_uniform(void *user, const double p[2])
{
    GR_UNUSED(p);
    return *(const double *)user;
}

/* Append the face's triangles and new nodes. */
static int ff_face_output(ff_box *b, const ff_face *f, const gr_plane_out *po, int32_t zone)
{
    int32_t npt = (int32_t)f->gid.n, *map, i;
    int rc = GR_OK;
    map = (int32_t *)gr_alloc(b->ctx, (size_t)po->npt, sizeof(int32_t));
    if (!map)
        return GR_ENOMEM;
    for (i = 0; i < po->npt && rc == GR_OK; i++) {
        double x[3];
        if (i < npt) {
            map[i] = GR_VEC_AT(&f->gid, int32_t, i);
            continue;
        }
        x[f->a] = f->side ? b->o->hi[f->a] : b->o->lo[f->a];
        x[(f->a + 1) % 3] = po->xy[2 * i];
        x[(f->a + 2) % 3] = po->xy[2 * i + 1];
        rc = ff_new_node(b, x, &map[i]);
    }
    for (i = 0; i < po->ntri && rc == GR_OK; i++) {
        const int32_t *t = po->tri + 3 * i;
        int32_t v[3];
        v[0] = map[t[0]];
        v[1] = map[f->side ? t[2] : t[1]];
        v[2] = map[f->side ? t[1] : t[2]];
        rc = gr_vec_append(b->ctx, &b->tri, v, 3);
        if (rc == GR_OK)
            rc = gr_vec_push_i32(b->ctx, &b->zone, zone);
    }
    gr_free(b->ctx, map);
    return rc;
}

static void ff_face_free(gr_ctx *ctx, ff_face *f)
{
    gr_vec_free(ctx, &f->gid);
    gr_vec_free(ctx, &f->xy);
    gr_vec_free(ctx, &f->seg);
}

/* Signed area of loop k in the face coordinates (points from first). */
static double ff_loop_area(const ff_face *f, int32_t first, int32_t n)
{
    const double *xy = (const double *)f->xy.data + 2 * first;
    double s = 0;
    int32_t i;
    for (i = 0; i < n; i++) {
        const double *p = xy + 2 * i, *q = xy + 2 * ((i + 1) % n);
        s += p[0] * q[1] - p[1] * q[0];
    }
    return 0.5 * s;
}

/* Log each loop's turning sense seen from inside the box (both work:
 * the domain is decided by parity, not by orientation). */
static void ff_log_loops(ff_box *b, const ff_face *f, int32_t first)
{
    int32_t k, j = first;
    for (k = 0; k < b->o->nloop; k++) {
        int32_t n = ff_loop_len(b->o, k);
        double s = ff_loop_area(f, j, n) * (f->side ? -1.0 : 1.0);
        gr_log(b->ctx, GR_LOG_DEBUG, "farfield: hole loop %d (%d nodes) runs %s seen from "
               "inside the box", (int)k, (int)n, s > 0 ? "counterclockwise" : "clockwise");
        j += n;
    }
}

/* Mesh one face; with_loops: the symmetry face around the hole loops. */
static int ff_face_mesh(ff_box *b, const double *xyz, int a, int side, int with_loops)
{
    ff_face f;
    gr_plane_opts po;
    gr_plane_out out;
    double h = b->o->h;
    char name[64];
    int32_t first;
    int rc;
    memset(&f, 0, sizeof f);
    memset(&po, 0, sizeof po);
    memset(&out, 0, sizeof out);
    f.a = a, f.side = side;
    gr_vec_init(&f.gid, sizeof(int32_t));
    gr_vec_init(&f.xy, sizeof(double));
    gr_vec_init(&f.seg, sizeof(int32_t));
    rc = ff_face_border(b, &f, xyz);
    first = (int32_t)f.gid.n;
    if (rc == GR_OK && with_loops)
        rc = ff_face_loops(b, &f, xyz);
    po.size = ff_uniform;
    po.size_user = &h;
    if (rc == GR_OK && with_loops) {
        ff_log_loops(b, &f, first);
        po.size = ff_size_at;
        po.size_user = b->sym;
    }
    po.point_id = (const int32_t *)f.gid.data;
    if (rc == GR_OK)
        rc = gr_plane_mesh(b->ctx, (const double *)f.xy.data, (int32_t)f.gid.n,
                           (const int32_t *)f.seg.data, (int32_t)(f.seg.n / 2), &po, &out);
    snprintf(name, sizeof name, "farfield %s face %c = %g", with_loops ? "symmetry" : "box",
             "xyz"[a], side ? b->o->hi[a] : b->o->lo[a]);
    if (rc == GR_OK) {
        gr_log(b->ctx, GR_LOG_DEBUG, "%s: %d triangles, %d new nodes, min angle %.1f", name,
               (int)out.ntri, (int)(out.npt - (int32_t)f.gid.n), out.min_angle);
        rc = ff_face_output(b, &f, &out, with_loops ? b->o->sym_zone : b->o->box_zone);
    } else {
        gr_error_prefix(b->ctx, name);
    }
    gr_plane_out_free(b->ctx, &out);
    ff_face_free(b->ctx, &f);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* checks                                                                  */

static int ff_check_box(gr_ctx *ctx, const gr_farfield_opts *o, int32_t nseg[3])
{
    double area = 0, len[3];
    int k;
    if (!(o->h > 0) || !isfinite(o->h))
        return gr_error(ctx, GR_EINVAL, "farfield: h = %g must be positive", o->h);
    if (o->gradation != 0 && !(o->gradation >= 1.0 && isfinite(o->gradation)))
        return gr_error(ctx, GR_EINVAL, "farfield: gradation %g below 1", o->gradation);
    for (k = 0; k < 3; k++) {
        len[k] = o->hi[k] - o->lo[k];
        if (!isfinite(o->lo[k]) || !isfinite(o->hi[k]) || !(len[k] > 0) || !isfinite(len[k]))
            return gr_error(ctx, GR_EINVAL, "farfield: box %c from %g to %g is empty", "xyz"[k],
                            o->lo[k], o->hi[k]);
    }
    for (k = 0; k < 3; k++) {
        double n = floor(len[k] / o->h + 0.5);
        area += len[k] * len[(k + 1) % 3];
        if (n > 1e6)
            return gr_error(ctx, GR_EINVAL, "farfield: h = %g is too small for the box (%g "
                            "segments along %c)", o->h, n, "xyz"[k]);
        nseg[k] = n < 1 ? 1 : (int32_t)n;
    }
    if (2.0 * area / (o->h * o->h) * 2.4 > 67108864.0)
        return gr_error(ctx, GR_EINVAL, "farfield: h = %g makes more than 2^26 triangles",
                        o->h);
    if (o->sym_axis < -1 || o->sym_axis > 2)
        return gr_error(ctx, GR_EINVAL, "farfield: sym_axis %d is not -1, 0, 1 or 2",
                        (int)o->sym_axis);
    if (o->sym_axis >= 0 && o->sym_value != o->lo[o->sym_axis] &&
        o->sym_value != o->hi[o->sym_axis])
        return gr_error(ctx, GR_EINVAL, "farfield: symmetry plane %c = %g is not a box face "
                        "(%g or %g)", "xyz"[o->sym_axis], o->sym_value, o->lo[o->sym_axis],
                        o->hi[o->sym_axis]);
    if (o->nloop < 0 || (o->nloop > 0 && (o->sym_axis < 0 || !o->loop_start || !o->loop_node)))
        return gr_error(ctx, GR_EINVAL, "farfield: %d hole loops need a symmetry plane and "
                        "their arrays", (int)o->nloop);
    return GR_OK;
}

static int ff_i32_cmp(const void *pa, const void *pb)
{
    int32_t a = *(const int32_t *)pa, b = *(const int32_t *)pb;
    return a < b ? -1 : a > b;
}

/* Every loop node once, in range, exactly on the plane and strictly
 * inside the face. */
static int ff_check_loops(gr_ctx *ctx, const double *xyz, int32_t nnode, const gr_farfield_opts *o)
{
    int a = o->sym_axis, a1 = (a + 1) % 3, a2 = (a + 2) % 3;
    int32_t k, i, total = 0, *ids, j = 0;
    int rc = GR_OK;
    for (k = 0; k < o->nloop; k++) {
        int32_t n = o->loop_start[k + 1] - o->loop_start[k];
        if (o->loop_start[k] < 0 || n < 0)
            return gr_error(ctx, GR_ERANGE, "farfield: loop %d has bad bounds %d..%d", (int)k,
                            (int)o->loop_start[k], (int)o->loop_start[k + 1]);
        for (i = 0; i < n; i++) {
            int32_t v = o->loop_node[o->loop_start[k] + i];
            const double *x;
            if (v < 0 || v >= nnode)
                return gr_error(ctx, GR_ERANGE, "farfield: loop %d uses node %d (of %d)",
                                (int)k, (int)v, (int)nnode);
            x = xyz + 3 * (size_t)v;
            if (x[a] != o->sym_value)
                return gr_error(ctx, GR_EGEOM, "farfield: node %d of loop %d is off the "
                                "symmetry plane (%c = %.17g, plane %.17g)", (int)v, (int)k,
                                "xyz"[a], x[a], o->sym_value);
            if (!(x[a1] > o->lo[a1] && x[a1] < o->hi[a1] && x[a2] > o->lo[a2] &&
                  x[a2] < o->hi[a2]))
                return gr_error(ctx, GR_EGEOM, "farfield: node %d of loop %d is not inside "
                                "the box face (%g %g %g)", (int)v, (int)k, x[0], x[1], x[2]);
        }
        if (ff_loop_len(o, k) < 3)
            return gr_error(ctx, GR_EINVAL, "farfield: loop %d has %d nodes (3 at least)",
                            (int)k, (int)ff_loop_len(o, k));
        total += ff_loop_len(o, k);
    }
    ids = (int32_t *)gr_alloc(ctx, total ? (size_t)total : 1, sizeof(int32_t));
    if (!ids)
        return GR_ENOMEM;
    for (k = 0; k < o->nloop; k++)
        for (i = 0; i < ff_loop_len(o, k); i++)
            ids[j++] = o->loop_node[o->loop_start[k] + i];
    qsort(ids, (size_t)total, sizeof(int32_t), ff_i32_cmp);
    for (i = 1; i < total && rc == GR_OK; i++)
        if (ids[i] == ids[i - 1])
            rc = gr_error(ctx, GR_EGEOM, "farfield: node %d is used twice by the hole loops "
                          "(loops touch or cross)", (int)ids[i]);
    gr_free(ctx, ids);
    return rc;
}

/* ---------------------------------------------------------------------- */

static int ff_finish(ff_box *b, double **xyz, int32_t *nnode, int32_t **out_tri,
                     int32_t **out_zone, int32_t *ntri)
{
    size_t nnew = b->xyz.n / 3, nold = (size_t)b->nnode0;
    double *x = (double *)gr_alloc(b->ctx, 3 * (nold + nnew), sizeof(double));
    if (!x)
        return GR_ENOMEM;
    if (nold)
        memcpy(x, *xyz, 3 * nold * sizeof(double));
    memcpy(x + 3 * nold, b->xyz.data, 3 * nnew * sizeof(double));
    gr_free(b->ctx, *xyz);
    *xyz = x;
    *nnode = (int32_t)(nold + nnew);
    *ntri = (int32_t)b->zone.n;
    *out_tri = (int32_t *)gr_vec_take(b->ctx, &b->tri);
    *out_zone = (int32_t *)gr_vec_take(b->ctx, &b->zone);
    return GR_OK;
}

int gr_farfield_make(gr_ctx *ctx, double **xyz, int32_t *nnode, const gr_farfield_opts *opts,
                     int32_t **out_tri, int32_t **out_zone, int32_t *ntri)
{
    ff_box b;
    ff_field sym;
    int rc, a, side, k;
    if (!ctx || !xyz || !nnode || !opts || !out_tri || !out_zone || !ntri || *nnode < 0 ||
        (*nnode > 0 && !*xyz))
        return gr_error(ctx, GR_EINVAL, "farfield: NULL argument");
    *out_tri = NULL, *out_zone = NULL, *ntri = 0;
    memset(&b, 0, sizeof b);
    memset(&sym, 0, sizeof sym);
    GR_TRY(ff_check_box(ctx, opts, b.nseg));
    if (opts->nloop > 0)
        GR_TRY(ff_check_loops(ctx, *xyz, *nnode, opts));
    b.ctx = ctx;
    b.o = opts;
    b.grad = opts->gradation > 0 ? opts->gradation : 1.2;
    b.nnode0 = *nnode;
    gr_vec_init(&b.xyz, sizeof(double));
    gr_vec_init(&b.tri, sizeof(int32_t));
    gr_vec_init(&b.zone, sizeof(int32_t));
    rc = GR_OK;
    if (opts->nloop > 0) {
        rc = ff_size_build(ctx, *xyz, opts, b.grad, &sym);
        b.sym = &sym;
    }
    if (rc == GR_OK)
        rc = ff_edges(&b);
    for (a = 0; a < 3 && rc == GR_OK; a++)
        for (side = 0; side < 2 && rc == GR_OK; side++) {
            double v = side ? opts->hi[a] : opts->lo[a];
            int on_sym = opts->sym_axis == a && opts->sym_value == v;
            if (on_sym && opts->nloop == 0)
                continue; /* left open for the caller */
            rc = ff_face_mesh(&b, *xyz, a, side, on_sym);
        }
    if (rc == GR_OK)
        rc = ff_finish(&b, xyz, nnode, out_tri, out_zone, ntri);
    for (k = 0; k < 12; k++)
        gr_free(ctx, b.edge[k]);
    ff_field_free(ctx, &sym);
    gr_vec_free(ctx, &b.xyz);
    gr_vec_free(ctx, &b.tri);
    gr_vec_free(ctx, &b.zone);
    return rc;
}
