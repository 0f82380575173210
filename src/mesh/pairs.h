/* pairs.h - the pairs of triangles of a surface whose bounding boxes
 * meet, each visited once (the candidates of a self-intersection search),
 * and the exact crossing test of a pair. */
#ifndef GR_MESH_PAIRS_H
#define GR_MESH_PAIRS_H

#include <stdint.h>
#include "graft.h"

/* Visitor of one pair, a < b: nonzero stops the search (returned). */
typedef int (*gr_pair_visit_fn)(void *user, int32_t a, int32_t b);

/* in: ntri triangles tri[3 ntri] over nodes xyz (finite).  Calls fn once
 * for every unordered pair whose closed boxes meet, in no promised order.
 * Returns GR_OK, GR_ENOMEM, or fn's nonzero value. */
int gr_tri_box_pairs(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                     gr_pair_visit_fn fn, void *user);

/* A surface's crossing pairs (all pairs for which gr_tri_pair_crosses
 * holds) and the lowest of them (a < b, -1 none); n = -1: not counted. */
typedef struct gr_xcount {
    int64_t n;
    int32_t a, b;
} gr_xcount;

/* Do triangles A and B meet other than at shared nodes?  The answer of
 * gr_tri_pair_improper (mesh/mesh.h), most pairs decided before it by
 * cheaper exact tests (filtered plane sides, projections). */
int gr_tri_pair_crosses(const double *xyz, const int32_t A[3], const int32_t B[3]);

/* The crossing pairs of ntri triangles tri[3 ntri] over xyz, the pairs
 * gr_surface_intersections (mesh/mesh.h) finds, by gr_tri_box_pairs' grid
 * at a fraction of the octree's cost: their count and the lowest pair in
 * out, and each pair (a < b, in no promised order) to pair unless it is
 * NULL.  Returns GR_OK or GR_ENOMEM. */
int gr_tri_crossings(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                     void (*pair)(void *user, int32_t a, int32_t b), void *user,
                     gr_xcount *out);

#endif
