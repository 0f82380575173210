/* plane.h - a 2-D constrained Delaunay mesher with refinement (internal to
 * graft, usable by every room above surf).
 *
 * Points are inserted with Bowyer-Watson cavities (exact gr_orient2d and
 * gr_incircle), constraint segments are recovered by edge flips (Sloan
 * 1993) and the triangulation made constrained Delaunay again by Lawson
 * flips.  The domain is what lies inside an odd number of closed segment
 * loops (parity from the unbounded region), so the orientation of the
 * loops does not matter: an outer polygon with holes is one outer loop and
 * one loop per hole.  Refinement follows Ruppert and Chew (circumcentres,
 * Ungor's off-centres for skinny triangles) with one difference: segments
 * are never split.  A point that would encroach a segment (see the diametral
 * lens of 120 degrees) is replaced by the apex of the equilateral triangle
 * on that segment, or dropped; triangles that cannot be improved this way
 * (next to small input angles, or gaps narrower than the segments) are
 * left as they are and counted.  Split segments beforehand where they may
 * be split (e.g. uniformly).
 *
 *        v2                     triangles are counterclockwise;
 *       /  \                    edge i is the one opposite v[i]
 *   e1 /    \ e0
 *     /      \
 *   v0 ------ v1
 *        e2
 */
#ifndef GR_SURF_PLANE_H
#define GR_SURF_PLANE_H

#include <stdint.h>
#include "graft.h"

/* The wanted edge length at p (> 0). */
typedef double (*gr_plane_size_fn)(void *user, const double p[2]);

typedef struct gr_plane_opts {
    gr_plane_size_fn size;  /* NULL: no size limit (quality only) */
    void *size_user;
    double min_angle;       /* degrees, quality bound (0: 25; < 0: no quality
                               refinement; at most 34) */
    double min_edge;        /* no quality-driven point is inserted for a
                               triangle whose shortest edge is below this
                               (0: half the shortest segment) */
    int32_t max_new;        /* cap on new points, GR_EFAIL beyond (0: 2^26) */
    const int32_t *point_id; /* npt ids used in messages (NULL: the index) */
} gr_plane_opts;

typedef struct gr_plane_out {
    int32_t npt;            /* the input points first, same ids, then new */
    double *xy;             /* 2*npt (context allocator) */
    int32_t ntri;
    int32_t *tri;           /* 3*ntri, counterclockwise */
    int32_t nbad;           /* triangles left below min_angle */
    double min_angle;       /* degrees, over all triangles */
} gr_plane_out;

/* Mesh the domain bounded by the segments.
 * in:  xy (2*npt), seg (2*nseg point ids: every segment is kept unsplit
 *      and appears as a triangle edge), opts (NULL: defaults).
 * out: the mesh (free with gr_plane_out_free).
 * Errors: GR_ERANGE (segment id), GR_EINVAL (degenerate segment, options),
 * GR_EGEOM (non-finite or coincident points, a point on a segment,
 * crossing segments, segments that do not close into loops), GR_EFAIL
 * (max_new reached), GR_ENOMEM. */
int gr_plane_mesh(gr_ctx *ctx, const double *xy, int32_t npt, const int32_t *seg, int32_t nseg,
                  const gr_plane_opts *opts, gr_plane_out *out);
void gr_plane_out_free(gr_ctx *ctx, gr_plane_out *out);

/* Smallest angle of triangle a, b, c in degrees. */
double gr_plane_min_angle(const double a[2], const double b[2], const double c[2]);

#endif
