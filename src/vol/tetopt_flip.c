/* tetopt_flip.c - topological moves of the tet improver: multi-face
 * removal from the faces of a bad tet (tetopt_face.c; includes the 2-3
 * flip) and the removal of an interior edge whose ring holds
 * 3..7 tets (3-2, 4-4, 5-6, 6-8, 7-10), the ring polygon being
 * retriangulated by the max-min dynamic programme of Klincsek as used by
 * Shewchuk ("Two discrete optimization algorithms for the topological
 * improvement of tetrahedral meshes", 2002): the n ring tets give way to
 * 2n-4 tets, two per triangle of the best triangulation.
 *
 * Edge ring (a, b), oriented so that every tet (a, b, r_i, r_i+1) is
 * positive, i.e. r_0 r_1 ... turns counterclockwise seen from b:
 *
 *            b
 *          / | \          triangle (r_i, r_j, r_k), i < j < k, gives
 *     r_2 ---|--- r_1          (r_i, r_j, r_k, b) and (r_i, r_k, r_j, a)
 *        \   |   /
 *          r_0 ...
 *            a
 */
#include <math.h>
#include <string.h>
#include "core/ctx.h"
#include "vol/tetopt.h"

#define TOPT_RING 7           /* the largest ring removed */
#define TOPT_GAIN 1e-9        /* least quality gain accepted (q units) */
#define TOPT_BOUND_SLACK 1e-9 /* margin of the ring bound over rounding (q units) */

static const int8_t topt_edge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

static void topt_set4(int32_t *v, int32_t a, int32_t b, int32_t c, int32_t d)
{
    v[0] = a;
    v[1] = b;
    v[2] = c;
    v[3] = d;
}

static int topt_local(const int32_t *v, int32_t x)
{
    int i;
    for (i = 0; i < 4; i++)
        if (v[i] == x)
            return i;
    return -1;
}

double gr_topt_side_cos(const double *pa, const double *pb, const double *p, const double *q)
{
    double e[3], u[3], w[3], cu[3], cw[3], s;
    int d;
    for (d = 0; d < 3; d++) {
        e[d] = q[d] - p[d];
        u[d] = pa[d] - p[d];
        w[d] = pb[d] - p[d];
    }
    cu[0] = e[1] * u[2] - e[2] * u[1];
    cu[1] = e[2] * u[0] - e[0] * u[2];
    cu[2] = e[0] * u[1] - e[1] * u[0];
    cw[0] = e[1] * w[2] - e[2] * w[1];
    cw[1] = e[2] * w[0] - e[0] * w[2];
    cw[2] = e[0] * w[1] - e[1] * w[0];
    s = sqrt((cu[0] * cu[0] + cu[1] * cu[1] + cu[2] * cu[2]) *
             (cw[0] * cw[0] + cw[1] * cw[1] + cw[2] * cw[2]));
    if (!(s > 0) || !(s < HUGE_VAL))
        return -1.0; /* no bound */
    s = (cu[0] * cw[0] + cu[1] * cw[1] + cu[2] * cw[2]) / s;
    return s < -1.0 ? -1.0 : s < 1.0 ? s : 1.0;
}

/* A bound on the quality of every tet set that replaces the tets around
 * edge a b when p q is a side of its ring: the two new tets over p q split
 * the dihedral angle phi at p q of the old tet (a, b, p, q) between them
 * (theta_a + theta_b = phi), so one has an effective angle of at most
 * phi / 2, i.e. a quality of at most -cos(phi / 2) = -sqrt((1 + cos phi) / 2).
 * Keeps the largest side cosine so far in *cmax (the ring's bound) and
 * returns 0 when this side's bound cannot beat floor. */
static int topt_ring_side(const gr_topt *m, int32_t a, int32_t b, int32_t p, int32_t q,
                          double floor, double *cmax)
{
    const double *x = m->xyz;
    double c = gr_topt_side_cos(x + 3 * (size_t)a, x + 3 * (size_t)b, x + 3 * (size_t)p,
                             x + 3 * (size_t)q);
    *cmax = c > *cmax ? c : *cmax;
    return -sqrt(0.5 * (1.0 + c)) + TOPT_BOUND_SLACK > floor;
}

/* The tets around edge (lo, hi) of t and its ring, and the largest cosine
 * of the ring's sides (*cmax, see topt_ring_side); 0 when the edge is on
 * the boundary, its ring is larger than TOPT_RING, or a side's bound
 * shows that no removal can beat floor (the walk stops there). */
static int topt_ring(const gr_topt *m, int32_t t, int lo, int hi, double floor, int32_t *a,
                     int32_t *b, int32_t *ring, int32_t *tets, double *cmax)
{
    const int32_t *v = m->tet + 4 * (size_t)t;
    int iu = -1, iw = -1, i, n = 1, inv = 0, perm[4];
    int32_t cur = t, x, y;
    for (i = 0; i < 4; i++)
        if (i != lo && i != hi) {
            if (iu < 0)
                iu = i;
            else
                iw = i;
        }
    perm[0] = lo;
    perm[1] = hi;
    perm[2] = iu;
    perm[3] = iw;
    for (i = 0; i < 4; i++) {
        int j;
        for (j = i + 1; j < 4; j++)
            inv += perm[i] > perm[j];
    }
    *a = v[inv & 1 ? hi : lo];
    *b = v[inv & 1 ? lo : hi];
    x = ring[0] = v[iu];
    y = ring[1] = v[iw];
    tets[0] = t;
    *cmax = -1.0;
    if (!topt_ring_side(m, *a, *b, x, y, floor, cmax))
        return 0;
    for (;;) {
        int32_t o = m->nb[4 * (size_t)cur + topt_local(m->tet + 4 * (size_t)cur, x)], nxt, z;
        if (o < 0)
            return 0;
        nxt = o >> 2;
        if (nxt == t)
            break;
        if (n == TOPT_RING)
            return 0;
        z = m->tet[4 * (size_t)nxt + (o & 3)];
        tets[n++] = nxt;
        ring[n] = z;
        if (!topt_ring_side(m, *a, *b, y, z, floor, cmax))
            return 0;
        x = y;
        y = z;
        cur = nxt;
    }
    if (n < 3 || ring[n] != ring[0])
        return 0;
    for (i = 0; i < n; i++) {
        int j;
        for (j = i + 1; j < n; j++)
            if (ring[i] == ring[j])
                return 0;
    }
    return n;
}

/* Quality of the two tets over triangle (ri, rj, rk) of the ring (q[0]
 * with b, q[1] with a), or anything <= cut when it cannot beat cut. */
static double topt_tri_q(const gr_topt *m, int32_t a, int32_t b, int32_t ri, int32_t rj,
                         int32_t rk, double cut, double *q)
{
    int32_t t1[4], t2[4];
    topt_set4(t1, ri, rj, rk, b);
    q[0] = q[1] = gr_topt_quality_ids(m, t1);
    if (q[0] <= cut)
        return q[0];
    topt_set4(t2, ri, rk, rj, a);
    q[1] = gr_topt_quality_ids(m, t2);
    return q[0] < q[1] ? q[0] : q[1];
}

/* The ring's best triangulation: split vertex and tet qualities. */
typedef struct topt_dp {
    double Q[TOPT_RING][TOPT_RING], q2[TOPT_RING][TOPT_RING][2];
    int8_t K[TOPT_RING][TOPT_RING];
} topt_dp;

static void topt_emit(const topt_dp *dp, const int32_t *ring, int32_t a, int32_t b, int i, int j,
                      gr_topt_move *mv)
{
    int k;
    if (j - i < 2)
        return;
    k = dp->K[i][j];
    mv->qnw[mv->nnew] = dp->q2[i][j][0];
    topt_set4(mv->nw + 4 * mv->nnew++, ring[i], ring[k], ring[j], b);
    mv->qnw[mv->nnew] = dp->q2[i][j][1];
    topt_set4(mv->nw + 4 * mv->nnew++, ring[i], ring[j], ring[k], a);
    topt_emit(dp, ring, a, b, i, k, mv);
    topt_emit(dp, ring, a, b, k, j, mv);
}

/* Removal of edge e of t: the best triangulation of its ring, if it beats
 * both the ring's tets and `floor` (the best other move so far). */
static int topt_eval_edge(const gr_topt *m, int32_t t, int e, double floor, gr_topt_move *mv)
{
    int32_t a, b, ring[TOPT_RING + 1];
    topt_dp dp;
    double low, cmax;
    int n, i, j, k, len;
    mv->nnew = 0;
    n = topt_ring(m, t, topt_edge[e][0], topt_edge[e][1], floor, &a, &b, ring, mv->old, &cmax);
    if (n == 0)
        return 0;
    mv->nold = n;
    mv->qold = 1.0;
    for (i = 0; i < n; i++)
        if (m->q[mv->old[i]] < mv->qold)
            mv->qold = m->q[mv->old[i]];
    low = mv->qold > floor ? mv->qold : floor;
    if (-sqrt(0.5 * (1.0 + cmax)) + TOPT_BOUND_SLACK <= low)
        return 1; /* no triangulation can beat low */
    for (i = 0; i + 1 < n; i++)
        dp.Q[i][i + 1] = 1.0;
    for (len = 2; len < n; len++)
        for (i = 0; i + len < n; i++) {
            j = i + len;
            dp.Q[i][j] = -4.0;
            dp.K[i][j] = (int8_t)(i + 1);
            for (k = i + 1; k < j; k++) {
                /* sub-polygons no better than the old ring or the best
                 * split so far cannot help: skip their triangle */
                double lim = dp.Q[i][k] < dp.Q[k][j] ? dp.Q[i][k] : dp.Q[k][j], cut, q, q2[2];
                cut = dp.Q[i][j] > low ? dp.Q[i][j] : low;
                if (lim <= cut)
                    continue;
                q = topt_tri_q(m, a, b, ring[i], ring[k], ring[j], cut, q2);
                if (lim < q)
                    q = lim;
                if (q > dp.Q[i][j]) {
                    dp.Q[i][j] = q;
                    dp.K[i][j] = (int8_t)k;
                    dp.q2[i][j][0] = q2[0];
                    dp.q2[i][j][1] = q2[1];
                }
            }
        }
    mv->qnew = dp.Q[0][n - 1];
    mv->nnew = 0;
    if (mv->qnew > low && mv->qnew > mv->qold + TOPT_GAIN)
        topt_emit(&dp, ring, a, b, 0, n - 1, mv);
    return 1;
}

static int topt_all_positive(const gr_topt *m, const gr_topt_move *mv)
{
    int i;
    for (i = 0; i < mv->nnew; i++)
        if (!gr_topt_positive(m, mv->nw + 4 * i))
            return 0;
    return 1;
}

/* The candidate moves of slot t, best last among equals first: with
 * `all` every move that beats its old tets, else only those that beat
 * every earlier one (enough when the best one can be made). */
static int topt_candidates(const gr_topt *m, int32_t t, int all, gr_topt_move *mv)
{
    double floor = -4.0;
    int nmv = 0, f, e;
    for (f = 0; f < 4; f++)
        if (gr_topt_eval_faces(m, t, f, all ? -4.0 : floor, &mv[nmv]) && mv[nmv].nnew > 0 &&
            mv[nmv].qnew > mv[nmv].qold + TOPT_GAIN) {
            floor = mv[nmv].qnew > floor ? mv[nmv].qnew : floor;
            nmv++;
        }
    for (e = 0; e < 6; e++)
        if (topt_eval_edge(m, t, e, floor, &mv[nmv]) && mv[nmv].nnew > 0) {
            floor = mv[nmv].qnew > floor ? mv[nmv].qnew : floor;
            nmv++;
        }
    return nmv;
}

/* Make the best of the moves (the first of equals), else the next best;
 * 1 when one was made, 0 when none, -1 (with `first`) when the best one
 * could not be made. */
static int topt_make_best(gr_topt *m, gr_topt_move *mv, int nmv, int first)
{
    while (nmv > 0) {
        int best = 0, i;
        for (i = 1; i < nmv; i++)
            if (mv[i].qnew > mv[best].qnew)
                best = i;
        if (topt_all_positive(m, &mv[best])) {
            int rc = gr_topt_replace(m, mv[best].old, mv[best].nold, mv[best].nw,
                                     mv[best].nnew, mv[best].qnw);
            if (rc < 0)
                return rc;
            if (rc == GR_OK) {
                m->nflips++;
                return 1;
            }
        }
        if (first)
            return -1;
        mv[best] = mv[--nmv];
    }
    return 0;
}

/* The moves that lose to an earlier one are evaluated in part or not at
 * all; only when the best move fails are they all evaluated (the same
 * moves, tried in the same order, as if they all had been). */
int gr_topt_flip_tet(gr_topt *m, int32_t t, int *done)
{
    gr_topt_move mv[10];
    int nmv = topt_candidates(m, t, 0, mv), rc;
    *done = 0;
    rc = topt_make_best(m, mv, nmv, 1);
    if (rc == -1) {
        nmv = topt_candidates(m, t, 1, mv);
        rc = topt_make_best(m, mv, nmv, 0);
    }
    if (rc < 0)
        return rc;
    *done = rc;
    return GR_OK;
}
