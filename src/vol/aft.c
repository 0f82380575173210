/* aft.c - gr_tet_fill: advancing-front tetrahedra inside a closed
 * triangulated boundary that is never changed (Lohner and Parikh 1988;
 * Lohner 1996; George and Seveno 1994 for the closing of stuck fronts).
 *
 * The smallest front face goes first.  Its candidates are the front nodes
 * near the ideal point (at the height of the local size along the inward
 * normal) ranked by the quality of the tetrahedron they make, and the ideal
 * point and shrunk copies of it when they keep away from the front.  The
 * first candidate whose tetrahedron is valid (aft_valid.c, exact) is taken.
 * A face that finds none is postponed with a lower quality bar (a
 * postponed face whose three edge neighbours meet in one node, the last
 * face of a tetrahedral cavity, tries that node first); faces that
 * went through every bar are stuck, and when only stuck faces remain the
 * tetrahedra around them are removed and the front tries again
 * (aft_repair.c), a bounded number of times, with star-shaped cavities
 * filled directly as the last resort.
 *
 * Sizes: opts->size (after a restart at most the boundary's field below),
 * else h(p) = min over the 8 nearest boundary nodes of
 * h_i + (gradation - 1) |p - x_i| (h_i: the mean length of the boundary
 * edges at node i, at least 0.7 times the longest, so that the thin faces of
 * layer fans do not shrink the field), at most max_size.  A face takes at
 * its centroid g the mean of two estimates from its nodes' values (each
 * node asked once: the 8-nearest query was 12% of the fill when every face
 * asked at g): the bound min_v h(v) + (gradation - 1) |g - v| (above h(g))
 * and the mean of the h(v) (below it where the field bends, as the min of
 * cones does; the meshes came out 6-10% finer with it alone), kept within
 * 0.55..1.6 times its mean edge so that one layer never jumps in size. */
#include "vol/aft.h"

#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"

#define AFT_KNN 8
#define AFT_MAXCAND 64
#define AFT_QIDEAL 0.7   /* ideal-point quality of a face that is not thin */
#define AFT_CLEAR_MIN 0.15 /* new points keep this many local sizes from the front */

/* quality bar per attempt level (mean ratio) */
static const double aft_qmin[AFT_MAXTRIES] = {0.30, 0.15, 0.05, 1e-3, 0};

double gr_aft_size(gr_aft *a, const double p[3])
{
    double h = HUGE_VAL;
    if (a->size_fn)
        h = a->size_fn(a->size_user, p);
    if (!a->size_fn || a->size_capped) {
        int32_t idx[AFT_KNN], n, i;
        double dist[AFT_KNN];
        n = gr_octree_knn_points(a->btree, p, AFT_KNN, idx, dist);
        for (i = 0; i < n; i++) {
            double hi = a->bh[idx[i]] + (a->grad - 1) * dist[i];
            if (hi < h)
                h = hi;
        }
    }
    if (a->max_size > 0 && h > a->max_size)
        h = a->max_size;
    return h;
}

double gr_aft_node_size(gr_aft *a, int32_t v)
{
    double *h = &GR_VEC_AT(&a->node_h, double, v);
    if (*h < 0)
        *h = gr_aft_size(a, AFT_X(a, v));
    return *h;
}

typedef struct aft_cand {
    double score;
    int32_t node;   /* >= 0: existing node; -1: the point xyz */
    double xyz[3];
} aft_cand;

/* The geometry of one front face. */
typedef struct aft_base {
    int32_t v[3];
    double g[3], n[3];  /* centroid, unit inward normal */
    double h, d;        /* size used, ideal height */
    double hf;          /* the size field at the centroid (from the nodes') */
    double lo[3], hi[3]; /* query box */
} aft_base;

static void aft_sub(const double *x, const double *y, double *o)
{
    o[0] = x[0] - y[0];
    o[1] = x[1] - y[1];
    o[2] = x[2] - y[2];
}

static double aft_dot(const double *x, const double *y)
{
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
}

static void aft_base_make(gr_aft *a, int32_t f, int level, aft_base *B)
{
    const double *x[3];
    double u[3], w[3], len, emean = 0, r2 = 0, h, R;
    int k, j;
    memcpy(B->v, AFT_F(a, f)->v, sizeof B->v);
    for (k = 0; k < 3; k++)
        x[k] = AFT_X(a, B->v[k]);
    aft_sub(x[1], x[0], u);
    aft_sub(x[2], x[0], w);
    B->n[0] = u[1] * w[2] - u[2] * w[1];
    B->n[1] = u[2] * w[0] - u[0] * w[2];
    B->n[2] = u[0] * w[1] - u[1] * w[0];
    len = sqrt(aft_dot(B->n, B->n));
    for (j = 0; j < 3; j++) {
        B->n[j] /= len > 0 ? len : 1;
        B->g[j] = (x[0][j] + x[1][j] + x[2][j]) / 3;
    }
    for (k = 0; k < 3; k++) {
        double e[3], c[3];
        aft_sub(x[(k + 1) % 3], x[k], e);
        aft_sub(x[k], B->g, c);
        emean += sqrt(aft_dot(e, e)) / 3;
        r2 += aft_dot(c, c) / 3;
    }
    if (AFT_F(a, f)->hf < 0) { /* once per face (postponed faces come back) */
        double hf = HUGE_VAL, mean = 0;
        for (k = 0; k < 3; k++) { /* the field grows by at most grad - 1 per unit */
            double c[3], hn = gr_aft_node_size(a, B->v[k]), hk;
            aft_sub(B->g, x[k], c);
            hk = hn + (a->grad - 1) * sqrt(aft_dot(c, c));
            if (hk < hf)
                hf = hk;
            mean += hn / 3;
        }
        hf = 0.5 * (hf + (mean < hf ? mean : hf));
        if (a->max_size > 0 && hf > a->max_size)
            hf = a->max_size;
        AFT_F(a, f)->hf = hf;
    }
    h = B->hf = AFT_F(a, f)->hf;
    if (!(h > 0.55 * emean))
        h = 0.55 * emean;
    if (h > 1.6 * emean)
        h = 1.6 * emean;
    B->h = h;
    B->d = sqrt(h * h - r2 > 0.1 * h * h ? h * h - r2 : 0.1 * h * h);
    R = 0.5 * h;
    for (k = 1; k < level && k < 3; k++) /* postponed faces look farther for nodes */
        R *= 3;
    for (j = 0; j < 3; j++) {
        double pj = B->g[j] + B->d * B->n[j];
        B->lo[j] = B->hi[j] = pj;
        for (k = 0; k < 3; k++) {
            if (x[k][j] < B->lo[j]) B->lo[j] = x[k][j];
            if (x[k][j] > B->hi[j]) B->hi[j] = x[k][j];
        }
        B->lo[j] -= R;
        B->hi[j] += R;
    }
}

static double aft_min(double x, double y)
{
    return x < y ? x : y;
}

static int aft_in_box(const aft_base *B, const double *x)
{
    /* the least of the six margins (a difference is >= 0 exactly when the
     * comparison holds; the coordinates are finite) against 0: one branch
     * for the caller (nine nodes in ten of a query are outside, on no
     * predictable axis), not six */
    double m = aft_min(aft_min(x[0] - B->lo[0], B->hi[0] - x[0]),
                       aft_min(x[1] - B->lo[1], B->hi[1] - x[1]));
    return aft_min(m, aft_min(x[2] - B->lo[2], B->hi[2] - x[2])) >= 0;
}

/* 1 when the (float, outward) box of an entry is at least d from p. */
static int aft_box_far(const gr_aft_ent *e, const double p[3], double d)
{
    double s = 0;
    int j;
    for (j = 0; j < 3; j++) {
        /* the gap below lo or above hi (at most one is positive, the
         * other counts 0): x + |x| is 2x or 0, exactly, with no branch
         * (gcc made both a product by a comparison's 0 or 1 and a
         * conditional branches, mispredicted) */
        double below = (double)e->b[j] - p[j], above = p[j] + (double)e->b[4 + j];
        double g = 0.5 * ((below + fabs(below)) + (above + fabs(above)));
        s += g * g;
    }
    return s >= d * d;
}

/* A new point must keep away from the front nodes and faces near it. */
static int aft_point_clear(gr_aft *a, const aft_base *B, const double p[3], double dnode,
                           double dface, int32_t base)
{
    size_t q;
    for (q = 0; q < a->qnode.n; q++) {
        double e[3];
        aft_sub(AFT_X(a, GR_VEC_AT(&a->qnode, int32_t, q)), p, e);
        if (aft_dot(e, e) < dnode * dnode)
            return 0;
    }
    for (q = 0; q < a->qface.n; q++) {
        const gr_aft_ent *e = &GR_VEC_AT(&a->qface, gr_aft_ent, q);
        const int32_t *v = e->v;
        double t[9], c[3];
        int k;
        if (e->f == base)
            continue;
        if (aft_box_far(e, p, dface))
            continue;
        for (k = 0; k < 3; k++)
            memcpy(t + 3 * k, AFT_X(a, v[k]), sizeof(double) * 3);
        if (gr_closest_point_tri(p, t, c) < dface)
            return 0;
    }
    GR_UNUSED(B);
    return 1;
}

static int aft_cand_cmp(const aft_cand *x, const aft_cand *y)
{
    if (x->score != y->score)
        return x->score > y->score ? -1 : 1;
    return x->node < y->node ? -1 : x->node > y->node;
}

static void aft_cand_sort(aft_cand *c, int n)
{
    int i, j;
    for (i = 1; i < n; i++) {
        aft_cand x = c[i];
        for (j = i - 1; j >= 0 && aft_cand_cmp(&x, &c[j]) < 0; j--)
            c[j + 1] = c[j];
        c[j + 1] = x;
    }
}

static void aft_cand_add(aft_cand *c, int *n, double score, int32_t node, const double *p)
{
    int i, worst = 0;
    if (*n < AFT_MAXCAND) {
        i = (*n)++;
    } else {
        for (i = 1; i < AFT_MAXCAND; i++)
            if (c[i].score < c[worst].score)
                worst = i;
        if (c[worst].score >= score)
            return;
        i = worst;
    }
    c[i].score = score;
    c[i].node = node;
    memcpy(c[i].xyz, p, sizeof c[i].xyz);
}

/* Existing front nodes and new points, best first. */
static int aft_candidates(gr_aft *a, const aft_base *B, int32_t base, int level, aft_cand *c)
{
    static const double shrink[] = {1.0, 0.7, 0.45, 0.25};
    static const double pref[] = {0.85, 0.6, 0.4, 0.2};
    gr_aft_qface Q;
    double qmin = aft_qmin[level], p0[3], qi;
    int n = 0, s;
    size_t q;
    gr_aft_qface_make(&Q, AFT_X(a, B->v[0]), AFT_X(a, B->v[1]), AFT_X(a, B->v[2]));
    for (s = 0; s < 3; s++)
        p0[s] = B->g[s] + B->d * B->n[s];
    qi = gr_aft_quality_on(&Q, p0);
    if (qi < AFT_QIDEAL) /* a thin face: the bar relative to what it can make */
        qmin *= qi > 0 ? qi / AFT_QIDEAL : 0;
    for (q = 0; q < a->qnode.n; q++) {
        int32_t m = GR_VEC_AT(&a->qnode, int32_t, q);
        const double *p = AFT_X(a, m);
        double qq;
        if (!aft_in_box(B, p) || m == B->v[0] || m == B->v[1] || m == B->v[2])
            continue;
        qq = gr_aft_quality_on(&Q, p);
        if (qq > qmin || (level == AFT_MAXTRIES - 1 && qq >= 0))
            aft_cand_add(c, &n, qq, m, p);
    }
    for (s = 0; s < 4 && s <= level; s++) { /* shrunk points only when postponed */
        double p[3], qq, dn, df, fac = level >= 3 ? 0.5 : 1.0;
        int j;
        for (j = 0; j < 3; j++)
            p[j] = B->g[j] + shrink[s] * B->d * B->n[j];
        qq = gr_aft_quality_on(&Q, p);
        if (qq <= qmin)
            continue;
        dn = fac * 0.55 * shrink[s] * B->h;
        df = fac * 0.35 * shrink[s] * B->d;
        if (dn < AFT_CLEAR_MIN * B->hf) /* no cascade of ever smaller faces */
            dn = AFT_CLEAR_MIN * B->hf;
        if (df < 0.6 * AFT_CLEAR_MIN * B->hf)
            df = 0.6 * AFT_CLEAR_MIN * B->hf;
        if (!aft_point_clear(a, B, p, dn, df, base))
            continue;
        aft_cand_add(c, &n, qq * pref[s], -1, p);
    }
    aft_cand_sort(c, n);
    return n;
}

/* The node p whose faces with the three edges of the base are all on the
 * front (one edge neighbour of each edge, from the query), or -1: the
 * base closes a tetrahedral cavity and (base, p) is the only tetrahedron
 * that fills it without a new point.  Such a cavity is often flat (two
 * layer-top nodes under two new points, a quality of 0.01-0.05): below
 * every bar but the last, and crowded out of the AFT_MAXCAND best there
 * by the many nodes of the wide query, so that its 4 faces went through
 * every level and waited for the star fill (1229 such cavities on the
 * vg plate's front surface at 0.15, 368 octahedra). */
static int32_t aft_closing_node(const gr_aft *a, const aft_base *B)
{
    int32_t nb[3] = {-1, -1, -1};
    size_t q;
    for (q = 0; q < a->qface.n; q++) {
        const int32_t *v = GR_VEC_AT(&a->qface, gr_aft_ent, q).v;
        int k, in = 0, miss = 0;
        int32_t out = -1;
        for (k = 0; k < 3; k++) {
            if (v[k] == B->v[0] || v[k] == B->v[1] || v[k] == B->v[2])
                in++;
            else
                out = v[k];
            if (v[0] != B->v[k] && v[1] != B->v[k] && v[2] != B->v[k])
                miss = k;
        }
        if (in == 2)
            nb[miss] = out; /* the neighbour across the edge opposite base node miss */
    }
    return nb[0] >= 0 && nb[0] == nb[1] && nb[1] == nb[2] ? nb[0] : -1;
}

static int aft_try(gr_aft *a, const aft_base *B, int32_t base, const aft_cand *c, int *ok)
{
    int32_t t[4];
    t[0] = B->v[0];
    t[1] = B->v[1];
    t[2] = B->v[2];
    if (c->node >= 0) {
        t[3] = c->node;
        if (!gr_aft_tet_valid(a, t, base))
            return GR_OK;
    } else {
        GR_TRY(gr_aft_add_node(a, c->xyz, &t[3]));
        if (!gr_aft_tet_valid(a, t, base)) {
            a->node.n -= 1;
            return GR_OK;
        }
    }
    *ok = 1;
    return gr_aft_add_tet(a, t);
}

int gr_aft_advance(gr_aft *a, int32_t f, int *ok)
{
    aft_cand c[AFT_MAXCAND];
    aft_base B;
    int level = AFT_F(a, f)->tries, n, i;
    *ok = 0;
    if (level >= AFT_MAXTRIES)
        level = AFT_MAXTRIES - 1;
    aft_base_make(a, f, level, &B);
    GR_TRY(gr_aft_query(a, B.lo, B.hi));
    a->nadvance++;
    a->nquery_face += (double)a->qface.n;
    if (level >= 1) { /* postponed: a closed cavity first */
        aft_cand cl;
        memset(&cl, 0, sizeof cl);
        cl.node = aft_closing_node(a, &B);
        if (cl.node >= 0) {
            a->ntry++;
            GR_TRY(aft_try(a, &B, f, &cl, ok));
            if (*ok)
                return GR_OK;
        }
    }
    n = aft_candidates(a, &B, f, level, c);
    for (i = 0; i < n && !*ok; i++) {
        a->ntry++;
        GR_TRY(aft_try(a, &B, f, &c[i], ok));
    }
    return GR_OK;
}
