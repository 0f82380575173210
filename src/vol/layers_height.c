/* layers_height.c - layer heights: the geometric series of every column
 * (first height kept, the growth ratio lowered when the stack must be
 * thinner; only a stack thinner than `layers` first heights scales the
 * first height too), the collision limits (facing walls hit by the marching
 * ray, converging neighbour directions at concave corners), and the repair
 * loop: columns of inverted cells, of prisms distorted below a corner
 * Jacobian ratio of LAY_JAC_MIN, or of top triangles that cross the wall or
 * another top triangle first lose their first-height correction (col_fix),
 * then are lowered, the lowering spread smoothly to the
 * neighbours, until every cell is positive (exact) and the wall plus top
 * surface does not intersect itself (exact). */
#include "vol/layers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "core/par.h"
#include "mesh/mesh.h"
#include "geom/measure.h"

#define LAY_GAP_SHARE 0.45   /* of the gap to a facing wall */
#define LAY_THREADS 2        /* for the independent per-column rays, at most */
#define LAY_GAP_GRAIN 4096   /* columns per chunk */
#define LAY_ISECT_GRAIN 4096 /* top triangles per chunk */
#define LAY_CONVERGE 0.7     /* neighbour top nodes keep 30% of their distance */
#define LAY_SLOPE 0.3        /* total height change per unit wall distance */
#define LAY_NBR_RATIO 2.0   /* at most between neighbour columns' totals */
#define LAY_CUT 0.6          /* lowering factor of a failing column */
#define LAY_MAXIT 60
#define LAY_JAC_MIN 0.1      /* prism corner Jacobian over the prism's mean */
#define LAY_SHAPE_IT 4       /* repairs that also lower distorted prisms (their
                                limit shape may stay below LAY_JAC_MIN) */
#define LAY_END_LEAN 40.0    /* degrees: the lean of a crease column next to a
                                closed ridge end (lay_end_leans; on the demo
                                28 left 2 faces skewed 4.19 at surface_size
                                0.09, 35 and 45 passed at 0.08-0.15) */
#define LAY_END_CREASE 30.0  /* degrees: the fold of a concave crease there */
#define LAY_PI 3.14159265358979323846

/* ---- series ---- */

static double lay_sum(double h0, double r, int32_t n)
{
    return r == 1 ? h0 * n : h0 * (pow(r, n) - 1) / (r - 1);
}

/* First height and ratio of a stack of total height T. */
static void lay_series(const lay_state *S, double T, double *h0, double *r)
{
    double lo = 1, hi = S->growth;
    int it;
    if (T > S->total * (1 + 1e-12) && S->L > 1) {
        /* taller than requested (only next to a taller prescribed column):
         * the growth raised, up to 3 times the requested one */
        lo = S->growth;
        hi = 3 * S->growth;
        if (lay_sum(S->h0, hi, S->L) < T) {
            *r = hi;
            *h0 = T / lay_sum(1, hi, S->L);
            return;
        }
        for (it = 0; it < 100; it++) {
            double m = 0.5 * (lo + hi);
            if (lay_sum(S->h0, m, S->L) > T)
                hi = m;
            else
                lo = m;
        }
        *h0 = S->h0;
        *r = 0.5 * (lo + hi);
        return;
    }
    if (T >= S->total) {
        *h0 = S->h0;
        *r = S->growth;
        return;
    }
    if (T <= S->h0 * S->L) {
        *h0 = T / S->L;
        *r = 1;
        return;
    }
    for (it = 0; it < 100; it++) {
        double m = 0.5 * (lo + hi);
        if (lay_sum(S->h0, m, S->L) > T)
            hi = m;
        else
            lo = m;
    }
    *h0 = S->h0;
    *r = 0.5 * (lo + hi);
}

static void lay_positions(lay_state *S)
{
    int32_t c, k;
    memcpy(S->xyz, S->x, 3 * (size_t)S->nn * sizeof(double));
    for (c = 0; c < S->ncol; c++) {
        const double *p = S->x + 3 * S->col_node[c], *d = S->col_dir + 3 * c;
        const double *lean = S->col_lean ? S->col_lean + 3 * c : NULL;
        double h0, r, s = 0, h, s_top, s1;
        int q;
        lay_series(S, S->col_T[c], &h0, &r);
        h = s1 = h0 * S->col_scale[c];
        s_top = lay_sum(h, r, S->L);
        for (k = 1; k <= S->L; k++) {
            double *y = S->xyz + 3 * (size_t)lay_node(S, c, k);
            /* the first-height correction, fading out toward the top */
            double w = S->L > 1 ? h0 * (double)(S->L - k) / (double)(S->L - 1) : h0, sk;
            s += h;
            h *= r;
            sk = S->pin ? lay_pin_profile(S, c, k, s, s_top) : s;
            for (q = 0; q < 3; q++)
                y[q] = p[q] + sk * d[q] + (S->col_fix ? w * S->col_fix[3 * c + q] : 0) +
                       (lean ? (s - s1) * lean[q] : 0);
            if (S->sym_axis >= 0 && S->border[S->col_node[c]])
                y[S->sym_axis] = S->sym_value;
        }
    }
    lay_pin_place(S);
    lay_place_tents(S);
}

/* Probe positions: every column at uniform steps of the first height, for
 * orienting new cells and finding the open faces. */
int lay_probe(lay_state *S)
{
    int32_t c, k;
    int q;
    if (!S->xyz) {
        S->ntot = S->nn + S->ncol * S->L + S->ntent;
        S->xyz = (double *)gr_alloc(S->ctx, 3 * (size_t)S->ntot, sizeof(double));
        if (!S->xyz)
            return GR_ENOMEM;
    }
    memcpy(S->xyz, S->x, 3 * (size_t)S->nn * sizeof(double));
    for (c = 0; c < S->ncol; c++) {
        const double *p = S->x + 3 * S->col_node[c], *d = S->col_dir + 3 * c;
        for (k = 1; k <= S->L; k++) {
            double *y = S->xyz + 3 * (size_t)lay_node(S, c, k);
            for (q = 0; q < 3; q++)
                y[q] = p[q] + k * S->h0 * d[q];
            if (S->sym_axis >= 0 && S->border[S->col_node[c]])
                y[S->sym_axis] = S->sym_value;
        }
    }
    lay_place_tents(S);
    return GR_OK;
}

/* ---- limits ---- */

typedef struct lay_ray {
    const lay_state *S;
    int32_t v;
    const double *p;
    double tmin;
} lay_ray;

static int lay_ray_visit(void *user, int32_t u)
{
    lay_ray *R = (lay_ray *)user;
    const int32_t *t = R->S->tri + 3 * u;
    double tr[9];
    gr_seg_hit hit;
    int k;
    if (t[0] == R->v || t[1] == R->v || t[2] == R->v)
        return 0;
    for (k = 0; k < 3; k++)
        memcpy(tr + 3 * k, R->S->x + 3 * t[k], 3 * sizeof(double));
    if (gr_seg_tri(R->p, R->p + 3, tr, &hit) != GR_SEG_MISS) {
        double d = 0;
        for (k = 0; k < 3; k++)
            d += (hit.xyz[k] - R->p[k]) * (hit.xyz[k] - R->p[k]);
        d = sqrt(d);
        if (d < R->tmin)
            R->tmin = d;
    }
    return 0;
}

typedef struct lay_gap_job {
    lay_state *S;
    const gr_octree *tree;
} lay_gap_job;

/* Columns [lo, hi): each writes its own col_T (any thread count gives the
 * same); the tree and the wall are only read. */
static void lay_gap_part(void *user, int32_t lo, int32_t hi)
{
    const lay_gap_job *j = (const lay_gap_job *)user;
    lay_state *S = j->S;
    int32_t c;
    for (c = lo; c < hi; c++) {
        double pq[6], len = 2.5 * S->col_scale[c] * S->total;
        lay_ray R;
        int k;
        R.S = S;
        R.v = S->col_node[c];
        R.p = pq;
        R.tmin = HUGE_VAL;
        for (k = 0; k < 3; k++) {
            pq[k] = S->x[3 * R.v + k];
            pq[3 + k] = pq[k] + len * S->col_dir[3 * c + k];
        }
        gr_octree_segment_tris(j->tree, pq, pq + 3, lay_ray_visit, &R);
        if (R.tmin < HUGE_VAL) {
            double lim = LAY_GAP_SHARE * R.tmin / S->col_scale[c];
            if (lim < S->col_T[c])
                S->col_T[c] = lim;
        }
    }
}

/* Facing walls: the marching ray of each column against the wall (on two
 * threads: the rays are independent). */
static int lay_gap_limits(lay_state *S)
{
    gr_octree *tree;
    lay_gap_job j;
    GR_TRY(gr_octree_build_tris(S->ctx, S->x, S->tri, S->nf, &tree));
    j.S = S;
    j.tree = tree;
    gr_par_for(LAY_THREADS, S->ncol, LAY_GAP_GRAIN, lay_gap_part, &j);
    gr_octree_free(S->ctx, tree);
    return GR_OK;
}

/* Concave corners: neighbour columns whose directions converge. */
static void lay_converge_limits(lay_state *S)
{
    const int32_t *b = (const int32_t *)S->base.data;
    size_t nb = S->base.n / 6, i;
    int p, q, k;
    for (i = 0; i < nb; i++)
        for (p = 0; p < 6; p++)
            for (q = p + 1; q < 6; q++) {
                int32_t ci = b[6 * i + p], cj = b[6 * i + q];
                double e[3], w[3], ee = 0, ew = 0;
                if (ci < 0 || cj < 0 || S->col_node[ci] == S->col_node[cj])
                    continue;
                for (k = 0; k < 3; k++) {
                    e[k] = S->x[3 * S->col_node[ci] + k] - S->x[3 * S->col_node[cj] + k];
                    w[k] = S->col_scale[ci] * S->col_dir[3 * ci + k] -
                           S->col_scale[cj] * S->col_dir[3 * cj + k];
                    ee += e[k] * e[k];
                    ew += e[k] * w[k];
                }
                if (ew < 0) {
                    double smax = LAY_CONVERGE * ee / -ew;
                    if (smax < S->col_T[ci])
                        S->col_T[ci] = smax;
                    if (smax < S->col_T[cj])
                        S->col_T[cj] = smax;
                }
            }
}

/* T_i <= min(T_j + slope |x_i - x_j|, ratio T_j) over neighbour columns,
 * relaxed. */
static void lay_smooth_T(lay_state *S)
{
    const int32_t *b = (const int32_t *)S->base.data;
    size_t nb = S->base.n / 6, i;
    int pass, p, q, changed = 1;
    for (pass = 0; pass < 100 && changed; pass++) {
        changed = 0;
        for (i = 0; i < nb; i++)
            for (p = 0; p < 6; p++)
                for (q = 0; q < 6; q++) {
                    int32_t ci = b[6 * i + p], cj = b[6 * i + q];
                    const double *xi, *xj;
                    double d, lim;
                    if (p == q || ci < 0 || cj < 0 || lay_pinned(S, ci) >= 0)
                        continue;
                    xi = S->x + 3 * S->col_node[ci];
                    xj = S->x + 3 * S->col_node[cj];
                    d = sqrt((xi[0] - xj[0]) * (xi[0] - xj[0]) +
                             (xi[1] - xj[1]) * (xi[1] - xj[1]) +
                             (xi[2] - xj[2]) * (xi[2] - xj[2]));
                    lim = fmin(S->col_T[cj] + LAY_SLOPE * d, LAY_NBR_RATIO * S->col_T[cj]);
                    if (lim < S->col_T[ci] * (1 - 1e-12)) {
                        S->col_T[ci] = lim;
                        changed = 1;
                    }
                }
    }
}

/* ---- validity ---- */

typedef struct lay_isect {
    lay_state *S;
    const int32_t *tri;  /* wall then top */
    int32_t t;
    uint8_t *bad;
    int32_t nbad;
} lay_isect;

static void lay_mark_tri(lay_isect *I, int32_t u)
{
    lay_state *S = I->S;
    int k;
    for (k = 0; k < 3; k++) {
        int32_t c = u < S->nf ? S->corner_col[3 * u + k] : lay_col_of(S, I->tri[3 * u + k]);
        if (c >= 0 && !I->bad[c]) {
            I->bad[c] = 1;
            I->nbad++;
        }
    }
}

static int lay_isect_visit(void *user, int32_t u)
{
    lay_isect *I = (lay_isect *)user;
    if (u == I->t || (u >= I->S->nf && u < I->t))
        return 0;
    if (gr_tri_pair_improper(I->S->xyz, I->tri + 3 * I->t, I->tri + 3 * u)) {
        if (!I->bad) {
            I->nbad = 1; /* a probe: some pair of t is improper */
            return 1;
        }
        lay_mark_tri(I, I->t);
        lay_mark_tri(I, u);
    }
    return 0;
}

static void lay_isect_query(const gr_octree *tree, lay_isect *I)
{
    const double *x = I->S->xyz;
    const int32_t *v = I->tri + 3 * I->t;
    double lo[3], hi[3];
    int k, j;
    for (j = 0; j < 3; j++) {
        lo[j] = hi[j] = x[3 * v[0] + j];
        for (k = 1; k < 3; k++) {
            double y = x[3 * v[k] + j];
            lo[j] = fmin(lo[j], y);
            hi[j] = fmax(hi[j], y);
        }
    }
    gr_octree_box_tris(tree, lo, hi, lay_isect_visit, I);
}

typedef struct lay_isect_job {
    lay_state *S;
    const int32_t *tri;
    const gr_octree *tree;
    uint8_t *hit; /* per top triangle: 1 when one of its pairs is improper */
} lay_isect_job;

/* Probes of top triangles nf + [lo, hi): each writes only its own hit. */
static void lay_isect_part(void *user, int32_t lo, int32_t hi)
{
    const lay_isect_job *j = (const lay_isect_job *)user;
    lay_isect I;
    int32_t i;
    I.S = j->S;
    I.tri = j->tri;
    I.bad = NULL;
    for (i = lo; i < hi; i++) {
        I.t = j->S->nf + i;
        I.nbad = 0;
        lay_isect_query(j->tree, &I);
        j->hit[i] = (uint8_t)I.nbad;
    }
}

/* Top triangles against the wall and the top: probes on two threads find
 * the triangles with an improper pair (nearly always none); only those
 * are queried again, in order, to mark their columns as before. */
static int lay_check_surface(lay_state *S, uint8_t *bad, int32_t *nbad)
{
    int32_t ntop = (int32_t)(S->top.n / 3), nt = S->nf + ntop, i;
    int32_t *tri = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)nt, sizeof(int32_t));
    uint8_t *hit = (uint8_t *)gr_alloc(S->ctx, (size_t)ntop + 1, 1);
    gr_octree *tree = NULL;
    lay_isect I;
    lay_isect_job j;
    int rc = tri && hit ? GR_OK : GR_ENOMEM;
    if (rc == GR_OK) {
        memcpy(tri, S->tri, 3 * (size_t)S->nf * sizeof(int32_t));
        memcpy(tri + 3 * (size_t)S->nf, S->top.data, 3 * (size_t)ntop * sizeof(int32_t));
        rc = gr_octree_build_tris(S->ctx, S->xyz, tri, nt, &tree);
    }
    if (rc == GR_OK) {
        j.S = S;
        j.tri = tri;
        j.tree = tree;
        j.hit = hit;
        gr_par_for(LAY_THREADS, ntop, LAY_ISECT_GRAIN, lay_isect_part, &j);
        I.S = S;
        I.tri = tri;
        I.bad = bad;
        I.nbad = 0;
        for (i = 0; i < ntop; i++)
            if (hit[i]) {
                I.t = S->nf + i;
                lay_isect_query(tree, &I);
            }
        *nbad += I.nbad;
    }
    gr_octree_free(S->ctx, tree);
    gr_free(S->ctx, tri);
    gr_free(S->ctx, hit);
    return rc;
}

static int32_t lay_wall_node(const lay_state *S, int32_t v)
{
    int32_t c = lay_col_of(S, v);
    return c < 0 ? v : c < S->ncol ? S->col_node[c] : -1;
}

static void lay_check_kind(lay_state *S, int kind, const gr_vec *cells, uint8_t *bad,
                           int32_t *nbad, int32_t *ninv)
{
    int nv = kind == GR_TET ? 4 : kind == GR_PYR ? 5 : 6;
    size_t n = cells->n / (size_t)nv, i;
    const int32_t *c = (const int32_t *)cells->data;
    int k;
    for (i = 0; i < n; i++) {
        if (gr_elem_positive(kind, S->xyz, c + nv * i))
            continue;
        if ((*ninv)++ == 0) {
            const int32_t *q = c + nv * i;
            gr_log(S->ctx, GR_LOG_DEBUG,
                   "layers: inverted %s (%d %d %d %d %d %d) on wall nodes %d %d %d %d %d %d",
                   kind == GR_TET ? "tetrahedron" : kind == GR_PYR ? "pyramid" : "prism",
                   (int)q[0], (int)q[1], (int)q[2], (int)q[3], nv > 4 ? (int)q[4] : -1,
                   nv > 5 ? (int)q[5] : -1, (int)lay_wall_node(S, q[0]),
                   (int)lay_wall_node(S, q[1]), (int)lay_wall_node(S, q[2]),
                   (int)lay_wall_node(S, q[3]), nv > 4 ? (int)lay_wall_node(S, q[4]) : -1,
                   nv > 5 ? (int)lay_wall_node(S, q[5]) : -1);
        }
        for (k = 0; k < nv; k++) {
            int32_t col = lay_col_of(S, c[nv * i + k]);
            if (col >= 0 && !bad[col]) {
                bad[col] = 1;
                (*nbad)++;
            }
        }
    }
}

/* ---- prism shape ---- */

static double lay_det(const double *v, const double *a, const double *b, const double *c)
{
    double u[3], w[3], z[3];
    int k;
    for (k = 0; k < 3; k++) {
        u[k] = a[k] - v[k];
        w[k] = b[k] - v[k];
        z[k] = c[k] - v[k];
    }
    return u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) +
           u[2] * (w[0] * z[1] - w[1] * z[0]);
}

/* Smallest corner Jacobian of a prism over the mean of its six. */
static double lay_prism_ratio(const double *xyz, const int32_t *p)
{
    double mean = 0, mn = HUGE_VAL;
    int k;
    for (k = 0; k < 6; k++) {
        const int8_t *t = gr_elem_corner_tab[GR_PRI][k];
        double j = lay_det(xyz + 3 * (size_t)p[t[0]], xyz + 3 * (size_t)p[t[1]],
                           xyz + 3 * (size_t)p[t[2]], xyz + 3 * (size_t)p[t[3]]);
        mean += j / 6;
        mn = fmin(mn, j);
    }
    return mean > 0 ? mn / mean : 0;
}

double lay_jac_ratio(const lay_state *S)
{
    const int32_t *p = (const int32_t *)S->pri.data;
    size_t n = S->pri.n / 6, i, wi = 0;
    double worst = 1;
    for (i = 0; i < n; i++) {
        double r = lay_prism_ratio(S->xyz, p + 6 * i);
        if (r < worst) {
            worst = r;
            wi = i;
        }
    }
    if (n) {
        const double *x = S->xyz + 3 * (size_t)p[6 * wi];
        gr_log(S->ctx, GR_LOG_DEBUG, "layers: worst prism %d (Jacobian ratio %.3f) at %g,%g,%g",
               (int)wi, worst, x[0], x[1], x[2]);
    }
    return worst;
}

static double lay_prism_corner_sum(const double *xyz, const int32_t *p, double *mn)
{
    double sum = 0;
    int k;
    *mn = HUGE_VAL;
    for (k = 0; k < 6; k++) {
        const int8_t *t = gr_elem_corner_tab[GR_PRI][k];
        double j = lay_det(xyz + 3 * (size_t)p[t[0]], xyz + 3 * (size_t)p[t[1]],
                           xyz + 3 * (size_t)p[t[2]], xyz + 3 * (size_t)p[t[3]]);
        sum += j;
        *mn = fmin(*mn, j);
    }
    return sum;
}

/* The criterion, per stack: every prism's smallest corner Jacobian
 * over the mean corner Jacobian of all the prisms of its stack.  The
 * growth alone lowers it: the first prism of a right stack has the first
 * height over the mean layer height (0.67 with growth 1.2 and 5 layers,
 * 0.38 with 10), and the strips of a fan also widen with the height.
 * Index 0 of the figures: the wall faces' stacks (the first nf of S->stk),
 * 1: the fans' and caps' strips.  S->njac_low counts the prisms below
 * LAY_JAC_MIN by this ratio or by the prism's own mean. */
void lay_jac_stacks(lay_state *S)
{
    const int32_t *p = (const int32_t *)S->pri.data, *st = (const int32_t *)S->stk.data;
    size_t ns = S->stk.n, s, npri = S->pri.n / 6;
    int q;
    for (q = 0; q < 2; q++) {
        S->jac_stack[q] = 1;
        S->njac_low[q] = 0;
    }
    for (s = 0; s < ns; s++) {
        double *worst = S->jac_stack + (s >= (size_t)S->nf);
        int32_t *nlow = S->njac_low + (s >= (size_t)S->nf);
        size_t a = (size_t)st[s], b = s + 1 < ns ? (size_t)st[s + 1] : npri, i;
        double sum = 0, mn, mean;
        for (i = a; i < b; i++)
            sum += lay_prism_corner_sum(S->xyz, p + 6 * i, &mn);
        if (b <= a)
            continue;
        mean = sum / (6.0 * (double)(b - a));
        for (i = a; i < b; i++) {
            double own = lay_prism_corner_sum(S->xyz, p + 6 * i, &mn) / 6, r;
            r = mean > 0 ? mn / mean : 0;
            if (r < *worst) {
                const double *x = S->xyz + 3 * (size_t)p[6 * i];
                gr_log(S->ctx, GR_LOG_DEBUG, "layers: prism %d of stack %d (%d prisms) at "
                       "%g,%g,%g: corner Jacobian %.3f of the stack's mean, %.3f of its own",
                       (int)i, (int)s, (int)(b - a), x[0], x[1], x[2], r, own > 0 ? mn / own : 0);
            }
            *worst = fmin(*worst, r);
            *nlow += r < LAY_JAC_MIN || !(own > 0) || mn < LAY_JAC_MIN * own;
        }
    }
}

/* Prisms distorted below LAY_JAC_MIN whose shape depends on the heights
 * (not all at one wall node, where lowering cannot help). */
static void lay_check_shape(lay_state *S, uint8_t *bad, int32_t *nbad, int32_t *nshape)
{
    const int32_t *p = (const int32_t *)S->pri.data;
    size_t n = S->pri.n / 6, i;
    int k;
    for (i = 0; i < n; i++) {
        const int32_t *q = p + 6 * i;
        int32_t w0 = lay_wall_node(S, q[0]);
        int one = 1;
        for (k = 1; k < 6; k++)
            one &= lay_wall_node(S, q[k]) == w0;
        if (one || lay_prism_ratio(S->xyz, q) >= LAY_JAC_MIN)
            continue;
        (*nshape)++;
        for (k = 0; k < 6; k++) {
            int32_t col = lay_col_of(S, q[k]);
            if (col >= 0 && !bad[col]) {
                bad[col] = 1;
                (*nbad)++;
            }
        }
    }
}

/* ---- figures ---- */

/* nreduced: the wall faces without a full prism stack, those whose stack
 * height was reduced (S->nlowered) and those at ridge ends, whose layers
 * are pyramids and tetrahedra (S->nsplit); the full-stack first-height
 * figure is over the others. */
static void lay_figures(lay_state *S, int32_t *nreduced, double *fh_ok)
{
    int32_t f, nred = 0, nok = 0, nok_full = 0;
    int k;
    S->nlowered = S->nsplit = 0;
    for (f = 0; f < S->nf; f++) {
        const int32_t *cc = S->corner_col + 3 * f;
        const double *a = S->x + 3 * S->tri[3 * f], *n = S->fn + 3 * f;
        double cen[3] = {0, 0, 0}, h;
        int red = 0;
        for (k = 0; k < 3; k++) {
            const double *y = S->xyz + 3 * (size_t)(lay_closed_end(S, S->tri[3 * f + k])
                                                        ? S->tri[3 * f + k]
                                                        : lay_node(S, cc[k], 1));
            cen[0] += y[0] / 3;
            cen[1] += y[1] / 3;
            cen[2] += y[2] / 3;
            /* prescribed columns are the retained stacks, not reduced here;
             * the blend toward their lengths moves the free ones near them
             * by the differences of the step scales (0.5% on a sphere) */
            if (lay_pinned(S, cc[k]) < 0 &&
                S->col_T[cc[k]] < S->total * (1 - (S->pin && S->pin_src[cc[k]] >= 0 ? 1e-2
                                                                                    : 1e-9)))
                red = 1;
        }
        h = fabs((cen[0] - a[0]) * n[0] + (cen[1] - a[1]) * n[1] + (cen[2] - a[2]) * n[2]);
        S->nlowered += red;
        for (k = 0; S->ridge_end && k < 3; k++)
            if (S->ridge_end[S->tri[3 * f + k]]) {
                S->nsplit++;
                red = 1;
                break;
            }
        nred += red;
        nok += fabs(h - S->h0) <= 0.01 * S->h0;
        nok_full += !red && fabs(h - S->h0) <= 0.01 * S->h0;
    }
    *nreduced = nred;
    *fh_ok = S->nf ? (double)nok / (double)S->nf : 1;
    S->fh_ok_full = S->nf > nred ? (double)nok_full / (double)(S->nf - nred) : 1;
}

/* Drops column c's first-height correction; 0 if it had none. */
static int lay_unfix(lay_state *S, int32_t c)
{
    double *f = S->col_fix + 3 * c;
    if (f[0] == 0 && f[1] == 0 && f[2] == 0)
        return 0;
    f[0] = f[1] = f[2] = 0;
    return 1;
}

/* Columns (and tents) of top triangles that cross the wall or each other. */
int lay_top_crossings(lay_state *S, int32_t *nbad)
{
    uint8_t *bad = (uint8_t *)gr_calloc(S->ctx, (size_t)(S->ncol + S->ntent) + 1, 1);
    int rc;
    if (!bad)
        return GR_ENOMEM;
    *nbad = 0;
    rc = lay_check_surface(S, bad, nbad);
    gr_free(S->ctx, bad);
    return rc;
}

/* Corner of face f at node v. */
static int lay_corner_at(const lay_state *S, int32_t f, int32_t v)
{
    int k = 0;
    while (k < 2 && S->tri[3 * f + k] != v)
        k++;
    return k;
}

/* Leans at closed ridge ends (S->col_lean).  Round a closed end b the
 * faces' stacks are pyramids with their apex at b (lay_face_cells).
 * Across a concave crease b-x the pyramids of the two faces (b, x, y) and
 * (b, x, z) share the needles (b, X^k, X^k+1) up x's column, and y, z both
 * lie well up that column (the crease's faces fold toward it): the line
 * between the pyramids' centres crosses the needle's plane far from its
 * centre and across the needle, thinner than that offset (OpenFOAM's
 * skewness 4.09-4.37 > 4 on the demo at surface_size 0.09-0.13, at the
 * wing root's trailing edge).  Leaning x's layer nodes above the first
 * away from b along the wall (LAY_END_LEAN from the column, growing with
 * the height) turns the needles broadside to that line; the first layer,
 * and so the first height, stays.  Only columns of one direction, not
 * prescribed, across a crease folded by LAY_END_CREASE or more. */
static int lay_end_leans(lay_state *S)
{
    int32_t e;
    gr_free(S->ctx, S->col_lean);
    S->col_lean = NULL;
    for (e = 0; S->close_ends && e < S->ne; e++) {
        int32_t b = S->edge[2 * e], x = S->edge[2 * e + 1], f0 = S->edge_face[2 * e];
        int32_t f1 = S->edge_face[2 * e + 1], c, z;
        const double *n0, *n1, *d;
        double t[3], td = 0, side = 0, l;
        int k;
        if (f1 < 0 || lay_closed_end(S, b) == lay_closed_end(S, x))
            continue;
        if (lay_closed_end(S, x)) {
            x = b;
            b = S->edge[2 * e + 1];
        }
        c = S->corner_col[3 * f0 + lay_corner_at(S, f0, x)];
        if (c != S->corner_col[3 * f1 + lay_corner_at(S, f1, x)] || lay_pinned(S, c) >= 0 ||
            (S->ridge_end && S->ridge_end[x]))
            continue;
        n0 = S->fn + 3 * f0;
        n1 = S->fn + 3 * f1;
        z = S->tri[3 * f1 + (lay_corner_at(S, f1, x) + 1) % 3];
        if (z == b)
            z = S->tri[3 * f1 + (lay_corner_at(S, f1, x) + 2) % 3];
        for (k = 0; k < 3; k++)
            side += (S->x[3 * z + k] - S->x[3 * x + k]) * n0[k];
        if (side <= 0 || n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2] >
                             cos(LAY_END_CREASE * LAY_PI / 180))
            continue; /* convex, or not folded enough to be a crease */
        if (!S->col_lean) {
            S->col_lean = (double *)gr_calloc(S->ctx, 3 * (size_t)S->ncol + 3, sizeof(double));
            if (!S->col_lean)
                return GR_ENOMEM;
        }
        d = S->col_dir + 3 * c;
        for (k = 0; k < 3; k++) {
            t[k] = S->x[3 * x + k] - S->x[3 * b + k];
            td += t[k] * d[k];
        }
        for (k = 0; k < 3; k++)
            t[k] -= td * d[k];
        l = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        for (k = 0; k < 3 && l > 0; k++)
            S->col_lean[3 * c + k] += tan(LAY_END_LEAN * LAY_PI / 180) * t[k] / l;
    }
    return GR_OK;
}

int lay_heights(lay_state *S, int32_t *nreduced, double *fh_ok, double *jac_ratio)
{
    uint8_t *bad;
    int32_t it, nbad = 1, ninv = 0, nshape = 0, c;
    int rc = GR_OK;
    bad = (uint8_t *)gr_calloc(S->ctx, (size_t)(S->ncol + S->ntent) + 1, 1);
    if (!bad) {
        gr_free(S->ctx, bad);
        return GR_ENOMEM;
    }
    lay_pin_T(S, 1);
    rc = lay_end_leans(S);
    if (!rc)
        rc = lay_gap_limits(S);
    if (!rc) {
        lay_converge_limits(S);
        lay_pin_T(S, 0);
        lay_smooth_T(S);
    }
    for (it = 0; !rc && it < LAY_MAXIT; it++) {
        lay_positions(S);
        memset(bad, 0, (size_t)(S->ncol + S->ntent));
        nbad = ninv = nshape = 0;
        lay_check_kind(S, GR_PRI, &S->pri, bad, &nbad, &ninv);
        lay_check_kind(S, GR_PYR, &S->pyr, bad, &nbad, &ninv);
        lay_check_kind(S, GR_TET, &S->tet, bad, &nbad, &ninv);
        if (it < LAY_SHAPE_IT)
            lay_check_shape(S, bad, &nbad, &nshape);
        rc = lay_check_surface(S, bad, &nbad);
        if (rc || nbad == 0)
            break;
        for (c = 0; c < S->ncol; c++)
            if (bad[c] && S->col_fix && lay_unfix(S, c))
                continue; /* first without its first-height correction */
            else if (bad[c] && lay_pinned(S, c) < 0)
                S->col_T[c] *= LAY_CUT;
        for (c = 0; c < S->ntent; c++)
            if (bad[S->ncol + c])
                S->tent_h[c] *= LAY_CUT; /* a tent in the way: lower it */
        lay_smooth_T(S);
        gr_log(S->ctx, GR_LOG_DEBUG,
               "layers: repair %d: %d columns lowered (%d inverted cells, %d distorted prisms)",
               (int)it, (int)nbad, (int)ninv, (int)nshape);
    }
    if (!rc && nbad) {
        int32_t first;
        for (c = 0; c < S->ncol && !bad[c]; c++)
            ;
        first = c;
        /* a prescribed one among them first: it cannot be lowered */
        for (c = first; c < S->ncol && !(bad[c] && lay_pinned(S, c) >= 0); c++)
            ;
        if (c == S->ncol)
            c = first;
        if (c == S->ncol) { /* only tents: a column under the first one */
            int32_t t;
            for (t = 0; t + 1 < S->ntent && !bad[S->ncol + t]; t++)
                ;
            c = S->tent_edge[t] >= 0
                    ? S->corner_col[3 * S->edge_face[2 * S->tent_edge[t]]]
                    : ((const int32_t *)S->caps.data)[-S->tent_edge[t]]; /* the centre column */
        }
        rc = gr_error(S->ctx, GR_EFAIL,
                      "layers: %d columns still fold or cross after %d repairs, e.g. at wall "
                      "node %d (%g,%g,%g)%s%s",
                      (int)nbad, LAY_MAXIT, (int)S->col_node[c], S->x[3 * S->col_node[c]],
                      S->x[3 * S->col_node[c] + 1], S->x[3 * S->col_node[c] + 2],
                      lay_pinned(S, c) >= 0 ? ", a prescribed column (the cells beside it "
                                              "fold however the free columns are lowered)"
                                            : "",
                      ninv > 0 ? "; cells there stay inverted however low the layers: their "
                                 "marching directions, not the heights (another convex_angle "
                                 "changes which ridges get fans)"
                               : "");
    }
    if (!rc) {
        lay_figures(S, nreduced, fh_ok);
        *jac_ratio = lay_jac_ratio(S);
        lay_jac_stacks(S);
    }
    gr_free(S->ctx, bad);
    return rc;
}
