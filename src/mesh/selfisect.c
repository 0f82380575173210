/* selfisect.c - exact self-intersection test of a triangulated surface and
 * tolerance merging of nodes.
 *
 * Self-intersection: every pair of boundary triangles whose bounding boxes
 * overlap (octree) and that share no node is tested with the exact
 * triangle-triangle overlap; pairs sharing one node are tested for an
 * overlap other than that node (the two triangles' other edges against
 * each other), pairs sharing an edge for a fold (the two apexes against
 * the other triangle). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "mesh/mesh.h"

typedef struct si_ctx {
    const gr_mesh *m;
    int32_t t;
    int64_t count;
    int32_t first_a, first_b;
} si_ctx;

/* Do triangles A and B (node ids into xyz) meet anywhere but at their
 * shared nodes?  Shared node count 1: the opposite edge of each against the
 * other triangle; 2: a coplanar fold (apex of one inside the other).  A
 * triangle with a repeated node is no triangle (graft check calls it
 * degenerate): 0. */
int gr_tri_pair_improper(const double *xyz, const int32_t A[3], const int32_t B[3])
{
    double ta[9], tb[9];
    int ia = -1, ib = -1, shared = 0, i, j;
    if (A[0] == A[1] || A[1] == A[2] || A[0] == A[2] || B[0] == B[1] || B[1] == B[2] ||
        B[0] == B[2])
        return 0;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            if (A[i] == B[j]) {
                shared++;
                ia = i;
                ib = j;
            }
    for (i = 0; i < 3; i++) {
        memcpy(ta + 3 * i, xyz + 3 * (size_t)A[i], 3 * sizeof(double));
        memcpy(tb + 3 * i, xyz + 3 * (size_t)B[i], 3 * sizeof(double));
    }
    if (shared == 0)
        return gr_tri_tri_overlap(ta, tb);
    if (shared == 3)
        return 1; /* duplicate facet */
    if (shared == 1) {
        /* the edge of A opposite the shared node against B, and of B against A */
        gr_seg_hit h;
        if (gr_seg_tri(xyz + 3 * (size_t)A[(ia + 1) % 3], xyz + 3 * (size_t)A[(ia + 2) % 3], tb,
                       &h) != GR_SEG_MISS)
            return 1;
        return gr_seg_tri(xyz + 3 * (size_t)B[(ib + 1) % 3], xyz + 3 * (size_t)B[(ib + 2) % 3],
                          ta, &h) != GR_SEG_MISS;
    }
    /* shared edge: a fold when B's apex lies in A's plane on the same side
     * of the edge as A's apex (orient2d on the dominant plane) */
    {
        int32_t e0 = -1, e1 = -1, pa = -1, pb = -1;
        double n[3], u[3], w[3], p0[2], p1[2], qa[2], qb[2], sa, sb;
        int ax, k, x, y;
        for (i = 0; i < 3; i++) {
            int on_b = A[i] == B[0] || A[i] == B[1] || A[i] == B[2];
            if (!on_b)
                pa = A[i];
            else if (e0 < 0)
                e0 = A[i];
            else
                e1 = A[i];
            if (B[i] != A[0] && B[i] != A[1] && B[i] != A[2])
                pb = B[i];
        }
        if (gr_orient3d(ta, ta + 3, ta + 6, xyz + 3 * (size_t)pb) != 0.0)
            return 0;
        for (k = 0; k < 3; k++) {
            u[k] = ta[3 + k] - ta[k];
            w[k] = ta[6 + k] - ta[k];
        }
        n[0] = fabs(u[1] * w[2] - u[2] * w[1]);
        n[1] = fabs(u[2] * w[0] - u[0] * w[2]);
        n[2] = fabs(u[0] * w[1] - u[1] * w[0]);
        ax = n[0] >= n[1] && n[0] >= n[2] ? 0 : n[1] >= n[2] ? 1 : 2;
        x = (ax + 1) % 3;
        y = (ax + 2) % 3;
        p0[0] = xyz[3 * (size_t)e0 + x];
        p0[1] = xyz[3 * (size_t)e0 + y];
        p1[0] = xyz[3 * (size_t)e1 + x];
        p1[1] = xyz[3 * (size_t)e1 + y];
        qa[0] = xyz[3 * (size_t)pa + x];
        qa[1] = xyz[3 * (size_t)pa + y];
        qb[0] = xyz[3 * (size_t)pb + x];
        qb[1] = xyz[3 * (size_t)pb + y];
        sa = gr_orient2d(p0, p1, qa);
        sb = gr_orient2d(p0, p1, qb);
        return (sa > 0 && sb > 0) || (sa < 0 && sb < 0);
    }
}

static int si_visit(void *user, int32_t u)
{
    si_ctx *c = (si_ctx *)user;
    if (u <= c->t)
        return 0;
    if (gr_tri_pair_improper(c->m->xyz, c->m->tri + 3 * c->t, c->m->tri + 3 * u)) {
        if (c->count++ == 0) {
            c->first_a = c->t;
            c->first_b = u;
        }
    }
    return 0;
}

int gr_surface_intersections(gr_ctx *ctx, const gr_mesh *m, int64_t *count, int32_t *first_a,
                             int32_t *first_b)
{
    gr_octree *tree;
    si_ctx c;
    int32_t t;
    *count = 0;
    *first_a = *first_b = -1;
    if (m->ntri == 0)
        return GR_OK;
    GR_TRY(gr_octree_build_tris(ctx, m->xyz, m->tri, m->ntri, &tree));
    memset(&c, 0, sizeof c);
    c.m = m;
    c.first_a = c.first_b = -1;
    for (t = 0; t < m->ntri; t++) {
        double lo[3], hi[3];
        int k, j;
        for (j = 0; j < 3; j++) {
            lo[j] = hi[j] = m->xyz[3 * m->tri[3 * t] + j];
            for (k = 1; k < 3; k++) {
                double x = m->xyz[3 * m->tri[3 * t + k] + j];
                if (x < lo[j]) lo[j] = x;
                if (x > hi[j]) hi[j] = x;
            }
        }
        c.t = t;
        gr_octree_box_tris(tree, lo, hi, si_visit, &c);
    }
    gr_octree_free(ctx, tree);
    *count = c.count;
    *first_a = c.first_a;
    *first_b = c.first_b;
    return GR_OK;
}

/* ---- tolerance merge ---- */

static int32_t si_find(int32_t *parent, int32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

typedef struct si_cell {
    int64_t key;
    int32_t node;
} si_cell;

static int si_cell_cmp(const void *a, const void *b)
{
    const si_cell *x = (const si_cell *)a, *y = (const si_cell *)b;
    return x->key < y->key ? -1 : x->key > y->key ? 1 : (x->node > y->node) - (x->node < y->node);
}

static int64_t si_key(const double *p, const double *lo, double cell, int dx, int dy, int dz)
{
    int64_t i = (int64_t)floor((p[0] - lo[0]) / cell) + dx;
    int64_t j = (int64_t)floor((p[1] - lo[1]) / cell) + dy;
    int64_t k = (int64_t)floor((p[2] - lo[2]) / cell) + dz;
    return (i * 2097152 + j) * 2097152 + k;
}

static int si_lookup(const si_cell *cells, int32_t n, int64_t key)
{
    int32_t lo = 0, hi = n;
    while (lo < hi) {
        int32_t mid = lo + (hi - lo) / 2;
        if (cells[mid].key < key) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

int gr_mesh_merge_nodes(gr_ctx *ctx, gr_mesh *m, double tol, int32_t *nmerged)
{
    int32_t n = m->nnode, i, t, nt = 0, nn = 0, *parent, *map;
    si_cell *cells;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}, cell;
    *nmerged = 0;
    if (!(tol > 0) || n == 0)
        return tol > 0 ? GR_OK : gr_error(ctx, GR_EINVAL, "merge tolerance must be positive");
    if (m->ntet || m->npyr || m->npri || m->nhex || m->nquad)
        return gr_error(ctx, GR_EUNSUPPORTED, "tolerance merge works on triangle surfaces only");
    for (i = 0; i < n; i++) {
        int k;
        for (k = 0; k < 3; k++) {
            if (m->xyz[3 * i + k] < lo[k]) lo[k] = m->xyz[3 * i + k];
            if (m->xyz[3 * i + k] > hi[k]) hi[k] = m->xyz[3 * i + k];
        }
    }
    cell = tol;
    {
        double span = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
        if (span / cell > 2.0e6)
            return gr_error(ctx, GR_EINVAL, "merge tolerance %g is too small for a model of "
                            "size %g (at most 5e-7 of it)", tol, span);
    }
    parent = (int32_t *)gr_alloc(ctx, (size_t)n, sizeof(int32_t));
    map = (int32_t *)gr_alloc(ctx, (size_t)n, sizeof(int32_t));
    cells = (si_cell *)gr_alloc(ctx, (size_t)n, sizeof(si_cell));
    if (!parent || !map || !cells) {
        gr_free(ctx, parent);
        gr_free(ctx, map);
        gr_free(ctx, cells);
        return GR_ENOMEM;
    }
    for (i = 0; i < n; i++) {
        parent[i] = i;
        cells[i].key = si_key(m->xyz + 3 * i, lo, cell, 0, 0, 0);
        cells[i].node = i;
    }
    qsort(cells, (size_t)n, sizeof *cells, si_cell_cmp);
    for (i = 0; i < n; i++) {
        const double *p = m->xyz + 3 * i;
        int dx, dy, dz;
        for (dx = -1; dx <= 1; dx++)
            for (dy = -1; dy <= 1; dy++)
                for (dz = -1; dz <= 1; dz++) {
                    int64_t key = si_key(p, lo, cell, dx, dy, dz);
                    int32_t j;
                    for (j = si_lookup(cells, n, key); j < n && cells[j].key == key; j++) {
                        int32_t o = cells[j].node;
                        const double *q = m->xyz + 3 * o;
                        double d = sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                        (p[2] - q[2]) * (p[2] - q[2]));
                        if (o != i && d <= tol) {
                            int32_t ra = si_find(parent, i), rb = si_find(parent, o);
                            if (ra != rb)
                                parent[ra > rb ? ra : rb] = ra < rb ? ra : rb;
                        }
                    }
                }
    }
    for (i = 0; i < n; i++)
        map[i] = -1;
    for (i = 0; i < n; i++) {
        int32_t r = si_find(parent, i);
        if (map[r] < 0) {
            map[r] = nn;
            memmove(m->xyz + 3 * nn, m->xyz + 3 * r, 3 * sizeof(double));
            nn++;
        }
        map[i] = map[r];
    }
    for (t = 0; t < m->ntri; t++) {
        int32_t a = map[m->tri[3 * t]], b = map[m->tri[3 * t + 1]], c = map[m->tri[3 * t + 2]];
        if (a == b || b == c || c == a)
            continue;
        m->tri[3 * nt] = a;
        m->tri[3 * nt + 1] = b;
        m->tri[3 * nt + 2] = c;
        m->tri_zone[nt++] = m->tri_zone[t];
    }
    *nmerged = n - nn;
    m->nnode = nn;
    m->ntri = nt;
    gr_free(ctx, parent);
    gr_free(ctx, map);
    gr_free(ctx, cells);
    return GR_OK;
}
