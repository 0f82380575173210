/* octree.h - private side of the octree (src/geom/octree.c): the flat node
 * layout, shared with the inside/outside tests (src/geom/inside.c). */
#ifndef GR_GEOM_OCTREE_H
#define GR_GEOM_OCTREE_H

#include <stdint.h>
#include "graft.h"

/* Deepest level: Morton codes carry 21 bits per axis. */
#define GR_OCTREE_MAXDEPTH 21
/* Explicit traversal stack: a popped node pushes at most 8 children and the
 * tree is at most GR_OCTREE_MAXDEPTH + 1 node levels deep, so a depth-first
 * walk holds at most 7 * 21 + 8 entries. */
#define GR_OCTREE_STACK 160

enum { GR_OCTREE_TRIS = 0, GR_OCTREE_POINTS = 1 };

/* One node: a box that bounds everything below it (float, rounded
 * outwards, so it is conservative), its own items item[begin..own_end)
 * (items too large for a child cell), and its children's items
 * item[own_end..end).  Children are contiguous: node[child..child+nchild). */
typedef struct gr_octree_node {
    float lo[3], hi[3];
    int32_t child;       /* first child, -1 for a leaf */
    int32_t begin, own_end, end;
    uint8_t nchild;
    uint8_t depth;       /* level of the cell whose children this node splits */
} gr_octree_node;

/* Far-field data of a node for the fast winding number (Barill et al.
 * 2018), a Taylor expansion about the area centroid c of the node's
 * triangles (a_i area vector = half the right-hand normal, A_i area):
 *   n[j]          = sum_i a_ij                              (dipole)
 *   M[3*j+k]      = sum_i a_ij (g_i - c)_k, g_i centroid      (first moment)
 *   H[6*j+s(k,l)] = sum_i a_ij/A_i int (x - c)_k (x - c)_l dA (second moment,
 *                   symmetric pairs in the order xx yy zz xy yz zx)
 * and far2 = (beta * radius)^2: the expansion is used when |p - c|^2 > far2.
 * M and H live only in the build's scratch; the query reads the terms it
 * evaluates: mt = trace M, ms = symmetric part of M (xx yy zz, then halves
 * of xy+yx, yz+zy, zx+xz), hl = the linear term 3/2 (2 tr2 + rtr) of H and
 * hs = its cubic term r . H r r by monomial (x^3 y^3 z^3 x^2y x^2z y^2x
 * y^2z z^2x z^2y xyz).  The build's record (120 bytes); the query reads
 * gr_octree_wq. */
typedef struct gr_octree_wn {
    double c[3];
    float far2;
    float n[3];
    float mt, ms[6], hl[3], hs[10];
} gr_octree_wn;

/* gr_octree_wn as the query reads it: the same values, the floats
 * widened, so that the far field multiplies without converting (the
 * conversions were a sixth of its instructions).  216 bytes. */
typedef struct gr_octree_wq {
    double c[3];
    double far2;
    double n[3];
    double mt, ms[6], hl[3], hs[10];
} gr_octree_wq;

/* Nearest-triangle layout (triangle trees; defined in octree.c): per node
 * the children's float boxes axis-major, and the triangles' boxes and
 * coordinates copied in item order. */
struct gr_octree_qnode;

/* A node's free box (see octree.c): no item outside the node's subtree
 * has a box that meets its interior (empty when lo > hi).  Batch queries
 * start at the deepest node whose free box holds their ball of
 * candidates. */
struct gr_octree_free {
    float lo[3], hi[3];
    int32_t parent;      /* -1 for the root */
    int32_t end;         /* as node[].end */
};

struct gr_octree {
    int32_t kind;           /* GR_OCTREE_TRIS or GR_OCTREE_POINTS */
    int32_t nitem;
    int32_t nnode;
    const double *xyz;
    const int32_t *tri;     /* NULL for points */
    gr_octree_node *node;   /* nnode, node 0 is the root */
    int32_t *item;          /* nitem item ids in tree order */
    gr_octree_wq *wn;       /* nnode, triangles only; NULL until gr_octree_prepare_winding */
    double lo[3], hi[3];    /* exact bounding box of all items */
    const struct gr_octree_qnode *qn; /* nnode, 64-byte aligned; NULL for points */
    void *qn_mem;           /* the allocation qn lies in */
    const struct gr_octree_free *qf; /* nnode free boxes (octree.c); NULL for points */
    double *tv;             /* 9 * nitem: triangle item[k]'s vertices at 9 k */
    float *tb;              /* 6 * nitem: its box (lo, hi), rounded outwards */
    float *tq;              /* 16 * nitem: its plane and edge bound (octree.c), 64-byte aligned */
    void *tq_mem;           /* the allocation tq lies in */
    double qslack;          /* 2^-36 * largest |coordinate|: the bound's slack */
    int32_t unscaled;       /* every |coordinate| <= GR_CLOSEST_SAFE_HI */
    int32_t fsafe;          /* every |coordinate| <= 2^60: float box distances */
};

/* Segment walk for the ray tests: fn receives each triangle the closed
 * segment p-q meets, with gr_seg_tri's classification; nonzero stops.
 * Returns 1 if stopped, 0 if complete, GR_EINVAL on a bad tree. */
typedef int (*gr_octree_seg_fn)(void *user, int32_t tri, const gr_seg_hit *hit);
int gr_octree_segment_walk(const gr_octree *t, const double p[3], const double q[3],
                           gr_octree_seg_fn fn, void *user);

/* gr_octree_nearest_tri started with triangle hint as the best so far
 * (-1: none): the same answer bit for bit (the nearest with the lowest
 * index, whatever the hint), found faster when the hint is near. */
int32_t gr_octree_nearest_tri_from(const gr_octree *t, const double p[3], int32_t hint,
                                   double closest[3], double *dist);

/* gr_octree_nearest_tri for the points p + 3 order[k], k in [0, n), into
 * id[order[k]], closest and dist (each may be NULL), bit for bit; each
 * query starts from its predecessor's answer, read from the tree's own
 * copy (in the cache), so it is fast when the points are in Morton order. */
void gr_octree_nearest_run(const gr_octree *t, const double *p, const int32_t *order, int32_t n,
                           int32_t *id, double *closest, double *dist);

/* The 9 coordinates of triangle i of a triangle tree. */
void gr_octree_tri_xyz(const gr_octree *t, int32_t i, double out[9]);
/* order[0..n) = the points p[3 n] along the Morton curve of their bounding
 * cube (21 bits per axis, ties by index), non-finite points last. */
int gr_morton_order(gr_ctx *ctx, const double *p, int32_t n, int32_t *order);
/* The same on a grid of 2^levels cells per axis (1..21): ties (points in
 * one cell) by index.  Fewer levels, fewer radix passes (11 levels: 3 of
 * 6), for batches that need only neighbours close in memory. */
int gr_morton_order_levels(gr_ctx *ctx, const double *p, int32_t n, int levels, int32_t *order);

#endif
