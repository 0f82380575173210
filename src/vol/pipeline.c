/* pipeline.c - the baseline hybrid mesh (graft mesh): wall surface, prism
 * layers, far-field box, advancing-front tetrahedra, improvement, then the
 * pieces assembled into one mesh with zones.
 *
 *   geom STL --surf--> wall --layers--> prisms + top --farfield--> box
 *        top + box (+ symmetry face) --tets--> tetrahedra
 *
 * Zone tags: the wall zones keep their tags; the symmetry plane, the far
 * field and (inside, not written) the layer top get the next free tags. */
#define _POSIX_C_SOURCE 200809L /* pthreads */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/array.h"
#include "core/ctx.h"
#include "mesh/mesh.h"
#include "vol/aft.h"
#include "vol/layers.h"
#include "vol/outer.h"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#if defined(_POSIX_THREADS) && _POSIX_THREADS > 0
#include <pthread.h>
#define PIPE_THREADS 1
#endif
#endif
#ifndef PIPE_THREADS
#define PIPE_THREADS 0
#endif

/* An edge key: smaller node in the high half. */
static uint64_t pipe_edge_key(int32_t a, int32_t b)
{
    if (a > b) {
        int32_t t = a;
        a = b;
        b = t;
    }
    return ((uint64_t)(uint32_t)a << 32) | (uint32_t)b;
}

static int pipe_u64_cmp(const void *pa, const void *pb)
{
    uint64_t a = *(const uint64_t *)pa, b = *(const uint64_t *)pb;
    return a < b ? -1 : a > b;
}

/* Edges of triangles tri[0..ntri) used by exactly one of them, as keys
 * (sorted, allocated into *open, count *nopen). */
static int pipe_open_edges(gr_ctx *ctx, const int32_t *tri, int32_t ntri, uint64_t **open,
                           int32_t *nopen, uint64_t *nonmanifold)
{
    size_t n = 3 * (size_t)ntri, i, j, k = 0;
    uint64_t *e = (uint64_t *)gr_alloc(ctx, n ? n : 1, sizeof *e);
    if (!e)
        return GR_ENOMEM;
    for (i = 0; i < (size_t)ntri; i++)
        for (j = 0; j < 3; j++)
            e[3 * i + j] = pipe_edge_key(tri[3 * i + j], tri[3 * i + (j + 1) % 3]);
    qsort(e, n, sizeof *e, pipe_u64_cmp);
    for (i = 0; i < n; i = j) {
        for (j = i + 1; j < n && e[j] == e[i]; j++)
            ;
        if (j - i == 1)
            e[k++] = e[i];
        else if (j - i > 2 && nonmanifold)
            *nonmanifold = e[i];
    }
    *open = e;
    *nopen = (int32_t)k;
    return GR_OK;
}

/* A wall node on the symmetry plane must be on the wall's open border
 * there (a half model cut along the plane): a closed wall that only
 * touches the plane would leave the far field's symmetry face open around
 * it, and gr_tet_fill would then name an edge of that face, not the wall. */
static int pipe_check_touch(gr_ctx *ctx, const gr_mesh *wall, const gr_vol_params *p, double L,
                            const uint64_t *open, int32_t nopen)
{
    uint8_t *border = (uint8_t *)gr_calloc(ctx, (size_t)wall->nnode + 1, 1);
    int32_t i, hit = -1;
    if (!border)
        return GR_ENOMEM;
    for (i = 0; i < nopen; i++) {
        border[open[i] >> 32] = 1;
        border[open[i] & 0xffffffffu] = 1;
    }
    for (i = 0; i < 3 * wall->ntri && hit < 0; i++) {
        int32_t v = wall->tri[i];
        if (!border[v] && fabs(wall->xyz[3 * v + p->sym_axis] - p->sym_value) <= 1e-12 * L)
            hit = v;
    }
    gr_free(ctx, border);
    if (hit < 0)
        return GR_OK;
    return gr_error(ctx, GR_EGEOM, "the wall touches the symmetry plane %c = %g at (%g, %g, %g) "
                    "without an open edge there: a half model's wall must be open along the "
                    "plane, a closed wall must keep off it", "xyz"[p->sym_axis], p->sym_value,
                    wall->xyz[3 * hit], wall->xyz[3 * hit + 1], wall->xyz[3 * hit + 2]);
}

/* A closed wall, or one whose open border lies on the symmetry plane (its
 * nodes are snapped exactly onto it when within a tiny tolerance). */
static int pipe_check_border(gr_ctx *ctx, gr_mesh *wall, const gr_vol_params *p, double L)
{
    uint64_t *open;
    int32_t nopen, i, nbad = 0, first = -1;
    uint64_t nm = UINT64_MAX;
    GR_TRY(pipe_open_edges(ctx, wall->tri, wall->ntri, &open, &nopen, &nm));
    if (nm != UINT64_MAX) {
        int32_t a = (int32_t)(nm >> 32);
        gr_free(ctx, open);
        return gr_error(ctx, GR_EGEOM, "non-manifold wall: edge %d-%d is shared by more than "
                        "two triangles, near (%g, %g, %g)", (int)a,
                        (int)(nm & 0xffffffffu), wall->xyz[3 * a], wall->xyz[3 * a + 1],
                        wall->xyz[3 * a + 2]);
    }
    for (i = 0; i < nopen; i++) {
        int32_t v[2] = {(int32_t)(open[i] >> 32), (int32_t)(open[i] & 0xffffffffu)};
        int k, on = p->sym_axis >= 0;
        for (k = 0; k < 2 && on; k++) {
            double *x = &wall->xyz[3 * v[k] + p->sym_axis];
            if (fabs(*x - p->sym_value) <= 1e-12 * L)
                *x = p->sym_value;
            else
                on = 0;
        }
        if (!on && nbad++ == 0)
            first = v[0];
    }
    if (nbad == 0 && p->sym_axis >= 0) {
        int rc = pipe_check_touch(ctx, wall, p, L, open, nopen);
        gr_free(ctx, open);
        return rc;
    }
    gr_free(ctx, open);
    if (nbad == 0)
        return GR_OK;
    if (p->sym_axis < 0)
        return gr_error(ctx, GR_EGEOM, "open wall surface: %d border edges and no symmetry "
                        "plane (give symmetry = y=0 or close the surface), e.g. near "
                        "(%g, %g, %g)", (int)nbad, wall->xyz[3 * first],
                        wall->xyz[3 * first + 1], wall->xyz[3 * first + 2]);
    return gr_error(ctx, GR_EGEOM, "open wall surface: %d border edges not on the symmetry "
                    "plane %c = %g, e.g. near (%g, %g, %g)", (int)nbad, "xyz"[p->sym_axis],
                    p->sym_value, wall->xyz[3 * first], wall->xyz[3 * first + 1],
                    wall->xyz[3 * first + 2]);
}

static void pipe_bbox(const gr_mesh *m, double lo[3], double hi[3])
{
    int32_t i;
    int k;
    for (k = 0; k < 3; k++) {
        lo[k] = HUGE_VAL;
        hi[k] = -HUGE_VAL;
    }
    for (i = 0; i < m->nnode; i++)
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], m->xyz[3 * i + k]);
            hi[k] = fmax(hi[k], m->xyz[3 * i + k]);
        }
}

static int32_t pipe_find(int32_t *up, int32_t v)
{
    while (up[v] != v) {
        up[v] = up[up[v]];
        v = up[v];
    }
    return v;
}

/* How many solids (triangles connected through nodes), stopping at 2. */
static int pipe_two_solids(gr_ctx *ctx, const gr_mesh *g, int *two)
{
    int32_t *up = (int32_t *)gr_alloc(ctx, (size_t)g->nnode, sizeof *up), i, root = -1;
    if (!up)
        return GR_ENOMEM;
    for (i = 0; i < g->nnode; i++)
        up[i] = i;
    for (i = 0; i < 3 * g->ntri; i++) {
        int32_t a = pipe_find(up, g->tri[i - i % 3]), b = pipe_find(up, g->tri[i]);
        up[a] = b;
    }
    *two = 0;
    for (i = 0; i < g->ntri && !*two; i++) {
        int32_t r = pipe_find(up, g->tri[3 * i]);
        if (root < 0)
            root = r;
        *two = r != root;
    }
    gr_free(ctx, up);
    return GR_OK;
}

/* The geometry's own open border (before any meshing), for a message
 * naming the input rather than a later stage. */
static int pipe_check_geom(gr_ctx *ctx, const gr_mesh *geom, const gr_vol_params *p, double L)
{
    gr_mesh c;
    int rc;
    gr_mesh_init(&c);
    c.nnode = geom->nnode;
    c.ntri = geom->ntri;
    c.tri = geom->tri;
    c.xyz = (double *)gr_alloc(ctx, 3 * (size_t)geom->nnode, sizeof(double));
    if (!c.xyz)
        return GR_ENOMEM;
    memcpy(c.xyz, geom->xyz, 3 * (size_t)geom->nnode * sizeof(double));
    rc = pipe_check_border(ctx, &c, p, L);
    gr_free(ctx, c.xyz);
    return rc;
}

/* Stage 1: the wall surface, with its zones made walls. */
static int pipe_surface(gr_ctx *ctx, const gr_mesh *geom, const gr_vol_params *p, double L,
                        gr_mesh *wall, gr_mesh_report *rep)
{
    gr_surf_opts so;
    int64_t nx = 0;
    int32_t i;
    double t0 = gr_time_now();
    gr_mesh u;
    int rc, two;
    memset(&so, 0, sizeof so);
    so.size = p->surface_size;
    so.feature_angle = p->feature_angle;
    so.gradation = p->gradation;
    so.method = p->surface_method;
    gr_mesh_init(&u);
    GR_TRY(pipe_check_geom(ctx, geom, p, L));
    GR_TRY(pipe_two_solids(ctx, geom, &two));
    /* separate solids that interpenetrate (wing through body) become one */
    if (two)
        GR_TRY(gr_surf_union(ctx, geom, p->sym_axis, p->sym_value, &u, &nx));
    rep->nunion_pairs = nx;
    rc = gr_surf_mesh(ctx, nx > 0 ? &u : geom, &so, wall, &rep->surf);
    gr_mesh_free(ctx, &u);
    GR_TRY(rc);
    for (i = 0; i < wall->nzone; i++)
        wall->zone[i].type = GR_BC_WALL;
    GR_TRY(pipe_check_border(ctx, wall, p, L));
    rep->seconds_surf = gr_time_now() - t0;
    return GR_OK;
}

static int32_t pipe_free_tag(const gr_mesh *m)
{
    int32_t i, t = 0;
    for (i = 0; i < m->nzone; i++)
        if (m->zone[i].tag > t)
            t = m->zone[i].tag;
    return t + 1;
}

/* The wall's self-crossing test (gr_surface_intersections' pairs and
 * order: every pair of triangles with overlapping boxes, the first by
 * triangle then visit order), run beside the layers on a second thread
 * (POSIX threads; else after them).  The worker only reads the wall and
 * the tree (built and freed by the caller): no allocation, no message,
 * no log. */
typedef struct pipe_cross {
    const gr_mesh *wall;
    const gr_octree *tree;
    int32_t t, first_a, first_b;
    int64_t count;
} pipe_cross;

static int pipe_cross_visit(void *user, int32_t u)
{
    pipe_cross *c = (pipe_cross *)user;
    if (u <= c->t)
        return 0;
    if (gr_tri_pair_improper(c->wall->xyz, c->wall->tri + 3 * c->t, c->wall->tri + 3 * u) &&
        c->count++ == 0) {
        c->first_a = c->t;
        c->first_b = u;
    }
    return 0;
}

static void pipe_cross_run(pipe_cross *c)
{
    const gr_mesh *m = c->wall;
    for (c->t = 0; c->t < m->ntri; c->t++) {
        const int32_t *v = m->tri + 3 * c->t;
        double lo[3], hi[3];
        int j, k;
        for (j = 0; j < 3; j++) {
            lo[j] = hi[j] = m->xyz[3 * v[0] + j];
            for (k = 1; k < 3; k++) {
                double x = m->xyz[3 * v[k] + j];
                lo[j] = x < lo[j] ? x : lo[j];
                hi[j] = x > hi[j] ? x : hi[j];
            }
        }
        gr_octree_box_tris(c->tree, lo, hi, pipe_cross_visit, c);
    }
}

#if PIPE_THREADS
static void *pipe_cross_thread(void *p)
{
    pipe_cross_run((pipe_cross *)p);
    return NULL;
}
#endif

/* Stage 2: prism layers on the wall, and beside them the test that the
 * wall does not cross itself (a wall that does makes the error, whatever
 * the layers did).  The same results with one thread or two. */
static int pipe_layers(gr_ctx *ctx, const gr_mesh *wall, const gr_vol_params *p,
                       int32_t top_zone, int32_t sym_zone, gr_mesh *lay, gr_mesh_report *rep)
{
    gr_layer_opts lo;
    gr_octree *tree;
    pipe_cross c;
    double t0 = gr_time_now();
    int rc, started = 0;
    memset(&lo, 0, sizeof lo);
    lo.first_height = p->first_height;
    lo.growth_ratio = p->growth_ratio;
    lo.layers = p->layers;
    lo.total_height = p->total_height;
    /* 0: no multiple marching directions (gr_layers_make reads 0 as 100) */
    lo.convex_angle = p->convex_angle > 0 ? p->convex_angle : 1e-9;
    lo.sym_axis = p->sym_axis;
    lo.sym_value = p->sym_value;
    GR_TRY(gr_octree_build_tris(ctx, wall->xyz, wall->tri, wall->ntri, &tree));
    memset(&c, 0, sizeof c);
    c.wall = wall;
    c.tree = tree;
    c.first_a = c.first_b = -1;
    {
#if PIPE_THREADS
        pthread_t th;
        started = pthread_create(&th, NULL, pipe_cross_thread, &c) == 0;
#endif
        /* the layers on the calling thread (its stack, the context) */
        rc = lay_make_crossing_checked(ctx, wall, &lo, top_zone, sym_zone, lay, &rep->layers);
#if PIPE_THREADS
        if (started)
            pthread_join(th, NULL);
#endif
    }
    if (!started)
        pipe_cross_run(&c);
    gr_octree_free(ctx, tree);
    if (c.count > 0) {
        const double *x = wall->xyz + 3 * wall->tri[3 * c.first_a];
        return gr_error(ctx, GR_EGEOM, "the walls cross each other: %lld pairs of wall "
                        "triangles intersect (e.g. triangles %d and %d near (%g, %g, %g)); "
                        "the volume mesher needs one closed watertight wall",
                        (long long)c.count, (int)c.first_a, (int)c.first_b, x[0], x[1], x[2]);
    }
    GR_TRY(rc);
    rep->seconds_layers = gr_time_now() - t0;
    return GR_OK;
}

/* The hole loops on the symmetry plane: the open border of the layer top,
 * chained into closed polylines (loop_start has nloop + 1 entries). */
static int pipe_sym_loops(gr_ctx *ctx, const gr_mesh *lay, int32_t top_zone, int32_t **start,
                          int32_t **node, int32_t *nloop)
{
    gr_vec tri, ls, ln;
    uint64_t *open = NULL;
    int32_t nopen = 0, i, *next = NULL, *used = NULL;
    int rc;
    gr_vec_init(&tri, sizeof(int32_t));
    gr_vec_init(&ls, sizeof(int32_t));
    gr_vec_init(&ln, sizeof(int32_t));
    for (i = 0; i < lay->ntri; i++)
        if (lay->tri_zone[i] == top_zone &&
            (rc = gr_vec_append(ctx, &tri, &lay->tri[3 * i], 3)) != GR_OK)
            goto done;
    if ((rc = pipe_open_edges(ctx, (const int32_t *)tri.data, (int32_t)(tri.n / 3), &open,
                              &nopen, NULL)) != GR_OK)
        goto done;
    next = (int32_t *)gr_alloc(ctx, (size_t)lay->nnode, sizeof *next);
    used = (int32_t *)gr_alloc(ctx, (size_t)lay->nnode, sizeof *used);
    rc = GR_ENOMEM;
    if (!next || !used)
        goto done;
    for (i = 0; i < lay->nnode; i++)
        next[i] = -1, used[i] = 0;
    /* direct each open edge as it runs in its top triangle */
    {
        const int32_t *t = (const int32_t *)tri.data;
        size_t k;
        for (k = 0; k < tri.n; k++) {
            int32_t a = t[k], b = t[k - k % 3 + (k % 3 + 1) % 3];
            uint64_t key = pipe_edge_key(a, b);
            if (bsearch(&key, open, (size_t)nopen, sizeof key, pipe_u64_cmp))
                next[a] = b;
        }
    }
    rc = GR_OK;
    for (i = 0; i < lay->nnode && rc == GR_OK; i++) {
        int32_t v = i, guard = 0;
        if (next[i] < 0 || used[i])
            continue;
        rc = gr_vec_push_i32(ctx, &ls, (int32_t)ln.n);
        while (rc == GR_OK && !used[v] && next[v] >= 0 && guard++ <= lay->nnode) {
            used[v] = 1;
            rc = gr_vec_push_i32(ctx, &ln, v);
            v = next[v];
        }
        if (rc == GR_OK && v != i)
            rc = gr_error(ctx, GR_EGEOM, "the layer border on the symmetry plane is not a "
                          "closed loop near node %d", (int)v);
    }
    if (rc == GR_OK)
        rc = gr_vec_push_i32(ctx, &ls, (int32_t)ln.n);
    if (rc == GR_OK) {
        *nloop = (int32_t)ls.n - 1;
        *start = (int32_t *)gr_vec_take(ctx, &ls);
        *node = (int32_t *)gr_vec_take(ctx, &ln);
    }
done:
    gr_vec_free(ctx, &tri);
    gr_vec_free(ctx, &ls);
    gr_vec_free(ctx, &ln);
    gr_free(ctx, open);
    gr_free(ctx, next);
    gr_free(ctx, used);
    return rc;
}

/* The far-field box: given, or `farfield` model sizes around the model;
 * with a symmetry plane the box side on the model's side of it stops there. */
static void pipe_box(const gr_vol_params *p, const double lo[3], const double hi[3], double L,
                     double blo[3], double bhi[3])
{
    int k;
    for (k = 0; k < 3; k++) {
        double c = 0.5 * (lo[k] + hi[k]);
        blo[k] = p->has_box ? p->box[k] : c - p->farfield * L;
        bhi[k] = p->has_box ? p->box[k + 3] : c + p->farfield * L;
    }
    if (p->sym_axis >= 0) {
        k = p->sym_axis;
        if (0.5 * (lo[k] + hi[k]) >= p->sym_value)
            blo[k] = p->sym_value;
        else
            bhi[k] = p->sym_value;
    }
}

typedef struct pipe_parts {
    gr_mesh wall, lay, vol;
    double *xyz;          /* layer nodes + far-field nodes */
    int32_t nnode;
    int32_t *ff_tri, *ff_zone, nff;
    int32_t top_zone, sym_zone, far_zone;
    double h_far;
    const gr_mesh *outer; /* a far-field surface given with the geometry, or NULL */
} pipe_parts;

/* Stage 3 with a given far-field surface: its nodes after the layer
 * nodes, its faces as they are (checked and turned by gr_vol_outer_check),
 * its zones kept. */
static int pipe_outer(gr_ctx *ctx, pipe_parts *q)
{
    const gr_mesh *o = q->outer;
    int32_t i;
    q->nnode = q->lay.nnode + o->nnode;
    q->xyz = (double *)gr_alloc(ctx, 3 * (size_t)q->nnode, sizeof(double));
    q->ff_tri = (int32_t *)gr_alloc(ctx, 3 * (size_t)o->ntri, sizeof(int32_t));
    q->ff_zone = (int32_t *)gr_alloc(ctx, (size_t)o->ntri, sizeof(int32_t));
    if (!q->xyz || !q->ff_tri || !q->ff_zone)
        return GR_ENOMEM;
    memcpy(q->xyz, q->lay.xyz, 3 * (size_t)q->lay.nnode * sizeof(double));
    memcpy(q->xyz + 3 * (size_t)q->lay.nnode, o->xyz, 3 * (size_t)o->nnode * sizeof(double));
    for (i = 0; i < 3 * o->ntri; i++)
        q->ff_tri[i] = o->tri[i] + q->lay.nnode;
    memcpy(q->ff_zone, o->tri_zone, (size_t)o->ntri * sizeof(int32_t));
    q->nff = o->ntri;
    return GR_OK;
}

/* Stage 3: the far-field boundary around the layers. */
static int pipe_farfield(gr_ctx *ctx, const gr_vol_params *p, pipe_parts *q, double L,
                         gr_mesh_report *rep)
{
    gr_farfield_opts fo;
    double lo[3], hi[3], t0 = gr_time_now();
    int32_t *ls = NULL, *ln = NULL, nloop = 0;
    int rc;
    if (q->outer) {
        rc = pipe_outer(ctx, q);
        rep->seconds_farfield = gr_time_now() - t0;
        return rc;
    }
    memset(&fo, 0, sizeof fo);
    pipe_bbox(&q->wall, lo, hi);
    pipe_box(p, lo, hi, L, fo.lo, fo.hi);
    if (!(fo.lo[0] <= lo[0] && fo.lo[1] <= lo[1] && fo.lo[2] <= lo[2] && hi[0] <= fo.hi[0] &&
          hi[1] <= fo.hi[1] && hi[2] <= fo.hi[2]))
        return gr_error(ctx, GR_EINVAL, "farfield box does not contain the model "
                        "(%g %g %g .. %g %g %g)", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    fo.h = q->h_far;
    fo.gradation = p->gradation;
    fo.sym_axis = p->sym_axis;
    fo.sym_value = p->sym_value;
    fo.box_zone = q->far_zone;
    fo.sym_zone = q->sym_zone;
    if (p->sym_axis >= 0) {
        GR_TRY(pipe_sym_loops(ctx, &q->lay, q->top_zone, &ls, &ln, &nloop));
        fo.nloop = nloop;
        fo.loop_start = ls;
        fo.loop_node = ln;
    }
    q->nnode = q->lay.nnode;
    q->xyz = (double *)gr_alloc(ctx, 3 * (size_t)q->nnode, sizeof(double));
    rc = q->xyz ? GR_OK : GR_ENOMEM;
    if (rc == GR_OK) {
        memcpy(q->xyz, q->lay.xyz, 3 * (size_t)q->nnode * sizeof(double));
        rc = gr_farfield_make(ctx, &q->xyz, &q->nnode, &fo, &q->ff_tri, &q->ff_zone, &q->nff);
    }
    gr_free(ctx, ls);
    gr_free(ctx, ln);
    rep->seconds_farfield = gr_time_now() - t0;
    return rc;
}

/* Stage 4: tetrahedra between the layer top and the far field. */
static int pipe_tets(gr_ctx *ctx, const gr_vol_params *p, pipe_parts *q, gr_mesh_report *rep)
{
    gr_tet_opts to;
    gr_aft_fill_opts fo;
    int32_t *tri, n = 0, i;
    int rc;
    double t0 = gr_time_now();
    tri = (int32_t *)gr_alloc(ctx, 3 * ((size_t)q->lay.ntri + (size_t)q->nff), sizeof *tri);
    if (!tri)
        return GR_ENOMEM;
    for (i = 0; i < q->lay.ntri; i++)
        if (q->lay.tri_zone[i] == q->top_zone)
            memcpy(&tri[3 * n++], &q->lay.tri[3 * i], 3 * sizeof *tri);
    memset(&fo, 0, sizeof fo);
    fo.nchecked = n; /* the layers tested the top against itself */
    memcpy(&tri[3 * n], q->ff_tri, 3 * (size_t)q->nff * sizeof *tri);
    n += q->nff;
    memset(&to, 0, sizeof to);
    to.gradation = p->gradation;
    to.max_size = q->h_far;
    rc = gr_aft_tet_fill(ctx, q->xyz, q->nnode, tri, n, &to, &fo, &q->vol, &rep->tets);
    gr_free(ctx, tri);
    rep->seconds_tets = gr_time_now() - t0;
    return rc;
}

/* Append n items of sz bytes from src to the array *dst holding *have. */
static int pipe_cat(gr_ctx *ctx, void **dst, size_t have, const void *src, size_t n,
                    size_t sz)
{
    if (!n)
        return GR_OK;
    GR_TRY(gr_realloc(ctx, dst, have + n, sz));
    memcpy((char *)*dst + have * sz, src, n * sz);
    return GR_OK;
}

static int pipe_zones(gr_ctx *ctx, const pipe_parts *q, int with_sym, gr_mesh *out)
{
    int32_t i, n = 0, nout = q->outer ? q->outer->nzone : 1;
    out->zone = (gr_zone *)gr_alloc(ctx, (size_t)q->wall.nzone + (size_t)nout + 1,
                                    sizeof(gr_zone));
    if (!out->zone)
        return GR_ENOMEM;
    for (i = 0; i < q->wall.nzone; i++)
        out->zone[n++] = q->wall.zone[i];
    memset(&out->zone[n], 0, ((size_t)nout + 1) * sizeof(gr_zone));
    for (i = 0; q->outer && i < nout; i++) {
        out->zone[n] = q->outer->zone[i];
        out->zone[n++].type = GR_BC_FIXED;
    }
    if (!q->outer) {
        out->zone[n].tag = q->far_zone;
        out->zone[n].type = GR_BC_FIXED;
        strcpy(out->zone[n++].name, "farfield");
    }
    if (with_sym) {
        out->zone[n].tag = q->sym_zone;
        out->zone[n].type = GR_BC_ADJACENT;
        strcpy(out->zone[n++].name, "symmetry");
    }
    out->nzone = n;
    return GR_OK;
}

/* Stage 5: one mesh: nodes of the tet fill (layer and far-field nodes
 * first), the layer elements and the tetrahedra, the wall, symmetry and
 * far-field faces. */
static int pipe_assemble(gr_ctx *ctx, const gr_vol_params *p, pipe_parts *q, gr_mesh *out)
{
    gr_mesh *v = &q->vol, *l = &q->lay;
    int32_t i, nt = 0;
    size_t ntri = 0;
    gr_mesh_init(out);
    out->nnode = v->nnode;
    out->xyz = v->xyz;
    v->xyz = NULL;
    v->nnode = 0;
    GR_TRY(pipe_cat(ctx, (void **)&out->tet, 0, l->tet, 4 * (size_t)l->ntet, sizeof(int32_t)));
    GR_TRY(pipe_cat(ctx, (void **)&out->tet, 4 * (size_t)l->ntet, v->tet, 4 * (size_t)v->ntet,
                    sizeof(int32_t)));
    out->ntet = l->ntet + v->ntet;
    GR_TRY(pipe_cat(ctx, (void **)&out->pyr, 0, l->pyr, 5 * (size_t)l->npyr, sizeof(int32_t)));
    out->npyr = l->npyr;
    GR_TRY(pipe_cat(ctx, (void **)&out->pri, 0, l->pri, 6 * (size_t)l->npri, sizeof(int32_t)));
    out->npri = l->npri;
    GR_TRY(pipe_cat(ctx, (void **)&out->hex, 0, l->hex, 8 * (size_t)l->nhex, sizeof(int32_t)));
    out->nhex = l->nhex;
    for (i = 0; i < l->ntri; i++)
        nt += l->tri_zone[i] != q->top_zone;
    out->tri = (int32_t *)gr_alloc(ctx, 3 * ((size_t)nt + (size_t)q->nff), sizeof(int32_t));
    out->tri_zone = (int32_t *)gr_alloc(ctx, (size_t)nt + (size_t)q->nff, sizeof(int32_t));
    if (!out->tri || !out->tri_zone)
        return GR_ENOMEM;
    for (i = 0; i < l->ntri; i++)
        if (l->tri_zone[i] != q->top_zone) {
            memcpy(&out->tri[3 * ntri], &l->tri[3 * i], 3 * sizeof(int32_t));
            out->tri_zone[ntri++] = l->tri_zone[i];
        }
    memcpy(&out->tri[3 * ntri], q->ff_tri, 3 * (size_t)q->nff * sizeof(int32_t));
    memcpy(&out->tri_zone[ntri], q->ff_zone, (size_t)q->nff * sizeof(int32_t));
    out->ntri = (int32_t)ntri + q->nff;
    GR_TRY(pipe_cat(ctx, (void **)&out->quad, 0, l->quad, 4 * (size_t)l->nquad,
                    sizeof(int32_t)));
    GR_TRY(pipe_cat(ctx, (void **)&out->quad_zone, 0, l->quad_zone, (size_t)l->nquad,
                    sizeof(int32_t)));
    out->nquad = l->nquad;
    return pipe_zones(ctx, q, p->sym_axis >= 0, out);
}

static void pipe_parts_free(gr_ctx *ctx, pipe_parts *q)
{
    gr_mesh_free(ctx, &q->wall);
    gr_mesh_free(ctx, &q->lay);
    gr_mesh_free(ctx, &q->vol);
    gr_free(ctx, q->xyz);
    gr_free(ctx, q->ff_tri);
    gr_free(ctx, q->ff_zone);
}

/* The far-field spacing: the surface size grown with the gradation over
 * the distance to the box, at most a quarter of the box's smallest side. */
static double pipe_far_size(const gr_vol_params *p, double h, double L)
{
    double reach = p->has_box ? 0.0 : p->farfield * L, side = HUGE_VAL;
    int k;
    if (p->has_box)
        for (k = 0; k < 3; k++) {
            side = fmin(side, p->box[k + 3] - p->box[k]);
            reach = fmax(reach, 0.5 * (p->box[k + 3] - p->box[k]));
        }
    else
        side = 2.0 * p->farfield * L;
    if (p->sym_axis >= 0)
        side *= 0.5;
    return fmax(h, fmin(h + (p->gradation - 1.0) * reach, 0.25 * side));
}

/* The wall and the far-field surface of the geometry, with the checks
 * that need only the input. */
static int pipe_split(gr_ctx *ctx, const gr_mesh *geom, const gr_vol_params *p, gr_mesh *wall,
                      gr_mesh *outer)
{
    GR_TRY(gr_vol_split_outer(ctx, geom, wall, outer));
    if (wall->ntri == 0)
        return gr_error(ctx, GR_EGEOM, "mesh: the geometry has far-field zones and no wall");
    if (outer->ntri > 0 && p->sym_axis >= 0)
        return gr_error(ctx, GR_EINVAL, "mesh: a far-field surface given with the geometry "
                        "and a symmetry plane together are not supported (leave out one)");
    return GR_OK;
}

static int32_t pipe_max_tag(const gr_mesh *m, int32_t t)
{
    int32_t i;
    for (i = 0; i < m->nzone; i++)
        if (m->zone[i].tag >= t)
            t = m->zone[i].tag + 1;
    return t;
}

static int pipe_run(gr_ctx *ctx, const gr_mesh *geom, gr_vol_params *p, const gr_mesh *wallg,
                    gr_mesh *outer, gr_mesh *out, gr_mesh_report *rep)
{
    pipe_parts q;
    double lo[3], hi[3], L;
    int rc;
    pipe_bbox(wallg, lo, hi);
    L = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
             (hi[2] - lo[2]) * (hi[2] - lo[2]));
    if (!(L > 0) || !isfinite(L))
        return gr_error(ctx, GR_EGEOM, "mesh: the wall geometry has no extent");
    if (p->surface_size <= 0)
        p->surface_size = L / 40.0;
    GR_TRY(gr_vol_params_check(ctx, p));
    if (p->layers <= 0 && p->total_height <= 0)
        p->layers = 10;
    rep->params = *p;
    memset(&q, 0, sizeof q);
    gr_mesh_init(&q.wall);
    gr_mesh_init(&q.lay);
    gr_mesh_init(&q.vol);
    q.outer = outer->ntri > 0 ? outer : NULL;
    q.h_far = q.outer ? fmax(p->surface_size, gr_vol_outer_edge(outer))
                      : pipe_far_size(p, p->surface_size, L);
    gr_progress(ctx, "surface", 0.0);
    rc = pipe_surface(ctx, wallg, p, L, &q.wall, rep);
    if (rc == GR_OK && q.outer)
        rc = gr_vol_outer_check(ctx, outer, &q.wall);
    if (rc == GR_OK) {
        q.top_zone = pipe_max_tag(geom, pipe_free_tag(&q.wall));
        q.sym_zone = q.top_zone + 1;
        q.far_zone = q.top_zone + 2;
        gr_progress(ctx, "layers", 0.0);
        rc = pipe_layers(ctx, &q.wall, p, q.top_zone, q.sym_zone, &q.lay, rep);
    }
    if (rc == GR_OK) {
        gr_progress(ctx, "farfield", 0.0);
        rc = pipe_farfield(ctx, p, &q, L, rep);
    }
    if (rc == GR_OK) {
        gr_progress(ctx, "tetrahedra", 0.0);
        rc = pipe_tets(ctx, p, &q, rep);
    }
    if (rc == GR_OK)
        rc = pipe_assemble(ctx, p, &q, out);
    if (rc != GR_OK)
        gr_mesh_free(ctx, out);
    pipe_parts_free(ctx, &q);
    return rc;
}

/* merge_tol: wall nodes closer than tol become one (a trailing-edge strip
 * thinner than the mesh should see turns into a sharp edge). */
static int pipe_merge(gr_ctx *ctx, gr_mesh *wallg, double tol)
{
    int32_t nm = 0;
    GR_TRY(gr_mesh_merge_nodes(ctx, wallg, tol, &nm));
    gr_log(ctx, GR_LOG_INFO, "mesh: merged %d wall nodes within %g (merge_tol)", (int)nm, tol);
    return GR_OK;
}

int gr_mesh_make(gr_ctx *ctx, const gr_mesh *geom, const gr_vol_params *params, gr_mesh *out,
                 gr_mesh_report *rep)
{
    gr_vol_params p;
    gr_mesh_report rr;
    gr_mesh wallg, outer;
    double t0 = gr_time_now();
    int rc;
    if (!geom || !params || !out)
        return gr_error(ctx, GR_EINVAL, "mesh: NULL argument");
    if (geom->ntri <= 0 || geom->nnode <= 0)
        return gr_error(ctx, GR_EGEOM, "mesh: the wall geometry has no triangles");
    if (!rep)
        rep = &rr;
    memset(rep, 0, sizeof *rep);
    p = *params;
    rc = pipe_split(ctx, geom, &p, &wallg, &outer);
    if (rc == GR_OK && p.merge_tol > 0)
        rc = pipe_merge(ctx, &wallg, p.merge_tol);
    if (rc == GR_OK)
        rc = pipe_run(ctx, geom, &p, &wallg, &outer, out, rep);
    gr_mesh_free(ctx, &wallg);
    gr_mesh_free(ctx, &outer);
    rep->seconds_total = gr_time_now() - t0;
    return rc;
}
