/* segtri.h - private helpers shared by segtri.c and tritri.c: exact point
 * location in a triangle, coplanar segment clipping and 3-D segment-segment
 * intersection, all deciding with gr_orient2d / gr_orient3d signs only.
 *
 * Feature codes ("loc") of a point relative to a triangle, the same numbers
 * as gr_isect_point.feature:
 *   0..2  relative interior of edge k (vertex k to vertex (k+1)%3)
 *   3..5  vertex k-3
 *   6     interior (GR_LOC_FACE)
 *  -1     outside (GR_LOC_OUT)
 * Along a segment p-q: 0 = p, 1 = q, 2 = relative interior. */
#ifndef GR_GEOM_SEGTRI_H
#define GR_GEOM_SEGTRI_H

#include "graft.h"

#define GR_LOC_OUT (-1)
#define GR_LOC_FACE 6

/* A point of an intersection with its features on both operands. */
typedef struct gr_fpt {
    int fa, fb;     /* feature on operand a (segment or triangle) and b */
    double xyz[3];
} gr_fpt;

/* Sign of a double: -1, 0, 1. */
int gr_sgn(double x);

/* The coordinate axis to drop so that the projected triangle has a nonzero
 * exact orient2d, preferring the largest normal component; -1 when the
 * triangle is degenerate (collinear or a point).  *s receives the sign of
 * the projected orient2d. */
int gr_tri_drop_axis(const double t[9], int *s);
/* Project p onto the plane of the two axes other than `axis`, keeping a
 * right-handed order (axis+1, axis+2). */
void gr_proj_drop(const double p[3], int axis, double o[2]);
/* Exact location of a point x coplanar with t (projected with axis, s as
 * given by gr_tri_drop_axis): a loc code. */
int gr_loc_tri_coplanar(const double x[3], const double t[9], int axis, int s);

/* Indices of the two extreme vertices of a degenerate triangle (equal for a
 * point); exact coordinate comparisons. */
void gr_tri_hull(const double t[9], int *i0, int *i1);

/* Segment p-q against a non-degenerate triangle t, knowing sp, sq: the
 * signs of gr_orient3d(t0,t1,t2,p) and (..,q), not both zero and not the
 * same nonzero sign.  Fills hit (kind, feature, seg_end, xyz). */
int gr_seg_tri_nc(const double p[3], const double q[3], const double t[9], int sp, int sq,
                  gr_seg_hit *hit);

/* Closed segment p-q (p == q allowed) lying in the plane of the
 * non-degenerate triangle t: the 0, 1 or 2 distinct points bounding their
 * intersection, fa a segment code, fb a loc code. */
int gr_seg_tri_coplanar(const double p[3], const double q[3], const double t[9], int axis,
                        int s, gr_fpt out[2]);

/* Closed segments p-q and a-b in 3-D (either may be a point): the 0, 1 or 2
 * distinct points bounding their intersection, fa and fb segment codes. */
int gr_seg_seg3(const double p[3], const double q[3], const double a[3], const double b[3],
                gr_fpt out[2]);

#endif
