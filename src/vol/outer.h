/* outer.h - a far-field surface given with the geometry (outer.c). */
#ifndef GRAFT_VOL_OUTER_H
#define GRAFT_VOL_OUTER_H
#include "graft.h"

/* geom split into its wall triangles and its far-field triangles (zones
 * named "farfield..." in any case, or typed GR_BC_FIXED), each with its own
 * nodes and zones; outer->ntri == 0 when there are none. */
int gr_vol_split_outer(gr_ctx *ctx, const gr_mesh *geom, gr_mesh *wall, gr_mesh *outer);
/* GR_EGEOM with a message unless outer is closed, consistently oriented,
 * contains every wall node strictly and meets no wall triangle; then its
 * triangles are turned to face into the domain. */
int gr_vol_outer_check(gr_ctx *ctx, gr_mesh *outer, const gr_mesh *wall);
/* Longest edge of the surface. */
double gr_vol_outer_edge(const gr_mesh *outer);

#endif
