/* measure.h - element topology tables (faces, edges, corners) and the
 * element measures computed in one pass (volume, mean ratio, dihedral
 * angles, aspect ratio, equiangle skewness).
 *
 * Face tables: every face is listed with its OUTWARD orientation (the
 * right-hand normal of the node cycle points out of the element).  A
 * boundary face, whose normal points into the volume, is therefore the
 * reverse cycle of its element's face, and two neighbours list a shared
 * face in opposite cycles.  Local node numbers are UGRID's (graft.h):
 *
 *   tetrahedron            pyramid (apex 2)        prism               hexahedron
 *   f0 1 2 3 (opp. 0)      f0 0 1 4 3 (base)       f0 0 2 1 (bottom)   f0 0 3 2 1 (bottom)
 *   f1 0 3 2 (opp. 1)      f1 1 0 2                f1 3 4 5 (top)      f1 4 5 6 7 (top)
 *   f2 0 1 3 (opp. 2)      f2 4 1 2                f2 0 1 4 3          f2 0 1 5 4
 *   f3 0 2 1 (opp. 3)      f3 3 4 2                f3 1 2 5 4          f3 1 2 6 5
 *                          f4 0 3 2                f4 2 0 3 5          f4 2 3 7 6
 *                                                                      f5 3 0 4 7
 *
 * Corner tetrahedra (v, a, b, c): corner v and its three neighbours, ordered
 * so that det(a-v, b-v, c-v) > 0 for a valid element:
 *
 *   tetrahedron  (0 1 2 3)
 *   pyramid      (0 3 1 2) (1 0 4 2) (4 1 3 2) (3 4 0 2)   base corners + apex
 *   prism        (0 1 2 3) (1 2 0 4) (2 0 1 5) (3 5 4 0) (4 3 5 1) (5 4 3 2)
 *   hexahedron   (0 1 3 4) (1 2 0 5) (2 3 1 6) (3 0 2 7)
 *                (4 7 5 0) (5 4 6 1) (6 5 7 2) (7 6 4 3)
 *
 * Edge tables: each edge (a, b) with the two faces f, g that meet there.
 */
#ifndef GR_GEOM_MEASURE_H
#define GR_GEOM_MEASURE_H

#include <stdint.h>
#include "graft.h"

/* Faces per kind (4, 5, 5, 6); gr_elem_face_tab[kind][f] = {nv, n0..n3}. */
extern const int gr_elem_nface_tab[4];
extern const int8_t gr_elem_face_tab[4][6][5];
/* Edges per kind (6, 8, 9, 12); gr_elem_edge_tab[kind][e] = {a, b, f, g}. */
extern const int gr_elem_nedge_tab[4];
extern const int8_t gr_elem_edge_tab[4][12][4];
/* Corner tetrahedra per kind (1, 4, 6, 8); {v, a, b, c}. */
extern const int gr_elem_ncorner_tab[4];
extern const int8_t gr_elem_corner_tab[4][8][4];

/* Everything gr_mesh_check needs about one element, computed together so
 * that the edge vectors and face normals are formed once. */
typedef struct gr_elem_meas {
    double volume;    /* signed */
    double quality;   /* mean ratio, negative when inverted */
    double dih_min;   /* degrees */
    double dih_max;
    double aspect;    /* >= 1; HUGE_VAL when degenerate */
    double skew;      /* equiangle skewness of the faces, in [0, 1] */
} gr_elem_meas;

/* kind GR_TET..GR_HEX (anything else: all zeros). */
void gr_elem_measure_all(int kind, const double *xyz, const int32_t *nodes, gr_elem_meas *out);

/* Angle at a between a-b and a-c, in degrees (atan2 of |u x w| and u . w:
 * accurate near 0 and 180; 0 when a side has zero length). */
double gr_corner_angle(const double a[3], const double b[3], const double c[3]);
/* Right-hand normal of the triangle a, b, c, not normalised:
 * n = (b - a) x (c - a) (twice the area long). */
void gr_tri_normal(const double a[3], const double b[3], const double c[3], double n[3]);
/* Area of the triangle a, b, c. */
double gr_tri_area(const double a[3], const double b[3], const double c[3]);

/* Equiangle skewness of one polygon face (3 or 4 nodes) and the smallest
 * and largest corner angle in degrees (any of the outputs may be NULL). */
double gr_face_skew(int nv, const double *xyz, const int32_t *nodes, double *amin,
                    double *amax);

#endif
