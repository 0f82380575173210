/* aft_fill.c - gr_tet_fill: boundary checks (closed, consistently oriented
 * inwards, no zero-area face, no self-crossing), the boundary size field,
 * the front loop with its repairs, the output (input nodes first and
 * unchanged, then the new nodes in use) and the improvement and report. */
#include "vol/aft.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"
#include "mesh/mesh.h"
#include "mesh/pairs.h"
#include "vol/tetopt.h"

#define AFT_ROUNDS 40      /* repair rounds before giving up */
#define AFT_STAR_ROUND 0   /* star fill tried from this round on */
#define AFT_STAR_TRIES 3   /* pocket growths in a row before a repair */

static int aft_tri_degenerate(const double *xyz, const int32_t *t)
{
    int axis;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        return 1;
    for (axis = 0; axis < 3; axis++) {
        double p[3][2];
        int k;
        for (k = 0; k < 3; k++) {
            const double *x = xyz + 3 * (size_t)t[k];
            p[k][0] = x[axis == 0 ? 1 : 0];
            p[k][1] = x[axis == 2 ? 1 : 2];
        }
        if (gr_orient2d(p[0], p[1], p[2]) != 0)
            return 0;
    }
    return 1;
}

static int aft_check_faces(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tri,
                           int32_t ntri)
{
    int32_t t;
    for (t = 0; t < ntri; t++) {
        int k, j;
        for (k = 0; k < 3; k++) {
            int32_t v = tri[3 * (size_t)t + k];
            if (v < 0 || v >= nnode)
                return gr_error(ctx, GR_ERANGE, "gr_tet_fill: triangle %d: node %d out of 0..%d",
                                (int)t, (int)v, (int)nnode - 1);
            for (j = 0; j < 3; j++)
                if (!isfinite(xyz[3 * (size_t)v + j]))
                    return gr_error(ctx, GR_EGEOM, "gr_tet_fill: node %d: coordinate not finite",
                                    (int)v);
        }
        if (aft_tri_degenerate(xyz, tri + 3 * (size_t)t))
            return gr_error(ctx, GR_EGEOM, "gr_tet_fill: triangle %d (%d %d %d) has zero area",
                            (int)t, (int)tri[3 * t], (int)tri[3 * t + 1], (int)tri[3 * t + 2]);
    }
    return GR_OK;
}

/* Every edge in exactly two faces, run through in opposite directions. */
static int aft_check_closed(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri)
{
    gr_hash eh;
    gr_vec cnt;
    int32_t t;
    int rc;
    gr_vec_init(&cnt, sizeof(int32_t));
    GR_TRY(gr_hash_init(ctx, &eh, 2, 3 * (size_t)ntri / 2 + 1));
    rc = gr_vec_reserve(ctx, &cnt, 3 * (size_t)ntri / 2 + 1);
    for (t = 0; t < ntri && rc == GR_OK; t++) {
        int k;
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t e[2], old, fwd;
            e[0] = tri[3 * (size_t)t + k];
            e[1] = tri[3 * (size_t)t + (k + 1) % 3];
            fwd = e[0] < e[1];
            rc = gr_hash_put(ctx, &eh, e, (int32_t)cnt.n, &old);
            if (rc != GR_OK)
                break;
            if (old < 0) {
                rc = gr_vec_push_i32(ctx, &cnt, 1 + 2 * fwd); /* count 1, direction */
                continue;
            }
            {
                int32_t *c = &GR_VEC_AT(&cnt, int32_t, old);
                if ((*c & 1) == 0 || (*c >> 1) == fwd) {
                    const double *x = xyz + 3 * (size_t)e[0];
                    rc = gr_error(ctx, GR_EGEOM,
                                  "gr_tet_fill: boundary edge %d-%d at (%g, %g, %g) %s", (int)e[0],
                                  (int)e[1], x[0], x[1], x[2],
                                  (*c & 1) == 0 ? "is in more than two triangles"
                                                : "runs the same way in two triangles");
                }
                *c &= ~1;
            }
        }
    }
    for (t = 0; rc == GR_OK && (size_t)t < cnt.n; t++)
        if (GR_VEC_AT(&cnt, int32_t, t) & 1) {
            size_t s;
            int32_t v = -1, w = -1;
            for (s = 0; s < eh.cap; s++)
                if (eh.vals[s] == t && eh.keys[2 * s] >= 0) {
                    v = eh.keys[2 * s];
                    w = eh.keys[2 * s + 1];
                }
            rc = gr_error(ctx, GR_EGEOM,
                          "gr_tet_fill: the boundary is not closed: edge %d-%d at (%g, %g, %g) "
                          "is in one triangle only",
                          (int)v, (int)w, v >= 0 ? xyz[3 * (size_t)v] : 0.0,
                          v >= 0 ? xyz[3 * (size_t)v + 1] : 0.0,
                          v >= 0 ? xyz[3 * (size_t)v + 2] : 0.0);
        }
    gr_hash_free(ctx, &eh);
    gr_vec_free(ctx, &cnt);
    return rc;
}

/* The boundary's improper triangle pairs, given that triangles
 * 0 .. nchecked - 1 are known not to cross each other (the caller has
 * tested them): only pairs with a triangle from nchecked on are tested,
 * against a tree over those alone.  With nchecked 0 every pair whose
 * boxes meet is, once, from mesh/pairs.c's grid (the pairs and the count
 * of gr_surface_intersections, at a fraction of its octree's cost). */
typedef struct aft_cross {
    const double *xyz;
    const int32_t *tri;
    int32_t nchecked, t, fa, fb;
    int64_t count;
} aft_cross;

static int aft_cross_visit(void *user, int32_t u)
{
    aft_cross *c = (aft_cross *)user;
    u += c->nchecked;
    if (u <= c->t) /* each pair of unchecked triangles once */
        return 0;
    if (gr_tri_pair_crosses(c->xyz, c->tri + 3 * (size_t)c->t, c->tri + 3 * (size_t)u) &&
        c->count++ == 0) {
        c->fa = c->t;
        c->fb = u;
    }
    return 0;
}

static int aft_cross_rest(gr_ctx *ctx, const double *xyz, const int32_t *tri, int32_t ntri,
                          int32_t nchecked, aft_cross *c)
{
    gr_octree *tree;
    memset(c, 0, sizeof *c);
    c->xyz = xyz;
    c->tri = tri;
    c->nchecked = nchecked;
    c->fa = c->fb = -1;
    if (nchecked >= ntri)
        return GR_OK;
    GR_TRY(gr_octree_build_tris(ctx, xyz, tri + 3 * (size_t)nchecked, ntri - nchecked, &tree));
    for (c->t = 0; c->t < ntri; c->t++) {
        const int32_t *v = tri + 3 * (size_t)c->t;
        double lo[3], hi[3];
        int j, k;
        for (j = 0; j < 3; j++) {
            lo[j] = hi[j] = xyz[3 * (size_t)v[0] + j];
            for (k = 1; k < 3; k++) {
                double x = xyz[3 * (size_t)v[k] + j];
                if (x < lo[j]) lo[j] = x;
                if (x > hi[j]) hi[j] = x;
            }
        }
        gr_octree_box_tris(tree, lo, hi, aft_cross_visit, c);
    }
    gr_octree_free(ctx, tree);
    return GR_OK;
}

static int aft_check_crossing(gr_ctx *ctx, const double *xyz, const int32_t *tri,
                              int32_t ntri, int32_t nchecked)
{
    int64_t count;
    int32_t fa, fb;
    if (nchecked > 0) {
        aft_cross c;
        GR_TRY(aft_cross_rest(ctx, xyz, tri, ntri, nchecked, &c));
        count = c.count;
        fa = c.fa;
        fb = c.fb;
    } else {
        gr_xcount x; /* the lowest pair, as gr_surface_intersections' scan by a */
        GR_TRY(gr_tri_crossings(ctx, xyz, tri, ntri, NULL, NULL, &x));
        count = x.n;
        fa = x.a;
        fb = x.b;
    }
    if (count > 0) {
        const double *x = xyz + 3 * (size_t)tri[3 * (size_t)fa];
        return gr_error(ctx, GR_EGEOM,
                        "gr_tet_fill: the boundary crosses itself: %lld pairs, the first "
                        "triangles %d and %d near (%g, %g, %g)",
                        (long long)count, (int)fa, (int)fb, x[0], x[1], x[2]);
    }
    return GR_OK;
}

/* Enclosed volume from the inward faces (divergence theorem). */
static double aft_enclosed_volume(const double *xyz, const int32_t *tri, int32_t ntri)
{
    double s = 0;
    int32_t t;
    for (t = 0; t < ntri; t++) {
        const double *a = xyz + 3 * (size_t)tri[3 * t], *b = xyz + 3 * (size_t)tri[3 * t + 1],
                     *c = xyz + 3 * (size_t)tri[3 * t + 2];
        s -= a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
             a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    return s / 6;
}

static int aft_check_boundary(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tri,
                              int32_t ntri, int32_t nchecked, double *vol)
{
    if (ntri < 4)
        return gr_error(ctx, GR_EGEOM, "gr_tet_fill: %d boundary triangles cannot close a volume",
                        (int)ntri);
    GR_TRY(aft_check_faces(ctx, xyz, nnode, tri, ntri));
    GR_TRY(aft_check_closed(ctx, xyz, tri, ntri));
    GR_TRY(aft_check_crossing(ctx, xyz, tri, ntri, nchecked));
    *vol = aft_enclosed_volume(xyz, tri, ntri);
    if (!(*vol > 0))
        return gr_error(ctx, GR_EGEOM,
                        "gr_tet_fill: the boundary normals point out of the volume (enclosed "
                        "volume %g): reverse the triangles",
                        *vol);
    return GR_OK;
}

/* Boundary nodes, their sizes (mean incident edge length, at least 0.7 x
 * the longest) and a point
 * octree over them; s0: the smallest boundary edge. */
static int aft_sizes_setup(gr_aft *a, const double *xyz, int32_t nnode, const int32_t *tri,
                           int32_t ntri, double *s0, double **bh_smooth, double *shrink)
{
    int32_t *map = (int32_t *)gr_alloc(a->ctx, (size_t)nnode, sizeof(int32_t));
    double *cnt = NULL, *bmax = NULL;
    int32_t t, nb = 0, i;
    if (!map)
        return GR_ENOMEM;
    for (i = 0; i < nnode; i++)
        map[i] = -1;
    for (t = 0; t < 3 * ntri; t++)
        if (map[tri[t]] < 0)
            map[tri[t]] = nb++;
    a->nb = nb;
    a->bxyz = (double *)gr_alloc(a->ctx, 3 * (size_t)nb, sizeof(double));
    a->bh = (double *)gr_calloc(a->ctx, (size_t)nb, sizeof(double));
    cnt = (double *)gr_calloc(a->ctx, (size_t)nb, sizeof(double));
    bmax = (double *)gr_calloc(a->ctx, (size_t)nb, sizeof(double));
    if (!a->bxyz || !a->bh || !cnt || !bmax) {
        gr_free(a->ctx, bmax);
        gr_free(a->ctx, map);
        gr_free(a->ctx, cnt);
        return GR_ENOMEM;
    }
    for (i = 0; i < nnode; i++)
        if (map[i] >= 0)
            memcpy(a->bxyz + 3 * (size_t)map[i], xyz + 3 * (size_t)i, 3 * sizeof(double));
    *s0 = HUGE_VAL;
    for (t = 0; t < ntri; t++) {
        int k;
        for (k = 0; k < 3; k++) {
            int32_t u = tri[3 * t + k], w = tri[3 * t + (k + 1) % 3];
            const double *x = xyz + 3 * (size_t)u, *y = xyz + 3 * (size_t)w;
            double l = sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                            (x[2] - y[2]) * (x[2] - y[2]));
            a->bh[map[u]] += l;
            cnt[map[u]] += 1;
            if (l > bmax[map[u]])
                bmax[map[u]] = l;
            if (l < *s0)
                *s0 = l;
        }
    }
    for (i = 0; i < nb; i++) { /* thin faces (fans): not below 0.7 x the longest edge */
        a->bh[i] /= cnt[i];
        if (a->bh[i] < 0.7 * bmax[i])
            a->bh[i] = 0.7 * bmax[i];
    }
    if (!a->size_fn) { /* for a restart: no size below half a neighbour's */
        double *lo = bmax; /* done with */
        *bh_smooth = (double *)gr_alloc(a->ctx, (size_t)nb + 1, sizeof(double));
        if (!*bh_smooth) {
            gr_free(a->ctx, bmax);
            gr_free(a->ctx, map);
            gr_free(a->ctx, cnt);
            return GR_ENOMEM;
        }
        for (i = 0; i < nb; i++)
            lo[i] = HUGE_VAL;
        for (t = 0; t < ntri; t++) {
            int k;
            for (k = 0; k < 3; k++) {
                int32_t u = map[tri[3 * t + k]], w = map[tri[3 * t + (k + 1) % 3]];
                if (a->bh[w] < lo[u])
                    lo[u] = a->bh[w];
                if (a->bh[u] < lo[w])
                    lo[w] = a->bh[u];
            }
        }
        *shrink = 1;
        for (i = 0; i < nb; i++) {
            (*bh_smooth)[i] = a->bh[i] < 0.5 * lo[i] ? 0.5 * lo[i] : a->bh[i];
            if ((*bh_smooth)[i] > *shrink * a->bh[i])
                *shrink = (*bh_smooth)[i] / a->bh[i];
        }
    }
    gr_free(a->ctx, map);
    gr_free(a->ctx, cnt);
    gr_free(a->ctx, bmax);
    if (a->size_fn)
        return GR_OK;
    return gr_octree_build_points(a->ctx, a->bxyz, nb, &a->btree);
}

static double aft_tet_volume(gr_aft *a, const int32_t *t)
{
    const double *p0 = AFT_X(a, t[0]), *p1 = AFT_X(a, t[1]), *p2 = AFT_X(a, t[2]),
                 *p3 = AFT_X(a, t[3]);
    double u[3], v[3], w[3];
    int j;
    for (j = 0; j < 3; j++) {
        u[j] = p1[j] - p0[j];
        v[j] = p2[j] - p0[j];
        w[j] = p3[j] - p0[j];
    }
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) / 6;
}

static int aft_stuck_message(gr_aft *a)
{
    size_t i;
    int32_t n = 0, f0 = -1;
    for (i = 0; i < a->face.n; i++)
        if (AFT_F(a, i)->v[0] >= 0) {
            if (f0 < 0)
                f0 = (int32_t)i;
            n++;
        }
    if (f0 < 0)
        return GR_OK;
    {
        const int32_t *v = AFT_F(a, f0)->v;
        const double *x = AFT_X(a, v[0]);
        return gr_error(a->ctx, GR_EFAIL,
                        "gr_tet_fill: the front could not be closed after %d repairs: %d faces "
                        "left, the first (%d %d %d) at (%g, %g, %g)",
                        (int)a->nretries, (int)n, (int)v[0], (int)v[1], (int)v[2], x[0], x[1],
                        x[2]);
    }
}

/* The repairs of a stuck front remove the tets near the stuck faces and
 * run the front again there: in all the attempts before and after the
 * first repair at most this many times those before it, plus 1e5 (a box
 * with fans at every edge under layers 1/512 of its size thin, stuck at
 * its corners, had grown to 1.55 M tets in 76 s at repair 12 of 40, the
 * smallest-edge bound of aft_fill being 8e13 attempts). */
#define AFT_REPAIR_BUDGET 3.0

static int aft_runaway(gr_aft *a)
{
    if (a->nretries > 0) /* where the repairs were working */
        return gr_error(a->ctx, GR_EFAIL,
                        "gr_tet_fill: %d repairs did not close the front: %d faces stuck at "
                        "the last, the first at (%g, %g, %g); stopped after %.0f face attempts "
                        "for %d tets",
                        (int)a->nretries, (int)a->nstuck_last, a->stuck_at[0], a->stuck_at[1],
                        a->stuck_at[2], a->nadvance, (int)(a->tet.n / 4));
    return gr_error(a->ctx, GR_EFAIL,
                    "gr_tet_fill: %.0f face attempts for %d tets: the front keeps refining "
                    "(sizes far below the size field?) or its repairs do not close it, "
                    "stopped",
                    a->nadvance, (int)(a->tet.n / 4));
}

/* The volume of the live tetrahedra. */
static double aft_filled(gr_aft *a)
{
    double s = 0;
    size_t t;
    for (t = 0; t < a->tet.n / 4; t++)
        if (AFT_T(a, t)[0] >= 0)
            s += aft_tet_volume(a, AFT_T(a, t));
    return s;
}

static void aft_repair_log(gr_aft *a, int32_t round)
{
    const double *x = NULL;
    size_t i;
    for (i = 0; i < a->stuck.n && !x; i++) {
        const int32_t *v = AFT_F(a, GR_VEC_AT(&a->stuck, int32_t, i))->v;
        if (v[0] >= 0)
            x = AFT_X(a, v[0]);
    }
    a->nstuck_last = (int32_t)a->stuck.n;
    if (x)
        memcpy(a->stuck_at, x, sizeof a->stuck_at);
    gr_log(a->ctx, GR_LOG_DEBUG,
           "gr_tet_fill: repair %d: %d faces on the front, %d stuck, the first at (%g, %g, %g); "
           "%d tets, %.0f attempts so far",
           (int)round, (int)a->nalive, (int)a->stuck.n, x ? x[0] : 0.0, x ? x[1] : 0.0,
           x ? x[2] : 0.0, (int)(a->tet.n / 4), a->nadvance);
}

/* The safety net against endless refinement: 50 attempts per tet expected
 * at the smallest size s (the smallest boundary edge: the size field is
 * nowhere below it; with a size function, also the smallest size it gave
 * so far: a box of 12 triangles filled at size 0.025, 554 k tets, was
 * stopped at the 1.0 M attempts its edges allowed), at most 2^28 tets'
 * worth, plus a margin; and after the first repair the repairs' budget. */
typedef struct aft_bound {
    gr_size_fn fn;  /* the caller's size function, or NULL */
    void *user;
    double hmin;    /* the least positive size it gave */
    double s0, vol, ntri;
    double budget;  /* attempts the repairs leave (HUGE_VAL before them) */
    double budget0; /* the repairs' budget when they began */
    double *bh_smooth; /* the boundary sizes for a restart (no size function) */
    double shrink;     /* the most a boundary size grows in bh_smooth */
    double next_check; /* built tets at the next over-refinement check */
    int restarted;
} aft_bound;

static double aft_bound_size(void *user, const double p[3])
{
    aft_bound *b = (aft_bound *)user;
    double h = b->fn(b->user, p);
    if (h > 0 && h < b->hmin)
        b->hmin = h;
    return h;
}

static double aft_bound_max(const aft_bound *b)
{
    double s = b->hmin < b->s0 ? b->hmin : b->s0, n = 8.5 * b->vol / (s * s * s);
    if (!(n < 268435456.0))
        n = 268435456.0;
    n = 50.0 * (b->ntri + n) + 1e6;
    return n < b->budget ? n : b->budget;
}

/* At this repair round a front still stuck starts again from its
 * boundary, once, with the boundary sizes smoothed (none below half a
 * neighbour's): the box under a layer 1/512 of its size with fans at
 * every edge (fuzz_vol's found_fill_blowup_box) has at each corner a cap
 * of six triangles 0.0012-0.0018 across, ringed by needles 0.0015 x 0.13
 * and faces 0.25 across.  The cap's nodes asked for 0.0015, and the front
 * filled each corner with tetrahedra of 1e-3 that could not meet the
 * corner's 20 large faces: 4500 faces stuck at the 8 corners after 359 k
 * tetrahedra, and every repair round added 25-70 k more.  From the
 * smoothed sizes the corners close without a repair.  (Smoothed from the
 * start, the closed NACA wing's front lost 9 degrees of its minimum
 * dihedral angle: only for a front that is stuck.) */
#define AFT_RESTART_ROUND 4

/* The restart comes sooner when the front has built AFT_OVER times more
 * tetrahedra than the smoothed sizes ask for the volume they fill, and
 * the sizes it follows ask for AFT_OVER times more than the smoothed ones
 * there (not where the front only lags behind a steep gradation: a
 * sphere of faces 0.02 at gradation 5 makes 20 times the tets its sizes
 * ask for, and would otherwise restart wherever it has tiny caps): the
 * layer top of that box before the corner cones (1128 triangles) was
 * stuck first after 358 k tets, restarted at round 4 after 500 k (15.1 s
 * at -O2); at its first check, after 24.5 k tets, 8171 sampled where the
 * smoothed sizes ask for 3, and from the restart it fills in 0.6 s.
 * Checked only when the smoothing raises some boundary size AFT_SHRINK
 * times (a node whose edges are all far shorter than a neighbour's), at
 * AFT_CHECK_FIRST tets plus 4 per boundary triangle and each time the
 * count doubles, and at each stuck round before AFT_RESTART_ROUND; on at
 * most AFT_SAMPLES of the live tets (one size query each). */
#define AFT_REGULAR 8.48528137423857 /* regular tets of edge h in a volume h^3 */
#define AFT_SHRINK 4.0
#define AFT_OVER 4.0
#define AFT_CHECK_FIRST 20000.0
#define AFT_SAMPLES 8192

static int aft_overrefined(gr_aft *a, const aft_bound *b)
{
    size_t ntet = a->tet.n / 4, step = ntet / AFT_SAMPLES + 1, t;
    double *raw = a->bh, ask = 0, ask_smooth = 0, nlive = 0;
    if (!b->bh_smooth || b->restarted || b->shrink < AFT_SHRINK)
        return 0;
    for (t = 0; t < ntet; t += step) {
        const int32_t *v = AFT_T(a, t);
        double c[3], h, hs, vol;
        int j;
        if (v[0] < 0)
            continue;
        for (j = 0; j < 3; j++)
            c[j] = 0.25 * (AFT_X(a, v[0])[j] + AFT_X(a, v[1])[j] + AFT_X(a, v[2])[j] +
                           AFT_X(a, v[3])[j]);
        h = gr_aft_size(a, c);
        a->bh = b->bh_smooth;
        hs = gr_aft_size(a, c);
        a->bh = raw;
        vol = AFT_REGULAR * aft_tet_volume(a, v);
        nlive++;
        ask += vol / (h * h * h);
        ask_smooth += vol / (hs * hs * hs);
    }
    gr_log(a->ctx, GR_LOG_DEBUG,
           "gr_tet_fill: %.0f tets sampled where the sizes ask for %.0f, the smoothed sizes "
           "for %.0f",
           nlive, ask, ask_smooth);
    return nlive > AFT_OVER * ask_smooth && ask > AFT_OVER * ask_smooth;
}

/* A size function far above the boundary's sizes grown at the gradation
 * leaves the front no room to grow into it: a sphere of faces 0.02 (17.9 k
 * triangles) filled at a constant 0.5 or 2 queried 776 front faces per
 * attempt, had 7-8 k faces stuck after 3 repairs, and the repairs' budget
 * stopped it after 42-51 s.  A
 * front with a size function still stuck at repair round AFT_CAP_ROUND
 * where some stuck face asks for more than AFT_CAP_OVER times the
 * boundary field there starts again from its boundary, once, with the
 * function capped by that field: valid, 162 k tets, 42-45 s at -O2.  (At
 * round 0 those took 13-17 s, but the same sphere at 0.1, which two
 * repairs close at the function's sizes, restarted too: 100 k -> 169 k
 * tets.) */
#define AFT_CAP_OVER 2.0
#define AFT_CAP_ROUND 2

static int aft_cap_helps(gr_aft *a)
{
    size_t i;
    if (!a->size_fn || a->size_capped)
        return 0;
    if (!a->btree && gr_octree_build_points(a->ctx, a->bxyz, a->nb, &a->btree) != GR_OK)
        return 0; /* out of memory: no restart */
    for (i = 0; i < a->stuck.n; i++) {
        const gr_aft_face *F = AFT_F(a, GR_VEC_AT(&a->stuck, int32_t, i));
        double g[3], hb;
        int j;
        if (F->v[0] < 0 || !(F->hf > 0))
            continue;
        for (j = 0; j < 3; j++)
            g[j] = (AFT_X(a, F->v[0])[j] + AFT_X(a, F->v[1])[j] + AFT_X(a, F->v[2])[j]) / 3;
        a->size_capped = 1;
        hb = gr_aft_size(a, g);
        a->size_capped = 0;
        if (F->hf > AFT_CAP_OVER * hb)
            return 1;
    }
    return 0;
}

static int aft_restart(gr_aft *a, aft_bound *bound)
{
    size_t t, ntet = a->tet.n / 4;
    int32_t i;
    for (t = 0; t < ntet; t++)
        GR_TRY(gr_aft_remove_tet(a, (int32_t)t));
    a->stuck.n = 0;
    if (bound->bh_smooth)
        memcpy(a->bh, bound->bh_smooth, (size_t)a->nb * sizeof(double));
    else
        a->size_capped = 1;
    for (i = 0; i < (int32_t)a->node_h.n; i++)
        GR_VEC_AT(&a->node_h, double, i) = -1;
    /* a fresh budget: as many attempts again as before the first repair
     * (restarted before any repair: the repairs' budget from what it had
     * done) */
    if (bound->budget0 == 0)
        bound->budget0 = AFT_REPAIR_BUDGET * a->nadvance + 1e5;
    bound->budget = a->nadvance + bound->budget0;
    bound->restarted = 1;
    a->max_advance = aft_bound_max(bound);
    gr_log(a->ctx, GR_LOG_DEBUG, "gr_tet_fill: restart: %d faces on the front, %s",
           (int)a->nalive,
           bound->bh_smooth ? "the boundary sizes smoothed"
                            : "the size function capped by the boundary's");
    return GR_OK;
}

/* Run the front until it is empty, repairing when it is stuck. */
static int aft_run(gr_aft *a, double vol, aft_bound *bound)
{
    double filled = 0, next = 0.02;
    int32_t round = 0, nstar = 0;
    for (;;) {
        int32_t f = gr_aft_pop(a);
        int ok;
        if (f < 0) {
            int32_t nfill = 0, npart = 0;
            if (a->nalive == 0)
                return GR_OK;
            if (round >= AFT_STAR_ROUND) {
                GR_TRY(gr_aft_star_fill(a, &nfill, &npart));
                gr_log(a->ctx, GR_LOG_DEBUG,
                       "gr_tet_fill: star fill: %d pockets filled, %d grown, %d faces left",
                       (int)nfill, (int)npart, (int)a->nalive);
            }
            if (a->nalive == 0)
                return GR_OK;
            if (npart > 0 && nstar++ < AFT_STAR_TRIES) {
                /* pockets grown and left to the front */
                GR_TRY(gr_aft_requeue_stuck(a));
                continue;
            }
            nstar = 0;
            if (round >= AFT_ROUNDS)
                return aft_stuck_message(a);
            aft_repair_log(a, round);
            if (round == 0) { /* the repairs may take twice the fill before them */
                bound->budget = bound->budget0 = AFT_REPAIR_BUDGET * a->nadvance + 1e5;
                a->max_advance = aft_bound_max(bound);
            }
            if ((bound->bh_smooth && !bound->restarted &&
                 (round == AFT_RESTART_ROUND || aft_overrefined(a, bound))) ||
                (round == AFT_CAP_ROUND && aft_cap_helps(a))) {
                GR_TRY(aft_restart(a, bound));
                a->nretries++;
                round++;
            } else {
                GR_TRY(gr_aft_repair(a, round++));
            }
            if (a->ctx->progress_fn)
                filled = aft_filled(a);
            continue;
        }
        if ((double)(a->tet.n / 4) >= bound->next_check) {
            bound->next_check *= 2;
            if (aft_overrefined(a, bound)) {
                GR_TRY(aft_restart(a, bound));
                if (AFT_F(a, f)->v[0] >= 0)
                    GR_TRY(gr_aft_push(a, f));
                if (a->ctx->progress_fn)
                    filled = aft_filled(a);
                continue;
            }
        }
        if (a->nadvance > a->max_advance) {
            a->max_advance = aft_bound_max(bound); /* the size function's least so far */
            if (a->nadvance > a->max_advance)
                return aft_runaway(a);
        }
        GR_TRY(gr_aft_advance(a, f, &ok));
        if (ok && !a->ctx->progress_fn)
            continue; /* the filled volume only feeds the progress report */
        if (ok) {
            filled += aft_tet_volume(a, AFT_T(a, a->tet.n / 4 - 1));
            if (filled > next * vol) {
                gr_progress(a->ctx, "tets", filled / vol < 1 ? filled / vol : 1);
                next += 0.02;
            }
            continue;
        }
        if (++AFT_F(a, f)->tries >= AFT_MAXTRIES)
            GR_TRY(gr_vec_push_i32(a->ctx, &a->stuck, f));
        else
            GR_TRY(gr_aft_push(a, f));
    }
}

/* Live tetrahedra and the nodes they use into out. */
static int aft_output(gr_aft *a, gr_mesh *out)
{
    size_t nall = AFT_NNODE(a), ntet = a->tet.n / 4, t;
    int32_t *map = (int32_t *)gr_alloc(a->ctx, nall + 1, sizeof(int32_t));
    int32_t nn = a->nin, nt = 0, i;
    if (!map)
        return GR_ENOMEM;
    for (i = 0; i < (int32_t)nall; i++)
        map[i] = i < a->nin ? i : -1;
    for (t = 0; t < ntet; t++) {
        const int32_t *v = AFT_T(a, t);
        int k;
        if (v[0] < 0)
            continue;
        nt++;
        for (k = 0; k < 4; k++)
            if (map[v[k]] < 0)
                map[v[k]] = nn++;
    }
    out->xyz = (double *)gr_alloc(a->ctx, 3 * (size_t)nn, sizeof(double));
    out->tet = (int32_t *)gr_alloc(a->ctx, 4 * (size_t)nt + 4, sizeof(int32_t));
    if (!out->xyz || !out->tet) {
        gr_free(a->ctx, map);
        return GR_ENOMEM;
    }
    for (i = 0; i < (int32_t)nall; i++)
        if (map[i] >= 0)
            memcpy(out->xyz + 3 * (size_t)map[i], AFT_X(a, i), 3 * sizeof(double));
    out->nnode = nn;
    nt = 0;
    for (t = 0; t < ntet; t++) {
        const int32_t *v = AFT_T(a, t);
        int k;
        if (v[0] < 0)
            continue;
        for (k = 0; k < 4; k++)
            out->tet[4 * (size_t)nt + k] = map[v[k]];
        nt++;
    }
    out->ntet = nt;
    gr_free(a->ctx, map);
    return GR_OK;
}

static void aft_report(const gr_mesh *m, gr_tet_report *rep)
{
    int32_t t, good = 0;
    rep->min_dihedral = 180;
    rep->max_dihedral = 0;
    for (t = 0; t < m->ntet; t++) {
        double lo, hi;
        gr_elem_dihedral(GR_TET, m->xyz, m->tet + 4 * (size_t)t, &lo, &hi);
        if (lo < rep->min_dihedral)
            rep->min_dihedral = lo;
        if (hi > rep->max_dihedral)
            rep->max_dihedral = hi;
        good += lo >= 10 && hi <= 160;
    }
    rep->ntet = m->ntet;
    rep->frac_10_160 = m->ntet > 0 ? (double)good / m->ntet : 1;
}

static int aft_improve(gr_ctx *ctx, gr_mesh *m, int32_t nfixed, int32_t sweeps,
                       gr_tet_report *rep)
{
    /* may split edges at new nodes (appended to m) */
    return gr_topt_improve(ctx, &m->xyz, &m->nnode, nfixed, &m->tet, &m->ntet, sweeps, rep);
}

/* A cube around the boundary with a margin (every node of the fill lies
 * inside the boundary). */
static void aft_root_cube(const double *xyz, const int32_t *tri, int32_t ntri, double lo[3],
                          double *size)
{
    double hi[3], s = 0;
    int32_t t;
    int j;
    for (j = 0; j < 3; j++)
        lo[j] = hi[j] = xyz[3 * (size_t)tri[0] + j];
    for (t = 0; t < 3 * ntri; t++)
        for (j = 0; j < 3; j++) {
            double x = xyz[3 * (size_t)tri[t] + j];
            if (x < lo[j]) lo[j] = x;
            if (x > hi[j]) hi[j] = x;
        }
    for (j = 0; j < 3; j++)
        if (hi[j] - lo[j] > s)
            s = hi[j] - lo[j];
    s = s > 0 ? 1.25 * s : 1;
    for (j = 0; j < 3; j++)
        lo[j] = 0.5 * (lo[j] + hi[j]) - 0.5 * s;
    *size = s;
}

static int aft_fill(gr_aft *a, const double *xyz, int32_t nnode, const int32_t *tri,
                    int32_t ntri, double vol, aft_bound *bound)
{
    double s0;
    int32_t t;
    GR_TRY(aft_sizes_setup(a, xyz, nnode, tri, ntri, &s0, &bound->bh_smooth, &bound->shrink));
    bound->next_check = AFT_CHECK_FIRST + 4.0 * ntri;
    bound->s0 = s0;
    bound->vol = vol;
    bound->ntri = ntri;
    a->max_advance = aft_bound_max(bound);
    for (t = 0; t < ntri; t++) {
        if (gr_aft_find(a, tri + 3 * (size_t)t) >= 0)
            return gr_error(a->ctx, GR_EGEOM, "gr_tet_fill: triangle %d is given twice",
                            (int)t);
        GR_TRY(gr_aft_add_face(a, tri + 3 * (size_t)t, NULL));
    }
    return aft_run(a, vol, bound);
}

int gr_aft_tet_fill(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tri,
                    int32_t ntri, const gr_tet_opts *opts, const gr_aft_fill_opts *fopts,
                    gr_mesh *out, gr_tet_report *rep)
{
    gr_tet_opts o;
    gr_tet_report r;
    int32_t nchecked = fopts ? fopts->nchecked : 0;
    gr_aft a;
    aft_bound bound;
    double t0 = gr_time_now(), vol = 0, lo[3], size;
    int rc;
    if (out) /* empty on every error */
        gr_mesh_init(out);
    if (!ctx || !out || !xyz || !tri || nnode <= 0 || ntri <= 0)
        return ctx ? gr_error(ctx, GR_EINVAL, "gr_tet_fill: empty or NULL input") : GR_EINVAL;
    if (rep)
        memset(rep, 0, sizeof *rep);
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (o.gradation == 0)
        o.gradation = 1.2;
    if (!(o.gradation >= 1) || !(o.max_size >= 0))
        return gr_error(ctx, GR_EINVAL, "gr_tet_fill: gradation %g (>= 1) or max_size %g (>= 0)",
                        o.gradation, o.max_size);
    memset(&r, 0, sizeof r);
    if (nchecked < 0 || nchecked > ntri)
        return gr_error(ctx, GR_EINVAL, "gr_tet_fill: %d checked triangles of %d",
                        (int)nchecked, (int)ntri);
    GR_TRY(aft_check_boundary(ctx, xyz, nnode, tri, ntri, nchecked, &vol));
    aft_root_cube(xyz, tri, ntri, lo, &size);
    rc = gr_aft_init(&a, ctx, xyz, nnode, lo, size, (size_t)ntri);
    memset(&bound, 0, sizeof bound);
    bound.hmin = bound.budget = HUGE_VAL;
    if (o.size) { /* the same sizes, their least kept for the bound */
        bound.fn = o.size;
        bound.user = o.size_user;
        a.size_fn = aft_bound_size;
        a.size_user = &bound;
    }
    a.grad = o.gradation;
    a.max_size = o.max_size;
    if (rc == GR_OK)
        rc = aft_fill(&a, xyz, nnode, tri, ntri, vol, &bound);
    if (rc == GR_OK)
        rc = aft_output(&a, out);
    r.nretries = a.nretries;
    gr_log(ctx, GR_LOG_DEBUG,
           "gr_tet_fill: %.0f face attempts for %d tets, %.1f faces per query, %.2f candidates "
           "per attempt, %d repairs",
           a.nadvance, (int)(a.tet.n / 4), a.nquery_face / (a.nadvance + 1e-300),
           a.ntry / (a.nadvance + 1e-300), (int)a.nretries);
    gr_octree_free(ctx, a.btree);
    gr_free(ctx, bound.bh_smooth);
    gr_free(ctx, a.bxyz);
    gr_free(ctx, a.bh);
    gr_aft_free(&a);
    r.seconds_front = gr_time_now() - t0;
    if (rc == GR_OK && o.improve >= 0) {
        double t1 = gr_time_now();
        rc = aft_improve(ctx, out, nnode, o.improve == 0 ? 3 : o.improve, &r);
        r.seconds_improve = gr_time_now() - t1;
    }
    if (rc != GR_OK) {
        gr_mesh_free(ctx, out);
        return rc;
    }
    r.nnew_nodes = out->nnode - nnode;
    /* after gr_tet_improve its report holds the figures of the final tets
     * (from cosines: the same figures as aft_report to 1e-13 degrees, the
     * same count in [10, 160] in every test) */
    if (o.improve < 0)
        aft_report(out, &r);
    if (rep)
        *rep = r;
    return GR_OK;
}

int gr_tet_fill(gr_ctx *ctx, const double *xyz, int32_t nnode, const int32_t *tri,
                int32_t ntri, const gr_tet_opts *opts, gr_mesh *out, gr_tet_report *rep)
{
    return gr_aft_tet_fill(ctx, xyz, nnode, tri, ntri, opts, NULL, out, rep);
}
