/* layers_dir.c - marching directions of the prism layers: per column the
 * most normal direction (the unit vector that maximises the smallest dot
 * product with the normals of its faces, Aubry & Loehner's "most visible"
 * normal: the optimum is one normal, the bisector of two, or the
 * equidistant direction of three, so the candidates are enumerated), then
 * Laplacian smoothing that keeps every direction visible from all of its
 * faces, then the step lengths and a least-change fit of the step vectors
 * that brings every wall face's first layer to the first height.  Fan
 * columns at sharp ridges take spherical interpolations of their end
 * columns. */
#include "vol/layers.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "core/ctx.h"

#define LAY_FIT_IT 500  /* Kaczmarz sweeps of the first-height fit at most */
#define LAY_FIT_OPT 0.5  /* columns seen at less than this are not bent */
#define LAY_FIT_LEN 1.5  /* and change length by at most this factor, */
#define LAY_FIT_LEN_FAN 2.5 /* this one at fans and ridge ends */
#define LAY_FIT_LEN_GUARD 2.5 /* and columns brought back by the guard */
#define LAY_FIT_COS 0.5     /* a first step turns by at most 60 degrees */
#define LAY_FIT_ROUNDS 8    /* sweeps then limits, each freezing columns */
#define LAY_FIT_QUIET 1e-7  /* misfit (first heights) of a face left resting */

static double lay_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double lay_min_dot(const double *n, int32_t m, const double *d)
{
    double md = 2;
    int32_t i;
    for (i = 0; i < m; i++) {
        double t = lay_dot(n + 3 * i, d);
        if (t < md)
            md = t;
    }
    return md;
}

static void lay_try(const double *n, int32_t m, double c[3], double *best, double d[3])
{
    double l = sqrt(lay_dot(c, c)), md;
    if (!(l > 1e-12))
        return;
    c[0] /= l;
    c[1] /= l;
    c[2] /= l;
    md = lay_min_dot(n, m, c);
    if (md > *best) {
        *best = md;
        memcpy(d, c, 3 * sizeof(double));
    }
}

/* n: m unit normals.  d: out.  Returns the smallest dot product. */
double lay_most_normal(const double *n, int32_t m, double d[3])
{
    double best = -3, c[3];
    int32_t i, j, k;
    d[0] = d[1] = 0;
    d[2] = 1;
    c[0] = c[1] = c[2] = 0;
    for (i = 0; i < m; i++) {
        c[0] += n[3 * i];
        c[1] += n[3 * i + 1];
        c[2] += n[3 * i + 2];
    }
    lay_try(n, m, c, &best, d);
    for (i = 0; i < m; i++) {
        memcpy(c, n + 3 * i, 3 * sizeof(double));
        lay_try(n, m, c, &best, d);
        for (j = i + 1; j < m; j++) {
            const double *a = n + 3 * i, *b = n + 3 * j;
            c[0] = a[0] + b[0];
            c[1] = a[1] + b[1];
            c[2] = a[2] + b[2];
            lay_try(n, m, c, &best, d);
            if (m > 24)
                continue;
            for (k = j + 1; k < m; k++) {
                const double *e = n + 3 * k;
                double u[3], w[3];
                int q;
                for (q = 0; q < 3; q++) {
                    u[q] = a[q] - b[q];
                    w[q] = a[q] - e[q];
                }
                c[0] = u[1] * w[2] - u[2] * w[1];
                c[1] = u[2] * w[0] - u[0] * w[2];
                c[2] = u[0] * w[1] - u[1] * w[0];
                if (lay_dot(c, a) < 0) {
                    c[0] = -c[0];
                    c[1] = -c[1];
                    c[2] = -c[2];
                }
                lay_try(n, m, c, &best, d);
            }
        }
    }
    return best;
}

/* The same inside the plane coordinate[axis] = const (a border node on the
 * symmetry plane): the normals' components in the plane m_i, candidates
 * each m_i and, for each pair, the in-plane direction where d.m_i = d.m_j. */
static double lay_most_normal_plane(const double *n, int32_t m, int axis, double d[3])
{
    double best = -3, c[3];
    int32_t i, j;
    int x = (axis + 1) % 3, y = (axis + 2) % 3;
    d[0] = d[1] = d[2] = 0;
    d[x] = 1;
    for (i = 0; i < m; i++) {
        c[axis] = 0;
        c[x] = n[3 * i + x];
        c[y] = n[3 * i + y];
        lay_try(n, m, c, &best, d);
        for (j = i + 1; j < m; j++) {
            double u = n[3 * i + x] - n[3 * j + x], w = n[3 * i + y] - n[3 * j + y];
            c[axis] = 0;
            c[x] = -w;
            c[y] = u;
            lay_try(n, m, c, &best, d);
            c[axis] = 0;
            c[x] = w;
            c[y] = -u;
            lay_try(n, m, c, &best, d);
        }
    }
    return best;
}

int lay_add_col(lay_state *S, int32_t node)
{
    int32_t c;
    if (S->ncol == S->ccap) {
        int32_t cap = S->ccap ? 2 * S->ccap : 1024;
        GR_TRY(gr_realloc(S->ctx, (void **)&S->col_node, (size_t)cap, sizeof(int32_t)));
        GR_TRY(gr_realloc(S->ctx, (void **)&S->col_dir, (size_t)cap, 3 * sizeof(double)));
        GR_TRY(gr_realloc(S->ctx, (void **)&S->col_scale, (size_t)cap, sizeof(double)));
        GR_TRY(gr_realloc(S->ctx, (void **)&S->col_T, (size_t)cap, sizeof(double)));
        GR_TRY(gr_realloc(S->ctx, (void **)&S->col_free, (size_t)cap, 1));
        GR_TRY(gr_realloc(S->ctx, (void **)&S->col_fan, (size_t)cap, 4 * sizeof(int32_t)));
        S->ccap = cap;
    }
    c = S->ncol++;
    S->col_node[c] = node;
    S->col_dir[3 * c] = S->col_dir[3 * c + 1] = 0;
    S->col_dir[3 * c + 2] = 1;
    S->col_scale[c] = 1;
    S->col_T[c] = S->total;
    S->col_free[c] = 0;
    S->col_fan[4 * c] = S->col_fan[4 * c + 1] = -1;
    S->col_fan[4 * c + 2] = S->col_fan[4 * c + 3] = 0;
    return GR_OK;
}

/* One column per wall node that has faces. */
int lay_columns(lay_state *S)
{
    int32_t v, f, *col;
    int k;
    S->corner_col = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, sizeof(int32_t));
    col = (int32_t *)gr_alloc(S->ctx, (size_t)S->nn + 1, sizeof(int32_t));
    if (!S->corner_col || !col) {
        gr_free(S->ctx, col);
        return GR_ENOMEM;
    }
    for (v = 0; v < S->nn; v++) {
        col[v] = -1;
        if (S->vf_start[v + 1] > S->vf_start[v]) {
            int rc = lay_add_col(S, v);
            if (rc) {
                gr_free(S->ctx, col);
                return rc;
            }
            col[v] = S->ncol - 1;
        }
    }
    for (f = 0; f < S->nf; f++)
        for (k = 0; k < 3; k++)
            S->corner_col[3 * f + k] = col[S->tri[3 * f + k]];
    gr_free(S->ctx, col);
    return GR_OK;
}

/* Column -> faces (CSR over corner_col). */
static int lay_col_faces(lay_state *S, int32_t **start, int32_t **faces)
{
    int32_t c, i, *cnt;
    *start = (int32_t *)gr_calloc(S->ctx, (size_t)S->ncol + 1, sizeof(int32_t));
    *faces = (int32_t *)gr_alloc(S->ctx, 3 * (size_t)S->nf, sizeof(int32_t));
    cnt = (int32_t *)gr_calloc(S->ctx, (size_t)S->ncol + 1, sizeof(int32_t));
    if (!*start || !*faces || !cnt) {
        gr_free(S->ctx, cnt);
        return GR_ENOMEM;
    }
    for (i = 0; i < 3 * S->nf; i++)
        (*start)[S->corner_col[i] + 1]++;
    for (c = 0; c < S->ncol; c++)
        (*start)[c + 1] += (*start)[c];
    for (i = 0; i < 3 * S->nf; i++) {
        c = S->corner_col[i];
        (*faces)[(*start)[c] + cnt[c]++] = i / 3;
    }
    gr_free(S->ctx, cnt);
    return GR_OK;
}

static void lay_sym_project(const lay_state *S, int32_t c)
{
    if (S->sym_axis >= 0 && S->border[S->col_node[c]]) {
        double *d = S->col_dir + 3 * c;
        d[S->sym_axis] = 0;
        lay_vec3_unit(d);
    }
}

/* Corner centres: the normalised mean of the cap polygon's directions,
 * inside the (convex) spherical polygon and on none of its vertices. */
static void lay_update_caps(lay_state *S)
{
    size_t at = 0;
    while (at < S->caps.n) {
        const int32_t *rec = (const int32_t *)S->caps.data + at;
        double *d = S->col_dir + 3 * rec[1];
        int32_t i;
        d[0] = d[1] = d[2] = 0;
        for (i = 0; i < rec[2]; i++) {
            d[0] += S->col_dir[3 * rec[3 + i]];
            d[1] += S->col_dir[3 * rec[3 + i] + 1];
            d[2] += S->col_dir[3 * rec[3 + i] + 2];
        }
        lay_vec3_unit(d);
        at += 3 + (size_t)rec[2];
    }
}

/* d = slerp(a, b, t) (unit vectors). */
static void lay_slerp(const double *a, const double *b, double t, double *d)
{
    double om = acos(fmax(-1.0, fmin(1.0, lay_dot(a, b)))), so = sin(om), sa, sb;
    int k;
    if (so < 1e-9) {
        sa = 1 - t;
        sb = t;
    } else {
        sa = sin((1 - t) * om) / so;
        sb = sin(t * om) / so;
    }
    for (k = 0; k < 3; k++)
        d[k] = sa * a[k] + sb * b[k];
    lay_vec3_unit(d);
}

/* A fan column turns about the ridge tangent r: the slerp of the ends'
 * parts across the ridge, with the mean of their components along it.
 * The plain slerp between two ends about 140 degrees apart that both lean
 * along the ridge (near a junction) leans three times as much: the fan's
 * cross-sections at an edge's two ends then turn against each other and
 * the prisms between are warped (OpenFOAM's orientation test fails them). */
static void lay_fan_dir(const double *a, const double *b, const double *r, double t, double *d)
{
    double sa = lay_dot(a, r), sb = lay_dot(b, r), pa[3], pb[3], u[3], s, c;
    int k;
    if (lay_dot(r, r) < 0.5 || fabs(sa) > 0.95 || fabs(sb) > 0.95) {
        lay_slerp(a, b, t, d);
        return;
    }
    for (k = 0; k < 3; k++) {
        pa[k] = a[k] - sa * r[k];
        pb[k] = b[k] - sb * r[k];
    }
    lay_vec3_unit(pa);
    lay_vec3_unit(pb);
    if (lay_dot(pa, pb) < -0.99) {
        lay_slerp(a, b, t, d);
        return;
    }
    lay_slerp(pa, pb, t, u);
    s = (1 - t) * sa + t * sb;
    c = sqrt(fmax(0.0, 1 - s * s));
    for (k = 0; k < 3; k++)
        d[k] = c * u[k] + s * r[k];
    lay_vec3_unit(d);
}

/* Fan columns: turned between their end columns (lay_fan_dir). */
static void lay_update_fans(lay_state *S)
{
    int32_t c;
    for (c = 0; c < S->ncol; c++) {
        const int32_t *fa = S->col_fan + 4 * c;
        const double *r;
        if (!S->col_free[c] || fa[0] < 0)
            continue;
        r = S->ridge_t ? S->ridge_t + 4 * S->col_node[c] : NULL;
        if (r && (r[3] == 1 || (r[3] == 2 && !S->plain_end_fans)))
            lay_fan_dir(S->col_dir + 3 * fa[0], S->col_dir + 3 * fa[1], r,
                        (double)fa[2] / (double)fa[3], S->col_dir + 3 * c);
        else
            lay_slerp(S->col_dir + 3 * fa[0], S->col_dir + 3 * fa[1],
                      (double)fa[2] / (double)fa[3], S->col_dir + 3 * c);
        lay_sym_project(S, c);
    }
    lay_update_caps(S);
}

static double lay_col_min_dot(const lay_state *S, const int32_t *fs, int32_t n, const double *d)
{
    double md = 2;
    int32_t i;
    for (i = 0; i < n; i++) {
        double t = lay_dot(S->fn + 3 * fs[i], d);
        if (t < md)
            md = t;
    }
    return md;
}

/* One smoothing sweep (Jacobi): the mean of the neighbour columns' directions
 * (the other corners of the column's faces) blended in, kept when every face
 * still sees the direction at half of its optimal visibility. */
static void lay_smooth_sweep(lay_state *S, const int32_t *start, const int32_t *faces,
                             const double *opt, double *nd)
{
    int32_t c, i;
    for (c = 0; c < S->ncol; c++) {
        const int32_t *fs = faces + start[c];
        int32_t n = start[c + 1] - start[c];
        double s[3] = {0, 0, 0}, *d = nd + 3 * c, w;
        int k, j;
        memcpy(d, S->col_dir + 3 * c, 3 * sizeof(double));
        if (S->col_free[c] || n == 0 || lay_pinned(S, c) >= 0)
            continue; /* prescribed columns are held: the others blend into them */
        for (i = 0; i < n; i++)
            for (j = 0; j < 3; j++) {
                int32_t u = S->corner_col[3 * fs[i] + j];
                if (u != c)
                    for (k = 0; k < 3; k++)
                        s[k] += S->col_dir[3 * u + k];
            }
        lay_vec3_unit(s);
        /* nodes on folds keep their most normal direction (equal heights
         * over every face); smooth regions are smoothed fully */
        w = 0.5 * fmax(0.0, fmin(1.0, (opt[c] - 0.7) / 0.25));
        for (k = 0; k < 3; k++)
            s[k] = w * s[k] + (1 - w) * d[k];
        lay_vec3_unit(s);
        if (S->sym_axis >= 0 && S->border[S->col_node[c]]) {
            s[S->sym_axis] = 0;
            lay_vec3_unit(s);
        }
        if (lay_col_min_dot(S, fs, n, s) >= 0.5 * opt[c] && opt[c] > 0)
            memcpy(d, s, 3 * sizeof(double));
    }
    memcpy(S->col_dir, nd, 3 * (size_t)S->ncol * sizeof(double));
}

static int lay_optimal(lay_state *S, const int32_t *start, const int32_t *faces, double *opt)
{
    int32_t c, i, maxn = 0;
    double *nb;
    for (c = 0; c < S->ncol; c++)
        if (start[c + 1] - start[c] > maxn)
            maxn = start[c + 1] - start[c];
    nb = (double *)gr_alloc(S->ctx, 3 * (size_t)maxn + 3, sizeof(double));
    if (!nb)
        return GR_ENOMEM;
    for (c = 0; c < S->ncol; c++) {
        int32_t n = start[c + 1] - start[c];
        if (S->col_free[c] || n == 0) {
            opt[c] = 1;
            continue;
        }
        for (i = 0; i < n; i++)
            memcpy(nb + 3 * i, S->fn + 3 * faces[start[c] + i], 3 * sizeof(double));
        if (S->sym_axis >= 0 && S->border[S->col_node[c]])
            lay_most_normal_plane(nb, n, S->sym_axis, S->col_dir + 3 * c);
        else
            lay_most_normal(nb, n, S->col_dir + 3 * c);
        opt[c] = lay_col_min_dot(S, faces + start[c], n, S->col_dir + 3 * c);
    }
    gr_free(S->ctx, nb);
    return GR_OK;
}

/* The first prism's height over a face is the mean of its corners' steps
 * projected on the face normal; Jacobi sweeps on the steps bring those
 * means to the first height (least squares, the system has about two faces
 * per column). */
static int lay_balance_scale(lay_state *S, const int32_t *start, const int32_t *faces)
{
    double *m = (double *)gr_alloc(S->ctx, (size_t)S->nf + 1, sizeof(double));
    int32_t f, c, i;
    int it, k;
    if (!m)
        return GR_ENOMEM;
    for (it = 0; it < 30; it++) {
        for (f = 0; f < S->nf; f++) {
            double s = 0;
            for (k = 0; k < 3; k++) {
                int32_t cc = S->corner_col[3 * f + k];
                s += S->col_scale[cc] * lay_dot(S->col_dir + 3 * cc, S->fn + 3 * f);
            }
            m[f] = s / 3;
        }
        for (c = 0; c < S->ncol; c++) {
            int32_t n = start[c + 1] - start[c];
            double num = 0, den = 0;
            if (n == 0)
                continue;
            for (i = 0; i < n; i++) {
                f = faces[start[c] + i];
                num += lay_dot(S->col_dir + 3 * c, S->fn + 3 * f) / 3 * (1 - m[f]);
                den += pow(lay_dot(S->col_dir + 3 * c, S->fn + 3 * f) / 3, 2);
            }
            if (den > 0)
                S->col_scale[c] = fmin(3.0, fmax(0.5, S->col_scale[c] + 0.5 * num / den));
        }
    }
    gr_free(S->ctx, m);
    return GR_OK;
}

/* Kaczmarz sweeps over the faces on the step vectors v (3 per column);
 * w: per-column weights (0: the length only, < 0: fixed); tau (NULL: all
 * 1): each column's share of its faces' target first height, in first
 * heights (NAN: its own step's, which it then never changes).  A face
 * whose misfit was below LAY_FIT_QUIET rests (is not visited) until a
 * busy face moves one of its corners: after the first sweeps most faces
 * are met and the misfit left is local (vg --plate: 10% of the faces
 * above 1e-6 after 200 sweeps, 1% above 1e-4), and those sweeps went on
 * over every face to the 500th.  busy: nf, moved: ncol scratch. */
static void lay_fit_sweeps(lay_state *S, double *v, const double *w, const double *tau,
                           uint8_t *busy, int32_t *moved)
{
    int32_t f, it;
    int k, q;
    memset(busy, 1, (size_t)S->nf);
    memset(moved, 0, (size_t)S->ncol * sizeof *moved);
    for (it = 0; it < LAY_FIT_IT; it++) {
        double worst = 0;
        for (f = 0; f < S->nf; f++) {
            const double *n = S->fn + 3 * f;
            const int32_t *fc = S->corner_col + 3 * f;
            double m = 0, den = 0, pn[3][3], lam, tgt = tau ? 0 : 1, r;
            /* moved[c] = 1 + the last sweep that moved column c */
            if (!busy[f] && moved[fc[0]] < it && moved[fc[1]] < it && moved[fc[2]] < it)
                continue;
            for (k = 0; k < 3; k++) {
                int32_t cc = fc[k];
                const double *vc = v + 3 * cc;
                double vv = lay_dot(vc, vc), t = lay_dot(vc, n);
                m += t / 3;
                if (tau)
                    tgt += (isnan(tau[cc]) ? t : tau[cc]) / 3;
                memcpy(pn[k], n, 3 * sizeof(double));
                if (S->sym_axis >= 0 && S->border[S->col_node[cc]])
                    pn[k][S->sym_axis] = 0;
                if (w[cc] == 0 && vv > 0) {
                    for (q = 0; q < 3; q++) /* along the column: n.d d */
                        pn[k][q] = t * vc[q] / vv;
                } else {
                    double wc = w[cc] > 0 ? w[cc] : 0.0; /* fmax(0, w), inline */
                    for (q = 0; q < 3; q++)
                        pn[k][q] *= wc;
                }
                den += lay_dot(pn[k], n);
            }
            busy[f] = 0;
            if (!(den > 1e-6))
                continue;
            r = fabs(tgt - m);
            if (r > worst)
                worst = r;
            lam = 3 * (tgt - m) / den;
            for (k = 0; k < 3; k++) {
                double *u = v + 3 * fc[k];
                for (q = 0; q < 3; q++)
                    u[q] += lam * pn[k][q];
            }
            if (r > LAY_FIT_QUIET) {
                busy[f] = 1;
                moved[fc[0]] = moved[fc[1]] = moved[fc[2]] = it + 1;
            }
        }
        if (worst < 1e-4)
            break;
    }
}

/* Step v of column c within the fit's limits: turned by at most
 * acos(LAY_FIT_COS), seen by its faces at half of their best view (or 0.9
 * of the view of v0), 0.4 to 2.5 times as long; in length only (w = 0)
 * within lmax. */
static int lay_fit_ok(const lay_state *S, const int32_t *fs, int32_t n, double opt, double w,
                      double lmax, const double *v0, const double *v)
{
    double d[3], d0[3], l = sqrt(lay_dot(v, v)), l0 = sqrt(lay_dot(v0, v0));
    if (w == 0)
        return l <= lmax * l0 && l * lmax >= l0;
    if (!(l > 0 && l <= 2.5 * l0 && l >= 0.4 * l0))
        return 0;
    memcpy(d, v, sizeof d);
    memcpy(d0, v0, sizeof d0);
    lay_vec3_unit(d);
    lay_vec3_unit(d0);
    return lay_dot(d, d0) >= LAY_FIT_COS &&
           lay_col_min_dot(S, fs, n, d) >= fmin(0.5 * opt, 0.9 * lay_col_min_dot(S, fs, n, d0));
}

/* Columns the fit took beyond its limits are brought back along the way
 * from their step (bisection) to the last admissible point; there a free
 * column keeps its direction and changes length only from then on, a
 * length-only column is frozen; returns how many. */
static int32_t lay_fit_guard(lay_state *S, const int32_t *start, const int32_t *faces,
                             const double *opt, const double *v0, double *lmax, double *v,
                             double *w)
{
    int32_t c, nback = 0;
    for (c = 0; c < S->ncol; c++) {
        const int32_t *fs = faces + start[c];
        int32_t n = start[c + 1] - start[c];
        double lo = 0, hi = 1, u[3];
        int it, q;
        if (w[c] < 0 || n == 0 ||
            lay_fit_ok(S, fs, n, opt[c], w[c], lmax[c], v0 + 3 * c, v + 3 * c))
            continue;
        for (it = 0; it < 12; it++) {
            double t = 0.5 * (lo + hi);
            for (q = 0; q < 3; q++)
                u[q] = v0[3 * c + q] + t * (v[3 * c + q] - v0[3 * c + q]);
            if (lay_fit_ok(S, fs, n, opt[c], w[c], lmax[c], v0 + 3 * c, u))
                lo = t;
            else
                hi = t;
        }
        for (q = 0; q < 3; q++)
            v[3 * c + q] = v0[3 * c + q] + lo * (v[3 * c + q] - v0[3 * c + q]);
        if (w[c] > 0) {
            /* keeps its (admissible) direction, still free in length: a
             * frozen step seen by its faces at other than the first height
             * spreads the misfit over every neighbour in flat regions, where
             * only the steps' normal components count */
            w[c] = 0;
            lmax[c] = LAY_FIT_LEN_GUARD;
        } else {
            w[c] = -1;
        }
        nback++;
    }
    return nback;
}

/* First heights (the result goes to col_fix, applied to the first layer
 * and fading out above it, so that the top of the layers stays as smooth
 * as the marching directions): each face wants the mean of its corners'
 * first steps along its normal to be h0 (the first height graft check
 * measures), one equation per face for three unknowns per column (the step
 * vector).  Kaczmarz sweeps
 * (each face's residual spread along its normal over its corners: the
 * smallest change that satisfies it) move toward the least change of the
 * smoothed steps that meets them; where the faces' normals barely differ
 * the tangential freedom is weak and the change may be large, so columns
 * the fit turns or stretches too far are brought back within the limits
 * and keep their direction (or are frozen), and the sweeps go on
 * (lay_fit_guard).  Border
 * columns move in the symmetry plane only.  Columns on folds (their faces
 * see them at under LAY_FIT_OPT) and the end columns of fans only change
 * length (bending them would tilt the prisms and fan cells beside the
 * fold), by at most LAY_FIT_LEN at folds without fans (longer changes made
 * the top of the layers too uneven for the tetrahedra at a coarse wing's
 * leading edge). */
static int lay_fit_first(lay_state *S, const int32_t *start, const int32_t *faces,
                         const double *opt)
{
    int32_t c, round;
    int q;
    double *w = (double *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(double));
    double *v = (double *)gr_alloc(S->ctx, 3 * (size_t)S->ncol + 3, sizeof(double));
    double *v0 = (double *)gr_alloc(S->ctx, 3 * (size_t)S->ncol + 3, sizeof(double));
    double *lmax = (double *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(double));
    double *tau = S->pin ? (double *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(double)) : NULL;
    uint8_t *busy = (uint8_t *)gr_alloc(S->ctx, (size_t)S->nf + 1, 1);
    int32_t *moved = (int32_t *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(int32_t));
    int rc = GR_OK;
    if (!w || !v || !v0 || !lmax || (S->pin && !tau) || !busy || !moved) {
        rc = GR_ENOMEM;
        goto done;
    }
    for (c = 0; c < S->ncol; c++) {
        w[c] = fmax(0.0, fmin(1.0, (opt[c] - LAY_FIT_OPT) / 0.2));
        /* at ridge ends one column serves the faces of both sides */
        lmax[c] = S->ridge_end && S->ridge_end[S->col_node[c]] ? LAY_FIT_LEN_FAN : LAY_FIT_LEN;
        for (q = 0; q < 3; q++)
            v0[3 * c + q] = S->col_dir[3 * c + q] * S->col_scale[c];
    }
    if (S->pin)
        lay_pin_fit(S, tau, v0, w);
    /* the end columns of fans keep their direction: the wedge cells between
     * them and the first fan columns invert when they are bent toward the fan */
    for (c = 0; c < S->ncol; c++)
        if (S->col_free[c] && S->col_fan[4 * c] >= 0) {
            w[S->col_fan[4 * c]] = w[S->col_fan[4 * c + 1]] = 0;
            lmax[S->col_fan[4 * c]] = lmax[S->col_fan[4 * c + 1]] = LAY_FIT_LEN_FAN;
        }
    memcpy(v, v0, 3 * (size_t)S->ncol * sizeof(double));
    for (round = 0; round < LAY_FIT_ROUNDS; round++) {
        lay_fit_sweeps(S, v, w, tau, busy, moved);
        if (lay_fit_guard(S, start, faces, opt, v0, lmax, v, w) == 0)
            break;
    }
    if (round == LAY_FIT_ROUNDS) {
        /* the others once more around the last frozen columns */
        lay_fit_sweeps(S, v, w, tau, busy, moved);
        lay_fit_guard(S, start, faces, opt, v0, lmax, v, w);
    }
    gr_free(S->ctx, S->col_fix);
    S->col_fix = (double *)gr_alloc(S->ctx, 3 * (size_t)S->ncol + 3, sizeof(double));
    if (!S->col_fix) {
        rc = GR_ENOMEM;
        goto done;
    }
    for (c = 0; c < 3 * S->ncol; c++)
        S->col_fix[c] = v[c] - v0[c];
done:
    gr_free(S->ctx, w);
    gr_free(S->ctx, v);
    gr_free(S->ctx, v0);
    gr_free(S->ctx, lmax);
    gr_free(S->ctx, tau);
    gr_free(S->ctx, busy);
    gr_free(S->ctx, moved);
    return rc;
}

int lay_directions(lay_state *S)
{
    int32_t *start = NULL, *faces = NULL, c, it;
    double *opt, *nd;
    int rc = lay_col_faces(S, &start, &faces);
    opt = (double *)gr_alloc(S->ctx, (size_t)S->ncol + 1, sizeof(double));
    nd = (double *)gr_alloc(S->ctx, 3 * (size_t)S->ncol + 3, sizeof(double));
    if (!rc && (!opt || !nd))
        rc = GR_ENOMEM;
    if (!rc)
        rc = lay_optimal(S, start, faces, opt);
    if (!rc)
        lay_pin_dirs(S);
    for (c = 0; !rc && c < S->ncol; c++)
        if (!(opt[c] > 1e-3)) {
            const double *p = S->x + 3 * S->col_node[c];
            rc = gr_error(S->ctx, GR_EGEOM,
                          "layers: no marching direction at wall node %d (%g,%g,%g) is seen "
                          "by all its faces (a cusp%s)",
                          (int)S->col_node[c], p[0], p[1], p[2],
                          S->sym_axis >= 0 && S->border[S->col_node[c]]
                              ? ", or a face lying in the symmetry plane"
                              : "");
        }
    for (it = 0; !rc && it < S->nsmooth; it++)
        lay_smooth_sweep(S, start, faces, opt, nd);
    if (!rc) {
        lay_update_fans(S);
        /* step per unit height: 1 / the mean cosine to the column's faces */
        for (c = 0; c < S->ncol; c++) {
            int32_t n = start[c + 1] - start[c], i;
            double s = 0;
            if (n == 0) {
                S->col_scale[c] = 1;
                continue;
            }
            for (i = 0; i < n; i++)
                s += lay_dot(S->fn + 3 * faces[start[c] + i], S->col_dir + 3 * c);
            s /= (double)n;
            S->col_scale[c] = s > 1.0 / 3.0 ? 1.0 / s : 3.0;
            if (S->col_scale[c] < 1)
                S->col_scale[c] = 1;
        }
        rc = lay_balance_scale(S, start, faces);
    }
    if (!rc && !S->no_fit)
        rc = lay_fit_first(S, start, faces, opt);
    gr_free(S->ctx, start);
    gr_free(S->ctx, faces);
    gr_free(S->ctx, opt);
    gr_free(S->ctx, nd);
    return rc;
}
