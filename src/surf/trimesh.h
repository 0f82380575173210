/* trimesh.h - the triangulation on the background surface: starts from
 * the background facets with the ridge curves redistributed to their
 * target nodes, then sweeps of edge splits, edge collapses, swaps toward
 * the Delaunay property and tangential smoothing with re-projection onto
 * the background patch, never across a ridge. */
#ifndef GR_SURF_TRIMESH_H
#define GR_SURF_TRIMESH_H

#include "graft.h"
#include "mesh/pairs.h"
#include "surf/bg.h"
#include "surf/ridge.h"
#include "surf/size.h"

/* out: triangles with the background zones; nleft: background ridge nodes
 * that could not be removed. */
int gr_trimesh_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                   int32_t iterations, gr_mesh *out, int32_t *nleft);

/* The polishing sweeps alone, on a triangulation made otherwise (the
 * advancing front's): swaps, smoothing and the angle repair, never across
 * ridge[2 nridge] (node pairs) or open sides, until nothing changes or
 * after iterations sweeps.  Nodes: xyz[3 nnode], their background facets
 * bgtri (-1: found by projection) and kinds (GR_BG_SMOOTH, _RIDGE,
 * _CORNER; only smooth nodes move or go); facets tri4[4 ntri]: nodes,
 * patch.  A smoothing move is kept while the worst quality of the ring
 * stays >= min(old, qkeep).  out: as gr_trimesh_run's; GR_EGEOM (out
 * untouched) when facets of one part still cross after the crossing
 * repair.  xc: out's crossing pairs, counted by the repair's search over
 * the whole mesh when nothing changed after it (else n = -1). */
int gr_trimesh_polish(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, int32_t nnode,
                      const double *xyz, const int32_t *bgtri, const int8_t *kind,
                      int32_t ntri, const int32_t *tri4, int32_t nridge, const int32_t *ridge,
                      int32_t iterations, double qkeep, gr_mesh *out, gr_xcount *xc);

#endif
