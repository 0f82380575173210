/* surf_merge.h - shared by test_aft and bench_tets: append one triangle
 * surface to another (b's nodes renumbered after a's). */
#ifndef GR_TEST_SURF_MERGE_H
#define GR_TEST_SURF_MERGE_H

#include <string.h>
#include "graft.h"

static int tv_merge_surfaces(gr_ctx *ctx, gr_mesh *a, const gr_mesh *b)
{
    int32_t n = a->nnode, t;
    double *x = (double *)gr_alloc(ctx, 3 * (size_t)(a->nnode + b->nnode), sizeof(double));
    int32_t *tr = (int32_t *)gr_alloc(ctx, 3 * (size_t)(a->ntri + b->ntri), sizeof(int32_t));
    if (!x || !tr) {
        gr_free(ctx, x);
        gr_free(ctx, tr);
        return GR_ENOMEM;
    }
    memcpy(x, a->xyz, 3 * sizeof(double) * (size_t)n);
    memcpy(x + 3 * n, b->xyz, 3 * sizeof(double) * (size_t)b->nnode);
    memcpy(tr, a->tri, 3 * sizeof(int32_t) * (size_t)a->ntri);
    for (t = 0; t < 3 * b->ntri; t++)
        tr[3 * a->ntri + t] = b->tri[t] + n;
    gr_free(ctx, a->xyz);
    gr_free(ctx, a->tri);
    a->xyz = x;
    a->tri = tr;
    a->nnode += b->nnode;
    a->ntri += b->ntri;
    return GR_OK;
}

#endif
