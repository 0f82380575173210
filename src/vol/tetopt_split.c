/* tetopt_split.c - Steiner points for the tets that no flip or smoothing
 * mends: a sliver bound to two boundary faces of the tetrahedra (the
 * layers' top) that meet at a nearly flat crease or a wide groove cannot
 * be flipped away (every other tet on those faces is as flat), and its
 * nodes are fixed.  An interior edge a-b of it (its ring of tets closes,
 * so no boundary face changes) is split at a new node p: every ring tet
 * (a, b, r_i, r_i+1) gives way to (p, b, r_i, r_i+1) and (a, p, r_i,
 * r_i+1).  p is placed by a compass search on the worst new tet, from
 * the edge's midpoint or the ring's mean; the split is made when that
 * worst beats the worst of the ring and every new tet is positive,
 * exactly.  The edge split of Shewchuk's and Klingner's
 * improvement schedule ("Aggressive tetrahedral mesh improvement", 2007),
 * used here only where the flips have given up. */
#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "vol/tetopt.h"

#define TOPT_SPLIT_RING 16  /* the largest ring split (2 x 16 new tets) */
#define TOPT_SPLIT_EVALS 1000/* compass steps tried per split, at most */
#define TOPT_SPLIT_TOL 1e-3  /* of the edge length: the compass search's last step */
#define TOPT_SPLIT_GAIN 1e-6 /* least gain of the worst quality (q units) */

static const int8_t topt_split_edge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

static int topt_split_loc(const int32_t *v, int32_t x)
{
    int i;
    for (i = 0; i < 4; i++)
        if (v[i] == x)
            return i;
    return -1;
}

/* The tets around edge a-b of slot t into ring[] (t first); 0 when the
 * edge touches the boundary of the tetrahedra or its ring is too long. */
static int topt_split_ring(const gr_topt *m, int32_t t, int32_t a, int32_t b, int32_t *ring,
                           int *n)
{
    const int32_t *v = m->tet + 4 * (size_t)t;
    int32_t cur = t, c = -1, d = -1;
    int i;
    for (i = 0; i < 4; i++)
        if (v[i] != a && v[i] != b) {
            if (c < 0)
                c = v[i];
            else
                d = v[i];
        }
    *n = 0;
    for (;;) {
        const int32_t *w = m->tet + 4 * (size_t)cur;
        int32_t o, e = -1;
        if (*n == TOPT_SPLIT_RING)
            return 0;
        ring[(*n)++] = cur;
        o = m->nb[4 * (size_t)cur + topt_split_loc(w, c)]; /* across face a b d */
        if (o < 0)
            return 0;
        cur = o >> 2;
        if (cur == t)
            return 1;
        w = m->tet + 4 * (size_t)cur;
        for (i = 0; i < 4; i++)
            if (w[i] != a && w[i] != b && w[i] != d)
                e = w[i];
        if (e < 0)
            return 0;
        c = d;
        d = e;
    }
}

/* Room for one more node (coordinates and the per-node arrays). */
static int topt_split_room(gr_topt *m)
{
    int32_t cap;
    if (m->nnode < m->node_cap)
        return GR_OK;
    if (m->node_cap > INT32_MAX / 2)
        return gr_error(m->ctx, GR_ERANGE, "tet improve: more than 2^31 nodes");
    cap = m->node_cap + m->node_cap / 2 + 16;
    GR_TRY(gr_realloc(m->ctx, (void **)m->xyzp, (size_t)cap, 3 * sizeof(double)));
    m->xyz = *m->xyzp;
    GR_TRY(gr_realloc(m->ctx, (void **)&m->vt, (size_t)cap + 1, sizeof(int32_t)));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->movable, (size_t)cap + 1, 1));
    GR_TRY(gr_realloc(m->ctx, (void **)&m->node_seen, (size_t)cap + 1, sizeof(uint32_t)));
    m->node_cap = cap;
    return GR_OK;
}

/* The worst quality of the n new tets nw[] with node p at x; stops at a
 * quality <= cut (returned then). */
static double topt_split_min(gr_topt *m, const int32_t *nw, int n, int32_t p, const double *x,
                             double cut)
{
    double *xp = m->xyz + 3 * (size_t)p, qmin = 2.0;
    int i;
    memcpy(xp, x, 3 * sizeof(double));
    for (i = 0; i < n; i++) {
        double q = gr_topt_quality_ids(m, nw + 4 * i);
        if (q < qmin) {
            qmin = q;
            if (q <= cut)
                break;
        }
    }
    return qmin;
}

/* Compass search for the new node: the worst of its tets is not smooth
 * (several tie at the optimum of a groove), so steps along the axes and
 * the cube's diagonals, halved when none gains, from the better of the
 * edge's midpoint and the mean of the ring's nodes. */
static double topt_split_place(gr_topt *m, const int32_t *nw, int n, int32_t p, double len,
                               double *x)
{
    static const int8_t dir[14][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},  {0, -1, 0}, {0, 0, 1},
                                      {0, 0, -1}, {1, 1, 1},  {-1, -1, -1}, {1, 1, -1},
                                      {-1, -1, 1}, {1, -1, 1}, {-1, 1, -1}, {-1, 1, 1},
                                      {1, -1, -1}};
    double qx = topt_split_min(m, nw, n, p, x, -3.0), step = 0.1 * len, c[3] = {0, 0, 0}, y[3];
    int i, k, d, cnt = 0, evals = 0;
    for (i = 0; i < 4 * n; i++)
        if (nw[i] != p) {
            for (d = 0; d < 3; d++)
                c[d] += m->xyz[3 * (size_t)nw[i] + d];
            cnt++;
        }
    for (d = 0; d < 3; d++)
        c[d] /= cnt;
    {
        double qc = topt_split_min(m, nw, n, p, c, qx);
        if (qc > qx) {
            qx = qc;
            memcpy(x, c, sizeof c);
        }
    }
    while (step > TOPT_SPLIT_TOL * len && evals < TOPT_SPLIT_EVALS) {
        int best = -1;
        double qb = qx;
        for (k = 0; k < 14; k++) {
            double sc = k < 6 ? step : step * 0.57735026918962576;
            double q;
            for (d = 0; d < 3; d++)
                y[d] = x[d] + sc * dir[k][d];
            q = topt_split_min(m, nw, n, p, y, qb);
            evals++;
            if (q > qb) {
                qb = q;
                best = k;
            }
        }
        if (best < 0) {
            step *= 0.5;
            continue;
        }
        for (d = 0; d < 3; d++)
            x[d] += (best < 6 ? step : step * 0.57735026918962576) * dir[best][d];
        qx = qb;
    }
    return qx;
}

/* Split edge k of slot t; *done = 1 when kept. */
static int topt_split_try(gr_topt *m, int32_t t, int k, int *done)
{
    int32_t ring[TOPT_SPLIT_RING], nw[8 * TOPT_SPLIT_RING];
    int32_t a = m->tet[4 * (size_t)t + topt_split_edge[k][0]];
    int32_t b = m->tet[4 * (size_t)t + topt_split_edge[k][1]], p;
    double qold = 2.0, qnew, x[3], len = 0, *xa, *xb;
    int nr, i, d, rc;
    *done = 0;
    if (!topt_split_ring(m, t, a, b, ring, &nr))
        return GR_OK;
    GR_TRY(topt_split_room(m));
    p = m->nnode;
    xa = m->xyz + 3 * (size_t)a;
    xb = m->xyz + 3 * (size_t)b;
    for (d = 0; d < 3; d++) {
        x[d] = 0.5 * (xa[d] + xb[d]);
        len += (xa[d] - xb[d]) * (xa[d] - xb[d]);
    }
    len = sqrt(len);
    for (i = 0; i < nr; i++) {
        const int32_t *w = m->tet + 4 * (size_t)ring[i];
        int la = topt_split_loc(w, a), lb = topt_split_loc(w, b);
        qold = m->q[ring[i]] < qold ? m->q[ring[i]] : qold;
        memcpy(nw + 8 * i, w, 4 * sizeof(int32_t));
        memcpy(nw + 8 * i + 4, w, 4 * sizeof(int32_t));
        nw[8 * i + la] = p;
        nw[8 * i + 4 + lb] = p;
    }
    qnew = topt_split_place(m, nw, 2 * nr, p, len, x);
    if (!(qnew > qold + TOPT_SPLIT_GAIN))
        return GR_OK;
    memcpy(m->xyz + 3 * (size_t)p, x, sizeof x);
    m->nnode++; /* p exists for the exact tests */
    for (i = 0; i < 2 * nr; i++)
        if (!gr_topt_positive(m, nw + 4 * i)) {
            m->nnode--;
            return GR_OK;
        }
    m->movable[p] = 1;
    m->node_seen[p] = 0;
    m->vt[p] = -1;
    rc = gr_topt_replace(m, ring, nr, nw, 2 * nr, NULL);
    if (rc != GR_OK) {
        m->nnode--;
        return rc < 0 ? rc : GR_OK;
    }
    m->nsplit++;
    *done = 1;
    return GR_OK;
}

int gr_topt_split_tet(gr_topt *m, int32_t t, int *done)
{
    double hi[6];
    int order[6], k, i;
    const int32_t *v = m->tet + 4 * (size_t)t;
    *done = 0;
    if (!m->xyzp)
        return GR_OK;
    /* the edges by decreasing dihedral angle: a crease sliver's wide edge first */
    for (k = 0; k < 6; k++) {
        const double *x = m->xyz;
        int o[2], q = 0;
        for (i = 0; i < 4; i++)
            if (i != topt_split_edge[k][0] && i != topt_split_edge[k][1])
                o[q++] = i;
        hi[k] = -gr_topt_side_cos(x + 3 * (size_t)v[o[0]], x + 3 * (size_t)v[o[1]],
                                  x + 3 * (size_t)v[topt_split_edge[k][0]],
                                  x + 3 * (size_t)v[topt_split_edge[k][1]]);
        order[k] = k;
    }
    for (k = 1; k < 6; k++)
        for (i = k; i > 0 && hi[order[i - 1]] < hi[order[i]]; i--) {
            int s = order[i];
            order[i] = order[i - 1];
            order[i - 1] = s;
        }
    for (k = 0; k < 6 && !*done; k++) {
        GR_TRY(topt_split_try(m, t, order[k], done));
        if (m->tet[4 * (size_t)t] < 0 || *done)
            break;
    }
    return GR_OK;
}
