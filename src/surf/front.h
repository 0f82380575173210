/* front.h - the direct advancing-front triangulation of the surface mesher
 * (Ito and Nakahashi's approach): patch by patch, the front starts from
 * the ridge nodes distributed on the curves around the patch, new points
 * are placed in the tangent plane from the local size and projected onto
 * the background patch; then swaps toward the Delaunay property (never
 * across ridges) and smoothing with re-projection. */
#ifndef GR_SURF_FRONT_H
#define GR_SURF_FRONT_H

#include "graft.h"
#include "mesh/pairs.h"
#include "surf/bg.h"
#include "surf/ridge.h"
#include "surf/size.h"

/* in: the analysed background, its size field and ridge node distribution;
 * iterations: improvement sweeps after the front has closed.
 * out: triangles with the background zones; nleft: always 0 (the ridge
 * nodes are the distributed ones, no background ridge node is kept);
 * xc: out's crossing pairs when the polishing counted them (n = -1 not). */
int gr_front_run(gr_ctx *ctx, const gr_bg *bg, const gr_sizef *sf, const gr_ridges *rd,
                 int32_t iterations, gr_mesh *out, int32_t *nleft, gr_xcount *xc);

#endif
