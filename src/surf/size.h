/* size.h - the size field of the surface mesher: a target edge length at
 * every background node (uniform size, refined by curvature and boxes,
 * gradation limited along background edges), interpolated linearly on the
 * background triangles. */
#ifndef GR_SURF_SIZE_H
#define GR_SURF_SIZE_H

#include "graft.h"
#include "surf/bg.h"

typedef struct gr_sizef {
    double *h;    /* per background node */
    double hmin, hmax;
    double grad;  /* gradation: sizes of points d apart differ by <= (grad - 1) d */
} gr_sizef;

int gr_sizef_build(gr_ctx *ctx, gr_sizef *sf, const gr_bg *bg, const gr_surf_opts *o);
void gr_sizef_free(gr_ctx *ctx, gr_sizef *sf);
/* Size at point x lying on background triangle t. */
double gr_sizef_at(const gr_sizef *sf, const gr_bg *bg, int32_t t, const double x[3]);

#endif
