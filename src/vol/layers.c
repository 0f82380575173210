/* layers.c - semistructured prism layers on the no-slip wall (near field),
 * after Ito et al., AIAA J. 45(1) 2007 (MEGG3D): marching directions per
 * node (layers_dir.c), several of them at sharp convex ridges with a fan of
 * cells between (layers_multi.c), heights reduced smoothly where the layers
 * would collide or fold (layers_height.c).  This file: options, the wall's
 * topology (edges, node fans, the open border on the symmetry plane), the
 * prism cells and the output mesh. */
#include "vol/layers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "core/hash.h"
#include "geom/measure.h"
#include "mesh/adjacency.h"
#include "mesh/mesh.h"

void lay_vec3_unit(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) {
        v[0] /= l;
        v[1] /= l;
        v[2] /= l;
    }
}

/* ---- options ---- */

static int lay_options(lay_state *S, const gr_layer_opts *o)
{
    double g;
    if (!(o->first_height > 0) || !isfinite(o->first_height))
        return gr_error(S->ctx, GR_EINVAL, "layers: first_height must be > 0 (got %g)",
                        o->first_height);
    g = o->growth_ratio == 0 ? 1.2 : o->growth_ratio;
    if (!(g >= 1 && g <= 10))
        return gr_error(S->ctx, GR_EINVAL, "layers: growth_ratio %g not in [1, 10]", g);
    if (o->layers < 0 || o->layers > 1000)
        return gr_error(S->ctx, GR_EINVAL, "layers: layer count %d not in [0, 1000]",
                        (int)o->layers);
    if (o->sym_axis < -1 || o->sym_axis > 2)
        return gr_error(S->ctx, GR_EINVAL, "layers: sym_axis %d not in -1..2", (int)o->sym_axis);
    S->h0 = o->first_height;
    S->growth = g;
    S->L = o->layers;
    if (S->L == 0 && o->total_height > 0) {
        /* the count whose full series comes closest to the total, the ratio
         * then adjusted (never above growth_ratio) */
        double sum = 0, h = S->h0;
        int32_t n = 0;
        if (o->total_height < S->h0)
            return gr_error(S->ctx, GR_EINVAL,
                            "layers: total_height %g below first_height %g", o->total_height,
                            S->h0);
        while (sum + 0.5 * h < o->total_height && n < 1000) {
            sum += h;
            h *= g;
            n++;
        }
        S->L = n < 1 ? 1 : n;
        S->total = o->total_height;
        if (S->total > S->h0 * (g == 1 ? S->L : (pow(g, S->L) - 1) / (g - 1)))
            S->total = S->h0 * (g == 1 ? S->L : (pow(g, S->L) - 1) / (g - 1));
    } else {
        if (S->L == 0)
            S->L = 10;
        S->total = S->h0 * (g == 1 ? S->L : (pow(g, S->L) - 1) / (g - 1));
    }
    S->convex_angle = o->convex_angle == 0 ? 100 : o->convex_angle;
    S->sym_axis = o->sym_axis;
    S->sym_value = o->sym_value;
    S->nsmooth = o->smooth_iterations == 0 ? 20 : o->smooth_iterations;
    if (S->nsmooth < 0)
        S->nsmooth = 0;
    return GR_OK;
}

/* ---- topology ---- */

static int lay_normals(lay_state *S)
{
    int32_t f;
    S->fn = (double *)gr_alloc(S->ctx, 3 * (size_t)S->nf, sizeof(double));
    if (!S->fn)
        return GR_ENOMEM;
    for (f = 0; f < S->nf; f++) {
        const double *a = S->x + 3 * S->tri[3 * f], *b = S->x + 3 * S->tri[3 * f + 1];
        const double *c = S->x + 3 * S->tri[3 * f + 2];
        double *n = S->fn + 3 * f, l;
        gr_tri_normal(a, b, c, n);
        l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(l > 0) || !isfinite(l))
            return gr_error(S->ctx, GR_EGEOM, "layers: wall triangle %d is degenerate near "
                            "%g,%g,%g", (int)f, a[0], a[1], a[2]);
        n[0] /= l;
        n[1] /= l;
        n[2] /= l;
    }
    return GR_OK;
}

static int lay_edges(lay_state *S)
{
    gr_hash h;
    int32_t f, e;
    int k, rc;
    S->edge = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, 2 * sizeof(int32_t));
    S->edge_face = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, 2 * sizeof(int32_t));
    S->fedge = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, sizeof(int32_t));
    if (!S->edge || !S->edge_face || !S->fedge)
        return GR_ENOMEM;
    GR_TRY(gr_hash_init(S->ctx, &h, 2, 3 * (size_t)S->nf / 2 + 1));
    S->ne = 0;
    for (f = 0; f < S->nf; f++)
        for (k = 0; k < 3; k++) {
            int32_t key[2], old;
            key[0] = S->tri[3 * f + k];
            key[1] = S->tri[3 * f + (k + 1) % 3];
            rc = gr_hash_put(S->ctx, &h, key, S->ne, &old);
            if (rc) {
                gr_hash_free(S->ctx, &h);
                return rc;
            }
            if (old < 0) {
                e = S->ne++;
                S->edge[2 * e] = key[0];
                S->edge[2 * e + 1] = key[1];
                S->edge_face[2 * e] = f;
                S->edge_face[2 * e + 1] = -1;
            } else {
                e = old;
                if (S->edge_face[2 * e + 1] >= 0 || S->edge[2 * e] != key[1]) {
                    const double *p = S->x + 3 * key[0];
                    gr_hash_free(S->ctx, &h);
                    return gr_error(S->ctx, GR_EGEOM,
                                    "layers: wall edge %d-%d is %s near %g,%g,%g", (int)key[0],
                                    (int)key[1],
                                    S->edge_face[2 * e + 1] >= 0 ? "non-manifold"
                                                                 : "inconsistently oriented",
                                    p[0], p[1], p[2]);
                }
                S->edge_face[2 * e + 1] = f;
            }
            S->fedge[3 * f + k] = e;
        }
    gr_hash_free(S->ctx, &h);
    return GR_OK;
}

/* The open border: with a symmetry plane every border node must lie on it. */
static int lay_border(lay_state *S)
{
    int32_t e, nbad = 0, first = -1;
    S->border = (uint8_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, 1);
    if (!S->border)
        return GR_ENOMEM;
    for (e = 0; e < S->ne; e++) {
        int32_t a = S->edge[2 * e], b = S->edge[2 * e + 1];
        if (S->edge_face[2 * e + 1] >= 0)
            continue;
        if (S->pin && S->pin[a] >= 0 && S->pin[b] >= 0 &&
            (S->sym_axis < 0 || S->x[3 * a + S->sym_axis] != S->sym_value ||
             S->x[3 * b + S->sym_axis] != S->sym_value))
            continue; /* on the interface: prescribed columns at both ends */
        if (S->sym_axis < 0 || S->x[3 * a + S->sym_axis] != S->sym_value ||
            S->x[3 * b + S->sym_axis] != S->sym_value) {
            if (nbad++ == 0)
                first = a;
            continue;
        }
        S->border[a] = S->border[b] = 1;
    }
    if (nbad) {
        const double *p = S->x + 3 * first;
        return gr_error(S->ctx, GR_EGEOM,
                        "open wall surface: %d border edges not on the symmetry plane%s, e.g. "
                        "near %g,%g,%g",
                        (int)nbad, S->pin ? " nor between two prescribed columns" : "", p[0],
                        p[1], p[2]);
    }
    return GR_OK;
}

/* Node -> faces, each node's faces ordered as a fan (walking across edges
 * around the node; an open fan starts at its border face). */
static int lay_fans(lay_state *S)
{
    int32_t v, f, *cnt, *tmp;
    int k;
    S->vf_start = (int32_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    S->vf = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, sizeof(int32_t));
    cnt = (int32_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    tmp = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, sizeof(int32_t));
    S->fan_kind = (uint8_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, 1);
    if (!S->vf_start || !S->vf || !cnt || !tmp || !S->fan_kind) {
        gr_free(S->ctx, cnt);
        gr_free(S->ctx, tmp);
        return GR_ENOMEM;
    }
    for (f = 0; f < 3 * S->nf; f++)
        S->vf_start[S->tri[f] + 1]++;
    for (v = 0; v < S->nn; v++)
        S->vf_start[v + 1] += S->vf_start[v];
    for (f = 0; f < S->nf; f++)
        for (k = 0; k < 3; k++) {
            v = S->tri[3 * f + k];
            tmp[S->vf_start[v] + cnt[v]++] = f;
        }
    /* order: from face f at v, the next face is across the edge (v, prev) */
    for (v = 0; v < S->nn; v++) {
        int32_t s = S->vf_start[v], n = S->vf_start[v + 1] - s, i, cur = -1, j;
        if (n == 0)
            continue;
        /* start: a face whose edge (prev -> v) is open, else any */
        for (i = 0; i < n && cur < 0; i++) {
            f = tmp[s + i];
            for (k = 0; k < 3; k++)
                if (S->tri[3 * f + k] == v) {
                    int32_t e = S->fedge[3 * f + (k + 2) % 3];
                    if (S->edge_face[2 * e + 1] < 0)
                        cur = f;
                }
        }
        if (cur < 0)
            cur = tmp[s];
        for (j = 0; j < n; j++) {
            int32_t e, nx;
            S->vf[s + j] = cur;
            for (k = 0; k < 3; k++)
                if (S->tri[3 * cur + k] == v)
                    break;
            /* edge (v, next) of cur: side k; the face on its other side */
            e = S->fedge[3 * cur + k];
            nx = S->edge_face[2 * e] == cur ? S->edge_face[2 * e + 1] : S->edge_face[2 * e];
            if (nx < 0 || j == n - 1)
                break;
            cur = nx;
        }
        if (j < n - 1) {
            /* not one fan (a pinched node): keep the plain list */
            memcpy(S->vf + s, tmp + s, (size_t)n * sizeof(int32_t));
        } else {
            f = S->vf[s];
            for (k = 0; k < 3; k++)
                if (S->tri[3 * f + k] == v)
                    break;
            S->fan_kind[v] = S->edge_face[2 * S->fedge[3 * f + (k + 2) % 3] + 1] < 0 ? 2 : 1;
        }
    }
    gr_free(S->ctx, cnt);
    gr_free(S->ctx, tmp);
    return GR_OK;
}

/* ---- cells ---- */

static int lay_push_cell(lay_state *S, gr_vec *v, const int32_t *nodes, int n)
{
    return gr_vec_append(S->ctx, v, nodes, (size_t)n);
}

/* A new stack starts at the next prism. */
int lay_stack_start(lay_state *S)
{
    return gr_vec_push_i32(S->ctx, &S->stk, (int32_t)(S->pri.n / 6));
}

/* The prism stack of every wall face; around a ridge end every layer's
 * prism is split (see below), or is a pyramid with its apex at the ridge
 * end's wall node when the stacks close there (lay_closed_end). */
static int lay_face_cells(lay_state *S)
{
    int32_t f, k;
    int i;
    for (f = 0; f < S->nf; f++) {
        const int32_t *cc = S->corner_col + 3 * f;
        int32_t base[6] = {-1, -1, -1, -1, -1, -1};
        for (i = 0; i < 3; i++)
            base[i] = lay_closed_end(S, S->tri[3 * f + i]) ? -1 : cc[i];
        GR_TRY(lay_push_cell(S, &S->base, base, 6));
        GR_TRY(lay_stack_start(S));
        for (k = 0; k < S->L; k++) {
            int32_t p[6];
            for (i = 0; i < 3; i++) {
                p[i] = lay_node(S, cc[i], k);
                p[i + 3] = lay_node(S, cc[i], k + 1);
            }
            if (S->ridge_end)
                for (i = 0; i < 3; i++)
                    if (S->ridge_end[S->tri[3 * f + i]])
                        break;
            if (S->ridge_end && i < 3) {
                /* at a ridge end b = corner i: the prism is split into a
                 * pyramid on the side quad away from b (apex b) and the
                 * tetrahedron (b, B, X, Y), so that its two quads at b are
                 * split along b-X, b-Y like the tapered wedge beside it (one
                 * column at b serves the faces of both sides of the ridge:
                 * those quads twist by half the fan angle).  Both are
                 * written in the prism's order, positive with it (not
                 * oriented at the probe positions: on faces not much wider
                 * than the stack, b's column leaning over them, the probe
                 * heights turned them and no lowering could then repair
                 * them) */
                int32_t b = p[i], x = p[(i + 1) % 3], y = p[(i + 2) % 3];
                int32_t B = p[i + 3], X = p[3 + (i + 1) % 3], Y = p[3 + (i + 2) % 3], c[5];
                int shut = lay_closed_end(S, S->tri[3 * f + i]);
                c[0] = x;
                c[1] = y;
                c[2] = shut ? S->tri[3 * f + i] : b; /* closed: every layer's apex
                                                        is the wall node */
                c[3] = X;
                c[4] = Y; /* base x, y, Y, X as UGRID (q0, q1, apex, q3, q2) */
                GR_TRY(lay_push_cell(S, &S->pyr, c, 5));
                if (shut)
                    continue;
                c[0] = b;
                c[1] = B;
                c[2] = X;
                c[3] = Y;
                GR_TRY(lay_push_cell(S, &S->tet, c, 4));
                continue;
            }
            GR_TRY(lay_push_cell(S, &S->pri, p, 6));
        }
    }
    return GR_OK;
}

/* Sort the open faces of the cells (adjacency: normals into the cells):
 * the wall, the top (all nodes at layer L; turned to point away from the
 * wall), the symmetry plane (all nodes on it).  Anything else is a hole. */
static int lay_classify(lay_state *S, const gr_bfaces *b, int32_t *nwall)
{
    int32_t i, t;
    int k;
    for (i = 0; i < b->ntri; i++) {
        int32_t *v = b->tri + 3 * i, ntop = 0, nw = 0, nsym = 0;
        for (k = 0; k < 3; k++) {
            nw += v[k] < S->nn;
            ntop += lay_is_top(S, v[k]) || (v[k] < S->nn && lay_closed_end(S, v[k]));
            nsym += S->sym_axis >= 0 && S->xyz[3 * (size_t)v[k] + S->sym_axis] == S->sym_value;
        }
        if (nw == 3) {
            (*nwall)++;
        } else if (ntop == 3) {
            t = v[1];
            v[1] = v[2];
            v[2] = t;
            GR_TRY(gr_vec_append(S->ctx, &S->top, v, 3));
        } else if (nsym == 3) {
            GR_TRY(gr_vec_append(S->ctx, &S->symt, v, 3));
        } else if (S->pin && lay_pin_face(S, v, 3)) {
            GR_TRY(gr_vec_append(S->ctx, &S->ift, v, 3)); /* a split interface side */
        } else {
            const double *p = S->xyz + 3 * (size_t)v[0];
            return gr_error(S->ctx, GR_EFAIL, "layers: open cell face %d %d %d near %g,%g,%g",
                            (int)v[0], (int)v[1], (int)v[2], p[0], p[1], p[2]);
        }
    }
    for (i = 0; i < b->nquad; i++) {
        int32_t *v = b->quad + 4 * i, nsym = 0;
        for (k = 0; k < 4; k++)
            nsym += S->sym_axis >= 0 && S->xyz[3 * (size_t)v[k] + S->sym_axis] == S->sym_value;
        if (nsym != 4 && S->pin && lay_pin_face(S, v, 4)) {
            GR_TRY(gr_vec_append(S->ctx, &S->ifq, v, 4));
            continue;
        }
        if (nsym != 4) {
            const double *p = S->xyz + 3 * (size_t)v[0];
            return gr_error(S->ctx, GR_EFAIL, "layers: open cell quad near %g,%g,%g", p[0],
                            p[1], p[2]);
        }
        GR_TRY(gr_vec_append(S->ctx, &S->symq, v, 4));
    }
    return GR_OK;
}

/* The open faces of the cell complex, at the probe positions (the border
 * columns are on the plane there already). */
static int lay_boundary(lay_state *S)
{
    gr_mesh m;
    gr_bfaces b;
    int32_t nwall = 0;
    int rc;
    gr_mesh_init(&m);
    m.nnode = S->ntot;
    m.xyz = S->xyz;
    m.npri = (int32_t)(S->pri.n / 6);
    m.pri = (int32_t *)S->pri.data;
    m.npyr = (int32_t)(S->pyr.n / 5);
    m.pyr = (int32_t *)S->pyr.data;
    m.ntet = (int32_t)(S->tet.n / 4);
    m.tet = (int32_t *)S->tet.data;
    GR_TRY(gr_adj_boundary(S->ctx, &m, &b));
    rc = lay_classify(S, &b, &nwall);
    if (!rc && nwall != S->nf)
        rc = gr_error(S->ctx, GR_EFAIL, "layers: %d open wall faces for %d wall triangles",
                      (int)nwall, (int)S->nf);
    gr_bfaces_free(S->ctx, &b);
    return rc;
}

/* ---- output ---- */

static int lay_copy_i32(gr_ctx *ctx, int32_t **dst, const int32_t *src, size_t n)
{
    *dst = (int32_t *)gr_alloc(ctx, n ? n : 1, sizeof(int32_t));
    if (!*dst)
        return GR_ENOMEM;
    if (n)
        memcpy(*dst, src, n * sizeof(int32_t));
    return GR_OK;
}

static void lay_remap(const int32_t *map, int32_t *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        v[i] = map[v[i]];
}

/* The layer nodes no cell uses (the columns of closed ridge ends) dropped
 * from m, the others renumbered in order (S->node_map). */
static int lay_compact(lay_state *S, gr_mesh *m)
{
    int32_t *map, i, n = 0;
    int any = 0;
    size_t k;
    for (i = 0; i < S->nn && !any; i++)
        any = lay_closed_end(S, i);
    if (!any)
        return GR_OK;
    map = (int32_t *)gr_calloc(S->ctx, (size_t)m->nnode + 1, sizeof(int32_t));
    if (!map)
        return GR_ENOMEM;
    for (k = 0; k < 6 * (size_t)m->npri; k++)
        map[m->pri[k]] = 1;
    for (k = 0; k < 5 * (size_t)m->npyr; k++)
        map[m->pyr[k]] = 1;
    for (k = 0; k < 4 * (size_t)m->ntet; k++)
        map[m->tet[k]] = 1;
    for (k = 0; k < 3 * (size_t)m->ntri; k++)
        map[m->tri[k]] = 1;
    for (i = 0; i < m->nnode; i++) {
        if (map[i]) {
            memmove(m->xyz + 3 * (size_t)n, m->xyz + 3 * (size_t)i, 3 * sizeof(double));
            map[i] = n++;
        } else {
            map[i] = -1;
        }
    }
    lay_remap(map, m->pri, 6 * (size_t)m->npri);
    lay_remap(map, m->pyr, 5 * (size_t)m->npyr);
    lay_remap(map, m->tet, 4 * (size_t)m->ntet);
    lay_remap(map, m->tri, 3 * (size_t)m->ntri);
    lay_remap(map, m->quad, 4 * (size_t)m->nquad);
    m->nnode = n;
    S->node_map = map;
    return GR_OK;
}

static int lay_output(lay_state *S, const gr_mesh *wall, int32_t top_zone, int32_t sym_zone,
                      gr_mesh *out)
{
    int32_t f, i, nsq = (int32_t)(S->symq.n / 4), nst = (int32_t)(S->symt.n / 3);
    int32_t ntop = (int32_t)(S->top.n / 3), niq = (int32_t)(S->ifq.n / 4);
    int32_t nit = (int32_t)(S->ift.n / 3);
    int rc = GR_OK;
    gr_mesh m;
    gr_mesh_init(&m);
    m.nnode = S->ntot;
    m.xyz = S->xyz;
    S->xyz = NULL;
    m.npri = (int32_t)(S->pri.n / 6);
    m.pri = (int32_t *)gr_vec_take(S->ctx, &S->pri);
    m.npyr = (int32_t)(S->pyr.n / 5);
    m.pyr = (int32_t *)gr_vec_take(S->ctx, &S->pyr);
    m.ntet = (int32_t)(S->tet.n / 4);
    m.tet = (int32_t *)gr_vec_take(S->ctx, &S->tet);
    m.ntri = S->nf + ntop + nst + nit;
    m.tri = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)m.ntri, sizeof(int32_t));
    m.tri_zone = (int32_t *)gr_alloc(S->ctx, (size_t)m.ntri, sizeof(int32_t));
    if ((m.npri && !m.pri) || (m.npyr && !m.pyr) || (m.ntet && !m.tet) || !m.tri ||
        !m.tri_zone)
        rc = GR_ENOMEM;
    if (!rc) {
        memcpy(m.tri, S->tri, 3 * (size_t)S->nf * sizeof(int32_t));
        memcpy(m.tri + 3 * (size_t)S->nf, S->top.data, 3 * (size_t)ntop * sizeof(int32_t));
        if (nst)
            memcpy(m.tri + 3 * ((size_t)S->nf + ntop), S->symt.data,
                   3 * (size_t)nst * sizeof(int32_t));
        if (nit)
            memcpy(m.tri + 3 * ((size_t)S->nf + ntop + nst), S->ift.data,
                   3 * (size_t)nit * sizeof(int32_t));
        for (f = 0; f < S->nf; f++)
            m.tri_zone[f] = wall->tri_zone ? wall->tri_zone[f] : 0;
        for (f = 0; f < ntop; f++)
            m.tri_zone[S->nf + f] = top_zone;
        for (f = 0; f < nst; f++)
            m.tri_zone[S->nf + ntop + f] = sym_zone;
        for (f = 0; f < nit; f++)
            m.tri_zone[S->nf + ntop + nst + f] = S->cols->iface_zone;
        m.nquad = nsq + niq;
        rc = gr_vec_append(S->ctx, &S->symq, S->ifq.data, S->ifq.n);
        if (!rc)
            rc = lay_copy_i32(S->ctx, &m.quad, (const int32_t *)S->symq.data,
                              4 * (size_t)m.nquad);
    }
    if (!rc) {
        m.quad_zone = (int32_t *)gr_alloc(S->ctx, (size_t)m.nquad + 1, sizeof(int32_t));
        if (!m.quad_zone)
            rc = GR_ENOMEM;
        for (f = 0; !rc && f < m.nquad; f++)
            m.quad_zone[f] = f < nsq ? sym_zone : S->cols->iface_zone;
    }
    for (i = 0; !rc && i < wall->nzone; i++)
        rc = gr_mesh_add_zone(S->ctx, &m, wall->zone[i].tag, wall->zone[i].type,
                              wall->zone[i].name);
    if (!rc)
        rc = gr_mesh_add_zone(S->ctx, &m, top_zone, GR_BC_INNER_LAYER, "layers_top");
    if (!rc && S->sym_axis >= 0)
        rc = gr_mesh_add_zone(S->ctx, &m, sym_zone, GR_BC_ADJACENT, "symmetry");
    if (!rc && S->pin)
        rc = gr_mesh_add_zone(S->ctx, &m, S->cols->iface_zone, GR_BC_FIXED_ADJACENT,
                              "interface");
    if (!rc && wall->tri_zone)
        rc = gr_mesh_fill_zones(S->ctx, &m);
    if (!rc)
        rc = lay_compact(S, &m);
    if (rc) {
        gr_mesh_free(S->ctx, &m);
        return rc;
    }
    *out = m;
    return GR_OK;
}

static void lay_free(lay_state *S)
{
    gr_ctx *c = S->ctx;
    gr_free(c, S->fn);
    gr_free(c, S->vf_start);
    gr_free(c, S->vf);
    gr_free(c, S->edge);
    gr_free(c, S->edge_face);
    gr_free(c, S->fedge);
    gr_free(c, S->border);
    gr_free(c, S->sharp);
    gr_free(c, S->fan_kind);
    gr_free(c, S->ridge_end);
    gr_free(c, S->node_map);
    gr_free(c, S->ridge_t);
    gr_free(c, S->efan_off);
    gr_free(c, S->efan_n);
    gr_free(c, S->e_ori);
    gr_free(c, S->tent_edge);
    gr_free(c, S->tent_h);
    gr_vec_free(c, &S->efan);
    gr_vec_free(c, &S->caps);
    gr_free(c, S->col_node);
    gr_free(c, S->col_dir);
    gr_free(c, S->col_scale);
    gr_free(c, S->col_T);
    gr_free(c, S->col_fix);
    gr_free(c, S->col_lean);
    gr_free(c, S->col_free);
    gr_free(c, S->col_fan);
    gr_free(c, S->corner_col);
    gr_free(c, S->xyz);
    gr_vec_free(c, &S->pri);
    gr_vec_free(c, &S->pyr);
    gr_vec_free(c, &S->tet);
    gr_vec_free(c, &S->base);
    gr_vec_free(c, &S->stk);
    gr_vec_free(c, &S->symq);
    gr_vec_free(c, &S->symt);
    gr_vec_free(c, &S->top);
    gr_vec_free(c, &S->ifq);
    gr_vec_free(c, &S->ift);
    gr_free(c, S->pin);
    gr_free(c, S->pin_col);
    gr_free(c, S->pin_w);
    gr_free(c, S->pin_src);
    gr_free(c, S->pin_n);
}

/* A smallest angle of no cells is printed as 0. */
static double lay_fig(double d)
{
    return d == HUGE_VAL ? 0 : d;
}

/* Count, smallest and largest dihedral (degrees) of the layers' cells of
 * one kind: d[0] away from ridge ends, d[1] with a node on a ridge end's
 * column (the tapers, where the slivers are). */
static void lay_dih_kind(const lay_state *S, int kind, const gr_vec *cells, double d[2][4])
{
    int nv = kind == GR_TET ? 4 : 5, k;
    size_t n = cells->n / (size_t)nv, i;
    const int32_t *c = (const int32_t *)cells->data;
    for (i = 0; i < n; i++) {
        gr_elem_meas e;
        int end = 0;
        for (k = 0; k < nv; k++) {
            int32_t v = c[nv * i + k], col = lay_col_of(S, v);
            end |= col < S->ncol && S->ridge_end && S->ridge_end[col < 0 ? v : S->col_node[col]];
        }
        gr_elem_measure_all(kind, S->xyz, c + nv * i, &e);
        d[end][0] += 1;
        d[end][1] = fmin(d[end][1], e.dih_min);
        d[end][2] = fmax(d[end][2], e.dih_max);
        d[end][3] += e.dih_min >= 10 && e.dih_max <= 160;
    }
}

/* percent of n */
static double lay_pct(double k, double n)
{
    return n > 0 ? 100 * k / n : 100;
}

/* The fans in one line: ridge edges, fan columns, corners, ridge ends and
 * the wall faces around those (pyramids and tetrahedra, no prism stack),
 * the first-height figure, the prism corner Jacobians. */
static void lay_log_fans(const lay_state *S, double fh_ok, int32_t nred)
{
    int32_t e, c, v, f, nedge = 0, nfan = 0, nend = 0, nsplit = 0, ncap = 0;
    size_t at = 0;
    int k;
    double dt[2][4] = {{0, HUGE_VAL, 0, 0}, {0, HUGE_VAL, 0, 0}};
    double dp[2][4] = {{0, HUGE_VAL, 0, 0}, {0, HUGE_VAL, 0, 0}};
    for (e = 0; S->sharp && e < S->ne; e++)
        nedge += S->sharp[e];
    for (c = 0; c < S->ncol; c++)
        nfan += S->col_free[c] && S->col_fan[4 * c] >= 0;
    for (v = 0; S->ridge_end && v < S->nn; v++)
        nend += S->ridge_end[v];
    for (f = 0; S->ridge_end && f < S->nf; f++)
        for (k = 0; k < 3; k++)
            if (S->ridge_end[S->tri[3 * f + k]]) {
                nsplit++;
                break;
            }
    while (at < S->caps.n) {
        ncap++;
        at += 3 + (size_t)((const int32_t *)S->caps.data)[at + 2];
    }
    lay_dih_kind(S, GR_TET, &S->tet, dt);
    lay_dih_kind(S, GR_PYR, &S->pyr, dp);
    gr_log(S->ctx, GR_LOG_INFO,
           "layers: fans on %d ridge edges (%d fan columns, %d corners, %d tents, %d grooves "
           "filled), %d ridge ends (%d wall "
           "faces there without a prism stack); first height within 1%% on %.2f%% of wall "
           "faces%s (%.2f%% of the %d with a full stack; %d reduced: %d lowered where the "
           "layers would collide or fold, %d at ridge ends, a face in both counted once); "
           "smallest prism corner Jacobian %.3f of "
           "its stack's mean in the faces' stacks (%d prisms below 0.1 of the stack's or the "
           "prism's mean), %.3f in the fans' strips (%d below); dihedral angles of the fans' "
           "%d tetrahedra %.2f..%.2f degrees (%.1f%% in [10, 160]) and %d pyramids %.2f..%.2f "
           "(%.1f%%), at ridge ends %d tetrahedra %.2f..%.2f (%.1f%%) and %d pyramids "
           "%.2f..%.2f (%.1f%%); OpenFOAM's orientation test: "
           "%d prisms relabelled or nudged, %d fail it",
           (int)nedge, (int)nfan, (int)ncap, (int)S->ntent, (int)S->ngroove, (int)nend, (int)nsplit, 100 * fh_ok, S->no_fit ? " (without the first-height fit)" : "",
           100 * S->fh_ok_full, (int)(S->nf - nred), (int)nred, (int)S->nlowered,
           (int)S->nsplit, S->jac_stack[0],
           (int)S->njac_low[0], S->jac_stack[1], (int)S->njac_low[1], (int)dt[0][0],
           lay_fig(dt[0][1]), dt[0][2], lay_pct(dt[0][3], dt[0][0]), (int)dp[0][0],
           lay_fig(dp[0][1]), dp[0][2], lay_pct(dp[0][3], dp[0][0]), (int)dt[1][0],
           lay_fig(dt[1][1]), dt[1][2], lay_pct(dt[1][3], dt[1][0]), (int)dp[1][0],
           lay_fig(dp[1][1]), dp[1][2], lay_pct(dp[1][3], dp[1][0]), (int)S->nfoam[0],
           (int)S->nfoam[1]);
}

/* Directions, cells and heights (after the columns). */
static int lay_build(lay_state *S, int32_t *nred, double *fh_ok, double *jr)
{
    GR_TRY(lay_directions(S));
    GR_TRY(lay_probe(S));
    GR_TRY(lay_face_cells(S));
    GR_TRY(lay_multi_cells(S));
    GR_TRY(lay_boundary(S));
    return lay_heights(S, nred, fh_ok, jr);
}

static void lay_clear_faces(lay_state *S)
{
    S->symq.n = S->symt.n = S->top.n = S->ifq.n = S->ift.n = 0;
}

/* The tents' grooves filled (lay_grooves) when the top then crosses
 * neither itself nor the wall, else left to the front. */
static int lay_fill_grooves(lay_state *S)
{
    size_t nt0 = S->tet.n;
    int32_t nadd = 0, nbad = 0;
    int rc = lay_grooves(S, &nadd);
    if (rc || nadd == 0)
        return rc;
    lay_clear_faces(S);
    rc = lay_boundary(S);
    if (!rc)
        rc = lay_top_crossings(S, &nbad);
    if (rc == GR_ENOMEM)
        return rc;
    if (rc || nbad) {
        gr_log(S->ctx, GR_LOG_DEBUG, "layers: the %d grooves left open (%d crossings)",
               (int)nadd, (int)nbad);
        S->tet.n = nt0;
        lay_clear_faces(S);
        nadd = 0;
        rc = lay_boundary(S);
    }
    S->ngroove = nadd;
    return rc;
}

/* 1 when some fan next to a ridge end turns about the ridge. */
static int lay_turned_end_fans(const lay_state *S)
{
    int32_t v;
    for (v = 0; S->ridge_t && !S->plain_end_fans && v < S->nn; v++)
        if (S->ridge_t[4 * v + 3] == 2)
            return 1;
    return 0;
}

/* Back to the state before lay_build. */
static void lay_reset(lay_state *S)
{
    int32_t c;
    S->pri.n = S->pyr.n = S->tet.n = S->base.n = S->stk.n = 0;
    S->symq.n = S->symt.n = S->top.n = S->ifq.n = S->ift.n = 0;
    for (c = 0; c < S->ncol; c++)
        S->col_T[c] = S->total;
}

/* The build refused: log why and what changes (the caller has set it),
 * and build again from the same columns. */
static int lay_rebuild(lay_state *S, const char *again, int32_t *nred, double *fh_ok, double *jr)
{
    /* the message names its stage already ("layers: ...") */
    gr_log(S->ctx, GR_LOG_INFO, "%s; again %s", gr_ctx_message(S->ctx), again);
    lay_reset(S);
    gr_free(S->ctx, S->col_fix);
    S->col_fix = NULL;
    return lay_build(S, nred, fh_ok, jr);
}

/* Layers on a wall that crosses itself (interpenetrating parts not yet
 * joined by a Boolean) can never be valid: say so up front. */
static int lay_check_crossing(lay_state *S, const gr_mesh *wall)
{
    gr_mesh t;
    int64_t cnt;
    int32_t a, b;
    gr_mesh_init(&t);
    t.nnode = wall->nnode;
    t.xyz = wall->xyz;
    t.ntri = wall->ntri;
    t.tri = wall->tri;
    GR_TRY(gr_surface_intersections(S->ctx, &t, &cnt, &a, &b));
    if (cnt > 0) {
        const double *p = wall->xyz + 3 * wall->tri[3 * a];
        return gr_error(S->ctx, GR_EGEOM,
                        "layers: the wall surface crosses itself (%lld triangle pairs, e.g. %d "
                        "and %d near %g,%g,%g)",
                        (long long)cnt, (int)a, (int)b, p[0], p[1], p[2]);
    }
    return GR_OK;
}

static int lay_check_wall(lay_state *S, const gr_mesh *wall, int32_t top_zone,
                          int32_t sym_zone, int crossing)
{
    int32_t i;
    if (!wall || wall->nnode <= 0 || wall->ntri <= 0 || !wall->xyz || !wall->tri)
        return gr_error(S->ctx, GR_EINVAL, "layers: empty wall surface");
    if (top_zone == sym_zone && S->sym_axis >= 0)
        return gr_error(S->ctx, GR_EINVAL, "layers: top and symmetry zone tags are both %d",
                        (int)top_zone);
    for (i = 0; i < wall->nzone; i++)
        if (wall->zone[i].tag == top_zone || (S->sym_axis >= 0 && wall->zone[i].tag == sym_zone))
            return gr_error(S->ctx, GR_EINVAL, "layers: zone tag %d is already a wall zone",
                            (int)wall->zone[i].tag);
    for (i = 0; i < 3 * wall->ntri; i++)
        if (wall->tri[i] < 0 || wall->tri[i] >= wall->nnode)
            return gr_error(S->ctx, GR_ERANGE, "layers: wall triangle %d has node %d of %d",
                            (int)(i / 3), (int)wall->tri[i], (int)wall->nnode);
    for (i = 0; i < 3 * wall->nnode; i++)
        if (!isfinite(wall->xyz[i]))
            return gr_error(S->ctx, GR_EGEOM, "layers: wall node %d is not finite", (int)(i / 3));
    if ((int64_t)wall->nnode + 3 * (int64_t)wall->ntri * (S->L + 2) > INT32_MAX / 2)
        return gr_error(S->ctx, GR_ERANGE, "layers: too many layer nodes for int32 ids");
    return crossing ? lay_check_crossing(S, wall) : GR_OK;
}

/* The output ids of the prescribed columns' points. */
static void lay_pin_out(const lay_state *S)
{
    const gr_layer_columns *C = S->cols;
    int32_t i, k;
    if (!S->pin || !C->out_node)
        return;
    for (i = 0; i < C->ncol; i++)
        for (k = 0; k <= S->L; k++)
            C->out_node[C->start[i] + k] =
                k == 0 || lay_pin_closed(S, i) ? C->node[i]
                       : S->node_map ? S->node_map[lay_node(S, S->pin_col[i], k)]
                                     : lay_node(S, S->pin_col[i], k);
}


/* crossing: 1 to test the wall for self-crossing first (0: the caller did);
 * close_ends: S->close_ends. */
static int lay_make(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                    const gr_layer_columns *cols, int32_t top_zone, int32_t sym_zone,
                    gr_mesh *out, gr_layer_report *rep, int crossing, int close_ends)
{
    lay_state S;
    gr_layer_opts zero;
    double t0 = gr_time_now(), fh_ok = 0, jr = 0;
    int32_t nred = 0;
    int rc;
    if (!ctx || !out)
        return GR_EINVAL;
    if (!opts) {
        memset(&zero, 0, sizeof zero);
        zero.sym_axis = -1;
        opts = &zero;
    }
    memset(&S, 0, sizeof S);
    S.ctx = ctx;
    gr_vec_init(&S.pri, sizeof(int32_t));
    gr_vec_init(&S.pyr, sizeof(int32_t));
    gr_vec_init(&S.tet, sizeof(int32_t));
    gr_vec_init(&S.base, sizeof(int32_t));
    gr_vec_init(&S.stk, sizeof(int32_t));
    gr_vec_init(&S.symq, sizeof(int32_t));
    gr_vec_init(&S.symt, sizeof(int32_t));
    gr_vec_init(&S.top, sizeof(int32_t));
    gr_vec_init(&S.efan, sizeof(int32_t));
    gr_vec_init(&S.caps, sizeof(int32_t));
    gr_vec_init(&S.ifq, sizeof(int32_t));
    gr_vec_init(&S.ift, sizeof(int32_t));
    S.cols = cols && cols->ncol ? cols : NULL;
    S.close_ends = close_ends;
    if (cols && cols->ncol < 0)
        return gr_error(ctx, GR_EINVAL, "layers: %d prescribed columns", (int)cols->ncol);
    rc = lay_options(&S, opts);
    if (!rc)
        rc = lay_check_wall(&S, wall, top_zone, sym_zone, crossing);
    if (!rc) {
        S.nn = wall->nnode;
        S.nf = wall->ntri;
        S.x = wall->xyz;
        S.tri = wall->tri;
        rc = lay_normals(&S);
    }
    if (!rc)
        rc = lay_edges(&S);
    if (!rc && S.cols)
        rc = lay_pin_check(&S, wall, top_zone, sym_zone);
    if (!rc)
        rc = lay_border(&S);
    if (!rc)
        rc = lay_fans(&S);
    if (!rc)
        rc = lay_columns(&S);
    if (!rc)
        rc = lay_multi(&S);
    if (!rc && S.cols)
        rc = lay_pin_rings(&S);
    if (!rc && S.cols)
        rc = lay_pin_split(&S);
    if (!rc)
        rc = lay_build(&S, &nred, &fh_ok, &jr);
    if (rc == GR_EFAIL && lay_turned_end_fans(&S)) {
        /* fans turned about the ridge next to a ridge end may fold the
         * taper's cells where the plain ones do not */
        S.plain_end_fans = 1;
        rc = lay_rebuild(&S, "with plain fans next to ridge ends", &nred, &fh_ok, &jr);
    }
    if (rc == GR_EFAIL) {
        /* the fitted directions may cross where the plain ones do not */
        S.no_fit = 1;
        rc = lay_rebuild(&S, "without the first-height fit", &nred, &fh_ok, &jr);
    }
    if (!rc)
        rc = lay_fill_grooves(&S);
    if (!rc)
        rc = lay_foam_orient(&S, &S.nfoam[0], &S.nfoam[1]);
    if (!rc && S.nfoam[0] > 0) { /* the figures after the nudges */
        lay_jac_stacks(&S);
        jr = lay_jac_ratio(&S);
    }
    if (!rc && S.nfoam[1] > 0) /* valid cells, but a common converter breaks them */
        gr_log(S.ctx, GR_LOG_WARN,
               "layers: %d prisms fail OpenFOAM's gmshToFoam orientation test in every node "
               "order (valid here; gmshToFoam without -keepOrientation turns them inside "
               "out: use -keepOrientation, or fewer layers or another convex_angle)",
               (int)S.nfoam[1]);
    if (!rc)
        lay_log_fans(&S, fh_ok, nred); /* before the output takes the cells */
    if (!rc)
        rc = lay_output(&S, wall, top_zone, sym_zone, out);
    if (!rc) {
        lay_pin_out(&S);
        if (S.pin)
            gr_log(ctx, GR_LOG_INFO,
                   "layers: %d prescribed columns, interface %d quads and %d triangles "
                   "(zone %d)", (int)S.cols->ncol, (int)(S.ifq.n / 4), (int)(S.ift.n / 3),
                   (int)S.cols->iface_zone);
    }
    if (!rc && rep) {
        memset(rep, 0, sizeof *rep);
        rep->nwall_faces = S.nf;
        rep->nlayers = S.L;
        rep->nreduced = nred;
        rep->nridge_end_faces = S.nsplit;
        rep->nmulti_nodes = S.nmulti_nodes;
        rep->nmulti_dirs = S.nmulti_dirs;
        rep->niface_faces = (int32_t)(S.ifq.n / 4 + S.ift.n / 3);
        rep->nsym_quads = out->nquad - (int32_t)(S.ifq.n / 4);
        rep->nfixed_columns = S.cols ? S.cols->ncol : 0;
        rep->first_height_ok = fh_ok;
        rep->min_jac_ratio = jr;
        rep->seconds = gr_time_now() - t0;
    }
    lay_free(&S);
    return rc;
}

int gr_layers_make(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                   int32_t top_zone, int32_t sym_zone, gr_mesh *out, gr_layer_report *rep)
{
    return lay_make(ctx, wall, opts, NULL, top_zone, sym_zone, out, rep, 1, 0);
}

int gr_layers_make_fixed(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                         const gr_layer_columns *cols, int32_t top_zone, int32_t sym_zone,
                         gr_mesh *out, gr_layer_report *rep)
{
    return lay_make(ctx, wall, opts, cols, top_zone, sym_zone, out, rep, 1, 0);
}

/* graft mesh closes the stacks at ridge ends onto the wall node
 * (lay_closed_end): split up the ridge end's one column, the taper's
 * cells are slivers of the layer step over the wall edge (the demo's half
 * model at surface_size 0.15: 451 tetrahedra at 0.09..177.90 degrees);
 * closed, the 126 there are 11.53..137.00, every tetrahedron 6.28..172.91,
 * checkMesh Mesh OK at every surface_size 0.08..0.15 (the crease columns
 * leaning, lay_end_leans), but the faces round the ends have no first
 * layer of their own (7 ends, 51-71 faces).  gr_layers_make and _fixed
 * keep the split cells; gr_layers_find_columns reports a closed column as
 * split 2, and _fixed closes the new faces at it the same way (graft
 * insert next to a closed end of a graft mesh baseline). */
int lay_make_crossing_checked(gr_ctx *ctx, const gr_mesh *wall, const gr_layer_opts *opts,
                              int32_t top_zone, int32_t sym_zone, gr_mesh *out,
                              gr_layer_report *rep)
{
    return lay_make(ctx, wall, opts, NULL, top_zone, sym_zone, out, rep, 0, 1);
}
