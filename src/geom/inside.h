/* inside.h - private side of the inside/outside tests (src/geom/inside.c):
 * the ray sequence of gr_point_inside, exposed so that tests can build a
 * ray that meets an edge exactly. */
#ifndef GR_GEOM_INSIDE_H
#define GR_GEOM_INSIDE_H

#include "graft.h"

/* Number of rays gr_point_inside shoots before it falls back to the
 * winding number. */
#define GR_INSIDE_MAX_RAYS 64

/* End q of the k-th ray from p (p inside t's bounding box): p plus a power
 * of two times the k-th integer direction, far beyond the box. */
void gr_inside_ray(const gr_octree *t, const double p[3], int k, double q[3]);
/* Parity of the proper crossings of segment p-q with the surface: 0 or 1;
 * -1 if the segment meets an edge, a vertex, lies in a triangle's plane or
 * touches at an end (the ray must be shot again); GR_EINVAL on a bad tree. */
int gr_inside_parity(const gr_octree *t, const double p[3], const double q[3]);
/* 1 if p lies exactly on the closed triangle v (exact predicates). */
int gr_point_on_tri(const double v[9], const double p[3]);

#endif
