/* trimesh.h - the triangulation on the background surface: starts from
 * the background facets with the ridge curves redistributed to their
 * target nodes, then sweeps of edge splits, edge collapses, swaps toward
 * the Delaunay property and tangential smoothing with re-projection onto
 * the background patch, never across a ridge. */
#ifndef GR_SURF_TRIMESH_H
#define GR_SURF_TRIMESH_H

#include "graft.h"
#include "surf/bg.h"
#include "surf/ridge.h"
#include "surf/size.h"

/* out: triangles with the background zones; nleft: background ridge nodes
 * that could not be removed. */
int gr_trimesh_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                   int32_t iterations, gr_mesh *out, int32_t *nleft);

#endif
