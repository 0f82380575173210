/* outer.c - a far-field surface given with the geometry instead of the
 * automatic box: the zones of the geometry named "farfield..." (any case)
 * or typed GR_BC_FIXED.  Their faces are kept exactly (the tetrahedra
 * connect to them as given); the surface must be closed and manifold,
 * contain the walls and not cross them.  Its triangles are turned so that
 * their normals point into the domain, as the box's do. */
#include <ctype.h>
#include <stdint.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "mesh/mesh.h"
#include "vol/outer.h"

static int out_is_far(const gr_zone *z)
{
    static const char key[] = "farfield";
    size_t i;
    if (z->type == GR_BC_FIXED)
        return 1;
    for (i = 0; key[i]; i++)
        if (tolower((unsigned char)z->name[i]) != key[i])
            return 0;
    return 1;
}

/* Per triangle of g: 1 if its zone is a far-field zone. */
static int out_marks(gr_ctx *ctx, const gr_mesh *g, char **far, int32_t *nfar)
{
    int32_t i;
    *nfar = 0;
    *far = (char *)gr_alloc(ctx, (size_t)g->ntri + 1, 1);
    if (!*far)
        return GR_ENOMEM;
    for (i = 0; i < g->ntri; i++) {
        const gr_zone *z = g->tri_zone ? gr_mesh_zone(g, g->tri_zone[i]) : NULL;
        (*far)[i] = (char)(z && out_is_far(z));
        *nfar += (*far)[i];
    }
    return GR_OK;
}

/* The triangles with far[i] == want, their nodes renumbered, and the zones
 * they use. */
static int out_pick(gr_ctx *ctx, const gr_mesh *g, const char *far, int want, gr_mesh *m)
{
    int32_t *map = (int32_t *)gr_alloc(ctx, (size_t)g->nnode + 1, sizeof *map), i, n = 0, t = 0;
    int rc = GR_OK;
    int k;
    if (!map)
        return GR_ENOMEM;
    for (i = 0; i < g->nnode; i++)
        map[i] = -1;
    for (i = 0; i < g->ntri; i++)
        if (far[i] == want)
            for (k = 0; k < 3; k++)
                if (map[g->tri[3 * i + k]] < 0)
                    map[g->tri[3 * i + k]] = n++;
    m->xyz = (double *)gr_alloc(ctx, 3 * (size_t)n + 1, sizeof(double));
    m->tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)g->ntri + 1, sizeof(int32_t));
    m->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)g->ntri + 1, sizeof(int32_t));
    if (!m->xyz || !m->tri || !m->tri_zone)
        rc = GR_ENOMEM;
    for (i = 0; rc == GR_OK && i < g->nnode; i++)
        if (map[i] >= 0)
            memcpy(m->xyz + 3 * (size_t)map[i], g->xyz + 3 * (size_t)i, 3 * sizeof(double));
    for (i = 0; rc == GR_OK && i < g->ntri; i++)
        if (far[i] == want) {
            for (k = 0; k < 3; k++)
                m->tri[3 * t + k] = map[g->tri[3 * i + k]];
            m->tri_zone[t++] = g->tri_zone ? g->tri_zone[i] : 0;
        }
    m->nnode = n;
    m->ntri = t;
    for (i = 0; rc == GR_OK && i < g->nzone; i++) {
        int32_t j;
        for (j = 0; j < t && m->tri_zone[j] != g->zone[i].tag; j++)
            ;
        if (j < t)
            rc = gr_mesh_add_zone(ctx, m, g->zone[i].tag, g->zone[i].type, g->zone[i].name);
    }
    gr_free(ctx, map);
    return rc;
}

int gr_vol_split_outer(gr_ctx *ctx, const gr_mesh *geom, gr_mesh *wall, gr_mesh *outer)
{
    char *far;
    int32_t nfar;
    int rc;
    gr_mesh_init(wall);
    gr_mesh_init(outer);
    GR_TRY(out_marks(ctx, geom, &far, &nfar));
    rc = out_pick(ctx, geom, far, 0, wall);
    if (rc == GR_OK && nfar > 0)
        rc = out_pick(ctx, geom, far, 1, outer);
    gr_free(ctx, far);
    if (rc != GR_OK) {
        gr_mesh_free(ctx, wall);
        gr_mesh_free(ctx, outer);
    }
    return rc;
}

static int out_cmp_u64(const void *pa, const void *pb)
{
    uint64_t x = *(const uint64_t *)pa, y = *(const uint64_t *)pb;
    return x < y ? -1 : x > y;
}

static uint64_t out_dkey(int32_t a, int32_t b)
{
    return ((uint64_t)(uint32_t)a << 32) | (uint32_t)b;
}

/* Directed edge keys e[0..n) sorted: how many times key k is there. */
static size_t out_count(const uint64_t *e, size_t n, uint64_t k)
{
    size_t lo = 0, hi = n, c = 0;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (e[mid] < k)
            lo = mid + 1;
        else
            hi = mid;
    }
    while (lo + c < n && e[lo + c] == k)
        c++;
    return c;
}

/* Every edge in exactly two triangles, running opposite ways. */
static int out_closed(gr_ctx *ctx, const gr_mesh *m)
{
    size_t n = 3 * (size_t)m->ntri, i;
    uint64_t *e = (uint64_t *)gr_alloc(ctx, n + 1, sizeof *e);
    int64_t bad = 0;
    if (!e)
        return GR_ENOMEM;
    for (i = 0; i < n; i++)
        e[i] = out_dkey(m->tri[i], m->tri[i - i % 3 + (i + 1) % 3]);
    qsort(e, n, sizeof *e, out_cmp_u64);
    for (i = 0; i < n; i++) {
        uint64_t r = out_dkey((int32_t)(e[i] & 0xffffffffu), (int32_t)(e[i] >> 32));
        bad += (i > 0 && e[i] == e[i - 1]) || out_count(e, n, r) != 1;
    }
    gr_free(ctx, e);
    if (bad > 0)
        return gr_error(ctx, GR_EGEOM, "farfield surface: not closed and consistently "
                        "oriented (%lld edges open, repeated or running the same way twice)",
                        (long long)bad);
    return GR_OK;
}

static double out_volume6(const gr_mesh *m)
{
    double v = 0.0;
    int32_t i;
    for (i = 0; i < m->ntri; i++) {
        const double *a = m->xyz + 3 * (size_t)m->tri[3 * i];
        const double *b = m->xyz + 3 * (size_t)m->tri[3 * i + 1];
        const double *c = m->xyz + 3 * (size_t)m->tri[3 * i + 2];
        v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return v;
}

/* Wall nodes all strictly inside the outer surface (exact ray parity). */
static int out_contains(gr_ctx *ctx, const gr_octree *t, const gr_mesh *wall)
{
    int32_t i;
    int rc = GR_OK;
    for (i = 0; i < wall->nnode && rc == GR_OK; i++) {
        const double *p = wall->xyz + 3 * (size_t)i;
        int in = gr_point_inside(t, p);
        if (in < 0 && in != -1)
            rc = in;
        else if (in != 1)
            rc = gr_error(ctx, GR_EGEOM, "farfield surface does not contain the wall: "
                          "wall node %d at (%g, %g, %g) is %s it", (int)i, p[0], p[1], p[2],
                          in == 0 ? "outside" : "on");
    }
    return rc;
}

typedef struct out_probe {
    const gr_mesh *outer;
    double w[9];
    int32_t hit;
} out_probe;

static int out_probe_tri(void *user, int32_t t)
{
    out_probe *q = (out_probe *)user;
    double o[9];
    int k;
    for (k = 0; k < 3; k++)
        memcpy(o + 3 * k, q->outer->xyz + 3 * (size_t)q->outer->tri[3 * t + k],
               3 * sizeof(double));
    if (!gr_tri_tri_overlap(q->w, o))
        return 0;
    q->hit = t;
    return 1;
}

/* No wall triangle crosses or touches an outer one. */
static int out_apart(gr_ctx *ctx, const gr_octree *t, const gr_mesh *outer,
                     const gr_mesh *wall)
{
    out_probe q;
    int32_t i;
    int k;
    q.outer = outer;
    q.hit = -1;
    for (i = 0; i < wall->ntri && q.hit < 0; i++) {
        double lo[3], hi[3];
        for (k = 0; k < 3; k++)
            memcpy(q.w + 3 * k, wall->xyz + 3 * (size_t)wall->tri[3 * i + k], 3 * sizeof(double));
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(q.w[k], fmin(q.w[3 + k], q.w[6 + k]));
            hi[k] = fmax(q.w[k], fmax(q.w[3 + k], q.w[6 + k]));
        }
        gr_octree_box_tris(t, lo, hi, out_probe_tri, &q);
    }
    if (q.hit >= 0)
        return gr_error(ctx, GR_EGEOM, "farfield surface meets the wall: its triangle %d and "
                        "wall triangle %d near (%g, %g, %g)", (int)q.hit, (int)(i - 1), q.w[0],
                        q.w[1], q.w[2]);
    return GR_OK;
}

int gr_vol_outer_check(gr_ctx *ctx, gr_mesh *outer, const gr_mesh *wall)
{
    gr_octree *t = NULL;
    int32_t i;
    int rc;
    if (outer->ntri < 4)
        return gr_error(ctx, GR_EGEOM, "farfield surface: %d triangles cannot enclose the wall",
                        (int)outer->ntri);
    GR_TRY(out_closed(ctx, outer));
    GR_TRY(gr_octree_build_tris(ctx, outer->xyz, outer->tri, outer->ntri, &t));
    rc = out_contains(ctx, t, wall);
    if (rc == GR_OK)
        rc = out_apart(ctx, t, outer, wall);
    gr_octree_free(ctx, t);
    GR_TRY(rc);
    if (out_volume6(outer) > 0.0) /* outward as in STL: turn into the domain */
        for (i = 0; i < outer->ntri; i++) {
            int32_t s = outer->tri[3 * i + 1];
            outer->tri[3 * i + 1] = outer->tri[3 * i + 2];
            outer->tri[3 * i + 2] = s;
        }
    return GR_OK;
}

double gr_vol_outer_edge(const gr_mesh *outer)
{
    double h = 0.0;
    int32_t i;
    int k;
    for (i = 0; i < outer->ntri; i++)
        for (k = 0; k < 3; k++) {
            const double *a = outer->xyz + 3 * (size_t)outer->tri[3 * i + k];
            const double *b = outer->xyz + 3 * (size_t)outer->tri[3 * i + (k + 1) % 3];
            double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                            (a[2] - b[2]) * (a[2] - b[2]));
            h = fmax(h, d);
        }
    return h;
}
