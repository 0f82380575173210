/* aft_repair.c - closing a front whose faces are all stuck.
 *
 * Repair: remove the tetrahedra that touch a node of a stuck face (and
 * `layers` rings around them, growing with the round), which gives the
 * front a larger, different cavity to advance into again.  Boundary faces
 * are never removed: they simply return to the front.  From round
 * AFT_WIDE_ROUND on, the repair star-fills the cavity it opened, wide:
 * pockets of any size (their kernel point from a small simplex, not every
 * four faces), grown across any face that hides it: thin shapes under
 * coarse faces (a plate 1/40 of its faces thick, a coarse wing) leave the
 * front no room for a new point, and their cavity is the whole shape.
 *
 * Star fill (last resort): a closed front component that is star-shaped is
 * filled by the cone from a kernel point: one of its own nodes that sees
 * every other face of it strictly from the inner side, or a new point: the
 * Chebyshev centre of the inner half-spaces of its faces (the cyclic
 * projection used before did not converge on thin kernels, such as the
 * pockets at a vortex generator's trailing edge).  Every cone tetrahedron is checked
 * like any other (aft_valid.c) before the cone is built, so a component
 * with other front parts inside it is refused. */
#include "vol/aft.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"
#include "geom/measure.h"

/* The nodes of the stuck faces.  When none is on the front any more (the
 * star fill's last pocket growth removed the tetrahedra behind them: its
 * new faces wait in the queue, and the front only rebuilt what it had,
 * stuck again in the same place at every round: a box of 12 triangles
 * filled at size 0.025, 40 rounds on one 18-face pocket), the nodes of
 * those stuck faces and of every face on the front. */
static int aft_mark_stuck_nodes(gr_aft *a, unsigned char *in)
{
    size_t i;
    int any = 0;
    for (i = 0; i < a->stuck.n; i++) {
        const int32_t *v = AFT_F(a, GR_VEC_AT(&a->stuck, int32_t, i))->v;
        if (v[0] < 0)
            continue;
        in[v[0]] = in[v[1]] = in[v[2]] = 1;
        any = 1;
    }
    if (any)
        return 1;
    for (i = 0; i < a->stuck.n; i++) {
        const int32_t *v = AFT_F(a, GR_VEC_AT(&a->stuck, int32_t, i))->v;
        in[-1 - v[0]] = in[v[1]] = in[v[2]] = 1; /* a dead face keeps -1 - its node */
        any = 1;
    }
    for (i = 0; i < a->fcap; i++)
        if (a->fslot[i].k[0] >= 0) {
            const int32_t *k = a->fslot[i].k;
            in[k[0]] = in[k[1]] = in[k[2]] = 1;
            any = 1;
        }
    return any;
}

/* Grow the node set by one ring of tetrahedra; mark those tetrahedra. */
static void aft_ring(gr_aft *a, unsigned char *in, unsigned char *del)
{
    size_t ntet = a->tet.n / 4, t;
    for (t = 0; t < ntet; t++) {
        const int32_t *v = AFT_T(a, t);
        if (v[0] < 0 || del[t])
            continue;
        if (in[v[0]] == 1 || in[v[1]] == 1 || in[v[2]] == 1 || in[v[3]] == 1)
            del[t] = 1;
    }
    for (t = 0; t < ntet; t++) {
        const int32_t *v = AFT_T(a, t);
        int k;
        if (del[t] == 1) {
            for (k = 0; k < 4; k++)
                if (!in[v[k]])
                    in[v[k]] = 2; /* joins at the next ring */
            del[t] = 2;
        }
    }
    for (t = 0; t < AFT_NNODE(a); t++)
        if (in[t] == 2)
            in[t] = 1;
}

int gr_aft_requeue_stuck(gr_aft *a)
{
    size_t i;
    for (i = 0; i < a->stuck.n; i++) {
        int32_t f = GR_VEC_AT(&a->stuck, int32_t, i);
        if (AFT_F(a, f)->v[0] < 0)
            continue;
        AFT_F(a, f)->tries = 0;
        GR_TRY(gr_aft_push(a, f));
    }
    a->stuck.n = 0;
    return GR_OK;
}

static int aft_star_fill_mode(gr_aft *a, int wide, int32_t *nfilled, int32_t *npartial);

/* From this round on the repair star-fills the cavity it opens, wide
 * (aft_fill_one): thin shapes (a 0.0125 plate under 0.5 faces, a coarse
 * wing) leave the front no room for a new point, and their stuck part
 * spans the whole shape, more than AFT_CHEB_MAX faces. */
#define AFT_WIDE_ROUND 2

int gr_aft_repair(gr_aft *a, int32_t round)
{
    size_t nnode = AFT_NNODE(a), ntet = a->tet.n / 4, t;
    unsigned char *in = (unsigned char *)gr_calloc(a->ctx, nnode + 1, 1);
    unsigned char *del = (unsigned char *)gr_calloc(a->ctx, ntet + 1, 1);
    int layers = 1 + round / 3, l, rc = GR_OK;
    if (!in || !del) {
        gr_free(a->ctx, in);
        gr_free(a->ctx, del);
        return GR_ENOMEM;
    }
    if (layers > 8)
        layers = 8;
    if (aft_mark_stuck_nodes(a, in))
        for (l = 0; l < layers; l++)
            aft_ring(a, in, del);
    for (t = 0; t < ntet && rc == GR_OK; t++)
        if (del[t])
            rc = gr_aft_remove_tet(a, (int32_t)t);
    gr_free(a->ctx, in);
    gr_free(a->ctx, del);
    a->nretries++;
    GR_TRY(rc);
    if (round >= AFT_WIDE_ROUND) {
        int32_t nfill, npart;
        GR_TRY(aft_star_fill_mode(a, 1, &nfill, &npart));
        gr_log(a->ctx, GR_LOG_DEBUG,
               "gr_tet_fill: repair %d: wide star fill: %d pockets filled, %d grown, %d faces "
               "left",
               (int)round, (int)nfill, (int)npart, (int)a->nalive);
    }
    return gr_aft_requeue_stuck(a);
}

/* ---------------- star fill ---------------- */

static int aft_id_cmp(const void *x, const void *y)
{
    int32_t u = *(const int32_t *)x, w = *(const int32_t *)y;
    return (u > w) - (u < w);
}

static int32_t aft_uf_find(int32_t *p, int32_t x)
{
    while (p[x] != x) {
        p[x] = p[p[x]];
        x = p[x];
    }
    return x;
}

/* Live faces into comp order: faces[] grouped by component, start[]. */
static int aft_components(gr_aft *a, gr_vec *faces, gr_vec *start)
{
    gr_hash eh;
    size_t i, n;
    int32_t *par = NULL, *root = NULL;
    int rc;
    faces->n = start->n = 0;
    /* the live faces from the face hash (the face array holds every face
     * ever made: 20 or more times as many), in increasing id */
    for (i = 0; i < a->fcap; i++)
        if (a->fslot[i].k[0] >= 0)
            GR_TRY(gr_vec_push_i32(a->ctx, faces, a->fslot[i].f));
    n = faces->n;
    qsort(faces->data, n, sizeof(int32_t), aft_id_cmp);
    GR_TRY(gr_hash_init(a->ctx, &eh, 2, 3 * n));
    par = (int32_t *)gr_alloc(a->ctx, n + 1, sizeof *par);
    root = (int32_t *)gr_alloc(a->ctx, n + 1, sizeof *root);
    rc = par && root ? GR_OK : GR_ENOMEM;
    for (i = 0; i < n && rc == GR_OK; i++)
        par[i] = (int32_t)i;
    for (i = 0; i < n && rc == GR_OK; i++) {
        const int32_t *v = AFT_F(a, GR_VEC_AT(faces, int32_t, i))->v;
        int k;
        for (k = 0; k < 3 && rc == GR_OK; k++) {
            int32_t e[2], old;
            e[0] = v[k];
            e[1] = v[(k + 1) % 3];
            rc = gr_hash_put(a->ctx, &eh, e, (int32_t)i, &old);
            if (rc == GR_OK && old >= 0)
                par[aft_uf_find(par, (int32_t)i)] = aft_uf_find(par, old);
        }
    }
    if (rc == GR_OK) {
        /* counting sort of the faces by root */
        int32_t *cnt = root, *tmp;
        for (i = 0; i <= n; i++)
            cnt[i] = 0;
        for (i = 0; i < n; i++)
            cnt[aft_uf_find(par, (int32_t)i)]++;
        tmp = (int32_t *)gr_alloc(a->ctx, n + 1, sizeof *tmp);
        rc = tmp ? GR_OK : GR_ENOMEM;
        if (rc == GR_OK) {
            int32_t s = 0;
            for (i = 0; i < n && rc == GR_OK; i++)
                if (cnt[i] > 0) {
                    int32_t c = cnt[i];
                    rc = gr_vec_push_i32(a->ctx, start, s);
                    cnt[i] = s;
                    s += c;
                }
            if (rc == GR_OK)
                rc = gr_vec_push_i32(a->ctx, start, s);
            for (i = 0; i < n && rc == GR_OK; i++)
                tmp[cnt[aft_uf_find(par, (int32_t)i)]++] = GR_VEC_AT(faces, int32_t, i);
            if (rc == GR_OK)
                memcpy(faces->data, tmp, n * sizeof *tmp);
            gr_free(a->ctx, tmp);
        }
    }
    gr_free(a->ctx, par);
    gr_free(a->ctx, root);
    gr_hash_free(a->ctx, &eh);
    return rc;
}

static int aft_has(const int32_t *v, int32_t x)
{
    return v[0] == x || v[1] == x || v[2] == x;
}

/* Is the cone from node k over faces f[0..n) (skipping faces of k) valid? */
static int aft_cone_ok(gr_aft *a, const int32_t *f, int32_t n, int32_t k, int *ok)
{
    int32_t i;
    *ok = 0;
    for (i = 0; i < n; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        if (aft_has(v, k))
            continue;
        if (!(gr_orient3d(AFT_X(a, v[0]), AFT_X(a, v[1]), AFT_X(a, v[2]), AFT_X(a, k)) < 0))
            return GR_OK;
    }
    for (i = 0; i < n; i++) {
        int32_t t[4], j, q;
        double lo[3], hi[3];
        memcpy(t, AFT_F(a, f[i])->v, 3 * sizeof(int32_t));
        if (aft_has(t, k))
            continue;
        t[3] = k;
        for (j = 0; j < 3; j++) {
            lo[j] = hi[j] = AFT_X(a, k)[j];
            for (q = 0; q < 3; q++) {
                double x = AFT_X(a, t[q])[j];
                if (x < lo[j]) lo[j] = x;
                if (x > hi[j]) hi[j] = x;
            }
        }
        GR_TRY(gr_aft_query(a, lo, hi));
        if (!gr_aft_tet_valid(a, t, f[i]))
            return GR_OK;
    }
    *ok = 1;
    return GR_OK;
}

static int aft_cone_build(gr_aft *a, const int32_t *f, int32_t n, int32_t k)
{
    int32_t i, *t4 = (int32_t *)gr_alloc(a->ctx, 4 * (size_t)n + 4, sizeof(int32_t));
    int32_t m = 0;
    int rc = GR_OK;
    if (!t4)
        return GR_ENOMEM;
    for (i = 0; i < n; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        if (aft_has(v, k))
            continue;
        memcpy(t4 + 4 * m, v, 3 * sizeof(int32_t));
        t4[4 * m + 3] = k;
        m++;
    }
    for (i = 0; i < m && rc == GR_OK; i++)
        rc = gr_aft_add_tet(a, t4 + 4 * i);
    gr_free(a->ctx, t4);
    return rc;
}

/* The Chebyshev centre of the inner half-spaces of faces f[0..n): the
 * point x farthest inside all of them (max t with n_i . x - d_i >= t, unit
 * inner normals n_i).  A small linear program in (x, t): its optimum is a
 * vertex where four constraints are tight, so every four faces are tried
 * (n <= AFT_CHEB_MAX).  Floating point: the cone from x is then checked
 * exactly.  *depth: how far inside the worst face (<= 0: no kernel, x is
 * then the point that is outside all faces by the least).  0: none found. */
#define AFT_CHEB_MAX 28

static int aft_solve4(double A[4][5], double x[4])
{
    int i, j, k;
    for (k = 0; k < 4; k++) {
        int piv = k;
        for (i = k + 1; i < 4; i++)
            if (fabs(A[i][k]) > fabs(A[piv][k]))
                piv = i;
        if (!(fabs(A[piv][k]) > 1e-12))
            return 0;
        if (piv != k)
            for (j = 0; j < 5; j++) {
                double s = A[k][j];
                A[k][j] = A[piv][j];
                A[piv][j] = s;
            }
        for (i = k + 1; i < 4; i++) {
            double m = A[i][k] / A[k][k];
            for (j = k; j < 5; j++)
                A[i][j] -= m * A[k][j];
        }
    }
    for (k = 3; k >= 0; k--) {
        double s = A[k][4];
        for (j = k + 1; j < 4; j++)
            s -= A[k][j] * x[j];
        x[k] = s / A[k][k];
    }
    return 1;
}

/* The vertex where the 4 planes id[] of pl are tight (x[3]: its t), when
 * it beats *best and every plane holds it (then *best = x[3], p set). */
static void aft_kernel_vertex(const double (*pl)[4], int32_t n, const int32_t id[4],
                              const double o[3], double scale, double *best, double p[3])
{
    double A[4][5], x[4], worst = HUGE_VAL;
    int32_t q, m;
    for (q = 0; q < 4; q++) {
        for (m = 0; m < 4; m++)
            A[q][m] = m < 3 ? pl[id[q]][m] : -1.0;
        A[q][4] = pl[id[q]][3];
    }
    if (!aft_solve4(A, x) || !(x[3] > *best))
        return;
    for (q = 0; q < n && worst >= x[3] - 1e-12; q++) {
        double s = pl[q][0] * x[0] + pl[q][1] * x[1] + pl[q][2] * x[2] - pl[q][3];
        if (s < worst)
            worst = s;
    }
    if (worst < x[3] - 1e-12)
        return;
    *best = x[3];
    for (m = 0; m < 3; m++)
        p[m] = o[m] + scale * x[m];
}

static void aft_cross3(const double *u, const double *w, double *c)
{
    c[0] = u[1] * w[2] - u[2] * w[1];
    c[1] = u[2] * w[0] - u[0] * w[2];
    c[2] = u[0] * w[1] - u[1] * w[0];
}

static double aft_dot3(const double *u, const double *w)
{
    return u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
}

/* Cramer's rule gives the t of planes i j k l as -num / den, with
 * den = -D(jkl) + D(ikl) - D(ijl) + D(ijk) (D: the determinant of three
 * normals) and num the same with each D times the fourth plane's offset;
 * for a fixed i j k both are a dot product with plane l plus a constant.
 * The point then solves planes i j k at t: x = (u0 + t u1) / D(ijk) (the
 * inverse from cross products).  About 30 operations against
 * aft_solve4's 150 and the whole scan: a vertex whose t is below the best
 * so far, or which is outside a plane, by more than AFT_CRAMER_SLACK
 * (relative) is passed over unsolved.  Only when |den| and |D(ijk)| are at
 * least AFT_CRAMER_DET: then the two ways of solving agree far closer
 * (see aft_kernel_skip), so the same vertices are solved and the same
 * best found: the same kernel point, bit for bit. */
#define AFT_CRAMER_DET 1e-3
#define AFT_CRAMER_SLACK 1e-6

/* Planes i j k of a kernel search, fixed for its innermost loop. */
typedef struct aft_kernel_ijk {
    double vd[3], vn[3], dijk; /* den = pl[l] . vd + dijk, num likewise */
    double u0[3], u1[3];       /* x = (u0 + t u1) / dijk */
} aft_kernel_ijk;

static void aft_kernel_prep(const double (*pl)[4], int32_t i, int32_t j, int32_t k,
                            const double cij[3], aft_kernel_ijk *c)
{
    double cjk[3], cik[3];
    int m;
    aft_cross3(pl[j], pl[k], cjk);
    aft_cross3(pl[i], pl[k], cik);
    c->dijk = aft_dot3(pl[i], cjk);
    for (m = 0; m < 3; m++) {
        c->vd[m] = -cjk[m] + cik[m] - cij[m];
        c->vn[m] = -pl[i][3] * cjk[m] + pl[j][3] * cik[m] - pl[k][3] * cij[m];
        c->u0[m] = pl[i][3] * cjk[m] - pl[j][3] * cik[m] + pl[k][3] * cij[m];
        c->u1[m] = cjk[m] - cik[m] + cij[m];
    }
}

/* 1 when the vertex of planes i j k and l surely is not solved to a new
 * best (its t is below best, or a plane leaves it out). */
static int aft_kernel_skip(const double (*pl)[4], int32_t n, const aft_kernel_ijk *c,
                           int32_t l, double best)
{
    double den = aft_dot3(pl[l], c->vd) + c->dijk, t, x[3], tol;
    int32_t q;
    int m;
    if (!(fabs(den) >= AFT_CRAMER_DET))
        return 0;
    t = -(aft_dot3(pl[l], c->vn) + pl[l][3] * c->dijk) / den;
    if (t + AFT_CRAMER_SLACK * (1.0 + fabs(t)) < best)
        return 1;
    if (!(fabs(c->dijk) >= AFT_CRAMER_DET))
        return 0;
    tol = 1.0 + fabs(t);
    for (m = 0; m < 3; m++) {
        x[m] = (c->u0[m] + t * c->u1[m]) / c->dijk;
        tol += fabs(x[m]);
    }
    tol *= AFT_CRAMER_SLACK;
    for (q = 0; q < n; q++)
        if (aft_dot3(pl[q], x) - pl[q][3] < t - tol)
            return 1;
    return 0;
}

/* The unit inner normal and offset of each face f[0..n) in unit
 * coordinates about o (the faces' mean node), scale: the unit.  0 when a
 * face has no normal. */
static int aft_kernel_planes(gr_aft *a, const int32_t *f, int32_t n, double (*pl)[4],
                             double o[3], double *scale)
{
    int32_t i, j, m;
    o[0] = o[1] = o[2] = 0;
    *scale = 0;
    for (i = 0; i < n; i++)
        for (j = 0; j < 3; j++)
            for (m = 0; m < 3; m++)
                o[m] += AFT_X(a, AFT_F(a, f[i])->v[j])[m] / (3.0 * n);
    for (i = 0; i < n; i++) { /* unit inner normal, offset, around o */
        const int32_t *v = AFT_F(a, f[i])->v;
        double x0[3], u[3], w[3], len;
        for (m = 0; m < 3; m++) {
            x0[m] = AFT_X(a, v[0])[m] - o[m];
            u[m] = AFT_X(a, v[1])[m] - AFT_X(a, v[0])[m];
            w[m] = AFT_X(a, v[2])[m] - AFT_X(a, v[0])[m];
            if (fabs(x0[m]) > *scale)
                *scale = fabs(x0[m]);
        }
        pl[i][0] = u[1] * w[2] - u[2] * w[1];
        pl[i][1] = u[2] * w[0] - u[0] * w[2];
        pl[i][2] = u[0] * w[1] - u[1] * w[0];
        len = sqrt(pl[i][0] * pl[i][0] + pl[i][1] * pl[i][1] + pl[i][2] * pl[i][2]);
        if (!(len > 0))
            return 0;
        for (m = 0; m < 3; m++)
            pl[i][m] /= len;
        pl[i][3] = pl[i][0] * x0[0] + pl[i][1] * x0[1] + pl[i][2] * x0[2];
    }
    if (!(*scale > 0))
        return 0;
    for (i = 0; i < n; i++)
        pl[i][3] /= *scale; /* unit coordinates */
    return 1;
}

/* The Chebyshev centre of many planes (a pocket of more than AFT_CHEB_MAX
 * faces): the dual of max t, n_i . x - d_i >= t, is min -sum d_i l_i over
 * l >= 0 with sum l_i n_i = 0 and sum l_i = 1, four equality rows that a
 * dense tableau simplex (two phases, Bland's rule: no cycling on the
 * degenerate rows) solves in a few dozen pivots; the primal optimum is
 * the vertex of the four planes of the final basis.  w: 5 (n + 5)
 * doubles.  0 when it finds none (the normals do not surround the
 * origin: an open pocket). */
#define AFT_LP_EPS 1e-11

static void aft_lp_pivot(double *T, size_t w, int r, size_t c, int32_t *basis)
{
    double pv = T[r * w + c];
    size_t j;
    int i;
    for (j = 0; j < w; j++)
        T[r * w + j] /= pv;
    for (i = 0; i < 5; i++) {
        double m = T[i * w + c];
        if (i == r || m == 0)
            continue;
        for (j = 0; j < w; j++)
            T[i * w + j] -= m * T[r * w + j];
    }
    basis[r] = (int32_t)c;
}

/* Bland's rule on cost row 4 over columns [0, ncol); 0 at the optimum,
 * 1 after a pivot, -1 unbounded. */
static int aft_lp_step(double *T, size_t w, size_t ncol, int32_t *basis)
{
    size_t c, rhs = w - 1;
    int r, best = -1;
    for (c = 0; c < ncol && !(T[4 * w + c] < -AFT_LP_EPS); c++)
        ;
    if (c == ncol)
        return 0;
    for (r = 0; r < 4; r++) {
        double q = T[r * w + c];
        if (!(q > AFT_LP_EPS))
            continue;
        if (best < 0)
            best = r;
        else {
            double x = T[r * w + rhs] / q, y = T[best * w + rhs] / T[best * w + c];
            if (x < y || (x == y && basis[r] < basis[best]))
                best = r;
        }
    }
    if (best < 0)
        return -1;
    aft_lp_pivot(T, w, best, c, basis);
    return 1;
}

static int aft_kernel_lp(const double (*pl)[4], int32_t n, double *T, double x[4])
{
    size_t w = (size_t)n + 5, c, it, maxit = 50 * (size_t)n + 100;
    int32_t basis[4];
    int r, q, st = 1;
    double A[4][5];
    memset(T, 0, 5 * w * sizeof(double));
    for (c = 0; c < (size_t)n; c++) {
        for (r = 0; r < 3; r++)
            T[r * w + c] = pl[c][r];
        T[3 * w + c] = 1;
    }
    for (r = 0; r < 4; r++) { /* artificials */
        T[r * w + (size_t)n + (size_t)r] = 1;
        basis[r] = n + r;
    }
    T[3 * w + w - 1] = 1;
    for (c = 0; c < w; c++) /* phase 1 costs, reduced: minus the column sums */
        if (c < (size_t)n || c == w - 1)
            T[4 * w + c] = -(T[c] + T[w + c] + T[2 * w + c] + T[3 * w + c]);
    for (it = 0; it < maxit && (st = aft_lp_step(T, w, (size_t)n, basis)) == 1; it++)
        ;
    if (st != 0 || T[4 * w + w - 1] < -1e-9)
        return 0; /* the artificials cannot all leave: no feasible dual */
    for (r = 0; r < 4; r++)
        if (basis[r] >= n) { /* an artificial left at zero: swap it out */
            for (c = 0; c < (size_t)n && !(fabs(T[r * w + c]) > 1e-9); c++)
                ;
            if (c == (size_t)n)
                return 0;
            aft_lp_pivot(T, w, r, c, basis);
        }
    for (c = 0; c < w; c++) /* phase 2: costs -d_i, reduced by the basis */
        T[4 * w + c] = c < (size_t)n ? -pl[c][3] : 0;
    for (r = 0; r < 4; r++) {
        double m = T[4 * w + (size_t)basis[r]];
        for (c = 0; c < w; c++)
            T[4 * w + c] -= m * T[r * w + c];
    }
    for (it = 0; it < maxit && (st = aft_lp_step(T, w, (size_t)n, basis)) == 1; it++)
        ;
    if (st != 0)
        return 0;
    for (r = 0; r < 4; r++) { /* the vertex of the basis' planes */
        for (q = 0; q < 4; q++)
            A[r][q] = q < 3 ? pl[basis[r]][q] : -1.0;
        A[r][4] = pl[basis[r]][3];
    }
    return aft_solve4(A, x);
}

/* wide (the repair's late rounds): a pocket of up to AFT_WIDE_MAX faces,
 * past AFT_CHEB_MAX by the simplex; otherwise by every four planes. */
#define AFT_WIDE_MAX 3000

static int aft_kernel_point(gr_aft *a, const int32_t *f, int32_t n, int wide, double p[3],
                            double *depth)
{
    double pl[AFT_CHEB_MAX][4], o[3], scale, best = -HUGE_VAL;
    int32_t i, j, k, l;
    if (n < 4 || n > (wide ? AFT_WIDE_MAX : AFT_CHEB_MAX))
        return 0;
    if (n > AFT_CHEB_MAX) {
        double(*pw)[4] = (double(*)[4])gr_alloc(a->ctx, (size_t)n, sizeof *pw);
        double *T = (double *)gr_alloc(a->ctx, 5 * ((size_t)n + 5), sizeof(double)), x[4];
        int found = 0;
        if (pw && T && aft_kernel_planes(a, f, n, pw, o, &scale) &&
            aft_kernel_lp((const double(*)[4])pw, n, T, x)) {
            double worst = HUGE_VAL;
            for (i = 0; i < n; i++) {
                double s = aft_dot3(pw[i], x) - pw[i][3];
                if (s < worst)
                    worst = s;
            }
            for (j = 0; j < 3; j++)
                p[j] = o[j] + scale * x[j];
            *depth = worst * scale;
            found = 1;
        }
        gr_free(a->ctx, pw);
        gr_free(a->ctx, T);
        return found;
    }
    if (!aft_kernel_planes(a, f, n, pl, o, &scale))
        return 0;
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            double cij[3];
            aft_cross3(pl[i], pl[j], cij);
            for (k = j + 1; k < n; k++) {
                aft_kernel_ijk c;
                aft_kernel_prep((const double(*)[4])pl, i, j, k, cij, &c);
                for (l = k + 1; l < n; l++) {
                    const int32_t id[4] = {i, j, k, l};
                    if (!aft_kernel_skip((const double(*)[4])pl, n, &c, l, best))
                        aft_kernel_vertex((const double(*)[4])pl, n, id, o, scale, &best, p);
                }
            }
        }
    *depth = best * scale;
    return best > -HUGE_VAL;
}

/* Signed distance of x from the plane of face f, inner side positive. */
static double aft_face_depth(gr_aft *a, int32_t f, const double x[3])
{
    const int32_t *v = AFT_F(a, f)->v;
    const double *x0 = AFT_X(a, v[0]), *x1 = AFT_X(a, v[1]), *x2 = AFT_X(a, v[2]);
    double n[3], len;
    gr_tri_normal(x0, x1, x2, n);
    len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0))
        return 0;
    return (n[0] * (x[0] - x0[0]) + n[1] * (x[1] - x0[1]) + n[2] * (x[2] - x0[2])) / len;
}

static double aft_comp_edge(gr_aft *a, const int32_t *f, int32_t n)
{
    double s = 0;
    int32_t i;
    for (i = 0; i < n; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        const double *x0 = AFT_X(a, v[0]), *x1 = AFT_X(a, v[1]);
        double e[3];
        e[0] = x1[0] - x0[0];
        e[1] = x1[1] - x0[1];
        e[2] = x1[2] - x0[2];
        s += sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    }
    return s / n;
}

static int aft_has4(const int32_t *t, int32_t x)
{
    return t[0] == x || t[1] == x || t[2] == x || t[3] == x;
}

/* The node-to-tet lists of the live tets (a->pt_*).  Tets are only ever
 * appended (a removed one keeps its slot, dead), so the lists stay right
 * but for the tets made since, which a search scans: they are kept from
 * one star fill to the next and built again when those are more than a
 * quarter of the listed ones (building them at each star fill cost more
 * than the searches). */
static void aft_node_tets_free(gr_aft *a)
{
    gr_free(a->ctx, a->pt_start);
    gr_free(a->ctx, a->pt_tet);
    a->pt_start = NULL;
    a->pt_tet = NULL;
}

static int aft_node_tets(gr_aft *a)
{
    size_t nn = AFT_NNODE(a), nt = a->tet.n / 4, t, v;
    size_t *start;
    int32_t *list;
    aft_node_tets_free(a);
    start = (size_t *)gr_calloc(a->ctx, nn + 2, sizeof(size_t));
    if (!start)
        return GR_ENOMEM;
    for (t = 0; t < nt; t++)
        if (AFT_T(a, t)[0] >= 0) {
            int k;
            for (k = 0; k < 4; k++)
                start[AFT_T(a, t)[k] + 2]++;
        }
    for (v = 2; v < nn + 2; v++)
        start[v] += start[v - 1];
    list = (int32_t *)gr_alloc(a->ctx, start[nn + 1] + 1, sizeof(int32_t));
    if (!list) {
        gr_free(a->ctx, start);
        return GR_ENOMEM;
    }
    for (t = 0; t < nt; t++)
        if (AFT_T(a, t)[0] >= 0) {
            int k;
            for (k = 0; k < 4; k++)
                list[start[AFT_T(a, t)[k] + 1]++] = (int32_t)t;
        }
    a->pt_start = start;
    a->pt_tet = list;
    a->pt_ntet = nt;
    a->pt_nnode = nn;
    return GR_OK;
}

/* The tets that may hold one of the nb blocking faces, in increasing id:
 * the listed ones at each face's first node, then those made since the
 * lists that have such a node (node marks). */
static int aft_block_tets(gr_aft *a, int32_t (*block)[3], size_t nb, gr_vec *out)
{
    size_t b, t, i, m = 0, ntet = a->tet.n / 4;
    unsigned char *mark;
    int32_t *c;
    int rc = GR_OK;
    out->n = 0;
    if (!a->pt_start || ntet - a->pt_ntet > a->pt_ntet / 4)
        GR_TRY(aft_node_tets(a));
    mark = (unsigned char *)gr_calloc(a->ctx, AFT_NNODE(a) + 1, 1);
    if (!mark)
        return GR_ENOMEM;
    for (b = 0; b < nb && rc == GR_OK; b++) {
        size_t x = (size_t)block[b][0];
        mark[x] = 1;
        if (x < a->pt_nnode)
            rc = gr_vec_append(a->ctx, out, a->pt_tet + a->pt_start[x],
                               a->pt_start[x + 1] - a->pt_start[x]);
    }
    for (t = a->pt_ntet; t < ntet && rc == GR_OK; t++) {
        const int32_t *v = AFT_T(a, t);
        if (v[0] >= 0 && (mark[v[0]] | mark[v[1]] | mark[v[2]] | mark[v[3]]))
            rc = gr_vec_push_i32(a->ctx, out, (int32_t)t);
    }
    gr_free(a->ctx, mark);
    GR_TRY(rc);
    c = (int32_t *)out->data;
    qsort(c, out->n, sizeof(int32_t), aft_id_cmp);
    for (i = 0; i < out->n; i++)
        if (m == 0 || c[m - 1] != c[i])
            c[m++] = c[i];
    out->n = m;
    return GR_OK;
}

/* The live tetrahedra behind the faces of the pocket that point x does not
 * see by at least `least` are removed (input faces have none): the pocket
 * grows across the faces that keep it from being star-shaped.  pocket: its
 * face ids, updated (the dead dropped, the new added); *nrem: removed. */
static int aft_pocket_grow(gr_aft *a, gr_vec *pocket, const double x[3], double least,
                           size_t maxblock, int32_t *nrem)
{
    static const int tf[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    size_t i, j, nb = 0, m = 0;
    int32_t fixed[AFT_CHEB_MAX][3], (*block)[3] = fixed;
    gr_vec cand;
    int rc = GR_OK;
    *nrem = 0;
    if (maxblock > AFT_CHEB_MAX) { /* wide: every face of the pocket may block */
        if (maxblock > pocket->n)
            maxblock = pocket->n;
        block = (int32_t(*)[3])gr_alloc(a->ctx, maxblock + 1, sizeof *block);
        if (!block)
            return GR_ENOMEM;
    }
    for (i = 0; i < pocket->n && nb < maxblock; i++) {
        int32_t f = GR_VEC_AT(pocket, int32_t, i);
        if (AFT_F(a, f)->v[0] >= 0 && aft_face_depth(a, f, x) < least)
            memcpy(block[nb++], AFT_F(a, f)->v, sizeof block[0]);
    }
    gr_vec_init(&cand, sizeof(int32_t));
    if (nb > 0)
        rc = aft_block_tets(a, block, nb, &cand);
    for (j = 0; j < cand.n && rc == GR_OK; j++) {
        int32_t t = GR_VEC_AT(&cand, int32_t, j);
        const int32_t *v = AFT_T(a, t);
        int32_t tt[4];
        size_t b;
        int k;
        if (v[0] < 0)
            continue;
        for (b = 0; b < nb; b++)
            if (aft_has4(v, block[b][0]) && aft_has4(v, block[b][1]) &&
                aft_has4(v, block[b][2]))
                break;
        if (b == nb)
            continue;
        memcpy(tt, v, sizeof tt);
        rc = gr_aft_remove_tet(a, t);
        ++*nrem;
        for (k = 0; k < 4 && rc == GR_OK; k++) {
            int32_t w[3], g;
            w[0] = tt[tf[k][0]];
            w[1] = tt[tf[k][1]];
            w[2] = tt[tf[k][2]];
            g = gr_aft_find(a, w);
            if (g >= 0)
                rc = gr_vec_push_i32(a->ctx, pocket, g);
        }
    }
    gr_vec_free(a->ctx, &cand);
    if (block != fixed)
        gr_free(a->ctx, block);
    GR_TRY(rc);
    for (i = 0; i < pocket->n; i++) { /* drop the dead and the repeated */
        int32_t f = GR_VEC_AT(pocket, int32_t, i);
        if (AFT_F(a, f)->v[0] < 0)
            continue;
        for (j = 0; j < m && GR_VEC_AT(pocket, int32_t, j) != f; j++)
            ;
        if (j == m)
            GR_VEC_AT(pocket, int32_t, m++) = f;
    }
    pocket->n = m;
    return GR_OK;
}

/* The worst quality of the cone from x (node k, or -1 for a point) over
 * faces f[0..n); -1 as soon as one tetrahedron is inverted (float). */
static double aft_cone_quality(gr_aft *a, const int32_t *f, int32_t n, int32_t k,
                               const double *x)
{
    double qmin = 1;
    int32_t i;
    for (i = 0; i < n && qmin > 0; i++) {
        const int32_t *v = AFT_F(a, f[i])->v;
        double q;
        if (k >= 0 && aft_has(v, k))
            continue;
        q = gr_aft_quality(AFT_X(a, v[0]), AFT_X(a, v[1]), AFT_X(a, v[2]), x);
        if (q < qmin)
            qmin = q;
    }
    return qmin;
}

#define AFT_KERNEL_MIN 1e-4 /* least depth of a kernel point, in mean edges */

typedef struct aft_apex {
    double q;
    int32_t k;
} aft_apex;

#define AFT_APEX_MAX 16

/* A cone over the pocket from the best of its nodes and its Chebyshev
 * centre (worst tetrahedron first, then exact checks); *done = 1 when
 * built.  p, *depth: the centre and its depth (-HUGE_VAL: none). */
static int aft_cone_try(gr_aft *a, const int32_t *f, int32_t n, int wide, double p[3],
                        double *depth, int *done)
{
    aft_apex ap[AFT_APEX_MAX + 1];
    int32_t i, j, k, w, na = 0, np = -1;
    int ok = 0;
    *done = 0;
    for (i = 0; i < n; i++)
        for (j = 0; j < 3; j++) {
            double q;
            int32_t c;
            k = AFT_F(a, f[i])->v[j];
            for (c = 0; c < na && ap[c].k != k; c++)
                ;
            if (c < na)
                continue;
            q = aft_cone_quality(a, f, n, k, AFT_X(a, k));
            if (!(q > 0))
                continue;
            if (na == AFT_APEX_MAX) { /* full: replace the worst */
                for (c = 1, w = 0; c < na; c++)
                    if (ap[c].q < ap[w].q)
                        w = c;
                if (ap[w].q >= q)
                    continue;
                ap[w] = ap[--na];
            }
            ap[na].q = q;
            ap[na++].k = k;
        }
    *depth = -HUGE_VAL;
    /* a centre within AFT_KERNEL_MIN edges of every face is refused (the
     * pocket grows instead): on the vg plate's front surface at 0.08 one
     * lay 3e-9 from a node (edges 0.1), and its cone of 7 tets with that
     * edge stayed at 0.00 degrees through tet improvement (no collapse
     * there; the pocket's kernel admits no better place) */
    if (aft_kernel_point(a, f, n, wide, p, depth) &&
        *depth > AFT_KERNEL_MIN * aft_comp_edge(a, f, n)) {
        double q = aft_cone_quality(a, f, n, -1, p);
        if (q > 0) {
            GR_TRY(gr_aft_add_node(a, p, &np));
            ap[na].q = q;
            ap[na++].k = np;
        }
    }
    for (i = 1; i < na; i++) { /* best first */
        aft_apex x = ap[i];
        for (j = i - 1; j >= 0 && ap[j].q < x.q; j--)
            ap[j + 1] = ap[j];
        ap[j + 1] = x;
    }
    for (i = 0; i < na && !ok; i++) {
        GR_TRY(aft_cone_ok(a, f, n, ap[i].k, &ok));
        if (ok) {
            *done = 1;
            if (np >= 0 && ap[i].k != np) { /* the centre (the last node) is not used */
                a->node.n -= 1;
            }
            return aft_cone_build(a, f, n, ap[i].k);
        }
    }
    if (np >= 0) {
        a->node.n -= 1;
    }
    return GR_OK;
}

#define AFT_GROW_STEPS 4 /* pocket growths before the pocket is left */
#define AFT_WIDE_STEPS 24 /* the same in the repair's late rounds */

/* *done: 1 filled; 2 grown (tetrahedra removed) but not filled.  wide:
 * pockets of up to AFT_WIDE_MAX faces, grown AFT_WIDE_STEPS times across
 * any of their faces. */
static int aft_fill_one(gr_aft *a, const int32_t *f, int32_t n, int wide, int *done)
{
    gr_vec pocket;
    double p[3], depth;
    int32_t nrem = 1, step;
    int rc;
    *done = 0;
    GR_TRY(aft_cone_try(a, f, n, wide, p, &depth, done));
    if (*done || n > (wide ? AFT_WIDE_MAX : AFT_CHEB_MAX) || depth == -HUGE_VAL)
        return GR_OK;
    gr_vec_init(&pocket, sizeof(int32_t));
    rc = gr_vec_append(a->ctx, &pocket, f, (size_t)n);
    for (step = 0; step < (wide ? AFT_WIDE_STEPS : AFT_GROW_STEPS) && rc == GR_OK && nrem > 0 &&
                   !*done;
         step++) {
        rc = aft_pocket_grow(a, &pocket, p, 0.05 * aft_comp_edge(a, f, n),
                             wide ? AFT_WIDE_MAX : AFT_CHEB_MAX, &nrem);
        if (rc == GR_OK && nrem > 0) {
            *done = 2;
            rc = aft_cone_try(a, (const int32_t *)pocket.data, (int32_t)pocket.n, wide, p,
                              &depth, done);
            if (rc == GR_OK && !*done)
                *done = 2;
            if (depth == -HUGE_VAL)
                break;
        }
    }
    gr_vec_free(a->ctx, &pocket);
    return rc;
}

static int aft_star_fill_mode(gr_aft *a, int wide, int32_t *nfilled, int32_t *npartial)
{
    gr_vec faces, start;
    size_t c;
    int rc = GR_OK;
    *nfilled = *npartial = 0;
    gr_vec_init(&faces, sizeof(int32_t));
    gr_vec_init(&start, sizeof(int32_t));
    rc = aft_components(a, &faces, &start);
    for (c = 0; rc == GR_OK && c + 1 < start.n; c++) {
        int32_t s0 = GR_VEC_AT(&start, int32_t, c), s1 = GR_VEC_AT(&start, int32_t, c + 1);
        int done = 0;
        if (s1 - s0 > 4000)
            continue;
        /* faces of this component may have died when an earlier cone was
         * built (components are disjoint, so they cannot) */
        rc = aft_fill_one(a, &GR_VEC_AT(&faces, int32_t, s0), s1 - s0, wide, &done);
        *nfilled += done == 1;
        *npartial += done == 2;
    }
    gr_vec_free(a->ctx, &faces);
    gr_vec_free(a->ctx, &start);
    return rc;
}

int gr_aft_star_fill(gr_aft *a, int32_t *nfilled, int32_t *npartial)
{
    return aft_star_fill_mode(a, 0, nfilled, npartial);
}
