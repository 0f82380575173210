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
 * prisms lying along the edge: the layers are thin against the edge, and
 * any tetrahedron or pyramid there with nodes at both ends is a sliver of
 * about the layer height over the edge length (the demo's half model had
 * them down to 0.01 degrees).  Layer 1 of strip j is the prism
 * (a, A_j, A_j+1 | b, B_j, B_j+1), each layer above two prisms whose
 * triangles are the halves of the strip's cross-section quads; the top
 * quads A_j B_j B_j+1 A_j+1 are the bases of pyramids whose common apex
 * (the edge's tent) stands above the layers, where the cells can be fat,
 * and the tetrahedral front starts from the tent's triangles.  Where three
 * or more ridges meet (a corner) the fans around the node bound a
 * spherical polygon of directions, closed by a cap around a centre column:
 * tetrahedra (all of them near the node, not slivers).  Where a ridge ends
 * at a smooth node (one ridge edge there) the last wedge tapers to that
 * node.  Split up one column there, every cell holding two of its layer
 * nodes is a sliver of the layer step over the wall edge (the demo's half
 * model: 0.09 degrees at edges 60 to 145 first heights long; at a concave
 * junction that one column is also nearly tangent to every face round it).
 * graft mesh closes the stacks there onto the wall node instead
 * (lay_closed_end; gr_layers_make splits them): the taper is cones from
 * the fan's cross-section to the node, the faces round it pyramids with
 * their apex at it. */
#include "vol/layers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"

#define LAY_FAN_STEP 90.0  /* degrees, largest angle between fan directions: wider
                              steps make the top of the fans less needle-like
                              for the tetrahedra (closed NACA wing, convex_angle
                              60: 35 -> 90 raised their smallest dihedral from
                              1.5 to 4.0 degrees) */
#define LAY_PI 3.14159265358979323846
#define LAY_FOAM_MARGIN 0.1 /* OpenFOAM's orientation test passed when a quad's
                              first point lies this fraction of the quad's mean
                              distance from the cell's vertex mean out (margin
                              against the rounding of written coordinates: the
                              demo's half model at 1e-6 of the cosine had two
                              prisms that gmshToFoam still turned) */
#define LAY_NUDGE_VOL 0.7 /* of its volume a cell keeps at least when a node
                             moves for the test (0.85: 4 of the demo's prisms
                             left failing, 0.7: none) */
#define LAY_RIDGE_GO_ON 100.0 /* degrees: a ridge ending at a node goes on along
                                  convex edges sharper than this */
#define LAY_GROOVE_MIN 10.0 /* degrees: a groove's tetrahedra at least this far
                                from flat, or the groove is left to the front */
#define LAY_CONE_RATIO 0.1 /* a corner whose layers' total height is below this
                              many of its ridge edges' mean length gets a cone
                              (lay_cap_cells); the closed NACA wing's tips got
                              stuck at 0.027 (leading edge) and 0.053 (trailing
                              edge); at 1.07 (the chine's corners) a cone's
                              tetrahedra fell to 6.4 degrees */
#define LAY_TENT_H 0.15    /* a tent's apex height over its fan's top, in ridge
                              edge lengths (lowered where it is in the way):
                              taller tents make better pyramids but worse
                              front tetrahedra (0.12 / 0.18 / 0.25: the
                              pyramids' smallest dihedral 10.2 / 10.8 / 11.3
                              degrees on the demo's half model, the front's
                              5.7 / 5.2 / 4.7) */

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

/* ns[v]: the sharp edges at node v. */
static void lay_sharp_degree(const lay_state *S, int32_t *ns)
{
    int32_t e;
    memset(ns, 0, (size_t)S->nn * sizeof(int32_t));
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e]) {
            ns[S->edge[2 * e]]++;
            ns[S->edge[2 * e + 1]]++;
        }
}

/* Sharp ridges: convex edges sharper than convex_angle; then, from every
 * node where such a ridge ends on a closed fan, the ridge goes on along
 * convex edges sharper than LAY_RIDGE_GO_ON (a trailing edge into the
 * 90-degree edges round a flat tip): a ridge end keeps one column there,
 * and the cells where the fan collapses to it are slivers of the layer
 * height over the edge length, while a ridge met by others ends in a
 * corner's cap. */
static int lay_sharp_edges(lay_state *S)
{
    int32_t e, *ns;
    double *turn = (double *)gr_alloc(S->ctx, (size_t)S->ne + 1, sizeof(double));
    int changed = 1;
    ns = (int32_t *)gr_alloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    if (!turn || !ns) {
        gr_free(S->ctx, turn);
        gr_free(S->ctx, ns);
        return GR_ENOMEM;
    }
    for (e = 0; e < S->ne; e++) {
        double ang = lay_edge_turn(S, e);
        turn[e] = -1;
        S->efan_off[2 * e] = S->efan_off[2 * e + 1] = -1;
        if (S->pin && (S->pin[S->edge[2 * e]] >= 0 || S->pin[S->edge[2 * e + 1]] >= 0))
            continue; /* a prescribed column keeps its one direction */
        turn[e] = ang;
        if (ang >= 0 && 180 - ang < S->convex_angle)
            lay_set_sharp(S, e, ang);
    }
    while (changed && S->convex_angle > 1e-6 && S->convex_angle < LAY_RIDGE_GO_ON) {
        changed = 0;
        lay_sharp_degree(S, ns);
        for (e = 0; e < S->ne; e++) {
            int32_t a = S->edge[2 * e], b = S->edge[2 * e + 1];
            if (S->sharp[e] || !(turn[e] >= 0 && 180 - turn[e] < LAY_RIDGE_GO_ON) ||
                !((ns[a] == 1 && S->fan_kind[a] == 1) || (ns[b] == 1 && S->fan_kind[b] == 1)))
                continue;
            lay_set_sharp(S, e, turn[e]);
            changed = 1;
        }
    }
    gr_free(S->ctx, turn);
    gr_free(S->ctx, ns);
    return GR_OK;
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
    int32_t v;
    lay_sharp_degree(S, ns);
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
        lay_sharp_degree(S, ns);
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

/* The fan list of sharp edge e at its end v, or NULL (a ridge end). */
static const int32_t *lay_fan_at(const lay_state *S, int32_t e, int32_t v)
{
    int32_t off = S->efan_off[2 * e + (S->edge[2 * e] == v ? 0 : 1)];
    return off < 0 ? NULL : (const int32_t *)S->efan.data + off;
}

/* Strip j of sharp edge e is split in each cross-section by the diagonal
 * from its lower column at layer k to the other at layer k + 1; the lower
 * is column j + lay_strip_lo (0 or 1) of the edge's fan lists.  Along a
 * ridge chain the two edges at a node share its fan, maybe listed in
 * reverse: e_ori makes both see the same lower columns there. */
static int lay_strip_lo(const lay_state *S, int32_t e)
{
    return S->e_ori[e];
}

static int lay_orient_chains(lay_state *S)
{
    int32_t *nse = (int32_t *)gr_alloc(S->ctx, 2 * (size_t)S->nn + 2, sizeof(int32_t));
    int32_t *stack = (int32_t *)gr_alloc(S->ctx, (size_t)S->ne + 1, sizeof(int32_t));
    int32_t e, v, top;
    S->e_ori = (int8_t *)gr_alloc(S->ctx, (size_t)S->ne + 1, 1);
    if (!nse || !stack || !S->e_ori) {
        gr_free(S->ctx, nse);
        gr_free(S->ctx, stack);
        return GR_ENOMEM;
    }
    for (v = 0; v < 2 * S->nn; v++)
        nse[v] = -1;
    for (e = 0; e < S->ne; e++) {
        int q;
        S->e_ori[e] = -1;
        for (q = 0; S->sharp[e] && q < 2; q++) {
            v = S->edge[2 * e + q];
            if (nse[2 * v] < 0)
                nse[2 * v] = e;
            else
                nse[2 * v + 1] = e;
        }
    }
    for (e = 0; e < S->ne; e++) {
        if (!S->sharp[e] || S->e_ori[e] >= 0)
            continue;
        S->e_ori[e] = 0;
        stack[0] = e;
        top = 1;
        while (top > 0) {
            int32_t f = stack[--top];
            int q;
            for (q = 0; q < 2; q++) {
                int32_t g, u = S->edge[2 * f + q];
                const int32_t *Lf, *Lg;
                if (nse[2 * u + 1] < 0)
                    continue;
                g = nse[2 * u] == f ? nse[2 * u + 1] : nse[2 * u];
                Lf = lay_fan_at(S, f, u);
                Lg = lay_fan_at(S, g, u);
                /* only a shared fan (a ridge node, not a corner nor a border) */
                if (!Lf || !Lg || S->fan_kind[u] != 1 || S->efan_n[f] != S->efan_n[g] ||
                    !(Lf[0] == Lg[0] || Lf[0] == Lg[S->efan_n[g]]) ||
                    !(Lf[S->efan_n[f]] == Lg[0] || Lf[S->efan_n[f]] == Lg[S->efan_n[g]]) ||
                    S->e_ori[g] >= 0)
                    continue;
                S->e_ori[g] = (int8_t)(S->e_ori[f] ^ (Lf[0] != Lg[0]));
                stack[top++] = g;
            }
        }
    }
    gr_free(S->ctx, nse);
    gr_free(S->ctx, stack);
    return GR_OK;
}

/* The mean length of the sharp edges at node v. */
static double lay_ridge_len(const lay_state *S, int32_t v)
{
    double len = 0;
    int32_t e, n = 0;
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e] && (S->edge[2 * e] == v || S->edge[2 * e + 1] == v)) {
            const double *a = S->x + 3 * S->edge[2 * e], *b = S->x + 3 * S->edge[2 * e + 1];
            len += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                        (a[2] - b[2]) * (a[2] - b[2]));
            n++;
        }
    return n > 0 ? len / n : 0;
}

/* 1 when the corner of cap record rec gets a cone: its layers are thin
 * for its ridge edges (lay_cap_cells). */
static int lay_has_cone(const lay_state *S, const int32_t *rec)
{
    return S->total < LAY_CONE_RATIO * lay_ridge_len(S, rec[0]);
}

/* A tent over every ridge edge with fans at both ends, then a cone over
 * every corner's cap where the layers are thin (tent_edge -1 - the cap
 * record's offset). */
static int lay_tents(lay_state *S)
{
    int32_t e, t = 0;
    size_t at;
    for (e = 0; e < S->ne; e++)
        S->ntent += S->sharp[e] && S->efan_off[2 * e] >= 0 && S->efan_off[2 * e + 1] >= 0;
    for (at = 0; at < S->caps.n; at += 3 + (size_t)GR_VEC_AT(&S->caps, int32_t, at + 2))
        S->ntent += lay_has_cone(S, (const int32_t *)S->caps.data + at);
    S->tent_edge = (int32_t *)gr_alloc(S->ctx, (size_t)S->ntent + 1, sizeof(int32_t));
    S->tent_h = (double *)gr_alloc(S->ctx, (size_t)S->ntent + 1, sizeof(double));
    if (!S->tent_edge || !S->tent_h)
        return GR_ENOMEM;
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e] && S->efan_off[2 * e] >= 0 && S->efan_off[2 * e + 1] >= 0) {
            S->tent_edge[t] = e;
            S->tent_h[t++] = LAY_TENT_H;
        }
    for (at = 0; at < S->caps.n; at += 3 + (size_t)GR_VEC_AT(&S->caps, int32_t, at + 2))
        if (lay_has_cone(S, (const int32_t *)S->caps.data + at)) {
            S->tent_edge[t] = -1 - (int32_t)at; /* a corner's cone over its cap */
            S->tent_h[t++] = LAY_TENT_H;
        }
    return GR_OK;
}

/* An apex p over the fan-top centre c stays on c's side of the symmetry
 * plane, at least half as far from it. */
static void lay_apex_keep_side(const lay_state *S, const double c[3], double p[3])
{
    if (S->sym_axis >= 0) {
        double sc = c[S->sym_axis] - S->sym_value, sp = p[S->sym_axis] - S->sym_value;
        if (sc * sp <= 0 || fabs(sp) < 0.5 * fabs(sc))
            p[S->sym_axis] = S->sym_value + 0.5 * sc;
    }
}

/* A corner's cone apex: above the middle of its cap's top along the
 * centre column, tent_h times the mean length of the corner's ridge edges
 * above the highest top node of the cap. */
static void lay_place_cone(lay_state *S, int32_t t)
{
    const int32_t *rec = (const int32_t *)S->caps.data + (-1 - S->tent_edge[t]);
    int32_t m = rec[2], i;
    const double *d = S->col_dir + 3 * rec[1];
    double c[3] = {0, 0, 0}, up = 0, *p;
    int q;
    for (i = 0; i <= m; i++) {
        const double *y = S->xyz + 3 * (size_t)lay_node(S, i < m ? rec[3 + i] : rec[1], S->L);
        for (q = 0; q < 3; q++)
            c[q] += y[q] / (m + 1);
    }
    for (i = 0; i <= m; i++) {
        const double *y = S->xyz + 3 * (size_t)lay_node(S, i < m ? rec[3 + i] : rec[1], S->L);
        up = fmax(up, (y[0] - c[0]) * d[0] + (y[1] - c[1]) * d[1] + (y[2] - c[2]) * d[2]);
    }
    up += S->tent_h[t] * lay_ridge_len(S, rec[0]);
    p = S->xyz + 3 * (size_t)lay_apex(S, t);
    for (q = 0; q < 3; q++)
        p[q] = c[q] + up * d[q];
    lay_apex_keep_side(S, c, p);
}

/* Each apex above the middle of its fan's top, along the fan's mean
 * direction, tent_h edge lengths above the highest top node; on the side
 * of the symmetry plane its fan is on. */
void lay_place_tents(lay_state *S)
{
    int32_t t, j;
    int q;
    for (t = 0; t < S->ntent; t++) {
        int32_t e = S->tent_edge[t], n;
        if (e < 0) {
            lay_place_cone(S, t);
            continue;
        }
        n = S->efan_n[e];
        const int32_t *A = lay_fan_at(S, e, S->edge[2 * e]), *B = lay_fan_at(S, e, S->edge[2 * e + 1]);
        const double *a = S->x + 3 * S->edge[2 * e], *b = S->x + 3 * S->edge[2 * e + 1];
        double c[3] = {0, 0, 0}, d[3] = {0, 0, 0}, up = 0, len = 0, *p;
        for (j = 0; j <= n; j++)
            for (q = 0; q < 3; q++) {
                c[q] += (S->xyz[3 * (size_t)lay_node(S, A[j], S->L) + q] +
                         S->xyz[3 * (size_t)lay_node(S, B[j], S->L) + q]) / (2.0 * (n + 1));
                d[q] += S->col_dir[3 * A[j] + q] + S->col_dir[3 * B[j] + q];
            }
        lay_vec3_unit(d);
        for (j = 0; j <= n; j++) {
            const double *y = S->xyz + 3 * (size_t)lay_node(S, A[j], S->L);
            const double *z = S->xyz + 3 * (size_t)lay_node(S, B[j], S->L);
            up = fmax(up, (y[0] - c[0]) * d[0] + (y[1] - c[1]) * d[1] + (y[2] - c[2]) * d[2]);
            up = fmax(up, (z[0] - c[0]) * d[0] + (z[1] - c[1]) * d[1] + (z[2] - c[2]) * d[2]);
        }
        for (q = 0; q < 3; q++)
            len += (a[q] - b[q]) * (a[q] - b[q]);
        up += S->tent_h[t] * sqrt(len);
        p = S->xyz + 3 * (size_t)lay_apex(S, t);
        for (q = 0; q < 3; q++)
            p[q] = c[q] + up * d[q];
        lay_apex_keep_side(S, c, p);
    }
}

static int lay_push4(lay_state *S, int kind, int32_t p0, int32_t p1, int32_t p2, int32_t p3,
                     int32_t p4);

/* 1 when the tetrahedra (A_j, A_j+1, P1, P2) over the strips of node v's
 * fan (edge e's list), between tents P1 and P2, are all positive with
 * dihedral angles in [LAY_GROOVE_MIN, 180 - LAY_GROOVE_MIN] (at the
 * final positions). */
static int lay_groove_ok(const lay_state *S, int32_t v, int32_t e, int32_t p1, int32_t p2)
{
    const int32_t *A = lay_fan_at(S, e, v);
    int32_t j, c[4];
    for (j = 0; j < S->efan_n[e]; j++) {
        gr_elem_meas m;
        c[0] = lay_node(S, A[j], S->L);
        c[1] = lay_node(S, A[j + 1], S->L);
        c[2] = p1;
        c[3] = p2;
        if (gr_elem_volume(GR_TET, S->xyz, c) < 0) {
            c[0] = c[1];
            c[1] = lay_node(S, A[j], S->L);
        }
        gr_elem_measure_all(GR_TET, S->xyz, c, &m);
        if (!gr_elem_positive(GR_TET, S->xyz, c) || !(m.dih_min >= LAY_GROOVE_MIN) ||
            !(m.dih_max <= 180 - LAY_GROOVE_MIN))
            return 0;
    }
    return 1;
}

/* Along a ridge chain consecutive tents leave a V-shaped groove over each
 * ridge node, walled by their end triangles (A_j, A_j+1, P), needles one
 * fan step wide and half an edge long: it is filled with one tetrahedron
 * per strip, so the front starts from the roof (A_0, P1, P2), (A_n, P1, P2)
 * instead.  After the heights: the cells are then where they stay. */
int lay_grooves(lay_state *S, int32_t *nadd)
{
    int32_t *slot = (int32_t *)gr_alloc(S->ctx, 2 * (size_t)S->nn + 2, sizeof(int32_t));
    int32_t t, v, j;
    int q, rc = GR_OK;
    *nadd = 0;
    if (!slot)
        return GR_ENOMEM;
    for (v = 0; v < 2 * S->nn; v++)
        slot[v] = -1;
    for (t = 0; t < S->ntent; t++)
        for (q = 0; q < 2 && S->tent_edge[t] >= 0; q++) {
            v = S->edge[2 * S->tent_edge[t] + q];
            if (slot[2 * v] < 0)
                slot[2 * v] = t;
            else if (slot[2 * v + 1] < 0)
                slot[2 * v + 1] = t;
            else
                slot[2 * v] = -2; /* a corner: left to the front */
        }
    for (v = 0; !rc && v < S->nn; v++) {
        int32_t t1 = slot[2 * v], t2 = slot[2 * v + 1], e1, e2, n;
        const int32_t *A, *B;
        if (t1 < 0 || t2 < 0 || S->fan_kind[v] != 1)
            continue;
        e1 = S->tent_edge[t1];
        e2 = S->tent_edge[t2];
        A = lay_fan_at(S, e1, v);
        B = lay_fan_at(S, e2, v);
        n = S->efan_n[e1];
        /* one fan shared by both edges (listed either way) */
        if (S->efan_n[e2] != n || !((A[0] == B[0] && A[n] == B[n]) || (A[0] == B[n] && A[n] == B[0])))
            continue;
        if (!lay_groove_ok(S, v, e1, lay_apex(S, t1), lay_apex(S, t2)))
            continue;
        for (j = 0; !rc && j < n; j++)
            rc = lay_push4(S, GR_TET, lay_node(S, A[j], S->L), lay_node(S, A[j + 1], S->L),
                           lay_apex(S, t1), lay_apex(S, t2), -1);
        (*nadd)++;
    }
    gr_free(S->ctx, slot);
    return rc;
}

/* The ridge tangent at every node on one or two sharp edges: the mean of
 * the two edges' directions (or the one edge's); 0 at corners.  Its fourth
 * component: 1 where the fans turn about it (lay_update_fans), 2 at nodes
 * next to a ridge end, whose fans turn about it too unless the layers then
 * fold there (S->plain_end_fans: the taper's cells on a blunt wing tip). */
static int lay_ridge_tangents(lay_state *S)
{
    int32_t e, v, *ns;
    S->ridge_t = (double *)gr_calloc(S->ctx, 4 * (size_t)S->nn + 4, sizeof(double));
    ns = (int32_t *)gr_calloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    if (!S->ridge_t || !ns) {
        gr_free(S->ctx, ns);
        return GR_ENOMEM;
    }
    for (e = 0; e < S->ne; e++) {
        const double *xa = S->x + 3 * S->edge[2 * e], *xb = S->x + 3 * S->edge[2 * e + 1];
        double u[3];
        int q, k;
        if (!S->sharp[e])
            continue;
        for (k = 0; k < 3; k++)
            u[k] = xb[k] - xa[k];
        lay_vec3_unit(u);
        for (q = 0; q < 2; q++) {
            double *t = S->ridge_t + 4 * S->edge[2 * e + q], sg = 1;
            /* the second edge at a node goes on in the first's sense: out
             * of the node if the first came in (t[3] -1: the first edge's
             * u runs into the node, +1: out of it).  Not by the sign of
             * u . t: where the ridge turns by more than 90 degrees (a wing
             * tip's trailing edge into its upper edge, wbn at convex_angle
             * 90) that gave the sum of one edge and the other reversed,
             * across the ridge, and the fan there, turned about it, made
             * the trailing edge's prisms inverted at any height. */
            if (ns[S->edge[2 * e + q]] == 0)
                t[3] = q == 0 ? 1 : -1;
            else
                sg = -t[3] * (q == 0 ? 1 : -1);
            for (k = 0; k < 3; k++)
                t[k] += sg * u[k];
            ns[S->edge[2 * e + q]]++;
        }
    }
    for (v = 0; v < S->nn; v++) {
        double *t = S->ridge_t + 4 * v;
        if (ns[v] == 1 || ns[v] == 2) {
            lay_vec3_unit(t);
            t[3] = 1;
        } else {
            t[0] = t[1] = t[2] = t[3] = 0;
        }
    }
    for (e = 0; e < S->ne; e++)
        if (S->sharp[e] && (S->ridge_end[S->edge[2 * e]] || S->ridge_end[S->edge[2 * e + 1]])) {
            S->ridge_t[4 * S->edge[2 * e] + 3] = 2;
            S->ridge_t[4 * S->edge[2 * e + 1] + 3] = 2;
        }
    gr_free(S->ctx, ns);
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
    rc = lay_sharp_edges(S);
    if (!rc)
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
    if (!rc)
        rc = lay_orient_chains(S);
    if (!rc)
        rc = lay_tents(S);
    if (!rc)
        rc = lay_ridge_tangents(S);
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

/* The last edge a-b of a ridge that ends at b (one column B there): the
 * wedge tapers to B's column, or to b itself when the stacks close there
 * (lay_closed_end: the tetrahedra (a, b, A_j, A_j+1) and the cross-section
 * triangles at a coned to b, no cell with two of B's nodes).
 * Layer 1: the tetrahedra (a,b,A_j,A_j+1) and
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
static int lay_taper(lay_state *S, int32_t e, int32_t a, int32_t b, const int32_t *A,
                     int32_t n, int32_t B)
{
    int32_t j, k, b1 = lay_node(S, B, 1);
    int o = lay_strip_lo(S, e), shut = lay_closed_end(S, b);
    for (j = 0; j < n; j++) {
        int32_t aj = lay_node(S, A[j], 1), aj1 = lay_node(S, A[j + 1], 1);
        int32_t base[6] = {-1, -1, -1, -1, -1, -1};
        GR_TRY(lay_push4(S, GR_TET, a, b, aj, aj1, -1));
        if (!shut)
            GR_TRY(lay_push4(S, GR_TET, b, b1, aj, aj1, -1));
        for (k = 1; k < S->L; k++) {
            int32_t p0 = lay_node(S, A[j + o], k), p1 = lay_node(S, A[j + 1 - o], k);
            int32_t P0 = lay_node(S, A[j + o], k + 1), P1 = lay_node(S, A[j + 1 - o], k + 1);
            int32_t q = shut ? b : lay_node(S, B, k), Q = lay_node(S, B, k + 1);
            /* the cone over the quad p0 p1 P1 P0 at a (apex q), split along
             * p0-P1 as the wedge's prisms beside it split that quad */
            GR_TRY(lay_push4(S, GR_TET, p0, p1, P1, q, -1));
            GR_TRY(lay_push4(S, GR_TET, p0, P1, P0, q, -1));
            if (!shut)
                GR_TRY(lay_push4(S, GR_TET, P0, P1, Q, q, -1));
        }
        base[0] = A[j];
        base[1] = A[j + 1];
        base[2] = shut ? -1 : B;
        GR_TRY(gr_vec_append(S->ctx, &S->base, base, 6));
    }
    return GR_OK;
}

/* The two sideways prisms of strip j of edge e (fan lists A at a, B at b)
 * between layers k and k + 1 (k >= 1): the cross-section quads split by
 * the strip's diagonal (lay_strip_lo), the triangles run from a to b. */
static int lay_strip_layer(lay_state *S, int32_t e, const int32_t *A, const int32_t *B,
                           int32_t j, int32_t k)
{
    int o = lay_strip_lo(S, e);
    int32_t xa = A[j + o], ya = A[j + 1 - o], xb = B[j + o], yb = B[j + 1 - o], c[6];
    c[0] = lay_node(S, xa, k);
    c[1] = lay_node(S, ya, k);
    c[2] = lay_node(S, ya, k + 1);
    c[3] = lay_node(S, xb, k);
    c[4] = lay_node(S, yb, k);
    c[5] = lay_node(S, yb, k + 1);
    GR_TRY(lay_orient_push(S, GR_PRI, c));
    c[0] = lay_node(S, xa, k);
    c[1] = lay_node(S, ya, k + 1);
    c[2] = lay_node(S, xa, k + 1);
    c[3] = lay_node(S, xb, k);
    c[4] = lay_node(S, yb, k + 1);
    c[5] = lay_node(S, xb, k + 1);
    return lay_orient_push(S, GR_PRI, c);
}

/* The wedge over ridge edge a-b, fan columns A_0..A_n at a and B_0..B_n at
 * b: every cell is a prism lying along the edge (the layers are thin
 * against the edge: a tetrahedron or pyramid spanning it with nodes of
 * both ends is a sliver of about the layer height over the edge length).
 * Strip j: layer 1 is the prism (a, A_j, A_j+1 | b, B_j, B_j+1), each
 * layer above two prisms (lay_strip_layer); the top quad A_j B_j B_j+1
 * A_j+1 is the base of a pyramid whose apex is the edge's tent, high enough
 * above the layers for well-shaped pyramids and front tetrahedra. */
static int lay_wedge(lay_state *S, int32_t e, int32_t *tent)
{
    const int32_t *A, *B;
    int32_t n = S->efan_n[e], j, k, a = S->edge[2 * e], b = S->edge[2 * e + 1], apex;
    if (S->efan_off[2 * e] < 0)
        return lay_taper(S, e, b, a, lay_fan_at(S, e, b), n,
                         lay_face_col(S, S->edge_face[2 * e], a));
    if (S->efan_off[2 * e + 1] < 0)
        return lay_taper(S, e, a, b, lay_fan_at(S, e, a), n,
                         lay_face_col(S, S->edge_face[2 * e], b));
    A = lay_fan_at(S, e, a);
    B = lay_fan_at(S, e, b);
    apex = lay_apex(S, (*tent)++);
    for (j = 0; j < n; j++) {
        int32_t base[6] = {-1, -1, -1, -1, -1, -1}, c[6];
        GR_TRY(lay_stack_start(S));
        c[0] = a;
        c[1] = lay_node(S, A[j], 1);
        c[2] = lay_node(S, A[j + 1], 1);
        c[3] = b;
        c[4] = lay_node(S, B[j], 1);
        c[5] = lay_node(S, B[j + 1], 1);
        GR_TRY(lay_orient_push(S, GR_PRI, c));
        for (k = 1; k < S->L; k++)
            GR_TRY(lay_strip_layer(S, e, A, B, j, k));
        /* pyramid: base A_j A_j+1 B_j+1 B_j, as UGRID (q0, q1, apex, q3, q2) */
        GR_TRY(lay_push4(S, GR_PYR, lay_node(S, A[j], S->L), lay_node(S, A[j + 1], S->L), apex,
                         lay_node(S, B[j], S->L), lay_node(S, B[j + 1], S->L)));
        base[0] = A[j];
        base[1] = A[j + 1];
        base[2] = B[j];
        base[3] = B[j + 1];
        GR_TRY(gr_vec_append(S->ctx, &S->base, base, 6));
    }
    return GR_OK;
}

/* lo[i]: the lower column (lay_strip_lo) of the strip between cap polygon
 * columns i and i + 1, walking the fans as lay_cap does. */
static void lay_cap_lo(const lay_state *S, const int32_t *rec, int32_t *E, int32_t *lo)
{
    int32_t v = rec[0], n = lay_fan_edges(S, v, E), j0 = 0, q, m = 0;
    while (!(E[j0] >= 0 && S->sharp[E[j0]]))
        j0++;
    for (q = 1; q <= n; q++) {
        int32_t p = (j0 + q) % n, e = E[p], f, j, ne;
        const int32_t *L;
        int rev;
        if (e < 0 || !S->sharp[e])
            continue;
        f = S->vf[S->vf_start[v] + p];
        L = lay_fan_at(S, e, v);
        ne = S->efan_n[e];
        rev = L[0] != lay_face_col(S, f, v);
        for (j = 0; j < ne && m < rec[2]; j++) {
            int32_t s = rev ? ne - 1 - j : j;
            lo[m++] = L[s + lay_strip_lo(S, e)];
        }
    }
}

/* The cap's layers (tetrahedra round the centre column) and its cone: a
 * tetrahedron from each top triangle to the apex.  Without the cone the
 * front starts from the cap's top, triangles about the layer height across,
 * ringed by the tents' end triangles, needles of that width and half an
 * edge long: it got stuck there and refined without end whenever the layers
 * were thin for the surface (the closed NACA wing's tip corners under a
 * total height below 0.025 edge lengths).  The cone's sides are needles
 * too, but each pairs with a tent's end over one short edge, as the grooves
 * along a ridge do. */
static int lay_cap_cells(lay_state *S, const int32_t *rec, int32_t *E, int32_t *lo,
                         int32_t apex)
{
    int32_t v = rec[0], cc = rec[1], m = rec[2], i, k;
    const int32_t *P = rec + 3;
    lay_cap_lo(S, rec, E, lo);
    for (i = 0; i < m; i++) {
        int32_t p = P[i], q = P[(i + 1) % m], c[6], base[6] = {-1, -1, -1, -1, -1, -1};
        c[0] = v;
        c[1] = lay_node(S, p, 1);
        c[2] = lay_node(S, q, 1);
        c[3] = lay_node(S, cc, 1);
        GR_TRY(lay_orient_push(S, GR_TET, c));
        GR_TRY(lay_stack_start(S));
        for (k = 1; k < S->L; k++) {
            /* the prism (p q cc) split into tetrahedra: its quad at cc's
             * sides along cc's lower node, its quad p-q as the wedge's
             * prisms split it (lower column lo[i]) */
            int32_t p0 = lay_node(S, p, k), q0 = lay_node(S, q, k), c0 = lay_node(S, cc, k);
            int32_t p1 = lay_node(S, p, k + 1), q1 = lay_node(S, q, k + 1);
            GR_TRY(lay_push4(S, GR_TET, c0, p1, q1, lay_node(S, cc, k + 1), -1));
            if (lo[i] == p) {
                GR_TRY(lay_push4(S, GR_TET, c0, p0, q0, q1, -1));
                GR_TRY(lay_push4(S, GR_TET, c0, p0, q1, p1, -1));
            } else {
                GR_TRY(lay_push4(S, GR_TET, c0, p0, q0, p1, -1));
                GR_TRY(lay_push4(S, GR_TET, c0, q0, q1, p1, -1));
            }
        }
        if (apex >= 0)
            GR_TRY(lay_push4(S, GR_TET, lay_node(S, p, S->L), lay_node(S, q, S->L),
                             lay_node(S, cc, S->L), apex, -1));
        base[0] = p;
        base[1] = q;
        base[2] = cc;
        GR_TRY(gr_vec_append(S->ctx, &S->base, base, 6));
    }
    return GR_OK;
}

static double lay_det3(const double *a, const double *b, const double *c)
{
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
}

/* A cell at the wall whose corners there have signs no height changes:
 * the corner of a fan strip's first prism at edge end a is
 * det(step A_j, step A_j+1, b - a), at b the same with B's steps, so where
 * the two ends' fan columns turn about the edge in opposite senses the
 * prism is inverted at any height (and in either labelling); a corner cap's
 * first tetrahedra (v, P_i, P_i+1, centre) fold over each other at any
 * height where their signs differ.  The height repairs only lower and
 * unbend the steps (the directions here are the unbent ones), so such a
 * build is refused at once, naming the cell, instead of after every
 * repair.  Signs within LAY_TWIST_EPS of zero (relative) are not
 * trusted. */
#define LAY_TWIST_EPS 1e-6
static int lay_twisted(lay_state *S)
{
    int32_t e, j;
    size_t at;
    for (e = 0; e < S->ne; e++) {
        const int32_t *A, *B;
        const double *xa, *xb;
        double ev[3], le;
        int k;
        if (!S->sharp[e] || S->efan_off[2 * e] < 0 || S->efan_off[2 * e + 1] < 0)
            continue;
        A = lay_fan_at(S, e, S->edge[2 * e]);
        B = lay_fan_at(S, e, S->edge[2 * e + 1]);
        xa = S->x + 3 * S->edge[2 * e];
        xb = S->x + 3 * S->edge[2 * e + 1];
        for (k = 0; k < 3; k++)
            ev[k] = xb[k] - xa[k];
        le = sqrt(ev[0] * ev[0] + ev[1] * ev[1] + ev[2] * ev[2]);
        for (j = 0; j < S->efan_n[e]; j++) {
            double da = lay_det3(S->col_dir + 3 * A[j], S->col_dir + 3 * A[j + 1], ev);
            double db = lay_det3(S->col_dir + 3 * B[j], S->col_dir + 3 * B[j + 1], ev);
            if (fabs(da) > LAY_TWIST_EPS * le && fabs(db) > LAY_TWIST_EPS * le && da * db < 0)
                return gr_error(S->ctx, GR_EFAIL,
                                "layers: the fan across ridge edge %d-%d at (%g,%g,%g) turns the "
                                "other way at its two ends, so its prisms are inverted at any "
                                "height: the marching directions there, not the heights "
                                "(another convex_angle changes which ridges get fans)",
                                (int)S->edge[2 * e], (int)S->edge[2 * e + 1],
                                0.5 * (xa[0] + xb[0]), 0.5 * (xa[1] + xb[1]),
                                0.5 * (xa[2] + xb[2]));
        }
    }
    for (at = 0; at < S->caps.n; at += 3 + (size_t)GR_VEC_AT(&S->caps, int32_t, at + 2)) {
        const int32_t *rec = (const int32_t *)S->caps.data + at;
        const double *cc = S->col_dir + 3 * rec[1];
        int32_t m = rec[2], i, npos = 0, nneg = 0;
        for (i = 0; i < m; i++) {
            double d = lay_det3(S->col_dir + 3 * rec[3 + i], S->col_dir + 3 * rec[3 + (i + 1) % m],
                                cc);
            npos += d > LAY_TWIST_EPS;
            nneg += d < -LAY_TWIST_EPS;
        }
        if (npos > 0 && nneg > 0) {
            const double *p = S->x + 3 * rec[0];
            return gr_error(S->ctx, GR_EFAIL,
                            "layers: the corner cap at wall node %d (%g,%g,%g) folds: its "
                            "marching directions (%d) do not go round its centre one way, at "
                            "any height (another convex_angle changes which ridges get fans)",
                            (int)rec[0], p[0], p[1], p[2], (int)m);
        }
    }
    return GR_OK;
}

int lay_multi_cells(lay_state *S)
{
    int32_t e, v, t = 0, nmax = 1, *E;
    size_t at = 0;
    int rc = lay_twisted(S);
    for (e = 0; !rc && e < S->ne; e++)
        if (S->sharp[e])
            rc = lay_wedge(S, e, &t);
    GR_TRY(rc);
    for (v = 0; v < S->nn; v++)
        if (S->vf_start[v + 1] - S->vf_start[v] > nmax)
            nmax = S->vf_start[v + 1] - S->vf_start[v];
    for (at = 0; at < S->caps.n; at += 3 + (size_t)((const int32_t *)S->caps.data)[at + 2])
        if (((const int32_t *)S->caps.data)[at + 2] > nmax)
            nmax = ((const int32_t *)S->caps.data)[at + 2];
    E = (int32_t *)gr_alloc(S->ctx, 2 * (size_t)nmax, sizeof(int32_t));
    if (!E)
        return GR_ENOMEM;
    at = 0;
    while (!rc && at < S->caps.n) {
        const int32_t *rec = (const int32_t *)S->caps.data + at;
        int32_t apex = -1;
        if (t < S->ntent && S->tent_edge[t] == -1 - (int32_t)at)
            apex = lay_apex(S, t++);
        rc = lay_cap_cells(S, rec, E, E + nmax, apex);
        at += 3 + (size_t)rec[2];
    }
    gr_free(S->ctx, E);
    return rc;
}

/* ---- OpenFOAM's orientation test ---- */

static double lay_dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* gmshToFoam (without -keepOrientation) turns a prism inside out when the
 * first point of one of its faces lies on the inner side of the cell's
 * vertex mean ((p[f0] - cc) . area normal < 0; faces and first points of
 * its prism model: 0 2 1, 3 4 5, 0 3 5 2, 1 2 5 4, 0 1 4 3).  A fan prism
 * lying along a ridge edge is long and thin, and where its cross-sections
 * at the edge's two ends are turned against each other its side quads are
 * warped enough to fail that test in one labelling and pass it in
 * another. */
static int lay_foam_ok(const double *xyz, const int32_t *c)
{
    static const int8_t fc[5][4] = {
        {0, 2, 1, -1}, {3, 4, 5, -1}, {0, 3, 5, 2}, {1, 2, 5, 4}, {0, 1, 4, 3}};
    double cc[3] = {0, 0, 0};
    int i, k, q;
    for (i = 0; i < 6; i++)
        for (k = 0; k < 3; k++)
            cc[k] += xyz[3 * c[i] + k] / 6.0;
    for (i = 5; i-- > 2;) { /* the quads (triangles are flat) */
        const double *p[4];
        double u[3], w[3], n[3], d = 0, dm = 0;
        for (q = 0; q < 4; q++)
            p[q] = xyz + 3 * c[fc[i][q]];
        for (k = 0; k < 3; k++) {
            u[k] = p[2][k] - p[0][k];
            w[k] = p[3][k] - p[1][k];
        }
        n[0] = u[1] * w[2] - u[2] * w[1];
        n[1] = u[2] * w[0] - u[0] * w[2];
        n[2] = u[0] * w[1] - u[1] * w[0];
        for (k = 0; k < 3; k++) {
            d += (p[0][k] - cc[k]) * n[k];
            dm += ((p[0][k] + p[1][k] + p[2][k] + p[3][k]) / 4 - cc[k]) * n[k];
        }
        /* the first point at least LAY_FOAM_MARGIN of the face's mean
         * distance out: a margin against rounding */
        if (!(dm > 0) || !(d >= LAY_FOAM_MARGIN * dm))
            return 0;
    }
    return 1;
}

/* A prism that fails the test takes the first labelling (of the six that
 * keep it positive) that passes; 0 when none does. */
static int lay_foam_label(const double *xyz, int32_t *c)
{
    static const int8_t perm[5][6] = {{1, 2, 0, 4, 5, 3}, {2, 0, 1, 5, 3, 4},
                                      {3, 5, 4, 0, 2, 1}, {5, 4, 3, 2, 1, 0},
                                      {4, 3, 5, 1, 0, 2}};
    int32_t t[6];
    int p, k;
    if (lay_foam_ok(xyz, c))
        return 1;
    for (p = 0; p < 5; p++) {
        for (k = 0; k < 6; k++)
            t[k] = c[perm[p][k]];
        if (lay_foam_ok(xyz, t)) {
            memcpy(c, t, sizeof t);
            return 1;
        }
    }
    return 0;
}

/* Cells by node, for the nodes of the prisms that fail the test: cell
 * codes kind * 2^28 + index (kind 0 tet, 1 pyramid, 2 prism). */
typedef struct lay_foam_at {
    int32_t *slot;  /* ntot: the node's slot, or -1 */
    int32_t *start; /* nslot + 1 */
    int32_t *cell;
    int32_t nmax;   /* cells at one node at most */
} lay_foam_at;

static int lay_foam_scan(lay_state *S, lay_foam_at *A, int fill)
{
    const gr_vec *vs[3];
    int nvs[3] = {4, 5, 6}, q;
    vs[0] = &S->tet;
    vs[1] = &S->pyr;
    vs[2] = &S->pri;
    for (q = 0; q < 3; q++) {
        const int32_t *c = (const int32_t *)vs[q]->data;
        int32_t nc = (int32_t)(vs[q]->n / (size_t)nvs[q]), i;
        for (i = 0; i < nc; i++) {
            int k;
            for (k = 0; k < nvs[q]; k++) {
                int32_t sl = A->slot[c[nvs[q] * i + k]];
                if (sl < 0)
                    continue;
                if (fill)
                    A->cell[A->start[sl]++] = (q << 28) | i;
                else
                    A->start[sl + 1]++;
            }
        }
    }
    return GR_OK;
}

static int lay_foam_at_build(lay_state *S, const int32_t *bad, int32_t nbad, lay_foam_at *A)
{
    int32_t i, ns = 0;
    memset(A, 0, sizeof *A);
    A->slot = (int32_t *)gr_alloc(S->ctx, (size_t)S->ntot + 1, sizeof(int32_t));
    if (!A->slot)
        return GR_ENOMEM;
    for (i = 0; i < S->ntot; i++)
        A->slot[i] = -1;
    for (i = 0; i < nbad; i++) {
        const int32_t *c = (const int32_t *)S->pri.data + 6 * (size_t)bad[i];
        int k;
        for (k = 0; k < 6; k++)
            if (A->slot[c[k]] < 0)
                A->slot[c[k]] = ns++;
    }
    A->start = (int32_t *)gr_calloc(S->ctx, (size_t)ns + 2, sizeof(int32_t));
    if (!A->start)
        return GR_ENOMEM;
    lay_foam_scan(S, A, 0);
    for (i = 0; i < ns; i++) {
        if (A->start[i + 1] > A->nmax)
            A->nmax = A->start[i + 1];
        A->start[i + 1] += A->start[i];
    }
    A->cell = (int32_t *)gr_alloc(S->ctx, (size_t)A->start[ns] + 1, sizeof(int32_t));
    if (!A->cell)
        return GR_ENOMEM;
    lay_foam_scan(S, A, 1); /* start[i] moves to start[i + 1] */
    for (i = ns; i > 0; i--)
        A->start[i] = A->start[i - 1];
    A->start[0] = 0;
    return GR_OK;
}

static void lay_foam_at_free(lay_state *S, lay_foam_at *A)
{
    gr_free(S->ctx, A->slot);
    gr_free(S->ctx, A->start);
    gr_free(S->ctx, A->cell);
}

static double lay_cell_vol(const lay_state *S, int32_t code)
{
    static const int kind[3] = {GR_TET, GR_PYR, GR_PRI};
    int q = code >> 28, nv = q == 0 ? 4 : q == 1 ? 5 : 6;
    const gr_vec *v = q == 0 ? &S->tet : q == 1 ? &S->pyr : &S->pri;
    return gr_elem_volume(kind[q], S->xyz,
                          (const int32_t *)v->data + (size_t)nv * (size_t)(code & 0xfffffff));
}

/* 1 when every cell of cl keeps LAY_NUDGE_VOL of its volume vol0 and every
 * prism of it passes the test in some labelling (applied). */
static int lay_cells_fine(lay_state *S, const int32_t *cl, const double *vol0, int32_t n)
{
    int32_t i;
    for (i = 0; i < n; i++)
        if (!(lay_cell_vol(S, cl[i]) > LAY_NUDGE_VOL * vol0[i]))
            return 0;
    for (i = 0; i < n; i++)
        if (cl[i] >> 28 == 2 &&
            !lay_foam_label(S->xyz, (int32_t *)S->pri.data + 6 * (size_t)(cl[i] & 0xfffffff)))
            return 0;
    return 1;
}

/* A fan prism no labelling saves: one of its nodes above layer 1 (on a
 * fan column first, then on a side's column: no first height changes)
 * moves by a fraction of its layer step along the ridge, across the ridge
 * and its column or along the column, where every cell at it keeps most
 * of its volume and every prism there passes. */
static int lay_foam_nudge(lay_state *S, const int32_t *c, const lay_foam_at *A, double *vol0)
{
    static const double frac[7] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0};
    int q;
    for (q = 0; q < 12; q++) {
        int32_t v = c[q % 6], col = lay_col_of(S, v), n, k;
        const int32_t *cl = A->cell + A->start[A->slot[v]];
        double x0[3], h = 0, dir[3][3], *x = S->xyz + 3 * (size_t)v;
        const double *r, *u, *xd;
        int f, d, sg, i;
        /* fan columns first, then the sides' columns above layer 1 */
        if (!S->ridge_t || v < S->nn || col < 0 || col >= S->ncol ||
            S->col_free[col] != (q < 6) || lay_pinned(S, col) >= 0)
            continue;
        k = (v - S->nn) % S->L + 1;
        r = S->ridge_t + 4 * S->col_node[col];
        if (k < 2 || lay_dot3(r, r) < 0.5)
            continue;
        n = A->start[A->slot[v] + 1] - A->start[A->slot[v]];
        for (i = 0; i < n; i++)
            vol0[i] = lay_cell_vol(S, cl[i]);
        xd = S->xyz + 3 * (size_t)lay_node(S, col, k - 1);
        for (i = 0; i < 3; i++) {
            x0[i] = x[i];
            h += (x[i] - xd[i]) * (x[i] - xd[i]);
        }
        h = sqrt(h);
        u = S->col_dir + 3 * col;
        for (i = 0; i < 3; i++) {
            dir[0][i] = r[i];
            dir[2][i] = u[i];
        }
        dir[1][0] = r[1] * u[2] - r[2] * u[1];
        dir[1][1] = r[2] * u[0] - r[0] * u[2];
        dir[1][2] = r[0] * u[1] - r[1] * u[0];
        lay_vec3_unit(dir[1]);
        for (f = 0; f < 7; f++)
            for (d = 0; d < 3; d++)
                for (sg = -1; sg <= 1; sg += 2) {
                    for (i = 0; i < 3; i++)
                        x[i] = x0[i] + sg * frac[f] * h * dir[d][i];
                    if (lay_cells_fine(S, cl, vol0, n))
                        return 1;
                }
        for (i = 0; i < 3; i++)
            x[i] = x0[i];
        for (i = 0; i < n; i++) /* the labels for the old place */
            if (cl[i] >> 28 == 2)
                (void)lay_foam_label(S->xyz, (int32_t *)S->pri.data +
                                                 6 * (size_t)(cl[i] & 0xfffffff));
    }
    return 0;
}

/* Every prism takes a labelling that passes OpenFOAM's test, or a nudge of
 * its nodes (lay_foam_nudge) where none does.  *nfixed: prisms relabelled
 * or nudged; *nleft: those still failing. */
int lay_foam_orient(lay_state *S, int32_t *nfixed, int32_t *nleft)
{
    int32_t i, np = (int32_t)(S->pri.n / 6), nbad;
    gr_vec bad;
    lay_foam_at A;
    double *vol0 = NULL;
    int round, rc = GR_OK;
    *nfixed = *nleft = 0;
    gr_vec_init(&bad, sizeof(int32_t));
    for (i = 0; !rc && i < np; i++) {
        int32_t *c = (int32_t *)S->pri.data + 6 * (size_t)i;
        if (lay_foam_ok(S->xyz, c))
            continue;
        if (lay_foam_label(S->xyz, c))
            (*nfixed)++;
        else
            rc = gr_vec_push_i32(S->ctx, &bad, i);
    }
    nbad = (int32_t)bad.n;
    if (rc || nbad == 0) {
        gr_vec_free(S->ctx, &bad);
        return rc;
    }
    rc = lay_foam_at_build(S, (const int32_t *)bad.data, nbad, &A);
    if (!rc) {
        vol0 = (double *)gr_alloc(S->ctx, (size_t)A.nmax + 1, sizeof(double));
        if (!vol0)
            rc = GR_ENOMEM;
    }
    for (round = 0; !rc && round < 3 && nbad > 0; round++) {
        int32_t *b = (int32_t *)bad.data, m = 0;
        for (i = 0; i < nbad; i++) {
            int32_t *c = (int32_t *)S->pri.data + 6 * (size_t)b[i];
            if (lay_foam_label(S->xyz, c) || lay_foam_nudge(S, c, &A, vol0))
                (*nfixed)++;
            else
                b[m++] = b[i];
        }
        nbad = m;
    }
    /* a later nudge may have saved an earlier failure */
    for (i = 0; !rc && i < nbad; i++)
        *nleft += !lay_foam_label(S->xyz, (int32_t *)S->pri.data +
                                              6 * (size_t)((int32_t *)bad.data)[i]);
    lay_foam_at_free(S, &A);
    gr_free(S->ctx, vol0);
    gr_vec_free(S->ctx, &bad);
    return rc;
}
