/* tetopt_smooth.c - optimisation-based smoothing of one interior node
 * (after Freitag and Ollivier-Gooch, 1997): the node moves to raise the
 * worst quality of its star.  The Laplacian point (the mean of the star's
 * other nodes) is tried first; then steps up the gradient of the worst
 * tet's quality with a halving line search.  A position is kept only when
 * the worst quality of the star rises and, checked exactly, every tet of
 * the star stays positive. */
#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "vol/tetopt.h"

#define TOPT_SGAIN 1e-9  /* least quality gain accepted */
#define TOPT_SITER 2     /* gradient steps per node */
#define TOPT_SHALF 6     /* halvings per line search */

static int topt_star_push(gr_topt *m, int32_t n, int32_t t, int loc)
{
    if (n == m->star_cap) {
        int32_t cap = m->star_cap ? 2 * m->star_cap : 64;
        GR_TRY(gr_realloc(m->ctx, (void **)&m->star, (size_t)cap, sizeof(int32_t)));
        GR_TRY(gr_realloc(m->ctx, (void **)&m->star_loc, (size_t)cap, sizeof(int32_t)));
        GR_TRY(gr_realloc(m->ctx, (void **)&m->star_qt, (size_t)cap, sizeof(double)));
        GR_TRY(gr_realloc(m->ctx, (void **)&m->star_qb, (size_t)cap, sizeof(double)));
        m->star_cap = cap;
    }
    m->star[n] = t;
    m->star_loc[n] = loc;
    return GR_OK;
}

static int topt_loc(const int32_t *v, int32_t x)
{
    int i;
    for (i = 0; i < 4; i++)
        if (v[i] == x)
            return i;
    return -1;
}

int gr_topt_star(gr_topt *m, int32_t v, int32_t *n)
{
    uint32_t st = gr_topt_stamp(m);
    int32_t k = 0, t0 = m->vt[v];
    *n = 0;
    if (t0 < 0)
        return GR_OK;
    GR_TRY(topt_star_push(m, 0, t0, topt_loc(m->tet + 4 * (size_t)t0, v)));
    m->mark[t0] = st;
    *n = 1;
    for (k = 0; k < *n; k++) {
        int32_t t = m->star[k];
        int f;
        for (f = 0; f < 4; f++) {
            int32_t o, u;
            if (f == m->star_loc[k])
                continue;
            o = m->nb[4 * (size_t)t + f];
            if (o < 0 || m->mark[u = o >> 2] == st)
                continue;
            m->mark[u] = st;
            GR_TRY(topt_star_push(m, *n, u, topt_loc(m->tet + 4 * (size_t)u, v)));
            (*n)++;
        }
    }
    return GR_OK;
}

/* Quality of star tet k with its centre node at x. */
static double topt_star_q(const gr_topt *m, int32_t k, const double *x)
{
    const int32_t *v = m->tet + 4 * (size_t)m->star[k];
    const double *p[4];
    int i;
    for (i = 0; i < 4; i++)
        p[i] = m->xyz + 3 * (size_t)v[i];
    p[m->star_loc[k]] = x;
    return gr_topt_quality(p[0], p[1], p[2], p[3]);
}

/* Worst quality of the star with the centre at x, *worst its tet; tet
 * *worst is tried first and the scan stops at a quality <= cut (which
 * is then returned: the position cannot be accepted). */
static double topt_star_min(gr_topt *m, int32_t n, const double *x, double cut,
                            int32_t *worst)
{
    double qmin = topt_star_q(m, *worst, x);
    int32_t k, w = *worst;
    m->star_qt[w] = qmin;
    if (qmin <= cut)
        return qmin;
    for (k = 0; k < n; k++) {
        double q;
        if (k == w)
            continue;
        q = m->star_qt[k] = topt_star_q(m, k, x);
        if (q < qmin) {
            qmin = q;
            *worst = k;
            if (q <= cut)
                return q;
        }
    }
    return qmin;
}

/* The last scan was accepted: keep its qualities. */
static void topt_star_keep(gr_topt *m)
{
    double *s = m->star_qb;
    m->star_qb = m->star_qt;
    m->star_qt = s;
}

static int topt_star_positive(const gr_topt *m, int32_t n)
{
    int32_t k;
    for (k = 0; k < n; k++)
        if (!gr_topt_positive(m, m->tet + 4 * (size_t)m->star[k]))
            return 0;
    return 1;
}

/* The mean of the star's other nodes and the rms distance to them. */
static void topt_laplace(const gr_topt *m, int32_t n, int32_t v, double *c, double *len)
{
    const double *x = m->xyz + 3 * (size_t)v;
    double s2 = 0.0;
    int32_t k, cnt = 0;
    int i, d;
    c[0] = c[1] = c[2] = 0.0;
    for (k = 0; k < n; k++)
        for (i = 0; i < 4; i++) {
            const double *y;
            if (i == m->star_loc[k])
                continue;
            y = m->xyz + 3 * (size_t)m->tet[4 * (size_t)m->star[k] + i];
            for (d = 0; d < 3; d++) {
                c[d] += y[d];
                s2 += (y[d] - x[d]) * (y[d] - x[d]);
            }
            cnt++;
        }
    for (d = 0; d < 3; d++)
        c[d] /= cnt;
    *len = sqrt(s2 / cnt);
}

/* Forward-difference gradient of the quality of star tet k at x. */
static void topt_grad(const gr_topt *m, int32_t k, const double *x, double qk, double h,
                      double *g)
{
    int d;
    for (d = 0; d < 3; d++) {
        double y[3];
        memcpy(y, x, sizeof y);
        y[d] += h;
        g[d] = (topt_star_q(m, k, y) - qk) / h;
    }
}

/* Halving line search along dir from x; 1 if the star's worst rose. */
static int topt_line(gr_topt *m, int32_t n, double *x, double *qx, int32_t *w, const double *dir,
                     double len)
{
    double gn = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]), s;
    int d, it;
    if (!(gn > 0))
        return 0;
    s = 0.05 * len / gn; /* the first step is 5% of the star's size */
    for (it = 0; it < TOPT_SHALF; it++, s *= 0.5) {
        double y[3], q;
        int32_t wy = *w;
        for (d = 0; d < 3; d++)
            y[d] = x[d] + s * dir[d];
        q = topt_star_min(m, n, y, *qx + TOPT_SGAIN, &wy);
        if (q > *qx + TOPT_SGAIN) {
            topt_star_keep(m);
            memcpy(x, y, sizeof y);
            *qx = q;
            *w = wy;
            return 1;
        }
    }
    return 0;
}

/* One ascent step from x (quality qx, worst tet w, star qualities in
 * star_qb): up the worst tet's gradient, else, when a second tet is
 * nearly as bad, along the shortest combination of the two gradients
 * (the steepest ascent of their minimum).  1 if it improved. */
static int topt_grad_step(gr_topt *m, int32_t n, double *x, double *qx, int32_t *w,
                          double len)
{
    double g1[3], g2[3], e[3], dir[3], h = 1e-7 * len, ee, t;
    int32_t k, w2 = -1;
    int d;
    topt_grad(m, *w, x, *qx, h, g1);
    if (topt_line(m, n, x, qx, w, g1, len))
        return 1;
    for (k = 0; k < n; k++)
        if (k != *w && (w2 < 0 || m->star_qb[k] < m->star_qb[w2]))
            w2 = k;
    if (w2 < 0 || m->star_qb[w2] > *qx + 0.05)
        return 0;
    topt_grad(m, w2, x, m->star_qb[w2], h, g2);
    for (d = 0; d < 3; d++)
        e[d] = g2[d] - g1[d];
    ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    t = ee > 0 ? -(g1[0] * e[0] + g1[1] * e[1] + g1[2] * e[2]) / ee : 0.0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    for (d = 0; d < 3; d++)
        dir[d] = g1[d] + t * e[d];
    return topt_line(m, n, x, qx, w, dir, len);
}

int gr_topt_smooth_node(gr_topt *m, int32_t v, int *done)
{
    double *xv = m->xyz + 3 * (size_t)v, x0[3], x[3], c[3], len, q0 = 2.0, qx;
    int32_t n, k, w = 0;
    int it, d;
    *done = 0;
    GR_TRY(gr_topt_star(m, v, &n));
    for (k = 0; k < n; k++)
        if (m->q[m->star[k]] < q0) {
            q0 = m->q[m->star[k]];
            w = k;
        }
    if (n == 0 || q0 >= m->q_smooth)
        return GR_OK;
    for (k = 0; k < n; k++)
        m->star_qb[k] = m->q[m->star[k]];
    memcpy(x0, xv, sizeof x0);
    memcpy(x, x0, sizeof x);
    qx = q0;
    topt_laplace(m, n, v, c, &len);
    for (it = 0; it < 3; it++) {
        double y[3], a = 1.0 / (1 << it), q;
        int32_t wy = w;
        for (d = 0; d < 3; d++)
            y[d] = x0[d] + a * (c[d] - x0[d]);
        q = topt_star_min(m, n, y, q0 + TOPT_SGAIN, &wy);
        if (q > qx + TOPT_SGAIN) {
            topt_star_keep(m);
            memcpy(x, y, sizeof y);
            qx = q;
            w = wy;
            break;
        }
    }
    for (it = 0; it < TOPT_SITER; it++)
        if (!topt_grad_step(m, n, x, &qx, &w, len))
            break;
    if (!(qx > q0 + TOPT_SGAIN))
        return GR_OK;
    memcpy(xv, x, sizeof x);
    if (!topt_star_positive(m, n)) {
        memcpy(xv, x0, sizeof x0);
        return GR_OK;
    }
    for (k = 0; k < n; k++) {
        gr_topt_set_q(m, m->star[k], m->star_qb[k]);
        m->dirty[m->star[k]] = m->fresh[m->star[k]] = 1;
    }
    m->nsmoothed++;
    *done = 1;
    return GR_OK;
}
