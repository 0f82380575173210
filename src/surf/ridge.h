/* ridge.h - node distribution on the ridge curves of the background:
 * from the size field (equidistribution of 1/h along arc length) or from
 * the ridge table (the paper's input D: node counts per ridge, junction
 * spacing corrected to the smallest spacing meeting there, Vinokur's
 * two-sided stretching between the two end spacings). */
#ifndef GR_SURF_RIDGE_H
#define GR_SURF_RIDGE_H

#include "graft.h"
#include "surf/bg.h"
#include "surf/size.h"

typedef struct gr_ridges {
    int32_t *ptr;  /* ncurve+1 offsets into s */
    double *s;     /* target arc lengths along each curve, 0 ... L */
} gr_ridges;

int gr_ridges_build(gr_ctx *ctx, gr_ridges *r, const gr_bg *bg, const gr_sizef *sf,
                    const gr_surf_opts *o);
void gr_ridges_free(gr_ctx *ctx, gr_ridges *r);
/* Corners of bg where a patch's angle (sum of its facets' angles there)
 * is under below degrees: their number, the smallest corner angle of all
 * and its node (-1: no corner).  No facet at such a corner can have a
 * larger angle there. */
int gr_ridges_sharp_corners(gr_ctx *ctx, const gr_bg *bg, double below, int32_t *count,
                            double *min_angle, int32_t *where);

#endif
