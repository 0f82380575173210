/* layers_multi.c - multiple marching directions at sharp convex ridges
 * (Ito et al., AIAA J. 45(1) 2007, as in MEGG3D).
 *
 * A wall edge is a sharp ridge when it is convex and the solid's interior
 * angle there is below convex_angle.  At a node on such ridges the faces
 * around it fall into groups separated by the ridges; each group gets its
 * own column (marching direction), and across each ridge a fan of columns
 * interpolates between the two sides' directions (steps of at most
 * LAY_FAN_STEP degrees).  Along a ridge edge a-b, with fan columns
 * A_0..A_n at a and B_0..B_n at b (from the left face's side to the right
 * face's), the wedge between the two sides' prism stacks is filled with
 *   layer 1:   tetrahedra, and a pyramid on each of the two outer side
 *              quads (a,b,B_0,A_0), (a,b,B_n,A_n), which are the side faces of
 *              the neighbouring face prisms; the top quads A_j B_j B_j+1 A_j+1
 *              come out split into triangles (lay_wedge_first);
 *   layers 2+: two prisms over each pair of those triangles,
 * so the layers wrap around the edge with cells nearly orthogonal to the wall
 * and the top of the wedge is triangles.  Where three or more ridges meet
 * (a corner) the fans around the node bound a spherical polygon of
 * directions, closed by a cap around a centre column: tetrahedra at layer 1
 * and prisms above.  Where a ridge ends at a smooth node (one ridge edge
 * there) that node keeps one direction and the last wedge tapers to it. */
#include "vol/layers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"

#define LAY_FAN_STEP 90.0  /* degrees, largest angle between fan directions: wider
                              steps make the top of the fans less needle-like
                              for the tetrahedra (closed NACA wing, convex_angle
                              60: 35 -> 90 raised their smallest dihedral from
                              1.5 to 4.0 degrees) */
#define LAY_PI 3.14159265358979323846

static int lay_corner_of(const lay_state *S, int32_t f, int32_t v)
{
    int k;
    for (k = 0; k < 3; k++)
        if (S->tri[3 * f + k] == v)
            return k;
    return 0;
}

/* E[j]: the edge between the node's fan faces j and j+1 (-1 past an open
 * end).  Returns the face count. */
static int32_t lay_fan_edges(const lay_state *S, int32_t v, int32_t *E)
{
    int32_t s = S->vf_start[v], n = S->vf_start[v + 1] - s, j;
    for (j = 0; j < n; j++) {
        int32_t f = S->vf[s + j];
        E[j] = S->fedge[3 * f + lay_corner_of(S, f, v)];
        if (S->edge_face[2 * E[j] + 1] < 0)
            E[j] = -1;
    }
    return n;
}

/* The turn of the normal across edge e in degrees (180 - the solid's
 * interior angle) when e is convex, else -1. */
static double lay_edge_turn(const lay_state *S, int32_t e)
{
    int32_t fl = S->edge_face[2 * e], fr = S->edge_face[2 * e + 1], apex;
    const double *nl, *nr;
    double c;
    int k;
    if (fr < 0)
        return -1;
    nl = S->fn + 3 * fl;
    nr = S->fn + 3 * fr;
    for (k = 0, apex = -1; k < 3; k++)
        if (S->tri[3 * fr + k] != S->edge[2 * e] && S->tri[3 * fr + k] != S->edge[2 * e + 1])
            apex = S->tri[3 * fr + k];
    /* convex: the right face's apex lies below the left face's plane */
    if (apex < 0 || !(gr_orient3d(S->x + 3 * S->tri[3 * fl], S->x + 3 * S->tri[3 * fl + 1],
                                  S->x + 3 * S->tri[3 * fl + 2], S->x + 3 * apex) > 0))
        return -1;
    c = fmax(-1.0, fmin(1.0, nl[0] * nr[0] + nl[1] * nr[1] + nl[2] * nr[2]));
    return acos(c) * 180 / LAY_PI;
}

static void lay_set_sharp(lay_state *S, int32_t e, double ang)
{
    S->sharp[e] = 1;
    S->efan_n[e] = (int32_t)ceil(ang / LAY_FAN_STEP - 1e-9);
    if (S->efan_n[e] < 2)
        S->efan_n[e] = 2; /* one cell could not keep both side quads whole */
}

static void lay_sharp_edges(lay_state *S)
{
    int32_t e;
    for (e = 0; e < S->ne; e++) {
        double ang = lay_edge_turn(S, e);
        S->efan_off[2 * e] = S->efan_off[2 * e + 1] = -1;
        if (S->pin && (S->pin[S->edge[2 * e]] >= 0 || S->pin[S->edge[2 * e + 1]] >= 0))
            continue; /* a prescribed column keeps its one direction */
        if (ang >= 0 && 180 - ang < S->convex_angle)
            lay_set_sharp(S, e, ang);
    }
}

static int32_t lay_count_sharp(const lay_state *S, const int32_t *E, int32_t n)
{
    int32_t j, s = 0;
    for (j = 0; j < n; j++)
        s += E[j] >= 0 && S->sharp[E[j]];
    return s;
}

static void lay_mark_ends(lay_state *S, int32_t *ns)
{
    int32_t e, v;
    memset(ns, 0, (size_t)S->nn * sizeof(int32_t));
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e]) {
            ns[S->edge[2 * e]]++;
            ns[S->edge[2 * e + 1]]++;
        }
    for (v = 0; v < S->nn; v++)
        S->ridge_end[v] = S->fan_kind[v] == 1 && ns[v] == 1;
}

/* Ridges through pinched nodes are dropped, and so are ridge edges whose
 * two ends both are ridge ends (one ridge edge at a closed fan), and ridges
 * ending at two nodes of one face (their first prisms would be split two
 * ways).  A ridge end keeps one direction; the last wedge tapers to it. */
static int lay_prune(lay_state *S)
{
    int32_t *ns = (int32_t *)gr_alloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    int changed = 1;
    if (!ns)
        return GR_ENOMEM;
    while (changed) {
        int32_t e, f;
        changed = 0;
        memset(ns, 0, (size_t)S->nn * sizeof(int32_t));
        for (e = 0; e < S->ne; e++)
            if (S->sharp[e]) {
                ns[S->edge[2 * e]]++;
                ns[S->edge[2 * e + 1]]++;
            }
        for (f = 0; f < S->nf; f++) {
            int k, nend = 0;
            for (k = 0; k < 3; k++) {
                int32_t v = S->tri[3 * f + k];
                nend += S->fan_kind[v] == 1 && ns[v] == 1;
            }
            if (nend >= 2)
                for (k = 0; k < 3; k++) {
                    int32_t v = S->tri[3 * f + k];
                    if (S->fan_kind[v] == 1 && ns[v] == 1)
                        ns[v] = -1; /* drop its ridge edge below */
                }
        }
        for (e = 0; e < S->ne; e++) {
            int32_t a = S->edge[2 * e], b = S->edge[2 * e + 1];
            int enda = S->fan_kind[a] == 1 && ns[a] == 1, endb = S->fan_kind[b] == 1 && ns[b] == 1;
            if (!S->sharp[e])
                continue;
            if (S->fan_kind[a] == 0 || S->fan_kind[b] == 0 || ns[a] < 0 || ns[b] < 0 ||
                (enda && endb)) {
                S->sharp[e] = 0;
                changed = 1;
            }
        }
    }
    lay_mark_ends(S, ns);
    gr_free(S->ctx, ns);
    return GR_OK;
}

static int32_t lay_find(int32_t *p, int32_t x)
{
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

/* One fan count per ridge chain: the two ridge edges through a node share
 * that node's fan. */
static int lay_chains(lay_state *S, int32_t *E)
{
    int32_t *p = (int32_t *)gr_alloc(S->ctx, (size_t)S->ne + 1, sizeof(int32_t));
    int32_t e, v;
    if (!p)
        return GR_ENOMEM;
    for (e = 0; e < S->ne; e++)
        p[e] = e;
    for (v = 0; v < S->nn; v++) {
        int32_t n, j, first = -1;
        if (S->fan_kind[v] != 1)
            continue;
        n = lay_fan_edges(S, v, E);
        if (lay_count_sharp(S, E, n) != 2)
            continue;
        for (j = 0; j < n; j++)
            if (E[j] >= 0 && S->sharp[E[j]]) {
                if (first < 0)
                    first = E[j];
                else
                    p[lay_find(p, E[j])] = lay_find(p, first);
            }
    }
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e]) {
            int32_t r = lay_find(p, e);
            if (S->efan_n[e] > S->efan_n[r])
                S->efan_n[r] = S->efan_n[e];
        }
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e])
            S->efan_n[e] = S->efan_n[lay_find(p, e)];
    gr_free(S->ctx, p);
    return GR_OK;
}

static int32_t lay_face_col(const lay_state *S, int32_t f, int32_t v)
{
    return S->corner_col[3 * f + lay_corner_of(S, f, v)];
}

/* The fan across sharp edge e at node v, from the left face's column to the
 * right face's; shared is the other ridge edge's fan at a ridge node. */
static int lay_edge_fan(lay_state *S, int32_t v, int32_t e, int32_t shared)
{
    int32_t ca = lay_face_col(S, S->edge_face[2 * e], v);
    int32_t cb = lay_face_col(S, S->edge_face[2 * e + 1], v), n = S->efan_n[e], j;
    int end = S->edge[2 * e] == v ? 0 : 1;
    size_t off = S->efan.n;
    GR_TRY(gr_vec_resize(S->ctx, &S->efan, off + (size_t)n + 1));
    if (shared >= 0) {
        int32_t so = S->efan_off[2 * shared + (S->edge[2 * shared] == v ? 0 : 1)];
        const int32_t *L = (const int32_t *)S->efan.data + so;
        int rev = L[0] != ca;
        for (j = 0; j <= n; j++)
            GR_VEC_AT(&S->efan, int32_t, off + (size_t)j) = rev ? L[n - j] : L[j];
    } else {
        GR_VEC_AT(&S->efan, int32_t, off) = ca;
        GR_VEC_AT(&S->efan, int32_t, off + (size_t)n) = cb;
        for (j = 1; j < n; j++) {
            int32_t c;
            GR_TRY(lay_add_col(S, v));
            c = S->ncol - 1;
            S->col_free[c] = 1;
            S->col_fan[4 * c] = ca;
            S->col_fan[4 * c + 1] = cb;
            S->col_fan[4 * c + 2] = j;
            S->col_fan[4 * c + 3] = n;
            GR_VEC_AT(&S->efan, int32_t, off + (size_t)j) = c;
        }
    }
    S->efan_off[2 * e + end] = (int32_t)off;
    return GR_OK;
}

/* Corner cap: the fans around the node in walk order, a centre column. */
static int lay_cap(lay_state *S, int32_t v, const int32_t *E, int32_t n, int32_t j0)
{
    int32_t rec[3], q, c, m = 0;
    size_t at = S->caps.n;
    GR_TRY(lay_add_col(S, v));
    c = S->ncol - 1;
    S->col_free[c] = 1;
    S->col_fan[4 * c] = -2;
    rec[0] = v;
    rec[1] = c;
    rec[2] = 0;
    GR_TRY(gr_vec_append(S->ctx, &S->caps, rec, 3));
    for (q = 1; q <= n; q++) {
        int32_t p = (j0 + q) % n, e = E[p], f, j, ne;
        const int32_t *L;
        int rev;
        if (e < 0 || !S->sharp[e])
            continue;
        f = S->vf[S->vf_start[v] + p];
        L = (const int32_t *)S->efan.data + S->efan_off[2 * e + (S->edge[2 * e] == v ? 0 : 1)];
        ne = S->efan_n[e];
        rev = L[0] != lay_face_col(S, f, v);
        for (j = 0; j < ne; j++) {
            int32_t col = rev ? L[ne - j] : L[j];
            GR_TRY(gr_vec_push_i32(S->ctx, &S->caps, col));
            m++;
        }
    }
    GR_VEC_AT(&S->caps, int32_t, at + 2) = m;
    return GR_OK;
}

/* Group the faces around v by the ridges, one column per group, then the
 * fans and, at a corner, the cap. */
static int lay_split_node(lay_state *S, int32_t v, int32_t *E)
{
    int32_t n = lay_fan_edges(S, v, E), s = lay_count_sharp(S, E, n), j0 = 0, q, col;
    int32_t c0 = S->ncol, first_sharp = -1;
    int closed = S->fan_kind[v] == 1;
    if (closed)
        while (!(E[j0] >= 0 && S->sharp[E[j0]]))
            j0++;
    else
        j0 = n - 1;
    col = lay_face_col(S, S->vf[S->vf_start[v] + (j0 + 1) % n], v);
    for (q = 1; q <= n; q++) {
        int32_t p = (j0 + q) % n, f = S->vf[S->vf_start[v] + p];
        S->corner_col[3 * f + lay_corner_of(S, f, v)] = col;
        if (q < n && E[p] >= 0 && S->sharp[E[p]]) {
            GR_TRY(lay_add_col(S, v));
            col = S->ncol - 1;
        }
    }
    for (q = 0; q < n; q++) {
        int32_t e = E[q];
        if (e < 0 || !S->sharp[e])
            continue;
        GR_TRY(lay_edge_fan(S, v, e, closed && s == 2 ? first_sharp : -1));
        if (first_sharp < 0)
            first_sharp = e;
    }
    if (closed && s >= 3)
        GR_TRY(lay_cap(S, v, E, n, j0));
    S->nmulti_nodes++;
    S->nmulti_dirs += S->ncol - c0 + 1;
    return GR_OK;
}

int lay_multi(lay_state *S)
{
    int32_t v, maxn = 1, *E;
    int rc = GR_OK;
    S->sharp = (uint8_t *)gr_calloc(S->ctx, (size_t)S->ne + 1, 1);
    S->efan_n = (int32_t *)gr_calloc(S->ctx, (size_t)S->ne + 1, sizeof(int32_t));
    S->efan_off = (int32_t *)gr_alloc(S->ctx, 2 * (size_t)S->ne + 2, sizeof(int32_t));
    S->ridge_end = (uint8_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, 1);
    if (!S->sharp || !S->efan_n || !S->efan_off || !S->ridge_end)
        return GR_ENOMEM;
    for (v = 0; v < S->nn; v++)
        if (S->vf_start[v + 1] - S->vf_start[v] > maxn)
            maxn = S->vf_start[v + 1] - S->vf_start[v];
    E = (int32_t *)gr_alloc(S->ctx, (size_t)maxn, sizeof(int32_t));
    if (!E)
        return GR_ENOMEM;
    lay_sharp_edges(S);
    rc = lay_prune(S);
    if (!rc)
        rc = lay_chains(S, E);
    for (v = 0; !rc && v < S->nn; v++) {
        int32_t n, s;
        if (S->fan_kind[v] == 0)
            continue;
        n = lay_fan_edges(S, v, E);
        s = lay_count_sharp(S, E, n);
        if ((S->fan_kind[v] == 1 && s >= 2) || (S->fan_kind[v] == 2 && s >= 1))
            rc = lay_split_node(S, v, E);
    }
    gr_free(S->ctx, E);
    return rc;
}

/* ---- cells ---- */

/* Push a cell, mirrored when it is negative at the probe positions. */
int lay_orient_push(lay_state *S, int kind, int32_t *c)
{
    static const int8_t mirror[4][6] = {
        {0, 2, 1, 3, 0, 0}, {1, 0, 2, 4, 3, 0}, {0, 2, 1, 3, 5, 4}, {0}};
    int nv = kind == GR_TET ? 4 : kind == GR_PYR ? 5 : 6, k;
    gr_vec *v = kind == GR_TET ? &S->tet : kind == GR_PYR ? &S->pyr : &S->pri;
    if (gr_elem_volume(kind, S->xyz, c) < 0) {
        int32_t t[6];
        for (k = 0; k < nv; k++)
            t[k] = c[mirror[kind][k]];
        memcpy(c, t, (size_t)nv * sizeof(int32_t));
    }
    return gr_vec_append(S->ctx, v, c, (size_t)nv);
}

static int lay_push4(lay_state *S, int kind, int32_t p0, int32_t p1, int32_t p2, int32_t p3,
                     int32_t p4)
{
    int32_t c[5];
    c[0] = p0;
    c[1] = p1;
    c[2] = p2;
    c[3] = p3;
    c[4] = p4;
    return lay_orient_push(S, kind, c);
}

/* Layer 1 of the wedge over ridge edge a-b: cell j lies between the side
 * quads Q_j = (a, b, B_j, A_j) and Q_j+1.  The outer quads Q_0 and Q_n are
 * prism sides (intact: a pyramid on each, apex B_1 or B_n-1); the inner
 * ones are split along a-B_j, so cell j is the three tetrahedra
 * (a,b,B_j,B_j+1) (a,A_j,B_j,B_j+1) (a,A_j,A_j+1,B_j+1).  The top quad of
 * cell j is split along A_j-B_j+1, except in the last cell (A_n-B_n-1);
 * *flip[j] = 1 there. */
static int lay_wedge_first(lay_state *S, int32_t a, int32_t b, const int32_t *A,
                           const int32_t *B, int32_t n, uint8_t *flip)
{
    int32_t j;
    for (j = 0; j < n; j++) {
        int32_t aj = lay_node(S, A[j], 1), aj1 = lay_node(S, A[j + 1], 1);
        int32_t bj = lay_node(S, B[j], 1), bj1 = lay_node(S, B[j + 1], 1);
        flip[j] = 0;
        if (j == 0) {
            /* pyramid: base q0 q1 q2 q3, apex p as UGRID (q0, q1, p, q3, q2) */
            GR_TRY(lay_push4(S, GR_PYR, a, b, bj1, aj, bj));
            GR_TRY(lay_push4(S, GR_TET, a, aj, aj1, bj1, -1));
        } else if (j == n - 1) {
            GR_TRY(lay_push4(S, GR_PYR, a, b, bj, aj1, bj1));
            GR_TRY(lay_push4(S, GR_TET, a, aj1, aj, bj, -1));
            flip[j] = 1;
        } else {
            GR_TRY(lay_push4(S, GR_TET, a, b, bj, bj1, -1));
            GR_TRY(lay_push4(S, GR_TET, a, aj, bj, bj1, -1));
            GR_TRY(lay_push4(S, GR_TET, a, aj, aj1, bj1, -1));
        }
    }
    return GR_OK;
}

/* The last edge a-b of a ridge that ends at b (one column B there): the
 * wedge tapers to B's column.  Layer 1: the tetrahedra (a,b,A_j,A_j+1) and
 * (b,B,A_j,A_j+1), the side quads split along b-A_j.  Above, the cell over
 * (A_j, A_j+1, B) joins the narrow strip between two fan columns to B's
 * column, so its side quads (A_j, B) twist by up to half the fan angle
 * over a width of about one layer (warped enough to turn OpenFOAM's
 * face-centre decomposition inside out): those quads are split along
 * A_j^k+1 - B^k, the cell being the pyramid on the whole quad between
 * A_j and A_j+1 (apex B^k) and the tetrahedron (A_j^k+1, A_j+1^k+1, B^k+1,
 * B^k); the cells of the faces around b split to match (lay_face_cells).
 * (Whole prisms above layer 1, here and around b, passed checkMesh on the
 * closed NACA wing but left one face of the wbn half model at skewness
 * 4.02 > 4: /work/notes/wip/layers/s4/E1_whole_prisms_at_ridge_ends.patch.) */
static int lay_taper(lay_state *S, int32_t a, int32_t b, const int32_t *A, int32_t n,
                     int32_t B)
{
    int32_t j, k, b1 = lay_node(S, B, 1);
    for (j = 0; j < n; j++) {
        int32_t aj = lay_node(S, A[j], 1), aj1 = lay_node(S, A[j + 1], 1);
        int32_t base[6] = {-1, -1, -1, -1, -1, -1};
        GR_TRY(lay_push4(S, GR_TET, a, b, aj, aj1, -1));
        GR_TRY(lay_push4(S, GR_TET, b, b1, aj, aj1, -1));
        for (k = 1; k < S->L; k++) {
            int32_t p0 = lay_node(S, A[j], k), p1 = lay_node(S, A[j + 1], k);
            int32_t P0 = lay_node(S, A[j], k + 1), P1 = lay_node(S, A[j + 1], k + 1);
            int32_t q = lay_node(S, B, k), Q = lay_node(S, B, k + 1);
            /* pyramid: base p0 p1 P1 P0, apex q, as UGRID (q0, q1, apex, q3, q2) */
            GR_TRY(lay_push4(S, GR_PYR, p0, p1, q, P0, P1));
            GR_TRY(lay_push4(S, GR_TET, P0, P1, Q, q, -1));
        }
        base[0] = A[j];
        base[1] = A[j + 1];
        base[2] = B;
        GR_TRY(gr_vec_append(S->ctx, &S->base, base, 6));
    }
    return GR_OK;
}

static int lay_wedge(lay_state *S, int32_t e, uint8_t *flip)
{
    const int32_t *A, *B;
    int32_t n = S->efan_n[e], j, k, a = S->edge[2 * e], b = S->edge[2 * e + 1];
    if (S->efan_off[2 * e] < 0)
        return lay_taper(S, b, a, (const int32_t *)S->efan.data + S->efan_off[2 * e + 1], n,
                         lay_face_col(S, S->edge_face[2 * e], a));
    if (S->efan_off[2 * e + 1] < 0)
        return lay_taper(S, a, b, (const int32_t *)S->efan.data + S->efan_off[2 * e], n,
                         lay_face_col(S, S->edge_face[2 * e], b));
    A = (const int32_t *)S->efan.data + S->efan_off[2 * e];
    B = (const int32_t *)S->efan.data + S->efan_off[2 * e + 1];
    GR_TRY(lay_wedge_first(S, S->edge[2 * e], S->edge[2 * e + 1], A, B, n, flip));
    for (j = 0; j < n; j++) {
        int32_t base[6] = {-1, -1, -1, -1, -1, -1}, t[2][3];
        int q, i;
        /* the two top triangles of cell j's layer-1 quad */
        if (!flip[j]) {
            t[0][0] = A[j]; t[0][1] = B[j]; t[0][2] = B[j + 1];
            t[1][0] = A[j]; t[1][1] = B[j + 1]; t[1][2] = A[j + 1];
        } else {
            t[0][0] = A[j]; t[0][1] = B[j]; t[0][2] = A[j + 1];
            t[1][0] = A[j + 1]; t[1][1] = B[j]; t[1][2] = B[j + 1];
        }
        for (q = 0; q < 2; q++) {
            GR_TRY(lay_stack_start(S));
            for (k = 1; k < S->L; k++) {
                int32_t c[6];
                for (i = 0; i < 3; i++) {
                    c[i] = lay_node(S, t[q][i], k);
                    c[i + 3] = lay_node(S, t[q][i], k + 1);
                }
                GR_TRY(lay_orient_push(S, GR_PRI, c));
            }
        }
        base[0] = A[j];
        base[1] = A[j + 1];
        base[2] = B[j];
        base[3] = B[j + 1];
        GR_TRY(gr_vec_append(S->ctx, &S->base, base, 6));
    }
    return GR_OK;
}

static int lay_cap_cells(lay_state *S, const int32_t *rec)
{
    int32_t v = rec[0], cc = rec[1], m = rec[2], i, k;
    const int32_t *P = rec + 3;
    for (i = 0; i < m; i++) {
        int32_t p = P[i], q = P[(i + 1) % m], c[6], base[6] = {-1, -1, -1, -1, -1, -1};
        c[0] = v;
        c[1] = lay_node(S, p, 1);
        c[2] = lay_node(S, q, 1);
        c[3] = lay_node(S, cc, 1);
        GR_TRY(lay_orient_push(S, GR_TET, c));
        GR_TRY(lay_stack_start(S));
        for (k = 1; k < S->L; k++) {
            c[0] = lay_node(S, p, k);
            c[1] = lay_node(S, q, k);
            c[2] = lay_node(S, cc, k);
            c[3] = lay_node(S, p, k + 1);
            c[4] = lay_node(S, q, k + 1);
            c[5] = lay_node(S, cc, k + 1);
            GR_TRY(lay_orient_push(S, GR_PRI, c));
        }
        base[0] = p;
        base[1] = q;
        base[2] = cc;
        GR_TRY(gr_vec_append(S->ctx, &S->base, base, 6));
    }
    return GR_OK;
}

int lay_multi_cells(lay_state *S)
{
    int32_t e, nmax = 1;
    size_t at = 0;
    uint8_t *flip;
    int rc = GR_OK;
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e] && S->efan_n[e] > nmax)
            nmax = S->efan_n[e];
    flip = (uint8_t *)gr_alloc(S->ctx, (size_t)nmax, 1);
    if (!flip)
        return GR_ENOMEM;
    for (e = 0; !rc && e < S->ne; e++)
        if (S->sharp[e])
            rc = lay_wedge(S, e, flip);
    gr_free(S->ctx, flip);
    GR_TRY(rc);
    while (at < S->caps.n) {
        const int32_t *rec = (const int32_t *)S->caps.data + at;
        GR_TRY(lay_cap_cells(S, rec));
        at += 3 + (size_t)rec[2];
    }
    return GR_OK;
}
