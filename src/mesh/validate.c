/* validate.c - indices in range, coordinates finite, arrays present. */
#include "mesh/validate.h"

#include <math.h>
#include "core/ctx.h"
#include "mesh/mesh.h"

static int check_conn(gr_ctx *ctx, const char *name, const char *what, const int32_t *c,
                      int32_t n, int nv, int32_t nnode)
{
    int64_t i, k;
    if (n < 0)
        return gr_error(ctx, GR_ERANGE, "%s: negative %s count %d", name, what, (int)n);
    if (n > 0 && !c)
        return gr_error(ctx, GR_EINVAL, "%s: %d %s but no connectivity", name, (int)n, what);
    for (i = 0; i < n; i++)
        for (k = 0; k < nv; k++) {
            int32_t v = c[i * nv + k];
            if (v < 0 || v >= nnode)
                return gr_error(ctx, GR_ERANGE,
                                "%s: %s %lld node %lld is %lld, outside [1, %d] (1-based)",
                                name, what, (long long)i + 1, (long long)k + 1,
                                (long long)v + 1, (int)nnode);
        }
    return GR_OK;
}

int gr_mesh_validate(gr_ctx *ctx, const gr_mesh *m, const char *name)
{
    int64_t i;
    if (!name)
        name = "mesh";
    if (m->nnode < 0)
        return gr_error(ctx, GR_ERANGE, "%s: negative node count", name);
    if (m->nnode > 0 && !m->xyz)
        return gr_error(ctx, GR_EINVAL, "%s: nodes without coordinates", name);
    for (i = 0; i < 3 * (int64_t)m->nnode; i++)
        if (!isfinite(m->xyz[i]))
            return gr_error(ctx, GR_EGEOM, "%s: node %lld has a non-finite coordinate (%g)",
                            name, (long long)(i / 3) + 1, m->xyz[i]);
    GR_TRY(check_conn(ctx, name, "triangle", m->tri, m->ntri, 3, m->nnode));
    GR_TRY(check_conn(ctx, name, "quad", m->quad, m->nquad, 4, m->nnode));
    GR_TRY(check_conn(ctx, name, "tetrahedron", m->tet, m->ntet, 4, m->nnode));
    GR_TRY(check_conn(ctx, name, "pyramid", m->pyr, m->npyr, 5, m->nnode));
    GR_TRY(check_conn(ctx, name, "prism", m->pri, m->npri, 6, m->nnode));
    GR_TRY(check_conn(ctx, name, "hexahedron", m->hex, m->nhex, 8, m->nnode));
    if ((m->ntri > 0 && !m->tri_zone) || (m->nquad > 0 && !m->quad_zone))
        return gr_error(ctx, GR_EINVAL, "%s: boundary faces without zone tags", name);
    return GR_OK;
}
