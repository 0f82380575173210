/* batch.c - many octree queries at once: gr_octree_nearest_tris and
 * gr_winding_numbers.
 *
 * Queries in random order are bound by memory latency (each one walks its
 * own path of nodes and leaves), so a batch is first put in Morton order:
 * consecutive queries then share most of their nodes and triangles in the
 * caches, and each starts from its predecessor's answer (a near first
 * bound that prunes from the root down; it does not change the answer).  The sorted range is cut into chunks that the threads of
 * gr_par_for claim in order.  Each answer is the single query's answer, so
 * the results do not depend on the order or the thread count. */
#include <math.h>
#include <stddef.h>

#include "core/ctx.h"
#include "core/par.h"
#include "geom/octree.h"

#define BATCH_GRAIN 2048
/* Morton cells of 2^-11 of the points' span: finer than any leaf of a
 * tree that a batch's points sample densely enough to share caches, and 3
 * radix passes instead of 6 (the sort was 7% of a batch). */
#define BATCH_LEVELS 11

typedef struct batch_job {
    const gr_octree *t;
    const double *p;
    const int32_t *order;
    int32_t *id;
    double *closest, *dist, *w;
} batch_job;

static void batch_nearest_run(void *user, int32_t lo, int32_t hi)
{
    const batch_job *j = (const batch_job *)user;
    gr_octree_nearest_run(j->t, j->p, j->order + lo, hi - lo, j->id, j->closest, j->dist);
}

static void batch_winding_run(void *user, int32_t lo, int32_t hi)
{
    const batch_job *j = (const batch_job *)user;
    int32_t k;
    for (k = lo; k < hi; k++) {
        size_t i = (size_t)j->order[k];
        j->w[i] = gr_winding_number(j->t, j->p + 3 * i);
    }
}

static int batch_run(gr_ctx *ctx, batch_job *j, int32_t n, int nthread, gr_par_fn fn)
{
    int32_t *order;
    int rc;
    if (n == 0)
        return GR_OK;
    order = (int32_t *)gr_alloc(ctx, (size_t)n, sizeof *order);
    if (!order)
        return GR_ENOMEM;
    rc = gr_morton_order_levels(ctx, j->p, n, BATCH_LEVELS, order);
    if (rc == GR_OK) {
        j->order = order;
        gr_par_for(nthread, n, BATCH_GRAIN, fn, j);
    }
    gr_free(ctx, order);
    return rc;
}

int gr_octree_nearest_tris(gr_ctx *ctx, const gr_octree *t, int32_t n, const double *p,
                           int nthread, int32_t *id, double *closest, double *dist)
{
    batch_job j;
    if (!ctx)
        return GR_EINVAL;
    if (!t || t->kind != GR_OCTREE_TRIS || n < 0 || (n > 0 && !p))
        return gr_error(ctx, GR_EINVAL, "nearest triangles: no triangle tree, points or count");
    j.t = t;
    j.p = p;
    j.id = id;
    j.closest = closest;
    j.dist = dist;
    j.w = NULL;
    return batch_run(ctx, &j, n, nthread, batch_nearest_run);
}

int gr_winding_numbers(gr_ctx *ctx, gr_octree *t, int32_t n, const double *p, int nthread,
                       double *w)
{
    batch_job j;
    if (!ctx)
        return GR_EINVAL;
    if (!t || t->kind != GR_OCTREE_TRIS || n < 0 || (n > 0 && (!p || !w)))
        return gr_error(ctx, GR_EINVAL, "winding numbers: no triangle tree, points or output");
    if (n > 0) /* before the threads start: the queries then only read t */
        GR_TRY(gr_octree_prepare_winding(ctx, t));
    j.t = t;
    j.p = p;
    j.id = NULL;
    j.closest = j.dist = NULL;
    j.w = w;
    return batch_run(ctx, &j, n, nthread, batch_winding_run);
}
