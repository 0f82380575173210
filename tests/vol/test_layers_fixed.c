/* test_layers_fixed.c - layers next to retained ones (gr_layers_make_fixed):
 * layers on a whole wall (first run), a disc of wall faces cut out, the
 * layers made again on the disc with the columns of its border taken from
 * the first run; checked: the border columns' nodes bit-identical to the
 * first run's, every interface quad one of the first run's stack side
 * faces (same nodes, same positions), every cell positive, and the
 * retained cells + the new cells a conforming mesh (every interior face on
 * exactly two cells, the rest wall or top).  Bad columns refused.
 * GRAFT_LAYERS_LOG=1 prints the log. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "harness.h"
#include "blunt_tips.h"
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/adjacency.h"
#include "vol/layers.h"

#define LF_TOP 100
#define LF_SYM 101
#define LF_IFACE 102

static gr_ctx *lf_ctx;

/* The blunt-tip tests bulge the tip caps of the remesher's surface (the
 * front's tip triangulation folds under that bulge). */
static int32_t lf_surf_method = GR_SURF_DEFAULT;

static int lf_wall(const char *kind, const gr_shape_opts *so, double h, gr_mesh *wall)
{
    gr_mesh bg;
    gr_surf_opts o;
    int rc;
    gr_mesh_init(&bg);
    gr_mesh_init(wall);
    rc = gr_shape_make(lf_ctx, kind, so, &bg);
    if (rc) {
        gr_mesh_free(lf_ctx, &bg);
        return rc;
    }
    memset(&o, 0, sizeof o);
    o.size = h;
    o.method = lf_surf_method;
    rc = gr_surf_mesh(lf_ctx, &bg, &o, wall, NULL);
    gr_mesh_free(lf_ctx, &bg);
    return rc;
}

/* ---- sorted node keys ---- */

typedef struct lf_key {
    int32_t v[4];
    int32_t id;
} lf_key;

static int lf_key_cmp(const void *a, const void *b)
{
    const lf_key *x = (const lf_key *)a, *y = (const lf_key *)b;
    int k;
    for (k = 0; k < 4; k++)
        if (x->v[k] != y->v[k])
            return x->v[k] < y->v[k] ? -1 : 1;
    return 0;
}

static void lf_key_make(lf_key *k, const int32_t *v, int n, int32_t id)
{
    int i, j;
    for (i = 0; i < 4; i++)
        k->v[i] = i < n ? v[i] : INT32_MAX;
    for (i = 1; i < n; i++)
        for (j = i; j > 0 && k->v[j - 1] > k->v[j]; j--) {
            int32_t t = k->v[j];
            k->v[j] = k->v[j - 1];
            k->v[j - 1] = t;
        }
    k->id = id;
}

/* ---- the first run's columns ---- */

typedef struct lf_case {
    gr_mesh wall, m1;          /* the whole wall and its layers */
    int32_t L;
    int32_t *up, *down;        /* m1 node -> the node above / below (prisms), -1 */
    int32_t *up2;              /* the same above m2's nodes */
    int32_t nsplit_cols;       /* first-run columns without prisms (ridge ends) */
    uint8_t *wsplit;           /* wall nodes of those */
    uint8_t *csplit;           /* border columns split so (cols.split), 2 closed */
    int closed;                /* 1: the first run closes the stacks at ridge ends
                                  onto the wall node (graft mesh) */
    int32_t nclosed_cols;      /* first-run closed ends */
    uint8_t *wclosed;          /* wall nodes of those */
    int32_t niface_closed;     /* border edges at closed columns */
    uint8_t *in;               /* wall face in the patch */
    gr_mesh patch, m2;
    int32_t *pmap;             /* patch node -> wall node */
    int32_t ncol, *cnode, *cstart, *cout;
    double *cxyz;
    int32_t *cm1;              /* m1 id of each column point */
    int sym_axis;              /* -1, or the symmetry plane x[axis] = 0 */
    int32_t niface_edges;      /* border edges between prescribed columns */
    int32_t niface_tri;        /* interface triangles (split sides) */
    double fh_inner;           /* first height ok beyond the blend (5 rings) */
    int32_t n_inner;           /* of this many faces */
} lf_case;

static double lf_d2(const double *x, int32_t a, int32_t b)
{
    double d = 0;
    int q;
    for (q = 0; q < 3; q++)
        d += (x[3 * a + q] - x[3 * b + q]) * (x[3 * a + q] - x[3 * b + q]);
    return d;
}

/* A fan's prism lying along its ridge edge (its triangles are cross
 * sections): its edges 0-3, 1-4, 2-5 are the long ones, not the layers'. */
static int lf_sideways(const gr_mesh *m, const int32_t *p)
{
    double v = lf_d2(m->xyz, p[0], p[3]);
    return v > lf_d2(m->xyz, p[0], p[1]) && v > lf_d2(m->xyz, p[1], p[2]) &&
           v > lf_d2(m->xyz, p[2], p[0]);
}

static void lf_updown(const gr_mesh *m, int32_t **up, int32_t **down)
{
    int32_t i;
    int k;
    *up = (int32_t *)malloc(sizeof(int32_t) * (size_t)m->nnode);
    *down = (int32_t *)malloc(sizeof(int32_t) * (size_t)m->nnode);
    for (i = 0; i < m->nnode; i++)
        (*up)[i] = (*down)[i] = -1;
    for (i = 0; i < m->npri; i++) {
        if (lf_sideways(m, m->pri + 6 * i))
            continue;
        for (k = 0; k < 3; k++) {
            (*up)[m->pri[6 * i + k]] = m->pri[6 * i + k + 3];
            (*down)[m->pri[6 * i + k + 3]] = m->pri[6 * i + k];
        }
    }
}

static const int32_t *lf_cell(const gr_mesh *m, int kind, int32_t i)
{
    return kind == GR_TET ? m->tet + 4 * i : kind == GR_PYR ? m->pyr + 5 * i : m->pri + 6 * i;
}

static int32_t lf_ncell(const gr_mesh *m, int kind)
{
    return kind == GR_TET ? m->ntet : kind == GR_PYR ? m->npyr : m->npri;
}

/* 1 at a first-run closed end (wall node u) */
static int lf_closed(const lf_case *C, int32_t u)
{
    return C->wclosed && C->wclosed[u];
}

/* Columns with no prism above them (ridge ends: every layer a pyramid and
 * a tetrahedron): the node above is the nearest one joined by a cell edge
 * (the layer heights are far below the wall's edge lengths). */
static void lf_up_split(lf_case *C)
{
    const gr_mesh *m = &C->m1;
    int32_t u, nsplit = 0;
    C->wsplit = (uint8_t *)calloc((size_t)C->wall.nnode, 1);
    C->wclosed = (uint8_t *)calloc((size_t)C->wall.nnode, 1);
    for (u = 0; u < C->wall.nnode; u++) {
        int32_t cur = u, prev = -1, k;
        if (C->up[u] >= 0)
            continue;
        for (k = 0; C->closed && k < m->npyr && !C->wclosed[u]; k++)
            C->wclosed[u] = m->pyr[5 * k + 2] == u; /* a closed end: the apex of
                                                       every layer's pyramid */
        if (C->wclosed[u]) {
            C->nclosed_cols++;
            continue;
        }
        C->wsplit[u] = 1;
        for (k = 0; k < C->L; k++) {
            int32_t best = -1, i;
            double bd = HUGE_VAL;
            int kind, e;
            for (kind = GR_TET; kind <= GR_PRI; kind++)
                for (i = 0; i < lf_ncell(m, kind); i++) {
                    const int32_t *c = lf_cell(m, kind, i);
                    for (e = 0; e < gr_elem_nedge_tab[kind]; e++) {
                        int32_t a = c[gr_elem_edge_tab[kind][e][0]], b = c[gr_elem_edge_tab[kind][e][1]];
                        int32_t w = a == cur ? b : b == cur ? a : -1;
                        double d = 0;
                        int q;
                        if (w < C->wall.nnode || w == prev)
                            continue;
                        for (q = 0; q < 3; q++)
                            d += pow(m->xyz[3 * w + q] - m->xyz[3 * cur + q], 2);
                        if (d < bd) {
                            bd = d;
                            best = w;
                        }
                    }
                }
            if (best < 0)
                break;
            C->up[cur] = best;
            C->down[best] = cur;
            prev = cur;
            cur = best;
        }
        nsplit += k > 0;
    }
    C->nsplit_cols = nsplit;
}

/* The patch: wall faces whose centroid is within r of c and whose normal
 * is within 60 degrees of nrm (one side of a thin body), as its own mesh. */
static void lf_cut(lf_case *C, const double c[3], double r, const double nrm[3])
{
    const gr_mesh *w = &C->wall;
    int32_t *inv = (int32_t *)malloc(sizeof(int32_t) * (size_t)w->nnode), f, n = 0, nn = 0, i;
    int k;
    C->in = (uint8_t *)calloc((size_t)w->ntri, 1);
    for (f = 0; f < w->ntri; f++) {
        double d = 0;
        for (k = 0; k < 3; k++) {
            double x = 0;
            int j;
            for (j = 0; j < 3; j++)
                x += w->xyz[3 * w->tri[3 * f + j] + k] / 3;
            d += (x - c[k]) * (x - c[k]);
        }
        {
            const double *a = w->xyz + 3 * w->tri[3 * f], *b = w->xyz + 3 * w->tri[3 * f + 1];
            const double *e = w->xyz + 3 * w->tri[3 * f + 2];
            double u[3], v[3], nf[3];
            for (k = 0; k < 3; k++) {
                u[k] = b[k] - a[k];
                v[k] = e[k] - a[k];
            }
            nf[0] = u[1] * v[2] - u[2] * v[1];
            nf[1] = u[2] * v[0] - u[0] * v[2];
            nf[2] = u[0] * v[1] - u[1] * v[0];
            C->in[f] = d < r * r && nf[0] * nrm[0] + nf[1] * nrm[1] + nf[2] * nrm[2] >
                                        0.5 * sqrt(nf[0] * nf[0] + nf[1] * nf[1] + nf[2] * nf[2]);
        }
        n += C->in[f];
    }
    gr_mesh_init(&C->patch);
    C->patch.ntri = n;
    C->patch.tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)n);
    C->patch.tri_zone = (int32_t *)malloc(sizeof(int32_t) * (size_t)n);
    C->patch.xyz = (double *)malloc(sizeof(double) * 3 * (size_t)w->nnode);
    C->pmap = (int32_t *)malloc(sizeof(int32_t) * (size_t)w->nnode);
    for (i = 0; i < w->nnode; i++)
        inv[i] = -1;
    n = 0;
    for (f = 0; f < w->ntri; f++)
        if (C->in[f]) {
            for (k = 0; k < 3; k++) {
                int32_t v = w->tri[3 * f + k];
                if (inv[v] < 0) {
                    memcpy(C->patch.xyz + 3 * nn, w->xyz + 3 * v, 3 * sizeof(double));
                    C->pmap[nn] = v;
                    inv[v] = nn++;
                }
                C->patch.tri[3 * n + k] = inv[v];
            }
            C->patch.tri_zone[n++] = w->tri_zone[f];
        }
    C->patch.nnode = nn;
    C->patch.nzone = w->nzone;
    C->patch.zone = (gr_zone *)malloc(sizeof(gr_zone) * (size_t)w->nzone + 1);
    memcpy(C->patch.zone, w->zone, sizeof(gr_zone) * (size_t)w->nzone);
    free(inv);
}

/* Columns of the patch's border nodes, from the first run. */
static void lf_columns(lf_case *C)
{
    const gr_mesh *p = &C->patch;
    int32_t f, e, v, n = 0;
    lf_key *ek = (lf_key *)malloc(sizeof(lf_key) * 3 * (size_t)p->ntri);
    uint8_t *bord = (uint8_t *)calloc((size_t)p->nnode, 1);
    int k;
    /* border edges: edges of one patch face */
    for (f = 0; f < p->ntri; f++)
        for (k = 0; k < 3; k++) {
            int32_t ab[2];
            ab[0] = p->tri[3 * f + k];
            ab[1] = p->tri[3 * f + (k + 1) % 3];
            lf_key_make(&ek[3 * f + k], ab, 2, 3 * f + k);
        }
    qsort(ek, 3 * (size_t)p->ntri, sizeof(lf_key), lf_key_cmp);
    for (e = 0; e < 3 * p->ntri; e++) {
        int dup = (e > 0 && !lf_key_cmp(&ek[e], &ek[e - 1])) ||
                  (e + 1 < 3 * p->ntri && !lf_key_cmp(&ek[e], &ek[e + 1]));
        const double *a = p->xyz + 3 * ek[e].v[0], *b = p->xyz + 3 * ek[e].v[1];
        if (dup || (C->sym_axis >= 0 && a[C->sym_axis] == 0 && b[C->sym_axis] == 0))
            continue; /* inner, or on the symmetry plane */
        bord[ek[e].v[0]] = bord[ek[e].v[1]] = 1;
        C->niface_edges++;
        C->niface_closed += lf_closed(C, C->pmap[ek[e].v[0]]) || lf_closed(C, C->pmap[ek[e].v[1]]);
    }
    for (v = 0; v < p->nnode; v++)
        n += bord[v];
    C->ncol = n;
    C->cnode = (int32_t *)malloc(sizeof(int32_t) * (size_t)n);
    C->cstart = (int32_t *)malloc(sizeof(int32_t) * (size_t)(n + 1));
    C->cout = (int32_t *)malloc(sizeof(int32_t) * (size_t)n * (size_t)(C->L + 1));
    C->cm1 = (int32_t *)malloc(sizeof(int32_t) * (size_t)n * (size_t)(C->L + 1));
    C->cxyz = (double *)malloc(sizeof(double) * 3 * (size_t)n * (size_t)(C->L + 1));
    C->csplit = (uint8_t *)calloc((size_t)n + 1, 1);
    n = 0;
    C->cstart[0] = 0;
    for (v = 0; v < p->nnode; v++)
        if (bord[v]) {
            int32_t u = C->pmap[v], j;
            C->cnode[n] = v;
            {
                /* split: no first-run prism stands on the node */
                int32_t i2;
                C->csplit[n] = 1;
                for (i2 = 0; i2 < C->m1.npri && C->csplit[n]; i2++)
                    C->csplit[n] = C->m1.pri[6 * i2] != u && C->m1.pri[6 * i2 + 1] != u &&
                                   C->m1.pri[6 * i2 + 2] != u;
                if (lf_closed(C, u))
                    C->csplit[n] = 2;
            }
            for (j = 0; j <= C->L; j++) {
                int32_t at = n * (C->L + 1) + j;
                C->cm1[at] = u;
                memcpy(C->cxyz + 3 * at, C->m1.xyz + 3 * (size_t)(u < 0 ? 0 : u),
                       3 * sizeof(double));
                if (u >= 0 && !lf_closed(C, C->pmap[v]))
                    u = C->up[u]; /* closed: every point the wall node */
            }
            GR_CHECK(C->cm1[n * (C->L + 1) + C->L] >= 0);
            n++;
            C->cstart[n] = n * (C->L + 1);
        }
    /* the library finds the same columns and split flags */
    {
        int32_t *wn = (int32_t *)malloc(sizeof(int32_t) * (size_t)n + 1), i;
        int32_t *ids = (int32_t *)malloc(sizeof(int32_t) * (size_t)n * (size_t)(C->L + 1) + 1);
        uint8_t *sp = (uint8_t *)malloc((size_t)n + 1);
        for (i = 0; i < n; i++)
            wn[i] = C->pmap[C->cnode[i]];
        GR_CHECK_OK(lf_ctx, gr_layers_find_columns(lf_ctx, &C->m1, n, wn, C->L, ids, sp));
        GR_CHECK(memcmp(ids, C->cm1, sizeof(int32_t) * (size_t)n * (size_t)(C->L + 1)) == 0);
        GR_CHECK(memcmp(sp, C->csplit, (size_t)n) == 0);
        free(wn);
        free(ids);
        free(sp);
    }
    free(ek);
    free(bord);
}

/* ---- checks ---- */

/* Fraction of the patch faces at least `rings` edges from the border whose
 * first layer is within 1% of h0 (their count in *n). */
static double lf_fh_inner(const lf_case *C, int rings, double h0, int32_t *n)
{
    const gr_mesh *p = &C->patch;
    int32_t *dist = (int32_t *)malloc(sizeof(int32_t) * (size_t)p->nnode), v, f, nok = 0;
    int r, k, changed = 1;
    for (v = 0; v < p->nnode; v++)
        dist[v] = 1 << 20;
    for (k = 0; k < C->ncol; k++)
        dist[C->cnode[k]] = 0;
    for (r = 0; r < 1000 && changed; r++) {
        changed = 0;
        for (f = 0; f < p->ntri; f++)
            for (k = 0; k < 3; k++) {
                int32_t a = p->tri[3 * f + k], b = p->tri[3 * f + (k + 1) % 3];
                if (dist[a] + 1 < dist[b]) {
                    dist[b] = dist[a] + 1;
                    changed = 1;
                } else if (dist[b] + 1 < dist[a]) {
                    dist[a] = dist[b] + 1;
                    changed = 1;
                }
            }
    }
    *n = 0;
    for (f = 0; f < p->ntri; f++) {
        const int32_t *t = p->tri + 3 * f;
        const double *a = p->xyz + 3 * t[0], *b = p->xyz + 3 * t[1], *c = p->xyz + 3 * t[2];
        double u[3], w[3], nr[3], l, h = 0;
        if (dist[t[0]] < rings || dist[t[1]] < rings || dist[t[2]] < rings)
            continue;
        for (k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            w[k] = c[k] - a[k];
        }
        nr[0] = u[1] * w[2] - u[2] * w[1];
        nr[1] = u[2] * w[0] - u[0] * w[2];
        nr[2] = u[0] * w[1] - u[1] * w[0];
        l = sqrt(nr[0] * nr[0] + nr[1] * nr[1] + nr[2] * nr[2]);
        for (k = 0; k < 3; k++) {
            const double *y = C->m2.xyz + 3 * (size_t)C->up2[t[k]];
            int q;
            for (q = 0; q < 3; q++)
                h += (y[q] - a[q]) * nr[q] / l / 3;
        }
        (*n)++;
        nok += fabs(h - h0) <= 0.01 * h0;
    }
    free(dist);
    return *n ? (double)nok / (double)*n : 1;
}

/* The m1 id of an m2 node, or -1 for a new one. */
static int32_t *lf_m2_to_m1(const lf_case *C)
{
    int32_t *map = (int32_t *)malloc(sizeof(int32_t) * (size_t)C->m2.nnode), i;
    for (i = 0; i < C->m2.nnode; i++)
        map[i] = i < C->patch.nnode ? C->pmap[i] : -1;
    for (i = 0; i < C->cstart[C->ncol]; i++)
        map[C->cout[i]] = C->cm1[i];
    return map;
}

/* Every interface face (quad, or triangle where split) is a face of a
 * first-run cell, node for node and bit for bit. */
static void lf_check_iface(const lf_case *C, const int32_t *map, int32_t *nmatch)
{
    const gr_mesh *a = &C->m1, *b = &C->m2;
    size_t cap = 5 * (size_t)(a->ntet + a->npyr + a->npri) + 1;
    lf_key *sk = (lf_key *)malloc(sizeof(lf_key) * cap), q;
    int32_t i, n = 0;
    int f, k, kind;
    for (kind = GR_TET; kind <= GR_PRI; kind++)
        for (i = 0; i < lf_ncell(a, kind); i++)
            for (f = 0; f < gr_elem_nface_tab[kind]; f++) {
                const int8_t *ft = gr_elem_face_tab[kind][f];
                int32_t v[4];
                for (k = 0; k < ft[0]; k++)
                    v[k] = lf_cell(a, kind, i)[ft[1 + k]];
                lf_key_make(&sk[n++], v, ft[0], i);
            }
    qsort(sk, (size_t)n, sizeof(lf_key), lf_key_cmp);
    *nmatch = 0;
    for (i = 0; i < b->nquad + b->ntri; i++) {
        int nv = i < b->nquad ? 4 : 3;
        const int32_t *bv = i < b->nquad ? b->quad + 4 * i : b->tri + 3 * (i - b->nquad);
        int32_t v[4];
        int ok = 1;
        if ((i < b->nquad ? b->quad_zone[i] : b->tri_zone[i - b->nquad]) != LF_IFACE)
            continue;
        for (k = 0; k < nv; k++) {
            v[k] = map[bv[k]];
            ok &= v[k] >= 0 && memcmp(a->xyz + 3 * (size_t)(v[k] < 0 ? 0 : v[k]),
                                      b->xyz + 3 * (size_t)bv[k], 3 * sizeof(double)) == 0;
        }
        GR_CHECK(ok);
        if (!ok)
            continue;
        lf_key_make(&q, v, nv, 0);
        if (bsearch(&q, sk, (size_t)n, sizeof(lf_key), lf_key_cmp))
            (*nmatch)++;
    }
    free(sk);
}

static int64_t lf_positive(const gr_mesh *m, int64_t *nel)
{
    int64_t npos = 0;
    int32_t i;
    for (i = 0; i < m->ntet; i++, (*nel)++)
        npos += gr_elem_volume(GR_TET, m->xyz, m->tet + 4 * i) > 0;
    for (i = 0; i < m->npyr; i++, (*nel)++)
        npos += gr_elem_volume(GR_PYR, m->xyz, m->pyr + 5 * i) > 0;
    for (i = 0; i < m->npri; i++, (*nel)++)
        npos += gr_elem_volume(GR_PRI, m->xyz, m->pri + 6 * i) > 0;
    return npos;
}

/* The wall face under a first-run cell (down its columns: three distinct
 * wall nodes), or -1. */
static int32_t lf_cell_face(const lf_case *C, const lf_key *wk, const int32_t *p, int nv)
{
    int32_t v[3];
    lf_key q;
    const lf_key *hit;
    int k, n = 0, j;
    for (k = 0; k < nv; k++) {
        int32_t w = p[k];
        while (w >= C->wall.nnode && C->down[w] >= 0)
            w = C->down[w];
        if (w >= C->wall.nnode)
            return -1;
        for (j = 0; j < n && v[j] != w; j++)
            ;
        if (j == n) {
            if (n == 3)
                return -1;
            v[n++] = w;
        }
    }
    if (n != 3)
        return -1;
    lf_key_make(&q, v, 3, 0);
    hit = (const lf_key *)bsearch(&q, wk, (size_t)C->wall.ntri, sizeof(lf_key), lf_key_cmp);
    return hit ? hit->id : -1;
}

static void lf_push(gr_mesh *u, int kind, const int32_t *v, const int32_t *map)
{
    int nv = kind == GR_TET ? 4 : kind == GR_PYR ? 5 : 6, k;
    int32_t *dst = kind == GR_TET ? u->tet + 4 * u->ntet++
                   : kind == GR_PYR ? u->pyr + 5 * u->npyr++ : u->pri + 6 * u->npri++;
    for (k = 0; k < nv; k++)
        dst[k] = map ? map[v[k]] : v[k];
}

/* Retained first-run cells (all but the cells over the patch) and the new
 * cells in one mesh: positive, and its open faces are the wall and the two
 * tops only (so every other face is on exactly two cells). */
static void lf_check_union(const lf_case *C, int32_t *map, int32_t *nremoved)
{
    const gr_mesh *a = &C->m1, *b = &C->m2;
    lf_key *wk = (lf_key *)malloc(sizeof(lf_key) * (size_t)C->wall.ntri);
    gr_mesh u;
    gr_bfaces bf;
    int32_t i, nn, nbad = 0, *nbr = NULL;
    uint8_t *top;
    int64_t nel = 0, npos;
    int k, kind;
    for (i = 0; i < C->wall.ntri; i++)
        lf_key_make(&wk[i], C->wall.tri + 3 * i, 3, i);
    qsort(wk, (size_t)C->wall.ntri, sizeof(lf_key), lf_key_cmp);
    gr_mesh_init(&u);
    nn = a->nnode;
    for (i = 0; i < b->nnode; i++)
        if (map[i] < 0)
            map[i] = nn++;
    u.nnode = nn;
    u.xyz = (double *)malloc(sizeof(double) * 3 * (size_t)nn);
    memcpy(u.xyz, a->xyz, sizeof(double) * 3 * (size_t)a->nnode);
    top = (uint8_t *)calloc((size_t)nn, 1);
    for (i = C->wall.nnode; i < a->nnode; i++)
        top[i] = C->up[i] < 0;
    for (i = 0; i < C->wall.nnode; i++)
        top[i] = (uint8_t)lf_closed(C, i); /* closed ends: the top of their faces' stacks */
    for (i = 0; i < b->nnode; i++)
        if (map[i] >= a->nnode) {
            memcpy(u.xyz + 3 * (size_t)map[i], b->xyz + 3 * (size_t)i, 3 * sizeof(double));
            top[map[i]] = C->up2[i] < 0;
        }
    u.tet = (int32_t *)malloc(sizeof(int32_t) * 4 * (size_t)(a->ntet + b->ntet + 1));
    u.pyr = (int32_t *)malloc(sizeof(int32_t) * 5 * (size_t)(a->npyr + b->npyr + 1));
    u.pri = (int32_t *)malloc(sizeof(int32_t) * 6 * (size_t)(a->npri + b->npri + 1));
    *nremoved = 0;
    for (kind = GR_TET; kind <= GR_PRI; kind++)
        for (i = 0; i < lf_ncell(a, kind); i++) {
            int nv = kind == GR_TET ? 4 : kind == GR_PYR ? 5 : 6;
            int32_t f = lf_cell_face(C, wk, lf_cell(a, kind, i), nv);
            if (f >= 0 && C->in[f])
                (*nremoved)++;
            else
                lf_push(&u, kind, lf_cell(a, kind, i), NULL);
        }
    for (i = 0; i < b->ntet; i++)
        lf_push(&u, GR_TET, b->tet + 4 * i, map);
    for (i = 0; i < b->npyr; i++)
        lf_push(&u, GR_PYR, b->pyr + 5 * i, map);
    for (i = 0; i < b->npri; i++)
        lf_push(&u, GR_PRI, b->pri + 6 * i, map);
    npos = lf_positive(&u, &nel);
    GR_CHECK_EQ(npos, nel);
    GR_CHECK_OK(lf_ctx, gr_adj_boundary(lf_ctx, &u, &bf));
    /* open faces: wall triangles (all nodes on the wall), tops (no node
     * with a prism above it), the symmetry plane */
    for (i = 0; i < bf.ntri; i++) {
        int nw = 0, ntop = 0, nsym = 0;
        for (k = 0; k < 3; k++) {
            int32_t v = bf.tri[3 * i + k];
            nw += v < C->wall.nnode;
            ntop += top[v];
            nsym += C->sym_axis >= 0 && u.xyz[3 * (size_t)v + C->sym_axis] == 0;
        }
        nbad += nw != 3 && ntop != 3 && nsym != 3;
    }
    for (i = 0; i < bf.nquad; i++) {
        int nsym = 0;
        for (k = 0; k < 4; k++)
            nsym += C->sym_axis >= 0 && u.xyz[3 * (size_t)bf.quad[4 * i + k] + C->sym_axis] == 0;
        nbad += nsym != 4;
    }
    GR_CHECK_EQ(nbad, 0);
    /* the tops, retained and new, cross neither each other nor the wall */
    {
        gr_mesh t;
        int64_t cnt = -1;
        int32_t fa, fb, nt = 0;
        gr_mesh_init(&t);
        t.nnode = u.nnode;
        t.xyz = u.xyz;
        t.tri = (int32_t *)malloc(sizeof(int32_t) * 3 * (size_t)(bf.ntri + 1));
        for (i = 0; i < bf.ntri; i++) {
            int nsym = 0;
            for (k = 0; k < 3; k++)
                nsym += C->sym_axis >= 0 && u.xyz[3 * (size_t)bf.tri[3 * i + k] + C->sym_axis] == 0;
            if (nsym < 3)
                memcpy(t.tri + 3 * nt++, bf.tri + 3 * i, 3 * sizeof(int32_t));
        }
        t.ntri = nt;
        GR_CHECK_OK(lf_ctx, gr_surface_intersections(lf_ctx, &t, &cnt, &fa, &fb));
        GR_CHECK_EQ(cnt, 0);
        free(t.tri);
    }
    GR_CHECK_OK(lf_ctx, gr_adj_face_neighbors(lf_ctx, &u, &nbr));
    {
        int64_t nf = gr_adj_face_code(&u, GR_HEX, 0, 0), j, nmulti = 0;
        for (j = 0; j < nf; j++)
            nmulti += nbr[j] == -2;
        GR_CHECK_EQ(nmulti, 0);
    }
    printf("    union: %lld cells, %d open triangles (the wall %d + tops), %d open quads "
           "(symmetry), %d prisms replaced\n",
           (long long)nel, (int)bf.ntri, (int)C->wall.ntri, (int)bf.nquad, (int)*nremoved);
    gr_free(lf_ctx, nbr);
    gr_bfaces_free(lf_ctx, &bf);
    free(u.xyz);
    free(u.tet);
    free(u.pyr);
    free(u.pri);
    free(wk);
    free(top);
}

static void lf_free(lf_case *C)
{
    gr_mesh_free(lf_ctx, &C->wall);
    gr_mesh_free(lf_ctx, &C->m1);
    gr_mesh_free(lf_ctx, &C->m2);
    free(C->patch.tri);
    free(C->patch.tri_zone);
    free(C->patch.xyz);
    free(C->patch.zone);
    free(C->up);
    free(C->down);
    free(C->up2);
    free(C->in);
    free(C->pmap);
    free(C->cnode);
    free(C->cstart);
    free(C->cout);
    free(C->cxyz);
    free(C->cm1);
    free(C->csplit);
    free(C->wsplit);
    free(C->wclosed);
}

static void lf_opts(gr_layer_opts *o, double h0, int32_t n)
{
    memset(o, 0, sizeof *o);
    o->first_height = h0;
    o->growth_ratio = 1.2;
    o->layers = n;
    o->sym_axis = -1;
}

static void lf_cols(const lf_case *C, gr_layer_columns *cols)
{
    memset(cols, 0, sizeof *cols);
    cols->ncol = C->ncol;
    cols->node = C->cnode;
    cols->start = C->cstart;
    cols->xyz = C->cxyz;
    cols->iface_zone = LF_IFACE;
    cols->out_node = C->cout;
    cols->split = C->csplit;
}

/* The whole check on one wall: first run (options o), patch, second run
 * (options o2); returns the second run's report in r2. */
static void lf_case_run(const char *name, lf_case *C, const gr_layer_opts *o,
                        const gr_layer_opts *o2, const double c[3], double r,
                        const double nrm[3], gr_layer_report *r2o)
{
    gr_layer_report r1, r2;
    gr_layer_columns cols;
    memset(r2o, 0, sizeof *r2o);
    int32_t *map, i, nmatch = 0, nrem = 0;
    int64_t nel = 0, npos;
    double dmax = 0;
    gr_mesh_init(&C->m1);
    gr_mesh_init(&C->m2);
    C->sym_axis = o->sym_axis;
    if (C->closed)
        GR_CHECK_OK(lf_ctx, lay_make_crossing_checked(lf_ctx, &C->wall, o, LF_TOP, LF_SYM,
                                                      &C->m1, &r1));
    else
        GR_CHECK_OK(lf_ctx, gr_layers_make(lf_ctx, &C->wall, o, LF_TOP, LF_SYM, &C->m1, &r1));
    if (!C->m1.nnode)
        return;
    C->L = r1.nlayers;
    lf_updown(&C->m1, &C->up, &C->down);
    lf_up_split(C);
    lf_cut(C, c, r, nrm);
    lf_columns(C);
    GR_CHECK(C->ncol > 0);
    lf_cols(C, &cols);
    GR_CHECK_OK(lf_ctx, gr_layers_make_fixed(lf_ctx, &C->patch, o2, &cols, LF_TOP, LF_SYM,
                                             &C->m2, &r2));
    *r2o = r2;
    if (!C->m2.nnode)
        return;
    GR_CHECK_EQ(r2.nfixed_columns, C->ncol);
    GR_CHECK(gr_mesh_zone(&C->m2, LF_IFACE) != NULL);
    GR_CHECK(gr_mesh_zone(&C->m2, LF_IFACE) &&
             gr_mesh_zone(&C->m2, LF_IFACE)->type == GR_BC_FIXED_ADJACENT);
    /* the border columns: bit-identical */
    for (i = 0; i < C->cstart[C->ncol]; i++)
        GR_CHECK(memcmp(C->m2.xyz + 3 * (size_t)C->cout[i], C->m1.xyz + 3 * (size_t)C->cm1[i],
                        3 * sizeof(double)) == 0);
    {
        int32_t nq = 0, nt = 0;
        for (i = 0; i < C->m2.nquad; i++)
            nq += C->m2.quad_zone[i] == LF_IFACE;
        for (i = 0; i < C->m2.ntri; i++)
            nt += C->m2.tri_zone[i] == LF_IFACE;
        GR_CHECK_EQ(nq + nt, r2.niface_faces);
        /* two triangles per layer on a split column's edges, one on a closed
         * one's (node, X^k, X^k+1) */
        GR_CHECK_EQ(nq + (nt + C->niface_closed * C->L) / 2, C->niface_edges * C->L);
        C->niface_tri = nt;
    }
    npos = lf_positive(&C->m2, &nel);
    GR_CHECK_EQ(npos, nel);
    map = lf_m2_to_m1(C);
    lf_check_iface(C, map, &nmatch);
    GR_CHECK_EQ(nmatch, r2.niface_faces);
    /* how far the new tops are from the first run's (the patch's inner
     * columns), over the first run's stack height: the new directions
     * differ only by the faces cut away at the border */
    {
        int32_t *down2;
        lf_updown(&C->m2, &C->up2, &down2);
        free(down2);
    }
    for (i = 0; i < C->patch.nnode; i++) {
        int32_t u = C->pmap[i], w = i, k;
        double d = 0, h = 0;
        for (k = 1; k <= C->L && u >= 0 && w >= 0; k++) {
            u = C->up[u];
            w = C->up2[w];
        }
        if (u < 0 || w < 0)
            continue;
        for (k = 0; k < 3; k++) {
            d += pow(C->m1.xyz[3 * u + k] - C->m2.xyz[3 * w + k], 2);
            h += pow(C->m1.xyz[3 * u + k] - C->wall.xyz[3 * C->pmap[i] + k], 2);
        }
        if (h > 0 && sqrt(d / h) > dmax)
            dmax = sqrt(d / h);
    }
    lf_check_union(C, map, &nrem);
    {
        /* a prism per layer, a pyramid and a tetrahedron at ridge ends */
        int32_t want = 0, f;
        for (f = 0; f < C->patch.ntri; f++) {
            int sp = 0, k;
            for (k = 0; k < 3; k++)
                sp |= C->wsplit[C->pmap[C->patch.tri[3 * f + k]]];
            want += (sp ? 2 : 1) * C->L;
        }
        GR_CHECK_EQ(nrem, want);
    }
    C->fh_inner = lf_fh_inner(C, 5, o2->first_height, &C->n_inner);
    free(map);
    printf("  %s: wall %d faces, patch %d faces, %d prescribed columns, %d interface quads "
           "(%d matched), %d prisms, %d pyr, %d tet, first height ok %.3f (first run %.3f), "
           "jac %.3f, reduced %d (first run %d), tops moved by at most %.2e of the stack height; "
           "first height ok on %.3f of the %d faces 5 rings or more from the border\n",
           name, (int)C->wall.ntri, (int)C->patch.ntri, (int)C->ncol, (int)r2.niface_faces,
           (int)nmatch, (int)C->m2.npri, (int)C->m2.npyr, (int)C->m2.ntet, r2.first_height_ok,
           r1.first_height_ok, r2.min_jac_ratio, (int)r2.nreduced, (int)r1.nreduced, dmax,
           C->fh_inner, (int)C->n_inner);
}

/* The same options in both runs: nothing to blend, full stacks, first
 * heights kept. */
static void lf_check_same(const gr_layer_report *r)
{
    GR_CHECK_EQ(r->nreduced, 0);
    GR_CHECK(r->first_height_ok >= 0.99);
    GR_CHECK(r->min_jac_ratio >= 0.5);
}

static void test_plate(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_layer_report r;
    double c[3] = {0.05, -0.02, 0}, up[3] = {0, 0, 1};
    memset(&C, 0, sizeof C);
    GR_CHECK_OK(lf_ctx, lf_wall("plate", NULL, 0.08, &C.wall));
    lf_opts(&o, 0.002, 5);
    lf_case_run("plate", &C, &o, &o, c, 0.25, up, &r);
    lf_check_same(&r);
    lf_free(&C);
}

/* The plate at 0.06: retained layers of first height h1 and growth g1,
 * the disc of radius 0.38 remade with h2 and g2 (5 layers each); the
 * case is left in C for the caller's checks (then lf_free). */
static void lf_plate_blend(const char *name, double h1, double g1, double h2, double g2,
                           lf_case *C, gr_layer_report *r)
{
    gr_layer_opts o, o2;
    double c[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    memset(C, 0, sizeof *C);
    GR_CHECK_OK(lf_ctx, lf_wall("plate", NULL, 0.06, &C->wall));
    lf_opts(&o, h1, 5);
    o.growth_ratio = g1;
    lf_opts(&o2, h2, 5);
    o2.growth_ratio = g2;
    lf_case_run(name, C, &o, &o2, c, 0.38, up, r);
}

/* New layers with half the first height and growth 1.4 inside retained
 * ones of 0.002 and 1.2: the first heights and stack heights blend from
 * the border's into the requested ones. */
static void test_plate_blend(void)
{
    lf_case C;
    gr_layer_report r;
    lf_plate_blend("plate_blend", 0.002, 1.2, 0.001, 1.4, &C, &r);
    GR_CHECK(r.min_jac_ratio >= 0.5);
    GR_CHECK(C.n_inner > 20);
    GR_CHECK(C.fh_inner >= 0.99);
    lf_free(&C);
}

/* The other way round: new layers of 0.002 and 1.2 (total 0.0149) inside
 * retained ones of 0.001 and 1.4 (total 0.0115): the stacks near the
 * border are lower than requested and say so. */
static void test_plate_blend_low(void)
{
    lf_case C;
    gr_layer_report r;
    lf_plate_blend("plate_blend_low", 0.001, 1.4, 0.002, 1.2, &C, &r);
    GR_CHECK(r.min_jac_ratio >= 0.5);
    GR_CHECK(r.nreduced > 0);
    GR_CHECK(C.fh_inner >= 0.99);
    lf_free(&C);
}

static void test_sphere(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_layer_report r;
    double c[3] = {0.3, 0.2, 0.346}, n[3] = {0.6, 0.4, 0.692};
    memset(&C, 0, sizeof C);
    GR_CHECK_OK(lf_ctx, lf_wall("sphere", NULL, 0.08, &C.wall));
    lf_opts(&o, 0.002, 6);
    lf_case_run("sphere", &C, &o, &o, c, 0.2, n, &r);
    lf_check_same(&r);
    lf_free(&C);
}

static void test_naca(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_shape_opts so;
    gr_layer_report r;
    double c[3] = {0.4, 0.6, 0.06}, up[3] = {0, 0, 1};
    memset(&C, 0, sizeof C);
    memset(&so, 0, sizeof so);
    so.n = 16;
    so.span = 2;
    GR_CHECK_OK(lf_ctx, lf_wall("naca", &so, 0.06, &C.wall));
    lf_opts(&o, 0.001, 6);
    lf_case_run("naca", &C, &o, &o, c, 0.2, up, &r);
    lf_check_same(&r);
    lf_free(&C);
}

/* A half wing on the symmetry plane y = 0, the patch at its root: the
 * interface border runs from the plane to the plane, its two end columns
 * lie in it, and the patch's root edges make symmetry quads. */
static void test_naca_half(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_shape_opts so;
    gr_layer_report r;
    double c[3] = {0.4, 0, 0.06}, up[3] = {0, 0, 1};
    memset(&C, 0, sizeof C);
    memset(&so, 0, sizeof so);
    so.n = 16;
    so.span = 2;
    so.half = 1;
    GR_CHECK_OK(lf_ctx, lf_wall("naca", &so, 0.06, &C.wall));
    lf_opts(&o, 0.001, 6);
    o.sym_axis = 1;
    lf_case_run("naca_half", &C, &o, &o, c, 0.25, up, &r);
    /* the retained columns at the root corners are up to 1.6% shorter
     * than the stacks this run would make there (their step scales differ:
     * the first run saw the faces beyond the patch too), and the free ones
     * beside them follow: 3 of 58 faces "reduced" by more than 1% at HEAD's
     * surface mesh, 0 of 63 with another */
    GR_CHECK(r.nreduced <= C.patch.ntri / 5);
    GR_CHECK(r.first_height_ok >= 0.99);
    GR_CHECK(r.min_jac_ratio >= 0.5);
    GR_CHECK(r.nsym_quads > 0);
    GR_CHECK(C.niface_edges < C.ncol); /* an open arc */
    lf_free(&C);
}

/* The ridge-end cases' wall: a coarse NACA wing with blunt tips, its 6
 * layers of 0.002 at convex_angle 85 in o; returns the wall node b at the
 * far trailing-edge tip (a ridge end), c the patch centre just ahead. */
static int32_t lf_ridge_end_wall(lf_case *C, gr_layer_opts *o, double c[3])
{
    gr_shape_opts so;
    double best = -HUGE_VAL;
    int32_t v, b = -1;
    memset(C, 0, sizeof *C);
    memset(&so, 0, sizeof so);
    so.n = 12;
    so.span = 1;
    lf_surf_method = GR_SURF_REMESH;
    GR_CHECK_OK(lf_ctx, lf_wall("naca", &so, 0.12, &C->wall));
    lf_surf_method = GR_SURF_DEFAULT;
    tv_blunt_tips(&C->wall, 0.5, 0.05);
    for (v = 0; v < C->wall.nnode; v++) {
        const double *p = C->wall.xyz + 3 * v;
        if (p[0] + p[1] > best) {
            best = p[0] + p[1];
            b = v;
        }
    }
    memcpy(c, C->wall.xyz + 3 * b, 3 * sizeof(double));
    c[0] -= 0.1;
    lf_opts(o, 0.002, 6);
    o->convex_angle = 85;
    return b;
}

/* A patch at a ridge end: NACA wing at convex_angle 85 with bulged tips
 * (test_layers' ridge_ends), the trailing edge ends at the tip's corners,
 * where every layer of every face is a pyramid and a tetrahedron; the patch
 * is the tip faces near the +y corner, whose column is on its border: a
 * split column, so the new faces there are split the same way and the
 * interface has triangles. */
static void test_ridge_end(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_layer_report r;
    double c[3], side[3] = {0, 1, 0};
    int32_t v, b, i, nsplit = 0;
    b = lf_ridge_end_wall(&C, &o, c);
    lf_case_run("ridge_end", &C, &o, &o, c, 0.2, side, &r);
    for (i = 0; i < C.ncol; i++)
        nsplit += C.csplit[i];
    printf("    %d first-run ridge-end columns, %d split border columns, %d interface "
           "triangles\n", (int)C.nsplit_cols, (int)nsplit, (int)C.niface_tri);
    GR_CHECK(C.nsplit_cols > 0);
    GR_CHECK(nsplit > 0);
    {
        /* gr_layers_find_columns refuses a trailing-edge node (a fan of
         * columns) and a wrong layer count */
        int32_t te = -1, ids[16];
        uint8_t sp;
        double bx = -HUGE_VAL;
        for (v = 0; v < C.wall.nnode; v++)
            if (!C.wsplit[v] && fabs(C.wall.xyz[3 * v + 1]) < 0.2 && C.wall.xyz[3 * v] > bx) {
                bx = C.wall.xyz[3 * v];
                te = v;
            }
        GR_CHECK_EQ(gr_layers_find_columns(lf_ctx, &C.m1, 1, &te, C.L, ids, &sp), GR_EINVAL);
        printf("    %s\n", gr_ctx_message(lf_ctx));
        GR_CHECK_EQ(gr_layers_find_columns(lf_ctx, &C.m1, 1, &b, C.L - 1, ids, &sp), GR_EINVAL);
        printf("    %s\n", gr_ctx_message(lf_ctx));
        GR_CHECK_OK(lf_ctx, gr_layers_find_columns(lf_ctx, &C.m1, 1, &b, C.L, ids, &sp));
        GR_CHECK_EQ(sp, 1);
    }
    GR_CHECK(C.niface_tri > 0);
    GR_CHECK(r.nridge_end_faces > 0);
    lf_free(&C);
}

/* The same patch at a closed ridge end: the first run closes the stacks
 * at the ridge ends onto the wall node as graft mesh does (every layer of
 * the faces there a pyramid with its apex at the node), so the corner's
 * column is the node itself (split 2): gr_layers_find_columns reports it
 * so, and the new faces at it close onto it too, the interface there the
 * triangles (node, X^k, X^k+1) of the retained pyramids. */
static void test_closed_end(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_layer_report r;
    double c[3], side[3] = {0, 1, 0};
    int32_t b, i, k, nclosed = 0, napex = 0, nface = 0;
    b = lf_ridge_end_wall(&C, &o, c);
    C.closed = 1;
    lf_case_run("closed_end", &C, &o, &o, c, 0.2, side, &r);
    GR_CHECK(C.nclosed_cols > 0);
    GR_CHECK(C.wclosed && C.wclosed[b]);
    GR_CHECK_EQ(C.nsplit_cols, 0);
    for (i = 0; i < C.ncol; i++) {
        if (C.csplit[i] != 2)
            continue;
        nclosed++;
        /* the new cells at the closed column end at its node: every output
         * point of the column is the node */
        for (k = 0; k <= C.L; k++)
            GR_CHECK_EQ(C.cout[C.cstart[i] + k], C.cnode[i]);
        for (k = 0; k < C.patch.ntri; k++)
            nface += C.patch.tri[3 * k] == C.cnode[i] || C.patch.tri[3 * k + 1] == C.cnode[i] ||
                     C.patch.tri[3 * k + 2] == C.cnode[i];
        for (k = 0; k < C.m2.npyr; k++)
            napex += C.m2.pyr[5 * k + 2] == C.cnode[i];
    }
    printf("    %d first-run closed ends, %d closed border columns (%d patch faces at them, "
           "%d new pyramids with their apex there), %d interface triangles\n",
           (int)C.nclosed_cols, (int)nclosed, (int)nface, (int)napex, (int)C.niface_tri);
    GR_CHECK(nclosed > 0);
    GR_CHECK(nface > 0);
    GR_CHECK_EQ(napex, nface * C.L);
    GR_CHECK_EQ(C.niface_tri, C.niface_closed * C.L);
    GR_CHECK(C.niface_tri > 0);
    GR_CHECK(r.nridge_end_faces > 0);
    for (i = 0; i < C.ncol && C.csplit[i] != 2; i++)
        ;
    if (i < C.ncol) {
        /* a closed column must be its node at every layer; flags 0..2 */
        gr_layer_columns cols;
        gr_mesh m;
        double *x = C.cxyz + 3 * (size_t)(C.cstart[i] + 1), keep = x[2];
        gr_mesh_init(&m);
        lf_cols(&C, &cols);
        x[2] += 1e-3;
        GR_CHECK_EQ(gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL),
                    GR_EINVAL);
        GR_CHECK(strstr(gr_ctx_message(lf_ctx), "point 1 is not the wall node") != NULL);
        printf("    %s\n", gr_ctx_message(lf_ctx));
        x[2] = keep;
        C.csplit[i] = 3;
        GR_CHECK_EQ(gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL),
                    GR_EINVAL);
        GR_CHECK(strstr(gr_ctx_message(lf_ctx), "split flag 3") != NULL);
        printf("    %s\n", gr_ctx_message(lf_ctx));
        C.csplit[i] = 2;
        gr_mesh_free(lf_ctx, &m);
    }
    lf_free(&C);
}

/* Columns that do not fit: another layer count, a first point off its wall
 * node, a node inside the patch, no columns at all. */
static void test_bad_columns(void)
{
    lf_case C;
    gr_layer_opts o;
    gr_layer_columns cols;
    gr_mesh m;
    double c[3] = {0, 0, 0}, up[3] = {0, 0, 1}, keep;
    int32_t keep_node;
    int rc;
    memset(&C, 0, sizeof C);
    GR_CHECK_OK(lf_ctx, lf_wall("plate", NULL, 0.1, &C.wall));
    lf_opts(&o, 0.002, 4);
    gr_mesh_init(&C.m1);
    gr_mesh_init(&C.m2);
    GR_CHECK_OK(lf_ctx, gr_layers_make(lf_ctx, &C.wall, &o, LF_TOP, LF_SYM, &C.m1, NULL));
    C.L = 4;
    C.sym_axis = -1;
    lf_updown(&C.m1, &C.up, &C.down);
    lf_cut(&C, c, 0.2, up);
    lf_columns(&C);
    lf_cols(&C, &cols);
    gr_mesh_init(&m);
    o.layers = 5;
    rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "has 4 layers, the new layers 5") != NULL);
    printf("  %s\n", gr_ctx_message(lf_ctx));
    GR_CHECK_EQ(m.nnode, 0);
    o.layers = 4;
    keep = C.cxyz[3 * C.cstart[2] + 1];
    C.cxyz[3 * C.cstart[2] + 1] = nextafter(keep, 1.0);
    rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "column 2 does not start at its wall node") != NULL);
    printf("  %s\n", gr_ctx_message(lf_ctx));
    C.cxyz[3 * C.cstart[2] + 1] = keep;
    /* a column at an inner node of the patch */
    keep_node = C.cnode[0];
    {
        int32_t v, k, inner = -1;
        for (v = 0; v < C.patch.nnode && inner < 0; v++) {
            int isb = 0;
            for (k = 0; k < C.ncol; k++)
                isb |= C.cnode[k] == v;
            if (!isb)
                inner = v;
        }
        GR_CHECK(inner >= 0);
        C.cnode[0] = inner;
        memcpy(C.cxyz, C.patch.xyz + 3 * inner, 3 * sizeof(double));
    }
    rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EINVAL);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "not on the open border") != NULL);
    printf("  %s\n", gr_ctx_message(lf_ctx));
    C.cnode[0] = keep_node;
    memcpy(C.cxyz, C.patch.xyz + 3 * keep_node, 3 * sizeof(double));
    /* the interface tag taken by the top */
    cols.iface_zone = LF_TOP;
    rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EINVAL);
    cols.iface_zone = LF_IFACE;
    /* no columns: an open wall */
    rc = gr_layers_make(lf_ctx, &C.patch, &o, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "open wall surface") != NULL);
    /* one column left out: its two border edges have one free end */
    cols.ncol = C.ncol - 1;
    rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_EQ(rc, GR_EGEOM);
    GR_CHECK(strstr(gr_ctx_message(lf_ctx), "nor between two prescribed columns") != NULL);
    printf("  %s\n", gr_ctx_message(lf_ctx));
    cols.ncol = C.ncol;
    /* a column leaning far over the patch: the prisms at it fold, and
     * prescribed nodes cannot be lowered */
    {
        double save[3 * 5];
        int32_t j;
        memcpy(save, C.cxyz + 3 * C.cstart[3], sizeof save);
        for (j = 1; j <= 4; j++) {
            double *y = C.cxyz + 3 * (C.cstart[3] + j);
            y[0] -= 0.2 * save[0] * j; /* toward the centre, 0.2 x its radius a layer */
            y[1] -= 0.2 * save[1] * j;
        }
        rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
        GR_CHECK_EQ(rc, GR_EFAIL);
        GR_CHECK(strstr(gr_ctx_message(lf_ctx), "a prescribed column") != NULL);
        GR_CHECK_EQ(m.nnode, 0);
        printf("  %s\n", gr_ctx_message(lf_ctx));
        memcpy(C.cxyz + 3 * C.cstart[3], save, sizeof save);
    }
    /* and all of them: fine */
    rc = gr_layers_make_fixed(lf_ctx, &C.patch, &o, &cols, LF_TOP, LF_SYM, &m, NULL);
    GR_CHECK_OK(lf_ctx, rc);
    gr_mesh_free(lf_ctx, &m);
    lf_free(&C);
}

static void lf_log(void *user, int level, const char *msg)
{
    (void)user;
    (void)level;
    printf("  log: %s\n", msg);
}

int main(void)
{
    if (gr_ctx_create(&lf_ctx) != GR_OK)
        return 1;
    if (getenv("GRAFT_LAYERS_LOG"))
        gr_ctx_set_log(lf_ctx, lf_log, NULL);
    GR_RUN(test_plate);
    GR_RUN(test_plate_blend);
    GR_RUN(test_plate_blend_low);
    GR_RUN(test_sphere);
    GR_RUN(test_naca);
    GR_RUN(test_naca_half);
    GR_RUN(test_ridge_end);
    GR_RUN(test_closed_end);
    GR_RUN(test_bad_columns);
    gr_ctx_destroy(lf_ctx);
    return gr_test_end("test_layers_fixed");
}
